"""Seabed shapes: the fractal surface has the requested dimension and is reproducible."""

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.scene.seabed import FlatSeabed, FractalSeabed, ProfileSeabed, fractal_profile, measured_dimension


@pytest.mark.parametrize("dimension", [1.2, 1.5, 1.8])
def test_spectral_slope_matches_the_fractal_dimension(dimension):
    n, dx, outer = 4096, 1e-3, 2.0          # outer scale well beyond the profile: a pure power law
    profiles = np.array([fractal_profile(n, dx, dimension, 0.01, outer, seed) for seed in range(48)])
    # fit between 4 x the outer-scale wavenumber... and a quarter of Nyquist (away from the
    # taper's leakage at low k and aliasing at high k)
    k_lo = max(4 * 2 * np.pi / outer, 2 * np.pi / (n * dx) * 8)
    k_hi = 0.25 * np.pi / dx
    d = measured_dimension(profiles, dx, (k_lo, k_hi))
    assert abs(d - dimension) <= 0.05, f"requested D = {dimension}, measured {d:.3f}"


def test_same_seed_same_seabed_and_rms():
    a = FractalSeabed(mean_depth=0.15, dimension=1.4, rms=2e-3, outer_scale=0.3, x_range=(0.0, 1.2), seed=7)
    b = FractalSeabed(mean_depth=0.15, dimension=1.4, rms=2e-3, outer_scale=0.3, x_range=(0.0, 1.2), seed=7)
    c = FractalSeabed(mean_depth=0.15, dimension=1.4, rms=2e-3, outer_scale=0.3, x_range=(0.0, 1.2), seed=8)
    x = np.linspace(0.0, 1.2, 1001)
    assert np.array_equal(a.depth(x), b.depth(x))
    assert not np.array_equal(a.depth(x), c.depth(x))
    assert np.sqrt(np.mean(a.heights ** 2)) == pytest.approx(2e-3)
    assert np.mean(a.heights) == pytest.approx(0.0, abs=1e-15)
    # the fixed seed's first heights, recorded once: numpy's PCG64 stream and the synthesis are
    # platform-independent, so a different value here means the same seed gives another seabed
    assert a.heights[:3] == pytest.approx([-0.00513980397940441, -0.005000958656421599,
                                           -0.004959482994255289], rel=1e-9)


def test_flat_profile_and_csv(tmp_path):
    assert np.all(FlatSeabed(0.2).depth(np.array([0.0, 1.0])) == 0.2)
    f = tmp_path / "bed.csv"
    f.write_text("x,z\n0.0,0.10\n0.5,0.20\n1.0,0.15\n")
    p = ProfileSeabed.from_csv(f)
    assert p.depth(np.array([0.25, 0.75, 2.0])) == pytest.approx([0.15, 0.175, 0.15])
    with pytest.raises(SceneError, match="must be greater than"):
        ProfileSeabed(x=(0.0, 0.0), z=(0.1, 0.2))
    with pytest.raises(SceneError, match="between 1 and 2"):
        FractalSeabed(mean_depth=0.1, dimension=2.5, rms=1e-3, outer_scale=0.1, x_range=(0, 1))
