"""The water: its sound speed c(x, z) (uniform, a c(z) table, Munk's profile, a sound channel, a
field on a grid or any function) and density."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.checks import (check_number, describe_value, key_context, key_name)
from warpsonar.checks import set_field as _set
from warpsonar.scene.fields import _numbers


__all__ = [
    "SoundSpeed", "UniformSoundSpeed", "ProfileSoundSpeed", "DepthProfile", "MunkSoundSpeed",
    "ChannelSoundSpeed", "FieldSoundSpeed", "FunctionSoundSpeed", "Water",
]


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
    """A depth profile c(z): piecewise linear between the points ``(z[k], c[k])``.

    Constant beyond the first and last depth.

    Attributes
    ----------
    z
        Depths (m), strictly increasing.
    c
        Sound speeds (m/s), all positive, one per depth.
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
    """An analytic depth profile c(z) (subclasses define ``c_of_z``). Its bounds depend
    on the depths it covers: ``bounds_in`` gives them over an interval of z."""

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

    Defaults are the canonical ocean. For a tank-scale scene give a smaller ``axis_depth`` and
    ``width``.

    Attributes
    ----------
    axis_depth
        Depth of the channel axis (m), default 1300.
    c_axis
        Sound speed on the axis (m/s), default 1500.
    width
        The profile's width scale (m), default 1300.
    epsilon
        ε, default 0.00737.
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

    The seed paper's sound-channel example (docs/examples/sound_channel.md). A ray leaving the
    axis at θ from the horizontal turns back at |z − axis_depth| = c_axis (1/cos θ − 1) /
    gradient (Snell: c / cos θ is constant).

    Attributes
    ----------
    axis_depth
        Depth of the channel axis (m).
    c_axis
        Sound speed on the axis (m/s).
    gradient
        (m/s) per m, i.e. 1/s; 0 gives a uniform sound speed.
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
        """Depth offset (m) from the axis at which a ray launched on the axis turns back.

        Parameters
        ----------
        angle_deg
            The launch angle from the horizontal (degrees).

        Returns
        -------
        float
            c_axis (1/cos θ − 1) / gradient; inf without a gradient.
        """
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
    edge value outside the grid. Two fields are equal when their x, z and c are.

    Attributes
    ----------
    x
        Range coordinates (m), strictly increasing, at least 2.
    z
        Depth coordinates (m), strictly increasing, at least 2.
    c
        Sound speeds (m/s), positive and finite.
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

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return all(bool(np.array_equal(getattr(self, k), getattr(other, k))) for k in ("x", "z", "c"))

    def __hash__(self):
        return hash(tuple((getattr(self, k) + 0.0).tobytes() for k in ("x", "z", "c")))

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

    Attributes
    ----------
    func
        ``func(X, Z) -> c`` in m/s, broadcastable to the shape of X.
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
    """The water column.

    Attributes
    ----------
    sound_speed
        A ``SoundSpeed``, or a number in m/s for a uniform one.
    density
        Density (kg/m³), default 1000.
    """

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
