"""The default figure draws the file's scene on its snapshots (seabed, layers, objects, absorbing
sides), rebuilt from the file alone; a file whose scene cannot be rebuilt is drawn without it,
with a warning; panels are sized by the domain's aspect; the log scale is in dB re 1 µPa."""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from conftest import scene_text  # noqa: E402
from warpsonar.output import OutputFile, file_scene, read_output  # noqa: E402
from warpsonar.plotting import (DYNAMIC_RANGE_DB, PANEL_HEIGHT, SCALE_LABELS, draw_scene, level_db,  # noqa: E402
                                output_figure, plot_output, snapshot_layout)
from warpsonar.scene import parse_scene  # noqa: E402

TONE = '{ type = "tone-burst", frequency = 40e3, cycles = 3 }'
SCENE = """
[seabed]
kind = "fluid"
file = "bed.csv"
sound_speed = 1700
density = 1900

[[seabed.layer]]
thickness = 0.01
sound_speed = 1600
density = 1700

[[object]]
shape = "circle"
centre = [0.1, 0.05]
radius = 0.012
material = "rigid"
name = "mine"

[[object]]
shape = "polygon"
vertices = [[0.03, 0.05], [0.06, 0.05], [0.045, 0.07]]
material = "pressure-release"
"""


def by_gid(fig, gid):
    return [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    """A tiny run with a seabed read from a CSV file, a layer, two objects and three absorbing sides;
    the CSV is deleted after the run, so the plot can only use the file's own copy."""
    from warpsonar.runner import run_scene

    folder = tmp_path_factory.mktemp("plot-scene")
    (folder / "bed.csv").write_text("x,z\n0,0.085\n0.07,0.1\n0.15,0.09\n")
    text = scene_text(x=(0.0, 0.15), z=(0.0, 0.12), bottom="absorbing", left="absorbing", right="absorbing",
                      sources=[(0.08, 0.02, TONE)], receivers=((0.1, 0.02),), grid="dx = 2.5e-3",
                      duration=6e-5, snapshot=2e-5, extra=SCENE)
    (folder / "scene.toml").write_text(text)
    run_scene(folder / "scene.toml", output=folder / "out.h5", progress=False)
    (folder / "bed.csv").unlink()
    return read_output(folder / "out.h5")


def test_the_snapshots_show_the_seabed_the_objects_and_the_absorbing_sides(run_file, tmp_path):
    f = run_file
    with file_scene(f) as scene:
        zb = scene.seabed.shape.depth(f.snapshot_x)
    fig = output_figure(f)
    try:
        snaps = [ax for ax in fig.axes if ax.get_title().startswith("t = ")]
        assert len(snaps) == 3
        beds = by_gid(fig, "seabed")
        assert len(beds) == 3                                   # one per snapshot
        for line in beds:
            assert np.array_equal(line.get_xdata(), f.snapshot_x) and np.array_equal(line.get_ydata(), zb)
        layer = by_gid(fig, "seabed layer 0")[0]
        assert np.allclose(layer.get_ydata(), zb + 0.01, rtol=0, atol=1e-12)
        mine = by_gid(fig, "object 'mine'")[0]
        assert isinstance(mine, mpatches.Circle) and mine.center == (0.1, 0.05) and mine.radius == 0.012
        tri = by_gid(fig, "object 'object1'")[0]                # unnamed: named by its position
        assert isinstance(tri, mpatches.Polygon)
        assert np.allclose(tri.get_xy()[:3], [[0.03, 0.05], [0.06, 0.05], [0.045, 0.07]])
        for side in ("bottom", "left", "right"):
            assert len(by_gid(fig, f"absorbing {side}")) == 3
        assert not by_gid(fig, "absorbing top")                 # a pressure-release top
        bottom = by_gid(fig, "absorbing bottom")[0]
        assert np.allclose(bottom.get_ydata(), 0.12) and np.allclose(bottom.get_xdata(), [0.0, 0.15])
        labels = fig.legends[0].get_texts()
        assert {"seabed (fluid)", "rigid object", "pressure-release object", "absorbing layer, inner edge",
                "source", "receiver"} <= {t.get_text() for t in labels}
        # the log scale in dB re 1 µPa, one range for all the snapshots: the loudest shown, 60 dB down
        bar = [ax for ax in fig.axes if ax.get_ylabel() == SCALE_LABELS["log"]]
        assert SCALE_LABELS["log"] == "|p| (dB re 1 µPa)" and len(bar) == 1
        top = float(level_db(max(np.abs(f.snapshots[k]).max() for k in (1, 2, 3))))
        images = [ax.get_images()[0] for ax in snaps]
        for im in images:
            assert im.get_clim() == pytest.approx((top - DYNAMIC_RANGE_DB, top))
        traces = [ax for ax in fig.axes if ax.get_ylabel() == "pressure (Pa)"][0]
        peak = float(level_db(np.abs(f.receiver_pressure[0]).max()))
        assert traces.get_legend().get_texts()[0].get_text() == f"receiver0: peak {peak:.1f} dB re 1 µPa"
    finally:
        plt.close(fig)
    assert plot_output(f, tmp_path / "scene.png").stat().st_size > 20_000


def test_a_fractal_seabed_is_sampled_at_the_snapshot_nodes():
    text = scene_text(x=(0.0, 0.2), z=(0.0, 0.1), sources=[(0.05, 0.02, TONE)], receivers=((0.1, 0.02),),
                      extra='[seabed]\ndepth = 0.07\nfractal = { dimension = 1.5, rms = 0.005, outer_scale = 0.1 }\n')
    scene = parse_scene(text)
    x = np.linspace(0.0, 0.2, 81)
    fig, ax = plt.subplots()
    try:
        (line,) = draw_scene(ax, scene, x)
        assert line.get_gid() == "seabed" and np.array_equal(line.get_ydata(), scene.seabed.shape.depth(x))
        assert np.ptp(line.get_ydata()) > 0.005                 # rough, not the mean depth
    finally:
        plt.close(fig)


@pytest.mark.parametrize("text, why", [
    ("", "the file holds no scene text (its scene was built in Python)"),
    ("[domain\nx = 1", "the file's scene cannot be rebuilt (the file's scene is not valid TOML"),
])
def test_a_file_whose_scene_cannot_be_rebuilt_is_drawn_without_it(run_file, text, why, tmp_path, caplog):
    f = dataclasses.replace(run_file, attrs={**run_file.attrs, "scene_toml": text})
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        fig = output_figure(f)
    try:
        assert not by_gid(fig, "seabed") and not by_gid(fig, "object 'mine'")
        assert len([ax for ax in fig.axes if ax.get_title().startswith("t = ")]) == 3
    finally:
        plt.close(fig)
    warning = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warning) == 1 and why in warning[0]
    assert warning[0].endswith("the snapshots are drawn without the seabed, the objects and the absorbing sides")


