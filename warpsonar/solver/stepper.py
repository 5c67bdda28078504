"""Device state of a tile and the launches of one time step, in one place.

A ``TileStepper`` owns a tile's two time levels (``p`` = pⁿ and ``q`` = pⁿ⁻¹, both with
ghost nodes), its sound-speed coefficient (a scalar for a uniform tile, an array otherwise),
the source and receiver operators, the receiver record and the device-side step clock. One call
of ``TileStepper.step`` advances pⁿ → pⁿ⁺¹:

    1. sample the receivers from pⁿ            (record column n − n₀ of the window)
    2. fill the ghost nodes of pⁿ               (mirror sides)
    3. q ← 2pⁿ − pⁿ⁻¹ + (cΔt)² L pⁿ             (interior update, in place in q)
    4. absorbing strips: memory ψ, then q += (cΔt)² (stretched − plain) ∂²p   (CPML, if any)
    5. a pressure-release seabed: q = 0 on and below it (odd mirror if flat) (if any)
    6. q += Δt² s(tₙ) w / (Δx Δz)               (sources, interpolation weights w)
    7. n ← n + 1, swap p and q

All launches are prepared once (``record_cmd``) for both parities of the swap; none of them
changes its arguments or needs a host synchronisation, so a step is cheap to replay: each
worker's share of a step is captured as a graph (Warp's CPU graph, or a CUDA graph) and
replayed by a ``StepPool``. On the CPU the interior update runs as the
vectorised row form, each worker thread on its own block of rows (Warp's CPU launches are
serial; the workers meet between the phases of a step at native barriers).
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import warp as wp

from warpsonar.grid.points import PointStencil
from warpsonar.grid.sides import MIRROR_SIGN
from warpsonar.kernels import warp_dtype
from warpsonar.kernels.boundary import mirror_kernels
from warpsonar.kernels.correction import correction_kernels
from warpsonar.kernels.density import density_kernels
from warpsonar.kernels.mask import seabed_mask_kernels
from warpsonar.kernels.pml import pml_kernels
from warpsonar.kernels.points import point_kernels
from warpsonar.kernels.update import update_kernels
from warpsonar.grid.correction import CorrectionRegion, correction_order, correction_region, wall_nodes
from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.solver.memory import DeviceMemory
from warpsonar.solver.workers import StepPool

log = logging.getLogger("warpsonar")


#: Nodes per CPU thread below which a second thread costs more than it saves (where it pays is
#: measured by benchmarks/bench_workers.py; docs/numerics.md has the figures).
CELLS_PER_THREAD = 50_000


def default_threads(cells: int) -> int:
    """Threads for the CPU update: ``WARPSONAR_THREADS``, else the usable cores that pay.

    Parameters
    ----------
    cells : int
        The nodes the threads share.

    Returns
    -------
    int
        At least 1, and without ``WARPSONAR_THREADS`` at most one per ``CELLS_PER_THREAD``
        nodes.
    """
    env = os.environ.get("WARPSONAR_THREADS")
    if env:
        return max(1, int(env))
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, cells // CELLS_PER_THREAD))


@dataclass
class _Strip:
    """Device arrays of one absorbing side's strip (see kernels/pml.py)."""

    side: str
    axis: str             # "x" (left, right) or "z" (top, bottom)
    start: int            # first node of the strip along its axis
    wall: int             # local index of the outer edge
    n: int
    psi: wp.array
    zeta: wp.array
    coef: tuple           # a, b, inv_kappa, dkappa (device arrays, ordered along the axis)

    @property
    def nbytes(self) -> int:
        return self.psi.capacity + self.zeta.capacity + sum(c.capacity for c in self.coef)


@dataclass(frozen=True)
class SourceOperator:
    """All source entries of a tile: nodes, weights and sampled signals.

    Attributes
    ----------
    stencils : tuple of PointStencil
        Each source's nodes and interpolation weights (the stepper scales them by Δt²/(Δx Δz)).
    signals : ndarray
        [n_sources, ≤ n_samples] s(tₙ) from the first step: the whole run, or its first window
        (``TileStepper.move_window`` brings the next ones).
    abs_sum : ndarray or None
        Σₙ |s(tₙ)| of each source over the whole run, the blow-up check's scale (None: from
        ``signals``).
    """

    stencils: tuple[PointStencil, ...]
    signals: np.ndarray
    abs_sum: np.ndarray | None = None


#: The orders whose variable-density update folds by default where b is constant: those where
#: a whole step measured faster folded (benchmarks/bench_fold.py; docs/media.md has the
#: figures and why orders 6 and 8 gain nothing). ``fold=True`` folds any order.
FOLD_ORDERS = (2, 4)


def _runs(mask: np.ndarray, a: int, b: int):
    """Maximal runs [start, stop) of equal ``mask`` within [a, b), with their value."""
    out, start = [], a
    for k in range(a + 1, b + 1):
        if k == b or mask[k] != mask[start]:
            out.append((start, k, bool(mask[start])))
            start = k
    return out


