"""Envelope detection by the Hilbert transform, as in the seed paper."""

from __future__ import annotations

import numpy as np
from scipy.signal import hilbert


def envelope(data: np.ndarray, axis: int = -1) -> np.ndarray:
    """|x + i H[x]|, the magnitude of the analytic signal of ``data`` along ``axis``.

    The transform is taken with zero padding to at least twice the length, so that a trace
    that does not end at zero does not wrap around onto its own beginning.
    """
    x = np.asarray(data, dtype=float)
    n = x.shape[axis]
    nfft = 1 << int(np.ceil(np.log2(max(2 * n, 2))))
    analytic = hilbert(x, N=nfft, axis=axis)
    return np.abs(np.take(analytic, np.arange(n), axis=axis))
