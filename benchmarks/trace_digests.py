"""The traces of every shipped scene and tile layout, as digests: a refactoring that leaves the
operator unchanged leaves them bit for bit.

Each configuration is a shipped scene (``warpsonar/scenes/``, ``examples/scenes/``) run as a
user runs it (its own ``[grid]``, or its ``[tiles]`` rule), on each tile layout of ``tiles/``
that names it (tiles/README.md), on its automatic layout's tiles (``auto_layout``: what
``--tiles auto`` runs where the tiles pay), and the tiled layouts with time order 4.
For each run it stores the SHA-256 of the receiver traces (float64, the scene's receiver order)
and of the snapshots, Δt and the step count; for the configurations the test suite compares
(``quick``) also the traces themselves in float32 (``.npz`` beside the ``.json``), so that a
run on another processor, where the native loops may be compiled with other instructions, can
still be compared sample by sample.

usage:
    python benchmarks/trace_digests.py --write [--only NAME ...]     # store the digests
    python benchmarks/trace_digests.py [--only NAME ...]             # compare with them

``--write`` replaces ``tests/data/trace_digests.{json,npz}``; the comparison prints one line
per configuration (``same``, or the largest difference relative to the trace's peak) and exits 1
when any differs. ``tests/validation/test_trace_digests.py`` compares the small configurations
(those marked ``quick``) in the test suite. About 12 minutes for all on a 2-core VM, most of it
the deep column's 0.75 mm tile.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import logging
import pathlib
import platform
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DATA = ROOT / "tests" / "data"
SCENES = {
    "reference": "warpsonar/scenes/reference.toml",
    "tiled_seabed": "examples/scenes/tiled_seabed.toml",
    "seabed_column": "examples/scenes/seabed_column.toml",
    "seabed_target": "examples/scenes/seabed_target.toml",
    "seabed_column_deep": "examples/scenes/seabed_column_deep.toml",
}
#: (name, scene, layout file or "auto" or None, time order or None, quick): the configurations.
#: ``quick`` ones run in the test suite (a few seconds each on the CPU).
CONFIGS = (
    ("reference", "reference", None, None, True),
    ("reference+reference_seabed", "reference", "tiles/reference_seabed.toml", None, True),
    ("tiled_seabed", "tiled_seabed", None, None, False),
    ("tiled_seabed+auto", "tiled_seabed", "auto", None, True),
    ("tiled_seabed+reference_seabed_2mm", "tiled_seabed", "tiles/reference_seabed_2mm.toml", None, True),
    ("tiled_seabed+reference_seabed_patch", "tiled_seabed", "tiles/reference_seabed_patch.toml", None, True),
    ("tiled_seabed+reference_seabed_patch+t4", "tiled_seabed", "tiles/reference_seabed_patch.toml", 4, True),
    ("tiled_seabed+reference_seabed_uniform_1mm", "tiled_seabed", "tiles/reference_seabed_uniform_1mm.toml",
     None, False),
    ("seabed_column", "seabed_column", None, None, False),
    ("seabed_column+seabed_column_2mm", "seabed_column", "tiles/seabed_column_2mm.toml", None, False),
    ("seabed_column+seabed_column_2mm+t4", "seabed_column", "tiles/seabed_column_2mm.toml", 4, False),
    ("seabed_column+seabed_column_3mm", "seabed_column", "tiles/seabed_column_3mm.toml", None, False),
    ("seabed_column+seabed_column_uniform_1mm", "seabed_column", "tiles/seabed_column_uniform_1mm.toml",
     None, False),
    ("seabed_column+seabed_column_uniform_1.5mm", "seabed_column", "tiles/seabed_column_uniform_1.5mm.toml",
     None, False),
    ("seabed_column+seabed_column_uniform_2mm", "seabed_column", "tiles/seabed_column_uniform_2mm.toml",
     None, True),
    ("seabed_column+seabed_column_uniform_2mm+t4", "seabed_column", "tiles/seabed_column_uniform_2mm.toml",
     4, True),
    ("seabed_target", "seabed_target", None, None, False),
    ("seabed_target+auto", "seabed_target", "auto", None, False),
    ("seabed_target+seabed_target_band", "seabed_target", "tiles/seabed_target_band.toml", None, False),
    ("seabed_target+seabed_target_patch", "seabed_target", "tiles/seabed_target_patch.toml", None, False),
    ("seabed_column_deep+seabed_column_deep_2mm+t4", "seabed_column_deep", "tiles/seabed_column_deep_2mm.toml",
     4, False),
    ("seabed_column_deep+seabed_column_deep_uniform_2mm", "seabed_column_deep",
     "tiles/seabed_column_deep_uniform_2mm.toml", None, False),
    ("seabed_column_deep+seabed_column_deep_uniform_1.5mm", "seabed_column_deep",
     "tiles/seabed_column_deep_uniform_1.5mm.toml", None, False),
    ("seabed_column_deep+seabed_column_deep_uniform_1mm", "seabed_column_deep",
     "tiles/seabed_column_deep_uniform_1mm.toml", None, False),
    ("seabed_column_deep+seabed_column_deep_uniform_0.75mm+t4", "seabed_column_deep",
     "tiles/seabed_column_deep_uniform_0.75mm.toml", 4, False),
)


def machine() -> str:
    """The processor and Warp version: bit-identity is promised on one of each."""
    import warp

    model = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
        flags = next(line for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines()
                     if line.startswith("flags"))
        model += " " + hashlib.sha256(flags.encode()).hexdigest()[:12]
    except (OSError, StopIteration):
        pass
    return f"{model}; warp {warp.__version__}"


def digest(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()


def run_config(scene_key: str, layout: str | None, time_order: int | None):
    """The :class:`~warpsonar.solver.simulation.SimulationResult` of one configuration (threads: 2)."""
    import warpsonar as ws

    scene = ws.load_scene(ROOT / SCENES[scene_key])
    if time_order is not None:
        scene = dataclasses.replace(scene, grid=dataclasses.replace(scene.grid, time_order=time_order))
    if layout == "auto":                 # the automatic layout's tiles, whether or not choose_layout runs them
        layout = ws.auto_layout(scene)
    elif layout is not None:
        layout = ws.load_layout(ROOT / layout)
    return ws.run_scene(scene, output=False, layout=layout, progress=False, threads=2)


def record(result) -> dict:
    snaps = result.snapshots
    return {"dt": float(result.summary.dt), "steps": int(result.summary.steps),
            "traces": digest(result.receiver_pressure),
            "snapshots": digest(snaps.pressure) if snaps is not None else None}


def compare(name: str, stored: dict, stored_traces: np.ndarray, result) -> tuple[bool, str]:
    """(same, a line saying how): bit for bit, else the largest difference of any trace
    relative to that trace's peak."""
    now = record(result)
    if now == stored:
        return True, "same, bit for bit"
    p = result.receiver_pressure
    if stored_traces is None:
        return False, f"differs in {', '.join(k for k in now if now[k] != stored.get(k))} (no stored traces)"
    if p.shape != stored_traces.shape:
        return False, f"shape {p.shape} against stored {stored_traces.shape} (dt {now['dt']:.6g} against {stored['dt']:.6g})"
    from warpsonar.runner import trace_difference

    rel = trace_difference(p, stored_traces)
    parts = [k for k in now if now[k] != stored.get(k)]
    return False, f"differs in {', '.join(parts)}: largest trace difference {rel:.3e} of the peak"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="store the digests (tests/data/trace_digests.*)")
    ap.add_argument("--only", nargs="*", default=None, help="configuration names (default: all)")
    ap.add_argument("--quick", action="store_true", help="only the configurations the test suite compares")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    configs = [c for c in CONFIGS if (a.only is None or c[0] in a.only) and (c[4] or not a.quick)]
    path = DATA / "trace_digests.json"
    stored = json.loads(path.read_text()) if path.exists() else {"configs": {}}
    traces = dict(np.load(DATA / "trace_digests.npz")) if (DATA / "trace_digests.npz").exists() else {}
    bad = 0
    for name, scene_key, layout, time_order, quick in configs:
        t0 = time.perf_counter()
        result = run_config(scene_key, layout, time_order)
        wall = time.perf_counter() - t0
        if a.write:
            stored["configs"][name] = record(result) | {"quick": quick}
            if quick:
                traces[name] = result.receiver_pressure.astype(np.float32)
            print(f"{name}: stored ({wall:.1f} s)", flush=True)
            continue
        if name not in stored["configs"]:
            print(f"{name}: no stored digest", flush=True)
            bad += 1
            continue
        entry = {k: v for k, v in stored["configs"][name].items() if k != "quick"}
        same, how = compare(name, entry, traces.get(name), result)
        bad += not same
        print(f"{name}: {how} ({wall:.1f} s)", flush=True)
    if a.write:
        stored["machine"] = machine()
        DATA.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
        np.savez_compressed(DATA / "trace_digests.npz", **traces)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
