"""Tile layouts: which tiles cover a scene's domain, each with its own spacing and order.

A layout is data, kept apart from the scene's physics: a ``TileLayout`` of
``TileSpec`` (an extent in metres, a node spacing ``dx`` or points per wavelength ``ppw``,
and a finite-difference ``order``), read from a TOML file of ``[[tile]]`` tables
(``load_layout``, ``parse_layout``; the files live in ``tiles/``, the format is in
docs/tiles.md) or chosen from the scene (``warpsonar.coupling.automatic.auto_layout``).

``resolve_layout`` turns a layout into ``Tile`` objects for one
scene and validates it before anything is allocated: the tiles cover the domain exactly (no gap,
no overlap, nothing outside); every tile is a whole number of cells; neighbours that share an
edge have an integer spacing ratio of 1 to 8, the same on both axes; the coarser tile's nodes on
a shared edge are nodes of the finer one, and the edge runs from node to node of both; every
tile is at least as thick as the halos that reach into it. Each failure is a
``SceneError`` of one sentence that names the tiles at fault.
``interfaces`` lists the shared edges of resolved tiles as ``Interface`` records, the
input of the interface design.

This module imports numpy only; no Warp, no allocation of fields.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import pathlib
import re
import tomllib
from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass
from typing import Any

import numpy as np

from warpsonar.checks import (check_number, check_optional_number, check_order, describe_value, key_context,
                              key_name)
from warpsonar.checks import set_field as _set
from warpsonar.errors import SceneError
from warpsonar.grid.tiles import Tile, absorbing_cells, cells_along
from warpsonar.scene import SIDES
from warpsonar.scene.axes import AXES, SIDE_ENDS, AxisExtent, opposite, side_of

log = logging.getLogger("warpsonar")

__all__ = ["MAX_RATIO", "SIDES", "Interface", "TileLayout", "TileSpec", "interfaces", "load_layout",
           "parse_layout", "resolve_layout"]

#: Largest spacing ratio between two tiles that share an edge.
MAX_RATIO = 8
#: Relative tolerance of "a whole number": |n − round(n)| ≤ 1e-6 · round(n).
_WHOLE = 1e-6
#: ... of a spacing ratio (each spacing may be 1e-6 off a whole number of cells).
_RATIO = 2.5e-6
#: ... of the base spacing that the ppw snapping chooses itself (edges exactly on its nodes).
_EXACT = 1e-9
#: Geometric tolerance, relative to the size of the layout's bounding box.
_GEOM = 1e-9
#: The ppw snapping looks for a base spacing down to this fraction of the finest target.
_BASE_SEARCH = 2
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")
_TILE_KEYS = ("name", "x", "z", "dx", "dz", "ppw", "order", "time_order")
_PPW_WARN = 4.0


# --------------------------------------------------------------------------- small helpers

def _whole(v: float, rel: float = _WHOLE) -> int | None:
    """``round(v)`` if ``v`` is a whole number of at least 1 (relative tolerance ``rel``)."""
    n = round(v)
    if n >= 1 and abs(v - n) <= rel * n:
        return int(n)
    return None


def _integral(v: float) -> bool:
    """Whether ``v`` (any sign, possibly 0) is an integer to within 1e-6 · max(1, |v|)."""
    return abs(v - round(v)) <= _WHOLE * max(1.0, abs(v))


def _iv(a: tuple[float, float]) -> str:
    return f"[{a[0]:g}, {a[1]:g}]"


def _h(v: float) -> str:
    return f"{v:.6g}"


def _names(tiles: Sequence[Any]) -> str:
    return ", ".join(f"'{t.name}'" for t in tiles)


def _tol(boxes: Sequence[Any]) -> float:
    axes = boxes[0].axes
    lo = {a: min(b.bounds(a)[0] for b in boxes) for a in axes}
    hi = {a: max(b.bounds(a)[1] for b in boxes) for a in axes}
    return _GEOM * max(max(hi[a] - lo[a], abs(lo[a]), abs(hi[a])) for a in axes)


def _pair(value: Any, key: str) -> tuple[float, float]:
    """An increasing interval ``[lo, hi]`` in m."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(f"{key} must be an array of two numbers [{key[-1]}0, {key[-1]}1] in m, got "
                         f"{describe_value(value)}")
    lo = check_number(value[0], f"{key}[0]", "m")
    hi = check_number(value[1], f"{key}[1]", "m")
    if not hi > lo:
        raise SceneError(f"{key} = {_iv((lo, hi))} must be increasing: give [start, end] in m with "
                         f"start < end")
    return (lo, hi)


