"""Rigid walls in the variable-density update: a face whose stencil would read a node inside a
rigid body uses the widest staggered stencil that does not (order 2m, m = ``reach`` ≤ M;
reach 0: no flux), and every node whose divergence reads such a face is corrected by
Σ_m (β_m^(reach) − β_m) (F_{f+} − …) — the divergence stays minus the transpose of the
gradient, so the operator stays symmetric (stable) and no value inside the body is read.
Both run after the interior passes (pass 1c on the faces, pass 2c on the nodes) as Warp kernels
over their (few) listed faces and nodes, used by both devices: the faces' reach comes from the
medium (``warpsonar/grid/media.py``), the nodes from ``warpsonar.grid.correction.wall_nodes``,
and ``TileStepper._wall_lists`` uploads both lists and the table.

``table[m_reach, m − 1]`` = β_m of the order-2·m_reach staggered stencil (row 0: no flux).
"""

from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.kernels import warp_dtype
from warpsonar.kernels.density.common import OPTS, lossy_add_func, namer, tag


@lru_cache(maxsize=None)
def wall_face_kernels(order: int, dtype: str) -> dict[str, wp.Kernel]:
    """Pass 1c, the listed faces k recomputed with their reduced stencils:

        Fx[j, i+½] = Bx[j, i+½] Σ_m table[reach_k, m−1] (p[j, i+m] − p[j, i−m+1])
        Fz[j+½, i] = Bz[j+½, i] Σ_m table[reach_k, m−1] (p[j+m, i] − p[j−m+1, i])

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    dict of str to warp.Kernel
        ``wall_faces`` over the listed faces (args ``p, fx, fz, bx, bz, axis, fj, fi, reach,
        table``; axis 0: an x-face, 1: a z-face).
    """
    M = order // 2
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype))

    def wall_faces(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T),
                   bx: wp.array2d(dtype=T), bz: wp.array2d(dtype=T), axis: wp.array(dtype=int),
                   fj: wp.array(dtype=int), fi: wp.array(dtype=int), reach: wp.array(dtype=int),
                   table: wp.array2d(dtype=T)):
        """Recompute the listed faces with their reduced stencils."""
        k = wp.tid()
        j = fj[k]
        i = fi[k]
        mr = reach[k]
        r = j + M
        c = i + M
        d = T(0.0)
        if axis[k] == 0:
            for m in range(1, wp.static(M + 1)):
                d += table[mr, m - 1] * (p[r, c + m] - p[r, c - m + 1])
            fx[j, c] = bx[j, i] * d
        else:
            for m in range(1, wp.static(M + 1)):
                d += table[mr, m - 1] * (p[r + m, c] - p[r - m + 1, c])
            fz[r, i] = bz[j, i] * d

    return {"wall_faces": wp.kernel(named(wall_faces, "density_wall_faces"), **OPTS)}


@lru_cache(maxsize=None)
def wall_node_kernels(order: int, dtype: str, mechanisms: int) -> dict[str, wp.Kernel]:
    """Pass 2c, the listed nodes k: the divergence's correction for the reduced faces it reads,

        E = Σ_m (τ_m(i+m−½) − β_m) Fx[j, i+m−½] − (τ_m(i−m+½) − β_m) Fx[j, i−m+½] + (the same along z),

    τ_m(f) = ``table[reach of face f, m − 1]`` (β_m for a face of full reach: no correction),

    added to the node's update (``common.lossy_add_func``): q += Kt E − Σ_l W_l E,
    η_l += (1 + e_l) W_l E.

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
        ``wall_nodes`` over the listed nodes (args ``fx, fz, q, kt, xi, w, decay, nj, ni, ox,
        oz, table``; ``ox``/``oz``: the reach of every face, in the fluxes' index space).
    """
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))
    lossy_add = lossy_add_func(order, dtype, L)

    def wall_nodes(fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), q: wp.array2d(dtype=T),
                   kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T),
                   decay: wp.array(dtype=T), nj: wp.array(dtype=int), ni: wp.array(dtype=int),
                   ox: wp.array2d(dtype=int), oz: wp.array2d(dtype=int), table: wp.array2d(dtype=T)):
        """Add Σ_m (β_m^(reach of the face) − β_m) × (±F) to the listed nodes' divergence
        (``ox``/``oz``: the reach of every face, in the fluxes' index space)."""
        k = wp.tid()
        j = nj[k]
        i = ni[k]
        r = j + M
        c = i + M
        e = T(0.0)
        for m in range(1, wp.static(M + 1)):
            full = T(wp.static(beta[m - 1]))
            e += (table[ox[j, c + m - 1], m - 1] - full) * fx[j, c + m - 1]
            e -= (table[ox[j, c - m], m - 1] - full) * fx[j, c - m]
            e += (table[oz[r + m - 1, i], m - 1] - full) * fz[r + m - 1, i]
            e -= (table[oz[r - m, i], m - 1] - full) * fz[r - m, i]
        lossy_add(q, kt, xi, w, decay, j, i, e)

    return {"wall_nodes": wp.kernel(named(wall_nodes, "density_wall_nodes"), **OPTS)}
