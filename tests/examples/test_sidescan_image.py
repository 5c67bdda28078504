"""examples/sidescan_image.py at its quick size: a sidescan image of a fractal sandy seabed with a
rigid cylinder lying on it in some of the lines (docs/examples/sidescan_image.md).

Quick size: 8 lines (fractal seeds 1-8), the cylinder (radius 2 cm, 0.25 m across-track) in
lines 3-5, 8 points per wavelength at the 75 kHz Ricker's upper -6 dB edge, serial. The range
cell is c/(2B) = 8.66 mm of slant range, B the pulse's -6 dB bandwidth. The bounds are the
quick-size measurements (2-core CPU, float32) with the margin given in each comment.
"""

from __future__ import annotations

import pytest
from examples_support import run_quick


@pytest.fixture(scope="module")
def image(tmp_path_factory):
    return run_quick("sidescan_image", tmp_path_factory)


def test_sidescan_image_writes_its_figures_and_files(image):
    out, fig = image
    for name in ("sidescan_image.png", "sidescan_image_waterfall.png", "sidescan_image.h5",
                 "sidescan_image_repeat.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    assert fig["lines"] == 8 and fig["present"] == [3, 4, 5]
    # each line its own fractal realisation: seed 1 + k
    assert fig["seeds"] == list(range(1, 9))
    assert fig["scheduler"] == "serial"


def test_the_cylinder_echo_is_in_its_lines_at_its_range_cell(image):
    _, fig = image
    # expected two-way delay (|P - S| + |P - R|)/c at the cylinder's specular point, slant
    # range 0.2176 m; the first highlight measured -1.3, -1.3 and +6.1 mm from it in lines 3-5
    # (0.70 cell at most: in line 5 the first maximum within 6 dB is the cylinder-seabed
    # multipath 6 mm later; full size 0.64 cell over 18 lines). The acceptance bound: one cell
    assert fig["highlight_error_cells"] <= 1.0, fig["highlight_errors_mm"]
    # a real echo in every cylinder line: within 8 dB of the brightest line there (measured
    # -4.2, -3.8 and 0 dB; -6.3 to 0 dB over the 18 cylinder lines at full size)
    assert min(fig["highlight_db"]) >= -8.0, fig["highlight_db"]


def test_the_cylinder_echo_is_absent_in_the_other_lines(image):
    _, fig = image
    # within one cell of the expected delay, the brightest line without the cylinder (the
    # seabed's own speckle there) is 10.5 dB below the faintest line with it (7.3 dB at full
    # size over 30 lines without it); bound 5 dB
    assert fig["absent_db"] <= -5.0, f"{fig['absent_db']:.1f} dB"


def test_the_cylinder_casts_an_acoustic_shadow(image):
    _, fig = image
    # beyond the cylinder, from two cells past its far foot to one cell before the end of the
    # geometric shadow (slant range 0.279-0.440 m): the cylinder lines are 9.8 dB darker than
    # the others, energy-averaged (10.9 dB at full size); bound 6 dB. Every cylinder line is
    # darker there than every other line: measured -6.1 dB for the brightest cylinder line
    # against the darkest other one (-4.2 dB at full size); bound 0 dB
    assert fig["shadow_db"] <= -6.0, f"{fig['shadow_db']:.1f} dB"
    assert fig["shadow_max_db"] < 0.0, f"{fig['shadow_max_db']:.1f} dB"
    # the control: in front of the cylinder (0.095-0.200 m) it changes nothing, measured
    # +0.7 dB (-0.7 dB at full size); bound 3 dB
    assert abs(fig["front_db"]) <= 3.0, f"{fig['front_db']:.1f} dB"


def test_same_seeds_give_the_same_image(image):
    _, fig = image
    # every line run again into another file: the intensities are bit-identical; and the lines'
    # seabeds differ from one another (seed 1 + k)
    assert fig["reproducible"] is True
    assert fig["lines_differ"] is True
