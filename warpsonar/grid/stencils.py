"""Finite-difference coefficients, CFL limits and the discrete dispersion relation (numpy only).

The pressure form of the wave equation, p_tt = c² ∇²p + s δ, is discretised with the
second-order leapfrog in time and the 2M-th order central second derivative in space,

    D² u_i = (a_0 u_i + Σ_{j=1..M} a_j (u_{i+j} + u_{i-j})) / h²,
    a_j = 2 (-1)^{j+1} (M!)² / (j² (M-j)! (M+j)!),   a_0 = -2 Σ_j a_j.

Von Neumann analysis (the worst mode has k h = π on every axis) gives the CFL limit

    c Δt sqrt(S₂ Σ_d 1/h_d²) / 2 ≤ 1,    S₂ = |a_0| + 2 Σ_j |a_j|,

which for equal spacings is r = c Δt / h ≤ 2 / sqrt(D S₂) (Fornberg 1988).
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache
from math import factorial, sqrt

import numpy as np

ORDERS = (2, 4, 6, 8)
#: Orders in time: the leapfrog (2) and the leapfrog with its modified-equation correction (4,
#: warpsonar/kernels/correction.py).
TIME_ORDERS = (2, 4)
#: The order of the correction's Laplacian (its coefficients: d2_coefficients(CORRECTION_ORDER)).
CORRECTION_ORDER = 4


@lru_cache(maxsize=None)
def d2_fractions(order: int) -> tuple[Fraction, ...]:
    """Exact coefficients (a_0, a_1, ..., a_M) of the central second derivative of ``order``."""
    if order < 2 or order % 2:
        raise ValueError(f"order = {order} must be an even integer >= 2")
    m = order // 2
    a = [
        Fraction(2 * (-1) ** (j + 1) * factorial(m) ** 2, j * j * factorial(m - j) * factorial(m + j))
        for j in range(1, m + 1)
    ]
    return (-2 * sum(a),) + tuple(a)


def d1_coefficients(order: int) -> np.ndarray:
    """Central first-derivative coefficients (c_1, ..., c_M) of ``order`` = 2M:

        D₁ u_i = Σ_j c_j (u_{i+j} − u_{i−j}) / h,   c_j = (−1)^{j+1} (M!)² / (j (M−j)! (M+j)!).
    """
    m = order // 2
    return np.array([(-1) ** (j + 1) * factorial(m) ** 2 / (j * factorial(m - j) * factorial(m + j))
                     for j in range(1, m + 1)], dtype=float)


@lru_cache(maxsize=None)
def staggered_fractions(order: int) -> tuple[Fraction, ...]:
    """Exact coefficients (β_1, ..., β_M) of the staggered first derivative of ``order`` = 2M,

        D⁺u_{i+½} = Σ_m β_m (u_{i+m} − u_{i−m+1}) / h,

    exact for polynomials of degree 2M − 1 (Fornberg 1988): Σ_m 2 β_m (m − ½)^{2k+1} = δ_{k0}
    for k = 0..M−1. Order 2: β = (1,); order 4: (9/8, −1/24).
    """
    if order < 2 or order % 2:
        raise ValueError(f"order = {order} must be an even integer >= 2")
    m = order // 2
    a = [[2 * Fraction(2 * j - 1, 2) ** (2 * k + 1) for j in range(1, m + 1)] for k in range(m)]
    rhs = [Fraction(int(k == 0)) for k in range(m)]
    for c in range(m):                       # exact Gauss elimination (a Vandermonde system)
        piv = next(r for r in range(c, m) if a[r][c] != 0)
        a[c], a[piv], rhs[c], rhs[piv] = a[piv], a[c], rhs[piv], rhs[c]
        for r in range(m):
            if r != c and a[r][c] != 0:
                f = a[r][c] / a[c][c]
                a[r] = [x - f * y for x, y in zip(a[r], a[c])]
                rhs[r] -= f * rhs[c]
    return tuple(rhs[k] / a[k][k] for k in range(m))


def staggered_coefficients(order: int) -> np.ndarray:
    """(β_1, ..., β_M) as float64."""
    return np.array([float(f) for f in staggered_fractions(order)])


def staggered_cfl_limit(order: int, dims: int = 2) -> float:
    """Largest stable r = c Δt / h of the staggered (variable-density) operator D⁻(b D⁺) on a
    grid of equal spacings: r ≤ 1 / (sqrt(dims) Σ|β_m|), 0.6061 for order 4 in 2-D."""
    return 1.0 / (sqrt(dims) * float(np.abs(staggered_coefficients(order)).sum()))


def d2_coefficients(order: int) -> np.ndarray:
    """Coefficients (a_0, ..., a_M) as float64."""
    return np.array([float(f) for f in d2_fractions(order)])


def stencil_sum(order: int) -> float:
    """S₂ = |a_0| + 2 Σ_j |a_j|, the operator's largest eigenvalue times h²."""
    a = d2_coefficients(order)
    return float(abs(a[0]) + 2 * np.abs(a[1:]).sum())


def cfl_limit(order: int, dims: int = 2) -> float:
    """Largest stable r = c Δt / h on a grid of equal spacings (0.7071 for order 2 in 2-D)."""
    return 2.0 / sqrt(dims * stencil_sum(order))


def max_time_step(order: int, spacings: tuple[float, ...], c_max: float) -> float:
    """Largest stable Δt for spacings (h_x, h_z, ...) and the largest sound speed c_max."""
    inv = sum(1.0 / (h * h) for h in spacings)
    return 2.0 / (c_max * sqrt(stencil_sum(order) * inv))


def symbol(order: int, wavenumbers, spacings, staggered: bool = False):
    """The scheme's spatial symbol Σ_d Σ_j a_j sin²(j k_d h_d / 2) / h_d² (staggered: Σ_d
    (Σ_j β_j sin((j − ½) k_d h_d))² / h_d²), such that sin²(ω Δt / 2) = (c Δt)² × it;
    wavenumbers may be arrays (broadcast)."""
    total = 0.0
    if staggered:
        b = staggered_coefficients(order)
        for k, h in zip(wavenumbers, spacings):
            d1 = sum(b[j - 1] * np.sin((j - 0.5) * k * h) for j in range(1, b.size + 1))
            total = total + d1 ** 2 / h ** 2
    else:
        a = d2_coefficients(order)
        for k, h in zip(wavenumbers, spacings):
            total = total + sum(a[j] * np.sin(j * k * h / 2.0) ** 2 for j in range(1, a.size)) / h ** 2
    return total


def discrete_omega(order: int, wavenumbers, spacings, c: float, dt: float, staggered: bool = False):
    """Angular frequency of a plane wave or box mode on the grid:

        sin²(ω Δt / 2) = (c Δt)² symbol,

    ``dt = 0`` the semi-discrete limit ω = 2 c √symbol; beyond the CFL limit the real part
    π/Δt (the mode grows). A float for scalar wavenumbers, else an array.
    """
    s = symbol(order, wavenumbers, spacings, staggered)
    if dt == 0.0:
        w = 2.0 * c * np.sqrt(s)
    else:
        w = 2.0 * np.arcsin(np.minimum(c * dt * np.sqrt(s), 1.0)) / dt
    return float(w) if np.ndim(w) == 0 else w
