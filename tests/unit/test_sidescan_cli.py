"""``warpsonar sidescan`` end to end (two quick lines, serial), ``info`` and ``plot`` of its file;
bad input is one sentence and exit code 2, before anything runs."""

import subprocess
import sys

import h5py
import pytest

from conftest import ROOT

SCENE = """
[domain]
x = [0.0, 0.3]
z = [0.0, 0.17]

[boundary]
top = "absorbing"
left = "absorbing"
right = "absorbing"

[seabed]
kind = "pressure-release"
depth = 0.15

[[object]]
name = "cylinder"
shape = "circle"
centre = [0.2, 0.12]
radius = 0.015
material = "pressure-release"

[[source]]
name = "tx"
position = [0.05, 0.05]
signal = { type = "ricker", frequency = 40e3 }

[[receiver]]
name = "rx"
position = [0.05, 0.06]

[grid]
ppw = 8

[time]
duration = 3e-4
"""


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "warpsonar.cli", *args], cwd=cwd, capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("sidescan_cli")
    (d / "scene.toml").write_text(SCENE)
    return d


def test_sidescan_command_writes_the_file_and_the_waterfall(folder):
    pytest.importorskip("matplotlib")
    r = cli("sidescan", "scene.toml", "--lines", "2", "--object-lines", "cylinder=0.01:0.02", "--scheduler",
            "serial", "--quick", "-o", "s.h5", "--png", "s.png", cwd=folder)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == [r.stdout.splitlines()[0], "s.png"]
    assert r.stdout.startswith("s.h5: 2 lines x ") and "(2 run, 0 resumed)" in r.stdout
    with h5py.File(folder / "s.h5") as f:
        assert f["sidescan/intensity"].shape[0] == 2 and f["sidescan/intensity"].attrs["units"] == "Pa"
        assert f["sidescan/line_position"][...].tolist() == [0.0, 0.01]
        assert f["sidescan/lines/0"].attrs["objects"] == "" and f["sidescan/lines/1"].attrs["objects"] == "cylinder"
        assert bool(f.attrs["quick"]) and f.attrs["status"] == "complete"
        assert "[[object]]" in f.attrs["scene_toml"]
    assert (folder / "s.png").stat().st_size > 5_000
    again = cli("sidescan", "scene.toml", "--lines", "2", "--object-lines", "cylinder=0.01:0.02", "--scheduler",
                "serial", "--quick", "-o", "s.h5", cwd=folder)
    assert again.returncode == 0 and "(0 run, 2 resumed)" in again.stdout
    info = cli("info", "s.h5", cwd=folder)
    assert info.returncode == 0 and "sidescan (complete)" in info.stdout and "2 of 2 finished" in info.stdout
    plot = cli("plot", "s.h5", "-o", "w.png", cwd=folder)
    assert plot.returncode == 0 and (folder / "w.png").is_file()


@pytest.mark.parametrize("args, needle", [
    (["--lines", "0"], "--lines 0 must be at least 1"),
    (["--lines", "2", "--line-spacing", "-1"], "--line-spacing -1 must be a positive distance"),
    (["--lines", "2", "--object-lines", "cylinder=0.1"], "--object-lines 'cylinder=0.1' must be NAME=Y0:Y1"),
    (["--lines", "2", "--object-lines", "cilinder=0:1"], "did you mean 'cylinder'"),
    (["--lines", "2", "--receiver", "tx"], "receiver 'tx' is not in the scene"),
    (["--lines", "2", "--scheduler", "serial", "--workers", "2"], "only for the LocalCluster"),
    (["--lines", "two"], "invalid int value"),
    ([], "the following arguments are required: --lines"),
])
def test_bad_sidescan_input_is_one_sentence_and_exit_code_2(folder, args, needle):
    r = cli("sidescan", "scene.toml", "-o", "bad.h5", *args, cwd=folder)
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert len([line for line in r.stderr.splitlines() if line.startswith("warpsonar: error")]) == 1
    assert not (folder / "bad.h5").exists()
