"""Realistic media in the scene: fluid seabeds with sediment layers, and objects (circles and
polygons of a fluid, pressure-release or rigid). Data only: every geometric value is checked
against a hand computation, every bad input against the key its message names."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.scene import (OBJECT_MATERIALS, SEABED_KINDS, Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec,
                             PointSource, Polygon, Receiver, Scene, SeabedSpec, SedimentLayer, TimeSpec, Water,
                             parse_scene)
from warpsonar.scene.seabed import FlatSeabed, FractalSeabed, ProfileSeabed
from warpsonar.scene.signals import ToneBurst

BASE = """\
[domain]
x = [0.0, 1.2]
z = [0.0, 0.2]

[water]
sound_speed = 1500.0
density = 1000.0

[[source]]
position = [0.6, 0.05]
signal = { type = "tone-burst", frequency = 75e3, cycles = 8 }
name = "tx"

[[receiver]]
position = [0.7, 0.05]
name = "rx"

[time]
duration = 4e-4
"""

FLUID_BED = """
[seabed]
depth = 0.15
sound_speed = 1700.0
density = 1900.0
attenuation = 0.5
"""

LAYERS = FLUID_BED + """
[[seabed.layer]]
thickness = 0.01
sound_speed = 1600.0
density = 1700.0
attenuation = 0.2

[[seabed.layer]]
thickness = 0.02
sound_speed = 1650.0
density = 1800.0
"""

CYLINDER = """
[[object]]
shape = "circle"
name = "cylinder"
centre = [0.6, 0.14]
radius = 0.01
material = "rigid"
"""


def scene(extra: str = ""):
    return parse_scene(BASE + extra, name="test.toml")


def refused(extra: str) -> str:
    with pytest.raises(SceneError) as info:
        parse_scene(BASE + extra, name="test.toml")
    msg = str(info.value)
    assert "\n" not in msg and "Traceback" not in msg
    return msg


def api_scene(**changes) -> Scene:
    args = {"domain": Domain((0.0, 1.0), (0.0, 1.0)), "water": Water(1500.0), "boundary": Boundary(),
            "sources": (PointSource((0.5, 0.1), ToneBurst(1e4), "s"),),
            "receivers": (Receiver((0.2, 0.1), "r"),), "grid": GridSpec(), "time": TimeSpec(1e-3),
            "output": OutputSpec()}
    args.update(changes)
    return Scene(**args)


SAND = Fluid(1700.0, 1900.0, 0.5)
SQUARE = ((0.1, 0.1), (0.2, 0.1), (0.2, 0.2), (0.1, 0.2))
TRIANGLE = ((0.0, 0.0), (2.0, 0.0), (1.0, 1.0))
# a U lying on its side, open towards +x: the lines 1 < x < 3 cross it twice
U_SHAPE = ((0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 2.0), (3.0, 2.0), (3.0, 3.0), (0.0, 3.0))


# ------------------------------------------------------------------ parsing each form

def test_fluid_seabed_kind_inferred_from_sound_speed_and_density():
    s = scene(FLUID_BED)
    assert s.seabed.kind == "fluid" and s.seabed.is_fluid
    assert s.seabed.sediment == Fluid(1700.0, 1900.0, 0.5)
    assert s.seabed.layers == () and s.seabed.materials() == (Fluid(1700.0, 1900.0, 0.5),)
    assert isinstance(s.seabed.shape, FlatSeabed) and s.seabed.shape.depth_m == 0.15
    # attenuation defaults to 0 (lossless); kind may be given explicitly
    s = scene('\n[seabed]\nkind = "fluid"\ndepth = 0.15\nsound_speed = 1700.0\ndensity = 1900.0\n')
    assert s.seabed.sediment == Fluid(1700.0, 1900.0, 0.0)


def test_seabed_without_fluid_keys_is_pressure_release_by_default():
    s = scene("\n[seabed]\ndepth = 0.15\n")
    assert s.seabed.kind == "pressure-release" and s.seabed.sediment is None
    assert not s.seabed.is_fluid and s.seabed.materials() == ()
    assert scene('\n[seabed]\nkind = "rigid"\ndepth = 0.15\n').seabed.kind == "rigid"
    assert SEABED_KINDS == ("pressure-release", "rigid", "fluid")


def test_sediment_layers_in_order_downwards():
    s = scene(LAYERS)
    assert s.seabed.layers == (SedimentLayer(0.01, Fluid(1600.0, 1700.0, 0.2)),
                               SedimentLayer(0.02, Fluid(1650.0, 1800.0, 0.0)))
    assert s.seabed.materials() == (Fluid(1600.0, 1700.0, 0.2), Fluid(1650.0, 1800.0, 0.0),
                                     Fluid(1700.0, 1900.0, 0.5))


def test_fluid_seabed_with_every_shape(tmp_path):
    fluid = "sound_speed = 1700.0\ndensity = 1900.0\n"
    s = scene("\n[seabed]\nprofile = { x = [0.0, 1.2], z = [0.14, 0.16] }\n" + fluid)
    assert isinstance(s.seabed.shape, ProfileSeabed) and s.seabed.is_fluid
    (tmp_path / "bed.csv").write_text("x,z\n0.0,0.15\n1.2,0.16\n")
    s = parse_scene(BASE + '\n[seabed]\nfile = "bed.csv"\n' + fluid, base_dir=tmp_path)
    assert isinstance(s.seabed.shape, ProfileSeabed) and s.seabed.is_fluid
    s = scene("\n[seabed]\ndepth = 0.15\nfractal = { dimension = 1.5, rms = 0.002, outer_scale = 0.1, "
              "seed = 3 }\n" + fluid)
    assert isinstance(s.seabed.shape, FractalSeabed) and s.seabed.is_fluid


def test_objects_parse():
    s = scene(CYLINDER + """
