"""The seed paper's fractal rough seabed (§3.4, figures 4 and 5), over a sand sediment.

The physics
-----------
A point source emits the seed paper's 8-cycle 75 kHz logistic tone burst (λ = 20 mm in
c = 1500 m/s water) near the left of the domain, under a pressure-release sea surface (z = 0)
and above a *rough* seabed: a fractal profile of mean depth D = 1 m.

By default (``--seabed sand``) the seabed is a realistic one: a fluid sediment of **medium
sand** fills everything below the profile z_b(x), down to the domain's bottom edge
(``[seabed] kind = "fluid"``): sound speed 1700 m/s, density 1900 kg/m³ and an absorption of
0.5 dB per wavelength (a loss linear in frequency, by three relaxation mechanisms). These are
round values typical of medium sand, a sound-speed ratio of 1.13 and a density ratio of 1.9
to water, with a loss at the low end of the sands' ~0.5–1 dB per wavelength (compare the
sediment tables of the APL-UW High-Frequency Ocean Environmental Models Handbook, APL-UW
TR 9407, 1994, and of D. R. Jackson & M. D. Richardson, *High-Frequency Seafloor Acoustics*,
Springer 2007); they are also the sand of the fluid-seabed tests, Rayleigh's
normal-incidence reflection coefficient R = (ρ₂c₂ − ρ₁c₁)/(ρ₂c₂ + ρ₁c₁) = 0.3658 (−8.7 dB;
the loss changes |R| by 2e-5 and its phase by −0.6°), critical angle 61.9°. The solver's
variable-density operator places the interface at its exact position (the materials are
averaged over each node's and face's own cell, warpsonar/grid/media.py), so the rough seabed is not
a staircase: it reflects partly, transmits partly (the transmitted field is absorbed in the
sediment and, below the domain, by an absorbing layer: ``[boundary] bottom = "absorbing"``)
and scatters.

``--seabed pressure-release`` is the seed paper's own seabed: p = 0 on and below the profile,
as a staircase at the grid spacing (``[seabed] kind = "pressure-release"``): every node on or
below z_b(x) is held at p = 0, the Dirichlet restriction of the Laplacian to the water (stable
for any shape of staircase, first-order accurate at the seabed, as the paper's own staircase);
it reflects everything, so all that changes against the flat case is *where* the energy goes.
The field below it is zero, so the bottom edge is simply rigid there.

The profile is fractional Brownian motion by spectral synthesis (:mod:`warpsonar.scene.seabed`), the
model that fits natural seabeds from centimetre to kilometre scales: fractal dimension 1.5
(natural seabeds are about 1.2 to 1.6; the spectrum falls as k^-2), an outer scale of 1 m
(50 λ), an rms height of 80 mm (4 λ) and seed 2, made on 561 nodes over the domain (every
λ/8 = 2.5 mm; straight between them). That is the paper's kind of seabed: bathymetry of many
wavelengths, 0.816 to 1.210 m (19.7 λ peak to peak, the paper quantised its seabed over 20
wavelengths of depth), with sub-wavelength roughness on top of it (the part of the profile
above k = 2π/λ alone has an rms of 8.2 mm, kσ = 2.6). Quantised to the grid as the p = 0
seabed is, its staircase steps by up to 16 rows between neighbouring node columns
(``seabed_max_step_rows``). The profile has its own grid over the domain, independent of the
simulation grid, so every size sees the same seabed. The left and right sides get CPML layers
outside the domain (the water and the sediment go on into them).

A receiver sits mid-way between the source and the (mean) seabed, directly below the source,
as in the paper's figure 5. The same scene is run a second time with a FLAT seabed of the same
kind at the mean depth (everything else equal, on the rough run's time step): the reference
solution of figure 1(c): the direct pulse, the surface echo, the specular seabed echo and then
the multiples, with nothing between them. (A flat p = 0 staircase, the same seabed row in
every column, gets the exact odd mirror below that row instead of p = 0 below it.) The
geometry is chosen so that the flat trace has a *clean window*: source depth z_s = 0.24 m,
receiver z_r = 0.62 m, so the arrivals travel

    direct |z_r − z_s| = 0.38 m,  surface z_r + z_s = 0.86 m,  seabed 2D − z_s − z_r = 1.14 m,
    seabed-then-surface 2D + z_s − z_r = 1.62 m,

and between the end of the specular seabed echo and the start of the seabed-surface multiple
there are 0.48 m of path (0.32 ms) minus the pulse (11 periods with its edges): 0.17 ms in which
a flat seabed sends nothing. (The receiver is on the source's vertical, so a flat sand seabed
sends no head wave to it: that needs a range beyond 1.14 m × tan 61.9° = 2.1 m.) A rough
seabed sends energy there: seabed patches at a horizontal offset x from the source return the
pulse along sqrt(x² + (D − z_s)²) + sqrt(x² + (D − z_r)²), longer than the specular path, so
backscatter from patches up to x ≈ 0.56 m fills the window (the paper's "significant amount
of energy received after the initial echo"). The window is set by the flat arrivals; over the
rough seabed, whose depth varies by ±0.2 m, it also receives the echoes of the seabed's deeper
parts and the start of the rough seabed-surface multiple from its shallower parts: everything
there is energy that the roughness has redistributed in time. The profile's seed (2) puts the
seabed under the source 6.0 mm above the mean.

With the sand a fourth run, the flat **p = 0** seabed on the same time steps, is the
reference for the flat sand echo: the same path, the same (cylindrical) spreading, so the
ratio of the two echoes at the receiver is the reflection coefficient at normal incidence
(spherical-wave corrections are of order 1/(kr), kr = 360 here; the exact wavenumber-integration
solution, ``warpsonar.studies.exact.fluid_bottom_2d``, gives 0.3668 for this geometry, and +179.9°
against a p = 0 seabed).

What is measured, and why
-------------------------
* ``late_fraction``: the energy ∫p² dt in the clean window, divided by the energy of the flat
  run's specular seabed echo, for the rough run (``late_fraction``) and the flat one
  (``late_fraction_flat``; only the 2-D wake of the line source and the scheme's dispersion
  remain there) and their ratio ``late_ratio``. The rough seabed must give clearly more.
* ``specular_peak_ratio``: the peak of the envelope in the flat specular echo's window, rough
  over flat. Over the rough seabed that window holds the echoes of the bathymetry near the
  receiver's vertical (±0.2 m of relief: they arrive over ±0.27 ms), broken up by the
  sub-wavelength roughness; a concave patch can focus them above the flat echo's peak, so this
  is reported, not a measure of the roughness alone.
* ``early_difference``: max|p_rough − p_flat| before the earliest time any seabed point can
  send an echo to the receiver (the signal starts at t = 0), relative to the flat peak: the
  two runs differ only in the seabed (what is left is the scheme's faster-than-c numerical
  precursor and float32 round-off).
* (sand) ``flat_echo_ratio``: the peak of the flat sand echo's envelope over the flat p = 0
  echo's: |R|, against Rayleigh's 0.3658 (``rayleigh``; ``rayleigh_lossy`` with the loss).
  ``direct_ratio`` is the same ratio for the direct pulse (the same water, but the sand runs
  use the variable-density operator and the p = 0 run the constant-density one: ≈ 1), and
  ``reflection`` the first over the second.
* (sand) ``reflection_phase``: arg R in degrees, from the analytic signals (sand over p = 0)
  at the p = 0 echo's envelope peak, less 180° (p = 0 inverts), less the p = 0 mirror's
  offset (the flat p = 0 seabed is the odd mirror about the first node row at or below 1 m,
  ``mirror_offset`` below it: its echo travels 2 × that further, ``mirror_phase`` at 75 kHz,
  27° at 10 points per wavelength), less the two operators' dispersion difference (the direct
  pulse's phase, ``direct_phase``, times 3, the ratio of the paths). Rayleigh's R is real
  (−0.6° with the loss, ``rayleigh_phase``); an interface half a cell away from its true depth
  would show 2k·h/2 = 34° at 10 points per wavelength, so this measures where the sand's
  averaged interface sits.
* (sand) ``late_fraction_re_pressure_release``: the rough sand's energy in the window over the
  flat p = 0 echo's energy, to set against the p = 0 seabed's ``late_fraction`` (run it with
  ``--seabed pressure-release``): how much less a partly reflecting seabed returns.
* ``seabed_max_slope``, ``seabed_max_step_rows``: the profile's steepest segment and the
  largest step of its p = 0 staircase between neighbouring node columns.
* ``seabed_form``, ``seabed_form_flat`` (and ``seabed_form_reference``): how each run's stepper
  treats the seabed: ``"fluid, 3 mechanisms"`` (the variable-density operator with three
  relaxation mechanisms for the loss), ``"p = 0 below"`` (the rough p = 0 staircase) or
  ``"odd mirror"`` (the flat one); ``seabed_mirror`` and ``seabed_mirror_flat`` are the p = 0
  stepper's ``seabed_mirror`` (0 or 1; None for a fluid seabed, which has none).
* ``reproducible``: the rough scene is parsed again from the same TOML text (so the fractal is
  synthesised again from its seed) and run again: the traces must be bit-identical.

What it shows
-------------
``fractal_seabed_field.png`` (the paper's figure 4): |p| after the pulse has interacted with
the seabed, log-normalised (60 dB) and then histogram-equalised; the seabed is drawn in
orange. With the sand the equalisation is over the water and the sediment together (one grey
scale for the whole picture, so the transmitted field in the sediment is seen at its level
against the water's; with p = 0, over the water only, the seabed black). (a) The whole domain
(the absorbing layers left out), the source near the left edge; (b) the expanded view below
and to the right of the source, with the source at its top left corner as in the paper; (c)
the flat-seabed run at the same instant with the same processing: circular wavefronts, their
mirror images and (sand) the faster transmitted fronts in the sediment with the head waves
they shed into the water past the critical angle. In (a) and (b), coherent fronts (the
specular reflection, the surface images) coexist with an incoherent field, and circular
wavelets leave the prominent peaks of the seabed.

``fractal_seabed_signal.png`` (the paper's figure 5): (a) the receiver's trace and its Hilbert
envelope for the rough seabed, with the flat-seabed envelope (and, sand, the flat p = 0 one)
on the same axes; (b) the envelopes in dB re the flat specular echo's peak; the clean window is
shaded.

Run it::

    python examples/fractal_seabed.py            # full size: 20 points per wavelength, sand
    python examples/fractal_seabed.py --quick    # 10 points per wavelength
    python examples/fractal_seabed.py --ppw 15   # any other spacing
    python examples/fractal_seabed.py --seabed pressure-release   # the seed paper's p = 0 seabed

With the sand it writes ``fractal_seabed_field.png``, ``fractal_seabed_signal.png``,
``fractal_seabed.h5`` (rough), ``fractal_seabed_flat.h5`` and
``fractal_seabed_flat_pressure_release.h5`` to ``--out`` (default ``examples/output``); with
p = 0, ``fractal_seabed_pressure_release_field.png``, ``..._signal.png``, ``.h5`` and
``_flat.h5``.
"""

