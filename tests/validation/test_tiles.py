"""Tiles: a single-tile layout is the core solver; a stack of tiles with
refinement ratios 2, 3 and 4 and mixed orders conserves the coupled discrete energy; a tone
burst crosses a 1:3 interface with a small reflection and the fine run's transmitted wave."""

import numpy as np
import pytest

from warpsonar.solver.energy import tiled_energy
from warpsonar.coupling.layout import parse_layout
from warpsonar.errors import SceneError
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker, ToneBurst
from warpsonar.solver.simulation import Simulation
from warpsonar.coupling.tiled import COUPLING_MARGIN, place, tile_sides, weighted_media
from warpsonar.solver.coupled import coupled_time_step_limit


def box(L=0.048, D=0.096, sides="pressure-release", dx=1e-3, order=4, duration=1.0, source=None, receivers=None):
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom="pressure-release", left=sides, right=sides),
                 sources=(source or PointSource((0.3 * L, 0.2 * D), Ricker(40e3, amplitude=0.0), "s"),),
                 receivers=receivers or (Receiver((0.7 * L, 0.2 * D), "r"),),
                 grid=GridSpec(dx=dx, order=order, courant=0.5, dtype="float64"), time=TimeSpec(duration),
                 output=OutputSpec("unused.h5"))


def stack(hc, oc, r, of, zi=0.06, L=0.048, D=0.096):
    return parse_layout(f"[[tile]]\nname = 'coarse'\nx = [0.0, {L}]\nz = [0.0, {zi}]\ndx = {hc!r}\norder = {oc}\n"
                        f"[[tile]]\nname = 'fine'\nx = [0.0, {L}]\nz = [{zi}, {D}]\ndx = {hc / r!r}\norder = {of}\n")


def random_start(ts, rng):
    """Random pⁿ = pⁿ⁻¹ on every tile's unknowns (0 on the band, edge rows and p = 0 sides)."""
    for st, fa in zip(ts.steppers, ts.coupling.factors):
        p0 = rng.standard_normal(st.tile.shape) * (fa.node > 0)[:, None]
        if st._sign_list[2] < 0:
            p0[:, 0] = 0.0
        if st._sign_list[3] < 0:
            p0[:, -1] = 0.0
        p0[0] = p0[-1] = 0.0
        st.set_fields(p0, p0)


def test_a_single_tile_layout_is_the_core_solver():
    src = PointSource((0.02, 0.03), Ricker(75e3), "tx")
    sc = box(L=0.05, D=0.05, dx=5e-4, source=src, receivers=(Receiver((0.035, 0.02), "r"),), duration=4e-5)
    lay = parse_layout("[[tile]]\nx = [0.0, 0.05]\nz = [0.0, 0.05]\ndx = 5e-4\norder = 4\n")
    a = Simulation(sc, lay).run(progress=False)
    sim = Simulation(sc)
    b = sim.run(progress=False)
    sim.close()
    assert np.abs(b.receiver_pressure).max() > 0
    assert np.array_equal(a.receiver_pressure, b.receiver_pressure)


@pytest.mark.parametrize("hc, oc, r, of, sides", [(3e-3, 4, 3, 4, "pressure-release"), (2e-3, 8, 2, 4, "pressure-release"),
                                                  (4e-3, 4, 4, 2, "pressure-release"), (3e-3, 6, 3, 8, "pressure-release"),
                                                  (1e-3, 8, 1, 8, "pressure-release"), (1e-3, 8, 1, 4, "pressure-release"),
                                                  (3e-3, 4, 3, 4, "rigid"), (2e-3, 8, 2, 4, "rigid"),
                                                  (4e-3, 4, 4, 2, "rigid"), (3e-3, 6, 3, 8, "rigid")])
