"""The automatic layout: coarse water over a fine band around the seabed, and fine patches
around the objects above it (docs/tiles.md, "Automatic layout").

``auto_layout(scene)`` chooses a ``TileLayout`` from the scene alone, so that a user who asks
for ``--tiles auto`` (or a ``[tiles]`` rule) gets a layout that ``resolve_layout`` accepts and
that holds every source and receiver in a tile's own nodes. ``choose_layout(scene)`` is what
``--tiles auto`` runs: those tiles, or the cheapest uniform tile of their predicted phase error
where it is predicted to cost no more (``predict``, ``best_uniform``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from warpsonar.checks import check_number, check_order, describe_value
from warpsonar.coupling.layout import MAX_RATIO, _EXACT, TileLayout, TileSpec, _cells, _h, _iv, _whole
from warpsonar.errors import SceneError
from warpsonar.grid.tiles import cells_along

__all__ = ["AUTO_DEFAULTS", "COUPLED_NODE_COST", "AutoChoice", "Prediction", "auto_layout", "best_uniform",
           "choose_layout", "node_weight", "point_margin", "predict", "predicted_phase_error"]

#: auto_layout takes square cells when a spacing this close below the target divides both extents.
_SQUARE = 0.02


def _coarse_grid(domain, h_target: float) -> tuple[int, int, float, float, bool]:
    """(nx, nz, hx, hz, square) of the coarse grid over the domain: the largest spacings not above
    ``h_target`` that divide its extents, one for both axes if one within 2 % of the target does."""
    nx, nz = cells_along(domain.width, h_target), cells_along(domain.depth, h_target)
    for k in range(nz, 2 * nz + 8):
        h = domain.depth / k
        if h < (1 - _SQUARE) * h_target:
            break
        if _whole(domain.width / h, _EXACT):
            return _cells(domain.width, h), k, h, h, True
    return nx, nz, domain.width / nx, domain.depth / nz, False


#: ``auto_layout``'s defaults where neither the call nor the scene's ``[tiles]`` rule gives a key.
AUTO_DEFAULTS = {"water_ppw": 9.0, "water_order": 8, "fine_order": 4}


def point_margin(interpolation: str) -> int:
    """The cells, each of its tile's spacing, that a source or receiver of ``interpolation`` keeps
    from a tile's coupled edge so that its whole stencil lies in that tile's own nodes: half the
    stencil's nodes per axis (``grid.points``), and one more for the edge row, which only one of
    the two tiles owns (``coupling.tiled.place``)."""
    from warpsonar.grid.points import POINTS_PER_AXIS

    return POINTS_PER_AXIS[interpolation] // 2 + 1


#: Slack of the point tests, in coarse cells.
_SLACK = 1e-9


def _inside(b, xi: float, zeta: float, nx: int, nz: int, f: float) -> bool:
    """Whether the point at coarse-node coordinates (xi, zeta) lies ``f`` coarse cells inside
    patch ``b`` (i0, i1, j0, j1: coarse nodes) from each of its sides not on the domain's."""
    for c, lo, hi, n in ((xi, b[0], b[1], nx), (zeta, b[2], b[3], nz)):
        if not lo - _SLACK <= c <= hi + _SLACK:
            return False
        if (lo > 0 and c - lo < f - _SLACK) or (hi < n and hi - c < f - _SLACK):
            return False
    return True


def _hold_in_patch(b, xi: float, zeta: float, nx: int, nz: int, m: int, margin: int):
    """Patch ``b`` grown (coarse nodes) to hold the point at coarse-node coordinates (xi, zeta)
    ``margin`` fine cells inside, or None when the point needs no growth: it lies that far inside
    already, or its ``margin`` coarse cells each way stay clear of the patch's nodes (the coarse
    water holds it)."""
    f = margin / m
    if _inside(b, xi, zeta, nx, nz, f):
        return None
    if (xi + margin < b[0] - _SLACK or xi - margin > b[1] + _SLACK or zeta + margin < b[2] - _SLACK
            or zeta - margin > b[3] + _SLACK):
        return None
    return [max(0, min(b[0], math.floor(xi - f + _SLACK))), min(nx, max(b[1], math.ceil(xi + f - _SLACK))),
            max(0, min(b[2], math.floor(zeta - f + _SLACK))), min(nz, max(b[3], math.ceil(zeta + f - _SLACK)))]


