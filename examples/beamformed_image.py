"""A beamformed image from a receiving line array: delay-and-sum focusing on a point scatterer.

The physics
-----------
An active sonar with a receiving line array. A point projector at the centre of a vertical
line of N receivers, half a wavelength apart at the centre frequency (d = λ0/2 = 10 mm at
f0 = 75 kHz in c = 1500 m/s water), transmits a linear FM chirp from 50 to 100 kHz
(bandwidth B = 50 kHz, 0.1 ms long, a Tukey window with 20 % tapered). The target is a small
rigid cylinder (a circle in the 2-D plane), radius a = 5 mm = λ0/4 (ka = 1.6 at f0), in the
water at range R = 0.3 m and θ = 20° below broadside. There is no seabed or surface: all four
sides are absorbing (CPML layers outside the domain), so the field behaves as in unbounded
water (free field). The rigid body is staircased at the grid nodes ([Realistic media]:
first order in its position; a = 2.7 cells at the quick size, 5.3 at full size).

Every element records a time series: first the **direct blast** (the projector is 5 mm from
the two middle elements), then the weak echo from the cylinder. The processing is a sonar
engineer's chain (``warpsonar.processing``):

1. **Matched filter** (pulse compression): each trace is correlated with the transmitted
   chirp (the scene's signal as replica), which compresses the 0.1 ms chirp to a pulse of
   width about 1/B, so the range resolution is the **range cell c/(2B) = 15 mm**. The
   compressed echo peaks at its delay.
2. **Gate**: the direct blast arrives at element k at |r_k − r_T|/c and, compressed, lasts
   ±T (the chirp's length) around that. The traces are zeroed (with a raised-cosine edge of
   one period) before t_gate = max_k |r_k − r_T|/c + T + 1/f0; the echo arrives well after it.
3. **Delay-and-sum focusing** (:func:`warpsonar.processing.focus`) on an (x, z) grid of
   1 mm pixels over the whole domain: for each pixel p, the analytic compressed traces are
   read at the two-way delay τ_k(p) = |p − r_T|/c + |p − r_k|/c (spherical, true distances:
   near-field focusing, no far-field approximation) and summed. |I(p)| is the image, shown in
   dB re its maximum.

What is measured, and why
-------------------------
* The image maximum against the scatterer: its range |p − r_T| and angle from the array
  centre, the errors in range cells c/(2B) and in beam widths λ0/(N d) rad (2/N rad: 7.2° for
  N = 16, 3.6° for N = 32). A delay-and-sum image of a point scatterer peaks at its place to
  within the resolution (one range cell and one beam width). The echo
  comes from the cylinder's lit face, at R − a, so the range is compared with both R and R − a.
* The resolution of the image: the −3 dB extent of the peak along the radial line
  (``range_width_3db``, against the −3 dB width of the replica's own compressed envelope
  times c/2: the chirp's autocorrelation, 0.886 c/(2B) for an untapered chirp) and along the
  arc through the peak (``cross_width_3db``, in degrees, against the array factor).
* The focused beam pattern: the image along the arc through the peak (range fixed, angle
  varying) is, to first order in the element offsets, the array factor of the focused array,
  AF(θ, f) = sin(N u/2)/(N sin(u/2)), u = 2π f d (sin θ − sin θ_s)/c, summed over the
  compressed echo's spectrum Y(f) (a coherent sum at the focal time):
  P(θ) = |∫ Y(f) AF(θ, f) df| / |∫ Y(f) df|, with Y taken from the middle element's
  compressed echo. Its −3 dB width and first side lobe are compared with the image's, and
  with the CW array factor at f0.
* The far-field beams (:func:`warpsonar.processing.delay_and_sum`, plane-wave steering from
  −60° to +60° every 0.25°) of the gated echo: the direction of the strongest beam and its
  −3 dB width. The scatterer is at R = 0.3 m, well inside the Fraunhofer distance 2L²/λ0
  (2.56 m for N = 16, 10.2 m for N = 32; L = N d), so plane-wave beams are defocused: their
  lobe is several times wider than the focused image's (and at N = 32 it no longer points at
  the scatterer). This is why the image is focused.
* The direct blast: the same image without the gate peaks at the array, the blast
  ``blast_over_echo_db`` above the scatterer; with the gate, the brightest pixel within
  ``R/2`` of the projector (``near_array_db``) is far below the scatterer's peak.

What it shows
-------------
``beamformed_image.png``: (a) |p| when the incident chirp has passed the cylinder and its
scattered wave spreads out (log scale, 50 dB, then histogram-equalised: the weak scattered
wave is visible next to the incident one); (b) the compressed envelopes of all N elements
(dB), the direct blast, the gate and the echo; (c) the image without the gate (the blast
dominates); (d) the gated image in dB, the true scatterer and the box of one range cell by
one beam width around it; (e) the arc cut through the peak against the pulsed and CW array
factors; (f) the radial cut against the replica's compressed envelope.

Run it::

    python examples/beamformed_image.py            # full size: N = 32, 16 points per wavelength
    python examples/beamformed_image.py --quick    # N = 16, 8 points per wavelength

It writes ``beamformed_image.png`` and ``beamformed_image.h5`` (the element traces, the
injected chirp, one snapshot) to ``--out`` (default ``examples/output``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from warpsonar.processing import (
                                  delay_and_sum,
                                  envelope,
                                  first_side_lobes,
                                  focus,
                                  histogram_equalise,
                                  log_normalise,
                                  main_lobe,
                                  matched_filter,
                                  )
from warpsonar.runner import run_scene
from warpsonar.scene import parse_scene

C = 1500.0                  # m/s
F0 = 75e3                   # Hz, centre frequency of the chirp
LAM = C / F0                # 20 mm
SPACING = LAM / 2           # m, λ0/2: no grating lobes below 2 f0 at these angles
F_START, F_STOP = 50e3, 100e3      # Hz, the chirp's sweep
BAND = F_STOP - F_START            # B = 50 kHz
LENGTH = 1.0e-4                    # s, T: the chirp's length (TB = 5)
TAPER = 0.2                        # Tukey window, 20 % tapered
RANGE = 0.30                # m, the scatterer's range from the array centre
ANGLE = 20.0                # degrees below broadside
RADIUS = 0.005              # m, λ0/4: a point-like scatterer
MARGIN = 3 * LAM            # m, between the array or the scatterer and the absorbing layers
PIXEL = 0.001               # m, the image grid's spacing
CELL = C / (2 * BAND)       # m, the range cell c/(2B) = 15 mm

SIZES = {
    "full": dict(count=32, ppw=16),
    "quick": dict(count=16, ppw=8),
}


def geometry(count: int) -> dict:
    """The array centre (also the projector), the scatterer, the domain and the times."""
    half = 0.5 * (count - 1) * SPACING
    zc = half + MARGIN                                  # the array's top element MARGIN below z = 0
    th = np.radians(ANGLE)
    sx, sz = RANGE * np.cos(th), zc + RANGE * np.sin(th)
    x0, x1 = -MARGIN, sx + RADIUS + MARGIN
    z1 = max(zc + half, sz + RADIUS) + MARGIN
    elements = np.stack([np.zeros(count), zc + (np.arange(count) - 0.5 * (count - 1)) * SPACING], axis=1)
    far = float(np.max(np.hypot(elements[:, 0] - sx, elements[:, 1] - sz)))
    # the echo has passed the farthest element (its chirp ended) with a margin of 3 periods
    duration = (RANGE + far) / C + LENGTH + 3 / F0
    # the snapshot: the incident chirp's middle 0.06 m beyond the scatterer
    t_snap = (RANGE + 0.06) / C + 0.5 * LENGTH
    return dict(half=half, zc=zc, scatterer=(float(sx), float(sz)), x0=x0, x1=float(x1), z1=float(z1),
                duration=float(duration), t_snap=float(t_snap))


def scene_toml(count: int, ppw: float) -> str:
    g = geometry(count)
    sx, sz = g["scatterer"]
    return f"""\
