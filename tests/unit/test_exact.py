"""Unit tests of warpsonar.studies.exact: closed forms, self-consistency of independent evaluators
(time quadrature vs FFT/Hankel, image sum vs mode sum) and, where the project's shared
reference scripts are present, agreement with them to rounding error."""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    from warpsonar.studies import exact
except ImportError:  # run from a checkout without an installed package
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    from warpsonar.studies import exact
from warpsonar.errors import SceneError

REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference"

C = 1500.0
F0 = 1000.0


# ------------------------------------------------------------------ test signals
class Ricker:
    """Ricker wavelet with t0 = 2/f0 (s(0) ~ 1e-15, so effectively causal)."""

    def __init__(self, f0):
        self.f0, self.t0 = f0, 2.0 / f0
        self.support = (0.0, self.t0 + 2.3 / f0)

    def __call__(self, t):
        a = (np.pi * self.f0 * (np.asarray(t) - self.t0)) ** 2
        return (1 - 2 * a) * np.exp(-a)


class ToneBurst:
    """The seed paper's sinusoid with a logistic envelope, 8 periods (same as the reference)."""

    def __init__(self, f0, periods=8):
        self.f0, self.rise = f0, 0.25 / f0
        self.t_on = 20 * self.rise
        self.t_off = self.t_on + periods / f0
        self.support = (0.0, self.t_off + 40 * self.rise)

    def __call__(self, t):
        t = np.asarray(t, float)
        logistic = lambda u: 0.5 * (1 + np.tanh(0.5 * u))
        env = logistic((t - self.t_on) / self.rise) * logistic((self.t_off - t) / self.rise)
        return np.sin(2 * np.pi * self.f0 * (t - self.t_on)) * env * (t >= 0)


@pytest.fixture(scope="module")
def ref():
    """The shared reference modules, or skip when this checkout has no shared/reference."""
    if not REFERENCE.is_dir():
        pytest.skip(f"shared reference scripts not found at {REFERENCE}")
    sys.path.insert(0, str(REFERENCE))
    try:
        yield {name: importlib.import_module(name)
               for name in ("ref_free2d", "ref_images2d", "ref_dispersion")}
    finally:
        sys.path.remove(str(REFERENCE))


