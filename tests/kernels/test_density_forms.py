"""The variable-density update (kernels/density/): both forms against each other and against
a numpy transcription of the discrete operator, its symmetry, and the discrete energy it
conserves in a closed box with stiff contrasts."""

from types import SimpleNamespace

import numpy as np
import pytest
import warp as wp

from warpsonar.solver import device
from warpsonar.kernels.density import density_kernels
from warpsonar.grid.media import MediumGrid
from warpsonar.grid.stencils import staggered_coefficients, staggered_cfl_limit
from warpsonar.solver.stepper import TileStepper
from warpsonar.grid.tiles import Tile

device.resolve("cpu")

SIGMA = {"pressure-release": -1.0, "rigid": 1.0}


def divergence(p, bx, bz, order, sides):
    """Numpy D⁻(B D⁺ p): p mirrored with σ per side (top, bottom, left, right), the fluxes'
    ghost faces with −σ (the module docstring of kernels/density/faces.py)."""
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
@pytest.mark.parametrize("rows", [None, (5, 30)])
def test_cell_and_row_forms_are_bit_identical(order, dtype, mechanisms, rows):
    """The CUDA form (one thread per node) and the CPU form (native row loops) compute the same
    fluxes, update and relaxation memories bit for bit, over every row or over a range of
    rows that starts off a band's boundary (a copy edge's tile: the rows outside untouched)."""
    K = density_kernels(order, dtype, mechanisms)
    M, nz1, nx1 = order // 2, 37, 29
    r0, r1 = rows or (0, nz1)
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
            wp.launch(K.flux_cell, (r1 - r0, nx1), [a["p"], fx, fz, a["bx"], a["bz"], r0, 0, nz1, nx1], device="cpu")
            wp.launch(K.update_cell, (r1 - r0, nx1), upd + [r0, 0, nz1, nx1], device="cpu")
        else:
            blocks = -(-(r1 - r0) // K.block)
            wp.launch(K.flux_rows, blocks, [a["p"], fx, fz, a["bx"], a["bz"], r0, r1, 0, 0, nz1, nx1], device="cpu")
            wp.launch(K.update_rows, blocks, upd + [r0, r1, 0, 0, nz1, nx1], device="cpu")
        out[form] = [fx.numpy(), fz.numpy(), a["q"].numpy(), a["xi"].numpy()]
    for c, r in zip(out["cell"], out["rows"]):
        assert np.array_equal(c, r)
    q = out["rows"][2]
    outside = np.r_[0:M + r0, M + r1:nz1 + 2 * M]
    assert np.array_equal(q[outside], data["q"].astype(npt)[outside])
    assert not np.array_equal(q[M + r0:M + r1], data["q"].astype(npt)[M + r0:M + r1])


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("order", [2, 4, 8])
@pytest.mark.parametrize("mechanisms", [0, 3])
def test_the_folded_update_is_the_flux_form_where_b_is_constant(order, dtype, mechanisms):
    """Where b is constant the folded one-pass stencil γ (D⁻D⁺ along each axis) replaces the two
    passes: a tile's rows [4, 33) folded on the columns [c0, c1) (the fluxes' divergence outside,
    in the same pass), the fluxes computed only outside [c0 + M, c1 − M), against both passes
    over everything — to round-off, each form; the cell and row forms bit-identical."""
    K = density_kernels(order, dtype, mechanisms)
    M, nz1, nx1 = order // 2, 37, 41
    r0, r1, c0, c1 = 4, 33, M + 3, nx1 - M - 5
    npt = np.float32 if dtype == "float32" else np.float64
    rng = np.random.default_rng(order + 7 * mechanisms)
    L = max(mechanisms, 1)
    b0 = 0.7
    data = dict(p=rng.standard_normal((nz1 + 2 * M, nx1 + 2 * M)), q=rng.standard_normal((nz1 + 2 * M, nx1 + 2 * M)),
                bx=np.full((nz1, nx1 - 1), b0), bz=np.full((nz1 - 1, nx1), 1.3 * b0), kt=rng.random((nz1, nx1)),
                xi=rng.random((L, nz1, nx1)), w=rng.random((L, nz1, nx1)), decay=rng.random(L))
    out = {}
    for form in ("two passes", "cell", "rows"):
        a = {k: wp.array(v.astype(npt), device="cpu") for k, v in data.items()}
        fx = wp.zeros((nz1, nx1 - 1 + 2 * M), dtype=a["p"].dtype, device="cpu")
        fz = wp.zeros((nz1 - 1 + 2 * M, nx1), dtype=a["p"].dtype, device="cpu")
        upd = [a["p"], a["q"], fx, fz, a["kt"], a["xi"], a["w"], a["decay"]]
        fold = upd + [wp.array(np.full(nz1, b0, npt), device="cpu"), wp.array(np.full(nz1, 1.3 * b0, npt), device="cpu")]
        flux = [a["p"], fx, fz, a["bx"], a["bz"]]
        blocks, flux_blocks = -(-(r1 - r0) // K.block), -(-(r1 - r0 + 2 * M) // K.block)
        if form == "two passes":
            wp.launch(K.flux_rows, flux_blocks, flux + [r0 - M, r1 + M, 0, 0, nz1, nx1], device="cpu")
            wp.launch(K.update_rows, blocks, upd + [r0, r1, 0, 0, nz1, nx1], device="cpu")
        elif form == "cell":
            for lo, hi in ((0, c0 + M), (c1 - M, nx1)):
                wp.launch(K.flux_cell, (r1 - r0 + 2 * M, hi - lo), flux + [r0 - M, lo, nz1, nx1], device="cpu")
            wp.launch(K.fold_cell, (r1 - r0, nx1), fold + [r0, c0, c1, nz1, nx1], device="cpu")
        else:
            wp.launch(K.flux_rows, flux_blocks, flux + [r0 - M, r1 + M, c0 + M, c1 - M, nz1, nx1], device="cpu")
            wp.launch(K.fold_rows, blocks, fold + [r0, r1, c0, c1, nz1, nx1], device="cpu")
        out[form] = [a["q"].numpy(), a["xi"].numpy()]
    for c, r in zip(out["cell"], out["rows"]):
        assert np.array_equal(c, r)
    eps = 1e-5 if dtype == "float32" else 1e-13
    for c, r in zip(out["two passes"], out["rows"]):
        assert np.abs(c - r).max() <= eps * np.abs(c).max()
    q0 = data["q"].astype(npt)
    assert not np.array_equal(out["rows"][0][M + r0:M + r1, M + c0:M + c1], q0[M + r0:M + r1, M + c0:M + c1])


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
    tile = Tile(extent=((0.0, n[0] * 1e-3), (0.0, n[1] * 1e-3)), divisions=(n[0], n[1]), order=order)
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
def test_time_step_bound_with_node_weights_is_a_bound(order):
    """The bound of a tiled run's tile (K here K/W): the Gershgorin bound of W^{1/2} L W^{−1/2}
    is above the largest eigenvalue of L = diag(K/W) D⁻(b D⁺) (dense, p = 0 outside, random
    K, b and W in [0.5, 1.5]), no more restrictive than the plain bound of K/W (the larger step
    of the two is taken), and equal to it where W = 1."""
    from warpsonar.grid.stencils import staggered_coefficients

    rng = np.random.default_rng(order)
    nz1, nx1, h = 9, 11, (1e-3, 1.5e-3)
    K = rng.uniform(1.0, 3.0, (nz1, nx1)) * 2.25e9
    W = rng.uniform(0.5, 1.5, (nz1, 1)) * np.ones((1, nx1))
    bx, bz = rng.uniform(0.5, 1.0, (nz1, nx1 - 1)) * 1e-3, rng.uniform(0.5, 1.0, (nz1 - 1, nx1)) * 1e-3
    med = MediumGrid(k_unrelaxed=K / W, bx=bx, bz=bz, weights=None, taus=np.zeros(0), averaging="harmonic")
    beta = staggered_coefficients(order)
    n = nz1 * nx1
    A = np.zeros((n, n))
    idx = lambda j, i: j * nx1 + i
    for (b, axis) in ((bx, 1), (bz, 0)):                 # faces between nodes k and k + 1 along the axis
        for f in np.ndindex(b.shape):
            g = np.zeros(n)
            for m, bm in enumerate(beta, 1):
                for off, sign in ((m, 1.0), (-m + 1, -1.0)):
                    j, i = (f[0], f[1] + off) if axis == 1 else (f[0] + off, f[1])
                    if 0 <= j < nz1 and 0 <= i < nx1:
                        g[idx(j, i)] += sign * bm / h[1 - axis]
            A += b[f] * np.outer(g, g)
    lam = np.max(np.linalg.eigvals(np.diag((K / W).ravel()) @ A).real)
    weighted = med.max_time_step(order, h, node_weights=W)
    assert weighted <= 2.0 / np.sqrt(lam) * (1 + 1e-12)
    assert weighted >= med.max_time_step(order, h) * (1 - 1e-12)
    ones = MediumGrid(k_unrelaxed=K, bx=bx, bz=bz, weights=None, taus=np.zeros(0), averaging="harmonic")
    assert ones.max_time_step(order, h, node_weights=np.ones((nz1, 1))) == pytest.approx(ones.max_time_step(order, h),
                                                                                       rel=1e-13)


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
    tile = Tile(extent=((0.0, 0.02), (0.0, 0.01)), divisions=(20, 10), order=4)
    nz1, nx1 = tile.shape
    med = MediumGrid(k_unrelaxed=np.full((nz1, nx1), 1000.0 * 1500.0 ** 2), bx=np.full((nz1, nx1 - 1), 1e-3),
                     bz=np.full((nz1 - 1, nx1), 1e-3), weights=None, taus=np.zeros(0), averaging="harmonic")
    assert med.max_time_step(4, tile.spacing) * 1500.0 / 1e-3 == pytest.approx(staggered_cfl_limit(4), rel=1e-12)
    assert staggered_cfl_limit(4) == pytest.approx(0.6061, abs=1e-4)
    assert staggered_cfl_limit(8) == pytest.approx(0.5497, abs=1e-4)


@pytest.mark.parametrize("order", [2, 4, 8])
@pytest.mark.parametrize("form", ["cell", "rows"])
def test_energy_is_conserved_around_a_rigid_body(order, form):
    """A rigid blob inside the box: faces whose stencils would reach into it use narrower
    stencils and the nodes reading them are corrected (kernels/density/walls.py); the operator stays
    symmetric, so the discrete energy over the open nodes is conserved, and nothing inside the
    body moves."""
    from warpsonar.grid.media import _face_reach

    rng = np.random.default_rng(order)
    tile = Tile(extent=((0.0, 0.03), (0.0, 0.024)), divisions=(30, 24), order=order)
    nz1, nx1 = tile.shape
    Z, X = np.mgrid[0:nz1, 0:nx1]
    rigid = (X - 14.3) ** 2 + (Z - 11.6) ** 2 <= 5.2 ** 2
    rho = np.where(rng.random((nz1, nx1)) > 0.5, 1000.0, 1900.0)
    c = np.where(rng.random((nz1, nx1)) > 0.5, 1500.0, 1700.0)
    M = order // 2
    xr, zr = _face_reach(rigid, M, 1), _face_reach(rigid, M, 0)
    bx = np.where(xr == 0, 0.0, 2 / (rho[:, 1:] + rho[:, :-1]))
    bz = np.where(zr == 0, 0.0, 2 / (rho[1:] + rho[:-1]))
    K = np.where(rigid, 0.0, rho * c * c)
    med = MediumGrid(k_unrelaxed=K, bx=bx, bz=bz, weights=None, taus=np.zeros(0), averaging="harmonic",
                     x_reach=xr, z_reach=zr)
    assert 0 < np.count_nonzero((xr > 0) & (xr < M)) or order == 2
    dt = 0.9 * med.max_time_step(order, tile.spacing)
    bnd = SimpleNamespace(**{k: "pressure-release" for k in ("top", "bottom", "left", "right")})
    st = TileStepper(tile, bnd, None, dt, 4, None, (), dtype="float64", form=form, medium=med)
    p0 = np.where(rigid, 0.0, rng.standard_normal(tile.shape))
    p0[0] = p0[-1] = p0[:, 0] = p0[:, -1] = 0.0
    st.set_fields(p0, p0)
    open_ = ~rigid & (K > 0)
    open_[0] = open_[-1] = open_[:, 0] = open_[:, -1] = False
    # the energy: Σ (Δp)²/(Δt² K) + Σ_faces B (G pⁿ⁺¹)(G pⁿ), G the reduced-stencil gradient
    beta_of = {m: staggered_coefficients(2 * m) for m in range(1, M + 1)}

    def grad(p):
        P = -np.pad(p, M, mode="reflect")     # odd mirror beyond the p = 0 sides
        P[M:-M, M:-M] = p
        gx = np.zeros((nz1, nx1 - 1))
        gz = np.zeros((nz1 - 1, nx1))
        for m_r in range(1, M + 1):
            cx = sum(b * (P[M:-M, M + m:M + m + nx1 - 1] - P[M:-M, M - m + 1:M - m + nx1]) for m, b in enumerate(beta_of[m_r], 1))
            cz = sum(b * (P[M + m:M + m + nz1 - 1, M:-M] - P[M - m + 1:M - m + nz1, M:-M]) for m, b in enumerate(beta_of[m_r], 1))
            gx = np.where(xr == m_r, cx, gx)
            gz = np.where(zr == m_r, cz, gz)
        return gx, gz

    def energy():
        a, b = st.pressure_previous(), st.pressure()
        ga, gb = grad(a), grad(b)
        kin = np.sum(np.where(open_, (b - a) ** 2 / (dt * dt * np.where(K > 0, K, 1.0)), 0.0))
        pot = np.sum(bx / tile.dx ** 2 * ga[0] * gb[0]) + np.sum(bz / tile.dz ** 2 * ga[1] * gb[1])
        return 0.5 * (kin + pot)

    st.step()
    e0 = energy()
    for _ in range(3000):
        st.step()
    assert abs(energy() / e0 - 1) <= 1e-10
    assert np.all(st.pressure()[rigid] == 0.0)
    st.close()


def _seabed_scene(dtype="float64"):
    from warpsonar.scene import (Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene,
                                 SeabedSpec, TimeSpec, Water)
    from warpsonar.scene.seabed import FractalSeabed
    from warpsonar.scene.signals import Ricker

    return Scene(domain=Domain((0.0, 0.08), (0.0, 0.06)), water=Water(1500.0, 1000.0),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="rigid"),
                 sources=(PointSource((0.03, 0.015), Ricker(60e3), "tx"),),
                 receivers=(Receiver((0.05, 0.02), "rx"), Receiver((0.04, 0.045), "buried")),
                 grid=GridSpec(ppw=10, order=4, courant=0.5, dtype=dtype), time=TimeSpec(8e-5),
                 output=OutputSpec("unused.h5"),
                 seabed=SeabedSpec(FractalSeabed(0.035, 1.5, 0.002, 0.04, (0.0, 0.08), seed=3),
                                   kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5)),
                 objects=(Circle((0.055, 0.034), 0.004, "rigid", name="cylinder"),))


def test_whole_runs_agree_between_forms_and_threads():
    """A rough lossy sediment, a rigid cylinder, absorbing layers crossing the interface: the
    CPU form equals the CUDA form to 1e-12 (float64), and two threads equal one bit for bit."""
    from warpsonar.solver.simulation import Simulation

    out = {}
    for key, kw in (("cell", dict(form="cell", threads=1)), ("rows1", dict(form="rows", threads=1)),
                    ("rows2", dict(form="rows", threads=2))):
        sim = Simulation(_seabed_scene(), **kw)
        if key == "rows2":
            assert sim.stepper.threads_used == 2
        out[key] = sim.run(progress=False).receiver_pressure
        sim.close()
    peak = np.abs(out["cell"]).max()
    assert peak > 0
    assert np.abs(out["cell"] - out["rows1"]).max() <= 1e-12 * peak
    assert np.array_equal(out["rows1"], out["rows2"])
