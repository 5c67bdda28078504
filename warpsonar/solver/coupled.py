"""The device state of several coupled tiles and one step of them.

``CoupledTiles`` holds each tile's ``TileStepper`` (built
without a pool of its own), the interface's fill, copy and scatter launches (kernels/exchange.py)
and one ``StepPool`` that runs a whole step:

    1. fill the fine tiles' bands from their coarse neighbours, copy the ghost rows
    2. each tile's own step: receivers, ghost nodes, fluxes, update, absorbing strips, sources
    3. scatter the bands' divergences back to the unknowns they were interpolated from

for both parities prepared once and captured as one graph per worker (no per-tile Python work
per step). The host side (the coupling, the weighted media, Δt) is
warpsonar/coupling/tiled.py.
"""

from __future__ import annotations

import math

import numpy as np

from warpsonar.coupling.tiled import per_node
from warpsonar.solver.memory import DeviceMemory
from warpsonar.solver.stepper import default_threads
from warpsonar.solver.workers import StepPool


#: Whole tiles go to workers when the fullest worker then has at most this much more than the
#: mean load (cells); otherwise every tile's rows are split among all workers.
BALANCE = 1.1


def balance(tiles, workers: int) -> tuple[list[int], bool]:
    """The CPU workers' share of several tiles.

    Whole tiles are dealt to the least-loaded worker, the largest first, when that balances
    within ``BALANCE`` (many tiles: no per-tile split, fewer launches); else tile k is headed by
    worker k mod W and every tile's rows are shared by all workers (one big tile and a thin
    band).

    Parameters
    ----------
    tiles : sequence of Tile
        The arrays.
    workers : int
        W, the CPU workers.

    Returns
    -------
    tuple of (list of int, bool)
        Each tile's head worker, and whether the tiles are split by rows.
    """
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