# A receiving line array, a projector at its centre, a small rigid cylinder in free water.
[domain]
x = [{g['x0']!r}, {g['x1']!r}]          # m; the array at x = 0, the scatterer, a margin of 3 λ0
z = [0.0, {g['z1']!r}]

[water]
sound_speed = {C!r}

[boundary]                                # unbounded water: CPML layers outside all four sides
top = "absorbing"
bottom = "absorbing"
left = "absorbing"
right = "absorbing"

[[object]]
name = "scatterer"
shape = "circle"
centre = [{sx!r}, {sz!r}]                 # R = {RANGE:g} m, {ANGLE:g} degrees below broadside
radius = {RADIUS!r}                        # m, λ0/4
material = "rigid"

[[source]]
name = "projector"
position = [0.0, {g['zc']!r}]             # the array's centre (between its two middle elements)
signal = {{ type = "chirp", f_start = {F_START!r}, f_stop = {F_STOP!r}, length = {LENGTH!r}, taper = {TAPER!r} }}

[[receiver_array]]
name = "rx"
centre = [0.0, {g['zc']!r}]
count = {count}
spacing = {SPACING!r}                      # m, λ0/2 at 75 kHz
orientation = "vertical"                  # elements ordered by increasing z (downwards)

[grid]
ppw = {ppw!r}                              # at the chirp's top (100 kHz)
order = 4
courant = 0.5
interpolation = "cubic"

