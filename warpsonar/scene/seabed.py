"""Seabed shapes: flat, piecewise linear, from a file, or a fractal rough surface (numpy only).

A seabed is a depth z_b(x) (m, positive down); the water lies above it. Every shape is a frozen
dataclass that validates on construction and evaluates ``depth(x)`` for an array of ranges.

The fractal surface is fractional Brownian motion made by spectral synthesis (Voss 1985;
Saupe 1988), the model Fox & Hayes (1985) and Malinverno (1990) found to fit seabeds from
centimetre to kilometre scales: a profile of fractal dimension D (1 < D < 2) has the power
spectrum

    P(k) ∝ (k² + k₀²)^(−β/2),   β = 5 − 2D   (Hurst exponent H = 2 − D, β = 2H + 1),

flat below the outer scale's wavenumber k₀ = 2π / outer_scale and a power law above it.
Random Fourier coefficients with that spectrum are drawn from a seeded generator (numpy's
PCG64: the same seed gives the same profile on every machine), transformed to a profile on a
fixed grid of ``points`` nodes over the seabed's range (independent of the simulation grid),
and scaled to the requested rms height.
"""

from __future__ import annotations

import csv
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from warpsonar.checks import check_integer, check_number, key_name, set_field
from warpsonar.errors import SceneError


class Seabed:
    """A seabed depth z_b(x) in m; ``depth(x)`` for an array of ranges x (m)."""

    def depth(self, x) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class FlatSeabed(Seabed):
    """z_b(x) = ``depth_m`` (m; the scene file's ``depth``)."""

    depth_m: float

    def __post_init__(self):
        set_field(self, "depth_m", check_number(self.depth_m, key_name(self, "depth"), "m"))

    def depth(self, x) -> np.ndarray:
        return np.full(np.shape(x), self.depth_m, dtype=np.float64)

    def describe(self) -> str:
        return f"flat seabed at {self.depth_m:g} m"


