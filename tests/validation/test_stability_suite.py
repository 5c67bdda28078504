"""``warpsonar stability``: every case of the suite behaves, and an unstable
configuration is caught and stopped before it overflows."""

import math

import numpy as np
import pytest

from warpsonar.studies.stability import CASES, format_table, run_case, run_suite


def test_quick_suite_passes_and_catches_the_unstable_case():
    results = run_suite(quick=True)
    table = format_table(results)
    assert all(r.ok for r in results), table
    unstable = [r for r in results if r.case == "unstable-courant-1.05"][0]
    assert unstable.verdict == "fail (expected)" and unstable.steps_done < unstable.steps
    closed = [r for r in results if r.energy_drift is not None]
    assert all(r.energy_drift <= (1e-3 if "float32" in r.case else 1e-8) for r in closed)


def test_unstable_run_is_stopped_before_float32_overflows():
    case = [c for c in CASES if c.name == "unstable-courant-1.05"][0]
    import dataclasses

    def build(quick):
        scene, kw = case.build(quick)
        return scene.with_grid(dtype="float32"), kw

    res = run_case(dataclasses.replace(case, build=build))
    assert res.verdict == "fail (expected)" and "blew up" in res.message
    value = float(res.message.split("max |p| = ")[1].split(" ")[0])
    assert math.isfinite(value) and value < 1e30


@pytest.mark.slow
@pytest.mark.parametrize("name", [c.name for c in CASES])
def test_full_suite_case(name):
    res = run_suite(names=[name])[0]
    assert res.ok, format_table([res])
    if res.energy_drift is not None:
        assert res.energy_drift <= (1e-3 if "float32" in name else 1e-8)
    assert np.isfinite(res.peak_ratio) or res.verdict == "fail (expected)"
