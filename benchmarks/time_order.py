"""Which time scheme and time step give the best error for the run time on the seabed column.

Runs ``--scene`` (default ``examples/scenes/seabed_column.toml``: a 0.6 m water column over a
flat sandy seabed, exact reference by wavenumber integration) on each ``--layouts`` file at each
``--time-orders`` (2: the leapfrog; 4: with the modified-equation correction,
warpsonar/kernels/correction.py) × ``--courants`` (the time step as a fraction of the stable
limit), or on the ``--runs`` given one by one (``LAYOUT:TIME_ORDER:COURANT``), all on
``--threads`` CPU threads, ``--repeat`` times each (median wall time), side by side in one run.
The exact traces are computed once at 0.1 µs and interpolated (cubic spline; 2e-8 of the peak
at 75 kHz) to each run's times. Prints and writes (``--out PATH``: ``PATH.md``, ``PATH.json``)
the worst error at each receiver, and, at equal error (every receiver within ``--target`` of
the exact solution), the fastest uniform and the fastest tiled configuration, and the fastest
of each family with the leapfrog alone. ``--step-times``: instead, the time of one step of each
layout with each time order (``--steps`` steps, minimum of ``--repeat`` ≥ 3), side by side, and
the correction's share.

usage:
    python benchmarks/time_order.py [--scene SCENE.toml] [--layouts tiles/seabed_column_uniform_1mm.toml ...]
        [--time-orders 2,4] [--courants 0.2,0.35,0.5,0.8] [--runs LAYOUT:4:0.9 ...] [--repeat 1]
        [--threads 1] [--target 0.01] [--out benchmarks/results/time_order]

(about 4 minutes per repeat on a 2-core VM with the defaults; the deep column's runs in
docs/accuracy.md about 8 minutes)
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import statistics
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import load_layout  # noqa: E402
from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.studies.accuracy import exact_traces, trace_spline  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402

from bench_workers import publish  # noqa: E402

LAYOUTS = ("seabed_column_uniform_1mm", "seabed_column_uniform_2mm", "seabed_column_2mm", "seabed_column_3mm")


def exact_spline(scene, dt: float = 1e-7):
    """times → [n_receivers, n_t] exact pressure: the wavenumber integral once on a 0.1 µs grid,
    a cubic spline between its samples (study.trace_spline), 10 µs past the duration: a run's
    last sample lies up to one of its steps beyond it."""
    exact, _ = exact_traces(scene)
    t = np.arange(0.0, scene.time.duration + 1e-5, dt)
    return trace_spline(t, exact(t))


def step_times(a) -> None:
    """ms per step of every layout at every time order, side by side (the scene's courant)."""
    scene = load_scene(a.scene)
    orders = [int(v) for v in a.time_orders.split(",")]
    lines = ["| layout | " + " | ".join(f"time order {to} (ms)" for to in orders) + " | ratio |",
             "|---|" + "---|" * (len(orders) + 1)]
    rows = []
    for path in a.layouts:
        ms = []
        for to in orders:
            sc = dataclasses.replace(scene, grid=dataclasses.replace(scene.grid, time_order=to))
            sim = Simulation(sc, load_layout(path), threads=a.threads)
            advance = sim.advance
            try:
                advance(20)
                best = float("inf")
                for _ in range(max(3, a.repeat)):
                    t0 = time.perf_counter()
                    advance(a.steps)
                    best = min(best, (time.perf_counter() - t0) / a.steps)
            finally:
                sim.close()
            ms.append(1e3 * best)
        name = pathlib.Path(path).stem
        rows.append(dict(layout=name, ms=dict(zip(orders, ms))))
        lines.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in ms) + f" | {ms[-1] / ms[0]:.2f} |")
        print(lines[-1], flush=True)
    publish(lines, f"one step, minimum of {max(3, a.repeat)} x {a.steps} steps, {a.threads} CPU thread"
            f"{'s' if a.threads > 1 else ''}", rows, a)


