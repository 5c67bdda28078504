"""The shipped study scene: on ``examples/scenes/seabed_column.toml`` the
error against the exact solution falls with refinement at the scheme's order."""

import numpy as np
import pytest

from conftest import ROOT
from warpsonar.coupling.layout import parse_layout
from warpsonar.scene import load_scene
from warpsonar.studies.accuracy import Configuration, run_study


@pytest.mark.slow
def test_the_study_scene_converges_at_fourth_order():
    """One order-4 tile at h = 10 mm / n (n = 6, 8, 10: source, receivers, seabed and edges on
    nodes), the scene's courant 0.2, where the leapfrog's time error is small: the worst
    receiver's max |error| / peak falls at the stencil's fourth order (measured 4.26 → 1.27 →
    0.53 %: rates 4.2 and 3.9)."""
    scene = load_scene(ROOT / "examples" / "scenes" / "seabed_column.toml")
    ns = (6, 8, 10)
    confs = [Configuration(f"order4-h{10 / n:.3g}mm", parse_layout(
        f"[[tile]]\nx = [0.0, 0.42]\nz = [0.0, 0.6]\ndx = {0.01 / n!r}\norder = 4\n")) for n in ns]
    study = run_study(scene, confs, reference="exact", repeat=1, threads=None)
    err = {r.name: r.error for r in study.results}
    e = [err[c.name] for c in confs]
    rates = [np.log(e[k] / e[k + 1]) / np.log(ns[k + 1] / ns[k]) for k in range(2)]
    assert e[2] <= 0.006
    assert all(3.3 <= rate <= 4.8 for rate in rates)
