"""A pressure-release seabed given as [seabed] behaves as the p = 0 bottom of an ideal waveguide,
and rough seabeds run stably in both kernel forms."""

import numpy as np
import pytest

from conftest import scene_text
from warpsonar.studies import exact
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation

C, F0 = 1500.0, 75e3
LAM = C / F0
RICKER = f'{{ type = "ricker", frequency = {F0!r} }}'


def _run(sc, **kw):
    sim = Simulation(sc, **kw)
    try:
        return sim.run(progress=False), sim
    finally:
        sim.close()


def test_flat_pressure_release_seabed_matches_the_image_solution():
    """A flat [seabed] on a node row inside a deeper domain = the domain's own p = 0 bottom."""
    depth, zs, zr, offset = 3 * LAM, LAM, 2 * LAM, 5 * LAM
    h = LAM / 20
    probe = parse_scene(scene_text(sources=[(0.05, 0.05, RICKER)]))
    sig = probe.sources[0].signal
    t_end = sig.support[1] + 20 * LAM / C
    side = np.ceil((0.5 * (C * t_end + offset) + 2 * LAM) / h) * h
    text = scene_text(x=(-side, side + offset), z=(0.0, depth + 10 * h), sources=[(0.0, zs, RICKER)],
                      receivers=[(offset, zr)], grid=f"dx = {h!r}", order=4, courant=0.25, dtype="float64",
                      duration=t_end, bottom="rigid")
    text += f'\n[seabed]\nkind = "pressure-release"\ndepth = {depth!r}\n'
    res, _ = _run(parse_scene(text))
    ex = exact.waveguide_2d(sig, offset, zs, zr, res.time, C, depth=depth)
    err = np.max(np.abs(res.receiver_pressure[0] - ex)) / np.max(np.abs(ex))
    # the same bound as the waveguide with the domain's own p = 0 bottom (measured 0.5 % there)
    assert err <= 0.02, f"max error {100 * err:.2f} % of the peak"


def fractal_text(**kw):
    text = scene_text(x=(0.0, 0.2), z=(0.0, 0.1), sources=[(0.1, 0.02, RICKER)],
                      receivers=[(0.1, 0.04), (0.05, 0.03)], grid="ppw = 10", order=4, duration=3e-4,
                      top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing", **kw)
    return text + ('\n[seabed]\nkind = "pressure-release"\ndepth = 0.07\n'
                   'fractal = { dimension = 1.5, rms = 0.005, outer_scale = 0.1, seed = 3 }\n')


def test_fractal_seabed_row_form_equals_cell_form_and_is_zero_below():
    sc = parse_scene(fractal_text(dtype="float64"))
    (a, sim), (b, _) = _run(sc, form="rows", threads=1), _run(sc, form="cell")
    assert np.max(np.abs(a.receiver_pressure - b.receiver_pressure)) <= 1e-12 * np.max(np.abs(b.receiver_pressure))
    p = sim.stepper.pressure()
    b = sim.seabed_rows
    assert sim.stepper.seabed_mirror == 0                              # a rough staircase: no mirror
    below = np.arange(p.shape[0])[:, None] >= b[None, :]
    assert below.any() and np.all(p[below] == 0.0)                     # p = 0 on and below the seabed


@pytest.mark.parametrize("order", [4, 8])
def test_a_very_rough_seabed_stays_bounded(order):
    """Steps of several rows between neighbouring columns (the case where an odd mirror per
    column grows): 2·10⁴ steps at courant 0.9 after the source, float64, no growth."""
    text = scene_text(x=(0.0, 0.06), z=(0.0, 0.06), sources=[(0.03, 0.01, RICKER)], receivers=[(0.02, 0.012)],
                      grid="dx = 1e-3", order=order, courant=0.9, dtype="float64", duration=2e-3,
                      left="rigid", right="rigid")
    text += ('\n[seabed]\nkind = "pressure-release"\ndepth = 0.035\n'
             'fractal = { dimension = 1.8, rms = 0.006, outer_scale = 0.05, seed = 11, points = 61 }\n')
    sc = parse_scene(text)
    sim = Simulation(sc, check_interval=200)
    steps = np.diff(sim.seabed_rows)
    assert np.abs(steps).max() >= 3                                    # a genuinely rough staircase
    sim.steps = 20_000
    peaks = []
    sim.run(progress=False, callback=lambda s, n: peaks.append(np.max(np.abs(s.stepper.pressure()))))
    sim.close()
    peaks = np.array(peaks)
    # closed water (p = 0 surface and seabed, rigid sides) conserves energy: bounded, no growth
    assert np.all(np.isfinite(peaks)) and peaks[-20:].max() <= 2 * peaks[len(peaks) // 4:len(peaks) // 2].max()


def test_sources_must_be_in_the_water():
    from warpsonar.errors import SceneError

    with pytest.raises(SceneError, match="is not above the seabed"):
        parse_scene(fractal_text().replace("position = [0.1, 0.02]", "position = [0.1, 0.09]"))
    with pytest.raises(SceneError, match='seabed.sound_speed is only for seabed.kind = "fluid"'):
        parse_scene(fractal_text() + "sound_speed = 1700.0\n")