def _fitting_spacings(lengths: Sequence[float], h: float) -> tuple[float | None, float | None]:
    """The nearest spacings below and above ``h`` (within a factor 2) that divide every length
    into a whole number of cells."""
    ref = max(lengths)
    n0 = ref / h
    finer = coarser = None
    for n in range(max(1, math.ceil(n0)), 2 * math.ceil(n0) + 8):
        s = ref / n
        if s < h and all(_whole(L / s, _EXACT) for L in lengths):
            finer = s
            break
    for n in range(max(1, math.floor(n0)), 0, -1):
        s = ref / n
        if s > 2 * h:
            break
        if s > h and all(_whole(L / s, _EXACT) for L in lengths):
            coarser = s
            break
    return finer, coarser


def _cells(length: float, s: float) -> int:
    return round(length / s)


# --------------------------------------------------------------------------- specs

@dataclass(frozen=True)
class TileSpec(AxisExtent):
    """One tile of a layout, before it is resolved against a scene.

    ``x = (x0, x1)`` and ``z = (z0, z1)``: the extent in metres (z positive down). Exactly one
    of ``dx`` (the node spacing, m) and ``ppw`` (points per wavelength at the scene's highest
    frequency and slowest sound speed; snapped by ``resolve_layout``). ``dz`` (m, only with
    ``dx``) gives a different spacing along z; by default the cells are square. ``order``: the
    finite-difference order, 2, 4, 6 or 8. ``time_order``: 2 (the leapfrog) or 4 (with its
    modified-equation correction, kernels/correction.py); None: the scene's ``[grid]
    time_order``. A given spacing must divide the extent into a whole number of cells (to 1e-6
    relative); the error names the nearest spacings that do. ``name``: letters, digits, ``_``,
    ``.`` and ``-``.
    """

    name: str
    x: tuple[float, float]
    z: tuple[float, float]
    order: int
    _: KW_ONLY
    dx: float | None = None
    ppw: float | None = None
    dz: float | None = None
    time_order: int | None = None

    def __post_init__(self):
        nk = key_name(self, "name")
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise SceneError(f"{nk} must be a non-empty string of letters, digits, '_', '.' and '-', "
                             f"got {describe_value(self.name)}")
        _set(self, "x", _pair(self.x, self._key("x")))
        _set(self, "z", _pair(self.z, self._key("z")))
        _set(self, "order", check_order(self.order, self._key("order")))
        if self.time_order is not None:
            _set(self, "time_order", check_order(self.time_order, self._key("time_order"), time=True))
        dk, pk, zk = self._key("dx"), self._key("ppw"), self._key("dz")
        if self.dx is not None and self.ppw is not None:
            raise SceneError(f"{dk} and {pk} cannot both be given: choose a node spacing in m ({dk}) "
                             f"or points per wavelength ({pk})")
        if self.dz is not None and self.dx is None:
            raise SceneError(f"{zk} is only used with {dk}: give {dk} (and {zk} if the spacing along z "
                             f"differs), or {pk} alone")
        if self.dx is None and self.ppw is None:
            raise SceneError(f"{dk} or {pk} is required: give the node spacing in m ({dk}) or the "
                             f"points per wavelength at the scene's highest frequency ({pk})")
        _set(self, "dx", check_optional_number(self.dx, dk, "m", positive=True))
        _set(self, "dz", check_optional_number(self.dz, zk, "m", positive=True))
        _set(self, "ppw", check_optional_number(self.ppw, pk, "points per wavelength", positive=True))
        if self.ppw is not None and self.ppw < _PPW_WARN:
            log.warning("%s = %g points per wavelength is below %g: dispersion error will dominate the "
                        "result in this tile", pk, self.ppw, _PPW_WARN)
        if self.dx is not None:
            self._check_whole()

    def _key(self, field: str) -> str:
        key = key_name(self, field)
        return f"TileSpec('{self.name}').{field}" if key.startswith("TileSpec.") else key

    @property
    def width(self) -> float:
        return self.x[1] - self.x[0]

    @property
    def depth(self) -> float:
        return self.z[1] - self.z[0]

    @property
    def spacings(self) -> tuple[float, float] | None:
        """``(dx, dz)`` in m when the spacing is given, None for a ``ppw`` tile."""
        if self.dx is None:
            return None
        return (self.dx, self.dz if self.dz is not None else self.dx)

    def _check_whole(self) -> None:
        dx, dz = self.spacings
        nx, nz = self.width / dx, self.depth / dz
        bad = [(a, L, n) for a, L, n in (("x", self.width, nx), ("z", self.depth, nz)) if not _whole(n)]
        if not bad:
            return
        what = " and ".join(f"{a} = {_iv(getattr(self, a))} m is {n:.6g} cells" for a, _, n in bad)
        if self.dz is None:
            key, h, lengths = self._key("dx"), dx, (self.width, self.depth)
        elif bad[0][0] == "x":
            key, h, lengths = self._key("dx"), dx, (self.width,)
        else:
            key, h, lengths = self._key("dz"), dz, (self.depth,)
        finer, coarser = _fitting_spacings(lengths, h)
        fits = [s for s in (finer, coarser) if s is not None]
        if fits:
            shown = " and ".join(
                f"{_h(s)} m ({' x '.join(str(_cells(L, s)) for L in lengths)} cells)" for s in fits)
            hint = (f"the nearest spacings that fit are {shown}" if len(fits) > 1
                    else f"the nearest spacing that fits is {shown}")
        else:
            hint = (f"no spacing within a factor 2 of {_h(h)} m divides both x and z; give "
                    f"{self._key('dz')} for the spacing along z, or change the extent")
        raise SceneError(f"{key} = {_h(h)} m does not divide tile '{self.name}' into whole cells "
                         f"({what}): {hint}")


