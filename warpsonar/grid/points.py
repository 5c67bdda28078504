"""Off-grid sources and receivers: tensor-product Lagrange interpolation onto tile nodes.

A point (x, z) at fractional node coordinates ξ = (x − x0)/Δx, ζ = (z − z0)/Δz is represented
by the K × K nodes around it (K = 2 bilinear, 4 cubic, 6 quintic) with weights
w_{ab} = ℓ_a(ξ) ℓ_b(ζ), the 1-D Lagrange basis polynomials on those nodes. A receiver samples
Σ w_{ab} p_{ab}; a source spreads its delta with the same weights (the adjoint), so a source and
a receiver at the same point see each other symmetrically.

Nodes that fall beyond a side of the domain are folded back by that side's mirror: an odd
mirror (pressure release) folds with weight −1, an even one (rigid) with +1, exactly as the
ghost nodes are filled. Nodes on a pressure-release side carry p = 0 and are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.sides import MIRROR_SIGN, held_at_zero, trapezoid_weights

POINTS_PER_AXIS = {"bilinear": 2, "cubic": 4, "quintic": 6}

@dataclass(frozen=True)
class PointStencil:
    """Nodes (row = z index, column = x index, no halo) and weights representing one point."""

    rows: np.ndarray
    cols: np.ndarray
    weights: np.ndarray


def lagrange_1d(xi: float, npts: int) -> tuple[np.ndarray, np.ndarray]:
    """Node indices and Lagrange weights of the ``npts`` nodes around fractional index ``xi``."""
    base = int(np.floor(xi)) - npts // 2 + 1
    nodes = base + np.arange(npts)
    w = np.ones(npts)
    for a in range(npts):
        for b in range(npts):
            if a != b:
                w[a] *= (xi - nodes[b]) / (nodes[a] - nodes[b])
    return nodes, w


def _fold(nodes: np.ndarray, n: int, sign_lo: float, sign_hi: float, what: str):
    """Fold node indices outside [0, n] back into the tile through the side mirrors."""
    idx = nodes.copy()
    sgn = np.ones(len(nodes))
    lo = idx < 0
    idx[lo], sgn[lo] = -idx[lo], sign_lo
    hi = idx > n
    idx[hi], sgn[hi] = 2 * n - idx[hi], sign_hi
    if np.any((idx < 0) | (idx > n)):
        raise SceneError(f"{what}: the tile is too small ({n + 1} nodes) for this interpolation stencil")
    return idx, sgn


def point_stencil(tile, boundary, x: float, z: float, kind: str = "bilinear", what: str = "point",
                  source: bool = False) -> PointStencil:
    """Interpolation stencil of the point (x, z) in ``tile`` for a scene's ``boundary``.

    ``source``: the stencil injects a source (the interpolation's adjoint) rather than reads
    the field, so each weight is divided by its node's mass: the trapezoid's (a node on a rigid
    side stands for half a cell, ``trapezoid_weights``: the image source beyond the wall
    adds its share to that node, as the mirror folds it onto the nodes inside; ×4 at a rigid
    corner). Without that a source on a rigid wall radiates half its field. (A tiled run also
    divides by its interface weights W: ``tiled.place``.)"""
    npts = POINTS_PER_AXIS[kind]
    xi = (x - tile.x[0]) / tile.dx
    zeta = (z - tile.z[0]) / tile.dz
    # snap to a node when the point is within rounding of it (a point on a node is exact)
    xi = float(np.round(xi)) if abs(xi - np.round(xi)) < 1e-9 else xi
    zeta = float(np.round(zeta)) if abs(zeta - np.round(zeta)) < 1e-9 else zeta
    cx, wx = lagrange_1d(xi, npts)
    cz, wz = lagrange_1d(zeta, npts)
    cx, sx = _fold(cx, tile.nx, MIRROR_SIGN[boundary.left], MIRROR_SIGN[boundary.right], what)
    cz, sz = _fold(cz, tile.nz, MIRROR_SIGN[boundary.top], MIRROR_SIGN[boundary.bottom], what)
    acc: dict[tuple[int, int], float] = {}
    for b in range(npts):
        for a in range(npts):
            w = wz[b] * sz[b] * wx[a] * sx[a]
            if w != 0.0:
                key = (int(cz[b]), int(cx[a]))
                acc[key] = acc.get(key, 0.0) + w
    dead_rows = {0} if held_at_zero(boundary.top) else set()
    if held_at_zero(boundary.bottom):
        dead_rows.add(tile.nz)
    dead_cols = {0} if held_at_zero(boundary.left) else set()
    if held_at_zero(boundary.right):
        dead_cols.add(tile.nx)
    keep = [(k, w) for k, w in acc.items() if k[0] not in dead_rows and k[1] not in dead_cols and w != 0.0]
    if not keep:          # the point lies on a pressure-release side: p = 0 there
        keep = [((int(np.clip(round(zeta), 0, tile.nz)), int(np.clip(round(xi), 0, tile.nx))), 0.0)]
    rows = np.array([k[0] for k, _ in keep], dtype=np.int32)
    cols = np.array([k[1] for k, _ in keep], dtype=np.int32)
    weights = np.array([w for _, w in keep])
    if source:
        sg = lambda side: MIRROR_SIGN[getattr(boundary, side)]
        weights = weights / (trapezoid_weights(tile.nz + 1, sg("top"), sg("bottom"))[rows]
                             * trapezoid_weights(tile.nx + 1, sg("left"), sg("right"))[cols])
    return PointStencil(rows=rows, cols=cols, weights=weights)
