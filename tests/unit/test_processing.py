"""Signal processing (warpsonar.processing): envelope, matched filter, TVG, beamforming, beam
patterns and noise, each checked against the physics it implements."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from scipy.special import expit

from warpsonar.processing import (
                                  add_noise,
                                  array_factor_db,
                                  beam_pattern,
                                  delay_and_sum,
                                  envelope,
                                  first_side_lobes,
                                  focus,
                                  gaussian_noise,
                                  main_lobe,
                                  matched_filter,
                                  measure_pattern,
                                  plane_wave_delays,
                                  point_angles,
                                  replica_samples,
                                  time_varying_gain,
                                  tvg_gain,
                                  )
from warpsonar.scene.signals import Chirp, ToneBurst

C = 1500.0            # m/s
F0 = 75e3             # Hz, the project's carrier
LAM = C / F0          # 20 mm
ROOT = Path(__file__).resolve().parents[2]
FS = 40 * F0          # 40 samples per period, as finely as a 20-PPW FDTD trace at courant 0.5


def gaussian_pulse(t, t0, sigma, f=F0):
    """exp(−(t−t0)²/(2σ²)) sin(2π f t): for σ f ≫ 1 its analytic envelope is the Gaussian."""
    return np.exp(-((t - t0) ** 2) / (2 * sigma ** 2)) * np.sin(2 * np.pi * f * t)


def test_processing_does_not_import_warp():
    # the processing layer is pure numpy/scipy: usable without Warp
    code = "import sys, warpsonar.processing; sys.exit('warp' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0, done.stderr or "importing warpsonar.processing imported warp"


# ------------------------------------------------------------------------------- envelope

def test_envelope_of_tone_burst_is_its_logistic_envelope():
    # The tone burst's envelope L((t−t_on)/rise) L((t_off−t)/rise) varies slowly against the
    # carrier (rise = f/4), so by Bedrosian's theorem the Hilbert envelope equals it; the
    # residual is the part of the envelope's spectrum beyond f0 (measured 0.27 % of the peak).
    tb = ToneBurst(F0)
    t = np.arange(0.0, 1.5 * tb.support[1], 1 / FS)
    exact = expit((t - tb.t_on) / tb.rise_time) * expit((tb.t_off - t) / tb.rise_time)
    err = np.abs(envelope(tb(t)) - exact).max() / exact.max()
    print(f"tone burst envelope error {100 * err:.3f} % of the peak")
    assert err < 0.01


def test_envelope_of_gaussian_pulse_is_the_gaussian():
    # σ = 2 periods: the Gaussian's spectrum (width 1/(2πσ) = f0/12.6) does not reach 0 Hz,
    # so the analytic envelope is the Gaussian itself, to far better than 1 %.
    t = np.arange(4096) / FS
    t0, sigma = 0.5 * t[-1], 2 / F0
    exact = np.exp(-((t - t0) ** 2) / (2 * sigma ** 2))
    err = np.abs(envelope(gaussian_pulse(t, t0, sigma)) - exact).max()
    assert err < 0.01


# ------------------------------------------------------------------------- matched filter

def _chirp_echo(bandwidth=10e3, f_start=20e3, length=2e-3, fs=400e3, n=4000, n0=1000, a=0.7):
    chirp = Chirp(f_start, f_start + bandwidth, length, taper=0.0)
    h = replica_samples(chirp, fs)
    x = np.zeros(n)
    x[n0:n0 + h.size] = a * h
    return chirp, h, x, fs


def test_matched_filter_peak_is_at_the_echo_start_with_the_echo_amplitude():
    # y[n] = Σ x[n+m] h[m] / Σ h²: an echo a·h starting at n0 peaks at n0 with value a
    _, h, x, fs = _chirp_echo()
    y = matched_filter(x, h, fs)
    assert int(np.argmax(y)) == 1000
    assert y[1000] == pytest.approx(0.7, rel=1e-12)
    z = matched_filter(x, h, fs, output="analytic")
    assert np.iscomplexobj(z) and np.allclose(z.real, y, atol=1e-12)   # Re of analytic = y
    e = matched_filter(x, h, fs, output="envelope")
    assert int(np.argmax(e)) == 1000 and np.allclose(e, np.abs(z))


def test_matched_filter_with_signal_replica_peaks_at_the_delay():
    # a signal replica is sampled from t = 0, so the peak falls at the echo's delay τ (the
    # two-way time of a monostatic echo), whatever the replica's own support
    chirp = Chirp(20e3, 30e3, 2e-3, taper=0.2, delay=1e-4)
    fs, tau = 400e3, 3e-3
    t = np.arange(4000) / fs
    traces = np.stack([chirp(t - tau), 0.5 * chirp(t - tau - 1e-3)])     # 2 traces, axis -1
    y = matched_filter(traces, chirp, fs, axis=-1)
    assert list(np.argmax(y, axis=-1)) == [round(tau * fs), round((tau + 1e-3) * fs)]
    yt = matched_filter(traces.T, chirp, fs, axis=0)                      # time along axis 0
    assert np.allclose(yt.T, y)


def test_matched_filter_compresses_a_chirp_to_c_over_2b():
    # A linear chirp of bandwidth B (rectangular window, TB = 20) compresses to
    # |sinc(B τ)|: the range resolution is c/(2B) (Rayleigh: peak to first null 1/B in time,
    # Skolnik; Richards), and the −3 dB width of a sinc envelope is 0.886/B. We measure the
    # −3 dB width τ₃ of the compressed envelope, convert it to range c τ₃ / 2 and compare
    # with the −3 dB width of the ideal sinc, 0.886 c/(2B), i.e. the resolution
    # Δr = c τ₃ / (2 · 0.886) with c/(2B); the finite TB broadens nothing measurably
    # (measured τ₃ = 0.876/B, Δr = 0.9885 c/(2B)).
    bandwidth = 10e3
    _, h, x, fs = _chirp_echo(bandwidth=bandwidth)
    e = matched_filter(x, h, fs, output="envelope")
    t = np.arange(x.size) / fs
    lobe = main_lobe(t, 20 * np.log10(e / e.max()), 3.0)
    width_range = C * lobe.width / 2
    resolution = width_range / 0.886
    print(f"compressed -3 dB width {lobe.width * bandwidth:.4f}/B -> range {1e3 * width_range:.2f} mm;"
          f" resolution {1e3 * resolution:.2f} mm vs c/(2B) = {1e3 * C / (2 * bandwidth):.2f} mm")
    assert resolution == pytest.approx(C / (2 * bandwidth), rel=0.10)
    assert lobe.direction == pytest.approx(1000 / fs, abs=0.5 / fs)    # at the echo start
    # the first side lobe of the rectangular-window compression is the sinc's, −13.3 dB
    sides = first_side_lobes(t, 20 * np.log10(e / e.max()))
    assert sides.level_db == pytest.approx(-13.26, abs=1.0)


# --------------------------------------------------------------------- time-varying gain

def test_tvg_restores_a_one_over_sqrt_r_decay_exactly():
    # a 2-D (line-source) echo decays as r^−½, r = c t / 2; 20·½·log10 r = 10 log10 r of gain
    # makes it constant, exactly (to rounding), and so does the absorption term for 10^(−αL/20)
    fs, n, alpha = 1e5, 5000, 0.02
    t = np.arange(n) / fs
    r = np.maximum(C * t / 2, C / (2 * fs))           # the gain's own floor, one range sample
    carrier = np.cos(2 * np.pi * 1e3 * t)
    traces = np.stack([carrier / np.sqrt(r), carrier / np.sqrt(r) * 10 ** (-alpha * 2 * r / 20)])
    out = time_varying_gain(traces[:1], fs, C, exponent=0.5)
    assert np.allclose(out[0], carrier, rtol=1e-12, atol=1e-12)
    out = time_varying_gain(traces[1:], fs, C, exponent=0.5, absorption=alpha)
    assert np.allclose(out[0], carrier, rtol=1e-12, atol=1e-12)
    # one-way, r = c t, spherical (n = 1): a 1/r decay
    r1 = np.maximum(C * t, C / fs)
    assert np.allclose(time_varying_gain(1 / r1, fs, C, exponent=1.0, path="one-way"), 1.0)
    g = tvg_gain(n, fs, C, exponent=2.0, r_ref=2.0)   # "40 log r" is 40 dB per decade of range
    i, j = 1000, 100
    assert 20 * np.log10(g[i] / g[j]) == pytest.approx(40 * np.log10(i / j), rel=1e-12)


# --------------------------------------------------------------------------- beamforming

def _line_array(count=16, spacing=LAM / 2, centre=(0.0, 0.3)):
    """A vertical line array (elements along z, increasing): broadside is +x, θ = 0."""
    zk = (np.arange(count) - 0.5 * (count - 1)) * spacing
    return np.stack([np.full(count, centre[0]), centre[1] + zk], axis=1)


def test_delay_and_sum_finds_a_plane_wave_from_20_degrees():
    # the plane wave from 20° is delayed exactly by Δt_k(20°); the beam steered there adds
    # the 16 copies in phase, so the energy peaks at 20° (within 0.5°, the requirement; its
    # −3 dB width is 0.886 λ/(N d cos θ) = 6.75°) and the beam reproduces the pulse
    pos = _line_array()
    t = np.arange(2048) / FS
    t0, sigma = 800 / FS, 2 / F0
    arrival = plane_wave_delays(pos, 20.0, C)[0]
    x = gaussian_pulse(t[None, :] - arrival[:, None], t0, sigma)
    beams = delay_and_sum(x, FS, pos, np.arange(0.0, 40.01, 0.1), C)
    lobe = main_lobe(beams.angles, beams.level_db())
    width = np.degrees(0.886 * LAM / (16 * LAM / 2 * np.cos(np.radians(20))))
    print(f"plane wave from 20 deg: beam at {lobe.direction:.4f} deg, -3 dB width "
          f"{lobe.width:.3f} deg (0.886 lambda/(N d cos) = {width:.3f})")
    assert abs(lobe.direction - 20.0) < 0.5
    assert lobe.width == pytest.approx(width, rel=0.02)
    on = beams.beams[np.argmin(np.abs(beams.angles - 20.0))]
    assert np.abs(on - gaussian_pulse(t, t0, sigma)).max() < 1e-3      # Σ w x / Σ w = pulse
    # apodisation widens the main lobe (Hann), but keeps its direction
    hann = delay_and_sum(x, FS, pos, np.arange(0.0, 40.01, 0.1), C, weights="hann")
    hann_lobe = main_lobe(hann.angles, hann.level_db())
    assert abs(hann_lobe.direction - 20.0) < 0.5 and hann_lobe.width > 1.5 * lobe.width
    # the same data with time along axis 0
    again = delay_and_sum(x.T, FS, pos, [20.0], C, axis=0)
    assert np.allclose(again.beams[0], on)


def test_focus_images_a_point_scatterer_at_its_place():
    # an echo from a point about 0.40 m in range, 8 cm below the array centre, off the grid (inside the array's
    # near field at 2L²/λ = 2.25 m): two-way spherical delays transmitter → p → element k.
    # The focused image must peak within one range cell (the 1 mm grid, far finer than the
    # pulse's c/(2B) ≈ 18 mm) and one beam width (0.886 λ / (N d) = 6.3°) of the point.
    pos = _line_array()
    tx = pos.mean(axis=0)
    point = np.array([0.4037, 0.3812])
    tof = (np.hypot(*(point - tx)) + np.hypot(pos[:, 0] - point[0], pos[:, 1] - point[1])) / C
    t = np.arange(4096) / FS
    sigma = 2 / F0
    x = gaussian_pulse(t[None, :] - tof[:, None], 6 * sigma, sigma) / np.sqrt(tof[:, None])
    xs = np.arange(0.30, 0.50 + 1e-9, 0.001)
    zs = np.arange(0.28, 0.48 + 1e-9, 0.001)
    image = focus(x, FS, pos, xs, zs, C, transmitter=tx, t_emit=6 * sigma)
    px, pz = image.peak()
    cell = 0.001
    beam_width = 0.886 * LAM / (16 * LAM / 2)
    rng_err = np.hypot(px - tx[0], pz - tx[1]) - np.hypot(*(point - tx))
    ang_err = np.arctan2(pz - tx[1], px - tx[0]) - np.arctan2(point[1] - tx[1], point[0] - tx[0])
    print(f"focused peak at ({px:.4f}, {pz:.4f}) m, true ({point[0]}, {point[1]}); range error "
          f"{1e3 * rng_err:.3f} mm, angle error {np.degrees(ang_err):.4f} deg")
    assert abs(rng_err) <= cell and abs(ang_err) <= beam_width
    # passive focusing: the point itself emits (no transmitter term)
    tof1 = np.hypot(pos[:, 0] - point[0], pos[:, 1] - point[1]) / C
    x1 = gaussian_pulse(t[None, :] - tof1[:, None], 6 * sigma, sigma)
    px1, pz1 = focus(x1, FS, pos, xs, zs, C, t_emit=6 * sigma, weights="hann").peak()
    assert np.hypot(px1 - point[0], pz1 - point[1]) <= 2 * cell


# -------------------------------------------------------------------------- beam patterns

def test_pattern_helpers_measure_the_nine_element_array_factor():
    # 9 elements at λ/2, uniform: AF = |sin(9u/2) / (9 sin(u/2))|, u = π sin θ. The exact
    # −3 dB half-width and the first side lobe come from the formula (root and maximum by
    # scipy); the helpers read them off a 0.05° sampled pattern.
    n = 9
    af = lambda u: abs(np.sin(n * u / 2) / (n * np.sin(u / 2)))
    u3 = brentq(lambda u: af(u) - 10 ** (-3 / 20), 1e-9, 2 * np.pi / n)
    width_exact = 2 * np.degrees(np.arcsin(u3 / np.pi))                  # 11.30°
    top = minimize_scalar(lambda u: -af(u), bounds=(2 * np.pi / n, 4 * np.pi / n),
                          method="bounded", options={"xatol": 1e-12})
    side_exact = 20 * np.log10(-top.fun)                                 # −12.90 dB
    angles = np.linspace(-90.0, 90.0, 3601)
    figures = measure_pattern(angles, array_factor_db(angles, n, LAM / 2, F0, C))
    print(f"9-element AF: width {figures.width_3db:.4f} (exact {width_exact:.4f}) deg, side lobe "
          f"{figures.side_lobe_db:.4f} (exact {side_exact:.4f}) dB")
    assert abs(figures.direction) < 1e-6
    assert figures.width_3db == pytest.approx(width_exact, abs=0.01)
    assert figures.side_lobe_db == pytest.approx(side_exact, abs=0.01)
    assert figures.sides.right_angle == pytest.approx(np.degrees(np.arcsin(top.x / np.pi)), abs=0.01)
    # steering moves the main lobe to 20°; Chebyshev weights set the side-lobe level (30 dB)
    assert measure_pattern(angles, array_factor_db(angles, n, LAM / 2, F0, C, steer=20.0)
                           ).direction == pytest.approx(20.0, abs=1e-3)
    cheb = measure_pattern(angles, array_factor_db(angles, n, LAM / 2, F0, C,
                                                   weights=("chebwin", 30)))
    assert cheb.side_lobe_db == pytest.approx(-30.0, abs=0.05)


def test_beam_pattern_from_traces_matches_the_array_factor():
    # far-field traces of a 40-cycle tone burst from 9 elements (plane-wave delays): the
    # pulse is narrow-band (±f0/40), so its energy pattern is AF(θ, f0)² to within 0.3 dB
    # above −20 dB (measured 0.17 dB; band averaging fills the nulls below that)
    n, d = 9, LAM / 2
    tb = ToneBurst(F0, cycles=40)
    angles = np.arange(-60.0, 60.01, 1.0)
    dk = (np.arange(n) - (n - 1) / 2) * d
    t = np.arange(0.0, tb.support[1] + 2e-4, 1 / FS)
    p = np.array([sum(tb(t - 1e-4 + dd * np.sin(np.radians(a)) / C) for dd in dk) for a in angles])
    pattern = beam_pattern(p, FS, angles)
    ref = array_factor_db(angles, n, d, F0, C)
    above = ref > -20
    assert np.abs(pattern.level_db - ref)[above].max() < 0.3
    assert beam_pattern(p, FS, angles, measure="peak").level_db.max() == 0.0
    # point_angles: receivers on an arc around the centre have the arc's angles
    centre = np.array([0.0, 0.5])
    pts = centre + np.stack([np.cos(np.radians(angles)), np.sin(np.radians(angles))], axis=1)
    assert np.allclose(point_angles(pts, centre), angles)


# ---------------------------------------------------------------------------------- noise

def test_noise_has_the_requested_snr_and_is_reproducible():
    # SNR = 10 log10(P_s / σ²); 2·10⁵ Gaussian samples estimate σ² to 0.3 % (0.014 dB), so the
    # measured SNR is within 0.2 dB; band-limited noise is scaled by the filter's
    # white-noise gain, so its variance is also σ² (2·10⁴ independent samples in 10 kHz)
    fs, n = 1e5, 200_000
    t = np.arange(n) / fs
    x = np.sin(2 * np.pi * 5e3 * t) * (t < 0.5 * t[-1])        # silent for half the record
    for reference, ps in (("mean", np.mean(x ** 2)), ("peak", np.max(x ** 2))):
        for band in (None, (10e3, 20e3)):
            r = add_noise(x, fs, 10.0, 1234, reference=reference, band=band)
            snr = 10 * np.log10(ps / np.mean(r.noise ** 2))
            print(f"reference {reference}, band {band}: measured SNR {snr:.3f} dB (asked 10)")
            assert abs(snr - 10.0) < 0.2
            assert np.array_equal(r.data, x + r.noise)
    a = add_noise(x, fs, 0.0, 7).noise
    assert np.array_equal(a, add_noise(x, fs, 0.0, 7).noise)                # bit for bit
    assert not np.allclose(a, add_noise(x, fs, 0.0, 8).noise)
    # band-limited: ≥ 90 % of the power in the band (Butterworth 4, forwards-backwards)
    w = gaussian_noise(n, fs, 1.0, 99, band=(10e3, 20e3))
    spec = np.abs(np.fft.rfft(w)) ** 2
    f = np.fft.rfftfreq(n, 1 / fs)
    in_band = spec[(f >= 10e3) & (f <= 20e3)].sum() / spec.sum()
    print(f"band-limited noise: {100 * in_band:.1f} % of the power in 10-20 kHz")
    assert in_band >= 0.90
    assert np.array_equal(w, gaussian_noise(n, fs, 1.0, 99, band=(10e3, 20e3)))


# --------------------------------------------------------------------------- bad arguments

@pytest.mark.parametrize("call, name", [
    (lambda: matched_filter(np.ones(10), np.ones(3), -1.0), "fs"),
    (lambda: matched_filter(np.ones(10), np.zeros(3), 1e3), "replica"),
    (lambda: matched_filter(np.ones(10), np.ones(3), 1e3, output="complex"), "output"),
    (lambda: matched_filter(np.ones(10), np.ones(3), 1e3, axis=2), "axis"),
    (lambda: matched_filter([np.nan, 1.0], np.ones(3), 1e3), "data"),
    (lambda: time_varying_gain(np.ones(10), 1e3, 0.0), "c"),
    (lambda: time_varying_gain(np.ones(10), 1e3, C, path="round-trip"), "path"),
    (lambda: time_varying_gain(np.ones(10), 1e3, C, absorption=-1.0), "absorption"),
    (lambda: delay_and_sum(np.ones((3, 10)), 1e3, np.zeros((4, 2)), [0.0], C), "positions"),
    (lambda: delay_and_sum(np.ones((3, 10)), 1e3, np.zeros((3, 3)), [0.0], C), "positions"),
    (lambda: delay_and_sum(np.ones((3, 10)), 1e3, np.zeros((3, 2)), [0.0], C,
                           weights="nonsense"), "weights"),
    (lambda: delay_and_sum(np.ones((3, 10)), 1e3, np.zeros((3, 2)), [0.0], C,
                           weights=[1.0, 1.0]), "weights"),
    (lambda: focus(np.ones((3, 10)), 1e3, np.zeros((3, 2)), [0.0], [0.0], C,
                   transmitter=[1.0]), "transmitter"),
    (lambda: beam_pattern(np.ones((3, 10)), 1e3, [0.0, 1.0]), "angles"),
    (lambda: beam_pattern(np.ones((3, 10)), 1e3, [0.0, 1.0, 2.0], measure="rms"), "measure"),
    (lambda: array_factor_db([0.0], 0, 0.01, F0, C), "count"),
    (lambda: main_lobe([0.0, 2.0, 1.0], [0.0, -1.0, -2.0]), "angles"),
    (lambda: main_lobe([0.0, 1.0, 2.0], [-1.0, 0.0, -1.0]), "level_db"),
    (lambda: add_noise(np.ones(10), 1e3, 10.0, None), "seed"),
    (lambda: add_noise(np.ones(10), 1e3, 10.0, 1, reference="rms"), "reference"),
    (lambda: add_noise(np.ones(100), 1e3, 10.0, 1, band=(100.0, 600.0)), "band"),
    (lambda: add_noise(np.zeros(10), 1e3, 10.0, 1), "data"),
    (lambda: add_noise(np.ones(10), 1e3, float("inf"), 1), "snr_db"),
    (lambda: gaussian_noise((10,), 1e3, 1.0, 1, order=0), "order"),
])
def test_bad_arguments_raise_value_error_naming_them(call, name):
    # every refusal is a ValueError (SceneError) whose sentence names the argument at fault
    with pytest.raises(ValueError, match=name):
        call()
