"""A one-line progress bar on a terminal (ETA and Mcells/s); silent elsewhere."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """A bar on one line, rewritten in place: ``[####......]  p%  n/N steps  ETA t s  r Mcells/s``.

    Parameters
    ----------
    total : int
        The steps of the run (N).
    cells : int
        Nodes updated per step, for the rate.
    stream
        Where the bar goes (default: stderr).
    enabled : bool, optional
        Draw it (default: only when ``stream`` is a terminal).
    width : int
        Characters of the bar.
    """

    def __init__(self, total: int, cells: int, stream=None, enabled: bool | None = None, width: int = 30):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.cells, self.width = max(total, 1), cells, width
        self.t0 = time.perf_counter()
        self._last = 0.0

    def update(self, done: int, force: bool = False):
        """Redraw the bar for ``done`` steps (at most five times a second unless ``force``)."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.2:
            return
        self._last = now
        elapsed = max(now - self.t0, 1e-9)
        frac = done / self.total
        eta = elapsed * (1 - frac) / frac if done else float("nan")
        bar = "#" * int(frac * self.width)
        rate = self.cells * done / elapsed / 1e6
        self.stream.write(f"\r[{bar:<{self.width}}] {100 * frac:3.0f}%  {done}/{self.total} steps  "
                          f"ETA {eta:6.1f} s  {rate:7.0f} Mcells/s")
        self.stream.flush()

    def close(self, done: int):
        """Draw the bar a last time for ``done`` steps and end its line."""
        if self.enabled:
            self.update(done, force=True)
            self.stream.write("\n")
            self.stream.flush()
