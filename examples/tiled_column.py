"""A coarse water column over a fine seabed band: the same scene on one uniform fine tile and
on tiles, both against the exact solution (the seed paper's scene class).

The physics
-----------
``examples/scenes/seabed_column.toml``: a 75 kHz tone burst (8 cycles) 5 cm below a
pressure-release sea surface, in a 0.6 m deep isovelocity water column (c = 1500 m/s) over a
flat sandy seabed at 0.57 m (c = 1700 m/s, ρ = 1900 kg/m³; Rayleigh's normal-incidence
reflection coefficient 0.37), absorbing sides and bottom. Two receivers listen in the open
water (``column`` at 0.3 m, ``deep`` at 0.45 m) and one 1 cm above the seabed (``seabed``):
the direct pulse, the surface echo, the seabed echo and its surface multiple. A point source
over a flat fluid bottom under a p = 0 surface has an exact solution,
:func:`warpsonar.studies.exact.fluid_bottom_2d` (wavenumber integration), so every trace is compared
sample by sample with it.

The discretisations
-------------------
* **uniform**: the scene's own ``[grid]``: one tile at 1 mm (18.6 points per wavelength at the
  top frequency), order 4 — fine everywhere because the seabed needs it.
* **tiled**: ``tiles/seabed_column_2mm.toml``: the water column z = 0–0.54 m at 2 mm and
  order 8, a 1 mm order-4 band z = 0.54–0.6 m around the seabed, coupled by the
  energy-conserving interface (docs/tiles.md). ``column`` and ``deep`` lie in the coarse tile,
  ``seabed`` in the fine one.

Both run on one CPU thread, one after the other, so their times compare. The study of more
configurations (and the Pareto front of error against run time) is docs/accuracy.md
(benchmarks/accuracy_cost.py).

What it shows
-------------
(a)–(c) each receiver's trace: exact, uniform and tiled on the same axes; (d)–(f) the
differences from the exact solution in % of the trace's peak. Printed and returned: per
discretisation the cells, steps, run time and the error at every receiver.

Run it::

    python examples/tiled_column.py            # full: 0.7 ms, every echo (about 20 s)
    python examples/tiled_column.py --quick    # 0.45 ms: direct, surface and seabed echoes
    python examples/tiled_column.py --time-order 4 --courant 0.8   # both with the fourth-order
                                               # time correction, at four times the time step

``--time-order`` and ``--courant`` set the scene's ``[grid] time_order`` and ``courant`` for
both runs (docs/numerics.md: the leapfrog's time error, which dominates the tiled run's at
courant 0.2, falls as Δt⁴ with the correction).

Both write ``tiled_column.png``, ``tiled_column_uniform.h5`` and ``tiled_column_tiled.h5``
to ``--out`` (default ``examples/output``).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "seabed_column.toml"
LAYOUT = ROOT / "tiles" / "seabed_column_2mm.toml"
DURATION = {"full": 7e-4, "quick": 4.5e-4}      # s


def run_both(scene, layout):
    """{name: (result, owner tile name of each receiver)} of the uniform and the tiled run."""
    from warpsonar.solver.simulation import Simulation
    from warpsonar.grid.tiles import single_tile

    out = {}
    for name, lay in (("uniform", (single_tile(scene),)), ("tiled", layout)):
        sim = Simulation(scene, lay, threads=1)
        try:
            res = sim.run(progress=False)
            owners = sim.receiver_tiles()
        finally:
            sim.close()
        out[name] = (res, owners)
    return out


def make_figure(runs, exact, names, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 6.0), sharex=True,
                             constrained_layout=True)
    for k, name in enumerate(names):
        ax, dx = axes[0, k], axes[1, k]
        t_ms = 1e3 * runs["uniform"][0].time
        ref = exact["uniform"][k]
        ax.plot(t_ms, ref, "k-", lw=1.6, label="exact")
        for run, style in (("uniform", "C0--"), ("tiled", "C3:")):
            res = runs[run][0]
            ax.plot(1e3 * res.time, res.receiver_pressure[k], style, lw=1.1, label=run)
            peak = np.abs(exact[run][k]).max()
            dx.plot(1e3 * res.time, 100 * (res.receiver_pressure[k] - exact[run][k]) / peak, style, lw=1.0,
                    label=f"{run} (in {runs[run][1][k]})")
        ax.set_title(f"({'abc'[k]}) receiver '{name}'", fontsize=9)
        dx.set_title(f"({'def'[k]}) FDTD − exact, % of the peak", fontsize=9)
        dx.set_xlabel("t (ms)")
        ax.grid(alpha=0.3)
        dx.grid(alpha=0.3)
        dx.legend(fontsize=7)
    axes[0, 0].set_ylabel("p (Pa)")
    axes[0, 0].legend(fontsize=7)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    from warpsonar.coupling.layout import load_layout
    from warpsonar.output import write_result
    from warpsonar.scene import load_scene
    from warpsonar.studies.accuracy import exact_traces

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a shorter run: the first echoes only")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    parser.add_argument("--time-order", type=int, choices=(2, 4), help="[grid] time_order of both runs "
                        "(default: the scene's, 2)")
    parser.add_argument("--courant", type=float, help="[grid] courant of both runs (default: the scene's, 0.2)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scene = load_scene(SCENE)
    scene = dataclasses.replace(scene, time=dataclasses.replace(scene.time,
                                                                 duration=DURATION["quick" if args.quick else "full"]))
    grid = {k: v for k, v in (("time_order", args.time_order), ("courant", args.courant)) if v is not None}
    scene = dataclasses.replace(scene, grid=dataclasses.replace(scene.grid, **grid))
    runs = run_both(scene, load_layout(LAYOUT))
    exact_fn, how = exact_traces(scene)
    exact = {name: exact_fn(res.time) for name, (res, _) in runs.items()}
    names = tuple(r.name for r in scene.receivers)
    figures = {"reference": how, "receivers": names, "time_order": scene.grid.time_order,
               "courant": scene.grid.courant}
    for name, (res, owners) in runs.items():
        ref = exact[name]
        err = np.abs(res.receiver_pressure - ref).max(axis=1) / np.abs(ref).max(axis=1)
        s = res.summary
        figures[name] = dict(error=tuple(float(e) for e in err), owners=owners, cells=s.cells, steps=s.steps_done,
                             cell_updates=s.cell_updates, run_seconds=s.wall_seconds,
                             h5=str(write_result(res, out / f"tiled_column_{name}.h5")))
    figures["speed_ratio"] = figures["uniform"]["run_seconds"] / figures["tiled"]["run_seconds"]
    png = out / "tiled_column.png"
    make_figure(runs, exact, names, png)
    figures["png"] = str(png)
    print(f"tiled column ({'quick' if args.quick else 'full'}; time order {scene.grid.time_order}, courant "
          f"{scene.grid.courant:g}), against the {how}:")
    for name in ("uniform", "tiled"):
        f = figures[name]
        errs = ", ".join(f"{r} {100 * e:.2f} % (tile {o})" for r, e, o in zip(names, f["error"], f["owners"]))
        print(f"  {name}: {f['cells']} cells x {f['steps']} steps in {f['run_seconds']:.2f} s; max |error| / peak: {errs}")
    print(f"  run time uniform / tiled: {figures['speed_ratio']:.2f} (one CPU thread each)")
    print(f"  wrote {png}, {figures['uniform']['h5']} and {figures['tiled']['h5']}")
    return figures


if __name__ == "__main__":
    main()
