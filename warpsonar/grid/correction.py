"""Where a tile of time order 4 adds the modified-equation correction, on the host.

The correction (kernels/correction.py, Dablain 1986) runs on the unknowns whose four faces
carry one buoyancy, away from absorbing layers, rigid walls, lossy media and the two rows beside
a density change; ``correction_region`` derives that region from a tile's physical medium
(warpsonar/grid/media.py) and the stepper (warpsonar/solver/stepper.py) launches its two passes
there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from warpsonar.grid.stencils import CORRECTION_ORDER


def correction_order(order: int) -> int:
    """The order of a tile's correction Laplacian: CORRECTION_ORDER, or the tile's own order
    where that is lower (its reach must stay within the M ghost nodes)."""
    return min(CORRECTION_ORDER, order)


def wall_nodes(medium, M: int) -> np.ndarray:
    """[nz1, nx1] bool: the live nodes whose divergence reads a face narrowed next to a rigid
    body (kernels/density/walls.py; none without rigid bodies)."""
    nz1, nx1 = medium.k_unrelaxed.shape
    node = np.zeros((nz1, nx1), dtype=bool)
    if medium.x_reach is None:
        return node
    ox = np.pad(medium.x_reach, ((0, 0), (M, M)), mode="symmetric") < M
    oz = np.pad(medium.z_reach, ((M, M), (0, 0)), mode="symmetric") < M
    for m in range(1, M + 1):            # node (j, i) reads x-faces i+m−1 and i−m (padded: +M)
        node |= ox[:, M + m - 1:M + m - 1 + nx1] | ox[:, M - m:M - m + nx1]
        node |= oz[M + m - 1:M + m - 1 + nz1, :] | oz[M - m:M - m + nz1, :]
    return node & (medium.k_unrelaxed > 0)


@dataclass(frozen=True)
class CorrectionRegion:
    """Where a tile of time order 4 adds the modified-equation correction (kernels/correction.py),
    [nz1, nx1] arrays: ``chi`` (χ, pass 1's nodes), ``ring`` (pass 2's: χ and its neighbours)
    and the physical ``k`` = K and ``kb`` = K b, c² = K b being what the correction's
    (c Δt)² = Δt² K b is made of."""

    chi: np.ndarray
    ring: np.ndarray
    k: np.ndarray
    kb: np.ndarray

    @property
    def nodes(self) -> int:
        return int(self.chi.sum())


def correction_region(tile, medium, signs, rows=None, owned=None, copies=(False, False)) -> CorrectionRegion:
    """The ``CorrectionRegion`` of a tile from its physical ``medium`` (without interface weights).

    Plain nodes: unknowns (node rows ``rows`` = [lo, hi), among ``owned`` where given)
    off the tile's sides and at least M nodes beyond its absorbing layers (``tile.pml``), with
    one buoyancy on their four faces (a density change: the two node rows beside it are not
    plain), away from rigid walls (M + 1 nodes) and lossless. The rows outside [lo, hi) are a
    copy edge's ghost rows, exact copies of a neighbour's unknowns. Where ``copies`` (above,
    below) says the neighbour there corrects too, and the 2M − 1 rows a copy holds reach 2R
    (orders 6 and 8), they are readable and, where they meet the same conditions, in χ: s is
    computed there as the neighbour computes it, and they are never updated. Otherwise the
    correction stops R rows short of the edge, on both sides of it, and stays symmetric.
    χ: those nodes whose neighbours along the axes within the correction Laplacian's reach R are
    readable: plain, copies, held at zero or their odd images (the nodes of a side of sign −1 in
    ``signs``, top, bottom, left, right, and the ghost nodes beyond it); ring: the plain nodes in
    χ or within R of it along an axis.

    Parameters
    ----------
    tile
        The ``Tile``.
    medium
        Its physical medium (warpsonar/grid/media.py).
    signs
        The image sign of each side, (top, bottom, left, right).
    rows
        (lo, hi), the node rows that hold unknowns; default all.
    owned
        [nz1, nx1] bool: the nodes the tile owns (its band and dead nodes excluded); default all.
    copies
        (above, below): whether the neighbour across the copy edge there corrects too.
    """
    from scipy.ndimage import maximum_filter, minimum_filter

    M = tile.halo
    nz1, nx1 = tile.shape
    lo, hi = rows or (0, nz1)
    ok = np.zeros((nz1, nx1), dtype=bool)
    ok[1:nz1 - 1, 1:nx1 - 1] = True
    top, bottom, left, right = tile.pml
    ok[:top + M if top else 0] = False
    ok[nz1 - bottom - M if bottom else nz1:] = False
    ok[:, :left + M if left else 0] = False
    ok[:, nx1 - right - M if right else nx1:] = False
    bx, bz = np.asarray(medium.bx, dtype=float), np.asarray(medium.bz, dtype=float)
    same = lambda a, c: np.abs(a - c) <= 1e-9 * np.maximum(np.abs(a), np.abs(c))
    inner = (slice(1, -1), slice(1, -1))
    flat = np.zeros_like(ok)                       # one buoyancy on the node's four faces
    flat[inner] = (same(bx[1:-1, :-1], bx[1:-1, 1:]) & same(bx[1:-1, 1:], bz[:-1, 1:-1])
                   & same(bz[:-1, 1:-1], bz[1:, 1:-1]))
    ok &= flat & (minimum_filter(medium.k_unrelaxed, 3, mode="nearest") > 0)
    if medium.mechanisms:
        ok &= ~np.any(medium.weights != 0, axis=0)
    walls = wall_nodes(medium, M)
    if walls.any():
        ok &= ~maximum_filter(walls, 2 * M + 3, mode="constant")
    R = correction_order(tile.order) // 2          # the correction Laplacian's reach
    unknown = np.zeros_like(ok)
    unknown[lo:hi] = True
    copy = ok & ~unknown
    enough = 2 * M - 1 >= 2 * R                    # the copies reach far enough for both sides' s
    if not (copies[0] and enough):
        copy[:lo] = False
    if not (copies[1] and enough):
        copy[hi:] = False
    ok &= unknown if owned is None else unknown & np.asarray(owned, dtype=bool)
    zero = np.zeros_like(ok)                       # pressure-release sides: their nodes stay 0
    for side, sign in enumerate(signs):
        if sign == -1.0:
            zero[(0, -1, slice(None), slice(None))[side], (slice(None), slice(None), 0, -1)[side]] = True
    readable = np.pad(ok | copy | zero, R)         # and beyond an odd side its odd images, p's and s's
    for side, sign in enumerate(signs):
        if sign == -1.0:
            readable[((slice(0, R), slice(-R, None), slice(None), slice(None))[side],
                      (slice(None), slice(None), slice(0, R), slice(-R, None))[side])] = True
    cross = lambda a: [a[R + dj:R + dj + nz1, R + di:R + di + nx1]
                       for m in range(1, R + 1) for dj, di in ((m, 0), (-m, 0), (0, m), (0, -m))]
    chi = (ok | copy) & np.logical_and.reduce(cross(readable))
    ring = ok & np.logical_or.reduce([chi] + cross(np.pad(chi, R)))
    b = np.pad(bx, ((0, 0), (0, 1)), mode="edge")      # face i+½ → node i (its value on plain nodes)
    return CorrectionRegion(chi, ring, medium.k_unrelaxed, medium.k_unrelaxed * b)
