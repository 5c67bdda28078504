"""The seed paper's sonar array (§3.2, figure 2): the beam of nine point sources in a line.

The physics
-----------
Nine point sources in a vertical line, half a wavelength apart at the carrier (d = λ/2 = 10 mm
at 75 kHz in c = 1500 m/s water), each emit the same 8-cycle logistic tone burst. Their waves
add in phase along broadside (horizontally, away from the array on both sides) and partly
cancel elsewhere, so the field forms a *beam*: a main lobe that propagates horizontally, with
weaker side lobes diverging from it (the paper's figure 2). All four sides are absorbing
(CPML layers outside the domain), so the domain need only enclose the array and the receivers'
arc, with a margin of three wavelengths: the field behaves as in unbounded water.

For a continuous wave of frequency f the far-field pattern of N equal elements at spacing d
is the array factor

    AF(θ) = |sin(N u/2) / (N sin(u/2))|,   u = 2π f d sin(θ) / c,

(:func:`warpsonar.studies.exact.line_array_factor`) with θ measured from broadside. For N = 9,
d = λ/2 at f0: a −3 dB main-lobe width of 11.3°, first nulls at ±12.8° and first side lobes
of −12.9 dB at ±18.6°. Two things make the FDTD pattern differ from AF(θ) at f0, and both
are physics, not numerical error:

* **A pulse is not a single frequency.** The tone burst has a band of about ±f0/8 (more at
  its sharp logistic edges), and the pattern measured from a pulse is the band average of
  AF(θ, f) weighted by the pulse spectrum. The main lobe and the side-lobe peaks barely
  change, but the nulls, whose angles move with frequency, are filled in: about −17 to
  −25 dB instead of −∞. The *peak* of the envelope fills them even more, because at the pulse's
  edges only some elements' contributions overlap and cannot cancel.
* **A point source in 2-D is a line source.** The element response is the 2-D Green's
  function, whose far field has the same directivity as a 3-D point (so the array factor
  holds) but whose time response has a 1/√t tail and a √f spectral tilt. The receivers are
  also at a finite range R (several array lengths; full size at 1.5 times the Fraunhofer
  distance 2L²/λ, quick size below it), so the side lobes are not yet fully formed.

So the measured pattern is compared with two references: the CW array factor at f0 (the textbook
narrow-band pattern), and the *exact pulsed* pattern obtained by
summing the exact 2-D free-field response of every element at every receiver
(:func:`warpsonar.studies.exact.free_field_2d_freq`) and processing those traces exactly like the
FDTD ones. The second agrees with the FDTD to a few tenths of a dB, everywhere; the first
differs mainly at the nulls.

What it shows
-------------
(a) |p| at one instant over the whole domain (log scale, 40 dB, black = 0): the beam leaving
the array towards the receivers, the main lobe horizontal, side lobes diverging; the receivers
on their arc. (The mirror-image beam towards −x runs into the left layer; the array's centre is
a margin away from it.) (b) The
same with the beam steered 20° downwards (``steer = 20.0``: element k is delayed by
s_k sin(20°)/c). (c), (d) The pattern at range R from −60° to +60°: the RMS of each receiver's
trace over the pulse (the measured beam pattern), its peak envelope, the exact pulsed
pattern and AF(θ) at f0, normalised to broadside (to the steering angle for (d)).

Printed and returned: the −3 dB width and the first side-lobe level, measured and analytic,
the largest difference from the exact pulsed pattern (dB, where that is above −30 dB), and
the steered beam's measured angle.

Run it::

    python examples/sonar_array.py            # full size: 20 points per wavelength, R = 1 m
    python examples/sonar_array.py --quick    # 8 points per wavelength, R = 0.5 m

It writes ``sonar_array.png``, ``sonar_array.h5`` and ``sonar_array_steered.h5`` to ``--out``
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

C = 1500.0                  # m/s
F0 = 75e3                   # Hz, carrier of the tone burst
LAM = C / F0                # 20 mm
COUNT = 9                   # elements, as in the paper
SPACING = LAM / 2           # m, half a wavelength at f0: no grating lobes
STEER = 20.0                # degrees below broadside, for the steered panel
THETA_MAX = 60.0            # receivers from −60° to +60° from broadside
MARGIN = 3 * LAM            # m, between the array or the receivers and the absorbing layers

SIZES = {
    "full": dict(ppw=20, radius=1.0, step_deg=1.0),     # R = 1 m = 12 array lengths
    "quick": dict(ppw=8, radius=0.5, step_deg=1.0),     # R = 0.5 m, coarse grid
}


def geometry(radius: float) -> dict:
    """Duration, domain extent and snapshot time for receivers at ``radius``."""
    rise = 0.25 / F0                           # the tone burst's logistic edge width
    t_on, t_off = 20 * rise, 20 * rise + 8 / F0
    half_array = 0.5 * (COUNT - 1) * SPACING
    max_delay = 2 * half_array * np.sin(np.radians(STEER)) / C
    # the last receiver has seen the whole pulse (its edge has decayed to e^-12) by:
    duration = t_off + 12 * rise + (radius + half_array) / C + max_delay
    # the domain: the array (at x = 0) and the receivers' arc (x = R cos θ, z − z_c = R sin θ)
    # plus MARGIN; the absorbing layers lie outside it. (Before absorbing sides, rigid and
    # pressure-release edges had to be c·duration / 2 away: 2.3 x 2.4 m at full size.)
    x0, x1 = -MARGIN, radius + MARGIN
    half_z = max(radius * np.sin(np.radians(THETA_MAX)), half_array) + MARGIN
    # the snapshot: the middle of the pulse at 0.8 R
    t_snap = 0.5 * (t_on + t_off) + 0.5 * max_delay + 0.8 * radius / C
    return {k: float(v) for k, v in dict(duration=duration, x0=x0, x1=x1, half_z=half_z,
                                         t_snap=t_snap, t_centre=0.5 * (t_on + t_off)).items()}


def scene_toml(ppw: float, radius: float, step_deg: float, steer: float | None) -> str:
    """The scene as TOML: one [[source_array]] and a [[receiver]] every step_deg on an arc."""
    g = geometry(radius)
    zc = g["half_z"]                          # the array's centre, mid-depth of the domain
    steer_line = f"steer = {steer!r}                      # degrees, positive = downwards" if steer else ""
    lines = [f"""\
