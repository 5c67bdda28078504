"""The discrete energy that the leapfrog conserves on a closed tile (numpy only, on the host).

For pⁿ⁺¹ − 2pⁿ + pⁿ⁻¹ = Δt² A pⁿ with A self-adjoint and negative semi-definite in a weighted
inner product ⟨u, v⟩ = Σ w u v / κ, the quantity

    E^{n+½} = ½ ⟨(pⁿ⁺¹ − pⁿ)/Δt, (pⁿ⁺¹ − pⁿ)/Δt⟩ − ½ ⟨pⁿ⁺¹, A pⁿ⟩

is exactly constant (it is positive below the CFL limit). warpsonar's two operators:

* constant density, A = c² L with L the central Laplacian of order 2M: κ = c²;
* variable density, A = K D⁻(B D⁺): κ = K, and ⟨pⁿ⁺¹, A pⁿ⟩ = −Σ_faces B (G pⁿ⁺¹)(G pⁿ) with G
  the staggered gradient (narrowed next to rigid bodies, kernels/density/walls.py).

A tile of time order 4 adds the modified-equation correction C pⁿ (kernels/correction.py) to the
update; C/κ is symmetric, so the same E with ⟨pⁿ⁺¹, (A + C/Δt²) pⁿ⟩ is conserved (the term
``correction_energy`` adds).

w = ½ on the nodes of rigid sides (the trapezoid rule: the even mirror makes A symmetric with
these weights), and on the faces that lie along a rigid side; 1 elsewhere; nodes held at
p = 0 do not count. Sides must be pressure release
or rigid: absorbing layers remove energy by design, so a tile with any is refused.
"""

from __future__ import annotations

import numpy as np

from warpsonar.grid.sides import trapezoid_weights
from warpsonar.grid.stencils import d2_coefficients, staggered_coefficients


def _mirrored(p: np.ndarray, m: int, signs) -> np.ndarray:
    """p with m ghost nodes on each side: σ = −1 odd mirror, +1 even (top, bottom, left, right)."""
    nz1, nx1 = p.shape
    P = np.zeros((nz1 + 2 * m, nx1 + 2 * m))
    P[m:-m, m:-m] = p
    st, sb, sl, sr = signs
    for k in range(1, m + 1):
        P[m - k, m:-m] = st * p[k]
        P[m + nz1 - 1 + k, m:-m] = sb * p[nz1 - 1 - k]
        P[m:-m, m - k] = sl * p[:, k]
        P[m:-m, m + nx1 - 1 + k] = sr * p[:, nx1 - 1 - k]
    return P


def laplacian(p: np.ndarray, order: int, spacing: tuple[float, float], signs) -> np.ndarray:
    """The central Laplacian of a node array with mirrored sides, as kernels/update.py.

    Parameters
    ----------
    p : ndarray
        [nz + 1, nx + 1] the values at the nodes.
    order : int
        The stencil's order 2M.
    spacing : tuple of float
        (Δx, Δz) in m.
    signs
        σ of the top, bottom, left and right sides (−1 odd mirror, +1 even).

    Returns
    -------
    ndarray
        L p at the nodes.
    """
    a = d2_coefficients(order)
    m = order // 2
    P = _mirrored(p, m, signs)
    nz1, nx1 = p.shape
    c = P[m:-m, m:-m]
    lx = a[0] * c + sum(a[k] * (P[m:-m, m + k:m + k + nx1] + P[m:-m, m - k:m - k + nx1]) for k in range(1, m + 1))
    lz = a[0] * c + sum(a[k] * (P[m + k:m + k + nz1, m:-m] + P[m - k:m - k + nz1, m:-m]) for k in range(1, m + 1))
    return lx / spacing[0] ** 2 + lz / spacing[1] ** 2


