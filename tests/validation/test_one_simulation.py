"""One Simulation for any layout: a tiled run takes every option, callback and method a one-tile
run takes, reports its own Δt's courant number, writes each tile's grid into the file, and a
one-tile layout keeps the one-tile operator (a flat pressure-release seabed's exact mirror)."""

import dataclasses
import math
import warnings

import h5py
import numpy as np
import pytest

from warpsonar.solver.energy import discrete_energy
from warpsonar.errors import SceneError
from warpsonar.coupling.layout import parse_layout
from warpsonar.output import read_output, write_result
from warpsonar.runner import run_scene
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation
from warpsonar.coupling.tiled import COUPLING_MARGIN

L, D = 0.048, 0.096


def box(sides="pressure-release", seabed=None, duration=6e-5, snapshot=None, dx=1e-3, amplitude=1.0):
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom=sides, left=sides, right=sides),
                 sources=(PointSource((0.3 * L, 0.3 * D), Ricker(60e3, amplitude=amplitude), "s"),),
                 receivers=(Receiver((0.7 * L, 0.2 * D), "up"), Receiver((0.6 * L, 0.85 * D), "down")),
                 grid=GridSpec(dx=dx, order=4, courant=0.5, dtype="float64"), time=TimeSpec(duration),
                 output=OutputSpec("unused.h5", snapshot_interval=snapshot), seabed=seabed)


STACK = parse_layout(f"[[tile]]\nname = 'water'\nx = [0.0, {L}]\nz = [0.0, 0.06]\ndx = 2e-3\norder = 8\n"
                     f"[[tile]]\nname = 'band'\nx = [0.0, {L}]\nz = [0.06, {D}]\ndx = 1e-3\norder = 4\n")
ONE = parse_layout(f"[[tile]]\nname = 'all'\nx = [0.0, {L}]\nz = [0.0, {D}]\ndx = 1e-3\norder = 4\n")


def test_a_callback_runs_on_a_tiled_run_as_on_one_tile():
    for layout in (None, STACK):
        seen = []
        sim = Simulation(box(), layout, check_interval=10)
        try:
            sim.run(progress=False, callback=lambda s, n: seen.append((n, s.max_abs())))
        finally:
            sim.close()
        assert [n for n, _ in seen] == [min(10 * (k + 1), sim.steps) for k in range(math.ceil(sim.steps / 10))]
        assert all(v > 0 for _, v in seen)


def test_run_scene_passes_its_callback_to_a_tiled_run():
    seen = []
    run_scene(box(), output=False, layout=STACK, check_interval=20, callback=lambda s, n: seen.append(n),
              progress=False)
    assert seen and seen[0] == 20


def test_averaging_and_variable_density_on_several_tiles():
    """Both options reach a tiled run: the averaging changes the band's media at a seabed cut
    between nodes; variable_density=True is what several tiles run anyway, False is refused."""
    sand = SeabedSpec(shape=FlatSeabed(0.0803), kind="fluid", sediment=Fluid(1700.0, 1900.0))
    sc = box(seabed=sand)
    runs = {}
    for averaging in ("harmonic", "staircase"):
        sim = Simulation(sc, STACK, averaging=averaging, variable_density=True)
        try:
            runs[averaging] = sim.run(progress=False).receiver_pressure
        finally:
            sim.close()
    late = runs["harmonic"][1]
    assert np.abs(late).max() > 0
    assert not np.array_equal(runs["harmonic"], runs["staircase"])
    with pytest.raises(SceneError, match="several tiles runs the variable-density operator"):
        Simulation(sc, STACK, variable_density=False)


@pytest.mark.parametrize("layout", [None, STACK], ids=["one tile", "tiled"])
def test_the_reported_courant_is_that_of_the_time_step_used(layout):
    sim = Simulation(box(), layout)
    limit = sim.dt / sim.courant
    sim.close()
    assert math.isclose(sim.courant, 0.5, rel_tol=1e-12)
    dt = 0.31 * limit
    sim = Simulation(box(), layout, time_step=dt)
    try:
        r = sim.run(progress=False)
    finally:
        sim.close()
    assert r.summary.dt == dt and math.isclose(r.summary.courant, 0.31, rel_tol=1e-12)
    too_long = (COUPLING_MARGIN if layout is not None else 1.0) * limit * 1.01
    with pytest.raises(SceneError, match="time_step"):
        Simulation(box(), layout, time_step=too_long)


