"""The seed paper's sound channel (§3.3, figure 3): a sonar array's pulse trapped by c(z).

The physics
-----------
The nine-element vertical array of the seed paper's §3.2 (point sources half a wavelength
apart, each emitting the same 8-cycle 75 kHz logistic tone burst) is centred on the axis of a
*convergent sound channel*: the sound speed is lowest on the axis and grows linearly with the
distance from it,

    c(z) = c_axis + g |z − z_axis|,     c_axis = 1480 m/s, g = 400 (m/s)/m

(:class:`warpsonar.scene.description.ChannelSoundSpeed`; in the scene file
``sound_speed = { type = "channel", ... }``). All four sides are absorbing (CPML layers outside
the domain), so nothing can return the sound but the channel itself: what leaves the domain
through the top or bottom is gone, as in water that goes on for ever.

In ray theory (valid here: the profile's length scale c_axis/g = 3.7 m is 190 wavelengths)
Snell's law keeps c(z)/cos θ(z) constant along a ray, θ measured from the horizontal. A ray
that leaves the axis at θ₀ therefore turns back towards it where c = c_axis / cos θ₀, at the
depth offset

    Δz(θ₀) = (c_axis / g) (1/cos θ₀ − 1)        (``ChannelSoundSpeed.turning_offset``)

and, in a linear profile, follows an arc of a circle of radius c_axis/(g cos θ₀): it reaches that
offset at the range x_t = (c_axis/g) tan θ₀, crosses the axis again at 2 x_t and oscillates
about it for ever. The array's beam (the array factor of §3.2: main lobe between the first
nulls at ±12.8°, first side lobes at ±18.6°, −12.9 dB) is a fan of such rays: the main lobe
should stay within ±Δz(12.8°) = ±94 mm of the axis, the first side lobes should bend back at
±Δz(18.6°) = ±204 mm, reached at x_t = 1.25 m, and rays steeper than 24.0° (which would turn
beyond the 1620 m/s of the domain's top and bottom, 0.35 m from the axis) escape. In
isovelocity water (c = c_axis everywhere, the comparison run) the same rays are straight lines
and the beam spreads as x tan θ: at 1.25 m the main lobe's edge is already 0.28 m from the axis. The
linear channel does not focus perfectly (the axis-to-axis distance 2 x_t grows with θ₀), so
the rays cross each other and build caustics, and the trapped field shows the paper's
"interference and signal strengthening".

This is the tank-scale version of the ocean's SOFAR channel: in water, gradients are ~0.017
(m/s)/m and sound is trapped over thousands of kilometres; here the gradient is scaled up so that
the side lobes turn within 63 wavelengths, which keeps the domain at 2 m × 0.7 m (100 × 35
wavelengths) and the run at seconds.

What it shows
-------------
(a) The sound-speed profile at the left, on the same depth axis as the images, as in the paper.
(b), (c) |p| in the channel at two times, in the paper's style (black = 0, white = the largest
|p|, 40 dB, :func:`warpsonar.processing.log_normalise`), with the channel axis (dashed), the
turning depths ±Δz of the main lobe's edges (the first nulls) and of the first side lobes
(dotted) and the rays of those angles from the array's centre; (d) the same array at the same
time as (c) in isovelocity water, with straight rays. (e), (f) The energy received
(∫p² dt) against depth on two vertical receiver lines, at the side lobes' turning range x_t and
at the far end of the domain, channel against isovelocity.

Printed and returned (measured; the test asserts them):

* the fraction of Σp² of the last snapshot within ±Δz(side lobe) of the axis, channel and
  isovelocity, and the ratio of those band energies (both arrays radiate the same energy);
* the −6 dB half-width of the far-range energy profile, channel and isovelocity, and the
  on-axis gain of the channel;
* the ray-theory checks: the depth of the side-lobe maxima on the line at x_t against
  Δz(18.6°); the depth of the first minimum (the main lobe's edge) on that line, against the
  ray prediction in the channel and x_t tan(12.8°) in isovelocity; and the first −20 dB
  crossing of the far-range profile against Δz(12.8°).

Run it::

    python examples/sound_channel.py            # full size: 20 points per wavelength
    python examples/sound_channel.py --quick    # 8 points per wavelength, same scene

Both write ``sound_channel.png``, ``sound_channel.h5`` and ``sound_channel_isovelocity.h5`` to
``--out`` (default ``examples/output``).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from warpsonar.studies import exact
from warpsonar.processing import log_normalise
from warpsonar.runner import run_scene
from warpsonar.scene import ChannelSoundSpeed, parse_scene

C_AXIS = 1480.0             # m/s on the channel axis
GRADIENT = 400.0            # (m/s) per m on either side of it: c_axis / g = 3.7 m
F0 = 75e3                   # Hz, carrier of the tone burst
LAM = C_AXIS / F0           # 19.7 mm on the axis
COUNT = 9                   # elements, as in the paper
SPACING = LAM / 2           # m, half a wavelength at f0 on the axis
HALF_DEPTH = 0.35           # m: the axis at mid-depth, 0.35 m from the top and bottom layers
RANGE = 2.0                 # m, from the array (x = 0) to the right-hand edge of the domain
MARGIN = 3 * LAM            # m, behind the array, and between the far receivers and the edge
RX_SPACING = 2.5e-3         # m between receivers on each vertical line (about λ/8)

# The two sizes differ only in resolution: the quick scene is the full scene on a coarser grid
# (8 instead of 20 points per wavelength at the top of the pulse's spectrum), so the physics
# asserted by the test is the physics shown at full size. At 8 points per wavelength the whole
# 2 m scene costs about 2 s per run on one core, so no shorter range is needed.
SIZES = {"full": dict(ppw=20), "quick": dict(ppw=8)}

CHANNEL = ChannelSoundSpeed(axis_depth=HALF_DEPTH, c_axis=C_AXIS, gradient=GRADIENT)


def beam_angles() -> dict:
    """The array factor's landmarks at f0 (degrees from broadside): −3 dB edge, first null,
    first side-lobe peak (numerically, from :func:`warpsonar.studies.exact.line_array_factor`)."""
    th = np.linspace(0.0, 40.0, 40001)
    af = exact.line_array_factor(np.radians(th), COUNT, SPACING, F0, C_AXIS)
    half_power = float(th[np.argmax(af < 1 / math.sqrt(2))])
    null = math.degrees(math.asin(C_AXIS / (F0 * COUNT * SPACING)))    # sin θ = λ / (N d)
    beyond = th > null
    side = float(th[beyond][np.argmax(af[beyond])])
    return dict(half_power=half_power, null=null, side=side,
                escape=math.degrees(math.acos(C_AXIS / float(CHANNEL.c_of_z(0.0)))))


def ray_offset(x: np.ndarray, theta_deg: float, channel: bool) -> np.ndarray:
    """Depth offset from the axis (positive down) of the ray leaving the array's centre at
    ``theta_deg`` below the horizontal: a straight line in isovelocity water; in the linear
    channel arcs of a circle of radius R = (c_axis/g)/cos θ₀, alternating sides of the axis every
    2 x_t (x_t = (c_axis/g) tan θ₀), with the largest offset Δz(θ₀)."""
    x = np.asarray(x, dtype=float)
    th = math.radians(abs(theta_deg))
    sign = math.copysign(1.0, theta_deg)
    if not channel:
        return sign * x * math.tan(th)
    big_l = C_AXIS / GRADIENT
    radius, x_t, dz = big_l / math.cos(th), big_l * math.tan(th), CHANNEL.turning_offset(abs(theta_deg))
    phase = np.mod(x, 4 * x_t)
    local = np.mod(phase, 2 * x_t)
    y = dz - (radius - np.sqrt(np.maximum(radius ** 2 - (local - x_t) ** 2, 0.0)))
    return sign * np.where(phase < 2 * x_t, y, -y)


def geometry() -> dict:
    """Receiver lines, duration and snapshot times."""
    ang = beam_angles()
    rise = 0.25 / F0                           # the tone burst's logistic edge width
    t_on, t_off = 20 * rise, 20 * rise + 8 / F0
    t_centre = 0.5 * (t_on + t_off)
    x_turn = C_AXIS / GRADIENT * math.tan(math.radians(ang["side"]))   # side lobes turn here
    x_far = RANGE - MARGIN
    # the far line has seen the whole pulse (its edge decayed to e^-12) by this time; 3 % more
    # for the longer paths of the oblique rays
    duration = 1.03 * (t_off + 12 * rise + x_far / C_AXIS)
    # the last snapshot: the middle of the burst 0.15 m before the right-hand edge, so that its
    # front (8 λ ahead of its tail) is still inside the domain; the first at half that time
    t_snap = t_centre + (RANGE - 0.15) / C_AXIS
    return dict(duration=duration, t_snap=t_snap, x_turn=x_turn, x_far=x_far, t_centre=t_centre)


def scene_toml(ppw: float, channel: bool) -> str:
    """The scene as TOML: the array on the channel axis, two vertical lines of receivers."""
    g = geometry()
    if channel:
        ssp = (f'{{ type = "channel", axis_depth = {HALF_DEPTH!r}, c_axis = {C_AXIS!r}, '
               f'gradient = {GRADIENT!r} }}')
        comment = "# c(z) = c_axis + gradient |z - axis_depth|"
    else:
        ssp, comment = f"{C_AXIS!r}", "# isovelocity water at the channel's axial speed"
    # one receiver every RX_SPACING over the whole depth, the domain's edges left out
    count = int(round(2 * HALF_DEPTH / RX_SPACING)) - 1
    return f"""\