[time]
duration = {g['duration']!r}

[output]
file = "beamformed_image.h5"
snapshot_interval = {g['t_snap']!r}        # the first snapshot: the scattered wave leaving the cylinder
"""


def gate(t: np.ndarray, t_gate: float) -> np.ndarray:
    """0 before t_gate, a raised-cosine rise over one period at f0, then 1."""
    s = np.clip((t - t_gate) * F0, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * s)


def width_3db(axis: np.ndarray, mag: np.ndarray) -> tuple[float, float]:
    """(peak position, −3 dB width) of a profile |·| sampled on an increasing axis."""
    lobe = main_lobe(axis, 20 * np.log10(np.maximum(mag / mag.max(), 1e-12)), 3.0)
    return lobe.direction, lobe.width


def pulsed_array_factor(theta_deg, theta_s_deg, count, freqs, weights) -> np.ndarray:
    """|Σ_f Y(f) AF(θ, f)| / |Σ_f Y(f)|: the focused array's pattern for an echo of spectrum Y."""
    d = (np.arange(count) - 0.5 * (count - 1)) * SPACING
    du = np.sin(np.radians(theta_deg)) - np.sin(np.radians(theta_s_deg))          # (A,)
    phase = np.exp(2j * np.pi * freqs[None, :, None] * d[None, None, :] * du[:, None, None] / C)
    af = phase.mean(axis=-1)                                                       # (A, F)
    return np.abs(af @ weights) / np.abs(weights.sum())


def cw_array_factor_db(theta_deg, theta_s_deg, count, f) -> np.ndarray:
    u = 2 * np.pi * f * SPACING * (np.sin(np.radians(theta_deg)) - np.sin(np.radians(theta_s_deg))) / C
    with np.errstate(invalid="ignore", divide="ignore"):
        af = np.where(np.abs(np.sin(u / 2)) < 1e-12, 1.0, np.sin(count * u / 2) / (count * np.sin(u / 2)))
    return 20 * np.log10(np.maximum(np.abs(af), 1e-12))


