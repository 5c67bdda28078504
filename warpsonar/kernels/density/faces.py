"""The fluxes' ghost faces at a tile's sides: the M faces beyond a side's node line, read by the
divergence of the nodes next to it, mirrored about that line with the sign −σ of the pressure
mirror (σ = −1 pressure release: flux even; σ = +1 rigid: flux odd), after the absorbing strips
have corrected their faces (``kernels/density/strips.py``). The pressure's ghosts are filled as
for the constant-density update (``kernels/boundary.py``). One Warp kernel over the side's
faces, used by both devices.
"""

from functools import lru_cache

import warp as wp

from warpsonar.kernels import warp_dtype
from warpsonar.kernels.density.common import OPTS, namer, tag


@lru_cache(maxsize=None)
def ghost_face_kernels(order: int, dtype: str) -> dict[str, wp.Kernel]:
    """The ghost faces of one side, face by face along it (built once per process):

        F[−1−k] ← sign · F[k],   k = 0..M−1,

    the faces counted from the side's node line outwards (top: Fz[−½−k, i] ← sign · Fz[½+k, i];
    bottom: about node row nz1 − 1; left, right: Fx about node column 0, nx1 − 1).

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    dict of str to warp.Kernel
        ``ghost_faces``, launched over ``(M, o1 - o0)`` for one side: args ``fx, fz, side, sign,
        nz1, nx1, o0`` (side 0..3: top, bottom, left, right; sign = −σ).
    """
    M = order // 2
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype))

    def ghost_faces(fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), side: int, sign: T,
                    nz1: int, nx1: int, o0: int):
        """Face −1−k ← sign · face k about the side's node line (k = 0..M−1)."""
        k, t = wp.tid()
        l = o0 + t
        if side == 0:                         # top: face rows −1−k ← k
            fz[M - 1 - k, l] = sign * fz[M + k, l]
        elif side == 1:                       # bottom: about node row nz1 − 1
            fz[M + nz1 - 1 + k, l] = sign * fz[M + nz1 - 2 - k, l]
        elif side == 2:                       # left
            fx[l, M - 1 - k] = sign * fx[l, M + k]
        else:                                 # right: about node column nx1 − 1
            fx[l, M + nx1 - 1 + k] = sign * fx[l, M + nx1 - 2 - k]

    return {"ghost_faces": wp.kernel(named(ghost_faces, "density_ghost_faces"), **OPTS)}