@dataclass(frozen=True)
class TileLayout:
    """The tiles of a layout, its TOML text and where it came from.

    The checks that need a scene are ``resolve_layout``'s.

    Attributes
    ----------
    tiles
        ``TileSpec``, at least one, unique names, no two overlapping.
    text
        The layout's TOML (provenance; made from the tiles when empty).
    source
        The file or rule it came from.
    """

    tiles: tuple[TileSpec, ...]
    text: str = ""
    source: str = ""

    def __post_init__(self):
        tiles = self.tiles
        if isinstance(tiles, TileSpec):
            tiles = (tiles,)
        if not isinstance(tiles, (list, tuple)):
            raise SceneError(f"TileLayout.tiles must be a tuple of TileSpec, got {describe_value(tiles)}")
        if not tiles:
            raise SceneError("the layout has no tiles: add one [[tile]] per tile with x, z, dx or ppw, "
                             "and order")
        for i, t in enumerate(tiles):
            if not isinstance(t, TileSpec):
                raise SceneError(f"TileLayout.tiles[{i}] must be a TileSpec, got {describe_value(t)}")
        seen: dict[str, int] = {}
        for i, t in enumerate(tiles):
            if t.name in seen:
                raise SceneError(f"tile[{seen[t.name]}] and tile[{i}] are both named '{t.name}': give "
                                 f"each tile a unique name")
            seen[t.name] = i
        _set(self, "tiles", tuple(tiles))
        for name in ("text", "source"):
            if not isinstance(getattr(self, name), str):
                raise SceneError(f"TileLayout.{name} must be a string, got "
                                 f"{describe_value(getattr(self, name))}")
        _check_overlaps(self.tiles)
        if not self.text:
            _set(self, "text", self.to_toml())

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tiles)

    def tile(self, name: str) -> TileSpec:
        """The tile called ``name``."""
        for t in self.tiles:
            if t.name == name:
                return t
        raise SceneError(f"the layout has no tile '{name}': its tiles are {_names(self.tiles)}")

    def to_toml(self) -> str:
        """The layout as a tile-layout file (floats written exactly, so it reads back equal)."""
        lines = []
        for t in self.tiles:
            lines += ["[[tile]]", f'name = "{t.name}"', f"x = [{t.x[0]!r}, {t.x[1]!r}]",
                      f"z = [{t.z[0]!r}, {t.z[1]!r}]"]
            if t.dx is not None:
                lines.append(f"dx = {t.dx!r}")
            if t.dz is not None:
                lines.append(f"dz = {t.dz!r}")
            if t.ppw is not None:
                lines.append(f"ppw = {t.ppw!r}")
            lines.append(f"order = {t.order}")
            if t.time_order is not None:
                lines.append(f"time_order = {t.time_order}")
            lines.append("")
        return "\n".join(lines)

    def describe(self) -> str:
        parts = []
        for t in self.tiles:
            h = f"dx = {_h(t.dx)} m" if t.dx is not None else f"ppw = {t.ppw:g}"
            when = f", time order {t.time_order}" if t.time_order is not None else ""
            parts.append(f"'{t.name}' x = {_iv(t.x)}, z = {_iv(t.z)} m, {h}, order {t.order}{when}")
        return f"{len(self.tiles)} tile{'s' if len(self.tiles) != 1 else ''}: " + "; ".join(parts)


@dataclass(frozen=True)
class Interface:
    """An edge shared by two resolved tiles.

    Attributes
    ----------
    a, b
        The tile names.
    side_a, side_b
        The side of each that lies on the edge (one of ``SIDES``; "top" is the smaller z).
    start, end
        The shared edge's lower and upper corners, one coordinate per axis (m): the ends of
        a segment in 2-D.
    ratio
        The coarser spacing over the finer one (1 to 8).
    coarse
        The coarser tile's name (``a`` when the ratio is 1).
    """

    a: str
    side_a: str
    b: str
    side_b: str
    start: tuple[float, float]
    end: tuple[float, float]
    ratio: int
    coarse: str

    @property
    def fine(self) -> str:
        """The finer tile's name (``b`` when the ratio is 1)."""
        return self.b if self.coarse == self.a else self.a

    @property
    def normal(self) -> str:
        """The axis across the edge: "z" for a top/bottom edge, "x" for a left/right one."""
        return SIDE_ENDS[self.side_a][0]

    @property
    def size(self) -> float:
        """The shared edge's length (m; its area in m² in 3-D)."""
        axes = AXES[len(self.start)]
        return math.prod(e - s for a, s, e in zip(axes, self.start, self.end) if a != self.normal)


