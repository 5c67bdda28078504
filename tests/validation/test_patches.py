"""Fine patches in a coarse tile (warpsonar/coupling/patches.py): vertical edges and corners in the solver,
against the numpy model's independently assembled operator, the discrete energy, the uniform fine
run and each other (the CPU row and cell forms, one and two workers)."""

import dataclasses

import numpy as np
import pytest

from warpsonar.solver.energy import tiled_energy
from warpsonar.errors import SceneError
from warpsonar.coupling.layout import parse_layout
from warpsonar.coupling.mosaic import Mosaic
from warpsonar.scene import Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene, TimeSpec, Water
from warpsonar.scene.signals import Ricker, ToneBurst
from warpsonar.solver.simulation import Simulation
from warpsonar.coupling.tiled import per_node

from test_tiles import box, numpy_model


def tile(name, x, z, dx, order):
    return (f"[[tile]]\nname = '{name}'\nx = [{x[0]!r}, {x[1]!r}]\nz = [{z[0]!r}, {z[1]!r}]\ndx = {dx!r}\n"
            f"order = {order}\n")


def corner_layout(hc, oc, r, of, L, D, xf, zf):
    """The fine patch [0, xf] × [zf, D] in the bottom-left corner, the coarse L above and right."""
    return parse_layout(tile("top", (0.0, L), (0.0, zf), hc, oc) + tile("right", (xf, L), (zf, D), hc, oc)
                        + tile("patch", (0.0, xf), (zf, D), hc / r, of))


def side_layout(hc, oc, r, of, n=54, a=18, b=36):
    """A patch on the bottom side, coupled on its top, left and right (two corners)."""
    L = n * hc
    return parse_layout(tile("top", (0.0, L), (0.0, a * hc), hc, oc) + tile("left", (0.0, a * hc), (a * hc, L), hc, oc)
                        + tile("patch", (a * hc, b * hc), (a * hc, L), hc / r, of)
                        + tile("right", (b * hc, L), (a * hc, L), hc, oc)), L


def inner_layout(hc, oc, r, of, n=60, a=20, b=40):
    """A patch inside the coarse water, coupled on all four sides (four corners)."""
    L = n * hc
    x0, x1 = a * hc, b * hc
    return parse_layout(tile("top", (0.0, L), (0.0, x0), hc, oc) + tile("left", (0.0, x0), (x0, x1), hc, oc)
                        + tile("patch", (x0, x1), (x0, x1), hc / r, of) + tile("right", (x1, L), (x0, x1), hc, oc)
                        + tile("bottom", (0.0, L), (x1, L), hc, oc)), L


def sided(sc, kind):
    return dataclasses.replace(sc, boundary=Boundary(top="pressure-release", bottom=kind, left=kind, right=kind))


def random_start(ts, rng):
    """Random pⁿ = pⁿ⁻¹ on every array's unknowns (0 on bands, dead nodes and p = 0 sides)."""
    for st, fa in zip(ts.steppers, ts.coupling.factors):
        p0 = rng.standard_normal(st.tile.shape) * (per_node(fa.node) > 0)
        top, bottom, left, right = st._sign_list
        for held, idx in ((top, (0, slice(None))), (bottom, (-1, slice(None))), (left, (slice(None), 0)),
                          (right, (slice(None), -1))):
            if held < 0:
                p0[idx] = 0.0
        st.set_fields(p0, p0)