from __future__ import annotations

import argparse
import cmath
import time
from pathlib import Path

import numpy as np
from scipy.signal import hilbert

from warpsonar.processing import envelope, histogram_equalise, log_normalise
from warpsonar.runner import run_scene
from warpsonar.scene import parse_scene

C = 1500.0                  # m/s, isovelocity water
RHO = 1000.0                # kg/m³, water
F0 = 75e3                   # Hz, the tone burst's carrier (λ = 20 mm)
LAM = C / F0
DEPTH = 1.0                 # m, mean depth of the seabed (and the flat seabed's depth)
ZS = 0.24                   # m, source depth: the surface echo ends before the seabed echo begins
ZR = 0.5 * (ZS + DEPTH)     # m, mid-way between the source and the seabed: 0.62 m
# fBm, D = 1.5, rms 4 λ, outer scale 50 λ, nodes every λ/8 over the domain: 0.816 to 1.210 m
FRACTAL = dict(dimension=1.5, rms=0.08, outer_scale=1.0, seed=2, points=561)
X_RANGE = (-10 * LAM, 60 * LAM)       # m: the source at x = 0, 0.2 m from the left edge
Z_BOTTOM = DEPTH + 0.25              # m, 2 λ below the deepest point of the seabed (1.210 m)
RISE = 0.25 / F0                      # s, the tone burst's logistic edge width
EDGE = 6 * RISE                       # s, an edge beyond t_on / t_off: envelope e^-6 (−52 dB)
CYCLES = 8
COURANT = 0.5
# medium sand (APL-UW 1994 handbook, Jackson & Richardson 2007): sound speed ratio 1.13,
# density ratio 1.9, 0.5 dB per wavelength
SAND = {"sound_speed": 1700.0, "density": 1900.0, "attenuation": 0.5}
SEABEDS = ("sand", "pressure-release")

