"""Where sidescan lines run: in this process, or on Dask workers (a LocalCluster by default, or a
scheduler's address for a cluster), with a progress bar over the lines on a terminal."""

from __future__ import annotations

import os
import logging
import sys
import time

from warpsonar.checks import check_integer, describe_value
from warpsonar.errors import SceneError


class LineBar:
    """``[#####.....]  45%  3/8 lines  ETA 12.3 s  1.52 s/line`` on a TTY; silent elsewhere."""

    def __init__(self, total: int, done: int = 0, stream=None, enabled: bool | None = None, width: int = 30):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.start, self.width = max(total, 1), done, width
        self.t0 = time.perf_counter()

    def update(self, done: int):
        if not self.enabled:
            return
        elapsed = max(time.perf_counter() - self.t0, 1e-9)
        ran = done - self.start
        per = elapsed / ran if ran else float("nan")
        eta = per * (self.total - done) if ran else float("nan")
        bar = "#" * int(done / self.total * self.width)
        self.stream.write(f"\r[{bar:<{self.width}}] {100 * done / self.total:3.0f}%  {done}/{self.total} lines  "
                          f"ETA {eta:6.1f} s  {per:6.2f} s/line")
        self.stream.flush()

    def close(self, done: int):
        if self.enabled:
            self.update(done)
            self.stream.write("\n")
            self.stream.flush()


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                      # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_scheduler(scheduler, workers):
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.strip()):
        raise SceneError(f"scheduler must be 'serial', a Dask scheduler address such as 'tcp://host:8786', "
                         f"or None for a LocalCluster, got {describe_value(scheduler)}")
    if workers is not None:
        workers = check_integer(workers, "workers", minimum=1)
        if scheduler is not None:
            what = "runs in this process" if scheduler == "serial" else "has its own workers"
            raise SceneError(f"workers (--workers) = {workers} is only for the LocalCluster started without a "
                             f"scheduler: scheduler '{scheduler}' {what}")
    return workers


def dask_available() -> bool:
    """Whether dask.distributed can be imported (it is the ``dask`` extra)."""
    import importlib.util

    return importlib.util.find_spec("distributed") is not None


def require_dask():
    try:
        import distributed
    except ImportError:
        raise SceneError("distributing the lines needs dask.distributed: pip install 'warpsonar[dask]', or use "
                         "scheduler='serial'") from None
    return distributed


class DaskLines:
    """A client on a LocalCluster (started and closed here) or on an existing scheduler."""

    def __init__(self, scheduler, workers, n_tasks: int):
        distributed = require_dask()
        self.cluster = None
        if scheduler is None:
            n = max(1, min(workers or usable_cores(), n_tasks))
            self.cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                                    host="127.0.0.1", dashboard_address=None,
                                                    silence_logs=logging.ERROR)
            self.client = distributed.Client(self.cluster)
            self.describe = f"LocalCluster of {n} worker process{'es' if n > 1 else ''}"
            self.workers = n
        else:
            try:
                self.client = distributed.Client(scheduler, timeout="15s")
            except (OSError, TimeoutError, ValueError) as e:
                raise SceneError(f"cannot connect to the Dask scheduler at '{scheduler}' ({e.__class__.__name__}): "
                                 f"check the address, or use scheduler='serial'") from None
            self.describe = f"Dask scheduler {scheduler}"
            self.workers = len(self.client.scheduler_info().get("workers", {}))
        self.as_completed = distributed.as_completed

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()
