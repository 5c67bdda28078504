"""A pressure-release seabed: p = 0 on and below it, or an odd mirror when it is flat.

For node column i the seabed node is row b = ``first[i]`` (the first node at or below
z_b(x_i)). After the update and before the next one, with ``mirror`` = 0 (a rough seabed),

    q[j, i] ← 0   for every j ≥ b,

the Dirichlet restriction of the Laplacian to the water nodes: a symmetric, negative definite
operator whatever the seabed's shape, so the scheme is stable under the usual CFL limit (a
staircase, the seed paper's rough seabed; first-order accurate at the seabed). With
``mirror`` = 1 (a flat seabed: the same b in every column),

    q[b, i] ← 0,   q[b + k, i] ← −q[b − k, i]  (k = 1 … M),   q[j, i] ← 0 deeper,

the odd mirror of a pressure-release side (kernels/boundary.py): exact at every order. (The
mirror is not used for a rough seabed: across a step of the staircase the horizontal stencil
reads mirrored values of the neighbouring column, the operator is no longer symmetric, and
modes grow.) A mirror source above the top of the tile counts as 0. Two forms from one
factory: a per-node Warp kernel (CUDA) and a native row loop (CPU); both run after the whole
update, since a mirrored ghost reads rows above it.
"""

from functools import lru_cache

import warp as wp

from warpsonar.kernels import c_type, warp_dtype


@lru_cache(maxsize=None)
def seabed_mask_kernels(halo: int, dtype: str = "float32"):
    """Both forms of the pressure-release seabed (built once per process): with b = ``first[i]``,

        q[j, i] ← 0   for j ≥ b,   except with ``mirror``: q[b + k, i] ← −q[b − k, i] (k = 1..halo).

    Parameters
    ----------
    halo : int
        Ghost layers on each side (order / 2): the reach of the mirror.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    tuple of warp.Kernel
        (cell, rows), both with args ``q, first, mirror, row0, nz1, nx1``: cell launched over
        ``(nz1 - row0, nx1)``, rows over 1 (node rows row0 … nz1 − 1).
    """
    T = warp_dtype(dtype)
    ct = c_type(dtype)
    tag = f"h{halo}_{dtype}"

    def mirror_below_seabed_cell(q: wp.array2d(dtype=T), first: wp.array(dtype=int), mirror: int, row0: int,
                                 nz1: int, nx1: int):
        jj, i = wp.tid()
        j = jj + row0
        b = first[i]
        k = j - b
        if k < 0:
            return
        v = T(0.0)
        if mirror != 0 and k >= 1 and k <= halo and b - k >= 0:
            v = -q[b - k + halo, i + halo]
        q[j + halo, i + halo] = v

    snippet = f"""
    const long s = q.shape[1];
    const int* __restrict__ fr = (const int*)first.data;
    {ct}* a = ({ct}*)q.data;
    for (int j = row0; j < nz1; ++j) {{
        {ct}* row = a + (long)(j + {halo}) * s + {halo};
        for (int i = 0; i < nx1; ++i) {{
            const int k = j - fr[i];
            if (k < 0) continue;
            const int src = fr[i] - k;
            row[i] = (mirror && k >= 1 && k <= {halo} && src >= 0) ? -a[(long)(src + {halo}) * s + {halo} + i]
                                                                   : ({ct})0;
        }}
    }}
    """

    def native_mirror(q: wp.array2d(dtype=T), first: wp.array(dtype=int), mirror: int, row0: int, nz1: int,
                      nx1: int):
        ...

    native_mirror.__name__ = native_mirror.__qualname__ = f"mirror_below_seabed_native_{tag}"
    native = wp.func_native(snippet)(native_mirror)

    def mirror_below_seabed_rows(q: wp.array2d(dtype=T), first: wp.array(dtype=int), mirror: int, row0: int,
                                 nz1: int, nx1: int):
        native(q, first, mirror, row0, nz1, nx1)

    out = []
    for f in (mirror_below_seabed_cell, mirror_below_seabed_rows):
        f.__name__ = f.__qualname__ = f"{f.__name__}_{tag}"
        out.append(wp.kernel(f, enable_backward=False, module="unique"))
    return tuple(out)
