"""Persistent CPU threads that replay the launches of a time step, each its own share, meeting
inside the replay at native barriers (kernels/barrier.py) instead of in Python.

A step's work is given as ``programs[worker][parity]``: a list of *phases*, each a list of
recorded launches (``wp.launch(..., record_cmd=True)``), the same number of phases for every
worker. Worker w replays its phases in order with a barrier between consecutive ones, so phase
k + 1 of any worker starts only after phase k of every worker; there is none after the last
phase (a program whose next step depends on another worker's last phase ends with an empty
phase). With one worker the phases simply run back to back.

Each worker's step of each parity is captured once as a graph (Warp's CPU graph, or a CUDA
graph for the single worker of a GPU), so a step costs one replay per worker.
``StepPool.run`` runs a chunk of steps: worker 0 on the calling thread, the others on
their own threads, started and joined by one Python barrier each per chunk — Warp's launches
and graph replays release the GIL, and the workers meet at every phase in native code instead
of at two Python barriers per step (the cost of each is measured by benchmarks/bench_workers.py,
docs/numerics.md).
"""

from __future__ import annotations

import logging
import threading

import numpy as np
import warp as wp

from warpsonar.kernels.barrier import barrier_kernel

log = logging.getLogger("warpsonar")


class StepPool:
    """Persistent workers that replay a step's programs, each captured once as a graph.

    Parameters
    ----------
    programs : list
        ``programs[worker][parity]``: a list of phases, each a list of recorded launches; the
        same number of phases for every worker and parity (the module docstring).
    device
        The Warp device.

    Attributes
    ----------
    workers : int
        The number of workers (worker 0 runs on the calling thread).
    graphs : list or None
        ``graphs[worker][parity]``, the captured steps (None: capture unavailable, the launches
        replayed one by one).

    Raises
    ------
    ValueError
        The workers' programs have different numbers of phases.
    """

    def __init__(self, programs: list, device):
        counts = {len(prog) for worker in programs for prog in worker}
        if len(counts) != 1:
            raise ValueError(f"every worker needs the same number of phases, got {sorted(counts)}")
        self.device = device
        self.workers = len(programs)
        self._flags = None
        barrier = None
        if self.workers > 1:
            kern = barrier_kernel()
            kern.module.load(device)
            self._flags = wp.zeros(3, dtype=int, device=device)
            barrier = wp.launch(kern, dim=1, inputs=[self._flags, self.workers], device=device, record_cmd=True)
        self._flat = []
        for worker in programs:
            per = []
            for prog in worker:
                seq = []
                for k, phase in enumerate(prog):
                    if k and barrier is not None:
                        seq.append(barrier)
                    seq.extend(phase)
                per.append(seq)
            self._flat.append(per)
        self.graphs = self._capture()
        self._parity, self._steps = 0, 0
        self._stop = False
        self._error = None
        self._threads = []
        if self.workers > 1:
            self._start = threading.Barrier(self.workers)
            self._done = threading.Barrier(self.workers)
            self._threads = [threading.Thread(target=self._work, args=(w,), daemon=True, name=f"warpsonar-step-{w}")
                             for w in range(1, self.workers)]
            for t in self._threads:
                t.start()

    def _capture(self):
        graphs = []
        try:
            for per in self._flat:
                pair = []
                for seq in per:
                    wp.capture_begin(device=self.device)
                    try:
                        for launch in seq:
                            launch.launch()
                    finally:
                        pair.append(wp.capture_end(device=self.device))
                graphs.append(pair)
        except Exception as exc:                # pragma: no cover - depends on the Warp build
            log.debug("graph capture unavailable (%s): replaying launches one by one", exc)
            return None
        return graphs

    def _replay(self, w: int, parity: int, steps: int):
        graphs = self.graphs[w] if self.graphs is not None else None
        for _ in range(steps):
            if graphs is not None:
                wp.capture_launch(graphs[parity])
            else:
                for launch in self._flat[w][parity]:
                    launch.launch()
            parity = 1 - parity

    def _abort(self):
        """Release every worker spinning at a barrier (a worker failed)."""
        if self._flags is not None:
            self._flags.numpy()[2] = 1

    def _work(self, w: int):
        while True:
            self._start.wait()
            if self._stop:
                return
            try:
                self._replay(w, self._parity, self._steps)
            except BaseException as exc:        # pragma: no cover - a failing launch
                self._error = exc
                self._abort()
            self._done.wait()

    def run(self, parity: int, steps: int = 1):
        """Replay ``steps`` steps on every worker and wait for them.

        Parameters
        ----------
        parity : int
            The parity (0 or 1) of the first step; they alternate from there.
        steps : int
            The steps to run.
        """
        if not self._threads:
            self._replay(0, parity, steps)
            return
        self._parity, self._steps, self._error = parity, steps, None
        self._start.wait()
        try:
            self._replay(0, parity, steps)
        except BaseException:                   # pragma: no cover - a failing launch
            self._abort()
            raise
        finally:
            self._done.wait()
            if self._error is not None or self._flags.numpy()[2]:
                self._flags.assign(np.zeros(3, dtype=np.int32))
        if self._error is not None:             # pragma: no cover
            raise self._error

    def close(self):
        """Stop and join the worker threads (the pool cannot run again)."""
        if self._threads and not self._stop:
            self._stop = True
            self._start.wait()
            for t in self._threads:
                t.join()
            self._threads = []


__all__ = ["StepPool"]
