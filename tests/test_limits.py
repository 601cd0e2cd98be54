"""The battery's torque bound at full throttle: the closed form of the loss model against a
bisection on the bus power (tractive.physics.limits)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tractive
from tractive.physics.drivetrain import max_motor_torque
from tractive.physics.limits import WheelForceBounds, battery_limited_torque
from tractive.physics.powertrain import motor_loss


def _bisection(w, t_max, power, rating, losses):
    """The most T in [0, T_max] with T·ω + P_loss(T, ω) ≤ P, by 200 halvings (independent)."""
    lo, hi = np.zeros_like(t_max), t_max.copy()
    ok = t_max * w + motor_loss(t_max, w, *rating, *losses) <= power
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        inside = mid * w + motor_loss(mid, w, *rating, *losses) <= power
        lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
    return np.where(ok, t_max, lo)


@settings(max_examples=60, deadline=None)
@given(peak_torque=st.floats(50.0, 1000.0), peak_power_kw=st.floats(20.0, 500.0),
       max_rpm=st.floats(6000.0, 20000.0), copper=st.floats(0.0, 200.0, allow_subnormal=False),
       iron=st.floats(0.0, 0.02), windage=st.floats(0.0, 0.02), const=st.floats(0.0, 2.0),
       power_kw=st.floats(-5.0, 400.0))
def test_closed_form_is_the_bisection(peak_torque, peak_power_kw, max_rpm, copper, iron, windage,
                                      const, power_kw):
    rating = (peak_torque, peak_power_kw * 1e3, max_rpm * np.pi / 30.0)
    losses = (copper, iron, windage, const)
    w = np.linspace(0.0, rating[2], 301)
    t_max = max_motor_torque(w, *rating)
    got = battery_limited_torque(w, t_max, power_kw * 1e3, *rating, *losses)
    want = _bisection(w, t_max, power_kw * 1e3, rating, losses)
    assert np.all((got >= 0.0) & (got <= t_max))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9 * peak_torque)


def test_hand_values():
    # k_c = 58.5/200, no other loss: 0.2925·T² + 100·T = 20 000 → T = 142.18…
    kc = 58.5 / 200.0
    t = battery_limited_torque(100.0, 200.0, 20_000.0, 200.0, 1e9, 1e9, 58.5, 0.0, 0.0, 0.0)
    assert t == pytest.approx((-100.0 + np.sqrt(100.0**2 + 4 * kc * 20_000.0)) / (2 * kc),
                              rel=1e-14)
    # the envelope within the power: T_max; an idle loss beyond it: nothing
    assert battery_limited_torque(100.0, 50.0, 20_000.0, 200.0, 1e9, 1e9, 58.5, 0, 0, 0) == 50.0
    assert battery_limited_torque(100.0, 200.0, 10.0, 200.0, 1e9, 1e9, 58.5, 0, 0, 0.34) == 0.0
    # standing, no copper loss: any torque within the power (no shaft power at ω = 0)
    assert battery_limited_torque(0.0, 200.0, 5.0, 200.0, 1e9, 1e9, 0.0, 0, 0, 0) == 200.0


@pytest.mark.parametrize("name", ["chevrolet_bolt_2020", "nissan_leaf_2016"])
def test_the_vehicle_bound_uses_it_and_agrees_with_the_bisection(name):
    car = tractive.load_vehicle(name).with_updates({"battery.max_discharge_power_w": 60_000.0})
    bounds = WheelForceBounds(car, 0.0)
    assert bounds.battery_binds
    w = np.linspace(0.0, car.motor.max_speed_radps, 501)
    t_env = max_motor_torque(w, car.motor.peak_torque_nm, car.motor.peak_power_w,
                             car.motor.max_speed_radps)
    np.testing.assert_allclose(bounds.battery_torque(w, t_env),
                               bounds.battery_torque_bisection(w, t_env), rtol=1e-12,
                               atol=1e-9 * car.motor.peak_torque_nm)
