"""Materials below and in the water: fluids, sediment layers, the seabed (its shape and kind) and
objects (circles and polygons)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from warpsonar.errors import SceneError, suggest
from warpsonar.checks import (check_number, check_string, describe_value, key_name)
from warpsonar.checks import set_field as _set
from warpsonar.scene.fields import _fmt_pos, _pair


__all__ = [
    "MAX_ATTENUATION", "Fluid", "SedimentLayer", "SEABED_KINDS", "SeabedSpec", "OBJECT_MATERIALS",
    "OBJECT_SHAPES", "SceneObject", "Circle", "Polygon",
]


#: Largest attenuation a ``Fluid`` accepts (dB per wavelength); more is not a fluid sediment.
MAX_ATTENUATION = 20.0


@dataclass(frozen=True)
class Fluid:
    """A fluid medium (a sediment, or the material of an object).

    Data only: the solver decides how the absorption is modelled.

    Attributes
    ----------
    sound_speed
        m/s, > 0.
    density
        kg/m³, > 0.
    attenuation
        dB per wavelength (0 = lossless, the default; at most 20: sands and muds absorb about
        0.1 to 1 dB per wavelength, and a medium that loses more than 20 dB in one wavelength
        is not a fluid sediment).
    """

    sound_speed: float
    density: float
    attenuation: float = 0.0

    def __post_init__(self):
        _set(self, "sound_speed", check_number(self.sound_speed, key_name(self, "sound_speed"), "m/s",
                                               positive=True))
        _set(self, "density", check_number(self.density, key_name(self, "density"), "kg/m³",
                                           positive=True))
        ak = key_name(self, "attenuation")
        a = check_number(self.attenuation, ak, "dB per wavelength", nonnegative=True)
        if a > MAX_ATTENUATION:
            raise SceneError(f"{ak} = {a:g} dB per wavelength is too large for a fluid sediment (sands "
                             f"and muds absorb about 0.1 to 1 dB per wavelength): give a value from 0 "
                             f"to {MAX_ATTENUATION:g}")
        _set(self, "attenuation", a)

    def describe(self) -> str:
        loss = "lossless" if self.attenuation == 0 else f"{self.attenuation:g} dB per wavelength"
        return f"fluid {self.sound_speed:g} m/s, {self.density:g} kg/m³, {loss}"


def _check_fluid(value: Any, key: str) -> None:
    if not isinstance(value, Fluid):
        raise SceneError(f"{key} must be a Fluid(sound_speed, density, attenuation), got "
                         f"{describe_value(value)}")


@dataclass(frozen=True)
class SedimentLayer:
    """A sediment layer ``thickness`` m thick (> 0) of ``material`` (a ``Fluid``).

    It follows the seabed's shape: its top is the seabed depth z_b(x) plus the thicknesses of
    the layers above it (``SeabedSpec.boundaries``).
    """

    thickness: float
    material: Fluid

    def __post_init__(self):
        _set(self, "thickness", check_number(self.thickness, key_name(self, "thickness"), "m",
                                             positive=True))
        _check_fluid(self.material, key_name(self, "material"))


SEABED_KINDS = ("pressure-release", "rigid", "fluid")


@dataclass(frozen=True)
class SeabedSpec:
    """The seabed: its shape and what lies below it.

    Attributes
    ----------
    shape
        A ``warpsonar.scene.seabed.Seabed``: flat, profile or fractal, the depth z_b(x) in m.
    kind
        ``"pressure-release"`` (the default, the seed paper's seabed): p = 0 on and below it;
        ``"rigid"``: ∂p/∂n = 0 at the seabed (nothing below it); ``"fluid"``: a fluid–fluid
        interface.
    sediment
        A ``Fluid``, required with kind ``"fluid"`` (and refused with the other kinds): it
        fills the half-space below the last layer, down to the domain's bottom edge.
    layers
        A tuple of ``SedimentLayer``, optional with kind ``"fluid"`` (and refused with the
        other kinds): they lie in order from the seabed surface down, each following the
        seabed's shape.
    """

    shape: Any
    kind: str = "pressure-release"
    sediment: Fluid | None = None
    layers: tuple[SedimentLayer, ...] = ()

    def __post_init__(self):
        from warpsonar.scene.seabed import Seabed

        kk = key_name(self, "kind")
        check_string(self.kind, kk, SEABED_KINDS)
        if not isinstance(self.shape, Seabed):
            raise SceneError(f"{key_name(self, 'shape')} must be a seabed shape (FlatSeabed, ProfileSeabed, "
                             f"FractalSeabed), got {describe_value(self.shape)}")
        lk, sk = key_name(self, "layers"), key_name(self, "sediment")
        layers = self.layers
        if isinstance(layers, SedimentLayer):
            layers = (layers,)
        if not isinstance(layers, (list, tuple)):
            raise SceneError(f"{lk} must be a tuple of SedimentLayer, got {describe_value(layers)}")
        for i, layer in enumerate(layers):
            if not isinstance(layer, SedimentLayer):
                raise SceneError(f"{lk}[{i}] must be a SedimentLayer(thickness, material), got "
                                 f"{describe_value(layer)}")
        _set(self, "layers", tuple(layers))
        if self.kind == "fluid":
            if self.sediment is None:
                raise SceneError(f"{sk} is required with {kk} = 'fluid': give the Fluid of the "
                                 f"half-space below the seabed (below its layers, if any)")
            _check_fluid(self.sediment, sk)
        else:
            if self.sediment is not None:
                raise SceneError(f"{sk} is only for {kk} = 'fluid': a {self.kind} seabed has no "
                                 f"sediment below it; remove it or choose {kk} = 'fluid'")
            if self.layers:
                raise SceneError(f"{lk} are only for {kk} = 'fluid': a {self.kind} seabed has no "
                                 f"sediment layers; remove them or choose {kk} = 'fluid'")

    @property
    def is_fluid(self) -> bool:
        """Whether the seabed is a fluid–fluid interface (kind ``"fluid"``)."""
        return self.kind == "fluid"

    def boundaries(self, x) -> np.ndarray:
        """Depths (m) of the seabed surface and of the bottom of each layer at ranges ``x`` (m).

        Returns
        -------
        numpy.ndarray
            float64, shape ``[len(layers) + 1, len(x)]``: row 0 is ``shape.depth(x)``, row k is
            ``shape.depth(x) + sum(layers[i].thickness for i < k)``; the last row is the top of
            the half-space. Material k of ``materials`` lies between rows k and k + 1 (the last
            one below the last row). A non-fluid seabed has the single row 0.
        """
        x = np.atleast_1d(np.asarray(x, dtype=np.float64))
        if x.ndim != 1:
            raise SceneError(f"SeabedSpec.boundaries(x) needs a 1-D array of ranges, got shape {x.shape}")
        offsets = np.concatenate([[0.0], np.cumsum([layer.thickness for layer in self.layers])])
        return np.asarray(self.shape.depth(x), dtype=np.float64)[None, :] + offsets[:, None]

    def materials(self) -> tuple[Fluid, ...]:
        """``(*layer materials, sediment)``; ``()`` for a non-fluid seabed.

        Material k lies between rows k and k + 1 of ``boundaries`` (the last one, the
        half-space, below the last row).
        """
        if not self.is_fluid:
            return ()
        return tuple(layer.material for layer in self.layers) + (self.sediment,)

    def describe(self) -> str:
        text = f"{self.kind} seabed, {self.shape.describe()}"
        if self.is_fluid:
            parts = [f"{layer.thickness:g} m of {layer.material.describe()}" for layer in self.layers]
            parts.append(f"half-space of {self.sediment.describe()}")
            text += ": " + "; ".join(parts)
        return text


#: Materials an object may have besides a ``Fluid``.
OBJECT_MATERIALS = ("pressure-release", "rigid")
OBJECT_SHAPES = ("circle", "polygon")
_TOL = 1e-9          # relative tolerance of the geometry tests (boundary points count as inside)


class SceneObject:
    """An object in the scene: a ``Circle`` or a ``Polygon`` of a ``material`` (a
    ``Fluid``, or ``"pressure-release"`` (p = 0 inside) or ``"rigid"`` (∂p/∂n = 0 on its
    outline)). Subclasses give the geometry; every coordinate is in m (x range, z depth)."""

    @property
    def is_fluid(self) -> bool:
        """Whether the material is a ``Fluid``."""
        return isinstance(self.material, Fluid)

    def describe_material(self) -> str:
        return self.material.describe() if self.is_fluid else str(self.material)

    def _check_common(self) -> None:
        mk = key_name(self, "material")
        m = self.material
        if not isinstance(m, Fluid) and not (isinstance(m, str) and m in OBJECT_MATERIALS):
            shown = f"'{m}'" if isinstance(m, str) else describe_value(m)
            hint = suggest(m, OBJECT_MATERIALS) if isinstance(m, str) else ""
            raise SceneError(f"{mk} = {shown} is not a valid material: give 'pressure-release', "
                             f"'rigid' or a Fluid(sound_speed, density, attenuation){hint}")
        if not isinstance(self.name, str):
            raise SceneError(f"{key_name(self, 'name')} must be a string, got {describe_value(self.name)}")

    def contains(self, x, z) -> np.ndarray:
        """Whether the points (x, z) (m; arrays broadcast together) lie in the closed object:
        a bool array of the broadcast shape; points on the outline count as inside."""
        x, z = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64))
        return self._signed_distance(x, z) >= -self._tol()

    def _tol(self) -> float:
        (x0, x1), (z0, z1) = self.bounds()
        return _TOL * max(x1 - x0, z1 - z0, abs(x0), abs(x1), abs(z0), abs(z1))


def _x_array(x) -> np.ndarray:
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    if x.ndim != 1:
        raise SceneError(f"z_intervals(x) needs a 1-D array of ranges, got shape {x.shape}")
    return x


@dataclass(frozen=True)
class Circle(SceneObject):
    """A disc; the outline counts as inside.

    Attributes
    ----------
    centre
        (x, z) in m.
    radius
        m, > 0.
    material
        A ``Fluid``, ``"pressure-release"`` or ``"rigid"``.
    name
        Empty: the ``Scene`` names it ``object<k>`` by its position in ``Scene.objects``.
    """

    centre: tuple[float, float]
    radius: float
    material: Any
    name: str = ""

    def __post_init__(self):
        _set(self, "centre", _pair(self.centre, key_name(self, "centre"), "m", "[x, z]"))
        _set(self, "radius", check_number(self.radius, key_name(self, "radius"), "m", positive=True))
        self._check_common()

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, x_max), (z_min, z_max))`` in m."""
        (xc, zc), r = self.centre, self.radius
        return ((xc - r, xc + r), (zc - r, zc + r))

    def z_intervals(self, x) -> np.ndarray:
        """The z-extent of the disc along the vertical line at each range of ``x`` (1-D, m).

        Returns
        -------
        numpy.ndarray
            float64, shape ``[1, 2, len(x)]`` (the same layout as ``Polygon.z_intervals``,
            with one interval): ``out[0, 0]`` = zc − √(r² − (x − xc)²), ``out[0, 1]`` =
            zc + √(r² − (x − xc)²) where |x − xc| < r, NaN elsewhere (the tangent lines
            x = xc ± r touch the disc at one point and give no interval).
        """
        x = _x_array(x)
        out = np.full((1, 2, x.size), np.nan)
        d = x - self.centre[0]
        inside = np.abs(d) < self.radius
        s = np.sqrt(self.radius ** 2 - d[inside] ** 2)
        out[0, 0, inside] = self.centre[1] - s
        out[0, 1, inside] = self.centre[1] + s
        return out

    def _signed_distance(self, x, z) -> np.ndarray:
        return self.radius - np.hypot(x - self.centre[0], z - self.centre[1])

    def _outline(self) -> np.ndarray:
        th = np.linspace(0.0, 2 * np.pi, 512, endpoint=False)
        return np.stack([self.centre[0] + self.radius * np.cos(th),
                         self.centre[1] + self.radius * np.sin(th)], axis=-1)

    def _interior_point(self) -> tuple[float, float]:
        return self.centre

    def describe(self) -> str:
        return (f"circle of radius {self.radius:g} m at {_fmt_pos(self.centre)} m, "
                f"{self.describe_material()}")


def _orient(ax, az, bx, bz, cx, cz):
    """Twice the signed area of the triangle a, b, c (> 0: counter-clockwise in x, z)."""
    return (bx - ax) * (cz - az) - (bz - az) * (cx - ax)


def _segments_meet(p1, p2, q1, q2, eps: float, proper: bool = False) -> np.ndarray:
    """Whether the closed segments p1p2 and q1q2 (arrays of shape [..., 2], broadcast) share a
    point; with ``proper``, only whether they cross at a point inside both."""
    def sgn(v):
        return np.where(np.abs(v) <= eps, 0.0, np.sign(v))
    o1 = sgn(_orient(p1[..., 0], p1[..., 1], p2[..., 0], p2[..., 1], q1[..., 0], q1[..., 1]))
    o2 = sgn(_orient(p1[..., 0], p1[..., 1], p2[..., 0], p2[..., 1], q2[..., 0], q2[..., 1]))
    o3 = sgn(_orient(q1[..., 0], q1[..., 1], q2[..., 0], q2[..., 1], p1[..., 0], p1[..., 1]))
    o4 = sgn(_orient(q1[..., 0], q1[..., 1], q2[..., 0], q2[..., 1], p2[..., 0], p2[..., 1]))
    if proper:
        return (o1 * o2 < 0) & (o3 * o4 < 0)
    meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    overlap = np.ones(np.broadcast(o1, o2).shape, dtype=bool)
    for k in (0, 1):
        lo = np.maximum(np.minimum(p1[..., k], p2[..., k]), np.minimum(q1[..., k], q2[..., k]))
        hi = np.minimum(np.maximum(p1[..., k], p2[..., k]), np.maximum(q1[..., k], q2[..., k]))
        overlap &= lo <= hi + eps
    return meet & (~collinear | overlap)


def _segment_distance(px, pz, ax, az, bx, bz) -> np.ndarray:
    """Distance from points (px, pz) to segments a–b (broadcast)."""
    dx, dz = bx - ax, bz - az
    ll = dx * dx + dz * dz
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(ll > 0, ((px - ax) * dx + (pz - az) * dz) / np.where(ll > 0, ll, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(px - (ax + t * dx), pz - (az + t * dz))


_CHUNK = 2_000_000       # points x edges per numpy block in the polygon tests


@dataclass(frozen=True)
class Polygon(SceneObject):
    """A simple (not self-intersecting) polygon; the outline counts as inside.

    Attributes
    ----------
    vertices
        (x, z) in m, at least 3, in order around the outline, either sense; a last vertex
        equal to the first is dropped.
    material
        As for ``Circle``.
    name
        As for ``Circle``.
    """

    vertices: tuple[tuple[float, float], ...]
    material: Any
    name: str = ""
    _v: np.ndarray = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        vk = key_name(self, "vertices")
        verts = self.vertices
        if isinstance(verts, np.ndarray):
            verts = verts.tolist()
        if not isinstance(verts, (list, tuple)):
            raise SceneError(f"{vk} must be an array of [x, z] points in m, got {describe_value(verts)}")
        pts = [_pair(v, f"{vk}[{i}]", "m", "[x, z]") for i, v in enumerate(verts)]
        if len(pts) > 3 and pts[-1] == pts[0]:
            pts = pts[:-1]
        if len(pts) < 3:
            raise SceneError(f"{vk} has {len(pts)} points: a polygon needs at least 3 [x, z] points (m)")
        n = len(pts)
        for i in range(n):
            if pts[i] == pts[(i + 1) % n]:
                raise SceneError(f"{vk}[{(i + 1) % n}] = {_fmt_pos(pts[i])} repeats {vk}[{i}]: give each "
                                 f"vertex once")
        v = np.array(pts, dtype=np.float64)
        v.setflags(write=False)
        _set(self, "vertices", tuple(pts))
        _set(self, "_v", v)
        self._check_common()
        scale = max(float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1])), float(np.abs(v).max()))
        eps = _TOL * scale * scale
        if np.all(np.abs(_orient(v[0, 0], v[0, 1], v[1, 0], v[1, 1], v[:, 0], v[:, 1])) <= eps):
            raise SceneError(f"{vk} all lie on one line: a polygon needs an area")
        self._check_simple(vk, eps)

    def _edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Start and end points of each edge, shapes [n, 2]."""
        return self._v, np.roll(self._v, -1, axis=0)

    def _check_simple(self, vk: str, eps: float) -> None:
        a, b = self._edges()
        n = len(a)
        d = b - a
        # adjacent edges meet at their shared vertex; they must not fold back along each other
        dn = np.roll(d, -1, axis=0)
        cross = d[:, 0] * dn[:, 1] - d[:, 1] * dn[:, 0]
        fold = (np.abs(cross) <= eps) & (np.sum(d * dn, axis=1) < 0)
        if fold.any():
            i = int(np.argmax(fold))
            raise SceneError(f"{vk} is self-intersecting: the outline turns back on itself at {vk}"
                             f"[{(i + 1) % n}] = {_fmt_pos(self.vertices[(i + 1) % n])}; give the vertices "
                             f"in order around the outline")
        j = np.arange(n)
        rows = max(1, _CHUNK // n)
        for i0 in range(0, n, rows):
            i = np.arange(i0, min(n, i0 + rows))[:, None]
            others = (j[None, :] > i + 1) & ~((i == 0) & (j[None, :] == n - 1))
            hit = _segments_meet(a[i], b[i], a[None, :], b[None, :], eps) & others
            if hit.any():
                ii, jj = (int(k) for k in np.argwhere(hit)[0])
                ii += i0
                raise SceneError(
                    f"{vk} is self-intersecting: edge {ii} ({_fmt_pos(self.vertices[ii])} to "
                    f"{_fmt_pos(self.vertices[(ii + 1) % n])}) meets edge {jj} ({_fmt_pos(self.vertices[jj])} "
                    f"to {_fmt_pos(self.vertices[(jj + 1) % n])}); give the vertices in order around the outline")

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, x_max), (z_min, z_max))`` in m."""
        v = self._v
        return ((float(v[:, 0].min()), float(v[:, 0].max())), (float(v[:, 1].min()), float(v[:, 1].max())))

    def _signed_distance(self, x, z) -> np.ndarray:
        """Distance to the outline (m), positive inside (even–odd rule), negative outside."""
        a, b = self._edges()
        shape = x.shape
        px, pz = x.ravel(), z.ravel()
        out = np.empty(px.size)
        n = len(a)
        step = max(1, _CHUNK // n)
        ax, az, bx, bz = a[:, 0, None], a[:, 1, None], b[:, 0, None], b[:, 1, None]
        for s in range(0, px.size, step):
            qx, qz = px[None, s:s + step], pz[None, s:s + step]
            dist = _segment_distance(qx, qz, ax, az, bx, bz).min(axis=0)
            spans = ((ax <= qx) & (qx < bx)) | ((bx <= qx) & (qx < ax))
            with np.errstate(invalid="ignore", divide="ignore"):
                zc = az + (qx - ax) * (bz - az) / (bx - ax)
            inside = (np.count_nonzero(spans & (zc > qz), axis=0) % 2) == 1
            out[s:s + step] = np.where(inside, dist, -dist)
        return out.reshape(shape)

    def contains(self, x, z) -> np.ndarray:
        """Whether the points (x, z) lie in the closed polygon.

        Parameters
        ----------
        x, z
            Coordinates (m), arrays broadcast together.

        Returns
        -------
        numpy.ndarray
            bool, of the broadcast shape; points on the outline count as inside.
        """
        x, z = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64))
        shape = x.shape
        px, pz = x.ravel(), z.ravel()
        out = np.zeros(px.size, dtype=bool)
        tol = self._tol()
        (x0, x1), (z0, z1) = self.bounds()
        cand = np.nonzero((px >= x0 - tol) & (px <= x1 + tol) & (pz >= z0 - tol) & (pz <= z1 + tol))[0]
        if cand.size:
            # the slices of the vertical lines through the points (each distinct x once)
            xu, inv = np.unique(px[cand], return_inverse=True)
            iv = self.z_intervals(xu)
            step = max(1, _CHUNK // iv.shape[0])
            for s in range(0, cand.size, step):
                idx, col = cand[s:s + step], inv[s:s + step]
                zz = pz[idx]
                out[idx] = np.any((zz >= iv[:, 0, col] - tol) & (zz <= iv[:, 1, col] + tol), axis=0)
            # a line within rounding of a vertex (a vertical edge, a corner): measure the distance
            vx = np.unique(self._v[:, 0])
            near = cand[~out[cand]]
            if near.size:
                k = np.clip(np.searchsorted(vx, px[near]), 1, vx.size - 1)
                gap = np.minimum(np.abs(px[near] - vx[k - 1]), np.abs(px[near] - vx[k]))
                near = near[gap <= tol]
                if near.size:
                    out[near] = self._signed_distance(px[near], pz[near]) >= -tol
        return out.reshape(shape)

    def _crossings(self, x: np.ndarray, from_left: bool) -> np.ndarray:
        """z of the edges' crossings with the vertical lines at x, sorted, NaN-padded: [n, len(x)].
        An edge spans x_lo <= x < x_hi (``from_left``: the slice just right of x) or
        x_lo < x <= x_hi (the slice just left of x); vertical edges never cross."""
        a, b = self._edges()
        ax, az, bx, bz = a[:, 0, None], a[:, 1, None], b[:, 0, None], b[:, 1, None]
        lo, hi = np.minimum(ax, bx), np.maximum(ax, bx)
        sel = ((lo <= x) & (x < hi)) if from_left else ((lo < x) & (x <= hi))
        with np.errstate(invalid="ignore", divide="ignore"):
            zc = az + (x[None, :] - ax) * (bz - az) / (bx - ax)
        return np.sort(np.where(sel, zc, np.nan), axis=0)

    def z_intervals(self, x) -> np.ndarray:
        """The exact z-extent(s) of the polygon along the vertical line at each range of ``x``.

        The intervals of one line are the crossings of the line with the edges, sorted and
        paired (even–odd rule), disjoint and in increasing z. On a line through a vertex the
        slice is that of the closed polygon (a vertical edge there is included); a line that
        touches the polygon in a single point (a vertex) gives no interval, as a circle's
        tangent does.

        Parameters
        ----------
        x
            A 1-D array of ranges (m).

        Returns
        -------
        out : numpy.ndarray
            float64, shape ``[n_pairs_max, 2, len(x)]``: interval p on the line at ``x[i]``
            runs from ``out[p, 0, i]`` to ``out[p, 1, i]`` (z0 < z1, m), packed from p = 0;
            NaN where a line has fewer than ``n_pairs_max`` (all NaN where it misses the
            polygon). ``n_pairs_max`` is the largest count over the given x, at least 1.
        """
        x = _x_array(x)
        right = self._crossings(x, True)             # the slice just right of each x
        kmax = int(np.max(np.count_nonzero(~np.isnan(right), axis=0), initial=0)) // 2 * 2
        pairs = right[:kmax].reshape(kmax // 2, 2, x.size)
        at_vertex = np.isin(x, self._v[:, 0])
        merged: dict[int, list[tuple[float, float]]] = {}
        if at_vertex.any():
            cols = np.nonzero(at_vertex)[0]
            left = self._crossings(x[cols], False)   # the slice just left of each x
            for c, col in enumerate(cols):
                spans = []
                for z in (right[:, col], left[:, c]):
                    z = z[~np.isnan(z)]
                    spans += list(zip(z[0::2], z[1::2]))
                spans.sort()
                out: list[list[float]] = []
                for z0, z1 in spans:
                    if out and z0 <= out[-1][1]:
                        out[-1][1] = max(out[-1][1], z1)
                    else:
                        out.append([z0, z1])
                merged[int(col)] = [(float(z0), float(z1)) for z0, z1 in out if z1 > z0]
        n_pairs = max([1, pairs.shape[0]] + [len(v) for v in merged.values()])
        res = np.full((n_pairs, 2, x.size), np.nan)
        res[:pairs.shape[0]] = pairs
        for col, spans in merged.items():
            res[:, :, col] = np.nan
            for p, (z0, z1) in enumerate(spans):
                res[p, 0, col], res[p, 1, col] = z0, z1
        return res

    def _outline(self) -> np.ndarray:
        a, b = self._edges()
        t = np.linspace(0.0, 1.0, 33)[:-1]
        return (a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]).reshape(-1, 2)

    def _interior_point(self) -> tuple[float, float]:
        xs = np.unique(self._v[:, 0])
        x = 0.5 * (xs[0] + xs[1])                      # between vertices: a generic line
        iv = self.z_intervals(np.array([x]))
        return (float(x), float(0.5 * (iv[0, 0, 0] + iv[0, 1, 0])))

    def describe(self) -> str:
        (x0, x1), (z0, z1) = self.bounds()
        return (f"polygon of {len(self.vertices)} vertices within x = [{x0:g}, {x1:g}], "
                f"z = [{z0:g}, {z1:g}] m, {self.describe_material()}")


def _overlap(a: SceneObject, b: SceneObject) -> bool:
    """Whether the interiors of two objects share area (touching outlines do not)."""
    (ax0, ax1), (az0, az1) = a.bounds()
    (bx0, bx1), (bz0, bz1) = b.bounds()
    tol = max(a._tol(), b._tol())
    if ax0 >= bx1 - tol or bx0 >= ax1 - tol or az0 >= bz1 - tol or bz0 >= az1 - tol:
        return False
    if isinstance(a, Circle) and isinstance(b, Circle):
        return math.hypot(a.centre[0] - b.centre[0], a.centre[1] - b.centre[1]) < a.radius + b.radius - tol
    if isinstance(a, Circle) or isinstance(b, Circle):
        c, p = (a, b) if isinstance(a, Circle) else (b, a)
        sd = float(p._signed_distance(np.array([c.centre[0]]), np.array([c.centre[1]]))[0])
        return sd > tol or abs(sd) < c.radius - tol
    for s, o in ((a, b), (b, a)):
        pts = np.vstack([s._outline(), [s._interior_point()]])
        if np.any(o._signed_distance(pts[:, 0], pts[:, 1]) > tol):
            return True
    pa, pb = a._edges(), b._edges()
    eps = tol * max(ax1 - ax0, az1 - az0, bx1 - bx0, bz1 - bz0)
    return bool(np.any(_segments_meet(pa[0][:, None], pa[1][:, None], pb[0][None, :], pb[1][None, :],
                                      eps, proper=True)))
