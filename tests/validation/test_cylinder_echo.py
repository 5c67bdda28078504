"""benchmarks/cylinder_echo.py --quick: a circular cylinder's echo at 10 points per wavelength
(a = 4 cells) against the exact modal series, after the incident field is checked against the
exact free field."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

BENCHMARK = Path(__file__).resolve().parents[2] / "benchmarks" / "cylinder_echo.py"


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("cylinder_echo", BENCHMARK)
    module = sys.modules.setdefault("cylinder_echo", importlib.util.module_from_spec(spec))
    if not hasattr(module, "main"):
        spec.loader.exec_module(module)
    out = tmp_path_factory.mktemp("cylinder_echo") / "echo.md"
    rows = module.main(["--quick", "--out", str(out)])
    return module, {r["material"]: r for r in rows}, out


def test_the_incident_field_matches_the_exact_free_field(quick):
    _, rows, _ = quick
    # order 4, time order 4, 10 PPW at f0, quintic interpolation, 2a to 8.3a from the source:
    # the free-field error of the scheme itself (2.2 % measured)
    for r in rows.values():
        assert r["incident_error"] <= 0.03


def test_the_echo_arrives_when_the_exact_one_does(quick):
    module, rows, _ = quick
    cell = rows["rigid"]["dx"] / module.C / rows["rigid"]["dt"]      # steps a wave takes to cross a cell
    # rigid and pressure-release bodies are staircased at the nodes: their surface lies within a
    # cell of the true one, so the echo's path moves by less than a cell each way
    for name in ("rigid", "pressure-release"):
        assert abs(rows[name]["arrival_shift"]) <= 2 * cell, name
    # a fluid is averaged over each point's cell: its surface sits where it is (0.06 steps measured)
    assert abs(rows["fluid"]["arrival_shift"]) <= 0.5


def test_the_echo_has_the_exact_level_and_shape(quick):
    _, rows, _ = quick
    # a 4-cell staircase is a coarse polygon: its echo is within a few dB (measured +3.8 dB rigid,
    # +1.0 dB pressure release), the averaged fluid's within 0.5 dB (-0.34) and 8 % (4.4 %)
    for name in ("rigid", "pressure-release", "fluid, staircase"):
        assert abs(rows[name]["peak_db"]) <= 5.0, name
    assert abs(rows["fluid"]["peak_db"]) <= 0.5
    assert rows["fluid"]["backscatter_error"] <= 0.08
    # the averaged fluid is closer to the exact echo than the staircased one
    assert rows["fluid"]["backscatter_error"] < 0.5 * rows["fluid, staircase"]["backscatter_error"]


def test_the_table_is_written_with_its_command(quick):
    _, rows, out = quick
    text = out.read_text()
    assert text.startswith("`python benchmarks/cylinder_echo.py --quick")
    assert text.count("\n| ") == 1 + len(rows)            # the header and a row per material
    assert len(json.loads(out.with_suffix(".json").read_text())["rows"]) == len(rows)