def _hold_in_band(points, k0, k1, d, nz, hz, m, margin) -> tuple[int, int]:
    """The band's coarse rows (k0, k1) grown until each point lies ``margin`` cells from every edge
    of the water, band or below tile it is in: ``margin`` coarse cells above the band's top (k0 > 0)
    or below its bottom (k1 < nz), or ``margin`` fine cells inside the band."""
    changed = True
    while changed:
        changed = False
        for _, z in points:
            zeta = (z - d.z[0]) / hz
            water = k0 > 0 and zeta + margin <= k0 + _SLACK
            below = k1 < nz and zeta - margin >= k1 - _SLACK
            band = (k0 - _SLACK <= zeta <= k1 + _SLACK and (k0 == 0 or zeta - k0 >= margin / m - _SLACK)
                    and (k1 == nz or k1 - zeta >= margin / m - _SLACK))
            if water or band or below:
                continue
            if k0 > 0 and zeta - k0 < margin / m:
                k0 -= 1
            else:
                k1 = min(nz, k1 + 1)
            changed = True
    return k0, k1


def _object_patches(scene, d, nx, nz, hx, hz, reach, band_top, need_coarse, need_band, m, water_order,
                    fine_order, points=(), margin: int = 0) -> list:
    """The fine patches of an automatic layout around the scene's objects above the seabed's band,
    on the coarse lattice: [(i0, i1, j0, j1, joins_band, names)], each the object's bounds grown by
    ``reach`` and snapped outwards, at least ``need_band`` coarse cells across, moved onto a side
    of the domain when fewer than ``need_coarse`` coarse cells would remain beyond it, and grown
    to hold each of ``points`` that would otherwise lie in neither the patch's nor the coarse
    water's own nodes (``_hold_in_patch``, ``margin`` cells); patches whose interfaces would meet are
    merged, and one that comes that close to the band (top ``band_top``) is marked to join it
    (then the list ends with "band": the band grows upward)."""
    from warpsonar.coupling.stack import edge_cells

    if not scene.objects:
        return []
    if m > 1 or water_order > fine_order:            # at ratio 1 the higher order plays coarse
        cells_c, _ = edge_cells(m, water_order, fine_order)
    else:
        _, cells_c = edge_cells(m, fine_order, water_order)
    room = max(need_coarse, cells_c)
    at = [((x - d.x[0]) / hx, (z - d.z[0]) / hz) for x, z in points]      # coarse-node coordinates
    gap = 2 * cells_c                             # patches closer than this have blends that meet (patches.py)
    boxes = []
    for obj in scene.objects:
        (x0, x1), (z0, z1) = obj.bounds()
        i0 = max(0, math.floor((x0 - reach - d.x[0]) / hx + 1e-9))
        i1 = min(nx, math.ceil((x1 + reach - d.x[0]) / hx - 1e-9))
        j0 = max(0, math.floor((z0 - reach - d.z[0]) / hz + 1e-9))
        j1 = min(nz, math.ceil((z1 + reach - d.z[0]) / hz - 1e-9))
        boxes.append([i0, i1, j0, j1, False, f"'{obj.name}'"])
    changed = True
    while changed:
        changed = False
        for b in boxes:                           # big enough, and on a side rather than next to it
            for lo, hi, n in ((0, 1, nx), (2, 3, nz)):
                if b[hi] - b[lo] < need_band:
                    b[hi] = min(n, b[lo] + need_band)
                    b[lo] = max(0, b[hi] - need_band)
                if 0 < b[lo] < room:
                    b[lo] = 0
                if 0 < n - b[hi] < room:
                    b[hi] = n
            for xi, zeta in at:                   # a point in the ring around the patch: into the patch
                grown = _hold_in_patch(b, xi, zeta, nx, nz, m, margin)
                if grown is not None and not any(_inside(c, xi, zeta, nx, nz, margin / m)
                                                 for c in boxes if c is not b):
                    b[:4] = grown
                    changed = True
            if band_top is not None and not b[4] and band_top - b[3] < gap:
                b[4] = changed = True
        for a in range(len(boxes)):
            for c in range(a + 1, len(boxes)):
                p, q = boxes[a], boxes[c]
                if max(q[0] - p[1], p[0] - q[1], q[2] - p[3], p[2] - q[3]) < gap:
                    boxes[a] = [min(p[0], q[0]), max(p[1], q[1]), min(p[2], q[2]), max(p[3], q[3]), p[4] or q[4],
                                f"{p[5]} and {q[5]}"]
                    del boxes[c]
                    changed = True
                    break
            if changed:
                break
    out = [tuple(b) for b in boxes]
    if any(b[4] for b in out):
        out.append("band")
    return out


