"""How sidescan lines are built (no simulation): per-line fractal seeds, per-line objects, line
positions, a platform track per line, and bad descriptions refused before any work."""

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.sonar.pings import Track
from warpsonar.scene import parse_scene
from warpsonar.scene.seabed import FractalSeabed
from warpsonar.sonar.sidescan import SidescanSpec, line_scenes, sidescan

SCENE = """
[domain]
x = [0.0, 0.4]
z = [0.0, 0.22]

[boundary]
top = "absorbing"
left = "absorbing"
right = "absorbing"

[seabed]
kind = "pressure-release"
depth = 0.2
{fractal}

[[object]]
name = "cyl"
shape = "circle"
centre = [0.26, 0.14]
radius = 0.02
material = "rigid"

[[object]]
name = "rock"
shape = "polygon"
vertices = [[0.32, 0.17], [0.35, 0.17], [0.35, 0.15]]
material = "pressure-release"

[[source]]
name = "tx"
position = [0.05, 0.05]
signal = {{ type = "ricker", frequency = 40e3 }}

[[receiver]]
name = "rx"
position = [0.05, 0.06]

[grid]
ppw = 8

[time]
duration = 4.5e-4
"""


def scene(fractal=""):
    return parse_scene(SCENE.format(fractal=fractal))


FRACTAL = "fractal = { dimension = 1.5, rms = 0.004, outer_scale = 0.2, seed = 7, points = 512 }"


def test_fractal_seabed_gets_seed_plus_k_per_line_reproducibly():
    sc = scene(FRACTAL)
    lines = line_scenes(sc, SidescanSpec(lines=4))
    seeds = [ln.seabed.shape.seed for ln in lines]
    assert seeds == [7, 8, 9, 10]
    x = np.linspace(0, 0.4, 101)
    depths = [ln.seabed.shape.depth(x) for ln in lines]
    assert not np.array_equal(depths[0], depths[1])
    np.testing.assert_array_equal(depths[2], FractalSeabed(0.2, 1.5, 0.004, 0.2, (0.0, 0.4), seed=9,
                                                           points=512).depth(x))
    again = line_scenes(scene(FRACTAL), SidescanSpec(lines=4))
    np.testing.assert_array_equal(again[3].seabed.shape.depth(x), depths[3])
    fixed = line_scenes(sc, SidescanSpec(lines=3, vary_seabed=False))
    assert [ln.seabed.shape.seed for ln in fixed] == [7, 7, 7]


def test_objects_with_an_extent_are_only_in_their_lines():
    spec = SidescanSpec(lines=8, line_spacing=0.01, object_extent={"cyl": (0.02, 0.045)})
    np.testing.assert_allclose(spec.positions, 0.01 * np.arange(8))
    lines = line_scenes(scene(), spec)
    with_cyl = [k for k, ln in enumerate(lines) if "cyl" in [o.name for o in ln.objects]]
    assert with_cyl == [2, 3, 4]
    assert all("rock" in [o.name for o in ln.objects] for ln in lines)       # no extent: every line
    assert all(ln.output.snapshot_interval is None for ln in lines)
    assert all(ln.seabed == lines[0].seabed for ln in lines)                   # flat: the same seabed


def test_a_track_moves_the_platform_per_line():
    lines = line_scenes(scene(), SidescanSpec(lines=3, track=Track(pings=3, step=(0.0, 0.01))))
    assert [ln.sources[0].position[1] for ln in lines] == pytest.approx([0.05, 0.06, 0.07])
    assert [ln.receivers[0].position[1] for ln in lines] == pytest.approx([0.06, 0.07, 0.08])


@pytest.mark.parametrize("kwargs, needle", [
    (dict(lines=0), "SidescanSpec.lines = 0 must be at least 1"),
    (dict(lines=2, line_spacing=0.0), "SidescanSpec.line_spacing = 0 m must be positive"),
    (dict(lines=2, object_extent={"cyl": (0.05, 0.01)}), "must have y0 <= y1"),
    (dict(lines=2, object_extent={"cyl": 0.05}), "must be two numbers (y0, y1)"),
    (dict(lines=2, matched_filter="yes"), "SidescanSpec.matched_filter must be true or false"),
    (dict(lines=2, track=Track(pings=3, step=(0.01, 0.0))), "has 3 pings but there are 2 lines"),
])
def test_bad_sidescan_descriptions_are_refused(kwargs, needle):
    with pytest.raises(SceneError) as info:
        SidescanSpec(**kwargs)
    assert needle in str(info.value)