def rel_max(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


# ------------------------------------------------------------------ free field
def test_step_source_matches_acosh_closed_form():
    # s = H(t)  ->  p = acosh(c t / r) / (2 pi c^2)
    r = 30.0
    t = np.linspace(r / C * 1.0001, 5 * r / C, 7)
    step = lambda x: np.ones_like(x)
    p = exact.free_field_2d(step, r, t, C, support=(0.0, 1e9))
    closed = np.arccosh(C * t / r) / (2 * np.pi * C * C)
    np.testing.assert_allclose(p, closed, rtol=1e-13)


def test_free_field_is_zero_before_arrival_and_accepts_scalars():
    s = Ricker(F0)
    r = 30.0
    assert exact.free_field_2d(s, r, 0.5 * r / C, C)[0] == 0.0
    assert exact.free_field_2d(s, r, [r / C], C)[0] == 0.0
    assert exact.free_field_2d(s, r, 0.03, C).shape == (1,)


@pytest.mark.parametrize("signal", [Ricker(F0), ToneBurst(F0)], ids=["ricker", "tone_burst"])
def test_free_field_time_matches_reference(ref, signal):
    r = 30.0
    t = np.arange(0, signal.support[1] + 2.5 * r / C, 1 / (40 * F0))
    p = exact.free_field_2d(signal, r, t, C)
    p_ref = ref["ref_free2d"].p_free2d_time(signal, r, t, C, support=signal.support)
    assert rel_max(p, p_ref) < 1e-12


@pytest.mark.parametrize("signal", [Ricker(F0), ToneBurst(F0)], ids=["ricker", "tone_burst"])
def test_free_field_time_and_frequency_evaluators_agree(signal):
    # two independent exact evaluators; the reference reports 2e-14 (Ricker), 9e-12 (burst)
    r, dt = 30.0, 1 / (40 * F0)
    t = np.arange(0, signal.support[1] + 2.5 * r / C, dt)
    p_time = exact.free_field_2d(signal, r, t, C)
    p_freq = exact.free_field_2d_freq(signal(t), dt, r, C)
    assert rel_max(p_freq, p_time) < 1e-9


def test_free_field_freq_matches_reference(ref):
    s, r, dt = ToneBurst(F0), 30.0, 1 / (40 * F0)
    t = np.arange(0, 0.06, dt)
    p = exact.free_field_2d_freq(s(t), dt, r, C)
    p_ref = ref["ref_free2d"].p_free2d_freq(s(t), dt, r, C)
    assert rel_max(p, p_ref) < 1e-12


def test_green_far_field_amplitude():
    # |G| -> 1 / (c^2 sqrt(8 pi k r)) for k r >> 1
    r = 300.0
    k = 2 * np.pi * F0 / C
    g = exact.green_2d_freq(F0, r, C)
    assert abs(abs(g) * C * C * math.sqrt(8 * np.pi * k * r) - 1) < 1e-6


def test_signal_support_resolution():
    s = Ricker(F0)
    t = np.linspace(0.02, 0.03, 5)
    bare = lambda x: s(x)
    np.testing.assert_array_equal(exact.free_field_2d(s, 20.0, t, C),
                                  exact.free_field_2d(bare, 20.0, t, C, support=s.support))
    with pytest.raises(SceneError, match="support"):
        exact.free_field_2d(bare, 20.0, t, C)
    with pytest.raises(SceneError, match="support"):
        exact.free_field_2d(s, 20.0, t, C, support=(1.0, 0.0))
    with pytest.raises(SceneError, match="r must"):
        exact.free_field_2d(s, 0.0, t, C)


# ------------------------------------------------------------------ images and modes
def test_image_sources_match_reference(ref):
    images = ref["ref_images2d"].images
    for args in ((5.0, None, -1.0, -1.0, np.inf), (5.0, 20.0, -1.0, -1.0, 95.0),
                 (5.0, 20.0, -1.0, 1.0, 95.0), (3.0, 10.0, 0.5, -0.3, 200.0)):
        assert exact.image_sources(*args) == images(*args)


def test_image_sources_weights_and_validation():
    # surface p=0, rigid bottom: the nearest images are -zs (weight -1), 2D - zs (+1)
    imgs = dict(exact.image_sources(5.0, 20.0, -1.0, 1.0, zmax=40.0))
    assert imgs[5.0] == 1.0 and imgs[-5.0] == -1.0 and imgs[35.0] == 1.0 and imgs[-35.0] == -1.0
    assert exact.image_sources(5.0) == [(5.0, 1.0), (-5.0, -1.0)]
    with pytest.raises(SceneError, match="zmax"):
        exact.image_sources(5.0, 20.0)
    with pytest.raises(SceneError, match="r_bottom"):
        exact.image_sources(5.0, 20.0, -1.0, 2.0, zmax=50.0)
    with pytest.raises(SceneError, match="zs"):
        exact.image_sources(25.0, 20.0, zmax=50.0)


def test_waveguide_matches_reference(ref):
    s, dt = ToneBurst(F0), 1 / (40 * F0)
    t = np.arange(0, 0.035, dt)
    for depth, r_bottom, x in ((20.0, -1.0, 0.0), (20.0, 1.0, 10.0), (None, -1.0, 50.0)):
        p = exact.waveguide_2d(s, x, 5.0, 12.5, t, C, depth, -1.0, r_bottom)
        p_ref = ref["ref_images2d"].p_images_2d(s, s.support, x, 5.0, 12.5, t, C, depth, -1.0,
                                                r_bottom)
        assert rel_max(p, p_ref) < 1e-12


@pytest.mark.parametrize("r_top, r_bottom", [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)])
def test_image_sum_equals_mode_sum(r_top, r_bottom):
    # ref_images2d's own check (p=0/p=0, x = 10 m): 9.5e-12 of peak; extended to rigid walls
    s, dt = ToneBurst(F0), 1 / (40 * F0)
    depth, zs, zr, x = 20.0, 5.0, 12.5, 10.0
    t = np.arange(0, 0.04, dt)
    p_img = exact.waveguide_2d(s, x, zs, zr, t, C, depth, r_top, r_bottom)
    p_mod = exact.waveguide_modes_2d_freq(s(t), dt, x, zs, zr, depth, C,
                                          r_top=r_top, r_bottom=r_bottom)
    assert rel_max(p_mod, p_img) < 1e-8


