"""Geometry over pings: a platform track gives one scene per ping, mono- or bi-static, refused
(naming the ping) where an element would leave the domain or enter the seabed."""

import numpy as np
import pytest

from conftest import make_scene
from warpsonar.errors import SceneError
from warpsonar.sonar.pings import Track, ping_scenes, platform_positions

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 4 }'


def scene(extra=""):
    # a source and a 3-element receiver line 10 mm below it, in a 0.4 m x 0.2 m domain
    return make_scene(x=(0.0, 0.4), z=(0.0, 0.2), sources=[(0.05, 0.05, TONE)],
                      receivers=[(0.04, 0.06), (0.05, 0.06), (0.06, 0.06)], extra=extra)


def positions(sc):
    return (np.array([s.position for s in sc.sources]), np.array([r.position for r in sc.receivers]))


def test_mono_static_moves_sources_and_receivers_together():
    sc = scene()
    track = Track(pings=4, step=(0.05, 0.01))
    pings = ping_scenes(sc, track)
    assert len(pings) == 4
    s0, r0 = positions(sc)
    for k, p in enumerate(pings):
        s, r = positions(p)
        np.testing.assert_allclose(s, s0 + k * np.array([0.05, 0.01]), rtol=0, atol=1e-15)
        np.testing.assert_allclose(r, r0 + k * np.array([0.05, 0.01]), rtol=0, atol=1e-15)
        assert p.domain == sc.domain and p.time == sc.time and p.grid == sc.grid
    assert [r.name for r in pings[2].receivers] == [r.name for r in sc.receivers]
    assert track.mono_static


def test_start_places_the_centroid_of_the_moving_group():
    sc = scene()
    track = Track(pings=3, velocity=(2.0, 0.0), interval=0.025, start=(0.2, 0.1))
    assert track.displacement == pytest.approx((0.05, 0.0))
    centres = platform_positions(sc, track)
    np.testing.assert_allclose(centres, [[0.2, 0.1], [0.25, 0.1], [0.3, 0.1]], atol=1e-15)
    for k, p in enumerate(ping_scenes(sc, track)):
        s, r = positions(p)
        np.testing.assert_allclose(np.vstack([s, r]).mean(axis=0), centres[k], atol=1e-15)
        # the group keeps its shape: the source stays 10 mm above the middle receiver
        np.testing.assert_allclose(r[1] - s[0], [0.0, 0.01], atol=1e-15)


@pytest.mark.parametrize("moving, fixed", [("receivers", "sources"), ("sources", "receivers")])
def test_bi_static_keeps_one_side_fixed(moving, fixed):
    sc = scene()
    pings = ping_scenes(sc, Track(pings=3, step=(0.1, 0.0), moving=moving))
    s0, r0 = positions(sc)
    for k, p in enumerate(pings):
        s, r = positions(p)
        moved, still = (r, s) if moving == "receivers" else (s, r)
        base_moved, base_still = (r0, s0) if moving == "receivers" else (s0, r0)
        np.testing.assert_array_equal(still, base_still)
        np.testing.assert_allclose(moved, base_moved + [k * 0.1, 0.0], atol=1e-15)


def test_a_ping_leaving_the_domain_is_refused_naming_the_ping():
    sc = scene()
    with pytest.raises(SceneError, match=r"ping 7 of 10 puts (source 'source0'|receiver '\w+') at \(0\.4\d*, "
                                         r"[\d.]+\) m, outside the domain"):
        ping_scenes(sc, Track(pings=10, step=(0.05, 0.0)))
    # the last ping that fits: x = 0.06 + 6 x 0.05 = 0.36 m
    assert len(ping_scenes(sc, Track(pings=7, step=(0.05, 0.0)))) == 7


def test_a_ping_into_the_seabed_is_refused_naming_the_ping():
    sc = scene(extra='\n[seabed]\nkind = "pressure-release"\ndepth = 0.15\n')
    with pytest.raises(SceneError, match=r"ping 5 of 6 \(platform moved by \(0, 0\.1\) m\): .*not above the seabed"):
        ping_scenes(sc, Track(pings=6, step=(0.0, 0.02)))


@pytest.mark.parametrize("kwargs, needle", [
    (dict(pings=0, step=(0.1, 0.0)), "Track.pings = 0 must be at least 1"),
    (dict(pings=2), "give either Track.step"),
    (dict(pings=2, step=(0.1, 0.0), velocity=(1.0, 0.0), interval=0.1), "not both"),
    (dict(pings=2, velocity=(1.0, 0.0)), "Track.velocity needs Track.interval"),
    (dict(pings=2, step=(0.1, 0.0), interval=0.1), "Track.interval is only used with Track.velocity"),
    (dict(pings=2, velocity=(1.0, 0.0), interval=-1.0), "Track.interval = -1 s must be positive"),
    (dict(pings=2, step=(0.1,)), "Track.step must be two numbers"),
    (dict(pings=2, step=(0.1, 0.0), moving="receiver"), "did you mean 'receivers'"),
    (dict(pings=2.0, step=(0.1, 0.0)), "Track.pings must be an integer"),
])
def test_bad_tracks_are_refused_with_one_sentence(kwargs, needle):
    with pytest.raises(SceneError, match=None) as info:
        Track(**kwargs)
    assert needle in str(info.value)


def test_ping_scenes_needs_a_track():
    with pytest.raises(SceneError, match="track must be a Track"):
        ping_scenes(scene(), {"pings": 3})
