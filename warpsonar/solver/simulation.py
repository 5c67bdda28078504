"""The time loop of any layout: clock, stop criteria, snapshots, progress, blow-up check, summary.

A ``Simulation`` is built from a ``Scene`` (the physics) and a
layout (the discretisation: none for the whole domain on one tile at the scene's ``[grid]``,
``"auto"``, a ``TileLayout`` or resolved tiles). It discretises the
scene once on the host (``discretise``: the tiles and their
coupling, media, Δt, where each source and receiver lies), prepares the device state (one
``TileStepper`` per array; several tiles also their interface,
``CoupledTiles``) and runs ``steps`` leapfrog steps, recording every
receiver at every step. ``Simulation.run`` returns a ``SimulationResult``, complete or
not: a blow-up or an interruption stops the loop and keeps what was computed.

The device holds the receiver samples and source signals of a window of ``record_window``
steps; as each window fills, the loop hands its block to a record
(``warpsonar.solver.records``) and moves the window on. ``run`` keeps the blocks in memory;
``run_into`` hands them to any record, such as the HDF5 writer, so that a long run's memory
does not grow with its duration.
"""

from __future__ import annotations

import contextlib
import logging
import math
import sys
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from warpsonar.coupling.resources import RECORD_WINDOW
from warpsonar.coupling.discretisation import discretise, layer_profiles, needs_density, node_sound_speed, time_stepping
from warpsonar.errors import SceneError, Terminated
from warpsonar.grid.sides import held_at_zero
from warpsonar.solver.progress import ProgressBar
from warpsonar.solver.records import Frame, MemoryRecord
from warpsonar.solver.stepper import SourceOperator, TileStepper
from warpsonar.grid.tiles import Tile

log = logging.getLogger("warpsonar")

@dataclass(frozen=True)
class Snapshots:
    """Pressure fields at regular times: ``pressure[k]`` is p(z, x) at ``time[k]``.

    Attributes
    ----------
    time : ndarray
        [n] the snapshots' times (s).
    pressure : ndarray
        [n, nz + 1, nx + 1] p at the output nodes (Pa, float32).
    x, z : ndarray
        The output nodes' coordinates (m).
    """

    time: np.ndarray
    pressure: np.ndarray          # [n, nz + 1, nx + 1] Pa
    x: np.ndarray
    z: np.ndarray


def chunk(n: int, steps: int, *every: int) -> int:
    """The steps a run advances in one chunk of its worker pool.

    Parameters
    ----------
    n : int
        The step the chunk starts from.
    steps : int
        The run's last step.
    *every : int
        Intervals (a snapshot's, a check's); 0 for none.

    Returns
    -------
    int
        Steps from ``n`` to the next multiple of any non-zero ``every``, or to ``steps``.
    """
    k = steps - n
    for e in every:
        if e:
            k = min(k, e - n % e)
    return k


@dataclass(frozen=True)
class RunSummary:
    """What a run cost and how it ended.

    Attributes
    ----------
    cells : int
        Nodes updated each step (every array, absorbing layers included).
    steps, steps_done : int
        The steps the scene's duration takes, and those computed.
    dt : float
        The time step (s).
    courant : float
        Δt over the stable limit of the run's operator.
    cell_updates, wall_seconds, mcells_per_second
        The work, the time loop's wall time (s) and its rate.
    threads : int
        CPU workers (1 on a GPU).
    device, dtype : str
        The Warp device and the precision.
    layer_cells : tuple
        Absorbing-layer cells outside the domain (top, bottom, left, right); several tiles: the
        most of any tile on that side.
    layer_bytes : int
        Device memory of the absorbing layers' variables.
    status : str
        "complete", "blew-up" or "interrupted"; ``message`` says why a run stopped.
    """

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
    layer_cells: tuple           # absorbing-layer cells outside the domain (top, bottom, left, right);
                                 # several tiles: the most of any tile on that side
    layer_bytes: int             # memory of the absorbing layers' variables
    status: str                   # "complete", "blew-up" or "interrupted"
    message: str = ""

    @property
    def complete(self) -> bool:
        """Whether the run reached its last step."""
        return self.status == "complete"


@dataclass(frozen=True)
class SimulationResult:
    """Receiver and source time series, snapshots and the run summary.

    Attributes
    ----------
    time : ndarray
        [n_samples] tₙ = n Δt (s).
    receiver_pressure : ndarray
        [n_receivers, n_samples] p at each receiver (Pa), in the scene's order.
    receiver_positions, receiver_names
        [n_receivers, 2] (x, z) in m, and the names.
    source_signal : ndarray
        [n_sources, n_samples] s(tₙ) as injected.
    source_positions, source_names
        [n_sources, 2] (x, z) in m, and the names.
    snapshots : Snapshots or None
        One tile: its nodes; several tiles: the composite on the finest grid
        (``warpsonar.coupling.mosaic``). None without ``[output] snapshot_interval``.
    summary : RunSummary
        What the run cost and how it ended.
    tile, tiles
        The first array, and all of them.
    tile_snapshots : tuple of Snapshots
        Several tiles: each tile's own nodes at the same times (empty for one tile).
    scene_text, scene_files, extra_attrs
        What the HDF5 file records besides: the scene's TOML, the files it reads ((name,
        bytes) pairs) and more root attributes.
    """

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
    tiles: tuple = ()
    tile_snapshots: tuple = ()
    scene_files: tuple = ()                # (name, bytes) of each file the scene reads, for the HDF5 file

    def receiver(self, name: str) -> np.ndarray:
        """The pressure trace of the receiver called ``name``."""
        return self.receiver_pressure[self.receiver_names.index(name)]



#: Seconds a simulation's set-up may take, on a terminal, before it says that kernels compile.
COMPILE_NOTICE_SECONDS = 2.0


@contextlib.contextmanager
def _compile_notice(tiles, dtype: str, stream=None, after: float | None = None):
    """On a terminal, a line on stderr when the set-up inside takes longer than
    ``COMPILE_NOTICE_SECONDS``: the first run of a kernel variant compiles it (seconds), later
    runs load it from Warp's kernel cache (milliseconds), and silence would look like a hang."""
    stream = stream or sys.stderr
    if not getattr(stream, "isatty", lambda: False)():
        yield
        return
    orders = ", ".join(str(o) for o in sorted({t.order for t in tiles}))
    timer = threading.Timer(COMPILE_NOTICE_SECONDS if after is None else after, lambda: print(
        f"warpsonar: compiling kernels for order {orders}, {dtype} ... (the first run only: later runs load them "
        f"from the kernel cache)", file=stream, flush=True))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


#: Former name of a result of several tiles: every run returns a ``SimulationResult``.
TiledResult = SimulationResult


