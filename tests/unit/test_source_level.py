"""Source level: ``level`` (dB re 1 µPa at 1 m) scales a signal so that the 2-D free field at
1 m has that RMS level; checked against the exact 2-D solutions and a simulation at 1 m."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import scene_text
from warpsonar.errors import SceneError
from warpsonar.scene import parse_scene
from warpsonar.scene.signals import (CW, REFERENCE_PRESSURE, Chirp, LevelScaled, Ricker, Scaled, ToneBurst,
                                     free_field_rms)
from warpsonar.studies.exact import free_field_2d, green_2d_freq

C = 1500.0


def rms_level_of_peak(p) -> float:
    """The level (dB re 1 µPa) of a sinusoid whose peak is max |p|: 20 log10(max|p| / √2 / 1 µPa)."""
    return 20 * math.log10(np.max(np.abs(p)) / math.sqrt(2) / REFERENCE_PRESSURE)


def test_free_field_rms_is_the_2d_greens_function_at_1_m():
    """peak · |G| / √2 with G = (i / 4c²) H0⁽¹⁾(kr), the studies module's Green's function: in the
    near field (kr < 1) and the far field, where it tends to √(2/(πkr)) / (4c²)."""
    for f in (100.0, 75e3):
        g = abs(complex(green_2d_freq(f, 1.0, C)))
        assert free_field_rms(3.0, f, C) == pytest.approx(3.0 * g / math.sqrt(2), rel=1e-12)
    k = 2 * math.pi * 75e3 / C
    assert free_field_rms(1.0, 75e3, C) == pytest.approx(math.sqrt(2 / (math.pi * k)) / (4 * C * C * math.sqrt(2)),
                                                         rel=1 / (8 * k))
    assert free_field_rms(1.0, 75e3, C, r=4.0) == pytest.approx(free_field_rms(1.0, 75e3, C) / 2, rel=1e-3)


@pytest.mark.parametrize("signal, tolerance_db", [
    (ToneBurst(75e3), 0.15),                 # sonar frequencies: far field at 1 m
    (ToneBurst(200.0), 0.15),                # kr = 0.84 at 1 m: the near field's exact Hankel
    (CW(75e3, length=4e-4), 0.15),           # a 30-cycle CW
    (Ricker(75e3), 0.35),                    # broadband: its peak falls short (docs/physics.md)
], ids=["tone-burst-75kHz", "tone-burst-200Hz", "cw", "ricker"])
def test_the_exact_field_at_1_m_has_the_level(signal, tolerance_db, reference):
    """The exact 2-D free field (``free_field_2d`` and the shared reference ``p_free2d_time``)
    of the level-scaled signal, at 1 m: its peak is √2 times the level's RMS pressure."""
    s = LevelScaled(signal, 180.0, C)
    t = 1.0 / C + np.linspace(*s.support, 2000)
    p = free_field_2d(s, 1.0, t, C)
    assert abs(rms_level_of_peak(p) - 180.0) <= tolerance_db
    p_ref = reference["ref_free2d"].p_free2d_time(s, 1.0, t, c=C, support=s.support)
    assert np.max(np.abs(p_ref - p)) <= 1e-6 * np.max(np.abs(p))


def test_a_run_with_level_180_records_180_db_at_1_m():
    """A 7.5 kHz tone burst of level = 180 in free space (absorbing sides), a receiver 1 m away:
    its peak is √2 · 10^(180/20) µPa within 0.2 dB, and within 0.05 dB of the exact solution's."""
    from warpsonar.runner import run_scene

    text = scene_text(x=(0.0, 1.6), z=(0.0, 0.8), top="absorbing", bottom="absorbing", left="absorbing",
                      right="absorbing", sources=[(0.3, 0.4, '{ type = "tone-burst", frequency = 7.5e3 }')],
                      receivers=[(1.3, 0.4)], grid="dx = 0.01", duration=2.8e-3)
    scene = parse_scene(text.replace("[[receiver]]", "level = 180\n\n[[receiver]]"))
    sig = scene.sources[0].signal
    assert isinstance(sig, LevelScaled) and sig.level == 180.0 and sig.sound_speed == C
    res = run_scene(scene, output=False, progress=False)
    p = res.receiver_pressure[0]
    assert abs(rms_level_of_peak(p) - 180.0) <= 0.2
    exact = free_field_2d(sig, 1.0, res.time, C)
    assert abs(rms_level_of_peak(p) - rms_level_of_peak(exact)) <= 0.05