# --------------------------------------------------------------------------- geometry

def _contacts(boxes: Sequence[Any], tol: float) -> list[tuple[int, int, str, str, tuple, tuple]]:
    """Pairs of boxes (anything with ``axes`` and ``bounds``) that share an edge of positive
    size: ``(i, j, side_i, side_j, start, end)`` with i < j, ``start`` and ``end`` the shared
    edge's corners (one coordinate per axis)."""
    out = []
    for i, a in enumerate(boxes):
        for j in range(i + 1, len(boxes)):
            b = boxes[j]
            for axis in a.axes:
                for end in (1, 0):
                    line = a.bounds(axis)[end]
                    if abs(line - b.bounds(axis)[1 - end]) > tol:
                        continue
                    shared = {e: (max(a.bounds(e)[0], b.bounds(e)[0]), min(a.bounds(e)[1], b.bounds(e)[1]))
                              for e in a.axes if e != axis}
                    if all(hi - lo > tol for lo, hi in shared.values()):
                        side = side_of(axis, end)
                        corner = lambda k: tuple(line if e == axis else shared[e][k] for e in a.axes)
                        out.append((i, j, side, opposite(side), corner(0), corner(1)))
    return out


def _check_overlaps(specs: Sequence[Any]) -> None:
    tol = _tol(specs)
    for i, a in enumerate(specs):
        for b in specs[i + 1:]:
            common = {e: (max(a.bounds(e)[0], b.bounds(e)[0]), min(a.bounds(e)[1], b.bounds(e)[1])) for e in a.axes}
            if all(hi - lo > tol for lo, hi in common.values()):
                where = ", ".join(f"{e} = {_iv(v)}" for e, v in common.items())
                raise SceneError(f"tiles '{a.name}' and '{b.name}' overlap in {where} m: "
                                 f"tiles must meet edge to edge, without overlapping")


def _merged(values: list[float], tol: float) -> list[float]:
    out: list[float] = []
    for v in sorted(values):
        if not out or v - out[-1] > tol:
            out.append(v)
    return out


def _check_domain(specs: Sequence[TileSpec], domain) -> None:
    """Every tile inside the domain, and the tiles together cover it (no gap)."""
    tol = _tol(list(specs) + [domain])
    d = domain
    for t in specs:
        if (t.x[0] < d.x[0] - tol or t.x[1] > d.x[1] + tol or t.z[0] < d.z[0] - tol
                or t.z[1] > d.z[1] + tol):
            raise SceneError(f"tile '{t.name}' (x = {_iv(t.x)}, z = {_iv(t.z)} m) reaches outside the "
                             f"domain x = {_iv(d.x)}, z = {_iv(d.z)} m: tiles must lie inside [domain] "
                             f"(absorbing layers are added outside it automatically)")
    xs = _merged([d.x[0], d.x[1]] + [v for t in specs for v in t.x], tol)
    zs = _merged([d.z[0], d.z[1]] + [v for t in specs for v in t.z], tol)

    def covered(i: int, j: int) -> bool:
        xc, zc = 0.5 * (xs[i] + xs[i + 1]), 0.5 * (zs[j] + zs[j + 1])
        return any(t.x[0] < xc < t.x[1] and t.z[0] < zc < t.z[1] for t in specs)

    for j in range(len(zs) - 1):
        for i in range(len(xs) - 1):
            if covered(i, j):
                continue
            k = i
            while k + 1 < len(xs) - 1 and not covered(k + 1, j):
                k += 1
            gx, gz = (xs[i], xs[k + 1]), (zs[j], zs[j + 1])
            near = [t for t in specs if t.x[0] <= gx[1] + tol and t.x[1] >= gx[0] - tol
                    and t.z[0] <= gz[1] + tol and t.z[1] >= gz[0] - tol]
            by = f" next to tile{'s' if len(near) > 1 else ''} {_names(near)}" if near else ""
            raise SceneError(f"the tiles leave a gap at x = {_iv(gx)}, z = {_iv(gz)} m{by}: the tiles must "
                             f"cover the domain x = {_iv(d.x)}, z = {_iv(d.z)} m; extend a tile or add one "
                             f"there")


# --------------------------------------------------------------------------- spacings

def _ratio_ok(h1: float, h2: float) -> bool:
    r = max(h1, h2) / min(h1, h2)
    n = _whole(r, _RATIO)
    return n is not None and n <= MAX_RATIO


