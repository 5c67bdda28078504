"""The interface between tiles: an energy-conserving, high-order coupling of a coarse and a fine
tile across a straight edge (designed and measured in ``benchmarks/interface_model.py``,
whose docstring has the derivation and which imports its 1-D design from here; docs/tiles.md
the summary).

All tiles together are one system W ü = −A u for the unknowns u. The stiffness is a weighted
sum of squared face differences over every tile's faces, a(u) = Σ_t Σ_f w_f (D⁺_f ũ_t)², where
ũ_t is tile t's extended array: its own nodes plus, for the finer tile of an edge, a *band*
of rows reaching into the coarser one, whose values are interpolated from the coarse tile's
rows, the fine edge row and the fine rows at one and two coarse spacings from the edge (a
degree-5 Lagrange in the normal direction on that lattice, centred where it can be:
``BELOW``; 6-point Lagrange along the edge). A = Σ Gᵀ diag(w) G is symmetric positive
semi-definite for any interpolation and any w ≥ 0, so the leapfrog conserves
E = ½‖Δu‖²_W/Δt² + ½ u^{n+1}ᵀ A uⁿ exactly. Across the edge the coarse and fine face sets are
*blended* over ``nb`` coarse cells (a C∞ ramp), and the blend weights are then corrected by a
bounded least-squares solve so that the discrete conservation Σ_f w_f ∂D⁺_f/∂u_i = 0 holds
exactly near the edge; the node weights W and the tangential row thicknesses τ follow from
the first moments (a linear flux gives the exact force). Its reflection and transmission,
measured in 1-D and in the solver, are in docs/tiles.md with the commands that give them.

On the grid everything but two gathers is static data folded into the tiles' own arrays:
B ← B·(θ or τ) on the faces, Kt ← Δt² K / W on the unknowns, Kt = 1 on the band (so the
update leaves the band's divergence there) and 0 on a coarse edge row that is not an unknown.
Per step: fill the band from the neighbour (kernels/exchange.py), the tiles' flux and update
passes as always, then scatter the band's divergences back through the transpose of the
interpolation, scaled by the mass ratio (h/H)².

Two tiles of one spacing and one order need none of this: each copies 2·halo − 1 of its rows
into the other's ghost rows per step (a *copy edge*), which makes the stack exactly the one
tile over the same domain.

Geometry: here, tiles stacked in z, each spanning the whole width, coupled across horizontal
edges (the seed paper's scene class: a coarse water column over a fine seabed band). Tiles of
one kind side by side reach here already joined into one array
(``warpsonar.grid.tiles.join_side_by_side``: a T-junction of one kind is a straight edge).
Other layouts of two kinds — fine rectangles in a coarse array, with vertical edges and
corners — are coupled by ``warpsonar.coupling.patches`` from the same 1-D tables.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp

from warpsonar.grid.stencils import staggered_coefficients


def _beta(order):
    return staggered_coefficients(order)


def lagrange(x0, pts):
    """Lagrange weights at x0 for the points pts."""
    pts = np.asarray(pts, float)
    w = np.ones(len(pts))
    for k in range(len(pts)):
        for j in range(len(pts)):
            if j != k:
                w[k] *= (x0 - pts[j]) / (pts[k] - pts[j])
    return w


def lattice_stencil(x, q, top=None):
    """The q + 1 integer points of a degree-q Lagrange stencil around x (centred; shifted so that
    all are <= top when top is given)."""
    m = int(np.floor(x + 1e-12))
    pts = list(range(m - (q - 1) // 2, m - (q - 1) // 2 + q + 1))
    if top is not None:
        while pts[-1] > top:
            pts = [p - 1 for p in pts]
    return pts


def smooth_step(s):
    """C∞ step from 0 (s <= 0) to 1 (s >= 1)."""
    s = np.clip(np.asarray(s, float), 0.0, 1.0)
    f = lambda x: np.where(x > 0, np.exp(-1.0 / np.maximum(x, 1e-300)), 0.0)
    return f(s) / (f(s) + f(1 - s))


def bounded_minnorm(G, b, lo, hi, lam=1e-3):
    """x with G x = b (to round-off where feasible), lo <= x <= hi, small ||x||."""
    n = G.shape[1]
    x = np.zeros(n)
    for _ in range(8):
        A = np.vstack([G, lam * np.eye(n)]); rhs = np.concatenate([b, np.zeros(n)])
        x = so.lsq_linear(A, rhs, bounds=(lo, hi), method='bvls', tol=1e-14).x
        for _ in range(20):                       # polish on the variables not at a bound
            act = (x <= lo + 1e-13) | (x >= hi - 1e-13)
            res = b - G @ x
            if np.abs(res).max() < 1e-15:
                return x
            d, *_ = np.linalg.lstsq(G[:, ~act], res, rcond=None)
            xn = x.copy(); xn[~act] += d
            if np.all(xn >= lo - 1e-15) and np.all(xn <= hi + 1e-15):
                x = np.clip(xn, lo, hi)
                if np.abs(b - G @ x).max() < 1e-14:
                    return x
            else:
                dd = xn - x
                with np.errstate(divide='ignore', invalid='ignore'):
                    tl = np.where(dd < 0, (lo - x) / dd, np.inf)
                    th = np.where(dd > 0, (hi - x) / dd, np.inf)
                t = min(1.0, np.nanmin(np.concatenate([tl, th])))
                x = np.clip(x + t * dd, lo, hi)
        lam *= 0.1
    return x


# ====================================================================== 1-D normal design

@dataclass
class NormalClosure:
    """Tables of one edge's 1-D closure, lengths in units of the coarse spacing H = 1.

    thC[l]  : coarse normal face at distance (l + ½)H from the edge, weight / H (1 beyond).
    thF[k]  : band face at distance (k + ½)h into the coarse tile, weight / h (0 beyond).
    band[b-1]: band row z = −b h: list of (lattice row J, ν); J = 0 is the fine edge row, J < 0
               the fine row |J| r (J >= −below).
    WC[J-1], tauC[J-1]: node weight and tangential thickness of coarse row J, / H (1 beyond).
    WF[j], tauF[j]: of fine row j (edge row j = 0), / h (1 beyond).  tauB[b-1]: band row, / h.
    """
    r: int
    Oc: int
    Of: int
    nb: int
    q: int
    n0: int
    thC: np.ndarray
    thF: np.ndarray
    band: list
    WC: np.ndarray
    WF: np.ndarray
    tauC: np.ndarray
    tauB: np.ndarray
    tauF: np.ndarray
    mu_max: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def jmax(self) -> int:
        """The farthest coarse lattice row the band reads (J = 1..jmax)."""
        return max(J for row in self.band for J, w in row if abs(w) > 1e-15)

    @property
    def jmin(self) -> int:
        """The nearest lattice row the band reads: −below on the fine side, 0 for the fine edge
        row, 1 for a copy band at ratio 1 that reads no fine row."""
        return min(J for row in self.band for J, w in row if abs(w) > 1e-15)

    @property
    def below(self) -> int:
        """How many lattice rows beyond the edge row the band reads on the fine side (fine rows
        r, 2r, …; 0 for the one-sided band)."""
        return max(0, -self.jmin)

    @property
    def normal(self) -> np.ndarray:
        """ν as a [band rows, jmax + 1 + below] matrix: column J for the lattice rows J = 0..jmax,
        then jmax − J for the fine rows J = −1, −2, ... (the separable maps' buffer rows)."""
        jmax = self.jmax
        nu = np.zeros((len(self.band), jmax + 1 + self.below))
        for b, row in enumerate(self.band):
            for J, wJ in row:
                if abs(wJ) > 1e-15:
                    nu[b, J if J >= 0 else jmax - J] += wJ
        return nu


class Line:
    """The 1-D coupled problem used for the design: coarse nodes z = −J H (J = 1..Nc), fine
    z = j h (j = 0..Nf), p = 0 walls at z = −(Nc+1)H and (Nf+1)h, fine band z = −b h. The
    band's normal interpolation reads the lattice rows J ≥ −``below``: the coarse rows, the
    fine edge row (J = 0) and the fine rows at z = |J| H (fine row |J| r)."""

    def __init__(self, r, Oc, Of, nb, q, n0=None, Nc=None, Nf=None, H=1.0, below=0):
        s = self
        s.r, s.Oc, s.Of, s.nb, s.q, s.below = r, Oc, Of, nb, q, below
        s.MC, s.MF = Oc // 2, Of // 2
        s.n0 = n0 = s.MC if n0 is None else n0
        s.H = H; h = H / r; s.h = h
        s.nbf = nbf = r * (n0 + nb) + s.MF + 1
        Nc = Nc or (n0 + nb + q + 2 * s.MC + 12)
        Nf = Nf or r * (n0 + nb + q + 12) + 2 * s.MF
        s.Nc, s.Nf = Nc, Nf
        s.nu = Nc + Nf + 1
        s.zu = np.concatenate([-H * np.arange(1, Nc + 1), h * np.arange(Nf + 1)])
        s.cid = cid = lambda J: J - 1
        s.fid = fid = lambda j: Nc + j

        def lat(J):
            if J < 0:
                return {fid(-J * r): 1.0}
            if J == 0:
                return {fid(0): 1.0}
            if J <= Nc:
                return {cid(J): 1.0}
            if J == Nc + 1:
                return {}
            return {k: -v for k, v in lat(2 * (Nc + 1) - J).items()}
        s.lat = lat
        s.band_rows = {}
        for b in range(1, nbf + s.MF + 1):
            x = b / r
            pts = [-p for p in lattice_stencil(-x, q, top=below)]
            w = lagrange(-x, [-p for p in pts])
            s.band_rows[b] = list(zip(pts, w))

        def fine_ext(j):
            if 0 <= j <= Nf:
                return {fid(j): 1.0}
            if j == Nf + 1:
                return {}
            if j > Nf + 1:
                return {k: -v for k, v in fine_ext(2 * (Nf + 1) - j).items()}
            out = {}
            for J, w in s.band_rows[-j]:
                for k, v in lat(J).items():
                    out[k] = out.get(k, 0.0) + w * v
            return out

        bc, bf = _beta(Oc), _beta(Of)
        rows, cols, vals = [], [], []
        s.zfC = -H * (np.arange(Nc + 1) + 0.5)
        for l in range(Nc + 1):
            for m, bm in enumerate(bc, 1):
                for J, sg in ((l + m, -1.0), (l - m + 1, 1.0)):
                    for k, v in ({} if J < 0 else lat(J)).items():
                        rows.append(l); cols.append(k); vals.append(sg * bm / H * v)
        s.GC = sp.csr_matrix((vals, (rows, cols)), shape=(Nc + 1, s.nu))
        kmin = -nbf + s.MF - 1
        s.kF = np.arange(kmin, Nf + 1)
        s.zfF = h * (s.kF + 0.5)
        rows, cols, vals = [], [], []
        rb, cb, vb = [], [], []
        for e, kf in enumerate(s.kF):
            for m, bm in enumerate(bf, 1):
                for j, sg in ((kf + m, 1.0), (kf - m + 1, -1.0)):
                    for k, v in fine_ext(j).items():
                        rows.append(e); cols.append(k); vals.append(sg * bm / h * v)
                    if j < 0:
                        rb.append(e); cb.append(-j - 1); vb.append(sg * bm / h)
        s.GF = sp.csr_matrix((vals, (rows, cols)), shape=(len(s.kF), s.nu))
        s.DB = sp.csr_matrix((vb, (rb, cb)), shape=(len(s.kF), nbf + s.MF))
        s.zb = -h * np.arange(1, nbf + s.MF + 1)
        s.thC0 = smooth_step((-s.zfC / H - n0) / nb)
        s.thF0 = np.where(s.zfF > 0, 1.0, 1.0 - smooth_step((-s.zfF / H - n0) / nb))
        s.wC = H * s.thC0.copy(); s.wF = h * s.thF0.copy()
        s.wC[s.zfC < -H * (Nc + 1)] = 0.0
        s.wF[s.zfF > h * (Nf + 1)] = 0.0
        s.mu_max = np.nan; s.dth = 0.0

    def moment(self, k):
        out = np.zeros(self.nu)
        for G, w, zf in ((self.GC, self.wC, self.zfC), (self.GF, self.wF, self.zfF)):
            Gc = G.tocoo()
            out += np.bincount(Gc.col, Gc.data * w[Gc.row] * (zf[Gc.row] - self.zu[Gc.col]) ** k,
                               minlength=self.nu)
        return out

    def window(self):
        s = self
        return np.abs(s.zu) < s.H * (s.n0 + s.nb + s.q + 2 * max(s.MC, s.MF) + 4)

    def conserve(self):
        """Smallest bounded change of the blend weights that makes μ = Gᵀw = 0 near the edge."""
        s = self
        near = s.window()
        mu = s.moment(0)
        widen = s.MC + 1 if s.r == 1 else 1
        lo_d, hi_d = s.n0, s.n0 + s.nb + widen
        dC = -s.zfC / s.H; dF = -s.zfF / s.H
        fC = np.where((dC > lo_d) & (dC < hi_d))[0]
        fF = np.where((dF > lo_d) & (dF < hi_d) & (s.zfF < 0))[0]
        G = np.hstack([s.GC.T.tocsr()[near][:, fC].toarray() * s.H,
                       s.GF.T.tocsr()[near][:, fF].toarray() * s.h])
        th = np.concatenate([s.thC0[fC], s.thF0[fF]])
        x = bounded_minnorm(G, -mu[near], -th, 1.25 - th)
        s.wC[fC] += s.H * x[:len(fC)]; s.wF[fF] += s.h * x[len(fC):]
        s.mu_max = np.abs(s.moment(0)[near]).max()
        s.dth = np.abs(x).max()

    def taus(self):
        s = self
        DB = s.DB.tocoo()
        tauB = np.bincount(DB.col, -DB.data * s.wF[DB.row] * (s.zfF[DB.row] - s.zb[DB.col]),
                           minlength=s.DB.shape[1])
        W = -s.moment(1)
        tau = W.copy()
        for b, row in s.band_rows.items():
            if b - 1 < len(tauB):
                for J, w in row:
                    for k, v in s.lat(J).items():
                        tau[k] -= w * v * tauB[b - 1]
        return tauB, tau

    def matrices(self):
        s = self
        A = (s.GC.T @ sp.diags(s.wC) @ s.GC + s.GF.T @ sp.diags(s.wF) @ s.GF).tocsr()
        return A, -s.moment(1)


#: Lattice rows on the fine side that the band's normal interpolation may read (fine rows at
#: multiples of the coarse spacing from the edge), so that the degree-5 Lagrange is centred
#: wherever it can be: it reflects far less than the one-sided stencil (``below = 0``;
#: the figures in docs/tiles.md, from benchmarks/band_reflection_1d.py).
BELOW = 2


@lru_cache(maxsize=None)
def closure(r, Oc, Of, nb=4, q=5, below=BELOW):
    """The tables of one edge (cached per process)."""
    L = Line(r, Oc, Of, nb, q, below=below if r > 1 else 0)
    L.conserve()
    A, W = L.matrices()
    H, h, Nc = L.H, L.h, L.Nc
    nC = int(np.ceil(L.n0 + nb + 2))
    thC = L.wC[:nC] / H
    thF = np.array([L.wF[np.where(L.kF == k)[0][0]] / h for k in range(-1, L.kF[0] - 1, -1)])
    tauB, tau = L.taus()
    near = np.where(L.window())[0]
    pos = {k: i for i, k in enumerate(near)}
    Pm = np.zeros((len(near), len(tauB)))
    for b, row in L.band_rows.items():
        if b - 1 < len(tauB):
            for J, w in row:
                for k, v in L.lat(J).items():
                    if k in pos:
                        Pm[pos[k], b - 1] += w * v
    t0 = np.concatenate([tau[near], tauB])
    if t0.min() < 0:                              # all thicknesses >= 0, identity kept exact
        d = bounded_minnorm(np.hstack([np.eye(len(near)), Pm]), np.zeros(len(near)), -t0,
                            np.full(len(t0), 10.0))
        t1 = t0 + d
        tau = tau.copy(); tau[near] = t1[:len(near)]; tauB = t1[len(near):]
    nFj = L.nbf + 2 * L.MF + 4
    WC = W[[L.cid(J) for J in range(1, Nc + 1)]][:nC + L.q + 2] / H
    WF = W[[L.fid(j) for j in range(nFj)]] / h
    tauC = tau[[L.cid(J) for J in range(1, Nc + 1)]][:nC + L.q + 2] / H
    tauF = tau[[L.fid(j) for j in range(nFj)]] / h
    band = [L.band_rows[b] for b in range(1, L.nbf + L.MF + 1)]
    return NormalClosure(r, Oc, Of, nb, q, L.n0, thC, thF, band, WC, WF, tauC, tauB / h, tauF,
                         L.mu_max, info=dict(dth=L.dth))


# --------------------------------------------------------------------------- stacks of tiles


