"""The sides of a tile and the ghost-node rule of each kind of side, in one place.

A tile, like the scene's ``Boundary``, has four sides in the
order of ``SIDES`` (top = smaller z, bottom, left = smaller x,
right). Each kind of side fills its ghost nodes by a mirror of sign σ (kernels/boundary.py):
an odd mirror (σ = −1) holds the side's node line at p = 0 (pressure release; an absorbing
side ends, behind its layer, the same way), an even one (σ = +1) is a rigid wall, and σ = 0
marks a side whose ghosts a neighbour tile fills (an interface).
"""

from __future__ import annotations

import numpy as np

from warpsonar.scene import SIDES

#: σ of the p ghosts' mirror per side kind.
MIRROR_SIGN = {"pressure-release": -1.0, "rigid": 1.0, "absorbing": -1.0, "interface": 0.0}


def held_at_zero(kind: str) -> bool:
    """Whether a side of this kind ends on a node line held at p = 0 (an odd mirror)."""
    return MIRROR_SIGN[kind] < 0


def side_signs(sides) -> tuple[float, float, float, float]:
    """σ of each side (top, bottom, left, right) of a boundary or a tile's side kinds."""
    return tuple(MIRROR_SIGN[getattr(sides, s)] for s in SIDES)


def trapezoid_weights(n: int, sign_lo: float, sign_hi: float) -> np.ndarray:
    """The trapezoid's weights of ``n`` nodes along an axis whose ends mirror with these signs:
    ½ on an end node of a rigid side (σ > 0: the even mirror, half its cell beyond the wall),
    1 elsewhere. The weight of a node, and of the faces along a side, in the discrete energy."""
    w = np.ones(n)
    w[0] *= 0.5 if sign_lo > 0 else 1.0
    w[-1] *= 0.5 if sign_hi > 0 else 1.0
    return w
