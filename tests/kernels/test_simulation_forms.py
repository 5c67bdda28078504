"""A whole run gives the same receiver traces with the CPU row form and the CUDA cell form,
and with one or two CPU threads (c(z) profile, a steered and shaded source array)."""

import numpy as np
import pytest

from conftest import scene_text
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation

ARRAY = """
[[source_array]]
centre = [0.05, 0.04]
count = 5
spacing = 0.004
orientation = "vertical"
signal = { type = "ricker", frequency = 60e3 }
weights = [0.5, 1.0, 1.0, 1.0, 0.5]
steer = 15.0
"""


def scene(dtype):
    text = scene_text(x=(0.0, 0.12), z=(0.0, 0.08), receivers=[(0.08, 0.04), (0.1, 0.02), (0.031, 0.0613)],
                      grid="ppw = 12", order=6, dtype=dtype, duration=8e-5, extra=ARRAY)
    text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.08], c = [1500.0, 1530.0] }")
    return parse_scene(text)


def traces(sc, **kw):
    sim = Simulation(sc, **kw)
    try:
        return sim.run(progress=False).receiver_pressure
    finally:
        sim.close()


@pytest.mark.parametrize("dtype, tol", [("float64", 1e-12), ("float32", 2e-5)])
def test_row_form_and_cell_form_give_the_same_run(dtype, tol):
    sc = scene(dtype)
    rows = traces(sc, form="rows", threads=1)
    cell = traces(sc, form="cell")
    assert np.abs(rows).max() > 0
    assert np.max(np.abs(rows - cell)) <= tol * np.max(np.abs(cell))


def test_two_threads_are_bit_identical_to_one():
    sc = scene("float32")
    assert np.array_equal(traces(sc, threads=1), traces(sc, threads=2))


def absorbing_scene(dtype="float64"):
    text = scene_text(x=(0.0, 0.06), z=(0.0, 0.05), top="pressure-release", bottom="absorbing", left="absorbing",
                      right="absorbing", receivers=[(0.059, 0.049), (0.001, 0.02)], grid="ppw = 10", order=8,
                      dtype="float64", duration=1.2e-4,
                      extra='\n[[source]]\nposition = [0.05, 0.04]\nsignal = { type = "ricker", frequency = 60e3 }\n')
    text = text.replace('right = "absorbing"', 'right = "absorbing"\n\n[boundary.absorbing]\ncells = 6')
    text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.05], c = [1500.0, 1600.0] }")
    return parse_scene(text.replace('dtype = "float64"', f'dtype = "{dtype}"'))


def test_absorbing_layers_row_form_equals_cell_form():
    sc = absorbing_scene()
    rows = traces(sc, form="rows", threads=1)
    cell = traces(sc, form="cell")
    assert np.abs(rows).max() > 0
    assert np.max(np.abs(rows - cell)) <= 1e-12 * np.max(np.abs(cell))


def test_absorbing_layers_two_threads_are_bit_identical_to_one():
    sc = absorbing_scene("float32")
    sim = Simulation(sc, threads=2)
    assert sim.stepper.threads_used == 2                  # the strips are shared by row blocks
    sim.close()
    assert np.array_equal(traces(sc, threads=1), traces(sc, threads=2))


def test_a_captured_step_graph_equals_the_launches_one_by_one():
    sc = absorbing_scene("float32")
    a = Simulation(sc, threads=1)
    b = Simulation(sc, threads=1)
    assert a.stepper._pool.graphs is not None
    b.stepper._pool.graphs = None                         # replay the prepared launches instead
    try:
        ra, rb = a.run(progress=False), b.run(progress=False)
    finally:
        a.close()
        b.close()
    assert np.array_equal(ra.receiver_pressure, rb.receiver_pressure)


def seabed_scene(dtype="float64"):
    """Water over a lossy sediment with a rigid cylinder in the water, absorbing sides and
    bottom: the variable-density operator, folded in the open water."""
    from warpsonar.scene import (Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene,
                                 SeabedSpec, TimeSpec, Water)
    from warpsonar.scene.seabed import FlatSeabed
    from warpsonar.scene.signals import Ricker

    return Scene(domain=Domain((0.0, 0.08), (0.0, 0.07)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
                 seabed=SeabedSpec(FlatSeabed(0.052), kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5)),
                 objects=(Circle((0.05, 0.03), 0.004, "rigid", name="cylinder"),),
                 sources=(PointSource((0.03, 0.02), Ricker(60e3), "s"),),
                 receivers=(Receiver((0.06, 0.045), "a"), Receiver((0.02, 0.06), "b"), Receiver((0.07, 0.01), "c")),
                 grid=GridSpec(dx=5e-4, order=8, courant=0.5, dtype=dtype), time=TimeSpec(6e-5),
                 output=OutputSpec("unused.h5"))


def test_the_folded_update_is_the_two_passes():
    """Folding the variable-density update where b is constant along a row's reach (the water's
    and the sediment's rows, columns beyond the absorbing strips) changes the traces by round-off
    only, in both forms; it folds no row next to the seabed or the cylinder."""
    sc = seabed_scene()
    sim = Simulation(sc, threads=1, fold=True)
    fp = sim.stepper._fold
    rows = np.nonzero(fp.rows)[0]
    seabed_row = round(0.052 / 5e-4)
    M = sim.stepper.tile.halo
    assert (rows < seabed_row).sum() > 0.5 * seabed_row and (rows > seabed_row).any()   # water and sediment
    assert not np.isin(np.arange(seabed_row - M, seabed_row + M), rows).any()
    walls = np.unique(sim.stepper._walls["nodes"][:, 0])
    assert not np.isin(walls, rows).any()
    folded = sim.run(progress=False).receiver_pressure
    sim.close()
    two = traces(sc, threads=1, fold=False)
    cell = traces(sc, form="cell", fold=True)
    assert np.abs(two).max(axis=1).min() > 0
    assert np.max(np.abs(folded - two)) <= 1e-12 * np.max(np.abs(two))
    assert np.max(np.abs(cell - two)) <= 1e-12 * np.max(np.abs(two))


def test_the_folded_update_on_two_threads_is_bit_identical_to_one():
    sc = seabed_scene("float32")
    assert np.array_equal(traces(sc, threads=1, fold=True), traces(sc, threads=2, fold=True))


def test_by_default_only_orders_2_and_4_fold():
    """The measured default (stepper.FOLD_ORDERS): order 8 keeps the two passes unless asked."""
    import dataclasses

    sc = seabed_scene("float32")
    for order, folds in ((8, False), (4, True)):
        sim = Simulation(dataclasses.replace(sc, grid=dataclasses.replace(sc.grid, order=order)), threads=1)
        assert (sim.stepper._fold is not None) == folds
        sim.close()
