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
