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


def temporary_path(path) -> Path:
    """The hidden name beside ``path`` under which a file is written before it is renamed."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def write_atomic(path, write) -> Path:
    """Call ``write(h5file)`` on a temporary file beside ``path``, then rename it to ``path``:
    a reader never sees a half-written file, and a failed write leaves nothing behind."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(path)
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


#: Samples per chunk of the time series datasets (receivers, sources, their time axes).
TIME_CHUNK = 4096
#: Bytes of HDF5's chunk cache per dataset of a file being written: blocks arrive whole, so a
#: small cache suffices, and the library's default would grow with the chunks written.
CHUNK_CACHE = 1 << 20


def _series(group, name, rows: int, dtype="f8", **options):
    """A [rows, n] dataset that grows along n as blocks of samples arrive."""
    ds = group.create_dataset(name, shape=(rows, 0), maxshape=(rows if rows else None, None), dtype=dtype,
                              chunks=(max(1, min(rows, 64)), TIME_CHUNK), **options)
    return ds


def _growing_scale(group, name, units, label):
    ds = group.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(TIME_CHUNK,))
    ds.attrs["units"] = units
    ds.make_scale(label)
    return ds


def _append(ds, start: int, block: np.ndarray):
    """Write ``block`` at samples [start, start + k) of ``ds`` (its last axis), growing it."""
    stop = start + block.shape[-1]
    if ds.shape[-1] < stop:
        ds.resize(stop, axis=ds.ndim - 1)
    if block.size:
        ds[..., start:stop] = block


