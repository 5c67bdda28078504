"""A ``Scene`` as scene-file TOML: ``scene_toml(scene)``, the inverse of ``parse_scene``.

``parse_scene(scene_toml(scene))`` gives a scene equal to ``scene`` in every field but its
``text`` and ``base_dir`` (the provenance of a parsed file): every float is written with
``repr``, the shortest text that reads back to the same double, and every value a field holds
is written explicitly (a field left as None, such as a tone burst's default ``rise``, is left
out, so that it reads back as None). Data that a scene file may take from a side file are
written inline: a ``samples`` signal's ``values`` and a seabed profile's points. A ``Scene``
keeps the elements of its arrays, not the arrays: a run of elements named ``name[0]``,
``name[1]``, ... is written as a ``[[source_array]]`` (``[[receiver_array]]``) when an array with
explicit weights and delays gives them back exactly (checked by building it), otherwise as
``[[source]]`` points with ``scaled`` signals (``[[receiver]]`` points).

What a scene file cannot hold (a ``FunctionSoundSpeed``, or a subclass of a scene class with
behaviour of its own) is refused with a ``SceneError`` naming it. The text is emitted here (a
few dozen lines for the subset of TOML scene files use) rather than by a TOML library, so that
writing needs no dependency beyond the standard library's ``tomllib`` that reads it.
"""

from __future__ import annotations

import logging
import math
import numbers
import re

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.scene.media import Circle, Fluid, Polygon
from warpsonar.scene.seabed import FlatSeabed, FractalSeabed, ProfileSeabed
from warpsonar.scene.signals import CW, Chirp, LevelScaled, Ricker, Samples, Scaled, ToneBurst
from warpsonar.scene.sources import ReceiverArray, SourceArray
from warpsonar.scene.water import (ChannelSoundSpeed, FieldSoundSpeed, FunctionSoundSpeed, MunkSoundSpeed,
                                   ProfileSoundSpeed, UniformSoundSpeed)

__all__ = ["scene_toml", "scene_file_text"]

log = logging.getLogger("warpsonar")

_INLINE_ITEMS = 16        # a table holding a longer array is written as a [section], its arrays wrapped
_PER_LINE = 6             # numbers per line of a wrapped array


def scene_toml(scene) -> str:
    """The TOML text of ``scene``: a scene file that ``parse_scene`` reads back to an equal scene.

    Equal in every field but ``text`` and ``base_dir``.

    Parameters
    ----------
    scene
        A valid ``Scene``, built in Python or parsed.

    Returns
    -------
    str
        The scene file's text, without side files (samples and seabed points are inline).

    Raises
    ------
    SceneError
        One sentence naming the piece a scene file cannot hold (``Scene.water.sound_speed`` is a
        ``FunctionSoundSpeed``) and how to make it writable.
    """
    from warpsonar.scene.description import Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"scene_toml needs a Scene, got {type(scene).__name__}")
    # (header, table, whether it is one of an array of tables [[header]]), in file order
    sections: list[tuple[str, dict, bool]] = [
        ("domain", {"x": list(scene.domain.x), "z": list(scene.domain.z)}, False),
        ("water", _water(scene.water), False), ("boundary", _boundary(scene.boundary), False)]
    if scene.seabed is not None:
        sections.append(("seabed", _seabed(scene.seabed, scene.domain), False))
    sections += [("object", _object(obj, k), True) for k, obj in enumerate(scene.objects)]
    for kind, items in (("source", scene.sources), ("receiver", scene.receivers)):
        sections += [(name, table, True) for name, table in _points_and_lines(kind, items, scene.water)]
    g = scene.grid
    sections.append(("grid", _given({"ppw": g.ppw, "dx": g.dx, "order": g.order, "time_order": g.time_order,
                                     "courant": g.courant, "dtype": g.dtype, "interpolation": g.interpolation,
                                     "averaging": g.averaging}), False))
    if scene.tiles is not None:
        sections.append(("tiles", scene.tiles.options(), False))
    sections.append(("time", {"duration": scene.time.duration}, False))
    sections.append(("output", _given({"file": scene.output.file,
                                       "snapshot_interval": scene.output.snapshot_interval}), False))
    lines = ["# A warpsonar scene file, written by warpsonar.scene.scene_toml (keys: docs/scene.md)."]
    for name, table, array in sections:
        lines.append("")
        _table(lines, name, table, array)
    return "\n".join(lines) + "\n"


