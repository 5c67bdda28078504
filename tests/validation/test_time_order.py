"""Time order 4 (the leapfrog with its modified-equation correction, kernels/correction.py):
fourth-order convergence in time against the exact frequency of a box mode, the exact discrete
dispersion relation of the corrected scheme, a conserved discrete energy on one tile and on a
stack of tiles, and the tiled path of one tile equal to the core solver."""

import dataclasses
import math

import numpy as np
import pytest

from warpsonar.solver.energy import discrete_energy, tiled_energy
from warpsonar.coupling.layout import parse_layout
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation
from warpsonar.grid.stencils import d2_coefficients, staggered_coefficients
from warpsonar.grid.correction import correction_order

C = 1500.0
L, D = 0.064, 0.048


def box(h, order=8, time_order=4, courant=0.8, sides="pressure-release", seabed=None, duration=1.0, depth=D):
    return Scene(domain=Domain((0.0, L), (0.0, depth)), water=Water(C),
                 boundary=Boundary(top="pressure-release", bottom="pressure-release", left=sides, right=sides),
                 sources=(PointSource((0.3 * L, 0.3 * D), Ricker(40e3, amplitude=0.0), "s"),),
                 receivers=(Receiver((0.7 * L, 0.6 * D), "r"),), seabed=seabed,
                 grid=GridSpec(dx=h, order=order, courant=courant, dtype="float64", time_order=time_order),
                 time=TimeSpec(duration), output=OutputSpec("unused.h5"))


def one_step_cosine(h, time_order):
    """cos(ω̃ Δt) of the (1, 1) mode of a pressure-release box, from one step of the solver
    (the mode is an eigenvector of the operator and of the correction, whose Laplacian's odd
    images beyond the pressure-release sides the pass writes: a₊ + a₋ = 2 cos(ω̃Δt) a₀), the step
    Δt, and the semi-discrete prediction 1 − (Δt² λ − Δt⁴ λ_c²/12 [time order 4]) / 2, λ_c the
    mode's eigenvalue of the correction's Laplacian."""
    sim = Simulation(box(h, time_order=time_order), check_interval=0)
    t = sim.tile
    X, Z = np.meshgrid(t.x_nodes(), t.z_nodes())
    mode = np.sin(np.pi * X / L) * np.sin(np.pi * Z / D)
    st = sim.stepper
    st.set_fields(mode, mode)
    st.step()
    a1 = float(np.sum(st.pressure() * mode) / np.sum(mode * mode))
    dt = sim.dt
    beta = staggered_coefficients(t.order)
    a = d2_coefficients(correction_order(t.order))
    lam = lam_c = 0.0
    for k, hh in ((np.pi / L, t.dx), (np.pi / D, t.dz)):
        lam += (2 * sum(b * math.sin((m - 0.5) * k * hh) for m, b in enumerate(beta, 1)) / hh) ** 2
        lam_c -= (a[0] + 2 * sum(a[m] * math.cos(m * k * hh) for m in range(1, len(a)))) / hh ** 2
    lam, lam_c = C * C * lam, C * C * lam_c
    mu = dt * dt * lam - (dt ** 4 * lam_c ** 2 / 12 if time_order == 4 else 0.0)
    sim.close()
    return (a1 + 1.0) / 2.0, dt, 1.0 - mu / 2.0


def test_the_correction_is_fourth_order_in_time():
    """Joint refinement at courant 0.8 (order 8 in space: its error is below 1e-11 here): the
    frequency error of the leapfrog falls as h², the corrected scheme's as h⁴, and the
    corrected one is over 300 times smaller."""
    omega = C * math.pi * math.hypot(1 / L, 1 / D)
    errors = {2: [], 4: []}
    for h in (2e-3, 1e-3, 5e-4):
        for to in (2, 4):
            cos, dt, predicted = one_step_cosine(h, to)
            assert abs(cos - predicted) <= 1e-13          # the scheme is the one the docstring writes
            errors[to].append(abs(math.acos(cos) / dt - omega) / omega)
    leap, corr = np.array(errors[2]), np.array(errors[4])
    order_leap = np.log2(leap[:-1] / leap[1:])
    order_corr = np.log2(corr[:-1] / corr[1:])
    assert np.all(np.abs(order_leap - 2) < 0.05), order_leap
    assert np.all(np.abs(order_corr - 4) < 0.2), order_corr
    assert np.all(corr * 300 < leap), (leap, corr)


def random_start(stepper, rng, sides, live=1.0):
    """Random pⁿ = pⁿ⁻¹ on a stepper's nodes (times ``live``), 0 on the pressure-release sides."""
    p0 = rng.standard_normal(stepper.tile.shape) * live
    p0[0] = p0[-1] = 0.0
    if sides == "pressure-release":
        p0[:, 0] = p0[:, -1] = 0.0
    stepper.set_fields(p0, p0)


def drift(step, energy, steps: int) -> tuple[float, float]:
    """(E after one step, |E/E₀ − 1| after ``steps`` more)."""
    step()
    e0 = energy()
    for _ in range(steps):
        step()
    return e0, abs(energy() / e0 - 1)


SEABED = SeabedSpec(FlatSeabed(0.55 * D + 0.3e-3), kind="fluid", sediment=Fluid(1700.0, 1900.0))


@pytest.mark.parametrize("order, sides, seabed", [(4, "rigid", None), (8, "pressure-release", SEABED),
                                                  (4, "rigid", SEABED), (2, "pressure-release", None)])
