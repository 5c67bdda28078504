"""What a run will take, estimated before anything is allocated: steps, host memory, device
memory, snapshots and file size; and the refusal of a run that does not fit.

``estimate_resources`` needs only the scene and its resolved tiles: the time step is
estimated from the constant-density CFL limit of each tile's order and spacing at the scene's
fastest sound speed (the variable-density operator's limit is within a few per cent of it), so
no material array is built. The per-node figures are upper bounds of the peak resident memory
per node a run reaches on the CPU (measured by benchmarks/memory_per_node.py; the figures are in
docs/numerics.md). ``check_resources`` refuses,
with the figures and what to change, a run whose steps exceed ``MAX_STEPS`` or whose host
memory exceeds ``HOST_FRACTION`` of the memory available, and warns when it takes more than
half of it. The device's own memory (a GPU) is checked by the simulation, which knows the device.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass

from warpsonar.errors import SceneError
from warpsonar.grid.stencils import max_time_step
from warpsonar.scene.axes import SIDE_ENDS

log = logging.getLogger("warpsonar")

#: The most time steps a run takes (a duration beyond it is a typing error, not a run).
MAX_STEPS = 2 ** 31 - 1
#: A run may take at most this fraction of the host memory available when it starts.
HOST_FRACTION = 0.9
#: Peak host bytes per node (float32; float64 doubles the field arrays): constant density, and
#: variable density while the materials are built.
HOST_PER_NODE = {"constant": 16, "variable": 240}
#: Device bytes per node per byte of the precision of several coupled tiles' interface maps and
#: buffers (an upper bound: the bands are a fraction of the nodes).
INTERFACE_PER_NODE = 4
#: Device bytes per node per byte of the precision: constant density (two time levels, a
#: sound-speed array), variable density (two levels, two fluxes, two buoyancies, Kt, the time
#: correction's three arrays and the relaxation memories of a lossy medium).
DEVICE_PER_NODE = {"constant": 3, "variable": 17}
#: Steps of receiver samples and source signals a run's device holds between two transfers.
RECORD_WINDOW = 4096


@dataclass(frozen=True)
class ResourceEstimate:
    """A run's size before it is built: ``nodes`` (all arrays, absorbing layers included), an
    estimated Δt and step count, and upper bounds of host memory, device memory, the snapshots
    (all of them, in memory or in the file) and the file (bytes)."""

    nodes: int
    dt: float
    steps: int
    host_bytes: int
    device_bytes: int
    snapshot_bytes: int
    file_bytes: int
    snapshots: int
    tile_device_bytes: tuple[int, ...] = ()        # each tile's own arrays (records and interface apart)
    tile_layer_bytes: tuple[int, ...] = ()         # of which its absorbing layers

    def describe(self) -> str:
        gib = 2 ** 30
        return (f"{self.nodes:.4g} nodes x {self.steps:.4g} steps: about {self.host_bytes / gib:.3g} GiB of host "
                f"memory, {self.device_bytes / gib:.3g} GiB on the device, {self.snapshot_bytes / gib:.3g} GiB of "
                f"snapshots and a file of up to {self.file_bytes / gib:.3g} GiB")


def step_count(duration: float, dt: float) -> int:
    """The fewest steps of Δt that cover ``duration`` (at least one)."""
    return max(1, math.ceil(duration / dt * (1 - 1e-12)))


def available_host_bytes() -> int | None:
    """The host memory available now (Linux ``MemAvailable``), or None where it is not known."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def estimate_resources(scene, tiles, courant: float, density: bool,
                       time_step: float | None = None, in_memory: bool = True,
                       window: int = RECORD_WINDOW) -> ResourceEstimate:
    """The ``ResourceEstimate`` of ``scene`` on resolved ``tiles`` at ``courant`` (or with
    ``time_step``; the variable-density operator when ``density``). ``in_memory``: the run
    keeps its records (traces, signals, snapshots) in memory; False: they stream to the file,
    and the host holds a ``window`` of steps and one snapshot at a time."""
    c_max = float(scene.max_sound_speed())
    dt = time_step or courant * min(max_time_step(t.order, t.spacing, c_max) for t in tiles)
    steps_float = scene.time.duration / dt
    steps = step_count(scene.time.duration, dt) if math.isfinite(steps_float) and steps_float < 2 ** 62 else 2 ** 62
    nodes = sum(t.cells for t in tiles)
    padded = sum(t.padded_shape[0] * t.padded_shape[1] for t in tiles)        # with the ghost nodes
    item = 4 if scene.grid.dtype == "float32" else 8
    kind = "variable" if density else "constant"
    samples = steps + 1
    n_src, n_rec = len(scene.sources), len(scene.receivers)
    per_sample = 8 * (2 + 3 * n_src + 2 * n_rec) + item * (n_src + n_rec)
    interval = scene.output.snapshot_interval
    count = 0
    snap_nodes = nodes if len(tiles) == 1 else 2 * nodes
    if interval:
        every = max(1, round(interval / dt))
        count = steps // every + 2
    snapshot_bytes = 4 * count * snap_nodes
    held = min(samples, window)
    if in_memory:
        host = HOST_PER_NODE[kind] * nodes * (item // 4) + per_sample * samples + snapshot_bytes
    else:
        host = HOST_PER_NODE[kind] * nodes * (item // 4) + per_sample * held + 4 * snap_nodes * min(count, 2)
    tile_layers = tuple(layer_bytes_bound(t, item) for t in tiles)
    tile_device = tuple(DEVICE_PER_NODE[kind] * item * t.padded_shape[0] * t.padded_shape[1] + lb
                        for t, lb in zip(tiles, tile_layers))
    device = (sum(tile_device) + item * (n_src + n_rec) * held
              + (INTERFACE_PER_NODE * item * padded if len(tiles) > 1 else 0))
    file = 8 * samples * (n_src + n_rec + 2) + snapshot_bytes + 2 ** 20
    return ResourceEstimate(nodes=nodes, dt=dt, steps=steps, host_bytes=int(host), device_bytes=int(device),
                            snapshot_bytes=int(snapshot_bytes), file_bytes=int(file), snapshots=count,
                            tile_device_bytes=tile_device, tile_layer_bytes=tile_layers)


def layer_bytes_bound(tile, item: int) -> int:
    """An upper bound of the device bytes of a tile's absorbing strips (``item`` bytes per value):
    per side of n cells along L nodes, its two memories over at most L (2n + 2·halo) values and
    six profiles of n."""
    total = 0
    for side, n in zip(tile.sides, tile.pml):
        if n:
            normal = SIDE_ENDS[side][0]
            along = math.prod(tile.count(a) + 1 for a in tile.axes if a != normal)
            total += item * (along * (2 * n + 2 * tile.halo) + 6 * n)
    return total


def check_resources(est: ResourceEstimate, scene, available: int | None = None) -> None:
    """Refuse (SceneError, one sentence with the figures) a run of too many steps or of more host
    memory than ``HOST_FRACTION`` of ``available`` (default: ``available_host_bytes``);
    warn when it takes more than half of it, and when snapshots are asked more often than Δt."""
    if est.steps > MAX_STEPS:
        raise SceneError(f"time.duration = {scene.time.duration:g} s is {est.steps:.3g} steps of Δt ≈ "
                         f"{est.dt:.3g} s, more than the {MAX_STEPS:.3g} a run can take: shorten the duration")
    interval = scene.output.snapshot_interval
    if interval and interval < est.dt:
        log.warning("output.snapshot_interval = %g s is shorter than the time step (Δt ≈ %.3g s): a snapshot "
                    "every step, %d of them (%.3g MiB)", interval, est.dt, est.snapshots,
                    est.snapshot_bytes / 2 ** 20)
    available = available_host_bytes() if available is None else available
    if available is None:
        return
    gib = 2 ** 30
    if est.host_bytes > HOST_FRACTION * available:
        raise SceneError(f"this run needs {est.describe()}; the host has {available / gib:.3g} GiB available: "
                         f"coarsen the grid (grid.dx or grid.ppw), shrink the domain or the duration, or take "
                         f"fewer snapshots")
    if est.host_bytes > 0.5 * available:
        log.warning("this run needs %s: more than half of the %.3g GiB the host has available", est.describe(),
                    available / gib)
