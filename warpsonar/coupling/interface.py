"""The interface between tiles: an energy-conserving, high-order coupling of a coarse and a fine
tile across a straight edge (designed and measured in ``benchmarks/interface_prototype.py``,
whose docstring has the derivation and which imports its 1-D design from here; docs/tiles.md
the summary).

All tiles together are one system W ü = −A u for the unknowns u. The stiffness is a weighted
sum of squared face differences over every tile's faces, a(u) = Σ_t Σ_f w_f (D⁺_f ũ_t)², where
ũ_t is tile t's extended array: its own nodes plus, for the finer tile of an edge, a *band*
of rows reaching into the coarser one, whose values are interpolated from the coarse tile's
rows, the fine edge row and the fine rows at one and two coarse spacings from the edge (a
degree-5 Lagrange in the normal direction on that lattice, centred where it can be:
:data:`BELOW`; 6-point Lagrange along the edge). A = Σ Gᵀ diag(w) G is symmetric positive
semi-definite for any interpolation and any w ≥ 0, so the leapfrog conserves
E = ½‖Δu‖²_W/Δt² + ½ u^{n+1}ᵀ A uⁿ exactly. Across the edge the coarse and fine face sets are
*blended* over ``nb`` coarse cells (a C∞ ramp), and the blend weights are then corrected by a
bounded least-squares solve so that the discrete conservation Σ_f w_f ∂D⁺_f/∂u_i = 0 holds
exactly near the edge; the node weights W and the tangential row thicknesses τ follow from
the first moments (a linear flux gives the exact force). Measured: reflection −60 to −72 dB
at 15 PPW for normal and 30° incidence (coarse order 4, fine order 2 or 4, ratio 3, the
one-sided band), fourth-order convergence in 1-D; with the centred band, a tone burst from a
coarse order-8 tile at 10 PPW reflects at −58 dB (ratios 2 and 3; −46 to −48 dB one-sided)
and is transmitted to 0.06–0.11 % (docs/tiles.md).

On the grid everything but two gathers is static data folded into the tiles' own arrays:
B ← B·(θ or τ) on the faces, Kt ← Δt² K / W on the unknowns, Kt = 1 on the band (so the
update leaves the band's divergence there) and 0 on a coarse edge row that is not an unknown.
Per step: fill the band from the neighbour (kernels/halo.py), the tiles' flux and update
passes as always, then scatter the band's divergences back through the transpose of the
interpolation, scaled by the mass ratio (h/H)².

Two tiles of one spacing and one order need none of this: each copies 2·halo − 1 of its rows
into the other's ghost rows per step (a *copy edge*), which makes the stack exactly the one
tile over the same domain.

Geometry: here, tiles stacked in z, each spanning the whole width, coupled across horizontal
edges (the seed paper's scene class: a coarse water column over a fine seabed band). Tiles of
one kind side by side reach here already joined into one array
(:func:`warpsonar.grid.tiles.join_side_by_side`: a T-junction of one kind is a straight edge).
Other layouts of two kinds — fine rectangles in a coarse array, with vertical edges and
corners — are coupled by :mod:`warpsonar.coupling.patches` from the same 1-D tables.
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
#: wherever it can be: the 1-D reflection at 10 coarse points per wavelength falls from
#: −41.3 to −52.7 dB (ratio 2, orders 8 / 4), −39.6 to −48.7 (ratio 3, orders 4 / 4) and
#: −38.1 to −53.8 (ratio 4, orders 4 / 2) against the one-sided stencil (``below = 0``;
#: docs/tiles.md, benchmarks/interface_prototype.py ``--below``).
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

@dataclass(frozen=True)
class Edge:
    """A horizontal edge between tiles ``upper`` and ``lower`` (indices in the stack): the
    blended coupling of ``closure``, or (``copy``: the same spacing and order on both sides)
    a copy of each tile's rows into the other's ghost rows."""

    upper: int
    lower: int
    coarse: int
    fine: int
    ratio: int
    closure: NormalClosure | None = field(repr=False)
    copy: bool = False
    ghost_rows: int = 0           # rows a copy edge copies each way: 2·halo − 1 (a flux's and a divergence's reach)


@dataclass
class TileFactors:
    """Per row of a (band-extended) tile: the weight factor of the z-face below the row
    (row j → face j + ½), of the row's x-faces, the node weight, and the row's role."""

    z_face: np.ndarray            # [nz1 − 1]
    x_face: np.ndarray            # [nz1]
    node: np.ndarray              # [nz1]; 0 where the row holds no unknowns
    band: np.ndarray              # [nz1] bool: rows interpolated from a coarser neighbour
    dead: np.ndarray              # [nz1] bool: not an unknown (a coarse edge row; a copy's ghost rows)
    z_count: np.ndarray = None    # [nz1 − 1] 1 where the z-face belongs to this tile's energy


@dataclass
class Gather:
    """One sparse map in compressed rows: targets (row, col) of array ``target``, entries
    (row, col, weight) in array ``source`` — a tile (index < number of tiles: its padded arrays,
    the current or previous level as ``level`` says) or an intermediate buffer (unpadded).
    ``mode``: "set" (target = Σ), "set2" (target = Σ and its other level = 2Σ), "add"."""

    target: int
    source: int
    rows: np.ndarray
    cols: np.ndarray
    ptr: np.ndarray
    src_rows: np.ndarray
    src_cols: np.ndarray
    weights: np.ndarray
    mode: str = "set"
    level: str = "cur"


@dataclass
class StackCoupling:
    """Everything a run of a stack needs: the extended tiles, their factors, the fills (band ←
    neighbours) and the scatters (unknowns ← band divergences, weights without Kt)."""

    tiles: tuple
    edges: tuple[Edge, ...]
    factors: tuple[TileFactors, ...]
    fills: list[Gather]
    scatters: list[Gather]
    own_rows: tuple[slice, ...]   # the rows each tile owns (band and dead rows excluded)
    update_rows: tuple = ()       # (lo, hi) per tile: the node rows its update computes (not a copy's ghost rows)
    buffers: tuple = ()           # shapes of the intermediate arrays; index len(tiles) + k
    edge_maps: tuple = ()         # the same maps per edge in separable form (the CPU form)
    copy_maps: tuple = ()         # the copy edges' row copies (the CPU form; their gathers are in fills)
    own_masks: tuple = ()         # per tile, [nz1, nx1] bool of the nodes it owns (a patch layout; else own_rows)
    side_kinds: tuple = ()        # per tile, {side: kind} (a patch layout; a stack's are tiled.tile_sides)
    separable: bool = True        # False: the CPU form needs gathers beside edge_maps (``rest``; warpsonar/coupling/patches.py)
    patches: tuple = ()           # the fine rectangles of a patch layout (patches.Patch)
    gather_owners: dict = None    # {"fills": [...], "scatters": [...]}: the tile each gather works for
    rest: tuple = ()              # (fills, scatters, owners): the gathers edge_maps leave (a patch layout, CPU)

    def owned(self, k: int) -> np.ndarray:
        """[nz1, nx1] bool: the nodes tile k owns (its band and dead nodes excluded)."""
        if self.own_masks:
            return self.own_masks[k]
        t, own = self.tiles[k], self.own_rows[k]
        m = np.zeros(t.shape, dtype=bool)
        m[own] = True
        return m


@dataclass(frozen=True)
class CopyMap:
    """``rows`` padded rows of tile ``source`` from ``src_row`` copied into tile ``target``'s
    ghost rows from ``dst_row``, the interior columns (kernels/halo.py ``copy_rows``)."""

    target: int
    source: int
    dst_row: int
    src_row: int
    rows: int


@dataclass(frozen=True)
class EdgeMap:
    """One edge's fill and scatter in separable form (kernels/halo.py's row form). Rows and
    columns are padded indices of the tiles' arrays, buffer columns are fine columns. The fill:

        R[J, i] = s_J Σ_e w_e C[row_J, col_e]      (e over along_ptr[i]..; J = 1..jmax)
        R[k_m, i] = m_i F[fine_rows[m], M_f + i]   (the fine lattice rows J = −m ≤ 0:
                                                    k_0 = 0, k_m = jmax + m)
        F[band_b, M_f + i] = Σ_J ν_bJ R[J, i],      its other level twice that;

    the scatter, the transpose with the mass ratio (h/H)² in ``restrict_weights`` and the
    targets' own Kt:  S[J, i] = Σ_b ν_bJ F'[band_b, M_f + i];
    C'[row_J, M_c + I] += Kt s_J Σ_e w_e S[J, col_e] (e over restrict_ptr[I]..);
    F'[fine_rows[m], M_f + i] += Kt m_i S[k_m, i]."""

    fine: int
    coarse: int
    r_buffer: int
    s_buffer: int
    coarse_rows: np.ndarray       # [jmax] padded coarse row of lattice row J = 1..jmax
    coarse_signs: np.ndarray      # [jmax] its mirror sign (0: a p = 0 row)
    fine_rows: np.ndarray         # [1 + below] padded fine row of lattice row J = 0, −1, ... (edge row first)
    along_ptr: np.ndarray         # [nx_f + 2]
    along_cols: np.ndarray        # padded coarse columns
    along_weights: np.ndarray
    restrict_ptr: np.ndarray      # [nx_c + 2]
    restrict_cols: np.ndarray     # fine columns
    restrict_weights: np.ndarray  # × (h/H)²
    normal: np.ndarray            # [band rows, jmax + 1 + below] ν (columns: J = 0..jmax, then J = −1, −2, ...)
    band_rows: np.ndarray         # padded fine rows of the band
    fine_mask: np.ndarray         # [nx_f + 1] 0 on a p = 0 side's column


