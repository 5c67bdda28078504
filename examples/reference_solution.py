"""The seed paper's reference solution (§3.1, figure 1): a point source between flat surfaces.

The physics
-----------
A point source emits the seed paper's pulse, an 8-cycle 75 kHz tone burst with logistic edges,
into isovelocity water (c = 1500 m/s, so λ = 20 mm) that lies between two flat pressure-release
surfaces: the sea surface at the top (z = 0) and a "seabed" at z = D on which p = 0 as well (the
paper's simplification: a perfectly reflecting, pressure-release bottom). The left and right
sides are absorbing: a CPML layer outside the domain takes what leaves it, so the water
column behaves as an infinite ideal waveguide although the domain is only the shown window
plus a margin of three wavelengths. (Against the same grid with rigid walls out of reach, what
the layers send back is −87 dB of the peak at the receiver and −88 dB in the shown snapshots at
full size, −70 and −69 dB at the quick size: far below the 0.5 % = −46 dB of the scheme's own
error and the 40 dB of the images.)

In 2-D a point source is a *line source* (infinite along y), so the outgoing wave is a
cylinder, not a sphere: its amplitude falls as 1/√r and, unlike in 3-D, the pulse leaves a
weak tail behind it (the 2-D Green's function is 1/√(t² − r²/c²) for t > r/c, never exactly 0).

With flat p = 0 surfaces the exact field is a sum of image sources: the source at depth z_s,
its mirror in the surface at −z_s (weight −1), in the seabed at 2D − z_s (weight −1), and the
images of images at 2nD ± z_s with weights (±1). Each contributes the exact 2-D free-field
pulse at its own distance, so :func:`warpsonar.studies.exact.waveguide_2d` is exact in time, absolute
amplitude included. The example compares the FDTD trace with it sample by sample.

The receiver sits mid-way between the source and the seabed, directly below the source (the
paper's figure 1(c)): the direct pulse arrives first, then the surface echo (negative, image
at −z_s), then the seabed echo, and then multiples; with mirror-flat surfaces there is no
energy other than these images, and spreading makes each arrival weaker.

What it shows
-------------
(a), (b) |p| at two times, in the paper's style: black = 0, white = the largest |p|, the low
levels lifted by :func:`warpsonar.processing.log_normalise` (|p| in dB, 40 dB shown) so that
the weak reflections and the 2-D tail are visible; titles give the time step t/Δt as the
paper does. (c) The receiver's trace, its Hilbert envelope, and the exact image-source
solution on the same axes (absolute pressure), with the expected arrival times marked, and
(d) the difference FDTD − exact in % of the peak.

Printed and returned: the error max|p − p_exact| / max|p_exact| over the whole trace, the
grid size (layer nodes included), the number of steps and cell updates, and the run time.

Run it::

    python examples/reference_solution.py            # full size: 20 points per wavelength
    python examples/reference_solution.py --quick    # 12 points per wavelength, shorter

Both write ``reference_solution.png`` and ``reference_solution.h5`` to ``--out``
(default ``examples/output``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from warpsonar.studies import exact
from warpsonar.processing import envelope, log_normalise
from warpsonar.runner import run_scene
from warpsonar.scene import parse_scene

C = 1500.0          # m/s, isovelocity water
F0 = 75e3           # Hz, the tone burst's carrier (λ = 20 mm)
DEPTH = 0.5         # m, sea surface at z = 0, pressure-release "seabed" at z = DEPTH
ZS = 0.1            # m, source depth
ZR = 0.5 * (ZS + DEPTH)   # m, mid-way between the source and the seabed: 0.3 m
# Why these depths: the 8-cycle burst is 8 λ = 0.16 m long (plus its edges). The surface echo
# travels 2·z_s = 0.2 m further than the direct pulse, the seabed echo D − z_s = 0.4 m further
# and the seabed-then-surface echo 0.6 m further, so every arrival is separated from the next
# by 0.2 m of path, more than the pulse length: the trace shows separate pulses with no energy
# between them, as in the paper's figure 1(c). (With D = 0.2 m and z_s = 0.05 m the direct,
# surface and seabed pulses would overlap and interfere at this receiver.)

# The two sizes. ``ppw`` is the scene's points per wavelength at the top of the pulse's
# spectrum (its upper −6 dB edge, 1.07 f0), so the carrier itself has ~7 % more.
# ``view`` is the half width of the snapshot images; the domain is that window plus
# ``MARGIN`` on each side, and the absorbing layers (one wavelength at the top of the spectrum,
# 20 cells at full size, 12 at the quick size: the default) lie outside it. The image-source
# solution stays exact: the layers stand in for an infinitely long waveguide.
# (Before absorbing sides the rigid walls had to be 0.60 m / 0.48 m from the source, so that
# no wall echo reached the receiver within c·duration: 1291 x 539 / 620 x 324 nodes.)
MARGIN = 3 * C / F0     # m, three wavelengths between the images' edge and the layers
SIZES = {
    # direct, surface, seabed and seabed-surface echoes (path 0.2, 0.4, 0.6, 0.8 m)
    "full": dict(ppw=20, duration=7.5e-4, view=0.40, snapshots=(1.8e-4, 4.5e-4)),
    # direct, surface and seabed echoes only
    "quick": dict(ppw=12, duration=6.0e-4, view=0.30, snapshots=(1.8e-4, 4.5e-4)),
}


def scene_toml(ppw: float, duration: float, half_width: float) -> str:
    """The scene as TOML text: this is exactly what a scene file for this case contains."""
    return f"""\
