"""Scene files: TOML text to a validated ``Scene`` (``[domain]``,
``[water]``, ``[boundary]``, ``[seabed]``, ``[[object]]``, ``[[source]]`` ... ``[output]``;
docs/scene.md lists every key).

Unknown sections and keys, wrong types and out-of-range values are refused with one sentence
that names the key (with the closest valid one when there is one); the dataclasses of
``warpsonar.scene.description`` do the value checks, under the key prefix this parser sets.
"""

from __future__ import annotations

import pathlib
import re
import tomllib

import numpy as np

from warpsonar.checks import check_number, check_string, describe_value, key_context
from warpsonar.errors import SceneError, suggest
from warpsonar.scene.media import (OBJECT_MATERIALS, OBJECT_SHAPES, SEABED_KINDS, Circle, Fluid, Polygon, SeabedSpec,
                                   SedimentLayer)
from warpsonar.scene.boundary import Boundary
from warpsonar.scene.water import (ChannelSoundSpeed, FieldSoundSpeed, MunkSoundSpeed, ProfileSoundSpeed,
                                   SoundSpeed, UniformSoundSpeed, Water)
from warpsonar.scene.domain import Domain, _outside
from warpsonar.scene.settings import GridSpec, OutputSpec, TilesRule, TimeSpec
from warpsonar.scene.sources import PointSource, Receiver, ReceiverArray, SourceArray
from warpsonar.scene.description import Scene
from warpsonar.scene.fields import _pair
from warpsonar.scene.signals import LevelScaled, Signal, signal_from_table


_SECTIONS = ("domain", "water", "boundary", "seabed", "object", "source", "source_array", "receiver",
             "receiver_array", "grid", "time", "output", "tiles")
_KEYS = {
    "domain": ("x", "z"),
    "water": ("sound_speed", "density"),
    "boundary": ("top", "bottom", "left", "right", "absorbing"),
    "source": ("position", "signal", "level", "name"),
    "source_array": ("centre", "count", "spacing", "orientation", "signal", "level", "weights",
                     "delays", "steer", "name"),
    "receiver": ("position", "name"),
    "receiver_array": ("centre", "count", "spacing", "orientation", "name"),
    "grid": ("ppw", "dx", "order", "time_order", "courant", "dtype", "interpolation", "averaging"),
    "time": ("duration",),
    "output": ("file", "snapshot_interval"),
    "tiles": ("water_ppw", "water_order", "fine_ppw", "fine_order", "band", "band_wavelengths"),
    "seabed": ("kind", "depth", "profile", "file", "fractal", "sound_speed", "density", "attenuation",
               "layer"),
    "seabed.layer": ("thickness", "sound_speed", "density", "attenuation"),
    "object": ("shape", "name", "centre", "radius", "vertices", "material", "sound_speed", "density",
               "attenuation"),
}
_REQUIRED = {
    "domain": ("x", "z"),
    "source": ("position", "signal"),
    "source_array": ("centre", "count", "spacing", "orientation", "signal"),
    "receiver": ("position",),
    "receiver_array": ("centre", "count", "spacing", "orientation"),
    "time": ("duration",),
    "seabed.layer": ("thickness",),
    "object": ("shape", "material"),
}
_UNITS = {"x": "m", "z": "m", "position": "[x, z] in m", "centre": "[x, z] in m",
          "count": "an integer", "spacing": "m", "orientation": "degrees", "signal": "a table",
          "duration": "s", "thickness": "m", "shape": '"circle" or "polygon"',
          "material": '"pressure-release", "rigid" or "fluid"', "radius": "m",
          "vertices": "[[x, z], ...] in m", "sound_speed": "m/s", "density": "kg/m³"}
_FLUID_KEYS = ("sound_speed", "density", "attenuation")


def _check_keys(table: dict, prefix: str, valid: tuple[str, ...]) -> None:
    for name in table:
        if name in valid:
            continue
        full = f"{prefix}.{name}" if prefix else name
        hint = suggest(name, valid)
        if hint:
            if prefix:
                hint = hint.replace(" (did you mean '", f" (did you mean '{prefix}.")
            raise SceneError(f"unknown key '{full}'{hint}")
        where = f"in [{prefix}] " if prefix else "at the top level "
        raise SceneError(f"unknown key '{full}': the valid keys {where}are {', '.join(valid)}")


