"""The folded variable-density update against the two passes, side by side in one run.

Where the buoyancy b is constant along a row's reach, the update D⁻(b D⁺ p) is computed in one
pass with the folded stencil γ = β ∗ β (kernels/density/interior.py) instead of fluxes stored on the
faces and their divergence; the operator is the same to round-off (tests/kernels). This
script times a step of the seabed-column scene (``examples/scenes/seabed_column.toml``: a
0.6 m water column over a sandy seabed, absorbing sides and bottom) on each shipped layout
``tiles/seabed_column_*.toml``, folded and not, on 1 and 2 threads: ``--steps`` steps after
20, median of ``--repeat``, the two variants interleaved within each repeat. Prints a markdown
table (ms per step, the ratio two passes / folded, the share of rows folded) and writes it
with ``--out PATH`` (``PATH.md`` and ``PATH.json``).

usage:
    python benchmarks/bench_fold.py [--steps 200] [--repeat 3] [--threads 1,2] [--out PATH]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import load_layout, resolve_layout  # noqa: E402
from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402

from bench_workers import publish, seconds_per_step  # noqa: E402


def make(scene, tiles, threads: int, fold: bool):
    if len(tiles) == 1:
        return Simulation(scene, tile=tiles[0], threads=threads, check_interval=0, fold=fold)
    return Simulation(scene, tiles, threads=threads, check_interval=0, fold=fold)


def folded_share(sim) -> float:
    """Folded node rows over the unknowns' rows, all tiles."""
    steppers = [sim.stepper] if isinstance(sim, Simulation) else sim.steppers
    folded = sum(int(st._fold.rows.sum()) for st in steppers if st._fold is not None)
    return folded / sum(st.rows[1] - st.rows[0] for st in steppers)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--layouts", nargs="*",
                    default=sorted(str(p) for p in (ROOT / "tiles").glob("seabed_column_*.toml")))
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    threads = [int(t) for t in a.threads.split(",")]
    layouts = {pathlib.Path(p).stem: tuple(resolve_layout(load_layout(p), scene)) for p in a.layouts}
    times = {(n, t, f): [] for n in layouts for t in threads for f in (False, True)}
    share = {}
    for _ in range(a.repeat):
        for n, tiles in layouts.items():
            for t in threads:
                for f in (False, True):
                    s, _, _ = seconds_per_step(lambda: make(scene, tiles, t, f), a.steps)
                    times[n, t, f].append(s)
    for n, tiles in layouts.items():
        sim = make(scene, tiles, 1, True)
        share[n] = folded_share(sim)
        sim.close()
    rows = []
    for n in layouts:
        for t in threads:
            two, fold = statistics.median(times[n, t, False]), statistics.median(times[n, t, True])
            rows.append(dict(layout=n, threads=t, two_passes_ms=two * 1e3, folded_ms=fold * 1e3, ratio=two / fold,
                             folded_rows=share[n], runs=dict(two=times[n, t, False], folded=times[n, t, True])))
            print(f"{n}, {t} thread(s): {two * 1e3:.3f} / {fold * 1e3:.3f} ms per step, x{two / fold:.2f}", flush=True)
    lines = ["| layout | threads | rows folded | two passes, ms/step | folded, ms/step | two passes / folded |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['layout']} | {r['threads']} | {100 * r['folded_rows']:.0f} % | {r['two_passes_ms']:.3f} | "
              f"{r['folded_ms']:.3f} | {r['ratio']:.2f} |" for r in rows]
    publish(lines, f"examples/scenes/seabed_column.toml, float32; {a.steps} steps after 20, median of {a.repeat}, "
            "interleaved", rows, a)


if __name__ == "__main__":
    main()