class TileStepper:
    """A tile's device arrays and the prepared launches of a time step (the module docstring).

    Parameters
    ----------
    tile : Tile
        The tile (its ``time_order`` 4 adds the modified-equation correction where its medium
        allows, ``_correction_plan``).
    boundary
        The kind of each side (``top``, ``bottom``, ``left``, ``right``), which sets its mirror.
    sound_speed : float or ndarray
        c (m/s), one value or [nz + 1, nx + 1] at the nodes (unused with ``medium``).
    dt : float
        The time step (s).
    n_samples : int
        The receiver samples of the run.
    sources : SourceOperator or None
        The sources on this tile.
    receivers : tuple of PointStencil
        The receivers on this tile.
    dtype : str
        "float32" or "float64".
    device : str
        The Warp device.
    threads : int, optional
        CPU workers sharing the update's rows (default ``default_threads``).
    form : str, optional
        ``"rows"`` or ``"cell"`` (default: ``"cell"`` on CUDA, ``"rows"`` on the CPU).
    layers : dict, optional
        The CPML profiles of the absorbing sides, by side (at the nodes).
    seabed_rows : ndarray, optional
        A pressure-release seabed: the first node row on or below it, per node column.
    medium : MediumGrid, optional
        The materials of the variable-density update (None: the constant-density update).
    face_layers : dict, optional
        With ``medium``: the CPML profiles at the faces, by side.
    pool : bool
        False: build the workers' ``programs`` without a pool to run them (a tiled run composes
        its tiles' programs into one pool).
    rows : tuple of int, optional
        The node rows [lo, hi) that hold unknowns (a variable-density tile only); the rows
        outside are a copy edge's ghost rows, which a neighbour fills every step, so the update
        leaves them alone and computes the fluxes only within the stencil's reach of the
        unknowns (default: every row).
    fold : bool, optional
        The variable-density update folds its two passes into one where b is constant
        (``_fold_plan``; None: for the orders in ``FOLD_ORDERS``, True: any order).
    correction : CorrectionRegion, optional
        The time correction's region (``correction_region``) from the physical medium, which a
        tiled run gives since ``medium`` carries the interface's weights (default: from
        ``medium``).
    window : int, optional
        The steps [n₀, n₀ + window) whose receiver samples and source signals the device holds
        (default: the whole run); ``move_window`` moves it.
    allocate : bool
        False: build the stepper without touching the device (a plan). The same code plans
        every array (``warpsonar.solver.memory``), so ``device_bytes`` is what a run allocates,
        and nothing can be stepped.

    Attributes
    ----------
    p, q
        The two time levels with their ghost nodes (pⁿ and pⁿ⁻¹ at even parity).
    parity : int
        Which of ``p`` and ``q`` holds pⁿ (``current``).
    programs : list
        ``programs[worker][parity]``: the phases of recorded launches of a step
        (``_finish_prepare``).
    strips : list
        The absorbing strips' device arrays.

    Raises
    ------
    ValueError
        ``rows`` outside the tile or without ``medium``, a time order 4 without ``medium``, or
        a ``sound_speed`` or ``seabed_rows`` of the wrong shape.
    """

    def __init__(self, tile, boundary, sound_speed, dt: float, n_samples: int,
                 sources: SourceOperator | None, receivers: tuple[PointStencil, ...],
                 dtype: str = "float32", device: str = "cpu", threads: int | None = None,
                 form: str | None = None, layers: dict | None = None, seabed_rows: np.ndarray | None = None,
                 medium=None, face_layers: dict | None = None, pool: bool = True,
                 rows: tuple[int, int] | None = None, fold: bool | None = None,
                 correction: "CorrectionRegion | None" = None, window: int | None = None, allocate: bool = True):
        self.tile, self.dt, self.dtype = tile, dt, dtype
        nz1 = tile.shape[0]
        lo, hi = (0, nz1) if rows is None else (int(rows[0]), int(rows[1]))
        if not 0 <= lo < hi <= nz1 or (rows is not None and medium is None):
            raise ValueError(f"rows = {rows} must be a range [lo, hi) within the tile's {nz1} node rows, "
                             "and only for a variable-density tile")
        self.rows = (lo, hi)
        self._fold_wanted = (tile.order in FOLD_ORDERS) if fold is None else bool(fold)
        if tile.time_order != 2 and medium is None:
            raise ValueError(f"tile '{tile.name}' has time_order {tile.time_order}: the correction runs with the "
                             "variable-density operator only (give the stepper a medium)")
        self._region = correction
        self.medium = medium
        self.device = wp.get_device(device)
        self._mem = DeviceMemory(self.device, allocate)
        self.n_samples = n_samples
        self.window = max(1, min(n_samples, window or n_samples))
        T = warp_dtype(dtype)
        npt = np.float32 if dtype == "float32" else np.float64
        self._np = npt
        dev = self.device
        h = tile.halo
        nz1, nx1 = tile.shape
        uniform = medium is not None or np.isscalar(sound_speed) or np.ndim(sound_speed) == 0
        self.uniform = bool(uniform)
        self.form = form or ("cell" if dev.is_cuda else "rows")
        self.p = self._mem.zeros(tile.padded_shape, T)
        self.q = self._mem.zeros(tile.padded_shape, T)
        if medium is not None:
            self.k2, self.k2_field = npt(0.0), None                        # K Δt² lives in self.kt
        elif uniform:
            self.k2 = npt((float(sound_speed) * dt) ** 2)
            self.k2_field = self._mem.zeros((1, 1), T)          # unused by the kernel
        else:
            c = np.asarray(sound_speed, dtype=np.float64)
            if c.shape != tile.shape:
                raise ValueError(f"sound speed array has shape {c.shape}, the tile has {tile.shape} nodes")
            self.k2 = npt(0.0)
            self.k2_field = self._mem.array(((c * dt) ** 2).astype(npt), T)
        self.clock = self._mem.zeros(1, int)
        self.window_start = self._mem.zeros(1, int)
        signs = [MIRROR_SIGN[boundary.top], MIRROR_SIGN[boundary.bottom],
                 MIRROR_SIGN[boundary.left], MIRROR_SIGN[boundary.right]]
        self._signs = wp.vec4(*signs)
        self._sign_list = tuple(signs)
        self._kernels = update_kernels(tile.order, dtype, self.uniform)
        self._pk = point_kernels(dtype)
        self._mirror = mirror_kernels(h, dtype)

        # sources: flatten the stencils into entries
        scale = dt * dt / (tile.dx * tile.dz)
        if sources is not None and len(sources.stencils):
            rows, cols, w, src = [], [], [], []
            for k, st in enumerate(sources.stencils):
                rows.append(st.rows + h)
                cols.append(st.cols + h)
                w.append(st.weights * scale)
                src.append(np.full(len(st.rows), k, dtype=np.int32))
            self._src_rows = self._mem.array(np.concatenate(rows).astype(np.int32), int)
            self._src_cols = self._mem.array(np.concatenate(cols).astype(np.int32), int)
            self._src_w = self._mem.array(np.concatenate(w).astype(npt), T)
            self._src_id = self._mem.array(np.concatenate(src), int)
            sig = np.zeros((len(sources.stencils), self.window), dtype=npt)
            first = sources.signals[:, :self.window]
            sig[:, :first.shape[1]] = first
            self._signal = self._mem.array(sig, T)
            # the largest amplitude the sources can put into the field (blow-up scale)
            sums = (np.abs(sources.signals).sum(axis=1) if sources.abs_sum is None
                    else np.asarray(sources.abs_sum, dtype=np.float64))
            self.injected_bound = float(sum(np.abs(st.weights).sum() * scale * sums[k]
                                            for k, st in enumerate(sources.stencils)))
        else:
            self._src_rows = None
            self.injected_bound = 0.0

        # receivers: pad every stencil to the same length with zero weights
        kmax = max(len(st.rows) for st in receivers) if receivers else 1
        nrec = max(len(receivers), 1)
        rr = np.full((nrec, kmax), h, dtype=np.int32)
        rc = np.full((nrec, kmax), h, dtype=np.int32)
        rw = np.zeros((nrec, kmax), dtype=npt)
        for k, st in enumerate(receivers):
            rr[k, :len(st.rows)] = st.rows + h
            rc[k, :len(st.rows)] = st.cols + h
            rw[k, :len(st.rows)] = st.weights
        self.n_receivers = len(receivers)
        self._rec_rows = self._mem.array(rr, int)
        self._rec_cols = self._mem.array(rc, int)
        self._rec_w = self._mem.array(rw, T)
        self.record = self._mem.zeros((nrec, self.window), T)
        if medium is not None:
            self._density_arrays(medium, T, npt)
            self.strips = [self._density_strip(side, prof, (face_layers or {})[side], T, npt)
                           for side, prof in (layers or {}).items()]
        else:
            self.strips = [self._strip(side, prof, T, npt) for side, prof in (layers or {}).items()]
        # a pressure-release seabed: the first node row at or below it, per column
        self._seabed = None
        if seabed_rows is not None:
            first = np.clip(np.asarray(seabed_rows, dtype=np.int32), 0, nz1)
            if first.shape != (nx1,):
                raise ValueError(f"seabed_rows needs one row index per node column ({nx1}), got {first.shape}")
            if first.min() < nz1:
                # the odd mirror only for a flat staircase (stable and exact); else p = 0 below
                self.seabed_mirror = int(first.min() == first.max())
                self._seabed = (self._mem.array(first, int), int(first.min()),
                                seabed_mask_kernels(h, dtype))
        self._pmlk = pml_kernels(tile.order, dtype, self.uniform) if self.strips and medium is None else None
        self._max = self._mem.zeros(1, T)
        self._nonfinite = self._mem.zeros(1, int)
        self.parity = 0
        self._pool = None
        self._own_pool = pool
        self._threads = threads or (default_threads(tile.cells) if not dev.is_cuda else 1)
        self._prepare()

    def _strip(self, side, prof, T, npt) -> _Strip:
        """Allocate one absorbing strip: memory arrays only where the layer is."""
        nz1, nx1 = self.tile.shape
        m, n = self.tile.halo, prof.cells
        axis = "x" if side in ("left", "right") else "z"
        inner_first = side in ("right", "bottom")            # profile order = node order
        size = nx1 if axis == "x" else nz1
        start = size - n if inner_first else 0
        wall = n - 1 if inner_first else 0
        order = slice(None) if inner_first else slice(None, None, -1)
        coef = tuple(self._mem.array(np.ascontiguousarray(getattr(prof, k)[order]).astype(npt), T)
                     for k in ("a", "b", "inv_kappa", "dkappa"))
        if axis == "x":
            psi = self._mem.zeros((nz1, n + 2 * m), T)
            zeta = self._mem.zeros((nz1, n), T)
        else:
            psi = self._mem.zeros((n + 2 * m, nx1), T)
            zeta = self._mem.zeros((n, nx1), T)
        return _Strip(side, axis, start, wall, n, psi, zeta, coef)

    def _density_arrays(self, medium, T, npt):
        """Fluxes (with M ghost faces), face buoyancies B = b/h², Kt = Δt² K_U and the relaxation
        memories of a variable-density tile (kernels/density/)."""
        t, dt = self.tile, self.dt
        nz1, nx1 = t.shape
        m = t.halo
        arr = lambda a: self._mem.array(np.ascontiguousarray(a).astype(npt), T)
        self.fx = self._mem.zeros((nz1, nx1 - 1 + 2 * m), T)
        self.fz = self._mem.zeros((nz1 - 1 + 2 * m, nx1), T)
        self.bx = arr(medium.bx / t.dx ** 2)
        self.bz = arr(medium.bz / t.dz ** 2)
        self.kt = arr(medium.k_unrelaxed * dt * dt)
        self.fold_bx = self._mem.zeros(nz1, T)     # per node row: the folded update's B_x, B_z
        self.fold_bz = self._mem.zeros(nz1, T)
        L = medium.mechanisms
        if L:
            decay = np.exp(-dt / medium.taus)
            self.xi = self._mem.zeros((L, nz1, nx1), T)
            self.w_relax = arr(0.5 * (1 - decay)[:, None, None] * medium.weights * dt * dt)
            self.decay = arr(decay)
        else:                                   # 1-element stand-ins, unused by the lossless kernels
            self.xi = self._mem.zeros((1, 1, 1), T)
            self.w_relax = self._mem.zeros((1, 1, 1), T)
            self.decay = self._mem.zeros(1, T)
        self._dk = density_kernels(t.order, self.dtype, L)
        self._walls = self._wall_lists(medium, T, npt) if medium.x_reach is not None else None

    def _wall_lists(self, medium, T, npt) -> dict:
        """Faces with a reduced stencil next to rigid bodies, the nodes whose divergence reads
        them, and the reach of every face in the fluxes' index space (kernels/density/walls.py)."""
        t = self.tile
        M = t.halo
        # ghost faces mirror the inner ones (face −1−k ↔ k), their reach with them
        ox = np.pad(medium.x_reach.astype(np.int32), ((0, 0), (M, M)), mode="symmetric")
        oz = np.pad(medium.z_reach.astype(np.int32), ((M, M), (0, 0)), mode="symmetric")
        faces = [(0, j, i, medium.x_reach[j, i]) for j, i in zip(*np.nonzero(
                    (medium.x_reach < M) & (medium.x_reach > 0)))]
        faces += [(1, j, i, medium.z_reach[j, i]) for j, i in zip(*np.nonzero(
                    (medium.z_reach < M) & (medium.z_reach > 0)))]
        node = wall_nodes(medium, M)
        beta = [staggered_coefficients(2 * m) for m in range(1, M + 1)]
        table = np.zeros((M + 1, M))
        for m in range(1, M + 1):
            table[m, :m] = beta[m - 1]
        ia = lambda a: self._mem.array(np.asarray(a, dtype=np.int32), int)
        fa = np.array(faces, dtype=np.int64).reshape(-1, 4)
        nj, ni = np.nonzero(node)
        return dict(ox=ia(ox), oz=ia(oz), table=self._mem.array(table.astype(npt), T),
                    faces=fa, nodes=np.stack([nj, ni], axis=1), rows={})

    def _wall_launches(self, rec, cur, prev, r0: int, r1: int):
        """The rigid-wall face and node corrections of rows [r0, r1) (none: two empty lists)."""
        W, D = self._walls, self._dk
        if W is None:
            return [], []
        if (r0, r1) not in W["rows"]:           # the index arrays of these rows, made once
            ia = lambda a: self._mem.array(np.ascontiguousarray(a, dtype=np.int32), int)
            fa = W["faces"][(W["faces"][:, 1] >= r0) & (W["faces"][:, 1] < r1)]
            na = W["nodes"][(W["nodes"][:, 0] >= r0) & (W["nodes"][:, 0] < r1)]
            W["rows"][(r0, r1)] = ([ia(fa[:, k]) for k in range(4)] if len(fa) else None,
                                   [ia(na[:, 0]), ia(na[:, 1])] if len(na) else None)
        fa, na = W["rows"][(r0, r1)]
        faces = [rec(D.wall_faces, fa[0].shape[0], [cur, self.fx, self.fz, self.bx, self.bz, *fa, W["table"]])] if fa else []
        nodes = [rec(D.wall_nodes, na[0].shape[0], [self.fx, self.fz, prev, self.kt, self.xi, self.w_relax,
                                                    self.decay, *na, W["ox"], W["oz"], W["table"]])] if na else []
        return faces, nodes

    def _density_strip(self, side, nodes, faces, T, npt) -> _Strip:
        """One absorbing strip of a variable-density tile: ψ on its N faces, ζ on its N nodes."""
        nz1, nx1 = self.tile.shape
        n = nodes.cells
        axis = "x" if side in ("left", "right") else "z"
        inner_first = side in ("right", "bottom")
        size = nx1 if axis == "x" else nz1
        order = slice(None) if inner_first else slice(None, None, -1)
        arr = lambda a: self._mem.array(np.ascontiguousarray(a[order]).astype(npt), T)
        coef = tuple(arr(getattr(p, k)) for p in (faces, nodes) for k in ("a", "b", "inv_kappa"))
        shape = (nz1, n) if axis == "x" else (n, nx1)
        psi = self._mem.zeros(shape, T)
        zeta = self._mem.zeros(shape, T)
        start = size - n if inner_first else 0                  # first node of the strip
        wall = (size - 1 - n) if inner_first else 0             # first face of the strip
        return _Strip(side, axis, start, wall, n, psi, zeta, coef)

    def device_bytes(self) -> int:
        """Every device array of this tile (time levels, coefficients, operators, records,
        layers), as made or planned through its ``DeviceMemory``."""
        return self._mem.nbytes

    @property
    def pml_bytes(self) -> int:
        """Device memory of the absorbing layers' memory variables and coefficients."""
        return sum(s.nbytes for s in self.strips)

    # ------------------------------------------------------------------ launches
    def _prepare(self):
        if self.medium is not None:
            return self._prepare_density()
        tile = self.tile
        nz1, nx1 = tile.shape
        inv = (self._np(1.0 / tile.dx ** 2), self._np(1.0 / tile.dz ** 2))
        K, pk = self._kernels, self._pk
        # load every module before any thread launches: loading one from several threads at once can fail
        pmlk = [getattr(self._pmlk, f) for f in self._pmlk.__dataclass_fields__] if self._pmlk else []
        maskk = list(self._seabed[2]) if self._seabed else []
        for kern in (K.cell, K.rows, self._mirror.cell, self._mirror.sides, *pk.values(), *pmlk, *maskk):
            self._mem.load(kern)
        rec = self._mem.launch
        self._sample, self._fill, self._inject, self._mask = [], [], [], []
        split = self._row_split(nz1, K.block) if self.form == "rows" else [0, nz1]
        nthreads = len(split) - 1
        per_worker = [[None, None] for _ in range(nthreads)]
        for parity, (cur, prev) in enumerate(((self.p, self.q), (self.q, self.p))):
            self._sample.append(rec(pk["sample_receivers"], self.n_receivers,
                                    [cur, self._rec_rows, self._rec_cols, self._rec_w, self.clock, self.window_start,
                                     self.record]))
            args = [cur, prev, self.k2_field, self.k2, *inv]
            if self.form == "cell":
                self._fill.append(rec(self._mirror.cell, (4, tile.halo, max(nz1, nx1)), [cur, self._signs, nz1, nx1]))
                per_worker[0][parity] = [[rec(K.cell, (nz1, nx1), args)] + self._pml_launches(rec, cur, prev, 0, nz1)]
            else:
                self._fill.append(rec(self._mirror.sides, 4, [cur, self._signs, nz1, nx1]))
                for w in range(nthreads):
                    r0, r1 = split[w], split[w + 1]
                    b0, b1 = r0 // K.block, -(-r1 // K.block)
                    per_worker[w][parity] = [[rec(K.rows, b1 - b0, args + [b0, nz1, nx1])]
                                             + self._pml_launches(rec, cur, prev, r0, r1)]
            if self._seabed is not None:           # after the whole update: p = 0 on and mirrored below
                first, row0, (kcell, krows) = self._seabed
                args_m = [prev, first, self.seabed_mirror, row0, nz1, nx1]
                if self.form == "cell":
                    self._mask.append(rec(kcell, (nz1 - row0, nx1), args_m))
                else:
                    self._mask.append(rec(krows, 1, args_m))
            self._record_inject(rec, prev)
        self._finish_prepare(rec, per_worker)

    def _prepare_density(self):
        """The launches of a variable-density step: phase 1 fluxes, strip faces, ghost faces;
        phase 2 nodes and strip nodes (a barrier between them on the CPU)."""
        tile, D = self.tile, self._dk
        nz1, nx1 = tile.shape
        pk = self._pk
        for kern in (*D.all(), self._mirror.cell, self._mirror.sides, *pk.values()):
            self._mem.load(kern)
        rec = self._mem.launch
        self._sample, self._fill, self._inject, self._mask = [], [], [], []
        cell = self.form == "cell"
        lo, hi = self.rows
        M = tile.halo
        self._fold = self._fold_plan()
        self._corr = self._correction_plan()
        roles = self._row_roles()
        split = self._row_split(nz1, D.block, margin=1) if not cell else [lo, hi]
        nthreads = len(split) - 1
        # the fluxes' rows: the faces of the unknowns' divergences, j − M + ½ … j + M − ½
        fsplit = [max(0, lo - M)] + split[1:-1] + [min(nz1, hi + M - 1)]
        per_worker = [[None, None] for _ in range(nthreads)]
        face_sign = [-sg for sg in self._sign_list]                  # flux mirror: −σ of p's
        for parity, (cur, prev) in enumerate(((self.p, self.q), (self.q, self.p))):
            self._sample.append(rec(pk["sample_receivers"], self.n_receivers,
                                    [cur, self._rec_rows, self._rec_cols, self._rec_w, self.clock, self.window_start,
                                     self.record]))
            if cell:
                self._fill.append(rec(self._mirror.cell, (4, M, max(nz1, nx1)), [cur, self._signs, nz1, nx1]))
            else:
                self._fill.append(rec(self._mirror.sides, 4, [cur, self._signs, nz1, nx1]))
            for w in range(nthreads):
                r0, r1 = split[w], split[w + 1]
                f0, f1 = fsplit[w], fsplit[w + 1]
                flux, upd = self._interior_launches(rec, cur, prev, (r0, r1), (f0, f1), roles)
                faces, nodes = [], []
                for st in self.strips:
                    fa, fb, fk, na, nb, nk = st.coef
                    lossy = [self.kt, self.xi, self.w_relax, self.decay, st.zeta, na, nb, nk, st.start]
                    if st.axis == "x" and cell:
                        faces.append(rec(D.psi_x, (r1 - r0, st.n), [cur, self.fx, self.bx, st.psi, fa, fb, fk,
                                                                     st.wall, r0]))
                        nodes.append(rec(D.zeta_x, (r1 - r0, st.n), [self.fx, prev, *lossy, r0]))
                    elif st.axis == "x":
                        faces.append(rec(D.psi_x_rows, 1, [cur, self.fx, self.bx, st.psi, fa, fb, fk, st.wall,
                                                           r0, r1, st.n]))
                        nodes.append(rec(D.zeta_x_rows, 1, [self.fx, prev, *lossy, r0, r1, st.n]))
                    elif r0 <= st.start < r1 and cell:  # a z-strip belongs to the rows' owner
                        faces.append(rec(D.psi_z, (st.n, nx1), [cur, self.fz, self.bz, st.psi, fa, fb, fk,
                                                                st.wall, 0]))
                        nodes.append(rec(D.zeta_z, (st.n, nx1), [self.fz, prev, *lossy, 0]))
                    elif r0 <= st.start < r1:
                        faces.append(rec(D.psi_z_rows, 1, [cur, self.fz, self.bz, st.psi, fa, fb, fk, st.wall, st.n]))
                        nodes.append(rec(D.zeta_z_rows, 1, [self.fz, prev, *lossy, st.n]))
                ghosts = []
                for side, sign in enumerate(face_sign):
                    if sign == 0:
                        continue
                    if side >= 2:
                        ghosts.append(rec(D.ghost_faces, (M, r1 - r0), [self.fx, self.fz, side, self._np(sign),
                                                                        nz1, nx1, r0]))
                    elif (side == 0 and f0 == 0) or (side == 1 and f1 == nz1):
                        ghosts.append(rec(D.ghost_faces, (M, nx1), [self.fx, self.fz, side, self._np(sign),
                                                                    nz1, nx1, 0]))
                wall_f, wall_n = self._wall_launches(rec, cur, prev, f0, f1)
                corr_s, corr_q = self._correction_launches(rec, cur, prev, r0, r1)
                per_worker[w][parity] = [flux + faces + wall_f + ghosts + corr_s, upd + nodes + wall_n + corr_q]
            self._record_inject(rec, prev)
        self._finish_prepare(rec, per_worker)

    def _fold_plan(self):
        """Where the folded update replaces the two passes (None: nowhere): node rows whose
        divergence reads only faces of one buoyancy (B_x = bx0, B_z = bz0), on the columns
        [c0, c1) beyond the reach of the side strips; not within reach of a top or bottom strip,
        of a rigid wall's corrected faces, or of the arrays' ends (its faces are the tile's)."""
        t = self.tile
        M = t.halo
        nz1, nx1 = t.shape
        lo, hi = self.rows
        if not self._fold_wanted or nz1 < 2 * M + 2 or nx1 < 2 * M + 2:
            return None
        c0, c1 = M, nx1 - M
        r_lo, r_hi = max(lo, M), min(hi, nz1 - M)            # rows j with faces j − M … j + M − 1 inside
        for st in self.strips:                                 # a strip's faces are read M nodes beyond it
            if st.side == "left":
                c0 = max(c0, st.n + M + 1)
            elif st.side == "right":
                c1 = min(c1, nx1 - st.n - M - 1)
            elif st.side == "top":
                r_lo = max(r_lo, st.n + M + 1)
            else:
                r_hi = min(r_hi, nz1 - st.n - M - 1)
        if c1 - c0 < 2 * M or r_hi <= r_lo:
            return None
        bx, bz = self.bx.numpy(), self.bz.numpy()
        xs = bx[:, max(0, c0 - M):min(nx1 - 1, c1 + M - 1)]                # the x-faces a row's nodes read
        x_ok = np.all(xs == xs[:, :1], axis=1)
        bx0 = xs[:, 0].copy()
        bz0 = np.zeros(nz1, dtype=bx0.dtype)
        rows = np.zeros(nz1, dtype=bool)
        for j in range(r_lo, r_hi):                                        # the z-faces j − M … j + M − 1
            zs = bz[j - M:j + M, c0:c1]
            bz0[j] = zs[0, 0]
            rows[j] = x_ok[j] and bool(np.all(zs == zs[0, 0]))
        if self._walls is not None and len(self._walls["nodes"]):
            rows[np.unique(self._walls["nodes"][:, 0])] = False
        if rows.sum() < M:
            return None
        self.fold_bx.assign(bx0)
        self.fold_bz.assign(bz0)
        return SimpleNamespace(rows=rows, c0=int(c0), c1=int(c1), bx0=self.fold_bx, bz0=self.fold_bz)

    def _correction_plan(self):
        """The correction's tables (None: time order 2, or no node to correct): on the region's
        χ, tc = (Δt² K b)² / Kt, on its ring tg = Kt / 12, with Kt this tile's own (interface
        weights included). So (1/Kt) tg Δ (tc Δ ·) = Δᵀ diag(tc) Δ / 12 is symmetric, and where
        the weights are 1, tg tc = g²/12, g = (c Δt)² (kernels/correction.py). Neighbours at a
        copy edge compute the same s on the rows they share."""
        t = self.tile
        if t.time_order != 4:
            return None
        region = self._region
        if region is None:
            region = correction_region(t, self.medium, self._sign_list, self.rows)
        chi, ring = region.chi, region.ring
        if not chi.any():
            return None
        kt = self.kt.numpy().astype(float)
        # a copy's ghost rows carry no Kt of their own: the neighbour's, Δt² K (as it stores it)
        kt = np.where(kt > 0, kt, (region.k * self.dt * self.dt).astype(self._np).astype(float))
        g0 = self.dt ** 2 * region.kb                       # (c Δt)² of the physical medium
        tc = np.where(chi, g0 ** 2 / np.where(chi, kt, 1.0), 0.0)
        tg = np.where(ring, kt / 12.0, 0.0)
        T = self.p.dtype
        arr = lambda a: self._mem.array(a.astype(self._np), T)
        self.corr_s = self._mem.zeros(t.padded_shape, T)
        self.corr_tc, self.corr_tg = arr(tc), arr(tg)
        rows_chi, rows_ring = np.nonzero(chi.any(axis=1))[0], np.nonzero(ring.any(axis=1))[0]
        cols = np.nonzero(ring.any(axis=0))[0]
        K = correction_kernels(self.dtype, t.halo, correction_order(t.order))
        self._mem.load(*K.all())
        return SimpleNamespace(kernels=K, tc=tc, tg=tg, nodes=region.nodes, order=correction_order(t.order),
                               laplace_rows=(int(rows_chi[0]), int(rows_chi[-1]) + 1),
                               apply_rows=(int(rows_ring[0]), int(rows_ring[-1]) + 1),
                               cols=(int(cols[0]), int(cols[-1]) + 1),
                               inv=(self._np(1.0 / t.dx ** 2), self._np(1.0 / t.dz ** 2)))

    def _correction_launches(self, rec, cur, prev, r0: int, r1: int) -> tuple[list, list]:
        """The correction's two passes over node rows [r0, r1) (pass 1 with the fluxes, pass 2
        after the update; none: two empty lists)."""
        cp = self._corr
        if cp is None:
            return [], []
        K, (c0, c1), cell = cp.kernels, cp.cols, self.form == "cell"
        nz1, nx1 = self.tile.shape
        tail = [nz1, nx1, *(int(sg == -1.0) for sg in self._sign_list)]       # the odd sides
        out = []
        lo, hi = self.rows
        for (a, b), src, dst, coef, name in ((cp.laplace_rows, cur, self.corr_s, self.corr_tc, "laplace"),
                                             (cp.apply_rows, self.corr_s, prev, self.corr_tg, "apply")):
            # pass 1 also on a copy edge's ghost rows beyond [lo, hi): the first and last workers'
            a, b = max(a, r0 if r0 > lo else 0), min(b, r1 if r1 < hi else nz1)
            if a >= b:
                out.append([])
            elif cell:
                out.append([rec(getattr(K, f"{name}_cell"), (b - a, c1 - c0), [src, dst, coef, *cp.inv, a, c0, *tail])])
            else:
                out.append([rec(getattr(K, f"{name}_rows"), -(-(b - a) // K.block),
                                [src, dst, coef, *cp.inv, a, b, c0, c1, *tail])])
        return out[0], out[1]

    def _row_roles(self) -> tuple[np.ndarray, np.ndarray]:
        """(node rows folded, face rows whose fluxes a two-pass node row reads across the whole
        row: j ∈ [r − M + 1, r + M]) of the fold plan, per row of the tile."""
        nz1, M = self.tile.shape[0], self.tile.halo
        folded = self._fold.rows if self._fold is not None else np.zeros(nz1, dtype=bool)
        lo, hi = self.rows
        two_pass = np.zeros(nz1, dtype=bool)
        two_pass[lo:hi] = ~folded[lo:hi]
        whole = np.array([two_pass[max(0, r - M + 1):r + M + 1].any() for r in range(nz1)])
        return folded, whole

    def _interior_launches(self, rec, cur, prev, nodes, faces, roles) -> tuple[list, list]:
        """The fluxes of face rows [f0, f1) and the update of node rows [r0, r1): the two passes,
        or, on the rows and columns of the fold plan, the folded update, with the fluxes only
        where a node of the two passes reads them (the strips' columns and rows next to them;
        ``roles``: ``_row_roles``)."""
        D, t = self._dk, self.tile
        nz1, nx1 = t.shape
        M = t.halo
        cell = self.form == "cell"
        fp = self._fold
        (r0, r1), (f0, f1) = nodes, faces
        folded, whole = roles
        blocks = lambda a, b: -(-(b - a) // D.block)
        A = [cur, self.fx, self.fz, self.bx, self.bz]
        U = [cur, prev, self.fx, self.fz, self.kt, self.xi, self.w_relax, self.decay]
        F = U + ([fp.bx0, fp.bz0] if fp is not None else [])
        flux, upd = [], []
        for a, b, full in _runs(whole, f0, f1):
            s0, s1 = (0, 0) if full else (fp.c0 + M, fp.c1 - M)
            if not cell:
                flux.append(rec(D.flux_rows, blocks(a, b), A + [a, b, s0, s1, nz1, nx1]))
                continue
            for c_a, c_b in ([(0, nx1)] if full else [(0, s0), (s1, nx1)]):
                flux.append(rec(D.flux_cell, (b - a, c_b - c_a), A + [a, c_a, nz1, nx1]))
        for a, b, fold in _runs(folded, r0, r1):    # folded rows: one pass, the side columns' divergence in it
            if fold and not cell:
                upd.append(rec(D.fold_rows, blocks(a, b), F + [a, b, fp.c0, fp.c1, nz1, nx1]))
            elif fold:
                upd.append(rec(D.fold_cell, (b - a, nx1), F + [a, fp.c0, fp.c1, nz1, nx1]))
            elif not cell:
                upd.append(rec(D.update_rows, blocks(a, b), U + [a, b, 0, 0, nz1, nx1]))
            else:
                upd.append(rec(D.update_cell, (b - a, nx1), U + [a, 0, nz1, nx1]))
        return flux, upd

    def _record_inject(self, rec, prev):
        """The source injection into ``prev`` (pⁿ⁺¹ after the update) of one parity."""
        pk = self._pk
        if self._src_rows is not None:
            self._inject.append(rec(pk["inject_sources"], self._src_rows.shape[0],
                                    [self._src_rows, self._src_cols, self._src_w, self._src_id,
                                     self._signal, self.clock, self.window_start, prev]))

    def _finish_prepare(self, rec, per_worker):
        """The clock, each worker's program of a step and (``pool``) the pool that replays them.

        ``programs[w][parity]`` is a list of phases: the receivers and the ghost nodes (worker
        0), the worker's rows of the update (one phase, or two: the fluxes, then the nodes of
        the variable-density update), then the seabed mask, the sources and the clock (worker
        0). ``interior[w][parity]`` is the update's phases alone."""
        self._advance = rec(self._pk["advance_clock"], 1, [self.clock])
        self.interior = per_worker
        self.programs = []
        for w, pw in enumerate(per_worker):
            progs = []
            for par in (0, 1):
                first, last = [], []
                if w == 0:
                    first = ([self._sample[par]] if self.n_receivers else []) + [self._fill[par]]
                    last = self._mask[par:par + 1] + self._inject[par:par + 1] + [self._advance]
                progs.append([first, *pw[par], last])
            self.programs.append(progs)
        self.threads_used = len(per_worker)
        self._pool = StepPool(self.programs, self.device) if self._own_pool and self._mem.allocate else None

    def _sequence(self, par: int) -> list:
        """Every launch of one step of parity ``par``, in order (one worker)."""
        if len(self.programs) != 1:
            raise RuntimeError("a step of several workers is not one sequence")
        return [launch for phase in self.programs[0][par] for launch in phase]

    def _row_split(self, nz1: int, block: int, margin: int = 0) -> list[int]:
        """Rows [split[w], split[w+1]) of each CPU worker: whole blocks, and never a boundary
        inside a top or bottom absorbing strip (a strip's memory couples its rows; ``margin``
        more rows for the variable-density strips, whose first face lies outside them)."""
        lo, hi = self.rows
        blocks = -(-(hi - lo) // block)
        top = max((s.n + margin for s in self.strips if s.side == "top"), default=0)
        bottom = max((s.n + margin for s in self.strips if s.side == "bottom"), default=0)
        for n in range(max(1, min(self._threads, blocks)), 1, -1):
            split = [min(lo + int(round(k * blocks / n)) * block, hi) for k in range(n + 1)]
            inner = split[1:-1]
            if all(top <= r <= nz1 - bottom for r in inner) and len(set(split)) == n + 1:
                return split
        return [lo, hi]

    def _pml_launches(self, rec, cur, prev, r0: int, r1: int) -> list:
        """Memory then apply launches of every strip, for the rows [r0, r1) (one parity)."""
        if not self.strips:
            return []
        t, P = self.tile, self._pmlk
        nz1, nx1 = t.shape
        cell = self.form == "cell"
        psis, applies = [], []
        for s in self.strips:
            if s.axis == "x":
                o0, o1 = r0, r1
            elif r0 <= s.start < r1:                   # a z-strip belongs to the rows' owner
                o0, o1 = 0, nx1
            else:
                continue
            h = t.dx if s.axis == "x" else t.dz
            inv_h, inv_h2 = self._np(1.0 / h), self._np(1.0 / (h * h))
            a, b, ik, dk = s.coef
            dim = ((o1 - o0, s.n) if s.axis == "x" else (s.n, o1 - o0)) if cell else 1
            form = "cell" if cell else "rows"
            apply_args = [cur, prev, s.psi, s.zeta, a, b, ik, dk, self.k2_field, self.k2,
                          s.start, inv_h, inv_h2, s.n, o0, o1]
            if s.axis == "x" and not cell:            # memory and apply in one pass per row
                applies.append(rec(P.fused_x_rows, 1, apply_args))
                continue
            psis.append(rec(getattr(P, f"psi_{s.axis}_{form}"), dim,
                            [cur, s.psi, a, b, s.start, s.wall, inv_h, s.n, o0, o1]))
            applies.append(rec(getattr(P, f"apply_{s.axis}_{form}"), dim, apply_args))
        return psis + applies

    def step(self):
        """Advance one time step (see the module docstring for the sequence)."""
        self.advance(1)

    def advance(self, steps: int):
        """Advance ``steps`` time steps (one chunk of the worker pool)."""
        if self._pool is None:
            raise RuntimeError("this stepper's programs are run by its owner's pool (pool=False), or it was "
                               "only planned (allocate=False)")
        self._pool.run(self.parity, steps)
        self.parity ^= steps & 1

    def sample_final(self):
        """Record the receivers from the current field (the last column of the record)."""
        if self.n_receivers:
            self._sample[self.parity].launch()

    # ------------------------------------------------------------------ fields
    def current(self) -> wp.array:
        """The array holding pⁿ."""
        return self.p if self.parity == 0 else self.q

    def previous(self) -> wp.array:
        """The array holding pⁿ⁻¹."""
        return self.q if self.parity == 0 else self.p

    def _interior(self, a: wp.array) -> np.ndarray:
        h = self.tile.halo
        return a.numpy()[h:-h, h:-h]

    def pressure(self) -> np.ndarray:
        """pⁿ at the tile's nodes (a copy, rows = z, columns = x)."""
        return np.array(self._interior(self.current()), dtype=np.float64)

    def pressure_previous(self) -> np.ndarray:
        """pⁿ⁻¹ at the tile's nodes (a copy, rows = z, columns = x)."""
        return np.array(self._interior(self.previous()), dtype=np.float64)

    def set_fields(self, p_now: np.ndarray, p_before: np.ndarray):
        """Set pⁿ and pⁿ⁻¹ at the nodes (ghost nodes are filled by the next step).

        Parameters
        ----------
        p_now, p_before : ndarray
            pⁿ and pⁿ⁻¹, of the tile's node shape (rows = z, columns = x).
        """
        h = self.tile.halo
        for arr, val in ((self.current(), p_now), (self.previous(), p_before)):
            full = np.zeros(self.tile.padded_shape, dtype=self._np)
            full[h:-h, h:-h] = val
            arr.assign(full)

    def max_abs(self) -> float:
        """max |pⁿ| over the tile (NaN if any value is not finite)."""
        cur = self.current()
        if not self.device.is_cuda:
            return float(np.max(np.abs(cur.numpy())))
        self._max.zero_()
        self._nonfinite.zero_()
        wp.launch(self._pk["max_abs"], dim=cur.shape, inputs=[cur, self._max, self._nonfinite], device=self.device)
        if int(self._nonfinite.numpy()[0]):
            return float("nan")
        return float(self._max.numpy()[0])

    def move_window(self, start: int, signals: np.ndarray | None = None):
        """Hold steps [``start``, ``start`` + ``window``) in the receiver record and the source
        signals. Call it between chunks of steps, after reading the record of the window it
        replaces.

        Parameters
        ----------
        start : int
            The first step of the window.
        signals : ndarray, optional
            [n_sources, ≤ window] s(tₙ) from step ``start`` (zero beyond, and where None).
        """
        self.window_start.assign(np.array([start], dtype=np.int32))
        if self._src_rows is not None:
            sig = np.zeros(self._signal.shape, dtype=self._np)
            if signals is not None:
                block = np.asarray(signals)[:, :self.window]
                sig[:, :block.shape[1]] = block
            self._signal.assign(sig)

    def receiver_block(self, count: int) -> np.ndarray:
        """The first ``count`` samples of the window of every receiver.

        Parameters
        ----------
        count : int
            Samples, at most ``window``.

        Returns
        -------
        ndarray
            [n_receivers, count] p (Pa, float64).

        Raises
        ------
        ValueError
            ``count`` beyond the window.
        """
        if not 0 <= count <= self.window:
            raise ValueError(f"count = {count} must lie within the window of {self.window} samples")
        return np.array(self.record.numpy()[:self.n_receivers, :count], dtype=np.float64)

    def receiver_record(self, n: int) -> np.ndarray:
        """The first ``n`` samples of every receiver, for a stepper whose window holds the whole
        run (``window`` ≥ ``n_samples``).

        Parameters
        ----------
        n : int
            Samples.

        Returns
        -------
        ndarray
            [n_receivers, n] p (Pa, float64).

        Raises
        ------
        ValueError
            The window holds less than the whole run.
        """
        if self.window < self.n_samples:
            raise ValueError(f"the record holds a window of {self.window} of the run's {self.n_samples} samples: "
                             "read it with receiver_block as the window moves")
        return self.receiver_block(n)

    def close(self):
        """Stop the worker threads of this stepper's own pool (none: nothing to do)."""
        if getattr(self, "_pool", None) is not None:
            self._pool.close()
            self._pool = None

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass
