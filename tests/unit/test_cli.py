"""The command line end to end: run, info, plot; bad input is one sentence and exit code 2."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import ROOT, scene_text

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 4 }'


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "warpsonar.cli", *args], cwd=cwd, capture_output=True,
                          text=True, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    r = cli("run", "--quick", "-o", "ref.h5", cwd=d)
    return d, r


def test_run_builtin_scene_writes_a_complete_file(reference_run):
    d, r = reference_run
    assert r.returncode == 0, r.stderr
    assert "Mcells/s" in r.stdout
    with h5py.File(d / "ref.h5") as f:
        p = f["receivers/pressure"]
        assert p.shape == (2, f["receivers/time"].size)
        assert f["sources/signal"].shape == (1, p.shape[1])
        assert f["receivers/position"].shape == (2, 2)
        assert f.attrs["status"] == "complete" and bool(f.attrs["complete"])
        assert f.attrs["cell_updates"] == f.attrs["cells"] * f.attrs["steps"]
        assert "[[source]]" in f.attrs["scene_toml"]
        assert f["snapshots/pressure"].ndim == 3
        assert f["receivers/pressure"].attrs["units"] == "Pa"
        assert np.abs(p[...]).max() > 0
    assert not list(d.glob(".*tmp*")), "temporary file left behind"


def test_info_and_plot(reference_run):
    d, _ = reference_run
    r = cli("info", "ref.h5", cwd=d)
    assert r.returncode == 0, r.stderr
    assert "midway" in r.stdout and "complete" in r.stdout
    r = cli("plot", "ref.h5", "-o", "ref.png", cwd=d)
    assert r.returncode == 0, r.stderr
    assert (d / "ref.png").stat().st_size > 10_000


@pytest.mark.parametrize("text, needle", [
    (scene_text(sources=[(0.05, 0.05, TONE)]).replace("[grid]", "[grid]\npwp = 3"), "grid.pwp"),
    (scene_text(sources=[(0.05, 0.05, TONE)], receivers=[(0.5, 0.05)]), "outside the domain"),
    (scene_text(sources=[(0.05, 0.05, TONE)], duration=-1.0), "time.duration"),
    (scene_text(sources=[(0.05, 0.05, TONE)], c=0.0), "sound_speed"),
])
def test_bad_scene_is_one_sentence_and_exit_code_2(tmp_path, text, needle):
    (tmp_path / "bad.toml").write_text(text)
    r = cli("run", "bad.toml", cwd=tmp_path)
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr
    assert len([line for line in r.stderr.splitlines() if line.startswith("warpsonar: error")]) == 1
    assert not (tmp_path / "out.h5").exists()


def test_missing_files_and_bad_device_are_bad_input(tmp_path):
    r = cli("run", "nope.toml", cwd=tmp_path)
    assert r.returncode == 2 and "nope.toml" in r.stderr and "Traceback" not in r.stderr
    r = cli("info", "nope.h5", cwd=tmp_path)
    assert r.returncode == 2 and "nope.h5" in r.stderr
    (tmp_path / "s.toml").write_text(scene_text(sources=[(0.05, 0.05, TONE)]))
    r = cli("run", "s.toml", "--device", "cuda:7", cwd=tmp_path)
    assert r.returncode == 2 and "cuda:7" in r.stderr and "Traceback" not in r.stderr


def test_usage_errors_exit_2():
    r = cli("frobnicate", cwd=ROOT)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = cli("--version", cwd=ROOT)
    assert r.returncode == 0 and "warpsonar" in r.stdout


def test_plan_prints_the_plan_without_running(tmp_path):
    r = cli("plan", "--no-calibrate", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "kernels compiled" in r.stdout and "left out" in r.stdout and "MiB" in r.stdout
    assert not list(tmp_path.iterdir())                      # nothing written


def test_a_run_prints_nothing_but_its_result():
    """The library logs, it never prints: Warp's start-up messages (including the native
    library's note that there is no CUDA driver) go to the log, not to the terminal."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        r = cli("run", "--quick", "--quiet", "-o", "q.h5", cwd=d)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert len(r.stdout.splitlines()) == 1 and "Mcells/s" in r.stdout