# Seed paper §3.1: a point source in isovelocity water between flat pressure-release surfaces.
[domain]
x = [{-half_width!r}, {half_width!r}]   # m; the source at x = 0: the shown window plus a margin
z = [0.0, {DEPTH!r}]                    # m, z positive down; z = 0 is the sea surface

[water]
sound_speed = {C!r}                     # m/s, isovelocity
density = 1000.0

[boundary]
top = "pressure-release"                # the sea surface, p = 0
bottom = "pressure-release"             # the paper's flat seabed, also p = 0
left = "absorbing"                      # a CPML layer outside the domain on each side: the
right = "absorbing"                     # waveguide goes on for ever (the defaults of
                                        # [boundary.absorbing]: one wavelength, R0 = 1e-6)

[[source]]
name = "tx"
position = [0.0, {ZS!r}]
signal = {{ type = "tone-burst", frequency = {F0!r}, cycles = 8 }}

[[receiver]]
name = "midway"                         # mid-way between the source and the seabed
position = [0.0, {ZR!r}]

[grid]
ppw = {ppw!r}
order = 4                               # fourth order in space, leapfrog in time
courant = 0.25                          # a quarter of the CFL limit: small time error
dtype = "float32"
interpolation = "cubic"                 # off-node source/receiver spread on 4 x 4 nodes

[time]
duration = {duration!r}                 # s

