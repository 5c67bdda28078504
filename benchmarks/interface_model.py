"""Energy-conserving, high-order refinement interface between tiles: a numpy model.

``python benchmarks/interface_model.py --quick`` runs a subset in about two minutes; without
``--quick`` it prints every table quoted here (about 90 minutes on this 2-core VM with
``--jobs 2``). numpy and scipy only; nothing in ``warpsonar`` is imported or changed.

SETTING
=======
Pressure form ``p_tt = c² ∇²p`` (c = 1, ρ = 1 here; a per-node K = ρc² and per-face b = 1/ρ enter
exactly as in ``warpsonar/kernels/density/``), leapfrog with one global Δt. Each tile is a grid
of square cells of spacing h and order 2M ∈ {2, 4, 6, 8} in the flux form ``p_tt = K D⁻(B D⁺ p)``
with the staggered coefficients β_m (``warpsonar.grid.stencils.staggered_coefficients``):
``D⁺u(z_f) = Σ_m β_m (u(z_f + (m−½)h) − u(z_f − (m−½)h)) / h``. Nodes lie on tile edges, so on an
edge between a coarse tile (H, order Oc = 2M_C) and a fine tile (h = H/r, r = 1..4, order
Of = 2M_F) every fine node is on the edge line and every r-th one is a coarse node.

WHY IT IS STABLE
================
All tiles together form one system ``W ü = −A u`` for the vector u of unknowns (the nodes each
tile owns, below). The stiffness is a weighted sum of squares of face differences,

    uᵀA u = Σ_tiles Σ_faces w_f (D⁺_f ũ_t)²,    ũ_t = E_t u,    w_f ≥ 0,

where ũ_t is tile t's extended array (own nodes, odd-mirror ghosts at p = 0 walls, and the band
defined below) and E_t a fixed sparse linear map. So A = Σ Gᵀ diag(w) G (G = D⁺E) is symmetric
positive semi-definite for any E and any w ≥ 0, W is diagonal and positive, L = −W⁻¹A is
self-adjoint and ≤ 0 in the W inner product, and leapfrog u^{n+1} = 2uⁿ − u^{n−1} + Δt² L uⁿ
conserves exactly (an algebraic identity)

    E^{n+½} = ½ ‖u^{n+1} − uⁿ‖²_W / Δt² + ½ (u^{n+1})ᵀ A uⁿ,

a norm of the solution whenever Δt² λ_max(W⁻¹A) < 4: nothing can grow. The force on a node is
−W⁻¹ ∂(½uᵀAu)/∂u: its own tile's flux divergence plus Gᵀ of every face that reads it through E
(the transpose scatter of the band residuals). Stability costs nothing and does not depend on
the tables below; they only decide accuracy. The coupled CFL limit was never below the finest
tile's own (ratio 1.001 to 1.006 for straight edges, r = 2..4, orders 2..8).

WHAT FAILED FIRST, AND WHAT FIXED IT (``--skip`` everything but ``study1d``)
==========================================================================
1-D, coarse order 4, r = 3, reflection at 10 / 15 / 20 PPW (gated vs a uniform fine line):
* the textbook construction — faces split sharply at the edge (coarse faces on the coarse side,
  fine faces on the fine side), each stencil reading halo values interpolated from the
  neighbour (coarse halo = injection of fine nodes, fine halo = 5-point Lagrange on −2H, −H, 0,
  h, 2h), transpose scatter, natural weights W (H, h, (H+h)/2 on the edge): −37.5 / −44.9 /
  −49.9 dB, 12.4 dB from 10 to 20 PPW. It meets the 1-D version of the target only just, with
  second-order convergence. Its node residual for a constant flux is not zero (μ = Gᵀw ≠ 0 on
  the nodes near the edge: an O(1/h) force error whose moments happen to cancel with the
  natural W; with W = −m₁ instead it is first order: −35.8 / −40.6 / −44.8 dB, 9.0 dB). In
  2-D a sharp split has a second defect, by analysis (not built): the coarse normal faces read
  the edge row only at coarse nodes, so μ oscillates along the edge with period H.
* making μ = 0 exactly by correcting one halo value ("conservative halo"): −35.8 / −44.1 /
  −49.4 dB (W = −m₁), 13.6 dB — second order and no better than the textbook one: any sharp switch
  between an H-spaced and an h-spaced face set leaves, by the midpoint rule's end error, an
  integrated flux mismatch (H² − h²)u''/24 whatever the stencil order, a reflection ∝ (kH)².
* end-corrected (Gregory) face weights at the sharp split: −28.9 / −42.2 / −51.9 dB (3
  corrections); with 4 corrections W turns negative.
* this method — blend instead of switch, make μ = 0 exact by solving for the blend weights:
  −39.6 / −62.6 / −73.9 dB, 34.4 dB from 10 to 20 PPW (fine order 2: −38.5 / −57.9 / −68.0).

THE METHOD (one straight edge; 1-D tables computed once per (r, Oc, Of) by ``closure``)
=====================================================================================
Coordinates: edge at z = 0, coarse tile above (z < 0), fine tile below. Coarse rows J = 1, 2, …
at z = −JH; fine rows j = 0, 1, … at z = jh; band rows b = 1, 2, … at z = −bh (inside the coarse
tile). Parameters: blend width nb = 4 coarse cells (``--nb``), gap n0 = M_C, normal
interpolation degree q = 5, tangential degree q_t = 5.
1. Ownership. The edge row belongs to the finer tile: all its fine nodes are unknowns. The
   coarse tile's unknowns are rows J ≥ 1; its row J = 0 is never read with a non-zero weight.
   (r = 1, different orders: the lower-order tile plays "fine".)
2. The band — the only halo, coarse → fine. The fine tile's extended array continues
   n_band = r(n0 + nb) + 2M_F + 1 rows into the coarse tile (23 rows for r = 3, Oc = Of = 4),
   filled by interpolation:
       ũ(x_i, −bh) = Σ_J ν_{b,J} R_J(x_i),   R_J = p_fine(x_i, |J| H) for J ≤ 0 (the fine edge
                                             row itself and the fine rows |J| r below it),
       R_J(x_i) = Σ_{k=−2..3} P_k(x_i) p_coarse(X_{I(i)+k}, −JH)  for J ≥ 1,
   P = 6-point Lagrange along the edge centred on the coarse cell of x_i (translation invariant:
   row sums 1, column sums r, zero first moments), ν_{b,·} = 6-point Lagrange across the edge on
   the lattice rows J = −below..J_max nearest to z = −bh (``--below``, default 2 as in the
   solver: centred wherever that reaches; 0 is the first design, one-sided: it never reads the
   fine side except its edge row, and the 1-D and 2-D tables below were measured with it; the
   centred band gains 9–16 dB at 10 coarse PPW in 1-D, e.g. ratio 3, orders 4/4: −39.6 →
   −48.7 dB, ratio 2, orders 8/4: −41.3 → −52.7 dB, and in the solver in 2-D from a coarse
   order-8 tile −47.6 → −58.3 dB); J_max ≤ n0 + nb + q (10 for Oc = 4). r = 1: the band is a
   copy of the neighbour's nodes. p = 0 walls: P reads odd-mirrored coarse columns.
   The coarse tile needs no halo from the fine tile at all.
3. Faces and weights (every weight is (tangential spacing) × (a 1-D normal factor)):
   * coarse normal faces at distance (l + ½)H: H·θᶜ_l H with θᶜ_l = 0 for l < n0 = M_C (no
     coarse stencil reaches the edge row), a C∞ ramp to 1 over nb cells, corrected (step 4);
   * fine normal faces: own faces h², band faces at distance (k + ½)h above the edge h·θᶠ_k h,
     θᶠ ≈ 1 − θᶜ (1 near the edge, 0 at the band's far end), corrected;
   * tangential faces (along the edge) on a row: (tangential spacing) × (row thickness τ):
     coarse rows H·τᶜ_J H, band rows h·τᴮ_b h, fine rows h·τᶠ_j h;
   * node weights: coarse H·Wᶜ_J H, fine h·Wᶠ_j h (1 far from the edge; Wᶜ between 0.68 and
     1.35, Wᶠ_0 = 1.52 for r = 3).
4. The 1-D design (``Line`` and ``closure``): (a) ramp weights; (b) the smallest change of the
   blend weights (coarse and band faces, kept in [0, 1.25]) that makes the discrete
   conservation exact, μ_i = Σ_f w_f ∂D⁺_f/∂u_i = 0 for every unknown near the edge (bounded
   least squares; |μ| ≤ 5e-16 for r ≥ 2; r = 1 with different orders keeps |μ| ≤ 6e-9); (c)
   W_i := −Σ_f w_f (∂D⁺_f/∂u_i)(z_f − z_i), so that a linear flux gives exactly the right force;
   (d) band thickness τᴮ_b := −Σ_f w_f (∂D⁺_f/∂ũ_b)(z_f − z_b) and row thickness
   τ_n := W_n − Σ_b ν_{b,n} τᴮ_b, then adjusted by a bounded least squares so all are ≥ 0 with
   the identity kept exact — this makes the tangential and the normal mass equal (2-D:
   m₁ˣ = m₁ᶻ = −W). With the translation-invariant P the 2-D operator is then exactly
   conservative and mass-consistent along a straight edge (measured max |μ| 7e-16,
   max |m₁ + W|/W 5e-15). The band's fine operator acting on interpolated values is a Galerkin
   projection of the fine operator (consistent to O(H^{q+1}) thanks to P's vanishing moments),
   blended smoothly into the coarse one: no sharp switch, hence no (kH)² mismatch term.
5. Tiles with two edges (coarse for one, fine for the other) multiply the factors; each must be
   thick enough that the two edges' tables do not overlap. An L-corner of a coarse tile
   (``Corner2D``): band values are the Boolean sum (Coons patch) of the two edges'
   interpolations,
       ũ = Σ_IΣ_J ν_I(d_x)ν_J(d_z) L_IJ + ν_0(d_x)[p(x_c, z) − Σ_J ν_J(d_z) L_0J]
                                     + ν_0(d_z)[p(x, z_c) − Σ_I ν_I(d_x) L_I0]
   (L = coarse lattice values, fine edge nodes on the edge lines; it reduces to the
   straight-edge formula away from the corner); coarse weights = product of the two edges'
   coarse factors, band weights = union a + b − ab of their fine factors, W = −m₁ᶻ, except one
   or two nodes next to the corner point with −m₁ < 0.6 (own spacing)² (down to 0.32 h²), which
   get W = (own spacing)² (otherwise the CFL limit drops 22 % for coarse 2 / fine 6, r = 4, and
   13 % for coarse 4 / fine 2, r = 2; with it ≥ 0.96 of the finest tile's limit). The energy is
   exact; μ is not zero at the corner (|μ| / (W/h) ≈ 4e-3 on a few nodes, and m₁ˣ ≠ m₁ᶻ there):
   a local defect that a 2-D local solve for the corner weights would remove (not done). The
   other corner, a fine patch in a coarse L (``Patch2D``: the fine tile's corner, as around a
   seabed feature), is the dual: with the centred band (``--below`` 2) every band value is the
   lattice's tensor Lagrange — across each edge the centred stencil, along it the 6-point one,
   and in the block diagonal to the corner the product of the two across-edge stencils —
   and the fine weights are the product of the two edges' fine factors, the coarse ones their
   union a + b − ab (so coarse + fine ≈ 1 as on a straight edge); W = −m₁ᶻ with the same floor
   (not needed in the cases measured). Same energy argument, same kind of corner defect
   (|μ| / (W/h) 4e-3–9e-3). T-junctions of tiles with equal spacing and order are trivial
   (copy); with different fine orders under one coarse tile the two closures differ and the
   same kind of local solve would be needed (not built).

WHAT EACH TILE EXCHANGES PER STEP (the kernel form; ``kernel_apply`` reproduces A u this way
from the tables alone, to 5e-16)
=============================================================================================
State: each tile holds p = pⁿ, q = pⁿ⁻¹ on its own nodes. Per step, in this order:
  1. gather, coarse → fine (one kernel per edge, after the previous update): for each fine tile
     with a coarser neighbour, R_J = P · p_coarse(row J) for J = 1..J_max (6 taps per fine
     column), R_0 = its own edge row, then band row b = Σ_J ν_{b,J} R_J (≤ 6 taps). Same-spacing
     neighbours: copy. Walls: mirror ghosts as today.
  2. flux pass (every tile, over its own faces and its band faces): F = B D⁺ũ with the per-face
     coefficient B = b × (θ or τ factor): the density kernel's Bx, Bz arrays with the factors
     folded in near edges; faces with zero weight are skipped (coarse normal faces within M_C
     cells of a finer edge, band faces beyond the blend).
  3. divergence pass: δ = D⁻F on own nodes and on band nodes (the band residual ρ).
  4. scatter, fine → coarse (after every divergence pass, before any update): ρ_J = Σ_b ν_{b,J} ρ_b;
     J = 0 is added to the fine tile's own edge row, J ≥ 1 to the coarse tile's δ on row J via
     Pᵀ (the same taps read backwards: atomic adds, or a gather over coarse nodes). Mirror
     ghosts fold back as today.
  5. update (every tile): q ← 2p − q + Δt² K δ / w_n, the node-weight factor w_n (Wᶜ, Wᶠ) folded
     into Kt near edges; swap.
Across an edge per step: J_max coarse rows in (10 × nx_coarse values for Oc = 4), the folded
band residual out (J_max + 1 rows). The coarse tile reads fine values only through step 4, the
fine tile coarse values only in step 1.

COST (per edge)
===============
Extra fine-grid work: the n_band band rows (r = 3, Oc = Of = 4: 23 rows with nb = 4, 17 with
nb = 2), each a normal fine-tile row for the flux and divergence passes, plus gather and scatter
at about 6 (J_max + n_band) multiply-adds per fine column each (≈ 200 for r = 3, Oc = 4). For a
fine seabed band of D rows that is +n_band/D cell updates in the fine tile (+46 % for D = 50 at
nb = 4, +34 % at nb = 2); the coarse tile does its usual work. nb = 2 costs a few dB (2-D, 15
PPW, Of = 4, c→f: 0° −62.4 dB instead of −65.7, 30° −65.1 instead of −72.0; 10 / 20 PPW at 0°:
−44.9 / −70.3; Of = 2: −61.9; 60° f→c −77.6; corner −53.8 to −56.6) and stays 20 dB inside
the target; coarse order 8 needs nb ≥ 3 for exact conservation (nb = 2 leaves |μ| ≈ 4e-6).

MEASURED (this script, float64, c dt = 0.5 h_fine in the wave tests)
====================================================================
Energy, closed p = 0 boxes, random initial data, 1e5 steps at 0.9 of the coupled CFL limit:
| layout                                                      | unknowns | max abs(E/E0 − 1) | log max abs(p) slope per 1e5 steps |
| stack h = 1, 1/2, 1/6, 1/24, 1/24, orders 8, 4, 2, 6, 4      | 10853    | 3.6e-15 | −0.011 ± 0.012 |
|   (ratios 2, 3, 4 and a same-spacing order change 6 → 4)    |          |         |                |
| L-corner, coarse order 4 / fine order 2, r = 2               | 1113     | 4.2e-15 | −0.005 ± 0.010 |
| L-corner, coarse order 8 / fine order 4, r = 3               | 2377     | 1.6e-15 | +0.008 ± 0.009 |
| L-corner, coarse order 2 / fine order 6, r = 4               | 4153     | 3.1e-15 | +0.002 ± 0.009 |

2-D plane waves (tone burst, 8 cycles, logistic envelope, row source with tangential
wavenumber 2π sin α, periodic in x), coarse order 4, r = 3, nb = 4; reflection gated against the
uniform fine run, dB (in brackets where different: gated against a uniform run on the source
side's grid, which removes the incident's own coarse/fine dispersion difference):
| PPW | Of | 0° c→f | 0° f→c | 30° c→f | 30° f→c | 60° c→f        | 60° f→c |
| 10  | 4  | −42.5  | −42.7  | −44.6   | −45.6   | −40.6 (−63.7)  | −64.1   |
| 15  | 4  | −65.7  | −65.5  | −72.0   | −70.5   | −56.9 (−80.0)  | −80.5   |
| 20  | 4  | −74.5  | −74.5  | −79.0   | −77.8   | −70.0 (−93.2)  | −93.6   |
| 15  | 2  | −59.9  | −60.4  | −60.6   | −60.7   | −38.7 (−73.4)  | −74.0   |
Gain from 10 to 20 PPW (Of = 4): 32.0 / 31.8 / 34.4 / 32.2 / 29.4 / 29.5 dB (about fourth
order). Other ratios (15 PPW, 0°, c→f, Of = 4): r = 2 −69.2, r = 4 −64.6; coarse order 8:
−62.0 (0°), −63.6 (30°).
At 60° coarse → fine the "vs uniform fine" number is not the interface: the row source also
excites frequencies just above the cutoff c k_x (f0 sin 60° = 0.87 f0, inside an 8-cycle
burst's main lobe) whose group velocity along z is near zero; they ring at the receiver long
after the burst, and the coarse and fine grids propagate them differently, so the gate sees the
incident's own grid difference (uniform coarse against uniform fine, no interface at all, gives
the same level: −38.8 dB for Of = 2, −57.1 dB for Of = 4). Against the source-side grid the
60° reflection is −73 to −80 dB at 15 PPW.
Fine → coarse has the fine grid on the source side, so both measures coincide.
Transmitted wave 20 wavelengths on (along the ray), max error / peak against the uniform fine
run, 15 PPW: c→f Of = 4: 0.67 % (0°), 0.50 % (30°), 0.88 % (60°); f→c Of = 4: 1.42 % (0°),
0.81 % (30°), 0.51 % (60°); coarse order 8: 0.04 % (c→f), 0.03 % (f→c, 0°; reflection −61.9
dB; 60° c→f −77.1 dB, 0.02 %). The 1.42 % misses the 1 % target and is the
coarse tile's own dispersion (order 4, 15 PPW, 20 wavelengths of coarse path): a uniform coarse
run over the 29-wavelength path is 2.06 % off, ×20/29 = 1.42 %; after the best time shift
0.97 %. With Of = 2 the transmitted error (2.8–7.7 %) is the uniform order-2 fine reference's
own dispersion (it differs from the uniform coarse order-4 run by 7.8–12.3 %), not the edge.
L-corner (point source, Gaussian-modulated sinusoid σ = 1 period, source in the coarse tile 4
wavelengths from the corner, 3 receivers, gated vs uniform fine): −47.3 to −50.0 dB at 10 PPW,
−54.3 to −56.6 dB at 15 PPW (Of = 4; Of = 2: −54.8 to −56.6).
Fine-patch corner (``Patch2D``, the centred band; the same pulse 5 wavelengths above the patch's
top edge and 2 left of its corner, receivers above the edge, past the corner and beside it, in
a 24-wavelength box, gated vs uniform fine), 10 coarse PPW: −61.2 / −68.3 / −63.2 dB (r = 3,
orders 4/4), −68.9 / −82.8 / −72.3 dB (r = 2, orders 8/4). Energy over 10⁴ steps (``--quick``)
at 0.9 of the coupled limit: |E/E0 − 1| ≤ 3.3e-15, no growth (slopes within 1.3 σ of 0; r = 2,
4/2; r = 3, 8/4; r = 2, 8/4); the coupled limit 0.96–1.00 of the uniform fine grid's.
Not covered: an absorbing layer crossing an edge (no PML in this model), T-junctions with
different fine orders, local time stepping, float32.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl


# ====================================================================== coefficients, 1-D design
# The staggered coefficients and the 1-D design of one edge's tables (the ramp, the bounded
# least-squares conservation, the moments) are the library's own, warpsonar/coupling/interface.py (ported
# from this script): one copy of the design, so the model measures what the solver runs.

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))

from warpsonar.coupling.interface import (BELOW, Line, NormalClosure, bounded_minnorm, closure,  # noqa: E402,F401
                                          lagrange, lattice_stencil, smooth_step)
from warpsonar.grid.stencils import staggered_coefficients as staggered_beta  # noqa: E402


# ====================================================================== 2-D: stacks of tiles

@dataclass
class Tile:
    """A full-width tile of a vertical stack: spacing h, order, depth range [z0, z1]."""
    h: float
    order: int
    z0: float
    z1: float


class Stack2D:
    """Tiles listed from the top (small z) down, all spanning x ∈ [0, Lx] (periodic, or p = 0
    walls), p = 0 on the top and bottom sides; every pair of neighbours is coupled by the
    closure above. Builds the sparse A (symmetric PSD), W, and the maps, and checks nothing."""

    def __init__(self, Lx, tiles, periodic=True, nb=4, q=5, qt=5, below=BELOW):
        s = self
        s.Lx, s.tiles, s.periodic, s.nb, s.q, s.qt = Lx, tiles, periodic, nb, q, qt
        for t in tiles:
            t.nx = int(round(Lx / t.h)); t.nz = int(round((t.z1 - t.z0) / t.h)); t.M = t.order // 2
            if abs(t.nx * t.h - Lx) > 1e-9 * Lx or abs(t.nz * t.h - (t.z1 - t.z0)) > 1e-9 * Lx:
                raise ValueError('tile is not a whole number of cells')
        s.edges = []
        for k in range(len(tiles) - 1):
            a, b = tiles[k], tiles[k + 1]
            ra = a.h / b.h
            if ra >= 1 - 1e-12:
                r = int(round(ra)); coarse, fine = k, k + 1
                if r == 1 and b.order > a.order:
                    coarse, fine = k + 1, k
            else:
                r = int(round(1 / ra)); coarse, fine = k + 1, k
            s.edges.append(dict(k=k, r=r, coarse=coarse, fine=fine,
                                nc=closure(r, tiles[coarse].order, tiles[fine].order, nb, q, below)))
        for i, t in enumerate(tiles):
            t.top = next((e for e in s.edges if e['k'] == i - 1), None)
            t.bot = next((e for e in s.edges if e['k'] == i), None)
        s._number(); s._extend(); s._faces()
        A = sp.csr_matrix((s.n, s.n))
        for G, w, *_ in s.G:
            A = A + G.T @ sp.diags(w) @ G
        s.A = A.tocsr()

    # -- unknowns and node values
    def _number(self):
        s = self
        n = 0; s.ids = []; pos = []
        for ti, t in enumerate(s.tiles):
            ids = -np.ones((t.nz + 1, t.nx + 1), int)
            j0 = 1 if (t.top is None or t.top['fine'] != ti) else 0
            j1 = t.nz - 1 if (t.bot is None or t.bot['fine'] != ti) else t.nz
            i0, i1 = (0, t.nx - 1) if s.periodic else (1, t.nx - 1)
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    ids[j, i] = n; n += 1; pos.append((i * t.h, t.z0 + j * t.h, ti))
            s.ids.append(ids)
        s.n = n; s.pos = np.array(pos)

    def ref(self, ti, i, j):
        """Node (i, j) of tile ti as {unknown: coefficient} (walls, mirrors, neighbour-owned rows)."""
        s = self; t = s.tiles[ti]; sign = 1.0
        if s.periodic:
            i %= t.nx
        else:
            if i < 0:
                i, sign = -i, -sign
            elif i > t.nx:
                i, sign = 2 * t.nx - i, -sign
            if i == 0 or i == t.nx:
                return {}
        if 0 <= j <= t.nz:
            u = s.ids[ti][j, i]
            if u >= 0:
                return {u: sign}
            if j == 0 and t.top is not None:
                nbt = s.tiles[t.top['k']]
                return {k: v * sign for k, v in s.ref(t.top['k'], s._col(t, nbt, i), nbt.nz).items()}
            if j == t.nz and t.bot is not None:
                nbt = s.tiles[t.bot['k'] + 1]
                return {k: v * sign for k, v in s.ref(t.bot['k'] + 1, s._col(t, nbt, i), 0).items()}
            return {}
        if j < 0 and t.top is None:
            return {k: -v * sign for k, v in s.ref(ti, i, -j).items()}
        if j > t.nz and t.bot is None:
            return {k: -v * sign for k, v in s.ref(ti, i, 2 * t.nz - j).items()}
        raise ValueError('node outside the tile')

    @staticmethod
    def _col(t, other, i):
        c = i * t.h / other.h
        ci = int(round(c))
        if abs(ci - c) > 1e-9:
            raise ValueError('edge nodes do not coincide')
        return ci

    # -- extended arrays (band rows)
    def _band_rows(self, ti, side):
        s = self; t = s.tiles[ti]
        e = t.top if side == 'top' else t.bot
        nc, r, ci = e['nc'], e['r'], e['coarse']
        c = s.tiles[ci]
        edge_jc = c.nz if side == 'top' else 0
        sgn = -1 if side == 'top' else 1
        own_edge = 0 if side == 'top' else t.nz
        cache = {}

        def lattice(J, i):
            if J <= 0:                      # the fine edge row, or a fine row |J| r from it
                return s.ref(ti, i, own_edge + sgn * J * r)
            jc = edge_jc + sgn * J
            if r == 1:
                return s.ref(ci, i, jc)
            x = i / r
            pts = lattice_stencil(x, s.qt)
            out = {}
            for p, wp in zip(pts, lagrange(x, pts)):
                if abs(wp) > 1e-15:
                    for k, v in s.ref(ci, p, jc).items():
                        out[k] = out.get(k, 0.0) + wp * v
            return out
        rows = {}
        for b, row in enumerate(nc.band, 1):
            jt = -b if side == 'top' else t.nz + b
            for i in range(-t.M, t.nx + t.M + 1):
                out = {}
                for J, wJ in row:
                    if abs(wJ) > 1e-15:
                        if (J, i) not in cache:
                            cache[(J, i)] = lattice(J, i)
                        for k, v in cache[(J, i)].items():
                            out[k] = out.get(k, 0.0) + wJ * v
                rows[(jt, i)] = out
        return rows

    def _extend(self):
        s = self; s.ext = []
        for ti, t in enumerate(s.tiles):
            jlo = -t.M if t.top is None else (-len(t.top['nc'].band) if t.top['fine'] == ti else 0)
            jhi = t.nz + (t.M if t.bot is None else (len(t.bot['nc'].band) if t.bot['fine'] == ti else 0))
            ilo, ihi = -t.M, t.nx + t.M
            band = {}
            if t.top is not None and t.top['fine'] == ti:
                band.update(s._band_rows(ti, 'top'))
            if t.bot is not None and t.bot['fine'] == ti:
                band.update(s._band_rows(ti, 'bot'))
            rows, cols, vals = [], [], []
            ncol = ihi - ilo + 1
            for j in range(jlo, jhi + 1):
                for i in range(ilo, ihi + 1):
                    e = (j - jlo) * ncol + (i - ilo)
                    if (j, i) in band:
                        d = band[(j, i)]
                    elif 0 <= j <= t.nz or (j < 0 and t.top is None) or (j > t.nz and t.bot is None):
                        d = s.ref(ti, i, j)
                    else:
                        d = {}
                    for k, v in d.items():
                        if v != 0.0:
                            rows.append(e); cols.append(k); vals.append(v)
            s.ext.append(dict(E=sp.csr_matrix((vals, (rows, cols)), shape=((jhi - jlo + 1) * ncol, s.n)),
                              jlo=jlo, jhi=jhi, ilo=ilo, ncol=ncol, band_rows=sorted({j for j, _ in band})))

    # -- weights
    def _normal_factors(self, ti):
        """Per extended row j of tile ti: factor of the normal face j+½, tangential thickness of
        row j, node-weight factor of row j (all relative to the tile's own h)."""
        s = self; t = s.tiles[ti]; X = s.ext[ti]
        jr = np.arange(X['jlo'], X['jhi'] + 1)
        fz, tx, wn = np.ones(len(jr)), np.ones(len(jr)), np.ones(len(jr))
        tab = lambda a, k, beyond: a[k] if 0 <= k < len(a) else beyond
        for side, e in (('top', t.top), ('bot', t.bot)):
            if e is None:
                continue
            nc = e['nc']
            for a, j in enumerate(jr):
                dface = (j + 0.5) if side == 'top' else t.nz - (j + 0.5)
                drow = j if side == 'top' else t.nz - j
                if e['fine'] == ti:
                    if dface < 0:
                        fz[a] *= tab(nc.thF, int(round(-dface - 0.5)), 0.0)
                    if drow < 0:
                        tx[a] *= tab(nc.tauB, -drow - 1, 0.0); wn[a] = 0.0
                    else:
                        tx[a] *= tab(nc.tauF, drow, 1.0); wn[a] *= tab(nc.WF, drow, 1.0)
                else:
                    if dface > 0:
                        fz[a] *= tab(nc.thC, int(round(dface - 0.5)), 1.0)
                    if drow <= 0:
                        tx[a] = 0.0
                    else:
                        tx[a] *= tab(nc.tauC, drow - 1, 1.0); wn[a] *= tab(nc.WC, drow - 1, 1.0)
        if t.top is None:
            tx[jr < 0] = 0.0
        if t.bot is None:
            tx[jr > t.nz] = 0.0
        return jr, fz, tx, wn

    def _faces(self):
        s = self; s.G = []; s.W = np.zeros(s.n); s.factors = []
        for ti, t in enumerate(s.tiles):
            X = s.ext[ti]; E = X['E']; ncol, jlo, ilo = X['ncol'], X['jlo'], X['ilo']
            beta = staggered_beta(t.order); M = t.M; h = t.h
            jr, fz, tx, wn = s._normal_factors(ti)
            s.factors.append((jr, fz, tx, wn))
            icols = np.arange(0, t.nx) if s.periodic else np.arange(0, t.nx + 1)
            # normal (z) faces
            rows, cols, vals, w, xf, zf = [], [], [], [], [], []
            nf = 0
            for a, j in enumerate(jr[:-1]):
                if fz[a] == 0.0 or j - M + 1 < jlo or j + M > X['jhi']:
                    continue
                if (t.top is None and j < 0) or (t.bot is None and j >= t.nz):
                    continue
                for i in icols:
                    for m, bm in enumerate(beta, 1):
                        for jj, sg in ((j + m, 1.0), (j - m + 1, -1.0)):
                            rows.append(nf); cols.append((jj - jlo) * ncol + (i - ilo)); vals.append(sg * bm / h)
                    w.append(h * h * fz[a]); xf.append(i * h); zf.append(t.z0 + (j + 0.5) * h); nf += 1
            D = sp.csr_matrix((vals, (rows, cols)), shape=(nf, E.shape[0]))
            s.G.append(((D @ E).tocsr(), np.array(w), np.array(xf), np.array(zf), 'z'))
            # tangential (x) faces
            rows, cols, vals, w, xf, zf = [], [], [], [], [], []
            nf = 0
            for a, j in enumerate(jr):
                if tx[a] == 0.0:
                    continue
                for i in range(0, t.nx):
                    for m, bm in enumerate(beta, 1):
                        for ii, sg in ((i + m, 1.0), (i - m + 1, -1.0)):
                            rows.append(nf); cols.append((j - jlo) * ncol + (ii - ilo)); vals.append(sg * bm / h)
                    w.append(h * h * tx[a]); xf.append((i + 0.5) * h); zf.append(t.z0 + j * h); nf += 1
            D = sp.csr_matrix((vals, (rows, cols)), shape=(nf, E.shape[0]))
            s.G.append(((D @ E).tocsr(), np.array(w), np.array(xf), np.array(zf), 'x'))
            for a, j in enumerate(jr):
                if 0 <= j <= t.nz:
                    u = s.ids[ti][j]
                    s.W[u[u >= 0]] = h * h * wn[a]

    # -- diagnostics
    def moments(self, k, direction):
        s = self; out = np.zeros(s.n)
        for G, w, xf, zf, d in s.G:
            if d != direction:
                continue
            Gc = G.tocoo()
            if d == 'z':
                dist = zf[Gc.row] - s.pos[Gc.col, 1]
            else:
                dist = xf[Gc.row] - s.pos[Gc.col, 0]
                if s.periodic:
                    dist = (dist + s.Lx / 2) % s.Lx - s.Lx / 2
            out += np.bincount(Gc.col, Gc.data * w[Gc.row] * dist ** k, minlength=s.n)
        return out

    def operator(self):
        return -(sp.diags(1.0 / self.W) @ self.A).tocsr()


# ====================================================================== 2-D: an L-corner

class Corner2D:
    """Coarse tile C = [0, xc] × [0, zc] (top-left), the fine L-shaped region F = the rest of
    [0, Lx] × [0, Lz]; p = 0 on the four walls. Band values inside C: Boolean sum of the two edge
    interpolations; weights: coarse = product, band = union, fine own = product; W = −m₁ᶻ."""

    def __init__(self, H, r, Oc, Of, Lx, Lz, xc, zc, nb=4, q=5, mass_floor=True):
        s = self
        s.xc, s.zc, s.mass_floor = xc, zc, mass_floor
        s.H, s.r, s.Oc, s.Of = H, r, Oc, Of
        h = H / r; s.h = h
        s.nc = closure(r, Oc, Of, nb, q, below=0)     # this corner's band is one-sided (_nu)
        s.Nx, s.Nz = int(round(Lx / h)), int(round(Lz / h))
        s.Ic, s.Jc = int(round(xc / H)), int(round(zc / H))
        s.ic, s.jc = s.Ic * r, s.Jc * r
        ids_f = -np.ones((s.Nz + 1, s.Nx + 1), int); ids_c = -np.ones((s.Jc + 1, s.Ic + 1), int)
        pos = []; n = 0
        for J in range(1, s.Jc):
            for I in range(1, s.Ic):
                ids_c[J, I] = n; n += 1; pos.append((I * H, J * H, 0))
        for j in range(1, s.Nz):
            for i in range(1, s.Nx):
                if not (i < s.ic and j < s.jc):
                    ids_f[j, i] = n; n += 1; pos.append((i * h, j * h, 1))
        s.ids_f, s.ids_c, s.n, s.pos = ids_f, ids_c, n, np.array(pos)
        s.nbf = len(s.nc.band); s._cache = {}
        s._build()

    def L(self, I, J):
        s = self; sg = 1.0
        if I < 0: I, sg = -I, -sg
        if J < 0: J, sg = -J, -sg
        if I == 0 or J == 0:
            return {}
        if I < s.Ic and J < s.Jc:
            return {s.ids_c[J, I]: sg}
        return {k: sg * v for k, v in s.F(I * s.r, J * s.r).items()}

    def F(self, i, j):
        """Fine position (i, j) as {unknown: coefficient}: odd mirrors beyond the p = 0 walls,
        nothing on them, else :meth:`_fine_node` (cached)."""
        s = self
        if (i, j) in s._cache:
            return s._cache[(i, j)]
        sg = 1.0; ii, jj = i, j
        if ii < 0: ii, sg = -ii, -sg
        if jj < 0: jj, sg = -jj, -sg
        if ii > s.Nx: ii, sg = 2 * s.Nx - ii, -sg
        if jj > s.Nz: jj, sg = 2 * s.Nz - jj, -sg
        out = {} if ii in (0, s.Nx) or jj in (0, s.Nz) else s._fine_node(ii, jj)
        if sg != 1.0:
            out = {k: sg * v for k, v in out.items()}
        s._cache[(i, j)] = out
        return out

    def _fine_node(self, i, j):
        """An inner fine position: a band value inside the coarse tile, else the fine unknown."""
        s = self
        return s._band(i, j) if i < s.ic and j < s.jc else {s.ids_f[j, i]: 1.0}

    def _nu(self, d):
        pts = [-p for p in lattice_stencil(-d, self.nc.q, top=0)]
        return [(p, w) for p, w in zip(pts, lagrange(-d, [-p for p in pts])) if abs(w) > 1e-15]

    def _band(self, i, j):
        s = self
        nx_, nz_ = s._nu((s.ic - i) / s.r), s._nu((s.jc - j) / s.r)
        out = {}

        def add(d, c):
            for k, v in d.items():
                out[k] = out.get(k, 0.0) + c * v
        for I, wI in nx_:
            for J, wJ in nz_:
                add(s.L(s.Ic - I, s.Jc - J), wI * wJ)
        for I, wI in nx_:
            if I == 0:
                add(s.F(s.ic, j), wI)
                for J, wJ in nz_:
                    add(s.L(s.Ic, s.Jc - J), -wI * wJ)
        for J, wJ in nz_:
            if J == 0:
                add(s.F(i, s.jc), wJ)
                for I, wI in nx_:
                    add(s.L(s.Ic - I, s.Jc), -wI * wJ)
        return {k: v for k, v in out.items() if abs(v) > 1e-15}

    @staticmethod
    def _tab(t, k, beyond):
        return t[k] if 0 <= k < len(t) else beyond

    def _fine_factor(self, i2, j2, kind):
        """weight factor of a fine face at half-cell position (i2/2, j2/2) (kind 'z' or 'x')."""
        s = self; nc = s.nc; x2c, z2c = 2 * s.ic, 2 * s.jc
        n2, t2, nline, tline = (j2, i2, z2c, x2c) if kind == 'z' else (i2, j2, x2c, z2c)
        a = 1.0
        if t2 < tline:                       # the edge normal to this face is present here
            d2 = nline - n2
            a = s._tab(nc.thF, (d2 - 1) // 2, 0.0) if d2 > 0 else 1.0
        b = 1.0
        if n2 < nline:                       # the edge tangential to this face is present here
            dc = (tline - t2) // 2
            b = s._tab(nc.tauB, dc - 1, 0.0) if dc > 0 else s._tab(nc.tauF, -dc, 1.0)
        inside = i2 < x2c and j2 < z2c
        return (a + b - a * b) if inside else a * b

    def _coarse_factor(self, I2, J2, kind):
        s = self; nc = s.nc; X2, Z2 = 2 * s.Ic, 2 * s.Jc
        n2, t2, nline, tline = (J2, I2, Z2, X2) if kind == 'z' else (I2, J2, X2, Z2)
        a = s._tab(nc.thC, (nline - n2 - 1) // 2, 1.0)
        D = (tline - t2) // 2
        return a * (s._tab(nc.tauC, D - 1, 1.0) if D >= 1 else 0.0)

    def _build(self):
        s = self
        depth = s.nbf + 1
        near = lambda i, j: not (i < s.ic - depth and j < s.jc - depth)
        s._assemble([(I, J) for J in range(1, s.Jc) for I in range(0, s.Ic)],
                    [(I, J) for J in range(0, s.Jc) for I in range(1, s.Ic)],
                    [(i, j) for j in range(1, s.Nz) for i in range(0, s.Nx) if near(i, j)],
                    [(i, j) for j in range(0, s.Nz) for i in range(1, s.Nx) if near(i, j)],
                    (s.Ic * s.H, s.Jc * s.H))

    def _assemble(self, coarse_x, coarse_z, fine_x, fine_z, corner):
        """The sparse A = Σ Gᵀ diag(w) G over the faces listed ((I, J) of the coarse x- and z-faces
        to the right of / below node (I, J), likewise (i, j) for the fine ones; a face of zero
        weight is left out), W = −m₁ᶻ and the mass floor near the ``corner`` point (x, z)."""
        s = self
        G = {'x': ([], [], [], [], []), 'z': ([], [], [], [], [])}
        nf = {'x': 0, 'z': 0}

        def add_face(kind, w, xf, zf, stencil):
            rows, cols, vals, ws, ps = G[kind]; e = nf[kind]; acc = {}
            for c, d in stencil:
                for k, v in d.items():
                    acc[k] = acc.get(k, 0.0) + c * v
            for k, v in acc.items():
                if v != 0.0:
                    rows.append(e); cols.append(k); vals.append(v)
            ws.append(w); ps.append((xf, zf)); nf[kind] += 1
        bc, bf = staggered_beta(s.Oc), staggered_beta(s.Of)
        H, h = s.H, s.h
        for faces, kind, val, sp_, factor, beta in ((coarse_x, 'x', s.L, H, s._coarse_factor, bc),
                                                    (coarse_z, 'z', s.L, H, s._coarse_factor, bc),
                                                    (fine_x, 'x', s.F, h, s._fine_factor, bf),
                                                    (fine_z, 'z', s.F, h, s._fine_factor, bf)):
            for I, J in faces:
                if kind == 'x':
                    w = factor(2 * I + 1, 2 * J, 'x')
                    if w > 0:
                        add_face('x', sp_ * sp_ * w, (I + 0.5) * sp_, J * sp_,
                                 [(bm / sp_, val(I + m, J)) for m, bm in enumerate(beta, 1)] +
                                 [(-bm / sp_, val(I - m + 1, J)) for m, bm in enumerate(beta, 1)])
                else:
                    w = factor(2 * I, 2 * J + 1, 'z')
                    if w > 0:
                        add_face('z', sp_ * sp_ * w, I * sp_, (J + 0.5) * sp_,
                                 [(bm / sp_, val(I, J + m)) for m, bm in enumerate(beta, 1)] +
                                 [(-bm / sp_, val(I, J - m + 1)) for m, bm in enumerate(beta, 1)])
        s.G = []
        for kind in ('z', 'x'):
            rows, cols, vals, ws, ps = G[kind]; ps = np.array(ps)
            s.G.append((sp.csr_matrix((vals, (rows, cols)), shape=(nf[kind], s.n)), np.array(ws),
                        ps[:, 0], ps[:, 1], kind))
        A = sp.csr_matrix((s.n, s.n))
        for Gm, w, *_ in s.G:
            A = A + Gm.T @ sp.diags(w) @ Gm
        s.A = A.tocsr()
        s.W = -s.moments(1, 'z')
        # mass floor at the corner: one or two nodes next to the corner point get -m1 < 0.6 of
        # (own spacing)^2 (down to 0.32 h^2), which lowers the CFL limit (by 22 % for coarse order
        # 2 / fine order 6, r = 4; 13 % for coarse 4 / fine 2, r = 2). Those nodes get W = (own
        # spacing)^2 (a local mass error; mass_floor=0 switches it off).
        nat = np.where(s.pos[:, 2] == 0, H * H, h * h)
        d = np.hypot(s.pos[:, 0] - corner[0], s.pos[:, 1] - corner[1])
        low = (d < (s.Oc // 2 + 6) * H) & (s.W < 0.6 * nat) & bool(s.mass_floor)
        s.floored = int(low.sum())
        s.W = np.where(low, nat, s.W)

    def moments(self, k, direction):
        s = self; out = np.zeros(s.n)
        for Gm, w, xf, zf, d in s.G:
            if d != direction:
                continue
            Gc = Gm.tocoo()
            dist = (zf[Gc.row] - s.pos[Gc.col, 1]) if d == 'z' else (xf[Gc.row] - s.pos[Gc.col, 0])
            out += np.bincount(Gc.col, Gc.data * w[Gc.row] * dist ** k, minlength=s.n)
        return out

    def operator(self):
        return -(sp.diags(1.0 / self.W) @ self.A).tocsr()


class Patch2D(Corner2D):
    """The other corner: a fine rectangle F = [0, xf] × [zf, Lz] (the bottom-left: a fine patch,
    e.g. around a seabed feature) with the coarse region the L around it; p = 0 on the four
    walls. Band values: the straight edges' formula above and right of F (across the edge the
    centred lattice Lagrange, reading F's own rows at multiples of H; along it the 6-point
    Lagrange), and in the block diagonal to the corner the tensor product of the two
    across-edge stencils on the lattice (whose nodes there are all coarse ones or F's). Weights:
    fine = product of the two edges' fine factors (F is their intersection), coarse = union
    a + b − ab of their coarse factors, so that coarse + fine ≈ 1 as on a straight edge;
    W = −m₁ᶻ, floored near the corner as in Corner2D."""
    def __init__(self, H, r, Oc, Of, Lx, Lz, xf, zf, nb=4, q=5, qt=5, below=BELOW, mass_floor=True):
        s = self
        s.H, s.r, s.Oc, s.Of, s.q, s.qt, s.below, s.mass_floor = H, r, Oc, Of, q, qt, below, mass_floor
        h = H / r; s.h = h
        s.nc = closure(r, Oc, Of, nb, q, below)
        s.NX, s.NZ = int(round(Lx / H)), int(round(Lz / H))
        s.If, s.Jf = int(round(xf / H)), int(round(zf / H))
        s.Nx, s.Nz = s.NX * r, s.NZ * r
        s.i_f, s.j_f = s.If * r, s.Jf * r
        ids_c = -np.ones((s.NZ + 1, s.NX + 1), int); ids_f = -np.ones((s.Nz + 1, s.Nx + 1), int)
        pos = []; n = 0
        for J in range(1, s.NZ):
            for I in range(1, s.NX):
                if not s.in_F_coarse(I, J):
                    ids_c[J, I] = n; n += 1; pos.append((I * H, J * H, 0))
        for j in range(s.j_f, s.Nz):
            for i in range(1, s.i_f + 1):
                ids_f[j, i] = n; n += 1; pos.append((i * h, j * h, 1))
        s.ids_c, s.ids_f, s.n, s.pos = ids_c, ids_f, n, np.array(pos)
        s._cache = {}
        s._build()

    def in_F_coarse(self, I, J):
        return I <= self.If and J >= self.Jf

    def L(self, I, J):
        s = self; sg = 1.0
        if I < 0: I, sg = -I, -sg
        if J < 0: J, sg = -J, -sg
        if I > s.NX: I, sg = 2 * s.NX - I, -sg
        if J > s.NZ: J, sg = 2 * s.NZ - J, -sg
        if I in (0, s.NX) or J in (0, s.NZ):
            return {}
        if s.in_F_coarse(I, J):
            return {k: sg * v for k, v in s.F(I * s.r, J * s.r).items()}
        return {s.ids_c[J, I]: sg}

    def _nu(self, d):
        """across-edge Lagrange at d (coarse units into the coarse side) on lattice offsets >= -below"""
        pts = [-p for p in lattice_stencil(-d, self.q, top=self.below)]
        return [(p, w) for p, w in zip(pts, lagrange(d, pts)) if abs(w) > 1e-15]

    def _along(self, x):
        pts = lattice_stencil(x, self.qt)
        return [(p, w) for p, w in zip(pts, lagrange(x, pts)) if abs(w) > 1e-15]

    def _fine_node(self, i, j):
        """An inner fine position: the fine unknown inside F, else a band value."""
        s = self
        return {s.ids_f[j, i]: 1.0} if i <= s.i_f and j >= s.j_f else s._band(i, j)

    def _band(self, i, j):
        s = self; r = s.r
        dx = i / r - s.If          # > 0: right of F
        dz = s.Jf - j / r          # > 0: above F
        out = {}

        def add(d, c):
            for k, v in d.items():
                out[k] = out.get(k, 0.0) + c * v
        if dx <= 0:                # above F: across z, along x (fine rows for J <= 0)
            for J, wJ in s._nu(dz):
                if J <= 0:
                    add(s.F(i, (s.Jf - J) * r), wJ)
                else:
                    for I, wI in s._along(i / r):
                        add(s.L(I, s.Jf - J), wJ * wI)
        elif dz <= 0:              # right of F: across x, along z (fine columns for I <= 0)
            for I, wI in s._nu(dx):
                if I <= 0:
                    add(s.F((s.If + I) * r, j), wI)
                else:
                    for J, wJ in s._along(j / r):
                        add(s.L(s.If + I, J), wI * wJ)
        else:                      # the corner block: tensor of the two across-edge stencils
            for I, wI in s._nu(dx):
                for J, wJ in s._nu(dz):
                    add(s.L(s.If + I, s.Jf - J), wI * wJ)
        return {k: v for k, v in out.items() if abs(v) > 1e-15}

    def _fine_factor(self, i2, j2, kind):
        """fine face at half-index position (i2/2, j2/2) in fine units."""
        s = self; nc = s.nc; X2, Z2 = 2 * s.i_f, 2 * s.j_f
        if kind == 'z':    # normal to the top edge, tangential to the right edge
            dn = Z2 - j2                       # > 0 above
            a = s._tab(nc.thF, (dn - 1) // 2, 0.0) if dn > 0 else 1.0
            dt = i2 - X2                       # column position; > 0 right
            b = s._tab(nc.tauB, dt // 2 - 1, 0.0) if dt > 0 else s._tab(nc.tauF, -dt // 2, 1.0)
        else:              # x-face: normal to the right edge, tangential to the top edge
            dn = i2 - X2
            a = s._tab(nc.thF, (dn - 1) // 2, 0.0) if dn > 0 else 1.0
            dt = Z2 - j2                       # row position; > 0 above
            b = s._tab(nc.tauB, dt // 2 - 1, 0.0) if dt > 0 else s._tab(nc.tauF, -dt // 2, 1.0)
        return a * b

    def _coarse_factor(self, I2, J2, kind):
        s = self; nc = s.nc; X2, Z2 = 2 * s.If, 2 * s.Jf
        if kind == 'z':
            dn = Z2 - J2                       # > 0 above the top edge line
            a = s._tab(nc.thC, (dn - 1) // 2, 1.0) if dn > 0 else 0.0
            D = (I2 - X2) // 2                 # column offset right of the right edge line
            b = s._tab(nc.tauC, D - 1, 1.0) if D >= 1 else 0.0
        else:
            dn = I2 - X2
            a = s._tab(nc.thC, (dn - 1) // 2, 1.0) if dn > 0 else 0.0
            D = (Z2 - J2) // 2
            b = s._tab(nc.tauC, D - 1, 1.0) if D >= 1 else 0.0
        return a + b - a * b

    def _build(self):
        s = self
        depth = len(s.nc.band) + 1
        fi = range(0, min(s.Nx, s.i_f + depth))
        s._assemble([(I, J) for J in range(1, s.NZ) for I in range(0, s.NX)],
                    [(I, J) for J in range(0, s.NZ) for I in range(1, s.NX)],
                    [(i, j) for j in range(max(1, s.j_f - depth), s.Nz) for i in fi],
                    [(i, j) for j in range(max(0, s.j_f - depth), s.Nz) for i in fi if i >= 1],
                    (s.If * s.H, s.Jf * s.H))



# ====================================================================== signals

def logistic(x):
    return 0.5 * (1 + np.tanh(0.5 * x))


def tone_burst(t, f=1.0, cycles=8):
    """The seed paper's burst (warpsonar.scene.signals.ToneBurst): rise 0.25/f, onset 20 rises."""
    rise = 0.25 / f; t_on = 20 * rise; t_off = t_on + cycles / f
    return np.sin(2 * np.pi * f * (t - t_on)) * logistic((t - t_on) / rise) * logistic((t_off - t) / rise)


def gauss_pulse(t, f=1.0, sig=1.0, t0=4.0):
    """Gaussian-modulated sinusoid (σ in periods): short, for the corner test."""
    return np.sin(2 * np.pi * f * (t - t0)) * np.exp(-0.5 * ((t - t0) / sig) ** 2)


@lru_cache(maxsize=None)
def upper_edge(kind='burst', cycles=8):
    """Upper −6 dB edge of the amplitude spectrum (units of f = 1): PPW refer to it."""
    fs = 80.0; t = np.arange(0, 60, 1 / fs)
    s = tone_burst(t, 1.0, cycles) if kind == 'burst' else gauss_pulse(t, 1.0, 1.0, 10.0)
    n = 1 << 19
    S = np.abs(np.fft.rfft(s, n)); fr = np.fft.rfftfreq(n, 1 / fs)
    k = np.argmax(S); j = k + np.argmax(S[k:] < S[k] / 2)
    return fr[j - 1] + (S[k] / 2 - S[j - 1]) / (S[j] - S[j - 1]) * (fr[j] - fr[j - 1])


# ====================================================================== experiments

def lam_max(S):
    Wm = sp.diags(1 / np.sqrt(S.W))
    return spl.eigsh((Wm @ S.A @ Wm).tocsr(), k=1, which='LA', return_eigenvectors=False, tol=1e-8)[0]


def energy_test(S, nsteps, courant=0.9, seed=0, every=100):
    """Closed box, random initial data, float64, leapfrog at ``courant`` × the coupled operator's
    stability limit: max |E/E0 − 1| over the run, and a least-squares fit of log max|p| against
    the step (slope and its standard error, both per 1e5 steps) plus the ratio of max|p| over the
    last and the first quarter of the run."""
    lm = lam_max(S)
    dt = courant * 2 / np.sqrt(lm)
    L = (S.operator() * dt * dt).tocsr()
    rng = np.random.default_rng(seed)
    u0 = rng.standard_normal(S.n); u1 = u0 + 0.1 * rng.standard_normal(S.n)
    A, W = S.A, S.W
    E = lambda a, b: 0.5 * (((b - a) / dt) ** 2 @ W + b @ (A @ a))
    E0 = E(u0, u1); drift = 0.0; mx = []
    for n in range(nsteps):
        u0, u1 = u1, 2 * u1 - u0 + L @ u1
        if (n + 1) % every == 0:
            mx.append(np.abs(u1).max())
            if (n + 1) % (10 * every) == 0:
                drift = max(drift, abs(E(u0, u1) / E0 - 1))
    mx = np.log(np.array(mx)); steps = every * (np.arange(len(mx)) + 1)
    (slope, icpt), cov = np.polyfit(steps, mx, 1, cov=True)
    q = max(1, len(mx) // 4)
    return dict(n=S.n, dt=dt, drift=float(drift), growth=float(slope * 1e5), growth_err=float(np.sqrt(cov[0, 0]) * 1e5),
                ratio=float(np.exp(mx[-q:].max() - mx[:q].max())), Wmin=float(S.W.min()))


def run_rows(S, dt, nsteps, src_z, kx, rec_z, cycles=8):
    """Row source s(t) cos(kx x) at z = src_z; cos(kx x)-projection of the rows rec_z[name]."""
    L = (S.operator() * dt * dt).tocsr()
    x, z = S.pos[:, 0], S.pos[:, 1]

    def row(z0):
        zr = z[np.argmin(np.abs(z - z0))]
        if abs(zr - z0) > 1e-9:
            raise ValueError('source/receiver not on a node row')
        return np.where(np.abs(z - zr) < 1e-9)[0]
    si = row(src_z)
    hrow = S.tiles[int(S.pos[si[0], 2])].h
    load = np.zeros(S.n); load[si] = np.cos(kx * x[si]) * hrow / S.W[si]
    recs = {}
    for name, zz in rec_z.items():
        ri = row(zz); c = np.cos(kx * x[ri]); recs[name] = (ri, c / (c @ c))
    out = {name: np.zeros(nsteps) for name in rec_z}
    u0 = np.zeros(S.n); u1 = np.zeros(S.n)
    for n in range(nsteps):
        u2 = 2 * u1 - u0 + L @ u1 + dt * dt * tone_burst(n * dt, 1.0, cycles) * load
        u0, u1 = u1, u2
        for name, (ri, c) in recs.items():
            out[name][n] = c @ u1[ri]
    return out


def aligned_error(a, b, dt):
    """max |a(t − τ) − b(t)| / max |b| for the best time shift τ (FFT sub-sample shift)."""
    n = len(a); N = 1 << int(np.ceil(np.log2(4 * n)))
    A = np.fft.rfft(a, N); B = np.fft.rfft(b, N); f = np.fft.rfftfreq(N, dt)
    best = np.inf
    xc = np.fft.irfft(A.conj() * B, N)
    k = int(np.argmax(xc)); k = k - N if k > N // 2 else k
    for tau in np.linspace((k - 1) * dt, (k + 1) * dt, 41):
        sh = np.fft.irfft(A * np.exp(-2j * np.pi * f * tau), N)[:n]
        best = min(best, np.abs(sh - b).max())
    return best / np.abs(b).max()


def plane_wave(ppw, r, Oc, Of, alpha, direction, cycles=8, nb=4, below=BELOW):
    """A tone burst with tangential wavenumber kx = 2π sin α (periodic in x) crossing one edge.

    direction +1: source in the coarse tile (coarse → fine), −1: fine → coarse. Receivers: 'r' on
    the source side 8/cos α from the edge (reflection, gated), 't' 20 cos α past the edge (20
    wavelengths along the ray). Runs: the tiled layout, a uniform fine run (the acceptance
    reference) and a uniform coarse run (for c -> f it is the source side's grid, which isolates
    the interface from the incident's own coarse/fine dispersion difference; its transmitted
    error is the coarse grid's own error over the whole path)."""
    fu = upper_edge('burst', cycles)
    ca = math.cos(math.radians(alpha))
    H = 1.0 / (fu * ppw); h = H / r
    if alpha > 0:
        nx = max(1, int(round(1.0 / math.sin(math.radians(alpha)) / H))); Lx = nx * H; kx = 2 * math.pi / Lx
    else:
        Lx = 4 * H; kx = 0.0
    te = 5.0 + cycles + 2.5 + 1.5                 # end of the burst's support (periods)
    d_sr, d_rI = 1.0, max(8.0, (te - 2.5) / 2 + 1) / ca
    snap = lambda v: math.ceil(v / H - 1e-9) * H
    sn = lambda v: round(v / H) * H
    D_near = snap(d_rI + (te - 5.0) / ca + d_sr + d_rI)
    D_far = snap(20.0 * ca + (te - 7.0) / ca)
    hs, hf = (H, h) if direction > 0 else (h, H)
    os_, of_ = (Oc, Of) if direction > 0 else (Of, Oc)
    layouts = dict(tiled=[Tile(hs, os_, 0.0, D_near), Tile(hf, of_, D_near, D_near + D_far)],
                   fine=[Tile(h, Of, 0.0, D_near + D_far)],
                   coarse=[Tile(H, Oc, 0.0, D_near + D_far)])
    zI = D_near
    src = sn(zI - d_rI - d_sr); rec = {'r': sn(zI - d_rI), 't': sn(zI + 20.0 * ca)}
    dt = 0.5 * h
    T = max((d_sr + d_rI + 20.0 * ca) / ca + te + 2, (d_sr + 2 * d_rI) / ca + te + 1)
    nsteps = int(T / dt)
    t0 = time.time()
    out = {}
    for name, tl in layouts.items():
        S = Stack2D(Lx, tl, periodic=True, nb=nb, below=below)
        out[name] = run_rows(S, dt, nsteps, src, kx, rec, cycles)
        if name == 'tiled':
            n_tiled = S.n
    t = dt * np.arange(nsteps)
    gate = (t > d_sr / ca + te) & (t < (d_sr + 2 * d_rI) / ca + te)
    refl = lambda ref, run='tiled': np.abs(out[run]['r'][gate] - out[ref]['r'][gate]).max() / np.abs(out[ref]['r']).max()
    b = out['fine']['t']; a = out['tiled']['t']
    return dict(ppw=ppw, r=r, Oc=Oc, Of=Of, alpha=alpha, dir=direction, cycles=cycles, nb=nb,
                R_fine=20 * math.log10(refl('fine')), R_src=20 * math.log10(refl('coarse' if direction > 0 else 'fine')),
                R_base=20 * math.log10(refl('fine', 'coarse')),
                T_err=np.abs(a - b).max() / np.abs(b).max(), T_aligned=aligned_error(a, b, dt),
                T_base=np.abs(out['coarse']['t'] - b).max() / np.abs(b).max(),
                n=n_tiled, steps=nsteps, sec=time.time() - t0)


def _gated_against_fine(C, h, Of, Lx, Lz, src, recs, sig):
    """A corner layout ``C`` and the uniform fine run (spacing h, order Of) in the same p = 0 box:
    the point source at ``src``, the gated max |difference| / peak at each of ``recs`` in dB
    (after the direct pulse, before the first wall image), and the corner's conservation defect."""
    R = Stack2D(Lx, [Tile(h, Of, 0.0, Lz)], periodic=False)
    dt = 0.5 * h; T = 4 + 3 * sig + 8 + 4; nsteps = int(T / dt)

    def go(S):
        L = (S.operator() * dt * dt).tocsr(); x, z = S.pos[:, 0], S.pos[:, 1]
        si = int(np.argmin(np.hypot(x - src[0], z - src[1])))
        ri = [int(np.argmin(np.hypot(x - a, z - b))) for a, b in recs]
        u0 = np.zeros(S.n); u1 = np.zeros(S.n); out = np.zeros((nsteps, len(ri)))
        for n in range(nsteps):
            u2 = 2 * u1 - u0 + L @ u1
            u2[si] += dt * dt * gauss_pulse(n * dt, 1.0, sig) / S.W[si]
            u0, u1 = u1, u2; out[n] = u1[ri]
        return out
    a, b = go(C), go(R)
    t = dt * np.arange(nsteps)
    res = []
    imgs = [(-src[0], src[1]), (src[0], -src[1]), (2 * Lx - src[0], src[1]), (src[0], 2 * Lz - src[1])]
    for k, rc in enumerate(recs):
        t_on = math.hypot(rc[0] - src[0], rc[1] - src[1]) + 4 + 3.5 * sig
        t_off = min(T, min(math.hypot(rc[0] - p, rc[1] - q) for p, q in imgs) + 4 - 3.5 * sig)
        g = (t > t_on) & (t < t_off)
        res.append(20 * math.log10(np.abs(a[g, k] - b[g, k]).max() / np.abs(b[:, k]).max()))
    x, z = C.pos[:, 0], C.pos[:, 1]
    inner = (x > 3) & (x < Lx - 3) & (z > 3) & (z < Lz - 3)
    mu = max(np.abs(C.moments(0, d)[inner]).max() / (C.W[inner] / C.h).max() for d in ('x', 'z'))
    return res, mu


def corner(ppw, r, Oc, Of, sig=1.0, nb=4):
    """Point source (Gaussian-modulated sinusoid) in the coarse tile near its corner with an L of
    fine tiles; three receivers in the coarse tile; gated difference to the uniform fine run."""
    fu = upper_edge('gauss')
    H = 1.0 / (fu * ppw); h = H / r
    snap = lambda v: round(v / H) * H
    xc = zc = snap(11.0); Lx = Lz = snap(16.0)
    src = (snap(xc - 4 / math.sqrt(2)), snap(zc - 4 / math.sqrt(2)))
    recs = [(snap(xc - 3 / math.sqrt(2)), snap(zc - 3 / math.sqrt(2))), (snap(xc - 3.0), snap(zc - 1.5)),
            (snap(xc - 1.5), snap(zc - 5.0))]
    t0 = time.time()
    C = Corner2D(H, r, Oc, Of, Lx, Lz, xc, zc, nb=nb)
    res, mu = _gated_against_fine(C, h, Of, Lx, Lz, src, recs, sig)
    return dict(ppw=ppw, r=r, Oc=Oc, Of=Of, R=res, n=C.n, mu_rel=mu, sec=time.time() - t0)


def patch(ppw, r, Oc, Of, sig=1.0, nb=4):
    """Point source (Gaussian-modulated sinusoid) 5 wavelengths above the top edge of a fine patch,
    2 left of its corner; receivers above the edge and past the corner; gated difference to the
    uniform fine run."""
    fu = upper_edge('gauss')
    H = 1.0 / (fu * ppw); h = H / r
    snap = lambda v: round(v / H) * H
    xf = snap(12.0); zf = snap(13.0); Lx = Lz = snap(24.0)
    # F is the bottom-left patch, the coarse L above and right of it; the source 5 above the top
    # edge, 2 left of the corner; receivers above the edge and past the corner (its diffraction)
    src = (snap(xf - 2.0), snap(zf - 5.0))
    recs = [(snap(xf - 2.0), snap(zf - 2.5)), (snap(xf + 1.5), snap(zf - 2.5)), (snap(xf - 4.0), snap(zf - 4.0))]
    t0 = time.time()
    C = Patch2D(H, r, Oc, Of, Lx, Lz, xf, zf, nb=nb)
    res, mu = _gated_against_fine(C, h, Of, Lx, Lz, src, recs, sig)
    return dict(ppw=ppw, r=r, Oc=Oc, Of=Of, R=res, n=C.n, mu_rel=mu, floored=C.floored, sec=time.time() - t0)


def kernel_apply(S, u):
    """A u for a two-tile periodic stack (coarse over fine) computed the way kernels would: from
    the closure tables only, no sparse matrices. 1 gather (P along the edge, then ν across it)
    into the fine tile's band rows; 2-3 flux and divergence passes per tile with the per-row
    weight factors; 4 scatter of the band residuals (νᵀ, then Pᵀ) and of the mirror ghosts."""
    c, f = S.tiles
    e = S.edges[0]; nc = e['nc']; r = e['r']
    # ---- unpack unknowns into tile arrays (rows j, columns i; periodic: i = 0..nx-1)
    pc = np.zeros((c.nz + 1, c.nx)); pf = np.zeros((f.nz + 1, f.nx))
    for arr, ti in ((pc, 0), (pf, 1)):
        ids = S.ids[ti][:, :arr.shape[1]]
        m = ids >= 0
        arr[m] = u[ids[m]]
    pc[c.nz, :] = pf[0, ::r]                       # the edge row (owned by the fine tile)
    # ---- 1. gather: band rows of the fine tile
    nbr = len(nc.band)
    # tangential Lagrange along the edge: fine column i from coarse columns (periodic), weights per i mod r
    qt = S.qt
    taps = []
    for s in range(r):
        pts = lattice_stencil(s / r, qt); taps.append((np.array(pts), lagrange(s / r, pts)))
    Jmax = max(J for row in nc.band for J, _ in row)
    Jmin = min(0, min(J for row in nc.band for J, _ in row))
    R = {J: pf[-J * r] for J in range(Jmin, 1)}     # the fine edge row and the fine rows |J| r below it
    for J in range(1, Jmax + 1):
        R[J] = np.zeros(f.nx)
    I = np.arange(f.nx) // r; sres = np.arange(f.nx) % r
    for J in range(1, Jmax + 1):
        row = pc[c.nz - J]
        for s in range(r):
            pts, w = taps[s]; sel = sres == s
            R[J][sel] = sum(wk * row[(I[sel] + p) % c.nx] for p, wk in zip(pts, w))
    band = np.array([sum(wJ * R[J] for J, wJ in rowb) for rowb in nc.band])     # band[b-1] = row z = -b h
    # ---- extended arrays: fine rows -nbr..nzf+M (ghosts below: odd mirror), coarse rows -M..nzc
    Mf, Mc = f.M, c.M
    uf = np.zeros((nbr + f.nz + 1 + Mf, f.nx)); off_f = nbr
    uf[off_f:off_f + f.nz + 1] = pf; uf[:nbr] = band[::-1]
    for m in range(1, Mf + 1):
        uf[off_f + f.nz + m] = -pf[f.nz - m]
    ucx = np.zeros((Mc + c.nz + 1, c.nx)); off_c = Mc
    ucx[off_c:] = pc
    for m in range(1, Mc + 1):
        ucx[off_c - m] = -pc[m]
    # ---- 2. flux pass, 3. divergence pass (per tile)
    def tile_pass(ue, off, t, ti):
        jr, fz, tx, wn = S.factors[ti]
        beta = staggered_beta(t.order); M = t.M; hh = t.h
        res = np.zeros_like(ue)
        nrow = ue.shape[0]
        for a, j in enumerate(jr):
            k = j + off                            # array row of extended row j
            # normal face j + 1/2
            if a < len(jr) - 1 and fz[a] > 0 and not ((t.top is None and j < 0) or (t.bot is None and j >= t.nz)):
                if k - M + 1 >= 0 and k + M < nrow:
                    F = sum(bm * (ue[k + m] - ue[k - m + 1]) for m, bm in enumerate(beta, 1)) / hh
                    F *= hh * hh * fz[a] / hh
                    for m, bm in enumerate(beta, 1):
                        res[k + m] += bm * F; res[k - m + 1] -= bm * F
            # tangential faces on row j (periodic)
            if tx[a] > 0:
                row = ue[k]
                F = sum(bm * (np.roll(row, -m) - np.roll(row, m - 1)) for m, bm in enumerate(beta, 1)) / hh
                F *= hh * hh * tx[a] / hh
                for m, bm in enumerate(beta, 1):
                    res[k] += bm * np.roll(F, m); res[k] -= bm * np.roll(F, -(m - 1))
        return res
    rf = tile_pass(uf, off_f, f, 1); rc = tile_pass(ucx, off_c, c, 0)
    # ---- 4. scatter: fold ghosts and the band back onto unknowns
    for m in range(1, Mf + 1):
        rf[off_f + f.nz - m] -= rf[off_f + f.nz + m]
    for m in range(1, Mc + 1):
        rc[off_c + m] -= rc[off_c - m]
    dF = rf[off_f:off_f + f.nz + 1].copy(); dC = rc[off_c:].copy()
    rb = rf[:nbr][::-1]                               # band residual, rb[b-1] for z = -b h
    rho = {J: np.zeros(f.nx) for J in range(Jmin, Jmax + 1)}
    for b, rowb in enumerate(nc.band):
        for J, wJ in rowb:
            rho[J] += wJ * rb[b]
    for J in range(Jmin, 1):
        dF[-J * r] += rho[J]
    for J in range(1, Jmax + 1):
        for s in range(r):
            pts, w = taps[s]; sel = sres == s
            for p, wk in zip(pts, w):
                np.add.at(dC[c.nz - J], (I[sel] + p) % c.nx, wk * rho[J][sel])
    dF[0, ::r] += dC[c.nz]                             # coarse edge row residual (zero: no weights reach it)
    out = np.zeros(S.n)
    for arr, ti in ((dC, 0), (dF, 1)):
        ids = S.ids[ti][:, :arr.shape[1]]; m = ids >= 0
        out[ids[m]] = arr[m]
    return out


# ---------------------------------------------------------------- the 1-D study of what failed

class Sharp1D:
    """1-D sharp partition at the edge (the textbook construction): coarse faces x < 0, fine
    faces x > 0; coarse halo = injection of fine nodes, fine halo = Lagrange on coarse −2H, −H,
    0 and fine h, 2h; optional exact-conservation correction of the first coarse halo value and
    K end-corrected face weights; W natural or −m₁."""

    def __init__(self, H, r, Oc, Of, Lc, Lf, K=0, conserve=False, W_mode='natural'):
        s = self
        h = H / r
        Nc, Nf = int(round(Lc / H)), int(round(Lf / h))
        MC, MF = Oc // 2, Of // 2
        s.nu = nu = Nc - 1 + Nf
        s.xu = np.concatenate([-Lc + H * np.arange(1, Nc), h * np.arange(Nf)])
        cidx = lambda l: l - 1; fidx = lambda j: Nc - 1 + j

        def crow(l):
            if 1 <= l <= Nc - 1: return {cidx(l): 1.0}
            if l == 0: return {}
            if l < 0: return {k: -v for k, v in crow(-l).items()}
            if l == Nc: return {fidx(0): 1.0}
            return frow((l - Nc) * r)

        def frow(j):
            if 0 <= j <= Nf - 1: return {fidx(j): 1.0}
            if j == Nf: return {}
            if j > Nf: return {k: -v for k, v in frow(2 * Nf - j).items()}
            pts = [(-2 * H, cidx(Nc - 2)), (-H, cidx(Nc - 1)), (0.0, fidx(0)), (h, fidx(1)), (2 * h, fidx(2))]
            return {k: w for (p, k), w in zip(pts, lagrange(j * h, [p for p, _ in pts]))}

        def ext(fn, lo, hi):
            rows, cols, vals = [], [], []
            for e, l in enumerate(range(lo, hi + 1)):
                for k, v in fn(l).items():
                    rows.append(e); cols.append(k); vals.append(v)
            return sp.lil_matrix(sp.csr_matrix((vals, (rows, cols)), shape=(hi - lo + 1, nu)))

        def dmat(nn, nfaces, beta, hh, off):
            rows, cols, vals = [], [], []
            for f in range(nfaces):
                for m, bm in enumerate(beta, 1):
                    rows += [f, f]; cols += [f + m - off, f - m + 1 - off]; vals += [bm / hh, -bm / hh]
            return sp.csr_matrix((vals, (rows, cols)), shape=(nfaces, nn))
        EC, EF = ext(crow, -MC, Nc + MC), ext(frow, -MF, Nf + MF)
        DC = dmat(EC.shape[0], Nc, staggered_beta(Oc), H, -MC)
        DF = dmat(EF.shape[0], Nf, staggered_beta(Of), h, -MF)
        xfC = -Lc + H * (np.arange(Nc) + 0.5); xfF = h * (np.arange(Nf) + 0.5)
        wC, wF = H * np.ones(Nc), h * np.ones(Nf)
        if K:
            B = {2: Fraction(-1, 12), 4: Fraction(7, 240), 6: Fraction(-31, 1344), 8: Fraction(127, 3840)}
            Am = np.array([[(l + 0.5) ** n for l in range(K)] for n in range(K)])
            tv = np.array([float(B[n + 1] / (n + 1)) if n % 2 else 0.0 for n in range(K)])
            d = np.linalg.solve(Am, tv)
            wC[Nc - 1 - np.arange(K)] *= 1 + d; wF[np.arange(K)] *= 1 + d

        def mom(k, GC, GF):
            out = np.zeros(nu)
            for G, w, xf in ((GC, wC, xfC), (GF, wF, xfF)):
                G = G.tocoo()
                out += np.bincount(G.col, G.data * w[G.row] * (xf[G.row] - s.xu[G.col]) ** k, minlength=nu)
            return out
        GC, GF = DC @ EC.tocsr(), DF @ EF.tocsr()
        if conserve:
            mu = mom(0, GC, GF); mu[np.abs(s.xu) > 10 * H] = 0.0
            e = Nc + 1 + MC
            kappa = float(wC @ DC[:, e].toarray().ravel())
            EC[e, :] = EC[e, :].toarray() - mu / kappa
            GC = DC @ EC.tocsr()
        s.A = (GC.T @ sp.diags(wC) @ GC + GF.T @ sp.diags(wF) @ GF).tocsr()
        if W_mode == 'natural':
            s.W = np.where(s.xu < 0, H, h); s.W[Nc - 1] = (H + h) / 2
        else:
            s.W = -mom(1, GC, GF)

    def operator(self):
        return -(sp.diags(1 / self.W) @ self.A).tocsr()


class Blend1D:
    """The 1-D version of the method (the design Line itself, long enough for wave tests)."""

    def __init__(self, H, r, Oc, Of, Lc, Lf, below=BELOW):
        L = Line(r, Oc, Of, 4, 5, Nc=int(round(Lc / H)), Nf=int(round(Lf / (H / r))), H=H, below=below)
        L.conserve()
        self.A, self.W = L.matrices(); self.xu = L.zu

    def operator(self):
        return -(sp.diags(1 / self.W) @ self.A).tocsr()


def reflection_1d(make, ppw, r, Of, cache):
    """One-way tone burst from x = −9 towards the edge at 0; receiver −8; gated difference to a
    uniform fine line."""
    fu = upper_edge('burst', 8)
    H = 1.0 / (fu * ppw); h = H / r
    Lc, Lf = round(40.0 / H) * H, round(30.0 / h) * h
    dt = 0.5 * h; nsteps = int(36.0 / dt)

    def go(c):
        L = c.operator() * dt * dt; x = c.xu
        u1 = tone_burst(-(x + 9.0)); u0 = tone_burst(-dt - (x + 9.0))
        k = int(np.argmin(np.abs(x + 8.0))); out = np.zeros(nsteps)
        for n in range(nsteps):
            u0, u1 = u1, 2 * u1 - u0 + L @ u1
            out[n] = u1[k]
        return out
    key = (ppw, r, Of)
    if key not in cache:
        cache[key] = go(Sharp1D(h, 1, Of, Of, Lc, Lf))
    b = cache[key]; a = go(make(H, r, Lc, Lf))
    t = dt * (np.arange(nsteps) + 1)
    g = (t > 9 + 8 + 1.5) & (t < 9 + 8 + 16.5)
    return 20 * math.log10(np.abs(a[g] - b[g]).max() / np.abs(b).max())


# ====================================================================== main

def _plane_job(args):
    return plane_wave(*args)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0],
                                 epilog='example: python benchmarks/interface_model.py --quick')
    ap.add_argument('--quick', action='store_true', help='small subset (about a minute)')
    ap.add_argument('--jobs', type=int, default=1, help='processes for the plane-wave cases')
    ap.add_argument('--skip', default='', help='comma list of parts to skip: design,kernel,energy,study1d,plane,corner')
    ap.add_argument('--steps', type=int, default=None, help='energy-test steps (default 1e5, quick 1e4)')
    ap.add_argument('--cases', default=None, help='explicit plane-wave cases "ppw:r:Oc:Of:angle:dir;..." (replaces the list)')
    ap.add_argument('--nb', type=int, default=4, help='blend width in coarse cells (default 4; 2 makes the band 26 %% '
                    'thinner for a few dB; use >= 3 for coarse order 8)')
    ap.add_argument('--below', type=int, default=BELOW, help='lattice rows on the fine side that the band\'s normal '
                    'interpolation reads (default %d, as the solver; 0: the one-sided band the tables below were '
                    'first measured with)' % BELOW)
    a = ap.parse_args(argv)
    skip = set(a.skip.split(',')) if a.skip else set()
    quick = a.quick
    print('# interface model: energy-conserving blended refinement coupling (numpy)', flush=True)

    if 'design' not in skip:
        print('\n## 1-D closure tables (per r, Oc, Of): exact conservation and positivity')
        print('| r | Oc | Of | max abs(mu) | max weight change | min W of coarse rows (/H) | W of the edge row (/h) | min tau |')
        print('|---|---|---|---|---|---|---|---|')
        combos = [(3, 4, 4), (3, 4, 2)] if quick else [(r, oc, of) for r in (1, 2, 3, 4) for oc, of in
                                                        ((4, 4), (4, 2), (8, 4), (8, 8), (2, 6), (6, 2))]
        for r, oc, of in combos:
            nc = closure(r, oc, of)
            print('| %d | %d | %d | %.1e | %.3f | %.3f | %.3f | %.3f |' % (
                r, oc, of, nc.mu_max, nc.info['dth'], nc.WC.min(), nc.WF[0],
                min(nc.tauC.min(), nc.tauB.min(), nc.tauF.min())), flush=True)

    if 'kernel' not in skip:
        print('\n## Kernel form (gather -> flux -> divergence -> scatter from the tables) against the sparse operator')
        print('| r | Oc | Of | max abs(A u - kernel(u)) / max abs(A u) |')
        print('|---|---|---|---|')
        for r, oc, of in ((3, 4, 4), (2, 8, 4), (4, 4, 2), (3, 2, 6)):
            S = Stack2D(6.0, [Tile(1.0, oc, 0.0, 16.0), Tile(1.0 / r, of, 16.0, 22.0)], periodic=True)
            u = np.random.default_rng(1).standard_normal(S.n)
            au = S.A @ u
            print('| %d | %d | %d | %.1e |' % (r, oc, of, np.abs(au - kernel_apply(S, u)).max() / np.abs(au).max()), flush=True)

    if 'energy' not in skip:
        ns = a.steps or (10000 if quick else 100000)
        print('\n## Energy: closed p = 0 boxes, random data, float64, %d steps at 0.9 of the coupled CFL limit' % ns)
        print('| layout | unknowns | c dt / h_min | max abs(E/E0 - 1) | fit of log max abs(p): slope per 1e5 steps | max abs(p) last / first quarter |')
        print('|---|---|---|---|---|---|')
        stacks = {'stack h = 1, 1/2, 1/6, 1/24, 1/24; orders 8, 4, 2, 6, 4 (ratios 2, 3, 4, 1)':
                  (12.0, [Tile(1.0, 8, 0.0, 16.0), Tile(0.5, 4, 16.0, 24.0), Tile(1 / 6, 2, 24.0, 24.0 + 16 / 6),
                          Tile(1 / 24, 6, 24.0 + 16 / 6, 24.0 + 16 / 6 + 16 / 24),
                          Tile(1 / 24, 4, 24.0 + 16 / 6 + 16 / 24, 24.0 + 16 / 6 + 32 / 24)])}
        for name, (Lx, tl) in stacks.items():
            if quick:
                Lx = 6.0
            S = Stack2D(Lx, tl, periodic=False)
            res = energy_test(S, ns)
            hmin = min(t.h for t in tl)
            print('| %s | %d | %.4f | %.1e | %+.3f ± %.3f | %.3f |' % (name, res['n'], res['dt'] / hmin, res['drift'],
                                                          res['growth'], res['growth_err'], res['ratio']), flush=True)
        for r, oc, of in ((2, 4, 2), (3, 8, 4), (4, 2, 6)):
            C = Corner2D(1.0, r, oc, of, 20.0, 20.0, 12.0, 12.0)
            res = energy_test(C, ns)
            print('| L-corner: coarse H = 1 order %d, fine h = 1/%d order %d | %d | %.4f | %.1e | %+.3f ± %.3f | %.3f |' % (
                oc, r, of, res['n'], res['dt'] * r, res['drift'], res['growth'], res['growth_err'], res['ratio']), flush=True)
        for r, oc, of in ((2, 4, 2), (3, 8, 4), (2, 8, 4)):
            C = Patch2D(1.0, r, oc, of, 20.0, 20.0, 8.0, 12.0)
            res = energy_test(C, ns)
            print('| fine patch: coarse H = 1 order %d, fine h = 1/%d order %d | %d | %.4f | %.1e | %+.3f ± %.3f | %.3f |' % (
                oc, r, of, res['n'], res['dt'] * r, res['drift'], res['growth'], res['growth_err'], res['ratio']), flush=True)

    if 'study1d' not in skip:
        print('\n## 1-D reflection (dB, gated vs uniform fine), coarse order 4, r = 3, PPW 10 / 15 / 20')
        print('| variant | Of | 10 | 15 | 20 | 10 -> 20 gain |')
        print('|---|---|---|---|---|---|')
        cache = {}
        variants = [('sharp partition, Lagrange halos, transpose, natural W (the textbook construction)', dict()),
                    ('same, W = -m1', dict(W_mode='m1')),
                    ('+ exact conservation (one corrected halo value), natural W', dict(conserve=True)),
                    ('+ exact conservation, W = -m1', dict(conserve=True, W_mode='m1')),
                    ('+ exact conservation + 3 end-corrected face weights, W = -m1', dict(conserve=True, K=3, W_mode='m1')),
                    ('blended, exact conservation, W = -m1 (this method)', None)]
        for Of in ((4,) if quick else (4, 2)):
            for name, kw in variants:
                if kw is None:
                    mk = lambda H, r, Lc, Lf, Of=Of: Blend1D(H, r, 4, Of, Lc, Lf, below=a.below)
                else:
                    mk = lambda H, r, Lc, Lf, kw=kw, Of=Of: Sharp1D(H, r, 4, Of, Lc, Lf, **kw)
                v = [reflection_1d(mk, p, 3, Of, cache) for p in (10, 15, 20)]
                print('| %s | %d | %.1f | %.1f | %.1f | %.1f |' % (name, Of, *v, v[0] - v[2]), flush=True)

    if 'plane' not in skip:
        if quick:
            cases = [(15, 3, 4, 4, 0, 1), (15, 3, 4, 4, 0, -1), (15, 3, 4, 2, 0, 1)]
        else:
            cases = [(p, 3, 4, of, al, d) for p in (15,) for al in (0, 30, 60) for d in (1, -1) for of in (4, 2)]
            cases += [(p, 3, 4, 4, al, d) for p in (10, 20) for al in (0, 30, 60) for d in (1, -1)]
            cases += [(15, r, 4, 4, 0, 1) for r in (2, 4)] + [(15, 3, 8, 4, 0, 1), (15, 3, 8, 4, 30, 1)]
        if a.cases:
            cases = [tuple(float(v) if k in (0, 4) else int(v) for k, v in enumerate(c.split(':'))) for c in a.cases.split(';')]
        cases = [c + (8, a.nb, a.below) for c in cases]
        print('\n## 2-D plane waves across one straight edge (tone burst, 8 cycles; PPW of the coarse tile at the -6 dB upper edge)')
        print('R_fine: gated reflection vs the uniform fine run (acceptance); R_src: vs a uniform run on the source side\'s grid '
              '(removes the incident\'s own coarse/fine dispersion difference); T: max error / peak of the transmitted wave '
              '20 wavelengths on vs the uniform fine run, raw / after the best time shift; T_coarse: the same error of a '
              'uniform coarse run (no interface, coarse over the whole path); R_base: the gated difference between the '
              'uniform coarse and the uniform fine runs (no interface at all: what the gate picks up from the incident).')
        print('blend width nb = %d coarse cells' % a.nb)
        print('| PPW | r | Oc | Of | angle | direction | R_fine dB | R_src dB | R_base dB | T | T shifted | T_coarse | unknowns | s |')
        print('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
        if a.jobs > 1:
            import multiprocessing as mp
            with mp.get_context('fork').Pool(a.jobs) as pool:
                results = pool.imap(_plane_job, cases)
                for res in results:
                    _print_plane(res)
        else:
            for c in cases:
                _print_plane(plane_wave(*c))

    if 'corner' not in skip:
        print('\n## L-corner (point source, Gaussian-modulated sinusoid σ = 1 period, coarse order 4, r = 3)')
        print('| PPW | Of | R at the 3 receivers (dB) | max abs(mu) near the corner / (W/h) | unknowns | s |')
        print('|---|---|---|---|---|---|')
        for p, of in ([(10, 4)] if quick else [(10, 4), (15, 4), (15, 2)]):
            res = corner(p, 3, 4, of, nb=a.nb)
            print('| %g | %d | %s | %.1e | %d | %.0f |' % (p, of, ' / '.join('%.1f' % v for v in res['R']),
                                                        res['mu_rel'], res['n'], res['sec']), flush=True)
        print('\n## Fine-patch corner (the same pulse 5 wavelengths above a fine patch\'s top edge, 2 left of its '
              'corner; coarse 10 PPW)')
        print('| r | Oc | Of | R at the 3 receivers (dB) | max abs(mu) near the corner / (W/h) | unknowns | s |')
        print('|---|---|---|---|---|---|---|')
        for r, oc, of in ([(2, 8, 4)] if quick else [(3, 4, 4), (2, 8, 4)]):
            res = patch(10, r, oc, of, nb=a.nb)
            print('| %d | %d | %d | %s | %.1e | %d | %.0f |' % (r, oc, of, ' / '.join('%.1f' % v for v in res['R']),
                                                             res['mu_rel'], res['n'], res['sec']), flush=True)
    return 0


def _print_plane(res):
    print('| %g | %d | %d | %d | %g | %s | %.1f | %.1f | %.1f | %.2f%% | %.2f%% | %.2f%% | %d | %.0f |' % (
        res['ppw'], res['r'], res['Oc'], res['Of'], res['alpha'], 'c->f' if res['dir'] > 0 else 'f->c',
        res['R_fine'], res['R_src'], res['R_base'], 100 * res['T_err'], 100 * res['T_aligned'], 100 * res['T_base'],
        res['n'], res['sec']), flush=True)


if __name__ == '__main__':
    sys.exit(main())