class Simulation:
    """A scene on a layout of one tile or many, ready to run.

    Parameters
    ----------
    scene
        The physical description.
    layout
        None (the scene's ``[grid]`` on one tile, or ``tile``), ``"auto"``
        (``choose_layout``: the automatic tiles, or the uniform tile where it is predicted
        cheaper), a ``TileLayout`` or resolved tiles.
    device
        ``"cpu"`` or ``"cuda:0"`` (any Warp device name).
    tile
        One tile to run instead of the scene's (``single_tile``).
    threads
        CPU threads for the update (default: the usable cores that pay for the cells).
    check_interval
        Steps between blow-up checks (0 disables them).
    growth_limit
        The field is declared unstable when max |p| exceeds this multiple of the largest
        amplitude the sources and the initial field can produce.
    form
        ``"rows"`` or ``"cell"`` to force one form of the update (tests compare them).
    courant
        Overrides ``scene.grid.courant`` (fraction of the stable limit; one tile takes it below 1,
        several at most ``COUPLING_MARGIN``).
    allow_unstable
        Accept a ``courant`` above those bounds (to study instability; the blow-up check stays on).
    averaging
        Overrides ``scene.grid.averaging``: how a variable-density tile averages materials where
        an interface cuts its cells, ``"harmonic"`` (the interface at its exact position,
        warpsonar/grid/media.py) or ``"staircase"`` (each node and face takes the material at its own
        point).
    time_step
        A Δt (s) to use instead of courant × the limit (several runs compared sample by sample
        share one); refused above the stable limit unless ``allow_unstable``. The summary's
        ``courant`` is then Δt over that limit.
    variable_density
        True runs the variable-density operator even where the scene does not need it (runs
        compared with each other then share one discretisation; several tiles always run it);
        default: as the scene needs.
    fold
        The variable-density update folds its two passes into one stencil on the rows where the
        buoyancy is constant (kernels/density/interior.py; the same operator, to round-off). None: for the
        orders in ``stepper.FOLD_ORDERS``; True: any order; False: the two passes everywhere.
    record_window
        Steps of receiver samples and source signals the device holds between two transfers
        to the host (default ``RECORD_WINDOW``; never more than the run's samples).
    in_memory
        True: ``run`` keeps the whole records in memory for its ``SimulationResult``. False: the
        records go only to the record given to ``run_into`` (a file writer), and the run's size
        is estimated and checked without them.
    allocate
        False: build everything but the device arrays, which are only planned
        (``warpsonar.solver.memory``): ``device_bytes()`` and each stepper's count what the run
        allocates, no kernel is compiled, and nothing can be run (``warpsonar plan``).
    """

    def __init__(self, scene, layout=None, device: str = "cpu", tile: Tile | None = None, threads: int | None = None,
                 check_interval: int = 25, growth_limit: float = 1e3, form: str | None = None,
                 courant: float | None = None, allow_unstable: bool = False, averaging: str | None = None,
                 time_step: float | None = None, variable_density: bool | None = None, fold: bool | None = None,
                 record_window: int | None = None, in_memory: bool = True, allocate: bool = True):
        from warpsonar.solver import device as _device

        self.scene = scene
        self.device = _device.resolve(device)
        d = discretise(scene, layout, tile=tile, courant=courant, allow_unstable=allow_unstable,
                       averaging=averaging, time_step=time_step, variable_density=variable_density,
                       in_memory=in_memory)
        self.discretisation = d
        self.allocate = bool(allocate)
        if self.allocate and self.device.is_cuda and d.resources is not None:
            free = self.device.free_memory
            if d.resources.device_bytes > 0.9 * free:
                raise SceneError(f"this run needs about {d.resources.device_bytes / 2 ** 30:.3g} GiB on "
                                 f"{self.device}, which has {free / 2 ** 30:.3g} GiB free: coarsen the grid, shrink "
                                 f"the domain, or run on the CPU")
        self.tiles, self.members, self.coupling = d.tiles, d.members, d.coupling
        self.dt, self.steps, self.courant, self.c_max = d.dt, d.steps, d.courant, d.c_max
        self.n_samples = d.n_samples
        if record_window is not None and (isinstance(record_window, bool) or not isinstance(record_window, int)
                                          or record_window < 1):
            raise SceneError(f"record_window = {record_window!r} must be a whole number of steps, at least 1")
        self.window = min(self.n_samples, record_window or RECORD_WINDOW)
        self.in_memory = bool(in_memory)
        self._signals = d.source_signals(0, self.window)      # s(tₙ) of the window on the device
        self.check_interval, self.growth_limit = check_interval, growth_limit
        interval = scene.output.snapshot_interval
        self.snapshot_every = max(1, round(interval / self.dt)) if interval else 0
        self._rec_index = [[i for i, _ in p.receivers] for p in d.parts]
        self._initial_max = 0.0
        self.interruption = None         # the KeyboardInterrupt (or Terminated) that stopped a run
        self._coupled = None
        with _compile_notice(self.tiles, scene.grid.dtype) if self.allocate else contextlib.nullcontext():
            if d.single:
                self.steppers = self._steppers(threads=threads, form=form, fold=fold, allocate=self.allocate)
                self.workers = self.steppers[0].threads_used
            else:
                from warpsonar.solver.coupled import CoupledTiles

                self._coupled = CoupledTiles(d, lambda **kw: self._steppers(form=form, fold=fold, **kw),
                                             self.device, threads=threads, form=form, allocate=self.allocate)
                self.steppers = self._coupled.steppers
                self.workers = self._coupled.workers
        log.info("simulation: %s, dt = %.4g s (courant %.3g), %d steps, %s, %s",
                 "; ".join(f"{t.name} {t.nx + 1} x {t.nz + 1} nodes, h = {t.dx:.4g} m, order {t.order}"
                           for t in self.tiles), self.dt, self.courant, self.steps, scene.grid.dtype, self.device)
        layers = [(t.name, s, p.cells) for t, part in zip(self.tiles, d.parts) for s, p in part.layers.items()]
        if layers:
            log.info("absorbing layers: %s; %.3g MiB of memory variables",
                     ", ".join(f"{s} {c} cells" + (f" ({n})" if len(self.tiles) > 1 else "") for n, s, c in layers),
                     sum(st.pml_bytes for st in self.steppers) / 2 ** 20)

    def _steppers(self, **options) -> list[TileStepper]:
        """One ``TileStepper`` per array of the discretisation."""
        d, g = self.discretisation, self.scene.grid
        out = []
        sums = d.source_abs_sums(self.window) if self.window < self.n_samples else None
        for part in d.parts:
            stencils = tuple(st for _, st in part.sources)
            idx = [i for i, _ in part.sources]
            sources = (SourceOperator(stencils, self._signals[idx], None if sums is None else sums[idx])
                       if stencils else None)
            out.append(TileStepper(part.tile, part.sides, part.sound_speed, self.dt, self.n_samples, sources,
                                   tuple(st for _, st in part.receivers), dtype=g.dtype, device=self.device,
                                   layers=part.layers, seabed_rows=part.seabed_rows, medium=part.medium,
                                   face_layers=part.face_layers, rows=part.rows, correction=part.correction,
                                   window=self.window, **options))
        return out

    # ------------------------------------------------------------------ one tile's names
    @property
    def tile(self) -> Tile:
        """The tile of a one-tile simulation (several tiles: ``tiles``)."""
        return self._only("tile", self.tiles)

    @property
    def stepper(self) -> TileStepper:
        """The device state of a one-tile simulation (several tiles: ``steppers``)."""
        return self._only("stepper", self.steppers)

    @property
    def medium(self):
        """The materials on the grid of a one-tile simulation (None: the constant-density update)."""
        return self._only("medium", [p.medium for p in self.discretisation.parts])

    @property
    def layers(self) -> dict:
        """The absorbing layers' CPML profiles of a one-tile simulation, by side."""
        return self._only("layers", [p.layers for p in self.discretisation.parts])

    @property
    def seabed_rows(self):
        """A one-tile simulation's first node row on or below a pressure-release seabed, per column."""
        return self._only("seabed_rows", [p.seabed_rows for p in self.discretisation.parts])

    def _only(self, name: str, items):
        if len(items) != 1:
            raise AttributeError(f"'{name}' names the one array of a one-tile simulation; this one has "
                                 f"{len(items)} (see .tiles and .steppers)")
        return items[0]

    @property
    def cells(self) -> int:
        """Nodes updated each step, every array and absorbing layer together."""
        return self.discretisation.cells

    def receiver_tiles(self) -> tuple[str, ...]:
        """The name of the array that holds each receiver of the scene, in the scene's order."""
        owner = {i: self.tiles[k].name for k, idx in enumerate(self._rec_index) for i in idx}
        return tuple(owner[i] for i in range(len(self.scene.receivers)))

    # ------------------------------------------------------------------ state
    def _field(self, k: int, value) -> np.ndarray:
        t, sides = self.tiles[k], self.discretisation.parts[k].sides
        if callable(value):
            X, Z = np.meshgrid(t.x_nodes(), t.z_nodes())
            value = value(X, Z)
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != t.shape:
            raise SceneError(f"an initial field must have the node shape {t.shape} (z, x) of tile '{t.name}', "
                             f"got {arr.shape}")
        arr = arr.copy()
        for side, rows in (("top", np.s_[0, :]), ("bottom", np.s_[-1, :]), ("left", np.s_[:, 0]),
                           ("right", np.s_[:, -1])):
            if held_at_zero(getattr(sides, side)):
                arr[rows] = 0.0
        if self.coupling is not None:
            arr = np.where(self.coupling.owned(k), arr, 0.0)     # bands and edge rows: the coupling's
        return arr

    def set_initial(self, p_now, p_before=None):
        """Start from p⁰ = ``p_now`` and p⁻¹ = ``p_before``.

        Parameters
        ----------
        p_now, p_before
            Each a function f(X, Z) of the node coordinates in metres, evaluated on every tile's
            own nodes, or, for one tile, an array of its node shape (rows z, columns x).
            ``p_before`` None: equal to ``p_now``, a field at rest. Values on sides held at
            p = 0 (pressure release, absorbing) are set to 0.

        Raises
        ------
        SceneError
            An array on several tiles, or of the wrong shape.
        """
        many = len(self.tiles) > 1
        if many and not (callable(p_now) and (p_before is None or callable(p_before))):
            raise SceneError("an initial field on several tiles must be a function f(X, Z) of the node coordinates")
        top = 0.0
        for k, st in enumerate(self.steppers):
            a = self._field(k, p_now)
            b = a if p_before is None else self._field(k, p_before)
            st.set_fields(a, b)
            top = max(top, float(np.abs(a).max()), float(np.abs(b).max()))
        self._initial_max = top

    def max_abs(self) -> float:
        """max |pⁿ| over the unknowns (NaN if any is not finite)."""
        return self.steppers[0].max_abs() if self._coupled is None else self._coupled.max_abs()

    def pressures(self) -> list[np.ndarray]:
        """pⁿ of each array: one tile's nodes; several tiles' own rows (band and edge rows
        cropped; a patch layout: the whole array, 0 where another tile owns the node)."""
        return [self.steppers[0].pressure()] if self._coupled is None else self._coupled.pressures()

    def device_bytes(self) -> int:
        """Device memory of the run's arrays (fields, coefficients, layers, records, interface maps)."""
        return self.steppers[0].device_bytes() if self._coupled is None else self._coupled.device_bytes()

    # ------------------------------------------------------------------ the loop
    def step(self):
        """Advance one time step (as ``advance(1)``)."""
        self.advance(1)

    def advance(self, steps: int):
        """Advance ``steps`` time steps (one chunk of the worker pool), nothing checked or recorded
        beyond the receivers."""
        if self._coupled is None:
            self.steppers[0].advance(steps)
        else:
            self._coupled.advance(steps)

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

    def _frame(self, n: int) -> Frame:
        """The snapshot of step ``n`` (float32): one tile's nodes, or the composite and each tile's own."""
        if self._coupled is None:
            t = self.tiles[0]
            rows, cols = t.core
            return Frame(n * self.dt, self.steppers[0].pressure()[t.core].astype(np.float32),
                         t.x_nodes()[cols], t.z_nodes()[rows])
        fields = [st.pressure() for st in self.steppers]
        m = self._mosaic
        own = m.tile_fields(fields)
        return Frame(n * self.dt, m.composite(fields).astype(np.float32), m.x, m.z,
                     tuple((t.name, f.astype(np.float32), part.x, part.z)
                           for t, f, part in zip(self.tiles, own, m.parts)))

    def _flush(self, record, start: int, stop: int):
        """Hand the receiver samples and source signals of steps [start, stop) of the window
        that begins at ``start`` to ``record`` (none beyond the scene's duration: a loop run
        past it, ``steps`` raised by hand, records nothing more and its sources are silent)."""
        count = min(stop, self.n_samples) - start
        if count <= 0:
            return
        block = np.zeros((len(self.scene.receivers), count))
        for idx, st in zip(self._rec_index, self.steppers):
            if idx:
                block[idx] = st.receiver_block(count)
        record.receivers(start, block)
        record.sources(start, self._signals[:, :count].copy())

    def _move_window(self, start: int):
        """The device's window of receiver samples and source signals to steps [start, start + window)."""
        d = self.discretisation
        self._signals = d.source_signals(start, max(start, min(start + self.window, self.n_samples)))
        for part, st in zip(d.parts, self.steppers):
            st.move_window(start, self._signals[[i for i, _ in part.sources]])

    def run(self, progress: bool | None = None, callback=None) -> SimulationResult:
        """Run to the end (or to a blow-up or Ctrl-C) and return what was computed.

        Parameters
        ----------
        progress
            Show a bar (default: only on a terminal).
        callback
            ``callback(sim, n)``, called after every snapshot interval (or every
            ``check_interval`` steps without snapshots).

        Returns
        -------
        SimulationResult
            Complete or not: ``summary.status`` says how the run ended, and what was computed
            before a stop is kept.
        """
        if not self.in_memory:
            raise ValueError("this simulation was built with in_memory=False: hand its records to a writer "
                             "with run_into(record)")
        record = MemoryRecord(len(self.scene.receivers), len(self.scene.sources), self.n_samples)
        summary = self.run_into(record, progress=progress, callback=callback)
        return self.result(summary, record)

    def run_into(self, record, progress: bool | None = None, callback=None) -> RunSummary:
        """Run as ``run`` does, handing the records to ``record`` as the run goes.

        Parameters
        ----------
        record
            A ``warpsonar.solver.records.Record``: it receives the receiver samples and source
            signals of each window of steps as the window fills, and each snapshot as it is
            taken.
        progress, callback
            As for ``run``.

        Returns
        -------
        RunSummary
            What the run cost and how it ended.
        """
        if not self.allocate:
            raise ValueError("this simulation was only planned (allocate=False): build it with allocate=True to run")
        if self.snapshot_every and self._coupled is not None:
            from warpsonar.coupling.mosaic import Mosaic

            self._mosaic = Mosaic(self.tiles, self.coupling.own_rows, self.scene.domain, self.coupling.own_masks)
        bar = ProgressBar(self.steps, self.cells, enabled=progress)
        scale = max(max(st.injected_bound for st in self.steppers), self._initial_max)
        status, message = "complete", ""
        n = base = 0
        t0 = time.perf_counter()
        try:
            if self.snapshot_every:
                record.snapshot(self._frame(0))
            while n < self.steps:
                k = chunk(n, self.steps, self.snapshot_every, self.check_interval, self.window)
                self.advance(k)
                n += k
                if n - base == self.window:
                    self._flush(record, base, n)
                    self._move_window(n)
                    base = n
                if self.snapshot_every and n % self.snapshot_every == 0:
                    record.snapshot(self._frame(n))
                    if callback:
                        callback(self, n)
                if self.check_interval and (n % self.check_interval == 0 or n == self.steps):
                    if callback and not self.snapshot_every:
                        callback(self, n)
                    msg = self._blow_up_message(n, self.max_abs(), scale)
                    if msg:
                        status, message = "blew-up", msg
                        log.error(msg)
                        break
                bar.update(n)
            if status == "complete":
                for st in self.steppers:
                    st.sample_final()
        except KeyboardInterrupt as e:
            self.interruption = e
            how = f"stopped by {e.signal_name}" if isinstance(e, Terminated) else "interrupted by the user"
            status, message = "interrupted", f"{how} at step {n} of {self.steps}"
            log.warning(message)
        wall = time.perf_counter() - t0
        bar.close(n)
        samples = n + 1 if status == "complete" else n
        self._flush(record, base, samples)
        return self._summary(n, wall, status, message)

    def _summary(self, n, wall, status, message) -> RunSummary:
        tiles = self.tiles
        cells = self.cells
        updates = cells * n
        layer_cells = tuple(max(t.layers(s) for t in tiles) for s in tiles[0].sides)
        summary = RunSummary(cells=cells, steps=self.steps, steps_done=n, dt=self.dt, courant=self.courant,
                             cell_updates=updates, wall_seconds=wall,
                             mcells_per_second=updates / wall / 1e6 if wall > 0 else 0.0,
                             threads=self.workers, device=str(self.device), dtype=self.scene.grid.dtype,
                             layer_cells=layer_cells, layer_bytes=sum(st.pml_bytes for st in self.steppers),
                             status=status, message=message)
        log.info("run %s: %d cells x %d steps = %.4g cell updates in %.3f s (%.0f Mcells/s, %d thread%s)",
                 status, cells, n, updates, wall, summary.mcells_per_second, self.workers,
                 "" if self.workers == 1 else "s")
        return summary

    def result(self, summary: RunSummary, record: MemoryRecord) -> SimulationResult:
        """The ``SimulationResult`` of a run whose records ``record`` holds."""
        sc, tiles = self.scene, self.tiles
        samples = min(summary.steps_done + 1 if summary.complete else summary.steps_done, self.n_samples)
        frames = record.frames
        composite, per_tile = None, ()
        if frames:
            tt = np.array([f.time for f in frames])
            f0 = frames[0]
            composite = Snapshots(time=tt, pressure=np.stack([f.pressure for f in frames]), x=f0.x, z=f0.z)
            per_tile = tuple(Snapshots(time=tt, pressure=np.stack([f.tiles[k][1] for f in frames]), x=x, z=z)
                             for k, (_, _, x, z) in enumerate(f0.tiles))
        return SimulationResult(
            time=self.dt * np.arange(samples), receiver_pressure=record.traces[:, :samples],
            receiver_positions=np.array([r.position for r in sc.receivers], dtype=float).reshape(-1, 2),
            receiver_names=tuple(r.name for r in sc.receivers),
            source_signal=record.signals[:, :samples],
            source_positions=np.array([s.position for s in sc.sources], dtype=float).reshape(-1, 2),
            source_names=tuple(s.name for s in sc.sources),
            snapshots=composite, summary=summary, tile=tiles[0], scene_text=getattr(sc, "text", ""),
            tiles=tiles, tile_snapshots=per_tile)

    def close(self):
        """Stop the CPU worker threads (the simulation cannot run again)."""
        if self._coupled is not None:
            self._coupled.close()
        else:
            self.steppers[0].close()


__all__ = ["Simulation", "SimulationResult", "RunSummary", "Snapshots", "TiledResult", "chunk", "needs_density",
           "layer_profiles", "node_sound_speed", "time_stepping"]
