"""The command line: ``warpsonar run | plan | rerun | info | plot | sidescan | study | stability``.

``main`` parses the arguments, sets up logging to stderr and hands the parsed arguments to one
``_cmd_*`` function per command, which calls the library (``warpsonar.runner``,
``warpsonar.plan``, ...), prints its result and returns the exit code. Bad input reaches the
user as one sentence from a ``SceneError``, never as a traceback. docs/cli.md describes every
command and option.

Exit codes: 0 success, 1 a run that failed (blew up, or its file could not be written where
asked), 2 bad input, 130 interrupted (Ctrl-C), 143 and 129 stopped by SIGTERM and SIGHUP (the
partial result written, as for Ctrl-C), 141 when the reader of stdout went away (a closed
pipe). Results go to stdout; logs, warnings and the progress bar go to stderr.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from warpsonar import __version__
from warpsonar.errors import SceneError

log = logging.getLogger("warpsonar")

EPILOG_RUN = """examples:
  warpsonar run                         # the built-in reference scene -> reference.h5
  warpsonar run scene.toml -o out.h5 --device cuda:0
  warpsonar run scene.toml --quick      # half resolution, a fast check
  warpsonar run scene.toml --tiles tiles/reference_seabed.toml   # on tiles (docs/tiles.md)
  warpsonar run scene.toml -o out.h5 --overwrite                 # replace a complete out.h5
the output file is checked before the run: a folder, an unwritable folder, a file that is not a
warpsonar output or (without --overwrite) a complete result is refused
"""


EPILOG_SIDESCAN = """examples:
  warpsonar sidescan seabed.toml --lines 64 --line-spacing 0.01 -o sidescan.h5 --png sidescan.png
  warpsonar sidescan seabed.toml --lines 8 --object-lines cylinder=0.02:0.05 --scheduler serial -o s.h5
  warpsonar sidescan seabed.toml --lines 256 --scheduler tcp://head:8786 -o big.h5   # an existing cluster
  (interrupted? run the same command again: the finished lines are not run again)
"""

EPILOG_PLOT = """what is drawn (--kind auto): a sidescan file -> its waterfall; a run file -> snapshots (if
any), every trace with its envelope, and a beam pattern in dB (receivers on an arc around the
source) or a beamformed image (receivers in a straight, equally spaced line).

examples:
  warpsonar plot reference.h5 -o reference.png
  warpsonar plot array.h5 --kind image
  warpsonar plot sidescan.h5
