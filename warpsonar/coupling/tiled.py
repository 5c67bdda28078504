"""Several tiles coupled, on the host: the coupling of a layout, the media with its weights,
the stable Δt, each tile's sides and where a point lies.

Tiles of one spacing and order side by side are first joined into one array
(``join_side_by_side``). Several tiles form a stack of full-width
tiles coupled across their horizontal edges by the energy-conserving interface of
``warpsonar.coupling.interface`` (tiles of one spacing and order by a copy of their rows
into each other's ghost rows), or fine rectangles in a coarse array coupled on their sides and
corners (``warpsonar.coupling.patches``); every tile uses the variable-density (flux)
operator, the coupling's weights folded into its face and node coefficients
(``weighted_media``). The device side of a step is
``CoupledTiles``.

The time step is ``courant`` × the smallest of the tiles' own limits (their weighted
operators' bounds with the interface's node weights, warpsonar/grid/media.py), and a tiled run
takes ``courant`` ≤ ``COUPLING_MARGIN``: the coupled operator's own limit, measured by
``coupled_time_step_limit``, lies above that smallest bound in
every layout measured (docs/tiles.md), and the margin keeps it so for the layouts not measured.
"""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.points import point_stencil


#: The largest ``courant`` a tiled run takes: Δt at most this fraction of the smallest of the
#: tiles' own bounds. The coupled operator's limit lies above that bound in every layout measured
#: (``coupled_time_step_limit``, docs/tiles.md); the margin covers
#: the layouts and media not measured.
COUPLING_MARGIN = 0.9


def tiled_courant(courant: float, allow_unstable: bool = False) -> float:
    """``courant`` if a layout of several tiles may take it (in (0, ``COUPLING_MARGIN``]; any
    positive value with ``allow_unstable``), else a SceneError of one sentence."""
    if not 0 < courant <= (math.inf if allow_unstable else COUPLING_MARGIN):
        raise SceneError(f"grid.courant = {courant:g} must be in (0, {COUPLING_MARGIN:g}] for a layout of several "
                         f"tiles (the margin kept below the tiles' own stability bound)")
    return courant


def couple(scene, tiles):
    """The ``Coupling`` of resolved ``tiles`` for ``scene`` (tiles
    of one kind side by side already joined: ``join_side_by_side``): a
    stack of full-width tiles, else fine rectangles in a coarse array (``warpsonar.coupling.patches``);
    or a SceneError of one sentence for a layout the interface cannot couple."""
    from warpsonar.coupling.stack import is_stack, stack_coupling
    from warpsonar.coupling.patches import patch_coupling

    b = scene.boundary
    try:
        if not is_stack(tiles):
            return patch_coupling(tiles, b)
        return stack_coupling(tiles, (b.left, b.right), top_bottom=(b.top, b.bottom))
    except ValueError as exc:
        raise SceneError(str(exc)) from None


def per_node(a) -> np.ndarray:
    """A factor of ``TileFactors`` as a 2-D array (a stack's are per row)."""
    a = np.asarray(a)
    return a[:, None] if a.ndim == 1 else a


def physical_media(scene, coupling, averaging: str | None = None) -> list:
    """Per tile of a coupling, its materials as the scene gives them (no interface weights),
    averaged across interfaces by ``averaging`` (default: the scene's ``grid.averaging``)."""
    from warpsonar.grid.media import medium_grid

    return [medium_grid(scene, t, averaging=averaging or scene.grid.averaging) for t in coupling.tiles]


def correction_regions(scene, coupling, sides, physical=None) -> list:
    """Per tile of a coupling, where its time correction runs (``correction_region``
    of its physical medium, on the unknowns it owns; None for a tile of time order 2).
    ``physical``: the tiles' ``physical_media``, where the caller has them."""
    from warpsonar.grid.sides import side_signs
    from warpsonar.grid.media import medium_grid
    from warpsonar.grid.correction import correction_region

    out = []
    tiles = coupling.tiles
    for k, t in enumerate(tiles):
        if t.time_order != 4:
            out.append(None)
            continue
        signs = list(side_signs(sides[k]))
        copies = (any(e.copy and e.lower == k and tiles[e.upper].time_order == 4 for e in coupling.edges),
                  any(e.copy and e.upper == k and tiles[e.lower].time_order == 4 for e in coupling.edges))
        medium = physical[k] if physical is not None else medium_grid(scene, t, averaging=scene.grid.averaging)
        out.append(correction_region(t, medium, signs, coupling.update_rows[k], owned=coupling.owned(k),
                                     copies=copies))
    return out


def weighted_media(scene, coupling, physical=None):
    """Per tile of a coupling, its materials with the interface's weights folded in (B·θ or
    B·τ on the faces, K/W and the relaxed moduli /W on the unknowns, 0 on band and edge rows),
    and the stable time step of each (before ``courant``; the bound of W^{1/2} L W^{−1/2},
    ``max_time_step``). ``physical``: the tiles'
    ``physical_media``, where the caller has them."""
    from warpsonar.grid.media import MediumGrid

    media, limits = [], []
    physical = physical if physical is not None else physical_media(scene, coupling)
    for t, fa, m in zip(coupling.tiles, coupling.factors, physical):
        fn = per_node(fa.node)
        live = fn > 0
        node = np.where(live, fn, 1.0)
        K = np.where(live, m.k_unrelaxed / node, 0.0)
        w = None if m.weights is None else np.where(live[None], m.weights / node[None], 0.0)
        m = MediumGrid(k_unrelaxed=K, bx=m.bx * per_node(fa.x_face),
                       bz=m.bz * per_node(fa.z_face), weights=w, taus=m.taus, averaging=m.averaging,
                       x_reach=m.x_reach, z_reach=m.z_reach)
        media.append(m)
        limits.append(m.max_time_step(t.order, t.spacing, node_weights=fn))
    return media, limits


def tile_sides(boundary, n: int, coupling=None) -> list:
    """Each tile's side kinds in a stack of ``n``: the scene's own at the top, bottom, left and
    right of the domain, "interface" between tiles (a patch layout's from its coupling)."""
    if coupling is not None and coupling.side_kinds:
        return [SimpleNamespace(**kinds) for kinds in coupling.side_kinds]
    b = boundary
    return [SimpleNamespace(top=b.top if k == 0 else "interface", bottom=b.bottom if k == n - 1 else "interface",
                            left=b.left, right=b.right) for k in range(n)]


def place(coupling, sides, position, kind: str, what: str, source: bool = False):
    """(tile index, stencil) of the tile that owns a point: the finest whose own rows (band and
    edge rows excluded) hold the whole interpolation stencil (``kind``, else bilinear). A
    ``source``'s weights are also divided by its nodes' interface weights W (W ü = −A u + f)."""
    x, z = position
    cands = []
    for k, t in enumerate(coupling.tiles):
        own = coupling.owned(k)
        rows, cols = np.nonzero(own.any(axis=1))[0], np.nonzero(own.any(axis=0))[0]
        z0, z1 = t.z[0] + rows[0] * t.dz, t.z[0] + rows[-1] * t.dz
        x0, x1 = t.x[0] + cols[0] * t.dx, t.x[0] + cols[-1] * t.dx
        if x0 - 1e-12 <= x <= x1 + 1e-12 and z0 - 1e-12 <= z <= z1 + 1e-12:
            cands.append(k)
    cands.sort(key=lambda k: coupling.tiles[k].dx)              # the finest first
    for interp in (kind, "bilinear"):
        for k in cands:
            own = coupling.owned(k)
            st = point_stencil(coupling.tiles[k], sides[k], (x, z), interp, what, source=source)
            if own[st.rows, st.cols].all():
                if source:
                    node = np.broadcast_to(per_node(coupling.factors[k].node), own.shape)
                    st = replace(st, weights=st.weights / node[st.rows, st.cols])
                return k, st
    raise SceneError(f"{what} at ({x:g}, {z:g}) m lies in no tile's own nodes")


__all__ = ["COUPLING_MARGIN", "couple", "correction_regions", "per_node", "physical_media", "place", "tile_sides",
           "tiled_courant", "weighted_media"]
