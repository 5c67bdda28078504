"""Validation of configuration values: one sentence that names the key at fault.

Frozen dataclasses (scene, signals, layers) check their fields with these helpers on
construction. Through the Python API a field is named ``ClassName.field``; while a scene file
is parsed, ``key_context`` sets a prefix so that the same checks name the file's key, for
example ``source[0].signal.frequency``. Every failure is a
``SceneError``.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import numbers
from typing import Any, Iterator

import numpy as np

from warpsonar.errors import SceneError, suggest

# Validation messages name the key at fault. Through the Python API that is
# ``ClassName.field``; while a scene file is parsed, the parser sets a prefix (for example
# ``source[0].signal``) so that the same checks name ``source[0].signal.frequency``.

_KEY_PREFIX: contextvars.ContextVar[tuple[str, dict[str, str]] | None] = contextvars.ContextVar(
    "warpsonar_key_prefix", default=None)


@contextlib.contextmanager
def key_context(prefix: str, alias: dict[str, str] | None = None) -> Iterator[None]:
    """Within this block, field ``f`` of any validated dataclass is reported as ``prefix.f``.

    ``alias`` maps a field name to a full key path when the file's key differs from the field
    (``UniformSoundSpeed.value`` is the file's ``water.sound_speed``).
    """
    token = _KEY_PREFIX.set((prefix, dict(alias or {})))
    try:
        yield
    finally:
        _KEY_PREFIX.reset(token)


def in_file() -> bool:
    """Whether a scene or layout file is being read (messages then name its keys)."""
    return _KEY_PREFIX.get() is not None


def key_name(owner: Any, name: str) -> str:
    """Full key path of field ``name`` of ``owner`` (an instance or a class) for messages."""
    ctx = _KEY_PREFIX.get()
    if ctx is None:
        cls = owner if isinstance(owner, type) else type(owner)
        return f"{cls.__name__}.{name}"
    prefix, alias = ctx
    if name in alias:
        return alias[name]
    return f"{prefix}.{name}" if prefix else name


def describe_value(value: Any) -> str:
    """How a wrong value is shown in a message: ``the string '75 kHz'``, ``a table``..."""
    if isinstance(value, (bool, np.bool_)):
        return f"the boolean {str(bool(value)).lower()}"
    if isinstance(value, str):
        return f"the string '{value}'"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, (list, tuple)):
        return f"an array of {len(value)} values"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if value is None:
        return "nothing (None)"
    if isinstance(value, numbers.Real):
        return f"the number {value:g}" if isinstance(value, float) else f"the number {value}"
    return f"a value of type {type(value).__name__}"


def _unit_phrase(unit: str | None) -> str:
    return f"a number in {unit}" if unit else "a number"


def check_number(value: Any, key: str, unit: str | None = None, *, positive: bool = False,
                 nonnegative: bool = False) -> float:
    """``value`` as a finite float, or a SceneError naming ``key``, the unit and what is valid.

    Integers are accepted; booleans, strings and other types are not.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        extra = " (SI units, no unit suffix)" if unit and isinstance(value, str) else ""
        raise SceneError(f"{key} must be {_unit_phrase(unit)}{extra}, got {describe_value(value)}")
    v = float(value)
    u = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise SceneError(f"{key} = {v:g} must be a finite number{' in ' + unit if unit else ''}")
    if positive and v <= 0:
        raise SceneError(f"{key} = {v:g}{u} must be positive")
    if nonnegative and v < 0:
        raise SceneError(f"{key} = {v:g}{u} must be zero or positive")
    return v


def check_optional_number(value: Any, key: str, unit: str | None = None, **kw) -> float | None:
    return None if value is None else check_number(value, key, unit, **kw)


def check_integer(value: Any, key: str, *, minimum: int | None = None) -> int:
    """``value`` as an int (a bool or a float is refused), at least ``minimum``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise SceneError(f"{key} must be an integer, got {describe_value(value)}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise SceneError(f"{key} = {v} must be at least {minimum}")
    return v


def check_string(value: Any, key: str, choices: tuple[str, ...] | None = None) -> str:
    """``value`` as a str, one of ``choices`` when given (with a suggestion if not)."""
    if not isinstance(value, str):
        what = f"one of {', '.join(repr(c) for c in choices)}" if choices else "a string"
        raise SceneError(f"{key} must be {what}, got {describe_value(value)}")
    if choices is not None and value not in choices:
        raise SceneError(f"{key} = '{value}' is not one of {', '.join(repr(c) for c in choices)}"
                         f"{suggest(value, choices)}")
    return value



def check_order(value: Any, key: str, time: bool = False) -> int:
    """A stencil order: 2, 4, 6 or 8; ``time``: a time order, 2 (the leapfrog) or 4 (its
    modified-equation correction). An integer, not a bool."""
    from warpsonar.grid.stencils import ORDERS, TIME_ORDERS

    allowed, what = (TIME_ORDERS, "time order") if time else (ORDERS, "stencil order")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value not in allowed:
        shown = f"'{value}'" if isinstance(value, str) else (
            str(value).lower() if isinstance(value, (bool, np.bool_, int, float)) else describe_value(value))
        raise SceneError(f"{key} = {shown} is not a valid {what}: choose one of "
                         f"{', '.join(str(o) for o in allowed)}")
    return int(value)


def set_field(obj: Any, name: str, value: Any) -> None:
    """Set a field of a frozen dataclass during its own validation."""
    object.__setattr__(obj, name, value)


def read_text_file(path, what: str) -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark dropped, as editors on Windows write
    one); a missing, unreadable or non-UTF-8 file is a SceneError naming it as ``what`` (e.g.
    "scene file", "tile layout file")."""
    import pathlib

    path = pathlib.Path(path)
    if not path.exists():
        raise SceneError(f"{what} '{path}' does not exist")
    if not path.is_file():
        raise SceneError(f"{what} '{path}' is not a file")
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{what} '{path}' is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise SceneError(f"{what} '{path}' could not be read ({exc.strerror})") from None
