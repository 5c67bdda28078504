"""The physical description of a scene: water and its sound speed, boundaries, seabed and
objects, sources and receivers, run settings (:mod:`.description`), its TOML reader
(:mod:`.reader`), the source signals (:mod:`.signals`) and seabed shapes (:mod:`.seabed`).
Nothing here knows a grid: the discretisation is :mod:`warpsonar.grid` and
:mod:`warpsonar.coupling`."""

from warpsonar.scene.description import *  # noqa: F401,F403
from warpsonar.scene.description import __all__ as _description_names
from warpsonar.scene.reader import load_scene, parse_scene  # noqa: F401

__all__ = list(_description_names)