"""


EPILOG_STUDY = """examples:
  warpsonar study scene.toml --tiles tiles/a.toml tiles/b.toml --repeat 3 -o study.h5 --png study.png
  warpsonar study scene.toml --tiles tiles/*.toml --reference fine --csv study.csv
  warpsonar study scene.toml                   # the scene's own [grid] as the one configuration
prints a markdown table: cells, steps, cell updates, memory, wall seconds (median of the repeats),
Mcells/s and the error at every receiver against the exact solution (or a fine reference run)
"""

EPILOG_STABILITY = """examples:
  warpsonar stability --quick                 # every case, 10x fewer steps
  warpsonar stability                         # the full suite (10x the steps of --quick)
  warpsonar stability --case float32-1e6 --json stability.json
exit code 0 when every case behaves (the deliberately unstable one must be caught), 1 otherwise
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message):            # one sentence, exit code 2 (argparse's own convention)
        self.exit(2, f"warpsonar: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="warpsonar", description="FDTD simulation of the active-sonar process.")
    p.add_argument("--version", action="version", version=f"warpsonar {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv: debug)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    verbose = _Parser(add_help=False)                  # -v after the subcommand too
    verbose.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS, dest="verbose_here",
                         help="more log output (-vv: debug)")

    r = sub.add_parser("run", parents=[verbose], help="run a scene and write its HDF5 file", epilog=EPILOG_RUN,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("scene", nargs="?", help="scene TOML file (default: the built-in reference scene)")
    r.add_argument("-o", "--output", help="HDF5 file to write (default: the scene's [output] file)")
    r.add_argument("--device", default="cpu", help="Warp device: cpu (default), cuda, cuda:0, ...")
    r.add_argument("--quick", action="store_true", help="half the resolution (at least 6 PPW): a fast check")
    r.add_argument("--quiet", action="store_true", help="no progress bar, only warnings and errors")
    r.add_argument("--threads", type=int, help="CPU threads for the update (default: all cores)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace a complete result already in the output file")
    r.add_argument("--tiles", metavar="LAYOUT", help="run on a tile layout (a tiles/*.toml file, or 'auto': a "
                   "coarse water column over a fine band at the seabed, by the scene's [tiles] rule if it has "
                   "one); a scene with a [tiles] rule runs on its automatic layout without it")

    pn = sub.add_parser("plan", parents=[verbose], help="what a run will cost, before anything is allocated",
                        epilog="examples:\n  warpsonar plan scene.toml\n  warpsonar plan scene.toml --no-calibrate\n"
                               "  warpsonar plan scene.toml --exact --no-calibrate",
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    pn.add_argument("scene", nargs="?", help="scene TOML file (default: the built-in reference scene)")
    pn.add_argument("--device", default="cpu", help="Warp device to calibrate the run-time estimate on")
    pn.add_argument("--no-calibrate", action="store_true", help="no calibration run, no time estimate")
    pn.add_argument("--exact", action="store_true",
                    help="build the run's own discretisation (materials, interfaces) and count its device arrays "
                         "to the byte, with its exact time step (costs the host memory of the run's set-up; "
                         "default: estimates, nothing of the grid built)")
    pn.add_argument("--tiles", metavar="LAYOUT",
                    help="plan the run on a tile layout (a tiles/*.toml file, or 'auto')")
    pn.add_argument("--quick", action="store_true", help="plan what 'run --quick' does (half the resolution)")
    pn.add_argument("--threads", type=int,
                    help="CPU threads of the calibration, as 'run --threads' (default: all cores)")

    rr = sub.add_parser("rerun", parents=[verbose], help="run again the scene an output file holds, and say whether "
                        "the traces match", epilog="examples:\n  warpsonar rerun out.h5\n  warpsonar rerun out.h5 -o "
                        "again.h5\nexit code 0 when the traces match bit for bit, 1 when they differ",
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    rr.add_argument("file", help="a warpsonar output file")
    rr.add_argument("-o", "--output", help="write the new run to this HDF5 file too (default: no file)")
    rr.add_argument("--device", default="cpu", help="Warp device: cpu (default), cuda:0, ...")
    rr.add_argument("--overwrite", action="store_true", help="replace a complete result in --output")
    rr.add_argument("--quiet", action="store_true", help="no progress bar, only warnings and errors")

    i = sub.add_parser("info", parents=[verbose], help="summarise an output file",
                       epilog="example:\n  warpsonar info reference.h5",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    i.add_argument("file")

    pl = sub.add_parser("plot", parents=[verbose],
                        help="plot an output file as PNG: snapshots, traces with envelopes, beam "
                        "patterns, beamformed images, sidescan waterfalls", epilog=EPILOG_PLOT,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    pl.add_argument("file")
    pl.add_argument("-o", "--output", help="PNG file (default: the HDF5 name with .png)")
    pl.add_argument("--scale", choices=("linear", "log", "equalised", "log-equalised"), default="log",
                    help="snapshot image scaling (default: log-normalised; log-equalised: log, then histogram "
                    "equalisation)")
    pl.add_argument("--kind", choices=("auto", "snapshots", "traces", "beam-pattern", "image", "waterfall"),
                    default="auto", help="what to draw (default: auto, by what the file holds)")

    ss = sub.add_parser("sidescan", parents=[verbose],
                        help="run N sidescan lines (2-D slices) of a scene, in parallel, into one HDF5 "
                        "file and a waterfall PNG", epilog=EPILOG_SIDESCAN,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    ss.add_argument("scene", help="scene TOML file: the across-track plane (x range, z depth)")
    ss.add_argument("--lines", type=int, required=True, metavar="N", help="number of lines N (line k at y = k x spacing)")
    ss.add_argument("--line-spacing", type=float, default=None, metavar="M",
                    help="along-track spacing of the lines in m (default: 0.01)")
    ss.add_argument("--receiver", metavar="NAME", help="receiver whose trace makes the intensity (default: the first)")
    ss.add_argument("--object-lines", action="append", default=[], metavar="NAME=Y0:Y1",
                    help="object NAME is only in the lines with Y0 <= y <= Y1 (m); repeatable")
    ss.add_argument("--matched-filter", action="store_true", help="pulse-compress each trace before the envelope")
    ss.add_argument("--tvg", type=float, metavar="N", help="time-varying gain (c t / 2 / 1 m)^N (e.g. 0.5 or 1)")
    ss.add_argument("--fixed-seabed", action="store_true",
                    help="the same fractal seabed in every line (default: seed + k in line k)")
    ss.add_argument("--scheduler", metavar="ADDRESS|serial",
                    help="a Dask scheduler address, or serial (default: a LocalCluster on this machine's cores)")
    ss.add_argument("--workers", type=int, metavar="K",
                    help="LocalCluster worker processes (default: the usable cores)")
    ss.add_argument("--device", default="cpu", help="Warp device of every line: cpu (default), cuda:0, ...")
    ss.add_argument("--threads", type=int, metavar="T", help="CPU threads per line (default: 1 on Dask workers, all when serial)")
    ss.add_argument("--quick", action="store_true", help="every line at half the resolution (at least 6 PPW)")
    ss.add_argument("--quiet", action="store_true", help="no progress bar, only warnings and errors")
    ss.add_argument("--no-resume", action="store_true", help="run every line again, even those already finished")
    ss.add_argument("-o", "--output", required=True, help="HDF5 file to write (resumed if it is there)")
    ss.add_argument("--png", help="waterfall PNG to write (needs matplotlib)")

    sy = sub.add_parser("study", parents=[verbose],
                        help="error against run time of tile layouts (or the scene's own grid)",
                        epilog=EPILOG_STUDY, formatter_class=argparse.RawDescriptionHelpFormatter)
    sy.add_argument("scene", help="scene TOML file")
    sy.add_argument("--tiles", nargs="+", default=[], metavar="LAYOUT", help="tile-layout TOML files, one configuration each")
    sy.add_argument("--reference", choices=("exact", "fine"), default="exact",
                    help="the exact solution where the scene has one (default), else a fine reference run")
    sy.add_argument("--repeat", type=int, default=3, help="runs per configuration; the median time is reported")
    sy.add_argument("--device", default="cpu", help="Warp device: cpu (default), cuda:0, ...")
    sy.add_argument("--threads", type=int, default=1, metavar="T",
                    help="CPU worker threads of every configuration (default 1, so that the times compare)")
    sy.add_argument("-o", "--output", help="HDF5 file of everything (traces, references, figures)")
    sy.add_argument("--csv", metavar="FILE", help="the table as CSV too")
    sy.add_argument("--png", metavar="FILE", help="log-log plot of error against run time, Pareto front marked")

    st = sub.add_parser("stability", parents=[verbose],
                        help="run the suite of stiff and extreme cases long and check them for growth",
                        epilog=EPILOG_STABILITY, formatter_class=argparse.RawDescriptionHelpFormatter)
    st.add_argument("--quick", action="store_true", help="10x fewer steps per case")
    st.add_argument("--case", action="append", default=[], metavar="NAME", help="run only this case (repeatable)")
    st.add_argument("--list", action="store_true", help="list the cases and exit")
    st.add_argument("--device", default="cpu", help="Warp device: cpu (default), cuda:0, ...")
    st.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    return p


def _setup_logging(verbose: int, quiet: bool):
    level = {0: logging.WARNING, 1: logging.INFO}.get(verbose, logging.DEBUG)
    if quiet:
        level = logging.WARNING
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("warpsonar: %(levelname)s: %(message)s"))
    log.handlers[:] = [handler]
    log.setLevel(level)
    log.propagate = False


def _cmd_run(args) -> int:
    """``warpsonar run``: simulate a scene (or the built-in reference scene) into its HDF5 file.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``output``, ``device``, ``quick``, ``quiet``, ``threads``, ``overwrite``,
        ``tiles``.

    Returns
    -------
    int
        0, or 1 for a run that failed (the partial result written where the message says).
    """
    from warpsonar.runner import RunFailed, builtin_scene, run_scene
    from warpsonar.scene import load_scene

    scene = load_scene(args.scene) if args.scene else builtin_scene("reference")
    if args.threads is not None and args.threads < 1:
        raise SceneError(f"--threads {args.threads} must be at least 1")
    layout = None
    if args.tiles:
        from warpsonar.coupling.layout import load_layout

        layout = "auto" if args.tiles == "auto" else load_layout(args.tiles)
    if not args.quiet and (layout == "auto" or (layout is None and scene.tiles is not None)):
        from warpsonar.coupling.automatic import choose_layout
        from warpsonar.runner import quick_scene

        print(choose_layout(quick_scene(scene) if args.quick else scene).reason)   # as run_scene will choose
    progress = False if args.quiet else None
    try:
        where = {"scene_path": str(Path(args.scene).resolve()) if args.scene else "built-in scene 'reference'"}
        result = run_scene(scene, output=args.output, device=args.device, progress=progress,
                           quick=args.quick, threads=args.threads, layout=layout, overwrite=args.overwrite,
                           extra_attrs=where, keep=False)
    except RunFailed as e:
        where = f"; what was computed is in {e.path}" if e.path is not None and str(e.path) not in str(e) else ""
        print(f"warpsonar: run failed: {e}{where}", file=sys.stderr)
        return 1
    s = result.summary
    out = args.output or scene.output.file
    print(f"{out}: {s.cells} cells x {s.steps} steps = {s.cell_updates:.4g} cell updates in "
          f"{s.wall_seconds:.2f} s ({s.mcells_per_second:.0f} Mcells/s on {s.device}, {s.threads} thread"
          f"{'s' if s.threads > 1 else ''})")
    return 0


def _cmd_plan(args) -> int:
    """``warpsonar plan``: print what a run will cost before anything is allocated (``plan_run``).

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``device``, ``no_calibrate``, ``exact``, ``tiles``, ``quick``, ``threads``.

    Returns
    -------
    int
        0.
    """
    from warpsonar.plan import plan_run
    from warpsonar.runner import builtin_scene, quick_scene
    from warpsonar.scene import load_scene

    scene = load_scene(args.scene) if args.scene else builtin_scene("reference")
    if args.threads is not None and args.threads < 1:
        raise SceneError(f"--threads {args.threads} must be at least 1")
    layout = None
    if args.tiles or scene.tiles is not None:            # a [tiles] rule: its automatic layout
        from warpsonar.coupling.layout import load_layout

        layout = "auto" if not args.tiles or args.tiles == "auto" else load_layout(args.tiles)
    if args.quick:
        if layout is not None and layout != "auto":
            raise SceneError("--quick halves the scene's [grid] resolution, but a tile layout file sets every "
                             "tile's spacing itself: plan it without --quick, or with --tiles auto")
        scene = quick_scene(scene)
    plan = plan_run(scene, layout, device=args.device, calibrate=not args.no_calibrate, threads=args.threads,
                    exact=args.exact)
    print(plan.format())
    return 0


def _cmd_rerun(args) -> int:
    """``warpsonar rerun``: run again the scene an output file holds and compare the traces.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``output``, ``device``, ``overwrite``, ``quiet``.

    Returns
    -------
    int
        0 when the traces match bit for bit, 1 when they differ.
    """
    from warpsonar.output import read_output
    from warpsonar.runner import rerun

    _read(args.file, read_output)                     # one sentence for a file that is not one
    r = rerun(args.file, output=args.output, device=args.device, progress=False if args.quiet else None,
              overwrite=args.overwrite)
    n, m = r.result.receiver_pressure.shape
    if r.identical:
        print(f"{args.file}: rerun on {r.result.summary.device}: the traces match bit for bit ({n} receivers x "
              f"{m} samples)")
        return 0
    print(f"{args.file}: rerun on {r.result.summary.device}: the traces differ, by up to {r.max_difference:.3g} of "
          f"their peak (the file was made by warpsonar {read_output(args.file).attrs.get('warpsonar_version')} on "
          f"{read_output(args.file).attrs.get('device')})")
    return 1


def _info_sidescan(path) -> int:
    """``warpsonar info`` of a sidescan file: its lines, intensity image and run."""
    from warpsonar.sonar.sidescan import read_sidescan

    f = _read(path, read_sidescan)
    a = f.attrs
    done = int(f.line_complete.sum())
    print(f"{path}: warpsonar {a.get('warpsonar_version')} sidescan ({a.get('status')}), created {a.get('created')}")
    print(f"  lines: {done} of {f.line_complete.size} finished, y = {f.line_position[0]:.4g} .. "
          f"{f.line_position[-1]:.4g} m (spacing {a.get('line_spacing'):.4g} m)")
    print(f"  intensity: {f.intensity.shape[0]} x {f.intensity.shape[1]} samples (t = 0 .. "
          f"{f.time[-1] if f.time.size else 0:.4g} s, dt = {a.get('dt'):.4g} s), receiver '{a.get('receiver')}'"
          f"{', matched filter' if a.get('matched_filter') else ''}")
    print(f"  device {a.get('device')}, {a.get('scheduler')}, {a.get('lines_run')} lines run and "
          f"{a.get('lines_resumed')} resumed in {a.get('wall_seconds'):.2f} s")
    if a.get("message"):
        print(f"  message: {a['message']}")
    return 0


def _cmd_info(args) -> int:
    """``warpsonar info``: summarise an output file (a run's or a sidescan's).

    Parameters
    ----------
    args : argparse.Namespace
        ``file``.

    Returns
    -------
    int
        0.
    """
    from warpsonar.output import read_output
    from warpsonar.sonar.sidescan import is_sidescan_file

    if Path(args.file).is_file() and is_sidescan_file(args.file):
        return _info_sidescan(args.file)
    f = _read(args.file, read_output)
    a = f.attrs
    print(f"{args.file}: warpsonar {a.get('warpsonar_version')} ({a.get('status')}), created {a.get('created')}")
    grids = [(name, t["order"], t["dx"], t["dz"]) for name, t in f.tiles.items()] or \
        [("", a.get("order"), a.get("dx"), a.get("dz"))]
    for name, order, dx, dz in grids:
        print(f"  grid{f' {name}' if len(grids) > 1 else ''}: order {order}, dx = {dx:.4g} m, dz = {dz:.4g} m")
    print(f"  time: dt = {a.get('dt'):.4g} s, courant {a.get('courant'):.3f} of the stable limit, {a.get('dtype', '')}")
    layers = [int(v) for v in a.get("layer_cells", [])]
    if any(layers):
        print(f"  absorbing layers (cells top, bottom, left, right): {tuple(layers)}, "
              f"{a.get('layer_bytes', 0) / 2**20:.2f} MiB")
    print(f"  run: {a.get('cells')} cells x {a.get('steps_done')}/{a.get('steps')} steps, "
          f"{a.get('wall_seconds'):.3f} s, {a.get('mcells_per_second'):.0f} Mcells/s on {a.get('device')}")
    print(f"  receivers: {len(f.receiver_names)} x {f.time.size} samples "
          f"(t = 0 .. {f.time[-1] if f.time.size else 0:.4g} s)")
    for name, pos, tr in zip(f.receiver_names, f.receiver_positions, f.receiver_pressure):
        print(f"    {name:<16s} x = {pos[0]:.4g} m, z = {pos[1]:.4g} m, peak |p| = {abs(tr).max():.4g} Pa")
    if f.snapshots is not None:
        print(f"  snapshots: {f.snapshots.shape[0]} of {f.snapshots.shape[1]} x {f.snapshots.shape[2]} nodes")
    if a.get("message"):
        print(f"  message: {a['message']}")
    return 0


def _read(path, reader):
    """``reader(path)``, with a ``SceneError`` of one sentence for a path that is not a
    readable warpsonar file (a folder, missing, not HDF5, another HDF5 file, damaged)."""
    p = Path(path)
    if p.is_dir():
        raise SceneError(f"'{path}' is a folder, not a warpsonar output file: give the HDF5 file's name")
    if not p.is_file():
        raise SceneError(f"output file '{path}' does not exist")
    import h5py

    if not h5py.is_hdf5(p):
        raise SceneError(f"'{path}' is not an HDF5 file (or is truncated): give a file that warpsonar wrote")
    try:
        return reader(path)
    except KeyError as e:
        raise SceneError(f"'{path}' is an HDF5 file but not a warpsonar output (it has no {e})") from None
    except OSError as e:
        raise SceneError(f"'{path}' could not be read as a warpsonar output: it is truncated or damaged ({e})") \
            from None


def _cmd_plot(args) -> int:
    """``warpsonar plot``: draw an output file as PNG (a sidescan file as its waterfall).

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``output``, ``scale``, ``kind``.

    Returns
    -------
    int
        0 (the PNG's path printed).
    """
    from warpsonar.destination import check_destination
    from warpsonar.output import read_output
    from warpsonar.sonar.sidescan import is_sidescan_file, read_sidescan

    try:
        from warpsonar.plotting import plot_output, plot_sidescan
    except ImportError:
        raise SceneError("plotting needs matplotlib: pip install 'warpsonar[plot]'") from None
    out = Path(args.output) if args.output else Path(args.file).with_suffix(".png")
    check_destination(out, key="plot -o", suffixes=(".png",))
    if Path(args.file).is_file() and is_sidescan_file(args.file):
        if args.kind not in ("auto", "waterfall"):
            raise SceneError(f"--kind {args.kind} is not for a sidescan file, which is drawn as its waterfall "
                             f"(--kind waterfall or auto)")
        plot_sidescan(_read(args.file, read_sidescan), out)
    else:
        f = _read(args.file, read_output)
        plot_output(f, out, scale=args.scale, kind=args.kind)
    print(out)
    return 0


def _object_lines(values) -> dict:
    """``NAME=Y0:Y1`` options to {name: (y0, y1)}."""
    out = {}
    for v in values:
        name, eq, rest = v.partition("=")
        y0, colon, y1 = rest.partition(":")
        try:
            if not (eq and colon and name):
                raise ValueError
            out[name] = (float(y0), float(y1))
        except ValueError:
            raise SceneError(f"--object-lines '{v}' must be NAME=Y0:Y1 (the object's name and the along-track "
                             f"extent in m, e.g. cylinder=0.02:0.05)") from None
    return out


def _cmd_sidescan(args) -> int:
    """``warpsonar sidescan``: run the lines of a sidescan into one HDF5 file (resumed if it is
    there) and, with ``--png``, its waterfall.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``lines``, ``line_spacing``, ``receiver``, ``object_lines``,
        ``matched_filter``, ``tvg``, ``fixed_seabed``, ``scheduler``, ``workers``, ``device``,
        ``threads``, ``quick``, ``quiet``, ``no_resume``, ``output``, ``png``.

    Returns
    -------
    int
        0, or 1 when a line failed (the others kept in the file).
    """
    from warpsonar.destination import check_destination
    from warpsonar.scene import load_scene
    from warpsonar.sonar.sidescan import DEFAULT_LINE_SPACING, SidescanFailed, sidescan

    for opt, value, least in (("--lines", args.lines, 1), ("--workers", args.workers, 1),
                              ("--threads", args.threads, 1)):
        if value is not None and value < least:
            raise SceneError(f"{opt} {value} must be at least {least}")
    if args.line_spacing is not None and not args.line_spacing > 0:
        raise SceneError(f"--line-spacing {args.line_spacing:g} must be a positive distance in m")
    scene = load_scene(args.scene)
    check_destination(args.output, overwrite=True)          # a sidescan file there is resumed
    if args.png:
        check_destination(args.png, key="--png", suffixes=(".png",))
    try:
        r = sidescan(scene, lines=args.lines,
                     line_spacing=DEFAULT_LINE_SPACING if args.line_spacing is None else args.line_spacing,
                     receiver=args.receiver, matched_filter=args.matched_filter, tvg=args.tvg,
                     vary_seabed=not args.fixed_seabed, object_extent=_object_lines(args.object_lines),
                     output=args.output, png=args.png, scheduler=args.scheduler, workers=args.workers,
                     device=args.device, threads=args.threads, quick=args.quick,
                     progress=False if args.quiet else None, resume=not args.no_resume)
    except SidescanFailed as e:
        print(f"warpsonar: sidescan failed: {e}; the other lines are in {e.result.path}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as e:
        from warpsonar.errors import Terminated

        message = f"{e or 'interrupted'}; run the same command again to resume"
        again = Terminated(e.signum, message) if isinstance(e, Terminated) else KeyboardInterrupt(message)
        raise again from None
    run, resumed = len(r.lines_run), int(r.line_complete.sum()) - len(r.lines_run)
    print(f"{r.path}: {r.intensity.shape[0]} lines x {r.intensity.shape[1]} samples ({run} run, {resumed} resumed) "
          f"in {r.wall_seconds:.2f} s")
    if r.png is not None:
        print(r.png)
    return 0


def _cmd_study(args) -> int:
    """``warpsonar study``: error against run time of tile layouts (or the scene's own grid),
    printed as a markdown table.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``tiles``, ``reference``, ``repeat``, ``device``, ``threads``, ``output``,
        ``csv``, ``png``.

    Returns
    -------
    int
        0, or 1 when the study failed.
    """
    from warpsonar.destination import check_destination
    from warpsonar.scene import load_scene
    from warpsonar.studies.accuracy import Configuration, StudyFailed, configurations_from_files, run_study

    if args.threads < 1:
        raise SceneError(f"--threads {args.threads} must be at least 1")
    scene = load_scene(args.scene)
    for key, value, suffixes in (("-o/--output", args.output, None), ("--csv", args.csv, (".csv",)),
                                 ("--png", args.png, (".png",))):
        if value:                                            # checked before the study runs
            check_destination(value, overwrite=True, key=key, suffixes=suffixes)
    configs = configurations_from_files(args.tiles) if args.tiles else (Configuration("scene-grid"),)
    try:
        result = run_study(scene, configs, reference=args.reference, repeat=args.repeat, device=args.device,
                           threads=args.threads)
    except StudyFailed as e:
        print(f"warpsonar: study failed: {e}", file=sys.stderr)
        return 1
    print(result.markdown())
    if args.output:
        result.write_hdf5(args.output)
    if args.csv:
        Path(args.csv).write_text(result.csv())
    if args.png:
        result.plot(args.png)
    return 0


def _cmd_stability(args) -> int:
    """``warpsonar stability``: run the stability suite (or ``--list`` its cases).

    Parameters
    ----------
    args : argparse.Namespace
        ``quick``, ``case``, ``list``, ``device``, ``json``.

    Returns
    -------
    int
        0 when every case behaves (the deliberately unstable one caught), 1 otherwise.
    """
    import json

    from warpsonar.studies.stability import CASES, format_table, result_dict, run_suite

    names = {c.name for c in CASES}
    if args.list:
        for c in CASES:
            print(f"{c.name}: {c.description}{' (meant to fail: checks the detector)' if c.expect_failure else ''}")
        return 0
    for name in args.case:
        if name not in names:
            raise SceneError(f"--case {name} is not a stability case: choose one of {', '.join(sorted(names))} "
                             f"(warpsonar stability --list)")
    progress = None
    if sys.stderr.isatty():
        progress = lambda k, n, r: print(f"  [{k}/{n}] {r.case}: {r.verdict} ({r.seconds:.1f} s)", file=sys.stderr)
    results = run_suite(quick=args.quick, names=args.case or None, device=args.device, progress=progress)
    print(format_table(results))
    if args.json:
        Path(args.json).write_text(json.dumps([result_dict(r) for r in results], indent=1, default=str))
    bad = [r for r in results if not r.ok]
    for r in bad:
        print(f"warpsonar: case {r.case} failed: {r.message}", file=sys.stderr)
    return 1 if bad else 0


def _redirect_stdout():
    """Point stdout at /dev/null, so that Python's flush at exit meets no closed pipe."""
    import os

    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):            # stdout is not a file (captured, replaced)
        pass


def main(argv=None) -> int:
    """The ``warpsonar`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code (the module docstring).
    """
    from warpsonar.errors import Terminated
    from warpsonar.termination import handle_termination

    args = _parser().parse_args(argv)
    _setup_logging(args.verbose + getattr(args, "verbose_here", 0), getattr(args, "quiet", False))
    restore = handle_termination()           # SIGTERM, SIGHUP: as Ctrl-C, the partial result written
    try:
        return {"run": _cmd_run, "plan": _cmd_plan, "rerun": _cmd_rerun, "info": _cmd_info, "plot": _cmd_plot,
                "sidescan": _cmd_sidescan, "study": _cmd_study,
                "stability": _cmd_stability}[args.command](args)
    except SceneError as e:
        print(f"warpsonar: error: {e}", file=sys.stderr)
        return 2
    except Terminated as e:
        print(f"warpsonar: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt as e:
        print(f"warpsonar: {e or 'interrupted'}", file=sys.stderr)
        return 130
    except BrokenPipeError:                  # the reader went away (``warpsonar info f.h5 | head -1``)
        _redirect_stdout()
        return 141
    finally:
        restore()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
