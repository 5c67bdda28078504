"""Exact reference solutions that the FDTD results are checked against (numpy/scipy only).

Conventions (see ``docs/exact.md``): x is range and z is depth in metres, z positive down,
the sea surface at z = 0; SI units throughout. The wave equation is

    p_tt - c^2 lap(p) = s(t) delta(x - x_s),

so a point source in 2-D is a *line source* in 3-D. A discrete source that adds
``dt^2 s(t_n) / h^2`` to one node solves exactly this equation; a code that adds
``dt^2 c^2 s / h^2`` gets c^2 times the pressure returned here.

Contents

* ``free_field_2d`` -- exact 2-D free-space response, time-domain quadrature.
* ``free_field_2d_freq`` -- the same from signal samples, complex-frequency FFT / Hankel.
* ``image_sources``, ``waveguide_2d`` -- half-space and ideal waveguide by images,
  exact in time.
* ``waveguide_modes_2d_freq`` -- ideal waveguide by normal modes (frequency domain).
* ``pekeris_modes``, ``pekeris_line_source``, ``pekeris_point_source``, ``lossy_wavenumber``
  -- the Pekeris waveguide (water over a fluid, optionally lossy, half-space) by normal
  modes at one frequency, for a line and a point source; ``fluid_bottom_2d_freq``, the
  same (and a fluid half-space without a surface) exactly, by wavenumber integration.
* ``d2_coefficients``, ``d1_staggered_coefficients``, ``cfl_limit``,
  ``discrete_omega``, ``phase_error``, ``ppw_for_phase_error`` -- stencils,
  stability limits and the discrete dispersion relation of leapfrog + 2M-th order space.
* ``line_array_factor``, ``steering_delays`` -- far-field pattern of a line array.
* ``rayleigh_reflection``, ``fluid_bottom_2d`` -- a fluid–fluid interface: plane-wave
  coefficients, and a point source over a fluid half-space by wavenumber integration.
* ``cylinder_green_2d_freq``, ``cylinder_2d`` -- a point (line) source and a circular
  cylinder (rigid, pressure release or a fluid) by the modal series: frequency and time domain.

Signals are callables ``s(t) -> ndarray`` that vanish outside a support ``(t_lo, t_hi)``;
pass any object with ``__call__`` and a ``.support`` attribute, or a plain callable together
with ``support=``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq
from scipy.special import hankel2

from warpsonar.errors import SceneError
from warpsonar.grid import stencils

__all__ = [
    "free_field_2d",
    "free_field_2d_freq",
    "green_2d_freq",
    "image_sources",
    "waveguide_2d",
    "waveguide_modes_2d_freq",
    "lossy_wavenumber",
    "PekerisModes",
    "pekeris_modes",
    "pekeris_line_source",
    "pekeris_point_source",
    "fluid_bottom_2d_freq",
    "d2_coefficients",
    "d1_staggered_coefficients",
    "cfl_limit",
    "discrete_omega",
    "phase_error",
    "ppw_for_phase_error",
    "line_array_factor",
    "steering_delays",
    "rayleigh_reflection",
    "fluid_bottom_2d",
    "CYLINDER_FIELDS",
    "cylinder_green_2d_freq",
    "cylinder_2d",
]

# 24-point Gauss-Legendre rule on [-1, 1], used panel by panel in free_field_2d.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(24)


# --------------------------------------------------------------------------- validation
def _positive(name: str, value) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise SceneError(f"{name} must be a finite number > 0, got {value!r}.")
    return value


def _finite(name: str, value) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(f"{name} must be a finite number, got {value!r}.")
    return value


def _reflection(name: str, value) -> float:
    value = float(value)
    if not (-1.0 <= value <= 1.0):
        raise SceneError(
            f"{name} must be a reflection coefficient in [-1, 1] "
            f"(-1 pressure release, +1 rigid), got {value!r}."
        )
    return value


def _order(order) -> int:
    if isinstance(order, bool) or int(order) != order or order < 2 or int(order) % 2:
        raise SceneError(f"order must be an even integer >= 2, got {order!r}.")
    return int(order)


def _samples(samples) -> np.ndarray:
    s = np.asarray(samples, dtype=float)
    if s.ndim != 1 or s.size == 0:
        raise SceneError(f"samples must be a non-empty 1-D array, got shape {s.shape}.")
    return s


def _resolve_signal(signal, support) -> tuple[Callable, tuple[float, float]]:
    """(callable, (t_lo, t_hi)) from a signal object and an optional explicit support."""
    if not callable(signal):
        raise SceneError(f"signal must be callable as s(t), got {type(signal).__name__}.")
    if support is None:
        support = getattr(signal, "support", None)
    if support is None:
        raise SceneError(
            "signal has no .support attribute: pass support=(t_lo, t_hi), the interval "
            "outside which s(t) is zero."
        )
    try:
        t_lo, t_hi = (float(v) for v in support)
    except (TypeError, ValueError):
        raise SceneError(f"support must be a pair (t_lo, t_hi), got {support!r}.") from None
    if not math.isfinite(t_lo) or not t_hi > t_lo:
        raise SceneError(
            f"support must satisfy finite t_lo < t_hi (t_hi may be inf), got {support!r}."
        )
    return signal, (t_lo, t_hi)


def _fft_length(n: int, pad: float) -> int:
    if not (math.isfinite(float(pad)) and pad >= 1):
        raise SceneError(f"pad must be a number >= 1, got {pad!r}.")
    return int(2 ** np.ceil(np.log2(pad * n)))


# --------------------------------------------------------------------------- free field
def free_field_2d(signal, r: float, t, c: float, support=None, *, tau_res=None) -> np.ndarray:
    """Exact 2-D free-space pressure at distance ``r`` from a point (line) source.

    Solves p_tt - c^2 lap(p) = s(t) delta(x - x_s) with s = 0 outside ``support``:

        p(r, t) = 1/(2 pi c^2) int_{t_lo}^{t - r/c} s(tau) / sqrt((t - tau)^2 - (r/c)^2) dtau
                = 1/(2 pi c^2) int_0^{acosh(c t / r)} s(t - (r/c) cosh eta) d eta.

    The substitution t - tau = (r/c) cosh(eta) removes the inverse-square-root singularity at
    the wave front; the smooth integrand is integrated over the eta interval where s is
    nonzero with a composite 24-point Gauss-Legendre rule whose panels are at most
    ``tau_res`` long in tau (default: min(support length, t) / 50).

    Parameters
    ----------
    signal : callable s(t) -> ndarray, vectorised; with a ``.support`` attribute unless
        ``support`` is given.
    r : source-receiver distance (m), > 0.
    t : times (s), scalar or 1-D array.
    c : sound speed (m/s).
    support : (t_lo, t_hi), s(t) = 0 outside; t_hi may be ``inf``. Overrides ``signal.support``.
    tau_res : time resolution of s (s) that sets the panel length; optional.

    Returns
    -------
    p : ndarray, shape of ``np.atleast_1d(t)``, in the units of s times s^2/m^2.
    """
    s, (t_lo, t_hi) = _resolve_signal(signal, support)
    r = _positive("r", r)
    c = _positive("c", c)
    if tau_res is not None:
        tau_res = _positive("tau_res", tau_res)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    delay = r / c
    p = np.zeros_like(t)
    for i, ti in enumerate(t):
        if not ti > delay + t_lo:        # the wave front has not arrived yet (or NaN)
            continue
        eta_hi = np.arccosh((ti - t_lo) / delay)                 # tau = t_lo
        eta_lo = np.arccosh(max(1.0, (ti - t_hi) / delay))       # tau = t_hi (or the front)
        # tau = t - delay*cosh(eta) changes by up to delay*sinh(eta_hi) per unit eta
        res = tau_res or min(t_hi - t_lo, ti - min(t_lo, 0.0)) / 50.0
        panels = int(np.ceil((eta_hi - eta_lo) * delay * np.sinh(eta_hi) / res)) + 4
        edges = np.linspace(eta_lo, eta_hi, panels + 1)
        centre = 0.5 * (edges[1:] + edges[:-1])[:, None]
        half = 0.5 * (edges[1:] - edges[:-1])[:, None]
        eta = centre + half * _GL_NODES[None, :]
        values = np.broadcast_to(np.asarray(s(ti - delay * np.cosh(eta)), dtype=float), eta.shape)
        p[i] = np.sum(half * _GL_WEIGHTS[None, :] * values)
    return p / (2.0 * np.pi * c * c)


def _damped_spectrum(samples: np.ndarray, dt: float, pad: float, alpha_T: float):
    """Zero-padded, exp(-alpha t)-damped rfft of samples and the complex angular frequencies.

    Returns (S, w, tt, alpha, N): w = 2 pi f - i alpha lies in the lower half plane, which is
    where numpy's exp(+i w t) inverse transform needs it for a causal response.
    """
    n = samples.size
    N = _fft_length(n, pad)
    alpha = _positive("alpha_T", alpha_T) / (N * dt)
    tt = np.arange(N) * dt
    padded = np.zeros(N)
    padded[:n] = samples
    S = np.fft.rfft(padded * np.exp(-alpha * tt))
    w = 2.0 * np.pi * np.fft.rfftfreq(N, dt) - 1j * alpha
    return S, w, tt, alpha, N


def free_field_2d_freq(samples, dt: float, r: float, c: float, pad=4, alpha_T=25.0) -> np.ndarray:
    """Exact 2-D free-space pressure at t_n = n dt from samples s(t_n), by FFT.

    In numpy's sign convention (time dependence exp(+i w t)) the 2-D Green's function is
    G(w) = -i/(4 c^2) H0^(2)(w r / c), the complex conjugate of the physics convention's
    (i/(4 c^2)) H0^(1)(k r). The samples are zero-padded to N = 2^ceil(log2(pad n)) and the
    transform is taken at complex frequency w - i alpha, alpha = alpha_T / (N dt): the damping
    exp(-alpha t) removes the logarithmic singularity of H0 at w = 0 and suppresses the
    wrap-around of the slowly decaying 2-D tail; exp(+alpha t) is undone after the inverse
    transform. The result is exact for the band-limited (sampled) signal, so it agrees with
    ``free_field_2d`` to the accuracy with which the samples represent s.

    Parameters
    ----------
    samples : s(n dt), n = 0 .. len-1 (s is taken to vanish before t = 0).
    dt : sample interval (s).  r : distance (m).  c : sound speed (m/s).
    pad : zero-padding factor (>= 1).  alpha_T : damping exponent over the padded window.

    Returns
    -------
    p : ndarray, same length as ``samples``.
    """
    s = _samples(samples)
    dt = _positive("dt", dt)
    r = _positive("r", r)
    c = _positive("c", c)
    S, w, tt, alpha, N = _damped_spectrum(s, dt, pad, alpha_T)
    G = -1j / (4.0 * c * c) * hankel2(0, w * r / c)
    p = np.fft.irfft(S * G, N) * np.exp(alpha * tt)
    return p[: s.size]


def green_2d_freq(frequency, r: float, c: float) -> np.ndarray:
    """2-D Green's function (i/(4 c^2)) H0^(1)(k r), k = 2 pi f / c, exp(-i w t) convention.

    Far field: |G| -> 1 / (c^2 sqrt(8 pi k r)).
    """
    r = _positive("r", r)
    c = _positive("c", c)
    k = 2.0 * np.pi * np.asarray(frequency, dtype=float) / c
    return np.conj(-1j / (4.0 * c * c) * hankel2(0, k * r))


# --------------------------------------------------------------------------- images
def image_sources(zs, depth=None, r_top=-1.0, r_bottom=-1.0, zmax=np.inf) -> list[tuple[float, float]]:
    """Image sources (z_image, weight) of a source at depth ``zs``, the source itself included.

    Surface at z = 0, optional bottom at z = ``depth``; reflection coefficients -1 (pressure
    release, p = 0) or +1 (rigid, dp/dn = 0), or anything in [-1, 1] as a plane-wave weight.

    * Half-space (``depth=None``): (zs, 1) and (-zs, r_top).
    * Waveguide 0 < z < D, for every integer n:
        z = 2nD + zs with weight (r_top r_bottom)^|n|;
        z = 2nD - zs with weight r_bottom (r_top r_bottom)^(n-1) for n >= 1,
        and r_top (r_top r_bottom)^|n| for n <= 0.
      Only images with |z| <= ``zmax`` are returned (``zmax`` must then be finite); in the
      time domain the sum is exact once zmax exceeds c t_max + |z_r|.
    """
    zs = _finite("zs", zs)
    r_top = _reflection("r_top", r_top)
    r_bottom = _reflection("r_bottom", r_bottom)
    zmax = float(zmax)
    if depth is None:
        if zs < 0.0:
            raise SceneError(f"zs must be >= 0 (below the surface z = 0), got {zs!r}.")
        out = [(zs, 1.0), (-zs, r_top)]
        return [(z, w) for z, w in out if abs(z) <= zmax]
    depth = _positive("depth", depth)
    if not 0.0 <= zs <= depth:
        raise SceneError(f"zs must lie in the waveguide, 0 <= zs <= depth = {depth}, got {zs!r}.")
    if not math.isfinite(zmax):
        raise SceneError(
            "zmax must be finite when depth is given (a waveguide has infinitely many images)."
        )
    both = r_top * r_bottom
    nmax = int(np.ceil(zmax / (2.0 * depth))) + 1
    out = []
    for n in range(-nmax, nmax + 1):
        out.append((2 * n * depth + zs, both ** abs(n)))
        weight = r_bottom * both ** (n - 1) if n >= 1 else r_top * both ** abs(n)
        out.append((2 * n * depth - zs, weight))
    return [(z, w) for z, w in out if abs(z) <= zmax]


def waveguide_2d(signal, x: float, zs: float, zr: float, t, c: float, depth=None,
                 r_top=-1.0, r_bottom=-1.0, support=None) -> np.ndarray:
    """Exact 2-D pressure in a half-space or ideal waveguide by image sources.

    p(t) = sum over images (z_i, w_i) of w_i * free_field_2d(s, R_i, t, c),
    R_i = sqrt(x^2 + (z_r - z_i)^2). Only images whose arrival R_i / c precedes max(t)
    contribute, so the finite sum is exact in time (no truncation error).

    Parameters
    ----------
    signal, support : as in ``free_field_2d``.
    x : horizontal source-receiver offset (m).  zs, zr : source and receiver depths (m).
    t : times (s).  c : sound speed (m/s).
    depth : bottom depth D (m), or None for a half-space below the surface z = 0.
    r_top, r_bottom : reflection coefficients, -1 pressure release, +1 rigid.
    """
    s, sup = _resolve_signal(signal, support)
    x = _finite("x", x)
    zr = _finite("zr", zr)
    c = _positive("c", c)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    bottom = np.inf if depth is None else float(depth)
    if not 0.0 <= zr <= bottom:
        raise SceneError(f"zr must lie in the water, 0 <= zr <= {bottom}, got {zr!r}.")
    p = np.zeros_like(t)
    if t.size == 0:
        return p
    t_max = float(np.max(t))
    for z_image, weight in image_sources(zs, depth, r_top, r_bottom,
                                         zmax=c * t_max + abs(zr) + 1.0):
        distance = math.hypot(x, zr - z_image)
        if weight == 0.0 or distance / c >= t_max:
            continue
        if distance == 0.0:
            raise SceneError(
                "the receiver (x, zr) coincides with the source or one of its images, where "
                "the 2-D field is singular: move it off by a fraction of a wavelength."
            )
        p += weight * free_field_2d(s, distance, t, c, support=sup)
    return p


def waveguide_modes_2d_freq(samples, dt, x, zs, zr, depth, c, pad=4, alpha_T=25.0, mmax=None,
                            *, r_top=-1.0, r_bottom=-1.0) -> np.ndarray:
    """Ideal 2-D waveguide (line source) by a normal-mode sum at complex frequency.

    Modes of 0 < z < D: psi_m(z) normalised to int psi_m^2 dz = 1, vertical wavenumber
    kz_m, horizontal wavenumber k_m = sqrt((w/c)^2 - kz_m^2) with Im k_m < 0 (numpy's
    exp(+i w t) convention, so that exp(-i k_m |x|) decays). With the transform of the
    damped samples as in ``free_field_2d_freq``,

        P(w) = S(w) / c^2 * sum_m psi_m(zs) psi_m(zr) (-i/2) exp(-i k_m |x|) / k_m,

    the conjugate of the physics convention's (i/2) sum psi psi e^{i k_m |x|} / k_m.
    Boundary pairs (r_top, r_bottom):

    * (-1, -1): kz = m pi / D, psi = sqrt(2/D) sin(kz z), m = 1 .. mmax (the reference case);
    * (-1, +1): kz = (m - 1/2) pi / D, psi = sqrt(2/D) sin(kz z), m = 1 .. mmax;
    * (+1, -1): kz = (m - 1/2) pi / D, psi = sqrt(2/D) cos(kz z), m = 1 .. mmax;
    * (+1, +1): kz = m pi / D, psi = sqrt(2/D) cos(kz z) and psi_0 = 1/sqrt(D), m = 0 .. mmax.

    ``mmax`` defaults to D / (c dt) + 60, i.e. 60 modes beyond the sampling's Nyquist
    wavenumber. Modes with |x| small converge slowly; the reference check uses x = 10 m.
    """
    s = _samples(samples)
    dt = _positive("dt", dt)
    x = _finite("x", x)
    depth = _positive("depth", depth)
    c = _positive("c", c)
    zs = _finite("zs", zs)
    zr = _finite("zr", zr)
    for name, z in (("zs", zs), ("zr", zr)):
        if not 0.0 <= z <= depth:
            raise SceneError(f"{name} must lie in the waveguide, 0 <= {name} <= {depth}, got {z!r}.")
    pair = (float(r_top), float(r_bottom))
    if pair not in ((-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)):
        raise SceneError(
            f"r_top and r_bottom must each be -1 (pressure release) or +1 (rigid) for the "
            f"modal sum, got {pair!r}."
        )
    if mmax is None:
        mmax = int(depth / (c * dt)) + 60
    elif isinstance(mmax, bool) or int(mmax) != mmax or mmax < 1:
        raise SceneError(f"mmax must be an integer >= 1, got {mmax!r}.")
    S, w, tt, alpha, N = _damped_spectrum(s, dt, pad, alpha_T)
    half_integer = pair[0] != pair[1]
    shape = np.sin if pair[0] < 0 else np.cos
    first = 0 if pair == (1.0, 1.0) else 1
    P = np.zeros_like(w)
    for m in range(first, int(mmax) + 1):
        kz = (m - 0.5 if half_integer else m) * np.pi / depth
        kr = np.sqrt((w / c) ** 2 - kz ** 2 + 0j)
        kr = np.where(kr.imag > 0, -kr, kr)            # numpy convention: Im k < 0
        norm = 1.0 / depth if m == 0 else 2.0 / depth
        psi = norm * shape(kz * zs) * shape(kz * zr)
        P += psi * (-0.5j) * np.exp(-1j * kr * abs(x)) / kr
    p = np.fft.irfft(S * P / c ** 2, N) * np.exp(alpha * tt)
    return p[: s.size]


# --------------------------------------------------------------------------- stencils
# The stencil facts have one home, warpsonar/grid/stencils.py; these are its validated faces.

def d2_coefficients(order: int) -> np.ndarray:
    """Coefficients a_0 .. a_M (M = order/2) of the order-2M central second derivative.

    D2 u_i = (a_0 u_i + sum_j a_j (u_{i+j} + u_{i-j})) / h^2 with
    a_j = 2 (-1)^(j+1) (M!)^2 / (j^2 (M-j)! (M+j)!) and a_0 = -2 sum_j a_j.
    Order 2: [-2, 1]; order 4: [-5/2, 4/3, -1/12] (``grid.stencils.d2_coefficients``).
    """
    return stencils.d2_coefficients(_order(order))


def d1_staggered_coefficients(order: int) -> np.ndarray:
    """Coefficients b_1 .. b_M of the order-2M staggered first derivative.

    D u_{i+1/2} = sum_j b_j (u_{i+j} - u_{i-j+1}) / h, from the Taylor conditions
    sum_j 2 b_j (j - 1/2)^(2k+1) / (2k+1)! = delta_k0, k = 0 .. M-1. Order 2: [1];
    order 4: [9/8, -1/24] (``grid.stencils.staggered_coefficients``).
    """
    return stencils.staggered_coefficients(_order(order))


def _dims(dims) -> int:
    if isinstance(dims, bool) or int(dims) != dims or dims < 1:
        raise SceneError(f"dims must be a positive integer (1, 2 or 3), got {dims!r}.")
    return int(dims)


def cfl_limit(order: int, dims: int = 2, *, staggered: bool = False) -> float:
    """Largest stable Courant number r = c dt / h of leapfrog with order-``order`` space.

    Pressure form: r <= 2 / sqrt(D S2), S2 = |a_0| + 2 sum_j |a_j| (the whole stencil), the
    worst mode being k h = pi along every axis. Staggered (v, p) form:
    r <= 1 / (sqrt(D) sum_j |b_j|). 2-D pressure form: 0.7071, 0.6124, 0.5752, 0.5546 for
    orders 2, 4, 6, 8.
    """
    order, dims = _order(order), _dims(dims)
    return stencils.staggered_cfl_limit(order, dims) if staggered else stencils.cfl_limit(order, dims)


def discrete_omega(order, kx, kz, dx, dz, c, dt, *, staggered: bool = False):
    """Angular frequency of the plane wave exp(i(kx x + kz z - w t)) on the discrete grid.

    Leapfrog in time, order-``order`` central differences in space, spacings dx and dz:

        sin^2(w dt/2) = (c dt)^2 sum_j a_j [sin^2(j kx dx/2)/dx^2 + sin^2(j kz dz/2)/dz^2]

    (staggered form: (c dt)^2 [(sum_j b_j sin((j-1/2) kx dx))^2/dx^2 + (same in z)/dz^2]).
    ``dt = 0`` gives the semi-discrete limit w = 2 c sqrt(sum ...). Beyond the CFL limit the
    right-hand side exceeds 1 and w is complex; the real part, pi/dt, is returned (the mode
    then grows). kx, kz may be arrays (broadcast); a float is returned for scalar input.
    """
    dx = _positive("dx", dx)
    dz = _positive("dz", dz)
    c = _positive("c", c)
    dt = float(dt)
    if not (math.isfinite(dt) and dt >= 0.0):
        raise SceneError(f"dt must be a finite number >= 0, got {dt!r}.")
    return stencils.discrete_omega(_order(order), (np.asarray(kx, dtype=float), np.asarray(kz, dtype=float)),
                                   (dx, dz), c, dt, staggered=staggered)


def phase_error(order, ppw, courant_fraction, dims: int = 2, *, staggered: bool = False,
                directions: int = 91):
    """Worst-direction phase-velocity error max_theta |v_num / c - 1| at ``ppw`` points per
    wavelength, Courant number r = courant_fraction * cfl_limit(order, dims).

    Directions scanned from an axis to the diagonal (2-D) or axis -> face diagonal -> body
    diagonal (3-D); courant_fraction = 0 gives the semi-discrete (space-only) error.
    """
    D = _dims(dims)
    if D not in (2, 3):
        raise SceneError(f"dims must be 2 or 3 for phase_error, got {dims!r}.")
    frac = float(courant_fraction)
    if not 0.0 <= frac <= 1.0:
        raise SceneError(f"courant_fraction must lie in [0, 1], got {courant_fraction!r}.")
    r = frac * cfl_limit(order, D, staggered=staggered)
    ppw_arr = np.asarray(ppw, dtype=float)
    kh = 2.0 * np.pi / np.atleast_1d(ppw_arr)[:, None]
    theta = np.linspace(0.0, np.pi / 4.0, directions)[None, :]
    if D == 2:
        components = (kh * np.cos(theta), kh * np.sin(theta))
    else:
        phi = np.linspace(0.0, np.arctan(1.0 / np.sqrt(2.0)), directions)[None, :]
        components = (kh * np.cos(phi) * np.cos(theta), kh * np.cos(phi) * np.sin(theta),
                      kh * np.sin(phi))
    total = stencils.symbol(order, components, (1.0,) * D, staggered)     # h = 1
    if r == 0.0:
        w_dt_over_r = 2.0 * np.sqrt(total)
    else:
        w_dt_over_r = 2.0 * np.arcsin(np.minimum(r * np.sqrt(total), 1.0)) / r
    err = np.max(np.abs(w_dt_over_r / kh - 1.0), axis=1)
    return float(err[0]) if ppw_arr.ndim == 0 else err.reshape(ppw_arr.shape)


def ppw_for_phase_error(order, eps, courant_fraction, dims: int = 2, *,
                        staggered: bool = False) -> float:
    """Smallest points-per-wavelength N such that phase_error <= eps for every N' >= N
    (scanned on a log grid from 2.2 to 3000); inf if even 3000 is not enough."""
    eps = _positive("eps", eps)
    N = np.exp(np.linspace(np.log(2.2), np.log(3000.0), 6000))
    err = phase_error(order, N, courant_fraction, dims, staggered=staggered)
    bad = np.nonzero(err > eps)[0]
    if bad.size == 0:
        return float(N[0])
    if bad[-1] == N.size - 1:
        return float("inf")
    return float(N[bad[-1] + 1])


# --------------------------------------------------------------------------- arrays
def _element_positions(count, spacing) -> np.ndarray:
    if isinstance(count, bool) or int(count) != count or count < 1:
        raise SceneError(f"count must be an integer >= 1, got {count!r}.")
    spacing = _positive("spacing", spacing)
    return (np.arange(int(count)) - 0.5 * (int(count) - 1)) * spacing


def steering_delays(count, spacing, steer, c) -> np.ndarray:
    """Element delays tau_k = d_k sin(steer) / c that steer a line array's main lobe to
    ``steer`` (radians from broadside); d_k are the centred element positions."""
    c = _positive("c", c)
    return _element_positions(count, spacing) * np.sin(_finite("steer", steer)) / c


def line_array_factor(theta, count, spacing, frequency, c, weights=None, delays=None) -> np.ndarray:
    """Normalised far-field pattern of a line array of ``count`` point elements.

        AF(theta) = |sum_k w_k exp(i k0 d_k sin(theta) - i w tau_k)| / sum_k |w_k|,

    k0 = w / c, w = 2 pi frequency, d_k = (k - (count-1)/2) spacing the element positions
    along the array (centred; |AF| does not depend on the origin), theta measured from
    broadside (radians), positive towards +d. Uniform weights and zero delays give
    |sin(N u/2) / (N sin(u/2))|, u = k0 spacing sin(theta): 1 at broadside, first null at
    sin(theta) = lambda / (N spacing). Delays from ``steering_delays`` move the main lobe.
    """
    d = _element_positions(count, spacing)
    frequency = _positive("frequency", frequency)
    c = _positive("c", c)
    n = d.size
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=complex)
    tau = np.zeros(n) if delays is None else np.asarray(delays, dtype=float)
    if w.shape != (n,):
        raise SceneError(f"weights must have one entry per element ({n}), got shape {w.shape}.")
    if tau.shape != (n,):
        raise SceneError(f"delays must have one entry per element ({n}), got shape {tau.shape}.")
    norm = np.abs(w).sum()
    if norm == 0.0:
        raise SceneError("weights must not all be zero.")
    omega = 2.0 * np.pi * frequency
    k0 = omega / c
    theta = np.asarray(theta, dtype=float)
    phase = k0 * d * np.sin(theta)[..., None] - omega * tau
    return np.abs(np.sum(w * np.exp(1j * phase), axis=-1)) / norm


# --------------------------------------------------------------------------- normal modes (Pekeris)
#: dB per wavelength -> the loss tangent δ of k = (ω/c)(1 + iδ): δ = A / (40 π log10 e), the
#: convention of RAM and of warpsonar's sediments (docs/media.md).
_DB_PER_WAVELENGTH = 1.0 / (40.0 * math.pi * math.log10(math.e))


def lossy_wavenumber(frequency, c: float, attenuation: float = 0.0) -> complex:
    """k = (ω/c)(1 + iδ), δ = A / (40π log₁₀ e), for A = ``attenuation`` in dB per wavelength.

    A plane wave e^{ikx} (time dependence e^{−iωt}) then loses A dB over one wavelength
    2π/Re k, and c is its phase speed. The convention of RAM and of warpsonar's sediments.
    """
    c = _positive("c", c)
    a = float(attenuation)
    if not (math.isfinite(a) and a >= 0.0):
        raise SceneError(f"attenuation must be a finite number >= 0 (dB per wavelength), got {a!r}.")
    return 2.0 * np.pi * np.asarray(frequency, dtype=float) / c * (1.0 + 1j * a * _DB_PER_WAVELENGTH)


@dataclass(frozen=True)
class PekerisModes:
    """The trapped modes of a Pekeris waveguide at one frequency (``pekeris_modes``).

    Attributes
    ----------
    k : ndarray, complex
        Horizontal wavenumbers kₙ (1/m), mode 1 first (the fastest decay of e^{ikₙx} is Im kₙ).
    gamma1, gamma2 : ndarray, complex
        γ₁ = √(k₁² − kₙ²) in the water, γ₂ = √(kₙ² − k₂²) in the bottom (Re γ₂ > 0).
    norm : ndarray, complex
        Nₙ, the integral ∫ φ²/ρ dz of the unnormalised shape; the modes are φ / √Nₙ.
    depth, rho1, rho2 : float
        D (m), ρ₁ and ρ₂ (kg/m³).
    k1, k2 : complex
        The water's and the bottom's wavenumbers.
    """

    k: np.ndarray
    gamma1: np.ndarray
    gamma2: np.ndarray
    norm: np.ndarray
    depth: float
    rho1: float
    rho2: float
    k1: complex
    k2: complex

    def __len__(self) -> int:
        return len(self.k)

    def shapes(self, z) -> np.ndarray:
        """φₙ(z) for every mode: shape ``(len(self), *np.shape(z))``, normalised ∫ φₙ²/ρ dz = 1."""
        z = np.asarray(z, dtype=float)
        if np.any(z < 0) or not np.all(np.isfinite(z)):
            raise SceneError("z must be finite depths >= 0 (below the surface z = 0), got "
                             f"{z[(z < 0) | ~np.isfinite(z)].ravel()[0]!r}.")
        zz = z.reshape((1,) + z.shape)
        g1 = self.gamma1.reshape((-1,) + (1,) * z.ndim)
        g2 = self.gamma2.reshape(g1.shape)
        amp = 1.0 / np.sqrt(self.norm.reshape(g1.shape))
        water = np.sin(g1 * np.minimum(zz, self.depth))
        below = np.exp(-g2 * np.maximum(zz - self.depth, 0.0))
        return amp * water * below


def _pekeris_function(k, k1, k2, depth, rho1, rho2):
    """f(k) = ρ₁ γ₂ sin γ₁D + ρ₂ γ₁ cos γ₁D and f'(k): the trapped modes are its roots."""
    g1 = np.sqrt(k1 * k1 - k * k + 0j)
    g2 = np.sqrt(k * k - k2 * k2 + 0j)
    s, c = np.sin(g1 * depth), np.cos(g1 * depth)
    d1, d2 = -k / g1, k / g2
    f = rho1 * g2 * s + rho2 * g1 * c
    df = rho1 * (d2 * s + g2 * depth * c * d1) + rho2 * d1 * (c - g1 * depth * s)
    return f, df


