"""The echo of a circular cylinder against the exact modal series: how well today's embedding
of objects in the grid reproduces a scattered field.

A cylinder of radius a = 10 mm (k0 a = 2.5 at the pulse's centre frequency f0 = 59.7 kHz) in
water (1500 m/s, 1000 kg/m³); a point (line) source 5a from its centre; receivers 3a from the
centre at 0°, 45°, 90°, 135° and 180° from the forward direction (180°: backscatter, between the
cylinder and the source). The pulse is a 4-cycle tone burst at f0. Absorbing layers close a
domain that reaches half a wavelength (at f0) past the source, the receivers and the cylinder;
every run has the same layers (R0 = 1e-6 at the fluid's 1700 m/s, scaled so that the damping
d0 ∝ c_max ln R0 is the same where the water is the fastest medium). Order 4, time order 4,
courant 0.5, float64, quintic interpolation of the source and receivers, one tile.

For each points per wavelength at f0 (``--ppw``) and each offset of the centre from a node
(``--offsets``, in cells, the same along x and z), the scene is run without the object, then with
a rigid, a pressure-release and a fluid (1700 m/s, 1800 kg/m³) cylinder, and the fluid once more
with ``averaging = "staircase"`` (each point takes the material at its own position instead of
its cell's average), every run on the same grid with the same time step (that of the fluid run,
the fastest medium). The scattered field is
the run with the object minus the run without it; the exact one is
``warpsonar.studies.exact.cylinder_2d`` from the injected source samples. The run without the
object is first checked against ``warpsonar.studies.exact.free_field_2d``. Reported, over the
whole record:

* incident error: max over the receivers of max |p − p_exact| / max |p_exact|, no object;
* backscatter error: max |p_sc − p_sc,exact| / max |p_sc,exact| at 180°;
* echo level at 180°: 20 log10 of the peak |p_sc| over the exact one, and 10 log10 of the
  energy Σ p_sc² over the exact one (dB);
* arrival shift at 180°: the delay of p_sc behind the exact one that maximises their
  cross-correlation, in time steps (positive: late);
* worst error: the largest of the five receivers' waveform errors.

usage:
    python benchmarks/cylinder_echo.py [--ppw 10,15,20,30,60,120] [--offsets 0,0.37] [--quick]
        [--threads N] [--out FILE.md]

``--quick`` runs 10 PPW with the centre on a node only (a few seconds after the kernels
compile, for CI). ``--out`` writes the table (FILE.md) and every figure (FILE.json).
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from warpsonar.scene import (AbsorbingLayer, Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec,  # noqa: E402
                             PointSource, Receiver, Scene, TimeSpec, Water)
from warpsonar.scene.signals import ToneBurst  # noqa: E402
from warpsonar.studies import exact  # noqa: E402

C, RHO = 1500.0, 1000.0
A = 0.01                               # cylinder radius (m)
KA = 2.5                               # k0 a at the centre frequency
F0 = KA * C / (2 * math.pi * A)
LAMBDA0 = C / F0
SOURCE_DISTANCE = 5 * A
RECEIVER_DISTANCE = 3 * A
ANGLES = (0.0, 45.0, 90.0, 135.0, 180.0)   # from the forward direction; 180 = backscatter
CYCLES = 4
FLUID = Fluid(1700.0, 1800.0)
# (label, material, [grid] averaging): a fluid is averaged over each point's cell by default,
# and staircased (each point takes the material at its own position) for comparison
MATERIALS = (("rigid", "rigid", None), ("pressure-release", "pressure-release", None),
             ("fluid", FLUID, None), ("fluid, staircase", FLUID, "staircase"))
ORDER, TIME_ORDER, COURANT = 4, 4, 0.5
MARGIN = 0.5 * LAMBDA0                 # water between the outermost points and the layers
REFLECTION = 1e-6                      # the layers' R0 in a scene whose fastest medium is the fluid


def signal() -> ToneBurst:
    return ToneBurst(F0, cycles=CYCLES)


def duration() -> float:
    """The pulse, the longest path to a receiver around the cylinder and one creeping circuit."""
    s = signal()
    return s.t_off + 10 * s.rise_time + (SOURCE_DISTANCE + RECEIVER_DISTANCE + 2 * math.pi * A) / C + 3 / F0


def scene(ppw: float, offset: float, material=None) -> Scene:
    """The scene at ``ppw`` points per wavelength at f0, the centre ``offset`` cells off the node
    (0, 0) along x and z; no object when ``material`` is None."""
    h = LAMBDA0 / ppw
    xc = zc = offset * h
    x0 = -math.ceil((SOURCE_DISTANCE + MARGIN) / h) * h
    x1 = math.ceil((RECEIVER_DISTANCE + MARGIN) / h + 1) * h
    z0 = -math.ceil((A + MARGIN) / h) * h
    z1 = math.ceil((RECEIVER_DISTANCE + MARGIN) / h + 1) * h
    receivers = tuple(Receiver((xc + RECEIVER_DISTANCE * math.cos(math.radians(phi)),
                                zc + RECEIVER_DISTANCE * math.sin(math.radians(phi))), f"rx{phi:g}")
                      for phi in ANGLES)
    objects = () if material is None else (Circle((xc, zc), A, material, "cylinder"),)
    # the layers' damping d0 grows with c_max ln R0: the same layers in every run
    c_max = max(C, material.sound_speed if isinstance(material, Fluid) else C)
    layer = AbsorbingLayer(reflection=REFLECTION ** (FLUID.sound_speed / c_max))
    return Scene(domain=Domain((x0, x1), (z0, z1)), water=Water(C, RHO),
                 boundary=Boundary("absorbing", "absorbing", "absorbing", "absorbing", layer),
                 sources=(PointSource((xc - SOURCE_DISTANCE, zc), signal(), "tx"),), receivers=receivers,
                 grid=GridSpec(dx=h, order=ORDER, courant=COURANT, dtype="float64", interpolation="quintic",
                               time_order=TIME_ORDER),
                 time=TimeSpec(duration()), output=OutputSpec("unused.h5"), objects=objects)


def run(sc: Scene, threads, time_step=None, averaging=None):
    from warpsonar.solver.simulation import Simulation

    sim = Simulation(sc, threads=threads, time_step=time_step, variable_density=True, averaging=averaging)
    try:
        t0 = time.perf_counter()
        res = sim.run(progress=False)
        wall = time.perf_counter() - t0
    finally:
        sim.close()
    if not res.summary.complete:
        raise RuntimeError(f"the run ended {res.summary.status}: {res.summary.message}")
    return res, wall, sim.dt


def lag(p: np.ndarray, q: np.ndarray) -> float:
    """The delay of ``p`` behind ``q`` (samples) that maximises their cross-correlation, refined
    by a parabola through the peak."""
    xc = np.correlate(p, q, mode="full")
    i = int(np.argmax(xc))
    shift = 0.0
    if 0 < i < xc.size - 1:
        y0, y1, y2 = xc[i - 1], xc[i], xc[i + 1]
        shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    return i + shift - (q.size - 1)


def measure(ppw: float, offset: float, threads=None) -> list[dict]:
    """One row per material at ``ppw`` and ``offset`` (see the module's docstring)."""
    from warpsonar.solver.simulation import Simulation

    planned = Simulation(scene(ppw, offset, FLUID), variable_density=True, allocate=False)
    dt = planned.dt                    # the time step of the fastest medium, for every run
    planned.close()
    ref, ref_wall, _ = run(scene(ppw, offset), threads, time_step=dt)
    runs = {}
    for name, material, averaging in MATERIALS:
        r, w, _ = run(scene(ppw, offset, material), threads, time_step=dt, averaging=averaging)
        runs[name] = (r, w)
    t, s = ref.time, ref.source_signal[0]
    sig = signal()
    src = ref.source_positions[0]
    incident = []
    for (x, z), p in zip(ref.receiver_positions, ref.receiver_pressure):
        ex = exact.free_field_2d(sig, math.hypot(x - src[0], z - src[1]), t, C)
        incident.append(float(np.max(np.abs(p - ex)) / np.max(np.abs(ex))))
    theta = np.radians(ANGLES)
    back = ANGLES.index(180.0)
    rows = []
    for name, material, _ in MATERIALS:
        res, wall = runs[name]
        assert res.time.size == t.size and np.allclose(res.time, t)
        num = res.receiver_pressure - ref.receiver_pressure
        ex = exact.cylinder_2d(s, dt, RECEIVER_DISTANCE, theta, SOURCE_DISTANCE, A, C, RHO, material)
        errors = [float(np.max(np.abs(n - e)) / np.max(np.abs(e))) for n, e in zip(num, ex)]
        nb, eb = num[back], ex[back]
        rows.append(dict(
            material=name, ppw=ppw, offset=offset, dx=float(res.tile.dx), steps=int(t.size - 1),
            cells=int(res.summary.cells), dt=float(dt), incident_error=max(incident),
            backscatter_error=errors[back],
            peak_db=float(20 * np.log10(np.max(np.abs(nb)) / np.max(np.abs(eb)))),
            energy_db=float(10 * np.log10(np.sum(nb ** 2) / np.sum(eb ** 2))),
            arrival_shift=lag(nb, eb), worst_error=max(errors),
            errors=dict(zip((f"{a:g}" for a in ANGLES), errors)), wall=wall + ref_wall / len(MATERIALS),
            peak_exact=float(np.max(np.abs(eb))), peak_incident=float(np.max(np.abs(ref.receiver_pressure[back])))))
    return rows


HEADER = ["| material | PPW at f0 | centre | dx (mm) | steps | incident error | backscatter error | "
          "echo peak (dB) | echo energy (dB) | arrival shift (steps) | worst error, 0–180° |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]


def table_row(r: dict) -> str:
    centre = "on a node" if r["offset"] == 0 else f"{r['offset']:g} dx off"
    return (f"| {r['material']} | {r['ppw']:g} | {centre} | {1e3 * r['dx']:.3f} | {r['steps']} | "
            f"{100 * r['incident_error']:.2f} % | {100 * r['backscatter_error']:.2f} % | {r['peak_db']:+.2f} | "
            f"{r['energy_db']:+.2f} | {r['arrival_shift']:+.2f} | {100 * r['worst_error']:.2f} % |")


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ppw", default="10,15,20,30,60,120", help="points per wavelength at f0, comma-separated")
    ap.add_argument("--offsets", default="0,0.37", help="offsets of the centre from a node (cells)")
    ap.add_argument("--quick", action="store_true", help="10 PPW, the centre on a node only")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--out", help="write the table to this .md file (and the figures to .json)")
    a = ap.parse_args(argv)
    ppws = [10.0] if a.quick else [float(v) for v in a.ppw.split(",")]
    offsets = [0.0] if a.quick else [float(v) for v in a.offsets.split(",")]
    command = "python benchmarks/cylinder_echo.py " + " ".join(sys.argv[1:] if argv is None else argv)
    rows = []
    for ppw in ppws:
        for offset in offsets:
            for r in measure(ppw, offset, a.threads):
                rows.append(r)
                print(table_row(r), flush=True)
    from bench_workers import publish

    setting = (f"circular cylinder a = {1e3 * A:g} mm, k0 a = {KA:g} at f0 = {F0 / 1e3:.2f} kHz ({CYCLES}-cycle "
               f"tone burst); source 5a, receivers 3a from the centre; water {C:g} m/s, {RHO:g} kg/m³; order "
               f"{ORDER}, time order {TIME_ORDER}, courant {COURANT:g} (of the fluid run), float64, quintic "
               f"interpolation, absorbing sides; object run minus no-object run against "
               f"exact.cylinder_2d")
    publish([f"`{command.strip()}`", "", *HEADER, *(table_row(r) for r in rows)], setting, rows, a)
    return rows


if __name__ == "__main__":
    main()
