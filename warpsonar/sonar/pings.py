"""Geometry over pings: one description of a moving platform, one scene per ping.

A ``Track`` says how the platform moves between pings: ``pings`` positions, one ping
(one run of the scene) at each, a step of ``step = (Δx, Δz)`` metres per ping (or a
``velocity`` in m/s times the ping ``interval`` in s), optionally from a given ``start``. What
moves is set by ``moving``:

* ``"all"`` -- mono-static: the sources and the receivers are on the platform and move
  together (a towed or hull-mounted sonar);
* ``"receivers"`` -- bi-static: the sources stay where the scene puts them, the receivers
  (a receiving array) move;
* ``"sources"`` -- bi-static the other way round: the receivers stay, the sources move.

The moving group keeps its own shape; its *reference point* is the centroid of its elements
as the scene places them. At ping k (k = 0 … pings − 1) every moving element is translated by

    d_k = (start − centroid) + k · step          (start omitted: d_k = k · step),

so at ping 0 the group's centroid is at ``start`` (or where the scene has it), and at ping k
at ``start + k · step``. ``ping_scenes`` returns the scenes, each a
``dataclasses.replace`` of the given one with its sources and receivers moved (SI positions);
a position that leaves the domain (or that the scene refuses: below the seabed, inside an
object) is refused before anything runs, with a sentence naming the ping and the element.

This module imports numpy only (no Warp).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from warpsonar.checks import check_integer, check_number, check_string, describe_value, key_name
from warpsonar.checks import set_field as _set
from warpsonar.errors import SceneError

__all__ = ["MOVING", "Track", "ping_scenes", "platform_positions", "moving_elements"]

#: What a ``Track`` moves: everything (mono-static), the receivers or the sources (bi-static).
MOVING = ("all", "receivers", "sources")


def _optional_pair(value, key: str, unit: str, what: str):
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(f"{key} must be two numbers {what} in {unit}, got {describe_value(value)}")
    return (check_number(value[0], f"{key}[0]", unit), check_number(value[1], f"{key}[1]", unit))


@dataclass(frozen=True)
class Track:
    """A platform track: ``pings`` positions, one ping at each (module docstring).

    ``step`` (Δx, Δz) in m per ping, or ``velocity`` (v_x, v_z) in m/s with ``interval`` (s
    between pings): give one of the two. ``start`` (x, z) in m: where the moving group's
    centroid is at ping 0 (default: where the scene puts it). ``moving``: ``"all"``
    (mono-static), ``"receivers"`` or ``"sources"`` (bi-static).
    """

    pings: int
    step: tuple[float, float] | None = None
    velocity: tuple[float, float] | None = None
    interval: float | None = None
    start: tuple[float, float] | None = None
    moving: str = "all"

    def __post_init__(self):
        _set(self, "pings", check_integer(self.pings, key_name(self, "pings"), minimum=1))
        sk, vk, ik = key_name(self, "step"), key_name(self, "velocity"), key_name(self, "interval")
        _set(self, "step", _optional_pair(self.step, sk, "m", "(dx, dz) per ping"))
        _set(self, "velocity", _optional_pair(self.velocity, vk, "m/s", "(vx, vz)"))
        _set(self, "start", _optional_pair(self.start, key_name(self, "start"), "m", "(x, z)"))
        if self.interval is not None:
            _set(self, "interval", check_number(self.interval, ik, "s", positive=True))
        if (self.step is None) == (self.velocity is None):
            raise SceneError(f"give either {sk} (m per ping) or {vk} (m/s) with {ik} (s between pings), "
                             f"not {'both' if self.step is not None else 'neither'}")
        if self.velocity is not None and self.interval is None:
            raise SceneError(f"{vk} needs {ik}, the time between pings in s (the step is velocity x interval)")
        if self.step is not None and self.interval is not None:
            raise SceneError(f"{ik} is only used with {vk}: with {sk} the platform moves by the step per ping; "
                             f"remove {ik}")
        check_string(self.moving, key_name(self, "moving"), MOVING)

    @property
    def displacement(self) -> tuple[float, float]:
        """The platform's move between two pings (m): ``step``, or ``velocity × interval``."""
        if self.step is not None:
            return self.step
        return (self.velocity[0] * self.interval, self.velocity[1] * self.interval)

    @property
    def mono_static(self) -> bool:
        """Whether sources and receivers move together (``moving == "all"``)."""
        return self.moving == "all"

    def describe(self) -> str:
        dx, dz = self.displacement
        start = "" if self.start is None else f" from ({self.start[0]:g}, {self.start[1]:g}) m"
        what = {"all": "mono-static: sources and receivers move",
                "receivers": "bi-static: fixed sources, moving receivers",
                "sources": "bi-static: fixed receivers, moving sources"}[self.moving]
        return f"{self.pings} pings{start}, ({dx:g}, {dz:g}) m per ping, {what}"


