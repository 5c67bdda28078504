"""The time loop: clock, stop criteria, snapshots, progress, blow-up check and run summary.

A :class:`Simulation` is built from a :class:`~warpsonar.scene.Scene` (the physics) and a
:class:`~warpsonar.tiling.Tile` (the discretisation; by default the whole domain at the scene's
``[grid]``). It chooses Δt from the CFL limit, prepares the device state
(:class:`~warpsonar.stepper.TileStepper`) and runs ``steps`` leapfrog steps, recording every
receiver at every step. :meth:`Simulation.run` returns a :class:`SimulationResult`, complete or
not: a blow-up or an interruption stops the loop and keeps what was computed.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import SceneError
from .interpolation import held_at_zero, point_stencil
from .progress import ProgressBar
from .stencils import cfl_limit, max_time_step
from .stepper import SourceOperator, TileStepper
from .tiling import Tile, single_tile

log = logging.getLogger("warpsonar")


@dataclass(frozen=True)
class Snapshots:
    """Pressure fields at regular times: ``pressure[k]`` is p(z, x) at ``time[k]``."""

    time: np.ndarray
    pressure: np.ndarray          # [n, nz + 1, nx + 1] Pa
    x: np.ndarray
    z: np.ndarray


def chunk(n: int, steps: int, *every: int) -> int:
    """Steps from step ``n`` to the next multiple of any non-zero ``every`` (a snapshot, a
    check), or to ``steps``: the steps a run advances in one chunk of its worker pool."""
    k = steps - n
    for e in every:
        if e:
            k = min(k, e - n % e)
    return k


@dataclass(frozen=True)
class RunSummary:
    """What a run cost and how it ended."""

    cells: int
    steps: int
    steps_done: int
    dt: float
    courant: float                # r = c_max Δt / h relative to the CFL limit
    cell_updates: int
    wall_seconds: float
    mcells_per_second: float
    threads: int
    device: str
    dtype: str
    layer_cells: tuple           # absorbing-layer cells outside the domain (top, bottom, left, right)
    layer_bytes: int             # memory of the absorbing layers' variables
    status: str                   # "complete", "blew-up" or "interrupted"
    message: str = ""

    @property
    def complete(self) -> bool:
        return self.status == "complete"


@dataclass(frozen=True)
class SimulationResult:
    """Receiver and source time series, snapshots and the run summary."""

    time: np.ndarray                      # [n_samples] s
    receiver_pressure: np.ndarray         # [n_receivers, n_samples] Pa
    receiver_positions: np.ndarray        # [n_receivers, 2] (x, z) m
    receiver_names: tuple[str, ...]
    source_signal: np.ndarray             # [n_sources, n_samples] s(tₙ) as injected
    source_positions: np.ndarray          # [n_sources, 2]
    source_names: tuple[str, ...]
    snapshots: Snapshots | None
    summary: RunSummary
    tile: Tile
    scene_text: str = ""
    extra_attrs: dict = field(default_factory=dict)

    def receiver(self, name: str) -> np.ndarray:
        """The pressure trace of the receiver called ``name``."""
        return self.receiver_pressure[self.receiver_names.index(name)]


def node_sound_speed(scene, tile: Tile):
    """The sound speed at the tile's nodes: a scalar for a uniform scene (no array), else an
    array of the tile's node shape (absorbing layers included)."""
    ssp = scene.water.sound_speed
    return float(ssp.bounds()[1]) if ssp.is_uniform else ssp.sample(tile.x_nodes(), tile.z_nodes())


def layer_profiles(scene, tile: Tile, dt: float, c_max: float, at: str = "nodes") -> dict:
    """CPML profiles of a tile's absorbing sides (none: an empty dict, nothing allocated), at
    the layer nodes or (variable density) at the faces between them, from the scene's
    ``[boundary.absorbing]`` (α at half the top frequency unless given)."""
    from .pml import layer_profile

    spec = scene.boundary.absorbing
    f_alpha = spec.alpha_frequency if spec.alpha_frequency is not None else 0.5 * scene.max_frequency()
    out = {}
    for side, cells in zip(("top", "bottom", "left", "right"), tile.pml):
        if cells:
            h = tile.dz if side in ("top", "bottom") else tile.dx
            out[side] = layer_profile(cells, h, dt, c_max, spec.reflection, spec.kappa_max, spec.power,
                                      2 * math.pi * f_alpha, outward=1 if side in ("bottom", "right") else -1, at=at)
    return out


