"""The solver's coefficient table against the shared reference (ref_dispersion.py)."""

import numpy as np
import pytest

from warpsonar.grid.stencils import cfl_limit, d1_coefficients, d2_coefficients, discrete_omega, max_time_step


@pytest.mark.parametrize("order", [2, 4, 6, 8])
def test_coefficients_cfl_and_dispersion_match_the_reference(order, reference):
    ref = reference["ref_dispersion"]
    m = order // 2
    assert np.allclose(d2_coefficients(order), ref.coef_d2(m), rtol=0, atol=1e-15)
    assert cfl_limit(order, 2) == pytest.approx(ref.cfl(m, 2), rel=1e-14)
    assert cfl_limit(order, 3) == pytest.approx(ref.cfl(m, 3), rel=1e-14)
    h, c = 1e-3, 1500.0
    dt = 0.5 * cfl_limit(order) * h / c
    k = (2 * np.pi / (8 * h), 2 * np.pi / (11 * h))
    want = ref.omega_dt(m, (k[0] * h, k[1] * h), c * dt / h) / dt
    assert discrete_omega(order, k, (h, h), c, dt) == pytest.approx(float(want), rel=1e-13)


@pytest.mark.parametrize("order", [2, 4, 6, 8])
def test_first_derivative_is_exact_on_polynomials_of_its_order(order):
    c = d1_coefficients(order)
    x = np.arange(-order, order + 1, dtype=float)
    for deg in range(order + 1):
        u = 0.3 ** deg * x ** deg
        d = sum(cj * (u[order + j] - u[order - j]) for j, cj in enumerate(c, start=1))
        exact = deg * 0.3 ** deg * 0.0 ** (deg - 1) if deg else 0.0
        assert d == pytest.approx(exact, abs=1e-12)


def test_time_step_with_unequal_spacings_reduces_to_the_cfl_limit():
    assert max_time_step(4, (1e-3, 1e-3), 1500.0) == pytest.approx(cfl_limit(4) * 1e-3 / 1500.0)
    assert max_time_step(4, (1e-3, 2e-3), 1500.0) > max_time_step(4, (1e-3, 1e-3), 1500.0)
