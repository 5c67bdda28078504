"""The physical description of a scene, kept apart from its discretisation.

A ``Scene`` holds the domain (metres; x = range, z = depth positive down, the sea surface
at the top), the water (sound speed c(x, z) in m/s, density in kg/m³), the kinds of the four
edges, the seabed (its shape and kind: pressure release, rigid, or fluid sediments in layers over
a half-space), the objects (circles and polygons of a fluid, pressure-release or rigid), the
point sources (arrays expanded into their elements) and receivers, and the run's requested
grid, time and output settings. Every class is a frozen dataclass that validates
its fields on construction and raises ``SceneError`` with one sentence
naming the field (``GridSpec.courant``, or ``grid.courant`` while a scene file is parsed).

Scene files are TOML (``parse_scene``, ``load_scene``); every key is documented with
its unit and default in ``docs/scene.md``.

This module imports numpy (and scipy for interpolation) only; no Warp.
"""

from __future__ import annotations

import dataclasses
import logging
import pathlib
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.checks import describe_value, in_file, key_name
from warpsonar.checks import set_field as _set
from warpsonar.scene.boundary import Boundary
from warpsonar.scene.domain import Domain, _outside
from warpsonar.scene.fields import _fmt_pos
from warpsonar.scene.media import Fluid, Polygon, SceneObject, SeabedSpec, _overlap
from warpsonar.scene.settings import GridSpec, OutputSpec, TilesRule, TimeSpec, _PPW_WARN
from warpsonar.scene.sources import PointSource, Receiver, ReceiverArray, SourceArray
from warpsonar.scene.water import DepthProfile, FunctionSoundSpeed, Water

log = logging.getLogger(__name__)

__all__ = ["Scene"]


def _expand(items: Any, kind: type, array_kind: type, field_name: str) -> tuple:
    if isinstance(items, (kind, array_kind)):
        items = (items,)
    if not isinstance(items, (list, tuple)):
        raise SceneError(f"Scene.{field_name} must be a tuple of {kind.__name__}, got "
                         f"{describe_value(items)}")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, array_kind):
            out.extend(item.elements())
        elif isinstance(item, kind):
            out.append(item)
        else:
            raise SceneError(f"Scene.{field_name}[{i}] must be a {kind.__name__} or "
                             f"{array_kind.__name__}, got {describe_value(item)}")
    return tuple(out)


_FUNCTION_PROBE = 201      # nodes per axis used to estimate the bounds of a FunctionSoundSpeed


def _point(field_name: str, i: int, item, what: str = "position") -> str:
    """How a message names a source's or receiver's field: its file table (``source 'tx'``)
    while a scene file is read, else the dataclass path (``Scene.sources[0].position of 'tx'``)."""
    if in_file():
        kind = "source" if field_name == "sources" else "receiver"
        return f"{kind} '{item.name}'" + ("" if what == "position" else f" {what}")
    return f"Scene.{field_name}[{i}].{what}" + (f" of '{item.name}'" if what == "position" else "")