def test_coupled_energy_is_conserved(hc, oc, r, of, sides):
    """Random data in a closed box of a coarse over a fine tile, float64, 2000 steps (ratio 1:
    a copy edge for one order, the blended interface for two). Rigid left and right sides: the
    scatter carries the trapezoid's column weights (without them the energy drifts 4e-4–3e-2)."""
    ts = Simulation(box(sides=sides), stack(hc, oc, r, of), check_interval=0)
    random_start(ts, np.random.default_rng(r + oc))
    ts.step()
    e0 = tiled_energy(ts)
    for _ in range(2000):
        ts.step()
    assert e0 > 0 and abs(tiled_energy(ts) / e0 - 1) <= 1e-10
    ts.close()


def numpy_model():
    """benchmarks/interface_model.py as a module (the interface's design and its 2-D tests)."""
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "interface_model.py"
    spec = importlib.util.spec_from_file_location("interface_model", path)
    P = sys.modules.setdefault("interface_model", importlib.util.module_from_spec(spec))
    if not hasattr(P, "Stack2D"):
        spec.loader.exec_module(P)
    return P


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["L-corner", "fine patch"])
def test_the_corner_designs_reflect_below_35_db(kind):
    """The two corners the solver does not couple yet, as the numpy model builds them (Corner2D:
    the L of fine tiles around a coarse corner, one-sided band; Patch2D: a fine patch's corner
    in a coarse L, centred band): a pulse near the corner at 10 coarse points per wavelength,
    gated against the uniform fine run, ≤ −35 dB at every receiver (measured −47.3 to −50.0 and
    −68.9 to −82.8 dB), and the closed box's energy conserved over 2000 steps."""
    P = numpy_model()
    if kind == "L-corner":
        res, box_ = P.corner(10, 3, 4, 4), P.Corner2D(1.0, 2, 4, 2, 20.0, 20.0, 12.0, 12.0)
    else:
        res, box_ = P.patch(10, 2, 8, 4), P.Patch2D(1.0, 2, 8, 4, 20.0, 20.0, 8.0, 12.0)
    assert max(res["R"]) <= -35.0
    assert P.energy_test(box_, 2000)["drift"] <= 1e-12


@pytest.mark.parametrize("hc, oc, r, of", [(3e-3, 4, 3, 4), (4e-3, 4, 4, 2)])
def test_the_coupled_step_is_the_numpy_models_operator(hc, oc, r, of):
    """One step of the solver from pⁿ = pⁿ⁻¹ = x (random unknowns, p = 0 box, float64) gives
    x − Δt² W⁻¹A x with the W⁻¹A that benchmarks/interface_model.py assembles as a sparse
    matrix from the same tables (Stack2D, its own lattice maps): the fills, the scatters, the
    folded weights and the band's fine rows all as designed (measured 3e-16–7e-16)."""
    P = numpy_model()
    L, D, zi = 0.048, 0.096, 0.06
    ts = Simulation(box(L=L, D=D), stack(hc, oc, r, of, zi=zi, L=L, D=D), check_interval=0)
    S = P.Stack2D(L, [P.Tile(hc, oc, 0.0, zi), P.Tile(hc / r, of, zi, D)], periodic=False)
    u = np.random.default_rng(1).standard_normal(S.n)
    fields = [np.zeros(st.tile.shape) for st in ts.steppers]
    where = []
    for k, (x, z, ti) in enumerate(S.pos):
        t = ts.tiles[int(ti)]
        i, j = int(round((x - t.x[0]) / t.dx)), int(round((z - t.z[0]) / t.dz))
        fields[int(ti)][j, i] = u[k]
        where.append((int(ti), j, i))
    for st, f in zip(ts.steppers, fields):
        st.clock.fill_(1 << 30)                  # the source silent
        st.set_fields(f, f)
    ts.step()
    out = [st.pressure() for st in ts.steppers]
    got = np.array([(u[k] - out[ti][j, i]) / ts.dt ** 2 for k, (ti, j, i) in enumerate(where)])
    want = -(S.operator() @ u) * 1500.0 ** 2      # the numpy model's operator is for c = 1
    ts.close()
    assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()