def test_stability_command_reports_a_table_and_catches_the_unstable_case(tmp_path):
    r = cli("stability", "--quick", "--case", "courant-0.99-order-4", "--case", "unstable-courant-1.05",
            "--json", str(tmp_path / "s.json"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "| courant-0.99-order-4 |" in r.stdout and "fail (expected)" in r.stdout
    assert (tmp_path / "s.json").is_file()
    bad = cli("stability", "--case", "no-such-case", cwd=tmp_path)
    assert bad.returncode == 2 and "is not a stability case" in bad.stderr and "Traceback" not in bad.stderr


def test_run_on_tiles(tmp_path):
    scene = scene_text(x=(0.0, 0.048), z=(0.0, 0.096), top="pressure-release", bottom="absorbing",
                       left="absorbing", right="absorbing", sources=[(0.024, 0.02, TONE)],
                       receivers=[(0.03, 0.03), (0.02, 0.08)], grid="dx = 1e-3", duration=3e-5)
    (tmp_path / "s.toml").write_text(scene)
    (tmp_path / "t.toml").write_text("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.06]\ndx = 3e-3\norder = 4\n"
                                     "[[tile]]\nx = [0.0, 0.048]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n")
    r = cli("run", "s.toml", "--tiles", "t.toml", "-o", "t.h5", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "t.h5") as f:
        assert f.attrs["tiles"] == 2 and "[[tile]]" in f.attrs["tile_layout"]
        assert np.abs(f["receivers/pressure"][...]).max() > 0
    (tmp_path / "rigid.toml").write_text(scene.replace('left = "absorbing"', 'left = "rigid"'))
    rigid = cli("run", "rigid.toml", "--tiles", "t.toml", "-o", "x.h5", "--quiet", cwd=tmp_path)
    assert rigid.returncode == 0, rigid.stderr         # a rigid side beside a blended edge
    quick = cli("run", "s.toml", "--tiles", "t.toml", "--quick", "-o", "q.h5", cwd=tmp_path)
    assert quick.returncode == 2 and "--quick halves the scene's [grid] resolution" in quick.stderr
    assert "Traceback" not in quick.stderr and not (tmp_path / "q.h5").exists()


def test_a_scene_with_a_tiles_rule_runs_on_its_automatic_layout(tmp_path):
    """[tiles] in the scene: run and plan take the automatic layout by that rule (water at 6 points
    per wavelength here: a 3 mm order-8 water tile over a 1 mm band, deep enough for the tiles
    to pay), --tiles FILE overrides it, and a bad key is one sentence naming it."""
    scene = scene_text(x=(0.0, 0.048), z=(0.0, 0.3), top="pressure-release", bottom="absorbing",
                       left="absorbing", right="absorbing", sources=[(0.024, 0.02, TONE)],
                       receivers=[(0.03, 0.03), (0.02, 0.07)], grid="dx = 1e-3", duration=2e-5)
    scene += "\n[seabed]\ndepth = 0.284\nsound_speed = 1700.0\ndensity = 1900.0\n"
    (tmp_path / "s.toml").write_text(scene + "\n[tiles]\nwater_ppw = 6\nband = 0.008\n")
    r = cli("run", "s.toml", "-o", "auto.h5", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "auto.h5") as f:
        assert f.attrs["tiles"] == 2 and "water ppw 6 order 8" in f.attrs["tile_layout"]
        assert np.abs(f["receivers/pressure"][...]).max() > 0
    plan = cli("plan", "s.toml", "--no-calibrate", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    assert "water" in plan.stdout and "band" in plan.stdout and "interface:" in plan.stdout
    (tmp_path / "t.toml").write_text("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.24]\ndx = 3e-3\norder = 4\n"
                                     "[[tile]]\nx = [0.0, 0.048]\nz = [0.24, 0.3]\ndx = 1e-3\norder = 4\n")
    r = cli("run", "s.toml", "--tiles", "t.toml", "-o", "file.h5", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "file.h5") as f:
        assert "automatic layout" not in f.attrs["tile_layout"] and "dx = 3e-3" in f.attrs["tile_layout"]
    (tmp_path / "bad.toml").write_text(scene + "\n[tiles]\nwater_ppm = 6\n")
    bad = cli("run", "bad.toml", "-o", "bad.h5", cwd=tmp_path)
    assert bad.returncode == 2 and "unknown key 'tiles.water_ppm' (did you mean 'tiles.water_ppw'?)" in bad.stderr
    assert "Traceback" not in bad.stderr and not (tmp_path / "bad.h5").exists()


def test_tiles_auto_says_which_it_runs_and_plan_shows_the_comparison(tmp_path):
    """--tiles auto prints one sentence on which it runs and why (here the uniform tile: the band
    is most of this short column), runs that, and plan --tiles auto shows both predictions."""
    scene = scene_text(x=(0.0, 0.048), z=(0.0, 0.096), top="pressure-release", bottom="absorbing",
                       left="absorbing", right="absorbing", sources=[(0.024, 0.02, TONE)],
                       receivers=[(0.03, 0.03), (0.02, 0.07)], grid="dx = 1e-3", duration=2e-5)
    (tmp_path / "s.toml").write_text(scene + "\n[seabed]\ndepth = 0.08\nsound_speed = 1700.0\ndensity = 1900.0\n")
    r = cli("run", "s.toml", "--tiles", "auto", "-o", "a.h5", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    first, last = r.stdout.splitlines()[0], r.stdout.splitlines()[-1]
    assert first.startswith("automatic layout: the cheapest uniform tile of the same predicted phase error")
    assert first.endswith("so the uniform tile runs and the tiles are left out") and "a.h5: " in last
    with h5py.File(tmp_path / "a.h5") as f:
        assert f.attrs["tiles"] == 1 and f.attrs["tile_layout"].startswith(f"# {first}\n[[tile]]")
    quiet = cli("run", "s.toml", "--tiles", "auto", "-o", "q.h5", "--quiet", cwd=tmp_path)
    assert quiet.returncode == 0 and "automatic layout" not in quiet.stdout
    plan = cli("plan", "s.toml", "--tiles", "auto", "--no-calibrate", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    lines = plan.stdout.splitlines()
    assert first in lines and lines[0].startswith("tile 0 (uniform)") and "interfaces: none (one tile)" in lines
    tiles = next(x for x in lines if x.startswith("  the tiles: 2 arrays"))
    uniform = next(x for x in lines if x.startswith("  the uniform tile (runs): "))
    assert "cell updates; predicted phase error" in tiles and "estimated run time" not in uniform


def test_time_order_4_through_run_and_plan_and_a_bad_time_order(tmp_path):
    """[grid] time_order = 4: run writes a complete file, plan names the correction and the
    tile's time order; a layout's tile of another time order; time_order = 3 is one sentence."""
    scene = scene_text(x=(0.0, 0.048), z=(0.0, 0.096), top="pressure-release", bottom="absorbing",
                       left="absorbing", right="absorbing", sources=[(0.024, 0.02, TONE)],
                       receivers=[(0.03, 0.03), (0.02, 0.07)], grid="dx = 1e-3", courant=0.8, duration=2e-5)
    scene = scene.replace("[grid]", "[grid]\ntime_order = 4")
    (tmp_path / "s.toml").write_text(scene)
    r = cli("run", "s.toml", "-o", "t4.h5", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "t4.h5") as f:
        assert f.attrs["status"] == "complete" and np.abs(f["receivers/pressure"][...]).max() > 0
    plan = cli("plan", "s.toml", "--no-calibrate", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    assert "time order 4" in plan.stdout and "time correction" in plan.stdout
    (tmp_path / "t.toml").write_text("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.06]\ndx = 3e-3\norder = 8\n"
                                     "[[tile]]\nx = [0.0, 0.048]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n"
                                     "time_order = 2\n")
    plan = cli("plan", "s.toml", "--tiles", "t.toml", "--no-calibrate", "--exact", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    assert "tile 'tile0': time correction" in plan.stdout and "tile 'tile1': time correction" not in plan.stdout
    (tmp_path / "bad.toml").write_text(scene.replace("time_order = 4", "time_order = 3"))
    bad = cli("run", "bad.toml", "-o", "bad.h5", cwd=tmp_path)
    assert bad.returncode == 2 and "grid.time_order = 3 is not a valid time order: choose one of 2, 4" in bad.stderr
    assert "Traceback" not in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "bad.h5").exists()
