"""The field at one frequency from traces (warpsonar.processing.cw): steady state of a CW,
transfer function of a pulse, transmission loss; checked against exact 2-D free fields."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import make_scene
from warpsonar.errors import SceneError
from warpsonar.processing import line_source_reference, steady_state, transfer_function, transmission_loss
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation
from warpsonar.studies.exact import free_field_2d, green_2d_freq

C = 1500.0


# ------------------------------------------------------------------------------- steady state

def test_steady_sinusoid_amplitude_and_phase_recovered_to_round_off():
    # p = A cos(ωt − φ) + d = Re{A e^{iφ} e^{−iωt}} + d; fs is no multiple of f, so the window
    # of whole periods ends a fraction of a sample off: a bare DFT would leak, the fit does not
    fs, f = 9973.0, 151.3
    t = 0.0125 + np.arange(4000) / fs
    amps = np.array([1.0, 2.5e-3, 7.0])
    phases = np.array([0.3, -2.0, 3.1])
    traces = amps[:, None] * np.cos(2 * np.pi * f * t[None, :] - phases[:, None]) + 0.4
    P = steady_state(traces.T, fs, f, axis=0, periods=5.3, t_start=0.0125)
    assert P.shape == (3,)
    np.testing.assert_allclose(np.abs(P), amps, rtol=1e-10)
    np.testing.assert_allclose(np.angle(P), phases, atol=1e-10)


def test_steady_state_sees_only_the_last_periods():
    # a transient that dies before the window does not reach the amplitude
    fs, f = 8000.0, 100.0
    t = np.arange(6000) / fs
    p = np.sin(2 * np.pi * f * t) + 5 * np.exp(-t / 0.01) * np.cos(2 * np.pi * 37 * t)
    P = steady_state(p, fs, f, periods=10)
    assert abs(P - 1j) < 1e-10         # sin ωt = Re{i e^{−iωt}}


def test_steady_state_without_offset_is_the_dft_over_whole_periods():
    fs, f = 4000.0, 125.0            # 32 samples per period: the window holds whole periods
    t = np.arange(800) / fs
    rng = np.random.default_rng(1)
    p = rng.standard_normal(t.size)
    m = 4 * 32
    dft = 2 / m * np.sum(p[-m:] * np.exp(2j * np.pi * f * t[-m:]))
    assert abs(steady_state(p, fs, f, periods=4, offset=False) - dft) < 1e-12


# ---------------------------------------------------------------------------- transfer function

def test_transfer_function_of_the_exact_free_field_is_the_green_function():
    # the exact 2-D response of a Ricker, DFT over a record long enough for its tail to decay
    f0, r = 1000.0, 3.0
    s = Ricker(f0)
    fs = 40 * f0
    t = np.arange(int(0.1 * fs)) / fs
    p = free_field_2d(s, r, t, C)
    f = np.array([500.0, 1000.0, 2000.0])
    H = transfer_function(p, s(t), fs, f)
    G = green_2d_freq(f, r, C)
    np.testing.assert_allclose(H, G, rtol=1e-6)
    assert transfer_function(p, s(t), fs, 1000.0) == pytest.approx(G[1], rel=1e-6)


def test_transfer_function_of_an_fdtd_free_field_run():
    # a Ricker in water with absorbing layers on every side; the receiver 4 λ(f0) away
    f0 = 75e3
    lam = C / f0
    sig = f'{{ type = "ricker", frequency = {f0!r} }}'
    scene = make_scene(x=(-3 * lam, 6 * lam), z=(-3 * lam, 3 * lam), top="absorbing", bottom="absorbing",
                       left="absorbing", right="absorbing", sources=[(0.0, 0.0, sig)],
                       receivers=[(4 * lam, 0.0)], grid="ppw = 12", order=4, courant=0.4,
                       duration=60 / f0, dtype="float64")
    sim = Simulation(scene)
    try:
        res = sim.run(progress=False)
    finally:
        sim.close()
    fs = 1.0 / res.summary.dt
    f = np.array([0.5 * f0, f0])
    H = transfer_function(res.receiver_pressure, res.source_signal[0], fs, f)[0]
    G = green_2d_freq(f, 4 * lam, C)
    # 12 PPW at the −6 dB top (1.64 f0): about 20 PPW at f0, 40 at f0 / 2; the scheme's own
    # error (dispersion over 4 λ, the bilinear source and receiver) grows with frequency
    assert np.all(np.abs(H / G - 1) < [0.005, 0.02]), np.abs(H / G - 1)
    tl = transmission_loss(H, line_source_reference(f, C))
    np.testing.assert_allclose(tl, transmission_loss(G, line_source_reference(f, C)), atol=0.15)


# ------------------------------------------------------------------------------ transmission loss

def test_transmission_loss_of_the_free_field_is_zero_at_1_m_and_falls_as_a_cylinder():
    f = 150.0
    ref = line_source_reference(f, C)
    assert ref == pytest.approx(abs(green_2d_freq(f, 1.0, C)), rel=1e-14)
    assert transmission_loss(green_2d_freq(f, 1.0, C), ref) == pytest.approx(0.0, abs=1e-12)
    # far field |H₀(kr)| → √(2/(πkr)): 10 log10(r2/r1) between two ranges
    r1, r2 = 1e3, 1e4
    d = transmission_loss(green_2d_freq(f, r2, C), ref) - transmission_loss(green_2d_freq(f, r1, C), ref)
    assert d == pytest.approx(10.0, abs=1e-3)
    np.testing.assert_allclose(line_source_reference([100.0, 150.0], C, distance=2.0),
                               np.abs(green_2d_freq(np.array([100.0, 150.0]), 2.0, C)), rtol=1e-14)


# ---------------------------------------------------------------------------------- bad arguments

@pytest.mark.parametrize("call, words", [
    (lambda: steady_state(np.ones(100), 1000.0, 600.0), "Nyquist"),
    (lambda: steady_state(np.ones(100), 1000.0, 10.0, periods=20), "periods = 20"),
    (lambda: steady_state(np.ones(100), 1000.0, 10.0, periods=0.5), "at least 1"),
    (lambda: steady_state(np.ones(100), -1.0, 10.0), "fs"),
    (lambda: steady_state(np.ones(100), 1000.0, "10 Hz"), "frequency"),
    (lambda: steady_state([1.0, np.nan], 1000.0, 10.0), "NaN"),
    (lambda: steady_state(np.ones((2, 100)), 1000.0, 10.0, axis=2), "axis"),
    (lambda: transfer_function(np.ones(100), np.ones(50), 1000.0, 10.0), "source must be 1-D"),
    (lambda: transfer_function(np.ones(100), np.zeros(100), 1000.0, 10.0), "all zeros"),
    (lambda: transfer_function(np.ones(100), np.ones(100), 1000.0, [10.0, 0.0]), "frequency = 0"),
    (lambda: transfer_function(np.ones(1000), np.exp(-((np.arange(1000) - 500) / 50.0) ** 2), 1000.0, 450.0),
     "outside the source signal's band"),
    (lambda: transmission_loss(1.0, 0.0), "reference must not be zero"),
    (lambda: transmission_loss("loud", 1.0), "(complex) numbers"),
    (lambda: line_source_reference(150.0, 0.0), "sound_speed"),
    (lambda: line_source_reference(150.0, C, distance=-1.0), "distance"),
])
def test_bad_arguments_give_one_sentence(call, words):
    with pytest.raises(SceneError) as err:
        call()
    message = str(err.value)
    assert words in message
    assert "\n" not in message