def analyse(result, scene, count: int) -> dict:
    g = geometry(count)
    dt = result.summary.dt
    fs = 1.0 / dt
    t = result.time
    pos = result.receiver_positions
    tx = result.source_positions[0]
    chirp = scene.sources[0].signal
    # 1. pulse compression by the transmitted chirp (peaks at the echo delay)
    y = matched_filter(result.receiver_pressure.astype(float), chirp, fs)
    # 2. the gate: after the compressed direct blast at every element
    t_blast = float(np.max(np.hypot(*(pos - tx).T)) / C)
    t_gate = t_blast + LENGTH + 1 / F0
    yg = y * gate(t, t_gate)[None, :]
    # 3. near-field focusing on the (x, z) grid, gated and not
    xs = np.arange(0.0, g["x1"] + 1e-12, PIXEL)
    zs = np.arange(0.0, g["z1"] + 1e-12, PIXEL)
    img = focus(yg, fs, pos, xs, zs, C, transmitter=tx, t_emit=0.0)
    raw = focus(y, fs, pos, xs, zs, C, transmitter=tx, t_emit=0.0)
    mag, mag_raw = img.magnitude, raw.magnitude
    px, pz = img.peak()
    sx, sz = g["scatterer"]
    r_peak = float(np.hypot(px - tx[0], pz - tx[1]))
    a_peak = float(np.degrees(np.arctan2(pz - tx[1], px - tx[0])))
    beam_width = float(np.degrees(LAM / (count * SPACING)))           # λ0/(N d) rad, in degrees
    gx, gz = np.meshgrid(xs, zs)
    dist = np.hypot(gx - tx[0], gz - tx[1])
    near = dist < 0.5 * RANGE
    rx_raw, rz_raw = raw.peak()
    # 4. cuts through the peak: along the arc (angle) and the radial line (range)
    interp = RegularGridInterpolator((zs, xs), mag, bounds_error=False, fill_value=0.0)
    arc = np.arange(a_peak - 40.0, a_peak + 40.0 + 1e-9, 0.1)
    arc_mag = interp(np.stack([tx[1] + r_peak * np.sin(np.radians(arc)),
                               tx[0] + r_peak * np.cos(np.radians(arc))], axis=1))
    radial = np.arange(r_peak - 0.06, r_peak + 0.06 + 1e-9, 0.0002)
    rad_mag = interp(np.stack([tx[1] + radial * np.sin(np.radians(a_peak)),
                               tx[0] + radial * np.cos(np.radians(a_peak))], axis=1))
    _, range_width = width_3db(radial, rad_mag)
    _, cross_width = width_3db(arc, arc_mag)
    arc_db = 20 * np.log10(np.maximum(arc_mag / arc_mag.max(), 1e-12))
    side = first_side_lobes(arc, arc_db)
    # the replica's compressed envelope: the chirp's autocorrelation, its −3 dB width in range
    rep = chirp(np.arange(int(np.ceil(LENGTH * fs)) + 1) / fs)
    auto = matched_filter(np.concatenate([np.zeros(rep.size), rep, np.zeros(rep.size)]), rep, fs,
                          output="envelope")
    lag = (np.arange(auto.size) - rep.size) / fs * C / 2                # m of range
    _, replica_width = width_3db(lag, auto)
    # the pulsed array factor from the middle element's compressed echo spectrum
    k_mid = count // 2
    tau_mid = (np.hypot(sx - tx[0], sz - tx[1]) - RADIUS + np.hypot(sx - pos[k_mid, 0], sz - pos[k_mid, 1])
               - RADIUS) / C
    win = (t > tau_mid - LENGTH) & (t < tau_mid + LENGTH)
    spec = np.fft.rfft(yg[k_mid] * win)
    freqs = np.fft.rfftfreq(t.size, dt)
    band = (freqs > 0.2 * F0) & (freqs < 2.0 * F0)
    # reference the phase to the envelope peak of that echo, so that Σ Y is its peak value
    t_pk = t[np.argmax(envelope(yg[k_mid] * win))]
    yf = spec[band] * np.exp(2j * np.pi * freqs[band] * t_pk)
    af_theta = np.arange(a_peak - 40.0, a_peak + 40.0 + 1e-9, 0.1)
    af_pulsed = pulsed_array_factor(af_theta, a_peak, count, freqs[band], yf)
    af_pulsed_db = 20 * np.log10(np.maximum(af_pulsed, 1e-12))
    af_cw_db = cw_array_factor_db(af_theta, a_peak, count, F0)
    cw_width = main_lobe(af_theta, af_cw_db, 3.0).width
    pulsed_width = main_lobe(af_theta, af_pulsed_db, 3.0).width
    pulsed_side = first_side_lobes(af_theta, af_pulsed_db)
    cw_side = first_side_lobes(af_theta, af_cw_db)
    # 5. far-field (plane-wave) beams of the gated echo
    angles = np.arange(-60.0, 60.0 + 1e-9, 0.25)
    beams = delay_and_sum(yg, fs, pos, angles, C)
    far_lobe = main_lobe(angles, beams.level_db(), 3.0)
    return dict(
        figures=dict(
            peak_x=px, peak_z=pz, peak_range=r_peak, peak_angle=a_peak,
            scatterer_x=sx, scatterer_z=sz, scatterer_range=RANGE, scatterer_angle=ANGLE,
            range_cell=CELL, beam_width_deg=beam_width,
            range_error=r_peak - RANGE, range_error_face=r_peak - (RANGE - RADIUS),
            range_error_cells=(r_peak - RANGE) / CELL, angle_error_deg=a_peak - ANGLE,
            angle_error_beams=(a_peak - ANGLE) / beam_width,
            position_error=float(np.hypot(px - sx, pz - sz)),
            range_width_3db=range_width, replica_range_width_3db=replica_width,
            chirp_theory_width_3db=0.886 * CELL,
            cross_width_3db=cross_width, cross_width_pulsed_af=pulsed_width, cross_width_cw_af=cw_width,
            side_lobe_db=side.level_db,
            side_lobe_pulsed_af_db=pulsed_side.level_db,
            side_lobe_cw_af_db=cw_side.level_db,
            far_field_direction=far_lobe.direction, far_field_width_3db=far_lobe.width,
            fraunhofer_distance=2 * (count * SPACING) ** 2 / LAM,
            t_gate=t_gate, t_echo_centre=2 * (RANGE - RADIUS) / C,
            blast_over_echo_db=float(20 * np.log10(mag_raw.max() / mag_raw[~near].max())),
            raw_peak_range=float(np.hypot(rx_raw - tx[0], rz_raw - tx[1])),
            near_array_db=float(20 * np.log10(max(mag[near].max(), 1e-300) / mag.max())),
        ),
        y=y, yg=yg, t=t, xs=xs, zs=zs, mag=mag, mag_raw=mag_raw, arc=arc, arc_db=arc_db,
        af_theta=af_theta, af_pulsed_db=af_pulsed_db, af_cw_db=af_cw_db,
        radial=radial, rad_mag=rad_mag, lag=lag, auto=auto, tx=tx, pos=pos)


