"""Controlled additive noise: seeded Gaussian noise, white or band-limited, at a given SNR."""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt, sosfreqz

from warpsonar.checks import describe_value
from warpsonar.errors import SceneError
from warpsonar.processing._arguments import (check_integer, check_number, check_string, real_array, sample_rate,
                                             time_axis)

__all__ = ["NoisyData", "add_noise", "gaussian_noise"]

_REFERENCES = ("mean", "peak")


@dataclass(frozen=True, eq=False)
class NoisyData:
    """What ``add_noise`` returns.

    Attributes
    ----------
    data
        Signal + ``noise``.
    noise
        The noise added.
    signal_power
        The reference, mean or peak of x².
    noise_power
        The variance asked of the noise.
    snr_db
        10 log10(signal_power / noise_power), as requested.
    """

    data: np.ndarray
    noise: np.ndarray
    signal_power: float
    noise_power: float
    snr_db: float


def _seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise SceneError(f"seed must be a non-negative integer (explicit, for reproducible "
                         f"noise), got {describe_value(seed)}")
    return int(seed)


def _band(band, fs):
    if band is None:
        return None
    b = real_array(band, "band")
    if b.shape != (2,) or not 0 < b[0] < b[1] < fs / 2:
        raise SceneError(f"band must be (f_low, f_high) in Hz with 0 < f_low < f_high < fs/2 "
                         f"= {fs / 2:g} Hz, got {np.asarray(band).tolist()}")
    return float(b[0]), float(b[1])


def gaussian_noise(shape, fs, power, seed, axis: int = -1, *, band=None,
                   order: int = 4) -> np.ndarray:
    """Zero-mean Gaussian noise of variance ``power`` and ``shape``, white or band-limited.

        w = σ · g,   g ~ N(0, 1) i.i.d. from numpy's ``Generator(PCG64(seed))``,  σ² = power;

    with ``band = (f_low, f_high)`` (Hz) g is first filtered along ``axis`` by a Butterworth
    band-pass of ``order`` (``scipy.signal.butter``, second-order sections) run forwards and
    backwards (``sosfiltfilt``: zero phase, response |H(f)|²), and the result is divided by
    the filter's white-noise power gain √(2/fs ∫₀^{fs/2} |H(f)|⁴ df), so that its expected
    variance is still ``power``. The same seed gives the same noise bit for bit (on the same
    numpy); different seeds give independent noise.

    Parameters
    ----------
    shape
        The array's dimensions.
    fs
        Sample rate (Hz).
    power
        The variance (units², e.g. Pa²).
    seed
        A non-negative integer, required (reproducible noise).
    axis
        The time axis, along which a band-limited noise is filtered.
    band
        (f_low, f_high) in Hz, 0 < f_low < f_high < fs/2; None: white noise.
    order
        Of the Butterworth band-pass.
    """
    fs = sample_rate(fs)
    power = check_number(power, "power", nonnegative=True)
    seed = _seed(seed)
    try:
        shape = tuple(int(s) for s in np.atleast_1d(shape))
    except (TypeError, ValueError):
        raise SceneError(f"shape must be a tuple of array dimensions, got {describe_value(shape)}") from None
    if not shape or min(shape) < 1:
        raise SceneError(f"shape must be a tuple of positive array dimensions, got {shape}")
    ax = time_axis(axis, len(shape))
    lo_hi = _band(band, fs)
    order = check_integer(order, "order", minimum=1)
    g = np.random.Generator(np.random.PCG64(seed)).standard_normal(shape)
    if lo_hi is not None:
        sos = butter(order, lo_hi, btype="bandpass", fs=fs, output="sos")
        if shape[ax] <= 3 * (2 * sos.shape[0] + 1):
            raise SceneError(f"shape has {shape[ax]} samples along axis {ax}, too few for the "
                             f"band-pass filter: give more than {3 * (2 * sos.shape[0] + 1)}")
        g = sosfiltfilt(sos, g, axis=ax)
        _, h = sosfreqz(sos, worN=1 << 16, fs=fs)
        g = g / np.sqrt(np.mean(np.abs(h) ** 4))
    return np.sqrt(power) * g


def add_noise(data, fs, snr_db, seed, axis: int = -1, *, reference: str = "mean", band=None,
              order: int = 4) -> NoisyData:
    """``data`` plus seeded Gaussian noise (``gaussian_noise``) at a signal-to-noise ratio of ``snr_db``.

        σ² = P_s / 10^(SNR/10),   P_s = mean(x²)   (reference = "mean", over all of data)
                                  P_s = max(x²)    (reference = "peak", the peak power).

    "mean" counts the power averaged over the whole record, so the SNR depends on how much of
    the record is silent; "peak" is the SNR at the strongest sample (the one a detector
    sees). With ``band`` the noise is band-limited to (f_low, f_high) Hz and still has
    variance σ² (its in-band SNR is then the requested one). The same ``seed`` always gives
    the same noise.

    Parameters
    ----------
    data
        The signal x, time along ``axis``.
    fs
        Sample rate (Hz).
    snr_db
        The SNR (dB).
    seed, axis, band, order
        As for ``gaussian_noise``.
    reference
        "mean" or "peak".

    Returns
    -------
    NoisyData
        The noisy data, the noise and the powers.
    """
    x = real_array(data, "data")
    snr = check_number(snr_db, "snr_db", "dB")
    reference = check_string(reference, "reference", _REFERENCES)
    ps = float(np.mean(x ** 2) if reference == "mean" else np.max(x ** 2))
    if ps == 0.0:
        raise SceneError("data is all zeros, so an SNR relative to its power is undefined; "
                         "use gaussian_noise with an absolute power instead")
    pn = ps / 10.0 ** (snr / 10.0)
    w = gaussian_noise(x.shape, fs, pn, seed, axis, band=band, order=order)
    return NoisyData(data=x + w, noise=w, signal_power=ps, noise_power=pn, snr_db=snr)
