"""Reproducible from the file alone: an output file holds the scene's text (written as TOML for a
scene without one), the files it reads (a seabed CSV, a samples signal), its tile layout and --quick;
``warpsonar rerun`` runs it again from the file with those files gone, and says whether the traces
match."""

import h5py
import numpy as np
import pytest

from conftest import scene_text
from warpsonar import cli
from warpsonar.runner import rerun, run_scene
from warpsonar.scene import parse_scene


@pytest.fixture
def scene_dir(tmp_path):
    t = np.arange(40) / 1e6
    np.save(tmp_path / "ping.npy", np.sin(2 * np.pi * 75e3 * t) * np.hanning(40))
    (tmp_path / "bed.csv").write_text("x,z\n0.0,0.085\n0.05,0.09\n0.1,0.083\n")
    text = scene_text(sources=[(0.03, 0.05, '{ type = "samples", file = "ping.npy", sample_rate = 1e6 }')],
                      receivers=((0.06, 0.04), (0.05, 0.07)), grid="dx = 1e-3", duration=4e-5)
    (tmp_path / "scene.toml").write_text(text + '\n[seabed]\nfile = "bed.csv"\n')
    return tmp_path


def test_a_run_reruns_from_its_file_alone(scene_dir, capsys):
    out = scene_dir / "out.h5"
    assert cli.main(["run", str(scene_dir / "scene.toml"), "-o", str(out), "--quiet"]) == 0
    with h5py.File(out, "r") as f:
        names = sorted(str(ds.attrs["name"]) for ds in f["scene_files"].values())
        assert names == ["bed.csv", "ping.npy"] and f.attrs["scene_path"] == str((scene_dir / "scene.toml").resolve())
    for name in ("ping.npy", "bed.csv", "scene.toml"):
        (scene_dir / name).unlink()
    capsys.readouterr()
    assert cli.main(["rerun", str(out), "--quiet"]) == 0
    assert "the traces match bit for bit (2 receivers x" in capsys.readouterr().out


def test_quick_and_an_automatic_layout_rerun_as_they_ran(scene_dir, capsys):
    out = scene_dir / "q.h5"
    text = scene_text(sources=[(0.03, 0.05, '{ type = "ricker", frequency = 40e3 }')], receivers=((0.06, 0.04),),
                      grid="dx = 5e-4", duration=4e-5)
    (scene_dir / "fluid.toml").write_text(text + '\n[seabed]\nkind = "fluid"\nfile = "bed.csv"\n'
                                          'sound_speed = 1700.0\ndensity = 1900.0\n')
    assert cli.main(["run", str(scene_dir / "fluid.toml"), "-o", str(out), "--quick", "--tiles", "auto",
                     "--quiet"]) == 0
    with h5py.File(out, "r") as f:             # what the automatic layout ran: here one tile (docs/tiles.md)
        ran, text = int(f.attrs["tiles"]), str(f.attrs["tile_layout"])
    assert ran == 1 and "so the uniform tile runs" in text
    r = rerun(out)
    assert r.identical and r.max_difference == 0.0 and len(r.result.tiles) == ran


def test_a_changed_trace_is_reported_and_an_interrupted_file_compares_what_it_computed(scene_dir, capsys):
    scene = parse_scene((scene_dir / "scene.toml").read_text(), base_dir=scene_dir)
    out = scene_dir / "i.h5"

    def stop(sim, n):
        if n >= 150:                                 # the pulse has reached both receivers
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, output=out, progress=False, callback=stop, check_interval=10)
    assert rerun(out).identical
    with h5py.File(out, "r+") as f:
        p = f["receivers/pressure"]
        assert np.abs(p[0]).max() > 0 and f.attrs["status"] == "interrupted"
        p[0, -1] = p[0, -1] + 1e-3 * np.abs(p[0]).max()
    capsys.readouterr()
    assert cli.main(["rerun", str(out), "--quiet"]) == 1
    assert "the traces differ, by up to" in capsys.readouterr().out


def test_a_scene_without_text_reruns_from_the_toml_written_for_it_and_a_file_without_any_is_refused(tmp_path, capsys):
    import dataclasses

    scene = parse_scene(scene_text(sources=[(0.03, 0.05, '{ type = "ricker", frequency = 75e3 }')], grid="dx = 2e-3",
                                   duration=2e-5))
    run_scene(dataclasses.replace(scene, text=""), output=tmp_path / "p.h5", progress=False)
    assert cli.main(["rerun", str(tmp_path / "p.h5"), "--quiet"]) == 0
    assert "the traces match bit for bit" in capsys.readouterr().out
    with h5py.File(tmp_path / "p.h5", "r+") as f:
        f.attrs["scene_toml"] = ""
    assert cli.main(["rerun", str(tmp_path / "p.h5")]) == 2
    assert "holds no scene text (its scene was built in Python with a piece" in capsys.readouterr().err
