"""The automatic layout's two promises: every source and receiver lies in a tile's own nodes,
with its whole interpolation stencil, over many random scenes (flat, sloped and fractal seabeds,
objects, points just beside where the band's and the patches' edges fall); and ``--tiles auto``
runs the tiles only where they are predicted to cost less than the cheapest uniform tile of
their predicted phase error, saying so in one sentence."""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
import pytest

from tests.conftest import scene_text
from warpsonar.coupling.automatic import (COUPLED_NODE_COST, auto_layout, best_uniform, choose_layout,
                                          node_weight, predict, predicted_phase_error)
from warpsonar.coupling.discretisation import discretise
from warpsonar.coupling.layout import resolve_layout
from warpsonar.coupling.tiled import couple, place, tile_sides
from warpsonar.errors import SceneError
from warpsonar.grid.points import point_stencil
from warpsonar.grid.stencils import cfl_limit
from warpsonar.grid.tiles import join_side_by_side
from warpsonar.scene import Circle, Receiver, parse_scene

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 8 }'
SIDES = ("pressure-release", "rigid", "absorbing")
FLUID = 'kind = "fluid"\nsound_speed = 1700.0\ndensity = 1900.0\n'


# --------------------------------------------------------------------------- always valid

def random_scene(rng):
    """A scene of random extent, sides, resolution, interpolation and seabed (none, flat, sloped
    or fractal), sometimes a [tiles] rule, with up to two circles of a random material."""
    w, d = rng.uniform(0.05, 0.3), rng.uniform(0.04, 0.2)
    x0 = float(rng.choice([0.0, -0.05]))
    kind = rng.choice(["none", "flat", "slope", "fractal"])
    zb = rng.uniform(0.3, 0.95) * d
    parts = [f"[domain]\nx = [{x0}, {x0 + w}]\nz = [0.0, {d}]", "[water]\nsound_speed = 1500.0\ndensity = 1000.0",
             "[boundary]\n" + "".join(f'{s} = "{rng.choice(SIDES)}"\n' for s in ("top", "bottom", "left", "right"))]
    if kind == "flat":
        parts.append(f"[seabed]\n{FLUID}depth = {zb}")
    elif kind == "slope":
        parts.append(f"[seabed]\n{FLUID}profile = {{ x = [{x0}, {x0 + w}], z = [{zb}, {rng.uniform(0.3, 0.95) * d}] }}")
    elif kind == "fractal":
        parts.append(f"[seabed]\n{FLUID}depth = {zb}\nfractal = {{ dimension = 1.5, rms = {rng.uniform(0.01, 0.08) * d}, "
                     f"outer_scale = {w}, seed = {int(rng.integers(1000))}, points = 256 }}")
    if rng.random() < 0.4:
        parts.append(f"[tiles]\nwater_ppw = {rng.choice([9, 12])}\nwater_order = {rng.choice([6, 8])}\n"
                     f"fine_order = {rng.choice([2, 4])}")
    parts.append(f'[[source]]\nname = "tx"\nposition = [{x0 + 0.5 * w}, {0.1 * d}]\nsignal = {TONE}')
    parts.append(f'[[receiver]]\nname = "r"\nposition = [{x0 + 0.3 * w}, {0.05 * d}]')
    parts.append(f'[grid]\nppw = {rng.choice([10, 14, 20])}\norder = 4\n'
                 f'interpolation = "{rng.choice(["bilinear", "cubic", "quintic"])}"')
    parts.append('[time]\nduration = 1e-5\n[output]\nfile = "x.h5"')
    sc = parse_scene("\n\n".join(parts) + "\n")
    objects = []
    for k in range(int(rng.integers(0, 3))):
        r = rng.uniform(0.03, 0.12) * min(w, d)
        c = (x0 + rng.uniform(0.1, 0.9) * w, rng.uniform(0.2, 0.9) * d)
        if all(math.hypot(c[0] - o.centre[0], c[1] - o.centre[1]) > r + o.radius + 1e-3 for o in objects):
            objects.append(Circle(c, r, str(rng.choice(["rigid", "pressure-release"])), f"o{k}"))
    return dataclasses.replace(sc, objects=tuple(objects))


