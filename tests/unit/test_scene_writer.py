"""A scene as TOML (``scene_toml``): every shipped scene file and Python-built scenes of every kind read
back to equal scenes, every float exactly; side-file data go inline; a piece with no TOML form is
refused naming it; a run of a scene built in Python reruns from its file bit for bit."""

from __future__ import annotations

import dataclasses
import logging
import tomllib
from pathlib import Path

import numpy as np
import pytest

import warpsonar
from conftest import ROOT, scene_text
from warpsonar import cli
from warpsonar.errors import SceneError
from warpsonar.runner import rerun, run_scene
from warpsonar.scene import (AbsorbingLayer, Boundary, ChannelSoundSpeed, Circle, Domain, FieldSoundSpeed, Fluid,
                             FunctionSoundSpeed, GridSpec, MunkSoundSpeed, OutputSpec, PointSource, Polygon,
                             ProfileSoundSpeed, Receiver, ReceiverArray, Scene, SeabedSpec, SedimentLayer,
                             SourceArray, TilesRule, TimeSpec, Water, load_scene, parse_scene, scene_toml)
from warpsonar.scene.seabed import FlatSeabed, FractalSeabed, ProfileSeabed
from warpsonar.scene.signals import (CW, Chirp, LevelScaled, Ricker, Samples, Scaled, Signal, ToneBurst,
                                     signal_from_table)

SHIPPED = sorted([*(ROOT / "examples" / "scenes").glob("*.toml"), *(ROOT / "warpsonar" / "scenes").glob("*.toml")])


def fields(scene: Scene) -> dict:
    """Every field of a scene but its provenance (the text it was read from and its folder)."""
    return {f.name: getattr(scene, f.name) for f in dataclasses.fields(scene) if f.name not in ("text", "base_dir")}


def round_trip(scene: Scene) -> Scene:
    text = scene_toml(scene)
    back = parse_scene(text, name="written scene")
    assert fields(back) == fields(scene)
    assert scene_toml(back) == text                      # and the text is a fixed point
    return back


def base(**changes) -> Scene:
    kw = dict(domain=Domain((0.0, 0.2), (0.0, 0.1)), water=Water(1500.0), boundary=Boundary(),
              sources=(PointSource((0.05, 0.03), Ricker(50e3), "tx"),), receivers=(Receiver((0.15, 0.03), "rx"),),
              grid=GridSpec(dx=1e-3), time=TimeSpec(1e-4), output=OutputSpec("out.h5"))
    kw.update(changes)
    return Scene(**kw)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_scene_file_reads_back_equal(path):
    assert len(SHIPPED) >= 5
    scene = load_scene(path)
    round_trip(scene)