# Seed paper §3.3: a vertical array of nine point sources on the axis of a sound channel.
[domain]
x = [{-MARGIN!r}, {RANGE!r}]          # m; the array at x = 0, a margin behind it
z = [0.0, {2 * HALF_DEPTH!r}]          # m; the channel axis at mid-depth

[water]
sound_speed = {ssp}   {comment}
density = 1000.0

[boundary]                                     # CPML layers outside all four sides: only the
top = "absorbing"                              # channel can trap sound (the defaults of
bottom = "absorbing"                           # [boundary.absorbing]: one wavelength at the top
left = "absorbing"                             # of the spectrum, at least 10 cells; R0 = 1e-6)
right = "absorbing"

[[source_array]]
name = "tx"
centre = [0.0, {HALF_DEPTH!r}]                 # on the channel axis
count = {COUNT}
spacing = {SPACING!r}                          # m, λ/2 at 75 kHz on the axis
orientation = "vertical"
signal = {{ type = "tone-burst", frequency = {F0!r}, cycles = 8 }}

[[receiver_array]]
name = "turn"                                  # where the first side lobes turn (ray theory)
centre = [{g['x_turn']!r}, {HALF_DEPTH!r}]
count = {count}
spacing = {RX_SPACING!r}
orientation = "vertical"

