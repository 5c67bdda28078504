"""Tile layouts: the file format, the resolution against a scene, every kind of bad layout
(each message one sentence naming the tiles at fault), T-junctions and corners, the automatic
layout, and the single-tile case that must equal ``single_tile``."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from tests.conftest import make_scene
from warpsonar.errors import SceneError
from warpsonar.coupling.automatic import auto_layout
from warpsonar.coupling.layout import (
                                       MAX_RATIO,
                                       Interface,
                                       TileLayout,
                                       TileSpec,
                                       interfaces,
                                       load_layout,
                                       parse_layout,
                                       resolve_layout,
                                       )
from warpsonar.runner import builtin_scene
from warpsonar.scene import SeabedSpec, TilesRule
from warpsonar.scene.seabed import FlatSeabed, ProfileSeabed
from warpsonar.coupling.tiled import couple
from warpsonar.grid.tiles import join_side_by_side, single_tile

ROOT = Path(__file__).resolve().parents[2]
TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 8 }'

EXAMPLE = """\
[[tile]]            # the water column: coarse, high order
name = "water"      # optional; default tile0, tile1, ... in file order
x = [0.0, 1.2]
z = [0.0, 0.15]
dx = 3e-3
order = 8
[[tile]]
x = [0.0, 1.2]
z = [0.15, 0.2]
dx = 1e-3
order = 4
"""


def tile(name, x, z, order=4, **kw) -> str:
    keys = "".join(f"{k} = {v!r}\n" for k, v in kw.items())
    return f'[[tile]]\nname = "{name}"\nx = {list(x)}\nz = {list(z)}\n{keys}order = {order}\n'


def scene(x=(0.0, 1.2), z=(0.0, 0.2), **kw):
    """A scene with one 75 kHz tone burst (f_max = 80.6 kHz, c = 1500 m/s: λ = 18.6 mm)."""
    kw.setdefault("sources", ((0.5 * (x[0] + x[1]), 0.05, TONE),))
    kw.setdefault("receivers", ((0.5 * (x[0] + x[1]), 0.1),))
    return make_scene(x=x, z=z, **kw)


def refused(text: str, sc=None) -> str:
    """The one-sentence message a bad layout gets, whether from parsing or resolving."""
    with pytest.raises(SceneError) as info:
        resolve_layout(parse_layout(text, name="test.toml"), sc if sc is not None else scene())
    msg = str(info.value)
    assert "\n" not in msg and "Traceback" not in msg
    return msg


# --------------------------------------------------------------------------- the format

def test_example_parses_and_resolves():
    layout = parse_layout(EXAMPLE, name="example.toml")
    assert layout.names == ("water", "tile1")
    assert layout.text == EXAMPLE and layout.source == "example.toml"
    water, band = resolve_layout(layout, scene())
    assert (water.nx, water.nz, water.order) == (400, 50, 8)
    assert (band.nx, band.nz, band.order) == (1200, 50, 4)
    assert water.shape == (51, 401) and band.shape == (51, 1201)
    assert math.isclose(water.dx, 3e-3) and math.isclose(band.dz, 1e-3)
    assert (water.pml, band.pml) == ((0, 0, 0, 0), (0, 0, 0, 0))
    (face,) = interfaces((water, band))
    assert face == Interface(a="water", side_a="bottom", b="tile1", side_b="top", start=(0.0, 0.15),
                             end=(1.2, 0.15), ratio=3, coarse="water")
    assert face.fine == "tile1" and face.normal == "z" and math.isclose(face.size, 1.2)


def test_shipped_reference_layout_matches_the_reference_scene():
    layout = load_layout(ROOT / "tiles" / "reference_seabed.toml")
    assert layout.source.endswith("reference_seabed.toml")
    ref = builtin_scene("reference")
    water, band = resolve_layout(layout, ref)
    assert (water.name, water.order, water.z, band.name, band.order, band.z) == \
        ("water", 8, (0.0, 0.15), "band", 4, (0.15, 0.2))
    assert (water.x, band.x) == (ref.domain.x, ref.domain.x)
    assert [f.ratio for f in interfaces((water, band))] == [3]


def test_to_toml_reads_back_equal():
    layout = parse_layout(EXAMPLE + tile("extra", (0.0, 0.1), (0.2, 0.3), ppw=12.5)
                          + tile("aniso", (0.1, 0.2), (0.2, 0.3), dx=2e-3, dz=1e-3))
    again = parse_layout(layout.to_toml())
    assert again.tiles == layout.tiles


def test_a_tiles_time_order_reads_back_and_defaults_to_the_scenes():
    from warpsonar.coupling.layout import resolve_layout

    layout = parse_layout(EXAMPLE.replace("order = 4", "order = 4\ntime_order = 4"))
    assert [t.time_order for t in layout.tiles] == [None, 4]
    assert parse_layout(layout.to_toml()).tiles == layout.tiles
    assert "time order 4" in layout.describe()
    assert [t.time_order for t in resolve_layout(layout, scene(grid="dx = 1e-3"))] == [2, 4]


def test_api_layout_gets_its_text_and_names_the_tile():
    layout = TileLayout((TileSpec("only", (0.0, 1.2), (0.0, 0.2), 4, dx=1e-3),))
    assert parse_layout(layout.text).tiles == layout.tiles
    with pytest.raises(SceneError, match=r"TileSpec\('w'\)\.order = 5 is not a valid stencil order"):
        TileSpec("w", (0, 1), (0, 1), 5, dx=0.1)


@pytest.mark.parametrize("text, words", [
    (EXAMPLE.replace("order = 8", "ordre = 8"), ["unknown key 'tile[0].ordre'", "did you mean 'tile[0].order'"]),
    (EXAMPLE.replace("dx = 1e-3", "dx = 1e-3\nppw = 20"), ["tile[1].dx and tile[1].ppw cannot both be given"]),
    (EXAMPLE.replace("dx = 1e-3", ""), ["tile[1].dx or tile[1].ppw is required"]),
    (EXAMPLE.replace("dx = 1e-3", "dz = 1e-3"), ["tile[1].dz is only used with tile[1].dx"]),
    (EXAMPLE.replace("dx = 1e-3", 'dx = "1 mm"'), ["tile[1].dx must be a number in m"]),
    (EXAMPLE.replace("dx = 1e-3", "dx = -1e-3"), ["tile[1].dx = -0.001 m must be positive"]),
    (EXAMPLE.replace("order = 4", "order = 3"), ["tile[1].order = 3 is not a valid stencil order", "2, 4, 6, 8"]),
    (EXAMPLE.replace("order = 4", ""), ["tile[1].order is required"]),
    (EXAMPLE.replace("order = 4", "order = 4\ntime_order = 3"),
     ["tile[1].time_order = 3 is not a valid time order: choose one of 2, 4"]),
    (EXAMPLE.replace("z = [0.15, 0.2]", "z = [0.2, 0.15]"), ["tile[1].z = [0.2, 0.15] must be increasing"]),
    (EXAMPLE.replace("x = [0.0, 1.2]\nz = [0.15", "x = [0.0]\nz = [0.15"), ["tile[1].x must be an array of two"]),
    (EXAMPLE.replace('name = "water"', 'name = "a b"'), ["tile[0].name must be a non-empty string of letters"]),
    (EXAMPLE.replace('name = "water"', 'name = "tile1"'), ["tile[0] and tile[1] are both named 'tile1'"]),
    (EXAMPLE.replace("[[tile]]", "[tile]", 1), ["is not valid TOML"]),
    ("[tile]\nx = [0, 1]\n", ["[tile] must be an array of tables: write [[tile]]"]),
    ("[[tiles]]\nx = [0, 1]\n", ["unknown key 'tiles' (did you mean 'tile'?)"]),
    ("", ["has no [[tile]] tables"]),
])
def test_bad_keys_are_refused_with_the_key_named(text, words):
    msg = refused(text)
    for w in words:
        assert w in msg, msg


def test_spacing_that_is_not_a_whole_number_of_cells_names_the_nearest_valid_ones():
    msg = refused(EXAMPLE.replace("dx = 3e-3", "dx = 2.9e-3"))
    assert "tile[0].dx = 0.0029 m does not divide tile 'water' into whole cells" in msg
    assert "x = [0, 1.2] m is 413.793 cells" in msg
    # 0.15 m and 1.2 m are both whole numbers of 0.15/52 and 0.15/51 m
    assert f"{0.15 / 52:.6g} m (416 x 52 cells)" in msg and f"{0.15 / 51:.6g} m (408 x 51 cells)" in msg


def test_load_layout_refuses_a_missing_file(tmp_path):
    with pytest.raises(SceneError, match="tile layout file .* does not exist"):
        load_layout(tmp_path / "nope.toml")


# --------------------------------------------------------------------------- bad layouts

def test_gap_is_reported_with_its_coordinates_and_neighbours():
    msg = refused(EXAMPLE.replace("z = [0.15, 0.2]", "z = [0.16, 0.2]"))
    assert "the tiles leave a gap at x = [0, 1.2], z = [0.15, 0.16] m next to tiles 'water', 'tile1'" in msg


def test_overlap_names_both_tiles():
    msg = refused(EXAMPLE.replace("z = [0.0, 0.15]", "z = [0.0, 0.16]").replace("dx = 3e-3", "dx = 2e-3"))
    assert "tiles 'water' and 'tile1' overlap in x = [0, 1.2], z = [0.15, 0.16] m" in msg


def test_tile_outside_the_domain_is_refused():
    msg = refused(EXAMPLE.replace("x = [0.0, 1.2]\nz = [0.15", "x = [0.0, 1.5]\nz = [0.15"))
    assert "tile 'tile1' (x = [0, 1.5], z = [0.15, 0.2] m) reaches outside the domain x = [0, 1.2]" in msg


def test_non_integer_ratio_names_both_tiles_and_a_fix():
    msg = refused(EXAMPLE.replace("dx = 1e-3", "dx = 2e-3"))
    assert "tiles 'water' (dx = 0.003 m) and 'tile1' (dx = 0.002 m) meet along z = 0.15 m" in msg
    assert "spacing ratio of 1.5, not an integer" in msg and "dx = 0.003 or 0.0015 m for 'tile1'" in msg


def test_ratio_above_eight_is_refused():
    msg = refused(EXAMPLE.replace("dx = 3e-3", "dx = 1e-2"))
    assert f"spacing ratio of 10, above the largest supported ratio {MAX_RATIO}" in msg
    assert "'water'" in msg and "'tile1'" in msg


def test_coarse_nodes_off_the_fine_nodes_are_refused():
    # the coarse tile 'c' starts at z = 0.1005 m, half a cell off the 1 mm nodes of 'f'
    text = (tile("c0", (0.0, 0.3), (0.0, 0.1005), dx=5e-4) + tile("c", (0.0, 0.3), (0.1005, 0.2985), dx=3e-3)
            + tile("c1", (0.0, 0.3), (0.2985, 0.3), order=2, dx=5e-4) + tile("f", (0.3, 0.6), (0.0, 0.3), dx=1e-3))
    msg = refused(text, scene(x=(0.0, 0.6), z=(0.0, 0.3)))
    assert "the nodes of tile 'c' (dz = 0.003 m) on its edge with 'f' (along x = 0.3 m, z = [0.1005, 0.2985] m)" \
        in msg
    assert "miss the nodes of 'f' (dz = 0.001 m) by 0.5 of a cell" in msg


def test_shared_edge_ending_between_coarse_nodes_is_refused():
    # 'a' ends at z = 0.1 m, which is not a node of the 3 mm tile 'b' beside it
    text = (tile("a", (0.0, 0.3), (0.0, 0.1), dx=1e-3) + tile("a2", (0.0, 0.3), (0.1, 0.3), dx=1e-3)
            + tile("b", (0.3, 0.6), (0.0, 0.3), dx=3e-3))
    msg = refused(text, scene(x=(0.0, 0.6), z=(0.0, 0.3)))
    assert "the edge shared by tiles 'a' and 'b'" in msg and "ends at z = 0.1 m" in msg
    assert "not a node of the coarser tile 'b'" in msg


def test_tile_thinner_than_its_own_halo_is_refused():
    text = tile("top", (0.0, 0.6), (0.0, 0.291), dx=3e-3) + tile("bottom", (0.0, 0.6), (0.291, 0.3), order=8, dx=3e-3)
    msg = refused(text, scene(x=(0.0, 0.6), z=(0.0, 0.3)))
    assert "tile 'bottom' is 3 cells thick along z" in msg and "fewer than the 4 cells of its order-8" in msg


def test_fine_tile_thinner_than_the_coarse_halo_is_refused():
    # the order-8 coarse halo reaches 4 x 3 mm = 12 mm into a 10 mm band
    msg = refused(EXAMPLE.replace("z = [0.15, 0.2]", "z = [0.15, 0.16]"), scene(z=(0.0, 0.16)))
    assert "tile 'tile1' is 0.01 m thick across its edge with 'water'" in msg
    assert "less than the 0.012 m that the halo of 'water' (4 cells of 0.003 m, order 8) reaches into it" in msg


def test_coarse_tile_thinner_than_the_interpolation_needs_is_refused():
    # 3 coarse cells of order 4 against an order-8 fine tile (which needs 4)
    text = tile("c", (0.0, 1.2), (0.0, 0.009), dx=3e-3) + tile("f", (0.0, 1.2), (0.009, 0.2), order=8, dx=1e-3)
    msg = refused(text)
    assert "tile 'c' is 3 cells thick across its edge with the finer tile 'f'" in msg
    assert "fewer than the 4 coarse cells" in msg


# --------------------------------------------------------------------------- junctions

def test_t_junction_validates():
    # one coarse tile over two fine ones of different spacing that meet below its middle
    text = (tile("coarse", (0.0, 0.6), (0.0, 0.15), order=8, dx=3e-3)
            + tile("left", (0.0, 0.3), (0.15, 0.3), dx=1e-3) + tile("right", (0.3, 0.6), (0.15, 0.3), dx=3e-3))
    tiles = resolve_layout(parse_layout(text), scene(x=(0.0, 0.6), z=(0.0, 0.3)))
    faces = {(f.a, f.b): f for f in interfaces(tiles)}
    assert set(faces) == {("coarse", "left"), ("coarse", "right"), ("left", "right")}
    assert faces[("coarse", "left")].ratio == 3 and faces[("coarse", "right")].ratio == 1
    lr = faces[("left", "right")]
    assert (lr.side_a, lr.side_b, lr.start, lr.end, lr.ratio, lr.coarse) == \
        ("right", "left", (0.3, 0.15), (0.3, 0.3), 3, "right")


def test_l_corner_validates():
    # a coarse tile in the top-left corner wrapped by an L of fine tiles
    text = (tile("coarse", (0.0, 0.3), (0.0, 0.15), order=8, dx=3e-3)
            + tile("east", (0.3, 0.6), (0.0, 0.3), dx=1e-3) + tile("south", (0.0, 0.3), (0.15, 0.3), dx=1e-3))
    tiles = resolve_layout(parse_layout(text), scene(x=(0.0, 0.6), z=(0.0, 0.3)))
    faces = {(f.a, f.b): (f.side_a, f.ratio) for f in interfaces(tiles)}
    assert faces == {("coarse", "east"): ("right", 3), ("coarse", "south"): ("bottom", 3),
                     ("east", "south"): ("left", 1)}


def test_tiles_of_one_kind_side_by_side_join_into_one_array():
    # three tiles across the width given out of order, an absorbing left and right side, a
    # different tile below: the three become one array (left to right), the fourth stays
    sc = scene(x=(0.0, 0.6), z=(0.0, 0.3), left="absorbing", right="absorbing", bottom="absorbing")
    text = (tile("mid", (0.2, 0.4), (0.0, 0.15), order=8, dx=2e-3)
            + tile("west", (0.0, 0.2), (0.0, 0.15), order=8, dx=2e-3)
            + tile("east", (0.4, 0.6), (0.0, 0.15), order=8, dx=2e-3) + tile("band", (0.0, 0.6), (0.15, 0.3), dx=1e-3))
    tiles = resolve_layout(parse_layout(text), sc)
    joined, members = join_side_by_side(tiles)
    assert members == (("west", "mid", "east"), ("band",))
    row, band = joined
    west, mid, east = (next(t for t in tiles if t.name == n) for n in members[0])
    assert row.name == "west+mid+east" and row.x == (west.x[0], east.x[1]) and row.z == west.z
    assert row.nx == west.nx + mid.nx + east.nx and row.pml == (0, 0, west.pml[2], east.pml[3]) and west.pml[2] > 0
    assert math.isclose(row.dx, 2e-3) and row.order == 8 and band is tiles[3]
    # another order, spacing or depth beside them is not joined
    other = (tile("a", (0.0, 0.3), (0.0, 0.15), order=8, dx=3e-3) + tile("b", (0.3, 0.6), (0.0, 0.15), order=4, dx=3e-3)
             + tile("c", (0.0, 0.6), (0.15, 0.3), dx=1e-3))
    assert join_side_by_side(resolve_layout(parse_layout(other), sc))[1] == (("a",), ("b",), ("c",))


# --------------------------------------------------------------------------- spacings from ppw

def test_ppw_tiles_snap_to_whole_cells_and_integer_ratios():
    sc = scene()
    lam = sc.min_sound_speed() / sc.max_frequency()
    text = tile("water", (0.0, 1.2), (0.0, 0.15), order=8, ppw=6.5) + tile("band", (0.0, 1.2), (0.15, 0.2), ppw=20)
    water, band = resolve_layout(parse_layout(text), sc)
    assert water.dx <= lam / 6.5 and band.dx <= lam / 20          # never fewer points than asked
    assert band.dx > 0.5 * lam / 20                               # and not much more
    assert round(water.dx / band.dx, 9) == 3 and round(water.dz / band.dz, 9) == 3
    assert interfaces((water, band))[0].ratio == 3
    for t in (water, band):
        assert math.isclose(t.x[0] + t.nx * t.dx, t.x[1]) and math.isclose(t.z[0] + t.nz * t.dz, t.z[1])


def test_ppw_neighbours_get_ratios_that_divide_each_other():
    # targets 2 and 3 times the finest: 'c' (3) cannot sit next to 'b' (2) and is lowered to 2
    text = (tile("a", (0.0, 1.2), (0.0, 0.1), ppw=20) + tile("b", (0.0, 1.2), (0.1, 0.15), ppw=10)
            + tile("c", (0.0, 1.2), (0.15, 0.2), ppw=6.6))
    a, b, c = resolve_layout(parse_layout(text), scene())
    assert [f.ratio for f in interfaces((a, b, c))] == [2, 1]
    assert math.isclose(c.dx, 2 * a.dx) and math.isclose(b.dz, c.dz)
    # with 'b' at ratio 3 as well, 'c' keeps its 3
    text = text.replace("ppw = 10", "ppw = 6.6")
    assert [f.ratio for f in interfaces(resolve_layout(parse_layout(text), scene()))] == [3, 1]


def test_mixed_dx_and_ppw_tiles_snap_to_multiples_of_the_finest_dx():
    text = tile("water", (0.0, 1.2), (0.0, 0.15), order=8, ppw=6.5) + tile("band", (0.0, 1.2), (0.15, 0.2), dx=1e-3)
    water, _ = resolve_layout(parse_layout(text), scene())
    assert math.isclose(water.dx, 2e-3)      # the target 2.86 mm (6.5 ppw) rounded down to a multiple of 1 mm
    msg = refused(tile("water", (0.0, 1.2), (0.0, 0.15), ppw=40) + tile("band", (0.0, 1.2), (0.15, 0.2), dx=1e-3))
    assert "tile 'water' asks for ppw = 40" in msg and "finer than the finest dx of the layout" in msg


# --------------------------------------------------------------------------- single tile

@pytest.mark.parametrize("grid, spec", [("dx = 1e-3", {"dx": 1e-3}), ("ppw = 20", {"ppw": 20}),
                                        ("ppw = 13", {"ppw": 13})])
@pytest.mark.parametrize("sides", [{}, {"left": "absorbing", "bottom": "absorbing", "right": "absorbing"}])
def test_single_tile_layout_equals_single_tile(grid, spec, sides):
    sc = scene(grid=grid, order=6, **sides)
    layout = TileLayout((TileSpec("tile0", sc.domain.x, sc.domain.z, 6, **spec),))
    (t,) = resolve_layout(layout, sc)
    assert t == single_tile(sc)
    assert interfaces((t,)) == ()


def test_absorbing_side_extends_every_tile_on_it_by_the_same_thickness():
    sc = scene(left="absorbing")
    water, band = resolve_layout(parse_layout(EXAMPLE), sc)
    n = water.pml[2]
    assert n >= 10 and band.pml == (0, 0, 3 * n, 0) and water.pml == (0, 0, n, 0)
    assert water.x[0] == band.x[0] == pytest.approx(-n * 3e-3)
    assert (water.nx, band.nx) == (400 + n, 1200 + 3 * n)
    (face,) = interfaces((water, band))
    assert face.start == (water.x[0], 0.15) and face.ratio == 3


# --------------------------------------------------------------------------- automatic layout

def with_seabed(sc, shape):
    """``sc`` over a seabed ``shape``, its receivers moved up to 5 cm where the seabed is above them."""
    recs = tuple(dataclasses.replace(r, position=(r.position[0], 0.05)) if r.position[1] >= 0.1 else r
                 for r in sc.receivers)
    return dataclasses.replace(sc, seabed=SeabedSpec(shape), receivers=recs)


def test_auto_layout_puts_a_fine_band_around_a_flat_seabed():
    ref = with_seabed(builtin_scene("reference"), FlatSeabed(0.1))
    lam = ref.min_sound_speed() / ref.max_frequency()
    layout = auto_layout(ref, water_ppw=6, fine_ppw=20, band=0.01)
    assert layout.names == ("water", "band", "below") and layout.source == "auto"
    water, band, below = resolve_layout(layout, ref)
    assert band.z[0] <= 0.1 - 0.01 and band.z[1] >= 0.1 + 0.01            # the band reaches 1 cm each way
    assert band.z[0] > 0.09 - water.dz and band.z[1] < 0.11 + water.dz    # snapped to the next coarse node
    assert (water.order, band.order, below.order) == (8, 4, 8)
    assert band.dx <= lam / 20 and water.dx <= lam / 6                     # never fewer points than asked
    assert [f.ratio for f in interfaces((water, band, below))] == [3, 3]  # floor(20 / 6)
    assert layout.tile("water").dz is None and math.isclose(water.dx, water.dz)  # square: 0.2 / 72 divides 1.2
    assert parse_layout(layout.text).tiles == layout.tiles                # the text is the layout (provenance)


def test_auto_layout_band_in_wavelengths_and_a_sloping_seabed():
    ref = builtin_scene("reference")
    lam = ref.min_sound_speed() / ref.max_frequency()
    sc = with_seabed(ref, ProfileSeabed(x=(0.0, 1.2), z=(0.16, 0.18)))
    band = auto_layout(sc, band_wavelengths=0.5).tile("band")
    assert band.z[0] <= 0.16 - 0.5 * lam and band.z[1] >= min(0.2, 0.18 + 0.5 * lam)
    resolve_layout(auto_layout(sc, band_wavelengths=0.5), sc)


def test_auto_layout_without_a_seabed_is_one_coarse_tile():
    ref = builtin_scene("reference")
    lam = ref.min_sound_speed() / ref.max_frequency()
    layout = auto_layout(ref, water_ppw=8, water_order=6)
    (t,) = resolve_layout(layout, ref)
    assert (t.name, t.order, t.x, t.z) == ("water", 6, ref.domain.x, ref.domain.z)
    assert 0.98 * lam / 8 <= t.dx <= lam / 8 and math.isclose(t.dx, t.dz)


def test_auto_layout_resolves_with_absorbing_sides():
    sc = with_seabed(scene(left="absorbing", right="absorbing"), FlatSeabed(0.1))
    water, band, below = resolve_layout(auto_layout(sc), sc)
    n = water.pml[2]
    assert band.pml == (0, 0, 2 * n, 2 * n) and below.pml == water.pml == (0, 0, n, n)   # ratio floor(20 / 9)
    assert water.x == band.x == below.x


def test_auto_layout_follows_the_scenes_tiles_rule_and_the_call_overrides_it():
    base = with_seabed(builtin_scene("reference"), FlatSeabed(0.1))
    ruled = dataclasses.replace(base, tiles=TilesRule(water_ppw=6, fine_ppw=20, band=0.01))
    water, band, below = resolve_layout(auto_layout(ruled), ruled)
    assert interfaces((water, band, below))[0].ratio == 3                  # floor(20 / 6), as the rule says
    assert band.z[0] <= 0.1 - 0.01 and band.z[0] > 0.09 - water.dz
    assert "water ppw 6 order 8" in auto_layout(ruled).text
    assert interfaces(resolve_layout(auto_layout(ruled, water_ppw=10), ruled))[0].ratio == 2   # the call wins
    wide = resolve_layout(auto_layout(ruled, band_wavelengths=2.0), ruled)[1]      # a reach in the call replaces
    assert wide.z[0] < band.z[0]                                                   # the rule's band
    assert resolve_layout(auto_layout(base), base)[0].dx < water.dx                # no rule: the defaults (ratio 2)
    with pytest.raises(SceneError, match=r"TilesRule.fine_order = 3 is not a valid stencil order"):
        TilesRule(fine_order=3)


def test_auto_layout_absorbs_thin_coarse_remnants_into_the_band():
    # a seabed near the bottom leaves too few coarse cells below the band: the band goes to the bottom
    sc = with_seabed(builtin_scene("reference"), FlatSeabed(0.195))
    layout = auto_layout(sc, band=0.002)
    assert layout.names == ("water", "band") and layout.tile("band").z[1] == 0.2
    resolve_layout(layout, sc)
    # "too few" is what the coupling needs (stack.edge_cells), not just the stencil's halo:
    # 2 cm below a 1:3 band is 7 coarse cells, fewer than the blend's 17; every auto layout couples
    for depth, names in ((0.17, ("water", "band")), (0.1, ("water", "band", "below"))):
        sc = with_seabed(builtin_scene("reference"), FlatSeabed(depth))
        layout = auto_layout(sc, water_ppw=6, fine_ppw=20, band=0.01)
        assert layout.names == names
        couple(sc, resolve_layout(layout, sc))


def test_auto_layout_refuses_bad_settings():
    ref = builtin_scene("reference")
    with pytest.raises(SceneError, match="band and band_wavelengths cannot both be given"):
        auto_layout(ref, band=0.01, band_wavelengths=1)
    with pytest.raises(SceneError, match="needs a spacing ratio above 8"):
        auto_layout(ref, water_ppw=2, fine_ppw=20)
    with pytest.raises(SceneError, match="water_order = 5 is not a valid stencil order"):
        auto_layout(ref, water_order=5)


def test_auto_layout_puts_fine_patches_around_objects_in_the_water():
    """An object above the seabed's band gets a fine patch (its bounds grown by the band's reach,
    snapped to coarse nodes) inside the coarse water, and the layout couples; objects that close
    to each other share one patch; an object near the band makes the band grow upward instead
    (a patch rising from the band would need a concave corner)."""
    from warpsonar.scene import Circle, load_scene
    from warpsonar.grid.tiles import join_side_by_side

    base = load_scene(ROOT / "examples" / "scenes" / "seabed_target.toml")      # a cylinder on the seabed
    lam = base.min_sound_speed() / base.max_frequency()
    on_bed = auto_layout(base)
    assert on_bed.names == ("water", "band")
    assert on_bed.tile("band").z[0] <= 0.23 - lam                   # grown up to hold the cylinder's reach
    mine = Circle((0.3, 0.12), 0.012, "rigid", "mine")
    sc = dataclasses.replace(base, objects=(mine,))
    layout = auto_layout(sc)
    assert "band" in layout.names and "patch0" in layout.names and "around 'mine'" in layout.text
    p = layout.tile("patch0")
    assert p.x[0] <= 0.288 - lam and p.x[1] >= 0.312 + lam and p.z[0] <= 0.108 - lam and p.z[1] >= 0.132 + lam
    assert p.dx == layout.tile("band").dx and p.order == layout.tile("band").order
    tiles, _ = join_side_by_side(resolve_layout(layout, sc))
    cp = couple(sc, tiles)
    assert [q.own.name for q in cp.patches] == ["band", "patch0"]
    pair = dataclasses.replace(base, objects=(mine, Circle((0.36, 0.1), 0.01, "rigid", "buoy")))
    assert "around 'mine' and 'buoy'" in auto_layout(pair).text
    alone = dataclasses.replace(sc, seabed=None)                    # no seabed: coarse water and the patch
    assert set(auto_layout(alone).names) == {"water0", "water1", "patch0", "water2", "water3"}


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parents[2] / "tiles").glob("*.toml")),
                         ids=lambda p: p.stem)
def test_every_shipped_layout_resolves_against_its_scene(path):
    """Each tiles/*.toml covers the scene tiles/README.md names for it, and passes every check."""
    from warpsonar.coupling.layout import resolve_layout
    from warpsonar.scene import load_scene

    root = Path(__file__).resolve().parents[2]
    scenes = {"seabed_column_deep": "examples/scenes/seabed_column_deep.toml",
              "seabed_column": "examples/scenes/seabed_column.toml",
              "seabed_target": "examples/scenes/seabed_target.toml",
              "reference_seabed.toml": "warpsonar/scenes/reference.toml",
              "reference_seabed": "examples/scenes/tiled_seabed.toml"}
    key = next(k for k in scenes if path.name == k or (not k.endswith(".toml") and path.stem.startswith(k)))
    tiles = resolve_layout(load_layout(path), load_scene(root / scenes[key]))
    assert len(tiles) >= 1