@pytest.mark.parametrize("hc, oc, r, of, sides", [(3e-3, 4, 3, 4, "pressure-release"), (2e-3, 8, 2, 4, "pressure-release"),
                                                  (4e-3, 4, 4, 2, "pressure-release"), (3e-3, 6, 3, 8, "pressure-release"),
                                                  (1e-3, 8, 1, 8, "pressure-release"), (2e-3, 8, 2, 4, "rigid")])
def test_the_coupled_limit_is_not_below_the_tiles_own(hc, oc, r, of, sides):
    """Power iteration on the coupled operator (3000 iterations, converged to 1e-6 here): the
    interface adds no mode above the tiles' own bounds, so Δt = courant × the smallest bound is
    stable for courant ≤ COUPLING_MARGIN. Measured 1.039–1.058 × the bound at ratios 2–4 (the
    fine row r cells from the edge, which the band's centred interpolation reads, has
    W = 0.79–0.91 and sets the fine tile's bound; the one-sided band of before gave
    1.0006–1.0013, with a coupled limit 0.2–5 % higher), 1.0006 for a copy band (ratio 1)."""
    sc = box(sides=sides)
    ts = Simulation(sc, stack(hc, oc, r, of), check_interval=0)
    _, limits = weighted_media(sc, ts.coupling)
    ratio = coupled_time_step_limit(ts, iterations=3000) / min(limits)
    ts.close()
    assert 1.0 <= ratio <= (1.01 if r == 1 else 1.07)
    assert COUPLING_MARGIN < 1.0


@pytest.mark.parametrize("order, sides, time_order", [(4, "absorbing", 2), (8, "absorbing", 2), (4, "rigid", 2),
                                                      (6, "absorbing", 4), (8, "rigid", 4)])
def test_tiles_of_one_spacing_and_order_are_the_single_tile(order, sides, time_order):
    """Four tiles at 1 mm and one order (copy edges: 2·halo − 1 rows each way), absorbing sides
    and bottom crossing every edge (or rigid sides), a fluid seabed in the last tile, float32,
    one and two workers: bit-identical to the scene on one tile (the variable-density operator);
    with time order 4 too at orders 6 and 8 (the correction's s computed on the ghost rows as the
    neighbour computes it)."""
    sc = Scene(domain=Domain((0.0, 0.048), (0.0, 0.12)), water=Water(1500.0),
               boundary=Boundary(top="pressure-release", bottom="absorbing", left=sides, right=sides),
               seabed=SeabedSpec(FlatSeabed(0.1), kind="fluid", sediment=Fluid(1700.0, 1900.0)),
               sources=(PointSource((0.021, 0.03), Ricker(75e3), "s"),),
               receivers=(Receiver((0.03, 0.02), "a"), Receiver((0.017, 0.06), "b"), Receiver((0.025, 0.105), "c")),
               grid=GridSpec(dx=1e-3, order=order, courant=0.5, dtype="float32", time_order=time_order),
               time=TimeSpec(6e-5), output=OutputSpec("unused.h5"))
    lay = parse_layout("".join(f"[[tile]]\nx = [0.0, 0.048]\nz = [{z0}, {z1}]\ndx = 1e-3\norder = {order}\n"
                               for z0, z1 in [(0.0, 0.03), (0.03, 0.05), (0.05, 0.09), (0.09, 0.12)]))
    one = None
    for threads in (1, 2):
        ts = Simulation(sc, lay, threads=threads)
        assert all(e.copy for e in ts.coupling.edges)
        if one is None:                      # Δt as the tiles take it (equal to 1e-15: another sum order)
            sim = Simulation(sc, variable_density=True, time_step=ts.dt)
            one = sim.run(progress=False)
            rows_of_one = sim.stepper.tile.shape[0]
            sim.close()
            assert np.abs(one.receiver_pressure).max() > 0
        # the updates skip the ghost rows: the rows they compute are the one tile's, once each
        assert [st.rows for st in ts.steppers] == list(ts.coupling.update_rows)
        assert sum(hi - lo for lo, hi in ts.coupling.update_rows) == rows_of_one
        r = ts.run(progress=False)
        ts.close()
        assert np.array_equal(r.receiver_pressure, one.receiver_pressure)


