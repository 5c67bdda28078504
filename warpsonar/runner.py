"""Run a scene end to end: simulate, write the HDF5 file, report. The Python face of
``warpsonar run``."""

from __future__ import annotations

import dataclasses
import logging
import os
import shutil
from importlib import resources
from pathlib import Path

from warpsonar.errors import SceneError, Terminated
from warpsonar.output import ResultWriter, temporary_path, write_result
from warpsonar.scene.writer import scene_file_text
from warpsonar.solver.records import MemoryRecord, Records
from warpsonar.solver.simulation import Simulation, SimulationResult

log = logging.getLogger("warpsonar")

BUILTIN_SCENES = ("reference",)


@dataclasses.dataclass(frozen=True)
class StoredRun:
    """A run whose records went to its file alone (``run_scene(..., keep=False)``).

    Attributes
    ----------
    path : Path
        The file written.
    summary : RunSummary
        What the run cost and how it ended.
    """

    path: Path
    summary: object

    def read(self):
        """The file's contents (an ``OutputFile``)."""
        from warpsonar.output import read_output

        return read_output(self.path)


class RunFailed(RuntimeError):
    """A run stopped early (blow-up); what it computed was written. ``.result`` holds it."""

    def __init__(self, message: str, result: SimulationResult, path: Path | None):
        super().__init__(message)
        self.result, self.path = result, path


def builtin_scene_text(name: str = "reference") -> str:
    """The TOML text of a scene shipped with warpsonar."""
    if name not in BUILTIN_SCENES:
        raise SceneError(f"there is no built-in scene '{name}'; built-in scenes: {', '.join(BUILTIN_SCENES)}")
    return resources.files("warpsonar").joinpath(f"scenes/{name}.toml").read_text()


def builtin_scene(name: str = "reference"):
    from warpsonar.scene import parse_scene

    return parse_scene(builtin_scene_text(name), base_dir=".", name=f"built-in scene '{name}'")


def quick_scene(scene):
    """The same scene at half the resolution (never below 6 points per wavelength): a fast check."""
    g = scene.grid
    if g.dx is not None:
        f_max = scene.max_frequency()
        dx = min(2 * g.dx, scene.min_sound_speed() / (6 * f_max))
        grid = dataclasses.replace(g, dx=max(dx, g.dx))
    else:
        grid = dataclasses.replace(g, ppw=max(6.0, g.ppw / 2))
    return dataclasses.replace(scene, grid=grid)


