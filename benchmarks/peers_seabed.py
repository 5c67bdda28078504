"""Time to 1 % error on the seabed column: warpsonar beside numpy, Devito and deepwave, in one run.

The problem is ``examples/scenes/seabed_column.toml``: 2-D, x in [0, 0.42] m, z in [0, 0.6] m,
water (1500 m/s, 1000 kg/m³) over a flat fluid seabed below z = 0.57 m (1700 m/s, 1900 kg/m³),
a pressure-release surface at z = 0, absorbing left, right and bottom sides, an 8-cycle 75 kHz
tone burst line source at (0.15, 0.05) m and receivers at (0.25, 0.3), (0.1, 0.45) and
(0.22, 0.56) m, 0.7 ms. Every code solves

    p_tt = ρc² ∇·(ρ⁻¹ ∇p) + s(t) δ(x − x_s)

with s(t) the scene's tone burst (``warpsonar.scene.signals.ToneBurst``), and every code's traces are
compared with the exact solution (``warpsonar.studies.accuracy.exact_traces``: wavenumber integration,
``warpsonar.studies.exact.fluid_bottom_2d``) at that code's own sample times, with the study's measure
(``warpsonar.studies.accuracy._errors``): per receiver max |p − p_exact| / max |p_exact|, the worst receiver
counts. Spacings are h = 10 mm / n, so that the source, the receivers, the seabed and the domain
edges all fall on nodes for every code (no interpolation error in any of them).

What runs (the docs' section "Peers: time to 1 % on the seabed column" in docs/accuracy.md says
the same at more length):

* **warpsonar**: the scene on one uniform tile (``scene.with_grid(dx=h, order=o)``; the scene's
  own courant 0.2, quintic point operators, CPML, float32), run by ``Simulation`` exactly as
  ``warpsonar study`` runs a one-tile configuration; wall = its time loop; 1 and 2 threads.
* **numpy**: a vectorised staggered pressure–velocity scheme of this file (``numpy_solve``),
  order 2M in space (Fornberg staggered coefficients), leapfrog in time, float32, one thread.
* **Devito** 4.8 (a subprocess of ``--devito-python``): the same staggered p–v system written in
  Devito's symbolic API (``devito_solve``), space order 4 or 8, OpenMP on 1 and 2 threads.
* **deepwave** (a subprocess of ``--deepwave-python``): ``deepwave.acoustic``, its
  variable-density staggered p–v propagator, accuracy 4 or 8, its C-PML on the left, right and
  bottom, its ``"free"`` (pressure-release) boundary on top; 1 and 2 threads.

Shared conventions of the peers (numpy, Devito, deepwave):

* p at nodes and integer times t_n = n Δt, velocities half a cell and half a step away; the
  surface is the first node row (p = 0 there; numpy and Devito fill M = order/2 ghost rows with
  the odd image of p and the even image of v_z; deepwave's ``"free"`` face does the same).
* Medium on the nodes: water above z_b, sediment below; on the node row at z_b the density is
  the mean of the two and the bulk modulus the harmonic mean of the two (the usual staggered
  interface rule); b = 1/ρ at the velocity points (v_x points on the interface row: 2/(ρ₁+ρ₂)).
* Source: a volume injection over one cell. The p–v system is
  p_t = −K ∇·v + K q, v_t = −b ∇p, so p_tt = K ∇·(b∇p) + K q_t, and K q = ∫ s dt δ matches the
  equation above; on the grid δ = 1/h², so the pressure node of the source gets
  I^{n+½} = Δt² Σ_{k≤n} s(t_k) / h² added to pⁿ⁺¹ (deepwave: its volume-rate amplitude is
  I / (Δt K), which it multiplies by Δt K). Eliminating v gives exactly the second-order
  update with Δt² s(tₙ)/h², which is warpsonar's: the same normalisation, sign and time origin
  as the exact solution, from the physics, nothing fitted.
* Receivers: the pressure node, pⁿ at t_n (n = 0 … steps).
* Time step: Δt = courant · r_max · h / 1700 m/s, r_max the 2-D stability limit of the
  staggered scheme of that order (``warpsonar.studies.exact.cfl_limit(order, staggered=True)``),
  courant = 0.2 (the scene's) unless ``--courant`` says otherwise; steps = ⌈0.7 ms / Δt⌉.
* Absorbing layer: numpy and Devito a sponge with Devito's own damping profile
  (``examples.seismic.model.initialize_damp``: σ = 1.5 ln(1000)/N · (x − sin(2πx)/2π)/h over N
  cells; Devito's examples are in m, ms and km/s, so σ in SI is 1000 times its number),
  ``--sponge`` metres thick (default 0.15 m), damping p and v alike (semi-implicit); deepwave
  its C-PML, ``--pml-cells`` cells (default 20, its default), tuned to 75 kHz.

Cells are every grid node a code updates per step (absorbing layers and ghost rows included,
as warpsonar's own count includes its CPML); Mcells/s = cells · steps / wall. Wall is the time
loop only (Devito's JIT compilation, deepwave's first call, warpsonar's kernel build are
outside it), the median of ``--repeat`` runs, each after waiting for an idle machine
(``bench_cpu.LoadMonitor``); the CPU other processes used meanwhile is recorded.

usage (the figures of docs/accuracy.md):
    python benchmarks/peers_seabed.py --repeat 3 --max-wait 120 \
        --devito-python /tmp/devito-venv/bin/python --deepwave-python /tmp/deepwave-venv/bin/python
    python benchmarks/peers_seabed.py --quick ...   # smoke check: one configuration per code, 1 repeat,
                                                    # 1 thread; writes peers_seabed_quick.*

Writes ``--out``/peers_seabed.md (the table) and peers_seabed.json (every run, the machine).
"""

from __future__ import annotations

import argparse
import datetime
import functools
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from bench_cpu import LoadMonitor, cache_sizes, cpu_model

# ------------------------------------------------------------------------------ the problem
X1, Z1 = 0.42, 0.6                   # domain (m)
C1, RHO1, C2, RHO2, ZB = 1500.0, 1000.0, 1700.0, 1900.0, 0.57
C_MAX = C2
SOURCE = (0.15, 0.05)
RECEIVERS = ((0.25, 0.3), (0.1, 0.45), (0.22, 0.56))
DURATION = 7e-4
BASE = 0.01                          # h = BASE / n puts every point of the problem on a node

# (code, order, n) ladders; h = 10 mm / n
LADDERS = {
    "warpsonar": [(4, 8), (4, 10), (6, 8), (6, 9), (6, 10), (8, 8), (8, 10)],
    "numpy": [(4, 10), (8, 10)],
    "devito": [(4, 10), (4, 12), (8, 8), (8, 10), (8, 12)],
    "deepwave": [(4, 10), (4, 12), (8, 8), (8, 10), (8, 12)],
}
QUICK_LADDERS = {"warpsonar": [(8, 5)], "numpy": [(4, 5)], "devito": [(4, 5)], "deepwave": [(4, 5)]}


# ------------------------------------------------------------------------------ worker side
# (runs under the peers' own pythons: numpy only at module level, no warpsonar)
def grid_shape(spec):
    """(rows, cols, ghost rows M, layer cells L, nz, nx) of the numpy / Devito grid, [z, x]."""
    h, m, lay = spec["h"], spec["order"] // 2, spec["layer_cells"]
    nx, nz = round(X1 / h), round(Z1 / h)
    return m + nz + 1 + lay, lay + nx + 1 + lay, m, lay, nz, nx


def medium_nodes(z):
    """(ρ, K) at depths z: water above the seabed, sediment below, the interface row averaged."""
    import numpy as np

    on = np.abs(z - ZB) < 1e-9
    rho = np.where(z < ZB, RHO1, RHO2)
    k = rho * np.where(z < ZB, C1, C2) ** 2
    k1, k2 = RHO1 * C1 ** 2, RHO2 * C2 ** 2
    rho = np.where(on, 0.5 * (RHO1 + RHO2), rho)
    k = np.where(on, 2.0 / (1.0 / k1 + 1.0 / k2), k)
    return rho, k


def devito_damp_profile(n_nodes, lay, h, top: bool):
    """Devito's ``initialize_damp`` profile along one axis (SI, 1/s), no layer on the top."""
    import numpy as np

    s = np.zeros(n_nodes)
    coeff = 1.5 * np.log(1000.0) / lay
    d = np.arange(n_nodes)
    if top:
        pos = (lay - d + 1) / lay
        s += np.where(d < lay, coeff * (pos - np.sin(2 * np.pi * pos) / (2 * np.pi)) / h, 0.0)
    dr = n_nodes - 1 - d
    pos = (lay - dr + 1) / lay
    s += np.where(dr < lay, coeff * (pos - np.sin(2 * np.pi * pos) / (2 * np.pi)) / h, 0.0)
    return 1000.0 * s


