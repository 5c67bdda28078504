"""The Pekeris waveguide by normal modes (warpsonar.studies.exact.pekeris_*): the modes satisfy
their boundary conditions and are orthonormal, lossy wavenumbers follow perturbation theory,
and the mode sum is the exact wavenumber integral far from the source."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from warpsonar.errors import SceneError
from warpsonar.processing import transfer_function
from warpsonar.scene.signals import Ricker
from warpsonar.studies import exact
from warpsonar.studies.ram import line_source_from_point

# 150 Hz over 100 m of water on a sandy half-space: 9 trapped modes
F, D, C1, RHO1, C2, RHO2 = 150.0, 100.0, 1500.0, 1000.0, 1700.0, 1500.0


def test_kraken_pekeris_mode_1():
    # KRAKEN's Pekeris test case (10 Hz, 5000 m, 1500 / 2000 m/s, density ratio 2)
    modes = exact.pekeris_modes(10.0, 5000.0, 1500.0, 1.0, 2000.0, 2.0)
    assert modes.k[0].real == pytest.approx(4.1883322531e-2, rel=1e-10)
    assert len(modes) == 44


def test_the_modes_match_the_shared_reference(reference):
    import ref_layered2d

    kr, psi = ref_layered2d.pekeris_modes(F, D, C1, RHO1, C2, RHO2)
    modes = exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2)
    np.testing.assert_allclose(modes.k.real, kr, rtol=1e-13)
    z = np.array([10.0, 55.0, 130.0])
    np.testing.assert_allclose(modes.shapes(z), psi(z).T, rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("attenuation", [0.0, 0.5])
def test_lossy_modes_satisfy_the_boundary_conditions(attenuation):
    modes = exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2, attenuation)
    assert len(modes) == 9
    assert np.all(modes.k.imag >= 0) and (attenuation == 0 or np.all(modes.k.imag > 0))
    phi = modes.shapes
    assert np.all(phi(0.0) == 0)                                            # p = 0 at the surface
    h = 1e-3
    above = (3 * phi(D) - 4 * phi(D - h) + phi(D - 2 * h)) / (2 * h)       # one-sided, second order
    below = (-3 * phi(D) + 4 * phi(D + h) - phi(D + 2 * h)) / (2 * h)
    scale = np.abs(modes.gamma1 * phi(D / 2))
    np.testing.assert_allclose(above / RHO1, below / RHO2, atol=1e-5 * scale.max() / RHO1)
    # the characteristic equation tan(γ₁D) = −ρ₂γ₁/(ρ₁γ₂) at each root
    g1, g2 = modes.gamma1, modes.gamma2
    np.testing.assert_allclose(np.tan(g1 * D), -RHO2 * g1 / (RHO1 * g2), rtol=1e-9)
    # the Helmholtz equation in each medium: φ'' + γ² φ = 0 with γ1² = k1² − k², −γ2² = k2² − k²
    z = 40.0
    second = (phi(z + h) - 2 * phi(z) + phi(z - h)) / h ** 2
    np.testing.assert_allclose(second, -(g1 ** 2) * phi(z), rtol=1e-5, atol=1e-12)
    z = 120.0
    second = (phi(z + h) - 2 * phi(z) + phi(z - h)) / h ** 2
    np.testing.assert_allclose(second, g2 ** 2 * phi(z), rtol=1e-5, atol=1e-12)


def test_lossy_modes_are_orthonormal_with_the_density_weight():
    modes = exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2, 0.5)
    z = np.linspace(0.0, D, 20001)
    zb = np.linspace(D, D + 400.0, 40001)
    w, b = modes.shapes(z), modes.shapes(zb)
    gram = (simpson(w[:, None] * w[None, :], x=z) / RHO1 + simpson(b[:, None] * b[None, :], x=zb) / RHO2)
    np.testing.assert_allclose(gram, np.eye(len(modes)), atol=1e-11)


def test_mode_attenuation_follows_first_order_perturbation_theory():
    # δ(k²) = ∫ δ(k(z)²) φ²/ρ dz = 2iδ k₂² ∫_D^∞ φ²/ρ₂ dz, δ = A/(40π log₁₀e), exact as A → 0
    lossless = exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2)
    k2 = 2 * np.pi * F / C2
    tail = lossless.shapes(D) ** 2 / (2 * lossless.gamma2.real * RHO2)
    errors = []
    for a in (0.01, 0.001):
        delta = exact.lossy_wavenumber(F, C2, a).imag / k2
        predicted = delta * k2 ** 2 * tail / lossless.k.real
        lossy = exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2, a)
        errors.append(np.max(np.abs(lossy.k.imag / predicted - 1)))
    assert errors[0] < 1e-2
    assert errors[1] < errors[0] / 5          # the residual is second order in the loss


def test_lossy_wavenumber_loses_its_decibels_per_wavelength():
    k = exact.lossy_wavenumber(150.0, 1700.0, 0.5)
    assert k.real == pytest.approx(2 * np.pi * 150.0 / 1700.0, rel=1e-15)
    assert 20 * np.log10(np.exp(k.imag * 2 * np.pi / k.real)) == pytest.approx(0.5, rel=1e-12)


def test_line_source_mode_sum_is_the_wavenumber_integral_far_from_the_source():
    # The exact field (fluid_bottom_2d: wavenumber integration, all of the spectrum) of a
    # Ricker, turned into P(f)/S(f): at 600 m (45 λ) the leaky modes have decayed. Frequencies
    # mid-way between mode cut-offs (γ₁D = mπ at k = k₂), where the leaky modes decay fastest.
    depth, c2, rho2, zs, zr, x = 20.0, 2000.0, 2000.0, 7.0, 13.0, 600.0
    f = np.array([2.0, 3.0]) * np.pi / (depth * np.sqrt(1 / C1 ** 2 - 1 / c2 ** 2)) / (2 * np.pi)
    sig = Ricker(140.0)
    fs = 4 * 140.0
    t = np.arange(int((x / 1000 + 0.2) * fs)) / fs
    p = exact.fluid_bottom_2d(sig(t), 1 / fs, x, zs, zr, depth, C1, RHO1, c2, rho2, surface=True,
                              threshold=1e-8)
    H = transfer_function(p, sig(t), fs, f)
    P = np.array([exact.pekeris_line_source(fi, x, zs, zr, depth, C1, RHO1, c2, rho2) for fi in f])
    np.testing.assert_allclose(H, P, rtol=2e-3)


def test_frequency_domain_wavenumber_integral_is_the_time_domain_one_near_the_source():
    # 150 m from the source (7.5 water depths), where the leaky modes still count (the mode sum
    # is 0.5–36 % off here): the contour integral at real frequency against the time-domain
    # one at complex frequency, through the transfer function of its Ricker response
    depth, c2, rho2, zs, zr, x = 20.0, 2000.0, 2000.0, 7.0, 13.0, 150.0
    sig = Ricker(140.0)
    fs = 8 * 140.0
    t = np.arange(int((x / 1000 + 0.3) * fs)) / fs
    p = exact.fluid_bottom_2d(sig(t), 1 / fs, x, zs, zr, depth, C1, RHO1, c2, rho2, surface=True,
                              threshold=1e-12)
    f = np.array([100.0, 140.0, 170.0])
    H = transfer_function(p, sig(t), fs, f)
    W = np.array([exact.fluid_bottom_2d_freq(fi, x, zs, zr, depth, C1, RHO1, c2, rho2) for fi in f])
    np.testing.assert_allclose(W, H, rtol=2e-5)


def test_lossy_wavenumber_integral_converges_and_becomes_the_mode_sum_far_away():
    x = np.array([150.0, 900.0, 4000.0, 5000.0])
    zr = np.array([20.0, 80.0])[:, None]
    args = (F, x, 30.0, zr, D, C1, RHO1, 2000.0, RHO2, 0.5)
    W = exact.fluid_bottom_2d_freq(*args)
    finer = exact.fluid_bottom_2d_freq(*args, offset=2.0, dk_per=0.1)
    np.testing.assert_allclose(finer, W, rtol=1e-9)
    M = exact.pekeris_line_source(*args)
    assert np.all(np.abs(W[:, 2:] / M[:, 2:] - 1) < 5e-3)       # 40–50 water depths out
    assert np.max(np.abs(W[:, 0] / M[:, 0] - 1)) > 0.05           # 1.5 depths: the continuum counts
    # no surface: the time-domain integral's other case, at one frequency
    free = exact.fluid_bottom_2d_freq(F, 40.0, 30.0, 60.0, D, C1, RHO1, 2000.0, RHO2, surface=False)
    assert np.isfinite(free) and free != 0


def test_line_source_is_the_point_source_summed_along_y():
    # per mode ∫ H₀(kₙ√(x² + y²)) dy = 2 e^{ikₙx}/kₙ: checks both normalisations and the
    # tapered quadrature of line_source_from_point (which turns RAM's point source into a line)
    x, zs, zr = np.array([150.0, 300.0]), 30.0, np.array([20.0, 70.0])[:, None]

    def point(r, z):
        return exact.pekeris_point_source(F, r, zs, z, D, C1, RHO1, C2, RHO2, 0.5)

    line = line_source_from_point(point, x, zr, y_max=3000.0, dy=0.1)
    np.testing.assert_allclose(line, exact.pekeris_line_source(F, x, zs, zr, D, C1, RHO1, C2, RHO2, 0.5),
                               rtol=1e-6)
    sized = line_source_from_point(point, x, zr, wavenumber=2 * np.pi * F / C1)
    np.testing.assert_allclose(sized, line, rtol=1e-5)


def test_mode_sums_broadcast_and_cut_off():
    x = np.array([100.0, 200.0, 300.0])
    zr = np.array([10.0, 50.0])[:, None]
    p = exact.pekeris_line_source(F, x, 30.0, zr, D, C1, RHO1, C2, RHO2)
    assert p.shape == (2, 3)
    assert p[1, 2] == pytest.approx(exact.pekeris_line_source(F, 300.0, 30.0, 50.0, D, C1, RHO1, C2, RHO2),
                                    rel=1e-13)
    # below the first cut-off (γ₁D < π/2 at k = k₂) nothing is trapped
    assert len(exact.pekeris_modes(2.0, D, C1, RHO1, C2, RHO2)) == 0
    assert exact.pekeris_line_source(2.0, 500.0, 30.0, 50.0, D, C1, RHO1, C2, RHO2) == 0


@pytest.mark.parametrize("call, words", [
    (lambda: exact.pekeris_modes(F, D, C1, RHO1, 1400.0, RHO2), "must exceed c1"),
    (lambda: exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2, -1.0), "attenuation"),
    (lambda: exact.pekeris_modes(-F, D, C1, RHO1, C2, RHO2), "frequency"),
    (lambda: exact.pekeris_line_source(F, 100.0, 120.0, 50.0, D, C1, RHO1, C2, RHO2), "zs must lie in the water"),
    (lambda: exact.pekeris_point_source(F, 0.0, 30.0, 50.0, D, C1, RHO1, C2, RHO2), "r must be"),
    (lambda: exact.pekeris_modes(F, D, C1, RHO1, C2, RHO2).shapes(-1.0), "z must be"),
])
def test_bad_arguments_give_one_sentence(call, words):
    with pytest.raises(SceneError) as err:
        call()
    assert words in str(err.value) and "\n" not in str(err.value)
