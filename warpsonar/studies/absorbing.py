"""Numerical studies built on the solver: how well an absorbing layer absorbs.

``absorbing_reflection`` measures an absorbing layer the way the literature does: a run
in a small domain closed by absorbing sides is compared with a reference run in a domain so
large that nothing its sides reflect reaches the receiver within the window; the gated
difference, normalised by the reference's peak, is the layer's reflection level in dB.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warpsonar.scene import (AbsorbingLayer, Boundary, Domain, GridSpec, OutputSpec, PointSource, Receiver, Scene,
                             TimeSpec, Water)
from warpsonar.scene.signals import Ricker


@dataclass(frozen=True)
class ReflectionMeasurement:
    """The reflection level of an absorbing layer in one geometry."""

    geometry: str                 # "normal", "grazing" or "corner"
    cells: int
    order: int
    ppw: float                    # nodes per wavelength at the Ricker's peak frequency
    incidence_deg: float          # angle of the specular path from the layer's normal
    level_db: float               # 20 log10(max |p − p_ref| / max |p_ref|) over the window
    steps: int


def _scene(x, z, boundary, src, rec, h, order, courant, duration, signal, dtype, c):
    return Scene(domain=Domain(x=x, z=z), water=Water(c), boundary=boundary,
                 sources=(PointSource(src, signal, "source"),), receivers=(Receiver(rec, "receiver"),),
                 grid=GridSpec(dx=h, order=order, courant=courant, dtype=dtype), time=TimeSpec(duration),
                 output=OutputSpec())


def absorbing_reflection(geometry: str = "normal", cells: int = 20, order: int = 4, ppw: float = 15.0,
                         frequency: float = 75e3, c: float = 1500.0, courant: float = 0.5,
                         layer: AbsorbingLayer | None = None, dtype: str = "float64",
                         device: str = "cpu") -> ReflectionMeasurement:
    """Reflection level (dB) of ``cells``-thick absorbing layers at a Ricker's peak ``frequency``.

    Geometries (h = λ / ``ppw``; the source and the receiver 10 cells from the layers):
    ``"normal"``: all four sides absorbing, the receiver between the source and the right layer
    (normal incidence); ``"grazing"``: all four sides absorbing, source and receiver 80 cells
    apart along the top layer (the specular path meets it 76° from its normal);
    ``"corner"``: the top side pressure-release (a sea surface), the others absorbing, the
    source and receiver near the top-left corner, so that the surface meets a layer. The
    reference run is the same scene with every absorbing side out of reach.

    Parameters
    ----------
    geometry
        ``"normal"``, ``"grazing"`` or ``"corner"``.
    cells
        The layers' thickness in cells.
    order
        The stencil order.
    ppw
        Points per wavelength at the peak frequency: h = λ / ppw.
    frequency
        The Ricker's peak frequency (Hz).
    c
        Sound speed (m/s).
    courant
        As for ``GridSpec``.
    layer
        The layers' other settings (default ``AbsorbingLayer()``); its ``cells`` is replaced.
    dtype
        The runs' precision.
    device
        The Warp device.

    Raises
    ------
    ValueError
        For an unknown geometry.
    """
    from warpsonar.solver.simulation import Simulation

    lam = c / frequency
    h = lam / ppw
    signal = Ricker(frequency)
    layer = layer or AbsorbingLayer()
    layer = AbsorbingLayer(cells=cells, reflection=layer.reflection, kappa_max=layer.kappa_max,
                           power=layer.power, alpha_frequency=layer.alpha_frequency)
    top = "absorbing"
    if geometry == "normal":
        wx = wz = 30 * h
        src, rec = (0.0, 0.0), (wx - 10 * h, 0.0)
        angle = 0.0
    elif geometry == "grazing":
        wx, wz = 50 * h, 30 * h
        src, rec = (-wx + 10 * h, -wz + 10 * h), (wx - 10 * h, -wz + 10 * h)
        angle = math.degrees(math.atan2(0.5 * (rec[0] - src[0]), 10 * h))
    elif geometry == "corner":
        wx = wz = 30 * h
        top = "pressure-release"
        src, rec = (-wx + 10 * h, -wz + 12 * h), (-wx + 20 * h, -wz + 4 * h)
        angle = 45.0
    else:
        raise ValueError(f"geometry = '{geometry}' is not one of 'normal', 'grazing', 'corner'")
    dist = math.hypot(rec[0] - src[0], rec[1] - src[1])
    # the window: the pulse, the direct path and a return trip through both layers' depth
    duration = signal.support[1] + (dist + 2 * (cells + 20) * h) / c + 3 / frequency
    test = _scene((-wx, wx), (-wz, wz), Boundary(top=top, bottom="absorbing", left="absorbing",
                                                 right="absorbing", absorbing=layer),
                  src, rec, h, order, courant, duration, signal, dtype, c)
    # reference: the same top side (a surface stays where it is), every other side out of reach
    big = math.ceil((0.5 * c * duration + dist + 5 * lam) / h) * h + wx
    ref_z = (-wz, big) if top == "pressure-release" else (-big, big)
    ref = _scene((-big, big), ref_z, Boundary(top="pressure-release" if top == "pressure-release" else "rigid",
                                               bottom="rigid", left="rigid", right="rigid"),
                 src, rec, h, order, courant, duration, signal, dtype, c)
    traces = []
    for sc in (test, ref):
        sim = Simulation(sc, device=device)
        try:
            traces.append(sim.run(progress=False).receiver_pressure[0])
            steps = sim.steps
        finally:
            sim.close()
    n = min(len(traces[0]), len(traces[1]))
    diff = np.max(np.abs(traces[0][:n] - traces[1][:n])) / np.max(np.abs(traces[1][:n]))
    return ReflectionMeasurement(geometry=geometry, cells=cells, order=order, ppw=ppw, incidence_deg=angle,
                                 level_db=float(20 * np.log10(diff)), steps=steps)
