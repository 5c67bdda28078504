"""A run's size is known before anything is allocated: too many steps, or more host memory than
the machine has, is refused with the figures and what to change (plan and run alike, in
milliseconds); a snapshot interval below Δt is warned of; the estimate bounds what a run
allocates."""

import time

import pytest

from conftest import scene_text
from warpsonar import cli
from warpsonar.coupling.discretisation import discretise
from warpsonar.coupling.layout import parse_layout
from warpsonar.coupling.resources import HOST_FRACTION, check_resources, estimate_resources
from warpsonar.errors import SceneError
from warpsonar.grid.tiles import single_tile
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 3 }'


def text(**kw):
    kw.setdefault("sources", [(0.03, 0.05, TONE)])
    kw.setdefault("grid", "dx = 2e-3")
    kw.setdefault("duration", 2e-5)
    return scene_text(**kw)


@pytest.mark.parametrize("change, words", [
    (dict(grid="dx = 1e-7"), ("GiB of host memory", "available", "coarsen the grid")),
    (dict(duration=1e308), ("time.duration = 1e+308 s", "steps", "shorten the duration")),
    (dict(duration=1e3), ("time.duration = 1000 s", "more than the")),
], ids=["dx", "duration-overflow", "duration-long"])
@pytest.mark.parametrize("command", ["plan", "run"])
def test_a_run_that_cannot_fit_is_refused_before_it_allocates(tmp_path, capsys, change, words, command):
    path = tmp_path / "big.toml"
    path.write_text(text(**change))
    t0 = time.perf_counter()
    argv = [command, str(path)] + (["--no-calibrate"] if command == "plan" else ["-o", str(tmp_path / "b.h5")])
    assert cli.main(argv) == 2
    assert time.perf_counter() - t0 < 5                 # nothing of the grid was built
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    for w in words:
        assert w in err, err


def test_the_host_check_refuses_and_warns_against_what_is_available(caplog):
    scene = parse_scene(text())
    est = estimate_resources(scene, (single_tile(scene),), 0.5, density=False)
    with pytest.raises(SceneError, match=r"the host has .* GiB available"):
        check_resources(est, scene, available=int(est.host_bytes / HOST_FRACTION) - 1)
    with caplog.at_level("WARNING", logger="warpsonar"):
        check_resources(est, scene, available=int(1.5 * est.host_bytes))
    assert any("more than half" in r.message for r in caplog.records)
    check_resources(est, scene, available=10 * est.host_bytes)


def test_a_snapshot_interval_below_the_step_is_warned_of(caplog):
    scene = parse_scene(text(snapshot=1e-12))
    with caplog.at_level("WARNING", logger="warpsonar"):
        d = discretise(scene)
    assert any("a snapshot every step" in r.message for r in caplog.records)
    assert d.resources.snapshots >= d.steps


LAYOUT = parse_layout("[[tile]]\nname = 'water'\nx = [0.0, 0.1]\nz = [0.0, 0.06]\ndx = 2e-3\norder = 8\n"
                      "[[tile]]\nname = 'band'\nx = [0.0, 0.1]\nz = [0.06, 0.1]\ndx = 1e-3\norder = 4\n")
SAND = "\n[seabed]\ndepth = 0.08\nkind = \"fluid\"\nsound_speed = 1700.0\ndensity = 1900.0\nattenuation = 0.5\n"


@pytest.mark.parametrize("extra, layout, time_order", [("", None, 2), (SAND, None, 2), (SAND, None, 4),
                                                       (SAND, LAYOUT, 2), ("", LAYOUT, 4)],
                         ids=["constant", "lossy", "lossy-t4", "tiled-lossy", "tiled-t4"])
def test_the_estimate_bounds_the_runs_own_size(extra, layout, time_order, tmp_path):
    from warpsonar.output import write_result

    t = text(bottom="absorbing", snapshot=5e-6, receivers=((0.05, 0.02),)) + extra
    scene = parse_scene(t.replace("[grid]", f"[grid]\ntime_order = {time_order}"))
    sim = Simulation(scene, layout)
    try:
        est = sim.discretisation.resources
        assert est.device_bytes >= sim.device_bytes()
        assert est.steps <= sim.steps * 1.1 and est.steps >= sim.steps * 0.9
        written = write_result(sim.run(progress=False), tmp_path / "r.h5")
        assert est.file_bytes >= written.stat().st_size
    finally:
        sim.close()


def test_plan_states_the_host_memory_and_the_file(capsys):
    assert cli.main(["plan", "--no-calibrate"]) == 0
    out = capsys.readouterr().out
    assert "host memory at the run's peak at most" in out and "the file up to" in out
