"""The interface exchange between tiles: the fills, row copies and scatters that couple them,
the only kernels that read another tile's arrays (a side's mirror ghost nodes are
kernels/boundary.py's).

The gathers (``gather_kernels``) work on a precomputed sparse matrix in compressed-row form
(one row per target node, in the arrays' padded index space), so each thread writes one node
and reads only — no atomics, the same result on every device, and every launch can be
recorded and captured:

    fill:    p_t[r, c] ← a·p_t[r, c] + Σ_k w_k · p_s[r_k, c_k];   q_t[r, c] ← 2 p_t[r, c]
             (a = 0 or 1; the second write only with ``twice``)                  (``fill``)
    scatter: q_t[r, c] += Σ_k w_k · q_s[r_k, c_k]                               (``scatter``)

``fill`` sets a node that is not an unknown (a fine tile's band over its coarse neighbour) to
the interpolation of the neighbour's nodes and sets its previous level to twice that, so that
the next update leaves its divergence there: with Kt = 1 at such a node,
q ← 2p − q + δ = δ. ``scatter`` then hands those divergences back to the unknowns they were
interpolated from, through the transpose of the interpolation (interface.py): the coupled
operator is the symmetric one of an energy, so the scheme conserves it. These two are the
CUDA form (one thread per target node; on the CPU, ``form="cell"``).

The CPU form of one edge is separable (``edge_kernels``, the maps of ``EdgeMap``): along the
edge a short row operator P (the 6-point Lagrange, mirrored at the sides) shared by every
lattice row, across it a dense ν of the band rows by the lattice rows, applied to whole rows
so that the compiler vectorises it:

    fill:    R[J, :] = s_J P C[row_J, :],  R[k_m, :] = m ∘ F[fine_m, :]  (the fine lattice rows:
                                                the edge row, k_0 = 0, and the rows read below it),
             F[band_b, :] = Σ_J ν_bJ R[J, :],  F_other[band_b, :] = 2 F[band_b, :]
    scatter: S[J, :] = Σ_b ν_bJ F'[band_b, :],
             C'[row_J, :] += Kt ∘ s_J (h/H)² Pᵀ S[J, :],  F'[fine_m, :] += Kt ∘ m ∘ S[k_m, :]

The same sums as the gathers, in the same order for the fill (bit-identical) and to round-off
for the scatter (Kt is applied after the sum; tests/kernels/test_exchange_forms.py).

A copy edge (two tiles of one spacing and one order) needs no map: ``copy_rows`` copies a
neighbour's rows into a tile's ghost rows, interior columns only,

    dst[dst_row + r, M:−M] = src[src_row + r, M:−M]   for r < rows   (M = ``halo``).
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.kernels import c_type, warp_dtype


@dataclass(frozen=True)
class GatherKernels:
    """The gathers of one precision, both forms.

    Attributes
    ----------
    fill, scatter : warp.Kernel
        One thread per target node (the CUDA form), launched over the map's targets.
    fill_rows, scatter_rows : warp.Kernel
        The same sums in the same order, every target in one loop, launched over 1: the CPU form
        of the gathers that have no separable form (warpsonar/coupling/patches.py).

    Args: the fills ``p_t, q_t, rows, cols, ptr, src_rows, src_cols, weights, p_s, add, twice``,
    the scatters ``q_t, rows, cols, ptr, src_rows, src_cols, weights, q_s`` (the target's
    array, the map in compressed-row form, the source's array).
    """

    fill: wp.Kernel
    scatter: wp.Kernel
    fill_rows: wp.Kernel = None
    scatter_rows: wp.Kernel = None


_GATHER = """
    const long st = p_t.shape[1], ss = p_s.shape[1];
    const int nt = (int)rows.shape[0];
    const int* __restrict__ R = (const int*)rows.data;
    const int* __restrict__ Cc = (const int*)cols.data;
    const int* __restrict__ P = (const int*)ptr.data;
    const int* __restrict__ SR = (const int*)src_rows.data;
    const int* __restrict__ SC = (const int*)src_cols.data;
    const T* __restrict__ Wt = (const T*)weights.data;
    const T* __restrict__ src = (const T*)p_s.data;
    T* __restrict__ dst = (T*)p_t.data;
    for (int k = 0; k < nt; ++k) {
        const long at = (long)R[k] * st + Cc[k];
        T acc = INIT;
        for (int e = P[k]; e < P[k + 1]; ++e) acc += Wt[e] * src[(long)SR[e] * ss + SC[e]];
        dst[at] = FINAL;
        TWICE
    }
"""


_EDGE_FILL = """
    const long sc = p_c.shape[1], sf = p_f.shape[1], sr = R.shape[1];
    const int nf = (int)R.shape[1], nJ = (int)R.shape[0], nb = (int)nu.shape[0];
    const int nC = (int)coarse_rows.shape[0], nF = (int)fine_rows.shape[0];
    const long Mf = (sf - nf) / 2;
    const int* __restrict__ AP = (const int*)along_ptr.data;
    const int* __restrict__ AC = (const int*)along_cols.data;
    const T* __restrict__ AW = (const T*)along_weights.data;
    const int* __restrict__ CR = (const int*)coarse_rows.data;
    const int* __restrict__ FR = (const int*)fine_rows.data;
    const T* __restrict__ CS = (const T*)coarse_signs.data;
    const int* __restrict__ BR = (const int*)band_rows.data;
    const T* __restrict__ NU = (const T*)nu.data;
    const T* __restrict__ MK = (const T*)mask.data;
    T* __restrict__ Rd = (T*)R.data;
    for (int J = 1; J <= nC; ++J) {
        T* __restrict__ dst = Rd + J * sr;
        const T s = CS[J - 1];
        if (s == (T)0) { for (int i = 0; i < nf; ++i) dst[i] = (T)0; continue; }
        const T* __restrict__ src = (const T*)p_c.data + (long)CR[J - 1] * sc;
        for (int i = 0; i < nf; ++i) {
            T acc = (T)0;
            for (int e = AP[i]; e < AP[i + 1]; ++e) acc += (s * AW[e]) * src[AC[e]];
            dst[i] = acc;
        }
    }
    for (int m = 0; m < nF; ++m) {                 // the fine lattice rows: buffer row 0, then nC + m
        const T* __restrict__ src = (const T*)p_f.data + (long)FR[m] * sf + Mf;
        T* __restrict__ dst = Rd + (m == 0 ? 0 : nC + m) * sr;
        for (int i = 0; i < nf; ++i) dst[i] = MK[i] * src[i];
    }
    for (int b = 0; b < nb; ++b) {
        T* __restrict__ dst = (T*)p_f.data + (long)BR[b] * sf + Mf;
        T* __restrict__ dst2 = (T*)q_f.data + (long)BR[b] * sf + Mf;
        const T* __restrict__ w = NU + (long)b * nJ;
        for (int i = 0; i < nf; ++i) dst[i] = (T)0;
        for (int J = 0; J < nJ; ++J) {
            const T wj = w[J];
            if (wj == (T)0) continue;
            const T* __restrict__ src = Rd + J * sr;
            for (int i = 0; i < nf; ++i) dst[i] += wj * src[i];
        }
        for (int i = 0; i < nf; ++i) dst2[i] = (T)2 * dst[i];
    }
"""

_EDGE_SCATTER = """
    const long sc = q_c.shape[1], sf = q_f.shape[1], sr = S.shape[1];
    const long skc = kt_c.shape[1], skf = kt_f.shape[1];
    const int nf = (int)S.shape[1], nJ = (int)S.shape[0], nb = (int)nu.shape[0];
    const int nc = (int)kt_c.shape[1];
    const int nC = (int)coarse_rows.shape[0], nF = (int)fine_rows.shape[0];
    const long Mf = (sf - nf) / 2, Mc = (sc - nc) / 2;
    const int* __restrict__ RP = (const int*)restrict_ptr.data;
    const int* __restrict__ RC = (const int*)restrict_cols.data;
    const T* __restrict__ RW = (const T*)restrict_weights.data;
    const int* __restrict__ CR = (const int*)coarse_rows.data;
    const int* __restrict__ FR = (const int*)fine_rows.data;
    const T* __restrict__ CS = (const T*)coarse_signs.data;
    const int* __restrict__ BR = (const int*)band_rows.data;
    const T* __restrict__ NU = (const T*)nu.data;
    const T* __restrict__ MK = (const T*)mask.data;
    T* __restrict__ Sd = (T*)S.data;
    for (int J = 0; J < nJ; ++J) {
        T* __restrict__ dst = Sd + J * sr;
        for (int i = 0; i < nf; ++i) dst[i] = (T)0;
        for (int b = 0; b < nb; ++b) {
            const T wb = NU[(long)b * nJ + J];
            if (wb == (T)0) continue;
            const T* __restrict__ src = (const T*)q_f.data + (long)BR[b] * sf + Mf;
            for (int i = 0; i < nf; ++i) dst[i] += wb * src[i];
        }
    }
    for (int J = 1; J <= nC; ++J) {
        const T s = CS[J - 1];
        if (s == (T)0) continue;
        const T* __restrict__ src = Sd + J * sr;
        T* __restrict__ dst = (T*)q_c.data + (long)CR[J - 1] * sc + Mc;
        const T* __restrict__ kt = (const T*)kt_c.data + (long)(CR[J - 1] - Mc) * skc;
        for (int I = 0; I < nc; ++I) {
            T acc = (T)0;
            for (int e = RP[I]; e < RP[I + 1]; ++e) acc += RW[e] * src[RC[e]];
            dst[I] += kt[I] * (s * acc);
        }
    }
    for (int m = 0; m < nF; ++m) {
        T* __restrict__ dst = (T*)q_f.data + (long)FR[m] * sf + Mf;
        const T* __restrict__ kt = (const T*)kt_f.data + (long)(FR[m] - Mf) * skf;
        const T* __restrict__ src = Sd + (m == 0 ? 0 : nC + m) * sr;
        for (int i = 0; i < nf; ++i) dst[i] += kt[i] * (MK[i] * src[i]);
    }
"""


_COPY_ROWS = """
    const long s = dst.shape[1], n = s - 2 * (long)halo;
    for (int r = 0; r < rows; ++r) {
        T* __restrict__ d = (T*)dst.data + (long)(dst_row + r) * s + halo;
        const T* __restrict__ x = (const T*)src.data + (long)(src_row + r) * s + halo;
        for (long i = 0; i < n; ++i) d[i] = x[i];
    }
"""


@dataclass(frozen=True)
class EdgeKernels:
    """The separable CPU form of one edge's fill and scatter, and a copy edge's row copy.

    Attributes
    ----------
    fill : warp.Kernel
        Launched over 1; args ``p_c, p_f, q_f, R, coarse_rows, coarse_signs, fine_rows,
        along_ptr, along_cols, along_weights, nu, band_rows, mask``.
    scatter : warp.Kernel
        Launched over 1; args ``q_c, q_f, S, kt_c, kt_f, coarse_rows, coarse_signs, fine_rows,
        restrict_ptr, restrict_cols, restrict_weights, nu, band_rows, mask``.
    copy_rows : warp.Kernel
        Launched over 1; args ``dst, src, dst_row, src_row, rows, halo``:
        dst[dst_row + r, M:−M] = src[src_row + r, M:−M] for r < rows.

    C, F: the coarse and fine tiles' arrays; R, S: the edge's buffers of lattice rows
    (``EdgeMap``).
    """

    fill: wp.Kernel
    scatter: wp.Kernel
    copy_rows: wp.Kernel


@lru_cache(maxsize=None)
def edge_kernels(dtype: str = "float32") -> EdgeKernels:
    """The separable row loops of one precision (built once per process):

        fill:     R[J, :] = s_J P C[row_J, :],  R[k_m, :] = m ∘ F[fine_m, :],
                  F[band_b, :] = Σ_J ν_bJ R[J, :],  F_other[band_b, :] = 2 F[band_b, :]
        scatter:  S[J, :] = Σ_b ν_bJ F'[band_b, :],
                  C'[row_J, :] += Kt ∘ s_J (h/H)² Pᵀ S[J, :],  F'[fine_m, :] += Kt ∘ m ∘ S[k_m, :]
        copy:     dst[dst_row + r, M:−M] = src[src_row + r, M:−M]   (r < rows)

    (the module docstring names the terms).

    Parameters
    ----------
    dtype : str
        "float32" or "float64".

    Returns
    -------
    EdgeKernels
    """
    T = warp_dtype(dtype)
    I = wp.array(dtype=int)
    V = wp.array(dtype=T)
    A2 = wp.array2d(dtype=T)

    def fill_native(p_c: A2, p_f: A2, q_f: A2, R: A2, coarse_rows: I, coarse_signs: V, fine_rows: I,
                    along_ptr: I, along_cols: I, along_weights: V, nu: A2, band_rows: I, mask: V):
        ...

    def scatter_native(q_c: A2, q_f: A2, S: A2, kt_c: A2, kt_f: A2, coarse_rows: I, coarse_signs: V,
                       fine_rows: I, restrict_ptr: I, restrict_cols: I, restrict_weights: V, nu: A2,
                       band_rows: I, mask: V):
        ...

    def copy_native(dst: A2, src: A2, dst_row: int, src_row: int, rows: int, halo: int):
        ...

    ct = c_type(dtype)
    copy_native.__name__ = copy_native.__qualname__ = f"copy_rows_native_{dtype}"
    cn = wp.func_native(_COPY_ROWS.replace("T", ct))(copy_native)

    def copy_rows(dst: A2, src: A2, dst_row: int, src_row: int, rows: int, halo: int):
        cn(dst, src, dst_row, src_row, rows, halo)

    copy_rows.__name__ = copy_rows.__qualname__ = f"copy_rows_{dtype}"
    fill_native.__name__ = fill_native.__qualname__ = f"edge_fill_native_{dtype}"
    scatter_native.__name__ = scatter_native.__qualname__ = f"edge_scatter_native_{dtype}"
    fn = wp.func_native(_EDGE_FILL.replace("T", ct))(fill_native)
    sn = wp.func_native(_EDGE_SCATTER.replace("T", ct))(scatter_native)

    def edge_fill(p_c: A2, p_f: A2, q_f: A2, R: A2, coarse_rows: I, coarse_signs: V, fine_rows: I,
                  along_ptr: I, along_cols: I, along_weights: V, nu: A2, band_rows: I, mask: V):
        fn(p_c, p_f, q_f, R, coarse_rows, coarse_signs, fine_rows, along_ptr, along_cols, along_weights, nu,
           band_rows, mask)

    def edge_scatter(q_c: A2, q_f: A2, S: A2, kt_c: A2, kt_f: A2, coarse_rows: I, coarse_signs: V,
                     fine_rows: I, restrict_ptr: I, restrict_cols: I, restrict_weights: V, nu: A2,
                     band_rows: I, mask: V):
        sn(q_c, q_f, S, kt_c, kt_f, coarse_rows, coarse_signs, fine_rows, restrict_ptr, restrict_cols,
           restrict_weights, nu, band_rows, mask)

    edge_fill.__name__ = edge_fill.__qualname__ = f"edge_fill_rows_{dtype}"
    edge_scatter.__name__ = edge_scatter.__qualname__ = f"edge_scatter_rows_{dtype}"
    opts = dict(enable_backward=False, module="unique")
    return EdgeKernels(fill=wp.kernel(edge_fill, **opts), scatter=wp.kernel(edge_scatter, **opts),
                       copy_rows=wp.kernel(copy_rows, **opts))


@lru_cache(maxsize=None)
def gather_kernels(dtype: str = "float32") -> GatherKernels:
    """The sparse gathers of one precision (built once per process), over the target nodes k:

        fill:     p_t[r_k, c_k] ← a·p_t[r_k, c_k] + Σ_e w_e p_s[r_e, c_e]   (a = ``add``),
                  q_t[r_k, c_k] ← 2 p_t[r_k, c_k] where ``twice``
        scatter:  q_t[r_k, c_k] += Σ_e w_e q_s[r_e, c_e]

    e over the map's entries ptr[k] … ptr[k + 1] − 1.

    Parameters
    ----------
    dtype : str
        "float32" or "float64".

    Returns
    -------
    GatherKernels
    """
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

    fill.__name__ = fill.__qualname__ = f"gather_fill_{dtype}"
    scatter.__name__ = scatter.__qualname__ = f"gather_scatter_{dtype}"
    ct = c_type(dtype)
    I = wp.array(dtype=int)
    A2 = wp.array2d(dtype=T)

    def fill_native(p_t: A2, q_t: A2, rows: I, cols: I, ptr: I, src_rows: I, src_cols: I,
                    weights: wp.array(dtype=T), p_s: A2, add: int, twice: int):
        ...

    def scatter_native(p_t: A2, rows: I, cols: I, ptr: I, src_rows: I, src_cols: I,
                       weights: wp.array(dtype=T), p_s: A2):
        ...

    fill_native.__name__ = fill_native.__qualname__ = f"gather_fill_native_{dtype}"
    scatter_native.__name__ = scatter_native.__qualname__ = f"gather_scatter_native_{dtype}"
    twice_code = "if (twice) ((T*)q_t.data)[at] = (T)2 * acc;".replace("T", ct)
    code = lambda twice, init, final: (_GATHER.replace("TWICE", twice).replace("INIT", init)
                                       .replace("FINAL", final).replace("T", ct))
    fn = wp.func_native(code(twice_code, "(add ? dst[at] : (T)0)", "acc"))(fill_native)        # as ``fill``
    sn = wp.func_native(code("", "(T)0", "dst[at] + acc"))(scatter_native)                     # as ``scatter``

    def fill_rows(p_t: A2, q_t: A2, rows: I, cols: I, ptr: I, src_rows: I, src_cols: I,
                  weights: wp.array(dtype=T), p_s: A2, add: int, twice: int):
        fn(p_t, q_t, rows, cols, ptr, src_rows, src_cols, weights, p_s, add, twice)

    def scatter_rows(q_t: A2, rows: I, cols: I, ptr: I, src_rows: I, src_cols: I,
                     weights: wp.array(dtype=T), q_s: A2):
        sn(q_t, rows, cols, ptr, src_rows, src_cols, weights, q_s)

    fill_rows.__name__ = fill_rows.__qualname__ = f"gather_fill_rows_{dtype}"
    scatter_rows.__name__ = scatter_rows.__qualname__ = f"gather_scatter_rows_{dtype}"
    opts = dict(enable_backward=False, module="unique")
    return GatherKernels(fill=wp.kernel(fill, **opts), scatter=wp.kernel(scatter, **opts),
                       fill_rows=wp.kernel(fill_rows, **opts), scatter_rows=wp.kernel(scatter_rows, **opts))