def separable_map(fine: int, coarse: int, r_buffer: int, s_buffer: int, coarse_rows, coarse_signs, fine_rows,
                  along: list, mask, nu, band_rows, mass: float, wf, wc, coarse_halo: int) -> EdgeMap:
    """One edge's :class:`EdgeMap` from its pieces: ``along`` per fine column (along the edge) the
    {coarse column (unpadded): weight} of a lattice row's value there; the restriction is its
    transpose scaled by the mass ratio and the trapezoid weights of the columns, w_f[i] / w_c[I]
    — the fill's adjoint in the energy's inner product (on a rigid side the trapezoid gives the
    side's column ½, discrete_energy; 2 where a fine column next to the side reaches it). The
    band rows (padded) are sorted ascending with their rows of ``nu``: the gathers' summation
    order."""
    PT = [dict() for _ in range(len(wc))]
    for i, taps in enumerate(along):
        for I, w in taps.items():
            PT[I][i] = PT[I].get(i, 0.0) + w * mass * wf[i] / wc[I]
    ptr = lambda rows: np.concatenate([[0], np.cumsum([len(t) for t in rows])]).astype(np.int32)
    idx = lambda rows, off: np.array([k + off for t in rows for k in sorted(t)], dtype=np.int32)
    val = lambda rows: np.array([t[k] for t in rows for k in sorted(t)], dtype=float)
    band_rows = np.asarray(band_rows)
    order = np.argsort(band_rows)
    return EdgeMap(fine=fine, coarse=coarse, r_buffer=r_buffer, s_buffer=s_buffer,
                   coarse_rows=np.array(coarse_rows, dtype=np.int32), coarse_signs=np.array(coarse_signs, dtype=float),
                   fine_rows=np.array(fine_rows, dtype=np.int32), along_ptr=ptr(along),
                   along_cols=idx(along, coarse_halo), along_weights=val(along), restrict_ptr=ptr(PT),
                   restrict_cols=idx(PT, 0), restrict_weights=val(PT), normal=np.asarray(nu)[order],
                   band_rows=band_rows[order].astype(np.int32), fine_mask=np.asarray(mask, dtype=float))


