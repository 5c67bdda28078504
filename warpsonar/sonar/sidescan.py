"""Sidescan: N independent 2-D slices across a seabed, one per sidescan line (the seed paper's
"pseudo" 2½-D image), run serially or on Dask, written to one HDF5 file, resumable.

How a line is built (``docs/sidescan.md``)
------------------------------------------
A sidescan platform moves along-track (y); each ping insonifies the across-track plane (x
range, z depth) below and beside it. Line k (k = 0 … lines − 1) is the 2-D scene of that plane
at ``y_k = k · line_spacing``:

* **the seabed**, varied per line: a ``FractalSeabed`` of seed s gets
  seed ``s + k`` in line k (a different, reproducible realisation per line, everything else of
  the fractal unchanged; ``vary_seabed=False`` keeps seed s in every line). Flat, profile and
  file seabeds are the same in every line. The lines are therefore independent slices (their
  roughness is uncorrelated along-track), which is what "pseudo 2½-D" means;
* **the objects**: every object of the scene is kept, in every line, unless ``object_extent``
  gives it an along-track extent ``(y0, y1)`` (m): then it is in line k only when
  ``y0 <= y_k <= y1`` (a cylinder lying across the lines, a mine of some length);
* **the platform**: where the scene puts the sources and receivers, or, with ``track`` (a
  ``Track`` with ``pings == lines``), moved per line as
  ``ping_scenes`` moves them (heave, a drifting altitude, a bi-static set-up);
* snapshots are switched off (a line keeps its traces only); every line runs with the same time
  step Δt, the smallest of the lines' own (usually they are all equal), so that the lines share
  one time axis.

Every line's scene is built and validated before anything runs. A line's **intensity** is the
Hilbert envelope of the chosen receiver's trace (``receiver``, default the first), optionally
pulse-compressed first by the matched filter with the injected signal of the scene's first
source as replica (``matched_filter=True``), and multiplied by a time-varying gain
``(r / 1 m)^n``, r = c t / 2, c the sound speed at the receiver (``tvg=n``; e.g. ½ undoes the
r^-½ decay of a 2-D echo, 1 a seabed's).

Running, resuming, reproducing
------------------------------
``scheduler=None`` (default) starts a ``dask.distributed.LocalCluster`` of ``workers``
processes (default: the usable cores), one thread each, or, where Dask is not installed (the
base install), runs the lines here one after another, with a warning; ``scheduler="ADDRESS"`` uses an
existing Dask scheduler (``tcp://host:8786``); ``scheduler="serial"`` runs the lines one after
another in this process. Each finished line is written at once, atomically, to its own file
``.OUT.h5.lines/line-<k>.h5`` beside the output (written under a temporary name and renamed),
fingerprinted by its scene, Δt, device and version. A new call with the same output finds the
lines already finished (in those files, or in an existing output file) whose fingerprint
matches and does not run them again; the processing options (receiver, matched filter, TVG)
are not part of the fingerprint, since the intensity is recomputed from the raw traces when
the file is assembled. An interrupt (Ctrl-C, or a ``KeyboardInterrupt`` raised by the
``on_line`` hook) writes the output with the finished lines, marked ``status = "interrupted"``
and ``complete = False`` (unfinished lines have ``line_complete = False`` and NaN intensity),
keeps the line files, and re-raises. The output is always written under a temporary name and
renamed, so a reader never sees a half-written file; the line files go once the output is
complete.

The same inputs give the same file on the same device, serially or on Dask: every line is
one deterministic run, and the intensity is computed on the client from the raw traces.
Only the attributes in ``VOLATILE_ATTRS`` (times, thread counts, the scheduler) differ.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import hashlib
import logging
import platform
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from warpsonar import __version__
from warpsonar.checks import check_integer, check_number, describe_value, key_name
from warpsonar.checks import set_field as _set
from warpsonar.errors import SceneError, Terminated, suggest
from warpsonar.sonar.pings import Track, ping_scenes
from warpsonar.sonar.schedulers import DaskLines, LineBar, check_scheduler, dask_available, require_dask

log = logging.getLogger("warpsonar")

__all__ = ["DEFAULT_LINE_SPACING", "VOLATILE_ATTRS", "SidescanSpec", "SidescanResult", "SidescanFailed",
           "LineRecord", "line_scenes", "sidescan", "read_sidescan", "SidescanFile", "line_intensity"]

#: Line spacing (m) when none is given.
DEFAULT_LINE_SPACING = 0.01
#: Attributes (root and per line) that may differ between two runs of the same inputs.
VOLATILE_ATTRS = ("created", "wall_seconds", "mcells_per_second", "threads", "machine", "scheduler",
                  "workers", "lines_run", "lines_resumed")
_STR = h5py.string_dtype()


# --------------------------------------------------------------------------- the description

def _extent_items(value, key: str) -> tuple:
    if value is None:
        return ()
    if isinstance(value, dict):
        value = tuple(value.items())
    if not isinstance(value, (list, tuple)):
        raise SceneError(f"{key} must map object names to along-track extents (y0, y1) in m, got "
                         f"{describe_value(value)}")
    out = {}
    for i, item in enumerate(value):
        if not (isinstance(item, (list, tuple)) and len(item) == 2 and isinstance(item[0], str)):
            raise SceneError(f"{key}[{i}] must be a pair (object name, (y0, y1)), got {describe_value(item)}")
        name, ext = item
        if isinstance(ext, np.ndarray):
            ext = ext.tolist()
        if not isinstance(ext, (list, tuple)) or len(ext) != 2:
            raise SceneError(f"{key}['{name}'] must be two numbers (y0, y1) in m, got {describe_value(ext)}")
        y0 = check_number(ext[0], f"{key}['{name}'][0]", "m")
        y1 = check_number(ext[1], f"{key}['{name}'][1]", "m")
        if y1 < y0:
            raise SceneError(f"{key}['{name}'] = ({y0:g}, {y1:g}) m must have y0 <= y1")
        if name in out:
            raise SceneError(f"{key} names object '{name}' twice: give one extent per object")
        out[name] = (y0, y1)
    return tuple(sorted(out.items()))


@dataclass(frozen=True)
class SidescanSpec:
    """What the sidescan lines are (module docstring): ``lines`` (≥ 1) at ``line_spacing`` m
    (> 0); the ``receiver`` whose trace makes the intensity (a name; None: the first);
    ``matched_filter`` (pulse compression before the envelope); ``tvg`` (the spreading exponent n
    of the time-varying gain, None: no gain); ``vary_seabed`` (a fractal seabed's seed + k in
    line k); ``object_extent`` ({object name: (y0, y1) m}, stored as sorted pairs); ``track``
    (a ``Track`` of ``lines`` pings, or None)."""

    lines: int
    line_spacing: float = DEFAULT_LINE_SPACING
    receiver: str | None = None
    matched_filter: bool = False
    tvg: float | None = None
    vary_seabed: bool = True
    object_extent: tuple = ()
    track: Track | None = None

    def __post_init__(self):
        _set(self, "lines", check_integer(self.lines, key_name(self, "lines"), minimum=1))
        _set(self, "line_spacing", check_number(self.line_spacing, key_name(self, "line_spacing"), "m",
                                                positive=True))
        if self.receiver is not None and not (isinstance(self.receiver, str) and self.receiver):
            raise SceneError(f"{key_name(self, 'receiver')} must be a receiver's name, got "
                             f"{describe_value(self.receiver)}")
        for name in ("matched_filter", "vary_seabed"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise SceneError(f"{key_name(self, name)} must be true or false, got "
                                 f"{describe_value(getattr(self, name))}")
            _set(self, name, bool(getattr(self, name)))
        if self.tvg is not None:
            _set(self, "tvg", check_number(self.tvg, key_name(self, "tvg"), "(spreading exponent)"))
        _set(self, "object_extent", _extent_items(self.object_extent, key_name(self, "object_extent")))
        if self.track is not None:
            if not isinstance(self.track, Track):
                raise SceneError(f"{key_name(self, 'track')} must be a Track, got {describe_value(self.track)}")
            if self.track.pings != self.lines:
                raise SceneError(f"{key_name(self, 'track')} has {self.track.pings} pings but there are "
                                 f"{self.lines} lines: give the track one ping per line")

    def line_position(self, k: int) -> float:
        """y_k = k · line_spacing (m)."""
        return k * self.line_spacing

    @property
    def positions(self) -> np.ndarray:
        """[lines] the along-track positions y_k (m)."""
        return np.arange(self.lines) * self.line_spacing

    def object_in_line(self, name: str, k: int) -> bool:
        """Whether the object ``name`` is in line k (always, without an extent)."""
        ext = dict(self.object_extent).get(name)
        if ext is None:
            return True
        y, tol = self.line_position(k), 1e-9 * self.line_spacing
        return ext[0] - tol <= y <= ext[1] + tol


def _line_seabed(seabed, k: int, vary: bool):
    from warpsonar.scene.seabed import FractalSeabed

    if seabed is None or not vary or not isinstance(seabed.shape, FractalSeabed):
        return seabed, None
    shape = dataclasses.replace(seabed.shape, seed=seabed.shape.seed + k)
    return dataclasses.replace(seabed, shape=shape), shape.seed


def line_scenes(scene, spec: SidescanSpec, quick: bool = False) -> list:
    """The scene of every line (module docstring), all built and validated: a
    ``SceneError`` names the line (and its y) that fails."""
    from warpsonar.runner import quick_scene
    from warpsonar.scene.description import OutputSpec

    if not isinstance(spec, SidescanSpec):
        raise SceneError(f"spec must be a SidescanSpec, got {describe_value(spec)}")
    names = [o.name for o in scene.objects]
    for name, _ in spec.object_extent:
        if name not in names:
            listing = ", ".join(f"'{n}'" for n in names) if names else "none"
            raise SceneError(f"the object extent (object_extent, --object-lines) names object '{name}', which the "
                             f"scene does not have"
                             f"{suggest(name, names)}; its objects: {listing}")
    if spec.receiver is not None:
        recs = [r.name for r in scene.receivers]
        if spec.receiver not in recs:
            raise SceneError(f"receiver '{spec.receiver}' is not in the scene{suggest(spec.receiver, recs)}; "
                             f"its receivers: {', '.join(recs)}")
    base = quick_scene(scene) if quick else scene
    base = dataclasses.replace(base, output=OutputSpec(file=base.output.file, snapshot_interval=None))
    pings = ping_scenes(base, spec.track) if spec.track is not None else [base] * spec.lines
    out = []
    for k in range(spec.lines):
        sc = pings[k]
        seabed, _ = _line_seabed(sc.seabed, k, spec.vary_seabed)
        objects = tuple(o for o in sc.objects if spec.object_in_line(o.name, k))
        try:
            out.append(dataclasses.replace(sc, seabed=seabed, objects=objects))
        except SceneError as e:
            raise SceneError(f"line {k} (y = {spec.line_position(k):g} m): {e}") from None
    return out


def _solver_digest() -> str:
    """A digest of the solver's own source (kernels, stepper, media, loop): a line computed by
    another revision of the numerics is never reused, even under the same version number."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted([*root.glob("kernels/*.py"), *root.glob("grid/*.py"), *(root / n for n in (
            "solver/stepper.py", "solver/simulation.py", "coupling/discretisation.py", "scene/signals.py"))]):
        h.update(path.read_bytes())
    return h.hexdigest()


_SOLVER = _solver_digest()


def _fingerprint(scene, dt: float, device: str, line: str = "") -> str:
    """A hash of everything a line's raw traces depend on (its scene, Δt, the device, the
    version) and of the line itself (its index and position)."""
    sc = dataclasses.replace(scene, base_dir=".")
    with np.printoptions(threshold=sys.maxsize, floatmode="unique"):
        text = repr(sc)
    h = hashlib.sha256()
    for part in (text, repr(float(dt)), device, __version__, line, _SOLVER):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def _time_step(scene, density: bool) -> float:
    """The Δt a ``Simulation`` of ``scene`` chooses (its own discretisation, ``discretise``)."""
    from warpsonar.coupling.discretisation import discretise

    return discretise(scene, variable_density=density or None).dt


def _sound_speed_at(scene, position) -> float:
    ssp = scene.water.sound_speed
    return float(ssp.sample(np.array([position[0]]), np.array([position[1]]))[0, 0])


# --------------------------------------------------------------------------- one line

@dataclass(frozen=True, eq=False)
class LineRecord:
    """A finished line: its raw traces (the layout of ``warpsonar.output``) and run attributes."""

    line: int
    attrs: dict
    time: np.ndarray
    receiver_pressure: np.ndarray
    receiver_positions: np.ndarray
    receiver_names: tuple
    source_signal: np.ndarray
    source_positions: np.ndarray
    source_names: tuple

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))

    @property
    def fingerprint(self) -> str:
        return str(self.attrs.get("fingerprint", ""))


def _run_line(scene, device: str, threads, dt: float, density: bool = False) -> dict:
    """Run one line (in this process or on a Dask worker); plain arrays and numbers back.
    ``density``: the variable-density operator, as every line of a run uses it if one needs it."""
    from warpsonar.solver.simulation import Simulation

    sim = Simulation(scene, device=device, threads=threads, time_step=dt, variable_density=density or None)
    try:
        r = sim.run(progress=False)
    finally:
        sim.close()
    if isinstance(sim.interruption, Terminated):       # a signal stops the whole sidescan, not one line
        raise sim.interruption
    s, t = r.summary, r.tile
    return dict(time=r.time, receiver_pressure=r.receiver_pressure, receiver_positions=r.receiver_positions,
                receiver_names=tuple(r.receiver_names), source_signal=r.source_signal,
                source_positions=r.source_positions, source_names=tuple(r.source_names),
                attrs=dict(status=s.status, complete=s.complete, message=s.message, dt=s.dt, steps=s.steps,
                           steps_done=s.steps_done, cells=s.cells, cell_updates=s.cell_updates,
                           wall_seconds=s.wall_seconds, mcells_per_second=s.mcells_per_second,
                           threads=s.threads, device=s.device, dtype=s.dtype, courant=s.courant,
                           order=t.order, dx=t.dx, dz=t.dz, layer_cells=np.array(s.layer_cells),
                           layer_bytes=s.layer_bytes))


def _record(k: int, raw: dict, extra: dict) -> LineRecord:
    attrs = dict(raw["attrs"])
    attrs.update(extra)
    return LineRecord(line=k, attrs=attrs, time=raw["time"], receiver_pressure=raw["receiver_pressure"],
                      receiver_positions=raw["receiver_positions"], receiver_names=tuple(raw["receiver_names"]),
                      source_signal=raw["source_signal"], source_positions=raw["source_positions"],
                      source_names=tuple(raw["source_names"]))


def _write_line_group(g, rec: LineRecord) -> None:
    """``receivers/`` and ``sources/`` of one line into group ``g``, as warpsonar.output lays them out."""
    from warpsonar.output import _attach, _scale

    for kind, data, pos, names, units in (
            ("receivers", rec.receiver_pressure, rec.receiver_positions, rec.receiver_names, "Pa"),
            ("sources", rec.source_signal, rec.source_positions, rec.source_names, "Pa m2 s-2")):
        sub = g.create_group(kind)
        label = kind[:-1]
        tsc = _scale(sub, "time", rec.time, "s", "time")
        isc = _scale(sub, label, np.arange(data.shape[0]), "1", label)
        asc = _scale(sub, "axis", np.array([0, 1]), "1", "axis")
        asc.attrs["description"] = "0 = x (range), 1 = z (depth)"
        ds = sub.create_dataset("pressure" if kind == "receivers" else "signal", data=data,
                                compression="gzip", shuffle=True)
        ds.attrs["units"] = units
        if kind == "sources":
            ds.attrs["description"] = "s(t_n) in p_tt = c^2 lap p + s(t) delta(x - x_s), as injected"
        p = sub.create_dataset("position", data=pos)
        p.attrs["units"] = "m"
        p.attrs["columns"] = "x, z"
        n = sub.create_dataset("name", data=np.array(names, dtype=object), dtype=_STR)
        _attach(ds, isc, tsc)
        _attach(p, isc, asc)
        _attach(n, isc)
    for key, value in rec.attrs.items():
        g.attrs[key] = value


def _text(v):
    return v.decode() if isinstance(v, bytes) else v


def _read_line_group(g, k: int) -> LineRecord:
    r, s = g["receivers"], g["sources"]
    return LineRecord(line=k, attrs={key: _text(v) for key, v in g.attrs.items()}, time=r["time"][...],
                      receiver_pressure=r["pressure"][...], receiver_positions=r["position"][...],
                      receiver_names=tuple(_text(n) for n in r["name"][...]), source_signal=s["signal"][...],
                      source_positions=s["position"][...], source_names=tuple(_text(n) for n in s["name"][...]))


def _atomic(path: Path, write) -> Path:
    """Call ``write(h5file)`` on a temporary file beside ``path``, then rename it (output.py)."""
    from warpsonar.output import write_atomic

    return write_atomic(path, write)


def _parts_dir(output: Path) -> Path:
    return output.with_name(f".{output.name}.lines")


def _part_path(output: Path, k: int) -> Path:
    return _parts_dir(output) / f"line-{k}.h5"


def _load_done(output: Path, fingerprints: list[str]) -> dict[int, LineRecord]:
    """The finished lines whose fingerprint matches: from the line files, then the output."""
    done: dict[int, LineRecord] = {}
    want = {fp: k for k, fp in enumerate(fingerprints)}
    parts = _parts_dir(output)
    if parts.is_dir():
        for p in sorted(parts.glob("line-*.h5")):
            try:
                with h5py.File(p, "r") as f:
                    k = int(f.attrs["line"])
                    rec = _read_line_group(f, k)
            except (OSError, KeyError, ValueError):
                log.warning("sidescan: ignoring the unreadable line file %s", p)
                continue
            if rec.complete and want.get(rec.fingerprint) == k:
                done[k] = rec
    if output.is_file():
        try:
            with h5py.File(output, "r") as f:
                lines = f.get("sidescan/lines")
                for key in (lines.keys() if lines is not None else ()):
                    k = int(key)
                    if k in done:
                        continue
                    rec = _read_line_group(lines[key], k)
                    if rec.complete and want.get(rec.fingerprint) == k:
                        done[k] = rec
        except (OSError, KeyError, ValueError):
            log.warning("sidescan: %s is not a readable sidescan file; its lines are run again", output)
    return done


# --------------------------------------------------------------------------- intensity

def line_intensity(rec: LineRecord, receiver: str | None, matched: bool, tvg: float | None,
                   sound_speed: float) -> np.ndarray:
    """The intensity of one finished line (module docstring): envelope of the receiver's trace,
    matched-filtered first and multiplied by the TVG if asked."""
    from warpsonar.processing import envelope, matched_filter, time_varying_gain

    idx = 0 if receiver is None else rec.receiver_names.index(receiver)
    trace = np.asarray(rec.receiver_pressure[idx], dtype=np.float64)
    fs = 1.0 / float(rec.attrs["dt"])
    if matched:
        s = np.asarray(rec.source_signal[0], dtype=np.float64)
        nz = np.nonzero(s)[0]
        if nz.size == 0:
            raise SceneError("the matched filter needs a source signal that is not all zeros")
        out = matched_filter(trace, s[:nz[-1] + 1], fs, output="envelope")
    else:
        out = envelope(trace)
    if tvg is not None:
        out = time_varying_gain(out, fs, sound_speed, exponent=tvg, path="two-way")
    return out


# --------------------------------------------------------------------------- results

@dataclass(frozen=True, eq=False)
class SidescanResult:
    """What ``sidescan`` made: the file (and PNG), the intensity [lines, samples] (NaN for
    unfinished lines), the time axis (s), the line positions (m), which lines are complete,
    which lines this call ran (the others were resumed), the status and the wall time (s)."""

    path: Path
    png: Path | None
    time: np.ndarray
    line_position: np.ndarray
    intensity: np.ndarray
    line_complete: np.ndarray
    lines_run: tuple
    status: str
    wall_seconds: float

    @property
    def complete(self) -> bool:
        return self.status == "complete"


class SidescanFailed(RuntimeError):
    """A line blew up; the file was written with the other lines (``.result``)."""

    def __init__(self, message: str, result: SidescanResult):
        super().__init__(message)
        self.result = result


# --------------------------------------------------------------------------- schedulers


# --------------------------------------------------------------------------- the run

def sidescan(scene, lines: int, line_spacing: float = DEFAULT_LINE_SPACING, *, receiver: str | None = None,
             matched_filter: bool = False, tvg: float | None = None, vary_seabed: bool = True,
             object_extent=None, track: Track | None = None, output="sidescan.h5", png=None,
             scheduler: str | None = None, workers: int | None = None, device: str = "cpu",
             threads: int | None = None, quick: bool = False, progress: bool | None = None,
             resume: bool = True, on_line=None) -> SidescanResult:
    """Run ``lines`` sidescan lines of ``scene`` and write them to ``output`` (HDF5) and ``png``.

    The lines, the intensity, the schedulers, the line files and resume are described in the
    module docstring (and ``docs/sidescan.md``, with the file layout key by key).

    Parameters
    ----------
    scene
        The across-track scene (x range, z depth) of the platform, seabed and objects.
    lines
        The number of lines (≥ 1).
    line_spacing
        Their along-track spacing (m): y_k = k · spacing.
    receiver
        The receiver whose trace makes the intensity (a name; None: the first).
    matched_filter
        Pulse compression before the envelope.
    tvg
        The spreading exponent n of the time-varying gain (None: no gain).
    vary_seabed
        A fractal seabed's seed + k in line k.
    object_extent
        {object name: (y0, y1) m}: the object is in line k only when y0 <= y_k <= y1.
    track
        A ``Track`` of ``lines`` pings that moves the platform per line, or None.
    output
        The HDF5 file.
    png
        The waterfall PNG (None: no PNG; needs matplotlib).
    scheduler
        None (a LocalCluster of ``workers`` processes, default the usable cores; serial where
        Dask is not installed), ``"serial"``
        (this process) or a Dask scheduler address.
    workers
        Processes of the LocalCluster.
    device
        The Warp device of every line.
    threads
        CPU threads per line (default: one on Dask workers, Warp's choice when serial).
    quick
        Every line at half the resolution (``quick_scene``).
    progress
        A bar over the lines (default: only on a terminal).
    resume
        Reuse finished lines (False: run every line again).
    on_line
        ``on_line(k, done, total)`` after line k is saved (``done`` lines of ``total`` are
        finished); a ``KeyboardInterrupt`` raised there interrupts the run like Ctrl-C.

    Returns
    -------
    SidescanResult
        The image and its lines.

    Raises
    ------
    SceneError
        Of one sentence for a bad argument or line scene, before anything runs.
    SidescanFailed
        After writing the file, if a line blew up.
    KeyboardInterrupt
        After writing the file, when interrupted.
    """
    t_start = time.perf_counter()
    spec = SidescanSpec(lines=lines, line_spacing=line_spacing, receiver=receiver, matched_filter=matched_filter,
                        tvg=tvg, vary_seabed=vary_seabed, object_extent=object_extent, track=track)
    workers = check_scheduler(scheduler, workers)
    if threads is not None:
        threads = check_integer(threads, "threads", minimum=1)
    output = Path(output)
    png = Path(png) if png is not None else None
    if png is not None:
        try:
            from warpsonar import plotting  # noqa: F401
        except ImportError:
            raise SceneError("the waterfall PNG needs matplotlib: pip install 'warpsonar[plot]', or give no png") \
                from None
    if scheduler is None and not dask_available():      # the base install: the lines run here, one by one
        log.warning("dask.distributed is not installed: the %d lines run one after the other in this process "
                    "(pip install 'warpsonar[dask]' runs them on all cores, or on a cluster)", spec.lines)
        scheduler = "serial"
    if scheduler != "serial":
        require_dask()
    scenes = line_scenes(scene, spec, quick=quick)
    from warpsonar.solver.device import resolve

    dev = str(resolve(device))
    from warpsonar.coupling.discretisation import needs_density

    # one discretisation for every line: the variable-density operator for all if one needs it
    density = any(needs_density(sc) for sc in scenes)
    dts = {}
    for sc in scenes:
        key = _fingerprint(sc, 0.0, dev)
        if key not in dts:
            dts[key] = _time_step(sc, density)
    dt = min(dts.values())
    fps = [_fingerprint(sc, dt, dev, f"line {k} at y = {spec.line_position(k)!r} m") for k, sc in enumerate(scenes)]
    rx_name = spec.receiver or scenes[0].receivers[0].name
    rx_pos = next(r.position for r in scenes[0].receivers if r.name == rx_name)
    c_rx = _sound_speed_at(scenes[0], rx_pos)

    done = _load_done(output, fps) if resume else {}
    if not resume and _parts_dir(output).is_dir():
        shutil.rmtree(_parts_dir(output))
    resumed = sorted(done)
    todo = [k for k in range(spec.lines) if k not in done]
    if resumed:
        log.info("sidescan: %d of %d lines already finished (resumed), %d to run", len(resumed), spec.lines,
                 len(todo))

    def extra(k, sc):
        shape = sc.seabed.shape if sc.seabed is not None else None
        return dict(line=k, line_position=spec.line_position(k), fingerprint=fps[k],
                    seabed=sc.seabed.describe() if sc.seabed is not None else "none",
                    seabed_seed=int(getattr(shape, "seed", -1)),
                    objects=", ".join(o.name for o in sc.objects))

    failed = []
    ran: list[int] = []
    bar = LineBar(spec.lines, len(done), enabled=progress)
    run_info = dict(scheduler="serial", workers=1)

    def finish(k, raw):
        rec = _record(k, raw, extra(k, scenes[k]))
        _atomic(_part_path(output, k), lambda f: _write_line_group(f, rec))
        done[k] = rec
        ran.append(k)
        if not rec.complete:
            failed.append(f"line {k} (y = {spec.line_position(k):g} m): {rec.attrs.get('message', '')}")
            log.error("sidescan: %s", failed[-1])
        bar.update(len(done))
        if on_line is not None:
            on_line(k, len(done), spec.lines)

    def write(status):
        info = dict(device=dev, quick=bool(quick), dt=dt, sound_speed=c_rx, receiver=rx_name,
                    lines_run=len(ran), lines_resumed=len(resumed), wall_seconds=time.perf_counter() - t_start,
                    **run_info)
        return _assemble(output, png, scene, spec, done, status, info, ran)

    try:
        if todo and scheduler == "serial":
            for k in todo:
                raw = _run_line(scenes[k], dev, threads, dt, density)
                if raw["attrs"]["status"] == "interrupted":
                    raise KeyboardInterrupt(f"interrupted during line {k}")
                finish(k, raw)
        elif todo:
            pool = DaskLines(scheduler, workers, len(todo))
            run_info.update(scheduler=pool.describe, workers=pool.workers)
            log.info("sidescan: %d lines on a %s", len(todo), pool.describe)
            try:
                futures = {pool.client.submit(_run_line, scenes[k], dev, 1 if threads is None else threads, dt,
                                              density, key=f"warpsonar-line-{k}-{fps[k][:16]}", pure=False): k
                           for k in todo}
                for fut in pool.as_completed(list(futures)):
                    finish(futures[fut], fut.result())
            finally:
                pool.close()
    except KeyboardInterrupt:
        bar.close(len(done))
        if done:
            write("interrupted")
        raise
    except BaseException:
        bar.close(len(done))
        if done:
            write("failed")
        raise
    bar.close(len(done))
    result = write("failed" if failed else "complete")
    if result.complete and _parts_dir(output).is_dir():
        shutil.rmtree(_parts_dir(output))
    if failed:
        raise SidescanFailed("; ".join(failed), result)
    return result


def _assemble(output: Path, png, scene, spec: SidescanSpec, done: dict, status: str, info: dict,
              ran: list) -> SidescanResult:
    """Write the sidescan file from the finished lines (atomically), then the PNG."""
    complete = np.array([k in done and done[k].complete for k in range(spec.lines)], dtype=bool)
    ref = next((done[k] for k in range(spec.lines) if complete[k]), None)
    if ref is None:
        ref = next(iter(done.values()), None)
    times = ref.time if ref is not None else np.zeros(0)
    intensity = np.full((spec.lines, times.size), np.nan)
    for k in np.nonzero(complete)[0]:
        rec = done[int(k)]
        if rec.time.size != times.size:
            raise SceneError(f"line {k} has {rec.time.size} samples but line {ref.line} has {times.size}: the "
                             f"lines do not share one time axis; run again with resume=False")
        intensity[k] = line_intensity(rec, spec.receiver, spec.matched_filter, spec.tvg, info["sound_speed"])
    y = spec.positions
    message = {"complete": "", "interrupted": f"interrupted: {int(complete.sum())} of {spec.lines} lines finished",
               "failed": f"{int((~complete).sum())} of {spec.lines} lines did not finish"}[status]

    def write(f):
        from warpsonar.output import _attach, _scale

        g = f.create_group("sidescan")
        tsc = _scale(g, "time", times, "s", "time")
        ysc = _scale(g, "line_position", y, "m", "line_position")
        ysc.attrs["description"] = "along-track position y_k = k * line_spacing of each line"
        ds = g.create_dataset("intensity", data=intensity, compression="gzip", shuffle=True)
        ds.attrs["units"] = "s2 m-2" if spec.matched_filter else "Pa"
        ds.attrs["description"] = (
            ("matched-filter (replica: the first source's injected signal, energy-normalised) envelope"
             if spec.matched_filter else "Hilbert envelope of the pressure")
            + f" at receiver '{info['receiver']}'"
            + (f", times the TVG (c t / 2 / 1 m)^{spec.tvg:g}" if spec.tvg is not None else "")
            + "; NaN where a line did not finish")
        _attach(ds, ysc, tsc)
        lc = g.create_dataset("line_complete", data=complete)
        lc.attrs["units"] = "1"
        _attach(lc, ysc)
        lines = g.create_group("lines")
        lines.attrs["description"] = "each line's raw traces, laid out as a warpsonar run file"
        for k in sorted(done):
            _write_line_group(lines.create_group(str(k)), done[k])
        from warpsonar.output import warp_version
        from warpsonar.scene.writer import scene_file_text

        attrs = dict(status=status, complete=status == "complete", message=message, lines=spec.lines,
                     lines_complete=int(complete.sum()), line_spacing=spec.line_spacing,
                     matched_filter=spec.matched_filter, tvg_exponent=np.nan if spec.tvg is None else spec.tvg,
                     vary_seabed=spec.vary_seabed,
                     object_extent="; ".join(f"{n}: {a:g} to {b:g} m" for n, (a, b) in spec.object_extent),
                     track=spec.track.describe() if spec.track is not None else "none",
                     warpsonar_version=__version__, warp_version=warp_version(),
                     machine=f"{platform.node()} {platform.machine()} {platform.processor() or ''}".strip(),
                     created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                     scene_toml=scene_file_text(scene))
        attrs.update(info)
        for key, value in attrs.items():
            f.attrs[key] = value

    _atomic(output, write)
    log.info("sidescan: wrote %s (%s, %d of %d lines)", output, status, int(complete.sum()), spec.lines)
    png_path = None
    if png is not None and complete.any():
        from warpsonar.plotting import plot_sidescan

        png_path = plot_sidescan(read_sidescan(output), png)
    return SidescanResult(path=output, png=png_path, time=times, line_position=y, intensity=intensity,
                          line_complete=complete, lines_run=tuple(ran), status=status,
                          wall_seconds=info["wall_seconds"])


# --------------------------------------------------------------------------- reading

@dataclass(frozen=True, eq=False)
class SidescanFile:
    """A sidescan file read back: ``intensity`` [lines, samples], ``time`` (s),
    ``line_position`` (m), ``line_complete``, the root ``attrs``; ``line`` reads one line's
    raw traces."""

    path: Path
    attrs: dict
    intensity: np.ndarray
    time: np.ndarray
    line_position: np.ndarray
    line_complete: np.ndarray

    def line(self, k: int) -> LineRecord:
        with h5py.File(self.path, "r") as f:
            g = f["sidescan/lines"].get(str(k))
            if g is None:
                raise SceneError(f"line {k} is not in {self.path} (lines finished: "
                                 f"{', '.join(sorted(f['sidescan/lines'].keys(), key=int)) or 'none'})")
            return _read_line_group(g, k)


def is_sidescan_file(path) -> bool:
    """Whether ``path`` is an HDF5 file with a ``/sidescan`` group."""
    try:
        with h5py.File(path, "r") as f:
            return "sidescan" in f
    except OSError:
        return False


def read_sidescan(path) -> SidescanFile:
    """Read a file written by ``sidescan``."""
    with h5py.File(path, "r") as f:
        g = f["sidescan"]
        return SidescanFile(path=Path(path), attrs={k: _text(v) for k, v in f.attrs.items()},
                            intensity=g["intensity"][...], time=g["time"][...],
                            line_position=g["line_position"][...], line_complete=g["line_complete"][...])


__all__ += ["is_sidescan_file"]