def test_bad_names_and_lines_are_refused_before_anything_runs(tmp_path):
    sc = scene()
    with pytest.raises(SceneError, match="names object 'cil'.*did you mean 'cyl'"):
        line_scenes(sc, SidescanSpec(lines=2, object_extent={"cil": (0.0, 0.01)}))
    with pytest.raises(SceneError, match="receiver 'tx' is not in the scene"):
        sidescan(sc, lines=2, receiver="tx", output=tmp_path / "s.h5", scheduler="serial")
    with pytest.raises(SceneError, match=r"ping 1 of 2 puts source .tx. at \(0.05, -0.15\) m, outside the domain"):
        line_scenes(sc, SidescanSpec(lines=2, track=Track(pings=2, step=(0.0, -0.2))))
    with pytest.raises(SceneError, match="only for the LocalCluster"):
        sidescan(sc, lines=2, scheduler="serial", workers=2, output=tmp_path / "s.h5")
    assert not list(tmp_path.iterdir())


def fake_line(fail=()):
    """A stand-in for one line's run: a synthetic trace per line (no simulation), "blew-up" for
    the lines whose receiver depth is in ``fail``."""
    def run(scene, device, threads, dt, density=False):
        n = 200
        t = np.arange(n) * dt
        z = scene.receivers[0].position[1]
        status = "blew-up" if round(z, 6) in fail else "complete"
        trace = np.sin(2e5 * t) * np.exp(-((t - 50 * dt) / (10 * dt)) ** 2) * (1 + z)
        message = "" if status == "complete" else "the field blew up"
        return dict(time=t, receiver_pressure=trace[None, :],
                    receiver_positions=np.array([scene.receivers[0].position]), receiver_names=("rx",),
                    source_signal=np.exp(-((t - 10 * dt) / (3 * dt)) ** 2)[None, :],
                    source_positions=np.array([scene.sources[0].position]), source_names=("tx",),
                    attrs=dict(status=status, complete=status == "complete", message=message, dt=dt, steps=n - 1,
                               steps_done=n - 1, threads=1, wall_seconds=0.0))
    return run


def test_a_failed_line_is_reported_kept_out_and_run_again(tmp_path, monkeypatch):
    import warpsonar.sonar.sidescan as ss

    sc = scene()
    track = Track(pings=3, step=(0.0, 0.01))                       # receiver depths 0.06, 0.07, 0.08
    out = tmp_path / "s.h5"
    monkeypatch.setattr(ss, "_run_line", fake_line(fail=(0.07,)))
    with pytest.raises(ss.SidescanFailed, match=r"line 1 \(y = 0.01 m\): the field blew up") as info:
        sidescan(sc, lines=3, track=track, output=out, scheduler="serial")
    r = info.value.result
    assert r.status == "failed" and r.line_complete.tolist() == [True, False, True]
    assert np.isnan(r.intensity[1]).all() and np.isfinite(r.intensity[[0, 2]]).all()
    f = ss.read_sidescan(out)
    assert f.attrs["status"] == "failed" and f.attrs["lines_complete"] == 2
    assert (tmp_path / ".s.h5.lines" / "line-1.h5").is_file()    # kept, marked incomplete
    monkeypatch.setattr(ss, "_run_line", fake_line())
    again = sidescan(sc, lines=3, track=track, output=out, scheduler="serial")
    assert again.complete and again.lines_run == (1,)
    assert not (tmp_path / ".s.h5.lines").exists()
    # more lines later: only the new ones run, from the finished file
    more = sidescan(sc, lines=4, track=Track(pings=4, step=(0.0, 0.01)), output=out, scheduler="serial")
    assert more.lines_run == (3,)
    np.testing.assert_array_equal(more.intensity[:3], again.intensity)


def test_the_default_runs_without_dask(tmp_path, monkeypatch, caplog):
    """The base install has no dask.distributed: the default scheduler runs the lines here, one
    after the other, and says how to use every core; an address still needs Dask."""
    import warpsonar.sonar.sidescan as ss

    monkeypatch.setattr(ss, "dask_available", lambda: False)
    monkeypatch.setattr(ss, "_run_line", fake_line())
    with caplog.at_level("WARNING", logger="warpsonar"):
        r = sidescan(scene(), lines=2, output=tmp_path / "s.h5")
    assert r.complete and r.line_complete.all()
    assert any("run one after the other" in rec.message for rec in caplog.records)
    assert ss.read_sidescan(tmp_path / "s.h5").attrs["scheduler"] == "serial"
