"""The worker pool (workers.py, kernels/barrier.py): phases separated by the native barrier are
ordered across threads, and runs shared by two workers are bit-identical to one worker — a
single tile (its rows) and a stack of tiles (tiles, rows, fills and scatters dealt out)."""

import numpy as np
import warp as wp

from warpsonar.solver.simulation import Simulation
from warpsonar.solver.workers import StepPool

from test_exchange_forms import LAYOUT, scene


@wp.kernel(enable_backward=False, module="unique")
def _slow_count(a: wp.array(dtype=wp.float64), n: int):
    """a[0] += 1 after a busy loop of n iterations (slow on purpose)."""
    acc = wp.float64(0.0)
    for i in range(n):
        acc = acc + wp.sin(wp.float64(i))
    a[0] = a[0] + wp.float64(1.0) + acc * wp.float64(0.0)


@wp.kernel(enable_backward=False, module="unique")
def _record(a: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64), k: wp.array(dtype=int)):
    out[k[0]] = a[0]
    k[0] = k[0] + 1


def test_the_barrier_orders_the_phases_of_two_workers():
    """Worker 1 counts slowly in phase 0; worker 0 records the count in phase 1. Without the
    barrier it would record the count before worker 1 is done (0, 1, 2, ... one behind)."""
    dev = wp.get_device("cpu")
    a = wp.zeros(1, dtype=wp.float64, device=dev)
    out = wp.zeros(200, dtype=wp.float64, device=dev)
    k = wp.zeros(1, dtype=int, device=dev)
    for kern in (_slow_count, _record):
        kern.module.load(dev)
    count = wp.launch(_slow_count, dim=1, inputs=[a, 20000], device=dev, record_cmd=True)
    rec = wp.launch(_record, dim=1, inputs=[a, out, k], device=dev, record_cmd=True)
    pool = StepPool([[[[], [rec], []]] * 2, [[[count], [], []]] * 2], dev)
    try:
        pool.run(0, 150)
    finally:
        pool.close()
    assert np.array_equal(out.numpy()[:150], np.arange(1, 151, dtype=float))


def test_a_stack_on_two_workers_is_bit_identical_to_one():
    """Three tiles (ratios 3 and 2, orders 4/8/6), absorbing sides, a fluid seabed, float32."""
    sc = scene("absorbing", dtype="float32")
    runs = []
    for threads in (1, 2):
        ts = Simulation(sc, LAYOUT, threads=threads)
        r = ts.run(progress=False)
        ts.close()
        assert r.summary.threads == threads and r.summary.status == "complete"
        runs.append(r.receiver_pressure)
    assert np.abs(runs[0]).max() > 0
    assert np.array_equal(runs[0], runs[1])


def test_whole_tiles_go_to_workers_when_they_balance():
    from types import SimpleNamespace

    from warpsonar.solver.coupled import balance

    tiles = lambda *cells: [SimpleNamespace(cells=c) for c in cells]
    assert balance(tiles(100, 100, 100, 100), 2) == ([0, 1, 0, 1], False)
    assert balance(tiles(300, 100, 100, 100), 2) == ([0, 1, 1, 1], False)     # 300 | 100 + 100 + 100
    assert balance(tiles(75_000, 34_000), 2) == ([0, 1], True)                # one big tile: rows split
    assert balance(tiles(75_000, 34_000), 1) == ([0, 0], False)
