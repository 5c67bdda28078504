"""The data model carries its axes as tuples: a tile, a domain, a layout's edges and a point
stencil read the same way in two dimensions and in three."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from warpsonar.coupling.layout import TileLayout, TileSpec, interfaces
from warpsonar.errors import SceneError
from warpsonar.grid.points import point_stencil
from warpsonar.grid.tiles import Tile, join_runs
from warpsonar.scene import SIDES, Domain
from warpsonar.scene.axes import AXES, SIDE_ENDS, array_axes, opposite, side_of, sides_of

BOX = Tile(extent=((0.0, 0.04), (-0.01, 0.02), (0.0, 0.03)), divisions=(40, 30, 15), order=4,
           pml=(1, 2, 3, 4, 5, 6))
RIGID_BOX = SimpleNamespace(**{s: "rigid" for s in sides_of(AXES[3])})


def test_the_sides_are_the_ends_of_the_axes():
    assert SIDES == sides_of(AXES[2]) == ("top", "bottom", "left", "right")
    assert sides_of(AXES[3]) == ("top", "bottom", "left", "right", "front", "back")
    for side, (axis, end) in SIDE_ENDS.items():
        assert side_of(axis, end) == side and opposite(opposite(side)) == side
        assert SIDE_ENDS[opposite(side)] == (axis, 1 - end)
    assert array_axes(AXES[3]) == ("z", "y", "x")


def test_a_tile_of_three_axes_counts_its_nodes_and_layers():
    assert BOX.axes == ("x", "y", "z") and BOX.sides == sides_of(AXES[3])
    assert BOX.shape == (16, 31, 41) and BOX.padded_shape == (20, 35, 45) and BOX.cells == 16 * 31 * 41
    assert BOX.spacing == pytest.approx((1e-3, 1e-3, 2e-3))
    assert BOX.core == (slice(1, 16 - 2), slice(5, 31 - 6), slice(3, 41 - 4))
    # each side's layer runs over the nodes of the other two axes
    assert BOX.pml_cells == (1 + 2) * 41 * 31 + (3 + 4) * 31 * 16 + (5 + 6) * 41 * 16
    grown = BOX.grown({"front": 2, "bottom": 1})
    assert grown.bounds("y") == pytest.approx((-0.012, 0.02)) and grown.count("y") == 32
    assert grown.bounds("z") == pytest.approx((0.0, 0.032)) and grown.count("z") == 16
    assert grown.spacing == pytest.approx(BOX.spacing)


def test_a_two_axis_tile_names_its_axes_x_and_z():
    t = Tile(extent=((0.0, 0.04), (0.0, 0.03)), divisions=(40, 15), order=4, pml=(1, 2, 3, 4))
    assert (t.x, t.z, t.nx, t.nz) == ((0.0, 0.04), (0.0, 0.03), 40, 15)
    assert (t.dx, t.dz) == pytest.approx((1e-3, 2e-3)) and t.shape == (16, 41)
    assert t.core == (slice(1, 14), slice(3, 37)) and t.layers("left") == 3
    assert t.pml_cells == 3 * 41 + 7 * 16
    with pytest.raises(SceneError, match="for each side"):
        Tile(extent=((0.0, 1.0), (0.0, 1.0)), divisions=(4, 4), order=2, pml=(0, 0, 0, 0, 0, 0))
    with pytest.raises(SceneError, match="for each of the axes"):
        Tile(extent=((0.0, 1.0), (0.0, 1.0)), divisions=(4,), order=2)


def test_tiles_in_a_run_along_any_axis_join():
    a = Tile(extent=((0.0, 0.04), (0.0, 0.01), (0.0, 0.03)), divisions=(40, 10, 15), order=4, name="a",
             pml=(0, 0, 3, 3, 2, 0))
    b = Tile(extent=((0.0, 0.04), (0.01, 0.03), (0.0, 0.03)), divisions=(40, 20, 15), order=4, name="b",
             pml=(0, 0, 3, 3, 0, 5))
    (joined,), groups = join_runs([b, a], "y")
    assert joined.name == "a+b" and joined.bounds("y") == (0.0, 0.03) and joined.count("y") == 30
    assert joined.pml == (0, 0, 3, 3, 2, 5) and [t.name for t in groups[0]] == ["a", "b"]
    other = Tile(extent=b.extent, divisions=b.divisions, order=6, name="c", pml=b.pml)
    assert len(join_runs([a, other], "y")[0]) == 2                 # another order: two arrays


@pytest.mark.parametrize("kind, degree", [("bilinear", 1), ("cubic", 3), ("quintic", 5)])
def test_a_point_in_three_axes_reproduces_polynomials(kind, degree):
    f = lambda x, y, z: (x / 0.01) ** degree - 0.5 * (y / 0.01) ** degree * (z / 0.01) + x * y * z / 1e-6
    p = (0.01537, 0.00412, 0.01291)
    st = point_stencil(BOX, RIGID_BOX, p, kind)
    assert len(st.index) == 3 and len(st.weights) == (degree + 1) ** 3
    Z, Y, X = np.meshgrid(BOX.nodes_along("z"), BOX.nodes_along("y"), BOX.nodes_along("x"), indexing="ij")
    assert float(np.sum(st.weights * f(X, Y, Z)[st.index])) == pytest.approx(f(*p), rel=1e-10)


def test_a_point_stencil_of_two_axes_is_the_product_of_its_axes():
    t = Tile(extent=((0.0, 0.04), (0.0, 0.03)), divisions=(40, 30), order=4)
    side = SimpleNamespace(top="pressure-release", bottom="rigid", left="rigid", right="rigid")
    st = point_stencil(t, side, (0.0123, 0.0004), "cubic")
    assert st.rows is st.index[0] and st.cols is st.index[1]
    # row 0 lies on the pressure-release top: held at zero, so no weight there
    assert 0 not in st.rows.tolist()
    # the odd mirror folds the node above the top back with weight −1: a depth-linear field
    # through p = 0 at the top is read exactly
    Z, X = np.meshgrid(t.z_nodes(), t.x_nodes(), indexing="ij")
    assert float(np.sum(st.weights * (3.0 * Z)[st.index])) == pytest.approx(3.0 * 0.0004, rel=1e-10)


def test_a_domain_and_a_layout_give_their_extent_per_axis():
    d = Domain(x=(0.0, 1.2), z=(0.0, 0.4))
    assert d.axes == AXES[2] and d.extent == ((0.0, 1.2), (0.0, 0.4)) and d.bounds("z") == (0.0, 0.4)
    assert d.contains((1.2, 0.0)) and not d.contains((1.2, 0.41)) and not d.contains((0.5, 0.1, 0.1))
    layout = TileLayout((TileSpec("water", (0.0, 1.2), (0.0, 0.3), 4, dx=0.01),
                         TileSpec("band", (0.0, 1.2), (0.3, 0.4), 4, dx=0.005)))
    assert layout.tiles[1].extent == ((0.0, 1.2), (0.3, 0.4))
    water, band = (Tile(extent=s.extent, divisions=tuple(round((hi - lo) / s.dx) for lo, hi in s.extent),
                        order=4, name=s.name) for s in layout.tiles)
    (edge,) = interfaces([water, band])
    assert (edge.side_a, edge.side_b, edge.normal, edge.ratio) == ("bottom", "top", "z", 2)
    assert edge.start == (0.0, 0.3) and edge.end == (1.2, 0.3) and math.isclose(edge.size, 1.2)