# Seed paper §3.2: a vertical line of nine point sources in isovelocity water.
[domain]
x = [{g['x0']!r}, {g['x1']!r}]       # m; the array at x = 0, the receivers' arc, a margin
z = [0.0, {2 * zc!r}]

[water]
sound_speed = {C!r}

[boundary]                                     # unbounded water: CPML layers outside all four
top = "absorbing"                              # sides (the defaults of [boundary.absorbing]:
bottom = "absorbing"                           # one wavelength at the top of the spectrum, at
left = "absorbing"                             # least 10 cells; R0 = 1e-6, kappa_max = 2)
right = "absorbing"

[[source_array]]
name = "tx"
centre = [0.0, {zc!r}]
count = {COUNT}
spacing = {SPACING!r}                          # m, λ/2 at 75 kHz
orientation = "vertical"                       # the line points down (+z)
signal = {{ type = "tone-burst", frequency = {F0!r}, cycles = 8 }}
{steer_line}
"""]
    # receivers on an arc of radius R about the array's centre, θ from broadside, positive
    # downwards (towards +z, the direction the array's orientation points)
    for theta in np.arange(-THETA_MAX, THETA_MAX + 1e-9, step_deg):
        th = np.radians(theta)
        x, z = float(radius * np.cos(th)), float(zc + radius * np.sin(th))
        lines.append(f'[[receiver]]\nname = "theta{theta:+.1f}"\nposition = [{x!r}, {z!r}]\n')
    lines.append(f"""\
[grid]
ppw = {ppw!r}
order = 4
courant = 0.5
interpolation = "cubic"

[time]
duration = {g['duration']!r}