def make_figure(result, ana, count: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_ = ana["figures"]
    sx, sz = fig_["scatterer_x"], fig_["scatterer_z"]
    tx, pos = ana["tx"], ana["pos"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 9.5), constrained_layout=True)
    # (a) the field
    ax = axes[0, 0]
    sn = result.snapshots
    i = int(np.argmin(np.abs(sn.time - geometry(count)["t_snap"])))
    p = sn.pressure[i]
    img = histogram_equalise(log_normalise(p, dynamic_range_db=50.0))
    ax.imshow(img, cmap="gray", origin="upper", aspect="equal", vmin=0, vmax=1,
              extent=(sn.x[0], sn.x[-1], sn.z[-1], sn.z[0]))
    ax.plot(pos[:, 0], pos[:, 1], "c.", ms=2)
    ax.plot(*tx, "r*", ms=6)
    ax.add_patch(plt.Circle((sx, sz), RADIUS, fill=False, color="orange", lw=1))
    ax.set_title(f"(a) |p| at t = {sn.time[i] * 1e3:.3f} ms (log 50 dB, histogram-equalised)", fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    # (b) compressed envelopes of every element
    ax = axes[0, 1]
    env = envelope(ana["y"], axis=-1)
    db = 20 * np.log10(np.maximum(env / env.max(), 1e-6))
    ax.imshow(db, aspect="auto", origin="lower", cmap="viridis", vmin=-80, vmax=0,
              extent=(ana["t"][0] * 1e3, ana["t"][-1] * 1e3, -0.5, count - 0.5), interpolation="nearest")
    ax.axvline(fig_["t_gate"] * 1e3, color="w", ls="--", lw=1)
    ax.axvline(fig_["t_echo_centre"] * 1e3, color="r", ls=":", lw=1)
    ax.set_title("(b) matched-filter envelopes of the elements (dB, 80 dB);\n"
                 "the gate (dashed) and the echo delay 2(R − a)/c (dotted)", fontsize=9)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("element")
    # (c), (d) the images
    ext = (ana["xs"][0], ana["xs"][-1], ana["zs"][-1], ana["zs"][0])
    for ax, m, label in ((axes[0, 2], ana["mag_raw"], "(c) image without the gate (dB re its max, 50 dB)"),
                         (axes[1, 0], ana["mag"], "(d) image, blast gated out (dB re its max, 50 dB)")):
        im = ax.imshow(20 * np.log10(np.maximum(m / m.max(), 1e-6)), cmap="magma", vmin=-50, vmax=0,
                       origin="upper", aspect="equal", extent=ext)
        ax.plot(pos[:, 0], pos[:, 1], "c.", ms=2)
        ax.add_patch(plt.Circle((sx, sz), RADIUS, fill=False, color="c", lw=0.8))
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        fig.colorbar(im, ax=ax, shrink=0.8, label="dB")
    ax = axes[1, 0]
    # the box of one range cell by one beam width around the scatterer (polar, about the projector)
    th0, bw = np.radians(ANGLE), np.radians(fig_["beam_width_deg"])
    th = np.linspace(th0 - bw, th0 + bw, 50)
    for r in (RANGE - CELL, RANGE + CELL):
        ax.plot(tx[0] + r * np.cos(th), tx[1] + r * np.sin(th), "w-", lw=0.6)
    for a in (th0 - bw, th0 + bw):
        rr = np.array([RANGE - CELL, RANGE + CELL])
        ax.plot(tx[0] + rr * np.cos(a), tx[1] + rr * np.sin(a), "w-", lw=0.6)
    ax.plot(fig_["peak_x"], fig_["peak_z"], "g+", ms=8)
    # (e) the arc cut
    ax = axes[1, 1]
    ax.plot(ana["af_theta"], ana["af_cw_db"], "k--", lw=0.9, label="CW array factor at f0")
    ax.plot(ana["af_theta"], ana["af_pulsed_db"], "-", color="C3", lw=1.0,
            label="pulsed array factor (echo spectrum)")
    ax.plot(ana["arc"], ana["arc_db"], "-", color="C0", lw=1.2, label="image along the arc")
    ax.set_ylim(-40, 3)
    ax.set_xlabel("angle from broadside (degrees)")
    ax.set_ylabel("dB re peak")
    ax.set_title(f"(e) focused beam pattern along the arc r = {fig_['peak_range']:.4f} m:\n−3 dB width "
                 f"{fig_['cross_width_3db']:.2f}° (pulsed AF {fig_['cross_width_pulsed_af']:.2f}°, "
                 f"CW AF {fig_['cross_width_cw_af']:.2f}°)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower center")
    # (f) the radial cut
    ax = axes[1, 2]
    rad = ana["radial"]
    ax.plot((rad - fig_["peak_range"]) * 1e3, 20 * np.log10(np.maximum(ana["rad_mag"] / ana["rad_mag"].max(), 1e-6)),
            color="C0", lw=1.2, label="image along the radial line")
    lag, auto = ana["lag"], ana["auto"]
    ax.plot(lag * 1e3, 20 * np.log10(np.maximum(auto / auto.max(), 1e-6)), "k--", lw=0.9,
            label="replica's compressed envelope (c/2 · lag)")
    ax.axvspan(-CELL * 1e3 / 2, CELL * 1e3 / 2, color="0.9", zorder=0, label="one range cell c/(2B)")
    ax.set_xlim(-60, 60)
    ax.set_ylim(-40, 3)
    ax.set_xlabel("range from the peak (mm)")
    ax.set_ylabel("dB re peak")
    ax.set_title(f"(f) range profile through the peak:\n−3 dB width {fig_['range_width_3db'] * 1e3:.1f} mm "
                 f"(replica {fig_['replica_range_width_3db'] * 1e3:.1f} mm, c/(2B) = {CELL * 1e3:g} mm)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower center")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="16 elements, coarse grid (seconds)")
    parser.add_argument("--out", default="examples/output", help="folder for the PNG and HDF5")
    args = parser.parse_args(argv)
    size = SIZES["quick" if args.quick else "full"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    count = size["count"]
    # 1. the scene as TOML text: a projector, a [[receiver_array]] and the rigid cylinder
    scene = parse_scene(scene_toml(count, size["ppw"]), name="beamformed_image scene")
    # 2. run it and write the HDF5 file (element traces, the injected chirp, the snapshots)
    h5 = out / "beamformed_image.h5"
    result = run_scene(scene, output=h5, progress=False, overwrite=True)
    # 3. matched filter, gate, focus; the cuts and the references
    ana = analyse(result, scene, count)
    wall_analysis = time.perf_counter() - t0
    png = out / "beamformed_image.png"
    make_figure(result, ana, count, png)
    wall = time.perf_counter() - t0
    tile = result.tile
    figures = dict(ana["figures"])
    figures.update(elements=count, points_per_wavelength=float(size["ppw"]),
                   nodes=(tile.nz + 1, tile.nx + 1), layer_cells=tile.pml, steps=result.summary.steps,
                   cell_updates=result.summary.cell_updates, run_seconds=result.summary.wall_seconds,
                   analysis_seconds=wall_analysis, wall_seconds=wall, png=str(png), h5=str(h5))
    f = figures
    print(f"beamformed image ({'quick' if args.quick else 'full'}): {count} elements at {1e3 * SPACING:g} mm, "
          f"scatterer a = {1e3 * RADIUS:g} mm at R = {RANGE:g} m, {ANGLE:g} deg; {size['ppw']:g} points per "
          f"wavelength, {tile.nz + 1} x {tile.nx + 1} nodes, {result.summary.steps} steps in "
          f"{f['run_seconds']:.1f} s ({wall:.1f} s in all)")
    print(f"  image peak at range {f['peak_range']:.4f} m (error {1e3 * f['range_error']:+.1f} mm = "
          f"{f['range_error_cells']:+.2f} cells of {1e3 * CELL:g} mm; {1e3 * f['range_error_face']:+.1f} mm from the "
          f"lit face R - a), angle {f['peak_angle']:.2f} deg (error {f['angle_error_deg']:+.2f} deg = "
          f"{f['angle_error_beams']:+.2f} beam widths of {f['beam_width_deg']:.2f} deg)")
    print(f"  range -3 dB width {1e3 * f['range_width_3db']:.1f} mm (replica "
          f"{1e3 * f['replica_range_width_3db']:.1f} mm, 0.886 c/(2B) = {1e3 * f['chirp_theory_width_3db']:.1f} mm); cross-range -3 dB width "
          f"{f['cross_width_3db']:.2f} deg (pulsed AF {f['cross_width_pulsed_af']:.2f}, CW AF at f0 "
          f"{f['cross_width_cw_af']:.2f}); first side lobe {f['side_lobe_db']:.1f} dB (pulsed AF "
          f"{f['side_lobe_pulsed_af_db']:.1f}, CW {f['side_lobe_cw_af_db']:.1f})")
    print(f"  far-field beams: strongest at {f['far_field_direction']:.2f} deg, -3 dB width "
          f"{f['far_field_width_3db']:.2f} deg (R = {RANGE:g} m, Fraunhofer distance {f['fraunhofer_distance']:.2f} m)")
    print(f"  without the gate the image peaks {1e3 * f['raw_peak_range']:.0f} mm from the projector, "
          f"{f['blast_over_echo_db']:.1f} dB above the scatterer; gated, within R/2 of the array "
          f"{f['near_array_db']:.1f} dB")
    print(f"  wrote {png} and {h5}")
    return figures


if __name__ == "__main__":
    main()