def auto_layout(scene, *, water_ppw: float | None = None, water_order: int | None = None,
                fine_ppw: float | None = None, fine_order: int | None = None, band: float | None = None,
                band_wavelengths: float | None = None) -> TileLayout:
    """A layout chosen from the scene: coarse water, a fine band, fine patches around objects.

    The band lies around the seabed, the patches around the objects in the water.
    Each setting comes from the call, else from the scene's ``[tiles]`` rule
    (``TilesRule``), else from ``AUTO_DEFAULTS`` (water 9 points per
    wavelength at order 8, the band at order 4 and the scene's own points per wavelength,
    reaching one wavelength); a reach given in the call (``band`` or ``band_wavelengths``)
    replaces the rule's.

    The rule (docs/tiles.md): λ = c_min / f_max; the ratio m = ⌊fine_ppw / water_ppw⌋ (1 to 8);
    the coarse spacing along each axis is the largest that is at most m·λ/fine_ppw and divides
    the domain into whole cells (one spacing for both axes, square cells, when one within 2 %
    of the target divides both extents), the fine one is the coarse one over m, so neither tile
    gets fewer points per wavelength than asked. The band reaches ``band`` m (or
    ``band_wavelengths`` λ; default one wavelength) above the shallowest and below the deepest
    point of the seabed, snapped outwards to coarse nodes and clipped to the domain; it spans
    the whole width. Coarse tiles fill the domain above ("water") and below ("below") it; one
    thinner than its interface needs is absorbed into the band. The scene's objects above the
    band get fine patches (``_object_patches``; the water then cut into strips "water0",
    "water1", ... around them); one near the band makes the band grow upward instead, and on
    cells that are not square (which patches need) the band grows to hold them all. Every
    source and receiver then lies ``point_margin`` cells of its tile's spacing inside a tile's
    own nodes: the band grows, a row at a time, and a patch grows until it does. Without a
    seabed and objects (or with a seabed below the domain) the layout is one coarse tile.
    ``--tiles auto`` runs ``choose_layout``'s: these tiles, or one uniform tile where that is
    predicted to cost less.

    Parameters
    ----------
    scene
        A ``Scene``.
    water_ppw
        Points per wavelength of the coarse water.
    water_order
        Stencil order of the coarse water.
    fine_ppw
        Points per wavelength of the fine band and patches (default: the scene's).
    fine_order
        Stencil order of the fine band and patches.
    band
        The band's reach around the seabed (m); not with ``band_wavelengths``.
    band_wavelengths
        The band's reach in wavelengths λ.
    """
    from warpsonar.scene import Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"auto_layout needs a Scene, got {describe_value(scene)}")
    rule = scene.tiles.options() if scene.tiles is not None else {}
    if band is not None or band_wavelengths is not None:
        rule = {k: v for k, v in rule.items() if k not in ("band", "band_wavelengths")}
    given = {k: v for k, v in dict(water_ppw=water_ppw, water_order=water_order, fine_ppw=fine_ppw,
                                   fine_order=fine_order, band=band, band_wavelengths=band_wavelengths).items()
             if v is not None}
    opts = {**AUTO_DEFAULTS, **rule, **given}
    water_ppw, water_order, fine_order = opts["water_ppw"], opts["water_order"], opts["fine_order"]
    fine_ppw, band, band_wavelengths = opts.get("fine_ppw"), opts.get("band"), opts.get("band_wavelengths")
    water_ppw = check_number(water_ppw, "auto_layout water_ppw", "points per wavelength", positive=True)
    fine_ppw = check_number(scene.points_per_wavelength() if fine_ppw is None else fine_ppw,
                            "auto_layout fine_ppw", "points per wavelength", positive=True)
    water_order = check_order(water_order, "auto_layout water_order")
    fine_order = check_order(fine_order, "auto_layout fine_order")
    if band is not None and band_wavelengths is not None:
        raise SceneError("auto_layout band and band_wavelengths cannot both be given: choose the band's "
                         "reach in m (band) or in wavelengths (band_wavelengths)")
    if fine_ppw < water_ppw:
        raise SceneError(f"auto_layout fine_ppw = {fine_ppw:g} is below water_ppw = {water_ppw:g}: the band "
                         f"at the seabed must be at least as fine as the water")
    d = scene.domain
    lam = scene.min_sound_speed() / scene.max_frequency()
    m = math.floor(fine_ppw / water_ppw * (1 + 1e-9))
    if m > MAX_RATIO:
        raise SceneError(f"auto_layout fine_ppw / water_ppw = {fine_ppw / water_ppw:.3g} needs a spacing ratio "
                         f"above {MAX_RATIO}: raise water_ppw to at least {fine_ppw / MAX_RATIO:.3g} or lower "
                         f"fine_ppw")
    m = max(1, m)
    if band is not None:
        reach = check_number(band, "auto_layout band", "m", positive=True)
    else:
        reach = lam * check_number(1.0 if band_wavelengths is None else band_wavelengths,
                                   "auto_layout band_wavelengths", "wavelengths", positive=True)
    header = (f"# automatic layout (warpsonar.coupling.automatic.auto_layout): water ppw {water_ppw:g} order {water_order}, "
              f"fine ppw {fine_ppw:g} order {fine_order}, ratio {m}")

    def layout(specs: list[TileSpec], note: str) -> TileLayout:
        lay = TileLayout(tuple(specs), source="auto")
        return dataclasses.replace(lay, text=f"{header}; {note}\n{lay.to_toml()}")

    def one_tile(note: str) -> TileLayout:
        _, _, hx, hz, square = _coarse_grid(d, lam / water_ppw)
        return layout([TileSpec("water", d.x, d.z, water_order, dx=hx, dz=None if square else hz)], note)

    two_kinds = m > 1 or water_order != fine_order
    if scene.seabed is None and not (scene.objects and two_kinds):
        return one_tile("no seabed: one coarse tile")
    nx, nz, hx, hz, square = _coarse_grid(d, m * lam / fine_ppw)
    if scene.seabed is not None:
        xs = np.linspace(d.x[0], d.x[1], m * nx + 1)                 # the fine nodes along x
        zb = np.asarray(scene.seabed.shape.depth(xs), dtype=np.float64)
        top, bottom = float(zb.min()) - reach, float(zb.max()) + reach
        k0 = max(0, min(nz, math.floor((top - d.z[0]) / hz + 1e-9)))
        k1 = max(0, min(nz, math.ceil((bottom - d.z[0]) / hz - 1e-9)))
    else:
        k0 = k1 = nz
    if k0 >= nz and not (scene.objects and two_kinds):
        return one_tile("the seabed lies below the domain: one coarse tile")
    need_coarse = max(water_order, fine_order) // 2               # coarse cells across an interface
    need_band = max(water_order // 2, math.ceil(fine_order // 2 / m))   # band thickness, coarse cells
    # and what the coupling itself needs on each side of its edges (stack.edge_cells; a copy
    # edge at ratio 1 and one order: 2·halo)
    if m == 1 and water_order == fine_order:
        need_coarse = max(need_coarse, water_order)
        need_band = max(need_band, fine_order)
    else:
        from warpsonar.coupling.interface import BELOW
        from warpsonar.coupling.stack import edge_cells

        water_coarse = m > 1 or water_order > fine_order     # at ratio 1 the higher order plays coarse
        if water_coarse:
            water_cells, band_cells = edge_cells(m, water_order, fine_order)
        else:
            band_cells, water_cells = edge_cells(m, fine_order, water_order)
        need_coarse = max(need_coarse, water_cells)
        need_band = max(need_band, math.ceil(band_cells / m))
        if m > 1:                           # water above and a tile below: both edges' reads apart
            need_band = max(need_band, math.ceil((2 * m * BELOW + 1) / m))
    has_band = k0 < nz
    points = [(float(p.position[0]), float(p.position[1])) for p in (*scene.sources, *scene.receivers)]
    margin = point_margin(scene.grid.interpolation)
    seabed_band, held = has_band, set()
    while True:                                 # the band only grows, so this ends
        start = (k0, k1)
        patches = _object_patches(scene, d, nx, nz, hx, hz, reach, k0 if has_band else None, need_coarse,
                                  need_band, m, water_order, fine_order, points, margin) if two_kinds else []
        if patches and patches[-1] == "band":   # an object reaching into the band's reach: the band grows
            patches.pop()
            k0 = min(k0, min(p[2] for p in patches if p[4]))
            patches = [p for p in patches if not p[4]]
        if patches and not square:              # patches need square cells: a band holds the objects
            held.update(p[5] for p in patches)
            k0 = min(min(p[2] for p in patches), k0 if has_band else nz)
            k1 = max(max(p[3] for p in patches), k1 if has_band else 0)
            has_band, patches = True, []
        if has_band:
            if k1 - k0 < need_band:
                k1 = min(nz, k0 + need_band)
                k0 = max(0, k1 - need_band)
            for _ in range(2):                  # a remnant too thin absorbed; the points held; again
                if 0 < k0 < need_coarse:
                    k0 = 0
                if 0 < nz - k1 < need_coarse:
                    k1 = nz
                k0, k1 = _hold_in_band(points, k0, k1, d, nz, hz, m, margin)
        if (k0, k1) == start:
            break

    def z_at(k: int) -> float:
        return d.z[0] if k == 0 else d.z[1] if k == nz else d.z[0] + k * hz

    def x_at(i: int) -> float:
        return d.x[0] if i == 0 else d.x[1] if i == nx else d.x[0] + i * hx

    dz_c = None if square else hz
    fine = dict(dx=hx / m, dz=None if square else hz / m)
    specs, notes = [], []
    water_end = k0 if has_band else nz
    if patches:                                 # the water in strips between the patches' edges
        cuts = sorted({0, water_end} | {p[2] for p in patches} | {p[3] for p in patches})
        n, pieces = 0, [0] * len(patches)
        for za, zb_ in zip(cuts[:-1], cuts[1:]):
            spans = sorted((p[0], p[1], k) for k, p in enumerate(patches) if p[2] <= za and p[3] >= zb_)
            x = 0
            for i0, i1, k in spans + [(nx, nx, None)]:
                if i0 > x:
                    specs.append(TileSpec(f"water{n}", (x_at(x), x_at(i0)), (z_at(za), z_at(zb_)), water_order,
                                          dx=hx, dz=dz_c))
                    n += 1
                if k is not None:             # a patch cut by another's edges: pieces patchK, patchK.1, ...
                    name = f"patch{k}" + (f".{pieces[k]}" if pieces[k] else "")
                    pieces[k] += 1
                    specs.append(TileSpec(name, (x_at(i0), x_at(i1)), (z_at(za), z_at(zb_)), fine_order, **fine))
                x = i1
        notes += [f"patch{k} x = {_iv((x_at(p[0]), x_at(p[1])))} m, z = {_iv((z_at(p[2]), z_at(p[3])))} m around "
                  f"{p[5]}" for k, p in enumerate(patches)]
    elif water_end > 0:
        specs.append(TileSpec("water", d.x, (d.z[0], z_at(water_end)), water_order, dx=hx, dz=dz_c))
    if has_band:
        band_z = (z_at(k0), z_at(k1))
        specs.append(TileSpec("band", d.x, band_z, fine_order, **fine))
        if k1 < nz:
            specs.append(TileSpec("below", d.x, (z_at(k1), d.z[1]), water_order, dx=hx, dz=dz_c))
        around = [f"the seabed at z = {_iv((float(zb.min()), float(zb.max())))} m"] if seabed_band else []
        around += sorted(held)
        why = " (the cells are not square, which patches need)" if held else ""
        notes.insert(0, f"band z = {_iv(band_z)} m around {' and '.join(around)} (reach {_h(reach)} m){why}")
    return layout(specs, "; ".join(notes))


# --------------------------------------------------------------------------- auto never loses

#: Directions of a plane wave scanned by ``predicted_phase_error``, from the x axis to the z axis.
_DIRECTIONS = 91
#: Sound speeds, from the scene's slowest to its fastest, at which ``predicted_phase_error`` is taken.
_SPEEDS = 5
#: Points per wavelength scanned for the cheapest uniform tile of each order (a log grid).
_PPW_SCAN = np.geomspace(2.0, 400.0, 600)
#: Orders a uniform tile may take.
UNIFORM_ORDERS = (2, 4, 6, 8)


def predicted_phase_error(order: int, spacings, dt, speeds, frequency: float, time_order: int = 2) -> np.ndarray:
    """The worst phase-velocity error |v/c − 1| of a plane wave of ``frequency`` on a tile of
    ``order`` and node ``spacings`` (hx, hz) stepped by ``dt``, over the directions from the x to
    the z axis and the sound ``speeds``, from the scheme's dispersion relation (docs/numerics.md):

        sin²(ω Δt / 2) = (c Δt)² S                        (time order 2, the leapfrog)
        sin²(ω Δt / 2) = (c Δt)² S − (c Δt)⁴ S_c² / 3     (time order 4, with the correction)

    S the stencil's symbol (``grid.stencils.symbol``), S_c that of the correction's Laplacian.
    ``spacings`` (each an array or a float) and ``dt`` broadcast together; the result has their
    shape (a float for scalars)."""
    from warpsonar.grid.correction import correction_order
    from warpsonar.grid.stencils import symbol

    hx, hz = (np.asarray(h, dtype=np.float64) for h in spacings)
    dt = np.asarray(dt, dtype=np.float64)
    shape = np.broadcast_shapes(hx.shape, hz.shape, dt.shape)
    hx, hz, dt = (np.broadcast_to(a, shape).reshape(-1, 1, 1) for a in (hx, hz, dt))
    c = np.asarray(speeds, dtype=np.float64).reshape(1, -1, 1)
    theta = np.linspace(0.0, 0.5 * np.pi, _DIRECTIONS).reshape(1, 1, -1)
    k = 2 * np.pi * frequency / c
    kx, kz = k * np.cos(theta), k * np.sin(theta)
    g = (c * dt) ** 2
    rhs = g * symbol(order, (kx, kz), (hx, hz))
    if time_order == 4:
        rhs = rhs - g ** 2 * symbol(correction_order(order), (kx, kz), (hx, hz)) ** 2 / 3
    omega = 2 * np.arcsin(np.sqrt(np.clip(rhs, 0.0, 1.0))) / dt
    err = np.max(np.abs(omega / (2 * np.pi * frequency) - 1), axis=(1, 2)).reshape(shape)
    return float(err) if err.ndim == 0 else err


def _speeds(scene) -> np.ndarray:
    return np.linspace(scene.min_sound_speed(), scene.max_sound_speed(), _SPEEDS)


#: A node of a layout of several tiles costs this many times a node of one tile of the same order:
#: the interface's fills and scatters, the flux form's two passes next to its edges, the arrays
#: stepped one after another (measured: docs/tiles.md, "Auto never loses").
COUPLED_NODE_COST = 1.4


def node_weight(order: int) -> float:
    """The cost of a node update of ``order`` relative to order 4: order / 4, the stencil's reach
    (the rates measured on one tile at orders 4, 6 and 8 follow it: docs/tiles.md)."""
    return order / 4


@dataclass(frozen=True)
class Prediction:
    """What a discretisation of a scene is predicted to cost, and how accurate its tiles' interior
    is, before anything is built (``predict``).

    Attributes
    ----------
    arrays
        The arrays it steps (tiles of one kind side by side joined).
    cells
        The nodes it updates each step: absorbing layers and the interfaces' band rows included.
    dt, steps
        The estimated time step (s; each tile's constant-density CFL limit at the fastest sound
        speed, times ``courant``, the smallest of them) and the steps that cover the duration.
    work
        The predicted cost: steps × Σ nodes × ``node_weight(order)``, × ``COUPLED_NODE_COST``
        for several arrays ("weighted cell updates").
    phase_error
        The worst array's ``predicted_phase_error`` at the scene's highest frequency.
    tile_errors
        Each array's.
    """

    arrays: tuple
    cells: int
    dt: float
    steps: int
    work: float
    phase_error: float
    tile_errors: tuple[float, ...]

    @property
    def cell_updates(self) -> int:
        return self.cells * self.steps

    def describe(self) -> str:
        kinds = ", ".join(dict.fromkeys(f"{_h(max(t.dx, t.dz))} m order {t.order}" for t in self.arrays))
        return f"{len(self.arrays)} arrays: {kinds}" if len(self.arrays) > 1 else kinds


def _band_cells(tiles) -> tuple[int, float]:
    """(nodes, weighted nodes) of the band rows the interface adds to the finer (or, at one
    spacing, the lower-order) tile of each edge between tiles of different kinds
    (``interface.closure``), over the edge's length; weighted by that tile's ``node_weight``."""
    from warpsonar.coupling.interface import closure
    from warpsonar.coupling.layout import interfaces

    by = {t.name: t for t in tiles}
    total, weighted = 0, 0.0
    for e in interfaces(tiles):
        c, f = by[e.coarse], by[e.fine]
        if e.ratio == 1 and c.order == f.order:
            continue                                   # one kind: joined, or rows copied
        if e.ratio == 1 and f.order > c.order:         # at one spacing the higher order plays coarse
            c, f = f, c
        along = f.dx if e.normal == "z" else f.dz
        n = len(closure(e.ratio, c.order, f.order).band) * (round(e.size / along) + 1)
        total, weighted = total + n, weighted + n * node_weight(f.order)
    return total, weighted


def predict(scene, tiles, courant: float | None = None) -> Prediction:
    """The ``Prediction`` of ``scene`` on resolved ``tiles`` (``resolve_layout``) at ``courant``
    (default the scene's ``grid.courant``)."""
    from warpsonar.coupling.resources import step_count
    from warpsonar.grid.stencils import max_time_step
    from warpsonar.grid.tiles import join_side_by_side

    courant = scene.grid.courant if courant is None else float(courant)
    arrays, _ = join_side_by_side(tiles)
    c_max = float(scene.max_sound_speed())
    dt = courant * min(max_time_step(t.order, t.spacing, c_max) for t in arrays)
    steps = step_count(scene.time.duration, dt)
    nodes = [t.cells for t in arrays]
    weighted = sum(n * node_weight(t.order) for n, t in zip(nodes, arrays))
    if len(arrays) > 1:
        band, band_weighted = _band_cells(tiles)
        nodes.append(band)
        weighted = COUPLED_NODE_COST * (weighted + band_weighted)
    speeds, f = _speeds(scene), scene.max_frequency()
    errors = tuple(predicted_phase_error(t.order, (t.dx, t.dz), dt, speeds, f, t.time_order) for t in arrays)
    return Prediction(arrays=tuple(arrays), cells=int(sum(nodes)), dt=dt, steps=steps, work=steps * weighted,
                      phase_error=max(errors), tile_errors=errors)


def best_uniform(scene, phase_error: float, finest: float | None = None):
    """The cheapest uniform tile over the scene's domain whose ``predicted_phase_error`` at the
    scene's ``grid.courant`` and ``time_order`` is at most ``phase_error``: for each order of
    ``UNIFORM_ORDERS``, the coarsest spacing that reaches it (and every finer spacing scanned
    does), never coarser than ``finest`` (m), snapped to the largest spacing that divides the
    domain; the one of the least ``Prediction.work``. (TileLayout, Prediction), or None when
    no order reaches ``phase_error`` below 400 points per wavelength."""
    from warpsonar.coupling.layout import resolve_layout
    from warpsonar.grid.stencils import cfl_limit

    d, g = scene.domain, scene.grid
    lam = scene.min_sound_speed() / scene.max_frequency()
    c_max, speeds, f = float(scene.max_sound_speed()), _speeds(scene), scene.max_frequency()
    best = None
    for order in UNIFORM_ORDERS:
        def error(h, order=order):
            return predicted_phase_error(order, (h, h), g.courant * cfl_limit(order) * h / c_max, speeds, f,
                                         g.time_order)

        if finest is not None and error(finest) <= phase_error * (1 + 1e-9):
            target = finest
        else:
            h = lam / _PPW_SCAN
            bad = np.nonzero(error(h) > phase_error)[0]
            if bad.size and bad[-1] == h.size - 1:
                continue
            target = h[0] if not bad.size else h[bad[-1] + 1]
            if bad.size:                           # the coarsest spacing that reaches it, to 1e-6
                lo, hi = target, h[bad[-1]]
                while hi - lo > 1e-6 * lo:
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if error(mid) <= phase_error else (lo, mid)
                target = lo
            if finest is not None:
                target = min(target, finest)
        for _ in range(20):                        # snapped cells off square: a little finer until it holds
            _, _, hx, hz, square = _coarse_grid(d, target)
            spec = TileSpec("uniform", d.x, d.z, order, dx=hx, dz=None if square else hz)
            tiles = resolve_layout(TileLayout((spec,), source="auto"), scene)
            pred = predict(scene, tiles)
            if pred.phase_error <= phase_error * (1 + 1e-9):
                break
            target *= 0.99
        else:
            continue
        if best is None or pred.work < best[1].work:
            best = (spec, pred)
    if best is None:
        return None
    return TileLayout((best[0],), source="auto"), best[1]


@dataclass(frozen=True)
class AutoChoice:
    """What an automatic layout runs (``choose_layout``): the tiles of ``auto_layout``, or the
    cheapest uniform tile of their predicted accuracy where that costs no more.

    Attributes
    ----------
    layout
        The layout that runs (its ``text`` headed by ``reason``).
    tiled
        ``auto_layout``'s layout.
    uniform
        The uniform tile compared with it (None: ``auto_layout`` is one tile, or no uniform tile
        reaches its accuracy).
    tiled_cost, uniform_cost
        Their ``Prediction`` (``uniform_cost`` None with ``uniform``).
    reason
        One sentence: which runs and why.
    """

    layout: TileLayout
    tiled: TileLayout
    uniform: TileLayout | None
    tiled_cost: Prediction
    uniform_cost: Prediction | None
    reason: str

    @property
    def tiles_pay(self) -> bool:
        """Whether the tiles of ``auto_layout`` run (several arrays)."""
        return self.layout.tiles == self.tiled.tiles and len(self.tiled_cost.arrays) > 1


def _percent(e: float) -> str:
    return f"{100 * e:.2g} %"


def choose_layout(scene, **options) -> AutoChoice:
    """The automatic layout that runs for ``scene`` (``--tiles auto``, a ``[tiles]`` rule): the
    tiles of ``auto_layout(scene, **options)`` where their ``Prediction.work`` is below that of
    the cheapest uniform tile of the same predicted phase error (``best_uniform``, never coarser
    than the layout's finest tile), else that uniform tile (docs/tiles.md, "Auto never loses").
    ``AutoChoice.reason`` says which in one sentence: the run that takes the choice logs it
    (``layout_tiles``, ``run_scene``) and the command line prints it.

    Parameters
    ----------
    scene
        A ``Scene``.
    **options
        ``auto_layout``'s settings.
    """
    from warpsonar.coupling.layout import resolve_layout
    from warpsonar.coupling.tiled import COUPLING_MARGIN

    tiled = auto_layout(scene, **options)
    tc = predict(scene, resolve_layout(tiled, scene))

    def chosen(layout: TileLayout, reason: str, uniform=None, uc=None) -> AutoChoice:
        text = f"# {reason}\n{layout.text}"
        if layout is not tiled:                 # provenance: what it was compared with, as comments
            text += "\n# the automatic layout's tiles:\n" + "\n".join(
                line if line.startswith("#") else f"# {line}" if line else "#" for line in tiled.text.splitlines())
        return AutoChoice(layout=dataclasses.replace(layout, text=text + "\n"), tiled=tiled, uniform=uniform,
                          tiled_cost=tc, uniform_cost=uc, reason=reason)

    if len(tc.arrays) == 1:
        return chosen(tiled, f"automatic layout: one tile ({tc.describe()}); no interface to pay for")
    finest = min(min(t.dx, t.dz) for t in tc.arrays)
    found = best_uniform(scene, tc.phase_error, finest)
    tiles = f"the tiles ({tc.describe()})"
    if found is None:
        return chosen(tiled, f"automatic layout: {tiles} run: no uniform tile of orders 2 to 8 reaches their "
                             f"predicted phase error of {_percent(tc.phase_error)} below 400 points per wavelength")
    uniform, uc = found
    u = uniform.tiles[0]
    what = (f"the cheapest uniform tile of the same predicted phase error (at most {_percent(tc.phase_error)}: "
            f"{_h(max(u.spacings))} m, order {u.order})")
    if scene.grid.courant > COUPLING_MARGIN:
        return chosen(uniform, f"automatic layout: {what} runs, since grid.courant = {scene.grid.courant:g} is "
                               f"above the {COUPLING_MARGIN:g} a layout of several tiles takes", uniform, uc)
    if tc.work < uc.work:
        return chosen(tiled, f"automatic layout: {tiles} are predicted to cost {tc.work:.3g} weighted cell "
                             f"updates and {what} {uc.work:.3g}, so the tiles run", uniform, uc)
    return chosen(uniform, f"automatic layout: {what} is predicted to cost {uc.work:.3g} weighted cell updates "
                           f"and {tiles} {tc.work:.3g}, so the uniform tile runs and the tiles are left out",
                  uniform, uc)
