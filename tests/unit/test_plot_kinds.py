"""``warpsonar plot`` picks its panels by what a file holds: receivers on an arc give a beam
pattern, a line array a beamformed image, a sidescan file its waterfall; a kind that does not
fit the file is one sentence. Synthetic files: no simulation."""

import h5py
import numpy as np
import pytest

pytest.importorskip("matplotlib")

from conftest import scene_text  # noqa: E402
from warpsonar.errors import SceneError  # noqa: E402
from warpsonar.output import OutputFile  # noqa: E402
from warpsonar.plotting import (beamformed_image, field_image, output_panels, plot_output,  # noqa: E402
                                receiver_arc, receiver_line)
from warpsonar.scene.signals import Ricker  # noqa: E402

C, F = 1500.0, 40e3
DT = 2e-7
T = np.arange(3000) * DT
PULSE = Ricker(F)
TONE = '{ type = "ricker", frequency = 40e3 }'


def run_file(receivers, source, scatterer=None, with_direct=True):
    """An OutputFile of a source at ``source`` and receivers with the direct pulse (1/sqrt(r)) and
    the echo of a point scatterer."""
    rec = np.asarray(receivers, dtype=float)
    traces = []
    for r in rec:
        p = np.zeros_like(T)
        if with_direct:
            d = np.hypot(*(r - source))
            p += PULSE(T - d / C) / np.sqrt(d)
        if scatterer is not None:
            a, b = np.hypot(*(scatterer - source)), np.hypot(*(scatterer - r))
            p += 0.1 * PULSE(T - (a + b) / C) / np.sqrt(a * b)
        traces.append(p)
    text = scene_text(x=(0.0, 0.4), z=(0.0, 0.3), sources=[(source[0], source[1], TONE)],
                      receivers=[tuple(r) for r in rec])
    return OutputFile(attrs={"scene_toml": text}, time=T, receiver_pressure=np.array(traces),
                      receiver_positions=rec, receiver_names=tuple(f"r{k}" for k in range(len(rec))),
                      source_signal=PULSE(T)[None, :], source_positions=np.array([source]),
                      snapshot_time=None, snapshots=None, snapshot_x=None, snapshot_z=None)


def test_receivers_on_an_arc_give_a_beam_pattern(tmp_path):
    src = np.array([0.2, 0.05])
    ang = np.radians(np.linspace(10, 170, 33))
    f = run_file(src + 0.1 * np.stack([np.cos(ang), np.sin(ang)], axis=1), src)
    assert receiver_arc(f.receiver_positions, src) is not None
    assert output_panels(f) == ["traces", "beam-pattern"]
    assert plot_output(f, tmp_path / "arc.png").stat().st_size > 10_000
    with pytest.raises(SceneError, match="cannot plot 'image' for this file: its receivers do not form"):
        plot_output(f, tmp_path / "no.png", kind="image")
    with pytest.raises(SceneError, match="has no snapshots"):
        plot_output(f, tmp_path / "no.png", kind="snapshots")


def test_a_line_array_gives_a_beamformed_image_that_finds_the_scatterer(tmp_path):
    src = np.array([0.2, 0.05])
    rec = np.stack([np.linspace(0.12, 0.28, 9), np.full(9, 0.05)], axis=1)
    point = np.array([0.26, 0.19])
    f = run_file(rec[[0, 1, 2, 3, 5, 6, 7, 8, 4]] + [[0, 0.004]], src, point)   # 4 mm below the source, out of order
    order = receiver_line(f.receiver_positions)
    assert order is not None and receiver_arc(f.receiver_positions, src) is None
    assert output_panels(f) == ["traces", "image"]
    img = beamformed_image(f, order)
    h = img.x[1] - img.x[0]
    px, pz = img.peak()
    assert abs(px - point[0]) <= 2 * h and abs(pz - point[1]) <= 2 * h, (px, pz, h)
    assert plot_output(f, tmp_path / "line.png").stat().st_size > 10_000
    assert plot_output(f, tmp_path / "traces.png", kind="traces").is_file()


def test_scattered_receivers_give_traces_only():
    f = run_file([[0.1, 0.1], [0.3, 0.07], [0.17, 0.2]], np.array([0.2, 0.05]))
    assert output_panels(f) == ["traces"]


def test_field_image_log_then_equalised_over_a_mask():
    a = np.outer(np.logspace(-6, 0, 50), np.ones(4))
    mask = np.ones(a.shape, dtype=bool)
    mask[:10] = False
    img = field_image(a, "log-equalised", mask=mask)
    assert img[:10].max() == 0 and img.max() == pytest.approx(1.0)
    assert np.all(np.diff(img[10:, 0]) >= 0)
    with pytest.raises(SceneError, match="scale = 'loud' is not one of"):
        field_image(a, "loud")


def test_cli_plot_of_a_sidescan_file_draws_its_waterfall(tmp_path):
    from warpsonar.cli import main

    path = tmp_path / "s.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("sidescan")
        g["time"] = T[:400]
        g["line_position"] = 0.01 * np.arange(5)
        inten = np.abs(np.random.default_rng(1).standard_normal((5, 400)))
        inten[3] = np.nan                             # an unfinished line
        g["intensity"] = inten
        g["line_complete"] = np.isfinite(inten).all(axis=1)
        g.create_group("lines")
        f.attrs["sound_speed"] = C
    assert main(["plot", str(path), "-o", str(tmp_path / "w.png")]) == 0
    assert (tmp_path / "w.png").stat().st_size > 5_000
    assert main(["plot", str(path), "--kind", "image"]) == 2


def test_the_figure_says_how_the_run_ended(tmp_path):
    """An interrupted file does not look complete: its title says so, with the message."""
    from warpsonar.output import read_output
    from warpsonar.plotting import run_title
    from warpsonar.runner import run_scene
    from warpsonar.scene import parse_scene

    tone = '{ type = "tone-burst", frequency = 75e3, cycles = 3 }'
    scene = parse_scene(scene_text(sources=[(0.03, 0.05, tone)], grid="dx = 2e-3", duration=2e-5, snapshot=5e-6))

    def stop(sim, n):
        if n >= 30:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, output=tmp_path / "i.h5", progress=False, callback=stop, check_interval=10)
    f = read_output(tmp_path / "i.h5")
    title = run_title(f)
    assert "INTERRUPTED: interrupted by the user at step" in title and "h = 0.002 m, order 4" in title
    assert plot_output(f, tmp_path / "i.png").is_file()
    done = read_output(run_scene(scene, output=tmp_path / "c.h5", progress=False) and tmp_path / "c.h5")
    assert "INTERRUPTED" not in run_title(done) and f"{done.attrs['steps']} of {done.attrs['steps']} steps" in \
        run_title(done)
