"""The automatic layout: coarse water over a fine band around the seabed, and fine patches
around the objects above it (docs/tiles.md, "Automatic layout").

``auto_layout(scene)`` chooses a ``TileLayout`` from the scene alone, so that a user who asks
for ``--tiles auto`` (or a ``[tiles]`` rule) gets a layout that ``resolve_layout`` accepts.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from warpsonar.checks import check_number, check_order, describe_value
from warpsonar.coupling.layout import MAX_RATIO, _EXACT, TileLayout, TileSpec, _cells, _h, _iv, _whole
from warpsonar.errors import SceneError
from warpsonar.grid.tiles import cells_along

__all__ = ["AUTO_DEFAULTS", "auto_layout"]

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


def _object_patches(scene, d, nx, nz, hx, hz, reach, band_top, need_coarse, need_band, m, water_order,
                    fine_order) -> list:
    """The fine patches of an automatic layout around the scene's objects above the seabed's band,
    on the coarse lattice: [(i0, i1, j0, j1, joins_band, names)], each the object's bounds grown by
    ``reach`` and snapped outwards, at least ``need_band`` coarse cells across, moved onto a side
    of the domain when fewer than ``need_coarse`` coarse cells would remain beyond it; patches
    whose interfaces would meet are merged, and one that comes that close to the band (top
    ``band_top``) is marked to join it (then the list ends with "band": the band grows upward)."""
    from warpsonar.coupling.stack import edge_cells

    if not scene.objects:
        return []
    if m > 1 or water_order > fine_order:            # at ratio 1 the higher order plays coarse
        cells_c, _ = edge_cells(m, water_order, fine_order)
    else:
        _, cells_c = edge_cells(m, fine_order, water_order)
    room = max(need_coarse, cells_c)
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
    "water1", ... around them); one near the band makes the band grow upward instead. Without
    a seabed and objects (or with a seabed below the domain) the layout is one coarse tile.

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
    patches = _object_patches(scene, d, nx, nz, hx, hz, reach, k0 if has_band else None, need_coarse,
                              need_band, m, water_order, fine_order) if two_kinds else []
    if patches and patches[-1] == "band":       # an object reaching into the band's reach: the band grows
        patches.pop()
        k0 = min(k0, min(p[2] for p in patches if p[4]))
        patches = [p for p in patches if not p[4]]
    if has_band:
        if k1 - k0 < need_band:
            k1 = min(nz, k0 + need_band)
            k0 = max(0, k1 - need_band)
        if 0 < k0 < need_coarse:
            k0 = 0
        if 0 < nz - k1 < need_coarse:
            k1 = nz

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
        notes.insert(0, f"band z = {_iv(band_z)} m around the seabed at z = "
                        f"{_iv((float(zb.min()), float(zb.max())))} m (reach {_h(reach)} m)")
    return layout(specs, "; ".join(notes))
