"""A sidescan image of a fractal sandy seabed with a cylinder lying on it (the seed paper's
"pseudo 2½-D" image).

The physics
-----------
A sidescan sonar moves along-track (y) and pings the across-track plane (x range, z depth)
below and beside it; each ping gives one *line* of the image: the echo envelope against
slant range. Here each line is a 2-D simulation of that plane (:func:`warpsonar.sonar.sidescan.sidescan`),
N lines at y_k = k · 1 cm stacked into the waterfall, as in the seed paper's "pseudo 2½-D"
image: the lines are independent 2-D slices, so nothing couples them along-track.

The plane (0.55 m across, 0.15 m deep, tank scale): a projector at 8 cm altitude above the
seabed and 2 cm from the left edge, with its receiver 5 mm below it, emits a Ricker pulse
of peak frequency 75 kHz (the seed paper's carrier, λ = 20 mm in c = 1500 m/s water; −6 dB
band about 35 to 120 kHz). All four sides are absorbing (the platform is in mid-water with
no surface echo; the sediment goes on below the domain).

* **The seabed** is a realistic sandy sediment, a fluid: c = 1700 m/s, ρ = 1900 kg/m³,
  0.5 dB per wavelength (medium sand: APL-UW 1994, Jackson & Richardson 2007; normal-incidence
  reflection 0.37, critical grazing angle 28°), below a **fractal** rough interface of mean
  depth 0.12 m: fractional Brownian motion, dimension 1.5, rms height 2 mm (kσ = 0.63 at the
  peak frequency), outer scale 0.1 m. The interface sits at its exact position between the nodes
  (harmonic averaging, ``docs/media.md``), so sub-cell roughness scatters. Line k uses seed
  1 + k: each line sees its own reproducible realisation (the "pseudo" part of 2½-D). At the
  sidescan's grazing angles (90° straight below, the nadir, down to 9° at the far edge; below
  the critical 28°, beyond 0.17 m across-track, a flat sand bottom would reflect everything
  forward) the seabed sends back only what its roughness scatters (Bragg scattering by the
  roughness components of wavelength λ/(2 cos θ)): a speckled, weak return whose level varies
  from line to line.
* **The cylinder**: rigid, radius a = 2 cm (ka = 6.3), lying on the seabed 0.25 m across-track
  (its centre 2 mm lower than resting on the mean seabed: slightly embedded), its axis along
  the track. It is in the middle 3/8 of the lines only (``object_extent``: lines 3-5 of 8,
  18-35 of 48). Its lit face sends a strong specular *highlight*; behind it, the seabed that
  the cylinder hides from the projector is an *acoustic shadow*: the ray that grazes the
  cylinder's top meets the seabed 0.46 m across-track, so the shadow covers slant ranges
  0.26 to 0.45 m (everything there comes only from diffraction round the cylinder, which in
  2-D at ka = 6 is far from negligible, and from the seabed's roughness poking into the lit
  region).

The intensity of a line is the matched-filter envelope (replica: the injected Ricker; the
compressed echo peaks at its delay) times a TVG of (r/1 m)¹ (n = 1 undoes the two-way
cylindrical spreading of a 2-D run, 10 log r each way). The range cell is c/(2B), B the −6 dB
bandwidth of the pulse: 8.7 mm.

What is measured, and why
-------------------------
* ``highlight_error_cells``: the cylinder's echo in each cylinder line. The expected delay is
  that of the specular point P of the circle for the (slightly bistatic) projector-receiver
  pair, min over P of (|P − S| + |P − R|)/c. The first highlight (the first local maximum
  within 6 dB of the largest within three cells of that delay: later maxima are the
  cylinder-seabed multipaths, a bounce off the sand on the way in or out, 6 mm and 12 mm
  of slant range later) must lie within one range cell of it.
* ``absent_db``: at the expected delay (± one cell), the brightest line without the cylinder
  against the faintest line with it: the highlight is there only where the cylinder is.
* ``shadow_db``: the mean intensity² (energy average over the lines and over slant ranges from
  two cells beyond the cylinder's far foot to one cell before the end of the geometric
  shadow) of the cylinder lines against the other lines; and ``shadow_max_db``, the brightest
  cylinder line against the darkest other line, in the same window. ``front_db``: the same
  ratio in front of the cylinder (from two cells beyond the nadir echo to two cells before the
  highlight), where the cylinder changes nothing: the control.
* ``reproducible``: every line run again (serially, into another file, the same seeds): the
  intensities must be bit-identical to those of the first run (at full size the first run is
  on a Dask LocalCluster, so this is also Dask against serial). All the lines, not just a few:
  the lines share the smallest Δt any of them would choose, and a rough seabed changes a
  line's own Δt slightly, so a subset of the lines can run with another Δt.

What it shows
-------------
``sidescan_image.png``: (a) one cylinder line run again, keeping the largest |p| each point sees
during the ping, times √r (the 2-D spreading from the projector undone), in dB: the shadow
is the dark wedge behind the cylinder, under the ray that grazes its top (dashed); (b) the
waterfall, intensity against slant range and line position, log-normalised (60 dB) and
histogram-equalised (the seed paper's processing): the direct blast, the dark water column,
the nadir (the first seabed echo, at the altitude), the speckled seabed, the cylinder's
highlight and its shadow; (c) the same in plain dB (40 dB); (d) the mean intensity (energy
average) of the cylinder lines and of the others, in dB, with the front and shadow windows
marked.
``sidescan_image_waterfall.png`` is the waterfall as :func:`warpsonar.sonar.sidescan.sidescan` draws it
(``warpsonar sidescan --png``; also ``warpsonar plot sidescan_image.h5``).

Run it::

    python examples/sidescan_image.py            # full size: 48 lines, 10 points per wavelength, Dask
    python examples/sidescan_image.py --quick    # 8 lines, 8 points per wavelength, serial

It writes ``sidescan_image.png``, ``sidescan_image_waterfall.png``, ``sidescan_image.h5`` (the
sidescan file: intensity, time, line positions, every line's raw traces) and
``sidescan_image_repeat.h5`` (the repeated lines) to ``--out`` (default ``examples/output``).
``--scheduler serial`` or a Dask address changes where the lines run (default: serial with
``--quick``, where a LocalCluster's start-up costs more than it saves, else a LocalCluster on
the machine's cores).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from warpsonar.scene import parse_scene
from warpsonar.sonar.sidescan import read_sidescan, sidescan

C = 1500.0                  # m/s, isovelocity water
F0 = 75e3                   # Hz, the Ricker's peak frequency (λ = 20 mm)
LAM = C / F0
SAND = dict(sound_speed=1700.0, density=1900.0, attenuation=0.5)   # medium sand
DEPTH = 0.12                # m, mean depth of the seabed
FRACTAL = dict(dimension=1.5, rms=0.002, outer_scale=0.1, seed=1, points=1024)
X_RANGE = (0.0, 0.55)       # m, across-track
Z_BOTTOM = 0.15             # m, the domain's bottom edge, in the sand (absorbing below it)
SOURCE = (0.02, 0.04)       # m: 8 cm above the mean seabed
RECEIVER = (0.02, 0.045)    # m, 5 mm below the projector
RADIUS = 0.02               # m, the cylinder (ka = 6.3)
EMBED = 0.002               # m, how far the cylinder sits below resting on the mean seabed
CYL_X = 0.25                # m, across-track
CYL = (CYL_X, DEPTH - RADIUS + EMBED)
SPACING = 0.01              # m, along-track line spacing
TVG = 1.0                   # spreading exponent n of the time-varying gain (r / 1 m)^n

SIZES = {
    "full": dict(lines=48, ppw=10),
    "quick": dict(lines=8, ppw=8),
}


def extent(lines: int) -> tuple[float, float]:
    """The cylinder's along-track extent: the middle 3/8 of the lines (3-5 of 8, 18-35 of 48)."""
    return (3 * lines // 8 - 0.5) * SPACING, (6 * lines // 8 - 0.5) * SPACING


def duration() -> float:
    """Until the echo of the far corner of the domain has arrived, plus the pulse."""
    far = math.hypot(X_RANGE[1] - SOURCE[0], DEPTH - SOURCE[1])
    return 2 * far / C + 4 / F0


def scene_toml(ppw: float) -> str:
    fr = ", ".join(f"{k} = {v!r}" for k, v in FRACTAL.items())
    return f"""\
# One sidescan line: the across-track plane, a fractal sandy seabed and a rigid cylinder on it.
[domain]
x = [{X_RANGE[0]!r}, {X_RANGE[1]!r}]      # m, across-track; the platform near x = 0
z = [0.0, {Z_BOTTOM!r}]                   # m, depth; the seabed at {DEPTH:g} m on average

[water]
sound_speed = {C!r}
density = 1000.0

[boundary]                                # mid-water platform, sediment below: all absorbing
top = "absorbing"
bottom = "absorbing"
left = "absorbing"
right = "absorbing"

[seabed]
kind = "fluid"
sound_speed = {SAND['sound_speed']!r}                # m/s: medium sand
density = {SAND['density']!r}                    # kg/m³
attenuation = {SAND['attenuation']!r}                    # dB per wavelength
depth = {DEPTH!r}                          # m, the mean depth
fractal = {{ {fr} }}   # line k: seed 1 + k

[[object]]
name = "cylinder"                         # in some lines only (object_extent)
shape = "circle"
centre = [{CYL[0]!r}, {CYL[1]!r}]          # resting on the seabed, {1e3 * EMBED:g} mm in
radius = {RADIUS!r}
material = "rigid"

[[source]]
name = "projector"
position = [{SOURCE[0]!r}, {SOURCE[1]!r}]
signal = {{ type = "ricker", frequency = {F0!r} }}

[[receiver]]
name = "rx"
position = [{RECEIVER[0]!r}, {RECEIVER[1]!r}]

[grid]
ppw = {ppw!r}                              # at the Ricker's upper -6 dB edge (123 kHz)
order = 4

[time]
duration = {duration()!r}

[output]
file = "sidescan_image_line.h5"
"""


def two_way(px, pz) -> np.ndarray:
    """The two-way time projector -> (px, pz) -> receiver (s)."""
    return (np.hypot(px - SOURCE[0], pz - SOURCE[1]) + np.hypot(px - RECEIVER[0], pz - RECEIVER[1])) / C


def expected() -> dict:
    """The cylinder's echo delay, the shadow's edges and the nadir echo, as two-way times."""
    a = np.linspace(0.0, 2 * np.pi, 200001)
    t_echo = float(np.min(two_way(CYL[0] + RADIUS * np.cos(a), CYL[1] + RADIUS * np.sin(a))))
    # the ray from the projector that grazes the top of the cylinder, down to the mean seabed
    dx, dz = CYL[0] - SOURCE[0], CYL[1] - SOURCE[1]
    phi, alpha = math.atan2(dz, dx), math.asin(RADIUS / math.hypot(dx, dz))
    x_end = SOURCE[0] + (DEPTH - SOURCE[1]) / math.tan(phi - alpha)
    x_foot = CYL[0] + RADIUS                   # the far foot of the cylinder
    return dict(t_echo=t_echo, x_shadow_end=float(x_end), x_foot=x_foot,
                t_foot=float(two_way(x_foot, DEPTH)), t_shadow_end=float(two_way(x_end, DEPTH)),
                t_nadir=float(two_way(SOURCE[0], DEPTH)), grazing_ray=(phi - alpha))


def bandwidth(signal: np.ndarray, dt: float) -> float:
    """The −6 dB bandwidth (Hz) of the injected signal."""
    n = 1 << 18
    spec = np.abs(np.fft.rfft(signal, n))
    f = np.fft.rfftfreq(n, dt)
    band = f[spec >= 0.5 * spec.max()]
    return float(band.max() - band.min())


def first_highlight(row: np.ndarray, t: np.ndarray, t_exp: float, cell: float) -> float:
    """The time of the first local maximum within 6 dB of the largest within 3 cells of t_exp."""
    idx = np.nonzero(np.abs(t - t_exp) <= 3 * cell)[0]
    seg = row[idx]
    top = seg.max()
    for j in range(1, seg.size - 1):
        if seg[j] >= seg[j - 1] and seg[j] >= seg[j + 1] and seg[j] >= 0.5 * top:
            return float(t[idx[j]])
    return float(t[idx[int(np.argmax(seg))]])


def analyse(result, present: list[int], cell: float) -> dict:
    t, inten = result.time, result.intensity
    e = expected()
    lines = inten.shape[0]
    absent = [k for k in range(lines) if k not in present]
    highlight = {k: first_highlight(inten[k], t, e["t_echo"], cell) for k in present}
    around = np.abs(t - e["t_echo"]) <= 3 * cell
    peak_at = {k: float(t[around][np.argmax(inten[k][around])]) for k in present}
    near = np.abs(t - e["t_echo"]) <= cell
    level = inten[:, near].max(axis=1)
    shadow = (t >= e["t_foot"] + 2 * cell) & (t <= e["t_shadow_end"] - cell)
    front = (t >= e["t_nadir"] + 2 * cell) & (t <= e["t_echo"] - 2 * cell)
    en_shadow = np.mean(inten[:, shadow] ** 2, axis=1)
    en_front = np.mean(inten[:, front] ** 2, axis=1)

    def ratio_db(en):
        return float(10 * np.log10(en[present].mean() / en[absent].mean()))

    errors = {k: highlight[k] - e["t_echo"] for k in present}
    return dict(
        expected=e, present=present, absent=absent, highlight=highlight, errors=errors,
        windows=dict(near=near, shadow=shadow, front=front),
        figures=dict(
            t_echo=e["t_echo"], echo_slant_range=C * e["t_echo"] / 2, range_cell=C * cell / 2,
            highlight_error_cells=float(max(abs(v) for v in errors.values()) / cell),
            highlight_errors_mm=[float(C * v / 2 * 1e3) for v in errors.values()],
            peak_error_cells=float(max(abs(v - e["t_echo"]) for v in peak_at.values()) / cell),
            highlight_db=[float(20 * np.log10(level[k] / level.max())) for k in present],
            absent_db=float(20 * np.log10(level[absent].max() / level[present].min())),
            shadow_db=ratio_db(en_shadow),
            shadow_max_db=float(10 * np.log10(en_shadow[present].max() / en_shadow[absent].min())),
            front_db=ratio_db(en_front),
            shadow_slant_range=(C * e["t_foot"] / 2, C * e["t_shadow_end"] / 2),
            shadow_window=(C * float(t[shadow][0]) / 2, C * float(t[shadow][-1]) / 2),
            front_window=(C * float(t[front][0]) / 2, C * float(t[front][-1]) / 2),
            nadir_slant_range=C * e["t_nadir"] / 2,
            line_shadow_db=[float(10 * np.log10(v / en_shadow[absent].mean())) for v in en_shadow],
        ))


def peak_map(ppw: float, line: int):
    """One cylinder line again, keeping the largest |p| each node sees during the ping (for the
    figure: the sidescan lines keep their traces only). Returns (scene, x, z, peak |p|)."""
    import dataclasses

    from warpsonar.runner import run_scene

    base = parse_scene(scene_toml(ppw), name="sidescan_image line scene")
    shape = dataclasses.replace(base.seabed.shape, seed=base.seabed.shape.seed + line)
    sc = dataclasses.replace(base, seabed=dataclasses.replace(base.seabed, shape=shape))
    peak = {}

    def keep(sim, n):
        p = np.abs(sim.stepper.pressure()[sim.tile.core])
        peak["p"] = p if "p" not in peak else np.maximum(peak["p"], p)

    r = run_scene(sc, output=False, progress=False, callback=keep, check_interval=2)
    tile = r.tile
    rows, cols = tile.core
    return sc, tile.x_nodes()[cols], tile.z_nodes()[rows], peak["p"]


def make_figure(sf, ana, peak, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from warpsonar.plotting import field_image, water_mask

    e, f = ana["expected"], ana["figures"]
    fig = plt.figure(figsize=(13, 13), constrained_layout=True)
    gs = fig.add_gridspec(4, 1, height_ratios=[0.8, 1.0, 1.0, 0.85])
    # (a) the largest |p| of the ping in one cylinder line, the 2-D spreading undone
    ax = fig.add_subplot(gs[0])
    sc, x, z, pk = peak
    X, Z = np.meshgrid(x, z)
    water = water_mask(sc, x, z)
    level = pk * np.sqrt(np.hypot(X - SOURCE[0], Z - SOURCE[1]))
    ref = level[water & (np.hypot(X - SOURCE[0], Z - SOURCE[1]) > 2 * LAM)].max()
    db = np.where(water, 20 * np.log10(np.maximum(level / ref, 1e-6)), np.nan)
    im = ax.imshow(db, cmap="gray", origin="upper", aspect="equal", vmin=-30, vmax=0, interpolation="nearest",
                   extent=(x[0], x[-1], z[-1], z[0]))
    ax.plot(x, sc.seabed.shape.depth(x), color="orange", lw=0.8)
    ax.add_patch(plt.Circle(CYL, RADIUS, fill=False, color="c", lw=0.8))
    x_ray = np.array([SOURCE[0], e["x_shadow_end"]])
    ax.plot(x_ray, SOURCE[1] + (x_ray - SOURCE[0]) * np.tan(e["grazing_ray"]), "y--", lw=0.8)
    ax.plot(*SOURCE, "r*", ms=7)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(z[-1], z[0])
    fig.colorbar(im, ax=ax, shrink=0.9, label="dB", pad=0.01)
    ax.set_title(f"(a) one cylinder line (seabed seed {sc.seabed.shape.seed}): the largest |p| of the ping at each "
                 f"point times √r (the 2-D spreading undone), dB, in the water;\nthe sand below the orange line; the ray "
                 f"grazing the cylinder (dashed) ends its shadow at x = {e['x_shadow_end']:.3f} m", fontsize=9)
    ax.set_xlabel("across-track x (m)")
    ax.set_ylabel("z (m)")
    # (b), (c) the waterfall: the seed paper's processing, and plain dB
    inten = np.asarray(sf.intensity, dtype=float)
    rng = C * sf.time / 2
    y = sf.line_position
    y0, y1 = extent(len(y))
    ext = (rng[0], rng[-1], y[0] - SPACING / 2, y[-1] + SPACING / 2)
    top = np.nanmax(inten[:, rng > 0.5 * f["nadir_slant_range"]])
    for k, (img, title) in enumerate((
            (field_image(inten, "log-equalised", mask=np.isfinite(inten), dynamic_range_db=60.0),
             (f"(b) the waterfall: {len(y)} lines (matched filter, envelope, TVG n = {TVG:g}); log 60 dB, then "
              f"histogram-equalised (the seed paper's processing)")),
            (np.clip(1 + 20 * np.log10(np.maximum(inten / top, 1e-6)) / 40.0, 0, 1),
             "(c) the same in plain dB, 40 dB below the brightest echo beyond the nadir"))):
        ax = fig.add_subplot(gs[1 + k])
        ax.imshow(img, cmap="copper", origin="lower", aspect="auto", vmin=0, vmax=1, interpolation="nearest",
                  extent=ext)
        for yy in (y0, y1):
            ax.axhline(yy, color="c", lw=0.6, ls=":")
        ax.set_title(title + f"; the cylinder lies in y = {y0:.3f} to {y1:.3f} m (dotted)", fontsize=9)
        ax.set_xlabel("slant range c·t/2 (m)")
        ax.set_ylabel("line position y (m)")
    # (d) mean levels
    ax = fig.add_subplot(gs[3])
    for rows, label, colour in ((ana["present"], "cylinder lines", "C3"), (ana["absent"], "other lines", "C0")):
        mean = np.sqrt(np.mean(inten[rows] ** 2, axis=0))
        ax.plot(rng, 20 * np.log10(np.maximum(mean / top, 1e-6)), color=colour, lw=1.0,
                label=f"{label} ({len(rows)}, energy average)")
    ax.axvspan(*f["shadow_window"], color="0.85", zorder=0, label=f"shadow window: {f['shadow_db']:+.1f} dB")
    ax.axvspan(*f["front_window"], color="0.93", zorder=0, label=f"front window: {f['front_db']:+.1f} dB")
    ax.axvline(f["echo_slant_range"], color="k", ls=":", lw=0.8, label="expected highlight")
    ax.axvline(f["nadir_slant_range"], color="0.5", ls="--", lw=0.8, label="nadir (altitude)")
    ax.set_xlim(0, rng[-1])
    ax.set_ylim(-50, 3)
    ax.set_xlabel("slant range c·t/2 (m)")
    ax.set_ylabel("dB re the brightest echo")
    ax.set_title("(d) mean intensity of the cylinder lines and of the others", fontsize=9)
    ax.legend(fontsize=7, ncol=3, loc="lower left")
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="8 lines, coarse grid (under a minute)")
    parser.add_argument("--out", default="examples/output", help="folder for the PNGs and HDF5 files")
    parser.add_argument("--scheduler", default=None,
                        help="'serial', 'local' (a LocalCluster) or a Dask scheduler address "
                             "(default: serial with --quick, else local)")
    args = parser.parse_args(argv)
    size = SIZES["quick" if args.quick else "full"]
    scheduler = args.scheduler or ("serial" if args.quick else "local")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    lines = size["lines"]
    scene = parse_scene(scene_toml(size["ppw"]), name="sidescan_image scene")
    options = dict(line_spacing=SPACING, object_extent={"cylinder": extent(lines)}, matched_filter=True, tvg=TVG)
    # 1. the sidescan: N lines, line k with fractal seed 1 + k, the cylinder in some
    h5, png_lib = out / "sidescan_image.h5", out / "sidescan_image_waterfall.png"
    result = sidescan(scene, lines=lines, output=h5, png=png_lib, resume=False,
                      scheduler=None if scheduler == "local" else scheduler, **options)
    wall_lines = time.perf_counter() - t0
    sf = read_sidescan(h5)
    present = [k for k in range(lines) if extent(lines)[0] <= k * SPACING <= extent(lines)[1]]
    rec = sf.line(0)
    dt = float(rec.time[1] - rec.time[0])
    cell = 1.0 / bandwidth(rec.source_signal[0], dt)           # two-way time of one range cell c/(2B)
    # 2. the echo, its absence elsewhere, the shadow
    ana = analyse(result, present, cell)
    # 3. the first lines again, serially: the seeds reproduce them bit for bit
    t1 = time.perf_counter()
    repeat_scheduler = "serial"
    rep = sidescan(scene, lines=lines, output=out / "sidescan_image_repeat.h5", resume=False,
                   scheduler=repeat_scheduler, **options)
    wall_repeat = time.perf_counter() - t1
    reproducible = bool(np.array_equal(rep.intensity, result.intensity))
    distinct = bool(not np.array_equal(result.intensity[0], result.intensity[1]))
    # 4. the figure: one cylinder line again with a snapshot, the waterfall, the mean levels
    peak = peak_map(size["ppw"], present[len(present) // 2])
    png = out / "sidescan_image.png"
    make_figure(sf, ana, peak, png)
    wall = time.perf_counter() - t0
    first = sf.line(0)
    figures = dict(ana["figures"])
    figures.update(
        lines=lines, points_per_wavelength=float(size["ppw"]), present=present, reproducible=reproducible,
        lines_differ=distinct, scheduler=str(sf.attrs.get("scheduler")), repeat_scheduler=repeat_scheduler,
        cells=int(first.attrs["cells"]), steps=int(first.attrs["steps"]),
        line_seconds=float(np.mean([sf.line(k).attrs["wall_seconds"] for k in range(lines)])),
        sidescan_seconds=wall_lines, repeat_seconds=wall_repeat, wall_seconds=wall,
        seeds=[int(sf.line(k).attrs["seabed_seed"]) for k in range(lines)],
        png=str(png), waterfall_png=str(png_lib), h5=str(h5))
    f = figures
    print(f"sidescan image ({'quick' if args.quick else 'full'}): {lines} lines, {size['ppw']:g} points per "
          f"wavelength, {f['cells']} nodes and {f['steps']} steps per line ({f['line_seconds']:.2f} s each), "
          f"{f['scheduler']}: {wall_lines:.1f} s; all again ({f['repeat_scheduler']}) {wall_repeat:.1f} s; "
          f"{wall:.1f} s in all")
    print(f"  cylinder in lines {present[0]}-{present[-1]}; range cell {1e3 * f['range_cell']:.2f} mm; expected "
          f"highlight at slant range {f['echo_slant_range']:.4f} m; first highlight errors "
          f"{', '.join(f'{v:+.1f}' for v in f['highlight_errors_mm'])} mm (max {f['highlight_error_cells']:.2f} cell; "
          f"peak {f['peak_error_cells']:.2f} cell)")
    print(f"  at the highlight, the brightest other line is {f['absent_db']:.1f} dB below the faintest cylinder line")
    print(f"  shadow ({f['shadow_window'][0]:.3f}-{f['shadow_window'][1]:.3f} m): cylinder lines "
          f"{f['shadow_db']:+.1f} dB re the others (brightest cylinder line vs darkest other {f['shadow_max_db']:+.1f} dB); in front "
          f"({f['front_window'][0]:.3f}-{f['front_window'][1]:.3f} m): {f['front_db']:+.1f} dB")
    print(f"  same seeds, same lines: {reproducible}; lines 0 and 1 differ: {distinct}")
    print(f"  wrote {png}, {png_lib}, {h5}")
    return figures


if __name__ == "__main__":
    main()
