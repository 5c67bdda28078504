"""Snapshots of tiled runs (mosaic.py): the composite on the finest grid reproduces every tile's
own nodes, a stack at copy edges gives the one tile's snapshots bit for bit, and the file holds
the composite and each tile's own nodes."""

import h5py
import numpy as np

from warpsonar.coupling.layout import parse_layout
from warpsonar.output import write_result
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation


def scene(interval=1e-5):
    return Scene(domain=Domain((0.0, 0.048), (0.0, 0.12)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
                 seabed=SeabedSpec(FlatSeabed(0.1), kind="fluid", sediment=Fluid(1700.0, 1900.0)),
                 sources=(PointSource((0.021, 0.06), Ricker(75e3), "s"),), receivers=(Receiver((0.03, 0.02), "a"),),
                 grid=GridSpec(dx=1e-3, order=4, courant=0.5, dtype="float32"), time=TimeSpec(5e-5),
                 output=OutputSpec("unused.h5", snapshot_interval=interval))


def test_a_copy_edge_stack_has_the_one_tiles_snapshots():
    sc = scene()
    lay = parse_layout("".join(f"[[tile]]\nx = [0.0, 0.048]\nz = [{a}, {b}]\ndx = 1e-3\norder = 4\n"
                               for a, b in [(0.0, 0.04), (0.04, 0.07), (0.07, 0.12)]))
    ts = Simulation(sc, lay)
    r = ts.run(progress=False)
    ts.close()
    sim = Simulation(sc, variable_density=True, time_step=ts.dt)
    one = sim.run(progress=False)
    sim.close()
    assert r.snapshots.pressure.shape == one.snapshots.pressure.shape == (6, 121, 49)
    assert np.abs(one.snapshots.pressure[-1]).max() > 0
    assert np.array_equal(r.snapshots.time, one.snapshots.time)
    assert np.array_equal(r.snapshots.pressure, one.snapshots.pressure)
    assert np.allclose(r.snapshots.x, one.snapshots.x) and np.allclose(r.snapshots.z, one.snapshots.z)


def test_the_composite_holds_every_tiles_own_nodes(tmp_path):
    """A 3 mm order-8 tile over a 1 mm order-4 band: the composite is on the 1 mm grid, equal to
    each tile at its own nodes (coarse nodes are fine-grid nodes), linear between them."""
    sc = scene()
    lay = parse_layout("[[tile]]\nname = 'water'\nx = [0.0, 0.048]\nz = [0.0, 0.072]\ndx = 3e-3\norder = 8\n"
                       "[[tile]]\nname = 'band'\nx = [0.0, 0.048]\nz = [0.072, 0.12]\ndx = 1e-3\norder = 4\n")
    ts = Simulation(sc, lay)
    r = ts.run(progress=False)
    ts.close()
    comp = r.snapshots
    assert comp.pressure.shape == (6, 121, 49) and np.allclose(comp.z, np.arange(121) * 1e-3)
    assert len(r.tile_snapshots) == 2
    for t in r.tile_snapshots:
        assert np.abs(t.pressure[-1]).max() > 0
        iz = np.rint(t.z / 1e-3).astype(int)
        ix = np.rint(t.x / 1e-3).astype(int)
        np.testing.assert_allclose(comp.pressure[:, iz][:, :, ix], t.pressure, rtol=1e-6, atol=1e-6 * np.abs(
            t.pressure).max())
    assert r.tile_snapshots[0].z[-1] < r.tile_snapshots[1].z[0]            # each node in one tile only
    path = tmp_path / "tiled.h5"
    write_result(r, path)
    with h5py.File(path) as f:
        assert f["snapshots/pressure"].shape == (6, 121, 49)
        for name, t in zip(("water", "band"), r.tile_snapshots):
            assert np.array_equal(f[f"snapshots/tiles/{name}/pressure"][...], t.pressure)
            assert f[f"snapshots/tiles/{name}/pressure"].attrs["order"] == (8 if name == "water" else 4)