def _snap_spacings(specs: Sequence[TileSpec], domain, wavelength: float) -> list[tuple[float, float]]:
    """(dx, dz) of every tile: given ones as they are, ``ppw`` ones snapped (docs/tiles.md).

    All tiles ``ppw``: the finest target h_min = λ_min / max(ppw) sets a base spacing h0 (per
    axis); each tile takes an integer multiple m·h0, m = ⌊h_target / h_min⌋ (1 to 8), visiting
    tiles from the finest target up and lowering m until it divides or is divided by the m of
    every neighbour already visited; h0 is then the largest spacing ≤ h_min (down to h_min / 2)
    that puts every tile edge at a multiple of that tile's m·h0 from the domain's origin.
    Mixed with ``dx`` tiles: h0 is the finest given spacing, and each ``ppw`` tile takes the
    largest m·h0 (m = 1..8) not above its target that divides its extent into whole cells and
    is in an integer ratio with every neighbour resolved so far.
    """
    n = len(specs)
    target = [t.dx if t.dx is not None else wavelength / t.ppw for t in specs]
    out: list[tuple[float, float] | None] = [t.spacings for t in specs]
    ppw = [i for i in range(n) if specs[i].ppw is not None]
    if not ppw:
        return out  # type: ignore[return-value]
    tol = _tol(specs)
    neighbours: dict[int, set[int]] = {i: set() for i in range(n)}
    for i, j, *_ in _contacts(specs, tol):
        neighbours[i].add(j)
        neighbours[j].add(i)
    visit = sorted(ppw, key=lambda i: (target[i], i))

    if len(ppw) == n:
        h_min = target[visit[0]]
        m: dict[int, int] = {}
        for i in visit:
            mi = max(1, min(MAX_RATIO, math.floor(target[i] / h_min * (1 + 1e-9))))
            while mi > 1 and not all(max(mi, m[j]) % min(mi, m[j]) == 0 for j in neighbours[i] if j in m):
                mi -= 1
            m[i] = mi
        base = []
        for axis in ("x", "z"):
            lo, hi = getattr(domain, axis)
            offsets = [(e - lo) / m[i] for i in range(n) for e in getattr(specs[i], axis) if e - lo > tol]
            n0 = cells_along(hi - lo, h_min)
            for cells in range(n0, _BASE_SEARCH * n0 + 8):
                h0 = (hi - lo) / cells
                if all(_whole(v / h0, _EXACT) for v in offsets):
                    base.append(h0)
                    break
            else:
                raise SceneError(f"the tile edges along {axis} admit no common node spacing between "
                                 f"{_h(h_min / _BASE_SEARCH)} and {_h(h_min)} m for the ppw tiles "
                                 f"{_names(specs)}: give the tiles dx values (docs/tiles.md), or move their "
                                 f"edges to round multiples of a common spacing")
        for i in ppw:
            out[i] = (m[i] * base[0], m[i] * base[1])
        return out  # type: ignore[return-value]

    fixed = [out[i] for i in range(n) if out[i] is not None]
    h0x, h0z = min(s[0] for s in fixed), min(s[1] for s in fixed)
    for i in visit:
        t = specs[i]
        if target[i] < min(h0x, h0z) * (1 - 1e-9):
            raise SceneError(f"tile '{t.name}' asks for ppw = {t.ppw:g} (a spacing of {_h(target[i])} m), finer "
                             f"than the finest dx of the layout ({_h(min(h0x, h0z))} m): in a layout with dx "
                             f"tiles, give this tile a dx too")
        top = max(1, min(MAX_RATIO, math.floor(target[i] / h0x * (1 + 1e-9))))
        for mi in range(top, 0, -1):
            s = (mi * h0x, mi * h0z)
            if not (_whole(t.width / s[0]) and _whole(t.depth / s[1])):
                continue
            if all(_ratio_ok(s[0], out[j][0]) for j in neighbours[i] if out[j] is not None):
                out[i] = s
                break
        else:
            raise SceneError(f"tile '{t.name}' (ppw = {t.ppw:g}) fits no multiple 1 to {top} of the finest "
                             f"dx = {_h(h0x)} m that divides its extent into whole cells and is in an integer "
                             f"ratio with its neighbours {_names([specs[j] for j in sorted(neighbours[i])])}: "
                             f"give it a dx")
    return out  # type: ignore[return-value]


# --------------------------------------------------------------------------- neighbours