def test_a_file_without_its_scene_files_is_drawn_without_the_scene(run_file, caplog):
    f = dataclasses.replace(run_file, scene_files={})
    with caplog.at_level(logging.WARNING, logger="warpsonar"):
        plt.close(output_figure(f))
    assert "bed.csv" in caplog.text and "drawn without the seabed" in caplog.text


def test_panels_are_sized_by_the_domains_aspect():
    lo, hi = PANEL_HEIGHT
    cols, h, ex = snapshot_layout(0.3, 0.3, 3)               # square: side by side
    assert cols == 3 and lo <= h <= hi and ex == 1.0
    assert snapshot_layout(0.4, 0.3, 3)[0] == 2               # a little wider: two a row
    cols, h, ex = snapshot_layout(1.2, 0.2, 3)               # wide: one per row, z exaggerated a little
    assert cols == 1 and h == lo and 1.0 < ex < 1.5
    cols, h, ex = snapshot_layout(0.1, 2.0, 3)               # tall: side by side, at most hi tall
    assert cols == 3 and h == hi and ex == 1.0


def test_a_wide_domain_gets_readable_panels():
    """A 2 m × 0.1 m domain: the snapshots are stacked and each drawn at least PANEL_HEIGHT[0]
    high (z exaggerated, said in its title), not as slivers side by side."""
    x, z = np.linspace(0, 2.0, 201), np.linspace(0, 0.1, 11)
    t = np.arange(50) * 1e-6
    snaps = np.random.default_rng(0).standard_normal((4, z.size, x.size))
    text = scene_text(x=(0.0, 2.0), z=(0.0, 0.1), sources=[(0.5, 0.05, TONE)], receivers=((1.0, 0.05),))
    f = OutputFile(attrs={"scene_toml": text}, time=t, receiver_pressure=np.sin(t * 1e5)[None, :],
                   receiver_positions=np.array([[1.0, 0.05]]), receiver_names=("r",),
                   source_signal=np.zeros((1, t.size)), source_positions=np.array([[0.5, 0.05]]),
                   snapshot_time=np.arange(4) * 1e-5, snapshots=snaps, snapshot_x=x, snapshot_z=z)
    fig = output_figure(f)
    try:
        fig.canvas.draw()
        snap = [ax for ax in fig.axes if ax.get_title().startswith("t = ")]
        assert len(snap) == 3 and all("(z ×" in ax.get_title() for ax in snap)
        for ax in snap:
            box = ax.get_window_extent()
            assert box.height / fig.dpi >= 0.9 * PANEL_HEIGHT[0]
        assert len({round(ax.get_position().y0, 3) for ax in snap}) == 3     # one per row
    finally:
        plt.close(fig)
