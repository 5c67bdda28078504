"""A run's records stream: the device holds a window of receiver samples and source signals,
the loop hands each filled window to a record, and the HDF5 writer appends it to the file, so a
long run's memory does not grow with its duration, and what is recorded is bit for bit what a
run holding the whole record on the device records."""

import os
import subprocess
import sys

import numpy as np
import pytest

from warpsonar.coupling.layout import parse_layout
from warpsonar.errors import SceneError
from warpsonar.output import read_output
from warpsonar.runner import StoredRun, run_scene
from warpsonar.scene import (Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene, TimeSpec, Water)
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation

L, D = 0.048, 0.096
STACK = parse_layout(f"[[tile]]\nname = 'water'\nx = [0.0, {L}]\nz = [0.0, 0.06]\ndx = 2e-3\norder = 8\n"
                     f"[[tile]]\nname = 'band'\nx = [0.0, {L}]\nz = [0.06, {D}]\ndx = 1e-3\norder = 4\n")


def box(duration=6e-5, snapshot=1e-5):
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom="rigid", left="rigid", right="rigid"),
                 sources=(PointSource((0.3 * L, 0.3 * D), Ricker(60e3), "s"),
                          PointSource((0.5 * L, 0.8 * D), Ricker(40e3, delay=1e-5), "deep")),
                 receivers=(Receiver((0.7 * L, 0.2 * D), "up"), Receiver((0.6 * L, 0.85 * D), "down")),
                 grid=GridSpec(dx=1e-3, order=4, courant=0.5), time=TimeSpec(duration),
                 output=OutputSpec("unused.h5", snapshot_interval=snapshot))


def run(layout, window=None, callback=None, snapshot=1e-5):
    sim = Simulation(box(snapshot=snapshot), layout, record_window=window)
    try:
        return sim, sim.run(progress=False, callback=callback)
    finally:
        sim.close()


def same(a, b):
    assert a.summary.status == b.summary.status
    assert np.array_equal(a.time, b.time)
    assert np.array_equal(a.receiver_pressure, b.receiver_pressure)
    assert np.array_equal(a.source_signal, b.source_signal)
    assert np.array_equal(a.snapshots.time, b.snapshots.time)
    assert np.array_equal(a.snapshots.pressure, b.snapshots.pressure)
    for x, y in zip(a.tile_snapshots, b.tile_snapshots):
        assert np.array_equal(x.pressure, y.pressure)


