"""Warp start-up and device selection (quiet: the library logs, it never prints)."""

from __future__ import annotations

import logging
import os
import tempfile

from warpsonar.errors import SceneError

log = logging.getLogger("warpsonar")
_started = False


def _init_capturing_native_output(wp):
    """``wp.init()`` with the native library's stderr captured and passed on to the log: on a
    machine without a CUDA driver it writes a warning there that a CPU user need not see."""
    try:
        fd = 2
        saved = os.dup(fd)
    except OSError:                       # no usable stderr: nothing to capture
        wp.init()
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), fd)
        try:
            wp.init()
        finally:
            os.dup2(saved, fd)
            os.close(saved)
        tmp.seek(0)
        text = tmp.read().decode(errors="replace")
    for line in text.splitlines():
        if not line.strip():
            continue
        if "Could not find or load the NVIDIA CUDA driver" in line:
            log.debug("warp: %s", line.strip())
        else:
            log.warning("warp: %s", line.strip())


def init():
    """Initialise Warp once, quietly.

    Returns
    -------
    module
        The ``warp`` module, started.
    """
    global _started
    from warpsonar import kernels  # noqa: F401  (sets Warp's output quiet before it starts)
    import warp as wp

    if not _started:                      # wp.init() does nothing if Warp has already started
        _init_capturing_native_output(wp)
        _started = True
    return wp


def resolve(name: str):
    """The Warp device called ``name``.

    Parameters
    ----------
    name : str
        "cpu", "cuda", "cuda:0", ...

    Returns
    -------
    warp.Device

    Raises
    ------
    SceneError
        No such device here (the message lists those there are).
    """
    wp = init()
    try:
        return wp.get_device(name)
    except Exception:
        names = [d.alias for d in wp.get_devices()]
        raise SceneError(f"device '{name}' is not available here; valid devices: {', '.join(names)}") from None
