"""Rigid and pressure-release bodies in a variable-density tile: a flat rigid seabed
against the image solution, the staircase's position error when the wall falls between faces,
and bodies whose inside stays still."""

import numpy as np
import pytest

from warpsonar.studies.exact import waveguide_2d
from warpsonar.scene import (Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec, PointSource, Polygon, Receiver,
                             Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation

PULSE = Ricker(75e3)


def rigid_waveguide(order, offset, ppw=20):
    """A p = 0 surface over a rigid seabed ``offset`` cells below a node row (0.5: on a face);
    absorbing sides; (max |error| / peak) at two receivers against the images (R = −1 top, +1 bottom)."""
    h = 1500.0 / (PULSE.max_frequency() * ppw)
    n = lambda v: round(v / h) * h
    depth = n(0.06) + offset * h
    xs, zs = n(0.1), n(0.02)
    recs = (("near", (xs + n(0.05), n(0.04))), ("far", (xs + n(0.09), n(0.05))))
    scene = Scene(domain=Domain((0.0, n(0.25)), (0.0, n(0.10))), water=Water(1500.0, 1000.0),
                  boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
                  sources=(PointSource((xs, zs), PULSE, "tx"),), receivers=tuple(Receiver(p, k) for k, p in recs),
                  grid=GridSpec(dx=h, order=order, courant=0.25, dtype="float64"), time=TimeSpec(1.5e-4),
                  output=OutputSpec("unused.h5"), seabed=SeabedSpec(FlatSeabed(depth), kind="rigid"))
    sim = Simulation(scene)
    res = sim.run(progress=False)
    sim.close()
    errs = []
    for name, (x, z) in recs:
        exact = waveguide_2d(PULSE, x - xs, zs, z, res.time, 1500.0, depth=depth, r_top=-1.0, r_bottom=1.0)
        errs.append(np.abs(res.receiver(name) - exact).max() / np.abs(exact).max())
    return max(errs)


@pytest.mark.parametrize("order", [4, 8])
def test_rigid_seabed_on_a_face_matches_the_images(order):
    """The wall on a face: the stencils narrowed next to it keep the image solution to
    ≤ 0.5 % (measured 0.10–0.20 % at orders 4 and 8, 20 PPW, courant 0.25)."""
    assert rigid_waveguide(order, 0.5) <= 0.005


def test_rigid_staircase_error_is_its_position():
    """A wall between faces snaps to the nearest one: a quarter of a cell off gives ~6 % and
    half a cell ~13 % (a first-order position error; for a flat seabed put it on a face)."""
    quarter, half = rigid_waveguide(4, 0.25), rigid_waveguide(4, 0.0)
    assert 0.03 <= quarter <= 0.10 and 0.08 <= half <= 0.2 and half > 1.5 * quarter


def test_bodies_inside_stay_still():
    """Inside a rigid cylinder nothing moves (not unknowns); inside a pressure-release polygon
    p = 0; a fluid object is averaged like a sediment."""
    scene = Scene(domain=Domain((0.0, 0.06), (0.0, 0.04)), water=Water(1500.0, 1000.0),
                  boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
                  sources=(PointSource((0.01, 0.01), PULSE, "tx"),), receivers=(Receiver((0.05, 0.01), "rx"),),
                  grid=GridSpec(ppw=12, order=4, courant=0.5), time=TimeSpec(6e-5), output=OutputSpec("unused.h5"),
                  objects=(Circle((0.03, 0.02), 0.006, "rigid", name="cylinder"),
                           Polygon(((0.045, 0.025), (0.055, 0.025), (0.05, 0.035)), "pressure-release", name="bubble"),
                           Circle((0.015, 0.03), 0.004, Fluid(1600.0, 1200.0), name="pebble")))
    sim = Simulation(scene)
    sim.run(progress=False)
    p = sim.stepper.pressure()
    X, Z = np.meshgrid(sim.tile.x_nodes(), sim.tile.z_nodes())
    inside_c = (X - 0.03) ** 2 + (Z - 0.02) ** 2 < 0.006 ** 2
    assert np.abs(p).max() > 0 and np.all(p[inside_c] == 0.0)
    assert np.all(p[scene.objects[1].contains(X, Z)] == 0.0)
    k = sim.medium.k_unrelaxed
    peb = (X - 0.015) ** 2 + (Z - 0.03) ** 2 < 0.003 ** 2
    assert np.allclose(k[peb], 1200.0 * 1600.0 ** 2)
    sim.close()
