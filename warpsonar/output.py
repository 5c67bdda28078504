"""HDF5 output: receiver and source time series, snapshots and provenance.

Layout (every dataset has a ``units`` attribute; time and position axes are HDF5 dimension
scales, so xarray/h5netcdf and MATLAB's ``h5read`` open the file without a guide)::

    /receivers/pressure   [n_receivers, n_samples]  Pa
    /receivers/time       [n_samples]               s     (dimension scale)
    /receivers/receiver   [n_receivers]             index (dimension scale)
    /receivers/axis       [2]                       0 = x, 1 = z (dimension scale)
    /receivers/position   [n_receivers, 2]          m     (x, z)
    /receivers/name       [n_receivers]             str
    /sources/signal       [n_sources, n_samples]    Pa m² s⁻²   s(tₙ) as injected
    /sources/time, /sources/source, /sources/axis   dimension scales as for the receivers
    /sources/position     [n_sources, 2]            m
    /sources/name         [n_sources]               str
    /snapshots/pressure   [n, nz + 1, nx + 1]       Pa    (optional)
    /snapshots/time, /snapshots/x, /snapshots/z     s, m  (dimension scales)
    /snapshots/tiles/<name>/pressure, x, z          Pa, m (a tiled run: each tile's own nodes)
    /scene_files/<k>      [n_bytes] uint8           each file the scene reads (a seabed CSV, a
                                                    samples signal), its bytes; attributes name
                                                    (as the scene writes it) and sha256
    /tiles/<name>                                   attributes of each array the run stepped:
                                                    index, x, z, dx, dz (m), order, time_order,
                                                    layer_cells, cells

Root attributes: ``dt``, ``steps``, ``steps_done``, ``cells``, ``cell_updates``, ``wall_seconds``,
``mcells_per_second``, ``status`` (complete | blew-up | interrupted), ``complete``, ``message``,
``courant``, ``dtype``, ``layer_cells``, ``layer_bytes``, ``device``, ``threads``,
``warpsonar_version``, ``warp_version``, ``machine``, ``created`` and ``scene_toml`` (the full
scene text; ``run_scene`` writes one for a scene built in Python with ``scene_toml``); a run on
one tile also ``order``, ``dx`` and ``dz`` (several tiles: each its own, in ``/tiles``).

A file is written under a temporary name in the same folder and renamed when complete, so a
reader never sees a half-written file.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import os
import platform
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np

from warpsonar import __version__
STR = h5py.string_dtype()


def _scale(group, name, data, units, label):
    ds = group.create_dataset(name, data=data)
    ds.attrs["units"] = units
    ds.make_scale(label)
    return ds


def _attach(ds, *scales):
    for k, scale in enumerate(scales):
        ds.dims[k].attach_scale(scale)


def write_atomic(path, write) -> Path:
    """Call ``write(h5file)`` on a temporary file beside ``path``, then rename it to ``path``:
    a reader never sees a half-written file, and a failed write leaves nothing behind."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            write(f)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def warp_version() -> str:
    """The installed Warp's version (read from its package metadata: no Warp import)."""
    from importlib.metadata import version

    return version("warp-lang")


