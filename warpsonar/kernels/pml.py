"""Absorbing layers (CPML) of the pressure form: memory updates and the stretched Laplacian.

Each absorbing side owns a strip of N nodes normal to it (all rows for left/right, all columns
for top/bottom) with memory arrays ψ (N + 2M wide, M ghost nodes each side) and ζ (N wide).
After the interior update has written q = 2pⁿ − pⁿ⁻¹ + (cΔt)² L pⁿ everywhere, the strip
kernels turn the second derivative along their axis into the stretched one (warpsonar/grid/absorbing.py):

    pass 1 (memory):   ψ_l ← b_l ψ_l + a_l D₁p                       (and its mirror ghosts)
    pass 2 (apply):    g   = κ⁻¹_l D₂p − (κ'/κ²)_l D₁p + D₁ψ
                       ζ_l ← b_l ζ_l + a_l g
                       q  += (cΔt)² (κ⁻¹_l g + ζ_l − D₂p)

with D₁, D₂ the central first and second differences of the tile's order along the strip's
axis. Corner nodes lie in two strips and get both corrections (the Laplacian is a sum over
axes). ψ is even about the outer edge (p is odd there: p = 0 behind the layer), so pass 1
writes the ghost ψ_{2w−l} = ψ_l for the M nodes next to the outer edge w; on the inner side ψ
is zero (the interior has no memory). Two forms from one factory: per-node Warp kernels
(CUDA) and native row loops (CPU).
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import d1_coefficients, d2_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, c_type, warp_dtype


@dataclass(frozen=True)
class PmlKernels:
    """Memory (``psi_*``) and apply (``apply_*``) kernels of the x- and z-strips, both forms.

    psi args: ``p, psi, a, b, start, wall, inv_h, n, o0, o1`` (start = first node index of the
    strip along its axis, wall = local index of the outer edge, [o0, o1) = the nodes along the
    other axis to do: rows of an x-strip, columns of a z-strip, so that CPU threads can share a
    strip); apply args: ``p, q, psi, zeta, a, b, inv_kappa, dkappa, k2_field, k2, start, inv_h,
    inv_h2, n, o0, o1``.

    Attributes
    ----------
    psi_x_cell, apply_x_cell, psi_z_cell, apply_z_cell : warp.Kernel
        The CUDA form, one thread per node of the strip: over ``(o1 - o0, N)`` for x,
        ``(N, o1 - o0)`` for z.
    psi_z_rows, apply_z_rows : warp.Kernel
        The CPU form of a z-strip, launched over 1 (a native loop over the strip).
    fused_x_rows : warp.Kernel
        The CPU form of an x-strip, launched over 1 with the apply args: the memory pass then the
        apply pass row by row, so that each row is still in cache for the second pass.
    """

    psi_x_cell: wp.Kernel
    apply_x_cell: wp.Kernel
    psi_z_cell: wp.Kernel
    apply_z_cell: wp.Kernel
    psi_z_rows: wp.Kernel
    apply_z_rows: wp.Kernel
    fused_x_rows: wp.Kernel      # the x-strip memory pass then its apply pass, row by row


def _sum(coef, term, lit):
    return " + ".join(f"{lit(c)} * ({term(m)})" for m, c in enumerate(coef, start=1))


def _snippets(order: int, ctype: str, uniform: bool) -> dict[str, str]:
    lit = (lambda v: f"({float(v)!r}f)") if ctype == "float" else (lambda v: f"({float(v)!r})")
    c1 = d1_coefficients(order)
    a2 = d2_coefficients(order)
    M = order // 2
    T = ctype
    k2x = "k2" if uniform else "kr[l]"
    k2z = "k2" if uniform else "kr[i]"
    d1x = _sum(c1, lambda m: f"pr[l + {m}] - pr[l - {m}]", lit)
    d2x = f"{lit(a2[0])} * pr[l] + " + _sum(a2[1:], lambda m: f"pr[l + {m}] + pr[l - {m}]", lit)
    d1sx = _sum(c1, lambda m: f"ps[l + {m}] - ps[l - {m}]", lit)
    d1z = _sum(c1, lambda m: f"pr[i + {m} * s] - pr[i - {m} * s]", lit)
    d2z = f"{lit(a2[0])} * pr[i] + " + _sum(a2[1:], lambda m: f"pr[i + {m} * s] + pr[i - {m} * s]", lit)
    d1sz = _sum(c1, lambda m: f"ps[i + {m} * sp] - ps[i - {m} * sp]", lit)
    head = f"""
    const long s = p.shape[1];
    const long sp = psi.shape[1];
    const {T}* __restrict__ aa = (const {T}*)a.data;
    const {T}* __restrict__ bb = (const {T}*)b.data;
