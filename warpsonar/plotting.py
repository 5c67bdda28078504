"""Figures of output files (matplotlib, the ``plot`` extra): snapshots, traces with envelopes,
beam patterns in dB (polar), beamformed images, and the sidescan waterfall.

``plot_output`` picks the panels by what a run file holds (``docs/cli.md``):

* **snapshots** of |p| when the file has snapshots (up to three), with the scene drawn on them
  (the seabed z_b(x) and its sediment layers, the objects' outlines, the absorbing sides) when
  the file's scene can be rebuilt (``warpsonar.output.file_scene``);
* **traces** of every receiver with its Hilbert envelope (always);
* a **beam pattern** (dB, polar) when the receivers lie on an arc around the first source
  (at least 5, all at the same distance within 1 %, spanning at least 10°);
* a **beamformed image** (near-field delay-and-sum, ``focus``) when
  the receivers form a line array (at least 3, on a straight line, equally spaced within 1 %).

A sidescan file (``warpsonar.sonar.sidescan``) is plotted as its waterfall
(``plot_sidescan``). Images of fields use ``field_image``: linear, log-normalised,
histogram-equalised, or log-normalised and then histogram-equalised (the seed paper's
processing, ``"log-equalised"``).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from warpsonar.errors import SceneError  # noqa: E402
from warpsonar.output import file_scene  # noqa: E402
from warpsonar.scene.media import Circle  # noqa: E402
from warpsonar.scene.signals import REFERENCE_PRESSURE  # noqa: E402
from warpsonar.processing import (beam_pattern, envelope, focus, histogram_equalise, log_normalise,  # noqa: E402
                                  point_angles)

log = logging.getLogger("warpsonar")


def _log_equalised(a, mask=None, dynamic_range_db: float = 60.0):
    img = log_normalise(a, dynamic_range_db=dynamic_range_db)
    out = np.zeros_like(img)
    sel = np.ones(img.shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    sel = sel & (img > 0)                     # below the dynamic range stays black
    if sel.any():
        out[sel] = histogram_equalise(img[sel])
    return out


SCALINGS = {"linear": lambda a: np.abs(a) / max(np.abs(a).max(), 1e-300),
            "log": log_normalise, "equalised": histogram_equalise, "log-equalised": _log_equalised}
#: What ``warpsonar plot --kind`` accepts: "auto" picks by the file's contents.
PLOT_KINDS = ("auto", "snapshots", "traces", "beam-pattern", "image", "waterfall")


def field_image(field, scale: str = "log-equalised", mask=None, dynamic_range_db: float = 60.0) -> np.ndarray:
    """|field| mapped to [0, 1] for display: ``"linear"`` (|p| / max), ``"log"`` (dB re the
    maximum, clipped at −``dynamic_range_db``), ``"equalised"`` (histogram equalisation) or
    ``"log-equalised"`` (log, then equalised over ``mask``, e.g. the water, among the values
    within the dynamic range; 0 outside it and below it)."""
    if scale not in SCALINGS:
        raise SceneError(f"scale = '{scale}' is not one of {', '.join(SCALINGS)}")
    a = np.nan_to_num(np.abs(np.asarray(field, dtype=float)))
    if scale == "log-equalised":
        return _log_equalised(a, mask, dynamic_range_db)
    if scale == "log":
        return log_normalise(a, dynamic_range_db=dynamic_range_db)
    return SCALINGS[scale](a)


def water_mask(scene, x, z) -> np.ndarray | None:
    """[len(z), len(x)]: True at the nodes in the water (above the seabed, outside every object)
    of ``scene``; None without a scene."""
    if scene is None:
        return None
    X, Z = np.meshgrid(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
    water = np.ones(X.shape, dtype=bool)
    if scene.seabed is not None:
        water &= Z < scene.seabed.shape.depth(np.asarray(x, dtype=float))[None, :]
    for ob in scene.objects:
        water &= ~ob.contains(X, Z)
    return water


#: What the grey levels of a snapshot mean, per scaling (the colour bar's label).
SCALE_LABELS = {"linear": "|p| / max |p|", "log": "|p| (dB re 1 µPa)",
                "equalised": "|p|, equalised rank", "log-equalised": "log |p|, equalised"}
#: The range of levels a ``"log"`` snapshot shows, below its loudest (dB).
DYNAMIC_RANGE_DB = 60.0
#: The width of a run's figure (inches).
FIGURE_WIDTH = 10.0
#: The least and the largest height of a snapshot's image (inches).
PANEL_HEIGHT = (1.5, 4.5)
#: How the scene is drawn on snapshots.
SCENE_STYLE = {"seabed": dict(color="#e0a040", lw=1.4), "layer": dict(color="#e0a040", lw=0.9, ls="--"),
               "rigid": dict(color="#ffe14d", lw=1.2), "pressure-release": dict(color="#ff6b6b", lw=1.2),
               "fluid": dict(color="#5cd6ff", lw=1.2), "absorbing": dict(color="#c77dff", lw=2.5, ls="--")}


def level_db(p) -> np.ndarray:
    """20 log₁₀(|p| / 1 µPa): a pressure (Pa) as a level in dB re 1 µPa (−inf for 0)."""
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.abs(np.asarray(p, dtype=float)) / REFERENCE_PRESSURE)


def plot_snapshot(ax, field, x, z, t, scale="log", sources=None, receivers=None, mask=None, legend=False,
                  scene=None, db_range=None, exaggeration: float = 1.0):
    """|p| image in the seed paper's style: black = 0 (or the range's floor), white = the
    largest |p|, z down. ``"log"`` shows |p| in dB re 1 µPa over ``db_range`` (low, high; default
    the 60 dB below this field's loudest), the other scalings [0, 1] (``field_image``; ``mask``:
    where ``"log-equalised"`` equalises, e.g. ``water_mask``). ``scene``: draw it on the image
    (``draw_scene``). ``exaggeration``: z drawn that many times longer than x. ``legend``: name
    the markers and the scene's parts. Returns the image (for a colour bar)."""
    extent = (x[0], x[-1], z[-1], z[0])
    if scale == "log":
        img = level_db(field)
        if db_range is None:
            top = float(np.nanmax(np.where(np.isfinite(img), img, -np.inf), initial=-np.inf))
            top = top if math.isfinite(top) else 0.0
            db_range = (top - DYNAMIC_RANGE_DB, top)
        vmin, vmax = db_range
        img = np.clip(np.nan_to_num(img, nan=vmin, neginf=vmin), vmin, vmax)
    else:
        img, vmin, vmax = field_image(field, scale, mask=mask), 0, 1
    im = ax.imshow(img, cmap="gray", origin="upper", extent=extent, vmin=vmin, vmax=vmax,
                   aspect=exaggeration, interpolation="nearest")
    if scene is not None:
        draw_scene(ax, scene, x)
    if sources is not None and len(sources):
        ax.plot(sources[:, 0], sources[:, 1], "r*", ms=6, label="source")
    if receivers is not None and len(receivers):
        ax.plot(receivers[:, 0], receivers[:, 1], "c^", ms=4, label="receiver")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best", framealpha=0.6)
    ax.set_title(f"t = {t * 1e6:.0f} µs" + (f" (z ×{exaggeration:.2g})" if exaggeration > 1 else ""), fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    return im


def draw_scene(ax, scene, x) -> list:
    """Draw ``scene`` on a snapshot's axes: the seabed z_b(x) as a line sampled at the nodes
    ``x`` (m) with the scene's own seabed function (gid ``"seabed"``), a fluid seabed's layer
    bottoms as dashed lines (``"seabed layer k"``), each object's outline (a patch, gid
    ``"object 'NAME'"``), and each absorbing side's layer inner edge, the domain's edge there
    (``"absorbing SIDE"``; the layers lie outside the domain, which is what a snapshot shows).
    Colours by material (``SCENE_STYLE``); each kind is labelled once for a legend. Returns the
    artists."""
    x = np.asarray(x, dtype=float)
    out, named = [], set()

    def label(kind: str, text: str) -> str:
        if kind in named:
            return "_" + text
        named.add(kind)
        return text

    sb = scene.seabed
    if sb is not None:
        rows = sb.boundaries(x)
        out += ax.plot(x, rows[0], gid="seabed", label=label("seabed", f"seabed ({sb.kind})"), **SCENE_STYLE["seabed"])
        for k in range(1, rows.shape[0]):
            out += ax.plot(x, rows[k], gid=f"seabed layer {k - 1}", label=label("layer", "sediment layer bottom"),
                           **SCENE_STYLE["layer"])
    for ob in scene.objects:
        kind = "fluid" if ob.is_fluid else str(ob.material)
        style = dict(SCENE_STYLE[kind], fill=False, gid=f"object '{ob.name}'", label=label(kind, f"{kind} object"))
        if isinstance(ob, Circle):
            patch = mpatches.Circle(ob.centre, ob.radius, **style)
        else:
            patch = mpatches.Polygon(np.array(ob.vertices), closed=True, **style)
        out.append(ax.add_patch(patch))
    (x0, x1), (z0, z1) = scene.domain.x, scene.domain.z
    edges = {"top": ((x0, x1), (z0, z0)), "bottom": ((x0, x1), (z1, z1)), "left": ((x0, x0), (z0, z1)),
             "right": ((x1, x1), (z0, z1))}
    for side in scene.boundary.sides("absorbing"):
        out += ax.plot(*edges[side], gid=f"absorbing {side}", clip_on=False,
                       label=label("absorbing", "absorbing layer, inner edge"), **SCENE_STYLE["absorbing"])
    return out


def snapshot_layout(width: float, depth: float, count: int) -> tuple[int, float, float]:
    """(columns, image height in inches, z exaggeration) of ``count`` snapshots of a domain
    ``width`` × ``depth`` (m) in a figure ``FIGURE_WIDTH`` wide: as many side by side as keep
    each image at least ``PANEL_HEIGHT[0]`` tall at its true aspect (one per row at the least);
    an image at most ``PANEL_HEIGHT[1]`` tall (narrower then); a domain so wide that even a
    full-width image is too thin is drawn with z exaggerated to the least height."""
    lo, hi = PANEL_HEIGHT
    aspect = depth / width
    usable = FIGURE_WIDTH - 3.2                       # the legend, the colour bar and the axis labels
    for cols in range(max(1, count), 0, -1):
        h = (usable - 0.7 * (cols - 1)) / cols * aspect
        if h >= lo:
            return cols, min(h, hi), 1.0
    return 1, lo, lo / h
def plot_traces(ax, time, traces, names, max_traces: int = 12):
    """Pressure traces (solid) with their Hilbert envelopes (dashed); at most ``max_traces``.
    Each trace is named with its peak level in dB re 1 µPa."""
    for tr, name in list(zip(traces, names))[:max_traces]:
        peak = float(np.max(np.abs(tr))) if len(tr) else 0.0
        line, = ax.plot(time * 1e3, tr, lw=0.8,
                        label=f"{name}: peak {level_db(peak):.1f} dB re 1 µPa" if peak > 0 else name)
        ax.plot(time * 1e3, envelope(tr), lw=0.8, ls="--", color=line.get_color())
    extra = len(names) - max_traces
    ax.set_title("pressure (solid) and Hilbert envelope (dashed)"
                 + (f"; {extra} more receivers not shown" if extra > 0 else ""), fontsize=9)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("pressure (Pa)")
    ax.legend(fontsize=7, ncol=max(1, min(4, len(names) // 4 + 1)))
    ax.grid(alpha=0.3)


# --------------------------------------------------------------------------- receiver layouts

def receiver_arc(receivers, centre, tolerance: float = 0.01, min_count: int = 5, min_span: float = 10.0):
    """The angles (degrees) of receivers on an arc around ``centre`` (same distance within
    ``tolerance``, at least ``min_count``, spanning ``min_span``°), or None."""
    p = np.asarray(receivers, dtype=float).reshape(-1, 2)
    if p.shape[0] < min_count or centre is None:
        return None
    r = np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1])
    if r.min() <= 0 or (r.max() - r.min()) > tolerance * r.mean():
        return None
    ang = point_angles(p, centre)
    return ang if np.ptp(ang) >= min_span else None


def receiver_line(receivers, tolerance: float = 0.01, min_count: int = 3):
    """The order (indices sorted along the line) of receivers forming a straight, equally
    spaced line array (within ``tolerance`` of the spacing), or None."""
    p = np.asarray(receivers, dtype=float).reshape(-1, 2)
    if p.shape[0] < min_count:
        return None
    c = p.mean(axis=0)
    u, s, vt = np.linalg.svd(p - c, full_matrices=False)
    along = (p - c) @ vt[0]
    across = (p - c) @ vt[1] if vt.shape[0] > 1 else np.zeros(len(p))
    order = np.argsort(along)
    d = np.diff(along[order])
    if d.min() <= 0:
        return None
    spacing = d.mean()
    if np.abs(across).max() > tolerance * spacing or np.ptp(d) > tolerance * spacing:
        return None
    return order


def plot_beam_pattern(ax, angles, level_db, floor_db: float = -40.0, title: str = ""):
    """A beam pattern in dB on a polar axis: θ from +x, positive downwards (z down, as the
    processing convention), radius from ``floor_db`` to 0 dB."""
    order = np.argsort(angles)
    th, lv = np.asarray(angles)[order], np.maximum(np.asarray(level_db)[order], floor_db)
    ax.plot(np.radians(th), lv, lw=1.2, marker=".", ms=3)
    ax.set_theta_zero_location("E")
    ax.set_theta_direction(-1)                 # z positive down: positive angles point down
    lo, hi = th.min(), th.max()
    pad = 0.05 * (hi - lo)
    ax.set_thetamin(max(-180.0, lo - pad))
    ax.set_thetamax(min(180.0, hi + pad))
    ax.set_ylim(floor_db, 0.0)
    ax.set_rlabel_position(lo)
    ax.set_title(title or "beam pattern (dB re max; θ from +x, down positive)", fontsize=9)
    ax.grid(alpha=0.4)


def _scene_of(f):
    """(the scene the file holds, rebuilt by ``file_scene``, or None; why it is None)."""
    if not str(f.attrs.get("scene_toml", "") or ""):
        return None, "the file holds no scene text (its scene was built in Python)"
    try:
        with file_scene(f) as scene:
            return scene, ""
    except Exception as e:                      # noqa: BLE001 - a figure should not fail on this
        return None, f"the file's scene cannot be rebuilt ({e if isinstance(e, SceneError) else repr(e)})"


_NO_SCENE = object()


def _emission_peak(signal, dt) -> tuple[float, float]:
    """(time of the envelope peak, length) of an injected signal, in s."""
    env = envelope(np.asarray(signal, dtype=float))
    if not env.max() > 0:
        return 0.0, 0.0
    on = np.nonzero(env > 1e-3 * env.max())[0]
    return float(np.argmax(env) * dt), float((on[-1] - on[0] + 1) * dt)


def beamformed_image(f, order=None, pixels: int = 160, scene=_NO_SCENE):
    """The near-field delay-and-sum image (``focus``) of a run file
    whose receivers form a line array: focused on a grid over the scene's domain (``pixels``
    along its longer side), transmitter at the first source, each trace gated to zero until
    its direct arrival from the transmitter has passed (|r_k − r_T| / c plus the pulse's
    length), t_emit the envelope peak of the injected signal; c the water's sound speed at
    the array (1500 m/s when the scene cannot be rebuilt; ``scene``: the file's, already rebuilt,
    or None). Returns the FocusedImage."""
    rec = np.asarray(f.receiver_positions, dtype=float)
    order = np.arange(len(rec)) if order is None else order
    rec, data = rec[order], np.asarray(f.receiver_pressure, dtype=float)[order]
    dt = float(f.time[1] - f.time[0])
    src = np.asarray(f.source_positions, dtype=float)[0]
    sc = scene
    if sc is _NO_SCENE:
        sc, why = _scene_of(f)
        if sc is None:
            log.warning("%s: the beamformed image assumes c = 1500 m/s", why)
    centre = rec.mean(axis=0)
    c = 1500.0
    if sc is not None:
        c = float(sc.water.sound_speed.sample(np.array([centre[0]]), np.array([centre[1]]))[0, 0])
        (x0, x1), (z0, z1) = sc.domain.x, sc.domain.z
    else:
        pts = np.vstack([rec, src[None, :]])
        span = max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]), 1e-3)
        x0, x1 = pts[:, 0].min() - span, pts[:, 0].max() + span
        z0, z1 = pts[:, 1].min() - span, pts[:, 1].max() + span
    t_emit, length = _emission_peak(f.source_signal[0], dt)
    gated = data.copy()
    t = np.asarray(f.time)
    for k in range(len(rec)):
        t_direct = math.hypot(*(rec[k] - src)) / c + 2 * length
        gated[k, t < t_direct] = 0.0
    h = max(x1 - x0, z1 - z0) / pixels
    xs = np.arange(x0, x1 + 0.5 * h, h)
    zs = np.arange(z0, z1 + 0.5 * h, h)
    return focus(gated, 1.0 / dt, rec, xs, zs, c, transmitter=src, t_emit=t_emit, t_start=float(t[0]))


