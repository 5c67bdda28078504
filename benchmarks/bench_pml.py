"""Cost of absorbing layers: a 1000² tile with 20-cell CPML layers on all four sides against the
same tile with none, measured side by side in one run (CPU, float32, order 4 by default).

usage: python benchmarks/bench_pml.py [--n 1000] [--cells 20] [--steps 300] [--orders 4]
                                      [--threads 1,2] [--repeat 3] [--device cpu]

Reports, per configuration: nodes (with layers), step time, the interior throughput
(n² interior nodes per second of a whole step: what a user of the domain gets), the throughput
over all nodes, the layers' memory, and the ratios with/without layers. With one thread it
also times the launches of a step apart: the interior update kernel alone (its rate per node
it updates, with and without layers: the interior kernel is the same kernel either way) and
the layers' own launches (their cost per layer node, relative to an interior node).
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

from warpsonar.scene import (AbsorbingLayer, Boundary, Domain, GridSpec, OutputSpec, PointSource,  # noqa: E402
                             Receiver, Scene, TimeSpec, Water)
from warpsonar.scene.signals import Ricker  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402


def scene(n: int, cells: int, order: int, absorbing: bool) -> Scene:
    h = 1e-3
    L = (n - 1) * h
    kind = "absorbing" if absorbing else "pressure-release"
    return Scene(domain=Domain(x=(0.0, L), z=(0.0, L)), water=Water(1500.0),
                 boundary=Boundary(top=kind, bottom=kind, left=kind, right=kind, absorbing=AbsorbingLayer(cells=cells)),
                 sources=(PointSource((L / 2, L / 2), Ricker(75e3), "s"),), receivers=(Receiver((L / 2 + 0.1, L / 2), "r"),),
                 grid=GridSpec(dx=h, order=order, courant=0.5), time=TimeSpec(1.0), output=OutputSpec())


def time_steps(sim: Simulation, steps: int) -> float:
    st = sim.stepper
    for _ in range(20):
        st.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        st.step()
    return time.perf_counter() - t0


def time_launches(launches, steps: int) -> float:
    for _ in range(5):
        for launch in launches:
            launch.launch()
    t0 = time.perf_counter()
    for _ in range(steps):
        for launch in launches:
            launch.launch()
    return (time.perf_counter() - t0) / steps


def kernel_split(sim: Simulation, steps: int) -> tuple[float, float]:
    """Seconds per step of the interior update launch and of the layer launches (one thread)."""
    work = [launch for phase in sim.stepper.interior[0][0] for launch in phase]
    return time_launches(work[:1], steps), (time_launches(work[1:], steps) if len(work) > 1 else 0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--cells", type=int, default=20)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--orders", default="4")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", help="write the results as JSON")
    a = ap.parse_args(argv)
    rows = []
    for order in (int(o) for o in a.orders.split(",")):
        for threads in (int(t) for t in a.threads.split(",")):
            res = {}
            for absorbing in (False, True):
                sim = Simulation(scene(a.n, a.cells, order, absorbing), device=a.device, threads=threads)
                sim.steps = a.steps + 20
                res[absorbing] = (sim, [])
            for _ in range(a.repeat):                       # interleaved: both see the same machine
                for absorbing in (False, True):
                    sim, times = res[absorbing]
                    times.append(time_steps(sim, a.steps))
            split = {}
            if threads == 1:
                for absorbing in (False, True):
                    split[absorbing] = [kernel_split(res[absorbing][0], a.steps) for _ in range(a.repeat)]
            for absorbing in (False, True):
                sim, times = res[absorbing]
                sec = statistics.median(times) / a.steps
                extra = {}
                if split:
                    upd = statistics.median(x[0] for x in split[absorbing])
                    lay = statistics.median(x[1] for x in split[absorbing])
                    extra = dict(update_kernel_mcells=sim.tile.cells / upd / 1e6, layer_us=lay * 1e6,
                                 layer_node_vs_interior=(lay / max(sim.tile.pml_cells, 1)) / (upd / sim.tile.cells)
                                 if absorbing else 0.0)
                rows.append(dict(order=order, threads=sim.stepper.threads_used, layers=absorbing,
                                 nodes=sim.tile.cells, step_us=sec * 1e6,
                                 interior_mcells=a.n * a.n / sec / 1e6, all_mcells=sim.tile.cells / sec / 1e6,
                                 pml_mib=sim.stepper.pml_bytes / 2 ** 20, **extra))
                sim.close()
    print(f"machine: {platform.node()} {platform.machine()} {platform.processor()}; {a.n}² interior, "
          f"{a.cells}-cell layers, float32, {a.steps} steps, median of {a.repeat}")
    print("| order | threads | layers | nodes | step (µs) | interior Mcells/s | all-node Mcells/s | layer memory (MiB) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['order']} | {r['threads']} | {'yes' if r['layers'] else 'no'} | {r['nodes']} | {r['step_us']:.0f} | "
              f"{r['interior_mcells']:.0f} | {r['all_mcells']:.0f} | {r['pml_mib']:.2f} |")
    for i in range(0, len(rows), 2):
        off, on = rows[i], rows[i + 1]
        print(f"order {off['order']}, {off['threads']} thread(s): whole step, interior throughput with layers / "
              f"without = {on['interior_mcells'] / off['interior_mcells']:.3f}")
        if "update_kernel_mcells" in on:
            print(f"order {off['order']}, 1 thread: interior update kernel {on['update_kernel_mcells']:.0f} Mcells/s "
                  f"with layers, {off['update_kernel_mcells']:.0f} without (ratio "
                  f"{on['update_kernel_mcells'] / off['update_kernel_mcells']:.3f}); layer launches "
                  f"{on['layer_us']:.0f} µs per step, {on['layer_node_vs_interior']:.1f}x an interior node per layer node")
    if a.out:
        Path(a.out).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