@pytest.mark.parametrize("hc, oc, r, of", [(3e-3, 4, 3, 4), (2e-3, 8, 2, 4), (1e-3, 8, 1, 4)])
def test_the_patch_step_is_the_numpy_models_operator(hc, oc, r, of):
    """One step of the solver from pⁿ = pⁿ⁻¹ = x (random unknowns, p = 0 box, float64) on a patch
    corner gives W ü = −A x with the A that benchmarks/interface_model.py's Patch2D assembles
    as a sparse matrix from the same tables (its own lattice maps, face weights and corner
    block; ratio 1: one spacing, two orders): measured 6.6e-16–2.6e-15 of max |A x|. The node
    weights W are the numpy model's
    −m₁ᶻ to 1e-13 away from the walls (next to a p = 0 wall the numpy model's mirrored moment
    differs from the unbounded domain's by up to 5 %, where the solver keeps the uniform grid's
    W = 1)."""
    P = numpy_model()
    n = 50 if r == 1 else 40                   # at ratio 1 the edge needs 21 coarse cells
    L = D = n * hc
    xf = zf = n // 2 * hc
    ts = Simulation(box(L=L, D=D), corner_layout(hc, oc, r, of, L, D, xf, zf), check_interval=0)
    S = P.Patch2D(hc, r, oc, of, L, D, xf, zf)
    u = np.random.default_rng(1).standard_normal(S.n)
    fields = [np.zeros(st.tile.shape) for st in ts.steppers]
    where = []
    for k, (x, z, kind) in enumerate(S.pos):
        a = int(kind)
        t = ts.tiles[a]
        i, j = int(round((x - t.x[0]) / t.dx)), int(round((z - t.z[0]) / t.dz))
        assert ts.coupling.owned(a)[j, i]
        fields[a][j, i] = u[k]
        where.append((a, j, i))
    for st, f in zip(ts.steppers, fields):
        st.clock.fill_(1 << 30)                  # the source silent
        st.set_fields(f, f)
    ts.step()
    out = [st.pressure() for st in ts.steppers]
    W = [np.broadcast_to(fa.node, t.shape) * t.dx ** 2 for fa, t in zip(ts.coupling.factors, ts.tiles)]
    got = np.array([(u[k] - out[a][j, i]) / ts.dt ** 2 * W[a][j, i] for k, (a, j, i) in enumerate(where)])
    want = (S.A @ u) * 1500.0 ** 2              # the numpy model's operator is for c = 1
    ts.close()
    assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
    Wm = np.array([W[a][j, i] for a, j, i in where])
    x, z = S.pos[:, 0], S.pos[:, 1]
    inner = (x > 6 * hc) & (x < L - 6 * hc) & (z > 6 * hc) & (z < D - 6 * hc)
    cell = np.where(S.pos[:, 2] == 0, hc * hc, (hc / r) ** 2)
    assert np.abs((Wm - S.W) / cell)[inner].max() <= 1e-12


@pytest.mark.parametrize("layout, hc, oc, r, of, sides, threads, time_order", [
    ("inner", 3e-3, 4, 3, 4, "pressure-release", 1, 2), ("inner", 4e-3, 4, 4, 2, "rigid", 1, 2),
    ("side", 2e-3, 8, 2, 4, "rigid", 1, 2), ("side", 3e-3, 6, 3, 8, "rigid", 2, 2),
    ("corner", 3e-3, 4, 3, 4, "rigid", 2, 2), ("corner", 2e-3, 8, 2, 4, "pressure-release", 1, 2),
    ("inner", 3e-3, 4, 3, 4, "pressure-release", 1, 4), ("corner", 2e-3, 8, 2, 4, "rigid", 2, 4)])
def test_patch_energy_is_conserved(layout, hc, oc, r, of, sides, threads, time_order):
    """Random data in a closed box with a fine patch coupled on four, three or two sides (one to
    four corners), rigid sides meeting the bands, float64, 2000 steps: the discrete energy to
    1e-10 (measured ≤ 4.4e-16); with time order 4 in both arrays too (the correction on the
    coarse array's live nodes and the patch's own)."""
    if layout == "corner":
        L = 40 * hc
        lay = corner_layout(hc, oc, r, of, L, L, 20 * hc, 20 * hc)
    else:
        lay, L = (inner_layout if layout == "inner" else side_layout)(hc, oc, r, of)
    sc = sided(box(L=L, D=L), sides)
    sc = dataclasses.replace(sc, grid=dataclasses.replace(sc.grid, time_order=time_order))
    ts = Simulation(sc, lay, check_interval=0, threads=threads)
    assert all((st._corr is not None) == (time_order == 4) for st in ts.steppers)
    random_start(ts, np.random.default_rng(3))
    ts.step()
    e0 = tiled_energy(ts)
    ts.advance(2000)
    assert e0 > 0 and abs(tiled_energy(ts) / e0 - 1) <= 1e-10
    ts.close()


