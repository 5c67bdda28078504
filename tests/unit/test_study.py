"""``warpsonar study``: configurations run side by side, errors against the exact
solution (or a fine reference run) falling with refinement, consistent timings, outputs."""

import statistics

import h5py
import numpy as np
import pytest

from conftest import ROOT
from warpsonar.coupling.layout import parse_layout
from warpsonar.scene import (Boundary, Domain, Fluid, GridSpec, OutputSpec, PointSource, ProfileSoundSpeed, Receiver,
                             Scene, SeabedSpec, TimeSpec, Water)
from warpsonar.scene.seabed import FlatSeabed
from warpsonar.scene.signals import Ricker
from warpsonar.studies.accuracy import Configuration, exact_traces, run_study


def half_space(**kw):
    b = dict(top="pressure-release", bottom="absorbing", left="absorbing", right="absorbing")
    b.update(kw)
    return Scene(domain=Domain((0.0, 0.12), (0.0, 0.08)), water=Water(1500.0), boundary=Boundary(**b),
                 sources=(PointSource((0.03, 0.02), Ricker(75e3), "tx"),),
                 receivers=(Receiver((0.09, 0.03), "a"), Receiver((0.06, 0.06), "b")),
                 grid=GridSpec(ppw=10, order=4, courant=0.5), time=TimeSpec(1e-4), output=OutputSpec("x.h5"))


def layout(scene, ppw, order=4):
    h = scene.min_sound_speed() / (scene.max_frequency() * ppw)
    h = 0.04 / round(0.04 / h)                     # whole cells on both axes
    return Configuration(f"o{order}-ppw{ppw}", parse_layout(
        f"[[tile]]\nx = [0.0, 0.12]\nz = [0.0, 0.08]\ndx = {h!r}\norder = {order}\n"))


def test_exact_references_are_found_where_they_exist():
    assert exact_traces(half_space())[1] == "exact: half-space by images"
    assert exact_traces(half_space(top="absorbing"))[1] == "exact: free field"
    assert exact_traces(half_space(bottom="rigid"))[1] == "exact: ideal waveguide by images"
    sand = half_space(top="absorbing")
    import dataclasses

    sand = dataclasses.replace(sand, seabed=SeabedSpec(FlatSeabed(0.07), kind="fluid", sediment=Fluid(1700.0, 1900.0)))
    assert exact_traces(sand)[1].startswith("exact: point source over a flat fluid bottom")
    prof = dataclasses.replace(half_space(), water=Water(ProfileSoundSpeed((0.0, 0.08), (1500.0, 1550.0))))
    fn, why = exact_traces(prof)
    assert fn is None and "sound speed varies" in why


@pytest.fixture(scope="module")
def study():
    scene = half_space()
    return run_study(scene, [layout(scene, p) for p in (10, 14, 20)], repeat=2)


def test_errors_fall_with_refinement_at_the_expected_rate(study):
    """Order 4 at a fixed courant 0.5: the leapfrog's second-order time error dominates
   , so the error falls as h²: measured 4.28 → 2.26 → 1.18 % (rate 1.86)."""
    err = [r.error for r in study.results]
    assert err[0] > err[1] > err[2]
    rate = np.log(err[0] / err[2]) / np.log(20 / 10)
    assert 1.5 <= rate <= 2.5
    assert err[2] <= 0.02


def test_reported_times_are_consistent(study):
    for r in study.results:
        assert r.wall_seconds == statistics.median(r.wall_all) and len(r.wall_all) == 2
        assert r.mcells_per_second == pytest.approx(r.cell_updates / r.wall_seconds / 1e6, rel=1e-12)
        assert r.cell_updates == r.cells * r.steps
    assert set(study.pareto) <= {r.name for r in study.results} and study.pareto


def test_outputs(study, tmp_path):
    md = study.markdown()
    assert md.count("| o4-ppw") == 3 and "reference: exact: half-space by images" in md
    assert study.csv().splitlines()[0].startswith("configuration,tiles,cells")
    path = study.write_hdf5(tmp_path / "s.h5")
    with h5py.File(path) as f:
        g = f["configurations/o4-ppw20"]
        assert g["pressure"].shape == g["reference"].shape and g.attrs["cells"] > 0
    pytest.importorskip("matplotlib")
    assert study.plot(tmp_path / "s.png").stat().st_size > 0


def test_fine_reference_with_richardson_estimate():
    import dataclasses

    scene = dataclasses.replace(half_space(), water=Water(ProfileSoundSpeed((0.0, 0.08), (1500.0, 1560.0))))
    res = run_study(scene, [layout(scene, 10), layout(scene, 16)], reference="exact", repeat=1)
    assert res.reference.startswith("fine:")
    assert res.reference_error is not None and res.reference_error < 0.1 * res.results[-1].error
    assert res.results[0].error > res.results[1].error


def test_study_command(tmp_path):
    import subprocess
    import sys

    scene = half_space()
    for ppw in (10, 14):
        (tmp_path / f"ppw{ppw}.toml").write_text(layout(scene, ppw).layout.text)
    from conftest import scene_text

    (tmp_path / "scene.toml").write_text(scene_text(x=(0.0, 0.12), z=(0.0, 0.08), top="pressure-release",
                                                    bottom="absorbing", left="absorbing", right="absorbing",
                                                    sources=[(0.03, 0.02, '{ type = "ricker", frequency = 75e3 }')],
                                                    receivers=[(0.09, 0.03)], grid="ppw = 10", duration=1e-4))
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, "-m", "warpsonar.cli", "study", "scene.toml", "--tiles", "ppw10.toml",
                        "ppw14.toml", "--repeat", "1", "-o", "s.h5", "--csv", "s.csv"], cwd=tmp_path,
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert "| ppw10 |" in r.stdout and (tmp_path / "s.h5").is_file() and (tmp_path / "s.csv").is_file()
    bad = subprocess.run([sys.executable, "-m", "warpsonar.cli", "study", "scene.toml", "--tiles", "nope.toml"],
                         cwd=tmp_path, capture_output=True, text=True, env=env)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
