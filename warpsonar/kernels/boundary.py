"""Ghost nodes at the edges of the domain: mirror images for pressure-release and rigid sides.

A side lies on a row (or column) of nodes. With h ghost layers (h = order / 2) the fill is,
for the top side (node row H = h of the padded array) and k = 1..h:

    p[H − k, i] ← σ_top · p[H + k, i]        σ = −1 pressure release (odd mirror, p = 0 on the side)
                                              σ = +1 rigid (even mirror, ∂p/∂n = 0)

and likewise for the bottom, left and right sides. A side with σ = 0 is not touched (its ghosts
belong to a neighbour tile or an absorbing layer). Corner ghosts are never read by the
cross-shaped stencil, so they are not filled.

Two forms from one factory: ``cell`` (one thread per ghost node, CUDA; launched over
``(4, h, max(nz1, nx1))``) and ``sides`` (one thread per side running a native loop, CPU;
launched over 4).
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.kernels import c_type, warp_dtype


@dataclass(frozen=True)
class MirrorKernels:
    """Both forms of the mirror ghost fill for one ghost width and precision.

    Attributes
    ----------
    halo, dtype
        Ghost layers on each side, and the precision.
    cell : warp.Kernel
        One thread per ghost node (the CUDA form), launched over ``(4, halo, max(nz1, nx1))``.
    sides : warp.Kernel
        One thread per side running a native loop (the CPU form), launched over 4.

    Both take ``p, signs, nz1, nx1``: the padded array, a ``wp.vec4`` of σ (top, bottom, left,
    right) and the node counts.
    """

    halo: int
    dtype: str
    cell: wp.Kernel
    sides: wp.Kernel


def _sides_snippet(halo: int, ctype: str) -> str:
    return f"""
    const long s = p.shape[1];
    {ctype}* __restrict__ a = ({ctype}*)p.data;
    const {ctype} sg = ({ctype})sign;
    if (sign == 0.0) return;
    if (side < 2) {{                       // top (row h) or bottom (row h + nz1 - 1)
        const long e = side == 0 ? {halo} : {halo} + nz1 - 1;
        const long d = side == 0 ? -1 : 1;
        for (int k = 1; k <= {halo}; ++k) {{
            {ctype}* __restrict__ g = a + (e + d * k) * s + {halo};
            const {ctype}* __restrict__ m = a + (e - d * k) * s + {halo};
            for (int i = 0; i < nx1; ++i) g[i] = sg * m[i];
        }}
    }} else {{                               // left (column h) or right (column h + nx1 - 1)
        const long e = side == 2 ? {halo} : {halo} + nx1 - 1;
        const long d = side == 2 ? -1 : 1;
        for (int r = {halo}; r < {halo} + nz1; ++r) {{
            {ctype}* row = a + r * s + e;
            for (int k = 1; k <= {halo}; ++k) row[d * k] = sg * row[-d * k];
        }}
    }}
    """


@lru_cache(maxsize=None)
def mirror_kernels(halo: int, dtype: str = "float32") -> MirrorKernels:
    """Both forms of the mirror ghost fill (built once per process), for the top side

        p[H − k, i] ← σ_top · p[H + k, i]   (k = 1..halo, H = halo; likewise the other sides)

    and nothing where σ = 0.

    Parameters
    ----------
    halo : int
        Ghost layers on each side (order / 2).
    dtype : str
        "float32" or "float64".

    Returns
    -------
    MirrorKernels
    """
    T = warp_dtype(dtype)
    tag = f"h{halo}_{dtype}"

    def fill_mirror_ghosts(p: wp.array2d(dtype=T), signs: wp.vec4, nz1: int, nx1: int):
        side, g, l = wp.tid()
        k = g + 1
        h = wp.static(halo)
        s = T(signs[side])
        if s == T(0.0):
            return
        if side == 0:                       # top: z = z0, node row h
            if l < nx1:
                p[h - k, h + l] = s * p[h + k, h + l]
        elif side == 1:                     # bottom: node row h + nz1 - 1
            if l < nx1:
                e = h + nz1 - 1
                p[e + k, h + l] = s * p[e - k, h + l]
        elif side == 2:                     # left: x = x0, node column h
            if l < nz1:
                p[h + l, h - k] = s * p[h + l, h + k]
        else:                               # right: node column h + nx1 - 1
            if l < nz1:
                e = h + nx1 - 1
                p[h + l, e + k] = s * p[h + l, e - k]

    def native_side(p: wp.array2d(dtype=T), side: int, sign: float, nz1: int, nx1: int):
        ...

    native_side.__name__ = native_side.__qualname__ = f"fill_mirror_side_native_{tag}"
    native = wp.func_native(_sides_snippet(halo, c_type(dtype)))(native_side)

    def fill_mirror_sides(p: wp.array2d(dtype=T), signs: wp.vec4, nz1: int, nx1: int):
        side = wp.tid()
        native(p, side, signs[side], nz1, nx1)

    fill_mirror_ghosts.__name__ = fill_mirror_ghosts.__qualname__ = f"fill_mirror_ghosts_{tag}"
    fill_mirror_sides.__name__ = fill_mirror_sides.__qualname__ = f"fill_mirror_sides_{tag}"
    opts = dict(enable_backward=False, module="unique")
    return MirrorKernels(halo=halo, dtype=dtype, cell=wp.kernel(fill_mirror_ghosts, **opts),
                         sides=wp.kernel(fill_mirror_sides, **opts))
