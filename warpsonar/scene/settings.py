"""The run's requested discretisation, duration, automatic tile rule and output (``[grid]``,
``[time]``, ``[tiles]``, ``[output]``)."""

from __future__ import annotations

import dataclasses
import logging
import pathlib
from dataclasses import dataclass

from warpsonar.errors import SceneError
from warpsonar.checks import (check_number, check_optional_number, check_order, check_string, describe_value,
                              key_name)
from warpsonar.checks import set_field as _set
from warpsonar.grid.stencils import cfl_limit

log = logging.getLogger(__name__)

__all__ = [
    "DTYPES", "AVERAGINGS", "INTERPOLATIONS", "DEFAULT_PPW", "GridSpec", "TimeSpec", "TilesRule", "OutputSpec",
]


DTYPES = ("float32", "float64")
AVERAGINGS = ("harmonic", "staircase")
INTERPOLATIONS = ("bilinear", "cubic", "quintic")
DEFAULT_PPW = 20.0
_PPW_WARN = 4.0


@dataclass(frozen=True)
class GridSpec:
    """Requested discretisation.

    Exactly one of ``ppw`` and ``dx``; if neither is given, ``ppw = 20``. A ppw below 4 is
    logged as a warning.

    Attributes
    ----------
    ppw
        Points per wavelength at the scene's highest frequency (``Scene.max_frequency``) and
        slowest sound speed.
    dx
        Node spacing (m).
    order
        Order of the space stencil: 2, 4, 6 or 8.
    courant
        The time step as a fraction of the CFL limit, in (0, 1).
    dtype
        "float32" or "float64".
    interpolation
        Of sources/receivers off the nodes: "bilinear", "cubic" or "quintic".
    averaging
        Of materials where an interface cuts the cells of a variable-density tile:
        "harmonic" (the interface at its exact position, warpsonar/grid/media.py) or
        "staircase" (each node and face takes the material at its own point, for
        comparison).
    time_order
        2, the leapfrog, or 4, the leapfrog with its modified-equation correction (fourth
        order in time where the buoyancy is constant, kernels/correction.py; the
        variable-density operator runs).
    """

    ppw: float | None = None
    dx: float | None = None
    order: int = 4
    courant: float = 0.5
    dtype: str = "float32"
    interpolation: str = "bilinear"
    averaging: str = "harmonic"
    time_order: int = 2

    def __post_init__(self):
        pk, dk = key_name(self, "ppw"), key_name(self, "dx")
        if self.ppw is not None and self.dx is not None:
            raise SceneError(f"{pk} and {dk} cannot both be given: choose points per wavelength "
                             f"({pk}) or a node spacing in m ({dk})")
        if self.ppw is None and self.dx is None:
            _set(self, "ppw", DEFAULT_PPW)
        ppw = check_optional_number(self.ppw, pk, "points per wavelength", positive=True)
        _set(self, "ppw", ppw)
        _set(self, "dx", check_optional_number(self.dx, dk, "m", positive=True))
        if ppw is not None and ppw < _PPW_WARN:
            log.warning("%s = %g points per wavelength is below %g: dispersion error will dominate "
                        "the result (10 to 20 is usual for order 4)", pk, ppw, _PPW_WARN)
        _set(self, "order", check_order(self.order, key_name(self, "order")))
        _set(self, "time_order", check_order(self.time_order, key_name(self, "time_order"), time=True))
        ck = key_name(self, "courant")
        courant = check_number(self.courant, ck)
        limit = cfl_limit(self.order)
        if courant >= 1:
            raise SceneError(
                f"{ck} = {courant:g} must be below 1: the leapfrog scheme is unstable above the "
                f"CFL limit (r = c·Δt/h ≤ {limit:.4f} for order {self.order} in 2-D); choose a "
                f"value in (0, 1)")
        if courant <= 0:
            raise SceneError(f"{ck} = {courant:g} must be positive: it is the time step as a "
                             f"fraction of the CFL limit; choose a value in (0, 1)")
        _set(self, "courant", courant)
        check_string(self.dtype, key_name(self, "dtype"), DTYPES)
        check_string(self.interpolation, key_name(self, "interpolation"), INTERPOLATIONS)
        check_string(self.averaging, key_name(self, "averaging"), AVERAGINGS)

    @property
    def cfl_limit(self) -> float:
        """Largest stable r = c Δt / h for this order in 2-D (``cfl_limit``)."""
        return cfl_limit(self.order)


@dataclass(frozen=True)
class TimeSpec:
    """How long to run: ``duration`` in s (> 0)."""

    duration: float

    def __post_init__(self):
        _set(self, "duration", check_number(self.duration, key_name(self, "duration"), "s",
                                            positive=True))


@dataclass(frozen=True)
class TilesRule:
    """The scene's ``[tiles]`` table: run it on an automatic tile layout chosen by this rule.

    The layout is ``warpsonar.coupling.automatic.auto_layout``'s (docs/tiles.md): coarse water, a
    fine band around the seabed. A key left out (None) takes ``auto_layout``'s default.
    ``--tiles FILE`` on the command line overrides the rule.

    Attributes
    ----------
    water_ppw
        Points per wavelength of the coarse water.
    water_order
        Stencil order of the coarse water.
    fine_ppw
        Points per wavelength of the fine band (default: the scene's own).
    fine_order
        Stencil order of the fine band.
    band
        The band's reach around the seabed (m); not with ``band_wavelengths``.
    band_wavelengths
        The band's reach in wavelengths (default one).
    """

    water_ppw: float | None = None
    water_order: int | None = None
    fine_ppw: float | None = None
    fine_order: int | None = None
    band: float | None = None
    band_wavelengths: float | None = None

    def __post_init__(self):
        for name in ("water_ppw", "fine_ppw"):
            _set(self, name, check_optional_number(getattr(self, name), key_name(self, name), "points per wavelength",
                                                   positive=True))
        for name in ("band", "band_wavelengths"):
            _set(self, name, check_optional_number(getattr(self, name), key_name(self, name),
                                                   "m" if name == "band" else "wavelengths", positive=True))
        for name in ("water_order", "fine_order"):
            if getattr(self, name) is not None:
                _set(self, name, check_order(getattr(self, name), key_name(self, name)))
        if self.band is not None and self.band_wavelengths is not None:
            raise SceneError(f"{key_name(self, 'band')} and {key_name(self, 'band_wavelengths')} cannot both be "
                             f"given: choose the band's reach in m or in wavelengths")

    def options(self) -> dict:
        """The keys given, as ``auto_layout`` arguments."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@dataclass(frozen=True)
class OutputSpec:
    """Where results go.

    Attributes
    ----------
    file
        The HDF5 file.
    snapshot_interval
        Field snapshots every this many s (None = no snapshots).
    """

    file: str = "out.h5"
    snapshot_interval: float | None = None

    def __post_init__(self):
        if isinstance(self.file, pathlib.PurePath):
            _set(self, "file", str(self.file))
        if not isinstance(self.file, str) or not self.file.strip():
            raise SceneError(f"{key_name(self, 'file')} must be a file name (a non-empty string), "
                             f"got {describe_value(self.file)}")
        _set(self, "snapshot_interval", check_optional_number(
            self.snapshot_interval, key_name(self, "snapshot_interval"), "s", positive=True))