def scene_file_text(scene) -> str:
    """The scene's TOML text for an output file: the text it was read from, while the scene is
    still what that text says; else (a scene built in Python, or one changed in Python after it
    was read) the text ``scene_toml`` writes, logged; "" with a warning when a piece of it has no
    TOML form (the file then cannot be rerun)."""
    from warpsonar.scene.reader import parse_scene

    text = getattr(scene, "text", "")
    if text:
        try:
            if _fields(parse_scene(text, base_dir=scene.base_dir)) == _fields(scene):
                return text
        except SceneError:                  # its files changed or went away since it was read
            pass
        how = "changed in Python after it was read"
    else:
        how = "built in Python"
    try:
        text = scene_toml(scene)
    except SceneError as e:
        log.warning("%s; the output file holds no scene text, so it cannot be rerun", e)
        return ""
    log.info("the scene was %s: written as TOML (scene_toml) into the output file, so that warpsonar rerun "
             "reproduces it", how)
    return text


def _fields(scene) -> dict:
    """A scene's fields but its provenance (the text it was read from, its folder)."""
    import dataclasses

    return {f.name: getattr(scene, f.name) for f in dataclasses.fields(scene) if f.name not in ("text", "base_dir")}


# --------------------------------------------------------------------------- the pieces

def _points_and_lines(kind: str, items: tuple, water) -> list[tuple[str, dict]]:
    """``("source", table)`` / ``("source_array", table)`` pairs for ``Scene.sources`` (likewise for
    receivers), in order: a run of elements named ``name[0]``, ``name[1]``, ... that a line array
    reproduces exactly is written as that array, anything else as points."""
    out, i = [], 0
    while i < len(items):
        run = _run(items, i)
        line = _line(kind, run, i, water) if len(run) > 1 else None
        if line is not None:
            out.append((f"{kind}_array", line))
        else:
            for k, item in enumerate(run, start=i):
                table = {"name": item.name, "position": list(item.position)}
                if kind == "source":
                    table.update(_leveled(item.signal, f"Scene.sources[{k}].signal", item.name, water,
                                          item.position))
                out.append((kind, table))
        i += len(run)
    return out


def _run(items: tuple, i: int) -> tuple:
    """The items from ``i`` on named ``stem[0]``, ``stem[1]``, ... (just ``items[i]`` if it is not
    ``stem[0]``)."""
    m = re.fullmatch(r"(.+)\[0\]", items[i].name)
    if m is None:
        return items[i:i + 1]
    n = 1
    while i + n < len(items) and items[i + n].name == f"{m.group(1)}[{n}]":
        n += 1
    return items[i:i + n]


def _leveled(sig, key: str, name: str, water, position) -> dict:
    """The ``signal`` table of a source, and its ``level`` when the signal is a ``LevelScaled``
    at the water's own sound speed at ``position`` (as the reader makes it)."""
    if type(sig) is not LevelScaled:
        return {"signal": _signal(sig, key, name)}
    c = float(water.sound_speed.sample(np.array([position[0]]), np.array([position[1]]))[0, 0])
    if sig.sound_speed != c:
        raise SceneError(f"{key} of '{name}' is a LevelScaled at sound_speed = {sig.sound_speed!r} m/s, but the "
                         f"water's sound speed there is {c!r} m/s: a scene file's level takes the water's own; "
                         f"build the LevelScaled with sound_speed = {c!r}")
    table = _signal(sig.signal, f"{key}.signal", name)
    if table.pop("amplitude", 1.0) != 1.0:          # the reader takes a level or an amplitude
        raise SceneError(f"{key}.signal of '{name}' has amplitude {sig.signal.amplitude!r} under a level, which "
                         f"replaces it: a scene file gives one of them; build the signal with amplitude 1")
    return {"level": sig.level, "signal": table}


def _line(kind: str, run: tuple, i: int, water) -> dict | None:
    """The ``[[source_array]]`` (or ``[[receiver_array]]``) table whose elements equal ``run``
    (``Scene.sources[i:]`` ...) exactly, or None. The geometry is recovered from the end points
    and checked by building the array: a centre, spacing or orientation that rounding does not
    give back exactly, or elements whose signals are not one signal weighted and delayed (by
    delays ≥ 0), leave the points."""
    n, stem = len(run), run[0].name[:-3]
    if kind == "source":
        sigs = [item.signal for item in run]
        if not all(type(s) is Scaled for s in sigs) or any(s.signal != sigs[0].signal for s in sigs):
            return None
        weights, delays = tuple(s.weight for s in sigs), tuple(s.delay for s in sigs)
        if min(delays) < 0:
            return None
    geometry = _geometry(np.array([item.position for item in run]), stem)
    if geometry is None:
        return None
    table = {"name": stem, "centre": list(geometry.centre), "count": n, "spacing": geometry.spacing,
             "orientation": geometry.orientation}
    if kind == "receiver":
        return table if geometry.elements() == tuple(run) else None
    shading = _given({"weights": None if all(w == 1.0 for w in weights) else weights,
                      "delays": None if all(d == 0.0 for d in delays) else delays})
    arr = SourceArray(geometry.centre, n, geometry.spacing, geometry.orientation, sigs[0].signal, name=stem,
                      **shading)
    if arr.elements() != tuple(run):
        return None
    inner = sigs[0].signal
    if type(inner) is LevelScaled:
        c = float(water.sound_speed.sample(np.array([geometry.centre[0]]), np.array([geometry.centre[1]]))[0, 0])
        if inner.sound_speed != c:
            return None
    signal = _leveled(inner, f"Scene.sources[{i}].signal.signal", run[0].name, water, geometry.centre)
    return {**table, **signal, **{k: list(v) for k, v in shading.items()}}


