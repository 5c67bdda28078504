"""The variable-density update: p_tt = K ∇·(b ∇p) with K = ρc² at the nodes and b = 1/ρ on faces.

A tile whose density varies (a fluid seabed, sediment layers, objects) keeps the fluxes of
the pressure gradient on the faces between its nodes and updates in two passes per step, each
with its corrections, every one built by its own factory specialised per order and precision
(and number of relaxation mechanisms where the code depends on it):

- ``interior``: pass 1, the fluxes F = B D⁺p on the faces; pass 2, the nodes' divergence
  δ = D⁻F and the leapfrog with the relaxation memories; the folded pass (δ = D⁻(b D⁺ p) as one
  stencil) on rows of constant buoyancy;
- ``strips``: the absorbing strips' faces (ψ) and nodes (ζ), staggered CPML;
- ``walls``: faces narrowed next to rigid bodies and the nodes that read them;
- ``faces``: the fluxes' ghost faces at the tile's sides;
- ``common``: the Warp functions they share (divergence, advance, the lossy addition of a
  correction to a node) and the naming of a specialisation.

D⁻ = −(D⁺)ᵀ, so the operator K·D⁻(B D⁺) is self-adjoint in the 1/K-weighted inner product: the
leapfrog conserves a discrete energy and is stable for Δt below the limit of its largest
eigenvalue; the rigid-wall corrections keep that symmetry.

A step: fluxes, strip faces, rigid-wall faces, ghost faces; then nodes (folded where the
stepper chose), strip nodes, rigid-wall nodes (``TileStepper._prepare_density``). Forms: the
interior passes and the strips have a per-cell Warp kernel (CUDA) and a kernel running a native
C++ loop over rows (CPU); the ghost-face fill and the rigid-wall corrections are Warp kernels
over their (few) faces and nodes, used by both devices.
"""

from dataclasses import dataclass
from functools import lru_cache

import warp as wp

from warpsonar.kernels import ROW_BLOCK
from warpsonar.kernels.density.faces import ghost_face_kernels
from warpsonar.kernels.density.interior import flux_kernels, fold_kernels, folded_coefficients, update_kernels
from warpsonar.kernels.density.strips import psi_kernels, zeta_kernels
from warpsonar.kernels.density.walls import wall_face_kernels, wall_node_kernels


@dataclass(frozen=True)
class DensityKernels:
    """Every kernel of one specialisation (order, precision, relaxation mechanisms).

    The interior passes run over the node rows [row0, row1) they are given: cell forms over
    ``(rows, columns)`` from (row0, col0), row forms over the blocks of ROW_BLOCK rows from row0,
    every column outside [s0, s1). Each factory's docstring states its update.

    Attributes
    ----------
    order, dtype, mechanisms
        The specialisation (``mechanisms`` 0: lossless).
    flux_cell, flux_rows : warp.Kernel
        Pass 1, the fluxes (``flux_kernels``): args ``p, fx, fz, bx, bz, row0, col0, nz1, nx1``
        and ``p, fx, fz, bx, bz, row0, row1, s0, s1, nz1, nx1``.
    update_cell, update_rows : warp.Kernel
        Pass 2, the nodes (``update_kernels``): ``p, q, fx, fz, kt, xi, w, decay, row0, col0,
        nz1, nx1`` and ``p, q, fx, fz, kt, xi, w, decay, row0, row1, s0, s1, nz1, nx1``.
    fold_cell, fold_rows : warp.Kernel
        The folded pass (``fold_kernels``), the columns [c0, c1) folded and the others from the
        fluxes: ``fold_cell`` over ``(rows, nx1)`` (``p, q, fx, fz, kt, xi, w, decay, bxr, bzr,
        row0, c0, c1, nz1, nx1``), ``fold_rows`` over blocks (``…, bzr, row0, row1, c0, c1, nz1,
        nx1``); bxr, bzr: B_x, B_z per node row.
    ghost_faces : warp.Kernel
        Over ``(M, o1 - o0)`` for one side (``fx, fz, side, sign, nz1, nx1, o0``;
        ``ghost_face_kernels``).
    psi_x, psi_z, zeta_x, zeta_z : warp.Kernel
        The absorbing strips' faces (ψ) and nodes (ζ), the CUDA form, over the strip's faces or
        nodes (``psi_kernels``, ``zeta_kernels``).
    psi_x_rows, psi_z_rows, zeta_x_rows, zeta_z_rows : warp.Kernel
        The same as one native loop over the strip's rows [o0, o1) (x) or all of it (z),
        launched over 1 (the CPU form).
    wall_faces, wall_nodes : warp.Kernel
        Rigid walls: over the listed faces, and over the listed nodes (``wall_face_kernels``,
        ``wall_node_kernels``).
    block : int
        Rows per block of the row forms (``ROW_BLOCK``).
    """

    order: int
    dtype: str
    mechanisms: int
    flux_cell: wp.Kernel
    flux_rows: wp.Kernel
    update_cell: wp.Kernel
    update_rows: wp.Kernel
    fold_cell: wp.Kernel
    fold_rows: wp.Kernel
    ghost_faces: wp.Kernel
    psi_x: wp.Kernel
    psi_z: wp.Kernel
    zeta_x: wp.Kernel
    zeta_z: wp.Kernel
    wall_faces: wp.Kernel
    wall_nodes: wp.Kernel
    psi_x_rows: wp.Kernel
    psi_z_rows: wp.Kernel
    zeta_x_rows: wp.Kernel
    zeta_z_rows: wp.Kernel
    block: int = ROW_BLOCK

    def all(self) -> tuple:
        """Every kernel, to load on the device before any worker launches one."""
        return (self.flux_cell, self.flux_rows, self.update_cell, self.update_rows, self.fold_cell, self.fold_rows,
                self.ghost_faces,
                self.psi_x, self.psi_z, self.zeta_x, self.zeta_z, self.wall_faces, self.wall_nodes,
                self.psi_x_rows, self.psi_z_rows, self.zeta_x_rows, self.zeta_z_rows)


@lru_cache(maxsize=None)
def density_kernels(order: int, dtype: str = "float32", mechanisms: int = 0) -> DensityKernels:
    """The variable-density kernels of one specialisation (built once per process):

        pass 1:  F = B D⁺p on the faces
        pass 2:  q ← 2p − q + Kt D⁻F − Σ_l ξ_l on the nodes

    with their absorbing-strip, rigid-wall and ghost-face corrections (the module docstring).

    Parameters
    ----------
    order : int
        The space order 2M.
    dtype : str
        "float32" or "float64".
    mechanisms : int
        Relaxation mechanisms L (0: lossless). The kernels that do not depend on L are shared
        by every L.

    Returns
    -------
    DensityKernels
    """
    L = int(mechanisms)
    return DensityKernels(order=order, dtype=dtype, mechanisms=L,
                          **flux_kernels(order, dtype), **update_kernels(order, dtype, L),
                          **fold_kernels(order, dtype, L), **ghost_face_kernels(order, dtype),
                          **psi_kernels(order, dtype), **zeta_kernels(order, dtype, L),
                          **wall_face_kernels(order, dtype), **wall_node_kernels(order, dtype, L))


__all__ = ["DensityKernels", "density_kernels", "folded_coefficients"]