@dataclass(frozen=True)
class Scene:
    """A complete physical scene plus the requested grid, time and output settings.

    A ``grid.dx`` that gives fewer than 4 points per wavelength is logged as a warning.

    Attributes
    ----------
    domain
        The area of interest.
    water
        The water column.
    boundary
        The kind of each edge of the domain.
    sources
        Point sources (arrays expanded, in file order; a ``SourceArray`` given here is
        expanded too).
    receivers
        Point receivers (arrays expanded likewise; a ``ReceiverArray`` too).
    grid
        The requested discretisation.
    time
        How long to run.
    output
        Where results go.
    text
        The scene file's TOML (provenance).
    base_dir
        The folder relative file names refer to.
    seabed
        A ``SeabedSpec``, or None.
    objects
        A tuple of ``Circle`` and ``Polygon``; an object without a name is named
        ``object<k>`` by its position.
    tiles
        A ``TilesRule``, or None: run on an automatic tile layout by that rule.

    Raises
    ------
    SceneError
        Unless there is at least one source and one receiver, all inside the domain, with
        unique names; sources and receivers lie above the seabed and outside every object;
        every object lies at least partly inside the domain, no two objects overlap (touching
        is allowed) and object names are unique.
    """

    domain: Domain
    water: Water
    boundary: Boundary
    sources: tuple[PointSource, ...]
    receivers: tuple[Receiver, ...]
    grid: GridSpec
    time: TimeSpec
    output: OutputSpec
    text: str = ""
    base_dir: str = "."
    seabed: "SeabedSpec | None" = None
    objects: tuple = ()
    tiles: "TilesRule | None" = None

    def __post_init__(self):
        for name, cls in (("domain", Domain), ("water", Water), ("boundary", Boundary),
                          ("grid", GridSpec), ("time", TimeSpec), ("output", OutputSpec)):
            if not isinstance(getattr(self, name), cls):
                raise SceneError(f"Scene.{name} must be a {cls.__name__}, got "
                                 f"{describe_value(getattr(self, name))}")
        if self.tiles is not None and not isinstance(self.tiles, TilesRule):
            raise SceneError(f"Scene.tiles must be a TilesRule or None, got {describe_value(self.tiles)}")
        _set(self, "sources", _expand(self.sources, PointSource, SourceArray, "sources"))
        _set(self, "receivers", _expand(self.receivers, Receiver, ReceiverArray, "receivers"))
        if not self.sources:
            raise SceneError("the scene has no sources: add a [[source]] or [[source_array]]")
        if not self.receivers:
            raise SceneError("the scene has no receivers: add a [[receiver]] or "
                             "[[receiver_array]]")
        for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
            seen: dict[str, int] = {}
            for i, item in enumerate(items):
                if item.name in seen:
                    raise SceneError(f"{_point(field_name, i, item, 'name')} = '{item.name}' is also the "
                                     f"name of {field_name}[{seen[item.name]}]: names must be "
                                     f"unique")
                seen[item.name] = i
                _outside(self.domain, _point(field_name, i, item),
                         item.position, "move it inside or enlarge the domain")
        if self.seabed is not None:
            if not isinstance(self.seabed, SeabedSpec):
                raise SceneError(f"Scene.seabed must be a SeabedSpec, got {describe_value(self.seabed)}")
            xs = np.linspace(*self.domain.x, 257)
            top = float(np.min(self.seabed.shape.depth(xs)))
            if top >= self.domain.z[1]:
                log.warning("the seabed lies wholly below the domain (its shallowest point, z = %g m, is at or "
                            "below the domain's bottom, z = %g m): it has no effect; move it up or deepen the "
                            "domain", top, self.domain.z[1])
            # below a fluid seabed sound travels on (buried hydrophones, sources in the sediment);
            # below a pressure-release or rigid one there is no field
            for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
                for i, item in enumerate(items):
                    zb = float(self.seabed.shape.depth(np.array([item.position[0]]))[0])
                    if item.position[1] >= zb and not self.seabed.is_fluid:
                        raise SceneError(f"{_point(field_name, i, item)} "
                                         f"{_fmt_pos(item.position)} is not above the seabed (z = {zb:g} m "
                                         f"there) and a {self.seabed.kind} seabed has no field below it: move it into the water")
        self._check_objects()
        if isinstance(self.base_dir, pathlib.PurePath):
            _set(self, "base_dir", str(self.base_dir))
        for name in ("text", "base_dir"):
            if not isinstance(getattr(self, name), str):
                raise SceneError(f"Scene.{name} must be a string, got "
                                 f"{describe_value(getattr(self, name))}")
        if self.grid.dx is not None:
            ppw = self.points_per_wavelength()
            if ppw < _PPW_WARN:
                log.warning("grid.dx = %g m gives %.3g points per wavelength (c_min = %g m/s, "
                            "f_max = %g Hz), below %g: dispersion error will dominate the result",
                            self.grid.dx, ppw, self.min_sound_speed(), self.max_frequency(),
                            _PPW_WARN)

    def _check_objects(self) -> None:
        ok = key_name(self, "objects")      # "Scene.objects"; "object" while a scene file is parsed
        objects = self.objects
        if isinstance(objects, SceneObject):
            objects = (objects,)
        if not isinstance(objects, (list, tuple)):
            raise SceneError(f"{ok} must be a tuple of Circle and Polygon, got {describe_value(objects)}")
        named = []
        for k, obj in enumerate(objects):
            if not isinstance(obj, SceneObject):
                raise SceneError(f"{ok}[{k}] must be a Circle or a Polygon, got {describe_value(obj)}")
            named.append(obj if obj.name else dataclasses.replace(obj, name=f"object{k}"))
        objects = tuple(named)
        _set(self, "objects", objects)
        labels = [f"{ok}[{k}] '{obj.name}'" for k, obj in enumerate(objects)]
        seen: dict[str, int] = {}
        for k, obj in enumerate(objects):
            if obj.name in seen:
                raise SceneError(f"{ok}[{k}].name = '{obj.name}' is also the name of {ok}[{seen[obj.name]}]: "
                                 f"names must be unique")
            seen[obj.name] = k
        (x0, x1), (z0, z1) = self.domain.x, self.domain.z
        rect = Polygon(((x0, z0), (x1, z0), (x1, z1), (x0, z1)), "rigid", "domain")
        for k, obj in enumerate(objects):
            if not _overlap(obj, rect):
                (ox0, ox1), (oz0, oz1) = obj.bounds()
                raise SceneError(f"{labels[k]} (x = [{ox0:g}, {ox1:g}], z = [{oz0:g}, {oz1:g}] m) lies outside "
                                 f"the domain {self.domain.describe()}: move it inside or enlarge the domain")
        for k in range(len(objects)):
            for m in range(k):
                if _overlap(objects[m], objects[k]):
                    raise SceneError(f"{labels[k]} overlaps {labels[m]}: objects must not overlap (they "
                                     f"may touch); move or shrink one of them")
        for field_name, items in (("sources", self.sources), ("receivers", self.receivers)):
            if not objects or not items:
                continue
            pos = np.array([item.position for item in items])
            for k, obj in enumerate(objects):
                inside = obj.contains(pos[:, 0], pos[:, 1])
                if inside.any():
                    i = int(np.argmax(inside))
                    raise SceneError(f"{_point(field_name, i, items[i])} "
                                     f"{_fmt_pos(items[i].position)} lies inside {labels[k]}: move it out "
                                     f"of the object")

    @cached_property
    def _max_frequency(self) -> float:
        return max(s.signal.max_frequency() for s in self.sources)

    def max_frequency(self) -> float:
        """Highest frequency over all sources (Hz), each the upper −6 dB spectral edge."""
        return self._max_frequency

    def _speed_bounds(self) -> tuple[float, float]:
        c = self.water.sound_speed
        if isinstance(c, DepthProfile):
            return c.bounds_in(self.domain.z)
        if isinstance(c, FunctionSoundSpeed) and not c.is_sampled:
            c.sample(np.linspace(*self.domain.x, _FUNCTION_PROBE),
                     np.linspace(*self.domain.z, _FUNCTION_PROBE))
        return c.bounds()

    def _media_speeds(self) -> list[float]:
        """Sound speeds (m/s) of the sediments that reach into the domain and of fluid objects."""
        speeds = []
        sb = self.seabed
        if sb is not None and sb.is_fluid:
            x = np.linspace(*self.domain.x, _FUNCTION_PROBE * 10)
            nodes = getattr(sb.shape, "nodes", None)
            nodes = np.asarray(sb.shape.x) if nodes is None and hasattr(sb.shape, "x") else nodes
            if nodes is not None:
                nodes = np.asarray(nodes, dtype=np.float64)
                x = np.concatenate([x, nodes[(nodes >= self.domain.x[0]) & (nodes <= self.domain.x[1])]])
            tops = sb.boundaries(x).min(axis=1)          # the shallowest top of each material
            speeds += [m.sound_speed for m, top in zip(sb.materials(), tops) if top < self.domain.z[1]]
        speeds += [o.material.sound_speed for o in self.objects if o.is_fluid]
        return speeds

    def min_sound_speed(self) -> float:
        """Slowest sound speed (m/s) over the water, the seabed's sediments and fluid objects.

        The sediments are those whose top lies above the domain's bottom edge somewhere. For a
        FunctionSoundSpeed, the minimum over what has been sampled (a 201 × 201 probe of the
        domain if nothing has been).
        """
        return min([self._speed_bounds()[0], *self._media_speeds()])

    def max_sound_speed(self) -> float:
        """Fastest sound speed (m/s), over the same media as ``min_sound_speed``."""
        return max([self._speed_bounds()[1], *self._media_speeds()])

    def has_variable_density(self) -> bool:
        """Whether the scene needs the variable-density operator ρ∇·(ρ⁻¹∇p): a fluid or rigid
        seabed, a rigid object, a fluid object whose density differs from the water's, or any
        attenuation > 0. Pressure-release seabeds and objects (p = 0) and fluid objects that
        differ from the water in sound speed only keep the constant-density operator."""
        sb = self.seabed
        if sb is not None and sb.kind in ("fluid", "rigid"):
            return True
        for obj in self.objects:
            m = obj.material
            if isinstance(m, str) and m == "rigid":
                return True
            if isinstance(m, Fluid) and (m.density != self.water.density or m.attenuation > 0):
                return True
        return False

    def spacing(self) -> float:
        """Node spacing (m): ``grid.dx``, or c_min / (f_max · ppw)."""
        if self.grid.dx is not None:
            return self.grid.dx
        return self.min_sound_speed() / (self.max_frequency() * self.grid.ppw)

    def points_per_wavelength(self) -> float:
        """c_min / (f_max · h): ``grid.ppw``, or what ``grid.dx`` gives."""
        if self.grid.dx is None:
            return self.grid.ppw
        return self.min_sound_speed() / (self.max_frequency() * self.grid.dx)

    def with_grid(self, **changes: Any) -> "Scene":
        """A copy with grid settings changed; giving ``dx`` clears ``ppw`` and vice versa.

        Parameters
        ----------
        **changes
            ``GridSpec`` fields and their new values.
        """
        if "dx" in changes and "ppw" not in changes:
            changes["ppw"] = None
        if "ppw" in changes and "dx" not in changes:
            changes["dx"] = None
        return dataclasses.replace(self, grid=dataclasses.replace(self.grid, **changes))

    def with_time(self, duration: float) -> "Scene":
        """A copy with another duration (s)."""
        return dataclasses.replace(self, time=TimeSpec(duration))