# the two sizes: same scene, same seabed (its profile has its own grid), only the spacing differs
SIZES = {
    "full": dict(ppw=20),
    "quick": dict(ppw=10),
}

# path lengths of the flat-seabed arrivals at the receiver (image sources), m
PATHS = {"direct": ZR - ZS, "surface": ZR + ZS, "seabed": 2 * DEPTH - ZS - ZR,
         "seabed-surface": 2 * DEPTH + ZS - ZR}
T_ON = 20 * RISE
T_OFF = T_ON + CYCLES / F0
T_CENTRE = 0.5 * (T_ON + T_OFF)
DURATION = T_OFF + EDGE + 2.0 / C     # the seabed-surface multiple has fully arrived (path 1.84 m)
T_SNAP = T_CENTRE + 1.3 / C           # the direct front 1.3 m from the source: the seabed is lit


def window(path_start: float, path_end: float | None = None) -> tuple[float, float]:
    """The times a pulse travelling ``path_start`` (to ``path_end``) m is present at the
    receiver: [t_on − EDGE, t_off + EDGE] shifted by the travel time."""
    path_end = path_start if path_end is None else path_end
    return T_ON - EDGE + path_start / C, T_OFF + EDGE + path_end / C


DIRECT = window(PATHS["direct"])                                 # the direct pulse
ECHO = window(PATHS["seabed"])                                   # the specular seabed echo
LATE = (ECHO[1], window(PATHS["seabed-surface"])[0])             # the clean window after it


