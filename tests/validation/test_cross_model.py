"""warpsonar beside the models the field trusts, at benchmarks/cross_model.py's quick size: the
Pekeris waveguide with a lossy bottom at 150 Hz, 10–40 wavelengths out, against the exact
wavenumber integral and RAM (pyram, the test extra), the references agreeing first; the ASA
wedge and a downslope case with a thermocline against RAM in the same (plane) geometry."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

pytest.importorskip("pyram")

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def figures():
    spec = importlib.util.spec_from_file_location("cross_model", ROOT / "benchmarks" / "cross_model.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["cross_model"] = module            # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module.main(["--quick", "--threads", "1"])


def test_the_references_agree_with_each_other(figures):
    # RAM in plane geometry, and RAM's point sources summed along y, against the integral
    for name in ("RAM line", "RAM point, summed"):
        s = figures[name]
        assert s["median"] < 0.05 and s["p90"] < 0.15, (name, s)
        assert s["null_max"] < 0.05, (name, s)        # deep nulls within λ/20
    # the naive √r conversion of a point source is off, and the trapped modes alone are not
    # the field 1–4 water depths out (the leaky modes and the branch cut still count)
    assert figures["RAM point, naive"]["median"] > 5 * figures["RAM point, summed"]["median"]
    assert figures["modes"]["median"] > 1.0


def test_warpsonar_transmission_loss_agrees_with_the_references(figures):
    s = figures["warpsonar 10 PPW, courant 0.5"]
    # 10 PPW, order 4 (measured 0.19 / 0.55 dB); the acceptance is 0.5 / 1 dB
    assert s["median"] < 0.3 and s["p90"] < 0.8, s
    assert s["nulls"] >= 3 and s["null_max"] < 0.2, s   # deep nulls in place to λ/5


def test_warpsonar_agrees_with_ram_on_the_asa_wedge(figures):
    # range-dependent: RAM in plane geometry (the line source parallel to the apex) is the
    # reference; its own depth step moves it by (measured) 0.03 / 0.07 dB
    ram = figures["wedge: RAM line, dz = λ/200"]
    assert ram["median"] < 0.05 and ram["p90"] < 0.15, ram
    s = figures["wedge: warpsonar 10 PPW, courant 0.5"]
    # measured 0.16 / 0.32 dB, in the water and in the sediment beyond the wedge's edge alike
    assert s["median"] < 0.3 and s["p90"] < 0.6, s
    assert all(row["p90"] < 0.8 for row in s["rows"]), s["rows"]


def test_warpsonar_agrees_with_ram_downslope_with_a_thermocline(figures):
    # a depth-dependent c(z) (mixed layer over a thermocline) over a bottom deepening from 100
    # to 300 m, 40 Hz: RAM in plane geometry, converged first (each of dz, dr and the number of
    # Padé terms changed alone moves it by a few hundredths of a dB)
    rams = [s for name, s in figures.items() if name.startswith("downslope: RAM")]
    assert len(rams) == 4
    for s in rams:
        assert s["median"] < 0.05 and s["p90"] < 0.15, s
    s = figures["downslope: warpsonar 10 PPW, courant 0.5"]
    # 10 PPW, order 4, to 2 km (measured 0.16 / 0.78 dB, 0.41 dB median at worst, at 150 m in
    # the water); the acceptance at 15 PPW is 0.5 / 1 dB
    assert s["median"] < 0.3 and s["p90"] < 1.2, s
    assert all(row["median"] < 0.7 for row in s["rows"]), s["rows"]
