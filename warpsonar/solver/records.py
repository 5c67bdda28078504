"""Where a run's records go while it runs: receiver samples and source signals in blocks of
steps, and snapshots one by one.

A ``Simulation`` hands every block to a record as its window of steps fills
(``Simulation.run_into``). ``MemoryRecord`` keeps them in arrays for a ``SimulationResult``;
``warpsonar.output.ResultWriter`` writes them to the HDF5 file as they come, so that a run's
memory does not grow with its duration; ``Records`` hands each block to several.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Frame:
    """One snapshot: p at ``time`` (s) on the output nodes (``pressure`` float32 [nz, nx] at
    ``z``, ``x`` in m) and, for several tiles, each tile's own nodes (``tiles``: one
    (name, pressure, x, z) per tile; empty for one tile)."""

    time: float
    pressure: np.ndarray
    x: np.ndarray
    z: np.ndarray
    tiles: tuple = ()


class Record(Protocol):
    """What a run writes to: ``receivers(start, block)`` the receiver samples of steps
    [start, start + k) in the scene's order ([n_receivers, k] Pa); ``sources(start, block)``
    the injected s(tₙ) of the same steps ([n_sources, k]); ``snapshot(frame)`` a ``Frame``."""

    def receivers(self, start: int, block: np.ndarray) -> None: ...

    def sources(self, start: int, block: np.ndarray) -> None: ...

    def snapshot(self, frame: Frame) -> None: ...


class MemoryRecord:
    """The records of a run in memory: ``traces`` [n_receivers, n_samples], ``signals``
    [n_sources, n_samples] (float64) and the snapshot ``frames``; ``samples`` the samples
    recorded so far."""

    def __init__(self, n_receivers: int, n_sources: int, n_samples: int):
        self.traces = np.zeros((n_receivers, n_samples))
        self.signals = np.zeros((n_sources, n_samples))
        self.frames: list[Frame] = []
        self.samples = 0

    def receivers(self, start: int, block: np.ndarray) -> None:
        self.traces[:, start:start + block.shape[1]] = block
        self.samples = max(self.samples, start + block.shape[1])

    def sources(self, start: int, block: np.ndarray) -> None:
        self.signals[:, start:start + block.shape[1]] = block

    def snapshot(self, frame: Frame) -> None:
        self.frames.append(frame)


class Records:
    """Every block handed to each of ``records`` in turn."""

    def __init__(self, *records):
        self.records = records

    def receivers(self, start: int, block: np.ndarray) -> None:
        for r in self.records:
            r.receivers(start, block)

    def sources(self, start: int, block: np.ndarray) -> None:
        for r in self.records:
            r.sources(start, block)

    def snapshot(self, frame: Frame) -> None:
        for r in self.records:
            r.snapshot(frame)


__all__ = ["Frame", "Record", "MemoryRecord", "Records"]
