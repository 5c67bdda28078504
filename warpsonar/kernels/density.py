"""The variable-density update: p_tt = K ∇·(b ∇p) with K = ρc² at the nodes and b = 1/ρ on faces.

A tile whose density varies (a fluid seabed, sediment layers, objects) keeps the fluxes of
the pressure gradient on the faces between its nodes and updates in two passes per step,
with β_m the staggered first-derivative coefficients of order 2M
(``warpsonar.grid.stencils.staggered_coefficients``):

    pass 1 (faces):  Fx[j, i+½] = Bx[j, i+½] Σ_m β_m (p[j, i+m] − p[j, i−m+1])
                     Fz[j+½, i] = Bz[j+½, i] Σ_m β_m (p[j+m, i] − p[j−m+1, i])
    pass 2 (nodes):  δ[j, i] = Σ_m β_m (Fx[j, i+m−½] − Fx[j, i−m+½] + Fz[j+m−½, i] − Fz[j−m+½, i])
                     ξ_l = η_l + W_l δ,   η_l ← e_l η_l + (1 + e_l) W_l δ   (l = 1..L, lossy only)
                     q[j, i] ← 2 p[j, i] − q[j, i] + Kt[j, i] δ − Σ_l ξ_l

with p = pⁿ, q = pⁿ⁻¹ on entry and pⁿ⁺¹ on exit, Bx = b/Δx², Bz = b/Δz² (face-averaged,
warpsonar/grid/media.py), Kt = Δt² K_U and, for L relaxation mechanisms (standard linear solids,
constant Q over the band), e_l = exp(−Δt/τ_l) and W_l = (1 − e_l) Δt² K_R φ_l / 2: the memory
ξ_l' = −ξ_l/τ_l + (K_R φ_l/τ_l) δ integrated exactly for δ linear over a step,
ξⁿ = e ξⁿ⁻¹ + W (δⁿ + δⁿ⁻¹) (second order), stored as η = ξ − W δ so that no δⁿ⁻¹ is kept. D⁻ = −(D⁺)ᵀ,
so the operator K·D⁻(B D⁺) is self-adjoint in the 1/K-weighted inner product: the leapfrog
conserves a discrete energy and is stable for Δt below the limit of its largest eigenvalue.

Sides: the fluxes' ghost faces are mirrored about the side's node line with the sign −σ of the
pressure mirror (σ = −1 pressure release: flux even; σ = +1 rigid: flux odd), after the
absorbing strips have corrected their faces (pass 1b, below). The p ghosts are filled as for the
constant-density update (kernels/boundary.py).

Absorbing strips (staggered CPML, warpsonar/grid/absorbing.py): pass 1b on the strip's faces recomputes
d = Σ β_m(…) and sets ψ ← b ψ + a d, F = B (d/κ + ψ); pass 2b on its nodes takes
d = Σ β_m(F…) along the strip's axis, ζ ← b ζ + a d and adds E = (1/κ − 1) d + ζ to δ:
q += Kt E − Σ_l W_l E, η_l += (1 + e_l) W_l E.

Rigid walls (pass 1c, 2c): a face whose stencil would read a node inside a rigid body uses the
widest staggered stencil that does not (order 2m, m = ``reach`` ≤ M; reach 0: no flux), and
every node whose divergence reads such a face is corrected by
Σ_m (β_m^(reach) − β_m) (F_{f+} − …) — the divergence stays minus the transpose of the
gradient, so the operator stays symmetric (stable) and no value inside the body is read.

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

Forms: the interior passes and the strips have a per-cell Warp kernel (CUDA) and a kernel
running a native C++ loop over rows (CPU); the ghost-face fill and the rigid-wall corrections
are Warp kernels over their (few) faces and nodes, used by both devices.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import warp as wp

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, ROW_BAND, c_type, warp_dtype


@dataclass(frozen=True)
class DensityKernels:
    """Every kernel of one specialisation (order, precision, relaxation mechanisms).

    Interior passes over the node rows [row0, row1) they are given. Cell forms, over
    ``(rows, columns)`` from (row0, col0): ``flux_cell`` (args ``p, fx, fz, bx, bz, row0, col0,
    nz1, nx1``), ``update_cell`` (``p, q, fx, fz, kt, xi, w, decay, row0, col0, nz1, nx1``).
    Row forms, over the bands of ROW_BAND rows from row0, every column outside [s0, s1):
    ``flux_rows`` (``p, fx, fz, bx, bz, row0, row1, s0, s1, nz1, nx1``), ``update_rows``
    (``p, q, fx, fz, kt, xi, w, decay, row0, row1, s0, s1, nz1, nx1``). The folded pass, the
    columns [c0, c1) folded and the others from the fluxes: ``fold_cell`` over ``(rows, nx1)``
    (``p, q, fx, fz, kt, xi, w, decay, bxr, bzr, row0, c0, c1, nz1, nx1``), ``fold_rows`` over
    bands (``…, bzr, row0, row1, c0, c1, nz1, nx1``); bxr, bzr: B_x, B_z per node row.
    ``ghost_faces`` over ``(M, o1 - o0)`` for one side (args ``fx, fz, side, sign, nz1, nx1, o0``).
    Strips: ``psi_x``/``psi_z`` over the strip's faces, ``zeta_x``/``zeta_z`` over its nodes
    (CUDA form); ``*_rows``: the same as one native loop over the strip's rows [o0, o1) (x) or
    all of it (z), launched over 1 (CPU form).
    """

    order: int
    dtype: str
    mechanisms: int
    flux_cell: wp.Kernel
    flux_rows: wp.Kernel
    update_cell: wp.Kernel
    update_rows: wp.Kernel
    fold_cell: wp.Kernel
    fold_rows: wp.Kernel
    ghost_faces: wp.Kernel
    psi_x: wp.Kernel
    psi_z: wp.Kernel
    zeta_x: wp.Kernel
    zeta_z: wp.Kernel
    wall_faces: wp.Kernel
    wall_nodes: wp.Kernel
    psi_x_rows: wp.Kernel
    psi_z_rows: wp.Kernel
    zeta_x_rows: wp.Kernel
    zeta_z_rows: wp.Kernel
    band: int = ROW_BAND

    def all(self) -> tuple:
        return (self.flux_cell, self.flux_rows, self.update_cell, self.update_rows, self.fold_cell, self.fold_rows,
                self.ghost_faces,
                self.psi_x, self.psi_z, self.zeta_x, self.zeta_z, self.wall_faces, self.wall_nodes,
                self.psi_x_rows, self.psi_z_rows, self.zeta_x_rows, self.zeta_z_rows)


def _lit(ctype):
    return (lambda v: f"({float(v)!r}f)") if ctype == "float" else (lambda v: f"({float(v)!r})")


def _flux_snippet(order: int, ctype: str) -> str:
    beta = staggered_coefficients(order)
    M = order // 2
    lit = _lit(ctype)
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
    """(γ_0, ..., γ_{2M−1}) of D⁻D⁺ as one stencil along an axis, for a constant b:
    D⁻(b D⁺ p)_i = b (γ_0 p_i + Σ_k γ_k (p_{i+k} + p_{i−k})), the staggered derivative of order
    2M convolved with itself (float64)."""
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
    lit = _lit(ctype)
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


def _strip_snippets(order: int, ctype: str, mechanisms: int) -> dict[str, str]:
    """Native loops of the strips' face (ψ) and node (ζ) passes."""
    beta = staggered_coefficients(order)
    M = order // 2
    lit = _lit(ctype)
    T = ctype
    dpx = " + ".join(f"{lit(b)} * (pr[f + {m}] - pr[f - {m - 1}])" for m, b in enumerate(beta, 1))
    dpz = " + ".join(f"{lit(b)} * (pr[i + {m} * sp] - pr[i - {m - 1} * sp])" for m, b in enumerate(beta, 1))
    dfx = " + ".join(f"{lit(b)} * (fr[k + {m - 1}] - fr[k - {m}])" for m, b in enumerate(beta, 1))
    dfz = " + ".join(f"{lit(b)} * (fr[i + {m - 1} * sf] - fr[i - {m} * sf])" for m, b in enumerate(beta, 1))
    coef = f"""
    const {T}* __restrict__ aa = (const {T}*)a.data;
    const {T}* __restrict__ bb = (const {T}*)b.data;
    const {T}* __restrict__ kk = (const {T}*)ik.data;
"""
    lossy = "".join(
        f"""
            {{ const {T} v = ((const {T}*)w.data)[{l}L * plane + idx] * e;
              (({T}*)xi.data)[{l}L * plane + idx] += (({T})1 + ((const {T}*)decay.data)[{l}]) * v; acc -= v; }}"""
        for l in range(mechanisms))
    psi_x = f"""{FTZ_ON}{coef}
    const long sp = p.shape[1], sf = fx.shape[1];
    for (int j = o0; j < o1; ++j) {{
        const {T}* __restrict__ pr = (const {T}*)p.data + (long)(j + {M}) * sp + {M} + start;
        {T}* __restrict__ fr = ({T}*)fx.data + (long)j * sf + {M} + start;
        const {T}* __restrict__ br = (const {T}*)bx.data + (long)j * bx.shape[1] + start;
        {T}* __restrict__ ps = ({T}*)psi.data + (long)j * n;
        for (int f = 0; f < n; ++f) {{
            const {T} d = {dpx};
            const {T} v = bb[f] * ps[f] + aa[f] * d;
            ps[f] = v;
            fr[f] = br[f] * (kk[f] * d + v);
        }}
    }}
{FTZ_OFF}"""
    psi_z = f"""{FTZ_ON}{coef}
    const long sp = p.shape[1], sf = fz.shape[1];
    const int nx1 = fz.shape[1];
    for (int f = 0; f < n; ++f) {{
        const int j = start + f;
        const {T}* __restrict__ pr = (const {T}*)p.data + (long)(j + {M}) * sp + {M};
        {T}* __restrict__ fr = ({T}*)fz.data + (long)(j + {M}) * sf;
        const {T}* __restrict__ br = (const {T}*)bz.data + (long)j * nx1;
        {T}* __restrict__ ps = ({T}*)psi.data + (long)f * nx1;
        const {T} af = aa[f], bf = bb[f], kf = kk[f];
        for (int i = 0; i < nx1; ++i) {{
            const {T} d = {dpz};
            const {T} v = bf * ps[i] + af * d;
            ps[i] = v;
            fr[i] = br[i] * (kf * d + v);
        }}
    }}
{FTZ_OFF}"""
    zeta_x = f"""{FTZ_ON}{coef}
    const long sf = fx.shape[1], sq = q.shape[1];
    const int nz1 = kt.shape[0], nx1 = kt.shape[1];
    const long plane = (long)nz1 * nx1;
    (void)plane;
    for (int j = o0; j < o1; ++j) {{
        const {T}* __restrict__ fr = (const {T}*)fx.data + (long)j * sf + {M} + start;
        {T}* __restrict__ qr = ({T}*)q.data + (long)(j + {M}) * sq + {M} + start;
        const {T}* __restrict__ kr = (const {T}*)kt.data + (long)j * nx1 + start;
        {T}* __restrict__ zr = ({T}*)zeta.data + (long)j * n;
        for (int k = 0; k < n; ++k) {{
            const {T} d = {dfx};
            const {T} z = bb[k] * zr[k] + aa[k] * d;
            zr[k] = z;
            const {T} e = (kk[k] - ({T})1) * d + z;
            {T} acc = kr[k] * e;
            const long idx = (long)j * nx1 + start + k;
            (void)idx;{lossy}
            qr[k] += acc;
        }}
    }}
{FTZ_OFF}"""
    zeta_z = f"""{FTZ_ON}{coef}
    const long sf = fz.shape[1], sq = q.shape[1];
    const int nz1 = kt.shape[0], nx1 = kt.shape[1];
    const long plane = (long)nz1 * nx1;
    (void)plane;
    for (int k = 0; k < n; ++k) {{
        const int j = start + k;
        const {T}* __restrict__ fr = (const {T}*)fz.data + (long)(j + {M}) * sf;
        {T}* __restrict__ qr = ({T}*)q.data + (long)(j + {M}) * sq + {M};
        const {T}* __restrict__ kr = (const {T}*)kt.data + (long)j * nx1;
        {T}* __restrict__ zr = ({T}*)zeta.data + (long)k * nx1;
        const {T} ak = aa[k], bk = bb[k], kk1 = kk[k] - ({T})1;
        for (int i = 0; i < nx1; ++i) {{
            const {T} d = {dfz};
            const {T} z = bk * zr[i] + ak * d;
            zr[i] = z;
            const {T} e = kk1 * d + z;
            {T} acc = kr[i] * e;
            const long idx = (long)j * nx1 + i;
            (void)idx;{lossy}
            qr[i] += acc;
        }}
    }}
{FTZ_OFF}"""
    return dict(psi_x=psi_x, psi_z=psi_z, zeta_x=zeta_x, zeta_z=zeta_z)