[[receiver_array]]
name = "far"                                   # the far end of the domain
centre = [{g['x_far']!r}, {HALF_DEPTH!r}]
count = {count}
spacing = {RX_SPACING!r}
orientation = "vertical"

[grid]
ppw = {ppw!r}
order = 4
courant = 0.5
interpolation = "cubic"

[time]
duration = {g['duration']!r}

[output]
file = "sound_channel.h5"
snapshot_interval = {0.5 * g['t_snap']!r}      # two snapshots: the burst at 0.9 m and at 1.85 m
"""


def db(a, ref):
    return 10 * np.log10(np.maximum(np.asarray(a) / ref, 1e-30))


def profiles(result) -> dict:
    """Energy received ∫p² dt (Pa² s) against the depth offset from the axis, per line."""
    dt = result.summary.dt
    out = {}
    for line in ("turn", "far"):
        idx = [i for i, n in enumerate(result.receiver_names) if n.startswith(line + "[")]
        pos = result.receiver_positions[idx]
        energy = np.sum(result.receiver_pressure[idx].astype(float) ** 2, axis=1) * dt
        out[line] = dict(x=float(pos[0, 0]), offset=pos[:, 1] - HALF_DEPTH, energy=energy)
    return out


def _crossing(y, e_db, level, side):
    """First offset, going out from the axis on one side (+1 down, −1 up), where e_db falls
    below ``level``; linear interpolation between receivers."""
    order = np.where(side * y >= 0)[0]
    order = order[np.argsort(side * y[order])]
    for a, b in zip(order[:-1], order[1:]):
        if e_db[a] >= level > e_db[b]:
            return float(abs(y[a] + (y[b] - y[a]) * (e_db[a] - level) / (e_db[a] - e_db[b])))
    return float("nan")


def _extremum(y, e_db, side, kind):
    """Offset (abs) of the first local minimum ("min") going out from the axis on one side, or of
    the largest maximum beyond it ("max"); parabolic interpolation through three receivers."""
    order = np.where(side * y >= 0)[0]
    order = order[np.argsort(side * y[order])]
    v = e_db[order]
    k = 0
    while k + 1 < len(v) and v[k + 1] < v[k]:
        k += 1                                               # down to the first minimum
    if kind == "max":
        k = k + int(np.argmax(v[k:]))
    if 0 < k < len(v) - 1:
        y0, y1, y2 = v[k - 1:k + 2]
        shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
        return float(abs(y[order[k]]) + shift * RX_SPACING)
    return float(abs(y[order[k]]))


def analyse(runs) -> dict:
    ang = beam_angles()
    dz_null, dz_side = CHANNEL.turning_offset(ang["null"]), CHANNEL.turning_offset(ang["side"])
    fig = dict(dz_null=dz_null, dz_side=dz_side, theta_null=ang["null"], theta_side=ang["side"],
               theta_half_power=ang["half_power"], theta_escape=ang["escape"])
    band = {}
    for key, result in runs.items():
        sn = result.snapshots
        p2 = sn.pressure[-1].astype(float) ** 2
        inside = np.abs(sn.z - HALF_DEPTH) <= dz_side
        band[key] = float(p2[inside].sum())
        fig[f"band_fraction_{key}"] = band[key] / float(p2.sum())
        prof = profiles(result)
        far, turn = prof["far"], prof["turn"]
        e_far = db(far["energy"], far["energy"].max())
        e_turn = db(turn["energy"], turn["energy"].max())
        fig[f"far_halfwidth_6db_{key}"] = float(np.mean([_crossing(far["offset"], e_far, -6.0, s)
                                                         for s in (-1, 1)]))
        if key == "channel":       # (in isovelocity water the far profile stays above -20 dB)
            fig["far_edge_20db_channel"] = float(np.mean([_crossing(far["offset"], e_far, -20.0, s)
                                                          for s in (-1, 1)]))
        fig[f"turn_first_minimum_{key}"] = float(np.mean([_extremum(turn["offset"], e_turn, s, "min")
                                                         for s in (-1, 1)]))
        fig[f"axis_energy_far_{key}"] = float(far["energy"][np.argmin(np.abs(far["offset"]))])
        fig[f"axis_energy_turn_{key}"] = float(turn["energy"][np.argmin(np.abs(turn["offset"]))])
        if key == "channel":
            fig["turn_side_lobe_depth"] = float(np.mean([_extremum(turn["offset"], e_turn, s, "max")
                                                         for s in (-1, 1)]))
        fig["x_turn"], fig["x_far"] = turn["x"], far["x"]
    fig["band_energy_ratio"] = band["channel"] / band["isovelocity"]
    fig["band_fraction_ratio"] = fig["band_fraction_channel"] / fig["band_fraction_isovelocity"]
    fig["far_width_ratio"] = fig["far_halfwidth_6db_isovelocity"] / fig["far_halfwidth_6db_channel"]
    fig["axis_gain_far_db"] = float(db(fig["axis_energy_far_channel"], fig["axis_energy_far_isovelocity"]))
    fig["axis_gain_turn_db"] = float(db(fig["axis_energy_turn_channel"], fig["axis_energy_turn_isovelocity"]))
    # ray theory at the side lobes' turning range: the main lobe's edge ray (the first null)
    fig["ray_null_offset_turn_channel"] = float(abs(ray_offset(fig["x_turn"], ang["null"], True)))
    fig["ray_null_offset_turn_isovelocity"] = float(fig["x_turn"] * math.tan(math.radians(ang["null"])))
    fig["side_lobe_depth_error"] = fig["turn_side_lobe_depth"] / dz_side - 1
    fig["far_edge_20db_error"] = fig["far_edge_20db_channel"] / dz_null - 1
    # a ray at the null angle from an end element (a = 4 d off the axis) turns at a/cos θ + Δz(θ)
    a = 0.5 * (COUNT - 1) * SPACING
    fig["ray_edge_element_offset"] = a / math.cos(math.radians(ang["null"])) + dz_null
    fig["iso_first_minimum_error"] = (fig["turn_first_minimum_isovelocity"]
                                      / fig["ray_null_offset_turn_isovelocity"] - 1)
    return fig


def make_figure(runs, fig_values, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fv = fig_values
    ang = beam_angles()
    fig = plt.figure(figsize=(12, 13.5), constrained_layout=True)
    gs = fig.add_gridspec(4, 2, width_ratios=[1.0, 9.0], height_ratios=[1, 1, 1, 1.25])
    z_lines = [(0.0, "c", "--", "axis"),
               (fv["dz_null"], "gold", ":", f"±Δz({ang['null']:.1f}°), main-lobe edges"),
               (fv["dz_side"], "orange", ":", f"±Δz({ang['side']:.1f}°), first side lobes")]
    panels = [("channel", 0, "(b) channel"), ("channel", 1, "(c) channel"),
              ("isovelocity", 1, "(d) isovelocity, same time")]
    ssp_axes = []
    for row, (key, snap, label) in enumerate(panels):
        result = runs[key]
        sn = result.snapshots
        i = snap + 1                                  # snapshot 0 is t = 0
        x, z = sn.x, sn.z
        # c(z) at the left, sharing the depth axis
        ax_c = fig.add_subplot(gs[row, 0])
        zz = np.linspace(z[0], z[-1], 400)
        c = CHANNEL.c_of_z(zz) if key == "channel" else np.full_like(zz, C_AXIS)
        ax_c.plot(c, zz, "k-", lw=1.2)
        ax_c.set_ylim(z[-1], z[0])
        ax_c.set_xlim(1470, 1630)
        ax_c.set_xlabel("c (m/s)", fontsize=8)
        ax_c.set_ylabel("z (m)")
        ax_c.tick_params(labelsize=7)
        ax_c.set_title("(a) c(z)" if row == 0 else "c(z)", fontsize=9)
        for off, col, ls, _ in z_lines:
            for s in ((1,) if off == 0 else (-1, 1)):
                ax_c.axhline(HALF_DEPTH + s * off, color="0.5" if col == "c" else col, ls=ls, lw=0.8)
        ssp_axes.append(ax_c)
        ax = fig.add_subplot(gs[row, 1], sharey=ax_c)
        every = max(1, len(z) // 800)                 # at most ~800 rows drawn
        img = log_normalise(sn.pressure[i][::every, ::every], dynamic_range_db=40.0)
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="upper", aspect="equal",
                  extent=(x[0], x[-1], z[-1], z[0]), interpolation="antialiased")
        for off, col, ls, name in z_lines:
            for s in ((1,) if off == 0 else (-1, 1)):
                ax.axhline(HALF_DEPTH + s * off, color=col, ls=ls, lw=0.8,
                           label=name if s == 1 and row == 0 else None)
        xr = np.linspace(0.0, x[-1], 600)
        for th, col in ((ang["null"], "gold"), (ang["side"], "orange")):
            for s in (-1, 1):
                ax.plot(xr, HALF_DEPTH + ray_offset(xr, s * th, key == "channel"), color=col,
                        lw=0.7, alpha=0.6)
        for xl in (fv["x_turn"], fv["x_far"]):
            ax.axvline(xl, color="c", lw=0.5, alpha=0.7)
        ax.plot(result.source_positions[:, 0], result.source_positions[:, 1], "r.", ms=2)
        ax.set_xlim(x[0], x[-1])
        ax.set_ylim(z[-1], z[0])
        ax.set_title(f"{label}: |p| at t = {sn.time[i] * 1e3:.3f} ms "
                     f"(t/Δt = {round(sn.time[i] / result.summary.dt)}), 40 dB; rays from the "
                     f"array at ±{ang['null']:.1f}° and ±{ang['side']:.1f}°", fontsize=9)
        ax.set_xlabel("x (m)")
        if row == 0:
            ax.legend(fontsize=7, loc="lower left", framealpha=0.6)

    sub = gs[3, :].subgridspec(1, 2)
    for col, line in enumerate(("turn", "far")):
        ax = fig.add_subplot(sub[0, col])
        ref = max(profiles(runs[k])[line]["energy"].max() for k in runs)
        for key, colour in (("channel", "C0"), ("isovelocity", "C1")):
            pr = profiles(runs[key])[line]
            ax.plot(pr["offset"] * 1e3, db(pr["energy"], ref), color=colour, lw=1.2, label=key)
        for off, c, ls, name in z_lines[1:]:
            for s in (-1, 1):
                ax.axvline(s * off * 1e3, color=c, ls="--", lw=0.9, label=name if s == 1 else None)
        if line == "turn":
            title = (f"(e) energy ∫p²dt at x = {fv['x_turn']:.3f} m (side lobes turn): side-lobe "
                     f"peaks at ±{1e3 * fv['turn_side_lobe_depth']:.0f} mm,\nray theory "
                     f"±{1e3 * fv['dz_side']:.0f} mm; channel on-axis gain "
                     f"{fv['axis_gain_turn_db']:+.1f} dB")
            iso_null = fv["ray_null_offset_turn_isovelocity"]
            ax.axvline(iso_null * 1e3, color="C1", ls=":", lw=0.8, label=f"x tan {ang['null']:.1f}°")
            ax.axvline(-iso_null * 1e3, color="C1", ls=":", lw=0.8)
        else:
            title = (f"(f) energy at x = {fv['x_far']:.3f} m: −6 dB half-width "
                     f"{1e3 * fv['far_halfwidth_6db_channel']:.0f} mm (channel) vs "
                     f"{1e3 * fv['far_halfwidth_6db_isovelocity']:.0f} mm,\nfirst −20 dB at "
                     f"±{1e3 * fv['far_edge_20db_channel']:.0f} mm (ray Δz "
                     f"{1e3 * fv['dz_null']:.0f} mm); on-axis gain {fv['axis_gain_far_db']:+.1f} dB")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("depth offset from the axis (mm, positive down)")
        ax.set_ylabel("level re the larger maximum (dB)")
        ax.set_ylim(-40, 2)
        ax.set_xlim(-1e3 * HALF_DEPTH, 1e3 * HALF_DEPTH)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower center")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarse grid (seconds)")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    args = parser.parse_args(argv)
    size = SIZES["quick" if args.quick else "full"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    runs, run_seconds, cell_updates = {}, 0.0, 0
    t0 = time.perf_counter()
    for key, stem in (("channel", "sound_channel"), ("isovelocity", "sound_channel_isovelocity")):
        # 1. the scene as TOML text, parsed exactly as a scene file would be
        scene = parse_scene(scene_toml(size["ppw"], key == "channel"), name=f"{stem} scene")
        # 2. run it; the HDF5 file holds both receiver lines, the injected signals, the snapshots
        result = run_scene(scene, output=out / f"{stem}.h5", progress=False, overwrite=True)
        run_seconds += result.summary.wall_seconds
        cell_updates += result.summary.cell_updates
        runs[key] = result
    # 3. the measured figures and the ray-theory references
    figures = analyse(runs)
    png = out / "sound_channel.png"
    make_figure(runs, figures, png)
    wall = time.perf_counter() - t0

    tile = runs["channel"].tile
    figures.update(points_per_wavelength=float(size["ppw"]),
                   nodes=(tile.nz + 1, tile.nx + 1),            # absorbing-layer nodes included
                   layer_cells=tile.pml,                         # (top, bottom, left, right)
                   steps=runs["channel"].summary.steps,
                   steps_isovelocity=runs["isovelocity"].summary.steps,
                   cell_updates=cell_updates,                    # both runs
                   run_seconds=run_seconds,                      # the two time loops alone
                   wall_seconds=wall, png=str(png),              # runs, HDF5, analysis, figure
                   h5=[str(out / "sound_channel.h5"), str(out / "sound_channel_isovelocity.h5")])
    f = figures
    print(f"sound channel ({'quick' if args.quick else 'full'}): c = {C_AXIS:g} + {GRADIENT:g} |z - "
          f"{HALF_DEPTH:g}| m/s, {COUNT} elements at {1e3 * SPACING:.2f} mm, {size['ppw']:g} points "
          f"per wavelength, {tile.nz + 1} x {tile.nx + 1} nodes (layers of {tile.pml[0]} cells "
          f"included), {f['steps']} + {f['steps_isovelocity']} steps in {run_seconds:.1f} s "
          f"({wall:.1f} s in all)")
    print(f"  ray theory: first null {f['theta_null']:.2f} deg -> turns at +-{1e3 * f['dz_null']:.1f} mm; "
          f"first side lobe {f['theta_side']:.2f} deg -> +-{1e3 * f['dz_side']:.1f} mm at x = "
          f"{f['x_turn']:.3f} m; rays beyond {f['theta_escape']:.1f} deg escape")
    print(f"  last snapshot, share of sum p^2 within +-{1e3 * f['dz_side']:.0f} mm: channel "
          f"{f['band_fraction_channel']:.3f}, isovelocity {f['band_fraction_isovelocity']:.3f}; "
          f"band energy channel / isovelocity {f['band_energy_ratio']:.3f}")
    print(f"  far line (x = {f['x_far']:.3f} m): -6 dB half-width {1e3 * f['far_halfwidth_6db_channel']:.1f} mm "
          f"(channel) vs {1e3 * f['far_halfwidth_6db_isovelocity']:.1f} mm (iso), ratio "
          f"{f['far_width_ratio']:.2f}; on-axis gain {f['axis_gain_far_db']:+.2f} dB "
          f"({f['axis_gain_turn_db']:+.2f} dB at x_t)")
    print(f"  side-lobe peaks at x_t: +-{1e3 * f['turn_side_lobe_depth']:.1f} mm vs ray "
          f"{1e3 * f['dz_side']:.1f} mm ({100 * f['side_lobe_depth_error']:+.1f} %)")
    print(f"  main-lobe edge (first minimum) at x_t: channel +-{1e3 * f['turn_first_minimum_channel']:.1f} mm "
          f"(ray {1e3 * f['ray_null_offset_turn_channel']:.1f}, max offset {1e3 * f['dz_null']:.1f}), "
          f"isovelocity +-{1e3 * f['turn_first_minimum_isovelocity']:.1f} mm (x tan = "
          f"{1e3 * f['ray_null_offset_turn_isovelocity']:.1f}, {100 * f['iso_first_minimum_error']:+.1f} %)")
    print(f"  far line, first -20 dB crossing: +-{1e3 * f['far_edge_20db_channel']:.1f} mm vs "
          f"Delta z(null) {1e3 * f['dz_null']:.1f} mm ({100 * f['far_edge_20db_error']:+.1f} %; the edge "
          f"elements' rays reach {1e3 * f['ray_edge_element_offset']:.1f} mm)")
    print(f"  wrote {png} and the two HDF5 files")
    return figures


if __name__ == "__main__":
    main()