@pytest.mark.parametrize("sides", ["pressure-release", "rigid"])
def test_a_source_in_the_blend_is_the_fine_runs(sides):
    """A 12 kHz Ricker source one coarse cell above a 1:3 edge (3 mm order 4 over 1 mm order 4),
    where the coarse nodes' interface weights W differ most from 1, receivers in the fine tile
    by the side (pressure-release or rigid) and by the edge, 1980 steps: the traces of the
    uniform 1 mm run to 0.1 % of their peak (measured 0.007–0.018 %). The source's weights are
    divided by W (W ü = −A u + f; W = 1.05 on its row); without that this source was 33 % too
    strong with the one-sided band, where W was 1.33 there. (A receiver in the coarse tile sees
    its 3 mm dispersion: 0.8 % 6 mm from the source.)"""
    src = PointSource((0.006, 0.057), Ricker(12e3), "s")
    recs = (Receiver((0.003, 0.075), "fine, by the side"), Receiver((0.024, 0.062), "fine, by the edge"))
    sc = box(sides=sides, source=src, receivers=recs, duration=4e-4)
    ts = Simulation(sc, stack(3e-3, 4, 3, 4), check_interval=0)
    k, st = place(ts.coupling, tile_sides(sc.boundary, 2), src.position, sc.grid.interpolation, "s", source=True)
    assert k == 0 and abs(ts.coupling.factors[0].node[st.rows] - 1).max() > 0.04     # the source's W is not 1
    a = ts.run(progress=False)
    ts.close()
    sim = Simulation(sc, variable_density=True, time_step=ts.dt)
    b = sim.run(progress=False)
    sim.close()
    peak = np.abs(b.receiver_pressure).max(axis=1)
    assert peak.min() > 0
    assert (np.abs(a.receiver_pressure - b.receiver_pressure).max(axis=1) / peak).max() <= 1e-3


def test_a_t_junction_of_one_kind_is_the_straight_edge():
    """A coarse tile (3 mm, order 4) over two fine tiles side by side (1 mm, order 4): the two
    run as one array, so the T-junction is the straight 1:3 edge of the stack, bit for bit,
    with rigid sides and a source in the fine tiles next to their shared edge."""
    src = PointSource((0.023, 0.07), Ricker(40e3), "s")
    recs = (Receiver((0.01, 0.03), "coarse"), Receiver((0.026, 0.065), "fine, right"),
            Receiver((0.012, 0.08), "fine, left"))
    sc = box(sides="rigid", source=src, receivers=recs, duration=1e-4)
    tee = parse_layout("[[tile]]\nname = 'coarse'\nx = [0.0, 0.048]\nz = [0.0, 0.06]\ndx = 3e-3\norder = 4\n"
                       "[[tile]]\nname = 'left'\nx = [0.0, 0.024]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n"
                       "[[tile]]\nname = 'right'\nx = [0.024, 0.048]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n")
    runs = []
    for lay in (tee, stack(3e-3, 4, 3, 4)):
        ts = Simulation(sc, lay, check_interval=0)
        runs.append((ts.members, [t.name for t in ts.tiles], ts.run(progress=False)))
        ts.close()
    (members, names, a), (_, _, b) = runs
    assert members == (("coarse",), ("left", "right")) and names == ["coarse", "left+right"]
    assert np.abs(b.receiver_pressure).max() > 0
    assert np.array_equal(a.receiver_pressure, b.receiver_pressure)


