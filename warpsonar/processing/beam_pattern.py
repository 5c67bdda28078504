"""Beam patterns: measured from simulated traces, analytic for a line array, and their figures
(main-lobe direction, −3 dB width, first side-lobe level).

Angles are in degrees, with the convention of ``warpsonar.processing.beamform``: the
direction ``(cos θ, sin θ)`` in (x, z), θ = 0 along +x, positive downwards (towards +z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpsonar.studies import exact
from warpsonar.errors import SceneError
from warpsonar.processing._arguments import (check_integer, check_number, check_string, element_positions,
                                             element_weights, real_array, sample_rate, time_axis)
from warpsonar.processing.envelope import envelope

__all__ = [
    "BeamPattern",
    "MainLobe",
    "PatternFigures",
    "SideLobes",
    "array_factor_db",
    "beam_pattern",
    "first_side_lobes",
    "main_lobe",
    "measure_pattern",
    "point_angles",
]

_MEASURES = ("energy", "peak")
_FLOOR_DB = -300.0


@dataclass(frozen=True, eq=False)
class BeamPattern:
    """A measured pattern: ``level_db[j]`` at ``angles[j]``.

    Attributes
    ----------
    angles
        Degrees.
    level_db
        dB relative to the largest.
    measure
        "energy" or "peak" (see ``beam_pattern``).
    """

    angles: np.ndarray
    level_db: np.ndarray
    measure: str


@dataclass(frozen=True)
class MainLobe:
    """The main lobe; its ``width`` is ``right − left``.

    Attributes
    ----------
    direction
        Degrees, parabolic interpolation of the peak.
    peak_db
        The peak level (dB).
    left
        The angle (degrees) left of the peak where the pattern has fallen ``drop_db`` below
        it (linear interpolation in dB).
    right
        The same angle right of the peak.
    drop_db
        dB.
    """

    direction: float
    peak_db: float
    left: float
    right: float
    drop_db: float

    @property
    def width(self) -> float:
        return self.right - self.left


@dataclass(frozen=True)
class SideLobes:
    """The first side lobe on each side of the main lobe; ``nan`` on a side where the angles end first.

    Attributes
    ----------
    left_angle
        The left side lobe's angle (degrees).
    left_db
        Its level, dB relative to the main-lobe peak.
    right_angle
        The right side lobe's angle (degrees).
    right_db
        Its level, dB relative to the main-lobe peak.
    """

    left_angle: float
    left_db: float
    right_angle: float
    right_db: float

    @property
    def level_db(self) -> float:
        """The higher of the two first side lobes (dB re the main lobe)."""
        levels = [v for v in (self.left_db, self.right_db) if not math.isnan(v)]
        return max(levels) if levels else math.nan


@dataclass(frozen=True)
class PatternFigures:
    """What ``measure_pattern`` reads off a pattern.

    Attributes
    ----------
    direction
        The main lobe's direction (degrees).
    width_3db
        The main lobe's −3 dB width (degrees).
    side_lobe_db
        The higher first side lobe, dB re the main lobe.
    main
        The ``MainLobe`` they come from.
    sides
        The ``SideLobes`` they come from.
    """

    direction: float
    width_3db: float
    side_lobe_db: float
    main: MainLobe
    sides: SideLobes


def point_angles(points, centre) -> np.ndarray:
    """Angles θ = atan2(z − z_c, x − x_c) in degrees of ``points`` seen from ``centre``.

    The directions of receivers on an arc.

    Parameters
    ----------
    points
        Shape (M, 2): (x, z) in metres.
    centre
        (x_c, z_c) in metres.
    """
    p = element_positions(points, "points")
    c = real_array(centre, "centre")
    if c.shape != (2,):
        raise SceneError(f"centre must be one (x, z) point in metres, got shape {c.shape}")
    return np.degrees(np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))


def beam_pattern(data, fs, angles, axis: int = -1, *, measure: str = "energy") -> BeamPattern:
    """The transmit beam pattern from pressure traces recorded at points in the directions ``angles``.

    The points are all at the same range:

        measure = "energy":  L(θ_j) = 10 log10( E_j / max E ),   E_j = Σ_n p_j[n]² / fs,
        measure = "peak":    L(θ_j) = 20 log10( A_j / max A ),   A_j = max_n |p_j + i H[p_j]|.

    "energy" (the default) is the pulse energy delivered in each direction; by Parseval it is
    the band average of |AF(θ, f)|² weighted by the pulse's power spectrum, the natural pulsed
    counterpart of the CW array factor, and insensitive to where in time the pulse lies.
    "peak" is the peak of the Hilbert envelope (``envelope``), what
    a detector sees; it fills the nulls more, since at the pulse's edges only some
    elements' waves overlap. Points at different ranges must be corrected for spreading
    first (e.g. with ``time_varying_gain``); points inside the
    Fraunhofer distance 2L²/λ see a near-field pattern.

    Parameters
    ----------
    data
        2-D: one trace per angle, time along ``axis``.
    fs
        Sample rate (Hz).
    angles
        The directions of the points (degrees), one per trace.
    axis
        The time axis of ``data``.
    measure
        "energy" or "peak".
    """
    x = real_array(data, "data", min_ndim=2)
    if x.ndim != 2:
        raise SceneError(f"data must be 2-D (points x time), got shape {x.shape}")
    fs = sample_rate(fs)
    x = np.moveaxis(x, time_axis(axis, 2), -1)
    th = real_array(angles, "angles")
    if th.shape != (x.shape[0],):
        raise SceneError(f"angles must hold one angle per trace ({x.shape[0]}), got shape "
                         f"{th.shape}")
    measure = check_string(measure, "measure", _MEASURES)
    if measure == "energy":
        v = np.sum(x ** 2, axis=-1) / fs
        scale = 10.0
    else:
        v = envelope(x, axis=-1).max(axis=-1)
        scale = 20.0
    if not v.max() > 0:
        raise SceneError("data is zero at every point, so it has no beam pattern")
    level = scale * np.log10(np.maximum(v / v.max(), 10 ** (_FLOOR_DB / scale)))
    return BeamPattern(angles=th, level_db=level, measure=measure)


def array_factor_db(angles, count, spacing, frequency, c, *, steer: float = 0.0,
                    weights=None) -> np.ndarray:
    """The analytic far-field pattern 20 log10 |AF(θ)| of a steered line array of point elements.

    In dB re Σ|w_k| (0 dB on the steered main lobe), steered by the delays
    τ_k = d_k sin(steer) / c:

        AF(θ) = |Σ_k w_k exp(i k0 d_k sin θ − i ω τ_k)| / Σ_k |w_k|,   k0 = ω / c,

    d_k = (k − (count−1)/2) · spacing; uniform weights give |sin(N u/2) / (N sin(u/2))|,
    u = k0 spacing (sin θ − sin θ_s). This is ``warpsonar.studies.exact.line_array_factor``.

    Parameters
    ----------
    angles
        θ in degrees from broadside, positive towards increasing d_k (downwards for a
        vertical array whose elements are numbered by increasing z).
    count
        Number of elements.
    spacing
        Element spacing (m).
    frequency
        Hz.
    c
        Sound speed (m/s).
    steer
        The steering angle θ_s (degrees).
    weights
        None, a window name such as ``"hann"`` or ``("chebwin", 30)``, or ``count`` real
        weights.
    """
    count = check_integer(count, "count", minimum=1)
    steer = check_number(steer, "steer", "degrees")
    w = element_weights(weights, count)
    c = check_number(c, "c", "m/s", positive=True)
    spacing = check_number(spacing, "spacing", "m", positive=True)
    delays = exact.steering_delays(count, spacing, math.radians(steer), c)
    th = np.radians(real_array(angles, "angles", min_ndim=0))
    af = exact.line_array_factor(th, count, spacing, frequency, c, weights=w, delays=delays)
    return 20.0 * np.log10(np.maximum(af, 10 ** (_FLOOR_DB / 20)))


def _pattern(angles, level_db):
    th = real_array(angles, "angles")
    lv = real_array(level_db, "level_db")
    if th.ndim != 1 or th.shape != lv.shape or th.size < 3:
        raise SceneError(f"angles and level_db must be 1-D arrays of the same length, at least "
                         f"3, got shapes {th.shape} and {lv.shape}")
    if not np.all(np.diff(th) > 0):
        raise SceneError("angles must increase strictly (sort the pattern by angle)")
    return th, lv


def _parabola_top(th, lv, i):
    """(angle, level) of the top of the parabola through samples i−1, i, i+1."""
    if not 0 < i < th.size - 1:
        return float(th[i]), float(lv[i])
    a, b, cc = np.polyfit(th[i - 1:i + 2] - th[i], lv[i - 1:i + 2], 2)
    if a >= 0:
        return float(th[i]), float(lv[i])
    x = -b / (2 * a)
    return float(th[i] + x), float(cc - b * b / (4 * a))


def main_lobe(angles, level_db, drop_db: float = 3.0) -> MainLobe:
    """The main lobe of a pattern ``level_db`` (dB) sampled at increasing ``angles`` (degrees).

    The peak by a parabola through the largest sample and its neighbours, and the angles on
    either side where the level first falls ``drop_db`` below the peak sample (linear
    interpolation in dB between the two samples that straddle it).

    Raises
    ------
    SceneError
        When the level does not fall ``drop_db`` below its peak on a side within the angles
        given.
    """
    th, lv = _pattern(angles, level_db)
    drop = check_number(drop_db, "drop_db", "dB", positive=True)
    i = int(np.argmax(lv))
    direction, peak = _parabola_top(th, lv, i)
    target = lv[i] - drop

    def crossing(step):
        k = i
        while 0 <= k + step < th.size and lv[k + step] > target:
            k += step
        if not 0 <= k + step < th.size:
            side = "left" if step < 0 else "right"
            raise SceneError(f"level_db does not fall {drop:g} dB below its peak on the {side} "
                             "within the angles given; widen the angles")
        a, b = lv[k] - target, lv[k + step] - target
        return float(th[k] + (th[k + step] - th[k]) * a / (a - b))

    return MainLobe(direction=direction, peak_db=peak, left=crossing(-1), right=crossing(+1),
                    drop_db=drop)


def first_side_lobes(angles, level_db) -> SideLobes:
    """The first side lobe on each side of the main lobe of a pattern ``level_db`` at ``angles``.

    From the largest sample, down to the first minimum, then up to the next maximum, whose
    angle and level come from a parabola through it and its neighbours; levels relative to the
    main-lobe peak (parabolic too).
    """
    th, lv = _pattern(angles, level_db)
    i0 = int(np.argmax(lv))
    _, peak = _parabola_top(th, lv, i0)
    found = []
    for step in (-1, +1):
        k = i0
        while 0 <= k + step < th.size and lv[k + step] <= lv[k]:
            k += step                                    # down to the first minimum
        while 0 <= k + step < th.size and lv[k + step] >= lv[k]:
            k += step                                    # up to the first side lobe
        if 0 <= k + step < th.size and k != i0:
            a, level = _parabola_top(th, lv, k)
            found.append((a, level - peak))
        else:                                            # the angles ended first
            found.append((math.nan, math.nan))
    (la, ld), (ra, rd) = found
    return SideLobes(left_angle=la, left_db=ld, right_angle=ra, right_db=rd)


def measure_pattern(angles, level_db) -> PatternFigures:
    """Main-lobe direction and −3 dB width and the higher first side lobe of a pattern.

    From ``main_lobe`` and ``first_side_lobes``, for a pattern ``level_db`` (dB) sampled at
    increasing ``angles`` (degrees).
    """
    main = main_lobe(angles, level_db, 3.0)
    sides = first_side_lobes(angles, level_db)
    return PatternFigures(direction=main.direction, width_3db=main.width,
                          side_lobe_db=sides.level_db, main=main, sides=sides)