@lru_cache(maxsize=None)
def density_kernels(order: int, dtype: str = "float32", mechanisms: int = 0) -> DensityKernels:
    """Build (once per process) the variable-density kernels of one order, precision and number
    of relaxation mechanisms (0 = lossless)."""
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    tag = f"o{order}_{dtype}_l{L}"
    opts = dict(enable_backward=False, module="unique")

    def named(fn, name):
        fn.__name__ = fn.__qualname__ = f"{name}_{tag}"
        return fn

    # ------------------------------------------------------------------ pass 1: fluxes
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
        r0 = row0 + wp.tid() * wp.static(ROW_BAND)
        r1 = wp.min(r0 + wp.static(ROW_BAND), row1)
        fnative(p, fx, fz, bx, bz, r0, r1, s0, s1, nz1, nx1)

    # ------------------------------------------------------------------ pass 2: nodes
    def divergence(fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), j: int, i: int):
        """δ at node (j, i) from the stored fluxes."""
        r = j + M
        c = i + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (fx[j, c + m - 1] - fx[j, c - m] + fz[r + m - 1, i] - fz[r - m, i])
        return d

    div_f = wp.func(named(divergence, "density_divergence"))

    def advance(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T), j: int, i: int, d: T):
        """q ← 2p − q + Kt δ − Σ_l ξ_l at node (j, i), the memories η_l advanced."""
        acc = kt[j, i] * d
        for l in range(wp.static(L)):
            eta = xi[l, j, i]
            acc -= eta + w[l, j, i] * d
            xi[l, j, i] = decay[l] * eta + (T(1.0) + decay[l]) * w[l, j, i] * d
        q[j + M, i + M] = T(2.0) * p[j + M, i + M] - q[j + M, i + M] + acc

    advance_f = wp.func(named(advance, "density_advance"))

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
        r0 = row0 + wp.tid() * wp.static(ROW_BAND)
        r1 = wp.min(r0 + wp.static(ROW_BAND), row1)
        unative(p, q, fx, fz, kt, xi, w, decay, r0, r1, s0, s1, nz1, nx1)

    # ------------------------------------------------------------------ the folded update (constant b)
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
        r0 = row0 + wp.tid() * wp.static(ROW_BAND)
        r1 = wp.min(r0 + wp.static(ROW_BAND), row1)
        knative(p, q, fx, fz, kt, xi, w, decay, bxr, bzr, r0, r1, c0, c1, nz1, nx1)

    # ------------------------------------------------------------------ ghost faces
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

    # ------------------------------------------------------------------ absorbing strips
    def psi_x(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), bx: wp.array2d(dtype=T),
              psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
              ik: wp.array(dtype=T), start: int, o0: int):
        t, f = wp.tid()
        j = o0 + t
        i = start + f
        r = j + M
        c = i + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (p[r, c + m] - p[r, c - m + 1])
        s = b[f] * psi[j, f] + a[f] * d
        psi[j, f] = s
        fx[j, c] = bx[j, i] * (ik[f] * d + s)

    def psi_z(p: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), bz: wp.array2d(dtype=T),
              psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
              ik: wp.array(dtype=T), start: int, o0: int):
        f, t = wp.tid()
        i = o0 + t
        j = start + f
        r = j + M
        c = i + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (p[r + m, c] - p[r - m + 1, c])
        s = b[f] * psi[f, i] + a[f] * d
        psi[f, i] = s
        fz[r, i] = bz[j, i] * (ik[f] * d + s)

    def _lossy_add(q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                   w: wp.array3d(dtype=T), decay: wp.array(dtype=T), j: int, i: int, e: T):
        acc = kt[j, i] * e
        for l in range(wp.static(L)):
            v = w[l, j, i] * e
            xi[l, j, i] = xi[l, j, i] + (T(1.0) + decay[l]) * v
            acc -= v
        q[j + M, i + M] = q[j + M, i + M] + acc

    lossy_add = wp.func(named(_lossy_add, "lossy_add"), module="unique")

    def zeta_x(fx: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
               xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T), zeta: wp.array2d(dtype=T),
               a: wp.array(dtype=T), b: wp.array(dtype=T), ik: wp.array(dtype=T), start: int, o0: int):
        t, n = wp.tid()
        j = o0 + t
        i = start + n
        c = i + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (fx[j, c + m - 1] - fx[j, c - m])
        z = b[n] * zeta[j, n] + a[n] * d
        zeta[j, n] = z
        lossy_add(q, kt, xi, w, decay, j, i, (ik[n] - T(1.0)) * d + z)

    def zeta_z(fz: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
               xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T), zeta: wp.array2d(dtype=T),
               a: wp.array(dtype=T), b: wp.array(dtype=T), ik: wp.array(dtype=T), start: int, o0: int):
        n, t = wp.tid()
        i = o0 + t
        j = start + n
        r = j + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (fz[r + m - 1, i] - fz[r - m, i])
        z = b[n] * zeta[n, i] + a[n] * d
        zeta[n, i] = z
        lossy_add(q, kt, xi, w, decay, j, i, (ik[n] - T(1.0)) * d + z)

    # ------------------------------------------------------------------ rigid walls
    # table[m_reach, m - 1] = β_m of the order-2·m_reach staggered stencil (row 0: no flux)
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

    # ------------------------------------------------------------------ strips, CPU form
    snip = _strip_snippets(order, c_type(dtype), L)

    def psi_x_native(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), bx: wp.array2d(dtype=T),
                     psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                     ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        ...

    def psi_z_native(p: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), bz: wp.array2d(dtype=T),
                     psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                     ik: wp.array(dtype=T), start: int, n: int):
        ...

    def zeta_x_native(fx: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                      xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T),
                      zeta: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                      ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        ...

    def zeta_z_native(fz: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                      xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T),
                      zeta: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                      ik: wp.array(dtype=T), start: int, n: int):
        ...

    nat = {name: wp.func_native(snip[name])(named(fn, f"density_{name}_native"))
           for name, fn in (("psi_x", psi_x_native), ("psi_z", psi_z_native), ("zeta_x", zeta_x_native),
                            ("zeta_z", zeta_z_native))}
    psi_x_n, psi_z_n, zeta_x_n, zeta_z_n = nat["psi_x"], nat["psi_z"], nat["zeta_x"], nat["zeta_z"]

    def psi_x_rows(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), bx: wp.array2d(dtype=T),
                   psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                   ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        psi_x_n(p, fx, bx, psi, a, b, ik, start, o0, o1, n)

    def psi_z_rows(p: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), bz: wp.array2d(dtype=T),
                   psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                   ik: wp.array(dtype=T), start: int, n: int):
        psi_z_n(p, fz, bz, psi, a, b, ik, start, n)

    def zeta_x_rows(fx: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                    xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T),
                    zeta: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                    ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        zeta_x_n(fx, q, kt, xi, w, decay, zeta, a, b, ik, start, o0, o1, n)

    def zeta_z_rows(fz: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                    xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T),
                    zeta: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                    ik: wp.array(dtype=T), start: int, n: int):
        zeta_z_n(fz, q, kt, xi, w, decay, zeta, a, b, ik, start, n)

    k = {}
    for fn, name in ((psi_x_rows, "psi_x_rows"), (psi_z_rows, "psi_z_rows"), (zeta_x_rows, "zeta_x_rows"),
                     (zeta_z_rows, "zeta_z_rows"),
                     (flux_cell, "flux_cell"), (wall_faces, "wall_faces"), (wall_nodes, "wall_nodes"), (flux_rows, "flux_rows"), (update_cell, "update_cell"),
                     (update_rows, "update_rows"), (fold_cell, "fold_cell"), (fold_rows, "fold_rows"),
                     (ghost_faces, "ghost_faces"), (psi_x, "psi_x"),
                     (psi_z, "psi_z"), (zeta_x, "zeta_x"), (zeta_z, "zeta_z")):
        k[name] = wp.kernel(named(fn, f"density_{name}"), **opts)
    return DensityKernels(order=order, dtype=dtype, mechanisms=L, **k)
