"""A stack of full-width tiles coupled across their horizontal edges, and the maps every coupling
hands the solver: each tile's face and node factors, the gathers that fill the bands and scatter
back, the separable row maps of the CPU form and the copy edges of tiles of one kind. The 1-D
design of an edge (its closure tables) is ``warpsonar.coupling.interface``; fine patches are
``warpsonar.coupling.patches``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from warpsonar.coupling.interface import NormalClosure, closure, lagrange, lattice_stencil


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
class Coupling:
    """Everything a run of coupled tiles needs (a stack's, or a patch layout's from
    ``warpsonar.coupling.patches``): the extended tiles, their factors, the fills (band ←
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
    ghost rows from ``dst_row``, the interior columns (kernels/exchange.py ``copy_rows``)."""

    target: int
    source: int
    dst_row: int
    src_row: int
    rows: int


@dataclass(frozen=True)
class EdgeMap:
    """One edge's fill and scatter in separable form (kernels/exchange.py's row form). Rows and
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
    """One edge's ``EdgeMap`` from its pieces: ``along`` per fine column (along the edge) the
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


def csr_gather(target, source, entries, mode="set", level="cur") -> Gather:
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
                   top_bottom=("pressure-release", "pressure-release")) -> Coupling:
    """Couple a stack of full-width tiles (ordered by z). ``side_kinds`` = (left, right) and
    ``top_bottom`` the kinds of the scene's sides ("pressure-release", "absorbing"; the
    outer edge of an absorbing layer is p = 0): the interpolation mirrors at them as the p
    ghosts do, and nodes held at p = 0 never enter a map."""
    from warpsonar.grid.sides import MIRROR_SIGN, trapezoid_weights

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
        new.append(t.grown({"top": et, "bottom": eb}))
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
                fills.append(csr_gather(cm.target, cm.source, {(cm.dst_row + i, col): {(cm.src_row + i, col): 1.0}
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
        fills.append(csr_gather(rbuf, e.coarse, a_c, mode="set", level="cur"))
        fills.append(csr_gather(rbuf, e.fine, a_f, mode="set", level="cur"))
        fills.append(csr_gather(e.fine, rbuf, bmap, mode="set2", level="cur"))
        scatters.append(csr_gather(sbuf, e.fine, bt, mode="set", level="prev"))
        scatters.append(csr_gather(e.coarse, sbuf, at_c, mode="add", level="prev"))
        scatters.append(csr_gather(e.fine, sbuf, at_f, mode="add", level="prev"))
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
    return Coupling(tiles=tuple(new), edges=tuple(edges), factors=tuple(factors), fills=fills,
                         scatters=scatters, own_rows=tuple(own), update_rows=tuple(updated), buffers=tuple(buffers),
                         edge_maps=tuple(edge_maps), copy_maps=tuple(copy_maps))