@dataclass(frozen=True)
class ProfileSeabed(Seabed):
    """Piecewise linear through the points (x[k], z[k]), constant beyond the ends.

    Attributes
    ----------
    x
        Ranges (m), strictly increasing, at least 2.
    z
        Depths (m), one per range.
    source
        The file it came from, if any.
    """

    x: tuple[float, ...]
    z: tuple[float, ...]
    source: str = ""

    def __post_init__(self):
        x = np.asarray(self.x, dtype=np.float64)
        z = np.asarray(self.z, dtype=np.float64)
        xk, zk = key_name(self, "x"), key_name(self, "z")
        if x.ndim != 1 or x.size < 2 or z.shape != x.shape:
            raise SceneError(f"{xk} and {zk} must be lists of the same length, at least 2 points, got "
                             f"{x.size} and {z.size}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise SceneError(f"{xk} and {zk} must be finite numbers in m")
        bad = np.nonzero(np.diff(x) <= 0)[0]
        if bad.size:
            i = int(bad[0]) + 1
            raise SceneError(f"{xk}[{i}] = {x[i]:g} m must be greater than {xk}[{i - 1}] = {x[i - 1]:g} m")
        set_field(self, "x", tuple(float(v) for v in x))
        set_field(self, "z", tuple(float(v) for v in z))

    @classmethod
    def from_csv(cls, path) -> "ProfileSeabed":
        """A profile read from a CSV file of two columns x, z in m (a header line is allowed).

        Raises
        ------
        SceneError
            When the file cannot be read or its columns are not numbers.
        """
        path = pathlib.Path(path)
        try:
            rows = [r for r in csv.reader(path.read_text().splitlines()) if r and not r[0].startswith("#")]
        except OSError as exc:
            raise SceneError(f"seabed profile file '{path}' cannot be read: {exc.strerror}") from None
        try:
            start = 0 if _is_number(rows[0][0]) else 1
            data = np.array([[float(v) for v in r[:2]] for r in rows[start:]])
        except (ValueError, IndexError):
            raise SceneError(f"seabed profile file '{path}' must have two numeric columns x, z (m)") from None
        return cls(x=tuple(data[:, 0]), z=tuple(data[:, 1]), source=str(path))

    def depth(self, x) -> np.ndarray:
        return np.interp(np.asarray(x, dtype=np.float64), self.x, self.z)

    def describe(self) -> str:
        where = f" from {self.source}" if self.source else ""
        return f"piecewise-linear seabed{where}, {len(self.x)} points, z = {min(self.z):g} to {max(self.z):g} m"


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class FractalSeabed(Seabed):
    """A fractal rough seabed: mean depth plus fractional Brownian motion (module docstring).

    Attributes
    ----------
    mean_depth
        m (the scene file's ``depth``).
    dimension
        D, in (1, 2).
    rms
        Height (m).
    outer_scale
        m, above which the profile stops growing rougher.
    x_range
        (x0, x1) in m: the profile is made on ``points`` nodes over it and interpolated
        linearly between them.
    seed
        Of the random generator (≥ 0): the same seed gives the same profile.
    points
        Nodes of the profile, at least 16.
    """

    mean_depth: float
    dimension: float
    rms: float
    outer_scale: float
    x_range: tuple[float, float]
    seed: int = 0
    points: int = 4096
    _profile: np.ndarray = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        set_field(self, "mean_depth", check_number(self.mean_depth, key_name(self, "depth"), "m"))
        d = check_number(self.dimension, key_name(self, "dimension"), None)
        if not 1.0 < d < 2.0:
            raise SceneError(f"{key_name(self, 'dimension')} = {d:g} must be between 1 and 2 (a profile's "
                             f"fractal dimension; natural seabeds are about 1.2 to 1.6)")
        set_field(self, "dimension", d)
        set_field(self, "rms", check_number(self.rms, key_name(self, "rms"), "m", nonnegative=True))
        set_field(self, "outer_scale", check_number(self.outer_scale, key_name(self, "outer_scale"), "m",
                                                    positive=True))
        set_field(self, "seed", check_integer(self.seed, key_name(self, "seed"), minimum=0))
        set_field(self, "points", check_integer(self.points, key_name(self, "points"), minimum=16))
        x0, x1 = (float(v) for v in self.x_range)
        if not x1 > x0:
            raise SceneError(f"{key_name(self, 'x_range')} = [{x0:g}, {x1:g}] must be increasing (m)")
        set_field(self, "x_range", (x0, x1))
        set_field(self, "_profile", fractal_profile(self.points, (x1 - x0) / (self.points - 1), d, self.rms,
                                                    self.outer_scale, self.seed))

    @property
    def nodes(self) -> np.ndarray:
        """The ranges of the profile's own nodes (m)."""
        return np.linspace(self.x_range[0], self.x_range[1], self.points)

    @property
    def heights(self) -> np.ndarray:
        """The roughness at ``nodes`` (m, zero mean); the depth is ``mean_depth + heights``."""
        return self._profile.copy()

    def depth(self, x) -> np.ndarray:
        return self.mean_depth + np.interp(np.asarray(x, dtype=np.float64), self.nodes, self._profile)

    def describe(self) -> str:
        return (f"fractal seabed at {self.mean_depth:g} m: dimension {self.dimension:g}, rms {self.rms:g} m, "
                f"outer scale {self.outer_scale:g} m, seed {self.seed}")


def spectral_exponent(dimension: float) -> float:
    """β = 5 − 2D: the power-law exponent of a profile's spectrum for fractal dimension D."""
    return 5.0 - 2.0 * dimension


def fractal_profile(n: int, dx: float, dimension: float, rms: float, outer_scale: float,
                    seed: int) -> np.ndarray:
    """n heights (zero mean, rms ``rms``) of fBm with fractal dimension D, spacing dx (m).

    Synthesised on a periodic grid twice as long as the profile (the second half is dropped,
    so the profile does not wrap onto itself), with P(k) ∝ (k² + k₀²)^(−β/2).

    Parameters
    ----------
    n
        Number of heights.
    dx
        Their spacing (m).
    dimension
        D, in (1, 2).
    rms
        Height (m).
    outer_scale
        m; k₀ = 2π / outer_scale.
    seed
        Of numpy's PCG64 generator.

    Returns
    -------
    numpy.ndarray
        The n heights (m).
    """
    m = 1 << int(math.ceil(math.log2(2 * n)))
    k = 2 * np.pi * np.fft.rfftfreq(m, dx)
    k0 = 2 * np.pi / outer_scale
    amp = (k ** 2 + k0 ** 2) ** (-spectral_exponent(dimension) / 4)     # sqrt of the spectrum
    amp[0] = 0.0                                                       # zero mean
    rng = np.random.Generator(np.random.PCG64(seed))
    coef = amp * (rng.standard_normal(k.size) + 1j * rng.standard_normal(k.size))
    h = np.fft.irfft(coef, m)[:n]
    h = h - h.mean()
    s = np.sqrt(np.mean(h ** 2))
    return h * (rms / s) if s > 0 and rms > 0 else np.zeros(n)


def measured_dimension(profiles: np.ndarray, dx: float, k_band: tuple[float, float]) -> float:
    """Fractal dimension from the mean periodogram of an ensemble of profiles.

    A least-squares fit of log P against log k over ``k_band``, D = (5 − β) / 2.

    Parameters
    ----------
    profiles
        Heights, shape [n_profiles, n].
    dx
        Their spacing (m).
    k_band
        (k_low, k_high) in rad/m.
    """
    p = np.atleast_2d(profiles)
    n = p.shape[1]
    w = np.hanning(n)
    spec = np.mean(np.abs(np.fft.rfft((p - p.mean(axis=1, keepdims=True)) * w, axis=1)) ** 2, axis=0)
    k = 2 * np.pi * np.fft.rfftfreq(n, dx)
    sel = (k >= k_band[0]) & (k <= k_band[1])
    slope = np.polyfit(np.log(k[sel]), np.log(spec[sel]), 1)[0]
    return (5.0 + slope) / 2.0