def _geometry(pos: np.ndarray, stem: str) -> ReceiverArray | None:
    """A line (as a ``ReceiverArray``) whose element positions are exactly ``pos`` [n, 2], or None."""
    n = len(pos)
    d = pos[-1] - pos[0]
    centre0 = pos[n // 2] if n % 2 else 0.5 * (pos[0] + pos[-1])
    spacing0 = float(np.hypot(*d)) / (n - 1)
    angle0 = math.degrees(math.atan2(d[1], d[0]))
    centres = [(float(centre0[0]), float(centre0[1]))] + [(_near(centre0[0], a), _near(centre0[1], b))
                                                          for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b]
    for orientation in _candidates(angle0):
        for spacing in _candidates(spacing0):
            for centre in centres:
                try:
                    line = ReceiverArray(centre, n, spacing, orientation, stem)
                except SceneError:
                    continue
                if np.array_equal(line.positions(), pos):
                    return line
    return None


def _candidates(x: float) -> list[float]:
    """The values a person would have written near ``x`` (rounded to 6 ... 15 digits, the
    shortest first), then ``x`` and its neighbours."""
    out = [float(f"{x:.{digits}g}") for digits in (6, 8, 10, 12, 15)] + [x, _near(x, -1), _near(x, 1)]
    return list(dict.fromkeys(out))


def _near(x: float, steps: int) -> float:
    """The double ``steps`` (−1, 0 or 1) representable numbers away from ``x``."""
    x = float(x)
    return x if steps == 0 else float(np.nextafter(x, math.copysign(math.inf, steps)))


def _given(table: dict) -> dict:
    """``table`` without its None values (TOML has no null; a key left out reads back as None)."""
    return {k: v for k, v in table.items() if v is not None}


def _exact(obj, cls: type, what: str, fix: str) -> None:
    """Refuse a subclass of a scene class: the file would read back the base class."""
    if type(obj) is not cls:
        raise SceneError(f"{what} is a {type(obj).__name__}, a subclass of {cls.__name__} that a scene file "
                         f"cannot hold: {fix}")


def _water(water) -> dict:
    ssp, key = water.sound_speed, "Scene.water.sound_speed"
    if isinstance(ssp, FunctionSoundSpeed):
        raise SceneError(f"{key} is a FunctionSoundSpeed ({ssp.describe()}), a Python function that a scene "
                         f"file cannot hold: sample it on a grid as a FieldSoundSpeed to write the scene as TOML")
    kinds = {UniformSoundSpeed: None, ProfileSoundSpeed: ("table", "z", "c"),
             MunkSoundSpeed: ("munk", "axis_depth", "c_axis", "width", "epsilon"),
             ChannelSoundSpeed: ("channel", "axis_depth", "c_axis", "gradient"),
             FieldSoundSpeed: ("field", "x", "z", "c")}
    if type(ssp) not in kinds:
        raise SceneError(f"{key} is a {type(ssp).__name__}, which a scene file cannot hold: scene files take a "
                         f"uniform sound speed, a ProfileSoundSpeed, MunkSoundSpeed, ChannelSoundSpeed or "
                         f"FieldSoundSpeed")
    spec = kinds[type(ssp)]
    if spec is None:
        speed = ssp.value
    else:
        speed = {"type": spec[0], **{k: _plain(getattr(ssp, k)) for k in spec[1:]}}
    return {"sound_speed": speed, "density": water.density}


def _boundary(b) -> dict:
    a = b.absorbing
    return {"top": b.top, "bottom": b.bottom, "left": b.left, "right": b.right,
            "absorbing": _given({"cells": a.cells, "reflection": a.reflection, "kappa_max": a.kappa_max,
                                 "power": a.power, "alpha_frequency": a.alpha_frequency})}


def _fluid(f: Fluid) -> dict:
    return {"sound_speed": f.sound_speed, "density": f.density, "attenuation": f.attenuation}


def _seabed(sb, domain) -> dict:
    shape = sb.shape
    out: dict = {"kind": sb.kind}
    if type(shape) is FlatSeabed:
        out["depth"] = shape.depth_m
    elif type(shape) is ProfileSeabed:
        out["profile"] = _given({"x": list(shape.x), "z": list(shape.z), "source": shape.source or None})
    elif type(shape) is FractalSeabed:
        out["depth"] = shape.mean_depth
        out["fractal"] = {"dimension": shape.dimension, "rms": shape.rms, "outer_scale": shape.outer_scale,
                          "seed": shape.seed, "points": shape.points}
        if tuple(shape.x_range) != tuple(domain.x):
            out["fractal"]["x_range"] = list(shape.x_range)
    else:
        raise SceneError(f"Scene.seabed.shape is a {type(shape).__name__}, which a scene file cannot hold: scene "
                         f"files take a FlatSeabed, ProfileSeabed or FractalSeabed")
    if sb.is_fluid:
        out.update(_fluid(sb.sediment))
        if sb.layers:
            out["layer"] = [{"thickness": layer.thickness, **_fluid(layer.material)} for layer in sb.layers]
    return out


def _object(obj, k: int) -> dict:
    what = f"Scene.objects[{k}] '{obj.name}'"
    if isinstance(obj, Circle):
        _exact(obj, Circle, what, "give a Circle or a Polygon")
        out = {"shape": "circle", "name": obj.name, "centre": list(obj.centre), "radius": obj.radius}
    elif isinstance(obj, Polygon):
        _exact(obj, Polygon, what, "give a Circle or a Polygon")
        out = {"shape": "polygon", "name": obj.name, "vertices": [list(v) for v in obj.vertices]}
    else:
        raise SceneError(f"{what} is a {type(obj).__name__}, which a scene file cannot hold: give a Circle or a "
                         f"Polygon")
    if obj.is_fluid:
        out.update(material="fluid", **_fluid(obj.material))
    else:
        out["material"] = obj.material
    return out


_SIGNALS = {ToneBurst: ("tone-burst", "frequency", "cycles", "rise", "phase", "delay", "amplitude"),
            Ricker: ("ricker", "frequency", "delay", "amplitude"),
            CW: ("cw", "frequency", "ramp", "length", "phase", "delay", "amplitude"),
            Chirp: ("chirp", "f_start", "f_stop", "length", "taper", "delay", "amplitude")}


def _signal(sig, key: str, name: str) -> dict:
    """The table of source ``name``'s signal at ``key`` (``Scene.sources[0].signal``)."""
    if type(sig) in _SIGNALS:
        kind, *keys = _SIGNALS[type(sig)]
        return {"type": kind, **_given({k: getattr(sig, k) for k in keys})}
    if type(sig) is Samples:
        return _given({"type": "samples", "values": _plain(sig.values), "sample_rate": sig.sample_rate,
                       "delay": sig.delay, "amplitude": sig.amplitude, "source": sig.source or None})
    if type(sig) is Scaled:
        return {"type": "scaled", "weight": sig.weight, "delay": sig.delay,
                "signal": _signal(sig.signal, f"{key}.signal", name)}
    raise SceneError(f"{key} of '{name}' is a {type(sig).__name__}, which a scene file cannot hold: scene files "
                     f"take ToneBurst, Ricker, CW, Chirp, Samples and Scaled signals")


def _plain(value):
    """Arrays and tuples as (nested) lists."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


# --------------------------------------------------------------------------- the TOML emitter

def _table(lines: list[str], path: str, table: dict, array: bool = False) -> None:
    """``[path]`` (or ``[[path]]``) and its keys; a value that is a table holding a long array is
    written after the keys as its own ``[path.key]``, a list of tables as ``[[path.key]]``."""
    lines.append(f"[[{path}]]" if array else f"[{path}]")
    later = []
    for key, value in table.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            later.extend((key, v, True) for v in value)
        elif isinstance(value, dict) and not _short(value):
            later.append((key, value, False))
        else:
            lines.append(f"{key} = {_value(value, wrap=True)}")
    for key, value, is_array in later:
        lines.append("")
        _table(lines, f"{path}.{key}", value, is_array)


def _short(value) -> bool:
    """Whether ``value`` holds no array longer than ``_INLINE_ITEMS`` (it is then written inline)."""
    if isinstance(value, dict):
        return all(_short(v) for v in value.values())
    if isinstance(value, list):
        return len(value) <= _INLINE_ITEMS and all(_short(v) for v in value)
    return True


def _value(value, wrap: bool = False) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):              # the dataclasses refuse these; TOML's inf would not read back
            raise SceneError(f"scene_toml cannot write the non-finite number {v!r}")
        return repr(v)
    if isinstance(value, dict):
        if not value:
            return "{}"
        return "{ " + ", ".join(f"{k} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        items = [_value(v) for v in value]
        if wrap and len(items) > _INLINE_ITEMS:
            step = 1 if isinstance(value[0], (list, tuple)) else _PER_LINE
            rows = [", ".join(items[i:i + step]) for i in range(0, len(items), step)]
            return "[\n" + "".join(f"    {row},\n" for row in rows) + "]"
        return "[" + ", ".join(items) + "]"
    raise SceneError(f"scene_toml cannot write a {type(value).__name__} ({value!r})")


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'
