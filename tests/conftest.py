"""Shared helpers: scenes written as TOML text, the shared reference folder, the Warp cache."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT.parent / "shared" / "reference"
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def scene_text(*, x=(0.0, 0.1), z=(0.0, 0.1), c=1500.0, top="pressure-release", bottom="pressure-release",
               left="rigid", right="rigid", sources=(), receivers=((0.05, 0.05),), grid="ppw = 20",
               order=4, courant=0.5, dtype="float32", duration=1e-4, snapshot=None, extra="") -> str:
    """A scene as TOML; ``sources`` is a list of (x, z, signal-inline-table) tuples."""
    x, z, c, courant, duration = [float(v) for v in x], [float(v) for v in z], float(c), float(courant), float(duration)
    sources = [(float(a), float(b), s) for a, b, s in sources]
    receivers = [(float(a), float(b)) for a, b in receivers]
    snapshot = None if snapshot is None else float(snapshot)
    lines = [f"[domain]\nx = [{x[0]}, {x[1]}]\nz = [{z[0]}, {z[1]}]",
             f"[water]\nsound_speed = {c}",
             f'[boundary]\ntop = "{top}"\nbottom = "{bottom}"\nleft = "{left}"\nright = "{right}"']
    for sx, sz, sig in sources:
        lines.append(f"[[source]]\nposition = [{sx}, {sz}]\nsignal = {sig}")
    for rx, rz in receivers:
        lines.append(f"[[receiver]]\nposition = [{rx}, {rz}]")
    lines.append(f'[grid]\n{grid}\norder = {order}\ncourant = {courant}\ndtype = "{dtype}"')
    lines.append(f"[time]\nduration = {duration}")
    out = '[output]\nfile = "out.h5"'
    if snapshot:
        out += f"\nsnapshot_interval = {snapshot}"
    lines.append(out)
    return "\n\n".join(lines) + "\n" + extra


def make_scene(**kw):
    from warpsonar.scene import parse_scene

    return parse_scene(scene_text(**kw))


@pytest.fixture(scope="session")
def reference():
    """The shared reference modules (../shared/reference), imported by name."""
    if not REFERENCE.is_dir():
        pytest.skip("../shared/reference is not present")
    sys.path.insert(0, str(REFERENCE))
    import ref_dispersion  # noqa: F401
    import ref_free2d  # noqa: F401
    import ref_images2d  # noqa: F401

    return sys.modules
