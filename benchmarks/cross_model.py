"""Cross-model comparison: warpsonar beside RAM, an exact wavenumber integral and normal modes.

The Pekeris waveguide with a lossy bottom (range-independent): 100 m of water (1500 m/s,
1000 kg/m³) under a pressure-release surface, over a fluid half-space of 1700 m/s,
1500 kg/m³ and 0.5 dB per wavelength; a 150 Hz CW (λ = 10 m) from a line source 30 m deep;
receivers at 20, 50 and 80 m depth from 100 to 900 m range (10–90 λ, 1–9 water depths).

warpsonar runs it in 2-D (a line source), by its Python API, with absorbing sides and bottom;
the steady state of the last periods of each trace over the source's gives the complex
pressure per unit source spectrum (``warpsonar.processing.steady_state``), and the
transmission loss is re the 2-D free field 1 m from the source
(``warpsonar.processing.line_source_reference``). The references, at the same points and in
the same normalisation:

* ``exact``: ``warpsonar.studies.exact.fluid_bottom_2d_freq``, the wavenumber integral (all of
  the spectrum: trapped modes, leaky modes, branch cut);
* ``modes``: ``pekeris_line_source``, the trapped modes alone (no continuous spectrum);
* ``RAM line``: ``warpsonar.studies.ram.ram_field(geometry="line")``, RAM (pyram) in plane
  geometry with the line source's self-starter;
* ``RAM point, summed``: RAM's own point source (cylindrical geometry) superposed along the
  line, ∫ p(√(x² + y²)) dy (``line_source_from_point``);
* ``RAM point, naive``: RAM's point source times √(2πr/k₀) e^{iπ/4}, the far-field conversion
  that ignores each mode's own 1/√kₙ: what not to do.

Statistics are of |ΔTL| over every receiver, and "away from nulls": where the reference's TL
is less than 6 dB above its running mean over ±5 λ of range. Deep nulls (the reference's TL
10 dB or more above that mean, local maxima along range) are located to a fraction of a
sample by a parabola, and the nearest null of the model's TL is compared. At full size,
vertical arrays through the water column at 300, 500, 700 and 900 m give each mode's
amplitude (the least-squares fit of the exact mode shapes to the field); the slopes of its
phase and log-amplitude over range, the run's minus the exact field's, are the errors of the
modes' wavenumbers and attenuations, set beside what the scheme's dispersion relation predicts
for the water part of each mode.

The ASA wedge (Jensen & Ferla 1990, range-dependent) follows: warpsonar's line source parallel
to the apex against RAM in the same plane geometry, at two depth steps of RAM. Last, a downslope
case with a sound-speed profile: a mixed layer over a thermocline (``DOWNSLOPE``), the bottom
deepening from 100 to 300 m over 4 km, 40 Hz, against RAM in plane geometry with the same c(z),
RAM itself converged first (its depth step, range step and number of Padé terms each changed).

usage: python benchmarks/cross_model.py [--quick] [--threads 2] [--out benchmarks/results/cross_model.md]
                                        [--png docs/comparison_pekeris.png]
                                        [--wedge-png docs/comparison_wedge.png]
                                        [--downslope-png docs/comparison_downslope.png]
                                        [--only downslope]

--quick: 10 PPW, courant 0.5, receivers 100–400 m, no modal analysis, the downslope case to
2 km (seconds; the CI test tests/validation/test_cross_model.py runs it). Full size: 15 and
30 PPW at courant 0.5 and 0.25, order 4, the wedge and the downslope case at 15 and 30 PPW.
``--only downslope`` runs the downslope case alone.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsonar.processing import line_source_reference, steady_state, transmission_loss  # noqa: E402
from warpsonar.scene import (AbsorbingLayer, Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource,  # noqa: E402
                             Receiver, Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed, ProfileSeabed  # noqa: E402
from warpsonar.scene.signals import CW  # noqa: E402
from warpsonar.solver.simulation import Simulation  # noqa: E402
from warpsonar.studies import exact  # noqa: E402

# ------------------------------------------------------------------------------ the case
F = 150.0                        # Hz
C1, RHO1 = 1500.0, 1000.0        # water
C2, RHO2, ATT = 1700.0, 1500.0, 0.5   # bottom: m/s, kg/m³, dB per wavelength
DEPTH = 100.0                    # m
ZS = 30.0                        # m, source depth
DEPTHS = (20.0, 50.0, 80.0)      # m, receiver depths
LAM = C1 / F                     # 10 m
SEDIMENT = 60.0                  # m of bottom inside the domain, above its absorbing layer
MARGIN = 6 * LAM                 # m between the last receiver (or the source) and a side layer
SPACING = 2.5                    # m between receivers along range
VERTICAL = (300.0, 500.0, 700.0, 900.0)   # m, ranges of the vertical arrays (full size)
DZ_VERTICAL = 0.5                # m between their elements, through the water column
RAMP = 4.0                       # cycles of the CW's rise
PERIODS = 10                     # periods of the steady-state window
NULL_WINDOW = 5 * LAM            # m, half-width of the running mean of TL
NEAR_NULL_DB = 6.0               # dB above the running mean: "near a null"
DEEP_NULL_DB = 10.0              # dB above it: a deep null

SIZES = {
    "quick": dict(ranges=(100.0, 400.0), runs=((10, 0.5),), modal=False, duration=0.75, wedge=(10,),
                  downslope=(10,)),
    "full": dict(ranges=(100.0, 900.0), runs=((15, 0.5), (15, 0.25), (30, 0.5), (30, 0.25)), modal=True,
                 duration=1.5, wedge=(15, 30), downslope=(15, 30)),
}


def scene(ppw: float, courant: float, ranges, duration: float, modal: bool) -> Scene:
    """The Pekeris case as a warpsonar scene at ``ppw`` points per water wavelength."""
    h = LAM / ppw
    x_end = ranges[1] + MARGIN
    receivers = [Receiver((float(x), z), f"z{z:g}_x{x:g}")
                 for z in DEPTHS for x in np.arange(ranges[0], ranges[1] + SPACING / 2, SPACING)]
    if modal:
        receivers += [Receiver((x, float(z)), f"v{x:g}_z{z:g}")
                      for x in VERTICAL for z in np.arange(DZ_VERTICAL, DEPTH - DZ_VERTICAL / 2, DZ_VERTICAL)]
    return Scene(domain=Domain(x=(-MARGIN, x_end), z=(0.0, DEPTH + SEDIMENT)), water=Water(C1, RHO1),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing",
                                   absorbing=AbsorbingLayer(cells=int(round(2 * ppw)))),
                 seabed=SeabedSpec(FlatSeabed(DEPTH), kind="fluid", sediment=Fluid(C2, RHO2, ATT)),
                 sources=(PointSource((0.0, ZS), CW(F, ramp=RAMP), "tx"),), receivers=tuple(receivers),
                 grid=GridSpec(dx=h, order=4, courant=courant, interpolation="cubic"), time=TimeSpec(duration),
                 output=OutputSpec())


@dataclass
class Run:
    ppw: float
    courant: float
    pressure: np.ndarray          # [n_receivers] complex, per unit source spectrum
    positions: np.ndarray         # [n_receivers, 2]
    names: tuple
    steps: int
    cells: int
    seconds: float
    dt: float


def cw_run(sc: Scene, frequency: float, ppw: float, courant: float, threads) -> Run:
    """Run ``sc`` and return each receiver's steady pressure at ``frequency`` per unit source
    spectrum (the last ``PERIODS`` periods of the trace over the same of the source signal)."""
    sim = Simulation(sc, threads=threads)
    try:
        t0 = time.perf_counter()
        res = sim.run(progress=False)
        seconds = time.perf_counter() - t0
    finally:
        sim.close()
    fs = 1.0 / res.summary.dt
    P = steady_state(res.receiver_pressure, fs, frequency, periods=PERIODS)
    S = steady_state(res.source_signal[0], fs, frequency, periods=PERIODS)
    return Run(ppw, courant, P / S, res.receiver_positions, res.receiver_names, res.summary.steps,
               res.tile.cells, seconds, res.summary.dt)


def run_warpsonar(ppw, courant, size, threads) -> Run:
    sc = scene(ppw, courant, size["ranges"], size["duration"], size["modal"])
    return cw_run(sc, F, ppw, courant, threads)


# ------------------------------------------------------------------------------ references
def references(x, z, modal_points=None) -> dict:
    """Every reference at the points (x, z): complex pressure per unit source spectrum."""
    from warpsonar.studies.ram import line_source_from_point, ram_field

    out = {"exact": exact.fluid_bottom_2d_freq(F, x, ZS, z, DEPTH, C1, RHO1, C2, RHO2, ATT),
           "modes": exact.pekeris_line_source(F, x, ZS, z, DEPTH, C1, RHO1, C2, RHO2, ATT)}
    seabed = dict(bathymetry=DEPTH, bottom_speed=C2, bottom_density=RHO2, bottom_attenuation=ATT,
                  dz=LAM / 500, dr=LAM / 4, max_depth=DEPTH + 50.0)
    line = ram_field(F, ZS, float(x.max()) + 10.0, geometry="line", **seabed)
    out["RAM line"] = line.at(x, z)
    y_max = 300 * LAM
    point = ram_field(F, ZS, float(np.hypot(x.max(), y_max)) + 10.0, **seabed)
    out["RAM point, summed"] = line_source_from_point(point.at, x, z, y_max=y_max, dy=LAM / 20)
    out["RAM point, naive"] = point.at(x, z) * np.sqrt(2 * np.pi * x / point.k0) * np.exp(0.25j * np.pi)
    if modal_points is not None:
        xm, zm = modal_points
        out["exact, vertical"] = exact.fluid_bottom_2d_freq(F, xm, ZS, zm, DEPTH, C1, RHO1, C2, RHO2, ATT)
    return out


# ------------------------------------------------------------------------------ statistics
def tl(p) -> np.ndarray:
    return transmission_loss(p, line_source_reference(F, C1))


def running_mean(values: np.ndarray, x: np.ndarray, half: float) -> np.ndarray:
    return np.array([values[np.abs(x - xi) <= half].mean() for xi in x])


def near_nulls(tl_ref: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Where the reference's TL (one depth, along x) is NEAR_NULL_DB above its running mean."""
    return tl_ref - running_mean(tl_ref, x, NULL_WINDOW) >= NEAR_NULL_DB


def deep_nulls(tl_row: np.ndarray, x: np.ndarray, threshold: float | None = DEEP_NULL_DB) -> np.ndarray:
    """Ranges of the local maxima of TL, refined by a parabola; with ``threshold``, only those
    that far above the running mean."""
    above = tl_row - running_mean(tl_row, x, NULL_WINDOW)
    i = np.nonzero((tl_row[1:-1] > tl_row[:-2]) & (tl_row[1:-1] >= tl_row[2:]))[0] + 1
    if threshold is not None:
        i = i[above[i] >= threshold]
    a, b, c = tl_row[i - 1], tl_row[i], tl_row[i + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    return x[i] + shift * (x[1] - x[0])


def compare(p, ref, x_rows, mask_rows) -> dict:
    """|ΔTL| statistics of p against ref: all points, away from nulls; null positions."""
    d = np.abs(tl(p) - tl(ref))
    away = ~mask_rows
    shifts = []
    for row_p, row_r, x in zip(tl(p), tl(ref), x_rows):
        model = deep_nulls(row_p, x, threshold=None)
        for xn in deep_nulls(row_r, x):
            if model.size:
                shifts.append(np.min(np.abs(model - xn)) / LAM)
    shifts = np.array(shifts)
    return dict(median_all=float(np.median(d)), p90_all=float(np.percentile(d, 90)),
                median=float(np.median(d[away])), p90=float(np.percentile(d[away], 90)),
                max=float(d[away].max()), kept=float(away.mean()), nulls=int(shifts.size),
                null_median=float(np.median(shifts)) if shifts.size else float("nan"),
                null_max=float(shifts.max()) if shifts.size else float("nan"))


# ------------------------------------------------------------------------------ modes
def modal_amplitudes(p_vertical: np.ndarray, z: np.ndarray, modes) -> np.ndarray:
    """aₙ at each vertical array: the least-squares fit P(z) ≈ Σ aₙ φₙ(z) over the water
    column (the modes restricted to it are independent): [n_modes, n_arrays]."""
    phi = modes.shapes(z).T                                      # [n_z, n_modes]
    return np.linalg.lstsq(phi, p_vertical.T, rcond=None)[0]


def modal_fit(a: np.ndarray, x: np.ndarray, k_ref: np.ndarray):
    """Wavenumbers and attenuations from aₙ(x) ∝ e^{ikₙx}: slopes of phase and log-amplitude."""
    phase = np.unwrap(np.angle(a * np.exp(-1j * k_ref.real[:, None] * x[None, :])), axis=1)
    dk = np.polyfit(x, phase.T, 1)[0]
    alpha = -np.polyfit(x, np.log(np.abs(a)).T, 1)[0]
    return k_ref.real + dk, alpha


def predicted_wavenumbers(modes, ppw, courant) -> np.ndarray:
    """kₙ on the grid from the scheme's dispersion relation in the water: ω_d(k, γ₁ₙ) = ω."""
    from scipy.optimize import brentq

    h = LAM / ppw
    dt = courant * exact.cfl_limit(4) * h / C2       # the scene's step: the fastest speed sets it
    w = 2 * np.pi * F
    out = []
    for k, g in zip(modes.k.real, modes.gamma1.real):
        out.append(brentq(lambda kx: exact.discrete_omega(4, kx, g, h, h, C1, dt) - w, 0.9 * k, 1.1 * k))
    return np.array(out)


# ------------------------------------------------------------------------------ the ASA wedge
#: Jensen & Ferla (1990): 25 Hz, 200 m of water at the source shoaling to 0 at 4 km, bottom
#: 1700 m/s, 1.5 g/cm³, 0.5 dB/λ; source at 100 m, receivers at 30 and 150 m depth.
WEDGE = dict(f=25.0, depth=200.0, apex=4000.0, zs=100.0, depths=(30.0, 150.0), c2=1700.0, rho2=1500.0,
             att=0.5, ranges=(100.0, 4000.0), spacing=10.0, sediment=150.0, duration=5.0)


def wedge_scene(ppw: float, courant: float, w=WEDGE) -> Scene:
    """The wedge in 2-D: the line source parallel to the apex (the bottom slopes along x only).

    Behind the source the bottom keeps its slope (deeper), into the left absorbing layer;
    beyond the apex it is the surface of the sediment, which fills the rest of the domain.
    """
    lam = C1 / w["f"]
    slope = w["depth"] / w["apex"]
    x0, x1 = -6 * lam, w["ranges"][1] + 3 * lam
    bottom = w["depth"] + w["sediment"] + slope * 6 * lam
    profile = ProfileSeabed((x0, w["apex"], x1), (w["depth"] - slope * x0, 0.0, 0.0))
    xs = np.arange(w["ranges"][0], w["ranges"][1] + w["spacing"] / 2, w["spacing"])
    receivers = [Receiver((float(x), z), f"z{z:g}_x{x:g}") for z in w["depths"] for x in xs]
    return Scene(domain=Domain(x=(x0, x1), z=(0.0, bottom)), water=Water(C1, RHO1),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing",
                                   absorbing=AbsorbingLayer(cells=int(round(2 * ppw)))),
                 seabed=SeabedSpec(profile, kind="fluid", sediment=Fluid(w["c2"], w["rho2"], w["att"])),
                 sources=(PointSource((0.0, w["zs"]), CW(w["f"], ramp=RAMP), "tx"),), receivers=tuple(receivers),
                 grid=GridSpec(dx=lam / ppw, order=4, courant=courant, interpolation="cubic"),
                 time=TimeSpec(w["duration"]), output=OutputSpec())


def wedge_comparison(ppws, courant, threads, w=WEDGE) -> tuple[list, dict]:
    """warpsonar and RAM (line source, plane geometry) on the wedge; RAM at two depth steps."""
    from warpsonar.studies.ram import ram_field

    lam = C1 / w["f"]
    rams = {}
    for label, dz in (("RAM line, dz = λ/500", lam / 500), ("RAM line, dz = λ/200", lam / 200)):
        rams[label] = ram_field(w["f"], w["zs"], w["ranges"][1] + 10.0, geometry="line",
                                bathymetry=(np.array([0.0, w["apex"]]), np.array([w["depth"], 0.0])),
                                bottom_speed=w["c2"], bottom_density=w["rho2"], bottom_attenuation=w["att"],
                                dz=dz, dr=lam / 4, max_depth=max(w["depths"]) + 10.0)
    out, fields = [], {}
    for ppw in ppws:
        run = cw_run(wedge_scene(ppw, courant, w), w["f"], ppw, courant, threads)
        fields[ppw] = run.pressure.reshape(len(w["depths"]), -1)
        out.append(dict(ppw=ppw, courant=courant, seconds=run.seconds, steps=run.steps, cells=run.cells))
    pos = run.positions
    x_rows = pos[:, 0].reshape(len(w["depths"]), -1)
    z_rows = pos[:, 1].reshape(len(w["depths"]), -1)
    refs = {label: field.at(x_rows, z_rows) for label, field in rams.items()}
    return out, dict(x=x_rows, z=z_rows, refs=refs, warpsonar=fields)


def wedge_tl(p, w=WEDGE):
    return transmission_loss(p, line_source_reference(w["f"], C1))


def wedge_seabed(x, w=WEDGE):
    """The wedge's water depth at ranges x (m)."""
    return np.clip(w["depth"] * (1 - np.asarray(x, dtype=float) / w["apex"]), 0.0, None)


def wedge_compare(p, ref, x_rows, w=WEDGE, seabed=wedge_seabed, tl_of=None) -> dict:
    """|ΔTL| of p against ref away from nulls (±5 λ, NEAR_NULL_DB), over all and per depth in
    the water and in the sediment (``seabed(x)``: the water depth)."""
    lam = C1 / w["f"]
    tl_of = wedge_tl if tl_of is None else tl_of
    global NULL_WINDOW
    saved, NULL_WINDOW = NULL_WINDOW, 5 * lam
    try:
        mask = np.array([near_nulls(tl_of(r), x) for r, x in zip(ref, x_rows)])
        d = np.abs(tl_of(p) - tl_of(ref))
        rows = []
        for j, depth_m in enumerate(w["depths"]):
            in_water = depth_m < seabed(x_rows[j])
            for part, sel in (("water", in_water), ("sediment", ~in_water)):
                sel = sel & ~mask[j]
                if sel.sum() >= 5:
                    rows.append(dict(depth=depth_m, part=part, n=int(sel.sum()),
                                     median=float(np.median(d[j][sel])), p90=float(np.percentile(d[j][sel], 90))))
        away = ~mask
        return dict(median=float(np.median(d[away])), p90=float(np.percentile(d[away], 90)),
                    kept=float(away.mean()), rows=rows)
    finally:
        NULL_WINDOW = saved


def wedge_figure(path, data, w=WEDGE):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(w["depths"]), 1, figsize=(10, 5.4), sharex=True, constrained_layout=True)
    for j, (ax, depth_m) in enumerate(zip(axes, w["depths"])):
        label = next(iter(data["refs"]))
        ax.plot(data["x"][j] / 1e3, wedge_tl(data["refs"][label][j]), color="k", lw=1.4, label=label)
        for ppw, p in data["warpsonar"].items():
            ax.plot(data["x"][j] / 1e3, wedge_tl(p[j]), lw=0.9, ls="--", label=f"warpsonar {ppw:g} PPW")
        apex = w["apex"] * (1 - depth_m / w["depth"]) / 1e3
        ax.axvline(apex, color="0.6", lw=0.6, ls=":")
        ax.set_title(f"receiver depth {depth_m:g} m (in the sediment beyond {apex:g} km)", fontsize=9)
        ax.set_ylabel("TL (dB re 1 m)")
        ax.invert_yaxis()
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("range x (km)")
    fig.suptitle(f"ASA wedge, {w['f']:g} Hz, line source parallel to the apex: warpsonar beside RAM (plane geometry)",
                 fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------ downslope, c(z)
#: A summer shelf edge: a mixed layer (0–25 m, 1520 m/s) over a thermocline down to 1492 m/s at
#: 60 m, nearly isovelocity below (1489–1490 m/s); 100 m of water at the source deepening
#: linearly to 300 m at 4 km, flat beyond; the wedge's sediment (1700 m/s, 1.5 g/cm³,
#: 0.5 dB/λ). 40 Hz; source at 50 m, in the thermocline; receivers at 25 m (the mixed layer),
#: 75 m (below the thermocline) and 150 m (in the sediment until the bottom passes it at 1 km).
DOWNSLOPE = dict(f=40.0, depth=100.0, deep=300.0, slope_end=4000.0, zs=50.0, depths=(25.0, 75.0, 150.0),
                 ssp=((0.0, 25.0, 40.0, 60.0, 100.0, 200.0, 300.0),
                      (1520.0, 1520.5, 1505.0, 1492.0, 1490.0, 1489.0, 1490.0)),
                 c2=1700.0, rho2=1500.0, att=0.5, spacing=10.0, sediment=150.0)
DOWNSLOPE_SIZES = {"quick": dict(ranges=(100.0, 2000.0), duration=3.0),
                   "full": dict(ranges=(100.0, 4000.0), duration=5.0)}


def downslope_seabed(x, d=DOWNSLOPE):
    """The downslope case's water depth at ranges x (m)."""
    return np.interp(np.asarray(x, dtype=float), (0.0, d["slope_end"]), (d["depth"], d["deep"]))


def downslope_c_source(d=DOWNSLOPE) -> float:
    return float(np.interp(d["zs"], *d["ssp"]))


def downslope_tl(p, d=DOWNSLOPE):
    """TL re the 2-D free field 1 m from the source, in water of the sound speed at the source."""
    return transmission_loss(p, line_source_reference(d["f"], downslope_c_source(d)))


def downslope_scene(ppw: float, courant: float, ranges, duration: float, d=DOWNSLOPE) -> Scene:
    """The downslope case in 2-D (the bottom deepens along x only; the line source along y).

    The water's c(z) is the table ``ssp`` (piecewise linear, constant below its last depth);
    behind the source the bottom stays at its depth there, into the left absorbing layer; the
    sediment fills ``sediment`` m below the deepest seabed in the domain, above the bottom layer.
    """
    from warpsonar.scene.water import ProfileSoundSpeed

    lam = C1 / d["f"]
    x0, x1 = -6 * lam, ranges[1] + 3 * lam
    bottom = float(downslope_seabed(x1, d)) + d["sediment"]
    profile = ProfileSeabed((x0, 0.0, d["slope_end"], max(x1, d["slope_end"] + lam)),
                            (d["depth"], d["depth"], d["deep"], d["deep"]))
    xs = np.arange(ranges[0], ranges[1] + d["spacing"] / 2, d["spacing"])
    receivers = [Receiver((float(x), z), f"z{z:g}_x{x:g}") for z in d["depths"] for x in xs]
    return Scene(domain=Domain(x=(x0, x1), z=(0.0, bottom)),
                 water=Water(ProfileSoundSpeed(*d["ssp"]), RHO1),
                 boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing",
                                   absorbing=AbsorbingLayer(cells=int(round(2 * ppw)))),
                 seabed=SeabedSpec(profile, kind="fluid", sediment=Fluid(d["c2"], d["rho2"], d["att"])),
                 sources=(PointSource((0.0, d["zs"]), CW(d["f"], ramp=RAMP), "tx"),), receivers=tuple(receivers),
                 grid=GridSpec(dx=lam / ppw, order=4, courant=courant, interpolation="cubic"),
                 time=TimeSpec(duration), output=OutputSpec())


def downslope_ram(ranges, d=DOWNSLOPE) -> dict:
    """RAM (plane geometry, the line source's self-starter) at its reference setting and at
    four others, one of dz, dr and the number of Padé terms changed in each."""
    from warpsonar.studies.ram import ram_field

    lam = C1 / d["f"]
    settings = (("RAM line, dz = λ/500, dr = λ/8, 8 Padé", lam / 500, lam / 8, 8),
                ("RAM line, dz = λ/200", lam / 200, lam / 8, 8),
                ("RAM line, dr = λ/16", lam / 500, lam / 16, 8),
                ("RAM line, dr = λ/4", lam / 500, lam / 4, 8),
                ("RAM line, 6 Padé", lam / 500, lam / 8, 6))
    bathymetry = (np.array([0.0, d["slope_end"], d["slope_end"] + 1e5]),
                  np.array([d["depth"], d["deep"], d["deep"]]))
    ssp = tuple(np.array(v) for v in d["ssp"])
    return {label: ram_field(d["f"], d["zs"], ranges[1] + 10.0, geometry="line", bathymetry=bathymetry,
                             sound_speed=ssp, bottom_speed=d["c2"], bottom_density=d["rho2"],
                             bottom_attenuation=d["att"], dz=dz, dr=dr, pade=pade,
                             max_depth=max(d["depths"]) + 10.0)
            for label, dz, dr, pade in settings}


def downslope_comparison(ppws, courant, threads, size, d=DOWNSLOPE) -> tuple[list, dict]:
    """warpsonar at each PPW and RAM at its settings, at the receivers."""
    out, fields = [], {}
    for ppw in ppws:
        run = cw_run(downslope_scene(ppw, courant, size["ranges"], size["duration"], d), d["f"], ppw, courant, threads)
        fields[ppw] = run.pressure.reshape(len(d["depths"]), -1)
        out.append(dict(ppw=ppw, courant=courant, seconds=run.seconds, steps=run.steps, cells=run.cells))
    pos = run.positions
    x_rows = pos[:, 0].reshape(len(d["depths"]), -1)
    z_rows = pos[:, 1].reshape(len(d["depths"]), -1)
    t0 = time.perf_counter()
    rams = downslope_ram(size["ranges"], d)
    refs = {label: field.at(x_rows, z_rows) for label, field in rams.items()}
    return out, dict(x=x_rows, z=z_rows, refs=refs, warpsonar=fields, ram_seconds=time.perf_counter() - t0)


def downslope_compare(p, ref, x_rows, d=DOWNSLOPE) -> dict:
    return wedge_compare(p, ref, x_rows, w=d, seabed=lambda x: downslope_seabed(x, d),
                         tl_of=lambda q: downslope_tl(q, d))


def downslope_figure(path, data, d=DOWNSLOPE):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(d["depths"])
    fig = plt.figure(figsize=(11, 2.3 * n + 0.6), constrained_layout=True)
    grid = fig.add_gridspec(n, 2, width_ratios=(1, 6))
    ax_c = fig.add_subplot(grid[:, 0])
    z = np.linspace(0.0, d["deep"], 301)
    ax_c.plot(np.interp(z, *d["ssp"]), z, color="C0")
    for depth_m in d["depths"]:
        ax_c.axhline(depth_m, color="0.6", lw=0.6, ls=":")
    ax_c.plot(np.interp(d["zs"], *d["ssp"]), d["zs"], "k*", ms=9)
    ax_c.set_ylim(d["deep"], 0)
    ax_c.set_xlabel("c (m/s)")
    ax_c.set_ylabel("depth (m)")
    ax_c.set_title("c(z); receivers dotted", fontsize=9)
    ax_c.grid(alpha=0.3)
    label = next(iter(data["refs"]))
    axes = []
    for j, depth_m in enumerate(d["depths"]):
        ax = fig.add_subplot(grid[j, 1], sharex=axes[0] if axes else None)
        axes.append(ax)
        ax.plot(data["x"][j] / 1e3, downslope_tl(data["refs"][label][j], d), color="k", lw=1.4, label="RAM line")
        for ppw, p in data["warpsonar"].items():
            ax.plot(data["x"][j] / 1e3, downslope_tl(p[j], d), lw=0.9, ls="--", label=f"warpsonar {ppw:g} PPW")
        passed = np.interp(depth_m, (d["depth"], d["deep"]), (0.0, d["slope_end"]))
        if depth_m > d["depth"]:
            ax.axvline(passed / 1e3, color="0.6", lw=0.6, ls=":")
            where = f" (in the sediment before {passed / 1e3:g} km)"
        else:
            where = ""
        ax.set_title(f"receiver depth {depth_m:g} m{where}", fontsize=9)
        ax.set_ylabel("TL (dB re 1 m)")
        ax.invert_yaxis()
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("range x (km)")
    fig.suptitle(f"Downslope, {d['f']:g} Hz, bottom {d['depth']:g} → {d['deep']:g} m over "
                 f"{d['slope_end'] / 1e3:g} km, a thermocline: warpsonar beside RAM (plane geometry)", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------ output
def figure(path, x_rows, p_by_name: dict, order: list[str]):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(DEPTHS), 1, figsize=(10, 2.6 * len(DEPTHS)), sharex=True, constrained_layout=True)
    styles = {"exact": dict(color="k", lw=1.6), "RAM line": dict(color="C1", lw=1.0, ls="--"),
              "modes": dict(color="C2", lw=0.8, ls=":")}
    for j, (ax, z) in enumerate(zip(np.atleast_1d(axes), DEPTHS)):
        for name in order:
            style = styles.get(name, dict(color="C0", lw=1.0))
            ax.plot(x_rows[j], tl(p_by_name[name][j]), label=name, **style)
        ax.set_ylabel("TL (dB re 1 m)")
        ax.set_title(f"receiver depth {z:g} m", fontsize=9)
        ax.invert_yaxis()
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8, ncol=4, loc="lower left")
    np.atleast_1d(axes)[-1].set_xlabel("range x (m)")
    fig.suptitle(f"Pekeris waveguide, {F:g} Hz, line source at {ZS:g} m: warpsonar beside the references", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _row(name, s) -> str:
    return (f"| {name} | {s['median']:.3f} | {s['p90']:.3f} | {s['max']:.2f} | {100 * s['kept']:.0f} % | "
            f"{s['median_all']:.3f} | {s['p90_all']:.3f} | {s['nulls']} | {s['null_median']:.3f} | "
            f"{s['null_max']:.3f} |")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 PPW, 100–400 m, one run (seconds)")
    ap.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--out", help="write the results as markdown here (benchmarks/results/cross_model.md)")
    ap.add_argument("--png", help="write the TL figure here (docs/comparison_pekeris.png)")
    ap.add_argument("--wedge-png", help="write the wedge's TL figure here (docs/comparison_wedge.png)")
    ap.add_argument("--downslope-png", help="write the downslope case's figure here (docs/comparison_downslope.png)")
    ap.add_argument("--only", choices=("downslope",), help="run this case alone")
    a = ap.parse_args(argv)
    size = SIZES["quick" if a.quick else "full"]
    t_start = time.perf_counter()
    command = "python benchmarks/cross_model.py" + (" --quick" if a.quick else "") + \
        (f" --threads {a.threads}" if a.threads != 2 else "") + (f" --out {a.out}" if a.out else "") + \
        (f" --png {a.png}" if a.png else "") + (f" --wedge-png {a.wedge_png}" if a.wedge_png else "") + \
        (f" --downslope-png {a.downslope_png}" if a.downslope_png else "") + (f" --only {a.only}" if a.only else "")
    lines = [f"`{command}`", "",
             f"machine: {platform.node()} ({platform.processor() or platform.machine()}), "
             f"{os.cpu_count()} cores, {a.threads} warpsonar thread(s)"]
    figures = {}
    if a.only is None:
        pekeris_and_wedge(a, size, lines, figures)
    downslope_section(a, size, lines, figures)
    lines.append(f"\ntotal: {time.perf_counter() - t_start:.0f} s")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text("# Cross-model comparison: the Pekeris waveguide, the ASA wedge and a downslope "
                               "case with a thermocline\n\n" + text)
    return figures


def pekeris_and_wedge(a, size, lines, figures):
    """The Pekeris waveguide and the ASA wedge: their tables onto ``lines``, figures drawn."""

    runs = [run_warpsonar(ppw, courant, size, a.threads) for ppw, courant in size["runs"]]
    first = runs[0]
    names = np.array(first.names)
    horizontal = np.array([n.startswith("z") for n in names])
    pos = first.positions[horizontal]
    x_rows = pos[:, 0].reshape(len(DEPTHS), -1)
    z_rows = pos[:, 1].reshape(len(DEPTHS), -1)
    vertical = ~horizontal
    modal_points = None
    if size["modal"]:
        vpos = first.positions[vertical]
        modal_points = (vpos[:, 0].reshape(len(VERTICAL), -1), vpos[:, 1].reshape(len(VERTICAL), -1))
    t_ref = time.perf_counter()
    refs = references(x_rows, z_rows, modal_points)
    t_ref = time.perf_counter() - t_ref
    mask = np.array([near_nulls(tl(r), x) for r, x in zip(refs["exact"], x_rows)])

    lines += ["",
              f"Pekeris waveguide: {DEPTH:g} m of water ({C1:g} m/s, {RHO1:g} kg/m³) over {C2:g} m/s, "
              f"{RHO2:g} kg/m³, {ATT:g} dB/λ; {F:g} Hz line source at {ZS:g} m; receivers at "
              f"{', '.join(f'{z:g}' for z in DEPTHS)} m, {size['ranges'][0]:g}–{size['ranges'][1]:g} m every "
              f"{SPACING:g} m. TL re the 2-D free field at 1 m. |ΔTL| in dB; \"away from nulls\": the exact "
              f"TL less than {NEAR_NULL_DB:g} dB above its running mean over ±{NULL_WINDOW:g} m (the share of "
              f"points kept is given); nulls: deep nulls of the exact TL ({DEEP_NULL_DB:g} dB above that mean) "
              f"and the distance to the model's nearest TL maximum, in wavelengths.", "",
              "| model (against exact) | median | p90 | max | kept | median, all | p90, all | nulls | "
              "null shift median (λ) | max (λ) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("modes", "RAM line", "RAM point, summed", "RAM point, naive"):
        s = compare(refs[name], refs["exact"], x_rows, mask)
        figures[name] = s
        lines.append(_row(name, s))
    for r in runs:
        p = r.pressure[horizontal].reshape(len(DEPTHS), -1)
        s = compare(p, refs["exact"], x_rows, mask)
        name = f"warpsonar {r.ppw:g} PPW, courant {r.courant:g}"
        figures[name] = s
        lines.append(_row(name, s))
    lines += ["", "| warpsonar run | nodes | steps | Δt (s) | run time (s) | against RAM line: median / p90 away "
              "from nulls |", "|---|---|---|---|---|---|"]
    for r in runs:
        p = r.pressure[horizontal].reshape(len(DEPTHS), -1)
        s = compare(p, refs["RAM line"], x_rows, mask)
        lines.append(f"| {r.ppw:g} PPW, courant {r.courant:g} | {r.cells} | {r.steps} | {r.dt:.3e} | "
                     f"{r.seconds:.1f} | {s['median']:.3f} / {s['p90']:.3f} |")
    lines.append(f"\nreferences: {t_ref:.1f} s")

    if size["modal"]:
        modes = exact.pekeris_modes(F, DEPTH, C1, RHO1, C2, RHO2, ATT)
        zv = modal_points[1][0]
        xv = np.array(VERTICAL)
        a_ref = modal_amplitudes(refs["exact, vertical"], zv, modes)
        k_ref, alpha_ref = modal_fit(a_ref, xv, modes.k)
        header = ["", "Modes: the exact field and each run fitted by the exact mode shapes over the water "
                  f"column at {', '.join(f'{x:g}' for x in VERTICAL)} m (least squares); the slopes over range of "
                  "the phase and of the log-amplitude of each mode's amplitude, the run's minus the exact "
                  "field's (so that what the fit leaves over, the leaky modes 3–9 water depths out, cancels), "
                  "are the run's errors in kₙ and in the attenuation Im kₙ. Δk/k: relative to kₙ (negative: "
                  "the grid's modes are faster, v/c − 1 = −Δk/k), with in brackets what the scheme's "
                  "dispersion relation "
                  "predicts for the water part of the mode (ω_d(k, γ₁ₙ) = ω at the run's h and Δt); α ratio: "
                  "(Im kₙ + Δα) / Im kₙ. The last modes are the sediment modes (steep, most of their loss in "
                  "the bottom); the first ones lose so little over 600 m that their α ratio is noise.", "",
                  "| mode | kₙ (1/m) | Im kₙ (1/m) | |aₙ| | " + " | ".join(
                      f"{r.ppw:g} PPW, courant {r.courant:g}: Δk/k (predicted), α ratio" for r in runs) + " |",
                  "|---|---|---|---|" + "---|" * len(runs)]
        lines += header
        cells_by_run = []
        for r in runs:
            pv = r.pressure[vertical].reshape(len(VERTICAL), -1)
            k, alpha = modal_fit(modal_amplitudes(pv, zv, modes), xv, modes.k)
            cells_by_run.append((k - k_ref, alpha - alpha_ref, predicted_wavenumbers(modes, r.ppw, r.courant)))
        strong = np.abs(a_ref).mean(axis=1) >= 0.05 * np.abs(a_ref).mean(axis=1).max()
        for n in range(len(modes)):
            kn, an = modes.k[n].real, modes.k[n].imag
            cells = [f"{dk[n] / kn:+.1e} ({kp[n] / kn - 1:+.1e}), {(an + da[n]) / an:.3f}"
                     for dk, da, kp in cells_by_run]
            lines.append(f"| {n + 1}{'' if strong[n] else ' (weak at the source: left out)'} | {kn:.6f} | "
                         f"{an:.2e} | {np.abs(a_ref[n]).mean():.2e} | " + " | ".join(cells) + " |")
            figures[f"mode {n + 1}"] = dict(strong=bool(strong[n]), k=kn, alpha=an,
                                            runs=[dict(dk=float(dk[n] / kn), predicted=float(kp[n] / kn - 1),
                                                       alpha_ratio=float((an + da[n]) / an))
                                                  for dk, da, kp in cells_by_run])
    wedge_runs, wedge = wedge_comparison(size["wedge"], 0.5, a.threads)
    w = WEDGE
    ram_fine, ram_coarse = wedge["refs"]
    lines += ["", "## The ASA wedge", "",
              f"Jensen & Ferla (1990): {w['f']:g} Hz, {w['depth']:g} m of water at the source shoaling to 0 at "
              f"{w['apex'] / 1e3:g} km, bottom {w['c2']:g} m/s, {w['rho2']:g} kg/m³, {w['att']:g} dB/λ; source at "
              f"{w['zs']:g} m, receivers at {' and '.join(f'{z:g}' for z in w['depths'])} m from "
              f"{w['ranges'][0]:g} m to {w['ranges'][1] / 1e3:g} km every {w['spacing']:g} m, in the sediment "
              "beyond the range where the bottom rises above them. In 2-D the source is a line parallel to the "
              "apex; the reference is RAM in the same geometry (plane, the line source's self-starter). "
              f"|ΔTL| in dB against {ram_fine}, away from nulls (±5 λ running mean, {NEAR_NULL_DB:g} dB).", "",
              "| model | median | p90 | kept | " + " | ".join(
                  f"{z:g} m, {part}: median / p90" for z in w["depths"] for part in ("water", "sediment")) + " |",
              "|---|---|---|---|" + "---|" * 2 * len(w["depths"])]

    def wedge_row(name, p):
        s = wedge_compare(p, wedge["refs"][ram_fine], wedge["x"])
        cells = {(r["depth"], r["part"]): f"{r['median']:.3f} / {r['p90']:.3f}" for r in s["rows"]}
        figures[f"wedge: {name}"] = s
        return (f"| {name} | {s['median']:.3f} | {s['p90']:.3f} | {100 * s['kept']:.0f} % | " + " | ".join(
            cells.get((z, part), "–") for z in w["depths"] for part in ("water", "sediment")) + " |")

    lines.append(wedge_row(ram_coarse, wedge["refs"][ram_coarse]))
    for r in wedge_runs:
        lines.append(wedge_row(f"warpsonar {r['ppw']:g} PPW, courant {r['courant']:g}", wedge["warpsonar"][r["ppw"]]))
    lines += ["", "| warpsonar wedge run | nodes | steps | run time (s) |", "|---|---|---|---|"]
    lines += [f"| {r['ppw']:g} PPW, courant {r['courant']:g} | {r['cells']} | {r['steps']} | {r['seconds']:.1f} |"
              for r in wedge_runs]
    if a.wedge_png:
        wedge_figure(a.wedge_png, wedge)
    if a.png:
        shown = {"exact": refs["exact"], "RAM line": refs["RAM line"], "modes": refs["modes"],
                 "warpsonar": first.pressure[horizontal].reshape(len(DEPTHS), -1)}
        name = f"warpsonar ({first.ppw:g} PPW, courant {first.courant:g})"
        shown[name] = shown.pop("warpsonar")
        figure(a.png, x_rows, shown, ["modes", "exact", "RAM line", name])


def downslope_section(a, size, lines, figures):
    """The downslope case with a thermocline: its tables onto ``lines``, its figure drawn."""
    d = DOWNSLOPE
    dsize = DOWNSLOPE_SIZES["quick" if a.quick else "full"]
    runs, data = downslope_comparison(size["downslope"], 0.5, a.threads, dsize)
    labels = list(data["refs"])
    ref = labels[0]
    z_ss, c_ss = d["ssp"]
    columns = [(z, part) for z in d["depths"] for part in ("water", "sediment")
               if part == "water" or z > d["depth"]]
    lines += ["", "## Downslope with a thermocline", "",
              f"{d['f']:g} Hz; {d['depth']:g} m of water at the source deepening linearly to {d['deep']:g} m at "
              f"{d['slope_end'] / 1e3:g} km, flat beyond; c(z) piecewise linear through "
              + ", ".join(f"{c:g} m/s at {z:g} m" for z, c in zip(z_ss, c_ss))
              + f" (a mixed layer over a thermocline), the same in both models; bottom {d['c2']:g} m/s, "
              f"{d['rho2']:g} kg/m³, {d['att']:g} dB/λ; line source at {d['zs']:g} m (in the thermocline); "
              f"receivers at {', '.join(f'{z:g}' for z in d['depths'])} m from {dsize['ranges'][0]:g} m to "
              f"{dsize['ranges'][1] / 1e3:g} km every {d['spacing']:g} m (150 m: in the sediment until the bottom "
              f"passes it). TL re the 2-D free field at 1 m in water of {downslope_c_source(d):g} m/s. "
              f"warpsonar: order 4, courant 0.5, a run of {dsize['duration']:g} s; PPW of λ = {C1 / d['f']:g} m "
              f"(1500 m/s). The reference is RAM in plane geometry at {ref.removeprefix('RAM line, ')}; the "
              "other RAM rows change one of its settings. |ΔTL| in dB against the reference, away from nulls "
              f"(±5 λ running mean, {NEAR_NULL_DB:g} dB).", "",
              "| model | median | p90 | kept | " + " | ".join(
                  f"{z:g} m, {part}: median / p90" for z, part in columns) + " |",
              "|---|---|---|---|" + "---|" * len(columns)]

    def row(name, p):
        s = downslope_compare(p, data["refs"][ref], data["x"], d)
        cells = {(r["depth"], r["part"]): f"{r['median']:.3f} / {r['p90']:.3f}" for r in s["rows"]}
        figures[f"downslope: {name}"] = s
        return (f"| {name} | {s['median']:.3f} | {s['p90']:.3f} | {100 * s['kept']:.0f} % | " + " | ".join(
            cells.get(key, "–") for key in columns) + " |")

    lines += [row(label, data["refs"][label]) for label in labels[1:]]
    lines += [row(f"warpsonar {r['ppw']:g} PPW, courant {r['courant']:g}", data["warpsonar"][r["ppw"]]) for r in runs]
    lines += ["", "| warpsonar downslope run | nodes | steps | run time (s) |", "|---|---|---|---|"]
    lines += [f"| {r['ppw']:g} PPW, courant {r['courant']:g} | {r['cells']} | {r['steps']} | {r['seconds']:.1f} |"
              for r in runs]
    lines.append(f"\nRAM, the {len(labels)} settings: {data['ram_seconds']:.1f} s")
    if a.downslope_png:
        downslope_figure(a.downslope_png, data, d)


if __name__ == "__main__":
    main()
