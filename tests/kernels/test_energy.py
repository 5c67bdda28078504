"""warpsonar.solver.energy: the discrete energy of a closed tile is conserved by both operators, with
pressure-release and rigid sides, variable sound speed, stiff densities and a rigid body."""

import numpy as np
import pytest

from warpsonar.solver.energy import discrete_energy
from warpsonar.scene import (Boundary, Circle, Domain, FieldSoundSpeed, Fluid, GridSpec, OutputSpec, PointSource,
                             Receiver, Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation

SIDES = dict(top="pressure-release", bottom="rigid", left="rigid", right="pressure-release")


def box(order, kind, n=(36, 28), h=1e-3):
    L, D = n[0] * h, n[1] * h
    rng = np.random.default_rng(order)
    water = Water(1500.0)
    seabed, objects = None, ()
    if kind == "sound-speed":
        x, z = np.arange(n[0] + 1) * h, np.arange(n[1] + 1) * h
        water = Water(FieldSoundSpeed(x, z, 1500.0 + 300.0 * rng.random((n[1] + 1, n[0] + 1))))
    else:
        seabed = SeabedSpec(FlatSeabed(0.55 * D + 0.3 * h), kind="fluid", sediment=Fluid(5000.0, 2700.0))
        if kind == "rigid-body":
            objects = (Circle((0.5 * L, 0.3 * D), 0.15 * D, "rigid", name="cylinder"),)
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=water, boundary=Boundary(**SIDES),
                 sources=(PointSource((0.2 * L, 0.2 * D), Ricker(40e3, amplitude=0.0), "silent"),),
                 receivers=(Receiver((0.8 * L, 0.2 * D), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=0.9, dtype="float64"), time=TimeSpec(1.0),
                 output=OutputSpec("unused.h5"), seabed=seabed, objects=objects)


@pytest.mark.parametrize("kind", ["sound-speed", "sediment", "rigid-body"])
@pytest.mark.parametrize("order", [2, 4, 8])
def test_discrete_energy_is_conserved(order, kind):
    sim = Simulation(box(order, kind), check_interval=0)
    assert (sim.medium is None) == (kind == "sound-speed")
    rng = np.random.default_rng(1)
    sim.set_initial(rng.standard_normal(sim.tile.shape) * (sim.medium.k_unrelaxed > 0 if sim.medium else 1.0))
    st = sim.stepper
    st.step()
    e0 = discrete_energy(st)
    for _ in range(3000):
        st.step()
    assert e0 > 0 and abs(discrete_energy(st) / e0 - 1) <= 1e-10
    sim.close()


def test_energy_refuses_open_tiles():
    sc = box(4, "sound-speed")
    import dataclasses

    sim = Simulation(dataclasses.replace(sc, boundary=Boundary(**dict(SIDES, right="absorbing"))))
    with pytest.raises(ValueError, match="absorbing layers"):
        discrete_energy(sim.stepper)
    sim.close()
