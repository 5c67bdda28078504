"""A fine patch around a target on the seabed: the same scene on one uniform fine tile, on a
coarse water column over a fine band along the whole seabed, and on coarse water with a fine
patch only around the target (vertical edges and two corners, docs/tiles.md "Fine patches").

The physics
-----------
``examples/scenes/seabed_target.toml``: a 75 kHz tone burst (8 cycles) 5 cm below a
pressure-release sea surface, isovelocity water (1500 m/s) over a flat sandy seabed at 0.26 m
(1700 m/s, 1900 kg/m³), a rigid cylinder of 15 mm radius resting on it at x = 0.3 m, absorbing
sides and bottom. Receivers: ``water`` in the open water (0.35, 0.12), ``target`` 5 mm above
the seabed next to the cylinder (0.26, 0.225), ``seabed`` 1 cm above the seabed away from it
(0.1, 0.25).

The discretisations
-------------------
* **uniform**: the scene's ``[grid]``: one tile at 1 mm, order 4 (the reference: this scene
  has no exact solution).
* **band**: ``tiles/seabed_target_band.toml``: the water z = 0–0.2 m at 2 mm and order 8 over
  a 1 mm order-4 band along the whole seabed (a stack).
* **patch**: ``tiles/seabed_target_patch.toml``: 2 mm order-8 water everywhere but a 1 mm
  order-4 patch x = 0.22–0.38 m, z = 0.2–0.3 m around the cylinder, coupled on its top, left
  and right sides. ``target`` lies in the patch; ``seabed`` sees the seabed in the coarse tile.

All run on one CPU thread, one after the other, so their times compare.

What it shows
-------------
(a) the patch run's field at 0.24 ms (the cylinder's echo leaving the patch through its top
edge and corners), the patch outlined; (b)–(d) at each receiver the two tiled runs'
differences from the uniform run, in % of its trace's peak (the uniform trace drawn scaled,
its peak at 3). Printed and returned: per
discretisation the cells, steps, run time and the difference at every receiver.

Run it::

    python examples/tiled_patch.py            # full: 0.35 ms (about 15 s)
    python examples/tiled_patch.py --quick    # 0.26 ms: the direct pulse and the first echoes

Both write ``tiled_patch.png`` and ``tiled_patch_<run>.h5`` to ``--out`` (default
``examples/output``).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "seabed_target.toml"
LAYOUTS = {"band": ROOT / "tiles" / "seabed_target_band.toml", "patch": ROOT / "tiles" / "seabed_target_patch.toml"}
DURATION = {"full": 3.5e-4, "quick": 2.6e-4}     # s
SNAPSHOT = 2.4e-4                                # s


def run_all(scene):
    """{name: (result, owner tile name of each receiver)} of the uniform, band and patch runs."""
    from warpsonar.coupling.layout import load_layout
    from warpsonar.solver.simulation import Simulation
    from warpsonar.grid.tiles import single_tile

    out = {}
    layouts = {"uniform": (single_tile(scene),), **{k: load_layout(v) for k, v in LAYOUTS.items()}}
    for name, lay in layouts.items():
        sc = scene
        if name == "patch":
            sc = dataclasses.replace(scene, output=dataclasses.replace(scene.output, snapshot_interval=SNAPSHOT))
        sim = Simulation(sc, lay, threads=1)
        try:
            res = sim.run(progress=False)
            owners = sim.receiver_tiles()
        finally:
            sim.close()
        out[name] = (res, owners)
    return out


def differences(runs):
    """Per tiled run, (p − p_uniform) / peak at each receiver, on the uniform run's times (its own
    time step differs: a cubic spline, 78 samples per period at 75 kHz, so the interpolation
    errs by about 1e-7 of the amplitude)."""
    from scipy.interpolate import CubicSpline

    ref = runs["uniform"][0]
    out = {}
    for name in LAYOUTS:
        res = runs[name][0]
        both = ref.time <= res.time[-1] * (1 + 1e-12)           # the times both runs reached
        on = CubicSpline(res.time, res.receiver_pressure, axis=1)(ref.time)
        diff = [np.where(both, on[k] - ref.receiver_pressure[k], 0.0) for k in range(len(ref.receiver_names))]
        out[name] = np.array(diff) / np.abs(ref.receiver_pressure).max(axis=1, keepdims=True)
    return out


def make_figure(runs, diffs, scene, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    names = runs["uniform"][0].receiver_names
    fig = plt.figure(figsize=(12.0, 6.6), constrained_layout=True)
    grid = fig.add_gridspec(2, 3, height_ratios=[1.0, 1.0])
    ax = fig.add_subplot(grid[0, :])
    res = runs["patch"][0]
    snaps = res.snapshots
    k = int(np.argmin(np.abs(snaps.time - SNAPSHOT)))
    field = snaps.pressure[k]
    vmax = np.abs(field).max() or 1.0
    ax.imshow(field, extent=(snaps.x[0], snaps.x[-1], snaps.z[-1], snaps.z[0]), cmap="RdBu_r", vmin=-vmax / 2,
              vmax=vmax / 2, aspect="equal", interpolation="nearest")
    from warpsonar.coupling.layout import load_layout

    fine = [t for t in load_layout(LAYOUTS["patch"]).tiles if t.name == "patch"][0]
    ax.add_patch(Rectangle((fine.x[0], fine.z[0]), fine.x[1] - fine.x[0], fine.z[1] - fine.z[0], fill=False,
                           ec="k", lw=1.0, ls="--"))
    depth = float(scene.seabed.shape.depth(np.array([0.0]))[0])
    ax.axhline(depth, color="0.4", lw=0.6)
    for obj in scene.objects:
        ax.add_patch(plt.Circle(obj.centre, obj.radius, fill=False, ec="k", lw=0.8))
    for r in scene.receivers:
        ax.plot(*r.position, "k^", ms=5)
    for s in scene.sources:
        ax.plot(*s.position, "k*", ms=8)
    ax.set_xlim(*scene.domain.x)
    ax.set_ylim(scene.domain.z[1], scene.domain.z[0])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"(a) patch run, p at {1e3 * snaps.time[k]:.2f} ms (dashed: the fine patch, "
                 f"{min(t.dx for t in res.tiles) * 1e3:.0f} mm; elsewhere {max(t.dx for t in res.tiles) * 1e3:.0f} mm)",
                 fontsize=9)
    ref = runs["uniform"][0]
    t_ms = 1e3 * ref.time
    for j, name in enumerate(names):
        a = fig.add_subplot(grid[1, j])
        peak = np.abs(ref.receiver_pressure[j]).max()
        a.plot(t_ms, 3.0 * ref.receiver_pressure[j] / peak, color="0.75", lw=0.8, label="uniform trace (peak at 3)")
        for run, style in (("band", "C0-"), ("patch", "C3-")):
            a.plot(t_ms, 100 * diffs[run][j], style, lw=0.9, label=f"{run} − uniform (in {runs[run][1][j]})")
        a.set_ylim(-4, 4)
        a.set_title(f"({'bcd'[j]}) receiver '{name}'", fontsize=9)
        a.set_xlabel("t (ms)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="lower left")
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    from warpsonar.output import write_result
    from warpsonar.scene import load_scene

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a shorter run: the first echoes only")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scene = load_scene(SCENE)
    scene = dataclasses.replace(scene, time=dataclasses.replace(scene.time,
                                                                 duration=DURATION["quick" if args.quick else "full"]))
    runs = run_all(scene)
    diffs = differences(runs)
    names = runs["uniform"][0].receiver_names
    figures = {"receivers": names}
    for name, (res, owners) in runs.items():
        s = res.summary
        err = tuple(float(np.abs(d).max()) for d in diffs[name]) if name in diffs else None
        figures[name] = dict(difference=err, owners=owners, cells=s.cells, steps=s.steps_done,
                             cell_updates=s.cell_updates, run_seconds=s.wall_seconds,
                             h5=str(write_result(res, out / f"tiled_patch_{name}.h5")))
    png = out / "tiled_patch.png"
    make_figure(runs, diffs, scene, png)
    figures["png"] = str(png)
    print(f"tiled patch ({'quick' if args.quick else 'full'}), against the uniform 1 mm run:")
    for name in ("uniform", "band", "patch"):
        f = figures[name]
        errs = "" if f["difference"] is None else "; max |difference| / peak: " + ", ".join(
            f"{r} {100 * e:.2f} % (tile {o})" for r, e, o in zip(names, f["difference"], f["owners"]))
        print(f"  {name}: {f['cells']} cells x {f['steps']} steps in {f['run_seconds']:.2f} s{errs}")
    print(f"  wrote {png} and the runs' HDF5 files")
    return figures


if __name__ == "__main__":
    main()
