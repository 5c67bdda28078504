"""The kinds of the domain's four sides (pressure release, rigid, absorbing) and the absorbing
layer's settings."""

from __future__ import annotations

from dataclasses import dataclass, field

from warpsonar.errors import SceneError, suggest
from warpsonar.checks import (check_integer, check_number, check_string, describe_value, key_context,
                              key_name)
from warpsonar.checks import set_field as _set
from warpsonar.scene.axes import AXES, sides_of


__all__ = ["BOUNDARY_KINDS", "SIDES", "AbsorbingLayer", "Boundary"]


BOUNDARY_KINDS = ("pressure-release", "rigid", "absorbing")
#: The sides of a 2-D domain (and of every tile) in the order every per-side tuple follows:
#: top (the smaller z), bottom, left (the smaller x), right (``warpsonar.scene.axes``).
SIDES = sides_of(AXES[2])


@dataclass(frozen=True)
class AbsorbingLayer:
    """Settings of the absorbing layers (CPML) added outside every ``"absorbing"`` side.

    Attributes
    ----------
    cells
        Layer thickness in grid cells (default: one wavelength at the scene's highest
        frequency, at least 10 cells).
    reflection
        The theoretical normal-incidence reflection R₀ that sets the damping
        d₀ = −(p + 1) c_max ln R₀ / (2 L).
    kappa_max
        The largest coordinate stretch κ (1 = none; > 1 absorbs evanescent and grazing
        waves).
    power
        The polynomial grading p of d and κ.
    alpha_frequency
        The frequency shift α_max = 2π f_α at the layer's inner edge, falling linearly to 0
        at its outer edge (default: half the scene's highest frequency, α_max = π f_max,
        after Komatitsch & Martin 2007).
    """

    cells: int | None = None
    reflection: float = 1e-6
    kappa_max: float = 2.0
    power: float = 3.0
    alpha_frequency: float | None = None

    def __post_init__(self):
        if self.cells is not None:
            _set(self, "cells", check_integer(self.cells, key_name(self, "cells"), minimum=2))
        r = check_number(self.reflection, key_name(self, "reflection"), None, positive=True)
        if not r < 1:
            raise SceneError(f"{key_name(self, 'reflection')} = {r:g} must be between 0 and 1 "
                             f"(e.g. 1e-6): it is the layer's theoretical reflection coefficient")
        _set(self, "reflection", r)
        k = check_number(self.kappa_max, key_name(self, "kappa_max"), None, positive=True)
        if k < 1:
            raise SceneError(f"{key_name(self, 'kappa_max')} = {k:g} must be at least 1 (1 = no "
                             f"coordinate stretching)")
        _set(self, "kappa_max", k)
        pw = check_number(self.power, key_name(self, "power"), None, positive=True)
        if not 1 <= pw <= 4:
            raise SceneError(f"{key_name(self, 'power')} = {pw:g} must be between 1 and 4 "
                             f"(2 or 3 are usual)")
        _set(self, "power", pw)
        if self.alpha_frequency is not None:
            _set(self, "alpha_frequency", check_number(
                self.alpha_frequency, key_name(self, "alpha_frequency"), "Hz", nonnegative=True))


_ABSORBING_KEYS = ("cells", "reflection", "kappa_max", "power", "alpha_frequency")


@dataclass(frozen=True)
class Boundary:
    """The kind of each edge of the domain.

    Each side is ``"pressure-release"`` (p = 0, the sea surface), ``"rigid"`` (∂p/∂n = 0) or
    ``"absorbing"`` (a CPML layer outside the domain, see ``AbsorbingLayer``; the domain stays
    the area of interest).

    Attributes
    ----------
    top
        The smaller-z side, default ``"pressure-release"``.
    bottom
        The larger-z side, default ``"pressure-release"``.
    left
        The smaller-x side, default ``"rigid"``.
    right
        The larger-x side, default ``"rigid"``.
    absorbing
        The settings of every absorbing side's layer (a table of its keys is accepted).
    """

    top: str = "pressure-release"
    bottom: str = "pressure-release"
    left: str = "rigid"
    right: str = "rigid"
    absorbing: AbsorbingLayer = field(default_factory=AbsorbingLayer)

    def __post_init__(self):
        for side in SIDES:
            check_string(getattr(self, side), key_name(self, side), BOUNDARY_KINDS)
        if isinstance(self.absorbing, dict):
            bad = [k for k in self.absorbing if k not in _ABSORBING_KEYS]
            if bad:
                key = f"{key_name(self, 'absorbing')}.{bad[0]}"
                raise SceneError(f"unknown key '{key}'{suggest(bad[0], _ABSORBING_KEYS)}; valid keys: "
                                 f"{', '.join(_ABSORBING_KEYS)}")
            with key_context(key_name(self, "absorbing")):
                _set(self, "absorbing", AbsorbingLayer(**self.absorbing))
        if not isinstance(self.absorbing, AbsorbingLayer):
            raise SceneError(f"{key_name(self, 'absorbing')} must be a table of absorbing-layer "
                             f"settings, got {describe_value(self.absorbing)}")

    def sides(self, kind: str) -> tuple[str, ...]:
        """The sides of one kind, e.g. ``sides("absorbing")``."""
        return tuple(s for s in SIDES if getattr(self, s) == kind)