class ResultWriter:
    """A run's records written to an HDF5 file as they come, then its description.

    A ``warpsonar.solver.records.Record``: ``receivers``, ``sources`` and ``snapshot`` append
    to the file's datasets (the layout in this module's docstring), so that nothing of a long
    run's records need stay in memory; ``finish`` writes the axes' last samples, the tiles, the
    scene and the summary, and closes the file; ``abort`` closes and removes it.

    Parameters
    ----------
    path
        The file written: ``write_result`` and ``run_scene`` give a temporary name and rename
        it when it is finished, so that a reader never sees a half-written file.
    dt
        The time step (s).
    receiver_names
        One per receiver.
    receiver_positions
        (x, z) in m, one per receiver.
    source_names
        One per source.
    source_positions
        (x, z) in m, one per source.
    tiles
        The ``Tile`` of each array the run steps.
    """

    def __init__(self, path, *, dt: float, receiver_names, receiver_positions, source_names, source_positions,
                 tiles):
        self.path = Path(path)
        self.dt, self.tiles = float(dt), tuple(tiles)
        self._f = f = h5py.File(self.path, "w", rdcc_nbytes=CHUNK_CACHE)
        rec = f.create_group("receivers")
        nrec = len(receiver_names)
        self._rtime = _growing_scale(rec, "time", "s", "time")
        ridx = _scale(rec, "receiver", np.arange(nrec), "1", "receiver")
        rax = _scale(rec, "axis", np.array([0, 1]), "1", "axis")
        rax.attrs["description"] = "0 = x (range), 1 = z (depth)"
        self._pressure = p = _series(rec, "pressure", nrec, compression="gzip", shuffle=True)
        p.attrs["units"] = "Pa"
        pos = rec.create_dataset("position", data=np.asarray(receiver_positions, dtype=float).reshape(-1, 2))
        pos.attrs["units"] = "m"
        pos.attrs["columns"] = "x, z"
        names = rec.create_dataset("name", data=np.array(tuple(receiver_names), dtype=object), dtype=STR)
        _attach(p, ridx, self._rtime)
        _attach(pos, ridx, rax)
        _attach(names, ridx)
        src = f.create_group("sources")
        nsrc = len(source_names)
        sidx = _scale(src, "source", np.arange(nsrc), "1", "source")
        sax = _scale(src, "axis", np.array([0, 1]), "1", "axis")
        sax.attrs["description"] = "0 = x (range), 1 = z (depth)"
        self._stime = _growing_scale(src, "time", "s", "time")
        self._signal = sig = _series(src, "signal", nsrc)
        sig.attrs["units"] = "Pa m2 s-2"
        sig.attrs["description"] = "s(t_n) in p_tt = c^2 lap p + s(t) delta(x - x_s), as injected"
        spos = src.create_dataset("position", data=np.asarray(source_positions, dtype=float).reshape(-1, 2))
        spos.attrs["units"] = "m"
        spos.attrs["columns"] = "x, z"
        snames = src.create_dataset("name", data=np.array(tuple(source_names), dtype=object), dtype=STR)
        _attach(sig, sidx, self._stime)
        _attach(spos, sidx, sax)
        _attach(snames, sidx)
        self._snap = None

    @classmethod
    def for_simulation(cls, sim, path) -> "ResultWriter":
        """The writer of a ``Simulation``'s run to ``path``."""
        sc = sim.scene
        return cls(path, dt=sim.dt, receiver_names=[r.name for r in sc.receivers],
                   receiver_positions=[r.position for r in sc.receivers], source_names=[s.name for s in sc.sources],
                   source_positions=[s.position for s in sc.sources], tiles=sim.tiles)

    # ------------------------------------------------------------------ the records
    def _times(self, ds, start: int, count: int):
        _append(ds, start, self.dt * np.arange(start, start + count))

    def receivers(self, start: int, block: np.ndarray) -> None:
        _append(self._pressure, start, np.asarray(block, dtype=np.float64))
        self._times(self._rtime, start, block.shape[1])

    def sources(self, start: int, block: np.ndarray) -> None:
        _append(self._signal, start, np.asarray(block, dtype=np.float64))
        self._times(self._stime, start, block.shape[1])

    def snapshot(self, frame) -> None:
        if self._snap is None:
            self._snap = self._snapshot_datasets(frame)
        t, fields = self._snap
        k = t.shape[0]
        t.resize(k + 1, axis=0)
        t[k] = frame.time
        for ds, data in zip(fields, (frame.pressure, *(own for _, own, _, _ in frame.tiles))):
            ds.resize(k + 1, axis=0)
            ds[k] = data

    def _snapshot_datasets(self, frame):
        g = self._f.create_group("snapshots")
        st = _growing_scale(g, "time", "s", "time")
        fields = []
        for group, data, x, z in ((g, frame.pressure, frame.x, frame.z),
                                  *((g.create_group(f"tiles/{name}"), own, x, z) for name, own, x, z in frame.tiles)):
            sz = _scale(group, "z", np.asarray(z), "m", "z")
            sx = _scale(group, "x", np.asarray(x), "m", "x")
            ds = group.create_dataset("pressure", shape=(0,) + data.shape, maxshape=(None,) + data.shape,
                                      dtype="f4", chunks=(1,) + data.shape, compression="gzip", shuffle=True)
            ds.attrs["units"] = "Pa"
            _attach(ds, st, sz, sx)
            fields.append(ds)
        if frame.tiles:
            g.attrs["composite"] = "the tiles' own nodes, linear in x then z onto the finest spacing"
            by_name = {t.name: t for t in self.tiles}
            for name, *_ in frame.tiles:
                t = by_name[name]
                g[f"tiles/{name}/pressure"].attrs.update(dx=t.dx, dz=t.dz, order=t.order)
        return st, fields

    # ------------------------------------------------------------------ the description
    def finish(self, summary, scene_text: str = "", scene_files=(), extra_attrs: dict | None = None) -> Path:
        """``describe``, close the file and return its path (arguments as for ``describe``)."""
        self.describe(summary, scene_text, scene_files, extra_attrs)
        self.close()
        return self.path

    def describe(self, summary, scene_text: str = "", scene_files=(), extra_attrs: dict | None = None) -> None:
        """Write the tiles, the scene's files and the root attributes, and flush the file to its disk.

        Parameters
        ----------
        summary
            The run's ``RunSummary``.
        scene_text
            The ``scene_toml`` attribute.
        scene_files
            (name, bytes) of each file the scene reads (``/scene_files``).
        extra_attrs
            Further root attributes, written last.
        """
        f, s = self._f, summary
        for k, (name, data) in enumerate(scene_files or ()):
            ds = f.create_dataset(f"scene_files/{k}", data=np.frombuffer(data, dtype=np.uint8))
            ds.attrs.update(name=name, sha256=hashlib.sha256(data).hexdigest(), units="1")
        for k, tile in enumerate(self.tiles):
            gt = f.create_group(f"tiles/{tile.name}")
            gt.attrs.update(index=k, x=np.array(tile.x), z=np.array(tile.z), dx=tile.dx, dz=tile.dz, order=tile.order,
                            time_order=tile.time_order, layer_cells=np.array(tile.pml), cells=tile.cells)
            for a in ("x", "z", "dx", "dz"):
                gt.attrs[f"{a}_units"] = "m"
        attrs = dict(dt=s.dt, steps=s.steps, steps_done=s.steps_done, cells=s.cells,
                     cell_updates=s.cell_updates, wall_seconds=s.wall_seconds,
                     mcells_per_second=s.mcells_per_second, status=s.status, complete=s.complete,
                     message=s.message, dtype=s.dtype, layer_cells=np.array(s.layer_cells),
                     layer_bytes=s.layer_bytes, courant=s.courant,
                     device=s.device, threads=s.threads, warpsonar_version=__version__,
                     warp_version=warp_version(), machine=f"{platform.node()} {platform.machine()} "
                     f"{platform.processor() or ''}".strip(),
                     created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                     scene_toml=scene_text)
        if len(self.tiles) == 1:                       # several tiles: each tile's own, in /tiles
            t = self.tiles[0]
            attrs.update(order=t.order, dx=t.dx, dz=t.dz)
        attrs.update(extra_attrs or {})
        for k, v in attrs.items():
            f.attrs[k] = v
        f.flush()

    def close(self) -> None:
        if self._f.id.valid:
            self._f.close()

    def copy_to(self, path) -> Path:
        """Copy the open file's bytes to ``path``, then close it.

        Written under a temporary name beside ``path`` and renamed; it works even when the
        file's own name was removed under the run (a folder that went away).
        """
        path = Path(path)
        tmp = temporary_path(path)
        self._f.flush()
        fd = self._f.id.get_vfd_handle()
        try:
            with open(tmp, "wb") as out:
                offset = 0
                while block := os.pread(fd, 1 << 24, offset):
                    out.write(block)
                    offset += len(block)
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        self.close()
        return path

    def abort(self) -> None:
        """Close the file and remove it."""
        try:
            self.close()
        finally:
            try:
                self.path.unlink(missing_ok=True)
            except OSError:                        # its folder went away
                pass


