"""Tiles: the discretisation of a scene, kept apart from its physics.

A ``Tile`` is a rectangular sub-grid with its own extent (metres), node spacing,
finite-difference order and halo width, given per axis of the scene (``warpsonar.scene.axes``).
Nodes sit at ``x_i = x0 + i dx`` (``i = 0..nx``) along each axis: a tile's edges lie exactly on
nodes, which is where the pressure-release (p = 0) and rigid (∂p/∂n = 0) conditions are
imposed. Device arrays index the axes in reverse (rows = z, columns = x) and carry
``halo = order / 2`` ghost nodes on every side.

A scene without a layout runs on one tile (``single_tile``); a layout (``tiles/``,
warpsonar/coupling/layout.py) resolves to several, and tiles of one kind side by side run as one array
(``join_side_by_side``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.stencils import ORDERS, TIME_ORDERS, cfl_limit
from warpsonar.scene.axes import AXES, SIDE_ENDS, array_axes, side_of, sides_of

log = logging.getLogger("warpsonar")


@dataclass(frozen=True)
class Tile:
    """One rectangular sub-grid: its extent in metres, cells, FD order and absorbing layers.

    The tile carries one entry per axis of the scene (``warpsonar.scene.axes``: (x, z) in
    2-D), so the same object describes a tile of any dimension; ``x``, ``z``, ``nx``, ``dz``
    and so on name the entries of a 2-D tile.

    Attributes
    ----------
    extent
        ``(lo, hi)`` in m along each axis, absorbing layers included.
    divisions
        Cells along each axis (``n + 1`` nodes).
    order
        The FD order of the space stencil.
    name
        How messages and layouts refer to the tile.
    pml
        Absorbing-layer cells outside the domain on each side, in the order of
        ``sides`` (top, bottom, left, right in 2-D); default none.
    time_order
        2: the leapfrog; 4: with its modified-equation correction (kernels/correction.py).
    """

    extent: tuple[tuple[float, float], ...]
    divisions: tuple[int, ...]
    order: int
    name: str = "tile0"
    pml: tuple[int, ...] | None = None
    time_order: int = 2

    def __post_init__(self):
        if self.order not in ORDERS:
            raise SceneError(f"tile '{self.name}': order = {self.order} is not one of {ORDERS}")
        if self.time_order not in TIME_ORDERS:
            raise SceneError(f"tile '{self.name}': time_order = {self.time_order} is not one of {TIME_ORDERS}")
        if len(self.extent) not in AXES or len(self.divisions) != len(self.extent):
            raise SceneError(f"tile '{self.name}' needs an extent and a cell count for each of the axes "
                             f"{' or '.join(str(a) for a in AXES.values())}, got {len(self.extent)} and "
                             f"{len(self.divisions)}")
        object.__setattr__(self, "extent", tuple((float(lo), float(hi)) for lo, hi in self.extent))
        object.__setattr__(self, "divisions", tuple(int(n) for n in self.divisions))
        sides = sides_of(self.axes)
        pml = (0,) * len(sides) if self.pml is None else tuple(int(n) for n in self.pml)
        if len(pml) != len(sides):
            raise SceneError(f"tile '{self.name}': give its absorbing-layer cells for each side {sides}, "
                             f"got {self.pml}")
        object.__setattr__(self, "pml", pml)
        if min(self.divisions) < 1:
            raise SceneError(f"tile '{self.name}' needs at least one cell on each axis, got "
                             f"{' x '.join(str(n) for n in self.divisions)}")
        if not all(hi > lo for lo, hi in self.extent):
            raise SceneError(f"tile '{self.name}' has an empty extent "
                             f"{', '.join(f'{a} = {e}' for a, e in zip(self.axes, self.extent))}")

    @property
    def axes(self) -> tuple[str, ...]:
        """The tile's axes, in the order of ``extent`` and ``divisions``."""
        return AXES[len(self.extent)]

    @property
    def sides(self) -> tuple[str, ...]:
        """The tile's sides, in the order of ``pml``."""
        return sides_of(self.axes)

    def bounds(self, axis: str) -> tuple[float, float]:
        """``(lo, hi)`` along ``axis`` (m)."""
        return self.extent[self.axes.index(axis)]

    def count(self, axis: str) -> int:
        """Cells along ``axis``."""
        return self.divisions[self.axes.index(axis)]

    def step(self, axis: str) -> float:
        """The node spacing along ``axis`` (m)."""
        lo, hi = self.bounds(axis)
        return (hi - lo) / self.count(axis)

    def layers(self, side: str) -> int:
        """Absorbing-layer cells outside the domain on ``side``."""
        return self.pml[self.sides.index(side)]

    def nodes_along(self, axis: str) -> np.ndarray:
        """The node coordinates along ``axis`` (m): ``lo + i h``, ``i = 0..n``."""
        return self.bounds(axis)[0] + self.step(axis) * np.arange(self.count(axis) + 1)

    x = property(lambda self: self.bounds("x"), doc="(x0, x1) in m, absorbing layers included.")
    z = property(lambda self: self.bounds("z"), doc="(z0, z1) in m, absorbing layers included.")
    nx = property(lambda self: self.count("x"), doc="Cells along x (nx + 1 nodes).")
    nz = property(lambda self: self.count("z"), doc="Cells along z (nz + 1 nodes).")
    dx = property(lambda self: self.step("x"), doc="The node spacing along x (m).")
    dz = property(lambda self: self.step("z"), doc="The node spacing along z (m).")

    @property
    def spacing(self) -> tuple[float, ...]:
        """The node spacing along each axis (m)."""
        return tuple(self.step(a) for a in self.axes)

    @property
    def halo(self) -> int:
        """Ghost nodes on each side of the device arrays (order / 2)."""
        return self.order // 2

    @property
    def shape(self) -> tuple[int, ...]:
        """Nodes along each array axis (z first: rows = z, columns = x), without the halo."""
        return tuple(self.count(a) + 1 for a in array_axes(self.axes))

    @property
    def padded_shape(self) -> tuple[int, ...]:
        """``shape`` with the halo on both ends of each axis."""
        return tuple(n + 2 * self.halo for n in self.shape)

    @property
    def cells(self) -> int:
        """Grid points updated each step (nodes)."""
        return math.prod(self.shape)

    def x_nodes(self) -> np.ndarray:
        """The node coordinates along x (m)."""
        return self.nodes_along("x")

    def z_nodes(self) -> np.ndarray:
        """The node coordinates along z (m)."""
        return self.nodes_along("z")

    @property
    def core(self) -> tuple[slice, ...]:
        """Node slices, per array axis, of the area of interest (the tile without its absorbing
        layers)."""
        return tuple(slice(self.layers(side_of(a, 0)), self.count(a) + 1 - self.layers(side_of(a, 1)))
                     for a in array_axes(self.axes))

    def grown(self, cells, step: float | None = None, edges=None, pml=None) -> "Tile":
        """This tile with more cells beyond some of its sides.

        Parameters
        ----------
        cells
            ``{side: cells}`` added beyond each side named.
        step
            The spacing those cells have (m); by default the tile's own along each axis.
        edges
            ``{side: coordinate}`` where a side named ends instead (m), for the caller that
            already knows it.
        pml
            The new tile's absorbing-layer cells per side; by default this tile's.
        """
        edges = edges or {}
        extent, divisions = [list(e) for e in self.extent], list(self.divisions)
        for side, n in cells.items():
            axis, end = SIDE_ENDS[side]
            k = self.axes.index(axis)
            h = self.step(axis) if step is None else step
            if side in edges:
                extent[k][end] = edges[side]
            else:
                extent[k][end] = extent[k][end] - n * h if end == 0 else extent[k][end] + n * h
            divisions[k] += n
        return Tile(extent=tuple(tuple(e) for e in extent), divisions=tuple(divisions), order=self.order,
                    name=self.name, pml=self.pml if pml is None else pml, time_order=self.time_order)

    @property
    def pml_cells(self) -> int:
        """Nodes that carry absorbing-layer memory variables (those in two layers count twice)."""
        total = 0
        for side, n in zip(self.sides, self.pml):
            axis = SIDE_ENDS[side][0]
            total += n * math.prod(self.count(a) + 1 for a in self.axes if a != axis)
        return total