def _check_required(table: dict, prefix: str, section: str) -> None:
    for name in _REQUIRED.get(section, ()):
        if name not in table:
            raise SceneError(f"{prefix}.{name} is required ({_UNITS.get(name, '')})".replace(
                " ()", ""))


def _section(doc: dict, name: str) -> dict | None:
    if name not in doc:
        return None
    table = doc[name]
    if not isinstance(table, dict):
        raise SceneError(f"{name} must be a table ([{name}]), got {describe_value(table)}")
    _check_keys(table, name, _KEYS[name])
    return table


def _entries(doc: dict, name: str) -> list[dict]:
    """The tables of ``[[name]]`` (``name`` may be dotted: ``seabed.layer`` in ``doc["seabed"]``)."""
    leaf = name.rsplit(".", 1)[-1]
    if leaf not in doc:
        return []
    value = doc[leaf]
    what = leaf.replace("_", " ")
    if isinstance(value, dict):
        raise SceneError(f"[{name}] must be an array of tables: write [[{name}]] (double "
                         f"brackets), once per {'sediment layer' if leaf == 'layer' else what}")
    if not isinstance(value, list):
        raise SceneError(f"{name} must be an array of tables ([[{name}]]), got "
                         f"{describe_value(value)}")
    for i, entry in enumerate(value):
        if not isinstance(entry, dict):
            raise SceneError(f"{name}[{i}] must be a table ([[{name}]]), got "
                             f"{describe_value(entry)}")
        _check_keys(entry, f"{name}[{i}]", _KEYS[name])
        _check_required(entry, f"{name}[{i}]", name)
    return value


def _header_order(text: str, names: tuple[str, str]) -> list[str]:
    """The sequence in which ``[[a]]`` / ``[[b]]`` headers appear in the text."""
    pat = re.compile(r"^\s*\[\[\s*(" + "|".join(names) + r")\s*\]\]", re.MULTILINE)
    return [m.group(1) for m in pat.finditer(text)]


def _file_order(text: str, doc: dict, single: str, array: str,
                built: dict[str, list]) -> list:
    """Interleave the built items of ``[[single]]`` and ``[[array]]`` in file order."""
    order = _header_order(text, (single, array))
    if (order.count(single) != len(built[single]) or order.count(array) != len(built[array])):
        order = [k for k in doc if k in (single, array) for _ in built[k]]   # fallback
    iters = {k: iter(v) for k, v in built.items()}
    return [next(iters[k]) for k in order]


def _water(table: dict | None) -> Water:
    table = table or {}
    speed = table.get("sound_speed", 1500.0)
    if isinstance(speed, dict) and "type" in speed and speed["type"] != "table":
        kinds = {"munk": (MunkSoundSpeed, ("axis_depth", "c_axis", "width", "epsilon")),
                 "channel": (ChannelSoundSpeed, ("axis_depth", "c_axis", "gradient")),
                 "field": (FieldSoundSpeed, ("x", "z", "c"))}
        kind = speed["type"]
        if kind not in kinds:
            raise SceneError(f"water.sound_speed.type = '{kind}' is not one of 'table', 'munk', "
                             f"'channel', 'field'{suggest(str(kind), ('table', 'munk', 'channel', 'field'))}")
        cls, keys = kinds[kind]
        _check_keys({k: v for k, v in speed.items() if k != "type"}, "water.sound_speed", keys)
        if kind == "channel" and "axis_depth" not in speed:
            raise SceneError("water.sound_speed.axis_depth is required for a sound channel (the depth of "
                             "its minimum, m)")
        if kind == "field":
            _check_field_table(speed)
        with key_context("water.sound_speed"):
            ssp = cls(**{k: v for k, v in speed.items() if k != "type"})
    elif isinstance(speed, dict):
        speed = {k: v for k, v in speed.items() if k != "type"}
        _check_keys(speed, "water.sound_speed", ("z", "c"))
        for k in ("z", "c"):
            if k not in speed:
                raise SceneError(f"water.sound_speed.{k} is required for a sound-speed profile "
                                 f"({'depths in m' if k == 'z' else 'sound speeds in m/s'})")
        with key_context("water.sound_speed"):
            ssp: SoundSpeed = ProfileSoundSpeed(z=speed["z"], c=speed["c"])
    elif isinstance(speed, (int, float)) and not isinstance(speed, bool):
        with key_context("water", {"value": "water.sound_speed"}):
            ssp = UniformSoundSpeed(speed)
    else:
        extra = " (SI units, no unit suffix)" if isinstance(speed, str) else ""
        raise SceneError(f"water.sound_speed must be a number in m/s{extra}, a profile table "
                         f"{{ z = [...], c = [...] }} or {{ type = \"munk\" | \"channel\" | \"field\", ... }}, "
                         f"got {describe_value(speed)}")
    with key_context("water"):
        return Water(ssp, table.get("density", 1000.0))


