"""Analytic sound-speed profiles: Munk's canonical profile and a convergent sound channel."""

import math

import numpy as np
import pytest

from conftest import scene_text
from warpsonar.errors import SceneError
from warpsonar.scene import ChannelSoundSpeed, MunkSoundSpeed, parse_scene


def test_munk_canonical_values():
    m = MunkSoundSpeed()
    # on the axis c = c_axis and dc/dz = 0; at the surface of the canonical ocean ~1548.5 m/s
    assert m.c_of_z(1300.0) == pytest.approx(1500.0)
    dz = 1e-3
    assert (m.c_of_z(1300.0 + dz) - m.c_of_z(1300.0 - dz)) / (2 * dz) == pytest.approx(0.0, abs=1e-6)
    eta = 2 * (0.0 - 1300.0) / 1300.0
    assert m.c_of_z(0.0) == pytest.approx(1500.0 * (1 + 0.00737 * (eta + math.exp(-eta) - 1)))
    assert m.c_of_z(0.0) == pytest.approx(1548.52, abs=0.01)
    assert m.bounds_in((0.0, 5000.0))[0] == pytest.approx(1500.0)


def test_channel_minimum_turning_depth_and_sampling():
    ch = ChannelSoundSpeed(axis_depth=0.2, c_axis=1480.0, gradient=400.0)
    c = ch.sample(np.array([0.0, 1.0]), np.array([0.0, 0.2, 0.3]))
    assert c.shape == (3, 2) and np.allclose(c[:, 0], [1560.0, 1480.0, 1520.0])
    # Snell: c(z_turn) cos(0) = c_axis / cos(theta)
    off = ch.turning_offset(15.0)
    assert ch.c_of_z(0.2 + off) == pytest.approx(1480.0 / math.cos(math.radians(15.0)))
    assert ch.bounds_in((0.0, 0.4)) == (1480.0, 1560.0)


def test_profiles_from_a_scene_file_and_bad_keys():
    base = scene_text(sources=[(0.05, 0.05, '{ type = "ricker", frequency = 75e3 }')])
    sc = parse_scene(base.replace("sound_speed = 1500.0",
                                  'sound_speed = { type = "channel", axis_depth = 0.05, gradient = 500.0 }'))
    assert isinstance(sc.water.sound_speed, ChannelSoundSpeed)
    assert sc.min_sound_speed() == 1480.0 and sc.max_sound_speed() == pytest.approx(1480.0 + 500 * 0.05)
    sc = parse_scene(base.replace("sound_speed = 1500.0", 'sound_speed = { type = "munk", axis_depth = 0.05, width = 0.05 }'))
    assert isinstance(sc.water.sound_speed, MunkSoundSpeed)
    with pytest.raises(SceneError, match="water.sound_speed.gradiant.*did you mean 'water.sound_speed.gradient'"):
        parse_scene(base.replace("sound_speed = 1500.0",
                                 'sound_speed = { type = "channel", axis_depth = 0.05, gradiant = 5.0 }'))
    with pytest.raises(SceneError, match="water.sound_speed.axis_depth is required"):
        parse_scene(base.replace("sound_speed = 1500.0", 'sound_speed = { type = "channel" }'))
    with pytest.raises(SceneError, match="ChannelSoundSpeed.gradient = -1 .* must be zero or positive"):
        ChannelSoundSpeed(axis_depth=0.1, gradient=-1.0)
