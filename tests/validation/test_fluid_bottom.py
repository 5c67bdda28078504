"""A fluid seabed: the normal-incidence reflection from water over sand
against Rayleigh's R, the interface at its exact position wherever it falls on the grid, and a
point source over a flat fluid bottom against the exact wavenumber-integration solution."""

import numpy as np
import pytest

from warpsonar.studies.exact import fluid_bottom_2d, rayleigh_reflection
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import ToneBurst
from warpsonar.solver.simulation import Simulation

C1, R1, C2, R2 = 1500.0, 1000.0, 1700.0, 1900.0
SAND = Fluid(C2, R2)
PULSE = ToneBurst(75e3, 8)


def column(depth, ppw, sediment=SAND, order=4, averaging_depth=0.40, zr=0.13, duration=4e-4):
    """A plane wave in a narrow rigid-walled column (4 cells wide: every transverse mode is
    evanescent) with absorbing ends, water over a fluid half-space at ``depth``."""
    h = C1 / (PULSE.max_frequency() * ppw)
    w = 4 * h
    seabed = SeabedSpec(FlatSeabed(depth), kind="fluid", sediment=sediment) if sediment else None
    return Scene(domain=Domain((0.0, w), (0.0, averaging_depth)), water=Water(C1, R1),
                 boundary=Boundary(top="absorbing", bottom="absorbing", left="rigid", right="rigid"),
                 sources=(PointSource((w / 2, 0.05), PULSE, "tx"),), receivers=(Receiver((w / 2, zr), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=0.5, dtype="float64"), time=TimeSpec(duration),
                 output=OutputSpec("unused.h5"), seabed=seabed)


def reflected(ppw, offset, averaging="harmonic"):
    """(R measured, max |reflected − R·incident delayed| / peak) for an interface ``offset``
    cells below a node row: the reflected wave is the run minus a run without the interface
    (same Δt), the expected one the incident trace delayed by 2 (z_i − z_r) / c1 (by FFT)."""
    h = C1 / (PULSE.max_frequency() * ppw)
    zi = (round(0.25 / h) + offset) * h
    sim = Simulation(column(zi, ppw), averaging=averaging)
    p = sim.run(progress=False).receiver("rx")
    sim.close()
    free = Simulation(column(zi, ppw, sediment=None), time_step=sim.dt)
    inc = free.run(progress=False).receiver("rx")
    free.close()
    r_exact = float(rayleigh_reflection(0.0, C1, R1, C2, R2)[0].real)
    n = 4 * len(inc)
    f = np.fft.rfftfreq(n, sim.dt)
    expect = np.fft.irfft(r_exact * np.fft.rfft(inc, n) * np.exp(-2j * np.pi * f * 2 * (zi - 0.13) / C1), n)[:len(inc)]
    refl = p - inc
    return np.abs(refl).max() / np.abs(inc).max(), np.abs(refl - expect).max() / np.abs(expect).max()


def test_rayleigh_coefficient_of_water_over_sand():
    r, t = rayleigh_reflection(0.0, C1, R1, C2, R2)
    assert r.real == pytest.approx(0.3658, abs=1e-4)                 # Rayleigh: (Z2 − Z1)/(Z2 + Z1)
    assert 20 * np.log10(r.real) == pytest.approx(-8.74, abs=0.01)
    crit = np.degrees(np.arcsin(C1 / C2))
    assert crit == pytest.approx(61.93, abs=0.01)
    assert abs(rayleigh_reflection(np.radians(crit + 1), C1, R1, C2, R2)[0]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.slow
def test_fluid_bottom_port_matches_the_reference(reference):
    """warpsonar.studies.exact.fluid_bottom_2d is ref_layered2d.wi_time."""
    import sys

    sys.path.insert(0, str(reference["ref_free2d"].__file__).rsplit("/", 1)[0])
    import ref_layered2d

    dt = 1 / (40 * 1000.0)
    s = ToneBurst(1000.0, 8)(np.arange(0, 0.02, dt))
    for surface in (False, True):
        a = fluid_bottom_2d(s, dt, 10.0, 5.0, 12.5, 20.0, C1, R1, C2, R2, surface=surface)
        b = ref_layered2d.wi_time(s, dt, 10.0, 5.0, 12.5, 20.0, C1, R1, C2, R2, surface=surface)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


@pytest.mark.parametrize("offset", [0.0, 0.25, 0.5, 0.77])
def test_normal_reflection_within_2_percent_of_rayleigh_at_20_ppw(offset):
    """Water over sand at 20 PPW: |R − 0.3658| ≤ 2 % wherever the interface falls between
    nodes (measured −0.8 to −1.4 %), and the reflected waveform, which carries the interface's
    position in its delay, matches R × the incident within 4 % (2.3–2.9 %)."""
    r, waveform = reflected(20, offset)
    assert r == pytest.approx(0.3658, rel=0.02)
    assert waveform <= 0.04


def test_reflection_converges_at_second_order():
    """The averaged interface is second order: the deficit of R falls ~4x from 10 to 20 PPW
    (−4.8 % → −1.1 % for an interface a quarter of a cell below a node)."""
    r10, _ = reflected(10, 0.25)
    r20, _ = reflected(20, 0.25)
    e10, e20 = abs(r10 / 0.3658 - 1), abs(r20 / 0.3658 - 1)
    assert e10 / e20 >= 3.0


def test_a_staircase_moves_the_interface():
    """Without averaging the interface snaps to a face: half a cell off, its echo arrives
    early or late by a cell's round trip and the waveform error is several times that of the
    averaged interface (measured 18 % against 2.7 % at 20 PPW, interface 0.77 cell below a node)."""
    _, stair = reflected(20, 0.77, averaging="staircase")
    _, averaged = reflected(20, 0.77)
    assert stair >= 0.10
    assert stair >= 4 * averaged


def wi_scene(ppw, courant, depth_offset=0.37):
    """A tone burst over a flat sand bottom, every side absorbing; receivers straight below the
    source, at 35 cm range past the critical angle (66.8° from the normal: a head wave) and
    between them."""
    h = C1 / (PULSE.max_frequency() * ppw)
    snap = lambda v: round(v / h) * h
    xs, zs = snap(0.06), snap(0.05)
    depth = 0.15 + depth_offset * h
    recs = (("below", (xs, snap(0.10))), ("past-critical", (xs + snap(0.35), snap(0.10))),
            ("between", (xs + snap(0.15), snap(0.12))))
    scene = Scene(domain=Domain((0.0, snap(0.48)), (0.0, snap(0.22))), water=Water(C1, R1),
                  boundary=Boundary(top="absorbing", bottom="absorbing", left="absorbing", right="absorbing"),
                  sources=(PointSource((xs, zs), PULSE, "tx"),),
                  receivers=tuple(Receiver(p, n) for n, p in recs),
                  grid=GridSpec(dx=h, order=4, courant=courant, dtype="float32"), time=TimeSpec(4.2e-4),
                  output=OutputSpec("unused.h5"), seabed=SeabedSpec(FlatSeabed(depth), kind="fluid", sediment=SAND))
    return scene, (xs, zs), depth, recs


@pytest.mark.slow
def test_point_source_over_a_fluid_bottom_matches_wavenumber_integration():
    """15 PPW, order 4, courant 0.25: max |error| / peak ≤ 3 % at every receiver (measured
    0.38 % below the source, 1.03 % past the critical angle, 0.33 % between)."""
    scene, (xs, zs), depth, recs = wi_scene(15, 0.25)
    sim = Simulation(scene)
    res = sim.run(progress=False)
    sim.close()
    s = PULSE(res.time)
    for name, (x, z) in recs:
        exact = fluid_bottom_2d(s, sim.dt, x - xs, zs, z, depth, C1, R1, C2, R2, threshold=1e-6)
        err = np.abs(res.receiver(name) - exact).max() / np.abs(exact).max()
        assert err <= 0.03, name


def test_a_layer_of_the_half_space_material_changes_nothing():
    """Layered sediments go through the same averaging: a layer of the half-space's own sand is
    no interface (the traces agree to round-off), a layer of softer mud is a second echo."""
    import dataclasses

    from warpsonar.scene import SedimentLayer

    base = column(0.25 + 0.3 * C1 / (PULSE.max_frequency() * 15), 15)
    same = dataclasses.replace(base, seabed=dataclasses.replace(base.seabed, layers=(SedimentLayer(0.031, SAND),)))
    mud = dataclasses.replace(base, seabed=dataclasses.replace(base.seabed,
                                                                layers=(SedimentLayer(0.031, Fluid(1550.0, 1500.0)),)))
    out, dt = [], None
    for sc in (base, same, mud):
        sim = Simulation(sc, time_step=dt)
        dt = sim.dt
        out.append(sim.run(progress=False).receiver("rx"))
        sim.close()
    peak = np.abs(out[0]).max()
    assert np.abs(out[1] - out[0]).max() <= 1e-12 * peak
    assert np.abs(out[2] - out[0]).max() >= 0.05 * peak
