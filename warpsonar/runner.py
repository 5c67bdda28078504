"""Run a scene end to end: simulate, write the HDF5 file, report. The Python face of
``warpsonar run``."""

from __future__ import annotations

import dataclasses
import logging
from importlib import resources
from pathlib import Path

from warpsonar.errors import SceneError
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
              **simulation_options) -> SimulationResult:
    """Simulate ``scene`` and write its HDF5 file (``output`` or the scene's ``[output] file``).

    Returns the ``SimulationResult``. A blow-up still writes the file (marked incomplete)
    and then raises ``RunFailed``; Ctrl-C writes it and re-raises ``KeyboardInterrupt``.
    ``output=False`` skips the file. ``callback`` goes to ``Simulation.run``; other
    keywords (``courant``, ``allow_unstable``, ``check_interval``, ...) to ``Simulation``.
    ``layout``: a ``TileLayout`` (or ``"auto"``, or resolved tiles) to
    run on tiles; a layout's text goes into the file's attributes.
    Without one, a scene with a ``[tiles]`` rule runs on its automatic layout.
    """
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
    if layout is not None:
        extra.update(tile_layout=layout.text if hasattr(layout, "text") else "", tiles=len(sim.tiles))
    try:
        result = sim.run(progress=progress, callback=callback)
    finally:
        sim.close()
    path = None
    if output is not False:
        path = Path(output if output is not None else scene.output.file)
        write_result(result, path, extra_attrs=extra)
        log.info("wrote %s (%s)", path, result.summary.status)
    if result.summary.status == "interrupted":
        raise KeyboardInterrupt(result.summary.message)
    if not result.summary.complete:
        raise RunFailed(result.summary.message, result, path)
    return result
