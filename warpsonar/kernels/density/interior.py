"""The interior passes of the variable-density update, two per step, over node rows:

    pass 1 (faces):  Fx[j, i+½] = Bx[j, i+½] Σ_m β_m (p[j, i+m] − p[j, i−m+1])
                     Fz[j+½, i] = Bz[j+½, i] Σ_m β_m (p[j+m, i] − p[j−m+1, i])
    pass 2 (nodes):  δ[j, i] = Σ_m β_m (Fx[j, i+m−½] − Fx[j, i−m+½] + Fz[j+m−½, i] − Fz[j−m+½, i])
                     ξ_l = η_l + W_l δ,   η_l ← e_l η_l + (1 + e_l) W_l δ   (l = 1..L, lossy only)
                     q[j, i] ← 2 p[j, i] − q[j, i] + Kt[j, i] δ − Σ_l ξ_l

with β_m the staggered first-derivative coefficients of order 2M
(``warpsonar.grid.stencils.staggered_coefficients``), Bx = b/Δx², Bz = b/Δz² (face-averaged,
warpsonar/grid/media.py) and Kt, e_l, W_l, η_l as in ``kernels/density/common.py``.

Folded rows (``fold_*``): where the buoyancy is constant over everything a node's divergence
reads (B_x = bx0 on the row's x-faces, B_z = bz0 on its z-faces j ± (m − ½)), the two passes are
one stencil, D⁻D⁺ along each axis:

    δ[j, i] = bx0 (γ_0 p[j, i] + Σ_k γ_k (p[j, i+k] + p[j, i−k]))
            + bz0 (γ_0 p[j, i] + Σ_k γ_k (p[j+k, i] + p[j−k, i])),   k = 1..2M−1,

γ = β ∗ β (``folded_coefficients``) — the same operator, so the same energy and stability,
to round-off — with no fluxes stored. Such a pass takes the columns [c0, c1) folded and the
rest of the row (next to absorbing strips, whose faces are corrected) from the stored fluxes,
in one loop; those rows' flux pass computes only the columns outside [c0 + M, c1 − M)
(``s0, s1``). The stepper chooses the rows (``TileStepper._fold_plan``).

Each pass has a per-cell Warp kernel (CUDA) and a kernel running a native C++ loop over blocks
of ROW_BLOCK rows (CPU).
"""

from functools import lru_cache

import numpy as np
import warp as wp

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, ROW_BLOCK, c_type, warp_dtype
from warpsonar.kernels.density.common import OPTS, advance_func, divergence_func, literal, namer, tag


def _flux_snippet(order: int, ctype: str) -> str:
    beta = staggered_coefficients(order)
    M = order // 2
    lit = literal(ctype)
    dx = " + ".join(f"{lit(b)} * (pc[i + {m}] - pc[i - {m - 1}])" for m, b in enumerate(beta, 1))
    dz = " + ".join(f"{lit(b)} * (pc[i + {m} * s] - pc[i - {m - 1} * s])" for m, b in enumerate(beta, 1))
    T = ctype
    return f"""
{FTZ_ON}
    const long s = p.shape[1];
    const long sx = fx.shape[1], sz = fz.shape[1];
    for (int r = r0; r < r1; ++r) {{
        const {T}* __restrict__ pc = (const {T}*)p.data + (long)(r + {M}) * s + {M};
        {T}* __restrict__ fr = ({T}*)fx.data + (long)r * sx + {M};
        const {T}* __restrict__ br = (const {T}*)bx.data + (long)r * bx.shape[1];
        for (int seg = 0; seg < 2; ++seg) {{          // the columns outside [s0, s1)
            const int a = seg ? s1 : 0, b = seg ? nx1 - 1 : (s0 < nx1 - 1 ? s0 : nx1 - 1);
            for (int i = a; i < b; ++i) fr[i] = br[i] * ({dx});
        }}
        if (r < nz1 - 1) {{
            {T}* __restrict__ gr = ({T}*)fz.data + (long)(r + {M}) * sz;
            const {T}* __restrict__ cr = (const {T}*)bz.data + (long)r * bz.shape[1];
            for (int seg = 0; seg < 2; ++seg) {{
                const int a = seg ? s1 : 0, b = seg ? nx1 : s0;
                for (int i = a; i < b; ++i) gr[i] = cr[i] * ({dz});
            }}
        }}
    }}
{FTZ_OFF}
"""


