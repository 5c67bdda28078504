"""Shared readers of scene fields: number pairs and lists with units, and how positions and
intervals are shown in messages."""

from __future__ import annotations

from typing import Any

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.checks import (check_number, describe_value)


__all__ = []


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
