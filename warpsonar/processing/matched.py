"""Matched filtering (pulse compression) of received traces by a replica of the transmission."""

from __future__ import annotations

import math

import numpy as np
from scipy import fft as sfft

from warpsonar.errors import SceneError
from warpsonar.processing._arguments import check_string, real_array, sample_rate, time_axis

__all__ = ["matched_filter", "replica_samples"]

_OUTPUTS = ("real", "analytic", "envelope")


def replica_samples(replica, fs) -> np.ndarray:
    """The replica as samples at ``fs``.

    Parameters
    ----------
    replica
        An array, returned as it is (its first sample is its start); or a signal (a callable
        ``s(t)`` with a finite ``.support = (t_lo, t_hi)``, such as
        ``warpsonar.scene.signals.Chirp``), sampled at ``t_k = k / fs``, k = 0 … ⌈t_hi fs⌉,
        i.e. on the transmission's own clock, from t = 0.
    fs
        Sample rate (Hz).
    """
    fs = sample_rate(fs)
    if callable(replica):
        support = getattr(replica, "support", None)
        if support is None or not math.isfinite(float(support[1])):
            raise SceneError("replica must be an array of samples or a signal with a finite "
                             f".support (t_lo, t_hi), got support {support!r}")
        n = math.ceil(float(support[1]) * fs) + 1
        h = np.asarray(replica(np.arange(n) / fs), dtype=float)
    else:
        h = real_array(replica, "replica")
        if h.ndim != 1:
            raise SceneError(f"replica must be a 1-D array of samples, got shape {h.shape}")
    if not np.any(h != 0):
        raise SceneError("replica must not be all zeros (its energy normalises the output)")
    return h


def matched_filter(data, replica, fs, axis: int = -1, *, output: str = "real") -> np.ndarray:
    """Correlate every trace of ``data`` along ``axis`` with ``replica`` (pulse compression).

        y[n] = Σ_{m=0}^{M−1} x[n + m] h[m]  /  Σ_{m=0}^{M−1} h[m]²,      n = 0 … N−1,

    the cross-correlation of the trace x (N samples at ``fs``) with the replica h (M samples),
    normalised by the replica's energy. **Alignment**: output sample n is the correlation
    with the replica *starting* at sample n, so an echo ``a · h[k − n0]`` gives its peak
    ``y[n0] = a`` at the echo's start time n0/fs (no shift by the replica's length or centre);
    with a signal object as replica (sampled from t = 0, see ``replica_samples``) the
    peak falls at the echo's delay, the two-way travel time of a monostatic echo, so range is
    ``c · n / (2 fs)``. Echoes that start before the first sample are not represented (only
    lags n ≥ 0 are returned).

    Computed by FFT, ``y = IFFT(X · conj(H))``, with both zero-padded to a fast length of at
    least 2(N + M − 1): the correlation is linear (no circular wrap-around), and the room
    left over keeps the Hilbert transform of ``output="analytic"`` from wrapping too.

    Parameters
    ----------
    data : array_like
        Traces, real, time along ``axis``.
    replica : array_like or signal
        The transmitted pulse: 1-D samples at ``fs``, or a callable ``s(t)`` with a finite
        ``.support`` (sampled by ``replica_samples``).
    fs : float
        Sample rate (Hz) of ``data`` and of the replica samples.
    axis : int
        The time axis of ``data``.
    output : {"real", "analytic", "envelope"}
        ``"real"``: y above. ``"analytic"``: the complex analytic signal ``y + i H[y]`` of the
        whole (linear) correlation, H the Hilbert transform (one-sided spectrum); its real
        part is y. ``"envelope"``: ``|y + i H[y]|``, the compressed envelope.

    Returns
    -------
    numpy.ndarray
        The same shape as ``data``; float, or complex for ``output="analytic"``.
    """
    x = real_array(data, "data")
    ax = time_axis(axis, x.ndim)
    output = check_string(output, "output", _OUTPUTS)
    h = replica_samples(replica, fs)
    n, m = x.shape[ax], h.size
    nfft = sfft.next_fast_len(2 * (n + m - 1), real=True)
    shape = [1] * x.ndim
    shape[ax] = -1
    hspec = np.conj(sfft.rfft(h, nfft)).reshape(shape)
    spec = sfft.rfft(x, nfft, axis=ax) * hspec / float(np.dot(h, h))
    if output == "real":
        y = sfft.irfft(spec, nfft, axis=ax)
    else:
        # analytic signal: keep DC (and Nyquist) once, double the positive frequencies, zero
        # the negative ones (they are simply not filled in)
        g = np.full(spec.shape[ax], 2.0)
        g[0] = 1.0
        if nfft % 2 == 0:
            g[-1] = 1.0
        full_shape = list(spec.shape)
        full_shape[ax] = nfft
        full = np.zeros(full_shape, dtype=complex)
        idx = [slice(None)] * x.ndim
        idx[ax] = slice(0, spec.shape[ax])
        full[tuple(idx)] = spec * g.reshape(shape)
        y = sfft.ifft(full, axis=ax)
        if output == "envelope":
            y = np.abs(y)
    return np.take(y, np.arange(n), axis=ax)
