"""The interior update: leapfrog in time, central differences of order 2M in space.

Discrete update at every node (j = row along z, i = column along x) of a tile:

    q[j,i] ← 2 p[j,i] − q[j,i] + k2 · ( Σ_{m=1..M} a_m (p[j,i+m] + p[j,i−m]) / Δx²
                                       + Σ_{m=1..M} a_m (p[j+m,i] + p[j−m,i]) / Δz²
                                       + a_0 (1/Δx² + 1/Δz²) p[j,i] )

with p = pⁿ, q = pⁿ⁻¹ on entry and pⁿ⁺¹ on exit (in place), k2 = (c Δt)² (a scalar in a
uniform tile, a per-node array otherwise) and a_m the coefficients of
``warpsonar.grid.stencils.d2_coefficients``. Arrays carry M ghost nodes on each side (filled by
``warpsonar.kernels.boundary`` or, later, by the interface between tiles).
"""


from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import d2_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, ROW_BLOCK, c_type, warp_dtype


@dataclass(frozen=True)
class UpdateKernels:
    """Both forms of one specialisation of the interior update.

    Attributes
    ----------
    order, dtype, uniform
        The specialisation: space order, precision, and whether k2 is one scalar.
    cell : warp.Kernel
        One thread per node (the CUDA form), launched over ``(nz + 1, nx + 1)``; args
        ``p, q, k2_field, k2, inv_dx2, inv_dz2``.
    rows : warp.Kernel
        The CPU form, launched over blocks of ``block`` rows, each thread a native C++ loop over
        its rows that the compiler vectorises; args those of ``cell``, then ``first_block, nz1,
        nx1``.
    block : int
        Rows per block (``ROW_BLOCK``).
    """

    order: int
    dtype: str
    uniform: bool
    cell: wp.Kernel
    rows: wp.Kernel
    block: int = ROW_BLOCK


def _row_snippet(order: int, ctype: str, uniform: bool) -> str:
    """C++ loop over rows [r0, r1) of the interior update, coefficients written in."""
    a = [float(v) for v in d2_coefficients(order)]
    m = order // 2
    lit = (lambda v: f"({v!r}f)") if ctype == "float" else (lambda v: f"({v!r})")
    lx = " + ".join(f"{lit(a[k])} * (pc[i + {k}] + pc[i - {k}])" for k in range(1, m + 1))
    lz = " + ".join(f"{lit(a[k])} * (pc[i + {k} * s] + pc[i - {k} * s])" for k in range(1, m + 1))
    k2 = "k2" if uniform else "kr[i]"
    return f"""{FTZ_ON}
    const long s = p.shape[1];
    const {ctype} c0 = {lit(a[0])} * (inv_dx2 + inv_dz2);
    for (int r = r0; r < r1; ++r) {{
        const {ctype}* __restrict__ pc = (const {ctype}*)p.data + (long)(r + {m}) * s + {m};
        {ctype}* __restrict__ out = ({ctype}*)q.data + (long)(r + {m}) * s + {m};
        const {ctype}* __restrict__ kr = (const {ctype}*)k2_field.data + (long)r * k2_field.shape[1];
        (void)kr;
        for (int i = 0; i < nx1; ++i) {{
            const {ctype} lap = inv_dx2 * ({lx}) + inv_dz2 * ({lz}) + c0 * pc[i];
            out[i] = ({ctype})2 * pc[i] - out[i] + {k2} * lap;
        }}
    }}
{FTZ_OFF}"""


@lru_cache(maxsize=None)
def update_kernels(order: int, dtype: str = "float32", uniform: bool = True) -> UpdateKernels:
    """The interior update of one order, precision and sound-speed kind (built once per process):

        q[j, i] ← 2 p[j, i] − q[j, i] + k2 · (L p)[j, i],

    L the central Laplacian of order 2M written out in the module docstring.

    Parameters
    ----------
    order : int
        The space order 2M (2, 4, 6 or 8).
    dtype : str
        "float32" or "float64".
    uniform : bool
        True: k2 = (c Δt)² is one scalar (``k2``); False: one per node (``k2_field``).

    Returns
    -------
    UpdateKernels
    """
    a = [float(v) for v in d2_coefficients(order)]
    m = order // 2
    T = warp_dtype(dtype)
    tag = f"o{order}_{dtype}_{'uniform' if uniform else 'field'}"

    def cell(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), k2_field: wp.array2d(dtype=T),
             k2: T, inv_dx2: T, inv_dz2: T):
        j, i = wp.tid()
        r = j + m
        c = i + m
        lx = T(0.0)
        lz = T(0.0)
        for k in range(1, wp.static(m + 1)):
            lx += T(wp.static(a[k])) * (p[r, c + k] + p[r, c - k])
            lz += T(wp.static(a[k])) * (p[r + k, c] + p[r - k, c])
        lap = inv_dx2 * lx + inv_dz2 * lz + T(wp.static(a[0])) * (inv_dx2 + inv_dz2) * p[r, c]
        kk = k2
        if wp.static(not uniform):
            kk = k2_field[j, i]
        q[r, c] = T(2.0) * p[r, c] - q[r, c] + kk * lap

    def native_rows(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), k2_field: wp.array2d(dtype=T),
                    k2: T, inv_dx2: T, inv_dz2: T, r0: int, r1: int, nx1: int):
        ...

    native_rows.__name__ = native_rows.__qualname__ = f"update_rows_native_{tag}"
    native = wp.func_native(_row_snippet(order, c_type(dtype), uniform))(native_rows)

    def rows(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), k2_field: wp.array2d(dtype=T),
             k2: T, inv_dx2: T, inv_dz2: T, first_block: int, nz1: int, nx1: int):
        b = wp.tid() + first_block
        r0 = b * wp.static(ROW_BLOCK)
        r1 = wp.min(r0 + wp.static(ROW_BLOCK), nz1)
        native(p, q, k2_field, k2, inv_dx2, inv_dz2, r0, r1, nx1)

    cell.__name__ = cell.__qualname__ = f"update_cell_{tag}"
    rows.__name__ = rows.__qualname__ = f"update_rows_{tag}"
    opts = dict(enable_backward=False, module="unique")
    return UpdateKernels(order=order, dtype=dtype, uniform=uniform,
                         cell=wp.kernel(cell, **opts), rows=wp.kernel(rows, **opts))
