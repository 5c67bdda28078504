"""The field at one frequency from time traces: complex pressure and transmission loss.

A time-domain run gives traces p(tₙ); a frequency-domain model (a normal-mode sum, a parabolic
equation) gives the complex pressure P at a frequency f. Two ways lead from one to the other:

* ``transfer_function`` — from a pulse: P(f) / S(f), the trace's spectrum over the source
  signal's, both by a discrete Fourier sum at f itself. It is the pressure per unit source
  spectrum, for as many frequencies as the pulse carries, once the traces have decayed.
* ``steady_state`` — from a continuous wave: the complex amplitude of the sinusoid at f that
  fits the last whole periods of each trace (least squares, the DFT over those periods).

Convention: time dependence e^{−iωt}, ω = 2πf, as in ``warpsonar.studies.exact.green_2d_freq``,
the normal-mode sums there and the underwater-acoustics literature: P is the complex number with
p(t) = Re{P e^{−iωt}}, so P(ω) = ∫ p(t) e^{+iωt} dt. (numpy's FFT uses the opposite sign:
its P is the complex conjugate of this one.)

``transmission_loss`` turns |P| into dB against a reference pressure; ``line_source_reference``
is the project's reference, the free field of the same 2-D (line) source 1 m from it, the
distance at which a source ``level`` is defined (``docs/physics.md``).
"""

from __future__ import annotations

import numpy as np
from scipy.special import hankel1

from warpsonar.errors import SceneError
from warpsonar.processing._arguments import check_number, real_array, sample_rate, time_axis

__all__ = ["line_source_reference", "steady_state", "transfer_function", "transmission_loss"]

#: Frequencies where the source spectrum is below this fraction of its peak are refused by
#: ``transfer_function``: the quotient there is round-off over round-off.
SPECTRUM_FLOOR = 1e-6


def _frequencies(frequency, fs: float) -> tuple[np.ndarray, bool]:
    """``frequency`` as a 1-D float array in (0, fs/2), and whether it was a scalar."""
    scalar = np.ndim(frequency) == 0
    f = real_array(np.atleast_1d(frequency), "frequency")
    if f.ndim != 1:
        raise SceneError(f"frequency must be a number or a 1-D array of numbers in Hz, got shape "
                         f"{np.shape(frequency)}")
    if np.any(f <= 0) or np.any(f >= fs / 2):
        bad = f[(f <= 0) | (f >= fs / 2)][0]
        raise SceneError(f"frequency = {bad:g} Hz must lie between 0 and the Nyquist frequency "
                         f"fs/2 = {fs / 2:g} Hz")
    return f, scalar


def _fourier(x: np.ndarray, f: np.ndarray, fs: float, t_start: float) -> np.ndarray:
    """Σₙ x[..., n] e^{iω tₙ} / fs, tₙ = t_start + n / fs, for every f: shape (..., len(f))."""
    t = t_start + np.arange(x.shape[-1]) / fs
    return x @ np.exp(2j * np.pi * t[:, None] * f[None, :]) / fs


def transfer_function(data, source, fs, frequency, axis: int = -1) -> np.ndarray:
    """The complex pressure per unit source spectrum, P(f) / S(f), from traces of a pulse.

        P(f) = Σₙ p(tₙ) e^{iωtₙ} Δt,   S(f) = Σₙ s(tₙ) e^{iωtₙ} Δt,   H(f) = P(f) / S(f),

    Δt = 1/``fs``, ω = 2πf (the e^{−iωt} convention of this module). The sums run over the
    whole record, so H is the response to the source only if each trace has died away by
    its end (a record that stops while energy still arrives leaks into H). For the FDTD
    scheme, which adds Δt² s(tₙ)/h² at step n, traces and signal share the clock tₙ = n Δt
    (``SimulationResult.time``): no half-step shift is needed. For a 2-D free field
    H(f) is the Green's function (i/(4c²)) H₀⁽¹⁾(kr) of ``warpsonar.studies.exact.green_2d_freq``.

    Parameters
    ----------
    data : array_like
        Received traces, real, time along ``axis`` (``SimulationResult.receiver_pressure``).
    source : array_like
        The source signal s(tₙ) on the same clock, 1-D, as long as the traces
        (``SimulationResult.source_signal[k]``).
    fs : float
        Sample rate (Hz), 1 / Δt.
    frequency : float or array_like
        f (Hz), one or a 1-D array, each where the source has energy (``|S(f)|`` at least
        ``SPECTRUM_FLOOR`` times its peak).
    axis : int
        The time axis of ``data``.

    Returns
    -------
    ndarray, complex
        H: ``data``'s shape with ``axis`` replaced by the frequencies (removed for a scalar
        ``frequency``).
    """
    fs = sample_rate(fs)
    x = real_array(data)
    ax = time_axis(axis, x.ndim)
    s = real_array(source, "source")
    if s.ndim != 1 or s.size != x.shape[ax]:
        raise SceneError(f"source must be 1-D with one sample per time sample of data "
                         f"({x.shape[ax]}), got shape {s.shape}")
    if not np.any(s != 0):
        raise SceneError("source must not be all zeros: the transfer function divides by its "
                         "spectrum")
    f, scalar = _frequencies(frequency, fs)
    S = _fourier(s, f, fs, 0.0)
    peak = np.abs(np.fft.rfft(s)).max() / fs
    weak = np.abs(S) < SPECTRUM_FLOOR * peak
    if np.any(weak):
        raise SceneError(f"frequency = {f[weak][0]:g} Hz is outside the source signal's band: "
                         f"its spectrum there is below {SPECTRUM_FLOOR:g} of its peak; choose a "
                         f"frequency the source carries")
    H = _fourier(np.moveaxis(x, ax, -1), f, fs, 0.0) / S
    H = np.moveaxis(H, -1, ax)
    return np.take(H, 0, axis=ax) if scalar else H