def needs_density(scene) -> bool:
    """Whether the scene needs the variable-density operator (a fluid or rigid seabed, losses,
    or any object: objects of every material are laid on the grid by warpsonar/media.py);
    otherwise the cheaper constant-density update runs."""
    return bool(scene.has_variable_density() or scene.objects)


def time_stepping(scene, tile: Tile, courant: float, medium=None):
    """(c at the nodes, c_max, Δt, steps): Δt = courant × the CFL limit of the tile's order for
    its spacings and the fastest node, and the fewest steps that cover the duration. With a
    ``medium`` (variable density) the limit is that of its operator
    (:meth:`~warpsonar.media.MediumGrid.max_time_step`) and c at the nodes is None."""
    if medium is not None:
        c_nodes, c_max = None, float(scene.max_sound_speed())
        dt = courant * medium.max_time_step(tile.order, tile.spacing)
    else:
        c_nodes = node_sound_speed(scene, tile)
        c_max = float(np.max(c_nodes))
        dt = courant * max_time_step(tile.order, tile.spacing, c_max)
    steps = max(1, math.ceil(scene.time.duration / dt * (1 - 1e-12)))
    return c_nodes, c_max, dt, steps


class Simulation:
    """One scene on one tile, ready to run.

    Parameters
    ----------
    scene: the physical description.
    device: ``"cpu"`` or ``"cuda:0"`` (any Warp device name).
    tile: the discretisation; default :func:`~warpsonar.tiling.single_tile` of the scene.
    threads: CPU threads for the update (default: the usable cores).
    check_interval: steps between blow-up checks (0 disables them).
    growth_limit: the field is declared unstable when max |p| exceeds this multiple of the
        largest amplitude the sources and the initial field can produce.
    form: ``"rows"`` or ``"cell"`` to force one form of the update (tests compare them).
    courant: overrides ``scene.grid.courant`` (fraction of the CFL limit).
    allow_unstable: accept ``courant >= 1`` (to study instability; the blow-up check stays on).
    averaging: overrides ``scene.grid.averaging``: how a variable-density tile averages
        materials where an interface cuts its cells, ``"harmonic"`` (the interface at its exact
        position, warpsonar/media.py) or ``"staircase"`` (each node and face takes the material
        at its own point).
    time_step: a Δt (s) to use instead of courant × the limit (several runs compared sample by
        sample share one); refused above the stable limit unless ``allow_unstable``.
    variable_density: True runs the variable-density operator even where the scene does not
        need it (runs compared with each other, e.g. sidescan lines with and without an object,
        then share one discretisation); default: as the scene needs.
    fold: the variable-density update folds its two passes into one stencil on the rows where
        the buoyancy is constant (kernels/density.py; the same operator, to round-off). None:
        for the orders where that measured faster (``stepper.FOLD_ORDERS``: 2, 4); True: any
        order; False: the two passes everywhere (comparisons, benchmarks).
    """

    def __init__(self, scene, device: str = "cpu", tile: Tile | None = None, threads: int | None = None,
                 check_interval: int = 25, growth_limit: float = 1e3, form: str | None = None,
                 courant: float | None = None, allow_unstable: bool = False, averaging: str | None = None,
                 time_step: float | None = None, variable_density: bool | None = None, fold: bool | None = None):
        from . import device as _device

        self.scene = scene
        self.tile = tile or single_tile(scene)
        self.device = _device.resolve(device)
        g = scene.grid
        self.courant = g.courant if courant is None else float(courant)
        if not 0 < self.courant < (math.inf if allow_unstable else 1):
            raise SceneError(f"courant = {self.courant} must be in (0, 1): the leapfrog scheme of order "
                             f"{self.tile.order} is unstable above r = c·Δt/h = {cfl_limit(self.tile.order):.4f}")
        t = self.tile
        self.medium = None
        if variable_density is False and needs_density(scene):
            raise SceneError("variable_density = False, but the scene needs the variable-density operator "
                             "(a fluid or rigid seabed, objects or losses)")
        if variable_density is False and t.time_order == 4:
            raise SceneError("variable_density = False, but grid.time_order = 4 runs its correction with the "
                             "variable-density operator: give time_order = 2 or leave variable_density out")
        if variable_density or needs_density(scene) or t.time_order == 4:
            from .media import medium_grid

            self.medium = medium_grid(scene, t, averaging=averaging or g.averaging)
        c_nodes, self.c_max, self.dt, self.steps = time_stepping(scene, t, self.courant, self.medium)
        if time_step is not None:
            limit = self.dt / self.courant
            if not 0 < time_step <= limit * (1 + 1e-12) and not allow_unstable:
                raise SceneError(f"time_step = {time_step:.6g} s must be positive and at most the stable limit "
                                 f"{limit:.6g} s of this tile (order {t.order})")
            self.dt = float(time_step)
            self.courant = self.dt / limit
            self.steps = max(1, math.ceil(scene.time.duration / self.dt * (1 - 1e-12)))
        self.n_samples = self.steps + 1
        self.times = self.dt * np.arange(self.n_samples)
        self.check_interval = check_interval
        self.growth_limit = growth_limit
        kind = g.interpolation
        b = scene.boundary
        src_st = tuple(point_stencil(t, b, *s.position, kind, f"source '{s.name}'", source=True) for s in scene.sources)
        rec_st = tuple(point_stencil(t, b, *r.position, kind, f"receiver '{r.name}'") for r in scene.receivers)
        self.source_signal = np.array([s.signal(self.times) for s in scene.sources]).reshape(
            len(scene.sources), self.n_samples)
        self.layers = self._layers()
        self.seabed_rows = self._seabed_rows() if self.medium is None else None
        self.stepper = TileStepper(t, b, c_nodes, self.dt, self.n_samples,
                                   SourceOperator(src_st, self.source_signal) if src_st else None,
                                   rec_st, dtype=g.dtype, device=self.device, threads=threads, form=form,
                                   layers=self.layers, seabed_rows=self.seabed_rows, medium=self.medium,
                                   face_layers=self._layers("faces") if self.medium is not None else None,
                                   fold=fold)
        self._initial_max = 0.0
        interval = scene.output.snapshot_interval
        self.snapshot_every = max(1, round(interval / self.dt)) if interval else 0
        log.info("simulation: %d x %d nodes (dx = %.4g m, dz = %.4g m), order %d, dt = %.4g s, "
                 "%d steps, %s, %s", t.nx + 1, t.nz + 1, t.dx, t.dz, t.order, self.dt, self.steps,
                 g.dtype, self.device)
        if self.layers:
            log.info("absorbing layers: %s; %d nodes in strips, %.3g MiB of memory variables",
                     ", ".join(f"{s} {p.cells} cells" for s, p in self.layers.items()), t.pml_cells,
                     self.stepper.pml_bytes / 2 ** 20)

    # ------------------------------------------------------------------ set-up
    def _layers(self, at: str = "nodes") -> dict:
        """CPML profiles of the tile's absorbing sides (:func:`layer_profiles`)."""
        return layer_profiles(self.scene, self.tile, self.dt, self.c_max, at)

    def _seabed_rows(self):
        """Per node column, the first node row on or below a pressure-release seabed (None: no seabed)."""
        sb = getattr(self.scene, "seabed", None)
        if sb is None:
            return None
        t = self.tile
        zb = sb.shape.depth(t.x_nodes())
        return np.clip(np.ceil((zb - t.z[0]) / t.dz - 1e-9), 0, t.nz + 1).astype(np.int32)

    def _field(self, value) -> np.ndarray:
        t = self.tile
        if callable(value):
            X, Z = np.meshgrid(t.x_nodes(), t.z_nodes())
            value = value(X, Z)
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != t.shape:
            raise SceneError(f"an initial field must have the tile's node shape {t.shape} (z, x), got {arr.shape}")
        arr = arr.copy()
        b = self.scene.boundary
        if held_at_zero(b.top):
            arr[0, :] = 0.0
        if held_at_zero(b.bottom):
            arr[-1, :] = 0.0
        if held_at_zero(b.left):
            arr[:, 0] = 0.0
        if held_at_zero(b.right):
            arr[:, -1] = 0.0
        return arr

    def set_initial(self, p_now, p_before=None):
        """Start from p⁰ = ``p_now`` and p⁻¹ = ``p_before`` (default: equal, a field at rest).

        Each is an array of the tile's node shape (rows z, columns x) or a function f(X, Z) of
        the node coordinates in metres.
        """
        a = self._field(p_now)
        b = a if p_before is None else self._field(p_before)
        self.stepper.set_fields(a, b)
        self._initial_max = float(max(np.abs(a).max(), np.abs(b).max()))

    # ------------------------------------------------------------------ the loop
    def _blow_up_message(self, n: int, value: float, scale: float) -> str | None:
        where = f"at step {n} (t = {n * self.dt:.4g} s)"
        hint = (f"lower grid.courant (now {self.courant:g}) or check the sound speeds "
                f"(c_max = {self.c_max:g} m/s)")
        if not math.isfinite(value):
            return f"the field became NaN or infinite {where}: {hint}"
        if scale > 0 and value > self.growth_limit * scale:
            return (f"the field blew up {where}: max |p| = {value:.3g} exceeds {self.growth_limit:g} x "
                    f"the largest amplitude the sources and initial field can produce ({scale:.3g}); {hint}")
        return None

    def run(self, progress: bool | None = None, callback=None) -> SimulationResult:
        """Run to the end (or to a blow-up or Ctrl-C) and return what was computed.

        ``progress``: show a bar (default: only on a terminal). ``callback(sim, n)`` is called
        after every snapshot interval (or every ``check_interval`` steps without snapshots).
        """
        st = self.stepper
        bar = ProgressBar(self.steps, self.tile.cells, enabled=progress)
        scale = max(st.injected_bound, self._initial_max)
        snaps_t, snaps_p = [], []
        status, message = "complete", ""
        n = 0
        t0 = time.perf_counter()
        try:
            core = self.tile.core
            if self.snapshot_every:
                snaps_t.append(0.0)
                snaps_p.append(st.pressure()[core].astype(np.float32))
            while n < self.steps:
                k = chunk(n, self.steps, self.snapshot_every, self.check_interval)
                st.advance(k)
                n += k
                if self.snapshot_every and n % self.snapshot_every == 0:
                    snaps_t.append(n * self.dt)
                    snaps_p.append(st.pressure()[core].astype(np.float32))
                    if callback:
                        callback(self, n)
                if self.check_interval and (n % self.check_interval == 0 or n == self.steps):
                    if callback and not self.snapshot_every:
                        callback(self, n)
                    msg = self._blow_up_message(n, st.max_abs(), scale)
                    if msg:
                        status, message = "blew-up", msg
                        log.error(msg)
                        break
                bar.update(n)
            if status == "complete":
                st.sample_final()
        except KeyboardInterrupt:
            status, message = "interrupted", f"interrupted by the user at step {n} of {self.steps}"
            log.warning(message)
        wall = time.perf_counter() - t0
        bar.close(n)
        samples = n + 1 if status == "complete" else n
        return self._result(samples, n, wall, status, message, snaps_t, snaps_p)

    def _result(self, samples, n, wall, status, message, snaps_t, snaps_p) -> SimulationResult:
        st, t, sc = self.stepper, self.tile, self.scene
        updates = t.cells * n
        limit = (self.medium.max_time_step(t.order, t.spacing) if self.medium is not None
                 else max_time_step(t.order, t.spacing, self.c_max))
        courant = self.dt / limit
        summary = RunSummary(cells=t.cells, steps=self.steps, steps_done=n, dt=self.dt, courant=courant,
                             cell_updates=updates, wall_seconds=wall,
                             mcells_per_second=updates / wall / 1e6 if wall > 0 else 0.0,
                             threads=st.threads_used, device=str(self.device), dtype=sc.grid.dtype,
                             layer_cells=tuple(t.pml), layer_bytes=st.pml_bytes, status=status, message=message)
        log.info("run %s: %d cells x %d steps = %.4g cell updates in %.3f s (%.0f Mcells/s, %d thread%s)",
                 status, t.cells, n, updates, wall, summary.mcells_per_second, st.threads_used,
                 "" if st.threads_used == 1 else "s")
        snaps = None
        if snaps_p:
            rows, cols = t.core
            snaps = Snapshots(time=np.array(snaps_t), pressure=np.stack(snaps_p), x=t.x_nodes()[cols],
                              z=t.z_nodes()[rows])
        return SimulationResult(
            time=self.times[:samples].copy(),
            receiver_pressure=st.receiver_record(samples),
            receiver_positions=np.array([r.position for r in sc.receivers], dtype=float).reshape(-1, 2),
            receiver_names=tuple(r.name for r in sc.receivers),
            source_signal=self.source_signal[:, :samples].copy(),
            source_positions=np.array([s.position for s in sc.sources], dtype=float).reshape(-1, 2),
            source_names=tuple(s.name for s in sc.sources),
            snapshots=snaps, summary=summary, tile=t, scene_text=getattr(sc, "text", ""))

    def close(self):
        self.stepper.close()