def test_a_grid_of_tiles_of_one_kind_is_the_single_tile():
    """Four 1 mm order-4 tiles in two rows and two columns, absorbing sides and bottom: each row
    runs as one array, the rows meet at a copy edge, and the run is the one tile's, bit for bit."""
    sc = Scene(domain=Domain((0.0, 0.048), (0.0, 0.06)), water=Water(1500.0),
               boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing"),
               sources=(PointSource((0.021, 0.03), Ricker(75e3), "s"),),
               receivers=(Receiver((0.03, 0.02), "a"), Receiver((0.017, 0.045), "b")),
               grid=GridSpec(dx=1e-3, order=4, courant=0.5, dtype="float32"), time=TimeSpec(4e-5),
               output=OutputSpec("unused.h5"))
    lay = parse_layout("".join(f"[[tile]]\nx = [{x0}, {x1}]\nz = [{z0}, {z1}]\ndx = 1e-3\norder = 4\n"
                               for z0, z1 in [(0.0, 0.03), (0.03, 0.06)] for x0, x1 in [(0.0, 0.018), (0.018, 0.048)]))
    ts = Simulation(sc, lay)
    assert ts.members == (("tile0", "tile1"), ("tile2", "tile3")) and all(e.copy for e in ts.coupling.edges)
    a = ts.run(progress=False)
    ts.close()
    sim = Simulation(sc, variable_density=True, time_step=ts.dt)
    b = sim.run(progress=False)
    sim.close()
    assert np.abs(b.receiver_pressure).max() > 0
    assert np.array_equal(a.receiver_pressure, b.receiver_pressure)


def test_a_copy_edge_refuses_a_tile_thinner_than_its_rows():
    lay = parse_layout("[[tile]]\nname = 'top'\nx = [0.0, 0.048]\nz = [0.0, 0.05]\ndx = 1e-3\norder = 8\n"
                       "[[tile]]\nname = 'thin'\nx = [0.0, 0.048]\nz = [0.05, 0.056]\ndx = 1e-3\norder = 8\n"
                       "[[tile]]\nname = 'bottom'\nx = [0.0, 0.048]\nz = [0.056, 0.096]\ndx = 1e-3\norder = 8\n")
    with pytest.raises(SceneError, match="tile 'thin' is 6 cells thick: .*a copy of 7 rows each way.* at least 8"):
        Simulation(box(), lay)


def test_a_tile_between_two_edges_refuses_to_let_their_maps_meet():
    """A 2 mm tile between a 4 mm tile above (it is the fine side: the band reads its rows 2
    and 4) and a 1 mm tile below (the coarse side: its rows 1–10 are read and written): 13
    cells are too few, 15 are enough."""
    lay = lambda z: parse_layout(f"[[tile]]\nname = 'c'\nx = [0.0, 0.048]\nz = [0.0, 0.08]\ndx = 4e-3\norder = 8\n"
                                 f"[[tile]]\nname = 'm'\nx = [0.0, 0.048]\nz = [0.08, {z}]\ndx = 2e-3\norder = 4\n"
                                 f"[[tile]]\nname = 'f'\nx = [0.0, 0.048]\nz = [{z}, 0.14]\ndx = 1e-3\norder = 2\n")
    with pytest.raises(SceneError, match=r"tile 'm' is 13 cells thick: its edges with tiles 'c' and 'f' reach 4 and "
                                         r"10 of its rows, which must not meet: it needs at least 15 cells"):
        Simulation(box(D=0.14), lay(0.106))
    Simulation(box(D=0.14), lay(0.11)).close()