def pekeris_modes(frequency: float, depth: float, c1: float, rho1: float, c2: float, rho2: float,
                  attenuation: float = 0.0) -> PekerisModes:
    """Trapped normal modes of the Pekeris waveguide: water over a fluid half-space.

    Water of sound speed c₁ and density ρ₁ fills 0 < z < D under a pressure-release surface
    (p = 0 at z = 0); a fluid (c₂ > c₁, ρ₂, ``attenuation`` A in dB per wavelength) fills z > D.
    With k₁ = ω/c₁ and k₂ = ``lossy_wavenumber(f, c₂, A)``, a mode is

        φ(z) = sin(γ₁ z)                       0 ≤ z ≤ D,    γ₁ = √(k₁² − k²)
        φ(z) = sin(γ₁ D) e^{−γ₂ (z − D)}       z ≥ D,        γ₂ = √(k² − k₂²),  Re γ₂ > 0,

    which satisfies ρ d/dz(ρ⁻¹ dφ/dz) + (k(z)² − k²) φ = 0 and p = 0 at the surface. The
    interface wants φ and ρ⁻¹ dφ/dz continuous at z = D: γ₁ cos(γ₁D)/ρ₁ = −γ₂ sin(γ₁D)/ρ₂, i.e.

        tan(γ₁ D) = −ρ₂ γ₁ / (ρ₁ γ₂),   or   f(k) = ρ₁ γ₂ sin γ₁D + ρ₂ γ₁ cos γ₁D = 0.

    Without loss the roots are real, k₂ < k < k₁: with u = γ₁D ∈ (0, U), U = D√(k₁² − k₂²),
    mode m lies in ((m − ½)π, min(mπ, U)), where f changes sign; they are bracketed and
    solved there (Brent). With loss each root is followed into the complex plane by Newton's
    method on f(k), the loss raised from 0 to A in steps; a mode whose γ₂ turns to
    Re γ₂ ≤ 0 (no longer decaying downwards) is dropped. The modes are normalised with the
    density weight, ∫₀^∞ φₙ φₘ / ρ dz = δₙₘ (without complex conjugation: the lossy operator is
    complex symmetric), by

        Nₙ = [D/2 − sin(2γ₁D)/(4γ₁)] / ρ₁ + sin²(γ₁D) / (2γ₂ρ₂).

    Parameters
    ----------
    frequency : float
        f (Hz).
    depth : float
        D (m).
    c1, rho1 : float
        Water sound speed (m/s) and density (kg/m³).
    c2, rho2 : float
        Bottom sound speed (m/s, above c1: otherwise nothing is trapped) and density.
    attenuation : float
        The bottom's loss A (dB per wavelength, ≥ 0).

    Returns
    -------
    PekerisModes
        kₙ, γ₁, γ₂, Nₙ and the shapes; empty below the first mode's cut-off.
    """
    f = _positive("frequency", frequency)
    depth = _positive("depth", depth)
    c1, rho1 = _positive("c1", c1), _positive("rho1", rho1)
    c2, rho2 = _positive("c2", c2), _positive("rho2", rho2)
    if c2 <= c1:
        raise SceneError(f"c2 = {c2!r} m/s must exceed c1 = {c1!r} m/s: a slower bottom traps no "
                         "modes in the water.")
    k1 = 2.0 * np.pi * f / c1
    k2_real = 2.0 * np.pi * f / c2
    U = depth * math.sqrt(k1 * k1 - k2_real * k2_real)

    def real_f(u):
        return rho2 * u * math.cos(u) + rho1 * math.sqrt(max(U * U - u * u, 0.0)) * math.sin(u)

    roots, m = [], 1
    while (m - 0.5) * np.pi < U:
        lo, hi = (m - 0.5) * np.pi, min(m * np.pi, U)
        if real_f(lo) * real_f(hi) < 0:
            roots.append(brentq(real_f, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps))
        m += 1
    k = np.sqrt(k1 * k1 - (np.array(roots, dtype=float) / depth) ** 2) + 0j
    k2 = complex(lossy_wavenumber(f, c2, attenuation))
    if attenuation > 0 and k.size:
        steps = 16
        for j in range(1, steps + 1):
            k2_j = k2_real * (1.0 + 1j * (k2.imag / k2_real) * j / steps)
            for _ in range(50):
                fk, dfk = _pekeris_function(k, k1, k2_j, depth, rho1, rho2)
                dk = fk / dfk
                k = k - dk
                if np.all(np.abs(dk) <= 1e-15 * np.abs(k)):
                    break
            else:
                raise SceneError("the lossy Pekeris modes did not converge: the attenuation "
                                 f"{attenuation!r} dB per wavelength is beyond this root finder.")
    g1 = np.sqrt(k1 * k1 - k * k + 0j)
    g2 = np.sqrt(k * k - k2 * k2 + 0j)
    keep = g2.real > 0
    k, g1, g2 = k[keep], g1[keep], g2[keep]
    norm = (depth / 2 - np.sin(2 * g1 * depth) / (4 * g1)) / rho1 + np.sin(g1 * depth) ** 2 / (2 * g2 * rho2)
    return PekerisModes(k, g1, g2, norm, depth, rho1, rho2, k1, k2)


