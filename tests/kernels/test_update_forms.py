"""The two forms of every kernel agree on the CPU (so the CUDA form is tested without a GPU),
and the ghost-node fill is the mirror it claims to be."""

import numpy as np
import pytest
import warp as wp

from warpsonar.solver.device import init
from warpsonar.kernels.boundary import mirror_kernels
from warpsonar.kernels.update import ROW_BLOCK, update_kernels

init()


def _launch(kernels, form, P, Q, K2, k2, inv, nz1, nx1, T):
    p = wp.array(P.astype(T), device="cpu")
    q = wp.array(Q.astype(T), device="cpu")
    kf = wp.array(K2.astype(T), device="cpu")
    args = [p, q, kf, T(k2), T(inv[0]), T(inv[1])]
    if form == "cell":
        wp.launch(kernels.cell, dim=(nz1, nx1), inputs=args, device="cpu")
    else:
        wp.launch(kernels.rows, dim=-(-nz1 // ROW_BLOCK), inputs=args + [0, nz1, nx1], device="cpu")
    return q.numpy().astype(np.float64)


def _numpy_update(order, P, Q, k2, inv):
    from warpsonar.grid.stencils import d2_coefficients

    a = d2_coefficients(order)
    m = order // 2
    c = P[m:-m, m:-m]
    lx = sum(a[k] * (P[m:-m, m + k:P.shape[1] - m + k] + P[m:-m, m - k:P.shape[1] - m - k]) for k in range(1, m + 1))
    lz = sum(a[k] * (P[m + k:P.shape[0] - m + k, m:-m] + P[m - k:P.shape[0] - m - k, m:-m]) for k in range(1, m + 1))
    return 2 * c - Q[m:-m, m:-m] + k2 * (inv[0] * lx + inv[1] * lz + a[0] * (inv[0] + inv[1]) * c)


@pytest.mark.parametrize("order", [2, 4, 6, 8])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("uniform", [True, False])
def test_row_form_equals_cell_form_and_the_update_formula(order, dtype, uniform):
    rng = np.random.default_rng(order)
    m = order // 2
    nz1, nx1 = 70, 45                    # 70 rows: three blocks, the last one partial
    P = rng.standard_normal((nz1 + 2 * m, nx1 + 2 * m))
    Q = rng.standard_normal(P.shape)
    K2 = 0.05 + 0.05 * rng.random((nz1, nx1)) if not uniform else np.zeros((1, 1))
    k2, inv = 0.07, (1.3, 0.7)
    T = np.float32 if dtype == "float32" else np.float64
    kern = update_kernels(order, dtype, uniform)
    cell = _launch(kern, "cell", P, Q, K2, k2, inv, nz1, nx1, T)
    rows = _launch(kern, "rows", P, Q, K2, k2, inv, nz1, nx1, T)
    tol = 2e-6 if dtype == "float32" else 1e-14
    assert np.max(np.abs(cell - rows)) <= tol * np.max(np.abs(cell))
    want = _numpy_update(order, P.astype(T).astype(float), Q.astype(T).astype(float),
                         K2.astype(T).astype(float) if not uniform else float(T(k2)), inv)
    assert np.max(np.abs(cell[m:-m, m:-m] - want)) <= 10 * tol * np.max(np.abs(want))
    # ghost nodes are read, never written
    assert np.array_equal(cell[:m], Q[:m].astype(T).astype(float))


@pytest.mark.parametrize("halo", [1, 2, 3, 4])
@pytest.mark.parametrize("form", ["cell", "sides"])
def test_mirror_fill_is_odd_for_pressure_release_and_even_for_rigid(halo, form):
    rng = np.random.default_rng(halo)
    nz1, nx1 = 9, 13
    P = rng.standard_normal((nz1 + 2 * halo, nx1 + 2 * halo))
    p = wp.array(P.astype(np.float64), device="cpu")
    signs = (-1.0, 1.0, 1.0, -1.0)       # top p = 0, bottom rigid, left rigid, right p = 0
    kern = mirror_kernels(halo, "float64")
    dim = (4, halo, max(nz1, nx1)) if form == "cell" else 4
    wp.launch(getattr(kern, form), dim=dim, inputs=[p, wp.vec4(*signs), nz1, nx1], device="cpu")
    out = p.numpy()
    h = halo
    inner = slice(h, h + nx1)
    for k in range(1, h + 1):
        assert np.array_equal(out[h - k, inner], -P[h + k, inner])
        assert np.array_equal(out[h + nz1 - 1 + k, inner], P[h + nz1 - 1 - k, inner])
        assert np.array_equal(out[h:h + nz1, h - k], P[h:h + nz1, h + k])
        assert np.array_equal(out[h:h + nz1, h + nx1 - 1 + k], -P[h:h + nz1, h + nx1 - 1 - k])
    assert np.array_equal(out[:h, :h], P[:h, :h])            # corners untouched


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_max_abs_kernel_finds_the_peak_and_non_finite_values(dtype):
    """The CUDA form of the blow-up check (the CPU reads the field through numpy)."""
    from warpsonar.kernels.points import point_kernels

    T = np.float32 if dtype == "float32" else np.float64
    a = np.random.default_rng(1).standard_normal((17, 23)).astype(T)
    a[5, 7] = -9.5
    out = wp.zeros(1, dtype=wp.float32 if dtype == "float32" else wp.float64, device="cpu")
    bad = wp.zeros(1, dtype=int, device="cpu")
    k = point_kernels(dtype)["max_abs"]
    wp.launch(k, dim=a.shape, inputs=[wp.array(a, device="cpu"), out, bad], device="cpu")
    assert out.numpy()[0] == pytest.approx(9.5) and bad.numpy()[0] == 0
    a[3, 3] = np.nan
    wp.launch(k, dim=a.shape, inputs=[wp.array(a, device="cpu"), out, bad], device="cpu")
    assert bad.numpy()[0] == 1
