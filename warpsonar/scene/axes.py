"""The axes of a scene and the sides that bound them: the one convention every layer follows.

A position is given by its coordinates along the scene's axes, ``AXES[dims]``: (x, z) in 2-D,
(x, y, z) in 3-D, x the range, z the depth (positive down). Arrays on a grid index the same
axes in reverse order — rows along z and columns along x in 2-D — so that the last index, the
one that runs fastest in memory, steps along x. Each side of a domain or a tile is one end of
one axis (``SIDE_ENDS``), and per-side tuples follow ``sides_of(axes)``: top, bottom, left,
right (then front, back when there is a y axis).
"""

from __future__ import annotations

__all__ = ["AXES", "SIDE_ENDS", "AxisExtent", "array_axes", "opposite", "sides_of", "side_of"]

#: The axes of a scene of each dimension, in the order of its positions' coordinates.
AXES = {2: ("x", "z"), 3: ("x", "y", "z")}

#: The axis each side bounds and which end of it: 0 the smaller coordinate, 1 the larger.
SIDE_ENDS = {"top": ("z", 0), "bottom": ("z", 1), "left": ("x", 0), "right": ("x", 1),
             "front": ("y", 0), "back": ("y", 1)}


def sides_of(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The sides that bound these axes, in the order of every per-side tuple."""
    return tuple(s for s, (axis, _) in SIDE_ENDS.items() if axis in axes)


def side_of(axis: str, end: int) -> str:
    """The side at ``end`` (0: the smaller coordinate, 1: the larger) of ``axis``."""
    return next(s for s, ae in SIDE_ENDS.items() if ae == (axis, end))


def array_axes(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The axes in the order a grid array indexes them (z first, x last)."""
    return tuple(reversed(axes))


def opposite(side: str) -> str:
    """The side at the other end of the same axis."""
    axis, end = SIDE_ENDS[side]
    return side_of(axis, 1 - end)


class AxisExtent:
    """The extent of a box that stores one ``(lo, hi)`` attribute per axis (``x``, ``z``), read
    by axis: a scene's ``Domain`` and a layout's ``TileSpec``."""

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes, in the order of a position's coordinates."""
        return AXES[2]

    @property
    def extent(self) -> tuple[tuple[float, float], ...]:
        """``(lo, hi)`` along each axis, in the order of ``axes`` (m)."""
        return tuple(getattr(self, a) for a in self.axes)

    def bounds(self, axis: str) -> tuple[float, float]:
        """``(lo, hi)`` along ``axis`` (m)."""
        return getattr(self, axis)