def _source_depth(modes: PekerisModes, zs) -> float:
    zs = _finite("zs", zs)
    if not 0.0 < zs < modes.depth:
        raise SceneError(f"zs must lie in the water, 0 < zs < depth = {modes.depth!r}, got {zs!r}.")
    return zs


def pekeris_line_source(frequency, x, zs, zr, depth: float, c1: float, rho1: float, c2: float,
                        rho2: float, attenuation: float = 0.0) -> np.ndarray:
    """The pressure of a 2-D point (3-D line) source in a Pekeris waveguide, by normal modes.

    For p_tt = ρc² ∇·(ρ⁻¹∇p) + s(t) δ(x) δ(z − z_s), the source in the water, the field at
    frequency f per unit source spectrum (P = S(ω) × this; time dependence e^{−iωt}) is

        P(x, z) = 1/(ρ₁ c₁²) Σₙ φₙ(z_s) φₙ(z) · i e^{ikₙ|x|} / (2kₙ),

    with the modes of ``pekeris_modes`` (∫ φₙ²/ρ dz = 1). Derivation: divided by ρc², the
    equation at ω reads ∇·(ρ⁻¹∇P) + (k²/ρ) P = −δ(x) δ(z − z_s)/(ρ₁c₁²); P = Σ aₙ(x) φₙ(z),
    projected on φₘ, gives aₘ'' + kₘ² aₘ = −φₘ(z_s) δ(x)/(ρ₁c₁²), whose outgoing solution is
    the 1-D Green's function i e^{ikₘ|x|}/(2kₘ). The continuous spectrum (the branch cut at
    k₂ and the leaky modes) is left out: it decays with range, so this is the exact field
    many wavelengths from the source (tests/unit/test_pekeris.py measures how many), and it
    is what ``fluid_bottom_2d`` (all of it, lossless) and an FDTD run give there.

    Parameters
    ----------
    frequency : float
        f (Hz).
    x : float or array_like
        Horizontal source–receiver offset (m).
    zs : float
        Source depth (m), in the water.
    zr : float or array_like
        Receiver depth (m), in the water or in the bottom; broadcast against ``x``.
    depth, c1, rho1, c2, rho2, attenuation
        As in ``pekeris_modes``.

    Returns
    -------
    ndarray, complex
        P, of the broadcast shape of ``x`` and ``zr``.
    """
    modes = pekeris_modes(frequency, depth, c1, rho1, c2, rho2, attenuation)
    x = np.abs(np.asarray(x, dtype=float))
    zs = _source_depth(modes, zs)
    x, zr = np.broadcast_arrays(x, np.asarray(zr, dtype=float))
    a = modes.shapes(zs)[:, None] * modes.shapes(zr.ravel())
    k = modes.k[:, None]
    p = np.sum(a * 0.5j * np.exp(1j * k * x.ravel()) / k, axis=0) / (rho1 * c1 * c1)
    return p.reshape(x.shape)[()]


