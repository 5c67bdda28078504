"""Cost of the variable-density operator: a square tile of water over a fluid sediment (its
flux form, two passes per step) against the same tile with a pressure-release seabed (the
constant-density update), side by side in one run; lossless and lossy (0.5 dB/λ: three
relaxation memories), with and without 20-cell absorbing layers (CPU, float32, order 4).

usage: python benchmarks/bench_density.py [--n 1000] [--steps 200] [--orders 4] [--threads 1,2]
                                          [--repeat 3] [--device cpu] [--json FILE]

Reports Mcells/s of a whole step over all nodes, and the ratio to the constant-density run of
the same configuration.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from warpsonar.scene import (AbsorbingLayer, Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource,  # noqa: E402
                             Receiver, Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed  # noqa: E402
from warpsonar.scene.signals import Ricker  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402


def scene(n: int, order: int, medium: str, absorbing: bool) -> Scene:
    h = 1e-3
    L = (n - 1) * h
    kind = "absorbing" if absorbing else "pressure-release"
    if medium == "constant":
        seabed = SeabedSpec(FlatSeabed(0.75 * L), kind="pressure-release")
    else:
        seabed = SeabedSpec(FlatSeabed(0.75 * L), kind="fluid",
                            sediment=Fluid(1700.0, 1900.0, 0.5 if medium == "lossy" else 0.0))
    return Scene(domain=Domain(x=(0.0, L), z=(0.0, L)), water=Water(1500.0),
                 boundary=Boundary(top=kind, bottom=kind, left=kind, right=kind, absorbing=AbsorbingLayer(cells=20)),
                 sources=(PointSource((L / 2, L / 4), Ricker(75e3), "s"),), receivers=(Receiver((L / 2 + 0.1, L / 4), "r"),),
                 grid=GridSpec(dx=h, order=order, courant=0.5), time=TimeSpec(1.0), output=OutputSpec(), seabed=seabed)


def time_steps(sim: Simulation, steps: int) -> float:
    st = sim.stepper
    for _ in range(10):
        st.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        st.step()
    return (time.perf_counter() - t0) / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--orders", default="4")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    rows = []
    for order in [int(o) for o in a.orders.split(",")]:
        for absorbing in (False, True):
            for threads in [int(t) for t in a.threads.split(",")]:
                rates = {}
                for medium in ("constant", "lossless", "lossy"):
                    sim = Simulation(scene(a.n, order, medium, absorbing), device=a.device, threads=threads,
                                     check_interval=0)
                    sec = statistics.median(time_steps(sim, a.steps) for _ in range(a.repeat))
                    rates[medium] = sim.tile.cells / sec / 1e6
                    cells = sim.tile.cells
                    sim.close()
                row = dict(order=order, layers=absorbing, threads=threads, nodes=cells,
                           constant=rates["constant"], lossless=rates["lossless"], lossy=rates["lossy"],
                           lossless_ratio=rates["lossless"] / rates["constant"],
                           lossy_ratio=rates["lossy"] / rates["constant"])
                rows.append(row)
                print(f"order {order} layers {'yes' if absorbing else 'no '} threads {threads}: {cells} nodes, "
                      f"constant density {row['constant']:.0f} Mcells/s, variable density {row['lossless']:.0f} "
                      f"({row['lossless_ratio']:.2f}x), lossy {row['lossy']:.0f} ({row['lossy_ratio']:.2f}x)",
                      flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(dict(machine=platform.processor() or platform.machine(),
                                                python=platform.python_version(), rows=rows), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