def test_every_signal_type_and_source_arrays_read_back_equal():
    fs = 1e6
    samples = Samples(np.sin(np.arange(50) * 0.3) * np.hanning(50), fs, delay=1e-6, amplitude=0.5,
                      source='pulse "A".npy')
    signals = [ToneBurst(75e3), ToneBurst(60e3, cycles=5.5, rise=3e-6, phase=0.25, delay=4e-5, amplitude=-2.0),
               Ricker(40e3), Ricker(40e3, delay=1e-4, amplitude=3.0), CW(30e3), CW(30e3, ramp=0.0, length=2e-4,
               phase=1.0, delay=1e-5), Chirp(20e3, 80e3, 1e-4), Chirp(80e3, 20e3, 1e-4, taper=0.0, delay=2e-6),
               samples, Scaled(Ricker(45e3), weight=0.3, delay=-1e-6), Scaled(Scaled(samples, 2.0, 1e-6), -1.0)]
    sources = [PointSource((0.01 + 0.01 * k, 0.02), s, f"s{k}") for k, s in enumerate(signals)]
    steered = SourceArray((0.1, 0.06), 5, 2e-3, "vertical", ToneBurst(75e3), steer=12.5, sound_speed=1500.0,
                          name="steered")
    shaded = SourceArray((0.15, 0.05), 4, 3e-3, 30.0, Chirp(50e3, 70e3, 5e-5), weights=(0.5, 1.0, 1.0, 0.5),
                         delays=(0.0, 1e-6, 2e-6, 3e-6), name="shaded")
    not_lines = (PointSource((0.12, 0.02), Scaled(Ricker(4e4), 1.0, -1e-6), "neg[0]"),      # a negative delay
                 PointSource((0.13, 0.02), Scaled(Ricker(4e4), 1.0, 0.0), "neg[1]"),
                 *(PointSource((0.12 + 0.01 * k, 0.03 + 0.001 * k * k), Scaled(Ricker(4e4)), f"bent[{k}]")
                   for k in range(3)))
    scene = base(sources=(*sources[:5], steered, *sources[5:], shaded, *not_lines),
                 receivers=(ReceiverArray((0.1, 0.09), 7, 1e-2, 0.0, "line"), Receiver((0.19, 0.01), "single"),
                            ReceiverArray((0.1, 0.05), 8, 1.7e-3, -47.0, "tilted")))
    back = round_trip(scene)
    assert [s.name for s in back.sources] == [s.name for s in scene.sources]
    assert back.sources[-6].signal == Scaled(Chirp(50e3, 70e3, 5e-5), 0.5, 3e-6)
    assert back.sources[13].signal.source == 'pulse "A".npy'
    doc = tomllib.loads(scene_toml(scene))                 # the arrays come back as arrays, with their delays
    assert [(a["name"], a["orientation"], a["spacing"]) for a in doc["source_array"]] == [("steered", 90.0, 2e-3),
                                                                                         ("shaded", 30.0, 3e-3)]
    first = doc["source_array"][0]
    assert first["delays"] == list(steered.element_delays()) and "weights" not in first
    assert [s["name"] for s in doc["source"]][-5:] == ["neg[0]", "neg[1]", "bent[0]", "bent[1]", "bent[2]"]
    assert [(a["name"], a["orientation"]) for a in doc["receiver_array"]] == [("line", 0.0), ("tilted", -47.0)]
    t = np.linspace(0, 1e-4, 301)
    for a, b in zip(scene.sources, back.sources):
        assert np.array_equal(a.signal(t), b.signal(t))


def test_source_levels_read_back_equal_and_a_foreign_sound_speed_is_refused():
    """A level on a point source and on a line array (its elements' LevelScaled signals, weighted
    and delayed) is written as the source's ``level`` key, in a sound-speed profile too."""
    water = Water(ProfileSoundSpeed(z=(0.0, 0.1), c=(1490.0, 1530.0)))
    c_at = lambda z: float(water.sound_speed.sample(np.array([0.0]), np.array([z]))[0, 0])
    point = PointSource((0.05, 0.03), LevelScaled(ToneBurst(75e3), 180.0, c_at(0.03)), "tx")
    line = SourceArray((0.1, 0.06), 4, 2e-3, "vertical", LevelScaled(Ricker(60e3), 170.5, c_at(0.06)),
                       weights=(0.5, 1.0, 1.0, 0.5), name="line")
    scene = base(water=water, sources=(point, *line.elements()))
    back = round_trip(scene)
    doc = tomllib.loads(scene_toml(scene))
    assert doc["source"][0]["level"] == 180.0 and "amplitude" not in doc["source"][0]["signal"]
    assert doc["source_array"][0]["level"] == 170.5
    t = np.linspace(0, 1e-4, 301)
    for a, b in zip(scene.sources, back.sources):
        assert np.array_equal(a.signal(t), b.signal(t))
    foreign = base(sources=(PointSource((0.05, 0.03), LevelScaled(Ricker(50e3), 180.0, 1480.0), "tx"),))
    with pytest.raises(SceneError, match=r"Scene.sources\[0\].signal of 'tx' is a LevelScaled at sound_speed"):
        scene_toml(foreign)