@pytest.mark.parametrize("layout", [None, STACK], ids=["one tile", "stack"])
def test_a_moving_window_records_what_the_whole_record_records(layout):
    sim, whole = run(layout)
    assert sim.window == sim.n_samples
    assert np.abs(whole.receiver_pressure).max() > 0
    steps = sim.steps
    for window in (1, 7, steps, steps // 2):         # ends inside a window, on its last step, on its first
        small, windowed = run(layout, window)
        assert small.window == window
        assert small.steppers[0].record.shape[1] == window
        same(windowed, whole)


def test_an_interrupted_windowed_run_keeps_the_samples_it_computed():
    _, whole = run(None, snapshot=None)

    def stop(sim, n):                                 # called every 25 steps
        if n >= 30:
            raise KeyboardInterrupt

    sim, cut = run(None, window=7, callback=stop, snapshot=None)
    assert cut.summary.status == "interrupted"
    n = cut.summary.steps_done
    assert n == 50 and cut.receiver_pressure.shape == (2, n)
    assert np.array_equal(cut.receiver_pressure, whole.receiver_pressure[:, :n])
    assert np.array_equal(cut.source_signal, whole.source_signal[:, :n])


def test_a_streamed_file_is_the_file_of_a_kept_result(tmp_path):
    kept = run_scene(box(), output=tmp_path / "kept.h5", progress=False, record_window=5)
    stored = run_scene(box(), output=tmp_path / "stored.h5", progress=False, record_window=5, keep=False)
    assert isinstance(stored, StoredRun) and stored.path == tmp_path / "stored.h5" and stored.summary.complete
    a, b = read_output(tmp_path / "kept.h5"), stored.read()
    for name in ("time", "receiver_pressure", "source_signal", "snapshot_time", "snapshots", "snapshot_x",
                 "snapshot_z", "receiver_positions", "source_positions"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.receiver_pressure, kept.receiver_pressure)
    assert a.receiver_names == b.receiver_names and a.tiles.keys() == b.tiles.keys()
    with pytest.raises(SceneError, match="give an output file"):
        run_scene(box(), output=False, keep=False)


def test_a_window_must_be_a_whole_number_of_steps():
    for bad in (0, 2.5, True):
        with pytest.raises(SceneError, match="record_window"):
            Simulation(box(), record_window=bad)


LONG_SCENE = """
[domain]
x = [0.0, 0.02]
z = [0.0, 0.02]

[water]
sound_speed = 1500.0

[boundary]
top = "pressure-release"
bottom = "rigid"
left = "rigid"
right = "rigid"

[[source]]
name = "tx"
position = [0.01, 0.01]
signal = {{ type = "ricker", frequency = 50e3 }}
{receivers}
[grid]
dx = 2e-3
order = 2

[time]
duration = {duration}

[output]
file = "out.h5"
"""


CLI = "import sys; from warpsonar.cli import main; sys.exit(main(sys.argv[1:]))"


def _peak_rss(args, cwd) -> int:
    """The peak resident memory (bytes) of one command, from its own resource usage."""
    env = {**os.environ, "WARPSONAR_THREADS": "1"}
    proc = subprocess.Popen(args, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert os.waitstatus_to_exitcode(status) == 0, err
    return usage.ru_maxrss * 1024


@pytest.mark.slow
def test_a_long_run_keeps_its_memory(tmp_path):
    """10⁶ steps and 8 receivers take within 10 % of the resident memory of 10⁴ steps: the
    traces (64 MB of them) go to the file a window at a time."""
    receivers = "".join(f'\n[[receiver]]\nname = "r{k}"\nposition = [{0.002 + 0.002 * k:.3f}, 0.015]\n'
                        for k in range(8))
    dt = 0.5 * 2e-3 / (1500.0 * np.sqrt(2.0))         # courant 0.5 of order 2's limit h / (c √2)
    peaks, files = {}, {}
    for steps in (10_000, 1_000_000):
        scene = tmp_path / f"run{steps}.toml"
        scene.write_text(LONG_SCENE.format(receivers=receivers, duration=repr(float(steps * dt))))
        out = tmp_path / f"run{steps}.h5"
        peaks[steps] = _peak_rss([sys.executable, "-c", CLI, "run", str(scene), "-o", str(out), "--quiet"], tmp_path)
        files[steps] = read_output(out)
    for steps, f in files.items():
        assert f.attrs["complete"] and f.attrs["steps"] == steps
        assert f.receiver_pressure.shape == (8, steps + 1)
        assert np.all(np.isfinite(f.receiver_pressure)) and np.abs(f.receiver_pressure[:, -1000:]).max() > 0
    short, long = files[10_000], files[1_000_000]
    assert np.array_equal(long.receiver_pressure[:, :10_001], short.receiver_pressure)
    assert peaks[1_000_000] <= 1.10 * peaks[10_000], peaks


def test_plan_counts_the_window_the_run_holds():
    """A run longer than its window: the plan's device bytes are the run's, and the host
    estimate of a run that streams stays that of a short run while one held in memory grows."""
    from warpsonar.coupling.resources import RECORD_WINDOW, estimate_resources
    from warpsonar.plan import plan_scene

    scene = box(duration=4e-3, snapshot=None)
    sim = Simulation(scene)
    try:
        assert sim.n_samples > 2 * RECORD_WINDOW and sim.window == RECORD_WINDOW
        assert plan_scene(scene, calibrate=False, exact=True).device_bytes == sim.device_bytes()
    finally:
        sim.close()
    short = box(duration=1e-3, snapshot=None)             # also longer than the window
    est = {(s.time.duration, kept): estimate_resources(s, sim.tiles, 0.5, False, in_memory=kept)
           for s in (scene, short) for kept in (True, False)}
    assert est[(4e-3, False)].host_bytes - est[(1e-3, False)].host_bytes < 1e-3 * est[(1e-3, False)].host_bytes
    assert est[(4e-3, True)].host_bytes > est[(1e-3, True)].host_bytes + 8 * 4 * (sim.n_samples // 2)
