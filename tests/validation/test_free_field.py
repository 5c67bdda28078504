"""Receiver traces against exact solutions, absolute amplitude included.

Errors are max |p − p_exact| / max |p_exact| over a window that ends before any wave reflected
by a side of the domain can reach the receiver (the walls are placed for that).
"""

import numpy as np
import pytest

from conftest import make_scene
from warpsonar.studies import exact
from warpsonar.solver.simulation import Simulation

C, F0 = 1500.0, 75e3
LAM = C / F0
RICKER = f"{{ type = \"ricker\", frequency = {F0!r} }}"
TONE = f"{{ type = \"tone-burst\", frequency = {F0!r}, cycles = 8 }}"


def _run(scene):
    sim = Simulation(scene)
    try:
        return sim.run(progress=False)
    finally:
        sim.close()


def _signal(scene):
    return scene.sources[0].signal


def free_field_error(sig_toml: str, ppw_f0: float, order: int, courant: float, distance=5.0):
    """Free-field error at ``distance`` wavelengths; grid spacing λ(f0)/ppw_f0 (stricter than
    the scene's ``ppw``, which refers to the −6 dB top of the spectrum)."""
    probe = make_scene(sources=[(0.0, 0.0, sig_toml)], receivers=[(0.0, 0.0)], x=(-1, 1), z=(-1, 1))
    sig = _signal(probe)
    t_end = sig.support[1] + (distance + 3) / F0
    margin = 0.5 * (C * t_end + distance * LAM) + 2 * LAM           # walls beyond the window
    h = LAM / ppw_f0
    half = np.ceil(margin / h) * h
    scene = make_scene(x=(-half, half), z=(-half, half), sources=[(0.0, 0.0, sig_toml)],
                       receivers=[(distance * LAM, 0.0)], grid=f"dx = {float(h)!r}", order=order,
                       courant=courant, duration=t_end, dtype="float64")
    res = _run(scene)
    ex = exact.free_field_2d(sig, distance * LAM, res.time, C)
    return np.max(np.abs(res.receiver_pressure[0] - ex)) / np.max(np.abs(ex)), res


@pytest.mark.parametrize("sig", [RICKER, TONE], ids=["ricker", "tone-burst"])
def test_free_field_order4_20ppw_within_2_percent(sig):
    err, res = free_field_error(sig, 20, order=4, courant=0.5)
    # a numpy implementation of the same scheme gives 1.4 % for this case
    assert err <= 0.02, f"max error {100 * err:.2f} % of the peak"
    assert res.summary.complete


@pytest.mark.slow
def test_order2_converges_at_second_order_between_20_and_40_ppw():
    e20, _ = free_field_error(RICKER, 20, order=2, courant=0.5)
    e40, _ = free_field_error(RICKER, 40, order=2, courant=0.5)
    rate = np.log2(e20 / e40)
    assert abs(rate - 2.0) <= 0.3, f"errors {e20:.4f} -> {e40:.4f}: observed order {rate:.2f}"


@pytest.mark.parametrize("sig", [RICKER, TONE], ids=["ricker", "tone-burst"])
def test_pressure_release_waveguide_order4_within_2_percent(sig):
    """Surface and seabed p = 0, depth 3 λ; images up to ~20 λ of path reach the receiver."""
    depth, zs, zr, offset = 3 * LAM, 1 * LAM, 2 * LAM, 5 * LAM
    probe = make_scene(sources=[(0.0, 0.0, sig)], receivers=[(0.0, 0.0)], x=(-1, 1), z=(-1, 1))
    s = _signal(probe)
    t_end = s.support[1] + 20 * LAM / C
    h = LAM / 20
    side = np.ceil((0.5 * (C * t_end + offset) + 2 * LAM) / h) * h     # side walls out of the window
    scene = make_scene(x=(-side, side + offset), z=(0.0, depth), sources=[(0.0, zs, sig)],
                       receivers=[(offset, zr)], grid=f"dx = {float(h)!r}", order=4, courant=0.25,
                       duration=t_end, dtype="float64")
    res = _run(scene)
    ex = exact.waveguide_2d(s, offset, zs, zr, res.time, C, depth=depth)
    err = np.max(np.abs(res.receiver_pressure[0] - ex)) / np.max(np.abs(ex))
    # a numpy implementation of the same scheme gives 0.46 % at courant 0.25
    assert err <= 0.02, f"max error {100 * err:.2f} % of the peak"