def pekeris_point_source(frequency, r, zs, zr, depth: float, c1: float, rho1: float, c2: float,
                         rho2: float, attenuation: float = 0.0) -> np.ndarray:
    """The pressure of a 3-D point source in a Pekeris waveguide, by normal modes.

    For p_tt = ρc² ∇·(ρ⁻¹∇p) + s(t) δ(x − x_s) in three dimensions, at horizontal range r:

        P(r, z) = 1/(ρ₁ c₁²) Σₙ φₙ(z_s) φₙ(z) · (i/4) H₀⁽¹⁾(kₙ r),

    the same projection as ``pekeris_line_source`` with the 2-D (radial) Green's function. Its
    free-space counterpart is e^{ikR}/(4π c₁² R): a model normalised to e^{ikR}/R (RAM) is
    4π c₁² times this. The line source is this integrated along y: ∫ H₀(kₙ√(x² + y²)) dy =
    2 e^{ikₙ|x|}/kₙ.

    Parameters
    ----------
    frequency : float
        f (Hz).
    r : float or array_like
        Horizontal range (m), > 0.
    zs, zr, depth, c1, rho1, c2, rho2, attenuation
        As in ``pekeris_line_source``.

    Returns
    -------
    ndarray, complex
        P, of the broadcast shape of ``r`` and ``zr``.
    """
    from scipy.special import hankel1

    modes = pekeris_modes(frequency, depth, c1, rho1, c2, rho2, attenuation)
    r = np.asarray(r, dtype=float)
    if np.any(r <= 0) or not np.all(np.isfinite(r)):
        raise SceneError("r must be finite ranges > 0 (the point-source field is singular at r = 0).")
    zs = _source_depth(modes, zs)
    r, zr = np.broadcast_arrays(r, np.asarray(zr, dtype=float))
    a = modes.shapes(zs)[:, None] * modes.shapes(zr.ravel())
    p = np.sum(a * 0.25j * hankel1(0, modes.k[:, None] * r.ravel()), axis=0) / (rho1 * c1 * c1)
    return p.reshape(r.shape)[()]