def run_scene(scene, output=None, device: str = "cpu", progress: bool | None = None,
              quick: bool = False, threads: int | None = None, callback=None, layout=None,
              overwrite: bool = False, extra_attrs: dict | None = None, keep: bool = True,
              **simulation_options) -> SimulationResult | StoredRun:
    """Simulate ``scene`` and write its HDF5 file: the Python face of ``warpsonar run``.

    Parameters
    ----------
    scene
        A ``Scene``, or a scene file's path.
    output
        The HDF5 file (default: the scene's ``[output] file``); ``False`` writes none. It is
        checked before any work (``warpsonar.destination.check_destination``): a folder, a folder
        that cannot be written, a file that is not a warpsonar output, a complete result without
        ``overwrite``, or too little free space is refused with a ``SceneError``.
    device, threads, progress
        The Warp device, CPU threads, and a progress bar (default: only on a terminal).
    quick
        Half the resolution (``quick_scene``), a fast check.
    callback
        ``callback(sim, n)``, as for ``Simulation.run``.
    layout
        A ``TileLayout``, ``"auto"`` or resolved tiles; its text goes into the file. Without one,
        a scene with a ``[tiles]`` rule runs on its automatic layout. ``"auto"`` runs
        ``choose_layout``'s: the automatic layout's tiles, or the uniform tile of their predicted
        accuracy where that is predicted to be cheaper (the sentence saying which is logged and
        heads the layout's text in the file).
    overwrite
        Replace a complete result already in ``output``.
    extra_attrs
        More root attributes of the file (the command line records the scene file's path).
    keep
        The receiver traces, source signals and snapshots go to the file as the run goes, a
        window of steps at a time. True: they are also kept in memory for the returned
        ``SimulationResult``. False (the command line): they are held only in the file, so the
        run's memory does not grow with its duration, and a ``StoredRun`` is returned.
    **simulation_options
        ``courant``, ``allow_unstable``, ``check_interval``, ... for ``Simulation``.

    Returns
    -------
    SimulationResult or StoredRun
        The run (``keep=False``: its file and summary). The file also holds the scene's text and
        the files it reads (``referenced_files``), so that ``rerun`` reproduces the run from the
        file alone; a scene built in Python, which has no text, is written as TOML by
        ``scene_toml`` (a scene with a piece that a scene file cannot hold, such as a
        ``FunctionSoundSpeed``, is logged as a warning and its file holds no scene text).

    Raises
    ------
    RunFailed
        After writing the file (marked incomplete), when the field blew up; or when the file
        could not be written where asked (the result is then saved beside the scene or in the
        working folder, and ``.path`` says where).
    KeyboardInterrupt
        After writing the file, on Ctrl-C (``Terminated`` for SIGTERM or SIGHUP under the command
        line). A run that did not complete never replaces a complete result: it goes beside it
        (``NAME.interrupted.h5``).
    """
    from warpsonar.destination import OutputFailed, check_destination, check_room, write_destination
    from warpsonar.termination import deferred

    if isinstance(scene, (str, os.PathLike)):       # a scene file's path, the natural first try
        from warpsonar.scene import load_scene

        scene = load_scene(scene)

    dest = None
    if output is not False:
        dest = check_destination(output if output is not None else scene.output.file, overwrite=overwrite)
        text = scene_file_text(scene)                # before --quick: rerun halves the resolution itself
    if layout is None and scene.tiles is not None:
        layout = "auto"
    if quick and layout is not None and not (isinstance(layout, str) and layout == "auto"):
        raise SceneError("--quick halves the scene's [grid] resolution, but a tile layout file sets every "
                         "tile's spacing itself: run it without --quick, or with --tiles auto (which follows "
                         "the scene's resolution)")
    if quick:
        scene = quick_scene(scene)
    extra = {"quick": bool(quick), **(extra_attrs or {})}
    if isinstance(layout, str) and layout == "auto":
        from warpsonar.coupling.automatic import choose_layout

        choice = choose_layout(scene)
        log.info("%s", choice.reason)
        layout = choice.layout
    if dest is None and not keep:
        raise SceneError("keep=False keeps the run's records only in its file: give an output file")
    sim = Simulation(scene, layout, device=device, threads=threads, in_memory=keep, **simulation_options)
    memory = writer = None
    try:
        if dest is not None and sim.discretisation.resources is not None:
            check_room(dest, sim.discretisation.resources.file_bytes)
        if layout is not None:
            extra.update(tile_layout=layout.text if hasattr(layout, "text") else "", tiles=len(sim.tiles))
        records = []
        if keep:
            memory = MemoryRecord(len(scene.receivers), len(scene.sources), sim.n_samples)
            records.append(memory)
        if dest is not None:
            writer = ResultWriter.for_simulation(sim, temporary_path(dest.target))
            records.append(writer)
        summary = sim.run_into(records[0] if len(records) == 1 else Records(*records), progress=progress,
                               callback=callback)
    except BaseException as e:
        if writer is not None:
            writer.abort()
        if isinstance(e, OSError) and writer is not None:
            raise OutputFailed(f"could not write '{dest.target}' during the run ({e.strerror or e}); nothing "
                               f"was saved", None) from None
        raise
    finally:
        sim.close()
    result = sim.result(summary, memory) if keep else None
    path = None
    if dest is not None:
        files = scene_files(scene) if text == getattr(scene, "text", "") else ()     # scene_toml: inline
        if result is not None:
            result = dataclasses.replace(result, scene_files=files, scene_text=text)
        fallbacks = tuple(dict.fromkeys(str(Path(d).resolve()) for d in (scene.base_dir, ".")))
        with deferred():
            try:
                try:
                    writer.describe(summary, text, files, extra)
                except OSError:
                    writer.abort()
                    writer = None
                    if result is None:
                        raise

                def write(p):
                    if writer is None:                       # describing it failed: from memory
                        return write_result(result, p, extra_attrs=extra)
                    if writer.path.exists():
                        writer.close()
                        return Path(shutil.move(writer.path, p))
                    return writer.copy_to(p)               # its folder went away under the run

                path = write_destination(dest, write, complete=summary.complete, fallbacks=fallbacks)
            except OSError as e:
                if writer is not None:
                    writer.abort()
                saved = e.path if isinstance(e, OutputFailed) else None
                message = str(e) if isinstance(e, OutputFailed) else f"could not write '{dest.target}' ({e})"
                log.error("%s", message)
                raise RunFailed(message, result if result is not None else StoredRun(saved, summary),
                                saved) from None
        log.info("wrote %s (%s)", path, summary.status)
    if result is None:
        result = StoredRun(path, summary)
    if summary.status == "interrupted":
        where = f"; what was computed is in {path}" if path is not None else ""
        cause = sim.interruption
        if isinstance(cause, Terminated):
            raise Terminated(cause.signum, summary.message + where)
        raise KeyboardInterrupt(summary.message + where)
    if not summary.complete:
        raise RunFailed(summary.message, result, path)
    return result


