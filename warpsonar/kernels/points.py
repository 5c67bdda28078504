"""Point operators: source injection, receiver sampling, the step clock and a field check.

The step index n lives on the device (``clock[0]``), so a step's launches never change their
arguments and can be replayed or captured without a host synchronisation. The receiver record
and the sampled source signals hold a window of steps [n₀, n₀ + W) (``start[0]`` = n₀, W
their column count): the host moves the window between chunks of steps, so their memory does
not grow with the run's duration.
"""

from functools import lru_cache

import warp as wp

from warpsonar.kernels import warp_dtype


@lru_cache(maxsize=None)
def point_kernels(dtype: str = "float32"):
    """The point operators of one precision (built once per process):

        inject_sources     q[r_e, c_e] += w_e s_{src(e)}(tₙ)                 over the entries e
        sample_receivers   out[k, n − n₀] = Σ_e w_{k,e} p[r_{k,e}, c_{k,e}]   over the receivers k
        advance_clock      n ← n + 1                                        over 1
        max_abs            out[0] = max |p|, nonfinite[0] = 1 if any p is not finite   over p

    Parameters
    ----------
    dtype : str
        "float32" or "float64".

    Returns
    -------
    dict of str to warp.Kernel
        The four kernels by those names (their arguments in their signatures).
    """
    T = warp_dtype(dtype)

    def inject_sources(rows: wp.array(dtype=int), cols: wp.array(dtype=int), weights: wp.array(dtype=T),
                       source: wp.array(dtype=int), signal: wp.array2d(dtype=T),
                       clock: wp.array(dtype=int), start: wp.array(dtype=int), q: wp.array2d(dtype=T)):
        """q[r_e, c_e] += w_e · s_{src(e)}(tₙ) for every entry e (w_e includes Δt²/(Δx Δz));
        s(tₙ) is column n − n₀ of ``signal``, nothing outside the window."""
        e = wp.tid()
        n = clock[0] - start[0]
        if n < 0 or n >= signal.shape[1]:
            return
        wp.atomic_add(q, rows[e], cols[e], weights[e] * signal[source[e], n])

    def sample_receivers(p: wp.array2d(dtype=T), rows: wp.array2d(dtype=int), cols: wp.array2d(dtype=int),
                         weights: wp.array2d(dtype=T), clock: wp.array(dtype=int), start: wp.array(dtype=int),
                         out: wp.array2d(dtype=T)):
        """out[k, n − n₀] = Σ_e w_{k,e} p[r_{k,e}, c_{k,e}]: the interpolated pressure at
        receiver k (nothing outside the window)."""
        k = wp.tid()
        n = clock[0] - start[0]
        if n < 0 or n >= out.shape[1]:
            return
        acc = T(0.0)
        for e in range(rows.shape[1]):
            acc += weights[k, e] * p[rows[k, e], cols[k, e]]
        out[k, n] = acc

    def advance_clock(clock: wp.array(dtype=int)):
        clock[0] = clock[0] + 1

    def max_abs(p: wp.array2d(dtype=T), out: wp.array(dtype=T), nonfinite: wp.array(dtype=int)):
        """out[0] = max |p|; nonfinite[0] = 1 if any value is NaN or infinite."""
        j, i = wp.tid()
        v = p[j, i]
        if not wp.isfinite(v):
            nonfinite[0] = 1
        else:
            wp.atomic_max(out, 0, wp.abs(v))

    out = {}
    for f in (inject_sources, sample_receivers, advance_clock, max_abs):
        f.__name__ = f.__qualname__ = f"{f.__name__}_{dtype}"
        out[f.__name__.rsplit("_", 1)[0]] = wp.kernel(f, enable_backward=False, module="unique")
    return out
