"""Host and device memory per node of a run, as warpsonar/coupling/resources.py estimates it.

For each scene at the spacing given, builds the ``Simulation`` (the run's arrays, its materials
on the host) and reports the resident memory it added per node (steady, after the build) and
the peak resident memory per node during the build, with the device bytes per node. One
process per scene, so that one build's peak does not hide another's.

usage:
    python benchmarks/memory_per_node.py [SCENE.toml:DX ...]

(default: the three scenes of docs/numerics.md, about a minute on a 2-core VM)
"""

from __future__ import annotations

import dataclasses
import pathlib
import resource
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT = ("warpsonar/scenes/reference.toml:5e-4", "examples/scenes/tiled_seabed.toml:5e-4",
           "examples/scenes/seabed_target.toml:4e-4")


def rss() -> int:
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS"):
            return int(line.split()[1]) * 1024
    raise OSError("no VmRSS")


def measure(path: str, dx: float) -> str:
    sys.path.insert(0, str(ROOT))
    import warp as wp

    import warpsonar as ws
    from warpsonar.solver.simulation import Simulation

    sc = ws.load_scene(ROOT / path)
    sc = dataclasses.replace(sc, grid=dataclasses.replace(sc.grid, dx=dx, ppw=None),
                             time=dataclasses.replace(sc.time, duration=2e-5))
    wp.init()
    r0 = rss()
    sim = Simulation(sc)
    r1 = rss()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    n = sim.cells
    kind = "variable" if any(st.medium is not None for st in sim.steppers) else "constant"
    out = (f"| {path} | {dx:g} | {n} | {kind} | {(r1 - r0) / n:.1f} | {(peak - r0) / n:.1f} | "
           f"{sim.device_bytes() / n:.1f} |")
    sim.close()
    return out


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args and args[0] == "--one":
        path, dx = args[1].rsplit(":", 1)
        print(measure(path, float(dx)))
        return 0
    print("| scene | dx (m) | nodes | density | steady B/node | peak B/node | device B/node |")
    print("|---|---|---|---|---|---|---|")
    for item in args or DEFAULT:
        out = subprocess.run([sys.executable, __file__, "--one", item], capture_output=True, text=True, check=True)
        print(out.stdout.strip().splitlines()[-1], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
