"""examples/tiled_column.py at its quick size: the seabed-column scene on one uniform 1 mm
tile and on a 2 mm order-8 water tile over a 1 mm band, both against the exact solution."""

from __future__ import annotations

import pytest
from examples_support import run_quick


@pytest.fixture(scope="module")
def column(tmp_path_factory):
    return run_quick("tiled_column", tmp_path_factory)


def test_tiled_column_writes_its_figure_and_both_runs(column):
    out, fig = column
    for name in ("tiled_column.png", "tiled_column_uniform.h5", "tiled_column_tiled.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name


def test_receivers_in_both_tiles_match_the_exact_solution(column):
    _, fig = column
    assert fig["reference"].startswith("exact")
    # the open-water receivers in the coarse tile, the one above the seabed in the fine band
    assert fig["tiled"]["owners"] == ("water", "water", "band")
    # measured at the quick size: uniform 0.21 / 0.30 / 0.26 %, tiled 0.44 / 0.65 / 0.47 %
    # (the direct pulse, the surface echo and the first seabed echo at 'deep' and 'seabed')
    assert max(fig["uniform"]["error"]) <= 0.006
    assert max(fig["tiled"]["error"]) <= 0.01
    # the tiles hold 0.38 of the uniform tile's nodes (109 162 against 284 580)
    assert fig["tiled"]["cells"] <= 0.4 * fig["uniform"]["cells"]


@pytest.fixture(scope="module")
def column_t4(tmp_path_factory):
    from examples_support import load_example

    out = tmp_path_factory.mktemp("tiled_column_t4")
    return load_example("tiled_column").main(["--quick", "--time-order", "4", "--courant", "0.8", "--out", str(out)])


def test_time_order_4_at_four_times_the_step_stays_within_1_percent(column, column_t4):
    """--time-order 4 --courant 0.8: a quarter of the steps; measured at the quick size uniform
    0.40 / 0.83 / 0.63 %, tiled 0.30 / 0.51 / 0.23 % (the leapfrog's time error, which is most
    of the tiled run's 0.44–0.63 % at courant 0.2, is gone; the uniform tile's order-4 space
    error, which the leapfrog's had partly cancelled, is left)."""
    _, fig = column
    t4 = column_t4
    assert t4["time_order"] == 4 and t4["courant"] == 0.8
    assert t4["tiled"]["steps"] * 4 <= fig["tiled"]["steps"] + 4
    assert max(t4["uniform"]["error"]) <= 0.01
    assert max(t4["tiled"]["error"]) <= 0.0075
    assert max(t4["tiled"]["error"]) < max(fig["tiled"]["error"])
