"""Many tiles against one: the step time of a stack of N equal tiles beside one tile of the same
domain, side by side in one run.

The scene is water at 1 mm (absorbing left, right and bottom sides, a pressure-release top, a
source and a receiver in it), float32. Its domain is ``--width`` wide and ``--tiles-max`` ×
``--tile-cells`` cells deep; it runs on one tile and on stacks of N tiles of ``tile-cells``
cells each (``--counts``, N dividing the maximum); one tile runs with both operators, the
constant-density one that a one-tile scene of uniform water takes and the variable-density
(flux) one that every tile of a stack takes, and the ratios are to the latter. Tiles of one spacing and order meet at copy
edges (docs/tiles.md): each tile also holds 2·halo − 1 ghost rows per edge, copied from its
neighbour each step (the ``cells`` column counts them); its update skips them and its fluxes
reach only the halo's rows into them. The tiled result is the one tile's, bit for bit
(tests/validation/test_tiles.py). The per-step cost beyond one tile's is those fluxes, the
tiles' own launches (captured in one graph per worker) and the row copies.

Each configuration: ``--steps`` steps after 20, median of ``--repeat``, configurations
interleaved within each repeat; 1 and 2 threads. Prints a markdown table (ms per step, the
cells with the ghost rows, the ratio to one tile at the same threads) and writes it with
``--out PATH`` (``PATH.md`` and ``PATH.json``).

usage:
    python benchmarks/bench_many_tiles.py [--width 0.256] [--tile-cells 64] [--tiles-max 64]
        [--counts 1,8,64] [--orders 4,8] [--threads 1,2] [--steps 200] [--repeat 5] [--out PATH]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import parse_layout  # noqa: E402
from warpsonar.scene import (Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene,  # noqa: E402
                             TimeSpec, Water)
from warpsonar.scene.signals import Ricker  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402

from bench_workers import publish, seconds_per_step  # noqa: E402

H = 1e-3


def scene(width: float, depth: float, order: int) -> Scene:
    return Scene(domain=Domain((0.0, width), (0.0, depth)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
                 sources=(PointSource((0.4 * width, 0.3 * depth), Ricker(75e3), "tx"),),
                 receivers=(Receiver((0.6 * width, 0.7 * depth), "rx"),),
                 grid=GridSpec(dx=H, order=order, courant=0.5), time=TimeSpec(1.0), output=OutputSpec("unused.h5"))


def stack(width: float, depth: float, n: int, order: int):
    step = depth / n
    return parse_layout("".join(f"[[tile]]\nname = 't{k}'\nx = [0.0, {width!r}]\nz = [{k * step!r}, "
                                f"{(k + 1) * step if k < n - 1 else depth!r}]\ndx = {H!r}\norder = {order}\n"
                                for k in range(n)))


def run(sc, lay, threads: int):
    """The run of a layout; ``lay`` "flux" or "pressure": one tile with that operator."""
    if isinstance(lay, str):
        return Simulation(sc, threads=threads, check_interval=0, variable_density=(lay == "flux") or None)
    return Simulation(sc, lay, threads=threads, check_interval=0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--width", type=float, default=0.256)
    ap.add_argument("--tile-cells", type=int, default=64)
    ap.add_argument("--tiles-max", type=int, default=64)
    ap.add_argument("--counts", default="8,64")
    ap.add_argument("--orders", default="4,8")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    depth = a.tiles_max * a.tile_cells * H
    counts = ["pressure", "flux"] + [int(c) for c in a.counts.split(",")]
    threads = [int(t) for t in a.threads.split(",")]
    rows = []
    for order in (int(o) for o in a.orders.split(",")):
        sc = scene(a.width, depth, order)
        lays = {n: n if isinstance(n, str) else stack(a.width, depth, n, order) for n in counts}
        times = {(n, t): [] for n in counts for t in threads}
        cells = {}
        for _ in range(a.repeat):
            for t in threads:
                for n in counts:
                    s, _, cells[n] = seconds_per_step(lambda: run(sc, lays[n], t), a.steps)
                    times[n, t].append(s)
        for t in threads:
            base = statistics.median(times["flux", t])
            for n in counts:
                m = statistics.median(times[n, t])
                rows.append(dict(order=order, threads=t, tiles=n, cells=cells[n], ms=m * 1e3,
                                 ratio=m / base, runs=times[n, t]))
                print(f"order {order}, {t} thread(s), {n} tiles: {m * 1e3:.3f} ms/step, x{m / base:.3f}", flush=True)
    name = lambda n: "1 (constant density)" if n == "pressure" else "1 (flux form)" if n == "flux" else str(n)
    lines = ["| order | threads | tiles | cells (with ghost rows) | ms/step | / one tile, flux form |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['order']} | {r['threads']} | {name(r['tiles'])} | {r['cells']} | {r['ms']:.3f} | {r['ratio']:.3f} |"
              for r in rows]
    publish(lines, f"domain {a.width:g} x {depth:g} m at 1 mm, float32; {a.steps} steps after 20, median of "
            f"{a.repeat}, interleaved", rows, a)


if __name__ == "__main__":
    main()
