"""Off-grid points: Lagrange weights reproduce polynomials, mirror folding at the sides."""

from types import SimpleNamespace

import numpy as np
import pytest

from warpsonar.grid.points import POINTS_PER_AXIS, lagrange_1d, point_stencil
from warpsonar.grid.tiles import Tile

TILE = Tile(extent=((0.0, 0.04), (0.0, 0.03)), divisions=(40, 30), order=4)
RIGID = SimpleNamespace(top="rigid", bottom="rigid", left="rigid", right="rigid")
PR = SimpleNamespace(top="pressure-release", bottom="pressure-release", left="rigid", right="rigid")


def evaluate(st, f):
    X, Z = np.meshgrid(TILE.x_nodes(), TILE.z_nodes())
    return float(np.sum(st.weights * f(X, Z)[st.rows, st.cols]))


@pytest.mark.parametrize("kind", list(POINTS_PER_AXIS))
def test_weights_reproduce_polynomials_of_their_degree(kind):
    deg = POINTS_PER_AXIS[kind] - 1
    f = lambda X, Z: (X / 0.01) ** deg + 0.5 * (Z / 0.01) ** deg - (X * Z / 1e-4)   # noqa: E731
    x, z = 0.01537, 0.01291
    st = point_stencil(TILE, RIGID, (x, z), kind)
    assert evaluate(st, f) == pytest.approx(f(x, z), rel=1e-10)
    assert st.weights.sum() == pytest.approx(1.0)


def test_a_point_on_a_node_is_that_node():
    st = point_stencil(TILE, RIGID, (0.012, 0.007), "cubic")
    assert list(zip(st.rows, st.cols, st.weights)) == [(7, 12, 1.0)]


def test_lagrange_nodes_straddle_the_point():
    nodes, w = lagrange_1d(3.25, 4)
    assert list(nodes) == [2, 3, 4, 5] and w.sum() == pytest.approx(1.0)


def test_folding_at_a_rigid_side_keeps_even_fields_exact():
    # cos(pi x / L) is even about both rigid sides: the folded stencil reproduces it
    f = lambda X, Z: np.cos(np.pi * X / 0.04) + 0 * Z      # noqa: E731
    st = point_stencil(TILE, RIGID, (0.0004, 0.015), "quintic")
    assert st.cols.min() >= 0
    assert evaluate(st, f) == pytest.approx(f(0.0004, 0.015), abs=1e-6)


def test_folding_at_a_pressure_release_side_is_odd_and_drops_the_side_nodes():
    f = lambda X, Z: np.sin(np.pi * Z / 0.03) + 0 * X      # noqa: E731  (odd about z = 0 and z = D)
    st = point_stencil(TILE, PR, (0.02, 0.0003), "quintic")
    assert 0 not in set(st.rows)
    assert evaluate(st, f) == pytest.approx(f(0.02, 0.0003), abs=1e-6)
    on_side = point_stencil(TILE, PR, (0.02, 0.0), "bilinear")
    assert np.all(on_side.weights == 0.0)
