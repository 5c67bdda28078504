"""Scene description and TOML parsing: one test per class of bad input, each message checked."""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.scene import (BOUNDARY_KINDS, Boundary, Domain, FieldSoundSpeed, FunctionSoundSpeed, GridSpec,
                             OutputSpec, PointSource, ProfileSoundSpeed, Receiver, ReceiverArray, Scene, SourceArray,
                             TimeSpec, UniformSoundSpeed, Water, load_scene, parse_scene)
from warpsonar.scene.signals import Ricker, Scaled, ToneBurst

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

[[receiver]]
position = [0.8, 0.05]
name = "far"

[grid]
ppw = 20
order = 4
courant = 0.5

[time]
duration = 4e-4
"""


def edit(old: str, new: str, text: str = BASE) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def refused(text: str) -> str:
    with pytest.raises(SceneError) as info:
        parse_scene(text, name="test.toml")
    msg = str(info.value)
    assert "\n" not in msg and "Traceback" not in msg
    return msg


# ------------------------------------------------------------------ a good scene

def test_base_scene_parses_with_documented_defaults():
    s = parse_scene(BASE)
    assert s.domain == Domain((0.0, 1.2), (0.0, 0.2))
    assert s.water.sound_speed == UniformSoundSpeed(1500.0) and s.water.density == 1000.0
    assert s.boundary == Boundary("pressure-release", "pressure-release", "rigid", "rigid")
    assert [p.name for p in s.sources] == ["tx"]
    assert [r.name for r in s.receivers] == ["receiver0", "far"]
    assert s.grid == GridSpec(ppw=20.0, order=4, courant=0.5)
    assert s.grid.dtype == "float32" and s.grid.interpolation == "bilinear"
    assert s.time == TimeSpec(4e-4)
    assert s.output == OutputSpec("out.h5", None)
    assert s.text == BASE
    assert s.max_frequency() == pytest.approx(1.07 * 75e3, rel=0.01)
    assert s.min_sound_speed() == s.max_sound_speed() == 1500.0
    assert s.spacing() == pytest.approx(1500.0 / (s.max_frequency() * 20))


def test_grid_defaults_and_with_grid():
    assert GridSpec().ppw == 20.0 and GridSpec().dx is None
    s = parse_scene(BASE).with_grid(dx=1e-3, order=8)
    assert s.grid.dx == 1e-3 and s.grid.ppw is None and s.grid.order == 8
    assert s.points_per_wavelength() == pytest.approx(1500 / (s.max_frequency() * 1e-3))
    s2 = dataclasses.replace(s, time=TimeSpec(1e-4))
    assert s2.time.duration == 1e-4 and s2.sources == s.sources


def test_load_scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(BASE)
    s = load_scene(path)
    assert s.base_dir == str(tmp_path) and len(s.receivers) == 2


# ------------------------------------------------------------------ unknown keys, types, units

def test_unknown_key_with_suggestion():
    msg = refused(edit("ppw = 20", "pwp = 20"))
    assert msg == "unknown key 'grid.pwp' (did you mean 'grid.ppw'?)"
    assert refused(edit("[water]", "[watter]")) == "unknown key 'watter' (did you mean 'water'?)"
    msg = refused(edit('name = "tx"', 'nmae = "tx"'))
    assert msg == "unknown key 'source[0].nmae' (did you mean 'source[0].name'?)"


def test_unknown_key_without_close_match_lists_valid_keys():
    msg = refused(edit("ppw = 20", "mesh = 20"))
    assert "unknown key 'grid.mesh'" in msg
    assert "ppw, dx, order, time_order, courant, dtype, interpolation, averaging" in msg


def test_wrong_type_or_unit():
    msg = refused(edit("frequency = 75e3", 'frequency = "75 kHz"'))
    assert msg == ("source[0].signal.frequency must be a number in Hz (SI units, no unit "
                   "suffix), got the string '75 kHz'")
    msg = refused(edit("duration = 4e-4", 'duration = "0.4 ms"'))
    assert "time.duration must be a number in s" in msg and "'0.4 ms'" in msg
    msg = refused(edit("sound_speed = 1500.0", 'sound_speed = "1500 m/s"'))
    assert "water.sound_speed must be a number in m/s" in msg and "'1500 m/s'" in msg
    msg = refused(edit("density = 1000.0", "density = true"))
    assert msg == "water.density must be a number in kg/m³, got the boolean true"
    msg = refused(edit("position = [0.6, 0.05]", "position = 0.6"))
    assert "source[0].position must be an array of two numbers [x, z] in m" in msg
    msg = refused(edit("x = [0.0, 1.2]", "x = [1.2, 0.0]"))
    assert "domain.x = [1.2, 0] must be increasing" in msg
    # integers are numbers
    assert parse_scene(edit("duration = 4e-4", "duration = 1")).time.duration == 1.0


def test_single_table_instead_of_array_of_tables():
    text = BASE.replace('[[receiver]]\nposition = [0.8, 0.05]\nname = "far"\n', "")
    msg = refused(edit("[[receiver]]", "[receiver]", text))
    assert "[[receiver]]" in msg and "double brackets" in msg


def test_missing_required_sections_and_keys():
    no_time = BASE.split("[time]")[0]
    assert "no [time] section" in refused(no_time)
    no_domain = BASE.replace("[domain]\nx = [0.0, 1.2]\nz = [0.0, 0.2]\n", "")
    assert "no [domain] section" in refused(no_domain)
    assert "source[0].signal is required" in refused(
        edit('signal = { type = "tone-burst", frequency = 75e3, cycles = 8 }\n', ""))


def test_bad_toml_syntax_names_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text(edit("x = [0.0, 1.2]", "x = [0.0, 1.2"))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert "broken.toml" in str(info.value) and "line 3" in str(info.value)
    with pytest.raises(SceneError, match=r"scene file '.*nope\.toml' does not exist"):
        load_scene(tmp_path / "nope.toml")


# ------------------------------------------------------------------ positions and counts

def test_source_outside_domain():
    msg = refused(edit("position = [0.6, 0.05]", "position = [0.6, -0.01]"))
    assert msg.startswith("source[0].position (0.6, -0.01) lies outside the domain "
                          "x = [0, 1.2], z = [0, 0.2]")


def test_receiver_outside_domain():
    msg = refused(edit("position = [0.8, 0.05]", "position = [1.5, 0.05]"))
    assert msg.startswith("receiver[1].position (1.5, 0.05) lies outside the domain "
                          "x = [0, 1.2], z = [0, 0.2]")
    # the closed interval is inside
    parse_scene(edit("position = [0.8, 0.05]", "position = [1.2, 0.2]"))


def test_array_element_outside_domain():
    text = BASE + ("\n[[receiver_array]]\ncentre = [0.9, 0.1]\ncount = 200\nspacing = 5e-3\n"
                   "orientation = \"horizontal\"\n")
    msg = refused(text)
    assert "receiver_array[0] element" in msg and "lies outside the domain" in msg


def test_no_receivers_and_no_sources():
    text = BASE.replace("[[receiver]]\nposition = [0.7, 0.05]\n", "").replace(
        '[[receiver]]\nposition = [0.8, 0.05]\nname = "far"\n', "")
    assert refused(text) == "the scene has no receivers: add a [[receiver]] or [[receiver_array]]"
    text = BASE.replace(
        '[[source]]\nposition = [0.6, 0.05]\n'
        'signal = { type = "tone-burst", frequency = 75e3, cycles = 8 }\nname = "tx"\n', "")
    assert refused(text).startswith("the scene has no sources")


def test_duplicate_names():
    msg = refused(edit('name = "far"', 'name = "receiver0"'))
    assert "receiver[1].name = 'receiver0' is already the name of receiver[0]" in msg


# ------------------------------------------------------------------ physics values

@pytest.mark.parametrize("value", ["0", "0.0", "-1500.0", "inf", "nan"])
def test_bad_uniform_sound_speed(value):
    msg = refused(edit("sound_speed = 1500.0", f"sound_speed = {value}"))
    assert msg.startswith("water.sound_speed = ")
    assert ("must be positive" in msg) or ("must be a finite number in m/s" in msg)


def test_bad_profile_sound_speed():
    msg = refused(edit("sound_speed = 1500.0",
                       "sound_speed = { z = [0.0, 0.2], c = [1500.0, -1.0] }"))
    assert msg == "water.sound_speed.c[1] = -1 m/s must be positive"
    msg = refused(edit("sound_speed = 1500.0",
                       "sound_speed = { z = [0.2, 0.0], c = [1500.0, 1490.0] }"))
    assert "water.sound_speed.z[1]" in msg and "strictly increasing" in msg
    msg = refused(edit("sound_speed = 1500.0", "sound_speed = { z = [0.0], c = [1500.0, 1.0] }"))
    assert "water.sound_speed.c has 2 values but water.sound_speed.z has 1" in msg
    msg = refused(edit("sound_speed = 1500.0", "sound_speed = { depth = [0.0], c = [1500.0] }"))
    assert msg.startswith("unknown key 'water.sound_speed.depth'")


def test_api_sound_speed_errors_name_the_field():
    with pytest.raises(SceneError, match=r"^UniformSoundSpeed\.value = 0 m/s must be positive$"):
        UniformSoundSpeed(0)
    with pytest.raises(SceneError, match=r"^Water\.sound_speed = -3 m/s must be positive$"):
        Water(-3)


@pytest.mark.parametrize("value", ["0", "-4e-4"])
def test_duration_not_positive(value):
    msg = refused(edit("duration = 4e-4", f"duration = {value}"))
    assert msg.startswith("time.duration = ") and msg.endswith("s must be positive")


# ------------------------------------------------------------------ grid

def test_ppw_below_4_warns(caplog):
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        parse_scene(edit("ppw = 20", "ppw = 3"))
    records = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert records and records[0].name.startswith("warpsonar")
    assert "grid.ppw = 3" in records[0].getMessage() and "below 4" in records[0].getMessage()


def test_dx_giving_ppw_below_4_warns(caplog):
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        parse_scene(edit("ppw = 20", "dx = 1e-2"))
    assert any("grid.dx = 0.01" in r.getMessage() and "below 4" in r.getMessage()
               for r in caplog.records)


def test_no_warning_at_normal_ppw(caplog):
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        parse_scene(BASE)
    assert not caplog.records


@pytest.mark.parametrize("order, limit", [(2, "0.7071"), (4, "0.6124"), (6, "0.5752"),
                                          (8, "0.5546")])
def test_courant_at_or_above_1_refused_naming_the_limit(order, limit):
    msg = refused(edit("order = 4\ncourant = 0.5", f"order = {order}\ncourant = 1.01"))
    assert msg == (f"grid.courant = 1.01 must be below 1: the leapfrog scheme is unstable above "
                   f"the CFL limit (r = c·Δt/h ≤ {limit} for order {order} in 2-D); choose a "
                   f"value in (0, 1)")
    assert "must be below 1" in refused(edit("courant = 0.5", "courant = 1"))
    assert "must be positive" in refused(edit("courant = 0.5", "courant = 0"))


@pytest.mark.parametrize("value", ["5", "3", "10", "4.0", '"4"', "true"])
def test_order_invalid(value):
    msg = refused(edit("order = 4", f"order = {value}"))
    assert msg.startswith("grid.order = ") and "choose one of 2, 4, 6, 8" in msg


@pytest.mark.parametrize("value", ["3", "6", "4.0", '"4"', "true"])
def test_time_order_invalid(value):
    msg = refused(edit("order = 4", f"order = 4\ntime_order = {value}"))
    assert msg.startswith("grid.time_order = ") and msg.endswith("is not a valid time order: choose one of 2, 4")


def test_time_order_reads():
    assert parse_scene(edit("order = 4", "order = 4\ntime_order = 4")).grid.time_order == 4
    assert parse_scene(edit("order = 4", "order = 4")).grid.time_order == 2


def test_grid_other_choices():
    assert "grid.ppw and grid.dx cannot both be given" in refused(
        edit("ppw = 20", "ppw = 20\ndx = 1e-3"))
    msg = refused(edit("ppw = 20", 'ppw = 20\ndtype = "float16"'))
    assert "grid.dtype = 'float16' is not one of 'float32', 'float64'" in msg
    msg = refused(edit("ppw = 20", 'ppw = 20\ninterpolation = "cubc"'))
    assert "(did you mean 'cubic'?)" in msg


def test_boundary_kinds():
    assert BOUNDARY_KINDS == ("pressure-release", "rigid", "absorbing")
    scene = parse_scene(BASE + '\n[boundary]\nleft = "absorbing"\n[boundary.absorbing]\ncells = 12\n')
    assert scene.boundary.sides("absorbing") == ("left",) and scene.boundary.absorbing.cells == 12
    msg = refused(BASE + '\n[boundary]\nleft = "absorbing"\n[boundary.absorbing]\ncels = 12\n')
    assert "boundary.absorbing.cels" in msg and "(did you mean 'cells'?)" in msg
    msg = refused(BASE + '\n[boundary]\nleft = "absorbing"\n[boundary.absorbing]\nreflection = 2.0\n')
    assert msg.startswith("boundary.absorbing.reflection = 2 must be between 0 and 1")
    msg = refused(BASE + '\n[boundary]\nleft = "absorbing"\n[boundary.absorbing]\nkappa_max = 0.5\n')
    assert "boundary.absorbing.kappa_max" in msg
    msg = refused(BASE + '\n[boundary]\nbottom = "rigd"\n')
    assert "boundary.bottom = 'rigd'" in msg and "(did you mean 'rigid'?)" in msg


# ------------------------------------------------------------------ arrays

ARRAYS = BASE + """
[[source_array]]
centre = [0.3, 0.1]
count = 5
spacing = 5e-3
orientation = "vertical"
signal = { type = "ricker", frequency = 50e3 }
weights = [0.5, 1.0, 1.0, 1.0, 0.5]
steer = 30.0

