"""The absorbing strips of the variable-density update (staggered CPML,
warpsonar/grid/absorbing.py), run after the interior passes over the faces and nodes of a
strip, along the strip's axis, with a, b the CPML recursion's coefficients and 1/κ (``ik``)
per face or node across the strip:

    pass 1b (faces):  d = Σ_m β_m (p[…+m] − p[…−m+1]),   ψ ← b ψ + a d,   F = B (d/κ + ψ)
    pass 2b (nodes):  d = Σ_m β_m (F[…+m−½] − F[…−m+½]), ζ ← b ζ + a d,
                      E = (1/κ − 1) d + ζ added to δ:
                      q += Kt E − Σ_l W_l E,   η_l += (1 + e_l) W_l E   (``common.lossy_add_func``)

The faces' F replace those of pass 1 before the ghost faces are mirrored
(``kernels/density/faces.py``); E corrects the node's update of pass 2, whose δ took the
uncorrected d from the strip's fluxes. Each pass has a Warp kernel over the strip's faces or
nodes (CUDA) and a kernel running one native C++ loop over the strip, launched over 1 (CPU).
"""

from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.kernels import FTZ_OFF, FTZ_ON, c_type, warp_dtype
from warpsonar.kernels.density.common import OPTS, literal, lossy_add_func, namer, tag


def _coef(T: str) -> str:
    return f"""
    const {T}* __restrict__ aa = (const {T}*)a.data;
    const {T}* __restrict__ bb = (const {T}*)b.data;
    const {T}* __restrict__ kk = (const {T}*)ik.data;
"""


def _psi_snippets(order: int, ctype: str) -> dict[str, str]:
    """Native loops of the strips' face (ψ) passes."""
    beta = staggered_coefficients(order)
    M = order // 2
    lit = literal(ctype)
    T = ctype
    dpx = " + ".join(f"{lit(b)} * (pr[f + {m}] - pr[f - {m - 1}])" for m, b in enumerate(beta, 1))
    dpz = " + ".join(f"{lit(b)} * (pr[i + {m} * sp] - pr[i - {m - 1} * sp])" for m, b in enumerate(beta, 1))
    coef = _coef(T)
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
    return dict(psi_x=psi_x, psi_z=psi_z)


def _zeta_snippets(order: int, ctype: str, mechanisms: int) -> dict[str, str]:
    """Native loops of the strips' node (ζ) passes."""
    beta = staggered_coefficients(order)
    M = order // 2
    lit = literal(ctype)
    T = ctype
    dfx = " + ".join(f"{lit(b)} * (fr[k + {m - 1}] - fr[k - {m}])" for m, b in enumerate(beta, 1))
    dfz = " + ".join(f"{lit(b)} * (fr[i + {m - 1} * sf] - fr[i - {m} * sf])" for m, b in enumerate(beta, 1))
    coef = _coef(T)
    lossy = "".join(
        f"""
            {{ const {T} v = ((const {T}*)w.data)[{l}L * plane + idx] * e;
              (({T}*)xi.data)[{l}L * plane + idx] += (({T})1 + ((const {T}*)decay.data)[{l}]) * v; acc -= v; }}"""
        for l in range(mechanisms))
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
    return dict(zeta_x=zeta_x, zeta_z=zeta_z)


@lru_cache(maxsize=None)
def psi_kernels(order: int, dtype: str) -> dict[str, wp.Kernel]:
    """Pass 1b, a strip's faces: d = Σ_m β_m (p[…+m] − p[…−m+1]) along the strip's axis, then

        ψ ← b ψ + a d,   F = B (d/κ + ψ),

    a, b, 1/κ indexed by the face across the strip.

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    dict of str to warp.Kernel
        The CUDA form: ``psi_x`` over ``(rows, n)`` of an x strip's faces from column ``start``
        and row ``o0``, ``psi_z`` over ``(n, columns)`` of a z strip's faces from row ``start``
        and column ``o0`` (args ``p, f, B, psi, a, b, ik, start, o0``). The CPU form, launched
        over 1: ``psi_x_rows`` over the rows [o0, o1) (``…, start, o0, o1, n``), ``psi_z_rows``
        over the whole strip (``…, start, n``).
    """
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype))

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

    snip = _psi_snippets(order, c_type(dtype))

    def psi_x_native(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), bx: wp.array2d(dtype=T),
                     psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                     ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        ...

    def psi_z_native(p: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), bz: wp.array2d(dtype=T),
                     psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                     ik: wp.array(dtype=T), start: int, n: int):
        ...

    nat = {name: wp.func_native(snip[name])(named(fn, f"density_{name}_native"))
           for name, fn in (("psi_x", psi_x_native), ("psi_z", psi_z_native))}
    psi_x_n, psi_z_n = nat["psi_x"], nat["psi_z"]

    def psi_x_rows(p: wp.array2d(dtype=T), fx: wp.array2d(dtype=T), bx: wp.array2d(dtype=T),
                   psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                   ik: wp.array(dtype=T), start: int, o0: int, o1: int, n: int):
        psi_x_n(p, fx, bx, psi, a, b, ik, start, o0, o1, n)

    def psi_z_rows(p: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), bz: wp.array2d(dtype=T),
                   psi: wp.array2d(dtype=T), a: wp.array(dtype=T), b: wp.array(dtype=T),
                   ik: wp.array(dtype=T), start: int, n: int):
        psi_z_n(p, fz, bz, psi, a, b, ik, start, n)

    return {name: wp.kernel(named(fn, f"density_{name}"), **OPTS)
            for fn, name in ((psi_x, "psi_x"), (psi_z, "psi_z"), (psi_x_rows, "psi_x_rows"),
                             (psi_z_rows, "psi_z_rows"))}


@lru_cache(maxsize=None)
def zeta_kernels(order: int, dtype: str, mechanisms: int) -> dict[str, wp.Kernel]:
    """Pass 2b, a strip's nodes: d = Σ_m β_m (F[…+m−½] − F[…−m+½]) along the strip's axis, then

        ζ ← b ζ + a d,   E = (1/κ − 1) d + ζ,
        q += Kt E − Σ_l W_l E,   η_l += (1 + e_l) W_l E,

    a, b, 1/κ indexed by the node across the strip.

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
        The CUDA form: ``zeta_x`` over ``(rows, n)``, ``zeta_z`` over ``(n, columns)`` (args
        ``f, q, kt, xi, w, decay, zeta, a, b, ik, start, o0``). The CPU form, launched over 1:
        ``zeta_x_rows`` over the rows [o0, o1) (``…, start, o0, o1, n``), ``zeta_z_rows`` over
        the whole strip (``…, start, n``).
    """
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))
    lossy_add = lossy_add_func(order, dtype, L)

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

    snip = _zeta_snippets(order, c_type(dtype), L)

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
           for name, fn in (("zeta_x", zeta_x_native), ("zeta_z", zeta_z_native))}
    zeta_x_n, zeta_z_n = nat["zeta_x"], nat["zeta_z"]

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

    return {name: wp.kernel(named(fn, f"density_{name}"), **OPTS)
            for fn, name in ((zeta_x, "zeta_x"), (zeta_z, "zeta_z"), (zeta_x_rows, "zeta_x_rows"),
                             (zeta_z_rows, "zeta_z_rows"))}