def with_points_at_the_edges(sc, rng, n: int = 12):
    """``sc`` with ``n`` receivers, most of them within five coarse cells of where the edges of
    its automatic layout's band and patches fall (beside a side, or a corner), the rest anywhere
    in the water; none inside an object."""
    layout = auto_layout(sc)
    boxes = [(t.x, t.z) for t in layout.tiles if t.name == "band" or t.name.startswith("patch")]
    coarse = max(t.dx for t in layout.tiles)
    d, points = sc.domain, []
    for _ in range(n):
        off = lambda: rng.uniform(-5, 5) * coarse
        if boxes and rng.random() < 0.85:
            (xa, xb), (za, zb) = boxes[int(rng.integers(len(boxes)))]
            side_x, side_z = (xa, xb)[int(rng.integers(2))], (za, zb)[int(rng.integers(2))]
            p = [(rng.uniform(xa, xb), side_z + off()), (side_x + off(), rng.uniform(za, zb)),
                 (side_x + off(), side_z + off())][int(rng.integers(3))]
        else:
            p = (rng.uniform(*d.x), rng.uniform(*d.z))
        if d.x[0] <= p[0] <= d.x[1] and d.z[0] <= p[1] <= d.z[1] and not any(o.contains(*p) for o in sc.objects):
            points.append(p)
    return dataclasses.replace(sc, receivers=tuple(Receiver(p, f"r{k}") for k, p in enumerate(points)))


def check_every_point_is_placed(seed: int, count: int) -> int:
    """Place every source and receiver of ``count`` random scenes on their automatic layout's
    coupled tiles; each must lie in a tile's own nodes with the scene's whole interpolation
    stencil (no fallback to bilinear). Returns the number of points placed on several tiles."""
    rng = np.random.default_rng(seed)
    placed = 0
    for _ in range(count):
        try:
            sc = with_points_at_the_edges(random_scene(rng), rng)
        except SceneError:                 # a receiver inside an object, a seabed below the domain
            continue
        tiles, _ = join_side_by_side(resolve_layout(auto_layout(sc), sc))
        if len(tiles) == 1:
            continue
        cp = couple(sc, tiles)
        sides = tile_sides(sc.boundary, len(cp.tiles), cp)
        kind = sc.grid.interpolation
        for item, source in [(s, True) for s in sc.sources] + [(r, False) for r in sc.receivers]:
            k, st = place(cp, sides, item.position, kind, f"'{item.name}'", source=source)
            full = point_stencil(cp.tiles[k], sides[k], item.position, kind)
            assert np.array_equal(st.rows, full.rows) and np.array_equal(st.cols, full.cols), \
                f"'{item.name}' at {item.position} fell back from {kind} on {cp.tiles[k].name}"
            placed += 1
    return placed


def test_every_point_of_random_scenes_lies_in_a_tiles_own_nodes():
    assert check_every_point_is_placed(seed=4, count=40) > 120


@pytest.mark.slow
def test_every_point_of_many_random_scenes_lies_in_a_tiles_own_nodes():
    assert check_every_point_is_placed(seed=11, count=1000) > 3500


def test_a_receiver_just_above_the_band_grows_the_band_to_hold_it():
    """The user's case: a receiver just above where the band's top would fall (a coarse cell
    above it, in no tile's own nodes) makes the band reach higher; one well above it does not."""
    text = scene_text(x=(0.0, 0.3), z=(0.0, 0.25), bottom="absorbing", sources=[(0.15, 0.05, TONE)],
                      receivers=((0.1, 0.05),), grid="dx = 1e-3", extra=f"\n[seabed]\n{FLUID}depth = 0.2\n")
    base = parse_scene(text.replace('order = 4', 'order = 4\ninterpolation = "cubic"'))
    band = auto_layout(base).tile("band")
    h = max(t.dx for t in auto_layout(base).tiles)
    for dz, grows in ((-0.5 * h, True), (-1.5 * h, True), (-8 * h, False)):
        sc = dataclasses.replace(base, receivers=(Receiver((0.12, band.z[0] + dz), "receiver2"),))
        grown = auto_layout(sc).tile("band")
        assert (grown.z[0] < band.z[0]) == grows and grown.z[1] == band.z[1]
        d = discretise(sc, auto_layout(sc))                  # placed, with its whole cubic stencil
        assert sum(len(p.receivers) for p in d.parts) == 1


