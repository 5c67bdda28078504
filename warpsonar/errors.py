"""Errors that warpsonar raises for bad input.

Every message is one sentence that names the key or value at fault and says what would be
valid; the command line prints it on stderr and exits with code 2.
"""

from __future__ import annotations

import difflib


class SceneError(ValueError):
    """Bad input in a scene, a tile layout or an API call: one sentence, key named."""


def suggest(name: str, valid: list[str] | tuple[str, ...]) -> str:
    """``" (did you mean 'x'?)"`` for the closest valid name, or ``""`` if none is close."""
    close = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


class Terminated(KeyboardInterrupt):
    """A run stopped by a signal (SIGINT, SIGTERM, SIGHUP): raised at the next step boundary and
    handled as Ctrl-C is (the partial result is written, marked interrupted). ``exit_code`` is the
    shell's convention, 128 + the signal's number."""

    def __init__(self, signum: int, message: str = ""):
        import signal

        self.signum = int(signum)
        self.signal_name = signal.Signals(self.signum).name
        super().__init__(message or f"stopped by {self.signal_name}")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum
