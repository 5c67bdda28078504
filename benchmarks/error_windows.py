"""Where in time a configuration's error on the seabed column lies: the worst |p − p_exact| /
peak at each receiver in windows of ``--window`` µs, so that the direct pulse, the surface
echo and the seabed echo (whose arrival times at each receiver are printed) can be told apart,
and a time step can be varied to separate the leapfrog's error from the grid's.

Runs ``examples/scenes/seabed_column.toml`` on each ``--layouts`` entry — a tile layout file
or ``uniform:DX:ORDER`` (one tile of spacing DX m and that order), optionally ``…@DT`` to run
it at the time step DT (s) instead of its own — and compares with the exact solution
(wavenumber integration, as ``warpsonar study`` does). Each run takes 5–40 s on a 2-core VM.

usage:
    python benchmarks/error_windows.py [--layouts tiles/seabed_column_2mm.toml ...]
                                       [--window 50] [--threads 1] [--out PATH]
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.coupling.layout import load_layout, parse_layout  # noqa: E402
from warpsonar.scene import load_scene  #noqa: E402
from warpsonar.studies.accuracy import exact_traces  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402

from bench_workers import publish  # noqa: E402

DEFAULT = ["tiles/seabed_column_uniform_1mm.toml", "tiles/seabed_column_uniform_2mm.toml",
           "tiles/seabed_column_uniform_2mm.toml@7.1022e-8", "tiles/seabed_column_uniform_2mm.toml@3.5511e-8",
           "tiles/seabed_column_2mm.toml", "tiles/seabed_column_2mm.toml@3.5511e-8",
           "uniform:1e-3:8", "uniform:1e-3:8@3.2085e-8", "uniform:1e-3:8@1.6043e-8"]


def layout_of(spec: str, scene):
    """(name, layout) of a ``--layouts`` entry without its ``@DT``."""
    if spec.startswith("uniform:"):
        _, dx, order = spec.split(":")
        (x0, x1), (z0, z1) = scene.domain.x, scene.domain.z
        text = f"[[tile]]\nx = [{x0!r}, {x1!r}]\nz = [{z0!r}, {z1!r}]\ndx = {float(dx)!r}\norder = {int(order)}\n"
        return f"uniform {float(dx) * 1e3:g} mm order {int(order)}", parse_layout(text, spec)
    return pathlib.Path(spec).stem, load_layout(ROOT / spec)


def arrivals(scene) -> dict:
    """Per receiver, the arrival times (µs) of the direct pulse, the surface echo and the seabed
    echo (straight rays through the source's images, the water's sound speed)."""
    (sx, sz), c = scene.sources[0].position, float(scene.water.sound_speed.value)
    d = float(scene.seabed.shape.depth_m)
    images = {"direct": (sx, sz), "surface": (sx, -sz), "seabed": (sx, 2 * d - sz)}
    return {r.name: {k: 1e6 * math.hypot(r.position[0] - x, r.position[1] - z) / c for k, (x, z) in images.items()}
            for r in scene.receivers}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--layouts", nargs="*", default=DEFAULT)
    ap.add_argument("--window", type=float, default=50.0, help="window length, µs")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    exact, _ = exact_traces(scene)
    delay = 1e6 * scene.sources[0].signal.t_on
    edges = np.arange(0.0, 1e6 * scene.time.duration + a.window, a.window)
    head = " | ".join(f"{e:g}–{e + a.window:g}" for e in edges[:-1])
    lines = ["arrival times (µs after the pulse's onset; the burst lasts about 110 µs): " + "; ".join(
        f"{n}: " + ", ".join(f"{k} {v:.0f}" for k, v in t.items()) for n, t in arrivals(scene).items()), "",
        f"| configuration | Δt (s) | receiver | worst | {head} |", "|" + "---|" * (4 + len(edges) - 1)]
    rows = []
    for entry in a.layouts:
        path, _, dt = entry.partition("@")
        label, layout = layout_of(path, scene)
        sim = Simulation(scene, layout, threads=a.threads, time_step=float(dt) if dt else None,
                              check_interval=0)
        res = sim.run(progress=False)
        sim.close()
        ref = exact(res.time)
        t = 1e6 * res.time - delay
        for k, name in enumerate(res.receiver_names):
            err = np.abs(res.receiver_pressure[k] - ref[k]) / np.abs(ref[k]).max()
            win = [float(err[(t >= lo) & (t < lo + a.window)].max(initial=0.0)) for lo in edges[:-1]]
            rows.append(dict(layout=label, dt=res.summary.dt, receiver=name, worst=float(err.max()), windows=win))
            lines.append(f"| {label} | {res.summary.dt:.4g} | {name} | {100 * err.max():.3f} % | "
                         + " | ".join(f"{100 * w:.2f}" if w >= 5e-4 else "·" for w in win) + " |")
    publish(lines, f"seabed column, float32, {a.threads} thread(s); windows of {a.window:g} µs after the onset "
            f"(%, · below 0.05 %)", rows, a)


if __name__ == "__main__":
    main()