def test_patches_grow_to_hold_points_beside_them_and_objects_on_unsquare_cells_get_a_band():
    from warpsonar.scene import load_scene
    from tests.unit.test_layout import ROOT

    base = load_scene(ROOT / "examples" / "scenes" / "seabed_target.toml")
    sc = dataclasses.replace(base, objects=(Circle((0.3, 0.12), 0.012, "rigid", "mine"),))
    patch = auto_layout(sc).tile("patch0")
    beside = dataclasses.replace(sc, receivers=(Receiver((patch.x[1] + 0.0005, 0.12), "beside"),))
    grown = auto_layout(beside).tile("patch0")
    assert grown.x[1] > patch.x[1] + 0.0005 and grown.x[0] == patch.x[0]
    discretise(beside, auto_layout(beside))
    # a domain no square spacing divides: patches would need square cells, so a band holds the mine
    odd = dataclasses.replace(sc, domain=dataclasses.replace(sc.domain, x=(0.0, 0.6037)))
    layout = auto_layout(odd)
    assert not any(n.startswith("patch") for n in layout.names)
    assert "and 'mine' (reach" in layout.text and "(the cells are not square, which patches need)" in layout.text
    assert layout.tile("band").z[0] <= 0.108 and layout.tile("water").dz is not None
    couple(odd, join_side_by_side(resolve_layout(layout, odd))[0])


# --------------------------------------------------------------------------- never loses

def test_predicted_phase_error_is_the_dispersion_relations():
    from warpsonar.studies.exact import phase_error

    c, f = 1500.0, 80e3
    for order in (2, 4, 8):
        for ppw, frac in ((8, 0.3), (20, 0.9)):
            h = c / (f * ppw)
            ours = predicted_phase_error(order, (h, h), frac * cfl_limit(order) * h / c, [c], f)
            assert ours == pytest.approx(phase_error(order, ppw, frac), rel=1e-12)
    h = c / (f * 10)
    dt = 0.5 * cfl_limit(8) * h / c
    two, four = (predicted_phase_error(8, (h, h), dt, [c], f, t) for t in (2, 4))
    semi = predicted_phase_error(8, (h, h), 1e-6 * dt, [c], f)          # the space error alone
    assert four < 0.1 * two and four < 2 * semi                          # the correction removes the time error
    # over several speeds: the worst; unequal spacings: both axes scanned
    assert predicted_phase_error(4, (h, h), dt, [c, 1700.0], f) == pytest.approx(
        max(predicted_phase_error(4, (h, h), dt, [s], f) for s in (c, 1700.0)))
    assert predicted_phase_error(4, (h, 2 * h), dt, [c], f) == pytest.approx(
        predicted_phase_error(4, (2 * h, h), dt, [c], f))


def column(depth: float, seabed: float, width: float = 0.1, **kw):
    """A water column over a fluid seabed, 1 mm (18.6 points per wavelength), order 4."""
    text = scene_text(x=(0.0, width), z=(0.0, depth), bottom="absorbing", left="absorbing", right="absorbing",
                      sources=[(0.5 * width, 0.02, TONE)], receivers=((0.4 * width, 0.03),), grid="dx = 1e-3",
                      duration=4e-5, extra=f"\n[seabed]\n{FLUID}depth = {seabed}\n", **kw)
    return parse_scene(text)