def staggered_gradient(p: np.ndarray, order: int, signs, x_reach=None, z_reach=None):
    """The staggered gradient on the interior faces, raw differences Σ β_m (…) (no 1/h).

    Parameters
    ----------
    p : ndarray
        [nz + 1, nx + 1] the values at the nodes.
    order : int
        The stencil's order 2M.
    signs
        σ of the top, bottom, left and right sides.
    x_reach, z_reach : ndarray, optional
        Each face's stencil half-width (narrowed next to rigid bodies); default: M everywhere.

    Returns
    -------
    tuple of ndarray
        (G_x p [nz + 1, nx], G_z p [nz, nx + 1]).
    """
    M = order // 2
    P = _mirrored(p, M, signs)
    nz1, nx1 = p.shape
    gx = np.zeros((nz1, nx1 - 1))
    gz = np.zeros((nz1 - 1, nx1))
    for reach in range(1, M + 1):
        if reach < M and x_reach is None:
            continue
        beta = staggered_coefficients(2 * reach)
        cx = sum(b * (P[M:-M, M + m:M + m + nx1 - 1] - P[M:-M, M - m + 1:M - m + nx1]) for m, b in enumerate(beta, 1))
        cz = sum(b * (P[M + m:M + m + nz1 - 1, M:-M] - P[M - m + 1:M - m + nz1, M:-M]) for m, b in enumerate(beta, 1))
        if x_reach is None:
            gx, gz = cx, cz
        else:
            gx = np.where(x_reach == reach, cx, gx)
            gz = np.where(z_reach == reach, cz, gz)
    return gx, gz


def _weights(shape, signs) -> np.ndarray:
    w = np.ones(shape)
    for axis_slice, s in ((np.s_[0, :], signs[0]), (np.s_[-1, :], signs[1]), (np.s_[:, 0], signs[2]),
                          (np.s_[:, -1], signs[3])):
        if s > 0:
            w[axis_slice] *= 0.5
        else:
            w[axis_slice] = 0.0
    return w


def _side_weights(shape, signs) -> tuple[np.ndarray, np.ndarray]:
    """(per row, per column) ½ on the node rows and columns of rigid sides (σ > 0), else 1:
    the trapezoid weights of the faces that lie along such a side."""
    nz1, nx1 = shape
    return trapezoid_weights(nz1, signs[0], signs[1]), trapezoid_weights(nx1, signs[2], signs[3])


def _correction_laplacian(u: np.ndarray, inv, signs, order: int) -> np.ndarray:
    """The correction's Laplacian (kernels/correction.py) of a node array, mirrored beyond the
    sides with ``signs`` (0: zero beyond; the correction reads only odd sides' images)."""
    a = d2_coefficients(order)
    R = len(a) - 1
    U = _mirrored(u, R, signs)
    nz1, nx1 = u.shape
    at = lambda dj, di: U[R + dj:R + dj + nz1, R + di:R + di + nx1]
    lx = a[0] * u + sum(a[m] * (at(0, m) + at(0, -m)) for m in range(1, R + 1))
    lz = a[0] * u + sum(a[m] * (at(m, 0) + at(-m, 0)) for m in range(1, R + 1))
    return inv[0] * lx + inv[1] * lz


def correction_energy(stepper, a: np.ndarray, b: np.ndarray, kt: np.ndarray) -> float:
    """The time correction's part of −⟨pⁿ⁺¹, A pⁿ⟩: −Σ b C(a)/Kt, the correction
    C(a) = tg Δ(tc Δ a) recomputed from the stepper's tables.

    Parameters
    ----------
    stepper : TileStepper
        A tile's device state (time order 4; any other gives 0).
    a, b : ndarray
        pⁿ and pⁿ⁺¹ at the tile's nodes.
    kt : ndarray
        Kt = Δt² K per node (W included on several tiles).

    Returns
    -------
    float
    """
    cp = getattr(stepper, "_corr", None)
    if cp is None:
        return 0.0
    inv = [float(v) for v in cp.inv]
    sg = stepper._sign_list
    lap = lambda u: _correction_laplacian(u, inv, sg, cp.order)
    corr = cp.tg * lap(cp.tc * lap(a))
    on = cp.tg != 0
    return float(-np.sum(b[on] * corr[on] / kt[on]))


def discrete_energy(sim) -> float:
    """The discrete energy E^{n+½} that the leapfrog conserves, in the current state.

    The sums of the module docstring times each tile's cell area Δx Δz; on several tiles the
    bands are recomputed from the unknowns through the interface's fill maps.

    Parameters
    ----------
    sim : Simulation or TileStepper
        One tile or several coupled ones.

    Returns
    -------
    float
        E^{n+½}.

    Raises
    ------
    ValueError
        Absorbing layers or a lossy medium (the energy is not conserved), or one tile of
        several on its own.
    """
    if not hasattr(sim, "steppers"):
        return _tile_energy(sim)
    if sim.coupling is None:
        return _tile_energy(sim.steppers[0])
    return _coupled_energy(sim)