def moving_elements(scene, track: Track) -> tuple[tuple, tuple]:
    """(moving sources, moving receivers) of ``scene`` under ``track``: point sources and
    receivers as the scene holds them (arrays expanded)."""
    srcs = scene.sources if track.moving in ("all", "sources") else ()
    recs = scene.receivers if track.moving in ("all", "receivers") else ()
    return tuple(srcs), tuple(recs)


def _offsets(scene, track: Track) -> np.ndarray:
    srcs, recs = moving_elements(scene, track)
    pos = np.array([e.position for e in (*srcs, *recs)], dtype=np.float64)
    centroid = pos.mean(axis=0)
    base = np.zeros(2) if track.start is None else np.asarray(track.start) - centroid
    k = np.arange(track.pings, dtype=np.float64)[:, None]
    return base[None, :] + k * np.asarray(track.displacement)[None, :]


def platform_positions(scene, track: Track) -> np.ndarray:
    """[pings, 2]: the (x, z) in m of the moving group's centroid at each ping."""
    srcs, recs = moving_elements(scene, track)
    centroid = np.array([e.position for e in (*srcs, *recs)], dtype=np.float64).mean(axis=0)
    return centroid[None, :] + _offsets(scene, track)


def _fmt(p) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g}) m"


def ping_scenes(scene, track: Track) -> list:
    """One ``Scene`` per ping of ``track``.

    Ping k is ``scene`` with its moving sources and/or receivers translated by d_k (module
    docstring), everything else the same. Every ping is checked before any is returned.

    Parameters
    ----------
    scene
        The scene whose sources and receivers the track moves.
    track
        The ``Track``: how many pings, the step per ping and what moves.

    Returns
    -------
    list of Scene
        One per ping, in order.

    Raises
    ------
    SceneError
        For a moved element outside the domain, naming the ping, the element and its position;
        and for anything else the scene refuses at the new positions (below the seabed, inside
        an object), prefixed with the ping.
    """
    if not isinstance(track, Track):
        raise SceneError(f"track must be a Track(pings, step=... or velocity=..., interval=...), got "
                         f"{describe_value(track)}")
    offsets = _offsets(scene, track)
    move_src = track.moving in ("all", "sources")
    move_rec = track.moving in ("all", "receivers")
    d = scene.domain
    scenes = []
    for k, off in enumerate(offsets):
        where = f"ping {k} of {track.pings}"

        def moved(items, kind, flag):
            if not flag:
                return tuple(items)
            out = []
            for item in items:
                p = (item.position[0] + float(off[0]), item.position[1] + float(off[1]))
                if not all(math.isfinite(v) for v in p) or not d.contains(p):
                    raise SceneError(f"{where} puts {kind} '{item.name}' at {_fmt(p)}, outside the domain "
                                     f"{d.describe()}: use fewer pings, a smaller step or another start, or "
                                     f"enlarge the domain")
                out.append(dataclasses.replace(item, position=p))
            return tuple(out)

        sources = moved(scene.sources, "source", move_src)
        receivers = moved(scene.receivers, "receiver", move_rec)
        try:
            scenes.append(dataclasses.replace(scene, sources=sources, receivers=receivers))
        except SceneError as e:
            raise SceneError(f"{where} (platform moved by {_fmt(off)}): {e}") from None
    return scenes
