"""warpsonar.studies.exact's circular cylinder: the modal series obeys its boundary conditions,
reciprocity and its no-contrast limit, has converged, and its time-domain form agrees with the
free field it is added to."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warpsonar.errors import SceneError
from warpsonar.scene import Fluid
from warpsonar.scene.signals import ToneBurst
from warpsonar.studies import exact

C, RHO, A, RS = 1500.0, 1000.0, 0.01, 0.05
SAND = Fluid(1700.0, 1800.0)
THETA = np.linspace(0.0, np.pi, 13)
KAS = (0.3, 2.5, 12.0)
# 6th-order one-sided first derivative: f'(x) = sum_j w_j f(x + j h) / h + O(h^6)
FORWARD = np.array([-49 / 20, 6, -15 / 2, 20 / 3, -15 / 4, 6 / 5, -1 / 6])


def freq(ka: float) -> float:
    return ka * C / (2 * math.pi * A)


def field(ka, r, material, which="total", theta=THETA, r_s=RS, **kw):
    return exact.cylinder_green_2d_freq(freq(ka), r, theta, r_s, A, C, RHO, material, field=which, **kw)


def d_dr(ka, material, which, sign=1.0):
    """d/dr of the field at r = a from one side (sign +1: outside, -1: inside)."""
    h = 1e-3 * A
    values = [field(ka, A + sign * j * h, material, which) for j in range(FORWARD.size)]
    return sign * sum(w * v for w, v in zip(FORWARD, values)) / h


def incident(ka, r, theta=THETA, r_s=RS):
    distance = np.sqrt(r * r + r_s * r_s + 2 * r * r_s * np.cos(theta))
    return np.array([exact.green_2d_freq(freq(ka), d, C) for d in distance])


@pytest.mark.parametrize("ka", KAS)
def test_pressure_release_total_field_vanishes_on_the_surface(ka):
    total = field(ka, A, "pressure-release")
    # the series' scattered field cancels the closed-form incident Hankel function to rounding
    assert np.max(np.abs(total)) <= 1e-12 * np.max(np.abs(incident(ka, A)))


@pytest.mark.parametrize("ka", KAS)
def test_rigid_total_field_has_no_normal_derivative_on_the_surface(ka):
    k = 2 * math.pi * freq(ka) / C
    scale = k * np.max(np.abs(field(ka, A, "rigid")))
    # the one-sided difference is exact to ~1e-11 of k |p| at h = a/1000
    assert np.max(np.abs(d_dr(ka, "rigid", "total"))) <= 1e-8 * scale


@pytest.mark.parametrize("ka", KAS)
def test_fluid_pressure_and_normal_velocity_are_continuous(ka):
    outside, inside = field(ka, A, SAND), field(ka, A, SAND, "interior")
    assert np.max(np.abs(outside - inside)) <= 1e-12 * np.max(np.abs(outside))
    flux_out = d_dr(ka, SAND, "total") / RHO
    flux_in = d_dr(ka, SAND, "interior", sign=-1.0) / SAND.density
    assert np.max(np.abs(flux_out - flux_in)) <= 1e-8 * np.max(np.abs(flux_out))
    # and the interface is not trivially transparent: the normal derivative jumps with 1/rho
    assert np.max(np.abs(d_dr(ka, SAND, "total") - d_dr(ka, SAND, "interior", sign=-1.0))) > \
        1e-2 * np.max(np.abs(d_dr(ka, SAND, "total")))


@pytest.mark.parametrize("material", ["rigid", "pressure-release", SAND], ids=["rigid", "soft", "fluid"])
def test_reciprocity_source_and_receiver_swapped(material):
    r, theta = 3 * A, np.array([0.3, 1.7, 2.9])
    here = field(2.5, r, material, "scattered", theta=theta, r_s=RS)
    swapped = field(2.5, RS, material, "scattered", theta=-theta, r_s=r)
    assert np.max(np.abs(here - swapped)) <= 1e-13 * np.max(np.abs(here))
    total = field(2.5, r, material, "total", theta=theta, r_s=RS)
    assert np.max(np.abs(total - field(2.5, RS, material, "total", theta=-theta, r_s=r))) <= \
        1e-13 * np.max(np.abs(total))


@pytest.mark.parametrize("ka", KAS)
def test_a_fluid_like_the_water_scatters_nothing(ka):
    water = Fluid(C, RHO)
    assert np.max(np.abs(field(ka, 3 * A, water, "scattered"))) <= 1e-14 * np.max(np.abs(incident(ka, 3 * A)))
    # and inside it the field is the incident one (the interior coefficients B_n)
    inside = field(ka, 0.6 * A, water, "interior")
    assert np.max(np.abs(inside - incident(ka, 0.6 * A))) <= 1e-12 * np.max(np.abs(inside))


def test_fluid_tends_to_rigid_and_to_pressure_release():
    heavy = field(2.5, 3 * A, Fluid(C, 1e9), "scattered")
    light = field(2.5, 3 * A, Fluid(C, 1e-3), "scattered")
    rigid, soft = field(2.5, 3 * A, "rigid", "scattered"), field(2.5, 3 * A, "pressure-release", "scattered")
    # q = rho c / (rho1 c1) is 1e-6 and 1e6: the coefficients differ from the limits by O(q), O(1/q)
    assert np.max(np.abs(heavy - rigid)) <= 1e-5 * np.max(np.abs(rigid))
    assert np.max(np.abs(light - soft)) <= 1e-5 * np.max(np.abs(soft))
    assert np.max(np.abs(rigid - soft)) > 0.1 * np.max(np.abs(rigid))


@pytest.mark.parametrize("ka", KAS)
@pytest.mark.parametrize("material", ["rigid", "pressure-release", SAND], ids=["rigid", "soft", "fluid"])
def test_the_adaptive_truncation_has_converged(ka, material):
    for r in (A, 3 * A):
        adaptive = field(ka, r, material, "scattered")
        n = int(math.ceil(ka + 4 * ka ** (1 / 3) + 10))
        more = field(ka, r, material, "scattered", nmax=n + 30)
        assert np.max(np.abs(adaptive - more)) <= 1e-10 * np.max(np.abs(more))
        fewer = field(ka, r, material, "scattered", nmax=max(1, int(ka) - 1))
        assert np.max(np.abs(fewer - more)) > 1e-6 * np.max(np.abs(more))   # the orders matter


def test_backscatter_of_a_small_rigid_cylinder_is_weaker_than_of_a_soft_one():
    # Rayleigh limit (ka << 1): soft ~ 1/log(ka), rigid ~ (ka)^2: the soft echo dominates
    rigid = abs(field(0.05, 3 * A, "rigid", "scattered", theta=np.pi))
    soft = abs(field(0.05, 3 * A, "pressure-release", "scattered", theta=np.pi))
    assert rigid < 0.05 * soft


@pytest.fixture(scope="module")
def pulse():
    f0 = freq(2.5)
    sig = ToneBurst(f0, cycles=4)
    dt = 1 / (40 * f0)
    return sig, dt, sig(np.arange(2400) * dt)


def test_time_domain_pressure_release_total_vanishes_on_the_surface(pulse):
    _, dt, s = pulse
    theta = np.array([0.0, np.pi / 2, np.pi])
    scattered = exact.cylinder_2d(s, dt, A, theta, RS, A, C, RHO, "pressure-release")
    distance = np.sqrt(A * A + RS * RS + 2 * A * RS * np.cos(theta))
    free = np.array([exact.free_field_2d_freq(s, dt, d, C) for d in distance])
    # the default threshold skips frequencies below 1e-10 of the spectrum's peak
    assert np.max(np.abs(scattered + free)) <= 1e-8 * np.max(np.abs(free))
    assert scattered.shape == (3, s.size)


def test_time_domain_echo_is_causal_and_matches_the_frequency_domain(pulse):
    sig, dt, s = pulse
    p = exact.cylinder_2d(s, dt, 3 * A, np.pi, RS, A, C, RHO, SAND)
    t = np.arange(s.size) * dt
    # nothing before the shortest path source -> surface -> receiver, 6a, leaves the pulse's onset
    early = t < (RS + 3 * A - 2 * A) / C + sig.t_on - 8 * sig.rise_time
    assert np.max(np.abs(p[early])) <= 1e-3 * np.max(np.abs(p))
    assert np.max(np.abs(p[~early])) > 0
    # the echo's spectrum at f0 over the source's is the frequency-domain transfer function
    f0 = sig.frequency
    echo = np.sum(p * np.exp(2j * np.pi * f0 * t))
    source = np.sum(s * np.exp(2j * np.pi * f0 * t))
    transfer = exact.cylinder_green_2d_freq(f0, 3 * A, np.pi, RS, A, C, RHO, SAND)
    assert abs(echo / source - transfer) <= 1e-6 * abs(transfer)     # the record holds the whole echo


@pytest.mark.parametrize("kwargs, key", [
    (dict(r_s=0.5 * A), "r_s"), (dict(r=0.5 * A), "r must be at least"), (dict(a=-1.0), "a must"),
    (dict(material="steel"), "material"), (dict(material=Fluid(1700, 1800, 0.5)), "attenuation"),
    (dict(field="inside"), "field must"), (dict(field="interior", material="rigid"), "needs a fluid"),
    (dict(field="interior", material=SAND, r=2 * A), "r must lie in"), (dict(nmax=-1), "nmax"),
    (dict(c=0.0), "c must"), (dict(frequency=0.0), "frequency"),
])
def test_bad_arguments_are_refused_with_one_sentence(kwargs, key):
    args = dict(frequency=freq(2.5), r=3 * A, theta=np.pi, r_s=RS, a=A, c=C, rho=RHO, material="rigid")
    args.update(kwargs)
    field_ = args.pop("field", "scattered")
    nmax = args.pop("nmax", None)
    with pytest.raises(SceneError, match=key) as err:
        exact.cylinder_green_2d_freq(*args.values(), field=field_, nmax=nmax)
    assert isinstance(err.value, ValueError) and str(err.value).count(". ") == 0
