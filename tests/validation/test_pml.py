"""Absorbing layers (CPML): reflection levels against a reference run with no reflection in the
window, and late-time stability."""

import numpy as np
import pytest

from conftest import scene_text
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation
from warpsonar.studies.absorbing import absorbing_reflection


def test_normal_incidence_20_cells_below_minus_60_db():
    m = absorbing_reflection("normal", cells=20, order=4, ppw=15)
    assert m.level_db <= -60, m


def test_near_grazing_incidence_10_cells_from_the_layer_below_minus_40_db():
    m = absorbing_reflection("grazing", cells=20, order=4, ppw=15)
    assert 70 <= m.incidence_deg <= 80
    assert m.level_db <= -40, m


def test_reflection_falls_as_the_layer_thickens():
    levels = [absorbing_reflection("normal", cells=n, order=4, ppw=15).level_db for n in (5, 10, 20, 40)]
    assert all(b < a - 6 for a, b in zip(levels, levels[1:])), levels     # at least 6 dB per doubling


def test_corner_where_a_layer_meets_a_pressure_release_surface():
    m = absorbing_reflection("corner", cells=20, order=4, ppw=15)
    assert m.level_db <= -40, m


@pytest.mark.parametrize("order", [2, 6, 8])
def test_every_order_absorbs(order):
    m = absorbing_reflection("normal", cells=20, order=order, ppw=15)
    assert m.level_db <= -60, m


def _late_scene(order, profile=False):
    """Two absorbing sides meet at each of the left corners; the right side is a p = 0 surface
    meeting the top and bottom layers."""
    text = scene_text(x=(0, 0.04), z=(0, 0.04), top="absorbing", bottom="absorbing", left="absorbing",
                      right="pressure-release", sources=[(0.02, 0.02, '{ type = "ricker", frequency = 75e3 }')],
                      receivers=[(0.03, 0.01)], grid="dx = 1e-3", order=order, courant=0.9, dtype="float64",
                      duration=1e-3, extra="")
    text = text.replace('right = "pressure-release"', 'right = "pressure-release"\n\n[boundary.absorbing]\ncells = 10')
    if profile:
        text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.04], c = [1500.0, 1700.0] }")
    return parse_scene(text)


def _late_time_growth(scene, steps=100_000):
    sim = Simulation(scene, check_interval=500)
    sim.steps = steps
    peaks = []
    sim.run(progress=False, callback=lambda s, n: peaks.append((n, np.max(np.abs(s.stepper.pressure())))))
    sim.close()
    peaks = np.array(peaks)
    last = peaks[len(peaks) // 2:]
    slope = np.polyfit(last[:, 0], np.log(last[:, 1]), 1)[0]
    return slope, peaks


@pytest.mark.slow
@pytest.mark.parametrize("order, profile", [(2, False), (4, False), (6, False), (8, False), (4, True)])
def test_late_time_no_growth(order, profile):
    """Source off after ~40 µs, 10⁵ steps (≈ 0.06 s): the field keeps decaying."""
    slope, peaks = _late_time_growth(_late_scene(order, profile))
    assert slope < 0, f"log max|p| grows by {slope:.2e} per step over the last half"
    assert peaks[-1, 1] < 1e-3 * peaks[:, 1].max()


def test_no_layer_no_memory():
    sc = _late_scene(4)
    text = sc.text.replace('"absorbing"', '"rigid"')
    sim = Simulation(parse_scene(text))
    assert sim.stepper.strips == [] and sim.stepper.pml_bytes == 0 and sim.stepper._pmlk is None
    assert sim.tile.pml == (0, 0, 0, 0)
    sim.close()


def test_layers_exist_only_on_absorbing_sides():
    sim = Simulation(_late_scene(4))
    t = sim.tile
    assert t.pml == (10, 10, 10, 0)
    assert {s.side for s in sim.stepper.strips} == {"top", "bottom", "left"}
    nz1, nx1 = t.shape
    m = t.halo
    per_node = 8                                           # float64
    expect = per_node * ((nz1 * (10 + 2 * m) + nz1 * 10) + 2 * (nx1 * (10 + 2 * m) + nx1 * 10) + 3 * 4 * 10)
    assert sim.stepper.pml_bytes == expect
    sim.close()
