"""``warpsonar study``: what each discretisation of a scene costs and what it gets right.

For each configuration (a tile layout, or the scene's own ``[grid]``) a study runs the scene
``repeat`` times and records the cells, steps, cell updates, device memory, the wall seconds
of the run (median of the repeats), the rate (cell updates / median seconds) and, at every
receiver, the error against a reference: max |error| / peak and the relative L2 error.

The reference is the exact solution where the scene has one (``exact_traces``: free
space, a half-space or an ideal waveguide by image sources, a point source over a flat fluid
bottom by wavenumber integration — ``warpsonar.studies.exact``), evaluated at each run's own sample
times; otherwise (``reference = "fine"``, or no exact solution) a run on one tile at half the
finest configuration's spacing, order 8 and courant 0.25, whose own error is estimated by
Richardson extrapolation from a second run at twice its spacing:
e_ref ≈ |p(h) − p(2h)| / (2^q − 1) with q = 8 (reported, so the floor of the study is known).

Results: a markdown or CSV table, an HDF5 file of everything, and a log–log plot of error
against run time with the Pareto front (no other configuration is both faster and more
accurate) marked.
"""

from __future__ import annotations

import logging
import math
import statistics
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from warpsonar.errors import SceneError

log = logging.getLogger("warpsonar")

RICHARDSON_ORDER = 8


class StudyFailed(Exception):
    """A configuration's run blew up (the study stops: its figures would mean nothing)."""


@dataclass(frozen=True)
class Configuration:
    """One discretisation of a scene: a tile layout (None: the scene's own ``[grid]``)."""

    name: str
    layout: object = None


@dataclass(frozen=True)
class ConfigurationResult:
    """What one configuration cost and how accurate it was."""

    name: str
    tiles: int
    cells: int
    steps: int
    cell_updates: int
    device_bytes: int
    wall_seconds: float              # median over the repeats
    wall_all: tuple[float, ...]
    mcells_per_second: float         # cell_updates / wall_seconds / 1e6
    max_error: tuple[float, ...]     # per receiver: max |p − p_ref| / max |p_ref|
    l2_error: tuple[float, ...]      # per receiver: ‖p − p_ref‖₂ / ‖p_ref‖₂
    time: np.ndarray = field(repr=False, default=None)
    traces: np.ndarray = field(repr=False, default=None)
    reference: np.ndarray = field(repr=False, default=None)

    @property
    def error(self) -> float:
        """The worst receiver's max |error| / peak."""
        return max(self.max_error)


