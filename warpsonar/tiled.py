"""Several tiles coupled: the interface's host-side design choices and the device state.

A layout of several tiles runs on :class:`~warpsonar.simulation.Simulation` like one tile;
this module holds what only several tiles need. Tiles of one spacing and order side by side
are first joined into one array (:func:`~warpsonar.tiling.join_side_by_side`). Several tiles
form a stack of full-width tiles coupled across their horizontal edges by the
energy-conserving interface of :mod:`warpsonar.interface` (tiles of one spacing and order by a
copy of their rows into each other's ghost rows), or fine rectangles in a coarse array coupled
on their sides and corners (:mod:`warpsonar.patches`); every tile uses the variable-density
(flux) operator, the coupling's weights folded into its face and node coefficients. One step
of :class:`CoupledTiles`:

    1. fill the fine tiles' bands from their coarse neighbours, copy the ghost rows (kernels/halo.py)
    2. each tile's own step: receivers, ghost nodes, fluxes, update, absorbing strips, sources
    3. scatter the bands' divergences back to the unknowns they were interpolated from

The time step is ``courant`` × the smallest of the tiles' own limits (their weighted
operators' bounds with the interface's node weights, media.py), and a tiled run takes
``courant`` ≤ :data:`COUPLING_MARGIN`: the coupled operator's own limit, measured by
:func:`coupled_time_step_limit`, lies above that smallest bound in every layout measured
(docs/tiles.md), and the margin keeps it so for the layouts not measured.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import warp as wp

from .errors import SceneError
from .interpolation import point_stencil
from .stepper import default_threads
from .workers import StepPool

log = logging.getLogger("warpsonar")

#: The largest ``courant`` a tiled run takes: Δt at most this fraction of the smallest of the
#: tiles' own bounds. The coupled operator's measured limit lies above that bound (by 0.06–5.8 %,
#: :func:`coupled_time_step_limit`); the margin covers the layouts and media not measured.
COUPLING_MARGIN = 0.9


def tiled_courant(courant: float, allow_unstable: bool = False) -> float:
    """``courant`` if a layout of several tiles may take it (in (0, :data:`COUPLING_MARGIN`]; any
    positive value with ``allow_unstable``), else a SceneError of one sentence."""
    if not 0 < courant <= (math.inf if allow_unstable else COUPLING_MARGIN):
        raise SceneError(f"grid.courant = {courant:g} must be in (0, {COUPLING_MARGIN:g}] for a layout of several "
                         f"tiles (the margin kept below the tiles' own stability bound)")
    return courant


def couple(scene, tiles):
    """The :class:`~warpsonar.interface.StackCoupling` of resolved ``tiles`` for ``scene`` (tiles
    of one kind side by side already joined: :func:`~warpsonar.tiling.join_side_by_side`): a
    stack of full-width tiles, else fine rectangles in a coarse array (:mod:`warpsonar.patches`);
    or a SceneError of one sentence for a layout the interface cannot couple."""
    from .interface import is_stack, stack_coupling
    from .patches import patch_coupling

    b = scene.boundary
    try:
        if not is_stack(tiles):
            return patch_coupling(tiles, b)
        return stack_coupling(tiles, (b.left, b.right), top_bottom=(b.top, b.bottom))
    except ValueError as exc:
        raise SceneError(str(exc)) from None


def per_node(a) -> np.ndarray:
    """A factor of :class:`~warpsonar.interface.TileFactors` as a 2-D array (a stack's are per row)."""
    a = np.asarray(a)
    return a[:, None] if a.ndim == 1 else a


def physical_media(scene, coupling, averaging: str | None = None) -> list:
    """Per tile of a coupling, its materials as the scene gives them (no interface weights),
    averaged across interfaces by ``averaging`` (default: the scene's ``grid.averaging``)."""
    from .media import medium_grid

    return [medium_grid(scene, t, averaging=averaging or scene.grid.averaging) for t in coupling.tiles]


def correction_regions(scene, coupling, sides, physical=None) -> list:
    """Per tile of a coupling, where its time correction runs (``stepper.correction_region``
    of its physical medium, on the unknowns it owns; None for a tile of time order 2).
    ``physical``: the tiles' :func:`physical_media`, where the caller has them."""
    from .interpolation import MIRROR_SIGN
    from .media import medium_grid
    from .stepper import correction_region

    out = []
    tiles = coupling.tiles
    for k, t in enumerate(tiles):
        if t.time_order != 4:
            out.append(None)
            continue
        signs = [MIRROR_SIGN[getattr(sides[k], s)] for s in ("top", "bottom", "left", "right")]
        copies = (any(e.copy and e.lower == k and tiles[e.upper].time_order == 4 for e in coupling.edges),
                  any(e.copy and e.upper == k and tiles[e.lower].time_order == 4 for e in coupling.edges))
        medium = physical[k] if physical is not None else medium_grid(scene, t, averaging=scene.grid.averaging)
        out.append(correction_region(t, medium, signs, coupling.update_rows[k], owned=coupling.owned(k),
                                     copies=copies))
    return out


def weighted_media(scene, coupling, physical=None):
    """Per tile of a coupling, its materials with the interface's weights folded in (B·θ or
    B·τ on the faces, K/W and the relaxed moduli /W on the unknowns, 0 on band and edge rows),
    and the stable time step of each (before ``courant``; the bound of W^{1/2} L W^{−1/2},
    :meth:`~warpsonar.media.MediumGrid.max_time_step`). ``physical``: the tiles'
    :func:`physical_media`, where the caller has them."""
    from .media import MediumGrid

    media, limits = [], []
    physical = physical if physical is not None else physical_media(scene, coupling)
    for t, fa, m in zip(coupling.tiles, coupling.factors, physical):
        fn = per_node(fa.node)
        live = fn > 0
        node = np.where(live, fn, 1.0)
        K = np.where(live, m.k_unrelaxed / node, 0.0)
        w = None if m.weights is None else np.where(live[None], m.weights / node[None], 0.0)
        m = MediumGrid(k_unrelaxed=K, bx=m.bx * per_node(fa.x_face),
                       bz=m.bz * per_node(fa.z_face), weights=w, taus=m.taus, averaging=m.averaging,
                       x_reach=m.x_reach, z_reach=m.z_reach)
        media.append(m)
        limits.append(m.max_time_step(t.order, t.spacing, node_weights=fn))
    return media, limits


#: Whole tiles go to workers when the fullest worker then has at most this much more than the
#: mean load (cells); otherwise every tile's rows are split among all workers.
BALANCE = 1.1


def balance(tiles, workers: int) -> tuple[list[int], bool]:
    """(each tile's head worker, whether tiles are split by rows): whole tiles dealt to the
    least-loaded worker, the largest first, when that balances within :data:`BALANCE`
    (many tiles: no per-tile split, fewer launches); else tile k is headed by worker k mod W
    and every tile's rows are shared by all workers (one big tile and a thin band)."""
    if workers <= 1:
        return [0] * len(tiles), False
    loads, heads = [0] * workers, [0] * len(tiles)
    for k in sorted(range(len(tiles)), key=lambda k: -tiles[k].cells):
        w = loads.index(min(loads))
        heads[k] = w
        loads[w] += tiles[k].cells
    if max(loads) <= BALANCE * sum(loads) / workers:
        return heads, False
    return [k % workers for k in range(len(tiles))], True


def tile_sides(boundary, n: int, coupling=None) -> list:
    """Each tile's side kinds in a stack of ``n``: the scene's own at the top, bottom, left and
    right of the domain, "interface" between tiles (a patch layout's from its coupling)."""
    if coupling is not None and coupling.side_kinds:
        return [SimpleNamespace(**kinds) for kinds in coupling.side_kinds]
    b = boundary
    return [SimpleNamespace(top=b.top if k == 0 else "interface", bottom=b.bottom if k == n - 1 else "interface",
                            left=b.left, right=b.right) for k in range(n)]


def place(coupling, sides, position, kind: str, what: str, source: bool = False):
    """(tile index, stencil) of the tile that owns a point: the finest whose own rows (band and
    edge rows excluded) hold the whole interpolation stencil (``kind``, else bilinear). A
    ``source``'s weights are also divided by its nodes' interface weights W (W ü = −A u + f)."""
    x, z = position
    cands = []
    for k, t in enumerate(coupling.tiles):
        own = coupling.owned(k)
        rows, cols = np.nonzero(own.any(axis=1))[0], np.nonzero(own.any(axis=0))[0]
        z0, z1 = t.z[0] + rows[0] * t.dz, t.z[0] + rows[-1] * t.dz
        x0, x1 = t.x[0] + cols[0] * t.dx, t.x[0] + cols[-1] * t.dx
        if x0 - 1e-12 <= x <= x1 + 1e-12 and z0 - 1e-12 <= z <= z1 + 1e-12:
            cands.append(k)
    cands.sort(key=lambda k: coupling.tiles[k].dx)              # the finest first
    for interp in (kind, "bilinear"):
        for k in cands:
            own = coupling.owned(k)
            st = point_stencil(coupling.tiles[k], sides[k], x, z, interp, what, source=source)
            if own[st.rows, st.cols].all():
                if source:
                    node = np.broadcast_to(per_node(coupling.factors[k].node), own.shape)
                    st = replace(st, weights=st.weights / node[st.rows, st.cols])
                return k, st
    raise SceneError(f"{what} at ({x:g}, {z:g}) m lies in no tile's own nodes")


def coupled_time_step_limit(ts, iterations: int = 400, seed: int = 0) -> float:
    """The largest stable Δt of a :class:`~warpsonar.simulation.Simulation`'s coupled operator, 2 / √λ_max of
    W⁻¹A, by power iteration on the solver's own step: from pⁿ = pⁿ⁻¹ = x (unknowns only) one
    step gives pⁿ⁺¹ = x − Δt² W⁻¹A x. Power iteration approaches λ_max from below, so the limit
    it returns is an upper estimate; an interface mode above the tiles' own spectrum is an
    isolated eigenvalue, which it finds within tens of iterations. For closed layouts (no
    absorbing side: the layer's damping is not part of W⁻¹A). It uses the simulation up: the
    step clocks are moved past the end (sources silent, nothing recorded), the fields left at 0."""
    b = ts.scene.boundary
    if ts.coupling is None or "absorbing" in (b.top, b.bottom, b.left, b.right):
        raise ValueError("coupled_time_step_limit needs a layout of several tiles in a closed domain")
    masks = []
    for st, fa in zip(ts.steppers, ts.coupling.factors):
        st.clock.fill_(1 << 30)
        m = np.zeros(st.tile.shape)
        m[1:-1, 1:-1] = np.broadcast_to(per_node(fa.node) > 0, m.shape)[1:-1, 1:-1]
        masks.append(m)
    rng = np.random.default_rng(seed)
    x = [rng.standard_normal(m.shape) * m for m in masks]
    lam = 0.0
    for _ in range(iterations):
        norm = math.sqrt(sum(float((a * a).sum()) for a in x))
        x = [a / norm for a in x]
        for st, a in zip(ts.steppers, x):
            st.set_fields(a, a)
        ts.step()
        x = [(a - st.pressure()) / ts.dt ** 2 * m for st, a, m in zip(ts.steppers, x, masks)]
        lam = math.sqrt(sum(float((a * a).sum()) for a in x))
    for st, m in zip(ts.steppers, masks):
        st.set_fields(0 * m, 0 * m)
    return 2.0 / math.sqrt(lam)


class CoupledTiles:
    """The device state of several coupled tiles: each tile's :class:`~warpsonar.stepper.TileStepper`
    (built without a pool of its own), the interface's fill, copy and scatter launches
    (kernels/halo.py) and one :class:`~warpsonar.workers.StepPool` that runs a whole step, for both
    parities prepared once and captured as one graph per worker (no per-tile Python work per
    step). ``threads``: CPU workers (default :func:`~warpsonar.stepper.default_threads` of all
    the cells). Built by :class:`~warpsonar.simulation.Simulation` from a
    :class:`~warpsonar.discretisation.Discretisation` of several tiles."""

    def __init__(self, disc, steppers_of, device, threads: int | None = None, form: str | None = None):
        self.scene, self.coupling, self.device = disc.scene, disc.coupling, device
        self.tiles = disc.tiles
        rows = (form or ("cell" if device.is_cuda else "rows")) != "cell"
        self.workers = (threads or default_threads(disc.cells)) if rows else 1
        self._heads, split = balance(self.tiles, self.workers)
        self.steppers = steppers_of(threads=self.workers if split else 1, pool=False)
        for st, fa in zip(self.steppers, self.coupling.factors):
            kt = st.kt.numpy()
            kt[np.broadcast_to(per_node(fa.band), kt.shape)] = 1.0   # the update leaves the band's divergence there
            st.kt.assign(kt)
        self._prepare()

    def _prepare(self):
        from .kernels.halo import edge_kernels, halo_kernels

        dev = self.device
        hk = halo_kernels(self.scene.grid.dtype)
        cpu = self.steppers[0].form != "cell"
        npt = np.float32 if self.scene.grid.dtype == "float32" else np.float64
        T = self.steppers[0].p.dtype
        ia = lambda a: wp.array(np.ascontiguousarray(a, dtype=np.int32), dtype=int, device=dev)
        fa = lambda a: wp.array(np.ascontiguousarray(a).astype(npt), device=dev)
        n = len(self.steppers)
        self._buffers = [wp.zeros(shape, dtype=T, device=dev) for shape in self.coupling.buffers]
        self._maps = []

        def arrays(k, level, par):
            """(the level an index means, the other level) of a tile, or a buffer twice."""
            if k >= n:
                return self._buffers[k - n], self._buffers[k - n]
            st = self.steppers[k]
            cur, prev = (st.p, st.q) if par == 0 else (st.q, st.p)
            return (cur, prev) if level == "cur" else (prev, cur)

        fills, scatters = [[], []], [[], []]
        cp = self.coupling
        separable = cpu and cp.separable        # every map separable (a stack)
        rows_form = cpu and (separable or bool(cp.edge_maps))
        self._fill_targets, self._scatter_owners = [], []    # the tile each fill works for; a patch's scatters
        if rows_form:                           # the separable row form, one launch per edge and pass
            ek = edge_kernels(self.scene.grid.dtype)
            for kern in (ek.fill, ek.scatter, ek.copy_rows):
                kern.module.load(dev, 1)
            for em in self.coupling.edge_maps:
                f, c = self.steppers[em.fine], self.steppers[em.coarse]
                common = [ia(em.coarse_rows), fa(em.coarse_signs), ia(em.fine_rows)]
                normal = [fa(em.normal), ia(em.band_rows), fa(em.fine_mask)]
                along = [ia(em.along_ptr), ia(em.along_cols), fa(em.along_weights)]
                restrict = [ia(em.restrict_ptr), ia(em.restrict_cols), fa(em.restrict_weights)]
                self._maps.append(common + normal + along + restrict)
                R, S = self._buffers[em.r_buffer - n], self._buffers[em.s_buffer - n]
                for par in (0, 1):
                    pc, _ = arrays(em.coarse, "cur", par)
                    pf, qf = arrays(em.fine, "cur", par)
                    fills[par].append(wp.launch(ek.fill, dim=1, inputs=[pc, pf, qf, R, *common, *along, *normal],
                                                device=dev, record_cmd=True))
                    qc, _ = arrays(em.coarse, "prev", par)
                    qfp, _ = arrays(em.fine, "prev", par)
                    scatters[par].append(wp.launch(ek.scatter, dim=1, inputs=[qc, qfp, S, c.kt, f.kt, *common,
                                                                             *restrict, *normal],
                                                   device=dev, record_cmd=True))
            for cm in self.coupling.copy_maps:  # same spacing and order: rows copied both ways
                M = self.tiles[cm.target].halo
                for par in (0, 1):
                    dst, _ = arrays(cm.target, "cur", par)
                    src, _ = arrays(cm.source, "cur", par)
                    fills[par].append(wp.launch(ek.copy_rows, dim=1, inputs=[dst, src, cm.dst_row, cm.src_row,
                                                                           cm.rows, M], device=dev, record_cmd=True))
            self._fill_targets += [em.fine for em in cp.edge_maps] + [cm.target for cm in cp.copy_maps]
            if not separable:                   # a patch's scatters all on its head (they meet at its corners)
                self._scatter_owners += [em.fine for em in cp.edge_maps]
        gathers = ()
        if not separable:                       # the gathers: one thread per target node, or on the CPU one loop
            for kern in ((hk.fill_rows, hk.scatter_rows) if cpu else (hk.fill, hk.scatter)):
                kern.module.load(dev, 1 if dev.is_cpu else 256)
            if rows_form and cp.rest:           # the gathers the separable maps leave
                g_fills, g_scatters, owners = cp.rest
            else:
                g_fills, g_scatters = cp.fills, cp.scatters
                owners = cp.gather_owners or {"fills": [g.target for g in g_fills],
                                              "scatters": [g.target for g in g_scatters]}
            gathers = (("fills", g_fills, fills), ("scatters", g_scatters, scatters))
        for name, group, out in gathers:
            for gth, owner in zip(group, owners[name]):
                if len(gth.rows) == 0:
                    continue
                (self._fill_targets if name == "fills" else self._scatter_owners).append(owner)
                weights = gth.weights
                if gth.mode == "add" and gth.target < n:      # × Kt of the target: its update's own factor
                    kt = self.steppers[gth.target].kt.numpy()
                    M = self.tiles[gth.target].halo
                    weights = np.repeat(kt[gth.rows - M, gth.cols - M], np.diff(gth.ptr)) * weights
                maps = [ia(gth.rows), ia(gth.cols), ia(gth.ptr), ia(gth.src_rows), ia(gth.src_cols), fa(weights)]
                self._maps.append(maps)
                nt = 1 if cpu else len(gth.rows)
                for par in (0, 1):
                    tgt, other = arrays(gth.target, gth.level, par)
                    src, _ = arrays(gth.source, gth.level, par)
                    if gth.mode == "add":
                        kern, inputs = (hk.scatter_rows if cpu else hk.scatter), [tgt, *maps, src]
                    else:
                        kern, inputs = (hk.fill_rows if cpu else hk.fill), [tgt, other, *maps, src, 0,
                                                                             int(gth.mode == "set2")]
                    out[par].append(wp.launch(kern, dim=nt, inputs=inputs, device=dev, record_cmd=True))
        self._fills, self._scatters = fills, scatters
        self.parity = 0
        self._pool = StepPool(self._programs(), dev)

    def _programs(self) -> list:
        """Each worker's phases of one step (:class:`~warpsonar.workers.StepPool`). With one
        worker, one phase: the fills, each tile's step, the scatters. With W workers (the CPU
        row form, one fill and one scatter launch per edge) each tile has a head worker
        (:func:`balance`), and its row bands, when tiles are split, are dealt out from there:

            1. each head: the fills of its tiles' bands, then their receivers and ghost nodes
            2. every worker: its rows of the tiles' fluxes;  3. of their nodes
            4. each head: its tiles' seabed masks, sources and clocks
            5. the scatters (edge e on worker e mod W);  6. none (the next fills read them)

        Each phase reads what another worker wrote only across a barrier, and no two workers
        write one node within a phase (a fill writes its fine tile's band, a scatter its coarse
        tile's rows next to the edge and its fine tile's edge row)."""
        W = self.workers
        if W == 1:
            return [[[list(self._fills[par]) + [x for st in self.steppers for x in st._sequence(par)]
                      + list(self._scatters[par])] for par in (0, 1)]]
        progs = [[[[] for _ in range(6)] for _ in (0, 1)] for _ in range(W)]
        fine = self._fill_targets
        for par in (0, 1):
            for k, st in enumerate(self.steppers):
                for j, pw in enumerate(st.programs):
                    w, ph = (self._heads[k] + j) % W, pw[par]
                    if j == 0:
                        progs[w][par][0] += [f for t, f in zip(fine, self._fills[par]) if t == k] + ph[0]
                        progs[w][par][3] += ph[3]
                    progs[w][par][1] += ph[1]
                    progs[w][par][2] += ph[2]
            for e, sc in enumerate(self._scatters[par]):   # a patch layout's: on the head of the tile written
                progs[self._heads[self._scatter_owners[e]] if self._scatter_owners else e % W][par][4].append(sc)
        return progs

    # ------------------------------------------------------------------ stepping
    def advance(self, steps: int):
        """Advance ``steps`` time steps (one chunk of the worker pool)."""
        self._pool.run(self.parity, steps)
        flip = steps & 1
        for st in self.steppers:
            st.parity ^= flip
        self.parity ^= flip

    def max_abs(self) -> float:
        """max |p| over every tile's own nodes (the bands hold divergences, not pressure)."""
        out = 0.0
        for k, st in enumerate(self.steppers):
            m = float(np.max(np.abs(st.pressure()[self.coupling.owned(k)])))
            if not math.isfinite(m):
                return float("nan")
            out = max(out, m)
        return out

    def pressures(self) -> list[np.ndarray]:
        """pⁿ on each tile's own rows (band and edge rows cropped; a patch layout: the whole
        array, 0 where another tile owns the node)."""
        if self.coupling.own_masks:
            return [np.where(self.coupling.owned(k), st.pressure(), 0.0) for k, st in enumerate(self.steppers)]
        return [st.pressure()[own] for st, own in zip(self.steppers, self.coupling.own_rows)]

    def device_bytes(self) -> int:
        return (sum(st.device_bytes() for st in self.steppers) + sum(a.capacity for m in self._maps for a in m)
                + sum(b.capacity for b in self._buffers))

    def close(self):
        if getattr(self, "_pool", None) is not None:
            self._pool.close()
            self._pool = None
        for st in self.steppers:
            st.close()


def TiledSimulation(scene, layout, **options):
    """Deprecated: :class:`~warpsonar.simulation.Simulation` runs any layout,
    ``Simulation(scene, layout, ...)``."""
    import warnings

    from .simulation import Simulation

    warnings.warn("TiledSimulation(scene, layout, ...) is now Simulation(scene, layout, ...)", FutureWarning,
                  stacklevel=2)
    return Simulation(scene, layout, **options)


__all__ = ["CoupledTiles", "TiledSimulation", "COUPLING_MARGIN", "coupled_time_step_limit", "tiled_courant"]