def plot_focused_image(ax, img, sources=None, receivers=None, dynamic_range_db: float = 40.0):
    """|I| of a FocusedImage in dB re its maximum (``dynamic_range_db`` shown), z down."""
    mag = img.magnitude
    db = 20 * np.log10(np.maximum(mag / max(mag.max(), 1e-300), 10 ** (-dynamic_range_db / 20)))
    im = ax.imshow(db, cmap="magma", origin="upper", vmin=-dynamic_range_db, vmax=0, aspect="equal",
                   extent=(img.x[0], img.x[-1], img.z[-1], img.z[0]), interpolation="nearest")
    if sources is not None and len(sources):
        ax.plot(sources[:, 0], sources[:, 1], "c*", ms=7)
    if receivers is not None and len(receivers):
        ax.plot(receivers[:, 0], receivers[:, 1], "w^", ms=3)
    px, pz = img.peak()
    ax.set_title(f"beamformed image (delay-and-sum, dB re max); peak at x = {px:.3g} m, z = {pz:.3g} m",
                 fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    plt.colorbar(im, ax=ax, shrink=0.8, label="dB")


# --------------------------------------------------------------------------- figures

def output_panels(f) -> list[str]:
    """The panels ``plot_output`` draws for run file ``f`` with ``kind="auto"``."""
    panels = []
    if f.snapshots is not None and f.snapshots.shape[0] > 1:
        panels.append("snapshots")
    panels.append("traces")
    src = f.source_positions[0] if len(f.source_positions) else None
    if receiver_arc(f.receiver_positions, src) is not None:
        panels.append("beam-pattern")
    elif receiver_line(f.receiver_positions) is not None and src is not None:
        panels.append("image")
    return panels


def _why_not(kind: str) -> str:
    return {"snapshots": "the file has no snapshots (set [output] snapshot_interval)",
            "beam-pattern": "its receivers are not on an arc around the first source (at least 5 at one distance)",
            "image": "its receivers do not form a straight, equally spaced line array of at least 3",
            "waterfall": "it is not a sidescan file (warpsonar sidescan writes those)"}[kind]


def plot_output(f, path, scale: str = "log", max_snapshots: int = 3, kind: str = "auto") -> Path:
    """A PNG of run file ``f`` (an ``OutputFile``): the figure of ``output_figure``."""
    fig = output_figure(f, scale=scale, max_snapshots=max_snapshots, kind=kind)
    path = Path(path)
    try:
        fig.savefig(path, dpi=120)
    finally:
        plt.close(fig)
    return path


def output_figure(f, scale: str = "log", max_snapshots: int = 3, kind: str = "auto"):
    """The figure of run file ``f`` (an ``OutputFile``): the panels of ``output_panels``
    (``kind="auto"``), or the one panel ``kind`` names. Snapshots are laid out by the domain's
    aspect (``snapshot_layout``) and show the file's scene (``draw_scene``) when it can be
    rebuilt; when it cannot, they are drawn without it and a warning is logged. The caller
    closes the figure (``matplotlib.pyplot.close``)."""
    if kind not in PLOT_KINDS:
        raise SceneError(f"kind = '{kind}' is not one of {', '.join(PLOT_KINDS)}")
    if scale not in SCALINGS:
        raise SceneError(f"scale = '{scale}' is not one of {', '.join(SCALINGS)}")
    src = f.source_positions[0] if len(f.source_positions) else None
    possible = {"traces": True,
                "snapshots": f.snapshots is not None and f.snapshots.shape[0] > 1,
                "beam-pattern": receiver_arc(f.receiver_positions, src, min_count=3) is not None,
                "image": src is not None and receiver_line(f.receiver_positions) is not None,
                "waterfall": False}
    if kind == "auto":
        panels = output_panels(f)
    elif possible[kind]:
        panels = [kind]
    else:
        raise SceneError(f"cannot plot '{kind}' for this file: {_why_not(kind)}")
    nsnap = min(max_snapshots, f.snapshots.shape[0] - 1) if "snapshots" in panels else 0
    extra = [p for p in panels if p in ("beam-pattern", "image")]
    scene = _NO_SCENE
    if nsnap or "image" in extra:
        scene, why = _scene_of(f)
        if scene is None:
            log.warning("%s: the snapshots are drawn without the seabed, the objects and the absorbing sides"
                        if nsnap else "%s: the beamformed image assumes c = 1500 m/s", why)
    cols, img_h, exaggeration, snap_rows = 1, 0.0, 1.0, 0
    if nsnap:
        x, z = np.asarray(f.snapshot_x, dtype=float), np.asarray(f.snapshot_z, dtype=float)
        cols, img_h, exaggeration = snapshot_layout(float(x[-1] - x[0]), float(z[-1] - z[0]), nsnap)
        snap_rows = -(-nsnap // cols)
    heights = [img_h + 0.8] * snap_rows + ([3.2] if "traces" in panels else []) + [4.2] * len(extra)
    fig = plt.figure(figsize=(FIGURE_WIDTH, sum(heights) + 0.4), constrained_layout=True)
    gs = fig.add_gridspec(len(heights), cols, height_ratios=heights)
    row = 0
    if nsnap:
        picks = np.linspace(1, f.snapshots.shape[0] - 1, nsnap).round().astype(int)
        sc = scene if scene is not _NO_SCENE else None
        mask = water_mask(sc, f.snapshot_x, f.snapshot_z) if scale == "log-equalised" else None
        db_range = None
        if scale == "log":
            top = max(float(np.max(np.abs(f.snapshots[i]))) for i in picks)
            top_db = float(level_db(top)) if top > 0 else 0.0
            db_range = (top_db - DYNAMIC_RANGE_DB, top_db)
        axes = []
        for k, idx in enumerate(picks):
            axes.append(fig.add_subplot(gs[k // cols, k % cols]))
            im = plot_snapshot(axes[-1], f.snapshots[idx], f.snapshot_x, f.snapshot_z, f.snapshot_time[idx], scale,
                               f.source_positions, f.receiver_positions, scene=sc, mask=mask,
                               db_range=db_range, exaggeration=exaggeration)
        fig.colorbar(im, ax=axes, shrink=0.8, label=SCALE_LABELS[scale])
        handles, labels = axes[0].get_legend_handles_labels()
        if handles:
            fig.legend(handles, labels, loc="outside right upper", fontsize=7, framealpha=0.8)
        row += snap_rows
    if "traces" in panels:
        plot_traces(fig.add_subplot(gs[row, :]), f.time, f.receiver_pressure, f.receiver_names)
        row += 1
    for p in extra:
        if p == "beam-pattern":
            centre = f.source_positions[0]
            ang = point_angles(f.receiver_positions, centre)
            pat = beam_pattern(f.receiver_pressure, 1.0 / float(f.time[1] - f.time[0]), ang)
            r = float(np.mean(np.hypot(*(np.asarray(f.receiver_positions) - centre).T)))
            plot_beam_pattern(fig.add_subplot(gs[row, :], projection="polar"), pat.angles, pat.level_db,
                              title=f"beam pattern at r = {r:.3g} m from the source (pulse energy, dB re max; "
                                    f"θ from +x, down positive)")
        else:
            order = receiver_line(f.receiver_positions)
            img = beamformed_image(f, order, scene=scene)
            plot_focused_image(fig.add_subplot(gs[row, :]), img, f.source_positions, f.receiver_positions)
        row += 1
    fig.suptitle(run_title(f), fontsize=10, color="black" if f.attrs.get("complete", True) else "firebrick")
    return fig


def run_title(f) -> str:
    """A figure's title: the run's grid and status, and what stopped it if it did not complete."""
    a = f.attrs
    status = str(a.get("status", "complete"))
    grids = [f"{name}: h = {t['dx']:.3g} m, order {t['order']}" for name, t in (f.tiles or {}).items()]
    if not grids and a.get("dx") is not None:
        grids = [f"h = {a['dx']:.3g} m, order {a.get('order')}"]
    head = f"warpsonar run, {'; '.join(grids)}; {int(a.get('steps_done', 0))} of {int(a.get('steps', 0))} steps"
    if status == "complete":
        return head
    return f"{head} — {status.upper()}: {a.get('message', '')}"


def plot_sidescan(sf, path, dynamic_range_db: float = 60.0) -> Path:
    """The waterfall of a sidescan file (``warpsonar.sonar.sidescan.read_sidescan``): intensity
    against slant range c t / 2 (m, c the file's ``sound_speed``) across and line position (m)
    up, log-normalised (``dynamic_range_db``) and then histogram-equalised over the finished
    lines (unfinished lines stay black)."""
    inten = np.asarray(sf.intensity, dtype=float)
    ok = np.isfinite(inten)
    img = field_image(np.where(ok, inten, 0.0), "log-equalised", mask=ok, dynamic_range_db=dynamic_range_db)
    c = float(sf.attrs.get("sound_speed", 1500.0))
    rng = c * np.asarray(sf.time) / 2
    y = np.asarray(sf.line_position)
    dy = y[1] - y[0] if y.size > 1 else 1.0
    fig, ax = plt.subplots(figsize=(9, max(3.0, min(9.0, 1.5 + 0.08 * y.size))), constrained_layout=True)
    ax.imshow(img, cmap="copper", origin="lower", aspect="auto", vmin=0, vmax=1, interpolation="nearest",
              extent=(rng[0], rng[-1] if rng.size > 1 else 1.0, y[0] - dy / 2, y[-1] + dy / 2))
    done = int(ok.all(axis=1).sum()) if inten.size else 0
    a = sf.attrs
    how = ("matched filter, " if bool(a.get("matched_filter", False)) else "") + "envelope"
    tvg = a.get("tvg_exponent", float("nan"))
    if isinstance(tvg, float) and math.isfinite(tvg):
        how += f", TVG n = {tvg:g}"
    ax.set_title(f"sidescan waterfall: {done} of {y.size} lines ({how}; log {dynamic_range_db:g} dB, then "
                 f"histogram-equalised)", fontsize=9)
    ax.set_xlabel(f"slant range c·t/2 (m), c = {c:g} m/s")
    ax.set_ylabel("line position y (m)")
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
