"""Nothing lost: the output path is checked before any work, a file that is not a warpsonar output
is never replaced, a complete result is kept unless asked, a run that did not complete goes
beside it, a replaced file keeps its link and its mode, and a result that cannot be written
where asked is saved elsewhere."""

import os
import stat

import h5py
import numpy as np
import pytest

from conftest import scene_text
from warpsonar import cli
from warpsonar.destination import ROOM_MARGIN, Destination, check_destination, check_room
from warpsonar.errors import SceneError
from warpsonar.runner import RunFailed, run_scene
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 3 }'


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5))
    return path


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if a time loop starts."""
    def run(self, *a, **k):
        raise AssertionError("the time loop ran before the destination was refused")
    monkeypatch.setattr(Simulation, "run", run)


def refused(capsys, argv, *words):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


@pytest.mark.parametrize("name", [".", "sub/", "DIR"])
def test_a_folder_is_refused_before_the_run(tmp_path, scene_file, capsys, no_work, name, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "DIR").mkdir()
    refused(capsys, ["run", str(scene_file), "-o", name], f"'{name}' names a folder", "give a file name")
    assert not (tmp_path / "sub").exists() or (tmp_path / "sub").is_dir()


def test_a_folder_that_cannot_be_written_is_refused_before_the_run(scene_file, capsys, no_work):
    refused(capsys, ["run", str(scene_file), "-o", "/proc/warpsonar-test/out.h5"], "cannot be written")
    refused(capsys, ["run", str(scene_file), "-o", "/proc/out.h5"], "'/proc' cannot be written")


def test_a_file_that_is_not_a_warpsonar_output_is_never_replaced(tmp_path, scene_file, capsys, no_work):
    before = scene_file.read_text()
    refused(capsys, ["run", str(scene_file), "-o", str(scene_file)], "not a warpsonar output", "not replaced")
    readme = tmp_path / "README.h5"
    readme.write_text("notes")
    refused(capsys, ["run", str(scene_file), "-o", str(readme), "--overwrite"], "not a warpsonar output")
    assert scene_file.read_text() == before and readme.read_text() == "notes"


def test_a_complete_result_is_kept_unless_asked(tmp_path, scene_file, capsys):
    out = tmp_path / "out.h5"
    assert cli.main(["run", str(scene_file), "-o", str(out), "--quiet"]) == 0
    created = h5py.File(out, "r").attrs["created"]
    refused(capsys, ["run", str(scene_file), "-o", str(out)], "holds a complete warpsonar result", "--overwrite")
    with h5py.File(out, "r") as f:
        assert f.attrs["created"] == created and f.attrs["complete"]
    assert cli.main(["run", str(scene_file), "-o", str(out), "--overwrite", "--quiet"]) == 0


def test_an_interrupted_rerun_goes_beside_a_complete_result(tmp_path):
    scene = parse_scene(scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5))
    out = tmp_path / "out.h5"
    run_scene(scene, output=out, progress=False)

    def interrupt(sim, n):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt, match="out.interrupted.h5"):
        run_scene(scene, output=out, progress=False, overwrite=True, callback=interrupt, check_interval=5)
    with h5py.File(out, "r") as f:
        assert f.attrs["complete"]
    with h5py.File(tmp_path / "out.interrupted.h5", "r") as f:
        assert f.attrs["status"] == "interrupted" and f["receivers/pressure"].shape[1] == 5
    # an incomplete result is replaced by the next run
    run_scene(scene, output=tmp_path / "out.interrupted.h5", progress=False)
    with h5py.File(tmp_path / "out.interrupted.h5", "r") as f:
        assert f.attrs["complete"]


def test_a_replaced_result_keeps_its_link_and_mode(tmp_path):
    scene = parse_scene(scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5))
    target = tmp_path / "data" / "result.h5"
    target.parent.mkdir()
    run_scene(scene, output=target, progress=False)
    os.chmod(target, 0o640)
    link = tmp_path / "latest.h5"
    link.symlink_to(target)
    run_scene(scene, output=link, progress=False, overwrite=True)
    assert link.is_symlink() and link.resolve() == target
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in target.parent.iterdir()) == ["result.h5"]


def test_too_little_room_is_refused_with_the_figures(tmp_path):
    dest = check_destination(tmp_path / "big.h5")
    assert isinstance(dest, Destination) and dest.existing == ""
    free = os.statvfs(tmp_path).f_bavail * os.statvfs(tmp_path).f_frsize
    with pytest.raises(SceneError, match=r"needs up to .* MiB and its folder has .* MiB free"):
        check_room(dest, free)
    check_room(dest, max(0, free // 2 - ROOM_MARGIN))


@pytest.mark.parametrize("keep", [True, False])
def test_a_result_that_cannot_be_written_is_saved_elsewhere(tmp_path, monkeypatch, keep):
    """The folder vanishes (a removed mount) under the run, the file being written in it
    included: the result is saved in the working folder and RunFailed says where, whether the
    records were also kept in memory or held in the file alone."""
    import shutil

    from warpsonar import runner

    scene = parse_scene(scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    gone = tmp_path / "mount"
    gone.mkdir()
    reference = run_scene(scene, output=False, progress=False)
    real = runner.Simulation.run_into

    def run_then_unmount(self, *a, **k):
        out = real(self, *a, **k)
        shutil.rmtree(gone)
        (tmp_path / "mount").write_text("not a folder any more")
        return out

    monkeypatch.setattr(runner.Simulation, "run_into", run_then_unmount)
    with pytest.raises(RunFailed, match="the result was saved to") as info:
        run_scene(scene, output=gone / "out.h5", progress=False, keep=keep)
    saved = info.value.path
    assert saved is not None and saved.parent == work.resolve() and saved.name.startswith("out.recovered-")
    with h5py.File(saved, "r") as f:
        assert f.attrs["complete"] and np.array_equal(f["receivers/pressure"][...], reference.receiver_pressure)
    assert info.value.result.summary.complete


def test_plot_sidescan_and_study_check_their_files_before_work(tmp_path, scene_file, capsys):
    out = tmp_path / "r.h5"
    assert cli.main(["run", str(scene_file), "-o", str(out), "--quiet"]) == 0
    refused(capsys, ["plot", str(out), "-o", str(tmp_path / "x.toml")], "plot -o", "must end in .png")
    refused(capsys, ["sidescan", str(scene_file), "--lines", "2", "-o", str(scene_file), "--scheduler", "serial"],
            "not a warpsonar output")
    refused(capsys, ["study", str(scene_file), "--csv", str(tmp_path / "t.txt")], "--csv", "must end in .csv")
    refused(capsys, ["study", str(scene_file), "-o", str(tmp_path)], "names a folder")
    pytest.importorskip("matplotlib")
    nested = tmp_path / "missing" / "dir" / "r.png"
    assert cli.main(["plot", str(out), "-o", str(nested)]) == 0 and nested.is_file()