def _pair_ratio(a: Tile, b: Tile, start, end) -> int:
    """The integer spacing ratio of two tiles that share an edge, or a SceneError."""
    where = _edge_words(start, end)
    ratios = []
    for axis in a.axes:
        ha, hb = a.step(axis), b.step(axis)
        f = b if ha >= hb else a
        hc, hf = max(ha, hb), min(ha, hb)
        r = hc / hf
        n = _whole(r, _RATIO)
        if n is None:
            lo, hi = max(1, math.floor(r)), math.ceil(r)
            hint = f"{_h(hc / lo)} or {_h(hc / hi)} m" if lo != hi else f"{_h(hc / lo)} m"
            raise SceneError(f"tiles '{a.name}' (d{axis} = {_h(ha)} m) and '{b.name}' (d{axis} = {_h(hb)} m) "
                             f"meet {where} with a spacing ratio of {r:.7g}, not an integer: neighbouring "
                             f"spacings must be in a ratio of 1, 2, ..., {MAX_RATIO} (for example "
                             f"d{axis} = {hint} for '{f.name}')")
        if n > MAX_RATIO:
            raise SceneError(f"tiles '{a.name}' (d{axis} = {_h(ha)} m) and '{b.name}' (d{axis} = {_h(hb)} m) "
                             f"meet {where} with a spacing ratio of {n}, above the largest supported ratio "
                             f"{MAX_RATIO}: add a tile of intermediate spacing between them, or bring their "
                             f"spacings closer")
        ratios.append(n)
    if len(set(ratios)) > 1:
        along = " but ".join(f"{n} along {axis}" for n, axis in zip(ratios, a.axes))
        raise SceneError(f"tiles '{a.name}' and '{b.name}' meet {where} with a spacing ratio of {along}: the "
                         f"ratio must be the same on every axis")
    return ratios[0]


def _edge_words(start, end) -> str:
    if start[0] == end[0]:
        return f"along x = {start[0]:g} m, z = {_iv((start[1], end[1]))} m"
    return f"along z = {start[1]:g} m, x = {_iv((start[0], end[0]))} m"


def _coarse_fine(a: Tile, b: Tile, side_a: str) -> tuple[str, Tile, Tile, float, float, float]:
    along = "z" if side_a in ("left", "right") else "x"
    ha, hb = a.step(along), b.step(along)
    c, f = (a, b) if ha >= hb else (b, a)
    return along, c, f, c.step(along), f.step(along), c.bounds(along)[0]


def _check_lattice(a: Tile, b: Tile, side_a: str, start, end) -> None:
    """The coarser tile's nodes on the shared edge are nodes of the finer one."""
    along, c, f, hc, hf, c0 = _coarse_fine(a, b, side_a)
    f0 = f.bounds(along)[0]
    offset = (c0 - f0) / hf
    if not _integral(offset):
        raise SceneError(f"the nodes of tile '{c.name}' (d{along} = {_h(hc)} m) on its edge with '{f.name}' "
                         f"({_edge_words(start, end)}) miss the nodes of '{f.name}' (d{along} = {_h(hf)} m) by "
                         f"{offset - math.floor(offset):.3g} of a cell: the distance between their {along} "
                         f"origins ({c0:g} and {f0:g} m) must be a whole number of '{f.name}' cells")


def _check_ends(a: Tile, b: Tile, side_a: str, start, end) -> None:
    """The shared edge runs from a node to a node of the coarser tile (so of both)."""
    along, c, _f, hc, _hf, c0 = _coarse_fine(a, b, side_a)
    k = 0 if along == "x" else 1
    for end_pt in (start[k], end[k]):
        if not _integral((end_pt - c0) / hc):
            raise SceneError(f"the edge shared by tiles '{a.name}' and '{b.name}' ({_edge_words(start, end)}) "
                             f"ends at {along} = {end_pt:g} m, which is not a node of the coarser tile "
                             f"'{c.name}' (d{along} = {_h(hc)} m from {along} = {c0:g} m): move that tile "
                             f"corner onto a node of '{c.name}'")


def _check_thickness(tiles: Sequence[Tile], contacts) -> None:
    for t in tiles:
        for axis, cells in zip(t.axes, t.divisions):
            if cells < t.halo:
                h = t.step(axis)
                raise SceneError(f"tile '{t.name}' is {cells} cell{'s' if cells != 1 else ''} thick along {axis} "
                                 f"({axis} = {_iv(t.bounds(axis))} m at d{axis} = {_h(h)} m), fewer than the "
                                 f"{t.halo} cells of its order-{t.order} stencil's halo: make it at least "
                                 f"{_h(t.halo * h)} m thick or lower its order")
    for i, j, side_i, _side_j, start, end in contacts:
        a, b = tiles[i], tiles[j]
        axis = SIDE_ENDS[side_i][0]
        for p, q in ((a, b), (b, a)):
            reach = p.halo * p.step(axis)
            lo, hi = q.bounds(axis)
            if hi - lo < reach * (1 - 1e-9):
                raise SceneError(f"tile '{q.name}' is {_h(hi - lo)} m thick across its edge with '{p.name}' "
                                 f"({_edge_words(start, end)}), less than the {_h(reach)} m that the halo of "
                                 f"'{p.name}' ({p.halo} cells of {_h(p.step(axis))} m, order {p.order}) "
                                 f"reaches into it: make '{q.name}' at least {_h(reach)} m thick, or give "
                                 f"'{p.name}' a finer spacing or a lower order")
        ha, hb = a.step(axis), b.step(axis)
        if _whole(max(ha, hb) / min(ha, hb), _RATIO) == 1:
            continue
        c, f = (a, b) if ha > hb else (b, a)
        need = max(a.halo, b.halo)
        cells = c.count(axis)
        if cells < need:
            raise SceneError(f"tile '{c.name}' is {cells} cells thick across its edge with the finer tile "
                             f"'{f.name}' ({_edge_words(start, end)}), fewer than the {need} coarse cells that "
                             f"the interpolation of an order-{2 * need} halo needs: make '{c.name}' at least "
                             f"{_h(need * c.step(axis))} m thick")