def _check_field_table(speed: dict) -> None:
    """The keys of ``water.sound_speed = { type = "field", x, z, c }``: all three, and c an array of
    rows (one per depth) of numbers; the values are checked by ``FieldSoundSpeed``."""
    for k, what in (("x", "ranges in m"), ("z", "depths in m"), ("c", "rows of sound speeds in m/s, one per depth")):
        if k not in speed:
            raise SceneError(f"water.sound_speed.{k} is required for a sound-speed field ({what})")
    rows = speed["c"]
    if not isinstance(rows, list) or not all(isinstance(r, list) for r in rows):
        raise SceneError(f"water.sound_speed.c must be an array of rows [[c, ...], ...] (one per depth, m/s), "
                         f"got {describe_value(rows)}")
    for j, row in enumerate(rows):
        for i, v in enumerate(row):
            check_number(v, f"water.sound_speed.c[{j}][{i}]", "m/s")


def parse_scene(text: str, base_dir: str | pathlib.Path = ".", name: str = "scene") -> Scene:
    """Build a ``Scene`` from TOML text (keys: docs/scene.md).

    Parameters
    ----------
    text
        The scene file's TOML.
    base_dir
        The folder that relative file names (signal samples) refer to.
    name
        How messages refer to the text (a file name).

    Returns
    -------
    Scene
        The validated scene.

    Raises
    ------
    SceneError
        For every bad input, with one sentence naming the key.
    """
    if not isinstance(text, str):
        raise SceneError(f"{name} must be TOML text (a string), got {describe_value(text)}")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{name} is not valid TOML: {exc}") from None
    _check_keys(doc, "", _SECTIONS)
    base = pathlib.Path(base_dir)

    tables = {s: _section(doc, s) for s in ("domain", "water", "boundary", "seabed", "grid", "time",
                                            "output", "tiles")}
    if tables["domain"] is None:
        raise SceneError(f"{name} has no [domain] section: add [domain] with x = [x_min, x_max] "
                         f"and z = [z_min, z_max] in m")
    if tables["time"] is None:
        raise SceneError(f"{name} has no [time] section: add [time] with duration = ... (s)")
    _check_required(tables["domain"], "domain", "domain")
    _check_required(tables["time"], "time", "time")

    with key_context("domain"):
        domain = Domain(**tables["domain"])
    water = _water(tables["water"])
    with key_context("boundary"):
        boundary = Boundary(**(tables["boundary"] or {}))

    built: dict[str, list] = {}
    built["source"] = []
    for i, entry in enumerate(_entries(doc, "source")):
        key = f"source[{i}]"
        signal = signal_from_table(entry["signal"], f"{key}.signal", base)
        with key_context(key):
            src = PointSource(entry["position"], signal, entry.get("name", f"source{i}"))
        _outside(domain, f"{key}.position", src.position, "move it inside or enlarge [domain]")
        if "level" in entry:
            src = PointSource(src.position, _at_level(entry, f"source '{src.name}'", signal, water, src.position),
                              src.name)
        built["source"].append([src])
    built["source_array"] = []
    for i, entry in enumerate(_entries(doc, "source_array")):
        key = f"source_array[{i}]"
        signal = signal_from_table(entry["signal"], f"{key}.signal", base)
        args = {k: v for k, v in entry.items() if k != "signal"}
        args.setdefault("name", f"source_array{i}")
        args.pop("level", None)
        c_centre = None
        if "steer" in entry or "level" in entry:
            with key_context(key):
                centre = _pair(entry["centre"], f"{key}.centre", "m", "[x, z]")
            c_centre = float(water.sound_speed.sample(np.array([centre[0]]),
                                                      np.array([centre[1]]))[0, 0])
        if "level" in entry:
            name = args["name"] if isinstance(args["name"], str) else f"source_array{i}"
            signal = _at_level(entry, f"source_array '{name}'", signal, water, centre)
        with key_context(key):
            arr = SourceArray(signal=signal, sound_speed=c_centre if "steer" in entry else None, **args)
        _check_array_inside(domain, key, arr.positions())
        built["source_array"].append(list(arr.elements()))
    built["receiver"] = []
    for i, entry in enumerate(_entries(doc, "receiver")):
        key = f"receiver[{i}]"
        with key_context(key):
            rec = Receiver(entry["position"], entry.get("name", f"receiver{i}"))
        _outside(domain, f"{key}.position", rec.position, "move it inside or enlarge [domain]")
        built["receiver"].append([rec])
    built["receiver_array"] = []
    for i, entry in enumerate(_entries(doc, "receiver_array")):
        key = f"receiver_array[{i}]"
        args = dict(entry)
        args.setdefault("name", f"receiver_array{i}")
        with key_context(key):
            rarr = ReceiverArray(**args)
        _check_array_inside(domain, key, rarr.positions())
        built["receiver_array"].append(list(rarr.elements()))

    sources = tuple(p for group in _file_order(text, doc, "source", "source_array", built)
                    for p in group)
    receivers = tuple(r for group in _file_order(text, doc, "receiver", "receiver_array", built)
                      for r in group)
    _check_unique(built, "source", "source_array")
    _check_unique(built, "receiver", "receiver_array")

    with key_context("grid"):
        grid = GridSpec(**(tables["grid"] or {}))
    with key_context("time"):
        time = TimeSpec(**tables["time"])
    with key_context("output"):
        output = OutputSpec(**(tables["output"] or {}))
    tiles = None
    if tables["tiles"] is not None:
        with key_context("tiles"):
            tiles = TilesRule(**tables["tiles"])
    seabed = _seabed(tables["seabed"], domain, base) if tables["seabed"] is not None else None
    objects = tuple(_object(entry, f"object[{i}]") for i, entry in enumerate(_entries(doc, "object")))
    with key_context("", {"objects": "object"}):         # object errors name object[k]
        return Scene(domain=domain, water=water, boundary=boundary, sources=sources,
                     receivers=receivers, grid=grid, time=time, output=output, text=text,
                     base_dir=str(base), seabed=seabed, objects=objects, tiles=tiles)