@dataclass(frozen=True)
class StudyResult:
    """Every configuration's result, the reference used and the Pareto front."""

    scene_text: str
    reference: str                    # "exact: ..." or "fine: ..."
    reference_error: float | None     # Richardson estimate of a fine reference's own error
    receivers: tuple[str, ...]
    results: tuple[ConfigurationResult, ...]

    @property
    def pareto(self) -> tuple[str, ...]:
        """Configurations no other one beats in both run time and error."""
        out = []
        for r in self.results:
            if not any(o.wall_seconds <= r.wall_seconds and o.error <= r.error and
                       (o.wall_seconds < r.wall_seconds or o.error < r.error) for o in self.results):
                out.append(r.name)
        return tuple(out)

    def rows(self) -> list[dict]:
        front = set(self.pareto)
        out = []
        for r in self.results:
            row = dict(configuration=r.name, tiles=r.tiles, cells=r.cells, steps=r.steps, cell_updates=r.cell_updates,
                       memory_mib=r.device_bytes / 2 ** 20, wall_seconds=r.wall_seconds,
                       mcells_per_second=r.mcells_per_second, max_error=r.error,
                       l2_error=max(r.l2_error), pareto=r.name in front)
            for name, e, l2 in zip(self.receivers, r.max_error, r.l2_error):
                row[f"max_error[{name}]"] = e
                row[f"l2_error[{name}]"] = l2
            out.append(row)
        return out

    def markdown(self) -> str:
        head = ["configuration", "tiles", "cells", "steps", "cell updates", "memory (MiB)", "wall (s)", "Mcells/s",
                "max error", "L2 error", "Pareto"]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for row in self.rows():
            lines.append(f"| {row['configuration']} | {row['tiles']} | {row['cells']} | {row['steps']} | "
                         f"{row['cell_updates']:.4g} | {row['memory_mib']:.2f} | {row['wall_seconds']:.3g} | "
                         f"{row['mcells_per_second']:.0f} | {100 * row['max_error']:.3g} % | "
                         f"{100 * row['l2_error']:.3g} % | {'yes' if row['pareto'] else ''} |")
        lines.append("")
        lines.append(f"reference: {self.reference}" + (
            f" (its own error, Richardson estimate: {100 * self.reference_error:.2g} %)"
            if self.reference_error is not None else ""))
        return "\n".join(lines)

    def csv(self) -> str:
        rows = self.rows()
        keys = list(rows[0])
        out = [",".join(keys)]
        for row in rows:
            out.append(",".join(str(row[k]) for k in keys))
        return "\n".join(out) + "\n"

    def write_hdf5(self, path) -> Path:
        """Everything, atomically: per configuration its figures, traces and reference traces."""
        from warpsonar import __version__
        from warpsonar.output import write_atomic

        def write(f):
            f.attrs["warpsonar_version"] = __version__
            f.attrs["complete"] = True
            f.attrs["scene"] = self.scene_text
            f.attrs["reference"] = self.reference
            f.attrs["reference_error"] = np.nan if self.reference_error is None else self.reference_error
            f.attrs["pareto"] = ",".join(self.pareto)
            f.attrs["receivers"] = ",".join(self.receivers)
            for r in self.results:
                g = f.create_group(f"configurations/{r.name}")
                for k in ("tiles", "cells", "steps", "cell_updates", "device_bytes", "wall_seconds",
                          "mcells_per_second"):
                    g.attrs[k] = getattr(r, k)
                g.attrs["wall_seconds_all"] = np.array(r.wall_all)
                g.create_dataset("max_error", data=np.array(r.max_error))
                g.create_dataset("l2_error", data=np.array(r.l2_error))
                t = g.create_dataset("time", data=r.time)
                t.attrs["units"] = "s"
                p = g.create_dataset("pressure", data=r.traces)
                p.attrs["units"] = "Pa"
                q = g.create_dataset("reference", data=r.reference)
                q.attrs["units"] = "Pa"
                t.make_scale("time")
                p.dims[1].attach_scale(t)
                q.dims[1].attach_scale(t)
        return write_atomic(path, write)

    def plot(self, path) -> Path:
        """Error against run time, log–log, the Pareto front joined."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
        front = set(self.pareto)
        for r in self.results:
            ax.loglog(r.wall_seconds, 100 * r.error, "o", color="C3" if r.name in front else "C0")
            ax.annotate(r.name, (r.wall_seconds, 100 * r.error), textcoords="offset points", xytext=(4, 4), fontsize=7)
        pts = sorted((r.wall_seconds, 100 * r.error) for r in self.results if r.name in front)
        if len(pts) > 1:
            ax.loglog(*zip(*pts), "-", color="C3", lw=1, label="Pareto front")
            ax.legend(fontsize=8)
        ax.set_xlabel("wall time of the run (s, median)")
        ax.set_ylabel("max |error| / peak, worst receiver (%)")
        ax.set_title(f"error against run time; reference: {self.reference.split(':')[0]}", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        path = Path(path)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


# --------------------------------------------------------------------------- references

def exact_traces(scene):
    """A function (times → [n_receivers, n_t] exact pressure) for scenes with an exact
    solution, and a description; (None, why not) otherwise."""
    from warpsonar.studies import exact
    from warpsonar.scene import UniformSoundSpeed

    if not isinstance(scene.water.sound_speed, UniformSoundSpeed):
        return None, "the water's sound speed varies"
    if scene.objects:
        return None, "the scene has objects"
    b = scene.boundary
    if b.left != "absorbing" or b.right != "absorbing":
        return None, "the left and right sides are not absorbing"
    c = float(scene.water.sound_speed.value)
    z0 = scene.domain.z[0]
    refl = {"pressure-release": -1.0, "rigid": 1.0}
    sb = scene.seabed
    src = scene.sources
    recs = scene.receivers
    if sb is not None:
        from warpsonar.scene.seabed import FlatSeabed

        if not isinstance(sb.shape, FlatSeabed):
            return None, "the seabed is not flat"
        depth = float(sb.shape.depth_m) - z0
        if sb.is_fluid:
            if sb.layers or sb.sediment.attenuation > 0 or b.top not in ("absorbing", "pressure-release"):
                return None, "layered or lossy sediment, or a rigid surface, has no exact solution here"
            if any(r.position[1] - z0 >= depth for r in recs) or any(s.position[1] - z0 >= depth for s in src):
                return None, "a source or receiver lies in the sediment"
            surface = b.top == "pressure-release"
            w = scene.water

            def fluid(t):
                dt = float(t[1] - t[0])
                out = np.zeros((len(recs), len(t)))
                for s in src:
                    samples = s.signal(t)
                    for k, r in enumerate(recs):
                        out[k] += exact.fluid_bottom_2d(samples, dt, r.position[0] - s.position[0], s.position[1] - z0,
                                                        r.position[1] - z0, depth, c, w.density,
                                                        sb.sediment.sound_speed, sb.sediment.density,
                                                        surface=surface, threshold=1e-9)
                return out
            return fluid, f"exact: point source over a flat fluid bottom (wavenumber integration{', pressure-release surface' if surface else ''})"
        if b.top == "absorbing":
            return None, "an absorbing top over a reflecting seabed"
        r_top, r_bottom = refl[b.top], refl[sb.kind]
    else:
        if b.top == "absorbing" and b.bottom == "absorbing":
            depth, r_top, r_bottom = None, 0.0, 0.0
        elif b.top != "absorbing" and b.bottom == "absorbing":
            depth, r_top, r_bottom = None, refl[b.top], 0.0
        elif b.top != "absorbing" and b.bottom != "absorbing":
            depth, r_top, r_bottom = scene.domain.depth, refl[b.top], refl[b.bottom]
        else:
            return None, "an absorbing top over a reflecting bottom"

    def images(t):
        out = np.zeros((len(recs), len(t)))
        for s in src:
            for k, r in enumerate(recs):
                dx = r.position[0] - s.position[0]
                if r_top == 0.0 and depth is None:
                    out[k] += exact.free_field_2d(s.signal, math.hypot(dx, r.position[1] - s.position[1]), t, c)
                else:
                    out[k] += exact.waveguide_2d(s.signal, dx, s.position[1] - z0, r.position[1] - z0, t, c,
                                                 depth=depth, r_top=r_top, r_bottom=r_bottom)
        return out
    what = "free field" if (depth is None and r_top == 0.0) else ("half-space by images" if depth is None
                                                                  else "ideal waveguide by images")
    return images, f"exact: {what}"


# --------------------------------------------------------------------------- running

def _run(scene, layout, repeat: int, device: str, threads: int | None = 1):
    """(median seconds, all seconds, the last result, device bytes, tiles) of one configuration:
    a ``Simulation`` of the layout (no layout: the scene's own
    single tile)."""
    from warpsonar.solver.simulation import Simulation

    walls, res, nbytes, n_tiles = [], None, 0, 1
    for _ in range(repeat):
        sim = Simulation(scene, layout, device=device, threads=threads)
        try:
            res = sim.run(progress=False)
            nbytes, n_tiles = sim.device_bytes(), len(sim.tiles)
        finally:
            sim.close()
        if not res.summary.complete:
            raise StudyFailed(f"the run blew up: {res.summary.message}")
        walls.append(res.summary.wall_seconds)
    return statistics.median(walls), tuple(walls), res, nbytes, n_tiles


def _errors(p: np.ndarray, ref: np.ndarray) -> tuple[tuple, tuple]:
    mx, l2 = [], []
    for a, b in zip(p, ref):
        mx.append(float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)))
        l2.append(float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)))
    return tuple(mx), tuple(l2)


def _fine_reference(scene, configs, device):
    """A single-tile run at half the finest spacing, order 8, courant 0.25; and its Richardson
    error estimate from a run at twice that spacing."""
    from warpsonar.coupling.layout import resolve_layout
    from warpsonar.solver.simulation import Simulation

    h = scene.spacing()
    for c in configs:
        if c.layout is not None:
            h = min([h] + [min(t.dx, t.dz) for t in resolve_layout(c.layout, scene)])
    runs = []
    for hh in (h / 2, h):
        sc = scene.with_grid(dx=hh, order=8, courant=0.25, dtype="float64")
        sim = Simulation(sc, device=device)
        try:
            runs.append(sim.run(progress=False))
        finally:
            sim.close()
    fine, coarse = runs
    on_fine = np.array([np.interp(fine.time, coarse.time, q) for q in coarse.receiver_pressure])
    peak = np.abs(fine.receiver_pressure).max(axis=1)
    est = float(np.max(np.abs(fine.receiver_pressure - on_fine).max(axis=1) / peak)) / (2 ** RICHARDSON_ORDER - 1)
    return (trace_spline(fine.time, fine.receiver_pressure),
            f"fine: one tile at dx = {h / 2:.4g} m, order 8, courant 0.25, float64", est)


def trace_spline(time: np.ndarray, traces: np.ndarray):
    """times → traces [n, n_t] at those times: a cubic spline through the samples, 0 after the
    last one (a reference run or exact traces sampled once, compared with runs of other Δt)."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(time, traces, axis=1)

    def at(t):
        t = np.asarray(t)
        out = spline(np.clip(t, time[0], time[-1]))
        out[:, t > time[-1]] = 0.0
        return out
    return at