def fluid_bottom_2d_freq(frequency, x, zs, zr, depth: float, c1: float, rho1: float, c2: float,
                         rho2: float, attenuation: float = 0.0, surface: bool = True,
                         offset: float = 3.0, dk_per: float = 0.2) -> np.ndarray:
    """The exact field of a 2-D point (3-D line) source over a fluid half-space at one real
    frequency, by wavenumber integration along a contour off the real axis.

    The frequency-domain counterpart of ``fluid_bottom_2d``, with a lossy bottom
    (``attenuation`` in dB per wavelength, k₂ = ``lossy_wavenumber``) and all of the spectrum:
    the trapped modes, the leaky modes and the branch cut, so it holds next to the source as
    well as far from it. Per unit source spectrum (time dependence e^{−iωt}),

        P = 1/c₁² [ (i/4) H₀⁽¹⁾(k₁R) + (1/π) ∫₀^∞ (g − g_free)(κ) cos(κx) dκ ],

    g the plane-wave (κ) Green's function of the layered medium (as in ``fluid_bottom_2d``).
    Without loss the trapped modes are poles on the real axis, with loss just above it; the
    integral runs instead along κ(u) = u − iε tanh(u/u₀), u ≥ 0 (u₀ = k₁/10), which leaves the
    poles and the branch cut (first quadrant) above it and, as g is even in κ, is the real-axis
    integral deformed below the poles at +kₙ and above those at −kₙ. ε = ``offset`` / max|x|
    keeps the growth of cos(κx), e^{εx}, below e^{offset}; the step is ``dk_per`` / max|x|,
    ε/15 by default, which resolves the poles (their distance to the path is at least about ε)
    and the oscillation of cos(κx). The trapezoid rule on this smooth integrand converges
    fast: ``tests/unit/test_pekeris.py`` compares it with the mode sum far from the source and
    with ``fluid_bottom_2d``.

    Parameters
    ----------
    frequency : float
        f (Hz).
    x : float or array_like
        Horizontal offsets (m).
    zs : float
        Source depth (m), in the water.
    zr : float or array_like
        Receiver depths (m), in the water; broadcast against ``x``.
    depth, c1, rho1, c2, rho2, attenuation
        As in ``pekeris_modes`` (c₂ may be below c₁ here).
    surface : bool
        A pressure-release surface at z = 0 (the Pekeris waveguide), else water above.
    offset, dk_per : float
        ε · max|x| and the step · max|x| (see above).

    Returns
    -------
    ndarray, complex
        P, of the broadcast shape of ``x`` and ``zr``.
    """
    from scipy.special import hankel1

    f = _positive("frequency", frequency)
    depth = _positive("depth", depth)
    c1, rho1 = _positive("c1", c1), _positive("rho1", rho1)
    c2, rho2 = _positive("c2", c2), _positive("rho2", rho2)
    zs = _finite("zs", zs)
    x, zr = np.broadcast_arrays(np.abs(np.asarray(x, dtype=float)), np.asarray(zr, dtype=float))
    top = 0.0 if surface else -np.inf
    for name, z in (("zs", np.atleast_1d(zs)), ("zr", zr.ravel())):
        if np.any(z <= top) or np.any(z >= depth):
            raise SceneError(f"{name} must lie in the water, {'0 < ' if surface else ''}{name} < "
                             f"depth = {depth!r}, got {z[(z <= top) | (z >= depth)][0]!r}.")
    xmax = max(float(x.max()) if x.size else 0.0, 1.0 / (2 * np.pi * f / c1))
    k1 = 2.0 * np.pi * f / c1
    k2 = complex(lossy_wavenumber(f, c2, attenuation))
    eps = _positive("offset", offset) / xmax
    dk = _positive("dk_per", dk_per) / xmax
    out = np.empty(x.shape, complex)
    flat_x, flat_z, flat = x.ravel(), zr.ravel(), out.reshape(-1)
    for z in np.unique(flat_z):
        dzmin = max(min(z + zs, 2 * depth - z - zs) if surface else 2 * depth - z - zs, 1e-3)
        kmax = max(k1, abs(k2)) * 1.2 + 40.0 / dzmin
        u = np.arange(0.0, kmax + dk, dk)
        u0 = 0.1 * k1
        kappa = u - 1j * eps * np.tanh(u / u0)
        dkappa = 1.0 - 1j * eps / u0 / np.cosh(u / u0) ** 2
        w = np.full(u.size, dk)
        w[0] = dk / 2
        g = _bottom_green_minus_free(kappa, k1, k2, z, zs, depth, rho1, rho2, surface) * dkappa * w
        sel = flat_z == z
        xs = flat_x[sel]
        integral = np.cos(np.outer(xs, kappa)) @ g / np.pi
        R = np.hypot(xs, z - zs)
        flat[sel] = (0.25j * hankel1(0, k1 * R) + integral) / c1 ** 2
    return out[()]