def coupled_time_step_limit(ts, iterations: int = 400, seed: int = 0) -> float:
    """The largest stable Δt of a ``Simulation``'s coupled operator, 2 / √λ_max of W⁻¹A.

    By power iteration on the solver's own step: from pⁿ = pⁿ⁻¹ = x (unknowns only) one step
    gives pⁿ⁺¹ = x − Δt² W⁻¹A x. Power iteration approaches λ_max from below, so the limit it
    returns is an upper estimate; an interface mode above the tiles' own spectrum is an
    isolated eigenvalue, which it finds within tens of iterations. It uses the simulation up:
    the step clocks are moved past the end (sources silent, nothing recorded), the fields left
    at 0.

    Parameters
    ----------
    ts : Simulation
        A simulation of several tiles in a closed domain (no absorbing side: the layer's damping
        is not part of W⁻¹A).
    iterations : int
        Steps of the power iteration.
    seed : int
        The seed of the random start.

    Returns
    -------
    float
        The estimated limit of Δt (s).

    Raises
    ------
    ValueError
        One tile, or an absorbing side.
    """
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
    """The device state of several coupled tiles and the launches of one step of them.

    Each tile's ``TileStepper`` (built without a pool of its own), the interface exchange's
    fill, copy and scatter launches (kernels/exchange.py) and one ``StepPool`` that runs a whole
    step, for both parities prepared once and captured as one graph per worker (no per-tile
    Python work per step). Built by ``Simulation``.

    Parameters
    ----------
    disc : Discretisation
        A discretisation of several tiles (its scene, tiles and coupling).
    steppers_of : callable
        ``steppers_of(threads=, pool=False, allocate=)``: one ``TileStepper`` per tile.
    device
        The Warp device.
    threads : int, optional
        CPU workers (default ``default_threads`` of all the cells; 1 for the cell form).
    form : str, optional
        ``"rows"`` or ``"cell"`` (default: ``"cell"`` on CUDA, ``"rows"`` on the CPU).
    allocate : bool
        False: the device arrays only planned (``warpsonar.solver.memory``), nothing to run.

    Attributes
    ----------
    steppers : list of TileStepper
        One per tile, in the coupling's order.
    workers : int
        The CPU workers of a step.
    """

    def __init__(self, disc, steppers_of, device, threads: int | None = None, form: str | None = None,
                 allocate: bool = True):
        self.scene, self.coupling, self.device = disc.scene, disc.coupling, device
        self._mem = DeviceMemory(device, allocate)
        self.tiles = disc.tiles
        rows = (form or ("cell" if device.is_cuda else "rows")) != "cell"
        self.workers = (threads or default_threads(disc.cells)) if rows else 1
        self._heads, split = balance(self.tiles, self.workers)
        self.steppers = steppers_of(threads=self.workers if split else 1, pool=False, allocate=allocate)
        for st, fa in zip(self.steppers, self.coupling.factors):
            kt = st.kt.numpy()
            kt[np.broadcast_to(per_node(fa.band), kt.shape)] = 1.0   # the update leaves the band's divergence there
            st.kt.assign(kt)
        self._prepare()

    def _prepare(self):
        from warpsonar.kernels.exchange import edge_kernels, gather_kernels

        dev = self.device
        hk = gather_kernels(self.scene.grid.dtype)
        cpu = self.steppers[0].form != "cell"
        npt = np.float32 if self.scene.grid.dtype == "float32" else np.float64
        T = self.steppers[0].p.dtype
        mem = self._mem
        ia = lambda a: mem.array(np.ascontiguousarray(a, dtype=np.int32), int)
        fa = lambda a: mem.array(np.ascontiguousarray(a).astype(npt), T)
        n = len(self.steppers)
        self._buffers = [mem.zeros(shape, T) for shape in self.coupling.buffers]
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
            mem.load(ek.fill, ek.scatter, ek.copy_rows)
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
                    fills[par].append(mem.launch(ek.fill, 1, [pc, pf, qf, R, *common, *along, *normal]))
                    qc, _ = arrays(em.coarse, "prev", par)
                    qfp, _ = arrays(em.fine, "prev", par)
                    scatters[par].append(mem.launch(ek.scatter, 1, [qc, qfp, S, c.kt, f.kt, *common,
                                                                    *restrict, *normal]))
            for cm in self.coupling.copy_maps:  # same spacing and order: rows copied both ways
                M = self.tiles[cm.target].halo
                for par in (0, 1):
                    dst, _ = arrays(cm.target, "cur", par)
                    src, _ = arrays(cm.source, "cur", par)
                    fills[par].append(mem.launch(ek.copy_rows, 1, [dst, src, cm.dst_row, cm.src_row, cm.rows, M]))
            self._fill_targets += [em.fine for em in cp.edge_maps] + [cm.target for cm in cp.copy_maps]
            if not separable:                   # a patch's scatters all on its head (they meet at its corners)
                self._scatter_owners += [em.fine for em in cp.edge_maps]
        gathers = ()
        if not separable:                       # the gathers: one thread per target node, or on the CPU one loop
            mem.load(*((hk.fill_rows, hk.scatter_rows) if cpu else (hk.fill, hk.scatter)))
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
                    out[par].append(mem.launch(kern, nt, inputs))
        self._fills, self._scatters = fills, scatters
        self.parity = 0
        self._pool = StepPool(self._programs(), dev) if mem.allocate else None

    def _programs(self) -> list:
        """Each worker's phases of one step (``StepPool``). With one
        worker, one phase: the fills, each tile's step, the scatters. With W workers (the CPU
        row form, one fill and one scatter launch per edge) each tile has a head worker
        (``balance``), and its row blocks, when tiles are split, are dealt out from there:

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
        """Every tile's arrays and the interface's maps and buffers (made or planned)."""
        return sum(st.device_bytes() for st in self.steppers) + self.interface_bytes

    @property
    def interface_bytes(self) -> int:
        """The interface's maps and buffers."""
        return self._mem.nbytes

    def close(self):
        """Stop the worker threads of the pool and of every tile."""
        if getattr(self, "_pool", None) is not None:
            self._pool.close()
            self._pool = None
        for st in self.steppers:
            st.close()


def TiledSimulation(scene, layout, **options):
    """Deprecated (warns ``FutureWarning``): ``Simulation(scene, layout, ...)`` runs any layout.

    Parameters
    ----------
    scene, layout
        As for ``Simulation``.
    **options
        ``Simulation``'s other options.

    Returns
    -------
    Simulation
    """
    import warnings

    from warpsonar.solver.simulation import Simulation

    warnings.warn("TiledSimulation(scene, layout, ...) is now Simulation(scene, layout, ...)", FutureWarning,
                  stacklevel=2)
    return Simulation(scene, layout, **options)


__all__ = ["CoupledTiles", "TiledSimulation", "balance", "coupled_time_step_limit"]