def folded_coefficients(order: int) -> np.ndarray:
    """D⁻D⁺ as one stencil along an axis, for a constant b:
    D⁻(b D⁺ p)_i = b (γ_0 p_i + Σ_k γ_k (p_{i+k} + p_{i−k})), the staggered derivative of order
    2M convolved with itself.

    Parameters
    ----------
    order : int
        The space order 2M.

    Returns
    -------
    ndarray
        (γ_0, ..., γ_{2M−1}), float64.
    """
    beta = staggered_coefficients(order)
    g = np.zeros(order)
    for m, bm in enumerate(beta, 1):
        for n, bn in enumerate(beta, 1):
            for off, sign in ((m - 1 + n, 1), (m - n, -1), (n - m, -1), (1 - m - n, 1)):
                if off >= 0:
                    g[off] += sign * bm * bn
    return g


def _update_snippet(order: int, ctype: str, mechanisms: int, folded: bool = False) -> str:
    beta = staggered_coefficients(order)
    M = order // 2
    lit = literal(ctype)
    T = ctype
    div = " + ".join(f"{lit(b)} * (fr[i + {m - 1}] - fr[i - {m}] + gr[i + {m - 1} * sz] - gr[i - {m} * sz])"
                     for m, b in enumerate(beta, 1))
    g = folded_coefficients(order)
    ax = lambda step: f"{lit(g[0])} * pc[i] + " + " + ".join(
        f"{lit(g[k])} * (pc[i + {k}{step}] + pc[i - {k}{step}])" for k in range(1, len(g)))
    fold = f"bx0 * ({ax('')}) + bz0 * ({ax(' * s')})"
    lossy = ""
    if mechanisms:
        lossy = "\n".join(
            f"""                {{ {T}* __restrict__ x = ({T}*)xi.data + {l}L * plane + (long)r * nx1;
                  const {T}* __restrict__ ww = (const {T}*)w.data + {l}L * plane + (long)r * nx1;
                  const {T} v = x[i] + ww[i] * d; acc -= v; x[i] = e{l} * x[i] + (({T})1 + e{l}) * ww[i] * d; }}"""
            for l in range(mechanisms))
    decays = "".join(f"    const {T} e{l} = ((const {T}*)decay.data)[{l}];\n" for l in range(mechanisms))

    def loop(lo: str, hi: str, d: str) -> str:
        return f"""
        for (int i = {lo}; i < {hi}; ++i) {{
            const {T} d = {d};
            {T} acc = kr[i] * d;
{lossy}
            out[i] = ({T})2 * pc[i] - out[i] + acc;
        }}"""
    if folded:       # one pass over the row: the fluxes' divergence outside [c0, c1), folded inside
        body = (f"const {T} bx0 = ((const {T}*)bxr.data)[r], bz0 = ((const {T}*)bzr.data)[r];"
                + loop("0", "c0", div) + loop("c0", "c1", fold) + loop("c1", "nx1", div))
    else:            # the columns outside [s0, s1)
        body = loop("0", "s0", div) + loop("s1", "nx1", div)
    return f"""
{FTZ_ON}
    const long s = p.shape[1];
    const long sx = fx.shape[1], sz = fz.shape[1];
    const long plane = (long)nz1 * nx1;
    (void)plane;
{decays}
    for (int r = r0; r < r1; ++r) {{
        const {T}* __restrict__ pc = (const {T}*)p.data + (long)(r + {M}) * s + {M};
        {T}* __restrict__ out = ({T}*)q.data + (long)(r + {M}) * s + {M};
        const {T}* __restrict__ fr = (const {T}*)fx.data + (long)r * sx + {M};
        const {T}* __restrict__ gr = (const {T}*)fz.data + (long)(r + {M}) * sz;
        const {T}* __restrict__ kr = (const {T}*)kt.data + (long)r * nx1;
        {body}
    }}
{FTZ_OFF}
"""


