"""warpsonar beside vectorised numpy and Devito on the peers' common problem, in one run.

The problem is the common one of the peer benchmarks (docs/benchmarks.md): N x N nodes,
dx = 1 mm, c = 1500 m/s, r = c Δt / h = 0.5 (absolute, so Δt is the peers' Δt), 500 steps,
75 kHz Ricker source at the centre, one receiver 100 cells to the right, float32,
pressure-release edges, no absorbing layer.

For warpsonar a ``warpsonar.grid.tiles.Tile`` and a ``warpsonar.solver.stepper.TileStepper`` are
built directly (no scene). Two things are timed, each with 1 and 2 CPU threads, after a warm-up:

* the interior update alone: the launches the stepper prepared for its workers' rows
  (``stepper.interior``, replayed by a :class:`warpsonar.solver.workers.StepPool` of their own; on
  CUDA the per-cell launch), ``steps`` times;
* full steps (``stepper.step()``: receivers, ghost fill, update, sources, clock).

Mcells/s = N² · steps / seconds, the median of ``--repeat`` runs. The peers run as
subprocesses of the shared scripts (``bench_numpy.py inplace``; ``bench_devito.py SO`` with
OpenMP on 1 and 2 threads when a python with Devito is given). Before every timed run the
script waits until the machine is idle and records how much CPU other processes used during it.

usage:
    python benchmarks/bench_cpu.py [--n 2000] [--steps 500] [--orders 2,4,8] [--repeat 3]
        [--devito-python PATH] [--device cpu|cuda:0] [--out results.json]
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from types import SimpleNamespace

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_PEERS = os.path.normpath(os.path.join(REPO, "..", "shared", "bench", "peers"))
BYTES_PER_CELL_F32 = 12          # read pⁿ, read pⁿ⁻¹, write pⁿ⁺¹: the least traffic of a cell update


# ---------------------------------------------------------------------------- machine load
def _cpu_busy_seconds() -> float:
    """CPU seconds spent by the whole machine (all CPUs) outside idle and iowait."""
    with open("/proc/stat") as f:
        fields = [int(v) for v in f.readline().split()[1:]]
    ticks = sum(fields) - fields[3] - fields[4]
    return ticks / os.sysconf("SC_CLK_TCK")


class LoadMonitor:
    """Waits for an idle machine and measures the CPU that other processes use meanwhile."""

    def __init__(self, threshold: float = 0.15, window: float = 2.0, max_wait: float = 600.0,
                 enabled: bool = True):
        self.threshold, self.window, self.max_wait, self.enabled = threshold, window, max_wait, enabled

    def wait_idle(self) -> float:
        """Seconds waited until one window had < ``threshold`` busy cores (-1: gave up)."""
        if not self.enabled:
            return 0.0
        start = time.monotonic()
        while True:
            before = _cpu_busy_seconds()
            time.sleep(self.window)
            cores_busy = (_cpu_busy_seconds() - before) / self.window
            if cores_busy < self.threshold:
                return round(time.monotonic() - start, 1)
            if time.monotonic() - start > self.max_wait:
                print(f"  (machine still busy after {self.max_wait:.0f} s: {cores_busy:.2f} cores; "
                      "timing anyway)", flush=True)
                return -1.0

    @staticmethod
    def own_cpu(children: bool) -> float:
        who = resource.RUSAGE_CHILDREN if children else resource.RUSAGE_SELF
        r = resource.getrusage(who)
        return r.ru_utime + r.ru_stime

    def measure(self, fn, children: bool = False):
        """Run ``fn`` after waiting for an idle machine; returns (result, load record)."""
        waited = self.wait_idle()
        own0, busy0, t0 = self.own_cpu(children), _cpu_busy_seconds(), time.perf_counter()
        result = fn()
        t1, busy1, own1 = time.perf_counter(), _cpu_busy_seconds(), self.own_cpu(children)
        wall = t1 - t0
        own = own1 - own0
        foreign = max(0.0, (busy1 - busy0) - own)
        return result, dict(waited_s=waited, wall_s=round(wall, 3), own_cpu_s=round(own, 3),
                            foreign_cpu_s=round(foreign, 3),
                            foreign_frac=round(foreign / wall, 3) if wall > 0 else 0.0)


# ---------------------------------------------------------------------------- machine info
def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cache_sizes() -> dict:
    """Cache sizes the kernel reports for CPU 0 (e.g. {'L1d': '32K', 'L3': '105M'})."""
    out = {}
    base = "/sys/devices/system/cpu/cpu0/cache"
    try:
        for idx in sorted(os.listdir(base)):
            d = os.path.join(base, idx)
            if not idx.startswith("index"):
                continue
            read = lambda name: open(os.path.join(d, name)).read().strip()
            level, kind, size = read("level"), read("type"), read("size")
            out[f"L{level}{'d' if kind == 'Data' else 'i' if kind == 'Instruction' else ''}"] = size
    except OSError:
        pass
    return out


def machine_info(wp, np_mod, devito_version: str | None) -> dict:
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        affinity = None
    return dict(platform=platform.platform(), python=platform.python_version(), cpu_model=cpu_model(),
                cores=os.cpu_count(), usable_cores=affinity, caches=cache_sizes(),
                warp=wp.__version__, numpy=np_mod.__version__, devito=devito_version,
                date=datetime.datetime.now().astimezone().isoformat(timespec="seconds"))


# ---------------------------------------------------------------------------- GPU helpers
def gpu_info(wp, device) -> dict:
    """Name, memory and bandwidth of a CUDA device: measured copy rate, theoretical if known."""
    info = dict(name=device.name, total_memory_gib=round(device.total_memory / 2**30, 1),
                arch=getattr(device, "arch", None))
    n = 64 * 2**20                                    # 64 Mi float32 = 256 MiB per array
    a = wp.zeros(n, dtype=wp.float32, device=device)
    b = wp.zeros(n, dtype=wp.float32, device=device)
    wp.copy(b, a)
    wp.synchronize_device(device)
    times = []
    for _ in range(10):
        t0 = time.perf_counter()
        wp.copy(b, a)
        wp.synchronize_device(device)
        times.append(time.perf_counter() - t0)
    info["copy_bandwidth_gbs"] = round(2 * 4 * n / min(times) / 1e9, 1)     # read + write
    try:  # theoretical peak: memory clock x bus width x 2 (DDR), if NVML is installed
        import pynvml
        pynvml.nvmlInit()
        h = pynvml.nvmlDeviceGetHandleByIndex(device.ordinal)
        clock_mhz = pynvml.nvmlDeviceGetMaxClockInfo(h, pynvml.NVML_CLOCK_MEM)
        bus_bits = pynvml.nvmlDeviceGetMemoryBusWidth(h)
        info["peak_bandwidth_gbs"] = round(clock_mhz * 1e6 * bus_bits / 8 * 2 / 1e9, 1)
    except Exception:
        info["peak_bandwidth_gbs"] = None
    return info


# ---------------------------------------------------------------------------- warpsonar
def load_common(peers: str):
    """common.py of the peers (constants, ricker, peak_time_us), loaded from its file."""
    spec = importlib.util.spec_from_file_location("peers_common", os.path.join(peers, "common.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class WarpsonarCase:
    """One stepper on the common problem, with its timed loops."""

    def __init__(self, common, order: int, device: str, threads: int):
        import numpy as np
        import warp as wp
        from warpsonar.grid.points import point_stencil
        from warpsonar.solver.stepper import SourceOperator, TileStepper
        from warpsonar.grid.tiles import Tile

        self.wp, self.np, self.common = wp, np, common
        n, dx = common.N, common.DX
        ext = (n - 1) * dx
        self.tile = Tile(extent=((0.0, ext), (0.0, ext)), divisions=(n - 1, n - 1), order=order)
        boundary = SimpleNamespace(top="pressure-release", bottom="pressure-release",
                                   left="pressure-release", right="pressure-release")
        self.steps = common.NT
        # common.SRC / REC are (row, col) = (z index, x index) of nodes
        (sz, sx), (rz, rx) = common.SRC, common.REC
        src = point_stencil(self.tile, boundary, (sx * dx, sz * dx), "bilinear", "source")
        rec = point_stencil(self.tile, boundary, (rx * dx, rz * dx), "bilinear", "receiver")
        n_samples = self.steps + 1
        # the peers add ricker[n] · Δt² c² / dx² after update n; the stepper adds Δt² s(tₙ) w / (dx dz)
        signal = (common.ricker(n_samples).astype(np.float64) * common.C0 ** 2)[None, :]
        self.stepper = TileStepper(self.tile, boundary, common.C0, common.DT, n_samples,
                                   SourceOperator((src,), signal), (rec,), dtype="float32",
                                   device=device, threads=threads)
        self.is_cuda = self.stepper.device.is_cuda
        self.threads_used = self.stepper.threads_used
        self._interior = None

    def _sync(self):
        if self.is_cuda:
            self.wp.synchronize_device(self.stepper.device)

    def reset(self):
        st = self.stepper
        st.parity = 0
        st.p.zero_()
        st.q.zero_()
        st.clock.zero_()
        st.record.zero_()
        self._sync()

    def update_only(self) -> float:
        """Seconds for ``steps`` interior updates alone (the prepared launches, nothing else)."""
        run = self._update_launcher()
        self._sync()
        t0 = time.perf_counter()
        for k in range(self.steps):
            run(k & 1)
        self._sync()
        return time.perf_counter() - t0

    def _update_launcher(self):
        """parity -> the stepper's prepared interior-update launches (``stepper.interior``, the
        rows of each worker) replayed by a pool of their own (on CUDA: one per-cell launch)."""
        from warpsonar.solver.workers import StepPool

        st = self.stepper
        if self._interior is None:
            self._interior = StepPool([[pw[par] for par in (0, 1)] for pw in st.interior], st.device)
        return self._interior.run

    def full_steps(self) -> float:
        """Seconds for ``steps`` full steps from rest (the receiver trace is kept)."""
        self.reset()
        st = self.stepper
        t0 = time.perf_counter()
        for _ in range(self.steps):
            st.step()
        self._sync()
        return time.perf_counter() - t0

    def trace(self):
        return self.stepper.receiver_record(self.steps + 1)[0]

    def warm_up(self, steps: int = 20):
        st = self.stepper
        self.reset()
        for _ in range(steps):
            st.step()
        run = self._update_launcher()
        for k in range(steps):
            run(k & 1)
        self._sync()
        self.reset()

    def close(self):
        if self._interior is not None:
            self._interior.close()
        self.stepper.close()


# ---------------------------------------------------------------------------- peers
def run_peer(monitor: LoadMonitor, cmd: list[str], cwd: str, env: dict, log) -> dict | None:
    """Run one peer script after waiting for idle; its last JSON line plus the load record."""
    e = dict(os.environ, **env)
    proc, load = monitor.measure(
        lambda: subprocess.run(cmd, cwd=cwd, env=e, capture_output=True, text=True), children=True)
    log.write(f"+ {' '.join(f'{k}={v}' for k, v in env.items())} {' '.join(cmd)}\n"
              f"{proc.stdout}{proc.stderr}\n")
    log.flush()
    lines = [ln for ln in proc.stdout.splitlines() if ln.lstrip().startswith("{")]
    if proc.returncode or not lines:
        print(f"  FAILED ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr[-800:]}", flush=True)
        return None
    d = json.loads(lines[-1])
    d.update(load)
    return d


def devito_version(python: str) -> str | None:
    try:
        r = subprocess.run([python, "-c", "import devito; print(devito.__version__)"],
                           capture_output=True, text=True, timeout=120)
        return r.stdout.strip() or None if r.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired):
        return None


# ---------------------------------------------------------------------------- report
def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def summarize(runs: list[dict], orders, thread_counts, max_foreign: float = 0.1) -> dict:
    """Medians per order and case over the clean runs (other processes used < ``max_foreign``
    of a core meanwhile); over all runs of a case where none was clean."""
    def pick(peer, order=None, threads=None, what=None):
        sel = [r for r in runs if r["peer"] == peer
               and (order is None or r.get("order") == order)
               and (threads is None or r.get("threads") == threads)
               and (what is None or r.get("what") == what)]
        clean = [r for r in sel if r.get("foreign_frac", 0.0) < max_foreign]
        return [r["mcells"] for r in (clean or sel)], len(clean), len(sel)

    summary = {}
    for o in orders:
        s, counts = {}, {}
        cases = {f"update_{th}": ("warpsonar", o, th, "update") for th in thread_counts}
        cases.update({f"step_{th}": ("warpsonar", o, th, "step") for th in thread_counts})
        if o == 2:
            cases["numpy"] = ("numpy", None, None, None)
        cases["devito_1"] = ("devito", o, 1, None)
        cases["devito_2"] = ("devito", o, 2, None)
        for key, sel in cases.items():
            vals, n_clean, n_all = pick(*sel)
            s[key] = median(vals)
            counts[key] = f"{n_clean}/{n_all} clean"
        s.setdefault("numpy", None)
        ref = s.get("update_2") or s.get("update_1")
        s["ratio_update2_devito2"] = round(ref / s["devito_2"], 3) if ref and s["devito_2"] else None
        peaks = [r["rec_peak_us"] for r in runs if r["peer"] == "warpsonar" and r["order"] == o
                 and "rec_peak_us" in r]
        s["rec_peak_us"] = median(peaks)
        s["runs"] = counts
        summary[str(o)] = s
    return summary


def fmt(v, digits=0):
    return "–" if v is None else f"{v:,.{digits}f}".replace(",", " ")


def cpu_table(summary: dict, orders) -> str:
    head = ("| order | warpsonar update 1 thr | update 2 thr | full step 2 thr | numpy (1 thr) "
            "| Devito 1 thr | Devito 2 thr | warpsonar 2-thr update / Devito 2-thr |")
    rows = [head, "|" + "---|" * 8]
    for o in orders:
        s = summary[str(o)]
        ratio = s.get("ratio_update2_devito2")
        rows.append(f"| {o} | {fmt(s.get('update_1'))} | {fmt(s.get('update_2'))} | {fmt(s.get('step_2'))} "
                    f"| {fmt(s.get('numpy')) if o == 2 else '–'} | {fmt(s.get('devito_1'))} "
                    f"| {fmt(s.get('devito_2'))} | {fmt(ratio, 2)}{'' if ratio is None else '×'} |")
    return "\n".join(rows)


def gpu_table(summary: dict, orders, gpu: dict) -> str:
    rows = ["| order | update Gcells/s | full step Gcells/s | update GB/s at 12 B/cell "
            "| copy bandwidth GB/s | peak bandwidth GB/s |", "|" + "---|" * 6]
    for o in orders:
        s = summary[str(o)]
        u, f = s.get("update_1"), s.get("step_1")
        rows.append(f"| {o} | {fmt(u and u / 1e3, 2)} | {fmt(f and f / 1e3, 2)} "
                    f"| {fmt(u and u * 1e6 * BYTES_PER_CELL_F32 / 1e9, 0)} "
                    f"| {fmt(gpu.get('copy_bandwidth_gbs'), 0)} | {fmt(gpu.get('peak_bandwidth_gbs'), 0)} |")
    return "\n".join(rows)


def report(summary: dict, orders, repeat: int, gpu: dict | None, expected_peak: float, have_devito: bool):
    """Print the table, the receiver sanity check and the 0.7x-Devito target."""
    print()
    if gpu is not None:
        print(f"GPU: {gpu['name']}, {gpu['total_memory_gib']} GiB, copy {gpu['copy_bandwidth_gbs']} GB/s, "
              f"peak {gpu['peak_bandwidth_gbs'] or 'unknown (no pynvml)'} GB/s")
        print(gpu_table(summary, orders, gpu))
    else:
        print(f"Mcells/s, median of {repeat} (runs disturbed by other processes left out where a clean one exists)")
        print(cpu_table(summary, orders))
    print()
    for o in orders:
        pk = summary[str(o)]["rec_peak_us"]
        ok = pk is not None and abs(pk - expected_peak) < 3.0
        print(f"sanity: order {o} receiver peak {fmt(pk, 1)} µs (expect ~{expected_peak:.1f} µs) "
              f"{'ok' if ok else 'CHECK'}")
    if have_devito and gpu is None:
        low = [o for o in orders if (summary[str(o)]["ratio_update2_devito2"] or 1e9) < 0.7]
        print("target 0.7× Devito 2-thread:", "met at every order" if not low
              else f"NOT met at order(s) {low}")
    for o in orders:
        print(f"  order {o} runs: " + ", ".join(f"{k} {v}" for k, v in summary[str(o)]["runs"].items()))


# ---------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=2000, help="nodes per side (default 2000)")
    ap.add_argument("--steps", type=int, default=500, help="time steps per run (default 500)")
    ap.add_argument("--orders", default="2,4,8", help="space orders, comma list (default 2,4,8)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each case (median; default 3)")
    ap.add_argument("--threads", default="1,2", help="CPU thread counts for warpsonar (default 1,2)")
    ap.add_argument("--devito-python", default=os.environ.get("DEVITO_PYTHON"),
                    help="a python with devito installed (default: $DEVITO_PYTHON; none: skip Devito)")
    ap.add_argument("--no-numpy", action="store_true", help="skip the numpy peer")
    ap.add_argument("--device", default="cpu", help="Warp device for warpsonar: cpu or cuda:0")
    ap.add_argument("--peers", default=DEFAULT_PEERS, help=f"the shared peer scripts (default {DEFAULT_PEERS})")
    ap.add_argument("--out", default="bench_cpu_results.json", help="JSON with every run and the machine")
    ap.add_argument("--idle-threshold", type=float, default=0.15,
                    help="busy cores below which the machine counts as idle (default 0.15)")
    ap.add_argument("--max-wait", type=float, default=600, help="longest wait for idle, seconds (default 600)")
    ap.add_argument("--no-wait", action="store_true", help="do not wait for an idle machine")
    ap.add_argument("--max-foreign", type=float, default=0.1,
                    help="runs during which other processes used more than this fraction of a core are "
                         "left out of the medians, where a clean run of the case exists (default 0.1)")
    ap.add_argument("--from-json", metavar="JSON", nargs="+",
                    help="only re-summarise the runs of earlier --out files, pooled (prints the table)")
    args = ap.parse_args(argv)

    if args.from_json:
        olds = []
        for path in args.from_json:
            with open(path) as f:
                olds.append(json.load(f))
        old = olds[0]
        runs = [r for o in olds for r in o["runs"]]
        summary = summarize(runs, old["orders"], old["threads"], args.max_foreign)
        have_devito = any(r["peer"] == "devito" for r in runs)
        report(summary, old["orders"], sum(o["repeat"] for o in olds), old.get("gpu"),
               old["problem"]["expected_peak_us"], have_devito)
        return

    orders = [int(o) for o in args.orders.split(",") if o]
    thread_counts = [int(t) for t in args.threads.split(",") if t]
    # the peers read N and NT from the environment: set both here and for every subprocess
    peer_env = dict(BENCH_N=str(args.n), BENCH_NT=str(args.steps))
    os.environ.update(peer_env)
    common = load_common(args.peers)
    assert common.N == args.n and common.NT == args.steps

    if REPO not in sys.path:
        sys.path.insert(0, REPO)
    import numpy as np
    import warpsonar  # noqa: F401  (sets Warp quiet)
    from warpsonar.solver import device as ws_device
    wp = ws_device.init()
    dev = ws_device.resolve(args.device)
    if dev.is_cuda:
        thread_counts = [1]           # one launch per step; CPU threads do not apply

    dv = devito_version(args.devito_python) if args.devito_python else None
    if args.devito_python and dv is None:
        print(f"warning: {args.devito_python} cannot import devito; Devito skipped", flush=True)
    run_devito = dv is not None
    machine = machine_info(wp, np, dv)
    gpu = gpu_info(wp, dev) if dev.is_cuda else None
    monitor = LoadMonitor(args.idle_threshold, max_wait=args.max_wait, enabled=not args.no_wait)
    cells_steps = args.n * args.n * args.steps

    print(f"# {machine['cpu_model']}, {machine['usable_cores']} usable cores, {machine['platform']}", flush=True)
    print(f"# warp {machine['warp']}, numpy {machine['numpy']}, devito {dv or 'skipped'}; "
          f"device {dev.alias}{' (' + gpu['name'] + ')' if gpu else ''}", flush=True)
    print(f"# problem: {args.n}² nodes, dx = {common.DX * 1e3:g} mm, c = {common.C0:g} m/s, "
          f"r = {common.COURANT:g}, dt = {common.DT:.4g} s, {args.steps} steps, float32", flush=True)

    runs = []
    log_path = os.path.splitext(args.out)[0] + ".log"
    with open(log_path, "w") as log:
        for rep in range(args.repeat):
            print(f"## repeat {rep + 1}/{args.repeat}", flush=True)
            for order in orders:
                for th in thread_counts:
                    case = WarpsonarCase(common, order, args.device, th)
                    try:
                        case.warm_up()
                        t_upd, load_u = monitor.measure(case.update_only)
                        t_step, load_s = monitor.measure(case.full_steps)
                        peak = common.peak_time_us(case.trace())
                    finally:
                        case.close()
                    for kind, t, load in (("update", t_upd, load_u), ("step", t_step, load_s)):
                        r = dict(peer="warpsonar", what=kind, order=order, threads=th,
                                 threads_used=case.threads_used, device=dev.alias, seconds=round(t, 4),
                                 mcells=round(cells_steps / t / 1e6, 1), **load)
                        if kind == "step":
                            r["rec_peak_us"] = round(peak, 1)
                        runs.append(r)
                    print(f"  warpsonar o{order} {th} thr (used {case.threads_used}): update "
                          f"{cells_steps / t_upd / 1e6:8.1f}  full step {cells_steps / t_step / 1e6:8.1f} "
                          f"Mcells/s  receiver peak {peak:.1f} µs  (foreign cpu {load_u['foreign_frac']:.2f}"
                          f"/{load_s['foreign_frac']:.2f})", flush=True)
            if not args.no_numpy:
                d = run_peer(monitor, [sys.executable, "bench_numpy.py", "inplace"], args.peers, peer_env, log)
                if d:
                    d.update(order=2, threads=1)
                    runs.append(d)
                    print(f"  numpy inplace: {d['mcells']:8.1f} Mcells/s  receiver peak {d['rec_peak_us']} µs "
                          f"(foreign cpu {d['foreign_frac']:.2f})", flush=True)
            if run_devito:
                for order in orders:
                    for th in (1, 2):
                        env = dict(peer_env, DEVITO_LANGUAGE="openmp", OMP_NUM_THREADS=str(th),
                                   DEVITO_LOGGING="PERF")
                        d = run_peer(monitor, [args.devito_python, "bench_devito.py", str(order)],
                                     args.peers, env, log)
                        if d:
                            d.update(order=order, threads=th)
                            runs.append(d)
                            print(f"  Devito so{order} {th} thr: {d['mcells']:8.1f} Mcells/s  "
                                  f"receiver peak {d['rec_peak_us']} µs (foreign cpu {d['foreign_frac']:.2f})",
                                  flush=True)
            elif rep == 0:
                print("  Devito skipped (give --devito-python or $DEVITO_PYTHON)", flush=True)

    summary = summarize(runs, orders, thread_counts, args.max_foreign)
    expected_peak = 1.5 / common.F0 * 1e6 + 100 * common.DX / common.C0 * 1e6   # delay + travel: ~86.7 µs
    report(summary, orders, args.repeat, gpu, expected_peak, run_devito)

    out = dict(machine=machine, gpu=gpu, device=dev.alias,
               problem=dict(N=args.n, steps=args.steps, dx=common.DX, c=common.C0, courant=common.COURANT,
                            dt=common.DT, f0=common.F0, src=common.SRC, rec=common.REC, dtype="float32",
                            boundary="pressure-release", expected_peak_us=round(expected_peak, 1)),
               orders=orders, threads=thread_counts, repeat=args.repeat, summary=summary, runs=runs,
               log=log_path)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    print(f"wrote {args.out} (peer output in {log_path})")


if __name__ == "__main__":
    main()