def run(scene, layout, threads: int, repeat: int):
    """(median wall seconds, steps, receiver traces, tiles) of one configuration."""
    walls = []
    for _ in range(repeat):
        sim = Simulation(scene, layout, threads=threads)
        try:
            res = sim.run(progress=False)
        finally:
            sim.close()
        if not res.summary.complete:
            raise RuntimeError(f"the run blew up: {res.summary.message}")
        walls.append(res.summary.wall_seconds)
    return statistics.median(walls), res.summary.steps_done, res, len(sim.tiles)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=str(ROOT / "examples" / "scenes" / "seabed_column.toml"))
    ap.add_argument("--layouts", nargs="*", default=[str(ROOT / "tiles" / f"{n}.toml") for n in LAYOUTS])
    ap.add_argument("--runs", nargs="*", default=[], metavar="LAYOUT:TIME_ORDER:COURANT",
                    help="runs one by one instead of --layouts x --time-orders x --courants")
    ap.add_argument("--time-orders", default="2,4")
    ap.add_argument("--courants", default="0.2,0.35,0.5,0.8")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--target", type=float, default=0.01)
    ap.add_argument("--step-times", action="store_true", help="time a step of each layout at each time order")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    if a.step_times:
        return step_times(a)
    scene = load_scene(a.scene)
    exact = exact_spline(scene)
    names = [r.name for r in scene.receivers]
    runs = [(p, int(to), float(c)) for p, to, c in (r.rsplit(":", 2) for r in a.runs)] or [
        (p, to, c) for p in a.layouts for to in (int(v) for v in a.time_orders.split(","))
        for c in (float(v) for v in a.courants.split(","))]
    lines = ["| layout | time order | courant | steps | wall (s) | " + " | ".join(f"`{n}`" for n in names)
             + " | worst |", "|---|---|---|---|---|" + "---|" * (len(names) + 1)]
    rows = []
    for path, to, courant in runs:
        layout = load_layout(path)
        if courant > 0.9 and len(layout.tiles) > 1:
            continue                                       # a layout of several tiles takes courant ≤ 0.9
        grid = dataclasses.replace(scene.grid, time_order=to, courant=courant)
        wall, steps, res, tiles = run(dataclasses.replace(scene, grid=grid), layout, a.threads, a.repeat)
        ref = exact(res.time)
        err = [float(np.abs(p - q).max() / np.abs(q).max()) for p, q in zip(res.receiver_pressure, ref)]
        name = pathlib.Path(path).stem
        rows.append(dict(layout=name, tiles=tiles, time_order=to, courant=courant, steps=steps, wall=wall,
                         errors=dict(zip(names, err)), worst=max(err)))
        lines.append(f"| {name} | {to} | {courant:g} | {steps} | {wall:.2f} | "
                     + " | ".join(f"{100 * e:.3f} %" for e in err) + f" | {100 * max(err):.3f} % |")
        print(lines[-1], flush=True)
    lines += ["", f"equal error: every receiver within {100 * a.target:g} % of the exact solution"]
    best = {}
    for r in rows:
        if r["worst"] > a.target:
            continue
        for key in (("uniform" if r["tiles"] == 1 else "tiled", "any"),
                    ("uniform" if r["tiles"] == 1 else "tiled", "leapfrog") if r["time_order"] == 2 else None):
            if key is not None and (key not in best or r["wall"] < best[key]["wall"]):
                best[key] = r
    for key in (("uniform", "leapfrog"), ("uniform", "any"), ("tiled", "leapfrog"), ("tiled", "any")):
        r = best.get(key)
        what = f"fastest {key[0]}" + (" with the leapfrog" if key[1] == "leapfrog" else "")
        lines.append(f"  {what}: " + (f"{r['layout']}, time order {r['time_order']}, courant {r['courant']:g}, "
                                       f"{r['wall']:.2f} s, {100 * r['worst']:.3f} %" if r else "none"))
    base = best.get(("uniform", "leapfrog"))
    for key in (("uniform", "any"), ("tiled", "leapfrog"), ("tiled", "any")):
        if base and best.get(key):
            lines.append(f"  {key[0]} ({'leapfrog' if key[1] == 'leapfrog' else 'any time order'}) against the "
                         f"uniform leapfrog: {base['wall'] / best[key]['wall']:.2f}x")
    if best.get(("uniform", "any")) and best.get(("tiled", "any")):
        lines.append(f"  tiled against uniform, each at its best: "
                     f"{best[('uniform', 'any')]['wall'] / best[('tiled', 'any')]['wall']:.2f}x")
    publish(lines, f"{pathlib.Path(a.scene).relative_to(ROOT) if pathlib.Path(a.scene).is_relative_to(ROOT) else a.scene}, "
            f"{scene.grid.dtype}, {a.threads} CPU thread"
            f"{'s' if a.threads > 1 else ''}, median of {a.repeat}", rows, a)


if __name__ == "__main__":
    main()
