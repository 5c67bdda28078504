"""Source signals s(t): tone burst (logistic envelope), Ricker, CW, chirp, user samples.

Every signal is a frozen dataclass that validates its fields on construction and is callable,
``s(t) -> ndarray`` (float64, t in seconds). A point source with signal s(t) drives the PDE
``p_tt - c² ∇²p = s(t) δ(x - x_s)`` (docs/physics), so s is in Pa·m²/s² in 2-D; the
``amplitude`` of each signal scales it.

Each signal also knows

* ``support`` – ``(t_start, t_end)`` in s, outside which ``|s| < 1e-12 · max|s|``
  (``t_end`` is ``math.inf`` for an endless CW);
* ``max_frequency()`` – the highest frequency it carries, in Hz, defined as the **upper −6 dB
  edge of its amplitude spectrum** (see ``Signal.max_frequency``). The grid's
  points-per-wavelength ``ppw`` refers to the wavelength at this frequency and the slowest
  sound speed;
* ``centre_frequency()`` – the frequency (Hz) at which a source level is defined
  (``LevelScaled``): the ``frequency`` of a tone burst, CW or Ricker, the middle of a chirp's
  sweep, the spectrum's peak for samples;
* ``describe()`` – a one-line summary.

``signal_from_table`` builds a signal from a scene file's inline table, e.g.
``{ type = "tone-burst", frequency = 75e3, cycles = 8 }``; bad input raises
``SceneError`` naming the full key (``source[0].signal.frequency``).

This module imports numpy and scipy only (no Warp).
"""

from __future__ import annotations

import csv
import dataclasses
import logging
import math
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from warpsonar.checks import check_number, check_optional_number, describe_value, key_context, key_name
from warpsonar.checks import set_field as _set
from warpsonar.errors import SceneError, suggest

log = logging.getLogger(__name__)

__all__ = [
    "Signal", "ToneBurst", "Ricker", "CW", "Chirp", "Samples", "Scaled", "LevelScaled",
    "REFERENCE_PRESSURE", "REFERENCE_DISTANCE", "free_field_rms", "SIGNAL_TYPES", "signal_from_table",
]

# --------------------------------------------------------------------------- base class

_REL_FLOOR = 1e-12          # |s| below this fraction of max|s| counts as zero (support)
_OVERSAMPLE = 40            # spectrum grid: sample rate >= 40 x the nominal top frequency
_ZERO_PAD = 8               # FFT zero padding factor (at least)
_CW_PERIODS = 64            # an endless CW is analysed over 64 periods


def _logistic(x):
    """Logistic 1/(1+exp(-x)), overflow-safe."""
    return 0.5 * (1 + np.tanh(0.5 * x))


