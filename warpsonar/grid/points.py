"""Off-grid sources and receivers: tensor-product Lagrange interpolation onto tile nodes.

A point (x, z) at fractional node coordinates ξ = (x − x0)/Δx, ζ = (z − z0)/Δz is represented
by the K × K nodes around it (K = 2 bilinear, 4 cubic, 6 quintic) with weights
w_{ab} = ℓ_a(ξ) ℓ_b(ζ), the 1-D Lagrange basis polynomials on those nodes (one factor per
axis: K³ nodes in 3-D). A receiver samples
Σ w_{ab} p_{ab}; a source spreads its delta with the same weights (the adjoint), so a source and
a receiver at the same point see each other symmetrically.

Nodes that fall beyond a side of the domain are folded back by that side's mirror: an odd
mirror (pressure release) folds with weight −1, an even one (rigid) with +1, exactly as the
ghost nodes are filled. Nodes on a pressure-release side carry p = 0 and are dropped.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.sides import MIRROR_SIGN, held_at_zero, trapezoid_weights
from warpsonar.scene.axes import array_axes, side_of

POINTS_PER_AXIS = {"bilinear": 2, "cubic": 4, "quintic": 6}

@dataclass(frozen=True)
class PointStencil:
    """The nodes and weights that represent one point on a tile.

    Attributes
    ----------
    index
        The nodes' indices along each array axis (z first, x last; no halo), one array per
        axis, so that ``field[stencil.index]`` gathers them from a tile's field.
    weights
        One weight per node.
    """

    index: tuple[np.ndarray, ...]
    weights: np.ndarray

    @property
    def rows(self) -> np.ndarray:
        """The nodes' indices along z (the first array axis)."""
        return self.index[0]

    @property
    def cols(self) -> np.ndarray:
        """The nodes' indices along x (the last array axis)."""
        return self.index[-1]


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


def point_stencil(tile, boundary, position, kind: str = "bilinear", what: str = "point",
                  source: bool = False) -> PointStencil:
    """Interpolation stencil of a point in ``tile`` for a scene's ``boundary``.

    Parameters
    ----------
    tile
        The ``Tile`` that holds the point.
    boundary
        The kinds of the tile's sides (a ``Boundary``, or any object with one attribute per side).
    position
        The point's coordinates along the tile's axes (m).
    kind
        The interpolation: ``"bilinear"``, ``"cubic"`` or ``"quintic"``.
    what
        How a message names the point.
    source
        The stencil injects a source (the interpolation's adjoint) rather than reads the field,
        so each weight is divided by its node's mass: the trapezoid's (a node on a rigid side
        stands for half a cell, ``trapezoid_weights``: the image source beyond the wall adds
        its share to that node, as the mirror folds it onto the nodes inside; ×4 at a rigid
        corner). Without that a source on a rigid wall radiates half its field. (A tiled run
        also divides by its interface weights W: ``coupling.tiled.place``.)
    """
    npts = POINTS_PER_AXIS[kind]
    axes = array_axes(tile.axes)
    coordinate = dict(zip(tile.axes, position))
    ends = {a: tuple(getattr(boundary, side_of(a, end)) for end in (0, 1)) for a in axes}   # side kinds
    frac, nodes, weights, signs = [], [], [], []
    for axis in axes:
        f = (coordinate[axis] - tile.bounds(axis)[0]) / tile.step(axis)
        f = float(np.round(f)) if abs(f - np.round(f)) < 1e-9 else f   # a point on a node is exact
        c, w = lagrange_1d(f, npts)
        c, sg = _fold(c, tile.count(axis), *(MIRROR_SIGN[k] for k in ends[axis]), what)
        frac.append(f)
        nodes.append(c)
        weights.append(w)
        signs.append(sg)
    acc: dict[tuple[int, ...], float] = {}
    for ks in itertools.product(range(npts), repeat=len(axes)):
        w = 1.0
        for k, wk, sk in zip(ks, weights, signs):
            w = w * wk[k] * sk[k]
        if w != 0.0:
            key = tuple(int(c[k]) for k, c in zip(ks, nodes))
            acc[key] = acc.get(key, 0.0) + w
    dead = [{e for e, kind_ in zip((0, tile.count(axis)), ends[axis]) if held_at_zero(kind_)} for axis in axes]
    keep = [(k, w) for k, w in acc.items() if w != 0.0 and not any(i in d for i, d in zip(k, dead))]
    if not keep:          # the point lies on a pressure-release side: p = 0 there
        keep = [(tuple(int(np.clip(round(f), 0, tile.count(axis))) for f, axis in zip(frac, axes)), 0.0)]
    index = tuple(np.array([k[i] for k, _ in keep], dtype=np.int32) for i in range(len(axes)))
    w = np.array([w for _, w in keep])
    if source:
        mass = 1.0
        for axis, idx in zip(axes, index):
            mass = mass * trapezoid_weights(tile.count(axis) + 1, *(MIRROR_SIGN[k] for k in ends[axis]))[idx]
        w = w / mass
    return PointStencil(index=index, weights=w)