def test_the_tiles_run_where_they_pay(caplog):
    """Deep water over a thin band: the tiles cost less than the 1 mm uniform tile of their
    accuracy, so they run, and the run says so."""
    sc = column(0.6, 0.58)
    ch = choose_layout(sc)
    assert ch.tiles_pay and ch.layout.tiles == ch.tiled.tiles and ch.tiled.names == ("water", "band")
    tc, uc = ch.tiled_cost, ch.uniform_cost
    assert tc.work < uc.work and tc.cell_updates < uc.cell_updates
    assert ch.reason.startswith("automatic layout: the tiles (2 arrays: 0.002 m order 8, 0.001 m order 4)")
    assert ch.reason.endswith("so the tiles run") and "\n" not in ch.reason
    u = ch.uniform.tiles[0]
    assert (u.dx, u.order) == (1e-3, 4)          # the band's spacing and order: no coarser than the band
    assert uc.phase_error <= tc.phase_error == max(tc.tile_errors)
    assert ch.layout.text.startswith(f"# {ch.reason}\n# automatic layout (")
    with caplog.at_level(logging.INFO, logger="warpsonar"):
        d = discretise(sc, "auto")
    assert len(d.parts) == 2 and ch.reason in caplog.text


def test_one_tile_runs_where_the_tiles_do_not_pay(caplog):
    """A short column whose band is most of it: the uniform tile of the tiles' predicted phase
    error costs less, so it runs alone; the layout's text names both."""
    sc = column(0.096, 0.08, width=0.048)
    ch = choose_layout(sc)
    assert not ch.tiles_pay and ch.layout.names == ("uniform",)
    assert ch.uniform_cost.work <= ch.tiled_cost.work
    assert ch.reason.startswith("automatic layout: the cheapest uniform tile of the same predicted phase error "
                                "(at most 0.0")
    assert "%: 0.001 m, order 4) is predicted to cost" in ch.reason
    assert ch.reason.endswith("so the uniform tile runs and the tiles are left out")
    assert "# the automatic layout's tiles:\n# automatic layout (" in ch.layout.text
    with caplog.at_level(logging.INFO, logger="warpsonar"):
        d = discretise(sc, "auto")
    assert d.single and d.tiles[0].order == 4 and ch.reason in caplog.text
    # without a seabed the automatic layout is one tile already: nothing to compare
    bare = dataclasses.replace(sc, seabed=None)
    ch = choose_layout(bare)
    assert ch.uniform is None and ch.layout.names == ("water",) and "no interface to pay for" in ch.reason
    # a courant a layout of several tiles cannot take: the uniform tile
    fast = dataclasses.replace(column(0.6, 0.58), grid=dataclasses.replace(sc.grid, courant=0.95))
    ch = choose_layout(fast)
    assert not ch.tiles_pay and "grid.courant = 0.95 is above the 0.9" in ch.reason


def test_the_prediction_counts_band_rows_and_weighs_orders_and_coupling():
    sc = column(0.6, 0.58)
    tiles = resolve_layout(auto_layout(sc), sc)
    p = predict(sc, tiles)
    nodes = sum(t.cells for t in p.arrays)
    band = p.cells - nodes
    assert band == 21 * (sc.domain.width / 1e-3 + 1 + sum(tiles[1].pml[2:]))     # 21 rows at ratio 2, 8/4
    water, fine = p.arrays
    assert p.work == pytest.approx(p.steps * COUPLED_NODE_COST * (water.cells * node_weight(8)
                                                                 + (fine.cells + band) * node_weight(4)))
    assert p.dt == pytest.approx(sc.grid.courant * cfl_limit(4) * 1e-3 / 1700.0)
    # the cheapest uniform tile of a looser error may be coarser, but never coarser than `finest`
    layout, u = best_uniform(sc, 4 * p.phase_error)
    assert layout.tiles[0].dx > 1e-3 and u.phase_error <= 4 * p.phase_error
    layout, _ = best_uniform(sc, 4 * p.phase_error, finest=1e-3)
    assert layout.tiles[0].dx <= 1e-3
    assert best_uniform(sc, 1e-9) is None                      # no order reaches it below 400 ppw