def cells_along(length: float, h_max: float) -> int:
    """Fewest cells whose spacing does not exceed ``h_max`` (relative slack 1e-9)."""
    return max(1, math.ceil(length / h_max * (1 - 1e-9)))


def absorbing_cells(scene) -> int:
    """Cells of every absorbing layer: ``[boundary.absorbing] cells`` or one wavelength at the
    scene's highest frequency (at least 10)."""
    from warpsonar.grid.absorbing import default_cells

    cells = scene.boundary.absorbing.cells
    if cells is not None:
        return int(cells)
    return default_cells(scene.points_per_wavelength())


def single_tile(scene, order: int | None = None) -> Tile:
    """The whole domain as one tile at the scene's spacing and order.

    Each axis gets the largest spacing not above the target that divides its extent into an
    integer number of cells, so both edges fall on nodes (dx and dz may differ slightly).
    Absorbing sides add their layer outside the domain, so the domain stays the area of interest.

    Parameters
    ----------
    scene
        A ``Scene``.
    order
        The tile's order instead of the scene's ``grid.order``.
    """
    h = scene.spacing()                  # the largest spacing the scene's [grid] allows
    d, b = scene.domain, scene.boundary
    n = absorbing_cells(scene) if b.sides("absorbing") else 0
    axes = d.axes
    layer = {s: n if getattr(b, s) == "absorbing" else 0 for s in sides_of(axes)}
    extent, divisions = [], []
    for axis, (lo, hi) in zip(axes, d.extent):
        cells = cells_along(hi - lo, h)
        step = (hi - lo) / cells
        before, after = layer[side_of(axis, 0)], layer[side_of(axis, 1)]
        extent.append((lo - before * step, hi + after * step))
        divisions.append(cells + before + after)
    tile = Tile(extent=tuple(extent), divisions=tuple(divisions), order=order or scene.grid.order,
                pml=tuple(layer.values()), time_order=scene.grid.time_order)
    log.debug("tile %s: %d x %d nodes, dx = %.6g m, dz = %.6g m, order %d, CFL r_max = %.4f",
              tile.name, *tile.shape[::-1], tile.dx, tile.dz, tile.order, cfl_limit(tile.order))
    return tile