def test_the_file_holds_every_tiles_grid(tmp_path):
    sim = Simulation(box(snapshot=2e-5), STACK)
    try:
        r = sim.run(progress=False)
    finally:
        sim.close()
    path = write_result(r, tmp_path / "tiled.h5")
    f = read_output(path)
    assert list(f.tiles) == ["water", "band"]
    assert [(t["dx"], t["order"]) for t in f.tiles.values()] == [(2e-3, 8), (1e-3, 4)]
    assert tuple(f.tiles["band"]["z"]) == sim.tiles[1].z and tuple(f.tiles["band"]["layer_cells"]) == (0, 0, 0, 0)
    assert "order" not in f.attrs and "dx" not in f.attrs                # no first tile posing as the grid
    with h5py.File(path) as h:
        assert h["tiles/water"].attrs["dx_units"] == "m"
        assert h["snapshots/tiles/band/pressure"].attrs["order"] == 4
    one = Simulation(box())
    try:
        f1 = read_output(write_result(one.run(progress=False), tmp_path / "one.h5"))
    finally:
        one.close()
    assert f1.attrs["order"] == 4 and f1.attrs["dx"] == 1e-3 and list(f1.tiles) == [one.tiles[0].name]


def test_a_one_tile_layout_has_every_method_of_a_simulation():
    sim = Simulation(box(), ONE)
    try:
        sim.advance(40)
        (p,) = sim.pressures()
        assert p.shape == sim.tile.shape and sim.max_abs() == np.abs(p).max() > 0
        assert sim.device_bytes() > 0 and sim.receiver_tiles() == ("all", "all")
        sim.set_initial(lambda X, Z: np.exp(-((X - 0.02) ** 2 + (Z - 0.05) ** 2) / 1e-5))
        assert sim.max_abs() > 0.9
    finally:
        sim.close()


def test_several_tiles_have_every_method_of_a_simulation():
    sim = Simulation(box(sides="rigid", amplitude=0.0), STACK, check_interval=0)      # closed, no source
    try:
        bump = lambda X, Z: np.exp(-((X - 0.024) ** 2 + (Z - 0.06) ** 2) / 2e-5)
        sim.set_initial(bump)
        water, band = sim.pressures()
        assert water.shape[1] == sim.tiles[0].shape[1] and band.shape[1] == sim.tiles[1].shape[1]
        assert 0.9 < sim.max_abs() <= 1.0
        sim.step()
        e0 = discrete_energy(sim)
        sim.advance(500)
        assert e0 > 0 and abs(discrete_energy(sim) / e0 - 1) <= 1e-10
        with pytest.raises(AttributeError, match="one-tile simulation"):
            sim.stepper
    finally:
        sim.close()


def test_a_blow_up_on_several_tiles_names_the_step_and_the_setting():
    sim = Simulation(box(), STACK, courant=1.6, allow_unstable=True, check_interval=10)
    sim.set_initial(lambda X, Z: np.exp(-((X - 0.024) ** 2 + (Z - 0.03) ** 2) / 1e-5))
    try:
        r = sim.run(progress=False)
    finally:
        sim.close()
    assert r.summary.status == "blew-up" and "lower grid.courant (now 1.6)" in r.summary.message
    assert r.receiver_pressure.shape[1] == r.summary.steps_done


def test_a_flat_pressure_release_seabed_keeps_its_mirror_through_a_layout():
    """A layout of one tile runs the one-tile operator: the flat seabed between nodes is the
    odd mirror there too, and the traces are those of the run without a layout, bit for bit."""
    release = SeabedSpec(shape=FlatSeabed(0.0895), kind="pressure-release")
    sc = box(seabed=release)
    runs = []
    for layout in (None, ONE):
        sim = Simulation(sc, layout)
        try:
            assert sim.stepper.seabed_mirror == 1 and sim.medium is None
            runs.append(sim.run(progress=False).receiver_pressure)
        finally:
            sim.close()
    assert np.abs(runs[0][1]).max() > 0 and np.array_equal(runs[0], runs[1])


def test_tiled_simulation_is_simulation_with_a_warning():
    from warpsonar.solver.coupled import TiledSimulation

    with pytest.warns(FutureWarning, match="Simulation"):
        sim = TiledSimulation(box(), STACK)
    try:
        assert isinstance(sim, Simulation) and len(sim.tiles) == 2
    finally:
        sim.close()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Simulation(box(), STACK).close()


def test_a_layout_and_a_tile_together_are_refused():
    sim = Simulation(box())
    tile = sim.tile
    sim.close()
    with pytest.raises(SceneError, match="a layout or a tile"):
        Simulation(box(), STACK, tile=dataclasses.replace(tile))