[[object]]
shape = "polygon"
vertices = [[0.2, 0.15], [0.3, 0.15], [0.25, 0.18]]
material = "fluid"
sound_speed = 1450.0
density = 1200.0
attenuation = 0.1

[[object]]
shape = "circle"
centre = [1.0, 0.1]
radius = 0.02
material = "pressure-release"
""")
    cyl, tri, bubble = s.objects
    assert cyl == Circle((0.6, 0.14), 0.01, "rigid", "cylinder")
    assert tri.vertices == ((0.2, 0.15), (0.3, 0.15), (0.25, 0.18))
    assert tri.material == Fluid(1450.0, 1200.0, 0.1) and tri.is_fluid and tri.name == "object1"
    assert bubble.material == "pressure-release" and bubble.name == "object2" and not bubble.is_fluid
    assert OBJECT_MATERIALS == ("pressure-release", "rigid")


def test_objects_default_names_and_replace_keeps_them():
    s = api_scene(objects=(Circle((0.3, 0.5), 0.05, "rigid"), Circle((0.7, 0.5), 0.05, "rigid", "b")))
    assert [o.name for o in s.objects] == ["object0", "b"]
    assert [o.name for o in s.with_grid(ppw=10).objects] == ["object0", "b"]
    assert api_scene(objects=Circle((0.3, 0.5), 0.05, "rigid")).objects[0].name == "object0"


# ------------------------------------------------------------------ bad input names the key

@pytest.mark.parametrize("extra, expected", [
    ("\n[seabed]\ndepth = 0.15\nsound_speed = 1700.0\n",
     "seabed.density (kg/m³) is required for a fluid seabed"),
    ('\n[seabed]\nkind = "fluid"\ndepth = 0.15\ndensity = 1900.0\n',
     "seabed.sound_speed (m/s) is required for a fluid seabed"),
    ('\n[seabed]\nkind = "fluid"\ndepth = 0.15\n', "seabed.sound_speed (m/s) is required"),
    ('\n[seabed]\nkind = "pressure-release"\ndepth = 0.15\nsound_speed = 1700.0\n',
     'seabed.sound_speed is only for seabed.kind = "fluid", not "pressure-release"'),
    ('\n[seabed]\nkind = "rigid"\ndepth = 0.15\ndensity = 1900.0\n',
     'seabed.density is only for seabed.kind = "fluid", not "rigid"'),
    ("\n[seabed]\ndepth = 0.15\nattenuation = 0.5\n", "seabed.attenuation needs a fluid seabed"),
    (("\n[seabed]\ndepth = 0.15\n[[seabed.layer]]\nthickness = 0.01\nsound_speed = 1600.0\n"
      "density = 1700.0\n"), "seabed.layer needs a fluid seabed"),
    ('\n[seabed]\nkind = "pressure-release"\ndepth = 0.15\n[[seabed.layer]]\nthickness = 0.01\n',
     'seabed.layer is only for seabed.kind = "fluid"'),
    ('\n[seabed]\nkind = "fluidd"\ndepth = 0.15\n', "seabed.kind = 'fluidd' is not one of"),
    (FLUID_BED.replace("density = 1900.0", "density = 0"), "seabed.density = 0 kg/m³ must be positive"),
    (FLUID_BED.replace("sound_speed = 1700.0", 'sound_speed = "1700 m/s"'),
     "seabed.sound_speed must be a number in m/s"),
    (FLUID_BED.replace("attenuation = 0.5", "attenuation = -0.5"),
     "seabed.attenuation = -0.5 dB per wavelength must be zero or positive"),
    (FLUID_BED.replace("attenuation = 0.5", "attenuation = 25"),
     "seabed.attenuation = 25 dB per wavelength is too large for a fluid sediment"),
    (FLUID_BED.replace("attenuation = 0.5", "attenuaton = 0.5"),
     "unknown key 'seabed.attenuaton' (did you mean 'seabed.attenuation'?)"),
    (FLUID_BED + "layers = 1\n", "unknown key 'seabed.layers' (did you mean 'seabed.layer'?)"),
    (LAYERS.replace("thickness = 0.01", "thicknes = 0.01"),
     "unknown key 'seabed.layer[0].thicknes' (did you mean 'seabed.layer[0].thickness'?)"),
    (LAYERS.replace("thickness = 0.02\n", ""), "seabed.layer[1].thickness is required (m)"),
    (LAYERS.replace("thickness = 0.02", "thickness = 0"), "seabed.layer[1].thickness = 0 m must be positive"),
    (LAYERS.replace("sound_speed = 1650.0\n", ""),
     "seabed.layer[1].sound_speed (m/s) is required for a sediment layer"),
    (LAYERS.replace("attenuation = 0.2", "attenuation = 30"), "seabed.layer[0].attenuation = 30"),
    (FLUID_BED + "[seabed.layer]\nthickness = 0.01\n", "[seabed.layer] must be an array of tables"),
])
def test_seabed_errors_name_the_key(extra, expected):
    assert expected in refused(extra)


@pytest.mark.parametrize("change, expected", [
    (('material = "rigid"', 'material = "rgid"'),
     "object[0].material = 'rgid' is not one of 'pressure-release', 'rigid', 'fluid' (did you mean 'rigid'?)"),
    (('material = "rigid"', 'material = "fluid"\nsound_speed = 1400.0'),
     'object[0].density (kg/m³) is required with object[0].material = "fluid"'),
    (('material = "rigid"', 'material = "rigid"\ndensity = 7800.0'),
     'object[0].density is only for object[0].material = "fluid"'),
    (('material = "rigid"', 'material = "fluid"\nsound_speed = 1400.0\ndensity = 1100.0\nattenuation = 21'),
     "object[0].attenuation = 21 dB per wavelength is too large for a fluid sediment"),
    (('material = "rigid"\n', ""), "object[0].material is required"),
    (('shape = "circle"', 'shape = "square"'), "object[0].shape = 'square' is not one of 'circle', 'polygon'"),
    (('shape = "circle"\n', ""), "object[0].shape is required"),
    (("radius = 0.01\n", ""), "object[0].radius is required for a circle (m)"),
    (("radius = 0.01", "radius = -0.01"), "object[0].radius = -0.01 m must be positive"),
    (("radius = 0.01", "radius = 0.01\nvertices = [[0, 0], [1, 0], [1, 1]]"),
     'object[0].vertices is not used with object[0].shape = "circle"'),
    (("radius = 0.01", "radus = 0.01"), "unknown key 'object[0].radus' (did you mean 'object[0].radius'?)"),
    (("centre = [0.6, 0.14]", "centre = [0.6]"), "object[0].centre must be an array of two numbers [x, z] in m"),
])
def test_object_errors_name_the_key(change, expected):
    assert expected in refused(FLUID_BED + CYLINDER.replace(*change))


def test_polygon_errors_name_the_key():
    poly = '\n[[object]]\nshape = "polygon"\nvertices = {v}\nmaterial = "rigid"\n'
    assert "object[0].vertices is required for a polygon" in refused(
        '\n[[object]]\nshape = "polygon"\nmaterial = "rigid"\n')
    assert "object[0].centre is not used with object[0].shape = \"polygon\"" in refused(
        poly.format(v="[[0.1, 0.1], [0.2, 0.1], [0.2, 0.2]]") + "centre = [0.1, 0.1]\n")
    assert "object[0].vertices has 2 points: a polygon needs at least 3" in refused(
        poly.format(v="[[0.1, 0.1], [0.2, 0.1]]"))
    msg = refused(poly.format(v="[[0.1, 0.1], [0.2, 0.2], [0.2, 0.1], [0.1, 0.2]]"))
    assert msg.startswith("object[0].vertices is self-intersecting: edge 0 ((0.1, 0.1) to (0.2, 0.2)) "
                          "meets edge 2 ((0.2, 0.1) to (0.1, 0.2))")
    assert "object[0].vertices all lie on one line" in refused(
        poly.format(v="[[0.1, 0.1], [0.2, 0.1], [0.3, 0.1]]"))
    assert "object[0].vertices[1] must be an array of two numbers" in refused(
        poly.format(v="[[0.1, 0.1], 0.2, [0.2, 0.2]]"))
    assert "object[0].vertices[2] = (0.2, 0.1) repeats object[0].vertices[1]" in refused(
        poly.format(v="[[0.1, 0.1], [0.2, 0.1], [0.2, 0.1], [0.2, 0.2]]"))
    assert "[object] must be an array of tables: write [[object]]" in refused(
        '\n[object]\nshape = "circle"\ncentre = [0.6, 0.1]\nradius = 0.01\nmaterial = "rigid"\n')


def test_api_errors_name_the_field():
    with pytest.raises(SceneError, match=r"^Fluid\.sound_speed = 0 m/s must be positive$"):
        Fluid(0.0, 1000.0)
    with pytest.raises(SceneError, match=r"^Fluid\.density must be a number in kg/m³"):
        Fluid(1500.0, "heavy")
    with pytest.raises(SceneError, match=r"^Fluid\.attenuation = 20\.5 dB per wavelength is too large "
                                         r"for a fluid sediment"):
        Fluid(1500.0, 1000.0, 20.5)
    assert Fluid(1500.0, 1000.0, 20.0).attenuation == 20.0
    with pytest.raises(SceneError, match=r"^SedimentLayer\.thickness = -0\.01 m must be positive$"):
        SedimentLayer(-0.01, SAND)
    with pytest.raises(SceneError, match=r"^SedimentLayer\.material must be a Fluid"):
        SedimentLayer(0.01, "sand")
    bed = FlatSeabed(0.5)
    with pytest.raises(SceneError, match=r"^SeabedSpec\.sediment is required with SeabedSpec\.kind = 'fluid'"):
        SeabedSpec(bed, "fluid")
    with pytest.raises(SceneError, match=r"^SeabedSpec\.sediment must be a Fluid"):
        SeabedSpec(bed, "fluid", sediment=1700.0)
    with pytest.raises(SceneError, match=r"^SeabedSpec\.sediment is only for SeabedSpec\.kind = 'fluid'"):
        SeabedSpec(bed, sediment=SAND)
    with pytest.raises(SceneError, match=r"^SeabedSpec\.layers are only for SeabedSpec\.kind = 'fluid'"):
        SeabedSpec(bed, "rigid", layers=(SedimentLayer(0.01, SAND),))
    with pytest.raises(SceneError, match=r"^SeabedSpec\.layers\[0\] must be a SedimentLayer"):
        SeabedSpec(bed, "fluid", SAND, layers=(SAND,))
    with pytest.raises(SceneError, match=r"^Circle\.material = 'steel' is not a valid material: give "
                                         r"'pressure-release', 'rigid' or a Fluid"):
        Circle((0.0, 0.0), 1.0, "steel")
    with pytest.raises(SceneError, match=r"^Circle\.material = 'fluid' is not a valid material"):
        Circle((0.0, 0.0), 1.0, "fluid")
    with pytest.raises(SceneError, match=r"^Polygon\.vertices is self-intersecting: the outline turns back"):
        Polygon(((0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (1.0, 1.0)), "rigid")
    with pytest.raises(SceneError, match=r"^Scene\.objects\[1\] must be a Circle or a Polygon"):
        api_scene(objects=(Circle((0.3, 0.5), 0.05, "rigid"), SAND))
    with pytest.raises(SceneError, match=r"^Scene\.objects\[1\]\.name = 'a' is also the name of Scene\.objects\[0\]"):
        api_scene(objects=(Circle((0.3, 0.5), 0.05, "rigid", "a"), Circle((0.7, 0.5), 0.05, "rigid", "a")))


def test_describe():
    assert SAND.describe() == "fluid 1700 m/s, 1900 kg/m³, 0.5 dB per wavelength"
    assert Fluid(1500.0, 1000.0).describe() == "fluid 1500 m/s, 1000 kg/m³, lossless"
    assert "rigid" in Circle((0.6, 0.14), 0.01, "rigid").describe()
    assert "half-space of fluid 1700 m/s" in scene(LAYERS).seabed.describe()


# ------------------------------------------------------------------ geometry

def test_circle_z_intervals_and_contains():
    c = Circle((0.6, 0.145), 0.01, "rigid")
    out = c.z_intervals(np.array([0.5, 0.59, 0.6, 0.606, 0.61, 0.7]))
    assert out.shape == (1, 2, 6)
    # |x − xc| = 0.006: √(0.01² − 0.006²) = 0.008; at the tangent x = 0.59, 0.61 no interval
    np.testing.assert_allclose(out[0, :, 2:4], [[0.135, 0.137], [0.155, 0.153]], rtol=0, atol=1e-15)
    assert np.isnan(out[0, :, [0, 1, 4, 5]]).all()
    np.testing.assert_allclose(c.bounds(), ((0.59, 0.61), (0.135, 0.155)), rtol=0, atol=1e-15)
    inside = c.contains(np.array([0.6, 0.61, 0.6, 0.608, 0.6]), np.array([0.145, 0.145, 0.135, 0.152, 0.156]))
    assert inside.tolist() == [True, True, True, False, False]     # the outline counts as inside
    assert c.contains(0.6, 0.145).shape == ()
    th = np.linspace(0, 2 * np.pi, 50)
    assert c.contains(0.6 + 0.01 * np.cos(th), 0.145 + 0.01 * np.sin(th)).all()


def test_square_z_intervals_and_contains():
    sq = Polygon(SQUARE, "rigid")
    out = sq.z_intervals(np.array([0.05, 0.1, 0.15, 0.2, 0.25]))
    assert out.shape == (1, 2, 5)
    # the lines along its vertical edges (x = 0.1, 0.2) give the edge itself
    np.testing.assert_allclose(out[0, :, 1:4], [[0.1] * 3, [0.2] * 3], rtol=0, atol=1e-15)
    assert np.isnan(out[0, :, [0, 4]]).all()
    assert sq.bounds() == ((0.1, 0.2), (0.1, 0.2))
    x = np.array([0.15, 0.1, 0.2, 0.15, 0.1, 0.25, 0.15])
    z = np.array([0.15, 0.1, 0.15, 0.2, 0.21, 0.15, 0.0999])
    assert sq.contains(x, z).tolist() == [True, True, True, True, False, False, False]
    # broadcasting: a grid of points
    X, Z = np.meshgrid(np.linspace(0.0, 0.3, 31), np.linspace(0.0, 0.3, 31))
    assert sq.contains(X, Z).sum() == 11 * 11
    # the same square clockwise, and closed by repeating the first vertex, is the same square
    for verts in (SQUARE[::-1], SQUARE + SQUARE[:1]):
        other = Polygon(verts, "rigid")
        np.testing.assert_array_equal(other.z_intervals(np.array([0.1, 0.15, 0.2])),
                                      sq.z_intervals(np.array([0.1, 0.15, 0.2])))
    assert len(Polygon(SQUARE + SQUARE[:1], "rigid").vertices) == 4


def test_triangle_z_intervals():
    tri = Polygon(TRIANGLE, SAND)
    out = tri.z_intervals(np.array([-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0]))
    assert out.shape == (1, 2, 7)
    # z from 0 (the base) to the slanted edges z = x and z = 2 − x; the corners x = 0, 2 touch
    # the line in one point and give no interval
    np.testing.assert_allclose(out[0, :, 2:5], [[0.0, 0.0, 0.0], [0.5, 1.0, 0.5]], rtol=0, atol=1e-15)
    assert np.isnan(out[0, :, [0, 1, 5, 6]]).all()
    assert tri.contains(np.array([1.0, 1.0, 0.5, 0.5]), np.array([1.0, 0.5, 0.5, 0.51])).tolist() == \
        [True, True, True, False]


def test_concave_u_shape_has_two_intervals_on_some_verticals():
    u = Polygon(U_SHAPE, "pressure-release")
    x = np.array([-0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 3.5])
    out = u.z_intervals(x)
    assert out.shape == (2, 2, 7)
    nan = np.nan
    expected_first = [[nan, 0.0, 0.0, 0.0, 0.0, 0.0, nan], [nan, 3.0, 3.0, 3.0, 1.0, 1.0, nan]]
    expected_second = [[nan, nan, nan, nan, 2.0, 2.0, nan], [nan, nan, nan, nan, 3.0, 3.0, nan]]
    np.testing.assert_allclose(out[0], expected_first, rtol=0, atol=1e-15)
    np.testing.assert_allclose(out[1], expected_second, rtol=0, atol=1e-15)
    # n_pairs_max is the largest count over the x given
    assert u.z_intervals(np.array([0.5])).shape == (1, 2, 1)
    # the pairs unpack as (z0, z1)
    (a0, a1), (b0, b1) = u.z_intervals(np.array([2.5]))
    assert (a0[0], a1[0], b0[0], b1[0]) == (0.0, 1.0, 2.0, 3.0)
    pts_x = np.array([2.0, 2.0, 1.0, 0.5, 2.0, 3.0])
    pts_z = np.array([1.5, 0.5, 1.5, 1.5, 2.0, 1.5])
    assert u.contains(pts_x, pts_z).tolist() == [False, True, True, True, True, False]
    assert u.bounds() == ((0.0, 3.0), (0.0, 3.0))


def test_z_intervals_agree_with_contains_on_a_random_polygon():
    # a star-shaped polygon: contains() along each vertical must be exactly the intervals
    rng = np.random.default_rng(4)
    th = np.sort(rng.uniform(0, 2 * np.pi, 23))
    r = rng.uniform(0.5, 1.0, th.size)
    star = Polygon(np.stack([r * np.cos(th), r * np.sin(th)], axis=1), "rigid")
    x = np.linspace(-1.0, 1.0, 41) + 1e-3
    z = np.linspace(-1.0, 1.0, 2001)
    iv = star.z_intervals(x)
    for i in range(x.size):
        inside = np.zeros(z.size, dtype=bool)
        for z0, z1 in iv[:, :, i]:
            if not np.isnan(z0):
                inside |= (z >= z0) & (z <= z1)
        np.testing.assert_array_equal(inside, star.contains(np.full(z.size, x[i]), z))
    # its vertices and points along its edges lie on the outline: inside
    v = np.array(star.vertices)
    w = np.roll(v, -1, axis=0)
    for f in (0.0, 0.3, 0.5, 0.9):
        pts = v + f * (w - v)
        assert star.contains(pts[:, 0], pts[:, 1]).all()


def test_boundaries_of_a_flat_seabed_with_two_layers():
    s = scene(LAYERS)
    x = np.array([0.0, 0.3, 1.2])
    b = s.seabed.boundaries(x)
    assert b.shape == (3, 3) and b.dtype == np.float64
    np.testing.assert_allclose(b, [[0.15] * 3, [0.16] * 3, [0.18] * 3], rtol=0, atol=1e-15)
    assert len(s.seabed.materials()) == b.shape[0]    # material k lies between rows k and k + 1
    assert scene("\n[seabed]\ndepth = 0.15\n").seabed.boundaries(x).shape == (1, 3)


def test_boundaries_of_a_fractal_seabed_follow_its_shape():
    shape = FractalSeabed(mean_depth=0.15, dimension=1.5, rms=0.003, outer_scale=0.2,
                          x_range=(0.0, 1.2), seed=7)
    spec = SeabedSpec(shape, "fluid", SAND, (SedimentLayer(0.01, Fluid(1600.0, 1700.0)),
                                             SedimentLayer(0.005, Fluid(1650.0, 1800.0))))
    x = np.linspace(0.0, 1.2, 257)
    b = spec.boundaries(x)
    assert b.shape == (3, 257)
    d = shape.depth(x)
    assert np.ptp(d) > 0.005                           # genuinely rough
    np.testing.assert_array_equal(b[0], d)
    np.testing.assert_allclose(b[1] - d, 0.01, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b[2] - d, 0.015, rtol=0, atol=1e-15)
    assert spec.boundaries(0.3).shape == (3, 1)


# ------------------------------------------------------------------ derived quantities

def test_min_max_sound_speed_include_sediments_and_fluid_objects():
    s = scene(LAYERS)
    assert (s.min_sound_speed(), s.max_sound_speed()) == (1500.0, 1700.0)
    slow = scene(LAYERS.replace("sound_speed = 1600.0", "sound_speed = 1400.0"))
    assert slow.min_sound_speed() == 1400.0
    # the grid spacing follows the slowest medium
    assert slow.spacing() == pytest.approx(1400.0 / (slow.max_frequency() * 20))
    fast_obj = scene(CYLINDER.replace('material = "rigid"', 'material = "fluid"\nsound_speed = 2500.0\n'
                                                            'density = 2000.0'))
    assert (fast_obj.min_sound_speed(), fast_obj.max_sound_speed()) == (1500.0, 2500.0)
    # water only, and a pressure-release seabed: the water's speeds as before
    assert scene().min_sound_speed() == scene().max_sound_speed() == 1500.0
    assert scene("\n[seabed]\ndepth = 0.15\n" + CYLINDER).max_sound_speed() == 1500.0
    # a half-space that starts below the domain's bottom edge (z = 0.2 m) is not in the grid
    deep = scene(LAYERS.replace("thickness = 0.02", "thickness = 0.1").replace("sound_speed = 1700.0",
                                                                              "sound_speed = 3000.0"))
    assert deep.max_sound_speed() == 1650.0


def test_has_variable_density():
    assert not scene().has_variable_density()
    assert not scene("\n[seabed]\ndepth = 0.15\n").has_variable_density()
    assert scene('\n[seabed]\nkind = "rigid"\ndepth = 0.15\n').has_variable_density()
    assert scene(FLUID_BED).has_variable_density()
    assert scene(CYLINDER).has_variable_density()                              # rigid object
    assert not scene(CYLINDER.replace('"rigid"', '"pressure-release"')).has_variable_density()
    fluid = CYLINDER.replace('material = "rigid"', 'material = "fluid"\nsound_speed = 1400.0\n'
                                                   'density = {rho}\nattenuation = {a}')
    assert not scene(fluid.format(rho=1000.0, a=0.0)).has_variable_density()  # speed contrast only
    assert scene(fluid.format(rho=1200.0, a=0.0)).has_variable_density()
    assert scene(fluid.format(rho=1000.0, a=0.1)).has_variable_density()     # absorption


# ------------------------------------------------------------------ scene validation

def test_overlapping_objects_are_refused_naming_both():
    c1 = Circle((0.3, 0.5), 0.1, "rigid", "a")
    msg = r"^Scene\.objects\[1\] 'b' overlaps Scene\.objects\[0\] 'a': objects must not overlap"
    with pytest.raises(SceneError, match=msg):
        api_scene(objects=(c1, Circle((0.45, 0.5), 0.1, "rigid", "b")))
    api_scene(objects=(c1, Circle((0.5, 0.5), 0.1, "rigid", "b")))          # touching is allowed
    square = Polygon(((0.25, 0.45), (0.35, 0.45), (0.35, 0.55), (0.25, 0.55)), "rigid", "b")
    with pytest.raises(SceneError, match=msg):                              # a square inside the circle
        api_scene(objects=(c1, square))
    with pytest.raises(SceneError, match=msg):                              # an edge through the circle
        api_scene(objects=(c1, Polygon(((0.35, 0.3), (0.6, 0.3), (0.6, 0.7), (0.35, 0.7)), "rigid", "b")))
    api_scene(objects=(c1, Polygon(((0.4, 0.3), (0.6, 0.3), (0.6, 0.7), (0.4, 0.7)), "rigid", "b")))
    # a plus sign: two bars cross with no vertex of one inside the other
    bar_h = Polygon(((0.6, 0.45), (0.9, 0.45), (0.9, 0.55), (0.6, 0.55)), "rigid", "a")
    bar_v = Polygon(((0.7, 0.3), (0.8, 0.3), (0.8, 0.7), (0.7, 0.7)), "rigid", "b")
    with pytest.raises(SceneError, match=msg):
        api_scene(objects=(bar_h, bar_v))
    with pytest.raises(SceneError, match=msg):                              # the same polygon twice
        api_scene(objects=(bar_h, dataclasses.replace(bar_h, name="b")))
    api_scene(objects=(bar_h, Polygon(((0.6, 0.55), (0.9, 0.55), (0.9, 0.6)), "rigid", "b")))  # shared edge
    msg = refused(CYLINDER + CYLINDER.replace('"cylinder"', '"second"').replace("0.6, 0.14", "0.615, 0.14"))
    assert msg.startswith("object[1] 'second' overlaps object[0] 'cylinder'")


def test_objects_must_be_at_least_partly_inside_the_domain():
    with pytest.raises(SceneError, match=r"^Scene\.objects\[0\] 'object0' \(x = \[1\.1, 1\.3\], z = "
                                         r"\[0\.4, 0\.6\] m\) lies outside the domain x = \[0, 1\], z = \[0, 1\]"):
        api_scene(objects=(Circle((1.2, 0.5), 0.1, "rigid"),))
    # near a corner: the bounding box reaches in, the disc does not
    with pytest.raises(SceneError, match=r"lies outside the domain"):
        api_scene(objects=(Circle((1.08, 1.08), 0.1, "rigid"),))
    api_scene(objects=(Circle((1.05, 0.5), 0.1, "rigid"),))                 # partly inside is fine
    api_scene(objects=(Polygon(((-1.0, -1.0), (2.0, -1.0), (2.0, 0.05), (-1.0, 0.05)), SAND),))
    assert "object[0] 'cylinder'" in refused(CYLINDER.replace("0.6, 0.14", "2.0, 0.14"))


def test_sources_and_receivers_inside_objects_are_refused():
    with pytest.raises(SceneError, match=r"^Scene\.sources\[0\]\.position of 's' \(0\.5, 0\.1\) lies inside "
                                         r"Scene\.objects\[0\] 'hull': move it out of the object"):
        api_scene(objects=(Circle((0.5, 0.12), 0.05, "rigid", "hull"),))
    with pytest.raises(SceneError, match=r"^Scene\.receivers\[0\]\.position of 'r' \(0\.2, 0\.1\) lies inside "
                                         r"Scene\.objects\[1\] 'box'"):
        api_scene(objects=(Circle((0.8, 0.5), 0.05, "rigid"),
                           Polygon(((0.2, 0.1), (0.3, 0.1), (0.3, 0.2), (0.2, 0.2)), SAND, "box")))
    assert refused(CYLINDER.replace("0.6, 0.14", "0.7, 0.05")).startswith(
        "receiver 'rx' (0.7, 0.05) lies inside object[0] 'cylinder'")


def test_sources_and_receivers_may_be_in_a_fluid_seabed_but_not_below_a_rigid_one():
    s = scene(FLUID_BED.replace("depth = 0.15", "depth = 0.04"))        # a buried source: sound goes on
    assert s.sources[0].position[1] > s.seabed.boundaries(0.6)[0, 0]
    msg = refused('[seabed]\ndepth = 0.04\nkind = "rigid"\n')
    assert msg.startswith("source 'tx' (0.6, 0.05) is not above the seabed (z = 0.04 m there)")
    assert "rigid seabed has no field below it" in msg


def test_object_on_and_under_the_seabed_is_allowed():
    s = scene(FLUID_BED + CYLINDER.replace("0.6, 0.14", "0.6, 0.15"))
    assert s.objects[0].contains(0.6, 0.16) and s.seabed.boundaries(0.6)[0, 0] == 0.15
