"""The example scripts run at their quick size, write their files, and measure the physics
they claim (examples/reference_solution.py, examples/sonar_array.py; docs/examples/).

The bounds are the quick-size measurements with a margin for platform differences (float32
rounding order, thread count), not loosened to pass: each comment gives what was measured.
"""

from __future__ import annotations

import pytest
from examples_support import run_quick


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return run_quick("reference_solution", tmp_path_factory)


@pytest.fixture(scope="module")
def array(tmp_path_factory):
    return run_quick("sonar_array", tmp_path_factory)


def test_reference_solution_writes_its_figure_and_output(reference):
    out, fig = reference
    for name in ("reference_solution.png", "reference_solution.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    # absorbing left and right sides (12 cells at 12 points per wavelength), the surfaces stay
    # p = 0: the domain is the shown window plus a margin (324 x 490 nodes; 324 x 620 with the
    # far rigid walls it had before)
    assert fig["layer_cells"] == (0, 0, 12, 12)
    assert fig["nodes"][1] < 620


def test_reference_solution_matches_the_image_source_solution(reference):
    _, fig = reference
    # Quick size (12 points per wavelength, order 4, courant 0.25, cubic source/receiver
    # interpolation, seabed echo after 0.6 m of path): measured 2.02 % of the peak (0.53 % at
    # full size), the same with absorbing sides as with far rigid walls (what the layers send
    # back is -70 dB of the peak at the receiver). At 10 points per wavelength it is 5.0 %,
    # with bilinear interpolation higher too, so 3 % catches a loss of accuracy in the
    # stencil, the clock or the interpolation, and a layer reflecting more than about -40 dB.
    assert fig["error"] <= 0.03, f"max |p - p_exact| = {100 * fig['error']:.2f} % of the peak"
    # absolute amplitude: the peaks agree (measured 0.12 %), no hidden scale factor
    assert abs(fig["peak_fdtd"] / fig["peak_exact"] - 1) <= 0.02


def test_sonar_array_writes_its_figure_and_outputs(array):
    out, fig = array
    for name in ("sonar_array.png", "sonar_array.h5", "sonar_array_steered.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    # unbounded water: four absorbing sides (10 cells, the minimum, at 8 points per
    # wavelength) around the array and the arc (445 x 288 nodes; 621 x 632 before)
    assert fig["layer_cells"] == (10, 10, 10, 10)
    assert fig["nodes"][0] * fig["nodes"][1] < 621 * 632 / 2


def test_sonar_array_main_lobe_and_side_lobe_match_the_array_factor(array):
    _, fig = array
    # The CW array factor at f0 is not the exact answer for a pulse received at R = 0.5 m
    # (band averaging and a finite range widen the lobe and raise the side lobes slightly), so
    # the width bound is a physical tolerance, wider than the numerics: measured 11.63° vs 11.34°
    # (2.6 %) and -12.37 dB vs -12.90 dB (0.5 dB); at full size 0.5 % and 0.03 dB. The side lobe
    # is held to 1 dB.
    width, width_af = fig["width_3db"], fig["width_3db_af"]
    assert abs(width / width_af - 1) <= 0.15, f"-3 dB width {width:.2f} vs {width_af:.2f} deg"
    side, side_af = fig["side_lobe_db"], fig["side_lobe_af_db"]
    assert abs(side - side_af) <= 1.0, f"first side lobe {side:.2f} vs {side_af:.2f} dB"
    assert -16.0 <= side <= -10.0                 # a real side lobe, 9 elements: about -13 dB


def test_sonar_array_pattern_matches_the_exact_pulsed_pattern(array):
    _, fig = array
    # Against the exact superposition of the nine 2-D line-source responses, processed the
    # same way, only the numerical error is left: measured 0.37 dB (broadside) and 0.39 dB
    # (steered) at 8 points per wavelength, where the exact level is above -30 dB (0.38 and
    # 0.43 dB with the far edges before absorbing sides; the layers alone change the RMS
    # pattern by at most 0.011 dB).
    assert fig["max_diff_exact_db"] <= 1.0
    assert fig["steered_max_diff_exact_db"] <= 1.0


def test_sonar_array_steering_turns_the_beam(array):
    _, fig = array
    # steer = 20: measured beam axis 20.29° (receivers every 1°, parabolic peak); broadside 0°
    assert abs(fig["steered_beam_angle"] - 20.0) <= 1.0
    assert abs(fig["beam_angle"]) <= 0.5