def _tile_energy(stepper) -> float:
    if stepper.strips:
        raise ValueError("the discrete energy is conserved only on a closed tile: this one has absorbing layers")
    t = stepper.tile
    signs = stepper._sign_list
    if any(s == 0 for s in signs):
        raise ValueError("the discrete energy of one tile of several is not conserved on its own")
    a, b = stepper.pressure_previous(), stepper.pressure()
    dt = stepper.dt
    w = _weights(t.shape, signs)
    med = stepper.medium
    if med is None:
        c2 = stepper.k2_field.numpy().astype(float) / dt ** 2 if not stepper.uniform else float(stepper.k2) / dt ** 2
        kin = np.sum(w * (b - a) ** 2 / c2) / dt ** 2
        pot = -np.sum(w * b * laplacian(a, t.order, t.spacing, signs))
        return 0.5 * t.dx * t.dz * (kin + pot)
    if med.mechanisms:
        raise ValueError("a lossy medium dissipates energy: the discrete energy is not conserved")
    K = med.k_unrelaxed
    live = K > 0
    kin = np.sum(np.where(live, w * (b - a) ** 2 / np.where(live, K, 1.0), 0.0)) / dt ** 2
    ga = staggered_gradient(a, t.order, signs, med.x_reach, med.z_reach)
    gb = staggered_gradient(b, t.order, signs, med.x_reach, med.z_reach)
    wrow, wcol = _side_weights(t.shape, signs)     # faces along a rigid side: half weight, as its nodes
    pot = (np.sum(wrow[:, None] * med.bx / t.dx ** 2 * ga[0] * gb[0])
           + np.sum(wcol[None, :] * med.bz / t.dz ** 2 * ga[1] * gb[1]))
    return 0.5 * t.dx * t.dz * (kin + pot + correction_energy(stepper, a, b, K * dt ** 2))


def _coupled_energy(ts) -> float:
    """E^{n+½} of several closed, lossless coupled tiles: Σ_tiles h² [Σ_unknowns (Δp)²/Kt + Σ_faces B (G ũⁿ⁺¹)(G ũⁿ)], the bands recomputed
    from the unknowns through the interface's fill maps (interface.py), Kt and B carrying the
    interface's node and face weights."""
    cp = ts.coupling
    fields = []
    for st in ts.steppers:
        if st.strips:
            raise ValueError("the discrete energy is conserved only on closed tiles: this layout has absorbing layers")
        M = st.tile.halo
        lv = [np.zeros(st.tile.padded_shape), np.zeros(st.tile.padded_shape)]
        lv[0][M:-M, M:-M], lv[1][M:-M, M:-M] = st.pressure_previous(), st.pressure()
        fields.append(lv)
    n = len(ts.steppers)
    for lev in (0, 1):
        bufs = [np.zeros(shape) for shape in cp.buffers]
        arr = lambda k: fields[k][lev] if k < n else bufs[k - n]
        for g in cp.fills:                           # in order: buffers first, then the bands
            src = arr(g.source)
            cs = np.concatenate([[0.0], np.cumsum(g.weights * src[g.src_rows, g.src_cols])])
            arr(g.target)[g.rows, g.cols] = cs[g.ptr[1:]] - cs[g.ptr[:-1]]
    e = 0.0
    for k, (st, fa) in enumerate(zip(ts.steppers, cp.factors)):
        t, M = st.tile, st.tile.halo
        a, b = fields[k][0][M:-M, M:-M], fields[k][1][M:-M, M:-M]
        kt = st.kt.numpy()
        sg = st._sign_list
        # rigid sides (tiles of one spacing and order only): the trapezoid's ½ on their nodes and
        # on the faces along them, as discrete_energy
        wrow, wcol = _side_weights(t.shape, sg)
        wn = wrow[:, None] * wcol[None, :]
        live = np.broadcast_to(np.asarray(fa.node)[:, None] if np.ndim(fa.node) == 1 else fa.node, kt.shape) > 0
        kin = np.sum((wn * (b - a) ** 2 / np.where(kt > 0, kt, 1.0))[live])
        signs = [s if s != 0 else 1.0 for s in sg]      # interface sides: read only by faces not counted
        ga, gb = staggered_gradient(a, t.order, signs), staggered_gradient(b, t.order, signs)
        zc = fa.z_count[:, None] if fa.z_count is not None else 1.0    # a copy edge's faces: counted once
        pot = (np.sum(wrow[:, None] * st.medium.bx / t.dx ** 2 * ga[0] * gb[0])
               + np.sum(zc * wcol[None, :] * st.medium.bz / t.dz ** 2 * ga[1] * gb[1]))
        e += t.dx * t.dz * (kin + pot + correction_energy(st, a, b, kt))
    return 0.5 * e


#: Former name of ``discrete_energy`` for several tiles.
tiled_energy = discrete_energy