# --------------------------------------------------------------------------- fluid bottom
def rayleigh_reflection(theta, c1: float, rho1: float, c2: float, rho2: float):
    """Plane-wave pressure reflection and transmission coefficients (R, T = 1 + R) of a
    fluid–fluid interface, angle ``theta`` (rad) from the normal, incidence from medium 1:

        R = (Z2 − Z1) / (Z2 + Z1),   Z1 = ρ1 c1 / cos θ1,  Z2 = ρ2 c2 / cos θ2,
        c1 sin θ2 = c2 sin θ1  (cos θ2 imaginary past the critical angle: |R| = 1).

    Water (1500 m/s, 1000 kg/m³) over sand (1700, 1900) at normal incidence: R = 0.3658.
    """
    th = np.asarray(theta, dtype=float)
    s2 = c2 / c1 * np.sin(th) + 0j
    cos2 = np.sqrt(1 - s2 ** 2)
    cos2 = np.where(cos2.imag < 0, -cos2, cos2)          # evanescent: decays downward
    z1, z2 = rho1 * c1 / np.cos(th), rho2 * c2 / cos2
    r = (z2 - z1) / (z2 + z1)
    return r, 1 + r


def _bottom_green_minus_free(kx, k1, k2, z, zs, depth, r1, r2, surface):
    """g − g_free of the plane-wave (kx) decomposition, medium 1 above z = depth."""
    kz = np.sqrt(k1 * k1 - kx * kx + 0j)
    kz = np.where(kz.imag < 0, -kz, kz)
    kz2 = np.sqrt(k2 * k2 - kx * kx + 0j)
    kz2 = np.where(kz2.imag < 0, -kz2, kz2)
    rb = (r2 * kz - r1 * kz2) / (r2 * kz + r1 * kz2)
    zl, zg = min(z, zs), max(z, zs)
    e = lambda d: np.exp(1j * kz * d)        # every exponent below is >= 0: no overflow
    if surface:
        num = e(zl + zg) + rb * (e(2 * depth + zl - zg) + e(2 * depth + zg - zl) - e(2 * depth - zl - zg))
        return num / (2j * kz * (1 + rb * e(2 * depth)))
    return 1j * rb * e(2 * depth - zl - zg) / (2 * kz)


