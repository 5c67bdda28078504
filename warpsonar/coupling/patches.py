"""Fine patches in a coarse tile: tiles of two kinds side by side, with vertical edges and corners.

A stack of full-width tiles (``warpsonar.coupling.stack.stack_coupling``) couples tiles across
horizontal edges only. This module couples the other layouts of two kinds of tile: the coarse
tiles, joined into one array over their bounding box (the *coarse array*; where a fine tile
lies it holds no unknowns), and each fine rectangle (its tiles joined: a *patch*), coupled on
every side that does not lie on the scene's boundary — a fine patch around a seabed feature,
in a corner, against one side, or anywhere inside the coarse water. The discretisation is the
fine-patch corner of ``benchmarks/interface_model.py`` (``Patch2D``), generalised to a
rectangle with up to four coupled sides:

* **Band values.** Each patch is extended across each coupled side by the band of the
  straight edge (``closure``): across the side the centred lattice
  Lagrange (degree ``q``, reading the patch's own nodes at multiples of the coarse spacing),
  along it the ``qt``-point Lagrange over coarse nodes; in the block diagonal to a corner where
  two coupled sides meet, the tensor product of the two across-side stencils on the coarse
  lattice (whose nodes there are coarse unknowns or the patch's own).
* **Weights.** On the patch's faces the product of its coupled sides' fine factors (the straight
  edge's θ across a side, its row thickness τ along it: the patch is the intersection of
  half-planes); on the coarse array's faces 1 − Π_patches (1 − Π_sides (1 − c_s)) with c_s a
  side's coarse factor (the union, so that coarse + fine ≈ 1 as on a straight edge).
* **Node weights** W = −m₁ᶻ, the first moment of the assembled z-faces (a linear flux gives the
  exact force), computed near the patches as in an unbounded domain (W = 1 elsewhere, as on a
  uniform grid); where one or two nodes next to a corner get W below 0.6 of their own cell
  (the corner's geometry), W = 1 there (a local mass error; the benchmark's ``mass_floor``).

A = Σ Gᵀ diag(w) G is symmetric positive semi-definite for any interpolation and any w ≥ 0,
so the leapfrog with any W > 0 conserves the discrete energy exactly (tests/validation/
test_patches.py: to round-off over 10⁴ steps). The maps (kernels/exchange.py): in the CUDA form
general gathers — a patch's band is summed from the coarse array and from the patch itself into
a buffer, then written; the scatter adds the band's divergences back through the transpose,
scaled by the mass ratio and the trapezoid weights of rigid sides —; in the CPU form a top or
bottom side's straight band is a stack edge's separable row map, the vertical sides and the
corner blocks gathers (the vertical sides as separable column loops measured no faster).

Not handled (a sentence names the tiles): more than two kinds of tile, a fine region that is
not a rectangle (a concave corner: the benchmark's L-corner design, ``Corner2D``, has a residual
conservation defect), a patch side not against the coarse tiles over its whole length, and
patches whose maps would meet.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from warpsonar.coupling.interface import closure, lagrange, lattice_stencil
from warpsonar.coupling.stack import Coupling, TileFactors, csr_gather, edge_cells
from warpsonar.grid.sides import MIRROR_SIGN, trapezoid_weights
from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.grid.tiles import Tile, join_runs
from warpsonar.scene import SIDES

#: Outward direction of each side: (axis: 0 = x, 1 = z; sign of the index beyond it).
_OUT = {"top": (1, -1), "bottom": (1, 1), "left": (0, -1), "right": (0, 1)}
#: Nodes next to a corner whose W falls below this fraction of their own cell get W = 1 there.
MASS_FLOOR = 0.6


@dataclass(frozen=True)
class Patch:
    """One fine rectangle in the coarse array: its array index, its own nodes' position on the
    coarse lattice (I0..I1, J0..J1), its coupled sides, and the band cells added on each."""

    index: int
    tile: Tile                    # the extended array
    own: Tile                     # the rectangle itself
    I: tuple[int, int]
    J: tuple[int, int]
    coupled: tuple[str, ...]
    ext: dict                     # side → band cells of the extension


def corners(p: Patch) -> list[str]:
    """The corners of a patch where two coupled sides meet ("top-left", ...)."""
    return [f"{z}-{x}" for z in ("top", "bottom") for x in ("left", "right") if z in p.coupled and x in p.coupled]


def _tab(a, k, beyond):
    a = np.asarray(a, dtype=float)
    k = np.asarray(k)
    ok = (k >= 0) & (k < len(a))
    return np.where(ok, a[np.clip(k, 0, len(a) - 1)], beyond)


@lru_cache(maxsize=None)
def _nu(n: int, r: int, q: int, below: int):
    d = n / r
    pts = [-p for p in lattice_stencil(-d, q, top=below)]
    return tuple((pt, w) for pt, w in zip(pts, lagrange(d, pts)) if abs(w) > 1e-15)


@lru_cache(maxsize=None)
def _along(n: int, r: int, qt: int):
    x = n / r
    pts = lattice_stencil(x, qt)
    return tuple((pt, w) for pt, w in zip(pts, lagrange(x, pts)) if abs(w) > 1e-15)


def _kind(t: Tile):
    return (round(t.dx, 12), round(t.dz, 12), t.order)


def _close(a, b, tol):
    return abs(a - b) <= tol


def patch_coupling(tiles, boundary, nb: int = 4, q: int = 5, qt: int = 5) -> Coupling:
    """Couple ``tiles`` of two kinds (tiles of one kind side by side already joined): the coarse
    ones as one array over their bounding box, each fine rectangle on its coupled sides.
    ``boundary`` has the scene's side kinds (``top``, ``bottom``, ``left``, ``right``). A
    ValueError of one sentence for a layout this cannot couple."""
    tiles = list(tiles)
    kinds = sorted({_kind(t) for t in tiles}, key=lambda k: (-max(k[0], k[1]), -k[2]))
    if len(kinds) != 2:
        names = ", ".join(f"'{t.name}' (h = {t.dx:.4g} m, order {t.order})" for t in tiles)
        raise ValueError(f"tiles of {len(kinds)} spacings and orders meet side by side ({names}): a layout that is "
                         f"not a stack of full-width tiles may hold two kinds of tile only, a coarse one and fine "
                         f"rectangles inside it")
    coarse_t = [t for t in tiles if _kind(t) == kinds[0]]
    fine_t = [t for t in tiles if _kind(t) == kinds[1]]
    H, h = coarse_t[0].dx, fine_t[0].dx
    if abs(coarse_t[0].dz - H) > 1e-9 * H or abs(fine_t[0].dz - h) > 1e-9 * h:
        raise ValueError(f"tiles '{coarse_t[0].name}' and '{fine_t[0].name}' have dx ≠ dz: a patch layout needs "
                         f"square cells")
    r = int(round(H / h))
    Oc, Of = coarse_t[0].order, fine_t[0].order
    if len({t.time_order for t in coarse_t}) > 1:
        names = ", ".join(f"'{t.name}' ({t.time_order})" for t in coarse_t)
        raise ValueError(f"the coarse tiles {names} have different time orders: they run as one array, so give "
                         f"them one time_order")
    tol = 1e-9 * H
    x0, x1 = min(t.x[0] for t in tiles), max(t.x[1] for t in tiles)
    z0, z1 = min(t.z[0] for t in tiles), max(t.z[1] for t in tiles)
    cx0, cx1 = min(t.x[0] for t in coarse_t), max(t.x[1] for t in coarse_t)
    cz0, cz1 = min(t.z[0] for t in coarse_t), max(t.z[1] for t in coarse_t)
    on = {"left": lambda a: _close(a, x0, tol), "right": lambda a: _close(a, x1, tol),
          "top": lambda a: _close(a, z0, tol), "bottom": lambda a: _close(a, z1, tol)}
    cpml = tuple(max((t.pml[k] for t in coarse_t), default=0) for k in range(4))
    C = Tile(extent=((cx0, cx1), (cz0, cz1)), divisions=(int(round((cx1 - cx0) / H)), int(round((cz1 - cz0) / H))),
             order=Oc, name="+".join(t.name for t in coarse_t), pml=cpml, time_order=coarse_t[0].time_order)
    nc = closure(r, Oc, Of, nb, q)
    nbr = len(nc.band)
    need_c, need_f = edge_cells(r, Oc, Of, nb, q)
    rects = sorted(join_runs(fine_t, "z")[0], key=lambda t: (t.x[0], t.z[0]))   # stacked ones joined too
    for a in rects:
        for b in rects:
            if a is not b and a.x[0] <= b.x[1] + tol and b.x[0] <= a.x[1] + tol and a.z[0] <= b.z[1] + tol \
                    and b.z[0] <= a.z[1] + tol:
                raise ValueError(f"fine tiles '{a.name}' and '{b.name}' touch, but together they are not a "
                                 f"rectangle: the interface couples fine rectangles (their corners convex), not a "
                                 f"fine region with a concave corner; make them one rectangle or keep them apart")
    patches = []
    for f in rects:
        ext, coupled = {}, []
        edges = {"left": f.x[0], "right": f.x[1], "top": f.z[0], "bottom": f.z[1]}
        for s in SIDES:
            if on[s](edges[s]):
                continue
            if s in ("left", "right"):
                inside = cx0 - tol <= edges[s] <= cx1 + tol and cz0 - tol <= f.z[0] and f.z[1] <= cz1 + tol
            else:
                inside = cz0 - tol <= edges[s] <= cz1 + tol and cx0 - tol <= f.x[0] and f.x[1] <= cx1 + tol
            if not inside:
                raise ValueError(f"tile '{f.name}' has its {s} side against no coarse tile over its whole length: "
                                 f"each side of a fine rectangle must lie on the scene's boundary or against the "
                                 f"coarse tiles")
            coupled.append(s)
            ext[s] = nbr
        n_need = need_f
        for s in coupled:
            n = f.nz if s in ("top", "bottom") else f.nx
            if n < n_need:
                raise ValueError(f"tile '{f.name}' is {n} cells across its {s} side: its edge with the coarse tiles "
                                 f"needs at least {n_need} of its cells ({n_need * h:.4g} m)")
        I = (int(round((f.x[0] - cx0) / H)), int(round((f.x[1] - cx0) / H)))
        J = (int(round((f.z[0] - cz0) / H)), int(round((f.z[1] - cz0) / H)))
        tile = f.grown(ext, step=h)
        patches.append(Patch(len(patches) + 1, tile, f, I, J, tuple(coupled), ext))
    # the coarse tiles around each patch: its blend must end inside them, and no two patches' maps meet
    reach = need_c         # each patch's blend, weights and maps end within this many coarse cells of it
    for a in patches:
        for s in a.coupled:
            room = {"left": a.I[0], "right": C.nx - a.I[1], "top": a.J[0], "bottom": C.nz - a.J[1]}[s]
            if room < need_c:
                raise ValueError(f"tile '{a.own.name}' leaves {room} coarse cells beyond its {s} side: its edge needs "
                                 f"at least {need_c} ({need_c * H:.4g} m) of the coarse tiles there")
        for b in patches:
            if b.index <= a.index:
                continue
            gap_x = max(b.I[0] - a.I[1], a.I[0] - b.I[1])
            gap_z = max(b.J[0] - a.J[1], a.J[0] - b.J[1])
            if max(gap_x, gap_z) < 2 * reach:
                raise ValueError(f"tiles '{a.own.name}' and '{b.own.name}' are {max(gap_x, gap_z)} coarse cells "
                                 f"apart: their interfaces' blends would meet; keep them at least {2 * reach} cells "
                                 f"({2 * reach * H:.4g} m) apart or join them")
    return _Builder(C, patches, boundary, nc, r, qt, (x0, x1, z0, z1), tol).coupling()


class _Builder:
    """The maps and weights of a coarse array and its patches (see the module docstring)."""

    def __init__(self, C, patches, boundary, nc, r, qt, extent, tol):
        self.C, self.patches, self.nc, self.r, self.qt, self.q = C, patches, nc, r, qt, nc.q
        self.below = nc.below
        x0, x1, z0, z1 = extent
        b = boundary
        kinds = {"top": b.top, "bottom": b.bottom, "left": b.left, "right": b.right}
        edges = {"left": x0, "right": x1, "top": z0, "bottom": z1}

        def sides(t):
            box = {"left": t.x[0], "right": t.x[1], "top": t.z[0], "bottom": t.z[1]}
            return {s: (kinds[s] if abs(box[s] - edges[s]) <= tol else "interface") for s in SIDES}
        self.sides = [sides(C)] + [sides(p.tile) for p in patches]
        self.arrays = [C] + [p.tile for p in patches]
        self._cache = {}
        self._near = {}
        self._zn = [t.z[0] + t.dz * np.arange(t.nz + 1) for t in self.arrays]

    # ---------------------------------------------------------------- values
    def _sign(self, k, s):
        return MIRROR_SIGN[self.sides[k][s]]

    def coarse(self, I, J, mirror=True):
        """Coarse lattice point (I, J) as {(array, row, col): coefficient} (unpadded indices)."""
        key = (0, I, J, mirror)
        if key in self._cache:
            return self._cache[key]
        C, sg = self.C, 1.0
        if mirror:
            I, J, sg = self._mirror(0, I, J, C.nx, C.nz, [s for s in SIDES if self.sides[0][s] != "interface"])
        out = None
        for p in self.patches:
            if p.I[0] <= I <= p.I[1] and p.J[0] <= J <= p.J[1]:
                out = self.fine(p, (I - p.I[0]) * self.r, (J - p.J[0]) * self.r, mirror)
                break
        if out is None:
            if 0 <= I <= C.nx and 0 <= J <= C.nz:
                held = mirror and self._held(0, I, J, C.nx, C.nz)
                out = {} if held else {(0, J, I): 1.0}
            elif mirror:
                raise ValueError(f"the interface reaches beyond the coarse tiles '{C.name}' at node ({I}, {J})")
            else:
                out = {("virtual", 0, J, I): 1.0}
        if sg != 1.0:
            out = {k: sg * v for k, v in out.items()}
        self._cache[key] = out
        return out

    def _mirror(self, k, i, j, nx, nz, sides):
        """(i, j, sign): position (i, j) beyond array k's ``sides`` (its nodes 0..nx, 0..nz)
        folded back into it, as the p ghosts are (odd at a p = 0 side, even at a rigid one)."""
        sg = 1.0
        if "left" in sides and i < 0:
            i, sg = -i, sg * self._sign(k, "left")
        elif "right" in sides and i > nx:
            i, sg = 2 * nx - i, sg * self._sign(k, "right")
        if "top" in sides and j < 0:
            j, sg = -j, sg * self._sign(k, "top")
        elif "bottom" in sides and j > nz:
            j, sg = 2 * nz - j, sg * self._sign(k, "bottom")
        return i, j, sg

    def _held(self, k, i, j, nx, nz):
        s = self.sides[k]
        return ((i == 0 and MIRROR_SIGN[s["left"]] < 0) or (i == nx and MIRROR_SIGN[s["right"]] < 0)
                or (j == 0 and MIRROR_SIGN[s["top"]] < 0) or (j == nz and MIRROR_SIGN[s["bottom"]] < 0))

    def fine(self, p, i, j, mirror=True):
        """Position (i, j) of patch ``p`` in its own nodes' index (0..nx, 0..nz of the rectangle)."""
        key = (p.index, i, j, mirror)
        if key in self._cache:
            return self._cache[key]
        f, sg, k = p.own, 1.0, p.index
        if mirror:
            i, j, sg = self._mirror(k, i, j, f.nx, f.nz, [s for s in SIDES if s not in p.coupled])
        if 0 <= i <= f.nx and 0 <= j <= f.nz:
            held = mirror and self._held(k, i + p.ext.get("left", 0), j + p.ext.get("top", 0), p.tile.nx, p.tile.nz)
            out = {} if held else {(k, j + p.ext.get("top", 0), i + p.ext.get("left", 0)): 1.0}
        elif not mirror and not self._beyond(p, i, j):
            out = {("virtual", k, j, i): 1.0}
        else:
            out = self.band(p, i, j, mirror)
        if sg != 1.0:
            out = {kk: sg * v for kk, v in out.items()}
        self._cache[key] = out
        return out


    def _nu(self, d):
        """Across-side Lagrange at d (coarse units outward) on lattice offsets ≥ −below."""
        return _nu(round(d * self.r), self.r, self.q, self.below)

    def _along(self, x):
        """The ``qt``-point Lagrange along a side at x (coarse units; x·r is a whole number)."""
        return _along(round(x * self.r), self.r, self.qt)

    def _lattice(self, p, s, J, T):
        """Coarse lattice point at outward offset J from side s, tangential coarse index T."""
        return {"top": (T, p.J[0] - J), "bottom": (T, p.J[1] + J), "left": (p.I[0] - J, T),
                "right": (p.I[1] + J, T)}[s]

    def _beyond(self, p, i, j):
        """The coupled sides of patch ``p`` beyond which position (i, j) lies (left or right
        first): one in a straight band, two in a corner block."""
        f = p.own
        return [s for s, d in (("left", -i), ("right", i - f.nx), ("top", -j), ("bottom", j - f.nz))
                if s in p.coupled and d > 0]

    def _straight_side(self, p, i, j):
        """The coupled side beyond which band position (i, j) of patch ``p`` lies, or None in a
        corner block (beyond two)."""
        beyond = self._beyond(p, i, j)
        return beyond[0] if len(beyond) == 1 else None

    def band_terms(self, p, i, j, mirror=True):
        """A band position (i, j) of patch ``p`` as terms: ("lattice", (side, J, t), ν) — the value
        interpolated along ``side`` on its lattice row J at the patch's tangential index t — and
        ("value", {unknown: coefficient}, w) for the patch's own rows and the corner block."""
        f, r = p.own, self.r
        dist = {"left": -i / r, "right": (i - f.nx) / r, "top": -j / r, "bottom": (j - f.nz) / r}
        beyond = self._beyond(p, i, j)
        terms = []
        if len(beyond) == 2:                            # the corner block: the tensor of the two
            sx, sz = beyond
            for a, wa in self._nu(dist[sx]):
                for b, wb in self._nu(dist[sz]):
                    I = p.I[0] - a if sx == "left" else p.I[1] + a
                    J = p.J[0] - b if sz == "top" else p.J[1] + b
                    terms.append(("value", self.coarse(I, J, mirror), wa * wb))
            return terms
        s = beyond[0]
        t = j if _OUT[s][0] == 0 else i                    # the tangential index
        for J, wJ in self._nu(dist[s]):
            if J <= 0:                                      # the patch's own rows at multiples of H
                n = {"top": (i, -J * r), "bottom": (i, f.nz + J * r), "left": (-J * r, j),
                     "right": (f.nx + J * r, j)}[s]
                terms.append(("value", self.fine(p, *n, mirror), wJ))
            else:
                terms.append(("lattice", (s, J, t), wJ))
        return terms

    def lattice_value(self, p, s, J, t, mirror=True):
        """Side ``s``'s lattice row J at the patch's tangential index t: the ``qt``-point Lagrange
        along the side over the coarse nodes of that row."""
        key = ("lattice", p.index, s, J, t, mirror)
        if key not in self._cache:
            out = {}
            base = p.J[0] if _OUT[s][0] == 0 else p.I[0]
            for T, wT in self._along(t / self.r + base):
                for kk, v in self.coarse(*self._lattice(p, s, J, T), mirror).items():
                    out[kk] = out.get(kk, 0.0) + wT * v
            self._cache[key] = out
        return self._cache[key]

    def band(self, p, i, j, mirror=True):
        out = {}
        for kind, what, w in self.band_terms(p, i, j, mirror):
            d = self.lattice_value(p, *what, mirror) if kind == "lattice" else what
            for kk, v in d.items():
                out[kk] = out.get(kk, 0.0) + w * v
        return {kk: v for kk, v in out.items() if abs(v) > 1e-15}

    # ---------------------------------------------------------------- weights
    @staticmethod
    def _across(x_faces, z_faces, axis, face, node):
        """Multiply a side's factors in: ``face`` on the faces normal to it and ``node`` on the
        lines of faces along it (1-D, over the index along the side's normal ``axis``)."""
        if axis == 0:
            x_faces *= face[None, :]
            z_faces *= node[None, :]
        else:
            z_faces *= face[:, None]
            x_faces *= node[:, None]

    def fine_factors(self, p, pad):
        """(x-face, z-face) factors of a patch's extended array: the product over its coupled sides,
        with ``pad`` rows and columns beyond the array on every side (the unbounded domain's)."""
        nc, t = self.nc, p.tile
        own_index = (np.arange(-pad, t.nx + 1 + pad) - p.ext.get("left", 0),     # of each column, row
                     np.arange(-pad, t.nz + 1 + pad) - p.ext.get("top", 0))
        fx = np.ones((len(own_index[1]), len(own_index[0]) - 1))
        fz = np.ones((len(own_index[1]) - 1, len(own_index[0])))
        line = {"top": 0, "bottom": p.own.nz, "left": 0, "right": p.own.nx}
        for s in p.coupled:
            axis, sg = _OUT[s]
            idx = own_index[axis]
            dn = sg * (2 * idx[:-1] + 1 - 2 * line[s])            # faces normal to it: half cells beyond
            dt = sg * (idx - line[s])                             # lines along it: cells beyond
            self._across(fx, fz, axis, np.where(dn > 0, _tab(nc.thF, (dn - 1) // 2, 0.0), 1.0),
                         np.where(dt > 0, _tab(nc.tauB, dt - 1, 0.0), _tab(nc.tauF, -dt, 1.0)))
        return fx, fz

    def coarse_factors(self, pad):
        """(x-face, z-face) factors of the coarse array: 1 − Π_patches (1 − Π_sides (1 − c_s)), with
        ``pad`` rows and columns beyond the array on every side."""
        nc, C = self.nc, self.C
        index = (np.arange(-pad, C.nx + 1 + pad), np.arange(-pad, C.nz + 1 + pad))
        px = np.ones((len(index[1]), len(index[0]) - 1))
        pz = np.ones((len(index[1]) - 1, len(index[0])))
        for p in self.patches:
            ax, az = np.ones_like(px), np.ones_like(pz)          # the patch's absence Π (1 − c_s)
            line = {"top": p.J[0], "bottom": p.J[1], "left": p.I[0], "right": p.I[1]}
            for s in p.coupled:
                axis, sg = _OUT[s]
                idx = index[axis]
                dn = sg * (2 * idx[:-1] + 1 - 2 * line[s])
                D = sg * (idx - line[s])
                self._across(ax, az, axis, 1.0 - np.where(dn > 0, _tab(nc.thC, (dn - 1) // 2, 1.0), 0.0),
                             1.0 - np.where(D >= 1, _tab(nc.tauC, D - 1, 1.0), 0.0))
            px *= 1.0 - ax
            pz *= 1.0 - az
        return px, pz

    def _z_faces(self, k, fz, pad):
        """The z-faces of array k with a nonzero factor near the patches' coupled sides, from the
        factors ``fz`` padded by ``pad`` beyond the array: (row j of the face j + ½ — below 0 or
        past the last row for the faces beyond the scene's sides —, col i in the array, factor)."""
        t = self.arrays[k]
        M = t.order // 2
        rows = np.arange(fz.shape[0]) - pad                        # face rows, array index
        cols = np.arange(fz.shape[1]) - pad
        if k == 0:
            reach = len(self.nc.WC) + M + 2
            near = np.zeros(fz.shape, dtype=bool)
            for p in self.patches:
                near |= (((rows >= p.J[0] - reach) & (rows < p.J[1] + reach))[:, None]
                         & ((cols >= p.I[0] - reach) & (cols <= p.I[1] + reach))[None, :])
        else:
            p = self.patches[k - 1]
            reach = max(len(self.nc.WF), len(self.nc.tauF)) + M + 2
            near = np.zeros(fz.shape, dtype=bool)
            e = p.ext
            rows = rows - e.get("top", 0)
            cols = cols - e.get("left", 0)
            for s in p.coupled:
                if s == "top":
                    near |= (rows < reach)[:, None]
                elif s == "bottom":
                    near |= (rows >= p.own.nz - reach)[:, None]
                elif s == "left":
                    near |= (cols <= reach)[None, :]
                else:
                    near |= (cols >= p.own.nx - reach)[None, :]
        self._near[k] = near | (fz == 0)
        jj, ii = np.nonzero(near & (fz != 0))
        keep = (ii >= pad) & (ii <= t.nx + pad)                    # faces in the array's columns
        jj, ii = jj[keep], ii[keep]
        return jj - pad, ii - pad, fz[jj, ii]

    def _complete(self, k):
        """[nz1, nx1] bool of array k: every z-face that can reach the node (its 2M faces in its
        column, the padding M being the stencil's reach) was assembled."""
        M = self.arrays[k].order // 2
        near = self._near[k]
        return np.lib.stride_tricks.sliding_window_view(near, 2 * M, axis=0).all(axis=-1)[:, M:near.shape[1] - M]

    def node_weights(self, faces, pads):
        """m₁ᶻ = Σ_f w_f G_fk (z_f − z_k) of every node k, per array [nz1, nx1], over the z-faces near
        the patches (as in an unbounded domain: no mirrors at the scene's sides; 0 where no face
        was assembled): G = D V with D the faces' differences of each array's nodes and V its
        nodes' values in the unknowns (own nodes themselves, band nodes their interpolation)."""
        sizes = [(t.nz + 1) * (t.nx + 1) for t in self.arrays]
        base = np.concatenate([[0], np.cumsum(sizes)])
        gid = lambda k, row, col: base[k] + row * (self.arrays[k].nx + 1) + col
        N = int(base[-1])
        diag = np.ones(N)                             # own nodes: themselves
        vr, vc, vv = [np.arange(N)], [np.arange(N)], [diag]
        for p in self.patches:                        # band nodes: their interpolation
            k = p.index
            for row, col in zip(*np.nonzero(self._band_mask(p))):
                d = self._value(k, int(row), int(col))
                keys = [kk for kk in d if kk[0] != "virtual"]
                diag[gid(k, row, col)] = 0.0
                vr.append(np.full(len(keys), gid(k, row, col)))
                vc.append(np.array([gid(*kk) for kk in keys], dtype=np.int64))
                vv.append(np.array([d[kk] for kk in keys]))
        V = sp.csr_matrix((np.concatenate(vv), (np.concatenate(vr), np.concatenate(vc))), shape=(N, N))
        zall = np.concatenate([np.repeat(self._zn[k], t.nx + 1) for k, t in enumerate(self.arrays)])
        Gw = np.zeros(N)
        Gwz = np.zeros(N)
        for k, fz in enumerate(faces):
            t = self.arrays[k]
            hk = t.dz
            jj, ii, w = self._z_faces(k, fz, pads[k])
            rr, cc, vals = [], [], []
            for m, bm in enumerate(staggered_coefficients(t.order), 1):
                for jn, sg in ((jj + m, 1.0), (jj - m + 1, -1.0)):
                    ok = (jn >= 0) & (jn <= t.nz)
                    rr.append(np.nonzero(ok)[0])
                    cc.append(gid(k, jn[ok], ii[ok]))
                    vals.append(np.full(int(ok.sum()), sg * bm / hk))
            D = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rr), np.concatenate(cc))), shape=(len(jj), N))
            G = (D @ V).tocsc()
            wf = hk * hk * w
            zf = self._zn[k][0] + (jj + 0.5) * hk
            Gw += G.T @ wf
            Gwz += G.T @ (wf * zf)
        m1 = Gwz - zall * Gw
        return [m1[base[k]:base[k + 1]].reshape(t.nz + 1, t.nx + 1) for k, t in enumerate(self.arrays)]

    def _band_mask(self, p):
        e = p.ext
        own = np.zeros((p.tile.nz + 1, p.tile.nx + 1), dtype=bool)
        own[e.get("top", 0):e.get("top", 0) + p.own.nz + 1, e.get("left", 0):e.get("left", 0) + p.own.nx + 1] = True
        return ~own

    def _value(self, k, row, col, mirror=False):
        """Array k's node (row, col) (unpadded, possibly beyond its nodes) as unknowns."""
        if k == 0:
            return self.coarse(col, row, mirror)
        p = self.patches[k - 1]
        return self.fine(p, col - p.ext.get("left", 0), row - p.ext.get("top", 0), mirror)

    # ---------------------------------------------------------------- the coupling
    def coupling(self) -> Coupling:
        pads = [t.order // 2 for t in self.arrays]              # the z-faces' moments see beyond the sides
        padded = [self.coarse_factors(pads[0])] + [self.fine_factors(p, pads[p.index]) for p in self.patches]
        xf = [fx[m:-m, m:-m] for (fx, _), m in zip(padded, pads)]
        zf = [fz[m:-m, m:-m] for (_, fz), m in zip(padded, pads)]
        node = [np.ones((t.nz + 1, t.nx + 1)) for t in self.arrays]
        band = [np.zeros((t.nz + 1, t.nx + 1), dtype=bool) for t in self.arrays]
        dead = [np.zeros((t.nz + 1, t.nx + 1), dtype=bool) for t in self.arrays]
        for p in self.patches:                         # the coarse nodes a patch owns
            dead[0][p.J[0]:p.J[1] + 1, p.I[0]:p.I[1] + 1] = True
            band[p.index] = self._band_mask(p)
        m1 = self.node_weights([fz for _, fz in padded], pads)
        for k, t in enumerate(self.arrays):
            node[k] = np.where(self._complete(k) & (m1[k] != 0.0), -m1[k] / t.dz ** 2, node[k])
        for p in self.patches:                         # the mass floor next to each corner of two coupled sides
            for name in corners(p):
                sz, sx = name.split("-")
                xc = p.own.x[0] if sx == "left" else p.own.x[1]
                zc = p.own.z[0] if sz == "top" else p.own.z[1]
                self._floor(xc, zc, node, band, dead)
        for k in range(len(self.arrays)):
            node[k] = np.where(band[k] | dead[k], 0.0, node[k])
        factors = tuple(TileFactors(z_face=zf[k], x_face=xf[k], node=node[k], band=band[k], dead=dead[k])
                        for k in range(len(self.arrays)))
        n = len(self.arrays)
        buffers = []
        fills, scatters, owners = self._maps(band, n, buffers)              # every band node (the CUDA form)
        rest = self._maps(band, n, buffers, skip=("top", "bottom"))         # the CPU form: with edge_maps
        edge_maps = self._edge_maps(n, buffers)
        own = tuple(~(band[k] | dead[k]) for k in range(len(self.arrays)))
        rows = tuple(slice(0, t.nz + 1) for t in self.arrays)
        return Coupling(tiles=tuple(self.arrays), edges=(), factors=factors, fills=fills, scatters=scatters,
                             own_rows=rows, update_rows=tuple((0, t.nz + 1) for t in self.arrays),
                             buffers=tuple(buffers), own_masks=own,
                             side_kinds=tuple(self.sides), separable=False, patches=tuple(self.patches),
                             gather_owners=owners, edge_maps=tuple(edge_maps), rest=rest)

    def _floor(self, xc, zc, node, band, dead):
        """W = 1 on the unknowns within (M_c + 6) coarse cells of the corner point (xc, zc) whose
        W is below ``MASS_FLOOR`` of their own cell."""
        C = self.C
        reach = (C.order // 2 + 6) * C.dx
        for k, t in enumerate(self.arrays):
            d = np.hypot(t.x_nodes()[None, :] - xc, self._zn[k][:, None] - zc)
            low = (d < reach) & (node[k] < MASS_FLOOR) & ~band[k] & ~dead[k]
            node[k] = np.where(low, 1.0, node[k])

    def _edge_maps(self, n, buffers):
        """The straight band of each patch's coupled top and bottom side as the separable
        ``EdgeMap`` of a stack's edge (kernels/exchange.py's row loops),
        over the patch's whole width: the corner blocks' columns read nothing there (no taps
        along, the fine rows masked), so the fill leaves 0 in them for the corner gathers of
        ``_maps`` to overwrite, and the scatter hands nothing back from them."""
        from warpsonar.coupling.stack import separable_map

        out = []
        jmax, below, r = self.nc.jmax, self.below, self.r
        C = self.C
        sign = {side: MIRROR_SIGN[kind] for side, kind in self.sides[0].items()}
        wc = trapezoid_weights(C.nx + 1, sign["left"], sign["right"])
        for p in self.patches:
            t, k, Mf = p.tile, p.index, p.tile.order // 2
            fs = {side: MIRROR_SIGN[kind] for side, kind in self.sides[k].items()}
            wf = trapezoid_weights(t.nx + 1, fs["left"], fs["right"])
            el = p.ext.get("left", 0)
            for s in ("top", "bottom"):
                if s not in p.coupled:
                    continue
                top = s == "top"
                edge = p.ext.get("top", 0) + (0 if top else p.own.nz)        # the patch's edge row
                crow = [(p.J[0] - J if top else p.J[1] + J) + C.order // 2 for J in range(1, jmax + 1)]
                frow = [(edge + m * r if top else edge - m * r) + Mf for m in range(below + 1)]
                P, mask = [], np.zeros(t.nx + 1)
                for ic in range(t.nx + 1):
                    i = ic - el
                    taps = {}
                    if 0 <= i <= p.own.nx:
                        held = (ic == 0 and fs["left"] < 0) or (ic == t.nx and fs["right"] < 0)
                        mask[ic] = 0.0 if held else 1.0
                        for T, wT in self._along(i / r + p.I[0]):
                            for (_, _, col), v in self.coarse(*self._lattice(p, s, 1, T)).items():
                                taps[col] = taps.get(col, 0.0) + wT * v
                    P.append(taps)
                brow = [(edge - b if top else edge + b) + Mf for b in range(1, len(self.nc.band) + 1)]
                rb, sb = n + len(buffers), n + len(buffers) + 1
                buffers += [(jmax + 1 + below, t.nx + 1)] * 2
                out.append(separable_map(k, 0, rb, sb, crow, np.ones(jmax), frow, P, mask, self.nc.normal, brow,
                                         (t.dx / C.dx) ** 2, wf, wc, C.order // 2))
        return out

    def _maps(self, band, n, buffers, skip=()):
        """The fills and scatters of each patch, through one buffer B per patch (module docstring):

            1. B[R_s(J), t] = Σ_T P_tT C[lattice row J of side s, T]; B[cd, b] = the corner block's
               coarse terms of band node b                                   (source: the coarse array)
            2. B[fp, b] = the patch's own rows in band node b's stencil      (source: the patch)
            3. band_b = Σ_J ν_bJ B[R_s(J), t_b] + B[cd, b] + B[fp, b], and twice that on the other level;

        the scatter is the transpose in reverse order through a buffer S of B's shape (S ← the band's
        divergences, then the coarse array and the patch += through S), with the mass ratio (h/H)² and
        the trapezoid weights of rigid sides: the adjoint in the energy's inner product. ``skip``:
        sides whose straight band (not its corner blocks) a separable map fills instead
        (``_edge_maps``, the CPU form); ``buffers`` grows by the buffers these maps use."""
        fills, scatters, owners = [], [], {"fills": [], "scatters": []}
        tw = []
        for k, t in enumerate(self.arrays):
            sg = {side: MIRROR_SIGN[kind] for side, kind in self.sides[k].items()}
            tw.append(trapezoid_weights(t.nz + 1, sg["top"], sg["bottom"])[:, None]
                      * trapezoid_weights(t.nx + 1, sg["left"], sg["right"])[None, :])
        jmax = self.nc.jmax
        for p in self.patches:
            k, t, M = p.index, p.tile, p.tile.order // 2
            rows, cols = np.nonzero(band[k])
            if skip:
                keep = np.array([self._straight_side(p, c - p.ext.get("left", 0), r - p.ext.get("top", 0)) not in skip
                                 for r, c in zip(rows, cols)], dtype=bool)
                rows, cols = rows[keep], cols[keep]
            if len(rows) == 0:
                continue
            sides = [s for s in p.coupled if s not in skip]
            n_t = {s: (p.own.nz if _OUT[s][0] == 0 else p.own.nx) + 1 for s in sides}
            off = {s: m * jmax for m, s in enumerate(sides)}
            cd, fp = len(sides) * jmax, len(sides) * jmax + 1
            width = max([len(rows)] + list(n_t.values()))
            B, S = n + len(buffers), n + len(buffers) + 1
            buffers += [(fp + 1, width), (fp + 1, width)]
            from_c, from_f, final = {}, {}, {}
            c_adj, f_adj, s_adj = {}, {}, {}

            def enter(target, d, w):
                """d's unknowns into ``target`` (from_c / from_f by array), and their transposes."""
                for (src, sr, sc), v in d.items():
                    if src not in (0, k):
                        raise ValueError(f"the band of tile '{p.own.name}' reads another fine tile")
                    Ms = self.arrays[src].order // 2
                    gather, adj = (from_c, c_adj) if src == 0 else (from_f, f_adj)
                    ent = gather.setdefault(target, {})
                    ent[(sr + Ms, sc + Ms)] = ent.get((sr + Ms, sc + Ms), 0.0) + w * v
                    mass = (t.dx / self.arrays[src].dx) ** 2 / tw[src][sr, sc]
                    a = adj.setdefault((sr + Ms, sc + Ms), {})
                    a[target] = a.get(target, 0.0) + w * v * mass
            for s in sides:                             # 1. the lattice rows along each side
                for J in range(1, jmax + 1):
                    for ti in range(n_t[s]):
                        enter((off[s] + J - 1, ti), self.lattice_value(p, s, J, ti), 1.0)
            for b, (row, col) in enumerate(zip(rows, cols)):
                i, j = col - p.ext.get("left", 0), row - p.ext.get("top", 0)
                tgt = (row + M, col + M)
                fin = final.setdefault(tgt, {})
                for kind, what, w in self.band_terms(p, i, j):
                    if kind == "lattice":
                        s, J, ti = what
                        key = (off[s] + J - 1, ti)
                    else:                       # a term may hold both arrays' nodes: split it by array
                        for part, kk in (({u: v for u, v in what.items() if u[0] == 0}, (cd, b)),
                                         ({u: v for u, v in what.items() if u[0] != 0}, (fp, b))):
                            if part:
                                enter(kk, part, w)
                                fin[kk] = 1.0
                                s_adj.setdefault(kk, {})[tgt] = tw[k][row, col]
                        continue
                    fin[key] = fin.get(key, 0.0) + w
                    s_adj.setdefault(key, {})
                    s_adj[key][tgt] = s_adj[key].get(tgt, 0.0) + w * tw[k][row, col]
            fills += [csr_gather(B, 0, from_c), csr_gather(B, k, from_f), csr_gather(k, B, final, mode="set2")]
            scatters += [csr_gather(S, k, s_adj, mode="set", level="prev"), csr_gather(0, S, c_adj, mode="add", level="prev"),
                         csr_gather(k, S, f_adj, mode="add", level="prev")]
            owners["fills"] += [k, k, k]
            owners["scatters"] += [k, k, k]
        return fills, scatters, owners
