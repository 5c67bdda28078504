"""The physical description of a scene, kept apart from its discretisation.

A :class:`Scene` holds the domain (metres; x = range, z = depth positive down, the sea surface
at the top), the water (sound speed c(x, z) in m/s, density in kg/m³), the kinds of the four
edges, the seabed (its shape and kind: pressure release, rigid, or fluid sediments in layers over
a half-space), the objects (circles and polygons of a fluid, pressure-release or rigid), the
point sources (arrays expanded into their elements) and receivers, and the run's requested
grid, time and output settings. Every class is a frozen dataclass that validates
its fields on construction and raises :class:`~warpsonar.errors.SceneError` with one sentence
naming the field (``GridSpec.courant``, or ``grid.courant`` while a scene file is parsed).

Scene files are TOML (:func:`parse_scene`, :func:`load_scene`); every key is documented with
its unit and default in ``docs/scene.md``.

This module imports numpy (and scipy for interpolation) only; no Warp.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import pathlib
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable

import numpy as np

from warpsonar.errors import SceneError, suggest
from warpsonar.checks import (check_integer, check_number, check_optional_number, check_order, check_string,
                              describe_value, key_context, key_name)
from warpsonar.checks import set_field as _set
from warpsonar.grid.stencils import ORDERS, cfl_limit
from warpsonar.scene.signals import Scaled, Signal

log = logging.getLogger(__name__)

__all__ = [
    "Domain", "SoundSpeed", "UniformSoundSpeed", "ProfileSoundSpeed", "FieldSoundSpeed",
    "FunctionSoundSpeed", "DepthProfile", "MunkSoundSpeed", "ChannelSoundSpeed", "Water", "BOUNDARY_KINDS", "Boundary", "PointSource", "Receiver",
    "SourceArray", "ReceiverArray", "GridSpec", "TimeSpec", "OutputSpec", "TilesRule", "Scene", "SeabedSpec",
    "SEABED_KINDS", "Fluid", "SedimentLayer", "SceneObject", "Circle", "Polygon", "OBJECT_MATERIALS",
    "OBJECT_SHAPES", "MAX_ATTENUATION",
    "parse_scene", "load_scene", "ORDERS", "DTYPES", "AVERAGINGS", "INTERPOLATIONS",
    "DEFAULT_PPW",
]

DTYPES = ("float32", "float64")
AVERAGINGS = ("harmonic", "staircase")
INTERPOLATIONS = ("bilinear", "cubic", "quintic")
BOUNDARY_KINDS = ("pressure-release", "rigid", "absorbing")
DEFAULT_PPW = 20.0
_PPW_WARN = 4.0


def _pair(value: Any, key: str, unit: str, what: str) -> tuple[float, float]:
    """Two finite numbers, e.g. a position ``[x, z]`` or an interval ``[x_min, x_max]``."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(f"{key} must be an array of two numbers {what} in {unit}, got "
                         f"{describe_value(value)}")
    return (check_number(value[0], f"{key}[0]", unit), check_number(value[1], f"{key}[1]", unit))


def _numbers(value: Any, key: str, unit: str | None, what: str = "numbers") -> tuple[float, ...]:
    """A non-empty 1-D sequence of finite numbers as a tuple of floats."""
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise SceneError(f"{key} must be a 1-D array of {what}, got shape {value.shape}")
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) == 0:
        raise SceneError(f"{key} must be a non-empty array of {what}"
                         f"{' in ' + unit if unit else ''}, got {describe_value(value)}")
    return tuple(check_number(v, f"{key}[{i}]", unit) for i, v in enumerate(value))


def _fmt_interval(a: tuple[float, float]) -> str:
    return f"[{a[0]:g}, {a[1]:g}]"