[output]
file = "sonar_array.h5"
snapshot_interval = {g['t_snap']!r}             # one snapshot, the pulse at 0.8 R
""")
    return "\n".join(lines)


def exact_traces(result) -> np.ndarray:
    """Exact 2-D free-field traces at every receiver: the sum over elements of the exact
    line-source response to the signal each element injected (delays included)."""
    dt = result.summary.dt
    out = np.zeros_like(result.receiver_pressure, dtype=float)
    for j, rec in enumerate(result.receiver_positions):
        for k, src in enumerate(result.source_positions):
            r = float(np.hypot(*(rec - src)))
            out[j] += exact.free_field_2d_freq(result.source_signal[k], dt, r, C)
    return out


def db(a: np.ndarray, ref: float) -> np.ndarray:
    return 20 * np.log10(np.maximum(a / ref, 1e-12))


def main_lobe(theta: np.ndarray, level_db: np.ndarray) -> tuple[float, float, int]:
    """(peak angle by parabolic interpolation, −3 dB width by linear interpolation, peak index)."""
    i = int(np.argmax(level_db))
    peak = theta[i]
    if 0 < i < len(theta) - 1:
        y0, y1, y2 = level_db[i - 1:i + 2]
        peak = theta[i] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (theta[1] - theta[0])
    top = level_db[i]

    def cross(step):
        k = i
        while 0 <= k + step < len(theta) and level_db[k + step] > top - 3.0:
            k += step
        a, b = level_db[k] - (top - 3.0), level_db[k + step] - (top - 3.0)
        return theta[k] + (theta[k + step] - theta[k]) * a / (a - b)

    return float(peak), float(cross(+1) - cross(-1)), i


def first_side_lobes(theta: np.ndarray, level_db: np.ndarray) -> list[float]:
    """Level (dB) of the first local maximum beyond the first minimum on each side of the
    main lobe (parabolic interpolation through the three samples around it)."""
    i0 = int(np.argmax(level_db))
    levels = []
    for step in (-1, +1):
        k = i0
        while 0 <= k + step < len(theta) and level_db[k + step] < level_db[k]:
            k += step                                          # down to the first minimum
        while 0 <= k + step < len(theta) and level_db[k + step] > level_db[k]:
            k += step                                          # up to the first side lobe
        if 0 < k < len(theta) - 1:
            y0, y1, y2 = level_db[k - 1:k + 2]
            levels.append(float(y1 - (y0 - y2) ** 2 / (8 * (y0 - 2 * y1 + y2))))
    return levels


def analyse(result, steer: float | None) -> dict:
    """Beam pattern of one run: FDTD and exact pulsed (RMS and peak envelope), and AF(θ)."""
    names = result.receiver_names
    theta = np.array([float(n[len("theta"):]) for n in names])
    p = result.receiver_pressure
    p_ex = exact_traces(result)
    # the measured beam pattern: the RMS of each trace over the pulse (the energy the pulse
    # delivers at that angle; by Parseval the band average of |AF(θ, f)|² over the spectrum)
    rms, rms_ex = np.sqrt(np.mean(p ** 2, axis=1)), np.sqrt(np.mean(p_ex ** 2, axis=1))
    peak_env = envelope(p, axis=-1).max(axis=1)
    # normalise to broadside, or to the steering angle for the steered beam
    ref = int(np.argmin(np.abs(theta - (steer or 0.0))))
    pattern = {"rms": db(rms, rms[ref]), "rms_exact": db(rms_ex, rms_ex[ref]),
               "peak": db(peak_env, peak_env[ref])}
    delays = None if not steer else exact.steering_delays(COUNT, SPACING, np.radians(steer), C)
    fine = np.linspace(-THETA_MAX, THETA_MAX, 12001)
    af = db(exact.line_array_factor(np.radians(fine), COUNT, SPACING, F0, C, delays=delays), 1.0)
    angle, width, _ = main_lobe(theta, pattern["rms"])
    angle_af, width_af, _ = main_lobe(fine, af)
    side = first_side_lobes(theta, pattern["rms"])
    side_peak = first_side_lobes(theta, pattern["peak"])
    side_af = first_side_lobes(fine, af)
    above = pattern["rms_exact"] > -30.0
    return dict(theta=theta, pattern=pattern, fine=fine, af=af,
                beam_angle=angle, beam_angle_af=angle_af,
                width_3db=width, width_3db_af=width_af,
                side_lobe_db=float(np.mean(side)), side_lobe_peak_env_db=float(np.mean(side_peak)),
                side_lobe_af_db=float(np.mean(side_af)),
                max_diff_exact_db=float(np.max(np.abs(pattern["rms"] - pattern["rms_exact"])[above])))


def make_figure(runs, radius, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 9.5), constrained_layout=True,
                             gridspec_kw=dict(height_ratios=[1.15, 1.0]))
    for col, (label, result, ana, steer) in enumerate(runs):
        sn = result.snapshots
        i = len(sn.time) - 1                               # the snapshot at 0.8 R
        ax = axes[0, col]
        # the whole domain (the snapshots leave out the absorbing layers)
        xs, zs = sn.x, sn.z
        every = max(1, len(zs) // 1200)                     # at most ~1200 rows drawn
        img = log_normalise(sn.pressure[i][::every, ::every], dynamic_range_db=40.0)
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="upper", aspect="equal",
                  extent=(xs[0], xs[-1], zs[-1], zs[0]), interpolation="antialiased")
        ax.plot(result.source_positions[:, 0], result.source_positions[:, 1], "r.", ms=2)
        ax.plot(result.receiver_positions[:, 0], result.receiver_positions[:, 1], "c.", ms=1.5)
        ax.set_title(f"({'ab'[col]}) {label}: |p| at t = {sn.time[i] * 1e3:.3f} ms "
                     f"(t/Δt = {round(sn.time[i] / result.summary.dt)}), 40 dB", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")

        ax = axes[1, col]
        th, pat = ana["theta"], ana["pattern"]
        ax.plot(ana["fine"], ana["af"], "k--", lw=0.9, label="array factor AF(θ) at f0 (CW)")
        ax.plot(th, pat["rms_exact"], "-", color="C3", lw=1.0, label="exact pulsed (RMS)")
        ax.plot(th, pat["rms"], "o", color="C0", ms=3, label="FDTD (RMS over the pulse)")
        ax.plot(th, pat["peak"], "x", color="C2", ms=3, label="FDTD (peak envelope)")
        ax.axhline(-3.0, color="0.6", lw=0.6, ls=":")
        ax.set_ylim(-40, 3)
        ax.set_xlim(-THETA_MAX, THETA_MAX)
        ax.set_xlabel("angle from broadside θ (degrees, positive downwards)")
        ax.set_ylabel("level re beam axis (dB)")
        ax.set_title(f"({'cd'[col]}) {label}, R = {radius:g} m: −3 dB width "
                     f"{ana['width_3db']:.1f}° (AF {ana['width_3db_af']:.1f}°),\nfirst side lobe "
                     f"{ana['side_lobe_db']:.1f} dB (AF {ana['side_lobe_af_db']:.1f} dB)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower center")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarse grid, shorter range (seconds)")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    args = parser.parse_args(argv)
    size = SIZES["quick" if args.quick else "full"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    runs, figures = [], {}
    run_seconds = 0.0
    t0 = time.perf_counter()
    for steer, stem, label in ((None, "sonar_array", "broadside"),
                               (STEER, "sonar_array_steered", f"steered {STEER:g}°")):
        # 1. the scene as TOML text: a [[source_array]] and the arc of [[receiver]]s
        scene = parse_scene(scene_toml(size["ppw"], size["radius"], size["step_deg"], steer),
                            name=f"{stem} scene")
        # 2. run it and write the HDF5 file (receivers, injected signals, the snapshot)
        result = run_scene(scene, output=out / f"{stem}.h5", progress=False, overwrite=True)
        run_seconds += result.summary.wall_seconds
        # 3. the beam pattern from the receiver traces, and the references
        ana = analyse(result, steer)
        runs.append((label, result, ana, steer))
        key = "" if steer is None else "steered_"
        for name in ("beam_angle", "beam_angle_af", "width_3db", "width_3db_af", "side_lobe_db",
                     "side_lobe_peak_env_db", "side_lobe_af_db", "max_diff_exact_db"):
            figures[key + name] = ana[name]
    wall = time.perf_counter() - t0
    png = out / "sonar_array.png"
    make_figure(runs, size["radius"], png)

    tile = runs[0][1].tile
    figures.update(points_per_wavelength=float(size["ppw"]), radius=size["radius"],
                   nodes=(tile.nz + 1, tile.nx + 1),           # absorbing-layer nodes included
                   layer_cells=tile.pml,                        # (top, bottom, left, right)
                   steps=runs[0][1].summary.steps,
                   cell_updates=sum(r.summary.cell_updates for _, r, _, _ in runs),   # both runs
                   run_seconds=run_seconds,                     # the two time loops alone
                   wall_seconds=wall, png=str(png),             # runs, HDF5 and the analysis
                   h5=[str(out / "sonar_array.h5"), str(out / "sonar_array_steered.h5")])
    print(f"sonar array ({'quick' if args.quick else 'full'}): {COUNT} elements at "
          f"{1e3 * SPACING:g} mm, receivers at R = {size['radius']:g} m, {size['ppw']:g} points per "
          f"wavelength, {tile.nz + 1} x {tile.nx + 1} nodes (layers of {tile.pml[0]} cells included), "
          f"2 runs of {runs[0][1].summary.steps} steps in {run_seconds:.1f} s ({wall:.1f} s with the analysis)")
    print(f"  -3 dB width: measured {figures['width_3db']:.2f} deg, array factor "
          f"{figures['width_3db_af']:.2f} deg")
    print(f"  first side lobe: measured {figures['side_lobe_db']:.2f} dB (RMS), "
          f"{figures['side_lobe_peak_env_db']:.2f} dB (peak envelope), array factor "
          f"{figures['side_lobe_af_db']:.2f} dB")
    print(f"  max |FDTD - exact pulsed| above -30 dB: {figures['max_diff_exact_db']:.2f} dB")
    print(f"  steered {STEER:g} deg: beam at {figures['steered_beam_angle']:.2f} deg "
          f"(array factor {figures['steered_beam_angle_af']:.2f}), -3 dB width "
          f"{figures['steered_width_3db']:.2f} deg (AF {figures['steered_width_3db_af']:.2f}), "
          f"max |FDTD - exact| {figures['steered_max_diff_exact_db']:.2f} dB")
    print(f"  wrote {png} and the two HDF5 files")
    return figures


if __name__ == "__main__":
    main()