"""
    mirror_x = f"""
        for (int m = 1; m <= {M}; ++m) {{
            const int src = wall == 0 ? m : wall - m;
            if (src >= 0 && src < n) ps[2 * wall - src] = ps[src];
        }}"""
    apply_head = head + f"""
    const {T}* __restrict__ ik = (const {T}*)inv_kappa.data;
    const {T}* __restrict__ dk = (const {T}*)dkappa.data;
"""
    psi_z = head + FTZ_ON + f"""
    for (int l = 0; l < n; ++l) {{
        const {T}* __restrict__ pr = (const {T}*)p.data + (long)(start + l + {M}) * s + {M};
        {T}* __restrict__ ps = ({T}*)psi.data + (long)(l + {M}) * sp;
        const {T} al = aa[l] * inv_h, bl = bb[l];
        for (int i = o0; i < o1; ++i) ps[i] = bl * ps[i] + al * ({d1z});
    }}
    for (int m = 1; m <= {M}; ++m) {{
        const int src = wall == 0 ? m : wall - m;
        if (src < 0 || src >= n) continue;
        const {T}* from = (const {T}*)psi.data + (long)(src + {M}) * sp;
        {T}* to = ({T}*)psi.data + (long)(2 * wall - src + {M}) * sp;
        for (int i = o0; i < o1; ++i) to[i] = from[i];
    }}
""" + FTZ_OFF
    apply_z = apply_head + FTZ_ON + f"""
    for (int l = 0; l < n; ++l) {{
        const {T}* __restrict__ pr = (const {T}*)p.data + (long)(start + l + {M}) * s + {M};
        {T}* __restrict__ qr = ({T}*)q.data + (long)(start + l + {M}) * s + {M};
        const {T}* __restrict__ ps = (const {T}*)psi.data + (long)(l + {M}) * sp;
        {T}* __restrict__ zr = ({T}*)zeta.data + (long)l * zeta.shape[1];
        const {T}* __restrict__ kr = (const {T}*)k2_field.data + (long)(start + l) * k2_field.shape[1];
        (void)kr;
        const {T} ikl = ik[l], dkl = dk[l], al = aa[l], bl = bb[l];
        for (int i = o0; i < o1; ++i) {{
            const {T} d2p = inv_h2 * ({d2z});
            const {T} g = ikl * d2p + inv_h * (({d1sz}) - dkl * ({d1z}));
            const {T} zz = bl * zr[i] + al * g;
            zr[i] = zz;
            qr[i] += {k2z} * (ikl * g + zz - d2p);
        }}
    }}
""" + FTZ_OFF
    fused_x = apply_head + FTZ_ON + f"""
    const int wall = start == 0 ? 0 : n - 1;           // left strip: outer edge first
    for (int j = o0; j < o1; ++j) {{
        const {T}* __restrict__ pr = (const {T}*)p.data + (long)(j + {M}) * s + start + {M};
        {T}* __restrict__ qr = ({T}*)q.data + (long)(j + {M}) * s + start + {M};
        {T}* __restrict__ ps = ({T}*)psi.data + (long)j * sp + {M};
        {T}* __restrict__ zr = ({T}*)zeta.data + (long)j * n;
        const {T}* __restrict__ kr = (const {T}*)k2_field.data + (long)j * k2_field.shape[1] + start;
        (void)kr;
        for (int l = 0; l < n; ++l) ps[l] = bb[l] * ps[l] + aa[l] * inv_h * ({d1x});{mirror_x}
        for (int l = 0; l < n; ++l) {{
            const {T} d2p = inv_h2 * ({d2x});
            const {T} g = ik[l] * d2p + inv_h * (({d1sx}) - dk[l] * ({d1x}));
            const {T} zz = bb[l] * zr[l] + aa[l] * g;
            zr[l] = zz;
            qr[l] += {k2x} * (ik[l] * g + zz - d2p);
        }}
    }}