def interfaces(tiles: Sequence[Tile]) -> tuple[Interface, ...]:
    """The edges shared by resolved tiles (pairs in tile order, ``a`` before ``b``), each with
    its sides, segment and integer spacing ratio; a SceneError if two neighbours are not in an
    integer ratio of 1 to 8. A single tile has none. Tiles that touch only at a corner share no
    edge and give no interface."""
    tiles = tuple(tiles)
    if not tiles:
        return ()
    out = []
    for i, j, side_i, side_j, start, end in _contacts(tiles, _tol(tiles)):
        a, b = tiles[i], tiles[j]
        r = _pair_ratio(a, b, start, end)
        coarse = b if r > 1 and b.dx > a.dx else a
        out.append(Interface(a=a.name, side_a=side_i, b=b.name, side_b=side_j, start=start, end=end,
                             ratio=r, coarse=coarse.name))
    return tuple(out)


# --------------------------------------------------------------------------- resolve

def resolve_layout(layout: TileLayout, scene) -> tuple[Tile, ...]:
    """The tiles of ``layout`` for ``scene``, validated (module docstring), in layout order.

    Spacings: given ``dx``/``dz`` as they are; ``ppw`` converted with the scene's slowest sound
    speed and highest frequency, h = c_min / (f_max · ppw), then snapped (docs/tiles.md): never
    coarser than asked, a whole number of cells, an integer ratio to every neighbour. Absorbing
    sides of the scene add their layer outside the domain to every tile that touches them, the
    same thickness in metres for all of them (``Tile.pml`` counts each tile's own cells): the
    scene's own layer (``absorbing_cells(scene)`` cells of the scene's spacing) rounded to whole
    cells of the coarsest of those tiles, at least 10 of them. A layout of one tile
    covering the domain at the scene's spacing and order gives ``single_tile(scene)``.

    Returns
    -------
    tuple of Tile
        One per tile of the layout, in layout order.

    Raises
    ------
    SceneError
        One sentence naming what the scene refuses: a tile outside the domain, a gap
        between the tiles, a spacing that cannot be snapped.
    """
    from warpsonar.scene import Scene

    if not isinstance(layout, TileLayout):
        raise SceneError(f"resolve_layout needs a TileLayout (load_layout, parse_layout or auto_layout), "
                         f"got {describe_value(layout)}")
    if not isinstance(scene, Scene):
        raise SceneError(f"resolve_layout needs a Scene, got {describe_value(scene)}")
    specs = layout.tiles
    d = scene.domain
    _check_domain(specs, d)
    wavelength = scene.min_sound_speed() / scene.max_frequency()
    spacings = _snap_spacings(specs, d, wavelength)
    tiles = []
    for t, (dx, dz) in zip(specs, spacings):
        tiles.append(Tile(extent=(t.x, t.z), divisions=(_cells(t.width, dx), _cells(t.depth, dz)), order=t.order,
                          name=t.name, time_order=scene.grid.time_order if t.time_order is None else t.time_order))
    tol = _tol(tiles)
    contacts = _contacts(tiles, tol)
    for i, j, side_i, _side_j, start, end in contacts:
        _pair_ratio(tiles[i], tiles[j], start, end)
    for check in (_check_lattice, _check_ends):
        for i, j, side_i, _side_j, start, end in contacts:
            check(tiles[i], tiles[j], side_i, start, end)
    _check_thickness(tiles, contacts)
    for t in tiles:
        ppw = wavelength / max(t.dx, t.dz)
        if ppw < _PPW_WARN:
            log.warning("tile '%s' has %.3g points per wavelength (spacing %.6g m), below %g: dispersion "
                        "error will dominate the result there", t.name, ppw, max(t.dx, t.dz), _PPW_WARN)
    tiles = _add_absorbing(tiles, scene, tol)
    for t in tiles:
        log.debug("tile %s: x = [%g, %g], z = [%g, %g] m, %d x %d nodes, dx = %.6g m, dz = %.6g m, "
                  "order %d, %.3g points per wavelength, pml %s", t.name, *t.x, *t.z, *t.shape[::-1],
                  t.dx, t.dz, t.order, wavelength / max(t.dx, t.dz), t.pml)
    return tuple(tiles)