def write_result(result, path, extra_attrs: dict | None = None) -> Path:
    """Write a ``SimulationResult`` to ``path`` atomically."""
    path = Path(path)
    s, t = result.summary, result.tile

    def write(f):
        rec = f.create_group("receivers")
        time = _scale(rec, "time", result.time, "s", "time")
        nrec = result.receiver_pressure.shape[0]
        ridx = _scale(rec, "receiver", np.arange(nrec), "1", "receiver")
        rax = _scale(rec, "axis", np.array([0, 1]), "1", "axis")
        rax.attrs["description"] = "0 = x (range), 1 = z (depth)"
        p = rec.create_dataset("pressure", data=result.receiver_pressure, compression="gzip", shuffle=True)
        p.attrs["units"] = "Pa"
        pos = rec.create_dataset("position", data=result.receiver_positions)
        pos.attrs["units"] = "m"
        pos.attrs["columns"] = "x, z"
        names = rec.create_dataset("name", data=np.array(result.receiver_names, dtype=object), dtype=STR)
        _attach(p, ridx, time)
        _attach(pos, ridx, rax)
        _attach(names, ridx)
        src = f.create_group("sources")
        sidx = _scale(src, "source", np.arange(result.source_signal.shape[0]), "1", "source")
        sax = _scale(src, "axis", np.array([0, 1]), "1", "axis")
        sax.attrs["description"] = "0 = x (range), 1 = z (depth)"
        stime = _scale(src, "time", result.time, "s", "time")
        sig = src.create_dataset("signal", data=result.source_signal)
        sig.attrs["units"] = "Pa m2 s-2"
        sig.attrs["description"] = "s(t_n) in p_tt = c^2 lap p + s(t) delta(x - x_s), as injected"
        spos = src.create_dataset("position", data=result.source_positions)
        spos.attrs["units"] = "m"
        spos.attrs["columns"] = "x, z"
        snames = src.create_dataset("name", data=np.array(result.source_names, dtype=object), dtype=STR)
        _attach(sig, sidx, stime)
        _attach(spos, sidx, sax)
        _attach(snames, sidx)
        if result.snapshots is not None:
            sn = result.snapshots
            g = f.create_group("snapshots")
            st = _scale(g, "time", sn.time, "s", "time")
            sz = _scale(g, "z", sn.z, "m", "z")
            sx = _scale(g, "x", sn.x, "m", "x")
            sp = g.create_dataset("pressure", data=sn.pressure, compression="gzip", shuffle=True,
                                  chunks=(1,) + sn.pressure.shape[1:])
            sp.attrs["units"] = "Pa"
            _attach(sp, st, sz, sx)
            tiles = getattr(result, "tile_snapshots", ())
            if tiles:
                g.attrs["composite"] = "the tiles' own nodes, linear in x then z onto the finest spacing"
                for tile, ts in zip(result.tiles, tiles):
                    gt = g.create_group(f"tiles/{tile.name}")
                    tz = _scale(gt, "z", ts.z, "m", "z")
                    tx = _scale(gt, "x", ts.x, "m", "x")
                    tp = gt.create_dataset("pressure", data=ts.pressure, compression="gzip", shuffle=True,
                                           chunks=(1,) + ts.pressure.shape[1:])
                    tp.attrs["units"] = "Pa"
                    tp.attrs.update(dx=tile.dx, dz=tile.dz, order=tile.order)
                    _attach(tp, st, tz, tx)
        for k, (name, data) in enumerate(getattr(result, "scene_files", ()) or ()):
            ds = f.create_dataset(f"scene_files/{k}", data=np.frombuffer(data, dtype=np.uint8))
            ds.attrs.update(name=name, sha256=hashlib.sha256(data).hexdigest(), units="1")
        for k, tile in enumerate(getattr(result, "tiles", ()) or (t,)):
            gt = f.create_group(f"tiles/{tile.name}")
            gt.attrs.update(index=k, x=np.array(tile.x), z=np.array(tile.z), dx=tile.dx, dz=tile.dz, order=tile.order,
                            time_order=tile.time_order, layer_cells=np.array(tile.pml), cells=tile.cells)
            for a in ("x", "z", "dx", "dz"):
                gt.attrs[f"{a}_units"] = "m"
        one = len(getattr(result, "tiles", ()) or (t,)) == 1
        attrs = dict(dt=s.dt, steps=s.steps, steps_done=s.steps_done, cells=s.cells,
                     cell_updates=s.cell_updates, wall_seconds=s.wall_seconds,
                     mcells_per_second=s.mcells_per_second, status=s.status, complete=s.complete,
                     message=s.message, dtype=s.dtype, layer_cells=np.array(s.layer_cells),
                     layer_bytes=s.layer_bytes, courant=s.courant,
                     device=s.device, threads=s.threads, warpsonar_version=__version__,
                     warp_version=warp_version(), machine=f"{platform.node()} {platform.machine()} "
                     f"{platform.processor() or ''}".strip(),
                     created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                     scene_toml=result.scene_text)
        if one:                                   # several tiles: each tile's own, in /tiles
            attrs.update(order=t.order, dx=t.dx, dz=t.dz)
        attrs.update(result.extra_attrs)
        attrs.update(extra_attrs or {})
        for k, v in attrs.items():
            f.attrs[k] = v

    return write_atomic(path, write)


@dataclass(frozen=True)
class OutputFile:
    """The contents of a warpsonar HDF5 file, read back."""

    attrs: dict
    time: np.ndarray
    receiver_pressure: np.ndarray
    receiver_positions: np.ndarray
    receiver_names: tuple[str, ...]
    source_signal: np.ndarray
    source_positions: np.ndarray
    snapshot_time: np.ndarray | None
    snapshots: np.ndarray | None
    snapshot_x: np.ndarray | None
    snapshot_z: np.ndarray | None
    tiles: dict = None            # name -> attributes of each array the run stepped (/tiles)
    scene_files: dict = None      # name -> bytes of each file the scene reads (/scene_files)


def read_output(path) -> OutputFile:
    """Read a file written by ``write_result``."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        snap = f.get("snapshots")
        return OutputFile(
            attrs=attrs, time=f["receivers/time"][...], receiver_pressure=f["receivers/pressure"][...],
            receiver_positions=f["receivers/position"][...],
            receiver_names=tuple(n.decode() if isinstance(n, bytes) else n for n in f["receivers/name"][...]),
            source_signal=f["sources/signal"][...], source_positions=f["sources/position"][...],
            snapshot_time=snap["time"][...] if snap else None,
            snapshots=snap["pressure"][...] if snap else None,
            snapshot_x=snap["x"][...] if snap else None, snapshot_z=snap["z"][...] if snap else None,
            tiles={name: dict(g.attrs) for name, g in sorted(f["tiles"].items(), key=lambda kv: kv[1].attrs["index"])}
            if "tiles" in f else {},
            scene_files={str(ds.attrs["name"]): ds[...].tobytes() for ds in f["scene_files"].values()}
            if "scene_files" in f else {})


@contextlib.contextmanager
def file_scene(f: OutputFile, name: str = "the file's scene") -> Iterator:
    """The ``Scene`` a run file holds (``f``, an ``OutputFile``), rebuilt from its text
    (``scene_toml``) in a temporary folder that holds the files the scene read
    (``/scene_files``); the folder, the scene's ``base_dir``, lasts while the block runs.
    ``name`` is how messages refer to the scene. Raises SceneError when the file holds no
    scene text (a scene built in Python) or its text no longer parses."""
    from warpsonar.errors import SceneError
    from warpsonar.scene import parse_scene

    text = str(f.attrs.get("scene_toml", "") or "")
    if not text:
        raise SceneError(f"{name} cannot be rebuilt: the file holds no scene text (its scene had a piece that a scene "
                         f"file cannot hold, or the file was not written by run_scene)")
    with tempfile.TemporaryDirectory(prefix="warpsonar-scene-") as tmp:
        for file_name, data in (f.scene_files or {}).items():
            target = Path(tmp) / file_name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        yield parse_scene(text, base_dir=tmp, name=name)
