"""Run a scene end to end: simulate, write the HDF5 file, report. The Python face of
``warpsonar run``."""

from __future__ import annotations

import dataclasses
import logging
import os
from importlib import resources
from pathlib import Path

from warpsonar.errors import SceneError, Terminated
from warpsonar.output import write_result
from warpsonar.solver.simulation import Simulation, SimulationResult

log = logging.getLogger("warpsonar")

BUILTIN_SCENES = ("reference",)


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
              overwrite: bool = False, **simulation_options) -> SimulationResult:
    """Simulate ``scene`` (a ``Scene``, or a scene file's path) and write its HDF5 file (``output``
    or the scene's ``[output] file``).

    The destination is checked before any work (warpsonar/destination.py): a folder, a folder
    that cannot be written, a file that is not a warpsonar output, a complete result without
    ``overwrite``, or too little free space for the file is refused with a SceneError. Returns
    the ``SimulationResult``. A blow-up still writes the file (marked incomplete) and then raises
    ``RunFailed``; Ctrl-C (or SIGTERM, SIGHUP under the command line) writes it and raises
    ``KeyboardInterrupt`` (``Terminated`` for a signal) again. A run that did not complete goes
    beside a complete result it would replace (``NAME.interrupted.h5``). If the file cannot be
    written at the end, the result is saved beside the scene or in the working folder and
    ``RunFailed`` says where. ``output=False`` skips the file. ``callback`` goes to
    ``Simulation.run``; other keywords (``courant``, ``allow_unstable``, ``check_interval``, ...)
    to ``Simulation``. ``layout``: a ``TileLayout`` (or ``"auto"``, or resolved tiles) to run on
    tiles; a layout's text goes into the file's attributes. Without one, a scene with a
    ``[tiles]`` rule runs on its automatic layout.
    """
    from warpsonar.destination import OutputFailed, check_destination, check_room, write_destination
    from warpsonar.termination import deferred

    if isinstance(scene, (str, os.PathLike)):       # a scene file's path, the natural first try
        from warpsonar.scene import load_scene

        scene = load_scene(scene)

    dest = None
    if output is not False:
        dest = check_destination(output if output is not None else scene.output.file, overwrite=overwrite)
    if layout is None and scene.tiles is not None:
        layout = "auto"
    if quick and layout is not None and not (isinstance(layout, str) and layout == "auto"):
        raise SceneError("--quick halves the scene's [grid] resolution, but a tile layout file sets every "
                         "tile's spacing itself: run it without --quick, or with --tiles auto (which follows "
                         "the scene's resolution)")
    if quick:
        scene = quick_scene(scene)
    extra = {"quick": bool(quick)}
    if isinstance(layout, str) and layout == "auto":
        from warpsonar.coupling.layout import auto_layout

        layout = auto_layout(scene)
    sim = Simulation(scene, layout, device=device, threads=threads, **simulation_options)
    try:
        if dest is not None:
            check_room(dest, sim.file_bytes())
        if layout is not None:
            extra.update(tile_layout=layout.text if hasattr(layout, "text") else "", tiles=len(sim.tiles))
        result = sim.run(progress=progress, callback=callback)
    finally:
        sim.close()
    path = None
    if dest is not None:
        fallbacks = tuple(dict.fromkeys(str(Path(d).resolve()) for d in (scene.base_dir, ".")))
        with deferred():
            try:
                path = write_destination(dest, lambda p: write_result(result, p, extra_attrs=extra),
                                         complete=result.summary.complete, fallbacks=fallbacks)
            except OutputFailed as e:
                log.error("%s", e)
                raise RunFailed(str(e), result, e.path) from None
        log.info("wrote %s (%s)", path, result.summary.status)
    if result.summary.status == "interrupted":
        where = f"; what was computed is in {path}" if path is not None else ""
        cause = sim.interruption
        if isinstance(cause, Terminated):
            raise Terminated(cause.signum, result.summary.message + where)
        raise KeyboardInterrupt(result.summary.message + where)
    if not result.summary.complete:
        raise RunFailed(result.summary.message, result, path)
    return result
