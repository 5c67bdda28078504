"""Point sources and receivers, and line arrays of them (element positions, delays, steering and
shading)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from warpsonar.errors import SceneError, suggest
from warpsonar.checks import (check_integer, check_number, check_optional_number, describe_value, key_name)
from warpsonar.checks import set_field as _set
from warpsonar.scene.signals import Scaled, Signal
from warpsonar.scene.fields import _numbers, _pair


__all__ = ["PointSource", "Receiver", "SourceArray", "ReceiverArray"]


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

    Element k sits at ``s_k = (k − (count−1)/2)·spacing`` along the line and radiates
    ``weights[k] · signal(t − τ_k)``. The delays τ_k (s, ≥ 0) are either given (``delays``) or
    come from ``steer``: ``τ_k = s_k sin(steer)/c``, shifted so that the smallest is 0, with
    c = ``sound_speed``.

    Attributes
    ----------
    orientation
        The line's direction in degrees from +x towards +z (0 = horizontal, 90 = vertical;
        the strings "horizontal"/"vertical" are accepted).
    signal
        The signal every element radiates, weighted and delayed.
    delays
        τ_k (s, ≥ 0), one per element; not with ``steer``.
    weights
        One per element (default 1).
    steer
        Degrees from broadside, in (−90, 90), positive towards the +s end.
    sound_speed
        c (m/s), required with ``steer``; ``parse_scene`` sets it to the water's sound speed
        at the centre.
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
        """The array as point sources named ``f"{name}[{k}]"`` with ``Scaled`` signals."""
        pos = self.positions()
        return tuple(
            PointSource((float(pos[k, 0]), float(pos[k, 1])), Scaled(self.signal, w, d),
                        f"{self.name}[{k}]")
            for k, (w, d) in enumerate(zip(self.element_weights(), self.element_delays())))


@dataclass(frozen=True)
class ReceiverArray:
    """A line of ``count`` receivers, ``spacing`` m apart, centred on ``centre`` (m).

    Attributes
    ----------
    orientation
        Degrees from +x towards +z, or "horizontal"/"vertical".
    """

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
