"""One CPU thread against two, side by side: where a second worker pays.

A step's launches are shared by a :class:`warpsonar.solver.workers.StepPool` of persistent threads,
each replaying its captured share and meeting the others at native barriers between the
phases of a step (docs/numerics.md). This script times, in one run and interleaved (1, 2, 1,
2, ... threads, so that the machine's drift hits both alike):

* one tile of N x N nodes (a closed box of uniform water, float32), the constant-density
  update and the variable-density (flux) one that every tile of a tiled run uses, per order;
* the shipped tiled layouts of ``examples/scenes/seabed_column.toml`` (``--layouts``).

Each case: ``--steps`` steps after a warm-up, median of ``--repeat``; ms per step and the
ratio one thread / two threads. First, the cost of one meeting of two workers: the native
barrier inside the replayed graphs (a pool of two workers whose step is 100 empty phases)
against Python's ``threading.Barrier``. It prints a markdown table and, with ``--out``, writes the
table (``.md``) and every run (``.json``) next to each other. The crossover it finds is what
:data:`warpsonar.solver.stepper.CELLS_PER_THREAD` is set from.

usage:
    python benchmarks/bench_workers.py [--sizes 60,100,150,200,300,500,800] [--orders 4,8]
        [--steps 400] [--repeat 5] [--layouts tiles/seabed_column_2mm.toml,...] [--out PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import load_layout  # noqa: E402
from warpsonar.scene import (Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene,  # noqa: E402
                             TimeSpec, Water, load_scene)
from warpsonar.scene.signals import Ricker  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402


def box(n: int, order: int) -> Scene:
    h = 1e-3
    L = (n - 1) * h
    return Scene(domain=Domain((0.0, L), (0.0, L)), water=Water(1500.0),
                 boundary=Boundary("pressure-release", "pressure-release", "pressure-release", "pressure-release"),
                 sources=(PointSource((L / 2, L / 2), Ricker(75e3), "tx"),),
                 receivers=(Receiver((0.7 * L, L / 2), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=0.5), time=TimeSpec(1.0), output=OutputSpec("unused.h5"))


def seconds_per_step(make, steps: int) -> tuple[float, int, int]:
    """(s per step, threads used, cells) of ``steps`` steps of a fresh run after a warm-up."""
    sim = make()
    try:
        adv = sim.stepper.advance if isinstance(sim, Simulation) else sim.advance
        used = sim.stepper.threads_used if isinstance(sim, Simulation) else sim.workers
        cells = sim.tile.cells if isinstance(sim, Simulation) else sim.cells
        adv(20)
        t0 = time.perf_counter()
        adv(steps)
        return (time.perf_counter() - t0) / steps, used, cells
    finally:
        sim.close()


def machine() -> str:
    """The machine line of the benchmarks' tables."""
    return f"{platform.node()} ({platform.machine()}), {os.cpu_count()} cores, Python {platform.python_version()}"


def write_results(path, text: str, record: dict):
    """``text`` to PATH.md and ``record`` to PATH.json (folders made as needed)."""
    out = pathlib.Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(text + "\n")
    out.with_suffix(".json").write_text(json.dumps(record, indent=1))


def publish(lines: list[str], setting: str, rows: list, args) -> None:
    """Close a benchmark's table with its setting and the machine, print it, and write it with
    the rows and arguments to ``args.out`` (.md, .json) when given."""
    text = "\n".join([*lines, "", f"{setting}; machine: {machine()}"])
    print(text)
    if args.out:
        write_results(args.out, text, dict(machine=machine(), rows=rows, args=vars(args)))


def barrier_costs(steps: int = 200, phases: int = 101) -> tuple[float, float]:
    """(µs per native barrier, µs per ``threading.Barrier`` wait) for two workers."""
    import threading

    import warp as wp

    from warpsonar.solver.workers import StepPool

    pool = StepPool([[[[] for _ in range(phases)]] * 2 for _ in range(2)], wp.get_device("cpu"))
    try:
        pool.run(0, 10)
        t0 = time.perf_counter()
        pool.run(0, steps)
        native = (time.perf_counter() - t0) / (steps * (phases - 1)) * 1e6
    finally:
        pool.close()
    b, n = threading.Barrier(2), 2000

    def meet():
        for _ in range(n):
            b.wait()

    other = threading.Thread(target=meet)
    t0 = time.perf_counter()
    other.start()
    meet()
    other.join()
    return native, (time.perf_counter() - t0) / n * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="60,100,150,200,300,500,800")
    ap.add_argument("--orders", default="4,8")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--layouts", default="tiles/seabed_column_2mm.toml,tiles/seabed_column_3mm.toml")
    ap.add_argument("--out", help="write PATH.md and PATH.json")
    a = ap.parse_args(argv)
    cases = []
    for order in (int(o) for o in a.orders.split(",") if o):
        for n in (int(s) for s in a.sizes.split(",") if s):
            for density in (False, True):
                sc = box(n, order)
                cases.append((f"{n}x{n} order {order} {'flux' if density else 'pressure'}",
                              lambda t, sc=sc, d=density: Simulation(sc, threads=t, variable_density=d or None,
                                                                     check_interval=0)))
    column = load_scene(ROOT / "examples/scenes/seabed_column.toml")
    for path in (p for p in a.layouts.split(",") if p):
        lay = load_layout(ROOT / path)
        cases.append((f"seabed_column on {pathlib.Path(path).stem}",
                      lambda t, lay=lay: Simulation(column, lay, threads=t, check_interval=0)))
    costs = [barrier_costs() for _ in range(a.repeat)]
    native, python = (statistics.median(c[k] for c in costs) for k in (0, 1))
    print(f"two workers meet in {native:.2f} us at the native barrier, {python:.1f} us at threading.Barrier", flush=True)
    rows, runs = [], []
    for name, make in cases:
        times = {1: [], 2: []}
        used = {}
        cells = 0
        for _ in range(a.repeat):
            for t in (1, 2):
                s, used[t], cells = seconds_per_step(lambda: make(t), a.steps)
                times[t].append(s)
        m1, m2 = statistics.median(times[1]), statistics.median(times[2])
        row = dict(case=name, cells=cells, ms_1=m1 * 1e3, ms_2=m2 * 1e3, ratio=m1 / m2, threads_used=used[2],
                   runs_1=times[1], runs_2=times[2])
        rows.append(row)
        runs.append(row)
        print(f"{name}: {m1 * 1e3:.3f} ms 1 thread, {m2 * 1e3:.3f} ms {used[2]} threads, x{m1 / m2:.2f}", flush=True)
    lines = ["| case | cells | 1 thread (ms/step) | 2 threads (ms/step) | 1 / 2 |", "|---|---|---|---|---|"]
    for r in rows:
        two = f"{r['ms_2']:.3f}" + ("" if r["threads_used"] == 2 else f" ({r['threads_used']} used)")
        lines.append(f"| {r['case']} | {r['cells']} | {r['ms_1']:.3f} | {two} | {r['ratio']:.2f} |")
    lines += ["", f"two workers meet in {native:.2f} µs at the native barrier (kernels/barrier.py), "
              f"{python:.1f} µs at Python's threading.Barrier",
              "", f"machine: {machine()}; {a.steps} steps after 20, median of {a.repeat}, float32, interleaved"]
    text = "\n".join(lines)
    print(text)
    if a.out:
        write_results(a.out, text, dict(machine=machine(), steps=a.steps, repeat=a.repeat, barrier_us=native,
                                         python_barrier_us=python, rows=runs))


if __name__ == "__main__":
    main()