def fluid_bottom_2d(samples, dt: float, x: float, zs: float, zr: float, depth: float,
                    c1: float, rho1: float, c2: float, rho2: float, surface: bool = False,
                    pad: float = 4, alpha_T: float = 20.0, nk_per: float = 8.0,
                    threshold: float = 1e-14) -> np.ndarray:
    """Exact pressure at t_n = n dt of a 2-D point (line) source over a fluid half-space, by
    wavenumber integration at complex frequency (Bouchon & Aki 1977; ported from the
    project's reference ``ref_layered2d.wi_time``).

    Water (c1, ρ1) above z = ``depth``, fluid (c2, ρ2) below; source at depth ``zs``, receiver
    at range ``x`` and depth ``zr``, both in the water; ``surface``: a pressure-release surface
    at z = 0 (a Pekeris waveguide), else free space above. For p_tt − c1² ∇²p = s δ in the water,

        P(ω) = S(ω)/c1² [ (i/4) H0(k1 R) + (1/π) ∫₀^∞ (g − g_free) cos(kx x) dkx ],

    at ω + iα (α = alpha_T / T over the zero-padded window T), the damping undone after the
    inverse FFT; frequencies where |S| < ``threshold`` · max |S| are skipped (the result's
    relative error is of that order). Returns an array of the length of ``samples``.
    """
    from scipy.special import hankel1

    s = _samples(samples)
    dt = _positive("dt", dt)
    n = s.size
    N = _fft_length(n, pad)
    T = N * dt
    alpha = alpha_T / T
    tt = np.arange(N) * dt
    sd = np.zeros(N)
    sd[:n] = s
    Sd = np.fft.rfft(sd * np.exp(-alpha * tt))
    f = np.fft.rfftfreq(N, dt)
    keep = np.abs(Sd) > threshold * np.abs(Sd).max()
    R = math.hypot(x, zr - zs)
    dzmin = max(min(zr + zs, 2 * depth - zr - zs) if surface else 2 * depth - zr - zs, 1e-3)
    H = np.zeros(len(f), complex)
    for i in np.nonzero(keep)[0]:
        w = 2 * np.pi * f[i] + 1j * alpha
        k1, k2 = w / c1, w / c2
        dk = alpha / c1 / nk_per
        kmax = max(k1.real, k2.real) * 1.2 + 40.0 / dzmin
        kx = np.arange(0.0, kmax, dk)
        wts = np.full(len(kx), dk)
        wts[0] = dk / 2
        integral = np.sum(wts * _bottom_green_minus_free(kx, k1, k2, zr, zs, depth, rho1, rho2, surface)
                          * np.cos(kx * x)) / np.pi
        H[i] = (0.25j * hankel1(0, k1 * R) + integral) / c1 ** 2
    p = np.fft.irfft(Sd * np.conj(H), N) * np.exp(alpha * tt)
    return p[:n]


# --------------------------------------------------------------------------- circular cylinder
CYLINDER_FIELDS = ("scattered", "total", "interior")
_CYLINDER_MAX_ORDER = 5000        # the most orders the adaptive series may take


def _cylinder_material(material) -> tuple[str, float, float]:
    """(kind, c1, rho1) of a cylinder's material, as ``Circle.material`` spells it."""
    from warpsonar.scene.media import Fluid

    if isinstance(material, Fluid):
        if material.attenuation != 0.0:
            raise SceneError(
                f"material has attenuation = {material.attenuation:g} dB per wavelength, but the "
                f"cylinder's modal series is for a lossless fluid: give attenuation = 0."
            )
        return "fluid", material.sound_speed, material.density
    if isinstance(material, str) and material in ("rigid", "pressure-release"):
        return material, math.nan, math.nan
    raise SceneError(
        f"material must be 'rigid', 'pressure-release' or a Fluid(sound_speed, density), got "
        f"{material!r}."
    )


def _cylinder_geometry(r, r_s, a, field, kind) -> tuple[float, float, float]:
    a = _positive("a", a)
    r_s = _positive("r_s", r_s)
    if not r_s > a:
        raise SceneError(f"r_s must exceed the cylinder's radius a = {a:g} m (the source lies "
                         f"outside the cylinder), got {r_s!r}.")
    if field not in CYLINDER_FIELDS:
        raise SceneError(f"field must be one of {', '.join(map(repr, CYLINDER_FIELDS))}, got {field!r}.")
    r = float(r)
    if field == "interior":
        if kind != "fluid":
            raise SceneError(f"field = 'interior' needs a fluid cylinder: a {kind} one has no field "
                             f"inside it.")
        if not (math.isfinite(r) and 0.0 <= r <= a):
            raise SceneError(f"r must lie in [0, a = {a:g}] m for field = 'interior', got {r!r}.")
    elif not (math.isfinite(r) and r >= a):
        raise SceneError(f"r must be at least the cylinder's radius a = {a:g} m for field = "
                         f"'{field}' (use field = 'interior' inside a fluid cylinder), got {r!r}.")
    return r, r_s, a


def _cylinder_orders(k, r, r_s, a, kind, k1, q, field, tol, nmax):
    """Coefficients c_n, n = 0 .. n_last, of p = (i/(4c^2)) sum_n eps_n c_n cos(n(theta - pi))
    at one complex wavenumber k (Im k >= 0, physics convention exp(-i w t)).

    Outside (r >= a): c_n = A_n H_n(k r_s) H_n(k r); inside a fluid: c_n = B_n H_n(k r_s) J_n(k1 r),
    with the coefficients of docs/exact.md. ``nmax`` None: adaptive (at least |k a| + 10 + a
    margin, then on until three successive |c_n| fall below ``tol`` times sum |c_m|).
    """
    from scipy.special import hankel1, jv

    ka = k * a
    start = int(np.ceil(abs(ka) + 4.0 * abs(ka) ** (1.0 / 3.0) + 10.0))
    n_hi = start if nmax is None else int(nmax)
    while True:
        n = np.arange(-1, n_hi + 2)
        J, H = jv(n, ka), hankel1(n, ka)
        dJ = 0.5 * (J[:-2] - J[2:])            # J_n' = (J_{n-1} - J_{n+1}) / 2, n = 0 .. n_hi
        dH = 0.5 * (H[:-2] - H[2:])
        J, H = J[1:-1], H[1:-1]
        order = n[1:-1]
        if kind == "rigid":
            A = -dJ / dH
        elif kind == "pressure-release":
            A = -J / H
        else:
            J1 = jv(np.arange(-1, n_hi + 2), k1 * a)
            dJ1 = 0.5 * (J1[:-2] - J1[2:])
            J1 = J1[1:-1]
            D = J1 * dH - q * dJ1 * H
            if field == "interior":
                B = (2j / (np.pi * ka)) / D       # (J H' - J' H) / D: the Wronskian over D
            else:
                A = (q * dJ1 * J - dJ * J1) / D
        with np.errstate(all="ignore"):
            if field == "interior":
                c_n = B * hankel1(order, k * r_s) * jv(order, k1 * r)
            else:
                c_n = A * hankel1(order, k * r_s) * hankel1(order, k * r)
        finite = np.isfinite(c_n)
        if nmax is not None:
            if not finite.all():
                raise SceneError(f"nmax = {nmax} takes the series past the range of double precision "
                                 f"at k a = {abs(ka):.4g}: give a smaller nmax, or None (adaptive).")
            return c_n
        if finite.all():
            scale = np.sum(np.abs(c_n))
            if scale == 0.0 or np.all(np.abs(c_n[-3:]) <= tol * scale):
                return c_n
        if not finite.all() or n_hi >= _CYLINDER_MAX_ORDER:
            raise SceneError(
                f"the cylinder's modal series did not converge within {n_hi} orders at k a = "
                f"{abs(ka):.4g}: move the source (r_s = {r_s:g} m) or the receiver (r = {r:g} m) "
                f"further from the surface r = a = {a:g} m."
            )
        n_hi = min(2 * n_hi, _CYLINDER_MAX_ORDER)


def _cylinder_transfer(k, r, theta, r_s, a, c, rho, kind, c1, rho1, field, tol, nmax):
    """The cylinder's field per unit source spectrum at complex wavenumbers ``k`` (1-D, Im k >= 0,
    exp(-i w t)) and angles ``theta`` (1-D): shape [len(k), len(theta)]."""
    from scipy.special import hankel1

    out = np.zeros((k.size, theta.size), dtype=complex)
    if kind == "fluid":
        q = rho * c / (rho1 * c1)
    else:
        q = math.nan
    for i, ki in enumerate(k):
        c_n = _cylinder_orders(ki, r, r_s, a, kind, ki * c / c1 if kind == "fluid" else None, q,
                               field, tol, nmax)
        n = np.arange(c_n.size)
        weights = np.where(n == 0, 1.0, 2.0) * (-1.0) ** n * c_n        # cos(n (theta - pi))
        out[i] = 0.25j / (c * c) * (np.cos(np.outer(theta, n)) @ weights)
    if field == "total":
        R = np.sqrt(r * r + r_s * r_s + 2.0 * r * r_s * np.cos(theta))
        if np.any(R <= 1e-12 * r_s):
            raise SceneError("the receiver coincides with the source (r = r_s, theta = pi), where "
                             "the 2-D field is singular: move it off.")
        out += 0.25j / (c * c) * hankel1(0, np.outer(k, R))
    return out


