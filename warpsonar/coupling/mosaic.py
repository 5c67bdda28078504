"""The field of several tiles as one image: each tile's own nodes, and a composite on the grid
of the finest spacing over the domain (the snapshots of a tiled run).

Tiles of a stack span the whole width and their spacings are integer ratios of the finest
one, so every tile's node is a node of the finest grid. ``Mosaic`` takes, per tile, the
rows it owns (the bands, ghost and edge rows that another tile owns left out) without the
absorbing layers, interpolates each row linearly along x onto the finest columns, then every
finest row linearly in z between the nearest owned rows above and below (from whichever
tiles hold them). A node of any tile is thus reproduced exactly, and between a coarse tile's
last own row and the fine tile's first the composite is the straight line between them.

A layout of fine patches in a coarse array (warpsonar/coupling/patches.py) gives ``masks``, each tile's
own nodes: each tile's own bounding rows and columns are interpolated bilinearly onto the
finest nodes they span, the coarse array first, then the patches over it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


def _linear(x_from: np.ndarray, x_to: np.ndarray) -> sp.csr_matrix:
    """The [len(x_to), len(x_from)] matrix of piecewise-linear interpolation (x_from increasing;
    x_to inside its range)."""
    j = np.clip(np.searchsorted(x_from, x_to, side="right") - 1, 0, len(x_from) - 2) if len(x_from) > 1 else \
        np.zeros(len(x_to), dtype=int)
    if len(x_from) == 1:
        return sp.csr_matrix((np.ones(len(x_to)), (np.arange(len(x_to)), j)), shape=(len(x_to), 1))
    w = (x_to - x_from[j]) / (x_from[j + 1] - x_from[j])
    w = np.where(np.abs(w) < 1e-9, 0.0, np.where(np.abs(w - 1) < 1e-9, 1.0, w))   # nodes: exact
    rows = np.concatenate([np.arange(len(x_to))] * 2)
    cols = np.concatenate([j, j + 1])
    vals = np.concatenate([1 - w, w])
    keep = vals != 0
    return sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(len(x_to), len(x_from)))


@dataclass(frozen=True)
class TilePart:
    """The nodes of one tile that the mosaic shows: its rows ``rows`` (own, without absorbing
    layers) and columns ``cols`` of the tile's node array, at depths ``z`` and ranges ``x``."""

    name: str
    rows: np.ndarray
    cols: slice
    x: np.ndarray
    z: np.ndarray


class Mosaic:
    """Per tile, its own nodes of the domain; together, the composite on the finest grid."""

    def __init__(self, tiles, own_rows, domain, masks=()):
        (x0, x1), (z0, z1) = domain.x, domain.z
        hx = min(t.dx for t in tiles)
        hz = min(t.dz for t in tiles)
        self.x = x0 + hx * np.arange(int(round((x1 - x0) / hx)) + 1)
        self.z = z0 + hz * np.arange(int(round((z1 - z0) / hz)) + 1)
        self.parts = []
        self._boxes = None
        if masks:
            self._boxes = []
            for t, own in zip(tiles, masks):
                rows, cols = t.core
                r = np.nonzero(own.any(axis=1))[0]
                c = np.nonzero(own.any(axis=0))[0]
                keep_r = np.arange(max(r[0], rows.start), min(r[-1] + 1, rows.stop))
                keep_c = slice(max(c[0], cols.start), min(c[-1] + 1, cols.stop))
                zn, xn = t.z_nodes()[keep_r], t.x_nodes()[keep_c]
                self.parts.append(TilePart(t.name, keep_r, keep_c, xn, zn))
                zs = (self.z >= zn[0] - 1e-12) & (self.z <= zn[-1] + 1e-12)
                xs = (self.x >= xn[0] - 1e-12) & (self.x <= xn[-1] + 1e-12)
                self._boxes.append((t.dx, zs, xs, _linear(zn, self.z[zs]), _linear(xn, self.x[xs])))
            return
        for t, own in zip(tiles, own_rows):
            rows, cols = t.core
            zn, xn = t.z_nodes(), t.x_nodes()
            keep = np.arange(own.start, own.stop)
            keep = keep[(keep >= rows.start) & (keep < rows.stop)]
            self.parts.append(TilePart(t.name, keep, cols, xn[cols], zn[keep]))
        self._ax = [_linear(p.x, self.x) for p in self.parts]                  # [fine cols, tile cols]
        zs = np.concatenate([p.z for p in self.parts])
        order = np.argsort(zs, kind="stable")
        self._order = order
        self._az = _linear(zs[order], self.z)                                  # [fine rows, owned rows]

    def tile_fields(self, fields) -> list[np.ndarray]:
        """Each tile's shown nodes of its node array ``fields[k]`` (rows z, columns x)."""
        return [f[p.rows][:, p.cols] for f, p in zip(fields, self.parts)]

    def composite(self, fields) -> np.ndarray:
        """The fields of all tiles on the finest grid, [len(z), len(x)]."""
        if self._boxes is not None:
            out = np.zeros((len(self.z), len(self.x)))
            order = sorted(range(len(self._boxes)), key=lambda k: -self._boxes[k][0])     # the coarsest first
            parts = self.tile_fields(fields)
            for k in order:
                _, zs, xs, az, ax = self._boxes[k]
                out[np.ix_(zs, xs)] = np.asarray(az @ (ax @ parts[k].T).T)
            return out
        rows = np.concatenate([(ax @ part.T).T for ax, part in zip(self._ax, self.tile_fields(fields))])
        return np.asarray(self._az @ rows[self._order])


__all__ = ["Mosaic", "TilePart"]