def rayleigh(sediment: dict = SAND, lossy: bool = True) -> complex:
    """Rayleigh's normal-incidence reflection coefficient of the water over the sediment,
    (Z₂ − Z₁)/(Z₂ + Z₁) with Z = ρc; with its loss (``attenuation`` dB per wavelength) the
    sediment's wavenumber is k(1 + iδ), δ = A / (2π · 20 log₁₀ e), and Z₂ = ρ₂c₂ / (1 + iδ)."""
    delta = sediment["attenuation"] / (2 * np.pi * 20 * np.log10(np.e)) if lossy else 0.0
    z2 = sediment["density"] * sediment["sound_speed"] / complex(1.0, delta)
    z1 = RHO * C
    return (z2 - z1) / (z2 + z1)


def scene_toml(ppw: float, shape: str, seabed: str = "sand") -> str:
    """The scene as TOML text; ``shape`` is "fractal" or "flat" (at the mean depth), ``seabed``
    "sand" (a fluid sediment down to the domain's absorbing bottom edge) or "pressure-release"
    (the seed paper's p = 0 seabed above a rigid bottom edge)."""
    if seabed not in SEABEDS:
        raise ValueError(f"seabed must be one of {SEABEDS}, got {seabed!r}")
    if shape == "fractal":
        fr = ", ".join(f"{k} = {v!r}" for k, v in FRACTAL.items())
        bed = f"fractal = {{ {fr} }}   # fBm, 19.7 λ peak to peak"
    else:
        bed = "# flat, at the mean depth of the fractal one"
    if seabed == "sand":
        kind = f"""\
kind = "fluid"                            # a fluid sediment below z_b(x), to the bottom edge
sound_speed = {SAND['sound_speed']!r}                      # m/s: medium sand
density = {SAND['density']!r}                         # kg/m³
attenuation = {SAND['attenuation']!r}                         # dB per wavelength"""
        bottom = '"absorbing"                     # the sediment goes on below the domain'
    else:
        kind = 'kind = "pressure-release"                 # p = 0 on and below z_b(x) (flat: an odd mirror)'
        bottom = '"rigid"                         # below the seabed: the field is zero there anyway'
    return f"""\
# Seed paper §3.4: a point source above a {shape} {seabed} seabed.
[domain]
x = [{X_RANGE[0]!r}, {X_RANGE[1]!r}]      # m; the source at x = 0 near the left edge
z = [0.0, {Z_BOTTOM!r}]                   # m, z positive down; the seabed lies above z_max

[water]
sound_speed = {C!r}                       # m/s, isovelocity
density = {RHO!r}

[boundary]
top = "pressure-release"                  # the sea surface, p = 0
bottom = {bottom}
left = "absorbing"                        # CPML layers outside the domain: the water and the
right = "absorbing"                       # seabed go on (the defaults of [boundary.absorbing])

[seabed]
{kind}
depth = {DEPTH!r}                         # m, the (mean) depth
{bed}

[[source]]
name = "tx"
position = [0.0, {ZS!r}]
signal = {{ type = "tone-burst", frequency = {F0!r}, cycles = {CYCLES} }}

[[receiver]]
name = "midway"                           # mid-way between the source and the mean seabed
position = [0.0, {ZR!r}]

[grid]
ppw = {ppw!r}
order = 4
courant = {COURANT!r}
dtype = "float32"
interpolation = "cubic"

[time]
duration = {DURATION!r}                   # s: up to the seabed-surface multiple

[output]
file = "fractal_seabed.h5"
snapshot_interval = {T_SNAP!r}            # s: one snapshot, the front 1.3 m from the source
"""


def energy(p: np.ndarray, t: np.ndarray, span: tuple[float, float]) -> float:
    sel = (t >= span[0]) & (t < span[1])
    return float(np.sum(p[sel].astype(float) ** 2) * (t[1] - t[0]))


def peak(env: np.ndarray, t: np.ndarray, span: tuple[float, float]) -> float:
    sel = (t >= span[0]) & (t < span[1])
    return float(env[sel].max())


def earliest_seabed_path(bed, x: np.ndarray) -> float:
    """The shortest source → seabed point → receiver path over the seabed's points (m)."""
    zb = bed.depth(x)
    return float(np.min(np.hypot(x, zb - ZS) + np.hypot(x, zb - ZR)))