class Signal:
    """Base class of source signals: callable ``s(t)``, ``support``, ``max_frequency()``."""

    def __call__(self, t) -> np.ndarray:
        return np.asarray(self._evaluate(np.asarray(t, dtype=np.float64)), dtype=np.float64)

    def _evaluate(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def support(self) -> tuple[float, float]:  # pragma: no cover - abstract
        """``(t_start, t_end)`` in s outside which ``|s| < 1e-12 max|s|``."""
        raise NotImplementedError

    def _nominal_top(self) -> float:  # pragma: no cover - abstract
        """A frequency (Hz) near the top of the spectrum, used to choose the analysis grid."""
        raise NotImplementedError

    def _analysis_window(self) -> tuple[float, float]:
        """Time interval over which the spectrum is taken (the support, finite)."""
        return self.support

    def max_frequency(self) -> float:
        """Highest frequency carried, in Hz: the upper −6 dB edge of the amplitude spectrum.

        s is evaluated on a uniform grid over its support (over 64 periods for an endless CW)
        at a sample rate of at least 40 times the signal's nominal top frequency, the samples
        are Fourier transformed with at least 8× zero padding, and the result is the highest
        frequency at which ``|S(f)| >= 0.5 · max|S|`` (interpolated linearly between the two
        FFT bins that straddle the 0.5 level). About 1.07 f for an 8-cycle tone burst,
        1.64 f for a Ricker, f_stop for a chirp (a little below with a taper). The grid's
        points per wavelength (``[grid] ppw``) are counted at this frequency.
        """
        cached = self.__dict__.get("_max_frequency_cache")
        if cached is None:
            cached = self._spectral_edge()
            object.__setattr__(self, "_max_frequency_cache", cached)   # fields are unchanged
        return cached

    def peak_frequency(self) -> float:
        """The frequency (Hz) of the amplitude spectrum's maximum, on the same analysis grid as
        ``max_frequency`` (the centre of a tone burst's band, the peak of a Ricker's)."""
        cached = self.__dict__.get("_peak_frequency_cache")
        if cached is None:
            cached = self._spectrum_point(edge=False)
            object.__setattr__(self, "_peak_frequency_cache", cached)
        return cached

    def centre_frequency(self) -> float:
        """The frequency (Hz) at which a source level is defined (``LevelScaled``): here the
        amplitude spectrum's peak (``peak_frequency``); a tone burst, CW or Ricker gives its
        ``frequency``, a chirp the middle of its sweep."""
        return self.peak_frequency()

    def peak_value(self) -> float:
        """max |s(t)| over the signal's support (over 64 periods for an endless CW): sampled at
        40 or more points per period of its top frequency, then refined around the largest
        sample on a 400 times finer grid."""
        t0, t1 = self._analysis_window()
        fs = _OVERSAMPLE * self._nominal_top()
        n = max(int(math.ceil((t1 - t0) * fs)) + 1, 64)
        t = t0 + np.arange(n) / fs
        a = np.abs(self(t))
        k = int(np.argmax(a))
        fine = np.clip(t[k] + np.linspace(-1.0, 1.0, 801) / fs, t0, t1)
        return float(max(a[k], np.abs(self(fine)).max()))

    def _spectral_edge(self) -> float:
        return self._spectrum_point(edge=True)

    def _spectrum_point(self, edge: bool) -> float:
        t0, t1 = self._analysis_window()
        fs = _OVERSAMPLE * self._nominal_top()
        n = max(int(math.ceil((t1 - t0) * fs)) + 1, 64)
        t = t0 + np.arange(n) / fs
        shape = self
        if getattr(self, "amplitude", 1.0) == 0:     # a silent source still has a band
            shape = dataclasses.replace(self, amplitude=1.0)
        s = shape(t)
        nfft = 1 << int(math.ceil(math.log2(_ZERO_PAD * n)))
        spec = np.abs(np.fft.rfft(s, nfft))
        peak = spec.max()
        if not peak > 0:
            return 0.0
        if not edge:
            return float(np.argmax(spec) * fs / nfft)
        level = 0.5 * peak
        i = int(np.nonzero(spec >= level)[0][-1])
        frac = 0.0
        if i + 1 < spec.size:      # linear interpolation to the crossing between two bins
            frac = (spec[i] - level) / (spec[i] - spec[i + 1])
        return float((i + frac) * fs / nfft)

    def describe(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError


def _fmt_time(t: float) -> str:
    return f"{t:.4g} s"


# --------------------------------------------------------------------------- tone burst

@dataclass(frozen=True)
class ToneBurst(Signal):
    """Sinusoid with a logistic envelope (the seed paper's pulse).

        s(t) = A sin(2π f (t − t_on) + φ) · L((t − t_on)/rise) · L((t_off − t)/rise) · [t ≥ 0],

    L(x) = 1/(1 + e^{−x}) = ½(1 + tanh(x/2)), t_on = ``delay``, t_off = t_on + cycles/f.
    ``tests/unit/test_signals.py`` checks it against the exact solutions' reference pulse.

    Attributes
    ----------
    frequency
        f (Hz).
    cycles
        Cycles between t_on and t_off.
    rise
        The logistic width (s), default 0.25/f.
    phase
        φ (radians).
    delay
        t_on (s), default 20·rise, so that s(0) ≈ 2e-9.
    amplitude
        A.
    """

    frequency: float
    cycles: float = 8
    rise: float | None = None
    phase: float = 0.0
    delay: float | None = None
    amplitude: float = 1.0

    def __post_init__(self):
        _set(self, "frequency", check_number(self.frequency, key_name(self, "frequency"), "Hz",
                                             positive=True))
        _set(self, "cycles", check_number(self.cycles, key_name(self, "cycles"), "cycles",
                                          positive=True))
        _set(self, "rise", check_optional_number(self.rise, key_name(self, "rise"), "s",
                                                 positive=True))
        _set(self, "phase", check_number(self.phase, key_name(self, "phase"), "rad"))
        _set(self, "delay", check_optional_number(self.delay, key_name(self, "delay"), "s",
                                                  nonnegative=True))
        _set(self, "amplitude", check_number(self.amplitude, key_name(self, "amplitude")))

    @property
    def rise_time(self) -> float:
        """The logistic width actually used (s)."""
        return 0.25 / self.frequency if self.rise is None else self.rise

    @property
    def t_on(self) -> float:
        """Centre of the rising edge (s)."""
        return 20 * self.rise_time if self.delay is None else self.delay

    @property
    def t_off(self) -> float:
        """Centre of the falling edge (s)."""
        return self.t_on + self.cycles / self.frequency

    def _evaluate(self, t):
        rise, t_on, t_off = self.rise_time, self.t_on, self.t_off
        env = _logistic((t - t_on) / rise) * _logistic((t_off - t) / rise)
        return self.amplitude * (np.sin(2 * np.pi * self.frequency * (t - t_on) + self.phase)
                                 * env * (t >= 0))

    @property
    def support(self) -> tuple[float, float]:
        r = self.rise_time
        return (max(0.0, self.t_on - 40 * r), self.t_off + 40 * r)   # envelope < 4e-18 beyond

    def centre_frequency(self) -> float:
        return self.frequency

    def _nominal_top(self) -> float:
        return self.frequency + 1.0 / min(self.cycles / self.frequency, 4 * self.rise_time)

    def describe(self) -> str:
        return (f"tone burst {self.frequency:g} Hz, {self.cycles:g} cycles, logistic rise "
                f"{_fmt_time(self.rise_time)}, onset at {_fmt_time(self.t_on)}, phase "
                f"{self.phase:g} rad, amplitude {self.amplitude:g}")


# --------------------------------------------------------------------------- Ricker

@dataclass(frozen=True)
class Ricker(Signal):
    """Ricker wavelet ``A (1 − 2a) e^{−a}``, ``a = (π f (t − t0))²``, peak frequency f (Hz).

    Attributes
    ----------
    frequency
        The peak frequency f (Hz).
    delay
        t0 (s), default 2/f: s(0) ≈ 5e-16, whereas 1.5/f starts with a jump of 1e-8.
    amplitude
        A.
    """

    frequency: float
    delay: float | None = None
    amplitude: float = 1.0

    def __post_init__(self):
        _set(self, "frequency", check_number(self.frequency, key_name(self, "frequency"), "Hz",
                                             positive=True))
        _set(self, "delay", check_optional_number(self.delay, key_name(self, "delay"), "s",
                                                  nonnegative=True))
        _set(self, "amplitude", check_number(self.amplitude, key_name(self, "amplitude")))

    @property
    def t0(self) -> float:
        """Time of the peak (s)."""
        return 2.0 / self.frequency if self.delay is None else self.delay

    def _evaluate(self, t):
        a = (np.pi * self.frequency * (t - self.t0)) ** 2
        return self.amplitude * ((1 - 2 * a) * np.exp(-a))

    @property
    def support(self) -> tuple[float, float]:
        half = 2.3 / self.frequency                     # |s| < 1e-21 beyond
        return (self.t0 - half, self.t0 + half)

    def centre_frequency(self) -> float:
        return self.frequency

    def _nominal_top(self) -> float:
        return 3.0 * self.frequency

    def describe(self) -> str:
        return (f"Ricker wavelet {self.frequency:g} Hz peak frequency, peak at "
                f"{_fmt_time(self.t0)}, amplitude {self.amplitude:g}")


# --------------------------------------------------------------------------- CW

def _raised_cosine(x):
    """0 for x <= 0, ½(1 − cos πx) on (0, 1), 1 for x >= 1."""
    x = np.clip(x, 0.0, 1.0)
    return 0.5 * (1 - np.cos(np.pi * x))


@dataclass(frozen=True)
class CW(Signal):
    """Continuous wave ``A sin(2π f τ + φ) w(τ)``, τ = t − delay, zero before the delay.

    w rises as a raised cosine over ``ramp`` cycles; with a ``length`` the wave stops at
    τ = length after a raised-cosine fall of ``ramp`` cycles, without one it lasts until the
    end of the run.

    Attributes
    ----------
    frequency
        f (Hz).
    ramp
        Cycles of the raised-cosine rise (and fall); 0 switches on abruptly.
    length
        τ at which the wave stops (s), at least two ramps; None: endless.
    phase
        φ (radians).
    delay
        s.
    amplitude
        A.
    """

    frequency: float
    ramp: float = 2.0
    length: float | None = None
    phase: float = 0.0
    delay: float = 0.0
    amplitude: float = 1.0

    def __post_init__(self):
        f = check_number(self.frequency, key_name(self, "frequency"), "Hz", positive=True)
        _set(self, "frequency", f)
        ramp = check_number(self.ramp, key_name(self, "ramp"), "cycles", nonnegative=True)
        _set(self, "ramp", ramp)
        length = check_optional_number(self.length, key_name(self, "length"), "s", positive=True)
        if length is not None and length < 2 * ramp / f:
            raise SceneError(
                f"{key_name(self, 'length')} = {length:g} s is shorter than its rise and fall of "
                f"{ramp:g} cycles each ({2 * ramp / f:g} s in all): lengthen it or reduce "
                f"{key_name(self, 'ramp')}")
        _set(self, "length", length)
        _set(self, "phase", check_number(self.phase, key_name(self, "phase"), "rad"))
        _set(self, "delay", check_number(self.delay, key_name(self, "delay"), "s",
                                         nonnegative=True))
        _set(self, "amplitude", check_number(self.amplitude, key_name(self, "amplitude")))

    def _evaluate(self, t):
        tau = t - self.delay
        tr = self.ramp / self.frequency
        if tr > 0:
            w = _raised_cosine(tau / tr)
        else:
            w = (tau >= 0).astype(np.float64)
        if self.length is not None:
            if tr > 0:
                w = w * _raised_cosine((self.length - tau) / tr)
            else:
                w = w * (tau <= self.length)
        return self.amplitude * np.sin(2 * np.pi * self.frequency * tau + self.phase) * w

    @property
    def support(self) -> tuple[float, float]:
        end = math.inf if self.length is None else self.delay + self.length
        return (self.delay, end)

    def _analysis_window(self) -> tuple[float, float]:
        if self.length is None:
            return (self.delay, self.delay + (_CW_PERIODS + self.ramp) / self.frequency)
        return self.support

    def centre_frequency(self) -> float:
        return self.frequency

    def _nominal_top(self) -> float:
        return self.frequency

    def describe(self) -> str:
        dur = "until the end of the run" if self.length is None else f"for {_fmt_time(self.length)}"
        return (f"CW {self.frequency:g} Hz from {_fmt_time(self.delay)} {dur}, {self.ramp:g}-cycle "
                f"raised-cosine ramps, phase {self.phase:g} rad, amplitude {self.amplitude:g}")


# --------------------------------------------------------------------------- chirp

def _tukey(x, taper):
    """Continuous Tukey window on x in [0, 1] (zero outside), cosine fraction ``taper``."""
    inside = (x >= 0) & (x <= 1)
    if taper <= 0:
        return inside.astype(np.float64)
    half = taper / 2
    w = np.ones_like(x)
    lo = x < half
    hi = x > 1 - half
    w[lo] = 0.5 * (1 - np.cos(np.pi * x[lo] / half))
    w[hi] = 0.5 * (1 - np.cos(np.pi * (1 - x[hi]) / half))
    return np.where(inside, w, 0.0)


@dataclass(frozen=True)
class Chirp(Signal):
    """Linear FM pulse ``A sin(2π(f_start τ + ½ (f_stop − f_start)/length · τ²)) · W(τ/length)``.

    τ = t − delay; W is a Tukey window. f_stop < f_start gives a down-chirp.

    Attributes
    ----------
    f_start
        The frequency at τ = 0 (Hz).
    f_stop
        The frequency at τ = length (Hz).
    length
        s.
    taper
        W's cosine-tapered fraction, in [0, 1] (0 = rectangular, 1 = Hann).
    delay
        s.
    amplitude
        A.
    """

    f_start: float
    f_stop: float
    length: float
    taper: float = 0.1
    delay: float = 0.0
    amplitude: float = 1.0

    def __post_init__(self):
        _set(self, "f_start", check_number(self.f_start, key_name(self, "f_start"), "Hz",
                                           positive=True))
        _set(self, "f_stop", check_number(self.f_stop, key_name(self, "f_stop"), "Hz",
                                          positive=True))
        _set(self, "length", check_number(self.length, key_name(self, "length"), "s",
                                          positive=True))
        taper = check_number(self.taper, key_name(self, "taper"))
        if not 0 <= taper <= 1:
            raise SceneError(f"{key_name(self, 'taper')} = {taper:g} must lie in [0, 1] "
                             f"(the tapered fraction of the Tukey window)")
        _set(self, "taper", taper)
        _set(self, "delay", check_number(self.delay, key_name(self, "delay"), "s",
                                         nonnegative=True))
        _set(self, "amplitude", check_number(self.amplitude, key_name(self, "amplitude")))

    def _evaluate(self, t):
        tau = np.asarray(t - self.delay, dtype=np.float64)
        k = (self.f_stop - self.f_start) / self.length
        phase = 2 * np.pi * (self.f_start * tau + 0.5 * k * tau * tau)
        return self.amplitude * np.sin(phase) * _tukey(np.atleast_1d(tau / self.length),
                                                       self.taper).reshape(tau.shape)

    @property
    def support(self) -> tuple[float, float]:
        return (self.delay, self.delay + self.length)

    def centre_frequency(self) -> float:
        return 0.5 * (self.f_start + self.f_stop)

    def _nominal_top(self) -> float:
        return max(self.f_start, self.f_stop) + 1.0 / self.length

    def describe(self) -> str:
        return (f"linear chirp {self.f_start:g} Hz to {self.f_stop:g} Hz over "
                f"{_fmt_time(self.length)} from {_fmt_time(self.delay)}, Tukey taper "
                f"{self.taper:g}, amplitude {self.amplitude:g}")


# --------------------------------------------------------------------------- samples

@dataclass(frozen=True, eq=False)
class Samples(Signal):
    """A user-defined signal from uniform samples ``values[k]`` at ``t = delay + k/sample_rate``.

    Evaluated by cubic-spline interpolation (scipy ``CubicSpline``, not-a-knot ends) scaled by
    ``amplitude``, and zero before the first and after the last sample. Load files with
    ``Samples.from_file``. Two ``Samples`` are equal when their values and other fields are.

    Attributes
    ----------
    values
        A 1-D array of at least 2 finite samples.
    sample_rate
        Hz.
    delay
        Time of the first sample (s).
    amplitude
        The scale of the interpolated samples.
    source
        Where the samples came from (a file name), for provenance.
    """

    values: np.ndarray
    sample_rate: float
    delay: float = 0.0
    amplitude: float = 1.0
    source: str = ""
    _spline: Any = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        key = key_name(self, "values")
        try:
            v = np.array(self.values, dtype=np.float64)
        except (TypeError, ValueError):
            raise SceneError(f"{key} must be a 1-D array of numbers, got "
                             f"{describe_value(self.values)}") from None
        if v.ndim != 1 or v.size < 2:
            raise SceneError(f"{key} must be a 1-D array of at least 2 samples, got shape {v.shape}")
        if not np.all(np.isfinite(v)):
            k = int(np.nonzero(~np.isfinite(v))[0][0])
            raise SceneError(f"{key} must hold finite numbers, but sample {k} is {v[k]}")
        v.setflags(write=False)
        _set(self, "values", v)
        _set(self, "sample_rate", check_number(self.sample_rate, key_name(self, "sample_rate"),
                                               "Hz", positive=True))
        _set(self, "delay", check_number(self.delay, key_name(self, "delay"), "s",
                                         nonnegative=True))
        _set(self, "amplitude", check_number(self.amplitude, key_name(self, "amplitude")))
        if not isinstance(self.source, str):
            raise SceneError(f"{key_name(self, 'source')} must be a string, got "
                             f"{describe_value(self.source)}")
        from scipy.interpolate import CubicSpline
        _set(self, "_spline", CubicSpline(np.arange(v.size) / self.sample_rate, v))

    def _key(self) -> tuple:
        return (self.sample_rate, self.delay, self.amplitude, self.source)

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return self._key() == other._key() and bool(np.array_equal(self.values, other.values))

    def __hash__(self):
        return hash((self._key(), (self.values + 0.0).tobytes()))      # + 0.0: -0.0 hashes as 0.0

    @property
    def duration(self) -> float:
        """Time from the first to the last sample (s)."""
        return (self.values.size - 1) / self.sample_rate

    def _evaluate(self, t):
        tau = t - self.delay
        inside = (tau >= 0) & (tau <= self.duration)
        out = np.zeros(np.shape(tau))
        out[inside] = self._spline(tau[inside])
        return self.amplitude * out

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        return self._evaluate(np.atleast_1d(t)).reshape(t.shape)

    @property
    def support(self) -> tuple[float, float]:
        return (self.delay, self.delay + self.duration)

    def _nominal_top(self) -> float:
        return 0.5 * self.sample_rate

    def describe(self) -> str:
        src = f" from {self.source}" if self.source else ""
        return (f"{self.values.size} samples at {self.sample_rate:g} Hz{src} "
                f"({_fmt_time(self.duration)}) from {_fmt_time(self.delay)}, cubic spline, "
                f"amplitude {self.amplitude:g}")

    @classmethod
    def from_file(cls, path: str | pathlib.Path, sample_rate: float | None = None,
                  delay: float = 0.0, amplitude: float = 1.0) -> "Samples":
        """Load samples from a ``.npy`` or ``.csv`` file.

        Parameters
        ----------
        path
            A ``.npy`` file (a 1-D array) or a ``.csv`` file (one column of values, or two
            columns ``time, value`` in s; a header line is skipped).
        sample_rate
            Hz; may be omitted with a time column: it is then derived from the (uniform) time
            step.
        delay
            s; with a time column, the first time is added to it.
        amplitude
            As for ``Samples``.

        Raises
        ------
        SceneError
            For a missing or unreadable file, a non-uniform time column, or a
            ``sample_rate`` that disagrees with it.
        """
        path = pathlib.Path(path)
        fkey = key_name(cls, "file")
        rkey = key_name(cls, "sample_rate")
        if not path.is_file():
            raise SceneError(f"{fkey} = '{path}' does not exist or is not a file "
                             f"(looked for {path.resolve()})")
        suffix = path.suffix.lower()
        t0 = 0.0
        if suffix == ".npy":
            try:
                values = np.load(path, allow_pickle=False)
            except Exception as exc:  # noqa: BLE001 - any load failure is bad input
                raise SceneError(f"{fkey} = '{path}' could not be read as a .npy array "
                                 f"({exc})") from None
            if values.ndim != 1:
                raise SceneError(f"{fkey} = '{path}' must hold a 1-D array of samples, "
                                 f"got shape {values.shape}")
            if not np.issubdtype(values.dtype, np.number) or np.iscomplexobj(values):
                raise SceneError(f"{fkey} = '{path}' must hold real numbers, got dtype "
                                 f"{values.dtype}")
        elif suffix == ".csv":
            rows = _read_csv(path, fkey)
            ncol = len(rows[0])
            if ncol == 1:
                values = rows[:, 0]
            elif ncol == 2:
                times, values = rows[:, 0], rows[:, 1]
                if times.size < 2:
                    raise SceneError(f"{fkey} = '{path}' needs at least 2 samples")
                steps = np.diff(times)
                dt = (times[-1] - times[0]) / (times.size - 1)
                if not dt > 0 or np.max(np.abs(steps - dt)) > 1e-6 * dt:
                    k = int(np.argmax(np.abs(steps - dt)))
                    raise SceneError(
                        f"{fkey} = '{path}' has a non-uniform time column (step {k} is "
                        f"{steps[k]:g} s, the mean step {dt:g} s): resample it uniformly")
                fs = 1.0 / dt
                if sample_rate is not None:
                    given = check_number(sample_rate, rkey, "Hz", positive=True)
                    if abs(given - fs) > 1e-6 * fs:
                        raise SceneError(
                            f"{rkey} = {given:g} Hz disagrees with the time column of "
                            f"'{path}' ({fs:g} Hz): omit {rkey} or fix the file")
                sample_rate = fs
                t0 = float(times[0])
            else:
                raise SceneError(f"{fkey} = '{path}' must have one column (values) or two "
                                 f"(time, value), found {ncol}")
        else:
            raise SceneError(f"{fkey} = '{path}' must be a .npy or .csv file")
        if sample_rate is None:
            raise SceneError(f"{rkey} is required for '{path}' (in Hz): the file has no time "
                             f"column")
        delay = check_number(delay, key_name(cls, "delay"), "s", nonnegative=True)
        if t0 < 0:
            raise SceneError(f"{fkey} = '{path}' starts at t = {t0:g} s: times must be >= 0")
        return cls(values=values, sample_rate=sample_rate, delay=delay + t0,
                   amplitude=amplitude, source=str(path))


def _read_csv(path: pathlib.Path, key: str) -> np.ndarray:
    rows: list[list[float]] = []
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            for lineno, row in enumerate(csv.reader(fh), start=1):
                cells = [c.strip() for c in row if c.strip() != ""]
                if not cells or cells[0].startswith("#"):
                    continue
                try:
                    nums = [float(c) for c in cells]
                except ValueError:
                    if not rows and lineno == 1:      # a header line
                        continue
                    raise SceneError(f"{key} = '{path}' line {lineno} is not numeric: "
                                     f"{','.join(cells)!r}") from None
                if rows and len(nums) != len(rows[0]):
                    raise SceneError(f"{key} = '{path}' line {lineno} has {len(nums)} columns, "
                                     f"the first data line {len(rows[0])}")
                rows.append(nums)
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{key} = '{path}' could not be read ({exc})") from None
    if not rows:
        raise SceneError(f"{key} = '{path}' holds no samples")
    return np.array(rows, dtype=np.float64)


# --------------------------------------------------------------------------- scaled

class _Wrapping(Signal):
    """A signal made from another one (``signal``), whose spectrum's frequencies it keeps."""

    def max_frequency(self) -> float:
        return self.signal.max_frequency()

    def peak_frequency(self) -> float:
        return self.signal.peak_frequency()

    def centre_frequency(self) -> float:
        return self.signal.centre_frequency()

    def _nominal_top(self) -> float:
        return self.signal._nominal_top()


@dataclass(frozen=True)
class Scaled(_Wrapping):
    """``weight · signal(t − delay)``: an array element's shaded, delayed copy of a signal."""

    signal: Signal
    weight: float = 1.0
    delay: float = 0.0

    def __post_init__(self):
        if not isinstance(self.signal, Signal):
            raise SceneError(f"{key_name(self, 'signal')} must be a Signal, got "
                             f"{describe_value(self.signal)}")
        _set(self, "weight", check_number(self.weight, key_name(self, "weight")))
        _set(self, "delay", check_number(self.delay, key_name(self, "delay"), "s"))

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        return self.weight * self.signal(t - self.delay)

    @property
    def support(self) -> tuple[float, float]:
        a, b = self.signal.support
        return (a + self.delay, b + self.delay)

    def _analysis_window(self) -> tuple[float, float]:
        a, b = self.signal._analysis_window()
        return (a + self.delay, b + self.delay)

    def describe(self) -> str:
        return (f"{self.signal.describe()}, weighted {self.weight:g} and delayed "
                f"{_fmt_time(self.delay)}")


# --------------------------------------------------------------------------- source level

#: The reference pressure of source levels: dB re 1 µPa (Pa).
REFERENCE_PRESSURE = 1e-6
#: The reference distance of source levels (m).
REFERENCE_DISTANCE = 1.0


def free_field_rms(peak: float, frequency: float, sound_speed: float, r: float = REFERENCE_DISTANCE) -> float:
    """The RMS pressure (Pa) at distance ``r`` (m) of the 2-D free field of the CW source
    s(t) = ``peak`` · sin(2π f t) (Pa·m²/s²), steady state, in water of ``sound_speed`` c (m/s).

    The 2-D Green's function of p_tt − c²∇²p = s δ(x − x_s) (time dependence e^{iωt}) is
    G = H₀⁽²⁾(kr) / (4i c²), k = 2π f / c, so the pressure's amplitude is
    ``peak`` · |H₀⁽²⁾(kr)| / (4 c²) and its RMS that over √2. Far from the source
    (kr ≫ 1) |H₀⁽²⁾(kr)| → √(2 / (π k r)): the field falls off as r^(−1/2).
    """
    from scipy.special import hankel2

    k = 2 * math.pi * frequency / sound_speed
    return float(abs(peak) * abs(hankel2(0, k * r)) / (4 * math.sqrt(2.0) * sound_speed ** 2))


@dataclass(frozen=True)
class LevelScaled(_Wrapping):
    """``signal`` scaled to a source level: ``weight · signal(t)``, the weight chosen so that
    ``level`` (dB re 1 µPa at 1 m) is 20 log₁₀(p_rms / 1 µPa), p_rms the RMS pressure at 1 m of
    the exact 2-D free field (``free_field_rms``) of a CW at the signal's
    ``centre_frequency()`` whose amplitude is the scaled signal's peak |s| (``peak_value``), in
    water of ``sound_speed`` (m/s, the water's at the source).

    For a CW this is the RMS of the steady pressure at 1 m; a tone burst's or a Ricker's peak
    pressure at 1 m is then √2 p_rms within a few tenths of a dB (docs/physics.md). The
    signal's own scale (its ``amplitude``) is replaced, not multiplied.
    """

    signal: Signal
    level: float
    sound_speed: float
    _weight: float = field(init=False, repr=False, compare=False, default=1.0)

    def __post_init__(self):
        if not isinstance(self.signal, Signal):
            raise SceneError(f"{key_name(self, 'signal')} must be a Signal, got "
                             f"{describe_value(self.signal)}")
        _set(self, "level", check_number(self.level, key_name(self, "level"), "dB re 1 µPa at 1 m"))
        _set(self, "sound_speed", check_number(self.sound_speed, key_name(self, "sound_speed"), "m/s",
                                               positive=True))
        peak = self.signal.peak_value()
        if not peak > 0:
            raise SceneError(f"{key_name(self, 'signal')} is zero throughout: a silent signal cannot be "
                             f"scaled to {key_name(self, 'level')} = {self.level:g} dB re 1 µPa at 1 m")
        target = REFERENCE_PRESSURE * 10 ** (self.level / 20)
        _set(self, "_weight", target / free_field_rms(peak, self.signal.centre_frequency(), self.sound_speed))

    @property
    def weight(self) -> float:
        """The factor applied to ``signal``."""
        return self._weight

    def __call__(self, t) -> np.ndarray:
        return self._weight * self.signal(np.asarray(t, dtype=np.float64))

    @property
    def support(self) -> tuple[float, float]:
        return self.signal.support

    def _analysis_window(self) -> tuple[float, float]:
        return self.signal._analysis_window()

    def describe(self) -> str:
        return (f"{self.signal.describe()}, scaled to a source level of {self.level:g} dB re 1 µPa at 1 m "
                f"(×{self._weight:.4g}, at {self.centre_frequency():g} Hz and c = {self.sound_speed:g} m/s)")


# --------------------------------------------------------------------------- from TOML

_SPECS: dict[str, tuple[type, dict[str, str | None], tuple[str, ...]]] = {
    # type: (class, {key: unit}, required keys)
    "tone-burst": (ToneBurst, {"frequency": "Hz", "cycles": "cycles", "rise": "s",
                               "phase": "rad", "delay": "s", "amplitude": None},
                   ("frequency",)),
    "ricker": (Ricker, {"frequency": "Hz", "delay": "s", "amplitude": None}, ("frequency",)),
    "cw": (CW, {"frequency": "Hz", "ramp": "cycles", "length": "s", "phase": "rad",
                "delay": "s", "amplitude": None}, ("frequency",)),
    "chirp": (Chirp, {"f_start": "Hz", "f_stop": "Hz", "length": "s", "taper": None,
                      "delay": "s", "amplitude": None}, ("f_start", "f_stop", "length")),
    "samples": (Samples, {"file": "", "values": "", "source": "", "sample_rate": "Hz", "delay": "s",
                          "amplitude": None}, ()),
    "scaled": (Scaled, {"signal": "", "weight": None, "delay": "s"}, ("signal",)),
}
SIGNAL_TYPES: tuple[str, ...] = tuple(_SPECS)
_NOT_NUMBERS = ("file", "values", "source", "signal")      # keys that are not plain numbers


def signal_from_table(table: dict, key: str, base_dir: pathlib.Path | str = ".") -> Signal:
    """Build a signal from a scene file's table, e.g. ``{ type = "ricker", frequency = 75e3 }``.

    ``key`` is the table's full key path (``source[0].signal``), used in every message;
    a ``samples`` file is looked up relative to ``base_dir`` (or its ``values`` are given
    inline); a ``scaled`` table holds another signal table under ``signal``. Raises SceneError
    for an unknown type or key, a missing required key, a wrong type (``"75 kHz"`` for a number)
    or a value out of range.
    """
    types = ", ".join(f"'{t}'" for t in SIGNAL_TYPES)
    if not isinstance(table, dict):
        raise SceneError(f"{key} must be a table such as {{ type = \"tone-burst\", frequency = "
                         f"75e3 }}, got {describe_value(table)}")
    if "type" not in table:
        raise SceneError(f"{key}.type is missing: give one of {types}")
    kind = table["type"]
    if not isinstance(kind, str):
        raise SceneError(f"{key}.type must be one of {types}, got {describe_value(kind)}")
    if kind not in _SPECS:
        raise SceneError(f"{key}.type = '{kind}' is not a signal type{suggest(kind, SIGNAL_TYPES)}"
                         f"; valid types are {types}")
    cls, units, required = _SPECS[kind]
    valid = ("type",) + tuple(units)
    for name in table:
        if name not in valid:
            hint = suggest(name, valid)
            hint = hint.replace(" (did you mean '", f" (did you mean '{key}.")
            listing = "" if hint else f"; a '{kind}' signal takes {', '.join(valid)}"
            raise SceneError(f"unknown key '{key}.{name}'{hint}{listing}")
    for name in required:
        if name not in table:
            unit = units[name]
            what = f"in {unit}" if unit else ("a signal table" if name == "signal" else "a file name")
            raise SceneError(f"{key}.{name} is required for a '{kind}' signal ({what})")
    args: dict[str, Any] = {}
    for name, unit in units.items():
        if name not in table or name in _NOT_NUMBERS:
            continue
        args[name] = check_number(table[name], f"{key}.{name}", unit)
    if cls is Scaled:
        inner = signal_from_table(table["signal"], f"{key}.signal", base_dir)
        with key_context(key):
            return Scaled(inner, **args)
    if cls is Samples:
        return _samples_from_table(table, key, base_dir, args)
    with key_context(key):
        return cls(**args)


def _samples_from_table(table: dict, key: str, base_dir: pathlib.Path | str, args: dict) -> Samples:
    """A ``samples`` signal: from its ``file``, or from inline ``values`` (with ``sample_rate``
    and an optional ``source``, the provenance the samples keep)."""
    given = [k for k in ("file", "values") if k in table]
    if not given:
        raise SceneError(f"{key}.file or {key}.values is required for a 'samples' signal (a .npy or .csv "
                         f"file name, or an inline array of sample values)")
    if len(given) == 2:
        raise SceneError(f"{key}.file and {key}.values cannot both be given: a 'samples' signal takes its "
                         f"samples from a file or inline, so give one")
    if given[0] == "file":
        if "source" in table:
            raise SceneError(f"{key}.source is only for inline {key}.values: a file's samples record "
                             f"the file itself as their source; remove {key}.source")
        fname = table["file"]
        if not isinstance(fname, str) or not fname:
            raise SceneError(f"{key}.file must be a file name (a string), got "
                             f"{describe_value(fname)}")
        with key_context(key):
            return Samples.from_file(pathlib.Path(base_dir) / fname, **args)
    values = table["values"]
    if not isinstance(values, list):
        raise SceneError(f"{key}.values must be an array of sample values, got {describe_value(values)}")
    values = [check_number(v, f"{key}.values[{i}]") for i, v in enumerate(values)]
    if "sample_rate" not in args:
        raise SceneError(f"{key}.sample_rate is required with {key}.values (in Hz)")
    source = table.get("source", "")
    if not isinstance(source, str):
        raise SceneError(f"{key}.source must be a string (where the samples came from), got "
                         f"{describe_value(source)}")
    with key_context(key):
        return Samples(np.array(values, dtype=np.float64), source=source, **args)
