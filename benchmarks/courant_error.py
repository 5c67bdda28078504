"""The seabed column's error against the exact solution as the time step shrinks: how much of
a uniform tile's error is the leapfrog's (second order in time) and what floor is left.

Runs ``examples/scenes/seabed_column.toml`` on its own single tile (1 mm) in float64 at each
``--orders`` × ``--courants`` (a fraction of the stable limit) and prints the worst error
(max |p − p_exact| / peak) at each receiver against the wavenumber-integration solution, as
``warpsonar study`` measures it. Writes the table with ``--out PATH`` (``PATH.md``,
``PATH.json``). Each run takes 10–40 s on a 2-core VM.

usage:
    python benchmarks/courant_error.py [--orders 4,8] [--courants 0.2,0.1,0.05] [--threads 2] [--out PATH]
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402
from warpsonar.studies.accuracy import exact_traces  # noqa: E402

from bench_workers import publish  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--orders", default="4,8")
    ap.add_argument("--courants", default="0.2,0.1,0.05")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    exact, _ = exact_traces(scene)
    names = [r.name for r in scene.receivers]
    lines = ["| order | courant | steps | " + " | ".join(f"`{n}`" for n in names) + " |",
             "|---|---|---|" + "---|" * len(names)]
    rows = []
    for order in (int(o) for o in a.orders.split(",")):
        for courant in (float(c) for c in a.courants.split(",")):
            grid = dataclasses.replace(scene.grid, order=order, courant=courant, dtype="float64")
            sim = Simulation(dataclasses.replace(scene, grid=grid), threads=a.threads)
            try:
                res = sim.run(progress=False)
            finally:
                sim.close()
            ref = exact(res.time)
            err = [float(abs(p - q).max() / abs(q).max()) for p, q in zip(res.receiver_pressure, ref)]
            rows.append(dict(order=order, courant=courant, steps=sim.steps, errors=dict(zip(names, err))))
            lines.append(f"| {order} | {courant:g} | {sim.steps} | " + " | ".join(f"{100 * e:.3f} %" for e in err) + " |")
            print(lines[-1], flush=True)
    publish(lines, "examples/scenes/seabed_column.toml on its 1 mm tile, float64, worst error against the exact "
            "solution", rows, a)


if __name__ == "__main__":
    main()