def numpy_solve(spec, inject, monitor, repeat):
    """The staggered p–v scheme in vectorised numpy; (traces [3, steps+1], walls, loads, cells)."""
    import numpy as np

    f32 = np.float32
    rows, cols, m, lay, _nz, _nx = grid_shape(spec)
    h, dt, steps = spec["h"], spec["dt"], spec["steps"]
    b = np.asarray(spec["coefficients"])                 # staggered d/dx weights b_1..b_M
    z = (np.arange(rows) - m) * h
    rho, kk = medium_nodes(z)
    rho_half = medium_nodes(z[:-1] + h / 2)[0]           # at the v_z points (never on the interface)
    sx = devito_damp_profile(cols, lay, h, top=True)
    sz = devito_damp_profile(rows, lay, h, top=False)
    sz[:m] = 0.0
    sig = sz[:, None] + sx[None, :]                        # nodes
    sig_x = 0.5 * (sig[:, 1:] + sig[:, :-1])               # v_x points (Devito's averaging)
    sig_z = 0.5 * (sig[1:, :] + sig[:-1, :])               # v_z points
    a_p = ((1 - sig * dt / 2) / (1 + sig * dt / 2)).astype(f32)
    c_p = (dt / h * kk[:, None] / (1 + sig * dt / 2)).astype(f32)
    a_x = ((1 - sig_x * dt / 2) / (1 + sig_x * dt / 2)).astype(f32)
    c_x = (dt / h / rho[:, None] / (1 + sig_x * dt / 2)).astype(f32)
    a_z = ((1 - sig_z * dt / 2) / (1 + sig_z * dt / 2)).astype(f32)
    c_z = (dt / h / rho_half[:, None] / (1 + sig_z * dt / 2)).astype(f32)
    src = (m + spec["source"][1], lay + spec["source"][0])
    recs = [(m + j, lay + i) for i, j in spec["receivers"]]
    rr, rc = np.array([r for r, _ in recs]), np.array([c for _, c in recs])
    inj = np.asarray(inject, dtype=f32)
    M = len(b)

    p = np.zeros((rows, cols), f32)
    vx = np.zeros((rows, cols - 1), f32)
    vz = np.zeros((rows - 1, cols), f32)
    dx = np.zeros_like(vx)
    dz = np.zeros_like(vz)
    dv = np.zeros_like(p)
    tmp = np.zeros_like(p)
    bf = [f32(c) for c in b]
    # interior ranges where the stencils fit (edges of the layer stay at rest)
    xs, xe = M - 1, cols - M                              # v_x columns c: p[c+1-M .. c+M]
    zs, ze = M - 1, rows - M

    def step(n):
        # v^{n+1/2}: Σ_j b_j (p[c+j] − p[c+1−j]), scaled by Δt/(ρ h) and the sponge
        d = dx[:, xs:xe]
        np.subtract(p[:, xs + 1:xe + 1], p[:, xs:xe], out=d)
        d *= bf[0]
        for j in range(2, M + 1):
            d += bf[j - 1] * (p[:, xs + j:xe + j] - p[:, xs + 1 - j:xe + 1 - j])
        np.multiply(vx, a_x, out=vx)
        np.multiply(dx, c_x, out=dx)
        np.subtract(vx, dx, out=vx)
        d = dz[zs:ze]
        np.subtract(p[zs + 1:ze + 1], p[zs:ze], out=d)
        d *= bf[0]
        for j in range(2, M + 1):
            d += bf[j - 1] * (p[zs + j:ze + j] - p[zs + 1 - j:ze + 1 - j])
        np.multiply(vz, a_z, out=vz)
        np.multiply(dz, c_z, out=dz)
        np.subtract(vz, dz, out=vz)
        for k in range(1, M + 1):                        # v_z even about the surface
            vz[m - k] = vz[m + k - 1]
        # p^{n+1}: div v at the nodes
        e = dv[:, M:cols - M]
        np.subtract(vx[:, M:cols - M], vx[:, M - 1:cols - M - 1], out=e)
        e *= bf[0]
        for j in range(2, M + 1):
            e += bf[j - 1] * (vx[:, M + j - 1:cols - M + j - 1] - vx[:, M - j:cols - M - j])
        e = tmp[M:rows - M]
        np.subtract(vz[M:rows - M], vz[M - 1:rows - M - 1], out=e)
        e *= bf[0]
        for j in range(2, M + 1):
            e += bf[j - 1] * (vz[M + j - 1:rows - M + j - 1] - vz[M - j:rows - M - j])
        dv[M:rows - M] += e
        np.multiply(p, a_p, out=p)
        np.multiply(dv, c_p, out=dv)
        np.subtract(p, dv, out=p)
        dv.fill(0.0)
        p[m] = 0.0                                       # pressure-release surface, odd image
        for k in range(1, M + 1):
            p[m - k] = -p[m + k]
        p[src] += inj[n]

    def run():
        for a in (p, vx, vz, dx, dz, dv, tmp):
            a.fill(0.0)
        out = np.zeros((len(recs), steps + 1))
        for n in range(steps):
            out[:, n] = p[rr, rc]
            step(n)
        out[:, steps] = p[rr, rc]
        return out

    walls, loads, out = [], [], None
    for _ in range(repeat):
        out, load = monitor.measure(run)
        walls.append(load["wall_s"])
        loads.append(load)
    return out, walls, loads, rows * cols