def steady_state(data, fs, frequency, axis: int = -1, *, periods: float = 4.0,
                 t_start: float = 0.0, offset: bool = True) -> np.ndarray:
    """The complex amplitude P of the steady sinusoid at f in the last whole periods of traces.

    Over the last m = round(``periods`` · fs / f) samples of each trace, tₙ = t_start + n/fs,
    the least-squares fit

        p(tₙ) ≈ a cos ωtₙ + b sin ωtₙ [+ d],      P = a + i b,

    so that p(t) ≈ Re{P e^{−iωt}}: |P| is the amplitude and arg P the phase (P = A e^{iφ} for
    p = A cos(ωt − φ)). When the window holds exactly whole periods this is the DFT
    P = (2/m) Σ p(tₙ) e^{iωtₙ} over it; the fit removes the leakage of the fraction of a period
    left over otherwise, so a pure sinusoid is recovered to round-off whatever fs and f. The
    constant d (``offset``, default on) takes out a slowly varying mean: a 2-D field's
    late-time tail from a signal whose integral is not zero.

    Parameters
    ----------
    data : array_like
        Traces, real, time along ``axis`` (a CW run's ``receiver_pressure``, or its
        ``source_signal`` for the source's own amplitude).
    fs : float
        Sample rate (Hz).
    frequency : float
        f (Hz), below the Nyquist frequency fs/2.
    axis : int
        The time axis of ``data``.
    periods : float
        Length of the window at the end of the record, in periods of f (at least 1; rounded
        to whole samples).
    t_start : float
        Time of the first sample (s); ``SimulationResult.time`` starts at 0.
    offset : bool
        Fit a constant d as well.

    Returns
    -------
    ndarray, complex
        P: ``data``'s shape without ``axis``.
    """
    fs = sample_rate(fs)
    x = real_array(data)
    ax = time_axis(axis, x.ndim)
    f = check_number(frequency, "frequency", "Hz", positive=True)
    if f >= fs / 2:
        raise SceneError(f"frequency = {f:g} Hz must lie below the Nyquist frequency fs/2 = "
                         f"{fs / 2:g} Hz")
    periods = check_number(periods, "periods", "periods of the frequency", positive=True)
    if periods < 1:
        raise SceneError(f"periods = {periods:g} must be at least 1 (the window must hold a "
                         f"whole period)")
    t_start = check_number(t_start, "t_start", "s")
    n = x.shape[ax]
    m = int(round(periods * fs / f))
    if m > n:
        raise SceneError(f"periods = {periods:g} needs {m} samples at fs = {fs:g} Hz, but data "
                         f"holds {n} along axis {ax}: use fewer periods or a longer record")
    t = t_start + np.arange(n - m, n) / fs
    w = 2 * np.pi * f * t
    columns = [np.cos(w), np.sin(w)] + ([np.ones(m)] if offset else [])
    basis = np.stack(columns, axis=1)
    window = np.moveaxis(x, ax, -1)[..., n - m:]
    coefficients, *_ = np.linalg.lstsq(basis, window.reshape(-1, m).T, rcond=None)
    P = coefficients[0] + 1j * coefficients[1]
    return P.reshape(window.shape[:-1])


def line_source_reference(frequency, sound_speed, *, distance: float = 1.0) -> np.ndarray:
    """|G(r)| of the 2-D free field at ``distance``: the reference of ``transmission_loss``.

        |G(r)| = |H₀⁽¹⁾(k r)| / (4 c²),   k = 2πf / c,

    the magnitude of the pressure per unit source spectrum of a 2-D point (3-D line) source in
    unbounded water of sound speed c (``warpsonar.studies.exact.green_2d_freq``), 1 m away by
    default: the same exact |H₀| as a source's ``level``. Multiply by |S| for a CW of
    amplitude |S| (``steady_state`` of the source signal gives S).

    Parameters
    ----------
    frequency : float or array_like
        f (Hz).
    sound_speed : float
        c (m/s) of the water at the source.
    distance : float
        r (m).
    """
    f = real_array(np.atleast_1d(frequency), "frequency")
    if np.any(f <= 0):
        raise SceneError(f"frequency must be positive (Hz), got {f[f <= 0][0]:g}")
    c = check_number(sound_speed, "sound_speed", "m/s", positive=True)
    r = check_number(distance, "distance", "m", positive=True)
    g = np.abs(hankel1(0, 2 * np.pi * f * r / c)) / (4 * c * c)
    return g[0] if np.ndim(frequency) == 0 else g.reshape(np.shape(frequency))


def transmission_loss(pressure, reference) -> np.ndarray:
    """TL = −20 log₁₀(|P| / |P_ref|) in dB (positive: weaker than the reference).

    Parameters
    ----------
    pressure : array_like
        P, complex or real (a ``transfer_function`` or a ``steady_state``).
    reference : float or array_like
        P_ref, broadcast against ``pressure``: for a transfer function of a 2-D run the free
        field 1 m from the source, ``line_source_reference(f, c)``; for a steady state that
        times the source's amplitude |S|.
    """
    try:
        p = np.abs(np.asarray(pressure, dtype=complex))
        ref = np.abs(np.asarray(reference, dtype=complex))
    except (TypeError, ValueError):
        raise SceneError("pressure and reference must be arrays of (complex) numbers") from None
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(ref))):
        raise SceneError("pressure and reference must be finite (they hold NaN or inf)")
    if np.any(ref == 0):
        raise SceneError("reference must not be zero: TL is a ratio to it")
    with np.errstate(divide="ignore"):
        return -20.0 * np.log10(p / ref)