def _fmt_pos(p: tuple[float, float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


# --------------------------------------------------------------------------- domain

@dataclass(frozen=True)
class Domain:
    """The rectangle ``x0 <= x <= x1``, ``z0 <= z <= z1`` in metres (z positive down)."""

    x: tuple[float, float]
    z: tuple[float, float]

    def __post_init__(self):
        for name in ("x", "z"):
            key = key_name(self, name)
            lo, hi = _pair(getattr(self, name), key, "m", f"[{name}_min, {name}_max]")
            if not hi > lo:
                raise SceneError(f"{key} = {_fmt_interval((lo, hi))} must be increasing: give "
                                 f"[{name}_min, {name}_max] in m with {name}_min < {name}_max")
            _set(self, name, (lo, hi))

    @property
    def width(self) -> float:
        """Extent along x (m)."""
        return self.x[1] - self.x[0]

    @property
    def depth(self) -> float:
        """Extent along z (m)."""
        return self.z[1] - self.z[0]

    def contains(self, position: tuple[float, float]) -> bool:
        """Whether (x, z) lies in the closed rectangle."""
        x, z = position
        return self.x[0] <= x <= self.x[1] and self.z[0] <= z <= self.z[1]

    def describe(self) -> str:
        return f"x = {_fmt_interval(self.x)}, z = {_fmt_interval(self.z)}"


def _outside(domain: Domain, label: str, position: tuple[float, float], fix: str) -> None:
    if not domain.contains(position):
        raise SceneError(f"{label} {_fmt_pos(position)} lies outside the domain "
                         f"{domain.describe()}: {fix}")


# --------------------------------------------------------------------------- sound speed

class SoundSpeed:
    """Sound speed c(x, z) in m/s. ``sample(x, z)`` returns shape ``(len(z), len(x))``."""

    @property
    def is_uniform(self) -> bool:
        return False

    def bounds(self) -> tuple[float, float]:  # pragma: no cover - abstract
        """``(c_min, c_max)`` in m/s."""
        raise NotImplementedError

    def sample(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:  # pragma: no cover
        """c at the nodes ``(z[j], x[i])``: a float64 array of shape ``(len(z), len(x))``."""
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError


def _axes(x, z) -> tuple[np.ndarray, np.ndarray]:
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    z = np.atleast_1d(np.asarray(z, dtype=np.float64))
    if x.ndim != 1 or z.ndim != 1:
        raise SceneError(f"sample(x, z) needs 1-D coordinate arrays, got shapes {x.shape} "
                         f"and {z.shape}")
    return x, z


@dataclass(frozen=True)
class UniformSoundSpeed(SoundSpeed):
    """The same sound speed ``value`` (m/s) everywhere."""

    value: float

    def __post_init__(self):
        _set(self, "value", check_number(self.value, key_name(self, "value"), "m/s",
                                         positive=True))

    @property
    def is_uniform(self) -> bool:
        return True

    def bounds(self) -> tuple[float, float]:
        return (self.value, self.value)

    def sample(self, x, z) -> np.ndarray:
        x, z = _axes(x, z)
        return np.full((z.size, x.size), self.value, dtype=np.float64)

    def describe(self) -> str:
        return f"uniform {self.value:g} m/s"


@dataclass(frozen=True)
class ProfileSoundSpeed(SoundSpeed):
    """A depth profile c(z): piecewise linear between the points ``(z[k], c[k])``, constant
    beyond the first and last depth. z in m (strictly increasing), c in m/s (all positive).
    """

    z: tuple[float, ...]
    c: tuple[float, ...]

    def __post_init__(self):
        zk, ck = key_name(self, "z"), key_name(self, "c")
        z = _numbers(self.z, zk, "m", "depths")
        c = _numbers(self.c, ck, "m/s", "sound speeds")
        if len(z) != len(c):
            raise SceneError(f"{ck} has {len(c)} values but {zk} has {len(z)}: give one sound "
                             f"speed per depth")
        for i in range(1, len(z)):
            if not z[i] > z[i - 1]:
                raise SceneError(f"{zk}[{i}] = {z[i]:g} m must be greater than {zk}[{i - 1}] = "
                                 f"{z[i - 1]:g} m: depths must be strictly increasing")
        for i, v in enumerate(c):
            if v <= 0:
                raise SceneError(f"{ck}[{i}] = {v:g} m/s must be positive")
        _set(self, "z", z)
        _set(self, "c", c)

    @property
    def is_uniform(self) -> bool:
        return min(self.c) == max(self.c)

    def bounds(self) -> tuple[float, float]:
        return (min(self.c), max(self.c))

    def sample(self, x, z) -> np.ndarray:
        x, z = _axes(x, z)
        col = np.interp(z, np.asarray(self.z), np.asarray(self.c))
        return np.repeat(col[:, None], x.size, axis=1)

    def describe(self) -> str:
        return (f"profile c(z) with {len(self.z)} points, {min(self.c):g} to {max(self.c):g} m/s "
                f"over z = [{self.z[0]:g}, {self.z[-1]:g}] m")


class DepthProfile(SoundSpeed):
    """An analytic depth profile c(z) (subclasses define :meth:`c_of_z`). Its bounds depend
    on the depths it covers: :meth:`bounds_in` gives them over an interval of z."""

    def c_of_z(self, z: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def sample(self, x, z) -> np.ndarray:
        x, z = _axes(x, z)
        return np.repeat(self.c_of_z(z)[:, None], x.size, axis=1)

    def bounds_in(self, z: tuple[float, float]) -> tuple[float, float]:
        """(c_min, c_max) over depths z[0] .. z[1] (dense sampling plus the profile's axis)."""
        zz = np.concatenate([np.linspace(z[0], z[1], 4001),
                             np.clip([getattr(self, "axis_depth", z[0])], z[0], z[1])])
        c = self.c_of_z(zz)
        return float(c.min()), float(c.max())

    def bounds(self) -> tuple[float, float]:
        raise SceneError(f"the bounds of {self.describe()} depend on the depths: use bounds_in((z0, z1))")


@dataclass(frozen=True)
class MunkSoundSpeed(DepthProfile):
    """Munk's canonical deep-water profile (Munk 1974), scalable to any depth:

        c(z) = c_axis [1 + ε (η + e^(−η) − 1)],   η = 2 (z − axis_depth) / width.

    Defaults are the canonical ocean: axis at 1300 m, c_axis = 1500 m/s, width 1300 m,
    ε = 0.00737. For a tank-scale scene give a smaller ``axis_depth`` and ``width`` (m).
    """

    axis_depth: float = 1300.0
    c_axis: float = 1500.0
    width: float = 1300.0
    epsilon: float = 0.00737

    def __post_init__(self):
        _set(self, "axis_depth", check_number(self.axis_depth, key_name(self, "axis_depth"), "m"))
        for name, unit in (("c_axis", "m/s"), ("width", "m")):
            _set(self, name, check_number(getattr(self, name), key_name(self, name), unit, positive=True))
        _set(self, "epsilon", check_number(self.epsilon, key_name(self, "epsilon"), None, nonnegative=True))

    def c_of_z(self, z):
        eta = 2.0 * (np.asarray(z, dtype=np.float64) - self.axis_depth) / self.width
        return self.c_axis * (1.0 + self.epsilon * (eta + np.exp(-eta) - 1.0))

    def describe(self) -> str:
        return (f"Munk profile, axis {self.axis_depth:g} m at {self.c_axis:g} m/s, width {self.width:g} m, "
                f"epsilon {self.epsilon:g}")


@dataclass(frozen=True)
class ChannelSoundSpeed(DepthProfile):
    """A symmetric convergent sound channel: c(z) = c_axis + gradient · |z − axis_depth|.

    The seed paper's §3.3 example. A ray leaving the axis at θ from the horizontal turns back at
    |z − axis_depth| = c_axis (1/cos θ − 1) / gradient (Snell: c / cos θ is constant).
    """

    axis_depth: float
    c_axis: float = 1480.0
    gradient: float = 0.2         # (m/s) per m, i.e. 1/s

    def __post_init__(self):
        _set(self, "axis_depth", check_number(self.axis_depth, key_name(self, "axis_depth"), "m"))
        _set(self, "c_axis", check_number(self.c_axis, key_name(self, "c_axis"), "m/s", positive=True))
        _set(self, "gradient", check_number(self.gradient, key_name(self, "gradient"), "1/s (m/s per m)",
                                            nonnegative=True))

    def c_of_z(self, z):
        return self.c_axis + self.gradient * np.abs(np.asarray(z, dtype=np.float64) - self.axis_depth)

    def turning_offset(self, angle_deg: float) -> float:
        """Depth offset from the axis at which a ray launched on the axis at ``angle_deg``
        (from the horizontal) turns back (m); inf without a gradient."""
        if self.gradient == 0:
            return math.inf
        return self.c_axis * (1 / math.cos(math.radians(angle_deg)) - 1) / self.gradient

    def describe(self) -> str:
        return (f"sound channel, axis {self.axis_depth:g} m at {self.c_axis:g} m/s, gradient "
                f"{self.gradient:g} (m/s)/m")


@dataclass(frozen=True, eq=False)
class FieldSoundSpeed(SoundSpeed):
    """Any c(x, z) given on a grid: ``c[j, i]`` at ``(x[i], z[j])``, shape ``(len(z), len(x))``.

    Interpolated bilinearly (scipy ``RegularGridInterpolator``) and clamped to the nearest
    edge value outside the grid. x and z strictly increasing (m), c positive and finite (m/s).
    """

    x: np.ndarray
    z: np.ndarray
    c: np.ndarray
    _interp: Any = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        axes = {}
        for name in ("x", "z"):
            key = key_name(self, name)
            v = np.asarray(_numbers(getattr(self, name), key, "m", "coordinates"))
            if v.size < 2:
                raise SceneError(f"{key} needs at least 2 coordinates, got {v.size}")
            bad = np.nonzero(np.diff(v) <= 0)[0]
            if bad.size:
                i = int(bad[0]) + 1
                raise SceneError(f"{key}[{i}] = {v[i]:g} m must be greater than {key}[{i - 1}] = "
                                 f"{v[i - 1]:g} m: coordinates must be strictly increasing")
            v.setflags(write=False)
            axes[name] = v
        ck = key_name(self, "c")
        try:
            c = np.array(self.c, dtype=np.float64)
        except (TypeError, ValueError):
            raise SceneError(f"{ck} must be a 2-D array of sound speeds in m/s, got "
                             f"{describe_value(self.c)}") from None
        shape = (axes["z"].size, axes["x"].size)
        if c.shape != shape:
            raise SceneError(f"{ck} has shape {c.shape} but must have shape (len(z), len(x)) = "
                             f"{shape}")
        bad = ~np.isfinite(c) | (c <= 0)
        if bad.any():
            j, i = (int(v) for v in np.argwhere(bad)[0])
            raise SceneError(f"{ck}[{j}, {i}] = {c[j, i]:g} m/s (at x = {axes['x'][i]:g} m, "
                             f"z = {axes['z'][j]:g} m) must be positive and finite")
        c.setflags(write=False)
        _set(self, "x", axes["x"])
        _set(self, "z", axes["z"])
        _set(self, "c", c)
        from scipy.interpolate import RegularGridInterpolator
        _set(self, "_interp", RegularGridInterpolator((axes["z"], axes["x"]), c, method="linear"))

    @property
    def is_uniform(self) -> bool:
        return float(self.c.min()) == float(self.c.max())

    def bounds(self) -> tuple[float, float]:
        return (float(self.c.min()), float(self.c.max()))

    def sample(self, x, z) -> np.ndarray:
        x, z = _axes(x, z)
        xq = np.clip(x, self.x[0], self.x[-1])
        zq = np.clip(z, self.z[0], self.z[-1])
        Z, X = np.meshgrid(zq, xq, indexing="ij")
        pts = np.stack([Z.ravel(), X.ravel()], axis=-1)
        return self._interp(pts).reshape(z.size, x.size)

    def describe(self) -> str:
        lo, hi = self.bounds()
        return f"field c(x, z) on {self.x.size} x {self.z.size} points, {lo:g} to {hi:g} m/s"


@dataclass(frozen=True)
class FunctionSoundSpeed(SoundSpeed):
    """c = ``func(X, Z)`` for coordinate arrays X, Z of shape ``(len(z), len(x))`` (m).

    ``sample`` checks that the result is positive and finite. The bounds are known only from
    what has been sampled: ``bounds()`` raises until ``sample`` has been called, then returns
    the extremes over every sample taken so far.
    """

    func: Callable[[np.ndarray, np.ndarray], Any]
    _seen: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self):
        if not callable(self.func):
            raise SceneError(f"{key_name(self, 'func')} must be a function func(X, Z) -> c, got "
                             f"{describe_value(self.func)}")

    @property
    def is_sampled(self) -> bool:
        return "min" in self._seen

    def bounds(self) -> tuple[float, float]:
        if not self.is_sampled:
            raise SceneError(f"{key_name(self, 'func')}: the bounds of a sound-speed function "
                             f"are unknown until it is sampled: call sample(x, z) first")
        return (self._seen["min"], self._seen["max"])

    def sample(self, x, z) -> np.ndarray:
        x, z = _axes(x, z)
        X, Z = np.meshgrid(x, z)
        key = key_name(self, "func")
        try:
            c = np.broadcast_to(np.asarray(self.func(X, Z), dtype=np.float64), X.shape).copy()
        except (TypeError, ValueError) as exc:
            raise SceneError(f"{key}(X, Z) must return sound speeds in m/s broadcastable to "
                             f"shape {X.shape}, but it failed with: {exc}") from None
        bad = ~np.isfinite(c) | (c <= 0)
        if bad.any():
            j, i = (int(v) for v in np.argwhere(bad)[0])
            raise SceneError(f"{key} gave c = {c[j, i]:g} m/s at x = {x[i]:g} m, z = {z[j]:g} m: "
                             f"sound speed must be positive and finite")
        lo, hi = float(c.min()), float(c.max())
        self._seen["min"] = min(lo, self._seen.get("min", lo))
        self._seen["max"] = max(hi, self._seen.get("max", hi))
        return c

    def describe(self) -> str:
        name = getattr(self.func, "__name__", type(self.func).__name__)
        return f"function c(x, z) = {name}(X, Z)"


@dataclass(frozen=True)
class Water:
    """The water column: sound speed (a :class:`SoundSpeed`, or a number in m/s for a uniform
    one) and density (kg/m³, default 1000)."""

    sound_speed: SoundSpeed
    density: float = 1000.0

    def __post_init__(self):
        if not isinstance(self.sound_speed, SoundSpeed):
            if isinstance(self.sound_speed, (bool, str)) or not isinstance(
                    self.sound_speed, (int, float, np.integer, np.floating)):
                raise SceneError(f"{key_name(self, 'sound_speed')} must be a SoundSpeed or a "
                                 f"number in m/s, got {describe_value(self.sound_speed)}")
            with key_context("", {"value": key_name(self, "sound_speed")}):
                _set(self, "sound_speed", UniformSoundSpeed(self.sound_speed))
        _set(self, "density", check_number(self.density, key_name(self, "density"), "kg/m³",
                                           positive=True))


# --------------------------------------------------------------------------- boundary

@dataclass(frozen=True)
class AbsorbingLayer:
    """Settings of the absorbing layers (CPML) added outside every ``"absorbing"`` side.

    ``cells``: layer thickness in grid cells (default: one wavelength at the scene's highest
    frequency, at least 10 cells). ``reflection``: the theoretical normal-incidence reflection
    R₀ that sets the damping d₀ = −(p + 1) c_max ln R₀ / (2 L). ``kappa_max``: the largest
    coordinate stretch κ (1 = none; > 1 absorbs evanescent and grazing waves). ``power``: the
    polynomial grading p of d and κ. ``alpha_frequency``: the frequency shift α_max = 2π f_α at
    the layer's inner edge, falling linearly to 0 at its outer edge (default: half the scene's
    highest frequency, α_max = π f_max, after Komatitsch & Martin 2007).
    """

    cells: int | None = None
    reflection: float = 1e-6
    kappa_max: float = 2.0
    power: float = 3.0
    alpha_frequency: float | None = None

    def __post_init__(self):
        if self.cells is not None:
            _set(self, "cells", check_integer(self.cells, key_name(self, "cells"), minimum=2))
        r = check_number(self.reflection, key_name(self, "reflection"), None, positive=True)
        if not r < 1:
            raise SceneError(f"{key_name(self, 'reflection')} = {r:g} must be between 0 and 1 "
                             f"(e.g. 1e-6): it is the layer's theoretical reflection coefficient")
        _set(self, "reflection", r)
        k = check_number(self.kappa_max, key_name(self, "kappa_max"), None, positive=True)
        if k < 1:
            raise SceneError(f"{key_name(self, 'kappa_max')} = {k:g} must be at least 1 (1 = no "
                             f"coordinate stretching)")
        _set(self, "kappa_max", k)
        pw = check_number(self.power, key_name(self, "power"), None, positive=True)
        if not 1 <= pw <= 4:
            raise SceneError(f"{key_name(self, 'power')} = {pw:g} must be between 1 and 4 "
                             f"(2 or 3 are usual)")
        _set(self, "power", pw)
        if self.alpha_frequency is not None:
            _set(self, "alpha_frequency", check_number(
                self.alpha_frequency, key_name(self, "alpha_frequency"), "Hz", nonnegative=True))


_ABSORBING_KEYS = ("cells", "reflection", "kappa_max", "power", "alpha_frequency")


@dataclass(frozen=True)
class Boundary:
    """The kind of each edge: ``"pressure-release"`` (p = 0, the sea surface), ``"rigid"``
    (∂p/∂n = 0) or ``"absorbing"`` (a CPML layer outside the domain, see
    :class:`AbsorbingLayer`; the domain stays the area of interest)."""

    top: str = "pressure-release"
    bottom: str = "pressure-release"
    left: str = "rigid"
    right: str = "rigid"
    absorbing: AbsorbingLayer = field(default_factory=AbsorbingLayer)

    def __post_init__(self):
        for side in ("top", "bottom", "left", "right"):
            check_string(getattr(self, side), key_name(self, side), BOUNDARY_KINDS)
        if isinstance(self.absorbing, dict):
            bad = [k for k in self.absorbing if k not in _ABSORBING_KEYS]
            if bad:
                key = f"{key_name(self, 'absorbing')}.{bad[0]}"
                raise SceneError(f"unknown key '{key}'{suggest(bad[0], _ABSORBING_KEYS)}; valid keys: "
                                 f"{', '.join(_ABSORBING_KEYS)}")
            with key_context(key_name(self, "absorbing")):
                _set(self, "absorbing", AbsorbingLayer(**self.absorbing))
        if not isinstance(self.absorbing, AbsorbingLayer):
            raise SceneError(f"{key_name(self, 'absorbing')} must be a table of absorbing-layer "
                             f"settings, got {describe_value(self.absorbing)}")

    def sides(self, kind: str) -> tuple[str, ...]:
        """The sides of one kind, e.g. ``sides("absorbing")``."""
        return tuple(s for s in ("top", "bottom", "left", "right") if getattr(self, s) == kind)


# --------------------------------------------------------------------------- sources, receivers

def _check_name(obj: Any) -> None:
    key = key_name(obj, "name")
    if not isinstance(obj.name, str) or not obj.name.strip():
        raise SceneError(f"{key} must be a non-empty string, got {describe_value(obj.name)}")


@dataclass(frozen=True)
class PointSource:
    """A point (in 2-D: line) source at ``position = (x, z)`` in m driven by ``signal``."""

    position: tuple[float, float]
    signal: Signal
    name: str

    def __post_init__(self):
        _set(self, "position", _pair(self.position, key_name(self, "position"), "m", "[x, z]"))
        if not isinstance(self.signal, Signal):
            raise SceneError(f"{key_name(self, 'signal')} must be a Signal (ToneBurst, Ricker, "
                             f"CW, Chirp, Samples, Scaled), got {describe_value(self.signal)}")
        _check_name(self)


@dataclass(frozen=True)
class Receiver:
    """A point receiver recording p(t) at ``position = (x, z)`` in m."""

    position: tuple[float, float]
    name: str

    def __post_init__(self):
        _set(self, "position", _pair(self.position, key_name(self, "position"), "m", "[x, z]"))
        _check_name(self)


def _orientation(value: Any, key: str) -> float:
    if isinstance(value, str):
        named = {"horizontal": 0.0, "vertical": 90.0}
        if value not in named:
            raise SceneError(f"{key} = '{value}' must be 'horizontal', 'vertical' or an angle in "
                             f"degrees from +x towards +z{suggest(value, tuple(named))}")
        return named[value]
    return check_number(value, key, "degrees")


def _direction(degrees: float) -> tuple[float, float]:
    """Unit vector (cos θ, sin θ), exact at multiples of 90°."""
    q, r = divmod(degrees, 90.0)
    if r == 0.0:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(q) % 4]
    th = math.radians(degrees)
    return (math.cos(th), math.sin(th))


def _line_positions(centre: tuple[float, float], count: int, spacing: float,
                    orientation: float) -> tuple[np.ndarray, np.ndarray]:
    """Element offsets s_k along the line and positions (count, 2), centred on ``centre``."""
    s = (np.arange(count) - (count - 1) / 2.0) * spacing
    ux, uz = _direction(orientation)
    pos = np.stack([centre[0] + s * ux, centre[1] + s * uz], axis=-1)
    return s, pos


def _check_line(obj: Any) -> None:
    _set(obj, "centre", _pair(obj.centre, key_name(obj, "centre"), "m", "[x, z]"))
    _set(obj, "count", check_integer(obj.count, key_name(obj, "count"), minimum=1))
    _set(obj, "spacing", check_number(obj.spacing, key_name(obj, "spacing"), "m", positive=True))
    _set(obj, "orientation", _orientation(obj.orientation, key_name(obj, "orientation")))
    _check_name(obj)


@dataclass(frozen=True)
class SourceArray:
    """A line of ``count`` point sources, ``spacing`` m apart, centred on ``centre`` (m).

    ``orientation`` is the line's direction in degrees from +x towards +z (0 = horizontal,
    90 = vertical; the strings "horizontal"/"vertical" are accepted). Element k sits at
    ``s_k = (k − (count−1)/2)·spacing`` along that direction and radiates
    ``weights[k] · signal(t − τ_k)``. The delays τ_k (s, ≥ 0) are either given (``delays``) or
    come from ``steer`` (degrees from broadside, positive towards the +s end):
    ``τ_k = s_k sin(steer)/c``, shifted so that the smallest is 0, with c = ``sound_speed``
    (m/s; :func:`parse_scene` sets it to the water's sound speed at the centre).
    """

    centre: tuple[float, float]
    count: int
    spacing: float
    orientation: float
    signal: Signal
    delays: tuple[float, ...] | None = None
    weights: tuple[float, ...] | None = None
    steer: float | None = None
    name: str = "source_array"
    sound_speed: float | None = None

    def __post_init__(self):
        _check_line(self)
        if not isinstance(self.signal, Signal):
            raise SceneError(f"{key_name(self, 'signal')} must be a Signal, got "
                             f"{describe_value(self.signal)}")
        for name, unit in (("delays", "s"), ("weights", None)):
            value = getattr(self, name)
            if value is None:
                continue
            key = key_name(self, name)
            vals = _numbers(value, key, unit)
            if len(vals) != self.count:
                raise SceneError(f"{key} has {len(vals)} values but the array has count = "
                                 f"{self.count} elements: give one per element")
            if name == "delays":
                for i, v in enumerate(vals):
                    if v < 0:
                        raise SceneError(f"{key}[{i}] = {v:g} s must be zero or positive")
            _set(self, name, vals)
        steer = check_optional_number(self.steer, key_name(self, "steer"), "degrees")
        if steer is not None:
            if self.delays is not None:
                raise SceneError(f"{key_name(self, 'steer')} and {key_name(self, 'delays')} "
                                 f"cannot both be given: steer computes the delays, so give one")
            if not -90 < steer < 90:
                raise SceneError(f"{key_name(self, 'steer')} = {steer:g} degrees must lie in "
                                 f"(-90, 90), measured from broadside")
            if self.sound_speed is None:
                raise SceneError(f"{key_name(self, 'sound_speed')} (m/s) is required with "
                                 f"{key_name(self, 'steer')} to turn the angle into delays")
        _set(self, "steer", steer)
        _set(self, "sound_speed", check_optional_number(
            self.sound_speed, key_name(self, "sound_speed"), "m/s", positive=True))

    def offsets(self) -> np.ndarray:
        """Each element's position s_k along the array (m), centre at 0."""
        return _line_positions(self.centre, self.count, self.spacing, self.orientation)[0]

    def positions(self) -> np.ndarray:
        """Element positions, shape (count, 2), columns x, z (m)."""
        return _line_positions(self.centre, self.count, self.spacing, self.orientation)[1]

    def element_delays(self) -> tuple[float, ...]:
        """τ_k in s: ``delays``, or those implied by ``steer``, or zeros."""
        if self.delays is not None:
            return self.delays
        if self.steer is None:
            return (0.0,) * self.count
        tau = self.offsets() * math.sin(math.radians(self.steer)) / self.sound_speed
        return tuple(float(v) for v in tau - tau.min())

    def element_weights(self) -> tuple[float, ...]:
        return self.weights if self.weights is not None else (1.0,) * self.count

    def elements(self) -> tuple[PointSource, ...]:
        """The array as point sources named ``f"{name}[{k}]"`` with :class:`Scaled` signals."""
        pos = self.positions()
        return tuple(
            PointSource((float(pos[k, 0]), float(pos[k, 1])), Scaled(self.signal, w, d),
                        f"{self.name}[{k}]")
            for k, (w, d) in enumerate(zip(self.element_weights(), self.element_delays())))


@dataclass(frozen=True)
class ReceiverArray:
    """A line of ``count`` receivers, ``spacing`` m apart, centred on ``centre`` (m), along
    ``orientation`` (degrees from +x towards +z, or "horizontal"/"vertical")."""

    centre: tuple[float, float]
    count: int
    spacing: float
    orientation: float
    name: str = "receiver_array"

    def __post_init__(self):
        _check_line(self)

    def positions(self) -> np.ndarray:
        """Element positions, shape (count, 2), columns x, z (m)."""
        return _line_positions(self.centre, self.count, self.spacing, self.orientation)[1]

    def elements(self) -> tuple[Receiver, ...]:
        """The array as receivers named ``f"{name}[{k}]"``."""
        pos = self.positions()
        return tuple(Receiver((float(p[0]), float(p[1])), f"{self.name}[{k}]")
                     for k, p in enumerate(pos))


# --------------------------------------------------------------------------- run settings

@dataclass(frozen=True)
class GridSpec:
    """Requested discretisation.

    Exactly one of ``ppw`` (points per wavelength at the scene's highest frequency,
    :meth:`Scene.max_frequency`, and slowest sound speed) and ``dx`` (node spacing, m); if
    neither is given, ``ppw = 20``. ``order`` of the space stencil: 2, 4, 6 or 8. ``courant``:
    the time step as a fraction of the CFL limit, in (0, 1). ``dtype``: "float32" or
    "float64". ``time_order``: 2, the leapfrog, or 4, the leapfrog with its modified-equation
    correction (fourth order in time where the buoyancy is constant, kernels/correction.py;
    the variable-density operator runs). ``averaging`` of materials where an interface cuts the cells of a
    variable-density tile: "harmonic" (the interface at its exact position, warpsonar/grid/media.py)
    or "staircase" (each node and face takes the material at its own point, for comparison).
    ``interpolation`` of sources/receivers off the nodes: "bilinear", "cubic" or
    "quintic". A ppw below 4 is logged as a warning.
    """

    ppw: float | None = None
    dx: float | None = None
    order: int = 4
    courant: float = 0.5
    dtype: str = "float32"
    interpolation: str = "bilinear"
    averaging: str = "harmonic"
    time_order: int = 2

    def __post_init__(self):
        pk, dk = key_name(self, "ppw"), key_name(self, "dx")
        if self.ppw is not None and self.dx is not None:
            raise SceneError(f"{pk} and {dk} cannot both be given: choose points per wavelength "
                             f"({pk}) or a node spacing in m ({dk})")
        if self.ppw is None and self.dx is None:
            _set(self, "ppw", DEFAULT_PPW)
        ppw = check_optional_number(self.ppw, pk, "points per wavelength", positive=True)
        _set(self, "ppw", ppw)
        _set(self, "dx", check_optional_number(self.dx, dk, "m", positive=True))
        if ppw is not None and ppw < _PPW_WARN:
            log.warning("%s = %g points per wavelength is below %g: dispersion error will dominate "
                        "the result (10 to 20 is usual for order 4)", pk, ppw, _PPW_WARN)
        _set(self, "order", check_order(self.order, key_name(self, "order")))
        _set(self, "time_order", check_order(self.time_order, key_name(self, "time_order"), time=True))
        ck = key_name(self, "courant")
        courant = check_number(self.courant, ck)
        limit = cfl_limit(self.order)
        if courant >= 1:
            raise SceneError(
                f"{ck} = {courant:g} must be below 1: the leapfrog scheme is unstable above the "
                f"CFL limit (r = c·Δt/h ≤ {limit:.4f} for order {self.order} in 2-D); choose a "
                f"value in (0, 1)")
        if courant <= 0:
            raise SceneError(f"{ck} = {courant:g} must be positive: it is the time step as a "
                             f"fraction of the CFL limit; choose a value in (0, 1)")
        _set(self, "courant", courant)
        check_string(self.dtype, key_name(self, "dtype"), DTYPES)
        check_string(self.interpolation, key_name(self, "interpolation"), INTERPOLATIONS)
        check_string(self.averaging, key_name(self, "averaging"), AVERAGINGS)

    @property
    def cfl_limit(self) -> float:
        """Largest stable r = c Δt / h for this order in 2-D (:func:`~warpsonar.grid.stencils.cfl_limit`)."""
        return cfl_limit(self.order)


# --------------------------------------------------------------------------- media: sediments, seabed, objects

#: Largest attenuation a :class:`Fluid` accepts (dB per wavelength); more is not a fluid sediment.
MAX_ATTENUATION = 20.0


@dataclass(frozen=True)
class Fluid:
    """A fluid medium (a sediment, or the material of an object).

    ``sound_speed`` in m/s (> 0), ``density`` in kg/m³ (> 0), ``attenuation`` in dB per
    wavelength (0 = lossless, the default; at most 20: sands and muds absorb about 0.1 to
    1 dB per wavelength, and a medium that loses more than 20 dB in one wavelength is not a
    fluid sediment). Data only: the solver decides how the absorption is modelled.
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
    """A sediment layer ``thickness`` m thick (> 0) of ``material`` (a :class:`Fluid`). It
    follows the seabed's shape: its top is the seabed depth z_b(x) plus the thicknesses of the
    layers above it (:meth:`SeabedSpec.boundaries`)."""

    thickness: float
    material: Fluid

    def __post_init__(self):
        _set(self, "thickness", check_number(self.thickness, key_name(self, "thickness"), "m",
                                             positive=True))
        _check_fluid(self.material, key_name(self, "material"))


SEABED_KINDS = ("pressure-release", "rigid", "fluid")


@dataclass(frozen=True)
class SeabedSpec:
    """The seabed: its ``shape`` (a :class:`warpsonar.scene.seabed.Seabed`: flat, profile or fractal,
    the depth z_b(x) in m) and its ``kind``:

    * ``"pressure-release"`` (the default, the seed paper's seabed): p = 0 on and below it;
    * ``"rigid"``: ∂p/∂n = 0 at the seabed (nothing below it);
    * ``"fluid"``: a fluid–fluid interface. ``sediment`` (a :class:`Fluid`, required) fills
      the half-space below the last layer, down to the domain's bottom edge; ``layers`` (a
      tuple of :class:`SedimentLayer`, optional) lie in order from the seabed surface down,
      each following the seabed's shape.

    ``sediment`` and ``layers`` are refused with the other two kinds.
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

        A float64 array of shape ``[len(layers) + 1, len(x)]``: row 0 is ``shape.depth(x)``,
        row k is ``shape.depth(x) + sum(layers[i].thickness for i < k)``; the last row is the
        top of the half-space. Material k of :meth:`materials` lies between rows k and k + 1
        (the last one below the last row). A non-fluid seabed has the single row 0.
        """
        x = np.atleast_1d(np.asarray(x, dtype=np.float64))
        if x.ndim != 1:
            raise SceneError(f"SeabedSpec.boundaries(x) needs a 1-D array of ranges, got shape {x.shape}")
        offsets = np.concatenate([[0.0], np.cumsum([layer.thickness for layer in self.layers])])
        return np.asarray(self.shape.depth(x), dtype=np.float64)[None, :] + offsets[:, None]

    def materials(self) -> tuple[Fluid, ...]:
        """``(*layer materials, sediment)``: material k lies between rows k and k + 1 of
        :meth:`boundaries` (the last one, the half-space, below the last row); ``()`` for a
        non-fluid seabed."""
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


#: Materials an object may have besides a :class:`Fluid`.
OBJECT_MATERIALS = ("pressure-release", "rigid")
OBJECT_SHAPES = ("circle", "polygon")
_TOL = 1e-9          # relative tolerance of the geometry tests (boundary points count as inside)


class SceneObject:
    """An object in the scene: a :class:`Circle` or a :class:`Polygon` of a ``material`` (a
    :class:`Fluid`, or ``"pressure-release"`` (p = 0 inside) or ``"rigid"`` (∂p/∂n = 0 on its
    outline)). Subclasses give the geometry; every coordinate is in m (x range, z depth)."""

    @property
    def is_fluid(self) -> bool:
        """Whether the material is a :class:`Fluid`."""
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

    # subclasses: bounds(), z_intervals(x), _signed_distance(x, z), _outline(), _interior_point()


def _x_array(x) -> np.ndarray:
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    if x.ndim != 1:
        raise SceneError(f"z_intervals(x) needs a 1-D array of ranges, got shape {x.shape}")
    return x


@dataclass(frozen=True)
class Circle(SceneObject):
    """A disc: ``centre`` (x, z) in m, ``radius`` in m (> 0), ``material`` (a :class:`Fluid`,
    ``"pressure-release"`` or ``"rigid"``), ``name`` (empty: the :class:`Scene` names it
    ``object<k>`` by its position in ``Scene.objects``). The outline counts as inside."""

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

        A float64 array of shape ``[1, 2, len(x)]`` (the same layout as
        :meth:`Polygon.z_intervals`, with one interval): ``out[0, 0]`` = zc − √(r² − (x − xc)²),
        ``out[0, 1]`` = zc + √(r² − (x − xc)²) where |x − xc| < r, NaN elsewhere (the tangent
        lines x = xc ± r touch the disc at one point and give no interval).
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
    """A simple polygon: ``vertices`` ((x, z) in m, at least 3, in order around the outline,
    either sense; a last vertex equal to the first is dropped), not self-intersecting;
    ``material`` and ``name`` as for :class:`Circle`. The outline counts as inside."""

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
        """Whether the points (x, z) (m; arrays broadcast together) lie in the closed polygon:
        a bool array of the broadcast shape; points on the outline count as inside."""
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

        ``x`` is a 1-D array of ranges (m). Returns a float64 array ``out`` of shape
        ``[n_pairs_max, 2, len(x)]``: interval p on the line at ``x[i]`` runs from
        ``out[p, 0, i]`` to ``out[p, 1, i]`` (z0 < z1, m). The intervals of one line are the
        crossings of the line with the edges, sorted and paired (even–odd rule), disjoint and
        in increasing z, packed from p = 0; NaN where a line has fewer than ``n_pairs_max``
        (all NaN where it misses the polygon). ``n_pairs_max`` is the largest count over the
        given x, at least 1. On a line through a vertex the slice is that of the closed
        polygon (a vertical edge there is included); a line that touches the polygon in a
        single point (a vertex) gives no interval, as a circle's tangent does.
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


@dataclass(frozen=True)
class TimeSpec:
    """How long to run: ``duration`` in s (> 0)."""

    duration: float

    def __post_init__(self):
        _set(self, "duration", check_number(self.duration, key_name(self, "duration"), "s",
                                            positive=True))


@dataclass(frozen=True)
class TilesRule:
    """The scene's ``[tiles]`` table: run it on an automatic tile layout
    (:func:`warpsonar.coupling.layout.auto_layout`, docs/tiles.md) chosen by this rule — coarse water at
    ``water_ppw`` points per wavelength and ``water_order``, a fine band of ``fine_order`` at
    ``fine_ppw`` (default: the scene's own points per wavelength) reaching ``band`` m (or
    ``band_wavelengths`` wavelengths; default one) around the seabed. A key left out takes
    ``auto_layout``'s default. ``--tiles FILE`` on the command line overrides the rule."""

    water_ppw: float | None = None
    water_order: int | None = None
    fine_ppw: float | None = None
    fine_order: int | None = None
    band: float | None = None
    band_wavelengths: float | None = None

    def __post_init__(self):
        for name in ("water_ppw", "fine_ppw"):
            _set(self, name, check_optional_number(getattr(self, name), key_name(self, name), "points per wavelength",
                                                   positive=True))
        for name in ("band", "band_wavelengths"):
            _set(self, name, check_optional_number(getattr(self, name), key_name(self, name),
                                                   "m" if name == "band" else "wavelengths", positive=True))
        for name in ("water_order", "fine_order"):
            if getattr(self, name) is not None:
                _set(self, name, check_order(getattr(self, name), key_name(self, name)))
        if self.band is not None and self.band_wavelengths is not None:
            raise SceneError(f"{key_name(self, 'band')} and {key_name(self, 'band_wavelengths')} cannot both be "
                             f"given: choose the band's reach in m or in wavelengths")

    def options(self) -> dict:
        """The keys given, as :func:`~warpsonar.coupling.layout.auto_layout` arguments."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@dataclass(frozen=True)
class OutputSpec:
    """Where results go: ``file`` (HDF5), and field snapshots every ``snapshot_interval`` s
    (None = no snapshots)."""

    file: str = "out.h5"
    snapshot_interval: float | None = None

    def __post_init__(self):
        if isinstance(self.file, pathlib.PurePath):
            _set(self, "file", str(self.file))
        if not isinstance(self.file, str) or not self.file.strip():
            raise SceneError(f"{key_name(self, 'file')} must be a file name (a non-empty string), "
                             f"got {describe_value(self.file)}")
        _set(self, "snapshot_interval", check_optional_number(
            self.snapshot_interval, key_name(self, "snapshot_interval"), "s", positive=True))


# --------------------------------------------------------------------------- scene

def _expand(items: Any, kind: type, array_kind: type, field_name: str) -> tuple:
    if isinstance(items, (kind, array_kind)):
        items = (items,)
    if not isinstance(items, (list, tuple)):
        raise SceneError(f"Scene.{field_name} must be a tuple of {kind.__name__}, got "
                         f"{describe_value(items)}")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, array_kind):
            out.extend(item.elements())
        elif isinstance(item, kind):
            out.append(item)
        else:
            raise SceneError(f"Scene.{field_name}[{i}] must be a {kind.__name__} or "
                             f"{array_kind.__name__}, got {describe_value(item)}")
    return tuple(out)


_FUNCTION_PROBE = 201      # nodes per axis used to estimate the bounds of a FunctionSoundSpeed


@dataclass(frozen=True)
class Scene:
    """A complete physical scene plus the requested grid, time and output settings.

    ``sources`` and ``receivers`` are point sources and receivers (arrays expanded, in file
    order; a SourceArray/ReceiverArray given here is expanded too). ``text`` is the scene
    file's TOML (provenance), ``base_dir`` the folder relative file names refer to.
    ``seabed`` (a :class:`SeabedSpec`, or None) and ``objects`` (a tuple of :class:`Circle` and
    :class:`Polygon`; an object without a name is named ``object<k>`` by its position).
    ``tiles`` (a :class:`TilesRule`, or None): run on an automatic tile layout by that rule.
    Validation: at least one source and one receiver, all inside the domain, unique names;
    sources and receivers above the seabed and outside every object; every object at least
    partly inside the domain, no two objects overlapping (touching is allowed), unique object
    names; a ``grid.dx`` that gives fewer than 4 points per wavelength is logged as a warning.
    """

    domain: Domain
    water: Water
    boundary: Boundary
    sources: tuple[PointSource, ...]
    receivers: tuple[Receiver, ...]
    grid: GridSpec
    time: TimeSpec
    output: OutputSpec
    text: str = ""
    base_dir: str = "."
    seabed: "SeabedSpec | None" = None
    objects: tuple = ()
    tiles: "TilesRule | None" = None

    def __post_init__(self):
        for name, cls in (("domain", Domain), ("water", Water), ("boundary", Boundary),
                          ("grid", GridSpec), ("time", TimeSpec), ("output", OutputSpec)):
            if not isinstance(getattr(self, name), cls):
                raise SceneError(f"Scene.{name} must be a {cls.__name__}, got "
                                 f"{describe_value(getattr(self, name))}")
        if self.tiles is not None and not isinstance(self.tiles, TilesRule):
            raise SceneError(f"Scene.tiles must be a TilesRule or None, got {describe_value(self.tiles)}")
        _set(self, "sources", _expand(self.sources, PointSource, SourceArray, "sources"))
        _set(self, "receivers", _expand(self.receivers, Receiver, ReceiverArray, "receivers"))
        if not self.sources:
            raise SceneError("the scene has no sources: add a [[source]] or [[source_array]]")
        if not self.receivers:
            raise SceneError("the scene has no receivers: add a [[receiver]] or "
                             "[[receiver_array]]")
        for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
            seen: dict[str, int] = {}
            for i, item in enumerate(items):
                if item.name in seen:
                    raise SceneError(f"Scene.{field_name}[{i}].name = '{item.name}' is also the "
                                     f"name of {field_name}[{seen[item.name]}]: names must be "
                                     f"unique")
                seen[item.name] = i
                _outside(self.domain, f"Scene.{field_name}[{i}].position of '{item.name}'",
                         item.position, "move it inside or enlarge the domain")
        if self.seabed is not None:
            if not isinstance(self.seabed, SeabedSpec):
                raise SceneError(f"Scene.seabed must be a SeabedSpec, got {describe_value(self.seabed)}")
            # below a fluid seabed sound travels on (buried hydrophones, sources in the sediment);
            # below a pressure-release or rigid one there is no field
            for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
                for i, item in enumerate(items):
                    zb = float(self.seabed.shape.depth(np.array([item.position[0]]))[0])
                    if item.position[1] >= zb and not self.seabed.is_fluid:
                        raise SceneError(f"Scene.{field_name}[{i}].position of '{item.name}' "
                                         f"{_fmt_pos(item.position)} is not above the seabed (z = {zb:g} m "
                                         f"there) and a {self.seabed.kind} seabed has no field below it: move it into the water")
        self._check_objects()
        if isinstance(self.base_dir, pathlib.PurePath):
            _set(self, "base_dir", str(self.base_dir))
        for name in ("text", "base_dir"):
            if not isinstance(getattr(self, name), str):
                raise SceneError(f"Scene.{name} must be a string, got "
                                 f"{describe_value(getattr(self, name))}")
        if self.grid.dx is not None:
            ppw = self.points_per_wavelength()
            if ppw < _PPW_WARN:
                log.warning("grid.dx = %g m gives %.3g points per wavelength (c_min = %g m/s, "
                            "f_max = %g Hz), below %g: dispersion error will dominate the result",
                            self.grid.dx, ppw, self.min_sound_speed(), self.max_frequency(),
                            _PPW_WARN)

    def _check_objects(self) -> None:
        ok = key_name(self, "objects")      # "Scene.objects"; "object" while a scene file is parsed
        objects = self.objects
        if isinstance(objects, SceneObject):
            objects = (objects,)
        if not isinstance(objects, (list, tuple)):
            raise SceneError(f"{ok} must be a tuple of Circle and Polygon, got {describe_value(objects)}")
        named = []
        for k, obj in enumerate(objects):
            if not isinstance(obj, SceneObject):
                raise SceneError(f"{ok}[{k}] must be a Circle or a Polygon, got {describe_value(obj)}")
            named.append(obj if obj.name else dataclasses.replace(obj, name=f"object{k}"))
        objects = tuple(named)
        _set(self, "objects", objects)
        labels = [f"{ok}[{k}] '{obj.name}'" for k, obj in enumerate(objects)]
        seen: dict[str, int] = {}
        for k, obj in enumerate(objects):
            if obj.name in seen:
                raise SceneError(f"{ok}[{k}].name = '{obj.name}' is also the name of {ok}[{seen[obj.name]}]: "
                                 f"names must be unique")
            seen[obj.name] = k
        (x0, x1), (z0, z1) = self.domain.x, self.domain.z
        rect = Polygon(((x0, z0), (x1, z0), (x1, z1), (x0, z1)), "rigid", "domain")
        for k, obj in enumerate(objects):
            if not _overlap(obj, rect):
                (ox0, ox1), (oz0, oz1) = obj.bounds()
                raise SceneError(f"{labels[k]} (x = [{ox0:g}, {ox1:g}], z = [{oz0:g}, {oz1:g}] m) lies outside "
                                 f"the domain {self.domain.describe()}: move it inside or enlarge the domain")
        for k in range(len(objects)):
            for m in range(k):
                if _overlap(objects[m], objects[k]):
                    raise SceneError(f"{labels[k]} overlaps {labels[m]}: objects must not overlap (they "
                                     f"may touch); move or shrink one of them")
        for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
            if not objects or not items:
                continue
            pos = np.array([item.position for item in items])
            for k, obj in enumerate(objects):
                inside = obj.contains(pos[:, 0], pos[:, 1])
                if inside.any():
                    i = int(np.argmax(inside))
                    raise SceneError(f"Scene.{field_name}[{i}].position of '{items[i].name}' "
                                     f"{_fmt_pos(items[i].position)} lies inside {labels[k]}: move it out "
                                     f"of the object")

    @cached_property
    def _max_frequency(self) -> float:
        return max(s.signal.max_frequency() for s in self.sources)

    def max_frequency(self) -> float:
        """Highest frequency over all sources (Hz), each the upper −6 dB spectral edge."""
        return self._max_frequency

    def _speed_bounds(self) -> tuple[float, float]:
        c = self.water.sound_speed
        if isinstance(c, DepthProfile):
            return c.bounds_in(self.domain.z)
        if isinstance(c, FunctionSoundSpeed) and not c.is_sampled:
            c.sample(np.linspace(*self.domain.x, _FUNCTION_PROBE),
                     np.linspace(*self.domain.z, _FUNCTION_PROBE))
        return c.bounds()

    def _media_speeds(self) -> list[float]:
        """Sound speeds (m/s) of the sediments that reach into the domain and of fluid objects."""
        speeds = []
        sb = self.seabed
        if sb is not None and sb.is_fluid:
            x = np.linspace(*self.domain.x, _FUNCTION_PROBE * 10)
            nodes = getattr(sb.shape, "nodes", None)
            nodes = np.asarray(sb.shape.x) if nodes is None and hasattr(sb.shape, "x") else nodes
            if nodes is not None:
                nodes = np.asarray(nodes, dtype=np.float64)
                x = np.concatenate([x, nodes[(nodes >= self.domain.x[0]) & (nodes <= self.domain.x[1])]])
            tops = sb.boundaries(x).min(axis=1)          # the shallowest top of each material
            speeds += [m.sound_speed for m, top in zip(sb.materials(), tops) if top < self.domain.z[1]]
        speeds += [o.material.sound_speed for o in self.objects if o.is_fluid]
        return speeds

    def min_sound_speed(self) -> float:
        """Slowest sound speed (m/s) over the water, the seabed's sediments (those whose top lies
        above the domain's bottom edge somewhere) and fluid objects; for a FunctionSoundSpeed,
        over what has been sampled (a 201 × 201 probe of the domain if nothing has been)."""
        return min([self._speed_bounds()[0], *self._media_speeds()])

    def max_sound_speed(self) -> float:
        """Fastest sound speed (m/s), over the same media as :meth:`min_sound_speed`."""
        return max([self._speed_bounds()[1], *self._media_speeds()])

    def has_variable_density(self) -> bool:
        """Whether the scene needs the variable-density operator ρ∇·(ρ⁻¹∇p): a fluid or rigid
        seabed, a rigid object, a fluid object whose density differs from the water's, or any
        attenuation > 0. Pressure-release seabeds and objects (p = 0) and fluid objects that
        differ from the water in sound speed only keep the constant-density operator."""
        sb = self.seabed
        if sb is not None and sb.kind in ("fluid", "rigid"):
            return True
        for obj in self.objects:
            m = obj.material
            if isinstance(m, str) and m == "rigid":
                return True
            if isinstance(m, Fluid) and (m.density != self.water.density or m.attenuation > 0):
                return True
        return False

    def spacing(self) -> float:
        """Node spacing (m): ``grid.dx``, or c_min / (f_max · ppw)."""
        if self.grid.dx is not None:
            return self.grid.dx
        return self.min_sound_speed() / (self.max_frequency() * self.grid.ppw)

    def points_per_wavelength(self) -> float:
        """c_min / (f_max · h): ``grid.ppw``, or what ``grid.dx`` gives."""
        if self.grid.dx is None:
            return self.grid.ppw
        return self.min_sound_speed() / (self.max_frequency() * self.grid.dx)

    def with_grid(self, **changes: Any) -> "Scene":
        """A copy with grid settings changed; giving ``dx`` clears ``ppw`` and vice versa."""
        if "dx" in changes and "ppw" not in changes:
            changes["ppw"] = None
        if "ppw" in changes and "dx" not in changes:
            changes["dx"] = None
        return dataclasses.replace(self, grid=dataclasses.replace(self.grid, **changes))

    def with_time(self, duration: float) -> "Scene":
        """A copy with another duration (s)."""
        return dataclasses.replace(self, time=TimeSpec(duration))


# the scene-file reader (it builds the classes above)
from warpsonar.scene.reader import load_scene, parse_scene  # noqa: E402