#: The fewest cells of the coarsest tile on an absorbing side that its layer spans.
_MIN_LAYER_CELLS = 10


def _add_absorbing(tiles: list[Tile], scene, tol: float) -> list[Tile]:
    sides = scene.boundary.sides("absorbing")
    if not sides:
        return tiles
    d = scene.domain
    metres = absorbing_cells(scene) * scene.spacing()        # the scene's own layer
    edge = {"left": d.x[0], "right": d.x[1], "top": d.z[0], "bottom": d.z[1]}
    new_edge: dict[str, float] = {}
    cells: dict[tuple[int, str], int] = {}
    for side in sides:
        axis = SIDE_ENDS[side][0]
        k = SIDE_ENDS[side][1]
        touching = [i for i, t in enumerate(tiles) if abs(t.bounds(axis)[k] - edge[side]) <= tol]
        h_max = max(tiles[i].step(axis) for i in touching)
        n = max(_MIN_LAYER_CELLS, int(round(metres / h_max)))
        thick = n * h_max
        new_edge[side] = edge[side] - thick if k == 0 else edge[side] + thick
        for i in touching:
            h = tiles[i].step(axis)
            m = _whole(thick / h)
            if m is None:
                raise SceneError(f"the absorbing layer on the {side} side ({n} cells of {_h(h_max)} m) is not a "
                                 f"whole number of cells of tile '{tiles[i].name}' (d{axis} = {_h(h)} m): the "
                                 f"tiles on an absorbing side ({_names([tiles[j] for j in touching])}) need "
                                 f"spacings that divide the coarsest of them")
            cells[(i, side)] = m
    out = []
    for i, t in enumerate(tiles):
        pml = tuple(cells.get((i, s), 0) for s in SIDES)
        if not any(pml):
            out.append(t)
            continue
        grow = {s: n for s, n in zip(SIDES, pml) if n}
        out.append(t.grown(grow, edges={s: new_edge[s] for s in grow}, pml=pml))
    return out


# --------------------------------------------------------------------------- files

def parse_layout(text: str, name: str = "tile layout") -> TileLayout:
    """A ``TileLayout`` from TOML text of ``[[tile]]`` tables (keys: docs/tiles.md).

    Tiles are named ``tile0``, ``tile1``, ... in file order unless they give a ``name``.

    Parameters
    ----------
    text
        The layout's TOML.
    name
        How messages refer to the text (a file name).

    Raises
    ------
    SceneError
        For unknown keys, wrong types and bad values, with one sentence naming the key, e.g.
        ``tile[1].dx``.
    """
    from warpsonar.scene.reader import _check_keys

    if not isinstance(text, str):
        raise SceneError(f"{name} must be TOML text (a string), got {describe_value(text)}")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{name} is not valid TOML: {exc}") from None
    _check_keys(doc, "", ("tile",))
    if "tile" not in doc:
        raise SceneError(f"{name} has no [[tile]] tables: add one [[tile]] per tile with x, z, dx or ppw, "
                         f"and order")
    entries = doc["tile"]
    if isinstance(entries, dict):
        raise SceneError("[tile] must be an array of tables: write [[tile]] (double brackets), once per tile")
    if not isinstance(entries, list):
        raise SceneError(f"tile must be an array of tables ([[tile]]), got {describe_value(entries)}")
    specs = []
    for i, entry in enumerate(entries):
        key = f"tile[{i}]"
        if not isinstance(entry, dict):
            raise SceneError(f"{key} must be a table ([[tile]]), got {describe_value(entry)}")
        _check_keys(entry, key, _TILE_KEYS)
        for req, what in (("x", "[x0, x1] in m"), ("z", "[z0, z1] in m"), ("order", "2, 4, 6 or 8")):
            if req not in entry:
                raise SceneError(f"{key}.{req} is required ({what})")
        args = dict(entry)
        args.setdefault("name", f"tile{i}")
        with key_context(key):
            specs.append(TileSpec(**args))
    return TileLayout(tuple(specs), text=text, source=name)


def load_layout(path: str | pathlib.Path) -> TileLayout:
    """Read and parse a tile-layout file (``tiles/NAME.toml``); its ``source`` is the path.

    Raises
    ------
    SceneError
        One sentence naming the file when it is missing, unreadable or not UTF-8 text, or
        naming the key at fault (``parse_layout``).
    """
    from warpsonar.checks import read_text_file

    path = pathlib.Path(path)
    text = read_text_file(path, "tile layout file")
    layout = parse_layout(text, name=f"tile layout file '{path}'")
    return dataclasses.replace(layout, source=str(path))
