"""The 1-D gated reflection of the interface at 10 / 15 / 20 coarse points per wavelength, the
band's interpolation across the edge one-sided (``below = 0``, the first design) against
centred (``below = 2``, the solver's ``interface.BELOW``): the table of docs/tiles.md, "The
band's interpolation".

Each case is the numpy model's 1-D coupled line (``benchmarks/interface_model.py``:
``Blend1D``, ``reflection_1d``): an 8-cycle tone burst from the coarse side towards the edge,
gated against a uniform fine line. About a minute per case on a 2-core VM.

usage:
    python benchmarks/band_reflection_1d.py [--cases 2:8:4,3:4:4,4:4:2,3:6:8] [--out PATH]
"""

from __future__ import annotations

import argparse
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import interface_model as P  # noqa: E402

from bench_workers import publish  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="2:8:4,3:4:4,4:4:2,3:6:8", help="ratio:coarse order:fine order, comma-separated")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    lines = ["| ratio | coarse order | fine order | band | 10 PPW (dB) | 15 PPW | 20 PPW |", "|---|---|---|---|---|---|---|"]
    rows, cache = [], {}
    for case in a.cases.split(","):
        r, oc, of = (int(v) for v in case.split(":"))
        for below in (0, 2):
            make = lambda H, r_, Lc, Lf, below=below: P.Blend1D(H, r_, oc, of, Lc, Lf, below=below)
            db = [P.reflection_1d(make, ppw, r, of, cache) for ppw in (10, 15, 20)]
            rows.append(dict(ratio=r, coarse_order=oc, fine_order=of, below=below, db=db))
            lines.append(f"| {r} | {oc} | {of} | {'centred' if below else 'one-sided'} | "
                         + " | ".join(f"{v:.1f}" for v in db) + " |")
    publish(lines, "1-D, float64, an 8-cycle tone burst gated against a uniform fine line", rows, a)


if __name__ == "__main__":
    main()
