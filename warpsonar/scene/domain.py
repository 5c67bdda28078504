"""The rectangular domain of a scene (x = range, z = depth positive down) and the check that a
point lies in it."""

from __future__ import annotations

from dataclasses import dataclass

from warpsonar.errors import SceneError
from warpsonar.checks import key_name
from warpsonar.checks import set_field as _set
from warpsonar.scene.axes import AxisExtent
from warpsonar.scene.fields import _fmt_interval, _fmt_pos, _pair


__all__ = ["Domain"]


@dataclass(frozen=True)
class Domain(AxisExtent):
    """The rectangle ``x0 <= x <= x1``, ``z0 <= z <= z1`` in metres (z positive down).

    Attributes
    ----------
    x
        ``(x0, x1)``, increasing (m).
    z
        ``(z0, z1)``, increasing (m).
    """

    x: tuple[float, float]
    z: tuple[float, float]

    def __post_init__(self):
        for name in ("x", "z"):
            key = key_name(self, name)
            lo, hi = _pair(getattr(self, name), key, "m", f"[{name}_min, {name}_max]")
            if not hi > lo:
                raise SceneError(f"{key} = {_fmt_interval((lo, hi))} must be increasing: give "
                                 f"[{name}_min, {name}_max] in m with {name}_min < {name}_max")
            _set(self, name, (lo, hi))

    @property
    def width(self) -> float:
        """Extent along x (m)."""
        return self.x[1] - self.x[0]

    @property
    def depth(self) -> float:
        """Extent along z (m)."""
        return self.z[1] - self.z[0]

    def contains(self, position: tuple[float, ...]) -> bool:
        """Whether ``position`` (one coordinate per axis, m) lies in the closed domain."""
        return len(position) == len(self.axes) and all(lo <= v <= hi for v, (lo, hi) in zip(position, self.extent))

    def describe(self) -> str:
        """The extent as messages print it: ``x = [x0, x1] m, z = [z0, z1] m``."""
        return ", ".join(f"{a} = {_fmt_interval(e)}" for a, e in zip(self.axes, self.extent))


def _outside(domain: Domain, label: str, position: tuple[float, float], fix: str) -> None:
    if not domain.contains(position):
        raise SceneError(f"{label} {_fmt_pos(position)} lies outside the domain "
                         f"{domain.describe()}: {fix}")
