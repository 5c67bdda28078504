"""Where a tiled step's time goes: the interface's fills and scatters and each tile's own
update, timed part by part, and what local time stepping could save at most.

For each layout (default: the seabed column's ``tiles/seabed_column_2mm.toml`` and
``_3mm.toml`` on ``examples/scenes/seabed_column.toml``) on one worker, the recorded launches
of one step are replayed group by group (``--steps`` times each, the minimum of ``--repeat``):
the fills (band ← neighbours), every tile's step, the scatters. Local time stepping would let
a tile take its own stable step instead of the smallest one; the script gives, per tile, the
fraction of the steps it would then take (the smallest bound over its own) and the run time
that would remain if only that tile's share shrank so, an upper bound of the saving (the
interface's extra work in time is not counted). Prints a markdown table and writes it with
``--out PATH`` (``PATH.md``, ``PATH.json``). The replay uses the simulation's prepared
launches (``CoupledTiles._fills``, ``_scatters``, ``TileStepper._sequence``), one by one,
not the captured graph: the parts' sum is a little above a graph-replayed step.

usage:
    python benchmarks/bench_tiled_parts.py [--layouts tiles/seabed_column_2mm.toml ...]
        [--steps 50] [--repeat 5] [--out PATH]
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import load_layout  # noqa: E402
from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402
from warpsonar.coupling.tiled import weighted_media  # noqa: E402

from bench_workers import publish  # noqa: E402


def parts(ts, steps: int, repeat: int) -> dict:
    """{part: seconds per step} of one worker's launches, the minimum over ``repeat``."""
    groups = {"interface fills": list(ts._coupled._fills[0]), "interface scatters": list(ts._coupled._scatters[0])}
    for st in ts.steppers:
        groups[st.tile.name] = st._sequence(0)
    best = {k: float("inf") for k in groups}
    for _ in range(repeat):
        for k, seq in groups.items():
            t0 = time.perf_counter()
            for _ in range(steps):
                for launch in seq:
                    launch.launch()
            best[k] = min(best[k], (time.perf_counter() - t0) / steps)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--layouts", nargs="*", default=[str(ROOT / "tiles" / f"seabed_column_{h}.toml")
                                                     for h in ("2mm", "3mm")])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    lines = ["| layout | part | nodes | order | ms/step | share | own step / Δt | run left if this part alone stepped at its own Δt |",
             "|---|---|---|---|---|---|---|---|"]
    rows = []
    for path in a.layouts:
        name = pathlib.Path(path).stem
        ts = Simulation(scene, load_layout(path), threads=1, check_interval=0)
        _, limits = weighted_media(scene, ts.coupling)
        t = parts(ts, a.steps, a.repeat)
        total = sum(t.values())
        for k, v in t.items():
            tile = next((st.tile for st in ts.steppers if st.tile.name == k), None)
            if tile is None:
                lines.append(f"| {name} | {k} | | | {v * 1e3:.3f} | {100 * v / total:.0f} % | | |")
                rows.append(dict(layout=name, part=k, ms=v * 1e3, share=v / total))
                continue
            idx = [st.tile.name for st in ts.steppers].index(k)
            frac = min(limits) / limits[idx]                 # its steps at its own limit, over the run's
            left = 1 - v / total * (1 - frac)
            lines.append(f"| {name} | tile '{k}' | {tile.cells} | {tile.order} | {v * 1e3:.3f} | "
                         f"{100 * v / total:.0f} % | {frac:.2f} | {100 * left:.0f} % |")
            rows.append(dict(layout=name, part=k, nodes=tile.cells, order=tile.order, ms=v * 1e3, share=v / total,
                             own_step_fraction=frac, run_left=left))
        ts.close()
    publish(lines, f"one worker, float32, {a.steps} steps per part, minimum of {a.repeat}", rows, a)


if __name__ == "__main__":
    main()