def map_bytes(coupling: StackCoupling, itemsize: int, separable: bool) -> int:
    """Device bytes of a coupling's maps and buffers as a tiled run allocates them: on the CPU
    (``separable``) the separable :class:`EdgeMap` tables and the gathers they leave (a patch
    layout's ``rest``), else (the CUDA form) the general gathers."""
    n = itemsize * sum(int(np.prod(shape)) for shape in coupling.buffers)

    def gathers(gs):
        return sum(4 * (2 * len(g.rows) + len(g.ptr) + 2 * len(g.src_rows)) + itemsize * len(g.weights)
                   for g in gs if len(g.rows))
    if separable and (coupling.separable or coupling.edge_maps):
        for em in coupling.edge_maps:
            n += 4 * sum(len(a) for a in (em.coarse_rows, em.fine_rows, em.band_rows, em.along_ptr, em.along_cols,
                                          em.restrict_ptr, em.restrict_cols))
            n += itemsize * (len(em.coarse_signs) + em.normal.size + len(em.fine_mask) + len(em.along_weights)
                             + len(em.restrict_weights))
        if not coupling.separable:
            n += gathers(list(coupling.rest[0]) + list(coupling.rest[1])) if coupling.rest else \
                gathers(list(coupling.fills) + list(coupling.scatters))
        return n
    return n + gathers(list(coupling.fills) + list(coupling.scatters))


