"""warpsonar: FDTD simulation of the active-sonar process on tiles, with NVIDIA Warp kernels.

The layers, each importing only those before it (docs/index.md draws the map):
``warpsonar.scene`` (the physical description) → ``warpsonar.grid`` (one tile's
discretisation) → ``warpsonar.coupling`` (layouts of several tiles, their interface, the
discretisation of a scene on a layout) → ``warpsonar.kernels`` (Warp kernels) →
``warpsonar.solver`` (device state and the time loop) → ``warpsonar.output`` (HDF5),
``warpsonar.processing`` (signal processing), ``warpsonar.studies`` → ``warpsonar.sonar``,
``warpsonar.plan``, ``warpsonar.runner`` → ``warpsonar.cli``.
"""

__version__ = "0.1.0"

from warpsonar.errors import SceneError  # noqa: E402


def __getattr__(name):
    # the public API, imported lazily so that ``import warpsonar`` does not start Warp
    lazy = {
        "load_scene": ("scene", "load_scene"), "parse_scene": ("scene", "parse_scene"),
        "scene_toml": ("scene", "scene_toml"),
        "Scene": ("scene", "Scene"), "Simulation": ("solver.simulation", "Simulation"),
        "SimulationResult": ("solver.simulation", "SimulationResult"), "run_scene": ("runner", "run_scene"),
        "builtin_scene": ("runner", "builtin_scene"), "RunFailed": ("runner", "RunFailed"),
        "StoredRun": ("runner", "StoredRun"),
        "read_output": ("output", "read_output"), "write_result": ("output", "write_result"),
        "single_tile": ("grid.tiles", "single_tile"), "Tile": ("grid.tiles", "Tile"),
        "load_layout": ("coupling.layout", "load_layout"), "parse_layout": ("coupling.layout", "parse_layout"),
        "auto_layout": ("coupling.automatic", "auto_layout"), "choose_layout": ("coupling.automatic", "choose_layout"),
        "TiledSimulation": ("solver.coupled", "TiledSimulation"),
        "discretise": ("coupling.discretisation", "discretise"),
        "run_study": ("studies.accuracy", "run_study"), "run_suite": ("studies.stability", "run_suite"),
        "sidescan": ("sonar.sidescan", "sidescan"), "ping_scenes": ("sonar.pings", "ping_scenes"),
    }
    if name in lazy:
        import importlib

        mod, attr = lazy[name]
        return getattr(importlib.import_module(f".{mod}", __name__), attr)
    raise AttributeError(f"module 'warpsonar' has no attribute '{name}'")


__all__ = ["SceneError", "load_scene", "parse_scene", "scene_toml", "Scene", "Simulation", "SimulationResult",
           "run_scene", "builtin_scene", "RunFailed", "StoredRun", "read_output", "write_result", "single_tile", "Tile",
           "load_layout",
           "parse_layout", "auto_layout", "choose_layout", "TiledSimulation", "discretise", "run_study", "run_suite", "sidescan",
           "ping_scenes"]
