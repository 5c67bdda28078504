"""``warpsonar stability``: stiff and extreme cases run long and checked for growth.

Each case builds a small scene, starts it from random data (closed cases) or a pulse (open
ones), runs it for many steps and measures

* ``growth``: the slope of log max|p| against the step over the second half of the run, per
  step (0 for a bounded field; a mode growing as e^{γn} shows γ);
* ``energy drift``: |E/E₀ − 1| of the discrete energy the leapfrog conserves
  (``warpsonar.solver.energy``), for closed lossless cases;
* a blow-up: max|p| above 10⁶ × its start (or not finite) stops the case at once.

A case passes when nothing blew up, the last quarter's max|p| is at most twice the first
quarter's (closed cases) or below the early peak (open cases, which must decay), the fitted
growth over the fitted span is below ln 2 and the energy drift is within the precision's
bound (1e-8 for float64, 1e-3 for float32). A failing case names the setting to change. One
case, ``unstable-courant-1.05``, is meant to fail: it checks that the detector catches a
scheme run above its CFL limit (through the Python API with the safety check disabled) and
stops it before it overflows.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from warpsonar.solver.energy import discrete_energy
from warpsonar.coupling.tiled import per_node
from warpsonar.scene import (Boundary, Circle, Domain, FieldSoundSpeed, Fluid, GridSpec, OutputSpec, PointSource,
                             Receiver, Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FractalSeabed
from warpsonar.scene.signals import Ricker

log = logging.getLogger("warpsonar")

BLOW_UP = 1e6          # max|p| over its start at which a case is stopped
SAMPLES = 200          # max|p| samples over a run
CHECK = 25             # steps between blow-up checks


@dataclass(frozen=True)
class StabilityCase:
    """One case: ``build(quick)`` returns (scene, Simulation keyword arguments) or, for a case
    on tiles, (scene, keyword arguments, tile layout)."""

    name: str
    description: str
    build: Callable
    steps: int
    quick_steps: int
    closed: bool                 # started from random data in a closed box (energy measured)
    advice: str                  # the setting to change if it fails
    expect_failure: bool = False


@dataclass(frozen=True)
class StabilityResult:
    """What one case measured, and its verdict."""

    case: str
    steps: int
    steps_done: int
    growth_per_step: float
    energy_drift: float | None
    peak_ratio: float            # max|p| over the last quarter / over the first quarter
    verdict: str                 # "pass", "fail", or "fail (expected)" / "pass (unexpected)"
    message: str
    seconds: float

    @property
    def ok(self) -> bool:
        """Whether the case behaved as it should (an expected failure counts as ok)."""
        return self.verdict in ("pass", "fail (expected)")


# --------------------------------------------------------------------------- scenes

SILENT = Ricker(40e3, amplitude=0.0)


def _box(order, dtype="float64", n=(40, 32), h=1e-3, courant=0.9, seabed=None, objects=(), water=None,
         sides=("pressure-release", "rigid", "rigid", "pressure-release"), time_order=2) -> Scene:
    L, D = n[0] * h, n[1] * h
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=water or Water(1500.0),
                 boundary=Boundary(top=sides[0], bottom=sides[1], left=sides[2], right=sides[3]),
                 sources=(PointSource((0.2 * L, 0.2 * D), SILENT, "silent"),), receivers=(Receiver((0.8 * L, 0.2 * D), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=courant, dtype=dtype, time_order=time_order),
                 time=TimeSpec(1.0), output=OutputSpec("unused.h5"), seabed=seabed, objects=objects)


def _random_water(n=(40, 32), h=1e-3, seed=0) -> Water:
    rng = np.random.default_rng(seed)
    x, z = np.arange(n[0] + 1) * h, np.arange(n[1] + 1) * h
    return Water(FieldSoundSpeed(x, z, 1400.0 + 400.0 * rng.random((n[1] + 1, n[0] + 1))))


def _courant(order):
    return lambda quick: (_box(order, courant=0.99, water=_random_water(seed=order)), {})


def _contrast(order, time_order=2, water=None):
    def build(quick):
        sb = SeabedSpec(FractalSeabed(0.02, 1.5, 0.002, 0.02, (0.0, 0.04), seed=order), kind="fluid",
                        sediment=Fluid(5000.0, 2700.0))
        air = (Circle((0.02, 0.009), 0.004, Fluid(340.0, 1.2), name="air"),)
        return _box(order, courant=0.99, seabed=sb, objects=air, time_order=time_order, water=water), {}
    return build


def _open(order, ppw, seabed, quick, corner=False, dtype="float32", time_order=2):
    """A pulse in a domain with absorbing sides (the top pressure release at a corner case)."""
    src = Ricker(75e3)
    h = 1500.0 / (src.max_frequency() * ppw)
    L, D = 60 * h, 50 * h
    sides = dict(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing")
    pos = (0.1 * L, 0.1 * D) if corner else (0.5 * L, 0.3 * D)
    return Scene(domain=Domain((0.0, L), (0.0, D)), water=Water(1500.0), boundary=Boundary(**sides),
                 sources=(PointSource(pos, src, "tx"),), receivers=(Receiver((0.7 * L, 0.2 * D), "rx"),),
                 grid=GridSpec(dx=h, order=order, courant=0.9, dtype=dtype, time_order=time_order),
                 time=TimeSpec(1.0), output=OutputSpec("unused.h5"), seabed=seabed(L, D) if seabed else None), {}


def _fractal_pml(kind, time_order=2):
    def seabed(L, D):
        shape = FractalSeabed(0.7 * D, 1.6, 0.08 * D, 0.5 * L, (0.0, L), seed=7)
        if kind == "fluid":
            return SeabedSpec(shape, kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5))
        return SeabedSpec(shape, kind="pressure-release")
    return lambda quick: _open(4, 12, seabed, quick, time_order=time_order)


def _float_precision(dtype):
    return lambda quick: (_box(4, dtype=dtype, n=(24, 20), courant=0.9, water=_random_water((24, 20), seed=3)), {})


def _stack(hc, oc, r, of, zi, D, L=0.048, sides="pressure-release", fine_seabed=False, open_=False):
    """A coarse tile over a fine one (ratio r) in a box, as (scene, kw, layout)."""
    from warpsonar.coupling.layout import parse_layout

    lay = parse_layout(f"[[tile]]\nname = 'coarse'\nx = [0.0, {L!r}]\nz = [0.0, {zi!r}]\ndx = {hc!r}\norder = {oc}\n"
                       f"[[tile]]\nname = 'fine'\nx = [0.0, {L!r}]\nz = [{zi!r}, {D!r}]\ndx = {hc / r!r}\n"
                       f"order = {of}\n")
    if open_:
        src = PointSource((0.3 * L, 0.5 * zi), Ricker(75e3), "tx")
        bnd = Boundary(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing")
    else:
        src = PointSource((0.3 * L, 0.2 * zi), Ricker(10e3, amplitude=0.0), "silent")
        bnd = Boundary(top="pressure-release", bottom="pressure-release", left=sides, right=sides)
    seabed = None
    if fine_seabed:
        seabed = SeabedSpec(FractalSeabed(zi + 0.5 * (D - zi), 1.6, 0.1 * (D - zi), 0.5 * L, (0.0, L), seed=4),
                            kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5))
    scene = Scene(domain=Domain((0.0, L), (0.0, D)), water=Water(1500.0), boundary=bnd, sources=(src,),
                  receivers=(Receiver((0.7 * L, 0.5 * zi), "rx"),),
                  grid=GridSpec(dx=hc / r, order=of, courant=0.9, dtype="float64" if not open_ else "float32"),
                  time=TimeSpec(1.0), output=OutputSpec("unused.h5"), seabed=seabed)
    return scene, {}, lay


def _patch(open_=False):
    """A fine patch (2 mm order 8 around 1 mm order 4) in a box: inside the closed water, coupled
    on all four sides (four corners), random data; or on the absorbing bottom (three sides, two
    corners) holding a rough lossy sediment, a pulse. As (scene, kw, layout)."""
    from warpsonar.coupling.layout import parse_layout

    def build(quick):
        h, n, a, b = 2e-3, 60, 20, 40
        L = n * h
        t = lambda name, x, z, dx, o: (f"[[tile]]\nname = '{name}'\nx = [{x[0]!r}, {x[1]!r}]\nz = [{z[0]!r}, "
                                       f"{z[1]!r}]\ndx = {dx!r}\norder = {o}\n")
        x0, x1 = a * h, b * h
        z1 = L if open_ else x1
        text = (t("top", (0.0, L), (0.0, x0), h, 8) + t("left", (0.0, x0), (x0, z1), h, 8)
                + t("patch", (x0, x1), (x0, z1), h / 2, 4) + t("right", (x1, L), (x0, z1), h, 8))
        if not open_:
            text += t("bottom", (0.0, L), (x1, L), h, 8)
        if open_:
            scene = Scene(domain=Domain((0.0, L), (0.0, L)), water=Water(1500.0),
                          boundary=Boundary(top="pressure-release", bottom="absorbing", left="absorbing",
                                            right="absorbing"),
                          sources=(PointSource((0.4 * L, 0.2 * L), Ricker(40e3), "tx"),),
                          receivers=(Receiver((0.5 * L, 0.9 * L), "rx"),),
                          grid=GridSpec(dx=h / 2, order=4, courant=0.9, dtype="float32"), time=TimeSpec(1.0),
                          output=OutputSpec("unused.h5"),
                          seabed=SeabedSpec(FractalSeabed(0.85 * L, 1.6, 0.03 * L, 0.5 * L, (0.0, L), seed=5),
                                            kind="fluid", sediment=Fluid(1700.0, 1900.0, 0.5)))
        else:
            scene = _box(4, n=(n, n), h=h, courant=0.9, sides=("pressure-release",) * 4)
            scene = dataclasses.replace(scene, grid=dataclasses.replace(scene.grid, dx=h / 2))
        return scene, {}, parse_layout(text)
    return build


def _thin_copy(quick, time_order=2):
    """Three order-8 tiles of one spacing (copy edges), the middle one 8 cells thick (the least a
    copy of 7 rows each way allows), closed, random c: (scene, kw, layout)."""
    from warpsonar.coupling.layout import parse_layout

    scene = _box(8, n=(39, 40), courant=0.9, water=_random_water((39, 40), seed=8), time_order=time_order)
    z = (0.0, 0.016, 0.024, 0.04)
    lay = parse_layout("".join(f"[[tile]]\nname = 't{k}'\nx = [0.0, 0.039]\nz = [{z[k]!r}, {z[k + 1]!r}]\n"
                               f"dx = 1e-3\norder = 8\n" for k in range(3)))
    return scene, {}, lay


def _unstable(quick):
    """Uniform c: the CFL bound is sharp there (with a random c, 1.05 x the bound of its fastest
    node can still be stable)."""
    return _box(4, courant=0.5), dict(courant=1.05, allow_unstable=True)


CASES: tuple[StabilityCase, ...] = (
    *(StabilityCase(f"courant-0.99-order-{o}", f"closed box, random c (1400–1800 m/s), courant 0.99, order {o}",
                    _courant(o), 100_000, 10_000, True, "lower [grid] courant") for o in (2, 4, 6, 8)),
    *(StabilityCase(f"contrast-air-rock-order-{o}",
                    f"air pocket (340 m/s, 1.2 kg/m³) in water over a rough rock seabed (5000 m/s, 2700 kg/m³), "
                    f"courant 0.99, order {o}", _contrast(o), 100_000, 10_000, True,
                    "lower [grid] courant or use [grid] averaging = \"harmonic\"") for o in (4, 8)),
    StabilityCase("ppw-4", "a Ricker pulse at 4 points per wavelength, absorbing sides, order 4",
                  lambda quick: _open(4, 4, None, quick), 50_000, 5_000, False,
                  "raise [grid] ppw (4 is far too coarse for accuracy, but must stay stable)"),
    StabilityCase("pressure-release-corner", "absorbing sides meeting a pressure-release surface at a corner, "
                  "the source next to it", lambda quick: _open(4, 10, None, quick, corner=True), 50_000, 5_000,
                  False, "thicken the absorbing layer ([boundary.absorbing] cells)"),
    StabilityCase("fractal-seabed-pml", "a rough pressure-release fractal seabed running into the absorbing sides",
                  _fractal_pml("pressure-release"), 50_000, 5_000, False, "lower [grid] courant"),
    StabilityCase("fractal-sediment-pml", "a rough lossy sediment (0.5 dB/λ) running into the absorbing sides and bottom",
                  _fractal_pml("fluid"), 50_000, 5_000, False, "lower [grid] courant"),
    *(StabilityCase(f"time-order-4-order-{o}", f"the modified-equation correction (time order 4) at courant 0.99: "
                    f"random c (1400–1800 m/s), an air pocket, a rough rock seabed, closed, order {o}",
                    _contrast(o, 4, _random_water(seed=o)), 100_000, 10_000, True, "use [grid] time_order = 2")
      for o in (2, 8)),
    StabilityCase("time-order-4-pml", "the correction beside a rough lossy sediment running into the absorbing "
                  "sides and bottom", _fractal_pml("fluid", 4), 50_000, 5_000, False, "use [grid] time_order = 2"),
    StabilityCase("time-order-4-copies", "the correction across two copy edges (three order-8 tiles of one "
                  "spacing, the middle one 8 cells thick), closed, random c, courant 0.9",
                  lambda quick: _thin_copy(quick, 4), 50_000, 5_000, True, "use [grid] time_order = 2"),
    StabilityCase("float64-1e6", "closed box, random c, float64, 10⁶ steps", _float_precision("float64"),
                  1_000_000, 100_000, True, "use float64"),
    StabilityCase("float32-1e6", "the same box in float32 over 10⁶ steps (round-off must not grow)",
                  _float_precision("float32"), 1_000_000, 100_000, True, "use [grid] dtype = \"float64\""),
    StabilityCase("tiles-ratio-8", "a coarse order-4 tile over a fine order-4 tile 8 times finer, closed, random data",
                  lambda quick: _stack(8e-3, 4, 8, 4, 0.096, 0.12), 50_000, 5_000, True,
                  "use a smaller refinement ratio (2 to 4) between neighbouring tiles"),
    StabilityCase("tiles-thin-band", "a fine band as thin as the coarse halo it holds (12 mm: order 8 at 3 mm over order 2 at 1 mm)",
                  lambda quick: _stack(3e-3, 8, 3, 2, 0.06, 0.072), 50_000, 5_000, True,
                  "make the thin tile thicker"),
    StabilityCase("tiles-thin-copy", "three order-8 tiles of one spacing at copy edges, the middle one 8 cells "
                  "thick (the least its copies allow), closed, random c", _thin_copy, 50_000, 5_000, True,
                  "make the thin tile thicker"),
    StabilityCase("tiles-rigid-sides", "rigid left and right sides meeting a 1:2 interface (order 8 at 2 mm over "
                  "order 4 at 1 mm), closed, random data",
                  lambda quick: _stack(2e-3, 8, 2, 4, 0.06, 0.096, sides="rigid"), 50_000, 5_000, True,
                  "make the sides pressure-release or absorbing"),
    StabilityCase("tiles-absorbing-across-interface", "absorbing sides and bottom crossing a 1:3 interface, "
                  "meeting the pressure-release surface at the corners, a pulse",
                  lambda quick: _stack(3e-3, 4, 3, 4, 0.054, 0.075, open_=True), 50_000, 5_000, False,
                  "thicken the absorbing layer ([boundary.absorbing] cells)"),
    StabilityCase("tiles-fractal-sediment-pml", "a rough lossy sediment in the fine tile running into the absorbing "
                  "sides and bottom", lambda quick: _stack(3e-3, 4, 3, 4, 0.054, 0.084, fine_seabed=True, open_=True),
                  50_000, 5_000, False, "lower [grid] courant"),
    StabilityCase("tiles-patch-corners", "a fine patch inside closed water, coupled on four sides with four "
                  "corners (order 8 at 2 mm around order 4 at 1 mm), random data", _patch(), 50_000, 5_000, True,
                  "put the fine tile across the whole width (a stack)"),
    StabilityCase("tiles-patch-absorbing", "a fine patch on the absorbing bottom (three coupled sides, two corners) "
                  "holding a rough lossy sediment, its bands crossing the layers, a pulse", _patch(open_=True),
                  50_000, 5_000, False, "thicken the absorbing layer ([boundary.absorbing] cells)"),
    StabilityCase("unstable-courant-1.05", "courant 1.05 through the Python API with the safety check disabled: "
                  "must be detected and stopped", _unstable, 20_000, 20_000, True,
                  "courant must stay below 1", expect_failure=True),
)


# --------------------------------------------------------------------------- running

def run_case(case: StabilityCase, quick: bool = False, device: str = "cpu") -> StabilityResult:
    """Run one case and judge it (see the module docstring)."""
    from warpsonar.solver.simulation import Simulation

    built = case.build(quick)
    scene, kw = built[0], built[1]
    layout = built[2] if len(built) > 2 else None
    steps = case.quick_steps if quick else case.steps
    t0 = time.perf_counter()
    sim = Simulation(scene, layout, device=device, check_interval=0, **kw)
    energy = lambda: discrete_energy(sim)
    injected = max(s_.injected_bound for s_ in sim.steppers)
    lossless = all(s_.medium is None or not s_.medium.mechanisms for s_ in sim.steppers)
    dtype = scene.grid.dtype
    try:
        rng = np.random.default_rng(len(case.name))
        if case.closed and layout is not None:
            for s_, fa in zip(sim.steppers, sim.coupling.factors):
                p0 = rng.standard_normal(s_.tile.shape) * (per_node(fa.node) > 0)
                p0[0] = p0[-1] = p0[:, 0] = p0[:, -1] = 0.0
                s_.set_fields(p0, p0)
        elif case.closed:
            p0 = rng.standard_normal(sim.tile.shape)
            if sim.medium is not None:
                p0 = p0 * (sim.medium.k_unrelaxed > 0)
            sim.set_initial(p0)
        every = max(1, steps // SAMPLES)
        peaks, done, message = [], 0, ""
        sim.step()
        done = 1
        energy0 = energy() if case.closed and lossless else None
        # the scale a growth is measured against: the start of a closed case, the largest
        # amplitude the sources can put in for an open one (it starts from rest)
        start = sim.max_abs() if case.closed else max(injected, sim.max_abs())
        start = start or 1.0
        while done < steps and not message:
            n = min(every, steps - done)
            while n > 0 and not message:         # checked every CHECK steps: stopped long before overflow
                k = min(CHECK, n)
                sim.advance(k)
                done, n = done + k, n - k
                m = sim.max_abs()
                if not math.isfinite(m) or m > BLOW_UP * start:
                    how = "not finite" if not math.isfinite(m) else f"{m / start:.3g} x its start"
                    message = f"blew up at step {done}: max |p| = {m:.3g} ({how})"
            if not message:
                peaks.append(m)
        drift = None
        if energy0 is not None and not message:
            drift = abs(energy() / energy0 - 1)
    finally:
        sim.close()
    peaks = np.array(peaks, dtype=float)
    q = max(1, len(peaks) // 4)
    finite = np.isfinite(peaks).all() and len(peaks) > 0
    ratio = float(peaks[-q:].max() / peaks[:q].max()) if finite and peaks[:q].max() > 0 else math.inf
    half = peaks[len(peaks) // 2:]
    growth = math.inf
    if finite and len(half) >= 2 and np.all(half > 0):
        growth = float(np.polyfit(np.arange(len(half)) * every, np.log(half), 1)[0])
    elif finite and len(half) >= 2:
        growth = 0.0
    problems = []
    if message:
        problems.append(message)
    else:
        span = len(half) * every
        if growth * span > math.log(2):
            problems.append(f"max |p| grows by e^{growth * span:.2f} over the last {span} steps")
        if case.closed and ratio > 2:
            problems.append(f"max |p| at the end is {ratio:.3g} x its early value")
        if not case.closed and ratio > 1:
            problems.append(f"the field does not decay (end / early max |p| = {ratio:.3g})")
        bound = 1e-8 if dtype == "float64" else 1e-3
        if drift is not None and drift > bound:
            problems.append(f"the discrete energy drifts by {drift:.2e} (bound {bound:g} for {dtype})")
    failed = bool(problems)
    if case.expect_failure:
        verdict = "fail (expected)" if failed else "pass (unexpected)"
    else:
        verdict = "fail" if failed else "pass"
    text = "; ".join(problems) if problems else "bounded"
    if failed and not case.expect_failure:
        text += f": {case.advice}"
    if not failed and case.expect_failure:
        text = f"an unstable configuration was not detected: {case.advice}"
    return StabilityResult(case=case.name, steps=steps, steps_done=done, growth_per_step=growth, energy_drift=drift,
                           peak_ratio=ratio, verdict=verdict, message=text, seconds=time.perf_counter() - t0)


def run_suite(quick: bool = False, names=None, device: str = "cpu", progress=None) -> tuple[StabilityResult, ...]:
    """Run the cases (all, or those named) and return their results in order.

    Parameters
    ----------
    quick
        Each case built small and run for its ``quick_steps``.
    names
        The cases to run (default all).
    device
        The Warp device.
    progress
        ``progress(done, total, result)`` after each case.
    """
    cases = CASES if not names else tuple(c for c in CASES if c.name in set(names))
    out = []
    for k, case in enumerate(cases):
        res = run_case(case, quick=quick, device=device)
        log.info("stability %s: %s (%s) in %.1f s", case.name, res.verdict, res.message, res.seconds)
        if progress:
            progress(k + 1, len(cases), res)
        out.append(res)
    return tuple(out)


def format_table(results) -> str:
    """The results as a markdown table."""
    rows = ["| case | steps | growth per step | energy drift | end / early max|p| | verdict | note |",
            "|---|---|---|---|---|---|---|"]
    for r in results:
        drift = "–" if r.energy_drift is None else f"{r.energy_drift:.1e}"
        growth = "–" if not math.isfinite(r.growth_per_step) else f"{r.growth_per_step:+.1e}"
        ratio = "–" if not math.isfinite(r.peak_ratio) else f"{r.peak_ratio:.3g}"
        rows.append(f"| {r.case} | {r.steps_done} of {r.steps} | {growth} | {drift} | {ratio} | {r.verdict} | {r.message} |")
    return "\n".join(rows)


def result_dict(r: StabilityResult) -> dict:
    return dataclasses.asdict(r)
