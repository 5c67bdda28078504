"""The fourth-order time correction of the leapfrog (the modified-equation scheme, Dablain 1986).

The leapfrog pⁿ⁺¹ − 2pⁿ + pⁿ⁻¹ = Δt² L pⁿ has the truncation error (Δt⁴/12) ∂⁴p/∂t⁴ + O(Δt⁶);
since ∂⁴p/∂t⁴ = L²p, adding (Δt⁴/12) L² pⁿ to the update makes the scheme fourth order in time
(Dablain 1986). The correction only needs to be second-order accurate in space: it is
multiplied by Δt⁴, so the error it leaves is O(Δt² h²) on top of the stencil's own. Where the
buoyancy b is constant (the water: Δt² L = g Δ with g = Kt b = (c Δt)² per node), it is two
passes of the five-point Laplacian Δ (coefficients :func:`warpsonar.stencils.d2_coefficients`
of order 2) over the nodes the stepper chose (``TileStepper._correction_plan``):

    pass 1 (``laplace``, with the fluxes):  s[j, i] = tc[j, i] Δ p[j, i],      tc = χ g
    pass 2 (``apply``, after the update):   q[j, i] += tg[j, i] Δ s[j, i],     tg = g / 12

    Δ u[j, i] = a₁ (u[j, i+1] + u[j, i−1]) / Δx² + a₁ (u[j+1, i] + u[j−1, i]) / Δz²
                + a₀ (1/Δx² + 1/Δz²) u[j, i],     (a₀, a₁) = (−2, 1)

with p = pⁿ and q = pⁿ⁺¹ (the leapfrog's result), χ the nodes whose four neighbours are plain
nodes (or held at zero), and s zero elsewhere. In general (a tiled run's interface weights W in
Kt = Δt² K / W, a slowly varying b) the tables are tc = χ (Δt² K b)² / (Kt γ₀) and
tg = Kt γ₀ / 12, γ₀ one constant per tile (``TileStepper._correction_plan``): tg tc is the
physical (c Δt)⁴ and in the 1/Kt-weighted inner product of the energy the correction is
(γ₀/12) Δᵀ diag(tc) Δ, symmetric and negative semi-definite: the scheme keeps a
discrete energy (warpsonar/energy.py) and, since it only lowers the operator's spectrum by
(c Δt)² Δ²/12 — at the CFL limit at most 1/3 of it at order 2, 0.18 at order 4, 0.12 at order
8 — the leapfrog's limit.

For a Fourier mode the correction removes all but κ²/6 of the leapfrog's phase error on an axis
(κ = k h; 7.6 % at 9.3 points per wavelength, 17 % at 6.2), the five-point Δ² being short of L²
by that much.

Forms: ``*_cell`` over ``(rows, columns)`` from (row0, col0), one thread per node (CUDA);
``*_rows`` over bands of ROW_BAND rows, each a native loop over its rows' columns [c0, c1)
(CPU). Both evaluate the same expression in the same order. Arrays ``src``/``dst`` carry the
tile's M ghost nodes (its padded shape); ``coef`` has the tile's node shape.
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from ..stencils import d2_coefficients
from . import c_type, warp_dtype

#: Rows per CPU work item of the row form.
ROW_BAND = 32

#: The spatial order of the correction's Laplacian (its coefficient table, d2_coefficients).
CORRECTION_ORDER = 2


@dataclass(frozen=True)
class CorrectionKernels:
    """Both passes of the correction for one precision and ghost width, in both forms.

    Arguments: cell forms ``src, dst, coef, cx, cz, row0, col0``; row forms ``src, dst, coef,
    cx, cz, row0, row1, c0, c1, nx1`` (cx = 1/Δx², cz = 1/Δz²). ``laplace``: dst = coef · Δ src;
    ``apply``: dst += coef · Δ src.
    """

    dtype: str
    halo: int
    laplace_cell: wp.Kernel
    laplace_rows: wp.Kernel
    apply_cell: wp.Kernel
    apply_rows: wp.Kernel
    band: int = ROW_BAND

    def all(self) -> tuple:
        return (self.laplace_cell, self.laplace_rows, self.apply_cell, self.apply_rows)


def _row_snippet(ctype: str, halo: int, accumulate: bool) -> str:
    a0, a1 = (float(v) for v in d2_coefficients(CORRECTION_ORDER))
    lit = (lambda v: f"({v!r}f)") if ctype == "float" else (lambda v: f"({v!r})")
    T, M = ctype, halo
    store = "o[i] += k[i] * l;" if accumulate else "o[i] = k[i] * l;"
    return f"""
