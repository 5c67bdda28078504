"""What the variable-density kernels share: the name of a specialisation, the C++ literals of
the native loops, and the Warp functions of a node's update (the divergence of the stored
fluxes, the leapfrog advance with the relaxation memories, a correction added to a node).

With p = pⁿ, q = pⁿ⁻¹ on entry and pⁿ⁺¹ on exit, Kt = Δt² K_U and, for L relaxation mechanisms
(standard linear solids, constant Q over the band), e_l = exp(−Δt/τ_l) and
W_l = (1 − e_l) Δt² K_R φ_l / 2: the memory ξ_l' = −ξ_l/τ_l + (K_R φ_l/τ_l) δ integrated exactly
for δ linear over a step, ξⁿ = e ξⁿ⁻¹ + W (δⁿ + δⁿ⁻¹) (second order), is stored as η = ξ − W δ so
that no δⁿ⁻¹ is kept.
"""

from functools import lru_cache

import warp as wp

from warpsonar.grid.stencils import staggered_coefficients
from warpsonar.kernels import warp_dtype

#: The options of every kernel: no adjoint, one Warp module per kernel.
OPTS = dict(enable_backward=False, module="unique")


def tag(order: int, dtype: str, mechanisms: int | None = None) -> str:
    """The suffix naming one specialisation.

    Parameters
    ----------
    order : int
        The space order.
    dtype : str
        The precision.
    mechanisms : int, optional
        The relaxation mechanisms, for the code that depends on their number.

    Returns
    -------
    str
        ``o{order}_{dtype}``, then ``_l{mechanisms}`` where given.
    """
    return f"o{order}_{dtype}" + ("" if mechanisms is None else f"_l{int(mechanisms)}")


def namer(suffix: str):
    """A renamer of the Python functions a factory turns into kernels.

    Parameters
    ----------
    suffix : str
        The specialisation's ``tag``.

    Returns
    -------
    callable
        ``named(fn, name)``: ``fn`` renamed ``{name}_{suffix}`` (its Warp key), returned.
    """
    def named(fn, name):
        fn.__name__ = fn.__qualname__ = f"{name}_{suffix}"
        return fn
    return named


def literal(ctype: str):
    """The writer of C++ literals in one precision.

    Parameters
    ----------
    ctype : str
        "float" or "double".

    Returns
    -------
    callable
        ``lit(v)``: the float ``v`` as an exact C++ literal of that type, in parentheses.
    """
    return (lambda v: f"({float(v)!r}f)") if ctype == "float" else (lambda v: f"({float(v)!r})")


@lru_cache(maxsize=None)
def divergence_func(order: int, dtype: str):
    """The divergence of the stored fluxes at node (j, i), a Warp function of ``(fx, fz, j, i)``:

        δ[j, i] = Σ_m β_m (Fx[j, i+m−½] − Fx[j, i−m+½] + Fz[j+m−½, i] − Fz[j−m+½, i]),

    with β_m the staggered first-derivative coefficients of order 2M = ``order``.

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".

    Returns
    -------
    warp.Function
    """
    beta = [float(b) for b in staggered_coefficients(order)]
    M = order // 2
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype))

    def divergence(fx: wp.array2d(dtype=T), fz: wp.array2d(dtype=T), j: int, i: int):
        """δ at node (j, i) from the stored fluxes."""
        r = j + M
        c = i + M
        d = T(0.0)
        for m in range(1, wp.static(M + 1)):
            d += T(wp.static(beta[m - 1])) * (fx[j, c + m - 1] - fx[j, c - m] + fz[r + m - 1, i] - fz[r - m, i])
        return d

    return wp.func(named(divergence, "density_divergence"))


@lru_cache(maxsize=None)
def advance_func(order: int, dtype: str, mechanisms: int):
    """The leapfrog step of node (j, i) with the divergence δ, a Warp function of
    ``(p, q, kt, xi, w, decay, j, i, δ)`` (the module docstring defines Kt, e_l, W_l, η_l):

        ξ_l = η_l + W_l δ,   η_l ← e_l η_l + (1 + e_l) W_l δ   (l = 1..L),
        q[j, i] ← 2 p[j, i] − q[j, i] + Kt[j, i] δ − Σ_l ξ_l.

    Parameters
    ----------
    order : int
        The space order 2M (the ghost width of ``p`` and ``q``).
    dtype : str
        "float32" or "float64".
    mechanisms : int
        Relaxation mechanisms L (0: lossless).

    Returns
    -------
    warp.Function
    """
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))

    def advance(p: wp.array2d(dtype=T), q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T),
                xi: wp.array3d(dtype=T), w: wp.array3d(dtype=T), decay: wp.array(dtype=T), j: int, i: int, d: T):
        """q ← 2p − q + Kt δ − Σ_l ξ_l at node (j, i), the memories η_l advanced."""
        acc = kt[j, i] * d
        for l in range(wp.static(L)):
            eta = xi[l, j, i]
            acc -= eta + w[l, j, i] * d
            xi[l, j, i] = decay[l] * eta + (T(1.0) + decay[l]) * w[l, j, i] * d
        q[j + M, i + M] = T(2.0) * p[j + M, i + M] - q[j + M, i + M] + acc

    return wp.func(named(advance, "density_advance"))


@lru_cache(maxsize=None)
def lossy_add_func(order: int, dtype: str, mechanisms: int):
    """E added to the divergence of node (j, i) after its update, a Warp function of
    ``(q, kt, xi, w, decay, j, i, E)`` (the absorbing strips' and rigid walls' corrections);
    the update is linear in δ, so

        q[j, i] += Kt[j, i] E − Σ_l W_l E,   η_l += (1 + e_l) W_l E.

    Parameters
    ----------
    order : int
        The space order 2M (the ghost width of ``q``).
    dtype : str
        "float32" or "float64".
    mechanisms : int
        Relaxation mechanisms L (0: lossless).

    Returns
    -------
    warp.Function
    """
    M = order // 2
    L = int(mechanisms)
    T = warp_dtype(dtype)
    named = namer(tag(order, dtype, L))

    def _lossy_add(q: wp.array2d(dtype=T), kt: wp.array2d(dtype=T), xi: wp.array3d(dtype=T),
                   w: wp.array3d(dtype=T), decay: wp.array(dtype=T), j: int, i: int, e: T):
        acc = kt[j, i] * e
        for l in range(wp.static(L)):
            v = w[l, j, i] * e
            xi[l, j, i] = xi[l, j, i] + (T(1.0) + decay[l]) * v
            acc -= v
        q[j + M, i + M] = q[j + M, i + M] + acc

    return wp.func(named(_lossy_add, "lossy_add"), module="unique")
