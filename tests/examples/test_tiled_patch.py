"""examples/tiled_patch.py at its quick size: a rigid cylinder on the seabed on one uniform 1 mm
tile, on 2 mm water over a 1 mm band, and on 2 mm water with a 1 mm patch around the target."""

from __future__ import annotations

import pytest
from examples_support import run_quick


@pytest.fixture(scope="module")
def patch(tmp_path_factory):
    return run_quick("tiled_patch", tmp_path_factory)


def test_tiled_patch_writes_its_figure_and_every_run(patch):
    out, fig = patch
    for name in ("tiled_patch.png", "tiled_patch_uniform.h5", "tiled_patch_band.h5", "tiled_patch_patch.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name


def test_the_patch_run_follows_the_uniform_run(patch):
    _, fig = patch
    # the target's receiver in the patch, the others in the coarse array around it
    assert fig["patch"]["owners"] == ("water+west+east", "patch", "water+west+east")
    # measured at the quick size against the uniform 1 mm run: band 0.11 / 0.14 / 0.03 %, patch
    # 0.14 / 0.19 / 0.80 % (the last: the seabed away from the target at the coarse 2 mm)
    assert max(fig["band"]["difference"]) <= 0.005
    assert max(fig["patch"]["difference"][:2]) <= 0.005 and fig["patch"]["difference"][2] <= 0.015
    # the patch layout holds 0.39 of the uniform tile's nodes (80 507 against 204 480)
    assert fig["patch"]["cells"] <= 0.4 * fig["uniform"]["cells"]
