"""Absorbing-layer profiles: the convolutional PML (CPML) of the pressure form (numpy only).

Outside each absorbing side of the domain the tile carries a layer of N cells in which the
coordinate normal to the side is complex-stretched (Bérenger 1994; Kuzuoglu & Mittra 1996;
Roden & Gedney 2000; Komatitsch & Martin 2007):

    ∂/∂x̃ = (1/s_x) ∂/∂x,     s_x = κ(u) + d(u) / (α(u) + iω),

with u the depth into the layer (0 at its inner edge, L = N h at its outer edge) and

    d(u) = d₀ (u/L)^p,   d₀ = −(p + 1) c_max ln R₀ / (2 L),
    κ(u) = 1 + (κ_max − 1)(u/L)^p,
    α(u) = α_max (1 − u/L).

In time, multiplying by 1/s_x is f/κ plus a convolution with −(d/κ²) e^{−(d/κ + α) t}, which
the recursive update ψⁿ = b ψⁿ⁻¹ + a fⁿ computes exactly for piecewise-constant f, with

    b = exp(−(d/κ + α) Δt),      a = d (b − 1) / (κ (d + κ α)).

For the pressure form p_tt = c² (∂x̃² + ∂z̃²) p this gives, per stretched axis (Pasalic &
McGarry 2010, with κ):

    ψ ← b ψ + a ∂x p                          (memory of the first derivative)
    g = (1/κ) ∂²x p − (κ'/κ²) ∂x p + ∂x ψ     (= ∂x((1/κ) ∂x p + ψ))
    ζ ← b ζ + a g                             (memory of the second derivative)
    ∂x̃² p = g / κ + ζ

The profiles below are evaluated at the layer's nodes k = 1..N (k = 0, the domain's edge, has
d = 0, κ = 1, κ' = 0 and is an ordinary interior node).

A variable-density tile, p_tt = K ∇·(b ∇p) with b = 1/ρ, keeps its fluxes F = b ∂x p on the
faces between nodes, and the stretching applies to each of the two first derivatives — the
staggered CPML of Komatitsch & Martin (2007), with no κ' term and no assumption on how b varies:

    ψ ← b ψ + a D⁺p,    F = b_face ((1/κ) D⁺p + ψ)          (at the faces, u = (k − ½) h)
    ζ ← b ζ + a D⁻F,    ∂x̃(b ∂x̃ p) = (1/κ) D⁻F + ζ          (at the nodes)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LayerProfile:
    """Per-node CPML coefficients of one side, ordered from the inner edge outwards."""

    cells: int
    inv_kappa: np.ndarray       # 1/κ
    dkappa: np.ndarray          # κ'/κ² along the tile's axis (signed: + x or + z direction)
    a: np.ndarray
    b: np.ndarray
    d0: float
    alpha_max: float


def layer_profile(cells: int, h: float, dt: float, c_max: float, reflection: float,
                  kappa_max: float, power: float, alpha_max: float, outward: int,
                  at: str = "nodes") -> LayerProfile:
    """Coefficients at nodes k = 1..cells of a layer of ``cells`` cells of width ``h``
    (``at = "faces"``: at the faces between them, u = (k − ½) h, k = 1..cells, where the
    variable-density operator's fluxes live; κ' is not used there).

    ``outward`` is +1 when the layer lies towards + x (or + z) of the domain (right, bottom)
    and −1 when it lies towards − x (left, top); it sets the sign of κ' along the axis.
    """
    if at not in ("nodes", "faces"):
        raise ValueError(f"at = {at!r} must be 'nodes' or 'faces'")
    L = cells * h
    k = np.arange(1, cells + 1) - (0.5 if at == "faces" else 0.0)
    u = k * h / L                                          # u/L at the layer nodes (or faces)
    d0 = -(power + 1) * c_max * math.log(reflection) / (2 * L)
    d = d0 * u ** power
    kappa = 1 + (kappa_max - 1) * u ** power
    dkappa_du = (kappa_max - 1) * power * u ** (power - 1) / L
    alpha = alpha_max * (1 - u)
    b = np.exp(-(d / kappa + alpha) * dt)
    denom = kappa * (d + kappa * alpha)
    a = np.where(denom > 0, d * (b - 1) / np.where(denom > 0, denom, 1.0), 0.0)
    return LayerProfile(cells=cells, inv_kappa=1 / kappa, dkappa=outward * dkappa_du / kappa ** 2,
                        a=a, b=b, d0=d0, alpha_max=alpha_max)


def default_cells(ppw: float) -> int:
    """One wavelength at the scene's highest frequency, and never fewer than 10 cells."""
    return max(10, int(math.ceil(ppw)))