def edge_cells(ratio: int, coarse_order: int, fine_order: int, nb: int = 4, q: int = 5) -> tuple[int, int]:
    """(coarse, fine): the fewest cells, each of its own spacing, that the coarse and the fine
    tile of a blended edge need across it — the reach of the edge's tables (the blend, the node
    weights, the row thicknesses), on the fine side also the rows the band reads, then the
    tile's halo and one row. (At ratio 1 "coarse" is the higher order.)"""
    nc = closure(ratio, coarse_order, fine_order, nb, q)

    def reach(tabs):
        return max(int(np.nonzero(np.abs(np.asarray(a) - 1) > 1e-12)[0].max()) + 1
                   if np.any(np.abs(np.asarray(a) - 1) > 1e-12) else 0 for a in tabs)
    read = ratio * -nc.jmin + 1                   # the fine rows it reads, edge row included
    return (reach((nc.thC, nc.WC, nc.tauC)) + coarse_order // 2 + 1,
            max(reach((nc.WF, nc.tauF)), read) + fine_order // 2 + 1)


def is_stack(tiles) -> bool:
    """Whether every tile spans the same x-range (a vertical stack of full-width tiles)."""
    x0 = {round(t.x[0], 12) for t in tiles}
    x1 = {round(t.x[1], 12) for t in tiles}
    return len(x0) == 1 and len(x1) == 1


def _csr(target, source, entries, mode="set", level="cur") -> Gather:
    """``entries``: {(row, col): {(src_row, src_col): weight}} → a Gather."""
    keys = sorted(entries)
    rows, cols, ptr, sr, sc, w = [], [], [0], [], [], []
    for key in keys:
        rows.append(key[0])
        cols.append(key[1])
        for (a, b), v in sorted(entries[key].items()):
            if v != 0.0:
                sr.append(a)
                sc.append(b)
                w.append(v)
        ptr.append(len(w))
    i32 = lambda a: np.asarray(a, dtype=np.int32)
    return Gather(target, source, i32(rows), i32(cols), i32(ptr), i32(sr), i32(sc), np.asarray(w, dtype=float),
                  mode=mode, level=level)


def stack_coupling(tiles, side_kinds, nb: int = 4, q: int = 5, qt: int = 5,
                   top_bottom=("pressure-release", "pressure-release")) -> StackCoupling:
    """Couple a stack of full-width tiles (ordered by z). ``side_kinds`` = (left, right) and
    ``top_bottom`` the kinds of the scene's sides ("pressure-release", "absorbing"; the
    outer edge of an absorbing layer is p = 0): the interpolation mirrors at them as the p
    ghosts do, and nodes held at p = 0 never enter a map."""
    from warpsonar.grid.points import MIRROR_SIGN, trapezoid_weights
    from warpsonar.grid.tiles import Tile

    tiles = sorted(tiles, key=lambda t: t.z[0])
    if not is_stack(tiles):
        raise ValueError("not a stack of full-width tiles")
    edges = []
    for k in range(len(tiles) - 1):
        a, b = tiles[k], tiles[k + 1]
        ha, hb = a.dx, b.dx
        if abs(ha - hb) <= 1e-9 * ha and abs(a.dz - b.dz) <= 1e-9 * a.dz and a.order == b.order:
            edges.append(Edge(k, k + 1, k, k + 1, 1, None, copy=True, ghost_rows=2 * a.halo - 1))
            continue
        if ha >= hb * (1 - 1e-9):
            r = int(round(ha / hb))
            coarse, fine = k, k + 1
            if r == 1 and a.order > b.order:
                coarse, fine = k, k + 1
            elif r == 1:
                coarse, fine = k + 1, k
        else:
            r = int(round(hb / ha))
            coarse, fine = k + 1, k
        nc = closure(r, tiles[coarse].order, tiles[fine].order, nb, q)
        edges.append(Edge(k, k + 1, coarse, fine, r, nc))
    # each tile must hold its edges' tables (and its stencil's reach) before any other side
    for e in edges:
        if e.copy:
            for k, other in ((e.upper, e.lower), (e.lower, e.upper)):
                t, need = tiles[k], e.ghost_rows + 1
                if t.nz < need:
                    raise ValueError(f"tile '{t.name}' is {t.nz} cells thick: its edge with tile "
                                     f"'{tiles[other].name}' (the same spacing and order: a copy of "
                                     f"{e.ghost_rows} rows each way) needs at least {need} of its cells "
                                     f"({need * t.dz:.4g} m)")
            continue
        needs = edge_cells(e.ratio, tiles[e.coarse].order, tiles[e.fine].order, nb, q)
        for k, need in zip((e.coarse, e.fine), needs):
            t = tiles[k]
            if t.nz < need:
                raise ValueError(f"tile '{t.name}' is {t.nz} cells thick: its edge with tile "
                                 f"'{tiles[e.fine if k == e.coarse else e.coarse].name}' needs at least {need} of "
                                 f"its cells ({need * t.dz:.4g} m) so that the interface's blend ends inside it")
    # a tile between two blended edges: the rows each edge's maps read and write (the coarse
    # rows J = 1..jmax of a coarse side, the fine rows up to below·r of a fine side) must not
    # meet, so that the two edges' scatters never write one node (they may run on two workers)
    for k, t in enumerate(tiles):
        reach = []
        for e in edges:
            if e.copy or k not in (e.upper, e.lower):
                continue
            reach.append((e.closure.jmax if k == e.coarse else e.ratio * e.closure.below,
                          tiles[e.fine if k == e.coarse else e.coarse].name))
        if len(reach) == 2 and reach[0][0] + reach[1][0] >= t.nz:
            need = reach[0][0] + reach[1][0] + 1
            raise ValueError(f"tile '{t.name}' is {t.nz} cells thick: its edges with tiles '{reach[0][1]}' and "
                             f"'{reach[1][1]}' reach {reach[0][0]} and {reach[1][0]} of its rows, which must not "
                             f"meet: it needs at least {need} cells ({need * t.dz:.4g} m)")
    # extend every fine tile by its bands
    ext_top = [0] * len(tiles)
    ext_bot = [0] * len(tiles)
    for e in edges:
        if e.copy:
            ext_bot[e.upper] = ext_top[e.lower] = e.ghost_rows
            continue
        n = len(e.closure.band)
        if e.fine == e.lower:
            ext_top[e.lower] = n
        else:
            ext_bot[e.upper] = n
    new = []
    for t, et, eb in zip(tiles, ext_top, ext_bot):
        new.append(Tile(x=t.x, z=(t.z[0] - et * t.dz, t.z[1] + eb * t.dz), nx=t.nx, nz=t.nz + et + eb,
                        order=t.order, name=t.name, pml=t.pml, time_order=t.time_order))
    factors = []
    for k, t in enumerate(new):
        nz1 = t.nz + 1
        fz, tx, wn = np.ones(nz1 - 1), np.ones(nz1), np.ones(nz1)
        band = np.zeros(nz1, dtype=bool)
        dead = np.zeros(nz1, dtype=bool)
        zc = np.ones(nz1 - 1)
        tab = lambda a, i, beyond: a[i] if 0 <= i < len(a) else beyond
        for e in edges:
            if k not in (e.upper, e.lower):
                continue
            if e.copy:                         # ghost rows: read by the fluxes, never updated
                top_edge = (k == e.lower)      # the edge row belongs to the lower tile
                edge_row = ext_top[k] if top_edge else nz1 - 1 - ext_bot[k]
                ghost = np.arange(nz1) < edge_row if top_edge else np.arange(nz1) >= edge_row
                wn[ghost], tx[ghost], dead[ghost] = 0.0, 0.0, True
                faces = np.arange(nz1 - 1)
                zc[faces < edge_row if top_edge else faces >= edge_row] = 0.0
                continue
            nc = e.closure
            top_edge = (k == e.lower)          # the edge is this tile's top side
            edge_row = ext_top[k] if top_edge else nz1 - 1 - ext_bot[k]
            for j in range(nz1):
                d = (j - edge_row) if top_edge else (edge_row - j)     # rows from the edge, >0 inside
                if k == e.fine:
                    if d < 0:
                        band[j] = True
                        wn[j] = 0.0
                        tx[j] *= tab(nc.tauB, -d - 1, 0.0)
                    else:
                        tx[j] *= tab(nc.tauF, d, 1.0)
                        wn[j] *= tab(nc.WF, d, 1.0)
                else:
                    if d <= 0:
                        tx[j] = 0.0
                        wn[j] = 0.0
                        dead[j] = True
                    else:
                        tx[j] *= tab(nc.tauC, d - 1, 1.0)
                        wn[j] *= tab(nc.WC, d - 1, 1.0)
            for j in range(nz1 - 1):           # face j + ½ between rows j and j + 1
                df = (j + 0.5 - edge_row) if top_edge else (edge_row - j - 0.5)
                if k == e.fine:
                    if df < 0:
                        fz[j] *= tab(nc.thF, int(round(-df - 0.5)), 0.0)
                else:
                    fz[j] *= tab(nc.thC, int(round(df - 0.5)), 1.0) if df > 0 else 0.0
        factors.append(TileFactors(z_face=fz, x_face=tx, node=wn, band=band, dead=dead, z_count=zc))
    # fills and scatters
    left, right = (MIRROR_SIGN[s] for s in side_kinds)
    top_sign, bottom_sign = (MIRROR_SIGN[s] for s in top_bottom)
    fills, scatters, buffers, edge_maps, copy_maps = [], [], [], [], []
    n_tiles = len(new)
    for e in edges:
        if e.copy:
            a, b, G, M = e.upper, e.lower, e.ghost_rows, new[e.upper].halo
            ea, eb = new[a].nz - ext_bot[a], ext_top[b]          # the edge row in each
            for cm in (CopyMap(a, b, ea + M, eb + M, G), CopyMap(b, a, eb - G + M, ea - G + M, G)):
                copy_maps.append(cm)
                cols = range(M, M + new[cm.target].nx + 1)
                fills.append(_csr(cm.target, cm.source, {(cm.dst_row + i, col): {(cm.src_row + i, col): 1.0}
                                                         for i in range(G) for col in cols}))
            continue
        f, c = new[e.fine], new[e.coarse]
        nc, r = e.closure, e.ratio
        Mf, Mc = f.halo, c.halo
        top_edge = (e.fine == e.lower)
        ef = ext_top[e.fine] if top_edge else f.nz - ext_bot[e.fine]           # fine edge row
        ec = c.nz - ext_bot[e.coarse] if top_edge else ext_top[e.coarse]        # coarse edge row (J = 0)
        nxc = c.nx

        # the coarse tile's far side: the scene's top or bottom (its mirror), or another edge
        far_sign = (top_sign if e.coarse == 0 else 0.0) if top_edge else \
            (bottom_sign if e.coarse == len(new) - 1 else 0.0)

        def coarse_row(jr):
            """Coarse row jr (unpadded) mirrored into the tile at its far side: (row, sign)."""
            if 0 <= jr <= c.nz:
                return jr, 1.0
            if (jr == 0 or jr == c.nz) and far_sign < 0:
                return jr, 0.0                                   # a p = 0 side's own row
            if far_sign == 0.0:
                raise ValueError(f"tile '{c.name}' is too thin for the interface of tile '{f.name}': the band's "
                                 f"interpolation reaches {abs(jr - ec)} of its rows")
            return (-jr, far_sign) if jr < 0 else (2 * c.nz - jr, far_sign)

        def coarse_col(I):
            """Coarse column I mirrored into [0, nx_c]: (column, sign)."""
            if I < 0:
                return -I, left
            if I > nxc:
                return 2 * nxc - I, right
            return I, 1.0

        def held(col, n):
            """A column on a p = 0 side (its value is 0: it never enters a map)."""
            return (col == 0 and left < 0) or (col == n and right < 0)

        def along(i):
            """The coarse nodes (unpadded column: weight) of a row's value at fine column i: the
            degree-``qt`` Lagrange along the edge (a copy for r = 1), mirrored at the sides."""
            if r == 1:
                I, s = coarse_col(i)
                return {} if held(I, nxc) else {I: s}
            x = i / r
            pts = lattice_stencil(x, qt)
            out = {}
            for p, wp in zip(pts, lagrange(x, pts)):
                I, s = coarse_col(p)
                if abs(wp) > 1e-15 and not held(I, nxc):
                    out[I] = out.get(I, 0.0) + wp * s
            return out

        # the separable maps through two buffers per edge (the fill: R[J, i] = s_J Σ_I P_iI C[row_J, I]
        # along the edge and R[J ≤ 0, i] = the fine rows it reads, then band[b, i] = Σ_J ν_bJ R[J, i]; the
        # scatter: the transposes in reverse order): 6 + 6 taps per band node instead of 36
        jmax, below = nc.jmax, nc.below
        fine_rows = [(ef + m * r if top_edge else ef - m * r) + Mf for m in range(below + 1)]
        rbuf, sbuf = n_tiles + len(buffers), n_tiles + len(buffers) + 1
        buffers.append((jmax + 1 + below, f.nx + 1))
        buffers.append((jmax + 1 + below, f.nx + 1))
        mass = (f.dx / c.dx) ** 2
        crow, csign = [], []
        for J in range(1, jmax + 1):
            jr, sr = coarse_row(ec + (-J if top_edge else J))
            crow.append(jr + Mc)
            csign.append(sr)
        P = [along(i) for i in range(f.nx + 1)]
        mask = np.array([0.0 if held(i, f.nx) else 1.0 for i in range(f.nx + 1)])
        nu = nc.normal
        brow = np.array([(ef - b if top_edge else ef + b) + Mf for b in range(1, len(nc.band) + 1)])
        wf, wc = trapezoid_weights(f.nx + 1, left, right), trapezoid_weights(nxc + 1, left, right)
        edge_maps.append(separable_map(e.fine, e.coarse, rbuf, sbuf, crow, csign, fine_rows, P, mask, nu, brow,
                                       mass, wf, wc, Mc))

        # the same maps as general gathers (the CUDA form: one thread per target)
        a_c, a_f, bmap, bt, at_c, at_f = {}, {}, {}, {}, {}, {}
        for J in range(0, jmax + 1 + below):        # buffer rows: J = 0..jmax, then the fine rows J = −1, −2, ...
            for i in range(0, f.nx + 1):
                tgt = (J, i)
                if J == 0 or J > jmax:
                    fr = fine_rows[0 if J == 0 else J - jmax]
                    a_f[tgt] = {} if mask[i] == 0 else {(fr, i + Mf): 1.0}
                    if mask[i]:
                        at_f.setdefault((fr, i + Mf), {})[tgt] = 1.0
                    continue
                a_c[tgt] = {}
                if csign[J - 1] == 0.0:
                    continue
                for I, w in P[i].items():
                    src = (crow[J - 1], I + Mc)
                    v = csign[J - 1] * w
                    a_c[tgt][src] = a_c[tgt].get(src, 0.0) + v
                    at_c.setdefault(src, {})[tgt] = at_c.get(src, {}).get(tgt, 0.0) + v * mass * wf[i] / wc[I]
        for b in range(len(nc.band)):
            for i in range(0, f.nx + 1):
                tgt = (int(brow[b]), i + Mf)
                bmap[tgt] = {}                      # every band node is written (0 on p = 0 sides)
                for J in np.nonzero(nu[b])[0]:
                    bmap[tgt][(int(J), i)] = nu[b, J]
                    bt.setdefault((int(J), i), {})[tgt] = nu[b, J]
        fills.append(_csr(rbuf, e.coarse, a_c, mode="set", level="cur"))
        fills.append(_csr(rbuf, e.fine, a_f, mode="set", level="cur"))
        fills.append(_csr(e.fine, rbuf, bmap, mode="set2", level="cur"))
        scatters.append(_csr(sbuf, e.fine, bt, mode="set", level="prev"))
        scatters.append(_csr(e.coarse, sbuf, at_c, mode="add", level="prev"))
        scatters.append(_csr(e.fine, sbuf, at_f, mode="add", level="prev"))
    own = []
    for k, t in enumerate(new):
        fa = factors[k]
        keep = ~(fa.band | fa.dead)
        idx = np.nonzero(keep)[0]
        own.append(slice(int(idx[0]), int(idx[-1]) + 1))
    updated = []                               # a copy's ghost rows are filled, never updated
    for k, t in enumerate(new):
        lo = ext_top[k] if any(e.copy and e.lower == k for e in edges) else 0
        hi = t.nz - ext_bot[k] if any(e.copy and e.upper == k for e in edges) else t.nz + 1
        updated.append((lo, hi))
    return StackCoupling(tiles=tuple(new), edges=tuple(edges), factors=tuple(factors), fills=fills,
                         scatters=scatters, own_rows=tuple(own), update_rows=tuple(updated), buffers=tuple(buffers),
                         edge_maps=tuple(edge_maps), copy_maps=tuple(copy_maps))