def _at_level(entry: dict, label: str, signal: Signal, water: Water, position) -> LevelScaled:
    """``signal`` scaled to the entry's ``level`` (dB re 1 µPa at 1 m) at the water's sound speed at
    ``position``; ``label`` (``source 'tx'``) names the keys in messages."""
    if isinstance(entry.get("signal"), dict) and "amplitude" in entry["signal"]:
        raise SceneError(f"{label}.level and {label}.signal.amplitude cannot both be given: the level sets "
                         f"the signal's scale (dB re 1 µPa at 1 m); remove one of them")
    c = float(water.sound_speed.sample(np.array([position[0]]), np.array([position[1]]))[0, 0])
    with key_context(label):
        return LevelScaled(signal, entry["level"], c)


def _fluid(table: dict, key: str, what: str) -> Fluid:
    """A ``Fluid`` from the ``sound_speed``, ``density`` (required) and ``attenuation`` keys
    of ``table`` (named ``key.sound_speed`` ...); ``what`` says what requires them."""
    for k in ("sound_speed", "density"):
        if k not in table:
            raise SceneError(f"{key}.{k} ({_UNITS[k]}) is required {what}")
    with key_context(key):
        return Fluid(table["sound_speed"], table["density"], table.get("attenuation", 0.0))


def _object(entry: dict, key: str):
    """``[[object]]``: a circle or a polygon of a material (docs/scene.md)."""
    shape = check_string(entry["shape"], f"{key}.shape", OBJECT_SHAPES)
    need, other = {"circle": (("centre", "radius"), ("vertices",)),
                   "polygon": (("vertices",), ("centre", "radius"))}[shape]
    for k in other:
        if k in entry:
            raise SceneError(f"{key}.{k} is not used with {key}.shape = \"{shape}\": a {shape} takes "
                             f"{' and '.join(key + '.' + n for n in need)}")
    for k in need:
        if k not in entry:
            raise SceneError(f"{key}.{k} is required for a {shape} ({_UNITS[k]})")
    material = check_string(entry["material"], f"{key}.material", OBJECT_MATERIALS + ("fluid",))
    given = [k for k in _FLUID_KEYS if k in entry]
    if material == "fluid":
        material = _fluid(entry, key, f'with {key}.material = "fluid"')
    elif given:
        raise SceneError(f"{key}.{given[0]} is only for {key}.material = \"fluid\": a {material} object "
                         f"has no sound speed, density or attenuation; remove it or set "
                         f"{key}.material = \"fluid\"")
    name = entry.get("name", "")
    with key_context(key):
        if shape == "circle":
            return Circle(entry["centre"], entry["radius"], material, name)
        return Polygon(entry["vertices"], material, name)


