"""Halo exchange between tiles: sparse gathers, the only kernels that read another tile's arrays.

Both kernels work on a precomputed sparse matrix in compressed-row form (one row per target
node, in the arrays' padded index space), so each thread writes one node and reads only —
no atomics, the same result on every device, and every launch can be recorded and captured:

    fill:    p_t[r, c] ← a·p_t[r, c] + Σ_k w_k · p_s[r_k, c_k];   q_t[r, c] ← 2 p_t[r, c]
             (a = 0 or 1; the second write only with ``twice``)                  (``fill``)
    scatter: q_t[r, c] += Σ_k w_k · q_s[r_k, c_k]                               (``scatter``)

``fill`` sets a node that is not an unknown (a fine tile's band over its coarse neighbour) to
the interpolation of the neighbour's nodes and sets its previous level to twice that, so that
the next update leaves its divergence there: with Kt = 1 at such a node,
q ← 2p − q + δ = δ. ``scatter`` then hands those divergences back to the unknowns they were
interpolated from, through the transpose of the interpolation (interface.py): the coupled
operator is the symmetric one of an energy, so the scheme conserves it. Warp kernels, used on
both devices (the work is a few rows per interface).
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from . import c_type, warp_dtype


@dataclass(frozen=True)
class HaloKernels:
    """``fill``/``scatter``: one thread per target (CUDA form); ``*_rows``: one native loop over
    all targets, launched over 1 (CPU form: Warp's CPU threads cost ~20 ns each)."""

    fill: wp.Kernel
    scatter: wp.Kernel
    fill_rows: wp.Kernel
    scatter_rows: wp.Kernel


def _loop_snippet(ctype: str, fill: bool) -> str:
    T = ctype
    src = "p_s" if fill else "q_s"
    tgt = "p_t" if fill else "q_t"
    body = ("acc = add ? tr[c] : (T)0;" if fill else "acc = (T)0;").replace("(T)", f"({T})")
    store = (f"tr[c] = acc; if (twice) (({T}*)q_t.data)[(long)r * sq + c] = ({T})2 * acc;" if fill
             else "tr[c] += acc;")
    return f"""
    const long st = {tgt}.shape[1], ss = {src}.shape[1];
    const long sq = {"q_t.shape[1]" if fill else "0"};
    (void)sq;
    const int* __restrict__ R = (const int*)rows.data;
    const int* __restrict__ C = (const int*)cols.data;
    const int* __restrict__ P = (const int*)ptr.data;
    const int* __restrict__ SR = (const int*)src_rows.data;
    const int* __restrict__ SC = (const int*)src_cols.data;
    const {T}* __restrict__ W = (const {T}*)weights.data;
    const {T}* __restrict__ S = (const {T}*){src}.data;
    for (int k = 0; k < n; ++k) {{
        const long r = R[k], c = C[k];
        {T}* tr = ({T}*){tgt}.data + r * st;
        {T} {body}
        for (int e = P[k]; e < P[k + 1]; ++e) acc += W[e] * S[(long)SR[e] * ss + SC[e]];
        {store}
    }}
"""


@lru_cache(maxsize=None)
def halo_kernels(dtype: str = "float32") -> HaloKernels:
    T = warp_dtype(dtype)

    def fill(p_t: wp.array2d(dtype=T), q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int),
             cols: wp.array(dtype=int), ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int),
             src_cols: wp.array(dtype=int), weights: wp.array(dtype=T), p_s: wp.array2d(dtype=T), add: int,
             twice: int):
        k = wp.tid()
        acc = T(0.0)
        if add != 0:
            acc = p_t[rows[k], cols[k]]
        for e in range(ptr[k], ptr[k + 1]):
            acc += weights[e] * p_s[src_rows[e], src_cols[e]]
        p_t[rows[k], cols[k]] = acc
        if twice != 0:
            q_t[rows[k], cols[k]] = T(2.0) * acc

    def scatter(q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int), cols: wp.array(dtype=int),
                ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int), src_cols: wp.array(dtype=int),
                weights: wp.array(dtype=T), q_s: wp.array2d(dtype=T)):
        k = wp.tid()
        acc = T(0.0)
        for e in range(ptr[k], ptr[k + 1]):
            acc += weights[e] * q_s[src_rows[e], src_cols[e]]
        q_t[rows[k], cols[k]] = q_t[rows[k], cols[k]] + acc

    def fill_native(p_t: wp.array2d(dtype=T), q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int),
                    cols: wp.array(dtype=int), ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int),
                    src_cols: wp.array(dtype=int), weights: wp.array(dtype=T), p_s: wp.array2d(dtype=T), add: int,
                    twice: int, n: int):
        ...

    def scatter_native(q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int), cols: wp.array(dtype=int),
                       ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int), src_cols: wp.array(dtype=int),
                       weights: wp.array(dtype=T), q_s: wp.array2d(dtype=T), n: int):
        ...

    fill_native.__name__ = fill_native.__qualname__ = f"halo_fill_native_{dtype}"
    scatter_native.__name__ = scatter_native.__qualname__ = f"halo_scatter_native_{dtype}"
    fn = wp.func_native(_loop_snippet(c_type(dtype), True))(fill_native)
    sn = wp.func_native(_loop_snippet(c_type(dtype), False))(scatter_native)

    def fill_rows(p_t: wp.array2d(dtype=T), q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int),
                  cols: wp.array(dtype=int), ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int),
                  src_cols: wp.array(dtype=int), weights: wp.array(dtype=T), p_s: wp.array2d(dtype=T), add: int,
                  twice: int, n: int):
        fn(p_t, q_t, rows, cols, ptr, src_rows, src_cols, weights, p_s, add, twice, n)

    def scatter_rows(q_t: wp.array2d(dtype=T), rows: wp.array(dtype=int), cols: wp.array(dtype=int),
                     ptr: wp.array(dtype=int), src_rows: wp.array(dtype=int), src_cols: wp.array(dtype=int),
                     weights: wp.array(dtype=T), q_s: wp.array2d(dtype=T), n: int):
        sn(q_t, rows, cols, ptr, src_rows, src_cols, weights, q_s, n)

    fill_rows.__name__ = fill_rows.__qualname__ = f"halo_fill_rows_{dtype}"
    scatter_rows.__name__ = scatter_rows.__qualname__ = f"halo_scatter_rows_{dtype}"
    fill.__name__ = fill.__qualname__ = f"halo_fill_{dtype}"
    scatter.__name__ = scatter.__qualname__ = f"halo_scatter_{dtype}"
    opts = dict(enable_backward=False, module="unique")
    return HaloKernels(fill=wp.kernel(fill, **opts), scatter=wp.kernel(scatter, **opts),
                       fill_rows=wp.kernel(fill_rows, **opts), scatter_rows=wp.kernel(scatter_rows, **opts))
