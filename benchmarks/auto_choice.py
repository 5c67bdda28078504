"""Whether ``choose_layout`` picks the faster of an automatic layout's tiles and the uniform tile
it compares them with: both run, step times measured, against the predicted costs.

For each configuration (the shipped scenes with a seabed, and the tiled-seabed scene at other
widths and depths: its seabed 3 cm above the bottom), ``choose_layout`` predicts the tiles'
and the uniform tile's ``Prediction.work``; both are then built as ``Simulation`` and stepped
``--steps`` at a time, interleaved, ``--repeat`` times (the minimum per step is kept). The
table gives the measured and the predicted ratio of the tiles' cost to the uniform tile's, the
coupling factor the measurement implies (the measured ratio over the predicted one without
``COUPLED_NODE_COST``) and whether the choice ran the faster one. Prints a markdown table and
writes it with ``--out PATH`` (``PATH.md``, ``PATH.json``).

usage:
    python benchmarks/auto_choice.py [--threads 1] [--steps 60] [--repeat 5] [--out PATH]
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.automatic import COUPLED_NODE_COST, choose_layout  # noqa: E402
from warpsonar.scene import Domain, load_scene  # noqa: E402
from warpsonar.scene.seabed import FlatSeabed  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402

from bench_workers import publish  # noqa: E402

SCENES = ("tiled_seabed", "seabed_target", "seabed_column", "sidescan_seabed", "fractal_seabed")
#: (width, depth) of the tiled-seabed scene's variants (m).
SIZES = ((0.3, 0.2), (0.3, 0.6), (1.2, 0.6), (0.6, 1.2))


def sized(base, width: float, depth: float):
    """The tiled-seabed scene over [0, width] x [0, depth] m, its seabed 3 cm above the bottom,
    the source and receivers moved to the middle of the width, 5 and 10 cm deep."""
    return dataclasses.replace(
        base, domain=Domain((0.0, width), (0.0, depth)),
        seabed=dataclasses.replace(base.seabed, shape=FlatSeabed(depth - 0.03)),
        sources=tuple(dataclasses.replace(s, position=(width / 2, 0.05)) for s in base.sources),
        receivers=tuple(dataclasses.replace(r, position=(width / 2 + 0.01 * k, 0.1))
                        for k, r in enumerate(base.receivers)))


def configurations():
    for name in SCENES:
        yield name, load_scene(ROOT / "examples" / "scenes" / f"{name}.toml")
    base = load_scene(ROOT / "examples" / "scenes" / "tiled_seabed.toml")
    for w, d in SIZES:
        yield f"tiled_seabed {w:g} x {d:g} m", sized(base, w, d)


def step_times(sims: dict, steps: int, repeat: int) -> dict:
    """{name: the least seconds per step over ``repeat`` rounds of ``steps``, interleaved}."""
    best = {k: float("inf") for k in sims}
    for s in sims.values():
        s.advance(20)
    for _ in range(repeat):
        for k, s in sims.items():
            t0 = time.perf_counter()
            s.advance(steps)
            best[k] = min(best[k], (time.perf_counter() - t0) / steps)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", help="write PATH.md and PATH.json")
    args = ap.parse_args(argv)
    lines = ["| configuration | tiles | cells | ms/step | uniform tile | cells | ms/step | measured tiles / uniform "
             "| predicted | coupling factor measured | runs | the faster? |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for name, scene in configurations():
        ch = choose_layout(scene)
        if ch.uniform is None:
            continue
        sims = {"tiles": Simulation(scene, ch.tiled, threads=args.threads),
                "uniform": Simulation(scene, ch.uniform, threads=args.threads)}
        try:
            t = step_times(sims, args.steps, args.repeat)
        finally:
            for s in sims.values():
                s.close()
        tc, uc = ch.tiled_cost, ch.uniform_cost
        measured = t["tiles"] * tc.steps / (t["uniform"] * uc.steps)
        predicted = tc.work / uc.work
        u = ch.uniform.tiles[0]
        runs = "tiles" if ch.tiles_pay else "uniform"
        right = (measured < 1) == ch.tiles_pay
        row = dict(configuration=name, tiles=tc.describe(), tile_cells=tc.cells, tile_ms=1e3 * t["tiles"],
                   uniform=f"{max(u.spacings) * 1e3:.3g} mm, order {u.order}", uniform_cells=uc.cells,
                   uniform_ms=1e3 * t["uniform"], measured=measured, predicted=predicted,
                   factor=measured / (predicted / COUPLED_NODE_COST), runs=runs, right=right)
        rows.append(row)
        lines.append(f"| {name} | {row['tiles']} | {tc.cells} | {row['tile_ms']:.3f} | {row['uniform']} | {uc.cells} | "
                     f"{row['uniform_ms']:.3f} | {measured:.2f} | {predicted:.2f} | {row['factor']:.2f} | {runs} | "
                     f"{'yes' if right else 'no'} |")
        print(lines[-1], flush=True)
    publish(lines, f"{args.threads} worker{'s' if args.threads > 1 else ''}, float32, {args.steps} steps after 20, "
                   f"minimum of {args.repeat}, interleaved; COUPLED_NODE_COST = {COUPLED_NODE_COST:g}", rows, args)


if __name__ == "__main__":
    main()