def test_every_water_seabed_object_and_setting_reads_back_equal():
    layers = (SedimentLayer(0.004, Fluid(1600.0, 1700.0, 0.2)), SedimentLayer(0.003, Fluid(1650.0, 1800.0)))
    layered = SeabedSpec(ProfileSeabed((0.0, 0.07, 0.2), (0.08, 0.085, 0.075)), "fluid", Fluid(1700.0, 1900.0, 0.5),
                         layers)
    scene = base(water=Water(ProfileSoundSpeed((0.0, 0.05, 0.1), (1500.0, 1490.5, 1495.25)), 1025.0),
                 boundary=Boundary("pressure-release", "absorbing", "absorbing", "rigid",
                                   AbsorbingLayer(cells=12, reflection=1e-5, kappa_max=1.5, power=2.0,
                                                  alpha_frequency=2e4)),
                 seabed=layered,
                 objects=(Circle((0.1, 0.07), 0.005, "rigid", "cylinder"),
                          Circle((0.16, 0.06), 0.004, "pressure-release"),
                          Polygon(((0.03, 0.07), (0.045, 0.07), (0.04, 0.06), (0.03, 0.07)), Fluid(3000.0, 2500.0, 0.1),
                                  "rock")),
                 grid=GridSpec(ppw=12.5, order=6, time_order=4, courant=0.3, dtype="float64", interpolation="quintic",
                               averaging="staircase"),
                 tiles=TilesRule(water_ppw=8.0, water_order=8, fine_order=4, band_wavelengths=1.5),
                 output=OutputSpec("runs/a b.h5", snapshot_interval=2e-5))
    back = round_trip(scene)
    assert back.objects[1].name == "object1" and len(back.objects[2].vertices) == 3
    for seabed, water, tiles in [(SeabedSpec(FlatSeabed(0.08), "rigid"), Water(MunkSoundSpeed(0.05, 1490.0, 0.04)),
                                  TilesRule()),
                                 (SeabedSpec(FractalSeabed(0.08, 1.4, 0.002, 0.05, (-0.1, 0.3), seed=7, points=64)),
                                  Water(ChannelSoundSpeed(0.04, gradient=300.0)), None),
                                 (SeabedSpec(FractalSeabed(0.085, 1.5, 0.001, 0.1, (0.0, 0.2))), Water(1480.0), None)]:
        back = round_trip(base(seabed=seabed, water=water, tiles=tiles))
        assert np.array_equal(back.seabed.shape.depth(np.linspace(-0.1, 0.3, 99)),
                              seabed.shape.depth(np.linspace(-0.1, 0.3, 99)))


def test_floats_round_trip_exactly_and_strings_are_escaped():
    awkward = [0.1 + 0.2, 1 / 3, 2.0 ** -40, 1e22 / 7, np.nextafter(0.05, 1.0), -0.0]
    x = np.array([0.0, 0.2 / 3, 0.15 + 1e-16, 0.2])
    z = np.array([0.0, 0.1 / 3, 0.1])
    c = 1500.0 + np.random.default_rng(3).random((3, 4)) / 7
    scene = base(domain=Domain((0.0, 0.2), (-0.0, 0.1)), water=Water(FieldSoundSpeed(x, z, c), 1000.0 + 1 / 3),
                 sources=tuple(PointSource((0.02 + 0.01 * k, 1 / 30), Ricker(4e4 + 1 / 3, amplitude=v), f"s{k}")
                               for k, v in enumerate(awkward)),
                 receivers=(Receiver((0.1 + 0.2 / 3, 0.05), 'rx "quoted" \\ tab\t newline\n é'),),
                 time=TimeSpec(1e-4 / 3))
    back = round_trip(scene)
    assert [s.signal.amplitude for s in back.sources] == awkward
    assert np.array_equal(back.water.sound_speed.c, c) and back.receivers[0].name == scene.receivers[0].name
    assert back.water.sound_speed == scene.water.sound_speed != FieldSoundSpeed(x, z, np.nextafter(c, 2e3))


