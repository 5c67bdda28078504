"""examples/fractal_seabed.py at its quick size, over its default medium-sand sediment and over
the seed paper's p = 0 seabed (``--seabed pressure-release``): it writes its figures and files,
the flat sand echo is Rayleigh's, and the rough seabed backscatters energy into the window
where a flat seabed sends nothing (docs/examples/fractal_seabed.md).

The bounds are the quick-size measurements (10 points per wavelength, 2-core CPU, float32) with
the margin given in each comment, not loosened to pass. Measured with the sand at 10, 15 and
20 points per wavelength: flat echo / flat p = 0 echo 0.3464, 0.3596, 0.3621 (Rayleigh 0.3658:
−5.3, −1.7, −1.0 %), arg R +0.04°, −0.36°, −0.17°, late_fraction 0.069, 0.071, 0.073,
late_fraction_flat 9.1e-6, 1.9e-5, 1.9e-5, late_ratio 7633, 3747, 3879, specular_peak_ratio
0.513, 0.524, 0.532. With p = 0 (a staircase, whose late-window energy changes with the
spacing: the sub-wavelength part of the profile is quantised differently) at 10, 15, 20, 25
points per wavelength: late_fraction 0.746, 0.439, 0.337, 0.347, a ratio to the flat seabed
of 5731, 4232, 3807, 4474, and a peak ratio in the flat echo's window of 1.26, 1.23, 1.37, 1.44.

The sand run takes about 45-60 s at the quick size (four runs: rough, flat, rough again and the
flat p = 0 reference; the lossy variable-density update costs about 3x the constant-density
one per step, and the sediment's faster sound with the rough interface's stability bound take
25 % more steps), the p = 0 one about 15 s.
"""

from __future__ import annotations

import pytest
from examples_support import load_example, run_quick

RAYLEIGH = 0.3658          # water (1500 m/s, 1000 kg/m³) over sand (1700 m/s, 1900 kg/m³)


@pytest.fixture(scope="module")
def sand(tmp_path_factory):
    return run_quick("fractal_seabed", tmp_path_factory)


@pytest.fixture(scope="module")
def pressure_release(tmp_path_factory):
    out = tmp_path_factory.mktemp("fractal_seabed_pressure_release")
    fig = load_example("fractal_seabed").main(["--quick", "--seabed", "pressure-release", "--out", str(out)])
    return out, fig