@lru_cache(maxsize=None)
def flux_kernels(order: int, dtype: str) -> dict[str, wp.Kernel]:
    """Pass 1, the fluxes of the pressure gradient on the faces of the node rows [row0, row1):

        Fx[j, i+½] = Bx[j, i+½] Σ_m β_m (p[j, i+m] − p[j, i−m+1])     (i < nx1 − 1)
        Fz[j+½, i] = Bz[j+½, i] Σ_m β_m (p[j+m, i] − p[j−m+1, i])     (j < nz1 − 1)

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    dict of str to warp.Kernel
        ``flux_cell`` over ``(rows, columns)`` from (row0, col0) (args ``p, fx, fz, bx, bz, row0,
        col0, nz1, nx1``); ``flux_rows`` over the blocks from row0, every column outside
        [s0, s1) (``p, fx, fz, bx, bz, row0, row1, s0, s1, nz1, nx1``).
    """
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype))

    def flux_cell(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T),
                  bx: wp.array2d(dtype=T), bz: wp.array2d(dtype=T), row0: int, col0: int, nz1: int, nx1: int):
        jj, ii = wp.tid()
        j = jj + row0
        i = ii + col0
        r = j + M
        c = i + M
        if i < nx1 - 1:
            d = T(0.0)
            for m in range(1, wp.static(M + 1)):
                d += T(wp.static(beta[m - 1])) * (p[r, c + m] - p[r, c - m + 1])
            fx[j, c] = bx[j, i] * d
        if j < nz1 - 1:
            d = T(0.0)
            for m in range(1, wp.static(M + 1)):
                d += T(wp.static(beta[m - 1])) * (p[r + m, c] - p[r - m + 1, c])
            fz[r, i] = bz[j, i] * d

    def flux_native(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T),
                    bx: wp.array2d(dtype=T), bz: wp.array2d(dtype=T), r0: int, r1: int, s0: int, s1: int,
                    nz1: int, nx1: int):
        ...

    fnative = wp.func_native(_flux_snippet(order, c_type(dtype)))(named(flux_native, "flux_rows_native"))

    def flux_rows(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T),
                  bx: wp.array2d(dtype=T), bz: wp.array2d(dtype=T), row0: int, row1: int, s0: int, s1: int,
                  nz1: int, nx1: int):
        r0 = row0 + wp.tid() * wp.static(ROW_BLOCK)
        r1 = wp.min(r0 + wp.static(ROW_BLOCK), row1)
        fnative(p, fx, fz, bx, bz, r0, r1, s0, s1, nz1, nx1)

    return {name: wp.kernel(named(fn, f"density_{name}"), **OPTS)
            for fn, name in ((flux_cell, "flux_cell"), (flux_rows, "flux_rows"))}


@lru_cache(maxsize=None)
def update_kernels(order: int, dtype: str, mechanisms: int) -> dict[str, wp.Kernel]:
    """Pass 2, the node update from the stored fluxes (``common.divergence_func``,
    ``common.advance_func``):

        δ[j, i] = Σ_m β_m (Fx[j, i+m−½] − Fx[j, i−m+½] + Fz[j+m−½, i] − Fz[j−m+½, i])
        ξ_l = η_l + W_l δ,   η_l ← e_l η_l + (1 + e_l) W_l δ   (l = 1..L)
        q[j, i] ← 2 p[j, i] − q[j, i] + Kt[j, i] δ − Σ_l ξ_l

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".
    mechanisms : int
        Relaxation mechanisms L (0: lossless).

    Returns
    -------
    dict of str to warp.Kernel
        ``update_cell`` over ``(rows, columns)`` from (row0, col0) (args ``p, q, fx, fz, kt, xi,
        w, decay, row0, col0, nz1, nx1``); ``update_rows`` over the blocks from row0, every
        column outside [s0, s1) (``p, q, fx, fz, kt, xi, w, decay, row0, row1, s0, s1, nz1,
        nx1``).
    """
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))
    div_f = divergence_func(order, dtype)
    advance_f = advance_func(order, dtype, L)

    def update_cell(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                    fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                    w: wp.array3d(dtype=T), decay: wp.array(dtype=T), row0: int, col0: int, nz1: int, nx1: int):
        jj, ii = wp.tid()
        j = jj + row0
        i = ii + col0
        advance_f(p, q, kt, xi, w, decay, j, i, div_f(fx, fz, j, i))

    def update_native(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                      fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                      w: wp.array3d(dtype=T), decay: wp.array(dtype=T), r0: int, r1: int, s0: int, s1: int,
                      nz1: int, nx1: int):
        ...

    unative = wp.func_native(_update_snippet(order, c_type(dtype), L))(named(update_native, "update_rows_native"))

    def update_rows(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                    fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                    w: wp.array3d(dtype=T), decay: wp.array(dtype=T), row0: int, row1: int, s0: int, s1: int,
                    nz1: int, nx1: int):
        r0 = row0 + wp.tid() * wp.static(ROW_BLOCK)
        r1 = wp.min(r0 + wp.static(ROW_BLOCK), row1)
        unative(p, q, fx, fz, kt, xi, w, decay, r0, r1, s0, s1, nz1, nx1)

    return {name: wp.kernel(named(fn, f"density_{name}"), **OPTS)
            for fn, name in ((update_cell, "update_cell"), (update_rows, "update_rows"))}