def write_result(result, path, extra_attrs: dict | None = None) -> Path:
    """Write a ``SimulationResult`` to ``path`` atomically.

    A ``ResultWriter`` writes it under a temporary name beside ``path``, renamed when finished.

    Parameters
    ----------
    result
        The ``SimulationResult``.
    path
        The HDF5 file; its folder is made if need be.
    extra_attrs
        Root attributes added to the result's own ``extra_attrs``.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(path)
    try:
        w = ResultWriter(tmp, dt=result.summary.dt, receiver_names=result.receiver_names,
                         receiver_positions=result.receiver_positions, source_names=result.source_names,
                         source_positions=result.source_positions, tiles=getattr(result, "tiles", ()) or (result.tile,))
        try:
            w.receivers(0, result.receiver_pressure)
            w.sources(0, result.source_signal)
            if result.snapshots is not None:
                from warpsonar.solver.records import Frame

                sn, own = result.snapshots, getattr(result, "tile_snapshots", ()) or ()
                names = [t.name for t in result.tiles] if own else []
                for k, t in enumerate(sn.time):
                    w.snapshot(Frame(float(t), sn.pressure[k], sn.x, sn.z,
                                     tuple((n, ts.pressure[k], ts.x, ts.z) for n, ts in zip(names, own))))
            w.finish(result.summary, result.scene_text, getattr(result, "scene_files", ()),
                     {**result.extra_attrs, **(extra_attrs or {})})
        except BaseException:
            w.abort()
            raise
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


@dataclass(frozen=True)
class OutputFile:
    """The contents of a warpsonar HDF5 file, read back (the layout in this module's docstring).

    Attributes
    ----------
    attrs
        The root attributes.
    time
        The receivers' sample times (s).
    receiver_pressure
        [n_receivers, n_samples] in Pa.
    receiver_positions
        [n_receivers, 2]: x, z in m.
    receiver_names
        One per receiver.
    source_signal
        [n_sources, n_samples]: s(tₙ) as injected (Pa m² s⁻²).
    source_positions
        [n_sources, 2]: x, z in m.
    snapshot_time
        s (None without snapshots).
    snapshots
        [n, nz + 1, nx + 1] in Pa (None without snapshots).
    snapshot_x
        The snapshots' node ranges (m; None without snapshots).
    snapshot_z
        The snapshots' node depths (m; None without snapshots).
    tiles
        name -> attributes of each array the run stepped (``/tiles``).
    scene_files
        name -> bytes of each file the scene reads (``/scene_files``).
    """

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
    """The ``Scene`` a run file holds, rebuilt from its text (``scene_toml``).

    A context manager: the scene is parsed in a temporary folder that holds the files the scene
    read (``/scene_files``); the folder, the scene's ``base_dir``, lasts while the block runs.

    Parameters
    ----------
    f
        The run file, read back (``read_output``).
    name
        How messages refer to the scene.

    Yields
    ------
    Scene
        The scene that ran.

    Raises
    ------
    SceneError
        When the file holds no scene text (its scene had a piece that a scene file cannot
        hold, or the file was not written by ``run_scene``) or its text no longer parses.
    """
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