def analyse(rough, flat, bed, reference=None) -> dict:
    """The measured figures of the rough and flat runs; ``reference`` (sand only) is the flat
    p = 0 run on the same time steps, for the flat echo's reflection coefficient."""
    t = rough.time
    p, q = rough.receiver_pressure[0].astype(float), flat.receiver_pressure[0].astype(float)
    env_p, env_q = envelope(p), envelope(q)
    e_echo = energy(q, t, ECHO)
    x = np.linspace(X_RANGE[0], X_RANGE[1], 20001)
    # the signal starts at t = 0 (s(0) ≈ 2e-9 of its peak): nothing the two seabeds do
    # differently can reach the receiver before the shortest seabed path has been travelled
    t_first = min(earliest_seabed_path(bed, x), PATHS["seabed"]) / C
    early = t < t_first
    late_rough, late_flat = energy(p, t, LATE), energy(q, t, LATE)
    out = dict(
        late_fraction=late_rough / e_echo,
        late_fraction_flat=late_flat / e_echo,
        late_ratio=late_rough / late_flat,
        specular_peak_ratio=peak(env_p, t, ECHO) / peak(env_q, t, ECHO),
        early_difference=float(np.max(np.abs(p - q)[early]) / np.max(np.abs(q))),
        t_first_seabed=float(t_first),
        env=(env_p, env_q, None),
    )
    if reference is not None:
        if not np.array_equal(reference.time, t):
            raise RuntimeError("the p = 0 reference run must share the sand runs' time steps")
        r = reference.receiver_pressure[0].astype(float)
        env_r = envelope(r)
        direct_ratio = peak(env_q, t, DIRECT) / peak(env_r, t, DIRECT)
        echo_ratio = peak(env_q, t, ECHO) / peak(env_r, t, ECHO)
        # phases of the analytic signals, sand over p = 0, at the p = 0 pulse's envelope peak
        a_q, a_r = hilbert(q), hilbert(r)

        def phase(span):
            sel = (t >= span[0]) & (t < span[1])
            i = int(np.argmax(np.where(sel, env_r, 0.0)))
            return float(np.degrees(np.angle(a_q[i] / a_r[i])))

        # the flat p = 0 seabed is an odd mirror about the first node row at or below DEPTH
        # (a staircase): its echo travels 2 × offset further than the sand's, which sits at
        # its exact depth; the direct pulse's phase is the two operators' dispersion over
        # its path (the constant-density Laplacian and the staggered flux form), × 3 on the
        # echo's path
        tile = reference.tile
        offset = float(tile.z[0] + np.ceil((DEPTH - tile.z[0]) / tile.dz - 1e-9) * tile.dz - DEPTH)
        direct_phase = phase(DIRECT)
        mirror_phase = float(np.degrees(2 * np.pi * F0 * 2 * offset / C))
        arg_r = phase(ECHO) - 180.0 - mirror_phase - direct_phase * PATHS["seabed"] / PATHS["direct"]
        out.update(
            # the flat sand echo's peak over the flat p = 0 echo's: the same path, the same
            # spreading, so |R| at normal incidence
            flat_echo_ratio=echo_ratio,
            # the same for the direct pulse (the same water, two operators): ≈ 1
            direct_ratio=direct_ratio,
            reflection=echo_ratio / direct_ratio,
            # arg R (degrees): the sand echo against the inverted p = 0 echo, corrected
            reflection_phase=float((arg_r + 180.0) % 360.0 - 180.0),
            direct_phase=direct_phase,
            mirror_offset=offset,
            mirror_phase=mirror_phase,
            rayleigh=abs(rayleigh(lossy=False)),
            rayleigh_lossy=abs(rayleigh(lossy=True)),
            rayleigh_phase=float(np.degrees(cmath.phase(rayleigh(lossy=True)))),
            # the rough sand's energy after the echo re the flat p = 0 echo's energy
            late_fraction_re_pressure_release=late_rough / energy(r, t, ECHO),
            late_fraction_flat_pressure_release=energy(r, t, LATE) / energy(r, t, ECHO),
        )
        out["env"] = (env_p, env_q, env_r)
    return out


def staircase(bed, tile) -> np.ndarray:
    """The seabed's node row per node column, as the solver places a p = 0 seabed (the first
    node on or below z_b(x), layer columns included)."""
    return np.ceil((bed.depth(tile.x_nodes()) - tile.z[0]) / tile.dz - 1e-9).astype(int)


def seabed_form(stepper) -> str:
    """How the stepper treats the seabed: "p = 0 below" (a rough p = 0 staircase), "odd mirror"
    (a flat one) or "fluid, L mechanisms" (the variable-density operator, L relaxation
    mechanisms for the losses)."""
    if getattr(stepper, "medium", None) is not None:
        return f"fluid, {stepper.medium.mechanisms} mechanisms"
    mirror = getattr(stepper, "seabed_mirror", None)
    return {0: "p = 0 below", 1: "odd mirror"}.get(mirror, "none")


