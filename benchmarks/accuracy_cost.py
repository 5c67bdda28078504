"""Error against run time on the seabed-column scene: the figures of docs/accuracy.md.

Runs ``warpsonar study`` (warpsonar/studies/accuracy.py) on ``examples/scenes/seabed_column.toml`` — a
0.6 m water column over a flat sandy seabed, exact reference by wavenumber integration — for
the shipped layouts ``tiles/seabed_column_*.toml`` (uniform tiles at 1, 1.5 and 2 mm; a
coarse order-8 water tile at 2 or 3 mm over a 1 mm order-4 band), every configuration on
``--threads`` CPU worker threads (default one) and ``--repeat`` times (median wall time), side
by side in one run. Writes the
table (markdown), the log–log plot with the Pareto front, and the comparison at equal error:
the fastest uniform and the fastest tiled configuration whose worst receiver is within
``--target`` of the exact solution, and their run-time ratio.

usage: python benchmarks/accuracy_cost.py [--repeat 3] [--target 0.01] [--threads 1] [--out DIR]
                                          [--name accuracy_cost] [--layouts tiles/seabed_column_*.toml]

(about 2 minutes per repeat on a 2-core VM; the figures in docs/accuracy.md were made with
``--repeat 3``)
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.studies.accuracy import configurations_from_files, run_study  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--target", type=float, default=0.01,
                    help="max |error| / peak that counts as equal error (default 1 %%)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--name", default="accuracy_cost", help="the result files' name: NAME.md, NAME.json")
    ap.add_argument("--png", default=str(ROOT / "docs" / "accuracy_cost.png"))
    ap.add_argument("--threads", type=int, default=1, help="CPU worker threads of every configuration")
    ap.add_argument("--layouts", nargs="*", default=sorted(str(p) for p in (ROOT / "tiles").glob("seabed_column_*.toml")))
    a = ap.parse_args(argv)
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    study = run_study(scene, configurations_from_files(a.layouts), reference="exact", repeat=a.repeat, threads=a.threads)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    study.plot(a.png)
    table = study.markdown()
    best = {}
    for r in study.results:
        kind = "tiled" if r.tiles > 1 else "uniform"
        if r.error <= a.target and (kind not in best or r.wall_seconds < best[kind].wall_seconds):
            best[kind] = r
    lines = [table, "", f"machine: {platform.node()} ({platform.processor() or platform.machine()}), "
             f"{a.threads} CPU thread{'s' if a.threads > 1 else ''}, median of {a.repeat}", f"equal error: worst receiver within {100 * a.target:g} % of the exact solution"]
    for kind in ("uniform", "tiled"):
        r = best.get(kind)
        lines.append(f"  fastest {kind}: " + (f"{r.name}, {r.wall_seconds:.3g} s, {100 * r.error:.3g} %" if r else "none"))
    if len(best) == 2:
        lines.append(f"  run-time ratio uniform / tiled at equal error: "
                     f"{best['uniform'].wall_seconds / best['tiled'].wall_seconds:.2f}")
    text = "\n".join(lines)
    (out / f"{a.name}.md").write_text(text + "\n")
    (out / f"{a.name}.json").write_text(json.dumps(study.rows(), indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
