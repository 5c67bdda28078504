"""RAM through pyram (warpsonar.studies.ram), against the exact wavenumber integral of the
lossy Pekeris waveguide: in plane geometry with the line source's self-starter, and as point
sources summed along y. Skipped where the optional pyram is not installed (the test extra)."""

from __future__ import annotations

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.studies import exact

pytest.importorskip("pyram")

from warpsonar.studies.ram import line_source_from_point, ram_field  # noqa: E402

F, D, C1, RHO1, C2, RHO2, A = 150.0, 100.0, 1500.0, 1000.0, 1700.0, 1500.0, 0.5
ZS = 30.0
ZR = np.array([20.0, 50.0, 80.0])[:, None]
X = np.linspace(100.0, 900.0, 81)                 # 10–90 wavelengths, 1–9 water depths


@pytest.fixture(scope="module")
def exact_line():
    # all of the spectrum: the mode sum alone is off by dB this close (1–9 water depths)
    return exact.fluid_bottom_2d_freq(F, X, ZS, ZR, D, C1, RHO1, C2, RHO2, A)


def _tl_differences(p, reference):
    return np.abs(20 * np.log10(np.abs(p / reference)))


def test_ram_in_plane_geometry_is_the_line_source(exact_line):
    field = ram_field(F, ZS, 900.0, bathymetry=D, bottom_speed=C2, bottom_density=RHO2,
                      bottom_attenuation=A, geometry="line", dz=0.05, dr=5.0)
    p = field.at(X, ZR)
    d = _tl_differences(p, exact_line)
    # RAM's depth grid (λ/200 here) sets the rest: its modal wavenumbers converge as dz²
    assert np.median(d) < 0.06 and np.percentile(d, 90) < 0.2, (np.median(d), np.percentile(d, 90))
    assert np.median(np.abs(np.angle(p / exact_line))) < 0.01       # the phase, e^{iπ/4} restored


def test_ram_point_sources_summed_along_y_are_the_line_source(exact_line):
    y_max = 2000.0
    field = ram_field(F, ZS, float(np.hypot(X[-1], y_max)) + 10.0, bathymetry=D, bottom_speed=C2,
                      bottom_density=RHO2, bottom_attenuation=A, dz=0.05, dr=5.0)
    x = X[::10]
    p = line_source_from_point(field.at, x, ZR, y_max=y_max, dy=1.0)
    d = _tl_differences(p, exact_line[:, ::10])
    assert np.median(d) < 0.06 and np.percentile(d, 90) < 0.2, (np.median(d), np.percentile(d, 90))
    # the naive conversion, p_point √(2πr/k₀) e^{iπ/4}, misses the modes' own 1/√kₙ
    naive = field.at(x, ZR) * np.sqrt(2 * np.pi * x / field.k0) * np.exp(0.25j * np.pi)
    assert np.median(_tl_differences(naive, exact_line[:, ::10])) > 2 * np.median(d)


def test_the_callers_arrays_are_left_alone():
    # pyram shifts its seabed-depth array in place; ram_field hands it copies
    rb, zb = np.array([0.0, 500.0]), np.array([100.0, 100.0])
    zc, cc = np.array([0.0, 100.0]), np.array([1500.0, 1500.0])
    before = [a.copy() for a in (rb, zb, zc, cc)]
    for _ in range(2):
        field = ram_field(F, ZS, 400.0, bathymetry=(rb, zb), sound_speed=(zc, cc), bottom_speed=C2,
                          bottom_density=RHO2, bottom_attenuation=A, dz=0.1, dr=5.0)
    for a, b in zip((rb, zb, zc, cc), before):
        np.testing.assert_array_equal(a, b)
    assert field.pressure.shape == (field.depths.size, field.ranges.size)
    assert np.all(field.pressure[0] == 0)            # the surface row, p = 0


@pytest.mark.parametrize("kw, words", [
    (dict(geometry="cylinder"), "geometry"),
    (dict(bathymetry=-5.0), "bathymetry"),
    (dict(bottom_attenuation=-1.0), "bottom_attenuation"),
    (dict(bathymetry=20.0), "source_depth"),
])
def test_bad_arguments_give_one_sentence(kw, words):
    args = dict(bathymetry=D, bottom_speed=C2, bottom_density=RHO2)
    args.update(kw)
    with pytest.raises(SceneError) as err:
        ram_field(F, ZS, 400.0, **args)
    assert words in str(err.value) and "\n" not in str(err.value)
