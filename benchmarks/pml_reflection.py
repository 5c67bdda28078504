"""Reflection of the absorbing layers against their thickness: the table and the figure of
docs/absorbing.md.

usage: python benchmarks/pml_reflection.py [--orders 4] [--ppw 15] [--cells 5,10,20,40]
                                           [--png docs/absorbing_reflection.png] [--json FILE]

Each level comes from warpsonar.studies.absorbing.absorbing_reflection: the run closed by absorbing
sides against a reference run in a domain so large that nothing reaches the receiver from its
sides within the window (gated difference, peak-normalised, in dB).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from warpsonar.studies.absorbing import absorbing_reflection  # noqa: E402

GEOMETRIES = {"normal": "normal incidence", "grazing": "76° from the normal",
              "corner": "surface meets a layer"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--orders", default="4")
    ap.add_argument("--ppw", type=float, default=15.0)
    ap.add_argument("--cells", default="5,10,20,40")
    ap.add_argument("--png", default=str(Path(__file__).resolve().parents[1] / "docs" / "absorbing_reflection.png"))
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    cells = [int(c) for c in a.cells.split(",")]
    orders = [int(o) for o in a.orders.split(",")]
    rows = [absorbing_reflection(g, cells=n, order=o, ppw=a.ppw) for o in orders for g in GEOMETRIES for n in cells]
    print(f"reflection (dB), {a.ppw:g} points per wavelength at the Ricker's peak frequency; "
          f"source and receiver 10 cells from the layers")
    print("| order | geometry | " + " | ".join(f"{n} cells" for n in cells) + " |")
    print("|---|---|" + "---|" * len(cells))
    for o in orders:
        for g, label in GEOMETRIES.items():
            lv = [r.level_db for r in rows if r.order == o and r.geometry == g]
            print(f"| {o} | {label} | " + " | ".join(f"{v:.1f}" for v in lv) + " |")
    if a.json:
        Path(a.json).write_text(json.dumps([r.__dict__ for r in rows], indent=1))
    if a.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        for o in orders:
            for g, label in GEOMETRIES.items():
                lv = [r.level_db for r in rows if r.order == o and r.geometry == g]
                ax.plot(cells, lv, "o-", label=f"order {o}, {label}")
        ax.axhline(-60, color="k", lw=0.6, ls="--")
        ax.axhline(-40, color="k", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xticks(cells, [str(c) for c in cells])
        ax.minorticks_off()
        ax.set_xlabel("layer thickness (cells)")
        ax.set_ylabel("reflection (dB re peak)")
        ax.set_title(f"CPML reflection, {a.ppw:g} PPW")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.savefig(a.png, dpi=120)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