""" + FTZ_OFF
    return dict(psi_z=psi_z, apply_z=apply_z, fused_x=fused_x)


@lru_cache(maxsize=None)
def pml_kernels(order: int, dtype: str = "float32", uniform: bool = True) -> PmlKernels:
    """The CPML kernels of one order, precision and sound-speed kind (built once per process):

        pass 1 (memory):   ψ_l ← b_l ψ_l + a_l D₁p
        pass 2 (apply):    g = κ⁻¹_l D₂p − (κ'/κ²)_l D₁p + D₁ψ,   ζ_l ← b_l ζ_l + a_l g,
                           q += (cΔt)² (κ⁻¹_l g + ζ_l − D₂p)

    along the strip's axis (the module docstring has the ghost values of ψ).

    Parameters
    ----------
    order : int
        The space order of D₁ and D₂ (the tile's).
    dtype : str
        "float32" or "float64".
    uniform : bool
        True: (cΔt)² is one scalar (``k2``); False: one per node (``k2_field``).

    Returns
    -------
    PmlKernels
    """
    T = warp_dtype(dtype)
    M = order // 2
    c1 = [float(v) for v in d1_coefficients(order)]
    a2 = [float(v) for v in d2_coefficients(order)]
    tag = f"o{order}_{dtype}_{'uniform' if uniform else 'field'}"
    A1 = wp.array(dtype=T)
    A2 = wp.array2d(dtype=T)

    def psi_x_cell(p: A2, psi: A2, a: A1, b: A1, start: int, wall: int, inv_h: T, n: int, o0: int, o1: int):
        jj, l = wp.tid()
        j = jj + o0
        r = j + M
        c = start + l + M
        d1 = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d1 += T(wp.static(c1[m - 1])) * (p[r, c + m] - p[r, c - m])
        v = b[l] * psi[j, l + M] + a[l] * inv_h * d1
        psi[j, l + M] = v
        dist = wp.abs(l - wall)
        if dist >= 1 and dist <= M:
            psi[j, 2 * wall - l + M] = v

    def psi_z_cell(p: A2, psi: A2, a: A1, b: A1, start: int, wall: int, inv_h: T, n: int, o0: int, o1: int):
        l, ii = wp.tid()
        i = ii + o0
        r = start + l + M
        c = i + M
        d1 = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d1 += T(wp.static(c1[m - 1])) * (p[r + m, c] - p[r - m, c])
        v = b[l] * psi[l + M, i] + a[l] * inv_h * d1
        psi[l + M, i] = v
        dist = wp.abs(l - wall)
        if dist >= 1 and dist <= M:
            psi[2 * wall - l + M, i] = v

    def apply_x_cell(p: A2, q: A2, psi: A2, zeta: A2, a: A1, b: A1, inv_kappa: A1, dkappa: A1,
                     k2_field: A2, k2: T, start: int, inv_h: T, inv_h2: T, n: int, o0: int, o1: int):
        jj, l = wp.tid()
        j = jj + o0
        r = j + M
        c = start + l + M
        d1p = T(0.0)
        d1s = T(0.0)
        d2p = T(wp.static(a2[0])) * p[r, c]
        for m in range(1, wp.static(M + 1)):
            d1p += T(wp.static(c1[m - 1])) * (p[r, c + m] - p[r, c - m])
            d1s += T(wp.static(c1[m - 1])) * (psi[j, l + M + m] - psi[j, l + M - m])
            d2p += T(wp.static(a2[m])) * (p[r, c + m] + p[r, c - m])
        d2p = inv_h2 * d2p
        g = inv_kappa[l] * d2p + inv_h * (d1s - dkappa[l] * d1p)
        zz = b[l] * zeta[j, l] + a[l] * g
        zeta[j, l] = zz
        kk = k2
        if wp.static(not uniform):
            kk = k2_field[j, start + l]
        q[r, c] = q[r, c] + kk * (inv_kappa[l] * g + zz - d2p)

    def apply_z_cell(p: A2, q: A2, psi: A2, zeta: A2, a: A1, b: A1, inv_kappa: A1, dkappa: A1,
                     k2_field: A2, k2: T, start: int, inv_h: T, inv_h2: T, n: int, o0: int, o1: int):
        l, ii = wp.tid()
        i = ii + o0
        r = start + l + M
        c = i + M
        d1p = T(0.0)
        d1s = T(0.0)
        d2p = T(wp.static(a2[0])) * p[r, c]
        for m in range(1, wp.static(M + 1)):
            d1p += T(wp.static(c1[m - 1])) * (p[r + m, c] - p[r - m, c])
            d1s += T(wp.static(c1[m - 1])) * (psi[l + M + m, i] - psi[l + M - m, i])
            d2p += T(wp.static(a2[m])) * (p[r + m, c] + p[r - m, c])
        d2p = inv_h2 * d2p
        g = inv_kappa[l] * d2p + inv_h * (d1s - dkappa[l] * d1p)
        zz = b[l] * zeta[l, i] + a[l] * g
        zeta[l, i] = zz
        kk = k2
        if wp.static(not uniform):
            kk = k2_field[start + l, i]
        q[r, c] = q[r, c] + kk * (inv_kappa[l] * g + zz - d2p)

    snippets = _snippets(order, c_type(dtype), uniform)

    def native_psi(p: A2, psi: A2, a: A1, b: A1, start: int, wall: int, inv_h: T, n: int, o0: int, o1: int):
        ...

    def native_apply(p: A2, q: A2, psi: A2, zeta: A2, a: A1, b: A1, inv_kappa: A1, dkappa: A1,
                     k2_field: A2, k2: T, start: int, inv_h: T, inv_h2: T, n: int, o0: int, o1: int):
        ...

    natives = {}
    for name, stub in (("psi_z", native_psi), ("apply_z", native_apply), ("fused_x", native_apply)):
        # a fresh stub per snippet: a native function is identified by its Python function
        f = type(stub)(stub.__code__, stub.__globals__, f"pml_{name}_native_{tag}", stub.__defaults__,
                       stub.__closure__)
        f.__qualname__ = f.__name__
        f.__annotations__ = dict(stub.__annotations__)
        natives[name] = wp.func_native(snippets[name])(f)

    psi_z_n, apply_z_n, fused_x_n = (natives[k] for k in ("psi_z", "apply_z", "fused_x"))

    def psi_z_rows(p: A2, psi: A2, a: A1, b: A1, start: int, wall: int, inv_h: T, n: int, o0: int, o1: int):
        psi_z_n(p, psi, a, b, start, wall, inv_h, n, o0, o1)

    def apply_z_rows(p: A2, q: A2, psi: A2, zeta: A2, a: A1, b: A1, inv_kappa: A1, dkappa: A1,
                     k2_field: A2, k2: T, start: int, inv_h: T, inv_h2: T, n: int, o0: int, o1: int):
        apply_z_n(p, q, psi, zeta, a, b, inv_kappa, dkappa, k2_field, k2, start, inv_h, inv_h2, n, o0, o1)

    def fused_x_rows(p: A2, q: A2, psi: A2, zeta: A2, a: A1, b: A1, inv_kappa: A1, dkappa: A1,
                     k2_field: A2, k2: T, start: int, inv_h: T, inv_h2: T, n: int, o0: int, o1: int):
        fused_x_n(p, q, psi, zeta, a, b, inv_kappa, dkappa, k2_field, k2, start, inv_h, inv_h2, n, o0, o1)

    out = {}
    for f in (psi_x_cell, apply_x_cell, psi_z_cell, apply_z_cell, psi_z_rows, apply_z_rows, fused_x_rows):
        key = f.__name__
        f.__name__ = f.__qualname__ = f"pml_{key}_{tag}"
        out[key] = wp.kernel(f, enable_backward=False, module="unique")
    return PmlKernels(**out)