def test_modes_match_reference(ref):
    s, dt = ToneBurst(F0), 1 / (40 * F0)
    t = np.arange(0, 0.04, dt)
    p = exact.waveguide_modes_2d_freq(s(t), dt, 10.0, 5.0, 12.5, 20.0, C)
    p_ref = ref["ref_images2d"].p_modes_2d_freq(s(t), dt, 10.0, 5.0, 12.5, 20.0, C)
    assert rel_max(p, p_ref) < 1e-12


def test_lloyd_mirror_cancels_at_the_surface():
    # pressure-release half-space: a receiver at z = 0 hears nothing
    s = Ricker(F0)
    t = np.linspace(0.0, 0.06, 200)
    p = exact.waveguide_2d(s, 50.0, 5.0, 0.0, t, C)
    assert np.max(np.abs(p)) < 1e-22
    with pytest.raises(SceneError, match="coincides"):
        exact.waveguide_2d(s, 0.0, 5.0, 5.0, t, C)


# ------------------------------------------------------------------ stencils and dispersion
def test_d2_coefficients():
    np.testing.assert_allclose(exact.d2_coefficients(2), [-2, 1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(exact.d2_coefficients(4), [-5 / 2, 4 / 3, -1 / 12], atol=1e-15)
    np.testing.assert_allclose(exact.d2_coefficients(6),
                               [-49 / 18, 3 / 2, -3 / 20, 1 / 90], atol=1e-15)
    np.testing.assert_allclose(exact.d2_coefficients(8),
                               [-205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560], atol=1e-15)
    np.testing.assert_allclose(exact.d1_staggered_coefficients(4), [9 / 8, -1 / 24], atol=1e-15)
    for order in (2, 4, 6, 8, 10):
        a = exact.d2_coefficients(order)
        j = np.arange(1, a.size)
        # consistency: sum a = 0 (constants), sum a_j j^2 = 1 (second derivative of x^2/2)
        assert abs(a[0] + 2 * a[1:].sum()) < 1e-14 and abs((a[1:] * j * j).sum() - 1) < 1e-14
    for bad in (0, 3, 5.5, -2):
        with pytest.raises(SceneError, match="order"):
            exact.d2_coefficients(bad)


def test_d2_coefficients_match_reference(ref):
    rd = ref["ref_dispersion"]
    for order in (2, 4, 6, 8):
        np.testing.assert_array_equal(exact.d2_coefficients(order), rd.coef_d2(order // 2))
        np.testing.assert_allclose(exact.d1_staggered_coefficients(order),
                                   rd.coef_d1_staggered(order // 2), rtol=1e-15)


@pytest.mark.parametrize("order, two_d, three_d, staggered_2d",
                         [(2, 0.7071, 0.5774, 0.7071), (4, 0.6124, 0.5000, 0.6061),
                          (6, 0.5752, 0.4697, None), (8, 0.5546, 0.4529, 0.5497)])
def test_cfl_limits(order, two_d, three_d, staggered_2d):
    # measured with a numpy implementation of the scheme
    assert round(exact.cfl_limit(order), 4) == two_d
    assert round(exact.cfl_limit(order, 3), 4) == three_d
    if staggered_2d is not None:
        assert round(exact.cfl_limit(order, 2, staggered=True), 4) == staggered_2d


def test_cfl_limit_is_where_the_worst_mode_goes_unstable():
    # at r = r_max the k h = pi mode along both axes has sin^2(w dt/2) = 1 exactly
    for order in (2, 4, 8):
        h = 1.0
        dt = exact.cfl_limit(order) * h / C
        w = exact.discrete_omega(order, np.pi / h, np.pi / h, h, h, C, dt)
        assert abs(w * dt - np.pi) < 1e-6


def test_discrete_omega_matches_reference(ref):
    rd = ref["ref_dispersion"]
    h, rng = 0.25, np.random.default_rng(1)
    kx, kz = rng.uniform(0, np.pi / h, 50), rng.uniform(0, np.pi / h, 50)
    for order in (2, 4, 8):
        for staggered in (False, True):
            r = 0.7 * exact.cfl_limit(order, staggered=staggered)
            dt = r * h / C
            w = exact.discrete_omega(order, kx, kz, h, h, C, dt, staggered=staggered)
            w_ref = rd.omega_dt(order // 2, (kx * h, kz * h), r, staggered) / dt
            np.testing.assert_allclose(w, w_ref, rtol=1e-13)


def test_discrete_omega_anisotropic_spacing():
    # dx != dz: each axis is its own 1-D dispersion relation (compare with the cosine form)
    order, dx, dz, dt = 4, 0.2, 0.5, 2e-5
    a = exact.d2_coefficients(order)
    kx, kz = 6.0, 3.0
    j = np.arange(1, a.size)
    symbol = lambda k, h: -(a[0] + 2 * np.sum(a[1:] * np.cos(j * k * h))) / h ** 2
    w_direct = np.arccos(1 - 0.5 * (C * dt) ** 2 * (symbol(kx, dx) + symbol(kz, dz))) / dt
    assert abs(exact.discrete_omega(order, kx, kz, dx, dz, C, dt) / w_direct - 1) < 1e-12
    # well-resolved limit: w -> c |k|, error O(h^order)
    w = exact.discrete_omega(8, 0.1, 0.2, 0.01, 0.02, C, 0.0)
    assert abs(w / (C * math.hypot(0.1, 0.2)) - 1) < 1e-14
    assert isinstance(w, float)


def test_phase_error_ppw_table():
    # PPW for 0.1 % worst-direction phase error, 2-D
    assert round(exact.ppw_for_phase_error(4, 1e-3, 0.0), 1) == 9.6
    assert round(exact.ppw_for_phase_error(4, 1e-3, 0.5), 1) == 11.8
    assert round(exact.ppw_for_phase_error(8, 1e-3, 0.0), 1) == 4.8
    assert round(exact.ppw_for_phase_error(8, 1e-3, 0.5), 1) == 11.3
    assert 38 < exact.ppw_for_phase_error(2, 1e-3, 0.0) < 42
    errors = exact.phase_error(4, [10.0, 20.0], 0.5)
    assert errors.shape == (2,) and errors[1] < errors[0]


def test_phase_error_matches_reference(ref):
    rd = ref["ref_dispersion"]
    ppw = np.array([5.0, 10.0, 20.0])
    for order, dims, frac in ((4, 2, 0.5), (8, 3, 0.0), (6, 2, 0.9)):
        r = frac * rd.cfl(order // 2, dims)
        np.testing.assert_allclose(exact.phase_error(order, ppw, frac, dims),
                                   rd.phase_error(order // 2, ppw, r, dims), rtol=1e-12)


# ------------------------------------------------------------------ line array
def test_line_array_factor_main_lobe_and_first_null():
    count, spacing, f = 16, 0.5, F0     # lambda = 1.5 m, d = lambda/3
    lam = C / f
    assert exact.line_array_factor(0.0, count, spacing, f, C) == pytest.approx(1.0, abs=1e-14)
    null = math.asin(lam / (count * spacing))
    assert exact.line_array_factor(null, count, spacing, f, C) < 1e-12
    theta = np.linspace(0.0, 0.9 * null, 50)       # monotone decrease inside the main lobe
    af = exact.line_array_factor(theta, count, spacing, f, C)
    assert af.shape == theta.shape and np.all(np.diff(af) < 0)
    # closed form for uniform weights
    u = 2 * np.pi / lam * spacing * np.sin(0.3)
    closed = abs(math.sin(count * u / 2) / (count * math.sin(u / 2)))
    assert exact.line_array_factor(0.3, count, spacing, f, C) == pytest.approx(closed, rel=1e-12)


def test_line_array_factor_steering_and_weights():
    count, spacing, f = 8, 0.75, F0
    steer = math.radians(20)
    tau = exact.steering_delays(count, spacing, steer, C)
    assert exact.line_array_factor(steer, count, spacing, f, C, delays=tau) == pytest.approx(1.0)
    assert exact.line_array_factor(0.0, count, spacing, f, C, delays=tau) < 0.5
    # uniform: highest side lobe -13 dB (0.22 for 8 elements); a Hann taper widens the main
    # lobe (first null 0.46 rad here) and pushes the side lobes below 0.03
    side = np.linspace(0.26, np.pi / 2, 400)
    uniform = exact.line_array_factor(side, count, spacing, f, C)
    assert 0.2 < uniform.max() < 0.25
    side = np.linspace(0.47, np.pi / 2, 400)
    hann = exact.line_array_factor(side, count, spacing, f, C, weights=np.hanning(count + 2)[1:-1])
    assert hann.max() < 0.03
    with pytest.raises(SceneError, match="weights"):
        exact.line_array_factor(0.0, count, spacing, f, C, weights=np.ones(3))