def test_side_files_are_written_inline(tmp_path):
    np.save(tmp_path / "ping.npy", np.sin(np.arange(40) * 0.4).astype(np.float32))
    t = 1e-5 + np.arange(30) / 5e5
    (tmp_path / "ping.csv").write_text("t,v\n" + "".join(f"{float(a)!r},{float(np.cos(a * 1e5))!r}\n" for a in t))
    (tmp_path / "bed.csv").write_text("x,z\n0.0,0.08\n0.1,0.0875\n0.2,0.0825\n")
    text = scene_text(x=(0.0, 0.2), sources=[(0.05, 0.03, '{ type = "samples", file = "ping.npy", sample_rate = 1e6 }'),
                                             (0.07, 0.03, '{ type = "samples", file = "ping.csv" }')],
                      grid="dx = 1e-3") + '\n[seabed]\nfile = "bed.csv"\n'
    scene = parse_scene(text, base_dir=tmp_path)
    written = scene_toml(scene)
    for name in ("ping.npy", "ping.csv", "bed.csv"):
        (tmp_path / name).unlink()
    back = round_trip(scene)
    doc = tomllib.loads(written)
    assert "file" not in doc["seabed"] and doc["seabed"]["profile"]["source"] == str(tmp_path / "bed.csv")
    assert [len(s["signal"]["values"]) for s in doc["source"]] == [40, 30]
    assert back.sources[1].signal.delay == scene.sources[1].signal.delay == t[0]


