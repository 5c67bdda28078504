"""examples/beamformed_image.py at its quick size: a receiving line array images a small rigid
cylinder by matched filtering, gating and near-field delay-and-sum focusing
(docs/examples/beamformed_image.md).

Quick size: 16 elements at λ0/2 = 10 mm, a projector at the array centre, a 50-100 kHz chirp
(range cell c/(2B) = 15 mm), a rigid cylinder of radius 5 mm at R = 0.3 m and 20° below
broadside, four absorbing sides, 8 points per wavelength at 100 kHz. The bounds are the
quick-size measurements (2-core CPU, float32) with the margin given in each comment; the
bounds of one range cell and one beam width are asserted as they are, and
tighter ones from the measurements beside them.
"""

from __future__ import annotations

import pytest
from examples_support import run_quick


@pytest.fixture(scope="module")
def image(tmp_path_factory):
    return run_quick("beamformed_image", tmp_path_factory)


def test_beamformed_image_writes_its_figure_and_output(image):
    out, fig = image
    for name in ("beamformed_image.png", "beamformed_image.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    # free water: four absorbing sides (10 cells, the minimum, at 8 points per wavelength)
    assert fig["layer_cells"] == (10, 10, 10, 10)
    assert fig["elements"] == 16


def test_the_image_peaks_at_the_scatterer(image):
    _, fig = image
    # within one range cell c/(2B) = 15 mm and one beam width
    # λ0/(N d) = 2/16 rad = 7.16° of the scatterer. Measured: range 0.2952 m against R = 0.3 m
    # (-4.8 mm, -0.32 cells: the echo comes from the lit face at R - a = 0.295 m), angle
    # 20.22° (+0.03 beam widths); full size (32 elements, 16 points per wavelength) -5.2 mm and
    # +0.03°
    assert abs(fig["range_error"]) <= fig["range_cell"], f"range error {1e3 * fig['range_error']:+.1f} mm"
    assert abs(fig["angle_error_deg"]) <= fig["beam_width_deg"], f"angle error {fig['angle_error_deg']:+.2f} deg"
    # tighter, from the measurements: the peak is on the lit face (measured +0.2 mm; the
    # staircased body's surface can be off by up to a cell, 1.9 mm here, and the pixels are
    # 1 mm), and well inside the beam (measured 0.03 beam widths)
    assert abs(fig["range_error_face"]) <= 0.003
    assert abs(fig["angle_error_beams"]) <= 0.25


def test_the_image_resolution_is_the_chirps_and_the_arrays(image):
    _, fig = image
    # along range: the -3 dB width of the peak against the replica's own compressed envelope
    # (c/2 times its -3 dB width: 14.7 mm; 0.886 c/(2B) = 13.3 mm untapered, the 20 % taper
    # widens it): measured 14.8 mm (+0.7 %; 14.4 mm at full size, -2 %)
    assert abs(fig["range_width_3db"] / fig["replica_range_width_3db"] - 1) <= 0.10
    # across: the -3 dB width along the arc through the peak against the focused array's
    # pattern summed over the echo's spectrum: measured 6.55° vs 6.43° (+1.9 %; full size
    # 3.57° vs 3.33°, +7 %); the first side lobe -15.5 dB vs -16.2 dB (full -14.4 vs -16.6)
    assert abs(fig["cross_width_3db"] / fig["cross_width_pulsed_af"] - 1) <= 0.15
    assert abs(fig["side_lobe_db"] - fig["side_lobe_pulsed_af_db"]) <= 3.0
    assert -20.0 <= fig["side_lobe_db"] <= -10.0       # a real side lobe, about -13 to -16 dB


def test_plane_wave_beams_are_defocused_inside_the_fraunhofer_distance(image):
    _, fig = image
    # R = 0.3 m against 2 L²/λ0 = 2.56 m: far-field (plane-wave) beams of the same echo are
    # much wider than the focused image's: measured 18.1° against 6.55° (2.8 times; 8 times at
    # full size, where the strongest plane-wave beam also points 12° off)
    assert fig["scatterer_range"] < 0.2 * fig["fraunhofer_distance"]
    assert fig["far_field_width_3db"] >= 2.0 * fig["cross_width_3db"]


def test_the_direct_blast_is_gated_out(image):
    _, fig = image
    # without the gate the image peaks at the projector (measured 2 mm from it), 33.3 dB
    # above the scatterer (29.0 dB at full size); with it nothing within R/2 of the array is
    # brighter than -47.9 dB of the scatterer's peak (-52.0 dB at full size)
    assert fig["raw_peak_range"] <= 0.05
    assert fig["blast_over_echo_db"] >= 20.0
    assert fig["near_array_db"] <= -35.0
    # the gate ends before the echo arrives (measured 0.163 ms vs 0.393 ms)
    assert fig["t_gate"] < fig["t_echo_centre"] - 1e-4