def test_level_replaces_the_signals_scale_and_uses_the_water_at_the_source():
    """The weight sets the scaled signal's peak, whatever the inner amplitude; c is the water's
    sound speed at the source (a depth profile), the level's frequency the signal's centre."""
    a, b = LevelScaled(ToneBurst(75e3), 170.0, C), LevelScaled(ToneBurst(75e3, amplitude=-40.0), 170.0, C)
    t = np.linspace(*a.support, 20001)
    assert np.max(np.abs(a(t))) == pytest.approx(np.max(np.abs(b(t))), rel=1e-9)
    assert free_field_rms(a.peak_value(), 75e3, C) == pytest.approx(REFERENCE_PRESSURE * 10 ** (170 / 20), rel=1e-9)
    assert LevelScaled(ToneBurst(75e3), 190.0, C).weight == pytest.approx(10 * a.weight, rel=1e-12)
    assert Chirp(50e3, 100e3, 2e-4).centre_frequency() == 75e3
    text = scene_text(c=1500.0, sources=[(0.03, 0.06, '{ type = "ricker", frequency = 75e3 }')])
    text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.1], c = [1500.0, 1520.0] }")
    sig = parse_scene(text.replace("[[receiver]]", "level = 180\n\n[[receiver]]")).sources[0].signal
    assert sig.sound_speed == pytest.approx(1512.0)
    assert sig.centre_frequency() == 75e3 and sig.max_frequency() == Ricker(75e3).max_frequency()


ARRAY = '''
[[source_array]]
centre = [0.05, 0.02]
count = 3
spacing = 0.01
orientation = "horizontal"
signal = { type = "cw", frequency = 50e3 }
level = 170
weights = [0.5, 1.0, 0.25]
steer = 10
name = "tx"
'''


def test_each_element_of_an_array_has_the_level_before_its_weight():
    scene = parse_scene(scene_text(sources=[]) + ARRAY)
    t = np.linspace(0, 2e-4, 501)
    base = LevelScaled(CW(50e3), 170.0, C)
    for k, (w, el) in enumerate(zip((0.5, 1.0, 0.25), scene.sources)):
        assert isinstance(el.signal, Scaled) and el.signal.signal == base
        assert np.allclose(el.signal(t), w * base(t - el.signal.delay), rtol=0, atol=1e-12 * base.weight)
    assert Scaled(CW(50e3), 1.0, 1e-5).peak_frequency() == pytest.approx(50e3, rel=1e-2)   # an endless CW


@pytest.mark.parametrize("change, message", [
    (("level = 180", 'level = "180 dB"'),
     "source 'tx'.level must be a number in dB re 1 µPa at 1 m (SI units, no unit suffix), got the string '180 dB'"),
    (("level = 180", "level = true"), "source 'tx'.level must be a number in dB re 1 µPa at 1 m, got the boolean"),
    (("frequency = 75e3 }", "frequency = 75e3, amplitude = 2 }"),
     "source 'tx'.level and source 'tx'.signal.amplitude cannot both be given: the level sets the signal's scale"),
    (("level = 180", "levle = 180"), "unknown key 'source[0].levle' (did you mean 'source[0].level'"),
])
def test_bad_levels_are_one_sentence(change, message):
    text = scene_text(sources=[(0.03, 0.05, '{ type = "tone-burst", frequency = 75e3 }')])
    text = text.replace("[[receiver]]", 'level = 180\nname = "tx"\n\n[[receiver]]')
    parse_scene(text)
    with pytest.raises(SceneError) as e:
        parse_scene(text.replace(*change))
    assert message in str(e.value) and str(e.value).count(". ") == 0


def test_bad_array_levels_and_silent_signals_are_refused():
    text = scene_text(sources=[]) + ARRAY
    with pytest.raises(SceneError, match=r"source_array 'tx'\.level and source_array 'tx'\.signal\.amplitude cannot "
                                         r"both be given"):
        parse_scene(text.replace("frequency = 50e3 }", "frequency = 50e3, amplitude = 1 }"))
    with pytest.raises(SceneError, match=r"source_array 'tx'\.level must be a number in dB re 1 µPa at 1 m"):
        parse_scene(text.replace("level = 170", "level = [170]"))
    with pytest.raises(SceneError, match="LevelScaled.signal is zero throughout: a silent signal cannot be scaled"):
        LevelScaled(ToneBurst(75e3, amplitude=0.0), 180.0, C)
    with pytest.raises(SceneError, match="LevelScaled.sound_speed = -1 m/s must be positive"):
        LevelScaled(ToneBurst(75e3), 180.0, -1.0)