def devito_damp_initializer():
    """``initialize_damp`` of Devito's ``examples/seismic/model.py``, loaded from its file: the
    package's ``__init__`` also imports its plotting and source helpers, which need scipy and
    matplotlib, and the module wants pytest for its own tests (stubbed if missing)."""
    import importlib.util
    import types

    import examples

    try:
        import pytest  # noqa: F401
    except ImportError:
        stub = types.ModuleType("pytest")
        stub.mark = types.SimpleNamespace(parametrize=lambda *a, **k: (lambda f: f))
        sys.modules["pytest"] = stub
    path = os.path.join(next(iter(examples.__path__)), "seismic", "model.py")
    spec = importlib.util.spec_from_file_location("devito_seismic_model", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.initialize_damp


def devito_solve(spec, inject, monitor, repeat):
    """The same staggered p–v system in Devito (space order = ``order``); see the docstring."""
    import numpy as np
    from devito import (
        NODE,
        Eq,
        Function,
        Grid,
        Operator,
        SparseTimeFunction,
        TimeFunction,
        VectorTimeFunction,
        div,
    )
    initialize_damp = devito_damp_initializer()

    rows, cols, m, lay, _nz, _nx = grid_shape(spec)
    h, dt, steps, so = spec["h"], spec["dt"], spec["steps"], spec["order"]
    grid = Grid(shape=(cols, rows), extent=((cols - 1) * h, (rows - 1) * h),
                origin=(-lay * h, -m * h), dtype=np.float32)
    x, z = grid.dimensions
    t = grid.stepping_dim
    s = t.spacing
    p = TimeFunction(name="p", grid=grid, staggered=NODE, space_order=so, time_order=1)
    v = VectorTimeFunction(name="v", grid=grid, space_order=so, time_order=1)
    kf = Function(name="K", grid=grid, space_order=so)
    bx = Function(name="bx", grid=grid, staggered=x, space_order=so)
    bz = Function(name="bz", grid=grid, staggered=z, space_order=so)
    damp = Function(name="damp", grid=grid, space_order=so)
    zn = (np.arange(rows) - m) * h
    rho, kk = medium_nodes(zn)
    kf.data[:] = kk[None, :]
    bx.data[:] = (1.0 / rho)[None, :]
    bz.data[:] = (1.0 / medium_nodes(zn + h / 2)[0])[None, :]
    initialize_damp(damp, [(lay, lay), (m, lay)], (h, h), abc_type="damp", fs=True)
    damp.data[:] *= 1000.0                     # Devito's examples: m, ms, km/s; here SI
    damp.data[:, :m] = 0.0

    den = 1 + s * damp / 2
    eqs = [Eq(v[0].forward, (v[0] * (1 - s * damp / 2) - s * bx * p.dx) / den),
           Eq(v[1].forward, (v[1] * (1 - s * damp / 2) - s * bz * p.dy) / den)]
    eqs += [Eq(v[1][t + 1, x, m - k], v[1][t + 1, x, m + k - 1]) for k in range(1, so // 2 + 1)]
    eqs += [Eq(p.forward, (p * (1 - s * damp / 2) - s * kf * div(v.forward)) / den)]
    eqs += [Eq(p[t + 1, x, m], 0.0)]
    eqs += [Eq(p[t + 1, x, m - k], -p[t + 1, x, m + k]) for k in range(1, so // 2 + 1)]
    src = SparseTimeFunction(name="src", grid=grid, npoint=1, nt=steps + 1,
                             coordinates=np.array([[spec["source"][0] * h, spec["source"][1] * h]]))
    src.data[:, 0] = np.asarray(inject, dtype=np.float32)
    rec = SparseTimeFunction(name="rec", grid=grid, npoint=len(spec["receivers"]), nt=steps + 1,
                             coordinates=np.array([[i * h, j * h] for i, j in spec["receivers"]]))
    op = Operator(eqs + src.inject(field=p.forward, expr=src) + rec.interpolate(expr=p), name="peers_seabed")
    _ = op.cfunction                           # JIT-compile outside the timed loop
    walls, loads = [], []
    for _ in range(repeat):
        for f in (p, v[0], v[1], rec):
            f.data[:] = 0.0
        _, load = monitor.measure(lambda: op.apply(time_m=0, time_M=steps, dt=dt))
        walls.append(load["wall_s"])
        loads.append(load)
    return np.array(rec.data).T.astype(float), walls, loads, rows * cols


def deepwave_solve(spec, inject, monitor, repeat):
    """``deepwave.acoustic`` (variable density, staggered), C-PML left/right/bottom, free top."""
    import deepwave
    import numpy as np
    import torch

    torch.set_num_threads(spec["threads"])
    h, dt, steps, o, lay = spec["h"], spec["dt"], spec["steps"], spec["order"], spec["layer_cells"]
    nx, nz = round(X1 / h), round(Z1 / h)
    zn = np.arange(nz + 1) * h
    rho, kk = medium_nodes(zn)
    vel = np.sqrt(kk / rho)
    v_t = torch.tensor(np.repeat(vel[:, None], nx + 1, axis=1), dtype=torch.float32)
    r_t = torch.tensor(np.repeat(rho[:, None], nx + 1, axis=1), dtype=torch.float32)
    i_s, j_s = spec["source"]
    k_src = kk[j_s]
    # deepwave adds Δt · K · amplitude to the source node: amplitude = I / (Δt K)
    amp = torch.tensor(np.asarray(inject) / (dt * k_src), dtype=torch.float32).reshape(1, 1, -1)
    sloc = torch.tensor([[[j_s, i_s]]], dtype=torch.long)
    rloc = torch.tensor([[[j, i] for i, j in spec["receivers"]]], dtype=torch.long)
    kw = {"accuracy": o, "pml_width": [0, lay, lay, lay], "boundary": ["free", "pml", "pml", "pml"],
              "pml_freq": 75e3, "max_vel": C_MAX, "storage_mode": "none",
              "source_amplitudes_volume_rate": amp, "source_locations_volume_rate": sloc,
              "receiver_locations_p": rloc}

    def run(nt):
        with torch.no_grad():
            return deepwave.acoustic(v_t, r_t, h, dt, nt=nt, **kw)

    first = run(5)                              # set-up and library load, outside the timing
    walls, loads, out = [], [], None
    for _ in range(repeat):
        out, load = monitor.measure(lambda: run(steps + 1))
        walls.append(load["wall_s"])
        loads.append(load)
    info = out.info
    ratio = getattr(info, "step_ratio", 1)
    if ratio != 1:
        raise RuntimeError(f"deepwave sub-stepped (step_ratio {ratio}): the time origin would differ")
    shape = list(first.pressure.shape[-2:]) if hasattr(first, "pressure") else None
    cells = shape[0] * shape[1] if shape else (nz + 1 + lay) * (nx + 1 + 2 * lay)
    rec = out.receiver_amplitudes_p if hasattr(out, "receiver_amplitudes_p") else out.receiver_amplitudes
    return rec[0].numpy().astype(float), walls, loads, cells


def worker(args) -> int:
    """Run one configuration of a peer (``--worker CODE --spec FILE``) and write its traces."""
    import numpy as np

    with open(args.spec) as f:
        spec = json.load(f)
    inject = np.load(spec["inject_file"])
    monitor = LoadMonitor(spec["idle_threshold"], max_wait=spec["max_wait"], enabled=spec["wait"])
    solve = {"numpy": numpy_solve, "devito": devito_solve, "deepwave": deepwave_solve}[args.worker]
    traces, walls, loads, cells = solve(spec, inject, monitor, spec["repeat"])
    np.save(spec["traces_file"], traces)
    versions = {"numpy": np.__version__}
    for mod in ("devito", "torch", "deepwave"):
        if mod in sys.modules:
            versions[mod] = sys.modules[mod].__version__
    print(json.dumps({"walls": walls, "loads": loads, "cells": cells, "versions": versions}))
    return 0


# ------------------------------------------------------------------------------ main side
class Reference:
    """The exact traces at a run's sample times (cached: the wavenumber integral takes seconds)."""

    def __init__(self, scene):
        from warpsonar.studies.accuracy import exact_traces

        self.fn, self.what = exact_traces(scene)
        if self.fn is None:
            raise SystemExit(f"no exact solution for the scene: {self.what}")
        self.cache = {}

    def errors(self, time_s, traces):
        """(max error per receiver, relative L2 per receiver), the study's measure."""
        from warpsonar.studies.accuracy import _errors

        key = (len(time_s), round(float(time_s[1] - time_s[0]), 18))
        if key not in self.cache:
            self.cache[key] = self.fn(time_s)
        return _errors(traces, self.cache[key])


def peer_spec(code, order, n, threads, courant, sponge, pml_cells):
    from warpsonar.studies.exact import cfl_limit, d1_staggered_coefficients

    h = BASE / n
    dt = courant * cfl_limit(order, 2, staggered=True) * h / C_MAX
    steps = math.ceil(DURATION / dt * (1 - 1e-12))
    lay = pml_cells if code == "deepwave" else max(1, round(sponge / h))
    node = lambda xz: (round(xz[0] / h), round(xz[1] / h))
    return {"code": code, "order": order, "n": n, "h": h, "dt": dt, "steps": steps, "threads": threads, "courant": courant,
                "layer_cells": lay, "coefficients": list(d1_staggered_coefficients(order)),
                "source": node(SOURCE), "receivers": [node(r) for r in RECEIVERS]}


def run_peer(python, code, spec, scene, tmp, log):
    """One configuration of a peer in its own python; the traces and the times."""
    import numpy as np

    t = np.arange(spec["steps"] + 1) * spec["dt"]
    s = scene.sources[0].signal(t)
    inject = spec["dt"] ** 2 * np.cumsum(s) / spec["h"] ** 2     # I^{n+1/2}, added to p^{n+1}
    spec = dict(spec, inject_file=os.path.join(tmp, "inject.npy"), traces_file=os.path.join(tmp, "traces.npy"))
    np.save(spec["inject_file"], inject)
    spec_file = os.path.join(tmp, "spec.json")
    with open(spec_file, "w") as f:
        json.dump(spec, f)
    env = dict(os.environ, OMP_NUM_THREADS=str(spec["threads"]), OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1",
               DEVITO_LANGUAGE="openmp", DEVITO_LOGGING="WARNING", PYTHONPATH=str(HERE))
    cmd = [python, str(Path(__file__).resolve()), "--worker", code, "--spec", spec_file]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    log.write(f"+ OMP_NUM_THREADS={spec['threads']} {' '.join(cmd)}\n{json.dumps(spec)}\n{proc.stdout}{proc.stderr}\n")
    log.flush()
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode or not lines:
        print(f"  {code} FAILED ({proc.returncode}):\n{proc.stderr[-1500:]}", flush=True)
        return None
    d = json.loads(lines[-1])
    return t, np.load(spec["traces_file"]), d


def run_warpsonar(scene, order, n, threads, repeat, monitor):
    """The scene on one uniform tile, as ``warpsonar study`` runs a one-tile configuration."""
    from warpsonar.solver.simulation import Simulation

    sc = scene.with_grid(dx=BASE / n, order=order)
    walls, loads, res = [], [], None
    for _ in range(repeat):
        sim = Simulation(sc, device="cpu", threads=threads)
        try:
            res, load = monitor.measure(functools.partial(sim.run, progress=False))
        finally:
            sim.close()
        if not res.summary.complete:
            raise RuntimeError(res.summary.message)
        walls.append(res.summary.wall_seconds)
        loads.append(load)
    s = res.summary
    return res.time, res.receiver_pressure, {"walls": walls, "loads": loads, "cells": s.cells, "steps": s.steps_done,
                                                 "dt": s.dt, "courant": s.courant, "threads_used": s.threads}


def python_versions(python, modules):
    code = (f"import json, importlib\nd = {{}}\nfor m in {modules!r}:\n    try:\n"
            "        d[m] = importlib.import_module(m).__version__\n    except Exception:\n        d[m] = None\n"
            "print(json.dumps(d))")
    try:
        r = subprocess.run([python, "-c", code], capture_output=True, text=True, timeout=300, check=False)
        return json.loads(r.stdout.strip().splitlines()[-1])
    except (OSError, subprocess.TimeoutExpired, ValueError, IndexError):
        return None


def markdown(rows, target):
    head = ["code", "order", "h (mm)", "threads", "cells", "steps", "wall (s)", "Mcells/s", "worst error",
            f"≤ {100 * target:g} %"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        out.append(f"| {r['code']} | {r['order']} | {1e3 * r['h']:.4g} | {r['threads']} | {r['cells']} | {r['steps']} "
                   f"| {r['wall_s']:.3g} | {r['mcells_per_s']:.0f} | {100 * r['max_error']:.3g} % "
                   f"| {'yes' if r['max_error'] <= target else 'no'} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a smoke check: one configuration per code, 1 repeat")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per configuration (median; default 3)")
    ap.add_argument("--threads", default="1,2", help="thread counts where a code has threads (default 1,2)")
    ap.add_argument("--codes", default="warpsonar,numpy,devito,deepwave")
    ap.add_argument("--devito-python", default=os.environ.get("DEVITO_PYTHON"))
    ap.add_argument("--deepwave-python", default=os.environ.get("DEEPWAVE_PYTHON"))
    ap.add_argument("--courant", type=float, default=0.2, help="peers' Δt as a fraction of their limit (0.2)")
    ap.add_argument("--numpy-repeat", type=int, default=1,
                    help="timed runs of the numpy peer (default 1: it is ten times slower than the others)")
    ap.add_argument("--sponge", type=float, default=0.15, help="numpy/Devito sponge thickness, m (0.15)")
    ap.add_argument("--pml-cells", type=int, default=20, help="deepwave's C-PML width, cells (20)")
    ap.add_argument("--target", type=float, default=0.01, help="error that counts (default 0.01)")
    ap.add_argument("--ladder", action="append", default=[], metavar="CODE:ORDER:N,...",
                    help="replace a code's ladder, e.g. numpy:4:8,4:10 (h = 10 mm / N)")
    ap.add_argument("--out", default=str(HERE / "results"))
    ap.add_argument("--idle-threshold", type=float, default=0.15)
    ap.add_argument("--max-wait", type=float, default=300.0)
    ap.add_argument("--no-wait", action="store_true", help="do not wait for an idle machine")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--spec", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        return worker(a)

    sys.path.insert(0, str(ROOT))
    import numpy as np

    import warpsonar
    from warpsonar.scene import load_scene

    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    ladders = {k: list(v) for k, v in (QUICK_LADDERS if a.quick else LADDERS).items()}
    for item in a.ladder:
        code, rest = item.split(":", 1)
        ladders[code] = [tuple(int(v) for v in pair.split(":")) for pair in rest.split(",")]
    repeat = 1 if a.quick else a.repeat
    thread_counts = [1] if a.quick else [int(t) for t in a.threads.split(",")]
    codes = [c for c in a.codes.split(",") if c]
    pythons = {"warpsonar": sys.executable, "numpy": sys.executable, "devito": a.devito_python,
                   "deepwave": a.deepwave_python}
    versions = {"python": platform.python_version(), "numpy": np.__version__, "warpsonar": warpsonar.__version__}
    import warp
    versions["warp"] = warp.__version__
    for code, mods in (("devito", ["devito", "numpy"]), ("deepwave", ["deepwave", "torch", "numpy"])):
        if code in codes:
            v = python_versions(pythons[code], mods) if pythons[code] else None
            if not v or not v.get(code):
                print(f"{code}: no python with {code} given (--{code}-python): left out", flush=True)
                codes.remove(code)
            else:
                versions[code] = {k: val for k, val in v.items()}
    monitor = LoadMonitor(a.idle_threshold, max_wait=a.max_wait, enabled=not a.no_wait)
    reference = Reference(scene)
    machine = {"cpu_model": cpu_model(), "cores": os.cpu_count(), "usable_cores": len(os.sched_getaffinity(0)),
                   "caches": cache_sizes(), "platform": platform.platform(), "node": platform.node(),
                   "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds")}
    print(f"# {machine['cpu_model']}, {machine['usable_cores']} usable cores; {json.dumps(versions)}", flush=True)

    out_dir = Path(a.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows, kept = [], {}
    with tempfile.TemporaryDirectory() as tmp, open(out_dir / "peers_seabed.log", "w") as log:
        for code in codes:
            threads = [1] if code == "numpy" else thread_counts
            for order, n in ladders[code]:
                for th in threads:
                    t0 = time.perf_counter()
                    if code == "warpsonar":
                        t, traces, d = run_warpsonar(scene, order, n, th, repeat, monitor)
                        extra = {"courant": d["courant"], "dt": d["dt"], "steps": d["steps"], "layer": "CPML (warpsonar's)",
                                     "threads_used": d["threads_used"]}
                    else:
                        spec = peer_spec(code, order, n, th, a.courant, a.sponge, a.pml_cells)
                        spec.update(repeat=min(repeat, a.numpy_repeat) if code == "numpy" else repeat, idle_threshold=a.idle_threshold, max_wait=a.max_wait,
                                    wait=not a.no_wait)
                        got = run_peer(pythons[code], code, spec, scene, tmp, log)
                        if got is None:
                            continue
                        t, traces, d = got
                        extra = {"courant": a.courant, "dt": spec["dt"], "steps": spec["steps"],
                                     "layer": ("C-PML" if code == "deepwave" else "sponge") + f" {spec['layer_cells']} cells"}
                    mx, l2 = reference.errors(t, traces)
                    wall = statistics.median(d["walls"])
                    row = dict(code=code, order=order, n=n, h=BASE / n, threads=th, cells=d["cells"],
                               wall_s=wall, walls=d["walls"], mcells_per_s=d["cells"] * extra["steps"] / wall / 1e6,
                               max_error=max(mx), l2_error=max(l2), max_error_per_receiver=list(mx),
                               l2_error_per_receiver=list(l2), loads=d["loads"], **extra)
                    rows.append(row)
                    kept[(code, order, n, th)] = traces
                    print(f"  {code:9s} o{order} h={1e3 * BASE / n:.4g} mm {th} thr: {row['cells']} cells x "
                          f"{row['steps']} steps, {wall:.3g} s ({row['mcells_per_s']:.0f} Mcells/s), worst error "
                          f"{100 * max(mx):.3g} % [{', '.join(f'{100 * e:.3g}' for e in mx)}] "
                          f"({time.perf_counter() - t0:.0f} s in all)", flush=True)

    best = {}
    for r in rows:
        if r["max_error"] <= a.target and (r["code"] not in best or r["wall_s"] < best[r["code"]]["wall_s"]):
            best[r["code"]] = r
    lines = [markdown(rows, a.target), "",
             (f"machine: {machine['cpu_model']}, {machine['usable_cores']} usable cores; median of {repeat} "
              f"(numpy: {min(repeat, a.numpy_repeat)}); peers' courant {a.courant:g} of their own limit; "
              f"reference: {reference.what}"),
             f"fastest configuration within {100 * a.target:g} % of the exact solution, per code:"]
    for code in codes:
        r = best.get(code)
        lines.append(f"  {code}: " + (f"order {r['order']}, h = {1e3 * r['h']:.4g} mm, {r['threads']} thread(s), "
                                      f"{r['wall_s']:.3g} s, {100 * r['max_error']:.3g} %" if r else "none on its ladder"))
    ratios = {}
    if "warpsonar" in best:
        w = best["warpsonar"]["wall_s"]
        for code in codes:
            if code != "warpsonar" and code in best:
                ratios[code] = best[code]["wall_s"] / w
                lines.append(f"  {code} / warpsonar (fastest ≤ {100 * a.target:g} % each): {ratios[code]:.2f}")
    # numpy and Devito run the same scheme: their traces should agree closely
    same = {}
    for (code, order, n, th), tr in kept.items():
        other = kept.get(("devito", order, n, 1))
        if code == "numpy" and other is not None:
            d = float((abs(tr - other).max(axis=1) / abs(other).max(axis=1)).max())
            same[f"order {order}, h = {1e3 * BASE / n:.4g} mm"] = d
            lines.append(f"  numpy against Devito, order {order}, h = {1e3 * BASE / n:.4g} mm: "
                         f"max |difference| / peak {d:.2g}")
    text = "\n".join(lines)
    name = "peers_seabed_quick" if a.quick else "peers_seabed"
    (out_dir / f"{name}.md").write_text(text + "\n")
    (out_dir / f"{name}.json").write_text(json.dumps({
        "machine": machine, "versions": versions, "repeat": repeat, "threads": thread_counts, "target": a.target,
        "courant": a.courant, "sponge_m": a.sponge, "pml_cells": a.pml_cells, "reference": reference.what,
        "command": " ".join([Path(sys.executable).name] + sys.argv), "runs": rows,
        "fastest": {k: {"order": v["order"], "h": v["h"], "threads": v["threads"], "wall_s": v["wall_s"],
                         "max_error": v["max_error"]} for k, v in best.items()},
        "ratios_to_warpsonar": ratios, "numpy_against_devito": same}, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
