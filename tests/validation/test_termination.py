"""SIGTERM and SIGHUP (a batch scheduler's stop, ``docker stop``, a closed ssh session) end a run
as Ctrl-C does: at the next step boundary, the partial result written and marked interrupted,
and the shell's exit code 128 + the signal's number."""

import os
import signal
import subprocess
import sys
import time

import h5py
import pytest

from conftest import ROOT, scene_text

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 3 }'


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129)], ids=["SIGTERM", "SIGHUP"])
def test_a_signal_keeps_the_partial_result(tmp_path, sig, code):
    scene = tmp_path / "long.toml"
    scene.write_text(scene_text(x=(0.0, 0.2), z=(0.0, 0.2), sources=[(0.1, 0.1, TONE)], receivers=((0.12, 0.1),),
                                grid="dx = 5e-4", duration=0.05))                      # minutes of work
    out = tmp_path / "long.h5"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "warpsonar.cli", "-v", "run", str(scene), "-o", str(out),
                             "--threads", "1"], stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    started = time.monotonic()
    try:
        for line in proc.stderr:                       # -v: the time loop starts right after this line
            if "simulation:" in line:
                break
            assert time.monotonic() - started < 120, "the run did not start"
        else:
            pytest.fail("the run ended before its time loop was logged")
        time.sleep(1.0)
        proc.send_signal(sig)
        rest = proc.stderr.read()
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == code, rest
    assert f"stopped by {sig.name}" in rest and "Traceback" not in rest
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "interrupted" and not f.attrs["complete"]
        assert f"stopped by {sig.name} at step" in f.attrs["message"]
        done = int(f.attrs["steps_done"])
        assert 0 < done < int(f.attrs["steps"]) and f["receivers/pressure"].shape[1] == done
