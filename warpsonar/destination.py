"""Where a result goes: checked before any work, written without clobbering, saved elsewhere
if writing it still fails.

``check_destination`` runs before a simulation is built. It refuses, with one sentence
naming the path: a name that is a folder (``.``, ``DIR``, ``sub/``); a folder that cannot be
made or written (a file is created and removed there to know); a file that is not a warpsonar
output (a scene, a README: never replaced); a complete warpsonar result unless ``overwrite``.
A symbolic link is followed (the link stays, its target is replaced) and a replaced file keeps
its permission bits. ``check_room`` compares the estimated size of the file with the free
space of its folder once the run's size is known (still before the time loop).

``write_destination`` writes the result. A run that did not complete never replaces a
complete result: it goes beside it, ``NAME.interrupted.h5`` (a blow-up too). If writing
fails (the disk filled, the folder went away), the result is written to the first of the
fallback folders that takes it, and ``OutputFailed`` says where.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from dataclasses import dataclass
from pathlib import Path

from warpsonar.errors import SceneError

#: Free space kept beyond a file's estimated size (bytes).
ROOM_MARGIN = 16 * 2 ** 20


class OutputFailed(OSError):
    """The result could not be written where asked.

    Attributes
    ----------
    path
        Where it was saved instead (None: nowhere).
    """

    def __init__(self, message: str, path: Path | None):
        super().__init__(message)
        self.path = path


@dataclass(frozen=True)
class Destination:
    """A checked output path (``check_destination``).

    Attributes
    ----------
    requested
        The path as given.
    target
        The file written (a symlink's target).
    existing
        What is there now: "" nothing, "complete" or "incomplete" a warpsonar result.
    mode
        Its permission bits (None for a new file).
    overwrite
        Whether a complete result may be replaced.
    """

    requested: Path
    target: Path
    existing: str
    mode: int | None
    overwrite: bool

    def path_for(self, complete: bool) -> Path:
        """Where a result goes: the target, or beside it (``NAME.interrupted.h5``).

        Beside it for a run that did not complete when a complete result is there.

        Parameters
        ----------
        complete
            Whether the run completed.
        """
        if complete or self.existing != "complete":
            return self.target
        return self.target.with_name(f"{self.target.stem}.interrupted{self.target.suffix}")


def _warpsonar_status(path: Path) -> str | None:
    """"complete"/"incomplete" for a warpsonar output file, None for any other file."""
    try:
        import h5py

        with h5py.File(path, "r") as f:
            if "warpsonar_version" not in f.attrs:
                return None
            return "complete" if bool(f.attrs.get("complete", False)) else "incomplete"
    except (OSError, ValueError):
        return None


def check_destination(path, overwrite: bool = False, key: str = "-o/--output", suffixes=None) -> Destination:
    """The ``Destination`` of ``path``, checked before any work (module docstring).

    Parameters
    ----------
    path
        The output file.
    overwrite
        Whether a complete warpsonar result there may be replaced.
    key
        How messages name the path (the option or scene key that gave it).
    suffixes
        For a file that is not HDF5 (a PNG, a CSV): its name must end in one of them, and an
        existing file of that name is replaced (it is not checked for a warpsonar result).

    Raises
    ------
    SceneError
        Of one sentence naming the path it refuses.
    """
    raw = str(path)
    p = Path(path)
    if raw.endswith(("/", os.sep)) or raw in ("", ".", "..") or p.is_dir():
        raise SceneError(f"{key} '{raw}' names a folder, not a file: give a file name such as "
                         f"'{(p / 'out.h5').as_posix()}'")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise SceneError(f"{key} '{raw}' must end in {' or '.join(suffixes)}")
    target = p.resolve() if p.is_symlink() else p
    if target.exists() and not target.is_file():
        raise SceneError(f"{key} '{raw}' is not a regular file: give a file name for the HDF5 result")
    folder = target.parent if str(target.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".warpsonar-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise SceneError(f"{key} '{raw}': the folder '{folder}' cannot be written ({e.strerror or e}); "
                         f"choose a folder you can write to") from None
    existing, mode = "", None
    if target.exists() and suffixes is not None:
        mode = stat.S_IMODE(target.stat().st_mode)
    elif target.exists():
        status = _warpsonar_status(target)
        if status is None:
            raise SceneError(f"{key} '{raw}' is an existing file that is not a warpsonar output; it is not "
                             f"replaced: choose another file name")
        if status == "complete" and not overwrite:
            raise SceneError(f"{key} '{raw}' holds a complete warpsonar result; give --overwrite "
                             f"(overwrite=True) to replace it, or choose another file name")
        existing, mode = status, stat.S_IMODE(target.stat().st_mode)
    return Destination(requested=p, target=target, existing=existing, mode=mode, overwrite=overwrite)


def check_room(dest: Destination, size: int, key: str = "-o/--output") -> None:
    """Refuse (SceneError) when the folder of ``dest`` has less free space than ``size`` bytes
    plus ``ROOM_MARGIN``."""
    free = shutil.disk_usage(dest.target.parent if str(dest.target.parent) else ".").free
    if size + ROOM_MARGIN > free:
        raise SceneError(f"{key} '{dest.requested}': the result needs up to {size / 2 ** 20:.1f} MiB and its "
                         f"folder has {free / 2 ** 20:.1f} MiB free; free some space or write elsewhere")


def write_destination(dest: Destination, write, complete: bool, fallbacks=()) -> Path:
    """``write(path)`` the result to ``dest`` (``Destination.path_for``), keeping a replaced
    file's permission bits; on an OSError, to the first of ``fallbacks`` (folders) that takes it,
    then ``OutputFailed`` naming where it went."""
    path = dest.path_for(complete)
    try:
        written = write(path)
        if dest.mode is not None and path == dest.target:
            os.chmod(written, dest.mode)
        return written
    except OSError as e:
        reason = e.strerror or str(e)
        for folder in fallbacks:
            alt = Path(folder) / f"{path.stem}.recovered-{os.getpid()}{path.suffix or '.h5'}"
            try:
                written = write(alt)
            except OSError:
                continue
            raise OutputFailed(f"could not write '{path}' ({reason}); the result was saved to '{written}'",
                               written) from None
        raise OutputFailed(f"could not write '{path}' ({reason}), nor in {', '.join(map(str, fallbacks))}",
                           None) from None
