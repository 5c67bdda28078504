"""The discrete Laplacian of every order converges at that order on a smooth field
(the spatial order is checked on the operator: at high order the leapfrog time error
dominates a trace's error)."""

import numpy as np
import pytest
import warp as wp

from warpsonar.solver.device import init
from warpsonar.kernels.update import ROW_BLOCK, update_kernels

init()


def laplacian_error(order: int, ppw: float, form: str) -> float:
    """max |L f − ∇²f| / max |∇²f| for f = sin(kx x + 0.3) cos(kz z), one wavelength = 1 m."""
    m = order // 2
    k = 2 * np.pi
    kx, kz = k * np.cos(0.4), k * np.sin(0.4)
    h = 1.0 / ppw
    n = int(round(3 * ppw))                                   # three wavelengths of nodes
    coords = (np.arange(-m, n + m) * h)
    X, Z = np.meshgrid(coords, coords * 0.9)                   # dz = 0.9 dx: anisotropic spacing
    f = np.sin(kx * X + 0.3) * np.cos(kz * Z)
    exact = -(kx ** 2 + kz ** 2) * f[m:-m, m:-m]
    kern = update_kernels(order, "float64", True)
    p = wp.array(f, dtype=wp.float64, device="cpu")
    q = wp.array(2 * f, dtype=wp.float64, device="cpu")       # q = 2p: the update returns k2 · L p
    kf = wp.zeros((1, 1), dtype=wp.float64, device="cpu")
    args = [p, q, kf, 1.0, 1 / h ** 2, 1 / (0.9 * h) ** 2]
    nz1, nx1 = exact.shape
    if form == "cell":
        wp.launch(kern.cell, dim=(nz1, nx1), inputs=args, device="cpu")
    else:
        wp.launch(kern.rows, dim=-(-nz1 // ROW_BLOCK), inputs=args + [0, nz1, nx1], device="cpu")
    lap = q.numpy()[m:-m, m:-m]
    return float(np.max(np.abs(lap - exact)) / np.max(np.abs(exact)))


@pytest.mark.parametrize("order", [2, 4, 6, 8])
@pytest.mark.parametrize("form", ["cell", "rows"])
def test_laplacian_converges_at_its_order(order, form):
    coarse, fine = (10, 20) if order <= 4 else (8, 16)
    e1, e2 = laplacian_error(order, coarse, form), laplacian_error(order, fine, form)
    rate = np.log2(e1 / e2)
    assert abs(rate - order) <= 0.3, f"order {order}: errors {e1:.3e} -> {e2:.3e}, observed {rate:.2f}"
