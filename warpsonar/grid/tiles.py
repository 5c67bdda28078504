"""Tiles: the discretisation of a scene, kept apart from its physics.

A ``Tile`` is a rectangular sub-grid with its own extent (metres), node spacing,
finite-difference order and halo width. Nodes sit at ``x_i = x0 + i dx`` (``i = 0..nx``) and
``z_j = z0 + j dz`` (``j = 0..nz``): a tile's edges lie exactly on nodes, which is where the
pressure-release (p = 0) and rigid (∂p/∂n = 0) conditions are imposed. Device arrays carry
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
from warpsonar.scene import SIDES

log = logging.getLogger("warpsonar")


@dataclass(frozen=True)
class Tile:
    """One rectangular sub-grid: extent in metres, node counts, spacing and FD order.

    Attributes
    ----------
    x
        (x0, x1) in m, absorbing layers included.
    z
        (z0, z1) in m, absorbing layers included.
    nx
        Cells along x (nx + 1 nodes).
    nz
        Cells along z (nz + 1 nodes).
    order
        The FD order of the space stencil.
    name
        How messages and layouts refer to the tile.
    pml
        Absorbing-layer cells outside the domain on each side: (top, bottom, left, right).
    time_order
        2: the leapfrog; 4: with its modified-equation correction (kernels/correction.py).
    """

    x: tuple[float, float]
    z: tuple[float, float]
    nx: int                       # cells along x (nx + 1 nodes)
    nz: int                       # cells along z (nz + 1 nodes)
    order: int
    name: str = "tile0"
    #: absorbing-layer cells outside the domain on each side: (top, bottom, left, right)
    pml: tuple[int, int, int, int] = (0, 0, 0, 0)
    #: 2: the leapfrog; 4: with its modified-equation correction (kernels/correction.py)
    time_order: int = 2

    def __post_init__(self):
        if self.order not in ORDERS:
            raise SceneError(f"tile '{self.name}': order = {self.order} is not one of {ORDERS}")
        if self.time_order not in TIME_ORDERS:
            raise SceneError(f"tile '{self.name}': time_order = {self.time_order} is not one of {TIME_ORDERS}")
        if self.nx < 1 or self.nz < 1:
            raise SceneError(f"tile '{self.name}' needs at least one cell on each axis, got {self.nx} x {self.nz}")
        if not (self.x[1] > self.x[0] and self.z[1] > self.z[0]):
            raise SceneError(f"tile '{self.name}' has an empty extent x = {self.x}, z = {self.z}")

    @property
    def dx(self) -> float:
        return (self.x[1] - self.x[0]) / self.nx

    @property
    def dz(self) -> float:
        return (self.z[1] - self.z[0]) / self.nz

    @property
    def spacing(self) -> tuple[float, float]:
        return (self.dx, self.dz)

    @property
    def halo(self) -> int:
        return self.order // 2

    @property
    def shape(self) -> tuple[int, int]:
        """Nodes (rows = z, columns = x), without the halo."""
        return (self.nz + 1, self.nx + 1)

    @property
    def padded_shape(self) -> tuple[int, int]:
        return (self.nz + 1 + 2 * self.halo, self.nx + 1 + 2 * self.halo)

    @property
    def cells(self) -> int:
        """Grid points updated each step (nodes)."""
        return (self.nz + 1) * (self.nx + 1)

    def x_nodes(self) -> np.ndarray:
        return self.x[0] + self.dx * np.arange(self.nx + 1)

    def z_nodes(self) -> np.ndarray:
        return self.z[0] + self.dz * np.arange(self.nz + 1)

    def contains(self, x: float, z: float) -> bool:
        return self.x[0] <= x <= self.x[1] and self.z[0] <= z <= self.z[1]

    @property
    def core(self) -> tuple[slice, slice]:
        """Node rows and columns of the area of interest (the tile without its absorbing layers)."""
        t, b, l, r = self.pml
        return slice(t, self.nz + 1 - b), slice(l, self.nx + 1 - r)

    @property
    def pml_cells(self) -> int:
        """Nodes that carry absorbing-layer memory variables (corners count twice)."""
        t, b, l, r = self.pml
        return (t + b) * (self.nx + 1) + (l + r) * (self.nz + 1)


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
    d = scene.domain
    nx = cells_along(d.x[1] - d.x[0], h)
    nz = cells_along(d.z[1] - d.z[0], h)
    dx, dz = (d.x[1] - d.x[0]) / nx, (d.z[1] - d.z[0]) / nz
    b = scene.boundary
    n = absorbing_cells(scene) if b.sides("absorbing") else 0
    t_, b_, l_, r_ = (n if getattr(b, s) == "absorbing" else 0 for s in SIDES)
    tile = Tile(x=(d.x[0] - l_ * dx, d.x[1] + r_ * dx), z=(d.z[0] - t_ * dz, d.z[1] + b_ * dz),
                nx=nx + l_ + r_, nz=nz + t_ + b_, order=order or scene.grid.order, pml=(t_, b_, l_, r_),
                time_order=scene.grid.time_order)
    log.debug("tile %s: %d x %d nodes, dx = %.6g m, dz = %.6g m, order %d, CFL r_max = %.4f",
              tile.name, *tile.shape[::-1], tile.dx, tile.dz, tile.order, cfl_limit(tile.order))
    return tile


def join_runs(tiles, axis: str = "x") -> tuple[list[Tile], list[list[Tile]]]:
    """Tiles of one spacing and order in a row along ``axis`` ("x": side by side over the same
    depths; "z": stacked over the same ranges), each meeting the next, joined into one tile
    named ``'a+b'`` whose absorbing layers are those of the outer sides: (the tiles, the
    members of each), in the order of the runs' first tiles along the axis."""
    along = (lambda t: t.z) if axis == "z" else (lambda t: t.x)
    across = (lambda t: t.x) if axis == "z" else (lambda t: t.z)
    same = slice(2, 4) if axis == "z" else slice(0, 2)   # the layers of the sides along the run: equal
    end = 1 if axis == "z" else 3                        # the layer at the run's far end: the last tile's

    def continues(a: Tile, b: Tile) -> bool:
        tol = 1e-9 * max(a.dx, a.dz)
        joins = (a.order == b.order and abs(a.dx - b.dx) <= tol and abs(a.dz - b.dz) <= tol
                 and abs(across(a)[0] - across(b)[0]) <= tol and abs(across(a)[1] - across(b)[1]) <= tol
                 and a.pml[same] == b.pml[same] and abs(along(a)[1] - along(b)[0]) <= tol)
        if joins and a.time_order != b.time_order:
            raise SceneError(f"tiles '{a.name}' (time order {a.time_order}) and '{b.name}' (time order "
                             f"{b.time_order}) have one spacing and order and meet along their whole side, so "
                             f"they run as one array: give them one time_order")
        return joins

    groups: list[list[Tile]] = []
    for t in sorted(tiles, key=lambda t: along(t)[0]):  # a tile's neighbour before it comes first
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
        pml = list(first.pml)
        pml[end] = last.pml[end]
        name = "+".join(t.name for t in g)
        if axis == "z":
            out.append(Tile(x=first.x, z=(first.z[0], last.z[1]), nx=first.nx, nz=sum(t.nz for t in g),
                            order=first.order, name=name, pml=tuple(pml), time_order=first.time_order))
        else:
            out.append(Tile(x=(first.x[0], last.x[1]), z=first.z, nx=sum(t.nx for t in g), nz=first.nz,
                            order=first.order, name=name, pml=tuple(pml), time_order=first.time_order))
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