def run_study(scene, configurations, reference: str = "exact", repeat: int = 3, device: str = "cpu",
              threads: int | None = 1) -> StudyResult:
    """Run every configuration ``repeat`` times and compare it with the reference.

    Parameters
    ----------
    scene
        The ``Scene`` every configuration discretises.
    configurations
        ``Configuration`` objects, at least one, unique names.
    reference
        ``"exact"``: the scene's exact solution, or a fine reference run (with a warning)
        where it has none; ``"fine"``: a fine reference run.
    repeat
        Runs of each configuration; its time is their median.
    device
        The Warp device.
    threads
        On the CPU every configuration, of one tile or several, runs on this many worker
        threads (default one, so that the times compare; None: each takes its default, the
        usable cores that pay).

    Returns
    -------
    StudyResult
        Every configuration's result and the reference used.

    Raises
    ------
    SceneError
        For an unknown reference, no configurations, repeat < 1 or repeated names.
    """
    if reference not in ("exact", "fine"):
        raise SceneError(f"reference = {reference!r} must be 'exact' or 'fine'")
    if not configurations:
        raise SceneError("a study needs at least one configuration (a tile layout, or the scene's own grid)")
    if repeat < 1:
        raise SceneError(f"repeat = {repeat} must be at least 1")
    names = [c.name for c in configurations]
    if len(set(names)) != len(names):
        raise SceneError(f"configuration names must be unique, got {', '.join(names)}")
    ref_fn, why, ref_err = None, "", None
    if reference == "exact":
        ref_fn, why = exact_traces(scene)
        if ref_fn is None:
            log.warning("no exact solution for this scene (%s): using a fine reference run", why)
    if ref_fn is None:
        ref_fn, why, ref_err = _fine_reference(scene, configurations, device)
    results = []
    for c in configurations:
        med, walls, res, nbytes, n_tiles = _run(scene, c.layout, repeat, device, threads)
        ref = ref_fn(res.time)
        mx, l2 = _errors(res.receiver_pressure, ref)
        s = res.summary
        results.append(ConfigurationResult(
            name=c.name, tiles=n_tiles, cells=s.cells, steps=s.steps_done, cell_updates=s.cell_updates,
            device_bytes=nbytes, wall_seconds=med, wall_all=walls, mcells_per_second=s.cell_updates / med / 1e6,
            max_error=mx, l2_error=l2, time=res.time, traces=res.receiver_pressure, reference=ref))
        log.info("study %s: %.3g s, max error %.3g %%", c.name, med, 100 * max(mx))
    return StudyResult(scene_text=scene.text, reference=why, reference_error=ref_err,
                       receivers=tuple(r.name for r in scene.receivers), results=tuple(results))


def configurations_from_files(paths) -> tuple[Configuration, ...]:
    """One configuration per tile-layout file (named after the file)."""
    from warpsonar.coupling.layout import load_layout

    return tuple(Configuration(Path(p).stem, load_layout(p)) for p in paths)