def _seabed(table: dict, domain: Domain, base: pathlib.Path) -> SeabedSpec:
    """``[seabed]``: its kind and one shape (flat ``depth``, ``profile``, ``file`` or ``fractal``)."""
    from warpsonar.scene.seabed import FlatSeabed, FractalSeabed, ProfileSeabed

    given = [k for k in _FLUID_KEYS if k in table]
    has_layers = "layer" in table
    if "kind" in table:
        kind = check_string(table["kind"], "seabed.kind", SEABED_KINDS)
    else:
        kind = "fluid" if ("sound_speed" in table or "density" in table) else "pressure-release"
    if kind != "fluid":
        what = f"seabed.{given[0]}" if given else ("seabed.layer" if has_layers else None)
        if what and "kind" in table:
            meaning = {"pressure-release": "p = 0 on and below the seabed",
                       "rigid": "∂p/∂n = 0 at the seabed, nothing below it"}[kind]
            raise SceneError(f'{what} is only for seabed.kind = "fluid", not "{kind}" ({meaning}): '
                             f'remove it or set seabed.kind = "fluid"')
        if what:
            raise SceneError(f"{what} needs a fluid seabed: give seabed.sound_speed (m/s) and "
                             f"seabed.density (kg/m³) of the sediment half-space too")
        sediment, layers = None, ()
    else:
        sediment = _fluid(table, "seabed", "for a fluid seabed (the sediment half-space below it)")
        layers = []
        for i, entry in enumerate(_entries(table, "seabed.layer")):
            key = f"seabed.layer[{i}]"
            material = _fluid(entry, key, "for a sediment layer")
            with key_context(key):
                layers.append(SedimentLayer(entry["thickness"], material))
        layers = tuple(layers)
    shapes = [k for k in ("profile", "file", "fractal") if k in table]
    if len(shapes) > 1:
        raise SceneError(f"seabed.{shapes[1]} and seabed.{shapes[0]} cannot both be given: choose one shape")
    if shapes and shapes[0] != "fractal" and "depth" in table:
        raise SceneError(f"seabed.depth is not used with seabed.{shapes[0]} (the shape gives the depth): "
                         f"remove one of them")
    with key_context("seabed"):
        if not shapes:
            if "depth" not in table:
                raise SceneError("seabed.depth is required for a flat seabed (m), or give seabed.profile, "
                                 "seabed.file or seabed.fractal")
            shape = FlatSeabed(table["depth"])
        elif shapes[0] == "profile":
            prof = table["profile"]
            if not isinstance(prof, dict):
                raise SceneError(f"seabed.profile must be a table {{ x = [...], z = [...] }} in m, got "
                                 f"{describe_value(prof)}")
            _check_keys(prof, "seabed.profile", ("x", "z", "source"))
            source = prof.get("source", "")
            if not isinstance(source, str):
                raise SceneError(f"seabed.profile.source must be a string (where the points came from), got "
                                 f"{describe_value(source)}")
            with key_context("seabed.profile"):
                shape = ProfileSeabed(x=prof.get("x", ()), z=prof.get("z", ()), source=source)
        elif shapes[0] == "file":
            if not isinstance(table["file"], str):
                raise SceneError(f"seabed.file must be a CSV file name (columns x, z in m), got "
                                 f"{describe_value(table['file'])}")
            shape = ProfileSeabed.from_csv(base / table["file"])
        else:
            fr = table["fractal"]
            if not isinstance(fr, dict):
                raise SceneError(f"seabed.fractal must be a table {{ dimension = ..., rms = ..., outer_scale = "
                                 f"..., seed = ... }}, got {describe_value(fr)}")
            _check_keys(fr, "seabed.fractal", ("dimension", "rms", "outer_scale", "seed", "points", "x_range"))
            for k in ("dimension", "rms", "outer_scale"):
                if k not in fr:
                    raise SceneError(f"seabed.fractal.{k} is required")
            if "depth" not in table:
                raise SceneError("seabed.depth (the mean depth of the fractal seabed, m) is required")
            fr = dict(fr)
            with key_context("seabed.fractal", {"mean_depth": "seabed.depth"}):
                x_range = _pair(fr.pop("x_range", domain.x), "seabed.fractal.x_range", "m", "[x_min, x_max]")
                shape = FractalSeabed(mean_depth=table["depth"], x_range=x_range, **fr)
        return SeabedSpec(shape=shape, kind=kind, sediment=sediment, layers=layers)