#if defined(__x86_64__) || defined(__i386__)
    const unsigned int mxcsr = __builtin_ia32_stmxcsr();
    __builtin_ia32_ldmxcsr(mxcsr | 0x8040u);   // flush-to-zero + denormals-are-zero for this loop
#endif
    const long s = src.shape[1];
    const {T} c00 = {lit(a0)} * (cx + cz);
    for (int r = r0; r < r1; ++r) {{
        const {T}* __restrict__ a = (const {T}*)src.data + (long)(r + {M}) * s + {M};
        {T}* __restrict__ o = ({T}*)dst.data + (long)(r + {M}) * s + {M};
        const {T}* __restrict__ k = (const {T}*)coef.data + (long)r * nx1;
        for (int i = c0; i < c1; ++i) {{
            const {T} l = c00 * a[i] + {lit(a1)} * cx * (a[i + 1] + a[i - 1])
                        + {lit(a1)} * cz * (a[i + s] + a[i - s]);
            {store}
        }}
    }}
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_ldmxcsr(mxcsr);
#endif
"""


def _pass(T, M: int, a0: float, a1: float, accumulate: bool, name: str, tag: str, ctype: str) -> dict:
    """The cell and row kernels of one pass (its own closure: ``accumulate`` is static)."""
    opts = dict(enable_backward=False, module="unique")

    def cell(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef: wp.array2d(dtype=T), cx: T, cz: T,
             row0: int, col0: int):
        jj, ii = wp.tid()
        j = jj + row0
        i = ii + col0
        r = j + M
        c = i + M
        lap = (T(wp.static(a0)) * (cx + cz) * src[r, c] + T(wp.static(a1)) * cx * (src[r, c + 1] + src[r, c - 1])
               + T(wp.static(a1)) * cz * (src[r + 1, c] + src[r - 1, c]))
        if wp.static(accumulate):
            dst[r, c] = dst[r, c] + coef[j, i] * lap
        else:
            dst[r, c] = coef[j, i] * lap

    def native(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef: wp.array2d(dtype=T), cx: T, cz: T,
               r0: int, r1: int, c0: int, c1: int, nx1: int):
        ...

    native.__name__ = native.__qualname__ = f"correction_native_{tag}"
    loop = wp.func_native(_row_snippet(ctype, M, accumulate))(native)

    def rows(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef: wp.array2d(dtype=T), cx: T, cz: T,
             row0: int, row1: int, c0: int, c1: int, nx1: int):
        r0 = row0 + wp.tid() * wp.static(ROW_BAND)
        r1 = wp.min(r0 + wp.static(ROW_BAND), row1)
        loop(src, dst, coef, cx, cz, r0, r1, c0, c1, nx1)

    out = {}
    for fn, form in ((cell, "cell"), (rows, "rows")):
        fn.__name__ = fn.__qualname__ = f"correction_{form}_{tag}"
        out[f"{name}_{form}"] = wp.kernel(fn, **opts)
    return out


@lru_cache(maxsize=None)
def correction_kernels(dtype: str = "float32", halo: int = 2) -> CorrectionKernels:
    """Build (once per process) the correction's kernels for a precision and ghost width M."""
    a0, a1 = (float(v) for v in d2_coefficients(CORRECTION_ORDER))
    T = warp_dtype(dtype)
    M = int(halo)
    tag = f"m{M}_{dtype}"
    k = {}
    for accumulate, name in ((False, "laplace"), (True, "apply")):
        k.update(_pass(T, M, a0, a1, accumulate, name, f"{name}_{tag}", c_type(dtype)))
    return CorrectionKernels(dtype=dtype, halo=M, **k)
