"""Image scalings that reveal low-level structure, as the seed paper's figures use them."""

from __future__ import annotations

import numpy as np


def log_normalise(field: np.ndarray, dynamic_range_db: float = 60.0) -> np.ndarray:
    """|p| in dB relative to its maximum, clipped at −``dynamic_range_db`` and mapped to [0, 1]."""
    a = np.abs(np.asarray(field, dtype=float))
    peak = a.max()
    if peak == 0:
        return np.zeros_like(a)
    db = 20 * np.log10(np.maximum(a / peak, 10 ** (-dynamic_range_db / 20)))
    return 1 + db / dynamic_range_db


def histogram_equalise(field: np.ndarray, bins: int = 1024) -> np.ndarray:
    """|p| mapped through its own cumulative histogram to [0, 1] (equal-population grey levels)."""
    a = np.abs(np.asarray(field, dtype=float)).ravel()
    if a.max() == 0:
        return np.zeros(np.shape(field))
    hist, edges = np.histogram(a, bins=bins)
    cdf = np.cumsum(hist).astype(float)
    cdf /= cdf[-1]
    return np.interp(a, edges[1:], cdf).reshape(np.shape(field))