def test_fractal_seabed_writes_its_figures_and_outputs(sand):
    out, fig = sand
    for name in ("fractal_seabed_field.png", "fractal_seabed_signal.png", "fractal_seabed.h5",
                 "fractal_seabed_flat.h5", "fractal_seabed_flat_pressure_release.h5"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    assert fig["seabed"] == "sand"
    # absorbing bottom (the sediment goes on below the domain), left and right sides, 10 cells
    # each at 10 points per wavelength; the surface is p = 0
    assert fig["layer_cells"] == (0, 10, 10, 10)


def test_fractal_seabed_is_the_papers_rough_profile_over_a_fluid_sediment(sand):
    _, fig = sand
    # the profile: D = 1.5, rms 80 mm (4 λ), 561 nodes, seed 2; measured 0.8160 to 1.2100 m
    # (19.7 λ peak to peak), steepest segment 15.6, staircase steps of up to 16 rows at both sizes
    assert abs(fig["seabed_rms"] - 0.08) <= 1e-6
    assert 0.81 <= fig["seabed_min"] and fig["seabed_max"] <= 1.22
    assert fig["seabed_max"] - fig["seabed_min"] >= 15 * 0.02          # many wavelengths of relief
    assert fig["seabed_max_step_rows"] >= 10                            # a genuinely rough profile
    # both sand runs on the variable-density operator with the three loss mechanisms; the
    # reference is the flat p = 0 seabed's exact mirror; a fluid seabed has no seabed_mirror
    assert fig["seabed_form"] == fig["seabed_form_flat"] == "fluid, 3 mechanisms"
    assert fig["seabed_form_reference"] == "odd mirror"
    assert fig["seabed_mirror"] is None and fig["seabed_mirror_flat"] is None


def test_the_flat_sand_echo_is_rayleighs(sand):
    _, fig = sand
    assert fig["rayleigh"] == pytest.approx(RAYLEIGH, abs=1e-4)
    assert abs(fig["rayleigh_lossy"] - fig["rayleigh"]) <= 1e-4          # 0.5 dB/λ: 2e-5
    # the flat sand echo's envelope peak over the flat p = 0 echo's (same path, same
    # spreading): measured 0.3464, −5.3 % (the averaged interface's second-order deficit:
    # −1.7 % at 15, −1.0 % at 20 points per wavelength; the exact wavenumber-integration
    # solution of this geometry gives 0.3668, +0.3 %): −8 % (1.5x the deficit) to +2 %
    assert RAYLEIGH * 0.92 <= fig["flat_echo_ratio"] <= RAYLEIGH * 1.02, fig["flat_echo_ratio"]
    # the direct pulses (the same water, two operators): measured 0.9997 (0.9999 finer); 7x
    assert abs(fig["direct_ratio"] - 1) <= 2e-3
    # arg R, against the inverted p = 0 echo moved to the true depth (its mirror is 0.744 mm
    # lower here, 26.8°) and the operators' dispersion: measured +0.04° (−0.36°, −0.17° at 15,
    # 20 points per wavelength; Rayleigh −0.62°). An interface half a cell off would show 34°:
    # 3° is a tenth of that and 4x the largest measured departure from Rayleigh's phase
    assert abs(fig["reflection_phase"]) <= 3.0, fig["reflection_phase"]
    assert 0.0 <= fig["mirror_offset"] < 0.00187                     # within a cell (1.86 mm)


def test_rough_sand_returns_energy_after_the_specular_echo(sand):
    _, fig = sand
    # energy in the window between the flat specular echo and the flat seabed-surface multiple,
    # re the flat sand echo's energy: measured 0.069 (0.071, 0.073 at 15, 20 points per
    # wavelength): a factor 2 either side; flat 9.1e-6 (1.9e-5 finer: the 2-D wake); ratio 7633
    # (3747, 3879 finer): half the lowest
    assert 0.035 <= fig["late_fraction"] <= 0.15, f"late energy {fig['late_fraction']:.2e} of the echo"
    assert fig["late_fraction_flat"] <= 1e-4
    assert fig["late_ratio"] >= 1800.0, f"rough / flat energy in the window {fig['late_ratio']:.1f}"


def test_the_flat_echo_window_holds_the_bathymetrys_echoes(sand):
    _, fig = sand
    # peak envelope in the flat specular echo's window, rough / flat: measured 0.513 (0.524,
    # 0.532 finer): the relief's echoes near the receiver's vertical, broken up and partly
    # transmitted; a factor 1.4 either side
    assert 0.37 <= fig["specular_peak_ratio"] <= 0.75


def test_rough_and_flat_runs_agree_until_the_seabed_can_answer(sand):
    _, fig = sand
    # before the shortest seabed path has been travelled the two runs are the same scene:
    # measured 5.2e-7 of the peak (5.0e-7, 8.8e-7 at 15, 20 points per wavelength: the scheme's
    # numerical precursor and float32 round-off)
    assert fig["early_difference"] <= 1e-4


def test_same_seed_gives_the_same_trace(sand):
    _, fig = sand
    # the scene parsed again from the same text (the fractal synthesised again from seed 2) and
    # run again: bit-identical receiver traces
    assert fig["reproducible"] is True


def test_the_pressure_release_seabed_is_the_papers(pressure_release):
    out, fig = pressure_release
    for name in ("fractal_seabed_pressure_release_field.png", "fractal_seabed_pressure_release_signal.png",
                 "fractal_seabed_pressure_release.h5", "fractal_seabed_pressure_release_flat.h5"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    # absorbing left and right sides only: the bottom edge lies below the p = 0 seabed (rigid)
    assert fig["seabed"] == "pressure-release" and fig["layer_cells"] == (0, 0, 10, 10)
    # the rough staircase is held at p = 0 on and below it; the flat one gets the exact mirror
    assert fig["seabed_mirror"] == 0 and fig["seabed_mirror_flat"] == 1
    assert fig["seabed_form"] == "p = 0 below" and fig["seabed_form_flat"] == "odd mirror"
    # late_fraction measured 0.746 (0.337 to 0.746 over 10-25 points per wavelength), flat 1.3e-4
    # (7.8e-5 to 1.0e-4 finer), ratio 5731 (3807 to 5731): a factor 2 below the lowest
    assert fig["late_fraction"] >= 0.17, f"late energy {fig['late_fraction']:.2e} of the echo"
    assert fig["late_fraction_flat"] <= 5e-4
    assert fig["late_ratio"] >= 1900.0
    # peak in the flat echo's window, rough / flat: measured 1.26 (1.23 to 1.44); a concave patch
    # can focus the relief's echoes above the flat echo: a loose two-sided bound
    assert 0.8 <= fig["specular_peak_ratio"] <= 2.0
    # measured 2.5e-7 (5.1e-7 to 1.3e-6 finer)
    assert fig["early_difference"] <= 1e-4
    assert fig["reproducible"] is True


def test_the_sand_returns_less_after_the_echo_than_the_pressure_release_seabed(sand, pressure_release):
    (_, s), (_, p) = sand, pressure_release
    # the rough sand's energy in the window re the flat p = 0 echo's, over the rough p = 0
    # seabed's in the same units: measured 0.011 at 10 (0.028 at 20) points per wavelength,
    # well below R² = 0.134 (what a seabed scattering as p = 0 does, scaled by its specular
    # reflectivity, would give): bounded by R², 4.7x above the largest measurement
    ratio = s["late_fraction_re_pressure_release"] / p["late_fraction"]
    assert ratio <= RAYLEIGH ** 2, ratio
