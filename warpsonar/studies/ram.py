"""Collins' RAM (the parabolic-equation model, through its Python port ``pyram``) as a reference.

RAM computes the field of a harmonic **point source** in cylindrical geometry, one-way (no
backscatter), by a split-step Padé solution of the wide-angle parabolic equation (Collins
1993). A 2-D warpsonar run is a **line source**. Two ways lead from one to the other:

* ``line_source_from_point`` — superpose RAM's point sources along the line, y:
  p_line(x, z) = ∫ p_point(√(x² + y²), z) dy. Exact where the medium does not vary along any
  of those paths (a range-independent medium), whatever the model of p_point.
* ``ram_field(..., geometry="line")`` — RAM in plane geometry: the same marching of the
  envelope ψ, with p = ψ e^{ik₀x} instead of ψ e^{ik₀r}/√r, started by the line source's
  self-starter, (1 + X)^{−1/2} where the point source has (1 + X)^{−1/4} (the per-mode factor
  between i e^{ikₙx}/(2kₙ) and (i/4) H₀(kₙr) ≈ (i/4) √(2/(πkₙr)) e^{i(kₙr − π/4)}). This holds
  for a range-dependent medium too, when it varies with x only (a line source parallel to the
  apex of a wedge), as in a 2-D run.

Both give the pressure per unit source spectrum in warpsonar's normalisation (p_tt =
ρc² ∇·(ρ⁻¹∇p) + s δ, time dependence e^{−iωt}), comparable with
``warpsonar.studies.exact.pekeris_line_source`` and ``warpsonar.processing.transfer_function``.
RAM normalises a point source to e^{ikR}/R in free space and drops the constant phase
e^{iπ/4} of the far-field Hankel function; ``ram_field`` restores both.

``pyram`` (PyPI, BSD) is an optional dependency (``pip install warpsonar[test]`` or
``[bench]``); it changes some of its caller's arrays in place, so ``ram_field`` hands it
copies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from warpsonar.errors import SceneError

__all__ = ["RamField", "line_source_from_point", "ram_field"]

_GEOMETRIES = ("point", "line")


def _pyram():
    try:
        from pyram.PyRAM import PyRAM
    except ImportError:
        raise SceneError("ram_field needs the optional package pyram: pip install pyram (or "
                         "warpsonar[test])") from None
    return PyRAM


def _line_source_ram(base):
    """PyRAM with the line source's self-starter: (1 + X)^(−1/2) for the point's (1 + X)^(−1/4)."""

    class LineSourceRAM(base):
        @staticmethod
        def deriv(n, sig, alp, dg, dh1, dh2, dh3, _bin, nu):
            # epade(ip=2), the self-starter, asks for the operator (1 − X)² (1 + X)^alp e^{iσ(√(1+X) − 1)}
            # with alp = −1/4; the line source needs −1/2. Propagation (ip=1, alp = 0) is unchanged.
            return base.deriv(n, sig, -0.5 if alp == -0.25 else alp, dg, dh1, dh2, dh3, _bin, nu)

    return LineSourceRAM


def _positive(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SceneError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise SceneError(f"{name} = {value!r} must be a finite number > 0")
    return v


@dataclass(frozen=True)
class RamField:
    """A RAM solution on its grid, per unit source spectrum (warpsonar's normalisation).

    Attributes
    ----------
    frequency : float
        f (Hz).
    geometry : str
        "point" (cylindrical, a 3-D point source) or "line" (plane, a 2-D source).
    ranges : ndarray
        [n_r] r or x of the grid (m), from dr.
    depths : ndarray
        [n_z] z of the grid (m), from 0 (the surface, p = 0).
    envelope : ndarray, complex
        [n_z, n_r] ψ: the pressure is P = ψ e^{ik₀r}/√r (point) or ψ e^{ik₀x} (line).
    k0 : float
        RAM's reference wavenumber ω/c₀ (1/m).
    """

    frequency: float
    geometry: str
    ranges: np.ndarray
    depths: np.ndarray
    envelope: np.ndarray
    k0: float

    @property
    def pressure(self) -> np.ndarray:
        """P on the grid: [n_z, n_r], complex."""
        return self.envelope * self._carrier(self.ranges)[None, :]

    def _carrier(self, r):
        r = np.asarray(r, dtype=float)
        wave = np.exp(1j * self.k0 * r)
        return wave / np.sqrt(r) if self.geometry == "point" else wave

    def at(self, r, z) -> np.ndarray:
        """P at ranges ``r`` and depths ``z`` (broadcast), by cubic splines of the envelope ψ.

        ψ varies on the scale of the modes' beating, 2π/|kₙ − k₀|, not of the wavelength, so
        the splines are accurate on RAM's grids. Ranges must lie within the grid's.
        """
        r, z = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(z, dtype=float))
        lo, hi = self.ranges[0], self.ranges[-1]
        if r.size and (r.min() < lo or r.max() > hi):
            raise SceneError(f"r must lie within RAM's grid, {lo:g} to {hi:g} m, got "
                             f"{r.min():g} to {r.max():g} m")
        if z.size and (z.min() < 0 or z.max() > self.depths[-1]):
            raise SceneError(f"z must lie within RAM's output depths, 0 to {self.depths[-1]:g} m")
        out = np.empty(r.shape, complex)
        for zi in np.unique(z):
            column = self._depth_row(zi)
            mask = z == zi
            spline = CubicSpline(self.ranges, column)
            out[mask] = spline(r[mask]) * self._carrier(r[mask])
        return out

    def _depth_row(self, z: float) -> np.ndarray:
        j = np.searchsorted(self.depths, z)
        dz = self.depths[1] - self.depths[0]
        for i in (j - 1, j):
            if 0 <= i < self.depths.size and abs(self.depths[i] - z) <= 1e-9 * dz:
                return self.envelope[i]
        lo = max(0, min(j - 3, self.depths.size - 6))
        rows = slice(lo, lo + 6)
        return CubicSpline(self.depths[rows], self.envelope[rows], axis=0)(z)


def ram_field(frequency, source_depth, max_range, *, bathymetry, bottom_speed, bottom_density,
              bottom_attenuation=0.0, sound_speed=1500.0, water_density=1000.0,
              geometry: str = "point", dr=None, dz=None, max_depth=None, pade: int = 8,
              c0=None) -> RamField:
    """Run RAM (``pyram``) and return its field per unit source spectrum.

    Parameters
    ----------
    frequency : float
        f (Hz).
    source_depth : float
        z_s (m); best a multiple of ``dz`` (RAM spreads a source between two nodes).
    max_range : float
        The last range (m).
    bathymetry : float or (ranges, depths)
        The water depth (m): one number, or the seabed z_b(r) as two arrays, interpolated
        linearly (RAM puts the seabed on the depth node below it: a staircase of ``dz``).
    bottom_speed, bottom_density, bottom_attenuation : float
        The bottom half-space: m/s, kg/m³ and dB per wavelength (RAM's k = (ω/c)(1 + iA/(40π
        log₁₀e)), as ``warpsonar.studies.exact.lossy_wavenumber``).
    sound_speed : float or (depths, speeds)
        The water's sound speed (m/s), uniform or a profile c(z).
    water_density : float
        ρ₁ (kg/m³); RAM sees the ratio ρ₂/ρ₁.
    geometry : {"point", "line"}
        A point source in cylindrical geometry (RAM's own), or a line source in plane geometry.
    dr, dz : float
        Range and depth steps (m); default λ/4 and λ/50 at 1500 m/s.
    max_depth : float
        The deepest output depth (m); default the deepest seabed point.
    pade : int
        Number of Padé terms.
    c0 : float
        RAM's reference sound speed (m/s); default the water's mean.

    Returns
    -------
    RamField
    """
    geometry = str(geometry)
    if geometry not in _GEOMETRIES:
        raise SceneError(f"geometry = {geometry!r} must be 'point' or 'line'")
    base = _pyram()
    f = _positive("frequency", frequency)
    zs = _positive("source_depth", source_depth)
    rmax = _positive("max_range", max_range)
    lam = 1500.0 / f
    dr = lam / 4 if dr is None else _positive("dr", dr)
    dz = lam / 50 if dz is None else _positive("dz", dz)
    if np.ndim(bathymetry) == 0:
        rbzb = np.array([[0.0, _positive("bathymetry", bathymetry)]])
    else:
        rb, zb = (np.array(a, dtype=float) for a in bathymetry)
        if rb.shape != zb.shape or rb.ndim != 1 or rb.size < 1 or np.any(zb < 0) or not zb.max() > 0:
            raise SceneError("bathymetry must be a depth (m) or two equal 1-D arrays (ranges, "
                             "depths), the depths >= 0 and not all 0")
        rbzb = np.stack([rb, zb], axis=1)
    deepest = float(rbzb[:, 1].max())
    if not zs < float(rbzb[0, 1]):
        raise SceneError(f"source_depth = {zs:g} m must lie in the water (above the seabed at "
                         f"{rbzb[0, 1]:g} m)")
    if np.ndim(sound_speed) == 0:
        z_ss = np.array([0.0, deepest])
        cw = np.full((2, 1), _positive("sound_speed", sound_speed))
    else:
        z_ss, c_ss = (np.array(a, dtype=float) for a in sound_speed)
        if z_ss.shape != c_ss.shape or z_ss.ndim != 1 or z_ss.size < 2 or np.any(c_ss <= 0):
            raise SceneError("sound_speed must be a speed (m/s) or two equal 1-D arrays "
                             "(depths, speeds) of at least two points, the speeds > 0")
        if z_ss[-1] < deepest:
            z_ss = np.append(z_ss, deepest)
            c_ss = np.append(c_ss, c_ss[-1])
        cw = c_ss[:, None]
    ratio = _positive("bottom_density", bottom_density) / _positive("water_density", water_density)
    attenuation = float(bottom_attenuation)
    if not (math.isfinite(attenuation) and attenuation >= 0):
        raise SceneError(f"bottom_attenuation = {bottom_attenuation!r} must be a number >= 0 "
                         f"(dB per wavelength)")
    kwargs = dict(rmax=rmax + dr, dr=dr, dz=dz, np=int(pade), ndr=1, ndz=1,
                  zmplt=deepest if max_depth is None else _positive("max_depth", max_depth))
    if c0 is not None:
        kwargs["c0"] = _positive("c0", c0)
    model = (_line_source_ram(base) if geometry == "line" else base)(
        f, zs, zs, z_ss.copy(), np.array([0.0]), cw.copy(), np.array([0.0]), np.array([0.0]),
        np.array([[_positive("bottom_speed", bottom_speed)]]), np.array([[ratio]]),
        np.array([[attenuation]]), rbzb.copy(), **kwargs)
    out = model.run()
    c_source = float(np.interp(zs, z_ss, cw[:, 0]))
    k0 = 2 * np.pi * f / float(out["c0"])
    if geometry == "point":
        # RAM: ψ ~ √(2π/k₀) (1+X)^(−1/4) e^{ik₀r(√(1+X) − 1)} δ, the far field of e^{ikR}/R without
        # its phase e^{iπ/4}; warpsonar's point source is e^{ikR}/(4π c² R)
        scale = np.exp(0.25j * np.pi) / (4 * np.pi * c_source ** 2)
    else:
        # the same starter with (1+X)^(−1/2) is √(2π/k₀) k₀ (2/i) times the 1-D Green's
        # function sum i e^{ikₙx}/(2kₙ) / (ρ₁c²) = (i/(2k₀c²)) (1+X)^(−1/2) e^{ik₀x√(1+X)} δ
        scale = 1j / (2 * c_source ** 2 * math.sqrt(2 * np.pi * k0))
    envelope = np.vstack([np.zeros((1, out["CP Grid"].shape[1])), out["CP Grid"]]) * scale
    depths = np.concatenate([[0.0], out["Depths"]])
    return RamField(frequency=f, geometry=geometry, ranges=np.asarray(out["Ranges"], float),
                    depths=depths, envelope=envelope, k0=k0)


def line_source_from_point(point, x, z, *, y_max=None, dy=None, taper: float = 0.5,
                           wavenumber=None) -> np.ndarray:
    """The field of a line source along y, ∫ p_point(√(x² + y²), z) dy, from a point source's.

    The integral runs over −y_max < y < y_max (twice the half), by Simpson's rule, with a
    cos² taper over its outer ``taper`` fraction: the integrand oscillates as e^{iky}/√y and
    converges only conditionally, and the smooth taper removes the truncation's end
    contribution: the Pekeris point-source mode sum, so summed, is the line-source mode sum
    to 1e-6 (``tests/unit/test_pekeris.py``). Exact for a range-independent medium.

    Parameters
    ----------
    point : callable
        p_point(r, z) for arrays r (m) and depths z (broadcast), per unit source spectrum
        (``RamField.at`` of a point field, or ``warpsonar.studies.exact.pekeris_point_source``
        with its arguments bound).
    x : float or array_like
        Offsets from the line (m), > 0.
    z : float or array_like
        Depths (m), broadcast against ``x``.
    y_max : float
        Half-length of the line (m); ``point`` must reach √(max(x)² + y_max²).
    dy : float
        Step along y (m).
    taper : float
        The tapered fraction of [0, y_max], in (0, 1].
    wavenumber : float
        k (1/m) of the water, to size what is not given: y_max = max(3 max(x), 300 λ) and
        dy = λ/20, λ = 2π/k.

    Returns
    -------
    ndarray, complex
        The line source's field, of the broadcast shape of ``x`` and ``z``.
    """
    x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
    if x.size and np.any(x <= 0):
        raise SceneError("x must be offsets > 0 from the line (m)")
    if (y_max is None or dy is None) and wavenumber is None:
        raise SceneError("line_source_from_point needs y_max and dy, or the wavenumber to size them")
    lam = None if wavenumber is None else 2 * np.pi / _positive("wavenumber", wavenumber)
    y_max = max(3 * float(x.max()), 300 * lam) if y_max is None else _positive("y_max", y_max)
    dy = lam / 20 if dy is None else _positive("dy", dy)
    taper = float(taper)
    if not 0 < taper <= 1:
        raise SceneError(f"taper = {taper!r} must lie in (0, 1]")
    n = 2 * int(math.ceil(y_max / dy / 2)) + 1           # odd: Simpson's rule
    y = np.linspace(0.0, y_max, n)
    start = (1 - taper) * y_max
    w = np.where(y < start, 1.0, np.cos(0.5 * np.pi * (y - start) / (y_max - start)) ** 2)
    h = y[1] - y[0]
    simpson = np.ones(n)
    simpson[1:-1:2], simpson[2:-1:2] = 4.0, 2.0
    weights = 2 * w * simpson * h / 3                     # both halves of the line
    out = np.empty(x.shape, complex)
    flat_x, flat_z, flat = x.ravel(), z.ravel(), out.reshape(-1)
    for i in range(flat_x.size):
        r = np.hypot(flat_x[i], y)
        flat[i] = np.sum(weights * point(r, np.full_like(r, flat_z[i])))
    return out