def _check_array_inside(domain: Domain, key: str, positions: np.ndarray) -> None:
    for k, (x, z) in enumerate(positions):
        _outside(domain, f"{key} element {k} at", (float(x), float(z)),
                 f"move {key}.centre, or reduce its count or spacing")


def _check_unique(built: dict[str, list], single: str, array: str) -> None:
    seen: dict[str, str] = {}
    for kind in (single, array):
        for i, group in enumerate(built[kind]):
            for item in group:
                where = f"{kind}[{i}]"
                if item.name in seen:
                    raise SceneError(f"{where}.name = '{item.name}' is already the name of "
                                     f"{seen[item.name]}: give each {single} a unique name")
                seen[item.name] = where


def referenced_files(text: str) -> tuple[str, ...]:
    """The files a scene's TOML text reads, as written (relative to the scene file's folder).

    Returns
    -------
    tuple of str
        A seabed profile ``[seabed] file`` and the ``file`` of every ``samples`` signal, each
        once. The ``[output] file`` is written, not read, and is not among them.
    """
    doc = tomllib.loads(text)
    out = []
    seabed = doc.get("seabed")
    if isinstance(seabed, dict) and isinstance(seabed.get("file"), str):
        out.append(seabed["file"])
    for kind in ("source", "source_array"):
        entries = doc.get(kind, [])
        for entry in entries if isinstance(entries, list) else [entries]:
            sig = entry.get("signal") if isinstance(entry, dict) else None
            while isinstance(sig, dict) and sig.get("type") == "scaled":     # the signal it scales
                sig = sig.get("signal")
            if isinstance(sig, dict) and sig.get("type") == "samples" and isinstance(sig.get("file"), str):
                out.append(sig["file"])
    return tuple(dict.fromkeys(out))


def load_scene(path: str | pathlib.Path) -> Scene:
    """Read and parse a scene file; relative file names inside it refer to its folder.

    Raises
    ------
    SceneError
        One sentence naming the file when it is missing, unreadable or not UTF-8 text, or
        naming the key at fault (``parse_scene``).
    """
    from warpsonar.checks import read_text_file

    path = pathlib.Path(path)
    text = read_text_file(path, "scene file")
    return parse_scene(text, base_dir=path.parent, name=f"scene file '{path}'")
