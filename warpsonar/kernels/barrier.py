"""A spin barrier that runs inside a captured CPU graph, so that threads replaying their own
graphs of one time step (``warpsonar.solver.workers.StepPool``) meet between its phases
without returning to Python.

``barrier(flags, parties)`` is a sense-reversing barrier on ``flags = [count, generation,
abort]``: each arriving thread reads the generation, then increments the count; the last of
``parties`` resets the count and advances the generation, releasing the others, who spin on it
(the CPU's pause hint between loads, then ``sched_yield`` between loads, so that a waiter
gives its core to the thread it waits for on a busy machine). A non-zero ``abort`` releases
every waiter at once (set by the host when a worker fails, so that no thread is left
spinning). Launch it over 1. CPU only: CUDA runs a step's tiles in one stream, which orders
them already.
"""

from functools import lru_cache

import warp as wp

_BARRIER = """
    extern int warpsonar_sched_yield(void) __asm__("sched_yield");
    int* f = (int*)flags.data;
    const int gen = __atomic_load_n(f + 1, __ATOMIC_ACQUIRE);
    if (__atomic_add_fetch(f, 1, __ATOMIC_ACQ_REL) == parties) {
        __atomic_store_n(f, 0, __ATOMIC_RELAXED);
        __atomic_store_n(f + 1, gen + 1, __ATOMIC_RELEASE);
    } else {
        int spins = 0;
        while (__atomic_load_n(f + 1, __ATOMIC_ACQUIRE) == gen && __atomic_load_n(f + 2, __ATOMIC_RELAXED) == 0) {
            if (++spins < SPINS) {
#if defined(__x86_64__) || defined(__i386__)
                __builtin_ia32_pause();
#elif defined(__aarch64__)
                __asm__ __volatile__("yield");
#endif
            } else {
                warpsonar_sched_yield();
            }
        }
    }
"""

#: Pause hints a waiting thread spins before it yields its core at every further check (a
#: few microseconds): on a busy machine the thread it waits for may need that core.
SPINS = 256


@lru_cache(maxsize=None)
def barrier_kernel() -> wp.Kernel:
    """The barrier kernel of the module docstring (built once per process).

    Returns
    -------
    warp.Kernel
        ``barrier(flags, parties)``, launched over 1 by each of ``parties`` threads: ``flags``
        a ``wp.array(dtype=int)`` of 3 (count, generation, abort), zero at the start.
    """

    def barrier_native(flags: wp.array(dtype=int), parties: int):
        ...

    bn = wp.func_native(_BARRIER.replace("SPINS", str(SPINS)))(barrier_native)

    def barrier(flags: wp.array(dtype=int), parties: int):
        bn(flags, parties)

    return wp.kernel(barrier, enable_backward=False, module="unique")
