"""The physical description of a scene: its axes and sides (``axes``), its domain (``domain``), water and sound speed
(``water``), the kinds of its sides (``boundary``), sources and receivers (``sources``), seabed
and objects (``media``), the run's requested settings (``settings``), the whole scene
(``description``), its TOML reader (``reader``) and writer (``writer``), the source signals
(``signals``) and seabed shapes (``seabed``). Nothing here knows a grid: the discretisation is ``warpsonar.grid`` and
``warpsonar.coupling``."""

from warpsonar.scene.domain import Domain
from warpsonar.scene.water import (SoundSpeed, UniformSoundSpeed, ProfileSoundSpeed, DepthProfile, MunkSoundSpeed,
                                   ChannelSoundSpeed, FieldSoundSpeed, FunctionSoundSpeed, Water)
from warpsonar.scene.boundary import BOUNDARY_KINDS, SIDES, AbsorbingLayer, Boundary
from warpsonar.scene.sources import PointSource, Receiver, SourceArray, ReceiverArray
from warpsonar.scene.settings import (DTYPES, AVERAGINGS, INTERPOLATIONS, DEFAULT_PPW, GridSpec, TimeSpec, TilesRule,
                                      OutputSpec)
from warpsonar.scene.media import (MAX_ATTENUATION, Fluid, SedimentLayer, SEABED_KINDS, SeabedSpec, OBJECT_MATERIALS,
                                   OBJECT_SHAPES, SceneObject, Circle, Polygon)
from warpsonar.scene.description import Scene
from warpsonar.scene.reader import load_scene, parse_scene
from warpsonar.scene.writer import scene_toml

__all__ = [
    "Domain", "SoundSpeed", "UniformSoundSpeed", "ProfileSoundSpeed", "DepthProfile", "MunkSoundSpeed",
    "ChannelSoundSpeed", "FieldSoundSpeed", "FunctionSoundSpeed", "Water", "BOUNDARY_KINDS", "SIDES",
    "AbsorbingLayer", "Boundary", "PointSource", "Receiver", "SourceArray", "ReceiverArray", "DTYPES",
    "AVERAGINGS", "INTERPOLATIONS", "DEFAULT_PPW", "GridSpec", "TimeSpec", "TilesRule", "OutputSpec",
    "MAX_ATTENUATION", "Fluid", "SedimentLayer", "SEABED_KINDS", "SeabedSpec", "OBJECT_MATERIALS",
    "OBJECT_SHAPES", "SceneObject", "Circle", "Polygon", "Scene", "load_scene", "parse_scene", "scene_toml",
]
