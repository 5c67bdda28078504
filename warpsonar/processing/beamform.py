"""Delay-and-sum beamforming of receiver-array traces: far-field beams and near-field images.

Geometry (the project's convention, ``docs/processing.md``): x is range and z is depth, in
metres, z positive down. A direction is an angle θ in **degrees** with unit vector
``u(θ) = (cos θ, sin θ)`` in (x, z): θ = 0 points along +x (horizontally, towards range),
θ > 0 points downwards (towards +z). For a vertical line array (elements along z) θ is the
angle from broadside, positive downwards, the convention of
``warpsonar.studies.exact.line_array_factor`` with the elements ordered by increasing z; for a
horizontal array along x, broadside (straight down) is θ = 90°.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft as sfft
from scipy.signal import hilbert

from warpsonar.errors import SceneError
from warpsonar.processing._arguments import (check_number, element_positions, element_weights, real_array,
                                             sample_rate, time_axis)

__all__ = ["BeamTraces", "FocusedImage", "delay_and_sum", "focus", "plane_wave_delays"]


@dataclass(frozen=True, eq=False)
class BeamTraces:
    """Far-field beams: ``beams[a]`` is the beam steered to ``angles[a]``.

    Attributes
    ----------
    angles
        Degrees.
    time
        The beams' sample times (s): the times at which the steered plane wave passes
        ``reference``.
    beams
        Shape (number of angles, number of samples).
    reference
        The beams' phase centre (x, z) in m.
    """

    angles: np.ndarray
    time: np.ndarray
    beams: np.ndarray
    reference: tuple[float, float]

    @property
    def energy(self) -> np.ndarray:
        """∫ b_θ(t)² dt per beam (Pa² s for traces in Pa), by the sum Σ b² / fs."""
        dt = self.time[1] - self.time[0] if self.time.size > 1 else 1.0
        return np.sum(self.beams ** 2, axis=-1) * dt

    def level_db(self) -> np.ndarray:
        """10 log10 of ``energy`` relative to its maximum over the beams (dB, ≤ 0)."""
        e = self.energy
        return 10.0 * np.log10(np.maximum(e / e.max(), 1e-30))


@dataclass(frozen=True, eq=False)
class FocusedImage:
    """Near-field delay-and-sum image: ``image[iz, ix]`` is focused at (``x[ix]``, ``z[iz]``).

    Attributes
    ----------
    x
        The image's range axis (m).
    z
        The image's depth axis (m).
    image
        The complex (analytic) focused sums, shape (len(z), len(x)): rows are depth, as in
        the snapshots.
    """

    x: np.ndarray
    z: np.ndarray
    image: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        """|image|, the envelope of the focused sum."""
        return np.abs(self.image)

    def peak(self) -> tuple[float, float]:
        """(x, z) in metres of the pixel where |image| is largest."""
        iz, ix = np.unravel_index(int(np.argmax(self.magnitude)), self.image.shape)
        return float(self.x[ix]), float(self.z[iz])


def _reference_point(p: np.ndarray, reference) -> np.ndarray:
    if reference is None:
        return p.mean(axis=0)
    r = real_array(reference, "reference")
    if r.shape != (2,):
        raise SceneError(f"reference must be one (x, z) point in metres, got shape {r.shape}")
    return r


def _angles(angles) -> np.ndarray:
    a = real_array(angles, "angles", min_ndim=0)
    if a.ndim > 1:
        raise SceneError(f"angles must be a number or a 1-D array of degrees, got shape {a.shape}")
    return np.atleast_1d(a)


def plane_wave_delays(positions, angles, c, reference=None) -> np.ndarray:
    """Arrival times, relative to the reference point, of plane waves from ``angles``.

        Δt_k(θ) = −(r_k − r_ref) · u(θ) / c,    u(θ) = (cos θ, sin θ).

    A wave arriving *from* direction u reaches the elements further along u first (Δt < 0).

    Parameters
    ----------
    positions
        r_k = (x_k, z_k), the element positions (m), shape (M, 2).
    angles
        θ in degrees (the module's convention).
    c
        Sound speed (m/s).
    reference
        r_ref, default the centroid of the elements.

    Returns
    -------
    numpy.ndarray
        Δt_k(θ) in s, shape (number of angles, number of elements).
    """
    p = element_positions(positions)
    c = check_number(c, "c", "m/s", positive=True)
    th = np.radians(_angles(angles))
    u = np.stack([np.cos(th), np.sin(th)], axis=-1)             # (A, 2)
    return -(u @ (p - _reference_point(p, reference)).T) / c


def _traces(data, axis, count):
    x = real_array(data, "data", min_ndim=2)
    if x.ndim != 2:
        raise SceneError(f"data must be 2-D (elements x time), got shape {x.shape}")
    ax = time_axis(axis, 2)
    x = np.moveaxis(x, ax, -1)
    if x.shape[0] != count:
        raise SceneError(f"data has {x.shape[0]} traces but positions has {count} elements; "
                         "give one (x, z) position per trace")
    return x


def delay_and_sum(data, fs, positions, angles, c, axis: int = -1, *, weights=None,
                  reference=None, t_start: float = 0.0) -> BeamTraces:
    """Far-field (plane-wave) delay-and-sum beams of an array's traces.

        b_θ(t) = Σ_k w_k x_k(t + Δt_k(θ)) / Σ_k w_k,

    Δt_k(θ) from ``plane_wave_delays``, so a plane wave from θ adds in phase and a unit
    wave gives a unit beam. The fractional delays are applied **in the frequency domain**,
    ``X_k(f) · exp(i 2π f Δt_k)``, on traces zero-padded to at least twice their length
    plus the largest delay: exact for band-limited traces (no interpolation error), and no
    wrap-around of the delayed samples into the kept ones.

    Parameters
    ----------
    data : array_like, shape (M, N) (``axis=-1``) or (N, M) (``axis=0``)
        One trace per element, time along ``axis``.
    fs : float
        Sample rate (Hz).
    positions : array_like, shape (M, 2)
        Element positions (x, z) in metres, in the order of the traces.
    angles : float or array_like
        Steering directions θ in degrees (see the module docstring for the convention).
    c : float
        Sound speed at the array (m/s).
    axis : int
        The time axis of ``data``.
    weights : None, str, tuple or array_like
        Apodisation: None (uniform), a window for ``scipy.signal.windows.get_window``
        (symmetric), e.g. ``"hann"`` or ``("chebwin", 30)``, applied in the order the elements
        are given (sort them along the array), or M real weights.
    reference : (x, z), optional
        The beams' phase centre; default the centroid of the elements.
    t_start : float
        Time (s) of the traces' first sample.

    Returns
    -------
    BeamTraces
        One beam per angle, as many samples as the traces.
    """
    p = element_positions(positions)
    fs = sample_rate(fs)
    t_start = check_number(t_start, "t_start", "s")
    x = _traces(data, axis, p.shape[0])
    w = element_weights(weights, p.shape[0])
    th = _angles(angles)
    ref = _reference_point(p, reference)
    delays = plane_wave_delays(p, th, c, ref)                   # (A, M)
    n = x.shape[-1]
    shift = int(np.ceil(np.abs(delays).max() * fs)) + 1
    nfft = sfft.next_fast_len(2 * (n + shift), real=True)
    spec = sfft.rfft(x, nfft, axis=-1) * (w / w.sum())[:, None]    # (M, F)
    f = sfft.rfftfreq(nfft, 1.0 / fs)
    beams = np.empty((th.size, n))
    chunk = max(1, int(4e6 // max(spec.size, 1)))              # bound the (a, M, F) temporary
    for a0 in range(0, th.size, chunk):
        d = delays[a0:a0 + chunk]
        phase = np.exp(2j * np.pi * d[:, :, None] * f[None, None, :])
        beams[a0:a0 + chunk] = sfft.irfft(np.einsum("mf,amf->af", spec, phase), nfft,
                                          axis=-1)[:, :n]
    time = t_start + np.arange(n) / fs
    return BeamTraces(angles=th, time=time, beams=beams, reference=(float(ref[0]), float(ref[1])))


def focus(data, fs, positions, x, z, c, axis: int = -1, *, transmitter=None,
          t_emit: float = 0.0, t_start: float = 0.0, weights=None) -> FocusedImage:
    """Near-field delay-and-sum image on the grid of points (x, z) (metres).

        I(p) = Σ_k w_k a_k(τ_k(p)) / Σ_k w_k,
        τ_k(p) = t_emit + |p − r_T| / c + |p − r_k| / c,

    a_k = x_k + i H[x_k] the analytic signal of trace k (Hilbert transform, zero-padded), r_k
    the element positions and r_T the ``transmitter`` (active imaging: the echo of a pulse
    emitted at ``t_emit`` from r_T and scattered at p; monostatic when r_T is the array
    centre, bistatic otherwise). Without a transmitter the term |p − r_T| / c is dropped: p
    itself emits at ``t_emit`` (passive / one-way focusing). The delays are spherical (the
    true distances), valid at any range, not only in the far field. ``t_emit`` is the time
    at which the feature the image should peak on leaves: the envelope peak of a raw pulse
    (e.g. t_on + cycles/(2f) for a tone burst), or 0 for matched-filtered traces
    (``matched_filter`` puts the peak at the delay itself).

    The traces are read at the fractional sample (τ − t_start) fs by **linear interpolation
    of the analytic signal**: the envelope is interpolated smoothly, and the amplitude error
    of a carrier at f is at most 1 − cos(π f / fs) (0.3 % at 40 samples per period,
    5 % at 10). Times outside the traces contribute zero. |I| is the image.

    Parameters
    ----------
    data, fs, positions, c, axis, weights, t_start
        As in ``delay_and_sum``.
    x, z
        1-D axes of the image (m).
    transmitter
        r_T, (x, z) in m; None: passive (one-way) focusing.
    t_emit
        The emission time (s).

    Returns
    -------
    FocusedImage
        Shape (len(z), len(x)).
    """
    p = element_positions(positions)
    fs = sample_rate(fs)
    c = check_number(c, "c", "m/s", positive=True)
    t_emit = check_number(t_emit, "t_emit", "s")
    t_start = check_number(t_start, "t_start", "s")
    traces = _traces(data, axis, p.shape[0])
    w = element_weights(weights, p.shape[0])
    w = w / w.sum()
    xs, zs = real_array(x, "x"), real_array(z, "z")
    if xs.ndim != 1 or zs.ndim != 1:
        raise SceneError(f"x and z must be 1-D axes in metres, got shapes {xs.shape} and {zs.shape}")
    gx, gz = np.meshgrid(xs, zs)                                  # (nz, nx)
    t0 = np.full(gx.shape, t_emit)
    if transmitter is not None:
        tx = real_array(transmitter, "transmitter")
        if tx.shape != (2,):
            raise SceneError(f"transmitter must be one (x, z) point in metres, got shape {tx.shape}")
        t0 = t0 + np.hypot(gx - tx[0], gz - tx[1]) / c
    n = traces.shape[-1]
    if n < 2:
        raise SceneError(f"data must hold at least 2 samples per trace to interpolate, got {n}")
    nfft = sfft.next_fast_len(2 * n)
    analytic = hilbert(traces, N=nfft, axis=-1)[:, :n]
    image = np.zeros(gx.shape, dtype=complex)
    for k in range(p.shape[0]):
        if w[k] == 0:
            continue
        s = (t0 + np.hypot(gx - p[k, 0], gz - p[k, 1]) / c - t_start) * fs
        i = np.floor(s).astype(np.int64)
        frac = s - i
        ok = (i >= 0) & (i < n - 1)
        ii = np.where(ok, i, 0)
        a = analytic[k]
        v = (1.0 - frac) * a[ii] + frac * a[ii + 1]
        image += w[k] * np.where(ok, v, 0.0)
    return FocusedImage(x=xs, z=zs, image=image)