def test_the_corrected_energy_is_conserved(order, sides, seabed):
    """Random data in a closed box, float64, 3000 steps at courant 0.9: the energy with the
    correction's term (energy.correction_energy; without it the sum varies by 7 %) is conserved."""
    sim = Simulation(box(1e-3, order=order, courant=0.9, sides=sides, seabed=seabed), check_interval=0)
    st = sim.stepper
    assert st._corr is not None and st._corr.nodes > 0.3 * sim.tile.cells
    random_start(st, np.random.default_rng(order), sides)
    e0, moved = drift(st.step, lambda: discrete_energy(st), 3000)
    assert e0 > 0 and moved <= 1e-10
    sim.close()


def stack(hc, oc, r, of, zi=0.06, depth=0.096):
    return parse_layout(f"[[tile]]\nname = 'coarse'\nx = [0.0, {L}]\nz = [0.0, {zi}]\ndx = {hc!r}\norder = {oc}\n"
                        f"[[tile]]\nname = 'fine'\nx = [0.0, {L}]\nz = [{zi}, {depth}]\ndx = {hc / r!r}\norder = {of}\n"
                        "time_order = 2\n")


@pytest.mark.parametrize("hc, oc, r, of, sides, zi, depth", [(2e-3, 8, 2, 4, "rigid", 0.06, 0.096),
                                                             (4e-3, 4, 4, 4, "pressure-release", 0.096, 0.144),
                                                             (1e-3, 4, 1, 4, "pressure-release", 0.03, 0.048),
                                                             (1e-3, 8, 1, 8, "rigid", 0.03, 0.048)])
def test_a_stack_with_a_corrected_tile_conserves_energy(hc, oc, r, of, sides, zi, depth):
    """The upper tile of time order 4 (the scene's), the lower one 2 (its layout's key): the
    correction runs on the upper tile's unknowns, those the interface weights among them, and
    the coupled energy is conserved; at a copy edge (ratio 1, one order) too, whether the
    correction stops short of it (order 4: three copied rows) or reads the copies (order 8)."""
    ts = Simulation(box(1e-3, sides=sides, depth=depth), stack(hc, oc, r, of, zi, depth), check_interval=0)
    coarse, fine = ts.steppers
    assert coarse.tile.time_order == 4 and fine.tile.time_order == 2 and fine._corr is None
    node = np.broadcast_to(np.asarray(ts.coupling.factors[0].node)[:, None], coarse.tile.shape)
    on = coarse._corr.tg != 0
    assert coarse._corr.nodes > 0 and np.all(ts.coupling.owned(0)[on])
    assert np.any(node[on] != 1.0) == (r > 1)
    rng = np.random.default_rng(r)
    for st, fa in zip(ts.steppers, ts.coupling.factors):
        random_start(st, rng, sides, (fa.node > 0)[:, None])
    e0, moved = drift(ts.step, lambda: tiled_energy(ts), 2000)
    assert e0 > 0 and moved <= 1e-10
    ts.close()


def test_one_tile_of_time_order_4_through_the_tiled_path_is_the_core_solver():
    sc = dataclasses.replace(box(1e-3, order=4, seabed=SEABED, duration=4e-5),
                             sources=(PointSource((0.02, 0.012), Ricker(75e3), "tx"),))
    lay = parse_layout(f"[[tile]]\nx = [0.0, {L}]\nz = [0.0, {D}]\ndx = 1e-3\norder = 4\n")
    ts = Simulation(sc, lay)
    assert ts.tiles[0].time_order == 4 and ts.stepper._corr is not None
    a = ts.run(progress=False)
    sim = Simulation(sc)
    b = sim.run(progress=False)
    sim.close()
    assert np.abs(b.receiver_pressure).max() > 0
    assert np.array_equal(a.receiver_pressure, b.receiver_pressure)


def test_tiles_that_run_as_one_array_need_one_time_order():
    """Tiles of one kind side by side (joined into one array) and the coarse tiles around a
    fine patch (one array) are refused, naming the tiles, when their time orders differ."""
    from warpsonar.errors import SceneError

    t = lambda n, x, z, dx, to="": (f"[[tile]]\nname = '{n}'\nx = {list(x)}\nz = {list(z)}\ndx = {dx}\norder = 4\n"
                                     + (f"time_order = {to}\n" if to else ""))
    side_by_side = parse_layout(t("water", (0.0, L), (0.0, 0.03), 1e-3) + t("a", (0.0, 0.032), (0.03, D), 1e-3, 2)
                                + t("b", (0.032, L), (0.03, D), 1e-3))
    with pytest.raises(SceneError, match="tiles 'a' \\(time order 2\\) and 'b' \\(time order 4\\) have one spacing "
                                         "and order and meet along their whole side"):
        Simulation(box(1e-3, order=4), side_by_side)
    around = parse_layout(t("top", (0.0, 0.096), (0.0, 0.048), 3e-3, 2) + t("west", (0.0, 0.036), (0.048, 0.096), 3e-3)
                          + t("patch", (0.036, 0.066), (0.048, 0.096), 1e-3)
                          + t("east", (0.066, 0.096), (0.048, 0.096), 3e-3))
    sc = dataclasses.replace(box(1e-3, order=4), domain=Domain((0.0, 0.096), (0.0, 0.096)))
    with pytest.raises(SceneError, match="have different time orders: they run as one array"):
        Simulation(sc, around)
