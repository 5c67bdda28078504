"""warpsonar: FDTD simulation of the active-sonar process on tiles, with NVIDIA Warp kernels.

The layers: :mod:`warpsonar.scene` (the physics) → :mod:`warpsonar.tiling` (the discretisation)
→ :mod:`warpsonar.stepper` (device state and the launches of a step) →
:mod:`warpsonar.simulation` (the time loop) → :mod:`warpsonar.output` (HDF5).
"""

__version__ = "0.1.0"

from .errors import SceneError  # noqa: E402


def __getattr__(name):
    # the public API, imported lazily so that ``import warpsonar`` does not start Warp
    lazy = {
        "load_scene": ("scene", "load_scene"), "parse_scene": ("scene", "parse_scene"),
        "Scene": ("scene", "Scene"), "Simulation": ("simulation", "Simulation"),
        "SimulationResult": ("simulation", "SimulationResult"), "run_scene": ("runner", "run_scene"),
        "builtin_scene": ("runner", "builtin_scene"), "RunFailed": ("runner", "RunFailed"),
        "read_output": ("output", "read_output"), "write_result": ("output", "write_result"),
        "single_tile": ("tiling", "single_tile"), "Tile": ("tiling", "Tile"),
        "load_layout": ("layout", "load_layout"), "parse_layout": ("layout", "parse_layout"),
        "auto_layout": ("layout", "auto_layout"), "TiledSimulation": ("tiled", "TiledSimulation"),
        "discretise": ("discretisation", "discretise"),
        "run_study": ("study", "run_study"), "run_suite": ("stability", "run_suite"),
        "sidescan": ("sidescan", "sidescan"), "ping_scenes": ("pings", "ping_scenes"),
    }
    if name in lazy:
        import importlib

        mod, attr = lazy[name]
        return getattr(importlib.import_module(f".{mod}", __name__), attr)
    raise AttributeError(f"module 'warpsonar' has no attribute '{name}'")


__all__ = ["SceneError", "load_scene", "parse_scene", "Scene", "Simulation", "SimulationResult",
           "run_scene", "builtin_scene", "RunFailed", "read_output", "write_result", "single_tile", "Tile",
           "load_layout", "parse_layout", "auto_layout", "TiledSimulation", "discretise", "run_study", "run_suite", "sidescan",
           "ping_scenes"]
