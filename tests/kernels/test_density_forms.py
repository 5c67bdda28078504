"""The variable-density update (kernels/density.py): both forms against each other and against
a numpy transcription of the discrete operator, its symmetry, and the discrete energy it
conserves in a closed box with stiff contrasts."""

from types import SimpleNamespace

import numpy as np
import pytest
import warp as wp

from warpsonar import device
from warpsonar.kernels.density import density_kernels
from warpsonar.media import MediumGrid
from warpsonar.stencils import staggered_coefficients, staggered_cfl_limit
from warpsonar.stepper import TileStepper
from warpsonar.tiling import Tile

device.resolve("cpu")

SIGMA = {"pressure-release": -1.0, "rigid": 1.0}


def divergence(p, bx, bz, order, sides):
    """Numpy D⁻(B D⁺ p): p mirrored with σ per side (top, bottom, left, right), the fluxes'
    ghost faces with −σ (the module docstring of kernels/density.py)."""
    M = order // 2
    beta = staggered_coefficients(order)
    nz1, nx1 = p.shape
    P = np.zeros((nz1 + 2 * M, nx1 + 2 * M))
    P[M:-M, M:-M] = p
    st, sb, sl, sr = sides
    for k in range(1, M + 1):
        P[M - k, M:-M] = st * P[M + k, M:-M]
        P[M + nz1 - 1 + k, M:-M] = sb * P[M + nz1 - 1 - k, M:-M]
        P[M:-M, M - k] = sl * P[M:-M, M + k]
        P[M:-M, M + nx1 - 1 + k] = sr * P[M:-M, M + nx1 - 1 - k]
    fx = np.zeros((nz1, nx1 - 1 + 2 * M))
    fz = np.zeros((nz1 - 1 + 2 * M, nx1))
    for i in range(nx1 - 1):
        fx[:, i + M] = bx[:, i] * sum(b * (P[M:-M, i + M + m] - P[M:-M, i + M - m + 1]) for m, b in enumerate(beta, 1))
    for j in range(nz1 - 1):
        fz[j + M] = bz[j] * sum(b * (P[j + M + m, M:-M] - P[j + M - m + 1, M:-M]) for m, b in enumerate(beta, 1))
    for k in range(M):
        fx[:, M - 1 - k] = -sl * fx[:, M + k]
        fx[:, M + nx1 - 1 + k] = -sr * fx[:, M + nx1 - 2 - k]
        fz[M - 1 - k] = -st * fz[M + k]
        fz[M + nz1 - 1 + k] = -sb * fz[M + nz1 - 2 - k]
    d = np.zeros_like(p)
    for i in range(nx1):
        d[:, i] += sum(b * (fx[:, i + M + m - 1] - fx[:, i + M - m]) for m, b in enumerate(beta, 1))
    for j in range(nz1):
        d[j] += sum(b * (fz[j + M + m - 1] - fz[j + M - m]) for m, b in enumerate(beta, 1))
    return d


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("order", [2, 4, 8])
@pytest.mark.parametrize("mechanisms", [0, 3])
def test_cell_and_row_forms_are_bit_identical(order, dtype, mechanisms):
    """The CUDA form (one thread per node) and the CPU form (native row loops) compute the same
    fluxes, update and relaxation memories bit for bit."""
    K = density_kernels(order, dtype, mechanisms)
    M, nz1, nx1 = order // 2, 37, 29
    npt = np.float32 if dtype == "float32" else np.float64
    rng = np.random.default_rng(order + mechanisms)
    L = max(mechanisms, 1)
    data = dict(p=rng.standard_normal((nz1 + 2 * M, nx1 + 2 * M)), q=rng.standard_normal((nz1 + 2 * M, nx1 + 2 * M)),
                bx=rng.random((nz1, nx1 - 1)), bz=rng.random((nz1 - 1, nx1)), kt=rng.random((nz1, nx1)),
                xi=rng.random((L, nz1, nx1)), w=rng.random((L, nz1, nx1)), decay=rng.random(L))
    out = {}
    for form in ("cell", "rows"):
        a = {k: wp.array(v.astype(npt), device="cpu") for k, v in data.items()}
        fx = wp.zeros((nz1, nx1 - 1 + 2 * M), dtype=a["p"].dtype, device="cpu")
        fz = wp.zeros((nz1 - 1 + 2 * M, nx1), dtype=a["p"].dtype, device="cpu")
        upd = [a["p"], a["q"], fx, fz, a["kt"], a["xi"], a["w"], a["decay"]]
        if form == "cell":
            wp.launch(K.flux_cell, (nz1, nx1), [a["p"], fx, fz, a["bx"], a["bz"], nz1, nx1], device="cpu")
            wp.launch(K.update_cell, (nz1, nx1), upd + [nz1, nx1], device="cpu")
        else:
            bands = -(-nz1 // K.band)
            wp.launch(K.flux_rows, bands, [a["p"], fx, fz, a["bx"], a["bz"], 0, nz1, nx1], device="cpu")
            wp.launch(K.update_rows, bands, upd + [0, nz1, nx1], device="cpu")
        out[form] = [fx.numpy(), fz.numpy(), a["q"].numpy(), a["xi"].numpy()]
    for c, r in zip(out["cell"], out["rows"]):
        assert np.array_equal(c, r)


def _random_medium(tile, rng, contrast):
    """Random node materials of the given (c, ρ) pairs; faces take the arithmetic ρ."""
    nz1, nx1 = tile.shape
    pick = rng.integers(0, len(contrast), size=(nz1, nx1))
    c = np.array([cc for cc, _ in contrast])[pick]
    rho = np.array([rr for _, rr in contrast])[pick]
    return MediumGrid(k_unrelaxed=rho * c * c, bx=2 / (rho[:, 1:] + rho[:, :-1]), bz=2 / (rho[1:] + rho[:-1]),
                      weights=None, taus=np.zeros(0), averaging="harmonic")


def _box(order, sides, form="rows", contrast=((1500.0, 1000.0), (5000.0, 2700.0)), n=(30, 24), courant=0.9, seed=0):
    rng = np.random.default_rng(seed)
    tile = Tile(x=(0.0, n[0] * 1e-3), z=(0.0, n[1] * 1e-3), nx=n[0], nz=n[1], order=order)
    med = _random_medium(tile, rng, contrast)
    bnd = SimpleNamespace(**sides)
    dt = courant * med.max_time_step(order, tile.spacing)
    st = TileStepper(tile, bnd, None, dt, 4, None, (), dtype="float64", form=form, medium=med)
    p0 = rng.standard_normal(tile.shape)
    sg = [SIGMA[sides[k]] for k in ("top", "bottom", "left", "right")]
    for axis_slice, s in ((np.s_[0, :], sg[0]), (np.s_[-1, :], sg[1]), (np.s_[:, 0], sg[2]), (np.s_[:, -1], sg[3])):
        if s < 0:
            p0[axis_slice] = 0.0                     # p = 0 on pressure-release sides
    st.set_fields(p0, p0)
    return st, med, tile, dt, p0, sg


SIDES = dict(top="pressure-release", bottom="rigid", left="rigid", right="pressure-release")


@pytest.mark.parametrize("order", [2, 4, 8])
@pytest.mark.parametrize("form", ["cell", "rows"])
def test_one_step_matches_the_numpy_operator(order, form):
    st, med, tile, dt, p0, sg = _box(order, SIDES, form)
    st.step()
    bx, bz = med.bx / tile.dx ** 2, med.bz / tile.dz ** 2
    ref = p0 + dt * dt * med.k_unrelaxed * divergence(p0, bx, bz, order, sg)
    assert np.abs(st.pressure() - ref).max() <= 1e-13 * np.abs(ref).max()
    st.close()


@pytest.mark.parametrize("order", [2, 4, 8])
def test_operator_is_symmetric_in_the_energy_inner_product(order):
    """With p = 0 nodes removed and half weights on rigid sides' nodes (the trapezoid rule),
    W·D⁻(B D⁺) is symmetric: the reason the leapfrog conserves a discrete energy."""
    rng = np.random.default_rng(order)
    nz1, nx1 = 12, 15
    rho = np.where(rng.random((nz1, nx1)) > 0.5, 1000.0, 2700.0)
    bx, bz = 2 / (rho[:, 1:] + rho[:, :-1]), 2 / (rho[1:] + rho[:-1])
    sg = [SIGMA[SIDES[k]] for k in ("top", "bottom", "left", "right")]
    n = nz1 * nx1
    A = np.zeros((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1
        A[:, k] = divergence(e.reshape(nz1, nx1), bx, bz, order, sg).ravel()
    wz, wx = np.ones(nz1), np.ones(nx1)
    wz[-1] = wx[0] = 0.5                           # rigid bottom and left
    free = np.ones((nz1, nx1), bool)
    free[0] = free[:, -1] = False                  # pressure-release top and right
    f = free.ravel()
    As = (np.outer(wz, wx).ravel()[:, None] * A)[np.ix_(f, f)]
    assert np.abs(As - As.T).max() <= 1e-14 * np.abs(As).max()
    assert np.abs(A[np.ix_(f, f)] - A[np.ix_(f, f)].T).max() > 1e-3 * np.abs(As).max()   # unweighted: not


@pytest.mark.parametrize("order", [2, 4, 6, 8])
@pytest.mark.parametrize("contrast", ["rock", "air"])
def test_discrete_energy_is_conserved_with_stiff_contrasts(order, contrast):
    """A closed box of random water/rock (5000 m/s, 2700 kg/m³) or water/air (340 m/s,
    1.2 kg/m³) nodes, float64, courant 0.9 of the operator's bound, 4000 steps: the leapfrog's
    discrete energy E = Σ w (Δp)²/(Δt² K) − Σ w pⁿ⁺¹ D⁻(B D⁺)pⁿ changes by ≤ 1e-10."""
    mats = {"rock": ((1500.0, 1000.0), (5000.0, 2700.0)), "air": ((1500.0, 1000.0), (340.0, 1.2))}[contrast]
    st, med, tile, dt, p0, sg = _box(order, SIDES, "rows", mats, seed=order)
    bx, bz = med.bx / tile.dx ** 2, med.bz / tile.dz ** 2
    nz1, nx1 = tile.shape
    w = np.ones((nz1, nx1))
    w[-1, :] *= 0.5
    w[:, 0] *= 0.5

    def energy():
        a, b = st.pressure_previous(), st.pressure()
        return 0.5 * np.sum(w * (b - a) ** 2 / (dt * dt * med.k_unrelaxed)) \
            - 0.5 * np.sum(w * b * divergence(a, bx, bz, order, sg))

    st.step()
    e0 = energy()
    for _ in range(4000):
        st.step()
    assert abs(energy() / e0 - 1) <= 1e-10
    st.close()


def test_time_step_bound_is_the_staggered_cfl_limit_in_a_uniform_medium():
    tile = Tile(x=(0.0, 0.02), z=(0.0, 0.01), nx=20, nz=10, order=4)
    nz1, nx1 = tile.shape
    med = MediumGrid(k_unrelaxed=np.full((nz1, nx1), 1000.0 * 1500.0 ** 2), bx=np.full((nz1, nx1 - 1), 1e-3),
                     bz=np.full((nz1 - 1, nx1), 1e-3), weights=None, taus=np.zeros(0), averaging="harmonic")
    assert med.max_time_step(4, tile.spacing) * 1500.0 / 1e-3 == pytest.approx(staggered_cfl_limit(4), rel=1e-12)
    assert staggered_cfl_limit(4) == pytest.approx(0.6061, abs=1e-4)      # brief §3
    assert staggered_cfl_limit(8) == pytest.approx(0.5497, abs=1e-4)