@pytest.mark.parametrize("sides", ["rigid", "absorbing"])
def test_the_patch_forms_and_workers_agree(sides):
    """A Ricker pulse across a patch on the bottom side (its bands crossing the bottom's layer when
    absorbing), float64: the CPU row form (the top edge's band by the stack's separable row
    loops, the vertical edges and corners by gathers as one loop each) against the cell form
    (every band node a gather, one thread per node) to round-off (measured 9e-15–1.2e-14 of the
    peak), and two workers against one bit for bit."""
    hc = 3e-3
    lay, L = side_layout(hc, 4, 3, 4)
    sc = box(L=L, D=L, source=PointSource((0.3 * L, 0.2 * L), Ricker(40e3), "s"), duration=2e-4,
             receivers=(Receiver((0.5 * L, 0.8 * L), "in"), Receiver((0.2 * L, 0.5 * L), "out")))
    sc = sided(sc, sides)
    traces = []
    for form, threads in (("rows", 1), ("cell", 1), ("rows", 2)):
        ts = Simulation(sc, lay, check_interval=0, threads=threads, form=form)
        traces.append(ts.run(progress=False).receiver_pressure)
        ts.close()
    assert np.abs(traces[0]).max() > 0
    assert np.abs(traces[0] - traces[1]).max() <= 1e-12 * np.abs(traces[0]).max()
    assert np.array_equal(traces[0], traces[2])


def test_a_pulse_leaves_through_absorbing_sides_across_a_patch():
    """The patch on the absorbing bottom (its side bands and the coarse array's empty part inside
    the layer), a Ricker pulse, 12 000 steps: the field falls below 1e-5 of its first peak and
    does not grow over the last half (measured 2.8e-8 → 5e-15 by 20 000 steps)."""
    hc = 3e-3
    lay, L = side_layout(hc, 4, 3, 4)
    ts = Simulation(sided(box(L=L, D=L, source=PointSource((0.3 * L, 0.4 * L), Ricker(40e3), "s")), "absorbing"),
                         lay, check_interval=0, threads=2)
    peaks = []
    for _ in range(12):
        ts.advance(1000)
        peaks.append(ts.max_abs())
    ts.close()
    assert peaks[-1] <= 1e-5 * peaks[0]
    assert max(peaks[6:]) <= 1.01 * peaks[6]


PULSE = ToneBurst(75e3, 8)


def corner_crossing(ppw_c, oc, of, r):
    """A tone burst from the coarse water (order ``oc``, ``ppw_c`` points per wavelength at the top
    frequency) onto a fine patch's corner (the patch in the bottom-left corner, absorbing sides,
    float64), against the same scene on one uniform fine tile (the variable-density operator, the
    same Δt): max |difference| / peak in dB at receivers above the top edge, past the corner,
    inside the patch and beside it (in the coarse tile below the corner's level)."""
    lam = 1500.0 / PULSE.max_frequency()
    H = lam / ppw_c
    snap = lambda v: round(v / H) * H
    W = D = snap(8 * lam)
    xf, zf = snap(4 * lam), snap(4 * lam)
    pts = {"above": (snap(xf - lam), snap(zf - 1.2 * lam)), "past": (snap(xf + 1.2 * lam), snap(zf - 1.2 * lam)),
           "patch": (snap(xf - lam), snap(zf + 1.5 * lam)), "beside": (snap(xf + 1.5 * lam), snap(zf + 1.5 * lam))}
    sc = Scene(domain=Domain((0.0, W), (0.0, D)), water=Water(1500.0),
               boundary=Boundary(top="absorbing", bottom="absorbing", left="absorbing", right="absorbing"),
               sources=(PointSource((snap(xf - lam), snap(zf - 2.5 * lam)), PULSE, "tx"),),
               receivers=tuple(Receiver(p, n) for n, p in pts.items()),
               grid=GridSpec(dx=H / r, order=of, courant=0.5, dtype="float64"),
               time=TimeSpec(5.5 * lam / 1500.0 + 1.2e-4), output=OutputSpec("unused.h5"))
    ts = Simulation(sc, corner_layout(H, oc, r, of, W, D, xf, zf))
    rt = ts.run(progress=False)
    ts.close()
    fine = Simulation(sc, variable_density=True, time_step=rt.summary.dt)
    rf = fine.run(progress=False)
    fine.close()
    return {n: 20 * np.log10(np.abs(rt.receiver(n) - rf.receiver(n)).max() / np.abs(rf.receiver(n)).max())
            for n in pts}