[output]
file = "reference_solution.h5"
snapshot_interval = 9e-5                # s between stored |p| fields (0.18 and 0.45 ms are shown)
"""


def arrivals(t_centre: float) -> list[tuple[str, float]]:
    """Arrival times of the pulse centre for the first few image sources (for the plot)."""
    paths = {"direct": ZR - ZS, "surface": ZR + ZS, "seabed": 2 * DEPTH - ZS - ZR,
             "seabed-surface": 2 * DEPTH + ZS - ZR, "surface-seabed": 2 * DEPTH - ZS + ZR}
    return [(name, t_centre + r / C) for name, r in sorted(paths.items(), key=lambda kv: kv[1])]


def make_figure(result, p_exact, size, path: Path, error: float, t_centre: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    snaps = result.snapshots
    x, z = snaps.x, snaps.z
    # the window, without the margin: up to the first node at or beyond ±view
    cols = np.abs(x) < size["view"] + (x[1] - x[0]) * (1 - 1e-9)
    fig = plt.figure(figsize=(10, 7.6), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, height_ratios=[1.0, 1.25, 0.55])
    dt = result.summary.dt
    src, rec = result.source_positions, result.receiver_positions
    for k, (label, t_want) in enumerate(zip("ab", size["snapshots"])):
        i = int(np.argmin(np.abs(snaps.time - t_want)))
        ax = fig.add_subplot(gs[0, k])
        # |p| in dB re its maximum over the image, 40 dB mapped to black..white: the paper's
        # "lower intensities amplified". The time series below are not altered in any way.
        img = log_normalise(snaps.pressure[i][:, cols], dynamic_range_db=40.0)
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="upper", aspect="equal",
                  extent=(x[cols][0], x[cols][-1], z[-1], z[0]), interpolation="nearest")
        ax.plot(src[:, 0], src[:, 1], "r*", ms=7)
        ax.plot(rec[:, 0], rec[:, 1], "c^", ms=5)
        ax.set_title(f"({label}) t/Δt = {round(snaps.time[i] / dt)}  (t = {snaps.time[i] * 1e6:.0f} µs)",
                     fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")

    t_ms = result.time * 1e3
    p = result.receiver_pressure[0]
    ax = fig.add_subplot(gs[1, :])
    ax.plot(t_ms, p, lw=0.7, color="0.35", label="FDTD pressure")
    ax.plot(t_ms, envelope(p), lw=1.2, color="C0", label="FDTD envelope (Hilbert)")
    ax.plot(t_ms, p_exact, lw=0.8, ls="--", color="C3", label="exact (image sources)")
    top = 1.08 * np.abs(p_exact).max()
    for name, ta in arrivals(t_centre):
        if ta < result.time[-1]:
            ax.axvline(ta * 1e3, color="0.6", lw=0.6, ls=":")
            ax.text(ta * 1e3, top, name, rotation=90, fontsize=7, va="top", ha="right", color="0.3")
    ax.set_ylim(-1.15 * top, 1.15 * top)
    ax.set_ylabel("pressure (Pa)")
    ax.set_title(f"(c) receiver mid-way between source and seabed: FDTD vs exact, "
                 f"max error {100 * error:.2f} % of the peak", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    ax2 = fig.add_subplot(gs[2, :], sharex=ax)
    ax2.plot(t_ms, 100 * (p - p_exact) / np.abs(p_exact).max(), lw=0.7, color="C2")
    ax2.set_xlabel("time (ms)")
    ax2.set_ylabel("FDTD − exact\n(% of peak)")
    ax2.set_title("(d) difference", fontsize=9)
    ax2.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarse grid, short run (seconds)")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    args = parser.parse_args(argv)
    size = SIZES["quick" if args.quick else "full"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. The scene, written as TOML text and parsed exactly as a scene file would be.
    text = scene_toml(size["ppw"], size["duration"], size["view"] + MARGIN)
    scene = parse_scene(text, name="reference_solution scene")
    signal = scene.sources[0].signal          # the tone burst s(t), with its .support

    # 2. Run it; run_scene writes every receiver trace, the injected source signal and the
    #    snapshots to HDF5 (read it back with warpsonar.read_output or `warpsonar info`).
    h5 = out / "reference_solution.h5"
    t0 = time.perf_counter()
    result = run_scene(scene, output=h5, progress=False, overwrite=True)
    wall = time.perf_counter() - t0

    # 3. The exact solution at the same instants: the image-source sum for a waveguide of
    #    depth D, receiver at zero horizontal offset from the source. Both solve
    #    p_tt − c²∇²p = s(t) δ(x − x_s), so the amplitudes compare directly (no scaling).
    p_exact = exact.waveguide_2d(signal, 0.0, ZS, ZR, result.time, C, depth=DEPTH)
    p = result.receiver_pressure[0]
    peak = float(np.abs(p_exact).max())
    error = float(np.max(np.abs(p - p_exact)) / peak)

    png = out / "reference_solution.png"
    # the arrival marks point at the middle of the burst, emitted at (t_on + t_off) / 2
    make_figure(result, p_exact, size, png, error, 0.5 * (signal.t_on + signal.t_off))

    tile = result.tile
    figures = {
        "error": error,                                   # max|p − p_exact| / max|p_exact|
        "peak_exact": peak,                               # Pa (for s in Pa·m²/s²)
        "peak_fdtd": float(np.abs(p).max()),
        "points_per_wavelength": scene.points_per_wavelength(),
        "nodes": (tile.nz + 1, tile.nx + 1),              # absorbing-layer nodes included
        "layer_cells": tile.pml,                          # (top, bottom, left, right)
        "steps": result.summary.steps,
        "cell_updates": result.summary.cell_updates,
        "run_seconds": result.summary.wall_seconds,       # the time loop alone
        "wall_seconds": wall,                             # run_scene, with setup and HDF5
        "png": str(png),
        "h5": str(h5),
    }
    print(f"reference solution ({'quick' if args.quick else 'full'}): "
          f"{figures['points_per_wavelength']:g} points per wavelength, "
          f"{tile.nz + 1} x {tile.nx + 1} nodes ({tile.pml[2]} + {tile.pml[3]} of them absorbing "
          f"layer columns), {result.summary.steps} steps, {result.summary.wall_seconds:.1f} s")
    print(f"  peak |p|: FDTD {figures['peak_fdtd']:.4g} Pa, exact {peak:.4g} Pa")
    print(f"  max |p - p_exact| / peak = {100 * error:.2f} %")
    print(f"  wrote {png} and {h5}")
    return figures


if __name__ == "__main__":
    main()