def scene_files(scene) -> tuple[tuple[str, bytes], ...]:
    """(name, bytes) of each file the scene's text reads, from its folder (none for a scene
    built in Python, which has no text)."""
    if not getattr(scene, "text", ""):
        return ()
    from warpsonar.scene.reader import referenced_files

    out = []
    for name in referenced_files(scene.text):
        try:
            out.append((name, (Path(scene.base_dir) / name).read_bytes()))
        except OSError:                       # read when the scene was parsed; gone since
            log.warning("the scene's file '%s' could not be read again: the output file does not hold it", name)
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class RerunResult:
    """A run reproduced from its file (``rerun``).

    Attributes
    ----------
    result : SimulationResult
        The new run.
    identical : bool
        Whether its traces equal the file's bit for bit.
    max_difference : float
        The largest difference relative to each trace's peak (``trace_difference``).
    original_status : str
        The file's ``status``.
    """

    result: SimulationResult
    identical: bool
    max_difference: float
    original_status: str


def rerun(path, output=None, device: str = "cpu", progress: bool | None = None,
          overwrite: bool = False) -> RerunResult:
    """Run again the scene a warpsonar output file holds and compare the traces with the file's.

    The file holds the scene's text (for a scene built in Python, the TOML ``scene_toml`` wrote),
    the files it read, its tile layout and whether it ran ``--quick``: the rerun is bit for bit
    on the same machine and Warp version.

    Parameters
    ----------
    path
        The warpsonar output file.
    output
        Write the new run too (None: no file).
    device, progress, overwrite
        As for ``run_scene``.

    Returns
    -------
    RerunResult

    Raises
    ------
    SceneError
        A file without a scene's text (its scene had a piece with no TOML form, such as a
        ``FunctionSoundSpeed``, or the file was not written by ``run_scene``), or whose scene no
        longer parses.
    """
    import numpy as np

    from warpsonar.output import file_scene, read_output

    f = read_output(path)
    if not str(f.attrs.get("scene_toml", "")):
        raise SceneError(f"'{path}' holds no scene text (its scene was built in Python with a piece that a scene "
                         f"file cannot hold, such as a FunctionSoundSpeed, or the file was not written by "
                         f"run_scene): it cannot be rerun from the file; run the script that built it again")
    with file_scene(f, name=f"the scene of '{path}'") as scene:
        if bool(f.attrs.get("quick", False)):
            scene = quick_scene(scene)
        layout = None
        if str(f.attrs.get("tile_layout", "")):
            from warpsonar.coupling.layout import parse_layout

            layout = parse_layout(str(f.attrs["tile_layout"]), name=f"the tile layout of '{path}'")
        try:
            result = run_scene(scene, output=False if output is None else output, device=device,
                               progress=progress, layout=layout, overwrite=overwrite,
                               extra_attrs={"rerun_of": str(path)})
        except RunFailed as e:
            result = e.result
    old, new = f.receiver_pressure, result.receiver_pressure
    if not bool(f.attrs.get("complete", True)):          # an interrupted file: its computed part
        new = new[:, :old.shape[1]]
    if old.shape != new.shape:
        return RerunResult(result, False, float("inf"), str(f.attrs.get("status", "")))
    return RerunResult(result, bool(np.array_equal(old, new)), trace_difference(new, old),
                       str(f.attrs.get("status", "")))


def trace_difference(new, old) -> float:
    """The largest difference of ``new`` from ``old`` ([n_traces, n_samples]), relative to each
    trace's peak in ``old`` (absolute for a trace that is zero throughout; 0 for no samples)."""
    import numpy as np

    old, new = np.asarray(old, dtype=float), np.asarray(new, dtype=float)
    if not old.size:
        return 0.0
    peak = np.max(np.abs(old), axis=1, keepdims=True)
    return float(np.max(np.abs(new - old) / np.where(peak > 0, peak, 1.0)))
