"""A source on or next to a rigid wall radiates with its image (the method of images): the
half-domain run equals the run of the whole domain with the source and its mirror image, to
round-off — the wall's node stands for half a cell, so a source's weight there is doubled
(interpolation.point_stencil, ``source=True``). Before that a source on the wall radiated half
its field (−6 dB), 30 % too little 0.4 cells from it."""

import numpy as np
import pytest

from warpsonar.scene import Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene, TimeSpec, Water
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation

H = 1e-3


def traces(x, z, sources, interp):
    sc = Scene(domain=Domain(x, z), water=Water(1500.0),
               boundary=Boundary(top="rigid", bottom="rigid", left="rigid", right="rigid"),
               sources=tuple(PointSource(p, Ricker(40e3, amplitude=a), f"s{k}") for k, (p, a) in enumerate(sources)),
               receivers=(Receiver((0.02, 0.012), "far"), Receiver((0.004, 0.003), "by the wall")),
               grid=GridSpec(dx=H, order=4, courant=0.5, dtype="float64", interpolation=interp),
               time=TimeSpec(3e-5), output=OutputSpec("unused.h5"))
    sim = Simulation(sc, time_step=2e-7)
    try:
        return sim.run(progress=False).receiver_pressure
    finally:
        sim.close()


@pytest.mark.parametrize("interp", ["bilinear", "cubic"])
@pytest.mark.parametrize("offset", [0.0, 0.4, 1.5])
def test_a_source_by_a_rigid_wall_radiates_with_its_image(offset, interp):
    """The wall x = 0: a source ``offset`` cells from it against the source and its image in
    a domain twice as wide."""
    sx = offset * H
    half = traces((0.0, 0.05), (0.0, 0.03), [((sx, 0.015), 1.0)], interp)
    images = [((sx, 0.015), 1.0), ((-sx, 0.015), 1.0)] if sx else [((0.0, 0.015), 2.0)]
    whole = traces((-0.05, 0.05), (0.0, 0.03), images, interp)
    assert np.abs(whole).max(axis=1).min() > 0
    assert np.abs(half - whole).max() <= 1e-12 * np.abs(whole).max()


def test_a_source_in_a_rigid_corner_radiates_with_its_three_images():
    quarter = traces((0.0, 0.05), (0.0, 0.03), [((0.0, 0.0), 1.0)], "cubic")
    whole = traces((-0.05, 0.05), (-0.03, 0.03), [((0.0, 0.0), 4.0)], "cubic")
    assert np.abs(quarter - whole).max() <= 1e-12 * np.abs(whole).max()