def test_the_new_inline_keys_refuse_bad_input():
    key = "source[0].signal"
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.file or source\[0\]\.signal\.values is required"):
        signal_from_table({"type": "samples", "sample_rate": 1e6}, key)
    with pytest.raises(SceneError, match=r"\.file and source\[0\]\.signal\.values cannot both be given"):
        signal_from_table({"type": "samples", "file": "a.npy", "values": [1.0, 2.0]}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.sample_rate is required with"):
        signal_from_table({"type": "samples", "values": [1.0, 2.0]}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.values\[1\] must be a number"):
        signal_from_table({"type": "samples", "values": [1.0, "2"], "sample_rate": 1e6}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.source is only for inline"):
        signal_from_table({"type": "samples", "file": "a.npy", "source": "x"}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.signal is required for a 'scaled' signal"):
        signal_from_table({"type": "scaled", "weight": 2.0}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.signal\.frequency is required"):
        signal_from_table({"type": "scaled", "signal": {"type": "ricker"}}, key)
    with pytest.raises(SceneError, match=r"^source\[0\]\.signal\.weight must be a number"):
        signal_from_table({"type": "scaled", "weight": "2", "signal": {"type": "ricker", "frequency": 1e4}}, key)
    tb = scene_text(grid="dx = 1e-3", sources=[(0.05, 0.03, '{ type = "ricker", frequency = 5e4 }')])
    for water, message in [('{ type = "field", x = [0.0, 0.1], z = [0.0, 0.1] }',
                            r"^water\.sound_speed\.c is required for a sound-speed field"),
                           ('{ type = "field", x = [0.0, 0.1], z = [0.0, 0.1], c = [1500.0, 1500.0] }',
                            r"^water\.sound_speed\.c must be an array of rows"),
                           ('{ type = "field", x = [0.0, 0.1], z = [0.0, 0.1], c = [[1500.0, true], [1.0, 1.0]] }',
                            r"^water\.sound_speed\.c\[0\]\[1\] must be a number"),
                           ('{ type = "field", x = [0.0, 0.1], z = [0.0, 0.1], c = [[1500.0, 1500.0]] }',
                            r"^water\.sound_speed\.c has shape \(1, 2\) but must have shape")]:
        with pytest.raises(SceneError, match=message):
            parse_scene(tb.replace("sound_speed = 1500.0", f"sound_speed = {water}"))
    with pytest.raises(SceneError, match=r"^seabed\.profile\.source must be a string"):
        parse_scene(tb + "\n[seabed]\nprofile = { x = [0.0, 0.1], z = [0.08, 0.09], source = 1 }\n")
    with pytest.raises(SceneError, match=r"^seabed\.fractal\.x_range = \[0\.2, 0\] must be increasing"):
        parse_scene(tb + "\n[seabed]\ndepth = 0.08\nfractal = { dimension = 1.5, rms = 1e-3, outer_scale = 0.1, "
                         "x_range = [0.2, 0.0] }\n")


def test_a_piece_with_no_toml_form_is_refused_naming_it():
    with pytest.raises(SceneError, match=r"^Scene\.water\.sound_speed is a FunctionSoundSpeed \(function c\(x, z\) = "
                                         r"<lambda>\(X, Z\)\), a Python function that a scene file cannot hold: "
                                         r"sample it on a grid as a FieldSoundSpeed") as e:
        scene_toml(base(water=Water(FunctionSoundSpeed(lambda X, Z: 1500.0 + 0 * X))))
    assert e.value.args[0].count(". ") == 0

    @dataclasses.dataclass(frozen=True)
    class Pulse(Signal):
        support = (0.0, 4e-5)

        def _evaluate(self, t):
            return np.exp(-((t - 2e-5) * 1e5) ** 2)

        def _nominal_top(self):
            return 1e5

    with pytest.raises(SceneError, match=r"^Scene\.sources\[1\]\.signal\.signal of 'odd' is a Pulse, which a scene "
                                         r"file cannot hold: scene files take ToneBurst, Ricker, CW, Chirp, Samples "
                                         r"and Scaled signals$"):
        scene_toml(base(sources=(PointSource((0.05, 0.03), Ricker(5e4), "tx"),
                                 PointSource((0.06, 0.03), Scaled(Pulse(), 2.0), "odd"))))

    class Deeper(FlatSeabed):
        pass

    with pytest.raises(SceneError, match=r"^Scene\.seabed\.shape is a Deeper, which a scene file cannot hold"):
        scene_toml(base(seabed=SeabedSpec(Deeper(0.08))))


def test_the_package_exports_it():
    assert warpsonar.scene_toml is scene_toml and "scene_toml" in warpsonar.__all__


def small_python_scene() -> Scene:
    """A scene no file describes: a sampled pulse from a shaded source array over a fluid profile
    seabed, with a rigid cylinder (100 x 100 nodes, 80 steps)."""
    fs = 2e6
    pulse = Samples(np.sin(2 * np.pi * 60e3 * np.arange(40) / fs) * np.hanning(40), fs)
    return Scene(Domain((0.0, 0.1), (0.0, 0.1)), Water(ProfileSoundSpeed((0.0, 0.1), (1500.0, 1490.0))),
                 Boundary(bottom="absorbing", left="absorbing", right="absorbing"),
                 (SourceArray((0.03, 0.04), 3, 2e-3, "vertical", pulse, weights=(0.5, 1.0, 0.5), name="tx"),),
                 (Receiver((0.07, 0.03), "rx"), Receiver((0.05, 0.075), "near-bed")),
                 GridSpec(dx=1e-3), TimeSpec(4e-5), OutputSpec("p.h5"),
                 seabed=SeabedSpec(ProfileSeabed((0.0, 0.1), (0.085, 0.09)), "fluid", Fluid(1700.0, 1900.0, 0.3)),
                 objects=(Circle((0.05, 0.05), 0.006, "rigid", "cylinder"),))


def test_a_scene_built_in_python_reruns_from_its_file_bit_for_bit(tmp_path, caplog, capsys):
    scene = small_python_scene()
    out = tmp_path / "p.h5"
    with caplog.at_level(logging.INFO, logger="warpsonar"):
        run_scene(scene, output=out, progress=False)
    assert any("built in Python: written as TOML" in r.message for r in caplog.records)
    text = str(warpsonar.read_output(out).attrs["scene_toml"])
    assert text == scene_toml(scene)
    r = rerun(out)
    assert r.identical and r.max_difference == 0.0 and np.abs(r.result.receiver_pressure).max() > 0
    capsys.readouterr()
    assert cli.main(["rerun", str(out), "--quiet"]) == 0
    assert "the traces match bit for bit (2 receivers x" in capsys.readouterr().out
    run_scene(scene, output=tmp_path / "q.h5", progress=False, quick=True)     # the file keeps the full scene
    assert str(warpsonar.read_output(tmp_path / "q.h5").attrs["scene_toml"]) == text
    q = rerun(tmp_path / "q.h5")
    assert q.identical and q.result.receiver_pressure.shape[1] < r.result.receiver_pressure.shape[1]


def test_a_parsed_scene_changed_in_python_is_written_as_it_runs(tmp_path, caplog):
    """A scene read from a file, then changed in Python: the file holds the scene that ran, not
    the text it was read from, and reruns bit for bit; an unchanged one keeps its own text."""
    text = scene_toml(small_python_scene())
    read = parse_scene(text, name="read")
    assert read.text == text
    changed = dataclasses.replace(read, time=TimeSpec(2e-5), receivers=read.receivers[:1])
    with caplog.at_level(logging.INFO, logger="warpsonar"):
        run_scene(changed, output=tmp_path / "c.h5", progress=False)
        run_scene(read, output=tmp_path / "r.h5", progress=False)
    assert any("changed in Python after it was read" in r.message for r in caplog.records)
    stored = str(warpsonar.read_output(tmp_path / "c.h5").attrs["scene_toml"])
    assert stored != text and fields(parse_scene(stored)) == fields(changed)
    assert rerun(tmp_path / "c.h5").identical
    assert str(warpsonar.read_output(tmp_path / "r.h5").attrs["scene_toml"]) == text


def test_a_scene_with_no_toml_form_runs_warns_and_its_file_cannot_be_rerun(tmp_path, caplog, capsys):
    scene = dataclasses.replace(small_python_scene(), water=Water(FunctionSoundSpeed(lambda X, Z: 1500.0 + 0 * X)),
                                time=TimeSpec(1e-5))
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        run_scene(scene, output=tmp_path / "f.h5", progress=False)
    assert any("FunctionSoundSpeed" in r.message and "cannot be rerun" in r.message for r in caplog.records)
    assert str(warpsonar.read_output(tmp_path / "f.h5").attrs["scene_toml"]) == ""
    assert cli.main(["rerun", str(tmp_path / "f.h5")]) == 2
    assert "holds no scene text (its scene was built in Python with a piece" in capsys.readouterr().err


def test_a_written_scene_file_loads_like_any_other(tmp_path):
    path = Path(tmp_path / "written.toml")
    path.write_text(scene_toml(small_python_scene()))
    assert fields(load_scene(path)) == fields(small_python_scene())


def test_a_scaled_samples_file_is_among_the_files_a_scene_reads(tmp_path):
    from warpsonar.scene.reader import referenced_files

    np.save(tmp_path / "p.npy", np.hanning(20))
    scaled = ('{ type = "scaled", weight = 2.0, delay = 1e-6, signal = { type = "samples", file = "p.npy", '
              'sample_rate = 1e6 } }')
    text = scene_text(grid="dx = 1e-3", sources=[(0.05, 0.03, scaled)])
    assert referenced_files(text) == ("p.npy",)
    signal = parse_scene(text, base_dir=tmp_path).sources[0].signal
    assert signal == Scaled(Samples.from_file(tmp_path / "p.npy", 1e6), 2.0, 1e-6)
