"""The fourth-order time correction of the leapfrog (the modified-equation scheme, Dablain 1986).

The leapfrog pⁿ⁺¹ − 2pⁿ + pⁿ⁻¹ = Δt² L pⁿ has the truncation error (Δt⁴/12) ∂⁴p/∂t⁴ + O(Δt⁶);
since ∂⁴p/∂t⁴ = L²p, adding (Δt⁴/12) L² pⁿ to the update makes the scheme fourth order in time
(Dablain 1986). The correction is multiplied by Δt⁴, so a second-order L² would already leave
only O(Δt² h²) on top of the stencil's own error; the order-4 Laplacian used here (R = 2; the
order-2 one, R = 1, in an order-2 tile, whose ghost nodes reach one node) leaves O(Δt² h⁴).
Where the buoyancy b is constant (the water: Δt² L = g Δ with g = (c Δt)² per node), L² is
g Δ (g Δ), and the correction is two passes of that Laplacian Δ (coefficients a_m of
``warpsonar.grid.stencils.d2_coefficients``, ``CORRECTION_ORDER``) over the nodes the stepper
chose (``TileStepper._correction_plan``), with tables tc and tg whose product is g²/12:

    pass 1 (``laplace``, with the fluxes):  s[j, i] = tc[j, i] Δ p[j, i],    tc = χ (Δt² K b)² / Kt
    pass 2 (``apply``, after the update):   q[j, i] += tg[j, i] Δ s[j, i],   tg = Kt / 12

    Δ u[j, i] = a₀ (1/Δx² + 1/Δz²) u[j, i] + Σ_{m=1..R} a_m ((u[j, i+m] + u[j, i−m]) / Δx²
                                                          + (u[j+m, i] + u[j−m, i]) / Δz²)

with p = pⁿ and q = pⁿ⁺¹ (the leapfrog's result), Kt = Δt² K / W the tile's own (W: a tiled
run's interface weight, else 1), χ the nodes whose neighbours along the axes within R are plain
nodes, copies of a neighbour's (a copy edge's ghost rows), held at zero or the odd images
beyond a pressure-release side, and s zero elsewhere. Pass 1 writes s's odd images beyond the
odd sides too (the ghost nodes pass 2 reads there, as the update reads p's), so the correction
reaches a pressure-release surface. In the 1/Kt-weighted inner product of the energy the
correction is Δᵀ diag(tc) Δ / 12, symmetric and negative semi-definite: the scheme keeps a
discrete energy (warpsonar/solver/energy.py) and, since it only lowers the operator's spectrum by
(c Δt)² Δ²/12 — at the CFL limit at most 1/3 of it at orders 2 and 4, 0.25 at order 6, 0.22 at
order 8 — the leapfrog's limit.

For a Fourier mode along an axis the correction leaves 1 − λ_c²/λ² of the leapfrog's phase
error (λ, λ_c: the mode's eigenvalues of the stencil and of Δ): with an order-8 stencil 0.44 %
at 9.3 points per wavelength and 2.1 % at 6.2 (the order-2 Δ would leave 7.4 % and 16 %).

Forms: ``*_cell`` over ``(rows, columns)`` from (row0, col0), one thread per node (CUDA);
``*_rows`` over blocks of ROW_BLOCK rows, each a native loop over its rows' columns [c0, c1)
(CPU). Both evaluate the same expression in the same order. Arrays ``src``/``dst`` carry the
tile's M ghost nodes (its padded shape); ``coef`` has the tile's node shape.
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import CORRECTION_ORDER, d2_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, ROW_BLOCK, c_type, warp_dtype



@dataclass(frozen=True)
class CorrectionKernels:
    """Both passes of the correction for one precision and ghost width, in both forms.

    Arguments: cell forms ``src, dst, coef, cx, cz, row0, col0, nz1, nx1, ot, ob, ol, or``; row
    forms ``src, dst, coef, cx, cz, row0, row1, c0, c1, nz1, nx1, ot, ob, ol, or`` (cx = 1/Δx²,
    cz = 1/Δz²; ot … or: 1 where the top, bottom, left, right side is odd, a pressure-release
    side).

    Attributes
    ----------
    dtype, halo
        The precision and the ghost width M.
    laplace_cell, laplace_rows : warp.Kernel
        Pass 1: dst = coef · Δ src, and dst's ghost nodes beyond the odd sides the odd images of
        its first R rows or columns (pass 2 reads them, as the update reads p's).
    apply_cell, apply_rows : warp.Kernel
        Pass 2: dst += coef · Δ src.
    block : int
        Rows per block of the row forms (``ROW_BLOCK``).
    """

    dtype: str
    halo: int
    laplace_cell: wp.Kernel
    laplace_rows: wp.Kernel
    apply_cell: wp.Kernel
    apply_rows: wp.Kernel
    block: int = ROW_BLOCK

    def all(self) -> tuple:
        """Every kernel, to load on the device before any worker launches one."""
        return (self.laplace_cell, self.laplace_rows, self.apply_cell, self.apply_rows)


def _row_snippet(ctype: str, halo: int, coef: tuple, accumulate: bool) -> str:
    lit = (lambda v: f"({v!r}f)") if ctype == "float" else (lambda v: f"({v!r})")
    T, M, R = ctype, halo, len(coef) - 1
    lx = " + ".join(f"{lit(coef[m])} * (a[i + {m}] + a[i - {m}])" for m in range(1, R + 1))
    lz = " + ".join(f"{lit(coef[m])} * (a[i + {m} * s] + a[i - {m} * s])" for m in range(1, R + 1))
    if accumulate:
        store, ghosts = "o[i] += k[i] * l;", ""
    else:            # pass 1 also mirrors s oddly beyond the odd sides, as p is (pass 2 reads it there)
        store = "o[i] = k[i] * l;"
        ghosts = f"""
        if (ol) for (int m = 1; m <= {R}; ++m) o[-m] = -o[m];
        if (orr) for (int m = 1; m <= {R}; ++m) o[nx1 - 1 + m] = -o[nx1 - 1 - m];
        if ((ot && r >= 1 && r <= {R}) || (ob && r >= nz1 - 1 - {R} && r <= nz1 - 2)) {{
            const long g = (ot && r <= {R}) ? -r : 2L * (nz1 - 1) - r;
            {T}* __restrict__ og = ({T}*)dst.data + (g + {M}) * s + {M};
            for (int i = c0; i < c1; ++i) og[i] = -o[i];
        }}"""
    return f"""{FTZ_ON}
    const long s = src.shape[1];
    const {T} c00 = {lit(coef[0])} * (cx + cz);
    for (int r = r0; r < r1; ++r) {{
        const {T}* __restrict__ a = (const {T}*)src.data + (long)(r + {M}) * s + {M};
        {T}* __restrict__ o = ({T}*)dst.data + (long)(r + {M}) * s + {M};
        const {T}* __restrict__ k = (const {T}*)coef.data + (long)r * nx1;
        for (int i = c0; i < c1; ++i) {{
            const {T} l = c00 * a[i] + cx * ({lx}) + cz * ({lz});
            {store}
        }}{ghosts}
    }}
{FTZ_OFF}"""


def _pass(T, M: int, coef: tuple, accumulate: bool, name: str, tag: str, ctype: str) -> dict:
    """The cell and row kernels of one pass (its own closure: ``accumulate`` is static)."""
    opts = dict(enable_backward=False, module="unique")
    R = len(coef) - 1

    def cell(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef_: wp.array2d(dtype=T), cx: T, cz: T,
             row0: int, col0: int, nz1: int, nx1: int, ot: int, ob: int, ol: int, orr: int):
        jj, ii = wp.tid()
        j = jj + row0
        i = ii + col0
        r = j + M
        c = i + M
        lx = T(0.0)
        lz = T(0.0)
        for m in range(1, wp.static(R + 1)):
            lx += T(wp.static(coef[m])) * (src[r, c + m] + src[r, c - m])
            lz += T(wp.static(coef[m])) * (src[r + m, c] + src[r - m, c])
        lap = T(wp.static(coef[0])) * (cx + cz) * src[r, c] + cx * lx + cz * lz
        if wp.static(accumulate):
            dst[r, c] = dst[r, c] + coef_[j, i] * lap
        else:
            v = coef_[j, i] * lap
            dst[r, c] = v
            if ol != 0 and i >= 1 and i <= R:                  # odd images beyond the odd sides
                dst[r, M - i] = -v
            if orr != 0 and i >= nx1 - 1 - R and i <= nx1 - 2:
                dst[r, M + 2 * (nx1 - 1) - i] = -v
            if ot != 0 and j >= 1 and j <= R:
                dst[M - j, c] = -v
            if ob != 0 and j >= nz1 - 1 - R and j <= nz1 - 2:
                dst[M + 2 * (nz1 - 1) - j, c] = -v

    def native(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef: wp.array2d(dtype=T), cx: T, cz: T,
               r0: int, r1: int, c0: int, c1: int, nz1: int, nx1: int, ot: int, ob: int, ol: int, orr: int):
        ...

    native.__name__ = native.__qualname__ = f"correction_native_{tag}"
    loop = wp.func_native(_row_snippet(ctype, M, coef, accumulate))(native)

    def rows(src: wp.array2d(dtype=T), dst: wp.array2d(dtype=T), coef: wp.array2d(dtype=T), cx: T, cz: T,
             row0: int, row1: int, c0: int, c1: int, nz1: int, nx1: int, ot: int, ob: int, ol: int, orr: int):
        r0 = row0 + wp.tid() * wp.static(ROW_BLOCK)
        r1 = wp.min(r0 + wp.static(ROW_BLOCK), row1)
        loop(src, dst, coef, cx, cz, r0, r1, c0, c1, nz1, nx1, ot, ob, ol, orr)

    out = {}
    for fn, form in ((cell, "cell"), (rows, "rows")):
        fn.__name__ = fn.__qualname__ = f"correction_{form}_{tag}"
        out[f"{name}_{form}"] = wp.kernel(fn, **opts)
    return out


@lru_cache(maxsize=None)
def correction_kernels(dtype: str = "float32", halo: int = 2, order: int = CORRECTION_ORDER) -> CorrectionKernels:
    """The correction's two passes (built once per process):

        pass 1 (``laplace``):  s[j, i] = tc[j, i] Δ p[j, i]
        pass 2 (``apply``):    q[j, i] += tg[j, i] Δ s[j, i]

    Δ the Laplacian of the module docstring.

    Parameters
    ----------
    dtype : str
        "float32" or "float64".
    halo : int
        The tile's ghost width M.
    order : int
        The order of Δ, at most 2M (its reach stays within the ghost nodes).

    Returns
    -------
    CorrectionKernels
    """
    coef = tuple(float(v) for v in d2_coefficients(order))
    T = warp_dtype(dtype)
    M = int(halo)
    tag = f"m{M}_o{order}_{dtype}"
    k = {}
    for accumulate, name in ((False, "laplace"), (True, "apply")):
        k.update(_pass(T, M, coef, accumulate, name, f"{name}_{tag}", c_type(dtype)))
    return CorrectionKernels(dtype=dtype, halo=M, **k)
