"""Time-varying gain (TVG): undo geometric spreading and absorption along the echo's path."""

from __future__ import annotations

import numpy as np

from warpsonar.processing._arguments import (check_integer, check_number, check_string, real_array, sample_rate,
                                             time_axis)

__all__ = ["time_varying_gain", "tvg_gain"]

_PATHS = ("two-way", "one-way")


def tvg_gain(count, fs, c, *, exponent: float = 0.5, absorption: float = 0.0,
             path: str = "two-way", t_start: float = 0.0, r_ref: float = 1.0,
             r_min: float | None = None) -> np.ndarray:
    """The amplitude gain g(t_k) of ``time_varying_gain`` at the sample times t_k.

    t_k = t_start + k / fs, k = 0 … count−1 (transmission at t = 0):

        r(t) = c t / 2   (path = "two-way": a monostatic echo from range r)
        r(t) = c t       (path = "one-way": the direct path from the source)

        G(t) = 20 n log10(max(r, r_min) / r_ref) + α L(t)   [dB],   g = 10^(G/20),

    with n = ``exponent`` the spreading exponent of the amplitude (amplitude ∝ r^−n),
    α = ``absorption`` in dB/m and L the length of the path travelled: L = 2r two-way, L = r
    one-way. The usual choices (Urick 1983, ch. 5):

    * a 2-D simulation is a **line source** in 3-D: the amplitude spreads as r^−½, a loss of
      **10 log10 r** one way (n = ½, the default, restores a 1/√r decay), 20 log10 r two way
      (n = 1);
    * a 3-D point source spreads spherically, 20 log10 r one way (n = 1), and the echo of a
      point target 40 log10 r two way (n = 2) — the classic "40 log r" TVG; "20 log r" (n = 1
      two-way) is the TVG for volume or seabed (area) backscatter.

    Parameters
    ----------
    count
        Number of samples.
    fs
        Sample rate (Hz).
    c
        Sound speed (m/s).
    exponent
        n.
    absorption
        α (dB/m).
    path
        "two-way" or "one-way".
    t_start
        Time of the first sample (s).
    r_ref
        The range of unit gain from spreading (m).
    r_min
        Keeps the gain finite at t → 0 (m; default: one range sample, c / (2 fs) two-way,
        c / fs one-way).
    """
    count = check_integer(count, "count", minimum=1)
    fs = sample_rate(fs)
    c = check_number(c, "c", "m/s", positive=True)
    n = check_number(exponent, "exponent")
    alpha = check_number(absorption, "absorption", "dB/m", nonnegative=True)
    path = check_string(path, "path", _PATHS)
    t_start = check_number(t_start, "t_start", "s")
    r_ref = check_number(r_ref, "r_ref", "m", positive=True)
    half = 0.5 if path == "two-way" else 1.0
    r_min = half * c / fs if r_min is None else check_number(r_min, "r_min", "m", positive=True)
    t = t_start + np.arange(count) / fs
    r = np.maximum(half * c * t, r_min)
    length = r / half       # the path travelled, 2r two-way, r one-way
    gain_db = 20.0 * n * np.log10(r / r_ref) + alpha * length
    return 10.0 ** (gain_db / 20.0)


def time_varying_gain(data, fs, c, axis: int = -1, *, exponent: float = 0.5,
                      absorption: float = 0.0, path: str = "two-way", t_start: float = 0.0,
                      r_ref: float = 1.0, r_min: float | None = None) -> np.ndarray:
    """``data`` multiplied along ``axis`` by the time-varying gain g(t) of ``tvg_gain``.

        y(t) = x(t) · (r / r_ref)^n · 10^(α L / 20),   r = c t / 2 (two-way) or c t (one-way),

    which turns an echo amplitude that decays as r^−n · 10^(−α L/20) into a constant. The
    default (n = ½, two-way range, no absorption) restores the 1/√r decay of a 2-D (line-
    source) field; see ``tvg_gain`` for the other conventions. Sample k of the trace is at
    time ``t_start + k / fs`` after the transmission.

    Parameters
    ----------
    data
        Traces, time along ``axis``.
    fs
        Sample rate (Hz).
    c
        Sound speed (m/s).
    axis
        The time axis of ``data``.
    exponent, absorption, path, t_start, r_ref, r_min
        As for ``tvg_gain`` (α in dB/m).
    """
    x = real_array(data, "data")
    ax = time_axis(axis, x.ndim)
    g = tvg_gain(x.shape[ax], fs, c, exponent=exponent, absorption=absorption, path=path,
                 t_start=t_start, r_ref=r_ref, r_min=r_min)
    shape = [1] * x.ndim
    shape[ax] = -1
    return x * g.reshape(shape)