@pytest.mark.slow
def test_three_tiles_ratios_2_and_4_mixed_orders_100k_steps():
    """Coarse (order 8) over medium (ratio 2, order 4) over fine (ratio 2 again: 4 overall, order 2),
    random data, 10⁵ steps: the energy stays to 1e-10 and max |p| does not grow."""
    lay = parse_layout("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.08]\ndx = 4e-3\norder = 8\n"
                       "[[tile]]\nx = [0.0, 0.048]\nz = [0.08, 0.128]\ndx = 2e-3\norder = 4\n"
                       "[[tile]]\nx = [0.0, 0.048]\nz = [0.128, 0.16]\ndx = 1e-3\norder = 2\n")
    ts = Simulation(box(D=0.16), lay, check_interval=0)
    random_start(ts, np.random.default_rng(5))
    ts.step()
    e0 = tiled_energy(ts)
    peaks = []
    for _ in range(100):
        for _ in range(1000):
            ts.step()
        peaks.append(ts.max_abs())
    assert abs(tiled_energy(ts) / e0 - 1) <= 1e-10
    slope = np.polyfit(np.arange(100), np.log(peaks), 1)[0]
    assert slope <= 1e-3 and max(peaks[-10:]) <= 2 * max(peaks[:10])
    ts.close()


PULSE = ToneBurst(75e3, 8)


def crossing(ppw_c, oc=4, of=4, r=3, below=6, transmit=False):
    """A tone burst from the coarse tile (order ``oc``, ``ppw_c`` points per wavelength) across a
    straight 1:``r`` edge into the fine one (order ``of``), absorbing sides, float64, against the
    same scene on one uniform fine tile (the variable-density operator, the same Δt). Returns the
    reflection level (dB re the incident peak, at a receiver 3 λ above the edge) and the
    transmitted wave's max |error| / peak ``below`` λ under the edge."""
    lam = 1500.0 / PULSE.max_frequency()
    H = lam / ppw_c
    h = H / r
    snap = lambda v: round(v / H) * H
    W, zi = snap(8 * lam), snap(9 * lam)
    D = zi + snap((below + 2) * lam)
    src = (snap(W / 2), snap(3 * lam))
    recs = (Receiver((src[0], snap(6 * lam)), "above"), Receiver((src[0], zi + snap(below * lam)), "below"))
    sc = Scene(domain=Domain((0.0, W), (0.0, D)), water=Water(1500.0),
               boundary=Boundary(top="absorbing", bottom="absorbing", left="absorbing", right="absorbing"),
               sources=(PointSource(src, PULSE, "tx"),), receivers=recs,
               grid=GridSpec(dx=h, order=of, courant=0.5, dtype="float64"),
               time=TimeSpec((zi + below * lam - src[1] + 2 * lam) / 1500.0 + 1.2e-4), output=OutputSpec("unused.h5"))
    lay = parse_layout(f"[[tile]]\nx = [0.0, {W!r}]\nz = [0.0, {zi!r}]\ndx = {H!r}\norder = {oc}\n"
                       f"[[tile]]\nx = [0.0, {W!r}]\nz = [{zi!r}, {D!r}]\ndx = {h!r}\norder = {of}\n")
    ts = Simulation(sc, lay)
    rt = ts.run(progress=False)
    ts.close()
    fine = Simulation(sc, variable_density=True, time_step=rt.summary.dt)
    rf = fine.run(progress=False)
    fine.close()
    inc = rf.receiver("above")
    refl = 20 * np.log10(np.abs(rt.receiver("above") - inc).max() / np.abs(inc).max())
    trans = np.abs(rt.receiver("below") - rf.receiver("below")).max() / np.abs(rf.receiver("below")).max()
    return refl, trans


@pytest.mark.slow
def test_interface_reflection_at_10_and_20_ppw():
    """Coarse order 4, fine order 4, ratio 3: ≤ −40 dB at 15 PPW (measured −52.9 dB in a larger
    domain), and ≥ 12 dB better at 20 than at 10 PPW (measured −38.8 → −62.8 dB)."""
    r10, _ = crossing(10)
    r20, _ = crossing(20)
    assert r20 <= -40.0
    assert r20 <= r10 - 12.0