def _cylinder_args(r, theta, r_s, a, c, rho, material, field, tol, nmax):
    kind, c1, rho1 = _cylinder_material(material)
    r, r_s, a = _cylinder_geometry(r, r_s, a, field, kind)
    c = _positive("c", c)
    rho = _positive("rho", rho)
    theta = np.asarray(theta, dtype=float)
    if theta.ndim > 1 or not np.all(np.isfinite(theta)):
        raise SceneError(f"theta must be a finite angle (rad) or a 1-D array of them, got shape "
                         f"{theta.shape}.")
    tol = _positive("tol", tol)
    if nmax is not None and (isinstance(nmax, bool) or int(nmax) != nmax or nmax < 0):
        raise SceneError(f"nmax must be None (adaptive) or an integer >= 0, got {nmax!r}.")
    return r, theta, r_s, a, c, rho, kind, c1, rho1


def cylinder_green_2d_freq(frequency, r: float, theta, r_s: float, a: float, c: float,
                           rho: float = 1000.0, material="rigid", *, field: str = "scattered",
                           tol: float = 1e-13, nmax=None) -> np.ndarray:
    """The field of a 2-D point (line) source scattered by a circular cylinder, exp(-i w t).

    The cylinder of radius ``a`` is centred at the origin in a fluid (``c``, ``rho``); the source
    lies at distance ``r_s`` from the centre, the receiver at (``r``, ``theta``), theta measured
    at the centre from the forward direction (away from the source): theta = pi is
    backscatter, the receiver between the cylinder and the source. With the normalisation of
    ``green_2d_freq`` (p_tt - c^2 lap(p) = s delta, G = (i/(4 c^2)) H0^(1)(k R)) and the
    addition theorem H0(k R) = sum_n J_n(k r_<) H_n(k r_>) e^{i n (theta - theta_s)}:

        p_sc(r, theta) = (i/(4 c^2)) sum_n A_n H_n(k r_s) H_n(k r) e^{i n (theta - pi)},   r >= a,

    A_n = -J_n'(ka)/H_n'(ka) (rigid, dp/dr = 0 on r = a), -J_n(ka)/H_n(ka) (pressure release,
    p = 0), and for a fluid (c1, rho1), k1 = w / c1, q = rho c / (rho1 c1), from the continuity
    of p and (1/rho) dp/dr:

        A_n = (q J_n'(k1 a) J_n(ka) - J_n'(ka) J_n(k1 a)) / D_n,
        D_n = J_n(k1 a) H_n'(ka) - q J_n'(k1 a) H_n(ka),

    and inside p = (i/(4 c^2)) sum_n B_n H_n(k r_s) J_n(k1 r) e^{i n (theta - pi)},
    B_n = (2i / (pi k a)) / D_n. H_n is H_n^(1). The orders run adaptively from n = 0 to at
    least |k a| + 4 |k a|^(1/3) + 10 and on until three successive terms are below ``tol``
    times the sum of the magnitudes.

    Parameters
    ----------
    frequency
        f (Hz), > 0; scalar or 1-D.
    r
        Receiver's distance from the centre (m): >= a, or in [0, a] with ``field="interior"``.
    theta
        Receiver's angle (rad) from the forward direction; scalar or 1-D.
    r_s
        Source's distance from the centre (m), > a.
    a
        The cylinder's radius (m).
    c, rho
        The surrounding fluid's sound speed (m/s) and density (kg/m³).
    material
        ``"rigid"``, ``"pressure-release"`` or a ``warpsonar.scene.Fluid`` (lossless), as
        ``Circle.material`` takes it.
    field
        ``"scattered"`` (the total minus the incident field, r >= a), ``"total"`` (the
        incident field (i/(4 c^2)) H0^(1)(k R) added, r >= a) or ``"interior"`` (the field
        inside a fluid cylinder, r <= a).
    tol
        Relative size of the last terms kept by the adaptive truncation.
    nmax
        None (adaptive), or exactly the orders |n| <= nmax.

    Returns
    -------
    numpy.ndarray
        Complex, of shape ``(*frequency.shape, *theta.shape)``.
    """
    r, th, r_s, a, c, rho, kind, c1, rho1 = _cylinder_args(r, theta, r_s, a, c, rho, material,
                                                           field, tol, nmax)
    f = np.asarray(frequency, dtype=float)
    if f.ndim > 1 or not np.all(np.isfinite(f) & (f > 0)):
        raise SceneError(f"frequency must be a finite number > 0 (Hz) or a 1-D array of them, got "
                         f"{frequency!r}.")
    k = 2.0 * np.pi * np.atleast_1d(f) / c
    out = _cylinder_transfer(k.astype(complex), r, np.atleast_1d(th), r_s, a, c, rho, kind, c1, rho1,
                             field, tol, nmax)
    return out.reshape(f.shape + th.shape)


def cylinder_2d(samples, dt: float, r: float, theta, r_s: float, a: float, c: float,
                rho: float = 1000.0, material="rigid", *, field: str = "scattered", pad: float = 4,
                alpha_T: float = 25.0, threshold: float = 1e-10, tol: float = 1e-13) -> np.ndarray:
    """Exact pressure at t_n = n dt of a 2-D point (line) source and a circular cylinder, from
    samples s(t_n) by FFT: the time-domain form of ``cylinder_green_2d_freq``.

    As in ``free_field_2d_freq`` the samples are zero-padded, damped by exp(-alpha t) and
    transformed at the complex frequency w - i alpha, alpha = alpha_T / (N dt); the series is
    evaluated there (k = (w + i alpha) / c in the exp(-i w t) convention, conjugated into
    numpy's); frequencies where |S| < ``threshold`` max |S| are skipped (the result's relative
    error is of that order; each frequency costs a series of about |k a| + 10 orders), and the
    damping is undone after the inverse transform.

    Parameters
    ----------
    samples
        s(n dt), n = 0 .. len-1 (s vanishes before t = 0).
    dt
        Sample interval (s).
    r, theta, r_s, a, c, rho, material, field, tol
        As in ``cylinder_green_2d_freq``; ``theta`` a scalar or 1-D array.
    pad, alpha_T
        Zero-padding factor (>= 1) and the damping exponent over the padded window.
    threshold
        Relative spectral level below which frequencies are skipped, in (0, 1).

    Returns
    -------
    numpy.ndarray
        float64, of the length of ``samples``; ``[len(theta), len(samples)]`` for a 1-D theta.
    """
    r, th, r_s, a, c, rho, kind, c1, rho1 = _cylinder_args(r, theta, r_s, a, c, rho, material,
                                                           field, tol, None)
    s = _samples(samples)
    dt = _positive("dt", dt)
    threshold = float(threshold)
    if not 0.0 < threshold < 1.0:
        raise SceneError(f"threshold must lie in (0, 1), got {threshold!r}.")
    S, w, tt, alpha, N = _damped_spectrum(s, dt, pad, alpha_T)
    thetas = np.atleast_1d(th)
    P = np.zeros((w.size, thetas.size), dtype=complex)
    peak = np.abs(S).max()
    keep = np.nonzero(np.abs(S) > threshold * peak)[0] if peak > 0 else np.array([], dtype=int)
    if keep.size:
        k = np.conj(w[keep]) / c                      # (2 pi f + i alpha) / c: Im k > 0
        H = _cylinder_transfer(k, r, thetas, r_s, a, c, rho, kind, c1, rho1, field, tol, None)
        P[keep] = S[keep, None] * np.conj(H)
    p = np.fft.irfft(P, N, axis=0) * np.exp(alpha * tt)[:, None]
    p = p[: s.size].T
    return p.reshape(th.shape + (s.size,))
