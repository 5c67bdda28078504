"""Closed pressure-release box: discrete energy, an exact discrete eigenmode, long-run
stability at courant 0.99, and detection of an unstable run."""

import dataclasses

import numpy as np
import pytest

from conftest import make_scene
from warpsonar.scene import FieldSoundSpeed, Water
from warpsonar.solver.simulation import Simulation
from warpsonar.grid.stencils import d2_coefficients, discrete_omega

ORDERS = [2, 4, 6, 8]
NX, NZ, H = 64, 48, 1e-3
SILENT = '{ type = "ricker", frequency = 75e3, amplitude = 0.0 }'   # no source: initial-value runs


def box_scene(order, dtype="float64", courant=0.9, duration=1e-3, receivers=((0.02, 0.017),)):
    return make_scene(x=(0.0, NX * H), z=(0.0, NZ * H), top="pressure-release", bottom="pressure-release",
                      left="pressure-release", right="pressure-release", sources=[(0.03, 0.02, SILENT)],
                      receivers=receivers, grid=f"dx = {H!r}", order=order, courant=courant,
                      dtype=dtype, duration=duration)


def laplacian_pr(p, order, h):
    """Numpy L p on a box with p = 0 on the walls (odd mirror), as ref_energy_box.lap."""
    a = d2_coefficients(order)
    m = order // 2
    q = np.pad(p, m, mode="reflect")
    q[:m, :] *= -1
    q[-m:, :] *= -1
    q[:, :m] *= -1
    q[:, -m:] *= -1
    n0, n1 = p.shape
    out = 2 * a[0] * p
    for j in range(1, m + 1):
        out = out + a[j] * (q[m + j:m + j + n0, m:m + n1] + q[m - j:m - j + n0, m:m + n1]
                            + q[m:m + n0, m + j:m + j + n1] + q[m:m + n0, m - j:m - j + n1])
    out[0, :] = out[-1, :] = out[:, 0] = out[:, -1] = 0.0
    return out / h ** 2


@pytest.mark.parametrize("order", ORDERS)
def test_discrete_energy_is_conserved_with_random_sound_speed(order):
    rng = np.random.default_rng(order)
    base = box_scene(order)
    x = np.arange(NX + 1) * H
    z = np.arange(NZ + 1) * H
    c = 1500.0 + 300.0 * rng.random((NZ + 1, NX + 1))
    scene = dataclasses.replace(base, water=Water(FieldSoundSpeed(x=x, z=z, c=c)))
    sim = Simulation(scene, check_interval=1000)
    steps = 10_000
    sim.steps = steps
    X, Z = np.meshgrid(x, z)
    p0 = np.exp(-((X - 0.4 * NX * H) ** 2 + (Z - 0.5 * NZ * H) ** 2) / (3 * H) ** 2)
    sim.set_initial(p0, p0 * (1 - 1e-3 * rng.random(p0.shape)))
    dt = sim.dt
    energies = []

    def energy(s, n):
        pn1, pn = s.stepper.pressure(), s.stepper.pressure_previous()
        energies.append(0.5 * H * H * np.sum(((pn1 - pn) / dt) ** 2 / c ** 2 - pn1 * laplacian_pr(pn, order, H)))

    sim.run(progress=False, callback=energy)
    sim.close()
    e = np.array(energies)
    assert len(e) == 10
    drift = np.max(np.abs(e / e[0] - 1))
    assert drift <= 1e-10, f"max |E/E0 - 1| = {drift:.2e}"


@pytest.mark.parametrize("order", ORDERS)
def test_box_eigenmode_is_reproduced_and_has_the_discrete_frequency(order):
    m, n = 3, 2
    scene = box_scene(order, courant=0.5, receivers=((0.021, 0.013), (0.05, 0.03)))
    sim = Simulation(scene)
    steps = 5000
    sim.steps = steps
    kx, kz = m * np.pi / (NX * H), n * np.pi / (NZ * H)
    w = discrete_omega(order, (kx, kz), (H, H), 1500.0, sim.dt)
    mode = lambda X, Z: np.sin(kx * X) * np.sin(kz * Z)                   # noqa: E731
    sim.set_initial(mode, lambda X, Z: np.cos(w * sim.dt) * mode(X, Z))
    res = sim.run(progress=False)
    X, Z = np.meshgrid(sim.tile.x_nodes(), sim.tile.z_nodes())
    err = np.max(np.abs(sim.stepper.pressure() - np.cos(steps * w * sim.dt) * mode(X, Z)))
    sim.close()
    assert err <= 1e-8, f"max |p - cos(n w dt) mode| = {err:.2e} after {steps} steps"
    # frequency from a receiver trace: r[k+1] + r[k-1] = 2 cos(w dt) r[k] for a pure mode
    r = res.receiver_pressure[0, :steps + 1]
    cos_wdt = np.sum(r[1:-1] * (r[2:] + r[:-2])) / (2 * np.sum(r[1:-1] ** 2))
    w_meas = np.arccos(cos_wdt) / sim.dt
    assert abs(w_meas / w - 1) <= 1e-6, f"measured w / discrete w - 1 = {w_meas / w - 1:.2e}"
    w_cont = 1500.0 * np.hypot(kx, kz)
    assert abs(w / w_cont - 1) > 10 * abs(w_meas / w - 1)      # the test can tell dispersion apart


@pytest.mark.parametrize("order", ORDERS)
def test_courant_099_stays_bounded_for_10k_steps(order):
    rng = np.random.default_rng(10 + order)
    scene = box_scene(order, dtype="float32", courant=0.99)
    sim = Simulation(scene, check_interval=100)
    sim.steps = 10_000
    noise = rng.standard_normal((NZ + 1, NX + 1))                  # excites the k h = pi modes
    sim.set_initial(noise)
    res = sim.run(progress=False)
    final = np.max(np.abs(sim.stepper.pressure()))
    sim.close()
    assert res.summary.complete, res.summary.message
    assert np.isfinite(final) and final <= 10 * np.max(np.abs(noise))


@pytest.mark.parametrize("order", ORDERS)
def test_courant_above_one_is_refused_naming_the_limit(order):
    from warpsonar.errors import SceneError
    from warpsonar.grid.stencils import cfl_limit

    with pytest.raises(SceneError, match=f"{cfl_limit(order):.4f}"):
        Simulation(box_scene(order), courant=1.01)


def test_unstable_run_is_detected_and_stopped_before_overflow():
    scene = box_scene(4, dtype="float32")
    sim = Simulation(scene, courant=1.05, allow_unstable=True)
    sim.steps = 20_000
    sim.set_initial(np.random.default_rng(0).standard_normal((NZ + 1, NX + 1)))
    res = sim.run(progress=False)
    peak = np.max(np.abs(sim.stepper.pressure()))
    sim.close()
    assert res.summary.status == "blew-up"
    assert "grid.courant" in res.summary.message
    assert res.summary.steps_done < 20_000
    assert np.isfinite(peak)                                     # stopped before float32 overflow
