"""Sediment absorption (dB per wavelength, constant Q) and stiff contrasts run long: plane-wave
decay against the requested loss, and 10⁵ steps with an air-like pocket in water over rock, at
every order, with no growth."""

import numpy as np
import pytest

from warpsonar.grid.media import attenuation_db_per_wavelength, constant_q, loss_tangent
from warpsonar.scene import (Boundary, Circle, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene,
                             SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker, ToneBurst
from warpsonar.solver.simulation import Simulation

PULSE = ToneBurst(75e3, 8)


def test_constant_q_fit_is_flat_over_the_band():
    """Three mechanisms over a decade: the loss stays within 2.5 % of the request (measured
    1.5–1.6 % at the band's edges; a power law of exponent 1 in frequency: constant dB per
    wavelength), and 1/Q matches A/(8.686 π) for small A."""
    for att in (0.1, 0.5, 2.0):
        relax = constant_q(att, (8e3, 100e3))
        f = np.geomspace(8e3, 100e3, 25)
        assert np.abs(attenuation_db_per_wavelength(relax, f) / att - 1).max() <= 0.025
    assert loss_tangent(0.5) == pytest.approx(0.5 / (20 / np.log(10) * np.pi), rel=1e-3)


def decay_per_wavelength(att, ppw=20, wavelengths=6):
    """dB per wavelength between two receivers 6 sediment wavelengths apart in a plane wave
    (a 4-cell rigid-walled column with absorbing ends), from the spectral amplitude at the
    tone burst's centre frequency."""
    h = 1500.0 / (PULSE.max_frequency() * ppw)
    w = 4 * h
    f0 = PULSE.peak_frequency()
    z1 = 0.14
    z2 = z1 + wavelengths * 1700.0 / f0
    scene = Scene(domain=Domain((0.0, w), (0.0, 0.40)), water=Water(1500.0, 1000.0),
                  boundary=Boundary(top="absorbing", bottom="absorbing", left="rigid", right="rigid"),
                  sources=(PointSource((w / 2, 0.05), PULSE, "tx"),),
                  receivers=(Receiver((w / 2, z1), "near"), Receiver((w / 2, z2), "far")),
                  grid=GridSpec(dx=h, order=4, courant=0.5, dtype="float64"), time=TimeSpec(3.4e-4),
                  output=OutputSpec("unused.h5"),
                  seabed=SeabedSpec(FlatSeabed(0.10), kind="fluid", sediment=Fluid(1700.0, 1900.0, att)))
    sim = Simulation(scene)
    res = sim.run(progress=False)
    sim.close()
    amp = [abs(np.sum(res.receiver(n) * np.exp(-2j * np.pi * f0 * res.time))) for n in ("near", "far")]
    return 20 * np.log10(amp[0] / amp[1]) / wavelengths


def test_lossless_sediment_does_not_decay():
    assert abs(decay_per_wavelength(0.0)) <= 0.005


@pytest.mark.parametrize("att", [0.1, 0.5, 2.0])
def test_plane_wave_decay_matches_the_requested_loss(att):
    """Within 5 % of the requested dB/λ (measured +1.1 % at 0.1, +1.3 % at 0.5, +1.7 % at 2 dB/λ, 20 PPW)."""
    assert decay_per_wavelength(att) == pytest.approx(att, rel=0.05)


def stiff_box(order, n=40, h=1e-3):
    """A closed box (p = 0 top, rigid sides and bottom): water with an air-like pocket
    (340 m/s, 1.2 kg/m³) over rock (5000 m/s, 2700 kg/m³), float64."""
    L = n * h
    return Scene(domain=Domain((0.0, L), (0.0, L)), water=Water(1500.0, 1000.0),
                 boundary=Boundary(top="pressure-release", bottom="rigid", left="rigid", right="rigid"),
                 sources=(PointSource((0.3 * L, 0.2 * L), Ricker(40e3, amplitude=0.0), "silent"),),
                 receivers=(Receiver((0.7 * L, 0.3 * L), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=0.95, dtype="float64"), time=TimeSpec(1.0),
                 output=OutputSpec("unused.h5"),
                 seabed=SeabedSpec(FlatSeabed(0.6 * L + 0.3 * h), kind="fluid", sediment=Fluid(5000.0, 2700.0)),
                 objects=(Circle((0.5 * L, 0.35 * L), 0.12 * L + 0.2 * h, Fluid(340.0, 1.2), name="air"),))


@pytest.mark.slow
@pytest.mark.parametrize("order", [2, 4, 6, 8])
def test_stiff_contrasts_run_100k_steps_without_growth(order):
    """Random initial data, 10⁵ steps at courant 0.95 of the operator's bound: max |p| stays
    bounded by its early values (the discrete energy is conserved: tests/kernels)."""
    scene = stiff_box(order)
    sim = Simulation(scene, check_interval=0)
    k = sim.medium.k_unrelaxed
    assert k.min() <= 1.2 * 340.0 ** 2 * 1.01 and k.max() >= 2700 * 5000.0 ** 2 * 0.99    # air and rock
    rng = np.random.default_rng(order)
    sim.set_initial(rng.standard_normal(sim.tile.shape))
    peaks = []
    for k in range(100):
        for _ in range(1000):
            sim.stepper.step()
        peaks.append(sim.stepper.max_abs())
    sim.close()
    peaks = np.array(peaks)
    assert np.all(np.isfinite(peaks))
    assert peaks[-10:].max() <= 1.5 * peaks[:10].max()
    slope = np.polyfit(np.arange(100), np.log(peaks), 1)[0]
    assert slope <= 1e-3                              # per 1000 steps: no exponential growth


@pytest.mark.slow
@pytest.mark.parametrize("order", [2, 4, 8])
def test_absorbing_edges_through_a_lossy_sediment_stay_quiet_for_100k_steps(order):
    """Absorbing layers on every side, crossing the water–sediment interface; a lossy sediment
    (0.5 dB/λ) and a rigid cylinder half buried in it; a pulse, then 10⁵ steps (float32): the
    field decays by 10³ or more and does not grow late (log max |p| slope ≤ 0 over the last half)."""
    n, h = 60, 1e-3
    L = n * h
    scene = Scene(domain=Domain((0.0, L), (0.0, L)), water=Water(1500.0, 1000.0),
                  boundary=Boundary(top="absorbing", bottom="absorbing", left="absorbing", right="absorbing"),
                  sources=(PointSource((0.3 * L, 0.3 * L), Ricker(75e3), "tx"),), receivers=(Receiver((0.7 * L, 0.3 * L), "rx"),),
                  grid=GridSpec(dx=h, order=order, courant=0.9, dtype="float32"), time=TimeSpec(1.0),
                  output=OutputSpec("unused.h5"),
                  seabed=SeabedSpec(FlatSeabed(0.6 * L), kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5)),
                  objects=(Circle((0.55 * L, 0.6 * L), 0.08 * L, "rigid", name="cylinder"),))
    sim = Simulation(scene, check_interval=0)
    assert sim.medium.mechanisms == 3 and sim.stepper.strips
    peaks = []
    for k in range(100):
        for _ in range(1000):
            sim.stepper.step()
        peaks.append(sim.stepper.max_abs())
    sim.close()
    peaks = np.array(peaks)
    assert np.all(np.isfinite(peaks))
    assert peaks[-1] <= 1e-3 * peaks.max()
    late = np.log(np.maximum(peaks[50:], 1e-300))
    assert np.polyfit(np.arange(50), late, 1)[0] <= 0.0
