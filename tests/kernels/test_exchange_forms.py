"""The interface's two device forms (kernels/exchange.py): the separable row loops of the CPU
against the gathers of one thread per node (the CUDA form), on the same random fields — the
fill to round-off (the same sums in the same order), the scatter to round-off (Kt applied after
the sum) — and whole tiled runs of both forms against each other."""

import numpy as np
import pytest

from warpsonar.coupling.layout import parse_layout
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, Receiver, Scene, SeabedSpec,
                             TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.solver.simulation import Simulation


def scene(sides, dtype="float64", duration=6e-5, depth=0.162):
    return Scene(domain=Domain((0.0, 0.048), (0.0, depth)), water=Water(1500.0),
                 boundary=Boundary(top="pressure-release", bottom=sides, left=sides, right=sides),
                 seabed=SeabedSpec(FlatSeabed(depth - 0.022), kind="fluid", sediment=Fluid(1700.0, 1900.0)),
                 sources=(PointSource((0.021, 0.05), Ricker(75e3), "s"),),
                 receivers=(Receiver((0.03, 0.02), "top"), Receiver((0.017, 0.085), "middle"),
                            Receiver((0.025, depth - 0.012), "bottom")),
                 grid=GridSpec(dx=1e-3, order=4, courant=0.5, dtype=dtype), time=TimeSpec(duration),
                 output=OutputSpec("unused.h5"))


# fine over coarse over fine: both orientations of an edge, ratios 3 and 2, mixed orders
LAYOUT = parse_layout("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.036]\ndx = 1e-3\norder = 4\n"
                      "[[tile]]\nx = [0.0, 0.048]\nz = [0.036, 0.126]\ndx = 3e-3\norder = 8\n"
                      "[[tile]]\nx = [0.0, 0.048]\nz = [0.126, 0.162]\ndx = 1.5e-3\norder = 6\n")


def _random_fields(sims, seed):
    rng = np.random.default_rng(seed)
    for sts in zip(*(s.steppers for s in sims)):
        p0, p1 = rng.standard_normal(sts[0].tile.shape), rng.standard_normal(sts[0].tile.shape)
        for st in sts:
            st.set_fields(p0, p1)


@pytest.mark.parametrize("sides", ["pressure-release", "absorbing", "rigid"])
def test_separable_fill_and_scatter_match_the_gathers(sides):
    row, cell = (Simulation(scene(sides), LAYOUT, form=f, check_interval=0) for f in (None, "cell"))
    assert row.steppers[0].form != "cell" and cell.steppers[0].form == "cell"
    _random_fields((row, cell), 3)
    for stage in ("_fills", "_scatters"):
        for sim in (row, cell):
            for launch in getattr(sim._coupled, stage)[0]:
                launch.launch()
        for a, b in zip(row.steppers, cell.steppers):
            for x, y in ((a.p, b.p), (a.q, b.q)):
                x, y = x.numpy(), y.numpy()
                assert np.abs(x - y).max() <= 1e-13 * np.abs(y).max()
    # the fill wrote every band node (and twice it on the other level), the scatter touched the unknowns
    fa = row.coupling.factors[0]
    M = row.steppers[0].tile.halo
    band = row.steppers[0].p.numpy()[M:-M, M:-M][fa.band]
    assert np.allclose(row.steppers[0].q.numpy()[M:-M, M:-M][fa.band], 2 * band, rtol=0, atol=0)
    row.close()
    cell.close()


# a copy edge (3 mm, order 8 on both sides) between two coarse tiles
COPY_LAYOUT = parse_layout("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.036]\ndx = 1e-3\norder = 4\n"
                           "[[tile]]\nx = [0.0, 0.048]\nz = [0.036, 0.09]\ndx = 3e-3\norder = 8\n"
                           "[[tile]]\nx = [0.0, 0.048]\nz = [0.09, 0.15]\ndx = 3e-3\norder = 8\n"
                           "[[tile]]\nx = [0.0, 0.048]\nz = [0.15, 0.204]\ndx = 1.5e-3\norder = 6\n")


@pytest.mark.parametrize("layout, depth", [(LAYOUT, 0.162), (COPY_LAYOUT, 0.204)], ids=["blended", "with-a-copy-edge"])
def test_whole_runs_of_both_forms_agree(layout, depth):
    """Three tiles (or four: a copy edge in the middle), a fluid seabed in the bottom one,
    absorbing sides: the traces to 1e-12."""
    sc = scene("absorbing", depth=depth)
    a, b = (Simulation(sc, layout, form=f).run(progress=False) for f in (None, "cell"))
    assert np.abs(b.receiver_pressure).max(axis=1).min() > 0
    assert np.abs(a.receiver_pressure - b.receiver_pressure).max() <= 1e-12 * np.abs(b.receiver_pressure).max()


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_the_gathers_row_form_is_the_cell_form(dtype):
    """``fill_rows``/``scatter_rows`` (every target in one loop: the CPU form of the gathers with no
    separable form) against ``fill``/``scatter`` (one thread per target), random CSR maps and
    fields, a set2 fill and an add scatter: bit-identical (the same sums in the same order)."""
    import warp as wp

    from warpsonar.kernels.exchange import gather_kernels

    hk = gather_kernels(dtype)
    npt = np.float32 if dtype == "float32" else np.float64
    rng = np.random.default_rng(4)
    nt, shape = 300, (40, 50)
    rows, cols = rng.integers(0, shape[0], nt), rng.integers(0, shape[1], nt)
    keep = np.unique(rows * shape[1] + cols, return_index=True)[1]   # distinct targets
    rows, cols = rows[keep], cols[keep]
    counts = rng.integers(0, 12, len(rows))
    ptr = np.concatenate([[0], np.cumsum(counts)])
    src_r, src_c = rng.integers(0, shape[0], ptr[-1]), rng.integers(0, shape[1], ptr[-1])
    w = rng.standard_normal(ptr[-1]).astype(npt)
    ia = lambda a: wp.array(np.asarray(a, dtype=np.int32), dtype=int, device="cpu")
    maps = [ia(rows), ia(cols), ia(ptr), ia(src_r), ia(src_c), wp.array(w, device="cpu")]
    src = wp.array(rng.standard_normal(shape).astype(npt), device="cpu")
    start = rng.standard_normal(shape).astype(npt)
    out = {}
    for name, (fill, scatter, dim) in {"cell": (hk.fill, hk.scatter, len(rows)),
                                       "rows": (hk.fill_rows, hk.scatter_rows, 1)}.items():
        p, q, t = (wp.array(start, device="cpu") for _ in range(3))
        wp.launch(fill, dim=dim, inputs=[p, q, *maps, src, 0, 1], device="cpu")
        wp.launch(scatter, dim=dim, inputs=[t, *maps, src], device="cpu")
        out[name] = [a.numpy() for a in (p, q, t)]
    for a, b in zip(out["cell"], out["rows"]):
        assert np.array_equal(a, b)
    assert not np.array_equal(out["rows"][2], start)