@lru_cache(maxsize=None)
def fold_kernels(order: int, dtype: str, mechanisms: int) -> dict[str, wp.Kernel]:
    """The folded node update: the columns [c0, c1) of a row where the buoyancy is constant
    (bx0 = ``bxr[j]``, bz0 = ``bzr[j]``) with the stencil γ = β ∗ β,

        δ[j, i] = bx0 (γ_0 p[j, i] + Σ_k γ_k (p[j, i+k] + p[j, i−k]))
                + bz0 (γ_0 p[j, i] + Σ_k γ_k (p[j+k, i] + p[j−k, i])),   k = 1..2M−1,

    the other columns from the stored fluxes as in pass 2; then the same advance (memories and
    leapfrog).

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".
    mechanisms : int
        Relaxation mechanisms L (0: lossless).

    Returns
    -------
    dict of str to warp.Kernel
        ``fold_cell`` over ``(rows, nx1)`` from row0 (args ``p, q, fx, fz, kt, xi, w, decay,
        bxr, bzr, row0, c0, c1, nz1, nx1``); ``fold_rows`` over the blocks from row0
        (``…, bzr, row0, row1, c0, c1, nz1, nx1``).
    """
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))
    div_f = divergence_func(order, dtype)
    advance_f = advance_func(order, dtype, L)
    gamma = [float(g) for g in folded_coefficients(order)]

    def fold_cell(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                  fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                  w: wp.array3d(dtype=T), decay: wp.array(dtype=T), bxr: wp.array(dtype=T),
                  bzr: wp.array(dtype=T), row0: int, c0: int, c1: int, nz1: int, nx1: int):
        jj, i = wp.tid()
        j = jj + row0
        r = j + M
        c = i + M
        d = T(0.0)
        if i >= c0 and i < c1:
            dx = T(wp.static(gamma[0])) * p[r, c]
            dz = T(wp.static(gamma[0])) * p[r, c]
            for k in range(1, wp.static(order)):
                dx += T(wp.static(gamma[k])) * (p[r, c + k] + p[r, c - k])
                dz += T(wp.static(gamma[k])) * (p[r + k, c] + p[r - k, c])
            d = bxr[j] * dx + bzr[j] * dz
        else:
            d = div_f(fx, fz, j, i)
        advance_f(p, q, kt, xi, w, decay, j, i, d)

    def fold_native(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                    fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                    w: wp.array3d(dtype=T), decay: wp.array(dtype=T), bxr: wp.array(dtype=T),
                    bzr: wp.array(dtype=T), r0: int, r1: int, c0: int, c1: int, nz1: int, nx1: int):
        ...

    knative = wp.func_native(_update_snippet(order, c_type(dtype), L, folded=True))(named(fold_native,
                                                                                        "fold_rows_native"))

    def fold_rows(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), fx: wp.array2d(dtype=T),
                  fz: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                  w: wp.array3d(dtype=T), decay: wp.array(dtype=T), bxr: wp.array(dtype=T),
                  bzr: wp.array(dtype=T), row0: int, row1: int, c0: int, c1: int, nz1: int, nx1: int):
        r0 = row0 + wp.tid() * wp.static(ROW_BLOCK)
        r1 = wp.min(r0 + wp.static(ROW_BLOCK), row1)
        knative(p, q, fx, fz, kt, xi, w, decay, bxr, bzr, r0, r1, c0, c1, nz1, nx1)

    return {name: wp.kernel(named(fn, f"density_{name}"), **OPTS)
            for fn, name in ((fold_cell, "fold_cell"), (fold_rows, "fold_rows"))}