[[receiver_array]]
centre = [0.9, 0.1]
count = 4
spacing = 1e-2
orientation = 0.0
name = "rx"
"""


def test_arrays_expanded_positions_weights_steering():
    s = parse_scene(ARRAYS)
    names = [p.name for p in s.sources]
    assert names == ["tx"] + [f"source_array0[{k}]" for k in range(5)]
    elems = s.sources[1:]
    np.testing.assert_allclose([e.position for e in elems],
                               [(0.3, 0.1 + d) for d in (-1e-2, -5e-3, 0.0, 5e-3, 1e-2)],
                               atol=1e-15)
    assert all(isinstance(e.signal, Scaled) for e in elems)
    assert [e.signal.weight for e in elems] == [0.5, 1.0, 1.0, 1.0, 0.5]
    # steer 30°: τ_k = s_k sin 30° / c, shifted to start at 0
    expected = [(k * 5e-3) * 0.5 / 1500.0 for k in range(5)]
    np.testing.assert_allclose([e.signal.delay for e in elems], expected, rtol=1e-12, atol=0)
    assert elems[2].signal(np.array([2 / 50e3 + expected[2]]))[0] == pytest.approx(1.0)
    # receivers: file order, arrays expanded along +x
    assert [r.name for r in s.receivers] == ["receiver0", "far", "rx[0]", "rx[1]", "rx[2]",
                                             "rx[3]"]
    np.testing.assert_allclose([r.position for r in s.receivers[2:]],
                               [(0.885, 0.1), (0.895, 0.1), (0.905, 0.1), (0.915, 0.1)])


def test_array_file_order_is_kept():
    text = edit("[[receiver]]\nposition = [0.7, 0.05]",
                "[[source_array]]\ncentre = [0.3, 0.1]\ncount = 2\nspacing = 1e-2\n"
                "orientation = 0\nsignal = { type = \"ricker\", frequency = 5e4 }\n\n"
                "[[source]]\nposition = [0.1, 0.1]\n"
                "signal = { type = \"ricker\", frequency = 5e4 }\n\n"
                "[[receiver]]\nposition = [0.7, 0.05]")
    s = parse_scene(text)
    assert [p.name for p in s.sources] == ["tx", "source_array0[0]", "source_array0[1]",
                                           "source1"]


def test_source_array_api_delays_and_orientation():
    arr = SourceArray(centre=(0.0, 0.0), count=3, spacing=0.1, orientation=45.0,
                      signal=Ricker(1e3), delays=(0.0, 1e-4, 2e-4), name="a")
    el = arr.elements()
    np.testing.assert_allclose(el[0].position, (-0.1 / math.sqrt(2), -0.1 / math.sqrt(2)))
    assert [e.signal.delay for e in el] == [0.0, 1e-4, 2e-4] and el[1].name == "a[1]"
    # negative steer turns the other way
    neg = SourceArray((0.0, 0.0), 3, 0.1, "horizontal", Ricker(1e3), steer=-30.0,
                      sound_speed=1000.0)
    np.testing.assert_allclose(neg.element_delays(), (1e-4, 5e-5, 0.0), rtol=1e-12)
    with pytest.raises(SceneError, match=r"SourceArray\.sound_speed \(m/s\) is required"):
        SourceArray((0.0, 0.0), 3, 0.1, 0.0, Ricker(1e3), steer=10.0)
    with pytest.raises(SceneError, match=r"SourceArray\.delays\[1\] = -1 s must be zero"):
        SourceArray((0.0, 0.0), 3, 0.1, 0.0, Ricker(1e3), delays=(0.0, -1.0, 0.0))
    ra = ReceiverArray((0.5, 0.5), 2, 0.2, "vertical", "v")
    assert [r.position for r in ra.elements()] == [(0.5, 0.4), (0.5, 0.6)]


def test_array_errors_from_toml():
    bad = edit("steer = 30.0", "steer = 30.0\ndelays = [0, 0, 0, 0, 0]", ARRAYS)
    assert "source_array[0].steer and source_array[0].delays cannot both be given" in refused(bad)
    bad = edit("weights = [0.5, 1.0, 1.0, 1.0, 0.5]", "weights = [1.0, 1.0]", ARRAYS)
    assert "source_array[0].weights has 2 values but the array has count = 5" in refused(bad)
    bad = edit('orientation = "vertical"', 'orientation = "vertcal"', ARRAYS)
    assert "(did you mean 'vertical'?)" in refused(bad)
    bad = edit("count = 5", "count = 5.5", ARRAYS)
    assert refused(bad) == "source_array[0].count must be an integer, got the number 5.5"
    bad = edit("centre = [0.3, 0.1]", "center = [0.3, 0.1]", ARRAYS)
    assert "(did you mean 'source_array[0].centre'?)" in refused(bad)


# ------------------------------------------------------------------ sound-speed classes

def test_profile_sampling():
    ssp = ProfileSoundSpeed(z=(0.0, 0.1, 0.2), c=(1500.0, 1480.0, 1490.0))
    x = np.array([0.0, 0.5, 1.0])
    z = np.array([-0.05, 0.0, 0.05, 0.1, 0.15, 0.2, 0.3])
    c = ssp.sample(x, z)
    assert c.shape == (7, 3) and c.dtype == np.float64
    np.testing.assert_allclose(c[:, 0], [1500, 1500, 1490, 1480, 1485, 1490, 1490])
    assert np.all(c == c[:, :1])                       # independent of x
    assert ssp.bounds() == (1480.0, 1500.0) and not ssp.is_uniform
    s = parse_scene(edit("sound_speed = 1500.0",
                         "sound_speed = { z = [0.0, 0.2], c = [1500.0, 1490.0] }"))
    assert isinstance(s.water.sound_speed, ProfileSoundSpeed)
    assert s.min_sound_speed() == 1490.0 and s.max_sound_speed() == 1500.0


def test_field_sound_speed():
    x = np.array([0.0, 1.0, 2.0])
    z = np.array([0.0, 1.0])
    c = np.array([[1500.0, 1510.0, 1520.0], [1400.0, 1410.0, 1420.0]])
    ssp = FieldSoundSpeed(x, z, c)
    out = ssp.sample(np.array([0.5, 2.0, 5.0]), np.array([0.5, -1.0]))
    assert out.shape == (2, 3)
    # bilinear inside, clamped outside
    np.testing.assert_allclose(out[0], [1455.0, 1470.0, 1470.0])
    np.testing.assert_allclose(out[1], [1505.0, 1520.0, 1520.0])
    assert ssp.bounds() == (1400.0, 1520.0)
    with pytest.raises(SceneError, match=r"FieldSoundSpeed\.c has shape \(3, 2\)"):
        FieldSoundSpeed(x, z, c.T)
    with pytest.raises(SceneError, match=r"FieldSoundSpeed\.c\[1, 2\] = 0 m/s .* positive"):
        FieldSoundSpeed(x, z, np.where(c == 1420.0, 0.0, c))
    with pytest.raises(SceneError, match=r"FieldSoundSpeed\.x\[2\].*strictly increasing"):
        FieldSoundSpeed(np.array([0.0, 1.0, 1.0]), z, c)


def test_function_sound_speed_and_scene():
    ssp = FunctionSoundSpeed(lambda X, Z: 1500.0 - 50.0 * Z + 0.0 * X)
    with pytest.raises(SceneError, match=r"unknown until it is sampled"):
        ssp.bounds()
    c = ssp.sample(np.linspace(0, 1, 4), np.linspace(0, 0.2, 3))
    assert c.shape == (3, 4)
    assert ssp.bounds() == pytest.approx((1490.0, 1500.0))
    with pytest.raises(SceneError, match=r"FunctionSoundSpeed\.func gave c = -1 m/s"):
        FunctionSoundSpeed(lambda X, Z: -1.0 + 0 * X).sample(np.zeros(2), np.zeros(2))
    scene = Scene(Domain((0, 1), (0, 0.2)), Water(FunctionSoundSpeed(lambda X, Z: 1500 - 50 * Z)),
                  Boundary(), (PointSource((0.5, 0.1), Ricker(1e4), "s"),),
                  (ReceiverArray((0.5, 0.15), 3, 0.01, 0.0, "r"),), GridSpec(), TimeSpec(1e-3),
                  OutputSpec())
    assert scene.min_sound_speed() == pytest.approx(1490.0)
    assert [r.name for r in scene.receivers] == ["r[0]", "r[1]", "r[2]"]


def test_scene_api_validation():
    args = dict(domain=Domain((0, 1), (0, 1)), water=Water(1500.0), boundary=Boundary(),
                sources=(PointSource((0.5, 0.5), ToneBurst(1e4), "s"),),
                receivers=(Receiver((0.2, 0.2), "r"),), grid=GridSpec(), time=TimeSpec(1e-3),
                output=OutputSpec())
    Scene(**args)
    with pytest.raises(SceneError, match=r"receivers\[0\]\.position of 'r' \(2, 0\.2\) lies "
                                         r"outside the domain x = \[0, 1\], z = \[0, 1\]"):
        Scene(**{**args, "receivers": (Receiver((2.0, 0.2), "r"),)})
    with pytest.raises(SceneError, match=r"the scene has no receivers"):
        Scene(**{**args, "receivers": ()})
    with pytest.raises(SceneError, match=r"Scene\.grid must be a GridSpec"):
        Scene(**{**args, "grid": {"ppw": 10}})
    with pytest.raises(SceneError, match=r"GridSpec\.courant = 1\.5 must be below 1"):
        GridSpec(courant=1.5)
