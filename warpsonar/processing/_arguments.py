"""Argument checks shared by the processing functions (numpy only).

Every failure is a ``SceneError`` (a ``ValueError``) whose one sentence
names the argument at fault and says what would be valid, as everywhere in warpsonar.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np

from warpsonar.checks import check_integer, check_number, check_string, describe_value
from warpsonar.errors import SceneError

__all__ = [
    "check_integer",
    "check_number",
    "check_string",
    "element_positions",
    "element_weights",
    "real_array",
    "sample_rate",
    "time_axis",
]


def sample_rate(fs) -> float:
    """``fs`` as a positive finite float (Hz)."""
    return check_number(fs, "fs", "Hz", positive=True)


def real_array(data, name: str = "data", *, min_ndim: int = 1) -> np.ndarray:
    """``data`` as a finite float64 array with at least ``min_ndim`` dimensions."""
    try:
        a = np.asarray(data, dtype=float)
    except (TypeError, ValueError):
        raise SceneError(f"{name} must be an array of real numbers, got "
                         f"{describe_value(data)}") from None
    if a.ndim < min_ndim or a.size == 0:
        raise SceneError(f"{name} must be a non-empty array with at least {min_ndim} "
                         f"dimension(s), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise SceneError(f"{name} must contain finite numbers only (it holds NaN or inf)")
    return a


def time_axis(axis, ndim: int, name: str = "axis") -> int:
    """``axis`` as a non-negative index into an array of ``ndim`` dimensions."""
    if isinstance(axis, (bool, np.bool_)) or not isinstance(axis, numbers.Integral):
        raise SceneError(f"{name} must be an integer axis index, got {describe_value(axis)}")
    if not -ndim <= int(axis) < ndim:
        raise SceneError(f"{name} = {int(axis)} is out of range for data with {ndim} "
                         f"dimension(s) (valid: {-ndim} to {ndim - 1})")
    return int(axis) % ndim


def element_positions(positions, name: str = "positions") -> np.ndarray:
    """``positions`` as an (M, 2) float array of element coordinates (x, z) in metres."""
    p = real_array(positions, name, min_ndim=1)
    if p.ndim == 1 and p.size == 2:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 2:
        raise SceneError(f"{name} must have shape (M, 2), one (x, z) pair in metres per "
                         f"element, got shape {p.shape}")
    return p


def element_weights(weights, count: int, name: str = "weights") -> np.ndarray:
    """Apodisation weights: None (uniform), a window name / (name, parameter) tuple for
    ``scipy.signal.windows.get_window`` (symmetric), or one real weight per element."""
    if weights is None:
        return np.ones(count)
    if isinstance(weights, str) or (isinstance(weights, tuple) and weights
                                    and isinstance(weights[0], str)):
        from scipy.signal.windows import get_window

        try:
            with warnings.catch_warnings():   # chebwin < 45 dB: a spectral-analysis caveat,
                warnings.filterwarnings(     # irrelevant to apodisation
                    "ignore", message=".*not suitable for spectral analysis.*")
                w = get_window(weights, count, fftbins=False)
        except (ValueError, TypeError) as exc:
            raise SceneError(f"{name} = {weights!r} is not a window that scipy.signal.windows."
                             f"get_window knows (for example 'hann' or ('chebwin', 30))") from exc
        w = np.asarray(w, dtype=float)
        if not np.any(w != 0):
            raise SceneError(f"{name} = {weights!r} is zero on all {count} elements; use "
                             f"uniform weights (None) for so few elements")
        return w
    w = real_array(weights, name)
    if w.shape != (count,):
        raise SceneError(f"{name} must have one entry per element ({count}), got shape "
                         f"{w.shape}")
    if w.sum() == 0:
        raise SceneError(f"{name} must not sum to zero (the sum normalises the output); "
                         f"give weights whose sum is nonzero")
    return w
