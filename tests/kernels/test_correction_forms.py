"""The time correction's kernels (kernels/correction.py): the row form and the cell form of
both passes equal the formula of the docstring, and a whole run of time order 4 (a
fluid seabed, absorbing sides, a c(z) profile) is the same with either form and with one or
two CPU threads."""

import numpy as np
import pytest
import warp as wp

from conftest import scene_text
from warpsonar.kernels.correction import correction_kernels
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation
from warpsonar.grid.stencils import d2_coefficients


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("name", ["laplace", "apply"])
@pytest.mark.parametrize("order", [2, 4])
def test_both_forms_are_the_docstrings_pass(dtype, name, order):
    """Both forms over rows 1–34 and columns 1–43 of a 40 x 50 tile with odd top and left
    sides: Δ of the given order, and (pass 1) the odd images of the first R rows and columns in
    the ghost nodes; nothing else written."""
    M, nz1, nx1 = 4, 40, 50
    npt = np.float32 if dtype == "float32" else np.float64
    rng = np.random.default_rng(3)
    src = rng.standard_normal((nz1 + 2 * M, nx1 + 2 * M)).astype(npt)
    coef = rng.standard_normal((nz1, nx1)).astype(npt)
    dst0 = rng.standard_normal(src.shape).astype(npt)
    cx, cz = npt(1 / 4e-6), npt(1 / 9e-6)
    K = correction_kernels(dtype, M, order)
    rows, cols = (1, 35), (1, 43)
    odd = [1, 0, 1, 0]                                    # top and left odd
    out = {}
    for form in ("cell", "rows"):
        s, d, c = (wp.array(a, device="cpu") for a in (src, dst0.copy(), coef))
        kern = getattr(K, f"{name}_{form}")
        if form == "cell":
            dims = (rows[1] - rows[0], cols[1] - cols[0])
            wp.launch(kern, dim=dims, inputs=[s, d, c, cx, cz, rows[0], cols[0], nz1, nx1, *odd], device="cpu")
        else:
            blocks = -(-(rows[1] - rows[0]) // K.block)
            wp.launch(kern, dim=blocks, inputs=[s, d, c, cx, cz, *rows, *cols, nz1, nx1, *odd], device="cpu")
        out[form] = d.numpy()
    a = d2_coefficients(order)
    R = len(a) - 1
    r, cc = slice(rows[0] + M, rows[1] + M), slice(cols[0] + M, cols[1] + M)
    at = lambda dj, di: src[rows[0] + M + dj:rows[1] + M + dj, cols[0] + M + di:cols[1] + M + di]
    lap = (a[0] * (cx + cz) * at(0, 0) + cx * sum(a[m] * (at(0, m) + at(0, -m)) for m in range(1, R + 1))
           + cz * sum(a[m] * (at(m, 0) + at(-m, 0)) for m in range(1, R + 1)))
    ref = dst0.copy().astype(float)
    ref[r, cc] = coef[rows[0]:rows[1], cols[0]:cols[1]] * lap + (ref[r, cc] if name == "apply" else 0)
    written = np.zeros(src.shape, dtype=bool)
    written[r, cc] = True
    if name == "laplace":                                 # the odd images beyond the top and left sides
        for m in range(1, R + 1):
            ref[M - m, cc] = -ref[M + m, cc]
            ref[r, M - m] = -ref[r, M + m]
            written[M - m, cc] = written[r, M - m] = True
    tol = (1e-6 if dtype == "float32" else 1e-14) * np.abs(ref).max()
    assert np.array_equal(out["cell"], out["rows"])
    assert np.abs(out["rows"] - ref).max() <= tol
    assert np.array_equal(out["rows"][~written], dst0[~written])


def scene(dtype):
    text = scene_text(x=(0.0, 0.06), z=(0.0, 0.05), top="pressure-release", bottom="absorbing", left="absorbing",
                      right="absorbing", receivers=[(0.05, 0.045), (0.01, 0.02)], grid="ppw = 10", order=8,
                      courant=0.8, dtype=dtype, duration=1.2e-4,
                      extra='\n[[source]]\nposition = [0.03, 0.01]\nsignal = { type = "ricker", frequency = 60e3 }\n'
                            '\n[seabed]\ndepth = 0.035\nsound_speed = 1700.0\ndensity = 1900.0\n')
    text = text.replace('right = "absorbing"', 'right = "absorbing"\n\n[boundary.absorbing]\ncells = 6')
    text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.05], c = [1500.0, 1530.0] }")
    text = text.replace("[grid]", "[grid]\ntime_order = 4")
    return parse_scene(text)


def traces(sc, **kw):
    sim = Simulation(sc, **kw)
    try:
        assert sim.stepper._corr is not None
        return sim.run(progress=False).receiver_pressure
    finally:
        sim.close()


@pytest.mark.parametrize("dtype, tol", [("float64", 1e-12), ("float32", 2e-5)])
def test_a_corrected_run_is_the_same_in_both_forms(dtype, tol):
    sc = scene(dtype)
    rows = traces(sc, form="rows", threads=1)
    cell = traces(sc, form="cell")
    assert np.abs(rows).max() > 0
    assert np.max(np.abs(rows - cell)) <= tol * np.max(np.abs(cell))


def test_a_corrected_run_on_two_threads_is_bit_identical_to_one():
    sc = scene("float32")
    assert np.array_equal(traces(sc, threads=1), traces(sc, threads=2))
