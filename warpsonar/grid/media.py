"""Materials on a tile's grid: bulk modulus at the nodes, buoyancy on the faces, losses (numpy only).

The variable-density operator (kernels/density/) needs, for a tile,

* ``K`` at the nodes: the bulk modulus ρc² (Pa), the unrelaxed one K_U in a lossy medium;
* ``b = 1/ρ`` on the x-faces (j, i+½) and the z-faces (j+½, i) (m³/kg);
* for lossy media, the relaxed moduli K_R φ_l of L standard linear solids at the nodes.

**Where an interface cuts the cells** these are averages over each point's own control cell,
so that the interface sits at its exact position wherever it falls relative to the grid
(Moczo, Kristek, Vavryčuk, Archuleta & Halada 2002; the harmonic mean of ρ across a face is
the classical rule for a face normal to an interface, Tikhonov & Samarskii 1962):

* nodes: 1/K = ⟨1/K⟩ over the cell [x_i ± h/2] × [z_j ± h/2] (harmonic mean);
* z-faces: along each vertical line of the face's cell [x_i ± h/2] × [z_j, z_{j+1}],
  ρ̄ = ⟨ρ⟩ (the arithmetic mean of ρ along the flux: series resistances), then b = ⟨1/ρ̄⟩
  across the lines (parallel conductances);
* x-faces: along each vertical line of [x_i, x_{i+1}] × [z_j ± h/2], b̄ = ⟨1/ρ⟩ (across the
  flux: parallel), then b = 1/⟨1/b̄⟩ along x (series).

For a flat horizontal interface this is exact: the arithmetic mean of ρ on the faces normal to
it, of 1/ρ on the faces along it, the harmonic mean of K at the nodes. Along z every mean is an
exact integral (the seabed, its layers and the objects are intervals on each vertical line);
along x it is the midpoint rule with ``subsamples`` lines per cell. ``averaging = "staircase"``
instead takes each quantity at its own point (node or face centre), for comparison.

**Rigid and pressure-release bodies are staircased at the nodes** (first-order in their
position): a node strictly inside a rigid body (or below a rigid seabed) is decoupled — every
face touching it has b = 0, so the wall lies on the faces nearest the true surface — and the
averages above are taken over the open (non-rigid) part of each line; a node inside a
pressure-release body has K = 0 (p stays 0). (Partly open faces around a full-capacity node
were tried for rigid bodies: such nodes ring at low frequency and leak their energy back only
slowly.)

**Losses** (dB per wavelength, constant over the band: a power law of exponent 1) come from L
standard linear solids with relaxation times spread over the band (the τ-method of Blanch,
Robertsson & Symes 1995): the modulus M(ω) = K_R (1 + Σ_l φ_l iωτ_l / (1 + iωτ_l)), with φ_l
fitted by least squares so that Im M / Re M = 1/Q over the band, and K_R chosen so that the
phase velocity at the reference frequency is the requested sound speed. In time,
p_tt = K_U ∇·(b∇p) − Σ_l ξ_l, with ξ_l' = −ξ_l/τ_l + (K_R φ_l / τ_l) ∇·(b∇p).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.scene import AVERAGINGS

#: 20 log10(e): dB per neper.
DB_PER_NEPER = 20.0 / math.log(10.0)
#: Relaxation mechanisms of a lossy medium and the band they cover (fractions of the top frequency).
MECHANISMS = 3
BAND = (0.1, 1.25)


# --------------------------------------------------------------------------- losses

@dataclass(frozen=True)
class Relaxation:
    """L standard linear solids: relaxation times τ_l (s) and strengths φ_l, M = K_R m(ω)."""

    taus: np.ndarray
    phis: np.ndarray
    band: tuple[float, float]           # Hz

    def modulus_factor(self, f) -> np.ndarray:
        """m(ω) = M / K_R = 1 + Σ φ_l iωτ_l / (1 + iωτ_l) at frequencies ``f`` (Hz)."""
        w = 2 * np.pi * np.asarray(f, dtype=float)[..., None]
        return 1 + np.sum(self.phis * 1j * w * self.taus / (1 + 1j * w * self.taus), axis=-1)

    @property
    def unrelaxed_factor(self) -> float:
        """K_U / K_R = 1 + Σ φ_l (the modulus at infinite frequency)."""
        return float(1 + self.phis.sum())


def loss_tangent(db_per_wavelength: float) -> float:
    """1/Q = tan δ of a medium losing ``db_per_wavelength`` dB per wavelength:
    k ∝ M^{−½}, so Im k / Re k = tan(δ/2) = A / (2π · 20 log10 e)."""
    return math.tan(2 * math.atan(db_per_wavelength / (2 * math.pi * DB_PER_NEPER)))


#: The fit reaches this factor beyond each end of the band: the ripple at the band's edges
#: falls from 3–4 % to 1.3–1.6 % (three mechanisms, one decade).
FIT_MARGIN = 1.3


def constant_q(db_per_wavelength: float, band: tuple[float, float], mechanisms: int = MECHANISMS) -> Relaxation:
    """Relaxation times log-spaced over ``band`` (Hz, widened by ``FIT_MARGIN`` at each end)
    and strengths fitted (least squares, 64 log-spaced frequencies) to the constant 1/Q of the
    requested loss."""
    f1, f2 = band[0] / FIT_MARGIN, band[1] * FIT_MARGIN
    inv_q = loss_tangent(db_per_wavelength)
    taus = 1 / (2 * np.pi * np.geomspace(f1, f2, mechanisms))
    w = 2 * np.pi * np.geomspace(f1, f2, 64)[:, None]
    wt = w * taus
    # Im m − (1/Q) Re m = 0, linear in φ: Σ φ_l (ωτ − (1/Q) ω²τ²) / (1 + ω²τ²) = 1/Q
    a = (wt - inv_q * wt ** 2) / (1 + wt ** 2)
    phis, *_ = np.linalg.lstsq(a, np.full(len(w), inv_q), rcond=None)
    return Relaxation(taus=taus, phis=phis, band=(float(band[0]), float(band[1])))


def attenuation_db_per_wavelength(relax: Relaxation, f) -> np.ndarray:
    """The loss (dB per wavelength) that the mechanisms give at frequencies ``f``."""
    m = relax.modulus_factor(f)
    k = 1 / np.sqrt(m)                           # ∝ wavenumber
    return DB_PER_NEPER * 2 * np.pi * np.abs(k.imag) / k.real


def relaxed_modulus(density: float, sound_speed: float, relax: Relaxation, f_ref: float) -> float:
    """K_R such that the phase velocity at ``f_ref`` is ``sound_speed``: c_p = 1 / Re √(ρ/M)."""
    m = complex(relax.modulus_factor(f_ref))
    return density * sound_speed ** 2 * (1 / m ** 0.5).real ** 2


# --------------------------------------------------------------------------- materials

@dataclass(frozen=True)
class GridMaterial:
    """One material as the grid sees it: K_U (Pa), 1/ρ (m³/kg, 0 = rigid), K_R φ_l (Pa),
    whether p is held at 0 in it (pressure release)."""

    k_unrelaxed: float
    buoyancy: float
    weights: tuple[float, ...]
    released: bool = False
    rigid: bool = False

    @property
    def density(self) -> float:
        return math.inf if self.buoyancy == 0 else 1 / self.buoyancy


def grid_material(material, relax: Relaxation | None, f_ref: float, water_density: float) -> GridMaterial:
    """A scene material (a ``Fluid``, "rigid" or "pressure-release")."""
    L = 0 if relax is None else len(relax.taus)
    if material == "rigid":
        return GridMaterial(0.0, 0.0, (0.0,) * L, rigid=True)
    if material == "pressure-release":
        return GridMaterial(0.0, 1 / water_density, (0.0,) * L, released=True)
    rho, c, att = float(material.density), float(material.sound_speed), float(material.attenuation)
    if att > 0 and relax is not None:
        lossy = constant_q(att, relax.band, len(relax.taus))
        kr = relaxed_modulus(rho, c, lossy, f_ref)
        return GridMaterial(kr * lossy.unrelaxed_factor, 1 / rho, tuple(kr * lossy.phis))
    return GridMaterial(rho * c * c, 1 / rho, (0.0,) * L)


@dataclass(frozen=True)
class MediumGrid:
    """The material arrays of one tile (rows z, columns x), see the module docstring."""

    k_unrelaxed: np.ndarray            # [nz1, nx1] Pa (water: ρ_w c(x, z)²)
    bx: np.ndarray                     # [nz1, nx1 − 1] m³/kg
    bz: np.ndarray                     # [nz1 − 1, nx1] m³/kg
    weights: np.ndarray | None         # [L, nz1, nx1] Pa, K_R φ_l (None: lossless)
    taus: np.ndarray                   # [L] s
    averaging: str
    x_reach: np.ndarray | None = None  # [nz1, nx1 − 1] half-stencil width of each x-face (rigid bodies)
    z_reach: np.ndarray | None = None  # [nz1 − 1, nx1]

    @property
    def mechanisms(self) -> int:
        return 0 if self.weights is None else self.weights.shape[0]

    def speed_bound(self, order: int) -> tuple[np.ndarray, np.ndarray]:
        """Per node, the speeds (c_x, c_z) of the weighted Gershgorin bound of the operator
        K D⁻(b D⁺): its largest eigenvalue is at most max (2B)² (c_x²/Δx² + c_z²/Δz²) with
        B = Σ|β_m| and c_x² = K Σ_m |β_m| (b_{i+m−½} + b_{i−m+½}) / (2B). Equal to c in a
        uniform medium (so the limit is then the staggered CFL limit)."""
        beta = np.abs(staggered_coefficients(order))
        B = beta.sum()
        M = len(beta)
        K = self.k_unrelaxed

        def along(b, axis):
            pad = [(0, 0), (0, 0)]
            pad[axis] = (M, M)
            bp = np.pad(b, pad, mode="symmetric")    # ghost faces mirror the inner ones
            n = K.shape[axis]
            acc = np.zeros_like(K)
            for m, w in enumerate(beta, 1):
                plus = np.take(bp, np.arange(n) + M + m - 1, axis=axis)
                minus = np.take(bp, np.arange(n) + M - m, axis=axis)
                acc += w * (plus + minus)
            return K * acc / (2 * B)

        return np.sqrt(along(self.bx, 1)), np.sqrt(along(self.bz, 0))

    def max_time_step(self, order: int, spacings: tuple[float, float], node_weights=None) -> float:
        """Largest stable Δt of the leapfrog with this medium (the bound of ``speed_bound``).

        ``node_weights`` W (a tile of a tiled run, whose K here is K/W, warpsonar/coupling/tiled.py): the
        Gershgorin bound of the similar matrix W^{1/2} L W^{−1/2} instead, whose row sums are
        (K_i/√W_i) Σ_j |A_ij| / √W_j with A = D⁻(b D⁺) — so that one light row among unit ones
        (the interface's W < 1 on a fine row that the band reads) does not set the bound as if
        all its neighbours were as light. Equal to the bound above where W = 1; nodes that are
        not unknowns (W = 0: K = 0 there) count with weight 1 as neighbours. Both are bounds, so
        the larger of the two steps is returned."""
        cx, cz = self.speed_bound(order)
        B = float(np.abs(staggered_coefficients(order)).sum())
        lam = (2 * B) ** 2 * np.max(cx ** 2 / spacings[0] ** 2 + cz ** 2 / spacings[1] ** 2)
        plain = 2.0 / math.sqrt(lam)
        if node_weights is None:
            return plain
        W = np.broadcast_to(np.asarray(node_weights, dtype=float), self.k_unrelaxed.shape)
        inv = np.where(W > 0, 1.0 / np.sqrt(np.where(W > 0, W, 1.0)), 1.0)
        beta = np.abs(staggered_coefficients(order))
        M = len(beta)

        def row_sums(b, axis, h):
            """Σ_f |G_fi| b_f Σ_j |G_fj| / √W_j along one axis, per node."""
            pad = [(0, 0), (0, 0)]
            pad[axis] = (M, M)
            sp_ = np.pad(inv, pad, mode="symmetric")
            nf = b.shape[axis]
            g = np.zeros_like(b)
            for m, w in enumerate(beta, 1):
                g += w * (np.take(sp_, np.arange(nf) + M + m, axis=axis) + np.take(sp_, np.arange(nf) + M - m + 1,
                                                                                   axis=axis))
            gb = np.pad(b * g, pad, mode="symmetric")
            n = inv.shape[axis]
            acc = np.zeros_like(inv)
            for m, w in enumerate(beta, 1):
                acc += w * (np.take(gb, np.arange(n) + M + m - 1, axis=axis)
                            + np.take(gb, np.arange(n) + M - m, axis=axis))
            return acc / h ** 2

        rows = row_sums(self.bx, 1, spacings[0]) + row_sums(self.bz, 0, spacings[1])
        lam = np.max(self.k_unrelaxed * np.sqrt(W) * rows)
        return max(plain, 2.0 / math.sqrt(lam))

class _Column:
    """The materials along vertical lines at abscissae X: regions of the seabed stack (water,
    layers, half-space) between depth boundaries, and objects as z-intervals."""

    def __init__(self, scene, X: np.ndarray, domain_x: tuple[float, float]):
        Xc = np.clip(X, *domain_x)               # materials extend unchanged into side layers
        sb = scene.seabed
        if sb is None:
            self.bounds = np.empty((0, len(X)))
        else:
            self.bounds = np.asarray(sb.boundaries(Xc), dtype=float).reshape(-1, len(X))
        self.objects = []
        for ob in getattr(scene, "objects", ()):
            iv = np.asarray(ob.z_intervals(Xc), dtype=float)
            if np.isfinite(iv).any():
                self.objects.append((ob, iv))

    def region_lengths(self, za: np.ndarray, zb: np.ndarray) -> np.ndarray:
        """[n_regions, nz, nX]: length of [za, zb] (per row) in each stack region on each line."""
        n = self.bounds.shape[0]
        lo = [np.full(self.bounds.shape[1:], -np.inf)] + list(self.bounds)
        hi = list(self.bounds) + [np.full(self.bounds.shape[1:], np.inf)]
        za, zb = za[:, None], zb[:, None]
        return np.stack([np.clip(np.minimum(zb, hi[k][None]) - np.maximum(za, lo[k][None]), 0, None)
                         for k in range(n + 1)])

    def object_lengths(self, iv: np.ndarray, za: np.ndarray, zb: np.ndarray) -> np.ndarray:
        """[n_regions, nz, nX]: length of [za, zb] ∩ object ∩ each stack region."""
        n = self.bounds.shape[0]
        lo = [np.full(self.bounds.shape[1:], -np.inf)] + list(self.bounds)
        hi = list(self.bounds) + [np.full(self.bounds.shape[1:], np.inf)]
        za, zb = za[:, None], zb[:, None]
        out = np.zeros((n + 1, za.shape[0], iv.shape[2]))
        for z0, z1 in iv:                         # each interval of the object on the line
            ok = np.isfinite(z0) & np.isfinite(z1)
            a, b = np.where(ok, z0, 0.0)[None], np.where(ok, z1, 0.0)[None]
            for k in range(n + 1):
                top = np.maximum(np.maximum(za, lo[k][None]), a)
                bot = np.minimum(np.minimum(zb, hi[k][None]), b)
                out[k] += np.where(ok[None], np.clip(bot - top, 0, None), 0.0)
        return out


def scene_materials(scene) -> tuple[tuple, tuple]:
    """(the seabed's materials from the top down, the objects' materials) as the grid lays them:
    ``Fluid``s, or "rigid" / "pressure-release" for a seabed of that kind and such objects."""
    sb = scene.seabed
    stack = sb.materials() if sb is not None and sb.is_fluid else ()
    if sb is not None and not sb.is_fluid:
        stack = (sb.kind,)                            # "rigid" or "pressure-release" below it
    return stack, tuple(ob.material for ob in getattr(scene, "objects", ()))


def is_lossy(scene) -> bool:
    """Whether any material of the scene attenuates (then every lossy material shares
    ``MECHANISMS`` relaxation mechanisms)."""
    stack, objs = scene_materials(scene)
    return any(getattr(m, "attenuation", 0) > 0 for m in stack + objs)


def medium_grid(scene, tile, f_ref: float | None = None, band: tuple[float, float] | None = None,
                averaging: str = "harmonic", subsamples: int = 8) -> MediumGrid:
    """The material arrays of ``tile`` for ``scene`` (water, seabed stack, objects)."""
    if averaging not in AVERAGINGS:
        raise ValueError(f"averaging = {averaging!r} must be one of {', '.join(AVERAGINGS)}")
    f_top = scene.max_frequency()
    if f_ref is None:
        f_ref = max(s.signal.peak_frequency() for s in scene.sources)
    band = band or (BAND[0] * f_top, BAND[1] * f_top)
    stack, objs = scene_materials(scene)
    lossy = is_lossy(scene)
    relax = None
    if lossy:
        relax = constant_q(0.0, band)             # the shared relaxation times of every lossy material
    rho_w = float(scene.water.density)
    mats = [grid_material(m, relax, f_ref, rho_w) for m in stack]
    omats = [grid_material(m, relax, f_ref, rho_w) for m in objs]
    L = 0 if relax is None else MECHANISMS
    xn, zn = tile.x_nodes(), tile.z_nodes()
    nz1, nx1 = len(zn), len(xn)
    ssp = scene.water.sound_speed
    c_w = np.broadcast_to(np.asarray(ssp.bounds()[1] if ssp.is_uniform else ssp.sample(xn, zn), dtype=float),
                          (nz1, nx1))
    k_w = rho_w * c_w ** 2
    dom_x = scene.domain.x
    h_x, h_z = tile.dx, tile.dz
    s = 1 if averaging == "staircase" else max(1, int(subsamples))

    def props(m: GridMaterial | None, kw) -> _Props:
        if m is None:                                  # the water: K varies per node
            return _Props(1 / kw, rho_w, 1 / rho_w, (0.0,) * L, True)
        active = not (m.rigid or m.released)
        return _Props(1 / m.k_unrelaxed if active else 0.0, np.inf if m.rigid else 1 / m.buoyancy,
                      m.buoyancy, m.weights, active)

    objects = tuple(getattr(scene, "objects", ()))

    def integrate(X, za, zb, what, kw_rows):
        """∫ over [za, zb] along the lines at X of a material property, [nz, nX]."""
        col = _Column(scene, X, dom_x)
        reg = col.region_lengths(za, zb)
        regions = [None] + mats
        total = sum(_value(what, props(m, kw_rows), reg[k]) for k, m in enumerate(regions))
        for ob, iv in col.objects:                     # an object replaces what it covers
            ol = col.object_lengths(iv, za, zb)
            total = total - sum(_value(what, props(m, kw_rows), ol[k]) for k, m in enumerate(regions))
            total = total + _value(what, props(omats[objects.index(ob)], kw_rows), ol.sum(axis=0))
        return total

    def sample_lines(x0, x1, count):
        if s == 1:
            return ((x0 + x1) / 2)[:, None]
        return x0[:, None] + (np.arange(count) + 0.5)[None, :] / count * (x1 - x0)[:, None]

    half = 0.5
    # --- nodes: harmonic K over [x ± h/2] × [z ± h/2], rigid parts left out; weights arithmetic
    if averaging == "staircase":
        za, zb = zn - 1e-9 * h_z, zn + 1e-9 * h_z
    else:
        za, zb = zn - half * h_z, zn + half * h_z
    Xn = sample_lines(xn - half * h_x, xn + half * h_x, s)          # [nx1, s]
    inv_k = np.zeros((nz1, nx1))
    fluid = np.zeros((nz1, nx1))
    w = np.zeros((L, nz1, nx1))
    for q in range(Xn.shape[1]):
        X = Xn[:, q]
        inv_k += integrate(X, za, zb, "inv_k", k_w)
        fluid += integrate(X, za, zb, "fluid", k_w)
        for l in range(L):
            w[l] += integrate(X, za, zb, ("w", l), k_w)
    with np.errstate(divide="ignore", invalid="ignore"):
        K = np.where(inv_k > 0, fluid / np.where(inv_k > 0, inv_k, 1.0), 0.0)
        w = np.where(fluid > 0, w / np.where(fluid > 0, fluid, 1.0), 0.0)
    released = _released_nodes(scene, xn, zn, dom_x)
    K = np.where(released, 0.0, K)
    isolated = (fluid == 0) & ~released             # inside a rigid body: decoupled (b = 0 around)
    K = np.where(isolated, k_w, K)
    w = np.where(released[None] | isolated[None], 0.0, w)

    # --- z-faces: ⟨ρ⟩ along each vertical line of [x_i ± h/2] × [z_j, z_j+1], then ⟨1/ρ̄⟩
    #     (over the open, non-rigid part of each line; a rigid body is staircased below)
    zc = 0.5 * (zn[:-1] + zn[1:])
    kwf = 0.5 * (k_w[:-1] + k_w[1:])
    if averaging == "staircase":
        za, zb = zc - 1e-9 * h_z, zc + 1e-9 * h_z
    else:
        za, zb = zn[:-1], zn[1:]
    bz = np.zeros((nz1 - 1, nx1))
    seen = np.zeros((nz1 - 1, nx1))
    for q in range(Xn.shape[1]):
        open_len = integrate(Xn[:, q], za, zb, "open", kwf)
        rho_sum = integrate(Xn[:, q], za, zb, "rho", kwf)
        ok = open_len > 0
        bz += np.where(ok, open_len / np.where(ok, rho_sum, 1.0), 0.0)
        seen += ok
    bz = np.where(seen > 0, bz / np.maximum(seen, 1), 0.0)

    # --- x-faces: ⟨1/ρ⟩ along each vertical line of [x_i, x_i+1] × [z_j ± h/2], then 1/⟨1/b̄⟩
    if averaging == "staircase":
        za, zb = zn - 1e-9 * h_z, zn + 1e-9 * h_z
    else:
        za, zb = zn - half * h_z, zn + half * h_z
    Xf = sample_lines(xn[:-1], xn[1:], s)
    kwx = 0.5 * (k_w[:, :-1] + k_w[:, 1:])
    inv_bsum = np.zeros((nz1, nx1 - 1))
    seen = np.zeros((nz1, nx1 - 1))
    for q in range(Xf.shape[1]):
        open_len = integrate(Xf[:, q], za, zb, "open", kwx)
        b_sum = integrate(Xf[:, q], za, zb, "b", kwx)
        ok = open_len > 0
        inv_bsum += np.where(ok, open_len / np.where(ok, b_sum, 1.0), 0.0)
        seen += ok
    bx = np.where(seen > 0, seen / np.where(inv_bsum > 0, inv_bsum, 1.0), 0.0)

    # --- rigid bodies, staircased at the nodes: a node strictly inside is decoupled (every face
    #     touching it carries no flux), so the wall lies on the faces nearest the true surface;
    #     (a partly open face around a full-capacity node would ring at low frequency)
    rigid = _rigid_nodes(scene, xn, zn, dom_x)
    x_reach = z_reach = None
    if rigid.any():
        M = tile.order // 2
        x_reach, z_reach = _face_reach(rigid, M, 1), _face_reach(rigid, M, 0)
        bx = np.where(x_reach == 0, 0.0, bx)
        bz = np.where(z_reach == 0, 0.0, bz)
        K = np.where(rigid, 0.0, K)                 # not unknowns: p stays 0, and no face reads it
        if L:
            w = np.where(rigid[None], 0.0, w)
    taus = relax.taus if relax is not None else np.zeros(0)
    return MediumGrid(k_unrelaxed=K, bx=bx, bz=bz, weights=w if L else None, taus=taus, averaging=averaging,
                      x_reach=x_reach, z_reach=z_reach)


def _face_reach(rigid: np.ndarray, M: int, axis: int) -> np.ndarray:
    """Per face along ``axis`` (1: x-faces [nz1, nx1 − 1], 0: z-faces [nz1 − 1, nx1]), the widest
    half-stencil m ≤ M whose nodes f ± (m − ½) are all outside rigid bodies (0: a wall face).
    Beyond the tile's edges the nodes mirror the inner ones."""
    pad = [(0, 0), (0, 0)]
    pad[axis] = (M, M)
    rp = np.pad(rigid, pad, mode="symmetric")
    n = rigid.shape[axis] - 1
    reach = np.zeros(np.take(rigid, np.arange(n), axis=axis).shape, dtype=np.int32)
    ok = np.ones_like(reach, dtype=bool)
    for m in range(1, M + 1):
        lo = np.take(rp, np.arange(n) + M - m + 1, axis=axis)
        hi = np.take(rp, np.arange(n) + M + m, axis=axis)
        ok &= ~lo & ~hi
        reach += ok
    return reach


@dataclass(frozen=True)
class _Props:
    inv_k: object            # 1/K (Pa⁻¹; an array for the water), 0 where not active
    rho: float               # ∞ for a rigid body
    b: float                 # 1/ρ, 0 for a rigid body
    weights: tuple
    active: bool             # neither rigid nor pressure release: K averages over it


def _value(what, prop: _Props, length: np.ndarray):
    """The integral of one property over segments of ``length`` of a material."""
    if what == "inv_k":
        return prop.inv_k * length
    if what == "fluid":
        return length if prop.active else 0.0 * length
    if what == "open":                # length of anything but a rigid body
        return 0.0 * length if prop.rho == np.inf else length
    if what == "rho":                 # over the open part
        return 0.0 * length if prop.rho == np.inf else prop.rho * length
    if what == "b":
        return prop.b * length
    return prop.weights[what[1]] * length


def _rigid_nodes(scene, xn, zn, dom_x) -> np.ndarray:
    """Nodes inside a rigid object, or strictly below a rigid seabed."""
    X, Z = np.meshgrid(np.clip(xn, *dom_x), zn)
    out = np.zeros(X.shape, dtype=bool)
    for ob in getattr(scene, "objects", ()):
        if ob.material == "rigid":
            out |= np.asarray(ob.contains(X, Z), dtype=bool)
    sb = scene.seabed
    if sb is not None and sb.kind == "rigid":
        out |= Z > np.asarray(sb.shape.depth(np.clip(xn, *dom_x)))[None, :]
    return out


def _released_nodes(scene, xn, zn, dom_x) -> np.ndarray:
    """Nodes held at p = 0: inside a pressure-release object, or on/below a pressure-release
    seabed (a staircase)."""
    X, Z = np.meshgrid(np.clip(xn, *dom_x), zn)
    out = np.zeros(X.shape, dtype=bool)
    for ob in getattr(scene, "objects", ()):
        if ob.material == "pressure-release":
            out |= np.asarray(ob.contains(X, Z), dtype=bool)
    sb = scene.seabed
    if sb is not None and sb.kind == "pressure-release":
        out |= Z >= np.asarray(sb.shape.depth(np.clip(xn, *dom_x)))[None, :] - 1e-12
    return out