def join_runs(tiles, axis: str = "x") -> tuple[list[Tile], list[list[Tile]]]:
    """Tiles of one spacing and order in a row along ``axis`` ("x": side by side over the same
    depths; "z": stacked over the same ranges), each meeting the next, joined into one tile
    named ``'a+b'`` whose absorbing layers are those of the outer sides: (the tiles, the
    members of each), in the order of the runs' first tiles along the axis."""
    last_side = side_of(axis, 1)

    def continues(a: Tile, b: Tile) -> bool:
        tol = 1e-9 * max(a.spacing)
        across = [e for e in a.axes if e != axis]
        joins = (a.order == b.order and all(abs(p - q) <= tol for p, q in zip(a.spacing, b.spacing))
                 and all(abs(a.bounds(e)[k] - b.bounds(e)[k]) <= tol for e in across for k in (0, 1))
                 and all(a.layers(s) == b.layers(s) for s in a.sides if SIDE_ENDS[s][0] != axis)
                 and abs(a.bounds(axis)[1] - b.bounds(axis)[0]) <= tol)
        if joins and a.time_order != b.time_order:
            raise SceneError(f"tiles '{a.name}' (time order {a.time_order}) and '{b.name}' (time order "
                             f"{b.time_order}) have one spacing and order and meet along their whole side, so "
                             f"they run as one array: give them one time_order")
        return joins

    groups: list[list[Tile]] = []
    for t in sorted(tiles, key=lambda t: t.bounds(axis)[0]):  # a tile's neighbour before it comes first
        g = next((g for g in groups if continues(g[-1], t)), None)
        if g is None:
            groups.append([t])
        else:
            g.append(t)
    out = []
    for g in groups:
        if len(g) == 1:
            out.append(g[0])
            continue
        first, last = g[0], g[-1]
        k = first.axes.index(axis)
        extent = list(first.extent)
        extent[k] = (first.extent[k][0], last.extent[k][1])
        divisions = list(first.divisions)
        divisions[k] = sum(t.divisions[k] for t in g)
        pml = tuple(last.layers(s) if s == last_side else first.layers(s) for s in first.sides)
        out.append(Tile(extent=tuple(extent), divisions=tuple(divisions), order=first.order,
                        name="+".join(t.name for t in g), pml=pml, time_order=first.time_order))
    return out, groups


def join_side_by_side(tiles) -> tuple[tuple[Tile, ...], tuple[tuple[str, ...], ...]]:
    """Tiles of one spacing and order that sit side by side over the same depths are one array.

    Two such tiles sharing a vertical edge discretise their union exactly as one tile does: the
    same nodes, the same stencil, the same materials. So they are joined (left to right, into
    a tile named ``'a+b'``, its absorbing layers those of the outer sides; ``join_runs``)
    before the tiles are coupled, and the interface never sees the edge between them: a
    T-junction whose lower (or upper) tiles are of one kind is a straight edge.

    Returns
    -------
    tiles : tuple of Tile
        The joined tiles, in the order of their first member.
    members : tuple of tuple of str
        The member names of each.
    """
    tiles = list(tiles)
    out, groups = join_runs(tiles, "x")
    order = {t.name: k for k, t in enumerate(tiles)}
    pairs = sorted(zip(out, groups), key=lambda p: min(order[t.name] for t in p[1]))
    return tuple(t for t, _ in pairs), tuple(tuple(t.name for t in g) for _, g in pairs)