def test_a_patch_corner_reflects_below_35_db():
    """Ratio 2, orders 8 / 4, 10 coarse points per wavelength: every receiver within −35 dB of the
    uniform fine run (measured −58.6 above, −66.3 past the corner, −65.0 in the patch, −73.2
    beside it)."""
    assert max(corner_crossing(10, 8, 4, 2).values()) <= -35.0


@pytest.mark.slow
def test_a_patch_corner_at_ratio_3_improves_with_resolution():
    """Ratio 3, coarse order 4, fine order 4 (the straight edge's acceptance configuration): ≤ −35 dB
    at 10 coarse PPW, ≤ −40 dB at 15 and ≥ 12 dB better at 20 than at 10 (measured worst −41.1,
    −55.0, −65.0 dB: the coarse order-4 grid's own dispersion against the fine run included)."""
    r10, r15, r20 = (max(corner_crossing(p, 4, 4, 3).values()) for p in (10, 15, 20))
    assert r10 <= -35.0 and r15 <= -40.0 and r20 <= r10 - 12.0


def test_a_receiver_in_a_patch_is_the_patchs_and_the_composite_shows_every_tile():
    hc = 3e-3
    lay, L = side_layout(hc, 4, 3, 4)
    sc = dataclasses.replace(box(L=L, D=L, receivers=(Receiver((0.5 * L, 0.8 * L), "in"),
                                                        Receiver((0.1 * L, 0.8 * L), "out"))),
                             output=OutputSpec("unused.h5", snapshot_interval=1e-5), time=TimeSpec(2e-5))
    ts = Simulation(sc, lay, check_interval=0)
    assert ts.receiver_tiles() == ("patch", "top+left+right")   # 'in' in the patch, 'out' in the coarse array
    cp = ts.coupling
    mosaic = Mosaic(ts.tiles, cp.own_rows, sc.domain, cp.own_masks)
    rng = np.random.default_rng(0)
    fields = [rng.standard_normal(t.shape) * cp.owned(k) for k, t in enumerate(ts.tiles)]
    comp = mosaic.composite(fields)
    for k, t in enumerate(ts.tiles):             # every tile's own node is reproduced exactly
        rows, cols = np.nonzero(cp.owned(k))
        zi = np.rint((t.z[0] + rows * t.dz - mosaic.z[0]) / (mosaic.z[1] - mosaic.z[0])).astype(int)
        xi = np.rint((t.x[0] + cols * t.dx - mosaic.x[0]) / (mosaic.x[1] - mosaic.x[0])).astype(int)
        inside = (zi >= 0) & (zi < len(mosaic.z)) & (xi >= 0) & (xi < len(mosaic.x))
        assert np.allclose(comp[zi[inside], xi[inside]], fields[k][rows[inside], cols[inside]], atol=1e-12)
    ts.close()


def test_layouts_a_patch_cannot_couple_are_refused_by_name():
    hc = 3e-3
    three = parse_layout(tile("c", (0.0, 0.162), (0.0, 0.054), hc, 4) + tile("l", (0.0, 0.054), (0.054, 0.162), hc, 4)
                         + tile("p", (0.054, 0.108), (0.054, 0.162), 1e-3, 4)
                         + tile("q", (0.108, 0.162), (0.054, 0.162), 1e-3, 2))
    with pytest.raises(SceneError, match="tiles of 3 spacings and orders meet side by side .*two kinds of tile only"):
        Simulation(box(L=0.162, D=0.162), three)
    near = parse_layout(tile("coarse", (0.0, 0.048), (0.0, 0.06), hc, 4)
                        + tile("fine", (0.0, 0.024), (0.06, 0.096), 1e-3, 4)
                        + tile("side", (0.024, 0.048), (0.06, 0.096), hc, 4))
    with pytest.raises(SceneError, match="tile 'fine' leaves 8 coarse cells beyond its right side: its edge needs at "
                                         "least 13"):
        Simulation(box(), near)
    L = 0.162
    ell = parse_layout(tile("c", (0.0, L), (0.0, 0.081), hc, 4) + tile("a", (0.0, 0.081), (0.081, L), 1e-3, 4)
                       + tile("b", (0.081, L), (0.081, 0.108), hc, 4) + tile("d", (0.081, L), (0.108, L), 1e-3, 4))
    with pytest.raises(SceneError, match="fine tiles 'a' and 'd' touch, but together they are not a rectangle"):
        Simulation(box(L=L, D=L), ell)
