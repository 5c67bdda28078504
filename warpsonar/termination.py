"""SIGTERM and SIGHUP handled as Ctrl-C is: a batch scheduler's stop, ``docker stop`` or a closed
ssh session ends a run at the next step boundary with its partial result written, marked
interrupted, instead of throwing it away.

``handle_termination`` installs the handlers (the command line does, for the whole
command) and returns a function that restores the previous ones. A handler raises
``Terminated`` (a ``KeyboardInterrupt``) in the main thread; the time
loop turns it into an interrupted result as it does Ctrl-C. Inside ``deferred`` (while a
file is written) a signal is only recorded, and raised when the block ends, so a file is never
cut short by one.
"""

from __future__ import annotations

import contextlib
import signal
import threading

from warpsonar.errors import Terminated

#: The signals handled (SIGHUP where the platform has it).
SIGNALS = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)) if s is not None)

_state = {"defer": 0, "pending": None}


def _handler(signum, frame):
    if _state["defer"]:
        _state["pending"] = signum
        return
    raise Terminated(signum)


def handle_termination():
    """Install the handlers of ``SIGNALS`` (main thread only; elsewhere nothing is changed).

    Returns
    -------
    callable
        A function of no arguments that puts the previous handlers back.
    """
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}

    def restore():
        for s, h in previous.items():
            signal.signal(s, h)
    return restore


@contextlib.contextmanager
def deferred():
    """A block a signal does not cut short: a handled signal that arrives inside it is raised
    as ``Terminated`` when it ends."""
    _state["defer"] += 1
    try:
        yield
    finally:
        _state["defer"] -= 1
        if not _state["defer"] and _state["pending"] is not None:
            signum, _state["pending"] = _state["pending"], None
            raise Terminated(signum)
