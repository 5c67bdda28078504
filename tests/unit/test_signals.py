"""Source signals: the reference definitions, spectral edges, files and bad input."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.scene.signals import (CW, Chirp, Ricker, Samples, Scaled, Signal, ToneBurst,
                                     signal_from_table)

REFERENCE = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference"


@pytest.fixture(scope="module")
def ref():
    if not REFERENCE.is_dir():
        pytest.skip(f"reference folder {REFERENCE} is absent")
    sys.path.insert(0, str(REFERENCE))
    try:
        import ref_free2d
    finally:
        sys.path.remove(str(REFERENCE))
    return ref_free2d


F = 75e3


# ------------------------------------------------------------------ reference definitions

@pytest.mark.parametrize("kw, refkw", [
    ({}, {}),
    ({"cycles": 4}, {"n_per": 4}),
    ({"cycles": 8, "rise": 1e-6, "delay": 5e-5, "phase": 0.7},
     {"n_per": 8, "rise": 1e-6, "t_on": 5e-5, "phase": 0.7}),
])
def test_tone_burst_matches_reference(ref, kw, refkw):
    s = ToneBurst(F, **kw)
    t = np.linspace(-1e-5, s.support[1] * 1.1, 5001)
    expected = ref.tone_burst(t, F, **refkw)
    assert np.max(np.abs(s(t) - expected)) <= 1e-14
    # the reference's support end is ours too
    supkw = {k: v for k, v in refkw.items() if k != "phase"}
    assert s.support[1] == pytest.approx(ref.tone_burst_support(F, **supkw)[1], rel=1e-15)


def test_ricker_matches_reference(ref):
    t = np.linspace(-1e-5, 1e-4, 4001)
    # our default t0 is 2/f (the reference's default 1.5/f starts with a jump)
    assert np.max(np.abs(Ricker(F)(t) - ref.ricker(t, F, 2 / F))) <= 1e-14
    assert np.max(np.abs(Ricker(F, delay=3e-5)(t) - ref.ricker(t, F, 3e-5))) <= 1e-14
    assert abs(Ricker(F)(0.0)) < 1e-12


def test_amplitude_scales():
    t = np.linspace(0, 3e-4, 999)
    np.testing.assert_allclose(ToneBurst(F, amplitude=2.5)(t), 2.5 * ToneBurst(F)(t), rtol=0,
                               atol=1e-15)


# ------------------------------------------------------------------ support

@pytest.mark.parametrize("sig", [ToneBurst(F), ToneBurst(F, cycles=3, rise=2e-6),
                                 Ricker(F), Ricker(F, delay=1e-4)])
def test_support_is_where_signal_lives(sig):
    a, b = sig.support
    t = np.linspace(a, b, 20001)
    peak = np.max(np.abs(sig(t)))
    outside = np.concatenate([np.linspace(a - 1e-4, a, 500), np.linspace(b, b + 1e-4, 500)])
    outside = outside[outside >= 0]
    assert np.max(np.abs(sig(outside))) < 1e-12 * peak


def test_cw_support_endless_and_finite():
    assert CW(F).support == (0.0, math.inf)
    assert CW(F, length=1e-3, delay=1e-4).support == pytest.approx((1e-4, 1.1e-3))


# ------------------------------------------------------------------ max_frequency

def test_max_frequency_tone_burst():
    # an 8-cycle burst: the −6 dB edge lies just above f (the main lobe half-width ~ 0.6 f/8)
    assert ToneBurst(F).max_frequency() / F == pytest.approx(1.07, abs=0.01)
    # fewer cycles, wider spectrum
    assert ToneBurst(F, cycles=4).max_frequency() > ToneBurst(F).max_frequency()


def test_max_frequency_ricker():
    # |S| ∝ (f/f0)² exp(−(f/f0)²): half its peak at f/f0 = sqrt(2.678...) = 1.636
    assert Ricker(F).max_frequency() / F == pytest.approx(1.636, abs=0.005)


def test_max_frequency_chirp_and_cw():
    fmax = Chirp(50e3, 100e3, 1e-3).max_frequency()
    assert fmax == pytest.approx(100e3, rel=0.03)          # the taper shaves a little off
    assert Chirp(100e3, 50e3, 1e-3).max_frequency() == pytest.approx(fmax, rel=0.01)
    assert CW(F).max_frequency() == pytest.approx(F, rel=0.02)     # 64 periods analysed
    assert CW(F, length=1e-3).max_frequency() == pytest.approx(F, rel=0.01)


def test_scaled_follows_inner():
    inner = ToneBurst(F)
    s = Scaled(inner, weight=0.5, delay=1e-5)
    t = np.linspace(0, 4e-4, 2001)
    np.testing.assert_allclose(s(t), 0.5 * inner(t - 1e-5), rtol=0, atol=1e-16)
    assert s.support == pytest.approx((inner.support[0] + 1e-5, inner.support[1] + 1e-5))
    assert s.max_frequency() == inner.max_frequency()
    assert "weighted 0.5" in s.describe()


# ------------------------------------------------------------------ CW, chirp shapes

def test_cw_shape():
    s = CW(1e3, ramp=2, length=10e-3, delay=1e-3)
    t = np.linspace(0, 12e-3, 12001)
    y = s(t)
    assert y.shape == t.shape and y.dtype == np.float64
    assert np.all(y[t < 1e-3] == 0) and np.all(y[t > 11e-3] == 0)
    mid = (t > 4e-3) & (t < 8e-3)                   # full amplitude between the ramps
    np.testing.assert_allclose(y[mid], np.sin(2 * np.pi * 1e3 * (t[mid] - 1e-3)), atol=1e-12)
    assert np.max(np.abs(y[t < 1.5e-3])) < 0.6     # still ramping up after half a cycle
    # no ramp: an abrupt start
    assert CW(1e3, ramp=0, phase=math.pi / 2)(np.array([0.0]))[0] == pytest.approx(1.0)


def test_chirp_shape():
    s = Chirp(1e3, 3e3, 4e-3, taper=0.2, delay=1e-3)
    t = np.linspace(0, 6e-3, 60001)
    y = s(t)
    assert y.shape == t.shape
    assert np.all(y[(t < 1e-3) | (t > 5e-3)] == 0)
    tau = t - 1e-3
    mid = (tau > 0.5e-3) & (tau < 3.5e-3)           # window is 1 there
    phase = 2 * np.pi * (1e3 * tau + 0.5 * (2e3 / 4e-3) * tau ** 2)
    np.testing.assert_allclose(y[mid], np.sin(phase[mid]), atol=1e-12)
    assert np.max(np.abs(y[(tau > 0) & (tau < 0.1e-3)])) < 0.25     # tapered start
    assert Chirp(1e3, 3e3, 4e-3, taper=0)(np.array(1.5e-3)).shape == ()


# ------------------------------------------------------------------ samples

def test_samples_interpolate_and_vanish_outside():
    fs = 1e6
    t_k = np.arange(200) / fs
    vals = np.sin(2 * np.pi * 20e3 * t_k)
    s = Samples(vals, fs, delay=1e-5)
    np.testing.assert_allclose(s(t_k + 1e-5), vals, atol=1e-12)         # through the samples
    tq = np.linspace(1e-5, 1e-5 + t_k[-1], 777)
    np.testing.assert_allclose(s(tq), np.sin(2 * np.pi * 20e3 * (tq - 1e-5)), atol=2e-4)
    assert s(np.array([0.0, 0.99e-5, 1e-5 + t_k[-1] + 1e-9])).tolist() == [0.0, 0.0, 0.0]
    assert s.support == pytest.approx((1e-5, 1e-5 + 199 / fs))
    assert s.max_frequency() == pytest.approx(20e3, rel=0.15)
    assert s(0.5e-4).shape == ()


def test_samples_from_npy(tmp_path):
    vals = np.hanning(64)
    np.save(tmp_path / "pulse.npy", vals)
    s = signal_from_table({"type": "samples", "file": "pulse.npy", "sample_rate": 1e6,
                           "amplitude": 2}, "source[0].signal", tmp_path)
    assert isinstance(s, Samples)
    np.testing.assert_allclose(s(np.arange(64) / 1e6), 2 * vals, atol=1e-12)
    assert "pulse.npy" in s.describe()


def test_samples_from_csv_one_and_two_columns(tmp_path):
    vals = np.sin(np.linspace(0, 3, 50))
    (tmp_path / "one.csv").write_text("\n".join(f"{float(v)!r}" for v in vals))
    one = signal_from_table({"type": "samples", "file": "one.csv", "sample_rate": 2e5},
                            "s", tmp_path)
    np.testing.assert_allclose(one(np.arange(50) / 2e5), vals, atol=1e-12)

    t = 1e-4 + np.arange(50) * 5e-6
    lines = ["time,value"] + [f"{float(a)!r},{float(b)!r}" for a, b in zip(t, vals)]
    (tmp_path / "two.csv").write_text("\n".join(lines) + "\n")
    two = signal_from_table({"type": "samples", "file": "two.csv"}, "s", tmp_path)
    assert two.sample_rate == pytest.approx(2e5)
    assert two.support[0] == pytest.approx(1e-4)                  # first time becomes the delay
    np.testing.assert_allclose(two(t), vals, atol=1e-9)


def test_samples_bad_files(tmp_path):
    key = "source[2].signal"
    t = np.array([0.0, 1e-6, 2e-6, 4e-6])
    (tmp_path / "nonuni.csv").write_text("\n".join(f"{a},{1.0}" for a in t))
    with pytest.raises(SceneError, match=r"non-uniform time column"):
        signal_from_table({"type": "samples", "file": "nonuni.csv"}, key, tmp_path)
    np.save(tmp_path / "flat.npy", np.ones(10))
    with pytest.raises(SceneError, match=r"source\[2\]\.signal\.sample_rate is required"):
        signal_from_table({"type": "samples", "file": "flat.npy"}, key, tmp_path)
    np.save(tmp_path / "two_d.npy", np.ones((3, 3)))
    with pytest.raises(SceneError, match=r"1-D array"):
        signal_from_table({"type": "samples", "file": "two_d.npy", "sample_rate": 1e6}, key,
                          tmp_path)
    with pytest.raises(SceneError, match=r"source\[2\]\.signal\.file = .*missing.npy.* does not"):
        signal_from_table({"type": "samples", "file": "missing.npy", "sample_rate": 1e6}, key,
                          tmp_path)
    with pytest.raises(SceneError, match=r"\.npy or \.csv"):
        (tmp_path / "x.wav").write_bytes(b"RIFF")
        signal_from_table({"type": "samples", "file": "x.wav", "sample_rate": 1e6}, key,
                          tmp_path)


# ------------------------------------------------------------------ from tables, bad input

def test_signal_from_table_types():
    key = "source[0].signal"
    tb = signal_from_table({"type": "tone-burst", "frequency": 75_000, "cycles": 8}, key, ".")
    assert tb == ToneBurst(75e3, cycles=8) and isinstance(tb.frequency, float)
    assert isinstance(signal_from_table({"type": "ricker", "frequency": 1e4}, key, "."), Ricker)
    assert isinstance(signal_from_table({"type": "cw", "frequency": 1e4, "length": 1e-2}, key,
                                        "."), CW)
    ch = signal_from_table({"type": "chirp", "f_start": 1e4, "f_stop": 2e4, "length": 1e-3},
                           key, ".")
    assert isinstance(ch, Chirp) and isinstance(ch, Signal)
    for s in (tb, ch):
        assert "\n" not in s.describe()


@pytest.mark.parametrize("table, pattern", [
    ({"type": "tone-burst", "frequency": "75 kHz"},
     r"^source\[2\]\.signal\.frequency must be a number in Hz \(SI units, no unit suffix\), "
     r"got the string '75 kHz'$"),
    ({"type": "tone-burst", "frequency": True},
     r"source\[2\]\.signal\.frequency must be a number in Hz, got the boolean true"),
    ({"type": "tone-burst", "frequncy": 75e3},
     r"unknown key 'source\[2\]\.signal\.frequncy' \(did you mean "
     r"'source\[2\]\.signal\.frequency'\?\)"),
    ({"type": "ricker", "frequency": 1e3, "cycles": 3},
     r"unknown key 'source\[2\]\.signal\.cycles'; a 'ricker' signal takes type, frequency"),
    ({"type": "tone_burst", "frequency": 75e3},
     r"source\[2\]\.signal\.type = 'tone_burst' is not a signal type \(did you mean "
     r"'tone-burst'\?\)"),
    ({"type": "wavelet", "frequency": 75e3}, r"valid types are 'tone-burst', 'ricker'"),
    ({"frequency": 75e3}, r"source\[2\]\.signal\.type is missing"),
    ({"type": "tone-burst"}, r"source\[2\]\.signal\.frequency is required .*\(in Hz\)"),
    ({"type": "tone-burst", "frequency": -5.0},
     r"source\[2\]\.signal\.frequency = -5 Hz must be positive"),
    ({"type": "tone-burst", "frequency": float("nan")},
     r"source\[2\]\.signal\.frequency = nan must be a finite number in Hz"),
    ({"type": "chirp", "f_start": 1e3, "f_stop": 2e3, "length": 1e-3, "taper": 1.5},
     r"source\[2\]\.signal\.taper = 1.5 must lie in \[0, 1\]"),
    ({"type": "cw", "frequency": 1e3, "length": 1e-3},
     r"source\[2\]\.signal\.length = 0.001 s is shorter than its rise and fall"),
    ({"type": "ricker", "frequency": 1e3, "delay": -1e-3},
     r"source\[2\]\.signal\.delay = -0.001 s must be zero or positive"),
])
def test_bad_signal_tables(table, pattern):
    with pytest.raises(SceneError, match=pattern) as info:
        signal_from_table(table, "source[2].signal", ".")
    assert "\n" not in str(info.value)


def test_not_a_table():
    with pytest.raises(SceneError, match=r"source\[0\]\.signal must be a table"):
        signal_from_table(75e3, "source[0].signal", ".")


def test_api_errors_name_the_class_field():
    with pytest.raises(SceneError, match=r"^ToneBurst\.cycles = 0 cycles must be positive$"):
        ToneBurst(F, cycles=0)
    with pytest.raises(SceneError, match=r"^Ricker\.frequency must be a number in Hz"):
        Ricker("75e3")
    with pytest.raises(SceneError, match=r"Samples\.values must hold finite numbers"):
        Samples([0.0, np.nan, 1.0], 1e3)
    with pytest.raises(SceneError, match=r"Scaled\.signal must be a Signal"):
        Scaled(lambda t: t)
