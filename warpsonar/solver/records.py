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
    """One snapshot of the pressure.

    Attributes
    ----------
    time : float
        tₙ (s).
    pressure : ndarray
        [nz, nx] p on the output nodes (Pa, float32): one tile's nodes, or the composite of
        several on the finest spacing.
    x, z : ndarray
        The output nodes' coordinates (m).
    tiles : tuple
        Several tiles: one (name, pressure, x, z) per tile on its own nodes; empty for one tile.
    """

    time: float
    pressure: np.ndarray
    x: np.ndarray
    z: np.ndarray
    tiles: tuple = ()


class Record(Protocol):
    """What a run writes to: any object with these three methods."""

    def receivers(self, start: int, block: np.ndarray) -> None:
        """Take the receiver samples of steps [start, start + k).

        Parameters
        ----------
        start : int
            The first step of the block.
        block : ndarray
            [n_receivers, k] p at each receiver (Pa), in the scene's order.
        """
        ...

    def sources(self, start: int, block: np.ndarray) -> None:
        """Take the injected source signals of steps [start, start + k).

        Parameters
        ----------
        start : int
            The first step of the block.
        block : ndarray
            [n_sources, k] s(tₙ) of each source, in the scene's order.
        """
        ...

    def snapshot(self, frame: Frame) -> None:
        """Take one snapshot.

        Parameters
        ----------
        frame : Frame
            The snapshot, in time order.
        """
        ...


class MemoryRecord:
    """The records of a run in memory (a ``Record``).

    Parameters
    ----------
    n_receivers : int
        The receivers.
    n_sources : int
        The sources.
    n_samples : int
        The samples of each trace and signal (the run's).

    Attributes
    ----------
    traces : ndarray
        [n_receivers, n_samples] the receiver samples (float64).
    signals : ndarray
        [n_sources, n_samples] the source signals (float64).
    frames : list of Frame
        The snapshots.
    samples : int
        The samples recorded so far.
    """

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
    """A ``Record`` that hands every block and snapshot to each of ``records`` in turn.

    Parameters
    ----------
    *records : Record
        Where the blocks go, in that order.
    """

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