def observer(form: dict, key: str):
    """A ``run_scene`` callback that notes, once, how the run's stepper treats the seabed:
    ``form[key] = (seabed_form(stepper), stepper.seabed_mirror or None)``."""
    def callback(sim, n):
        if key not in form:
            form[key] = (seabed_form(sim.stepper), getattr(sim.stepper, "seabed_mirror", None))
    return callback


def make_field_figure(rough, flat, bed, seabed: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 9.6), constrained_layout=True)
    gs = fig.add_gridspec(2, 2, height_ratios=[1.0, 1.0])
    xs_fine = np.linspace(X_RANGE[0], X_RANGE[1], 4001)
    dt = rough.summary.dt
    src, rec = rough.source_positions, rough.receiver_positions
    name = "sand" if seabed == "sand" else "p = 0"
    panels = [(gs[0, :], rough, None, f"(a) fractal {name} seabed, whole domain"),
              (gs[1, 0], rough, (0.0, 0.6, ZS, Z_BOTTOM), "(b) expanded view, source at top left"),
              (gs[1, 1], flat, None, f"(c) flat {name} seabed at the mean depth")]
    for spec, res, view, label in panels:
        sn = res.snapshots
        i = len(sn.time) - 1
        x, z = sn.x, sn.z
        depth = bed.depth(x) if res is rough else np.full_like(x, DEPTH)
        field = sn.pressure[i]
        if view is not None:
            cols = (x >= view[0]) & (x <= view[1])
            rows = (z >= view[2]) & (z <= view[3])
            field, x, z, depth = field[np.ix_(rows, cols)], x[cols], z[rows], depth[cols]
        img = log_normalise(field, dynamic_range_db=60.0)
        if seabed == "sand":
            # one mapping over the water and the sediment: grey levels compare across the seabed
            eq = histogram_equalise(img)
        else:
            # p = 0 on and below the seabed: equalise the water only, the seabed black
            water = z[:, None] < depth[None, :]
            eq = np.zeros_like(img)
            eq[water] = histogram_equalise(img[water])
        ax = fig.add_subplot(spec)
        ax.imshow(eq, cmap="gray", vmin=0, vmax=1, origin="upper", aspect="equal",
                  extent=(x[0], x[-1], z[-1], z[0]), interpolation="antialiased")
        xb = xs_fine[(xs_fine >= x[0]) & (xs_fine <= x[-1])]
        zb = bed.depth(xb) if res is rough else np.full_like(xb, DEPTH)
        ax.plot(xb, zb, color="C1", lw=0.9)
        ax.plot(src[:, 0], src[:, 1], "r*", ms=7)
        ax.plot(rec[:, 0], rec[:, 1], "c^", ms=5)
        ax.set_xlim(x[0], x[-1])
        ax.set_ylim(z[-1], z[0])
        ax.set_title(f"{label}: |p| at t/Δt = {round(sn.time[i] / dt)} (t = {sn.time[i] * 1e3:.3f} ms)",
                     fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
    if seabed == "sand":
        what = ("histogram-equalised over the water and the sediment (1700 m/s, 1900 kg/m³, 0.5 dB/λ) "
                "together")
    else:
        what = "histogram-equalised over the water (p = 0 below the seabed)"
    fig.suptitle(f"|p| log-normalised (60 dB), then {what}; the seabed in orange", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def make_signal_figure(rough, flat, ana, seabed: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ms = rough.time * 1e3
    p, q = rough.receiver_pressure[0], flat.receiver_pressure[0]
    env_p, env_q, env_r = ana["env"]
    name = "sand" if seabed == "sand" else "p = 0"
    fig, axes = plt.subplots(2, 1, figsize=(11, 7.5), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(t_ms, p, lw=0.6, color="0.45", label=f"fractal {name} seabed: pressure")
    ax.plot(t_ms, env_p, lw=1.2, color="C0", label=f"fractal {name} seabed: envelope (Hilbert)")
    ax.plot(t_ms, env_q, lw=1.0, ls="--", color="C3", label=f"flat {name} seabed at the mean depth: envelope")
    if env_r is not None:
        ax.plot(t_ms, env_r, lw=0.8, ls=":", color="k", label="flat p = 0 seabed: envelope")
    top = 1.1 * max(np.abs(p).max(), np.abs(q).max())
    for label, r in PATHS.items():
        ta = T_CENTRE + r / C
        ax.axvline(ta * 1e3, color="0.6", lw=0.6, ls=":")
        ax.text(ta * 1e3, top, label, rotation=90, fontsize=7, va="top", ha="right", color="0.3")
    ax.set_ylim(-1.1 * top, 1.1 * top)
    ax.set_ylabel("pressure (Pa)")
    title = (f"(a) receiver mid-way between source and seabed: peak in the flat echo's window "
             f"{ana['specular_peak_ratio']:.2f} x the flat one's; energy after it {ana['late_fraction']:.3f} of "
             f"the flat echo's (flat: {ana['late_fraction_flat']:.1e})")
    if env_r is not None:
        title += (f"\nflat sand echo / flat p = 0 echo {ana['flat_echo_ratio']:.3f} "
                  f"(Rayleigh |R| = {ana['rayleigh']:.4f})")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    ax = axes[1]
    ref = peak(env_q, rough.time, ECHO)
    db = lambda e: 20 * np.log10(np.maximum(e / ref, 1e-6))
    ax.plot(t_ms, db(env_p), lw=1.0, color="C0", label=f"fractal {name} seabed")
    ax.plot(t_ms, db(env_q), lw=1.0, ls="--", color="C3", label=f"flat {name} seabed")
    if env_r is not None:
        ax.plot(t_ms, db(env_r), lw=0.8, ls=":", color="k", label="flat p = 0 seabed")
    for ax_ in axes:
        ax_.axvspan(LATE[0] * 1e3, LATE[1] * 1e3, color="C2", alpha=0.12, lw=0)
    ax.text(0.5 * (LATE[0] + LATE[1]) * 1e3, 3, "window after the echo", ha="center", fontsize=8, color="C2")
    ax.set_ylim(-90, 15 if env_r is not None else 12)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel(f"envelope (dB re flat {name} echo peak)")
    ax.set_title(f"(b) envelopes in dB: in the shaded window the rough seabed returns {ana['late_ratio']:.0f} "
                 f"times the flat one's energy", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarse grid: 10 points per wavelength")
    parser.add_argument("--ppw", type=float, default=None, help="points per wavelength (overrides the size)")
    parser.add_argument("--seabed", choices=SEABEDS, default="sand",
                        help="a medium-sand fluid sediment (default) or the seed paper's p = 0 seabed")
    parser.add_argument("--out", default="examples/output", help="folder for the PNGs and HDF5")
    args = parser.parse_args(argv)
    ppw = args.ppw if args.ppw is not None else SIZES["quick" if args.quick else "full"]["ppw"]
    seabed = args.seabed
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = "fractal_seabed" if seabed == "sand" else "fractal_seabed_pressure_release"

    t0 = time.perf_counter()
    # 1. the two scenes as TOML text, parsed exactly as scene files would be
    text = scene_toml(ppw, "fractal", seabed)
    scene = parse_scene(text, name="fractal_seabed scene")
    flat_scene = parse_scene(scene_toml(ppw, "flat", seabed), name="fractal_seabed flat scene")
    bed = scene.seabed.shape                                # the FractalSeabed, z_b(x)
    # 2. run both and write the HDF5 files (receiver trace, injected signal, the snapshot),
    #    noting how each stepper treats the seabed; the flat run on the rough one's time steps
    form, runs = {}, {}
    t1 = time.perf_counter()
    rough = run_scene(scene, output=out / f"{stem}.h5", progress=False, overwrite=True,
                      callback=observer(form, "rough"))
    runs["rough"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    flat = run_scene(flat_scene, output=out / f"{stem}_flat.h5", progress=False, overwrite=True,
                     time_step=rough.summary.dt, callback=observer(form, "flat"))
    runs["flat"] = time.perf_counter() - t1
    # 3. reproducibility: the same text again (the fractal synthesised again from its seed)
    t1 = time.perf_counter()
    again = run_scene(parse_scene(text, name="fractal_seabed scene, again"), progress=False, overwrite=True)
    runs["again"] = time.perf_counter() - t1
    reproducible = bool(np.array_equal(again.receiver_pressure, rough.receiver_pressure))
    results = [rough, flat, again]
    # 4. (sand) the flat p = 0 seabed on the same time steps: the reference of the echo's
    #    reflection coefficient (same path, same spreading; p = 0 reflects with R = −1)
    reference = None
    if seabed == "sand":
        t1 = time.perf_counter()
        reference = run_scene(parse_scene(scene_toml(ppw, "flat", "pressure-release"),
                                          name="fractal_seabed flat p = 0 reference"),
                              output=out / f"{stem}_flat_pressure_release.h5", progress=False, overwrite=True,
                              time_step=rough.summary.dt,
                              callback=observer(form, "reference"))
        runs["reference"] = time.perf_counter() - t1
        results.append(reference)
    # 5. the measured figures from the traces
    ana = analyse(rough, flat, bed, reference)

    field_png, signal_png = out / f"{stem}_field.png", out / f"{stem}_signal.png"
    make_field_figure(rough, flat, bed, seabed, field_png)
    make_signal_figure(rough, flat, ana, seabed, signal_png)
    wall = time.perf_counter() - t0

    tile = rough.tile
    x = np.linspace(X_RANGE[0], X_RANGE[1], 20001)
    zb = bed.depth(x)
    h5 = [out / f"{stem}.h5", out / f"{stem}_flat.h5"]
    if reference is not None:
        h5.append(out / f"{stem}_flat_pressure_release.h5")
    figures = {k: v for k, v in ana.items() if k != "env"}
    figures.update(
        seabed=seabed,
        reproducible=reproducible,
        seabed_min=float(zb.min()), seabed_max=float(zb.max()),
        seabed_rms=float(np.std(bed.heights)),
        seabed_below_source=float(bed.depth(np.array([0.0]))[0]),
        seabed_max_slope=float(np.max(np.abs(np.diff(bed.heights) / np.diff(bed.nodes)))),
        seabed_max_step_rows=int(np.max(np.abs(np.diff(staircase(bed, tile))))),
        seabed_form=form.get("rough", (None,))[0], seabed_form_flat=form.get("flat", (None,))[0],
        seabed_mirror=form.get("rough", (None, None))[1], seabed_mirror_flat=form.get("flat", (None, None))[1],
        points_per_wavelength=scene.points_per_wavelength(),
        nodes=(tile.nz + 1, tile.nx + 1),              # absorbing-layer nodes included
        layer_cells=tile.pml,                          # (top, bottom, left, right)
        dt=rough.summary.dt,
        steps=rough.summary.steps,
        cell_updates=sum(r.summary.cell_updates for r in results),
        run_seconds=sum(r.summary.wall_seconds for r in results),
        run_seconds_each={k: round(v, 2) for k, v in runs.items()},
        wall_seconds=wall,
        png=[str(field_png), str(signal_png)],
        h5=[str(p) for p in h5],
    )
    if reference is not None:
        figures["seabed_form_reference"] = form.get("reference", (None,))[0]
    print(f"fractal seabed, {seabed} ({figures['points_per_wavelength']:g} points per wavelength): "
          f"{tile.nz + 1} x {tile.nx + 1} nodes (layers of {tile.pml} cells: top, bottom, left, right), "
          f"{len(results)} runs of {rough.summary.steps} steps in {figures['run_seconds']:.1f} s "
          f"({', '.join(f'{k} {v:.1f} s' for k, v in runs.items())}; {wall:.1f} s in all)")
    print(f"  seabed: z = {figures['seabed_min']:.4f} to {figures['seabed_max']:.4f} m, rms "
          f"{1e3 * figures['seabed_rms']:.2f} mm, {figures['seabed_below_source']:.4f} m below the source, "
          f"max slope {figures['seabed_max_slope']:.2f}, staircase steps of up to "
          f"{figures['seabed_max_step_rows']} rows; the stepper's seabed: rough {figures['seabed_form']}, "
          f"flat {figures['seabed_form_flat']}")
    if reference is not None:
        print(f"  flat sand echo / flat p = 0 echo (envelope peaks): {figures['flat_echo_ratio']:.4f}, "
              f"direct pulses {figures['direct_ratio']:.4f}, their ratio {figures['reflection']:.4f}; "
              f"Rayleigh |R| = {figures['rayleigh']:.4f} (lossless), {figures['rayleigh_lossy']:.4f} (0.5 dB/λ); "
              f"arg R {figures['reflection_phase']:+.2f} deg (Rayleigh {figures['rayleigh_phase']:+.2f}; measured "
              f"against the p = 0 mirror {1e3 * figures['mirror_offset']:.3f} mm below the seabed, "
              f"{figures['mirror_phase']:.2f} deg, and the direct pulses' {figures['direct_phase']:+.2f} deg)")
    print(f"  energy in {LATE[0] * 1e3:.3f}-{LATE[1] * 1e3:.3f} ms (after the echo) / flat echo energy: rough "
          f"{figures['late_fraction']:.3f}, flat {figures['late_fraction_flat']:.2e} "
          f"(ratio {figures['late_ratio']:.0f})")
    if reference is not None:
        print(f"  the same re the flat p = 0 echo's energy: rough sand {figures['late_fraction_re_pressure_release']:.4f}, "
              f"flat p = 0 {figures['late_fraction_flat_pressure_release']:.2e}")
    print(f"  peak in the flat specular echo's window, rough / flat: {figures['specular_peak_ratio']:.3f}")
    print(f"  max |rough - flat| before the first seabed echo ({1e3 * figures['t_first_seabed']:.3f} ms): "
          f"{figures['early_difference']:.2e} of the peak; same seed, same trace: {reproducible}")
    print(f"  wrote {field_png}, {signal_png} and {len(h5)} HDF5 files")
    return figures


if __name__ == "__main__":
    main()
