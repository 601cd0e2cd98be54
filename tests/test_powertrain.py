"""The pure powertrain functions against hand values, closed forms and invariants."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tractive.physics.powertrain import (
    battery_current,
    loss_coefficients,
    map_motor_loss,
    motor_loss,
    ocv_integral,
    regen_fade,
)

# a 300 N·m, 100 kW, 12 000 rpm motor: ω_base = 333.33 rad/s, ω_max = 1256.64 rad/s
T_PEAK, P_PEAK, W_MAX = 300.0, 100_000.0, 12_000 * 2 * np.pi / 60


def test_loss_coefficients_hand_values():
    kc, ki, kw, c0 = loss_coefficients(T_PEAK, P_PEAK, W_MAX, 58.5, 0.00284, 0.005, 0.34)
    assert kc == pytest.approx(58.5 / 300.0)            # W/(N·m)²
    assert ki == pytest.approx(0.00284 * 300.0)         # = f_i P_peak / ω_base
    assert kw == pytest.approx(0.005 * 1e5 / W_MAX**3)
    assert c0 == pytest.approx(0.34 * 300.0)            # 102 W


def test_motor_loss_hand_value_and_reference_points():
    # at peak torque the copper loss is c_cu·T_peak = 58.5 × 300 = 17 550 W
    assert motor_loss(300.0, 0.0, T_PEAK, P_PEAK, W_MAX, 58.5, 0.0, 0.0, 0.0) == pytest.approx(
        17_550.0)
    # at base speed, no torque: the iron loss is f_i·P_peak = 284 W, plus the constant 102 W
    w_base = P_PEAK / T_PEAK
    assert motor_loss(0.0, w_base, T_PEAK, P_PEAK, W_MAX, 58.5, 0.00284, 0.0, 0.34) == \
        pytest.approx(284.0 + 102.0)
    # windage at maximum speed: f_w·P_peak = 500 W
    assert motor_loss(0.0, W_MAX, T_PEAK, P_PEAK, W_MAX, 0.0, 0.0, 0.005, 0.0) == pytest.approx(
        500.0)
    # a motor that neither turns nor gives torque loses nothing
    assert motor_loss(0.0, 0.0, T_PEAK, P_PEAK, W_MAX) == 0.0


@given(st.floats(-400, 400), st.floats(0, 1200))
def test_motor_loss_same_motoring_and_generating(torque, speed):
    a = motor_loss(torque, speed, T_PEAK, P_PEAK, W_MAX)
    b = motor_loss(-torque, -speed, T_PEAK, P_PEAK, W_MAX)
    assert a == pytest.approx(b, rel=1e-12) and a >= 0.0


def test_map_motor_loss_constant_table():
    axes = ([0.0, 1000.0], [0.0, 400.0])
    table = [[0.9, 0.9], [0.9, 0.9]]
    # motoring: P_elec = P/η, loss = P(1/η − 1); generating: loss = |P|(1 − η)
    assert map_motor_loss(100.0, 200.0, *axes, table) == pytest.approx(20_000 * (1 / 0.9 - 1))
    assert map_motor_loss(-100.0, 200.0, *axes, table) == pytest.approx(20_000 * 0.1)
    gen = [[0.8, 0.8], [0.8, 0.8]]
    assert map_motor_loss(-100.0, 200.0, *axes, table, gen) == pytest.approx(20_000 * 0.2)
    # bilinear between the corners, held beyond the edges
    ramp = [[0.8, 0.8], [1.0, 1.0]]
    assert map_motor_loss(100.0, 500.0, *axes, ramp) == pytest.approx(50_000 * (1 / 0.9 - 1))
    assert map_motor_loss(100.0, 5000.0, *axes, ramp) == pytest.approx(0.0, abs=1e-9)


def test_regen_fade():
    np.testing.assert_allclose(regen_fade([0.0, 0.5, 1.75, 3.0, 10.0], 3.0, 0.5),
                               [0.0, 0.0, 0.5, 1.0, 1.0])
    np.testing.assert_array_equal(regen_fade([0.0, 0.1], 0.0, 0.0), [1.0, 1.0])  # no fade


@given(st.floats(-200_000, 200_000), st.floats(200, 800), st.floats(0.0, 0.5))
def test_battery_current_solves_the_power_balance(power, ocv, resistance):
    current, ok = battery_current(power, ocv, resistance)
    if ok:
        # P = V I − R I² (discharge positive)
        assert ocv * current - resistance * current**2 == pytest.approx(power, rel=1e-9, abs=1e-6)
        assert current * power >= 0.0  # same direction (a subnormal power may give 0 A)
    else:  # beyond the maximum power transfer V²/4R
        assert power > ocv**2 / (4 * resistance)


def test_battery_current_without_resistance_and_beyond_the_limit():
    current, ok = battery_current(36_000.0, 360.0, 0.0)
    assert ok and current == pytest.approx(100.0)
    current, ok = battery_current(1e6, 360.0, 0.1)        # V²/4R = 324 kW
    assert not ok and current == pytest.approx(360.0 / 0.2)


def test_ocv_integral_exact_for_piecewise_linear():
    # linear 300 → 400 V over SOC 0 → 1: ∫ from 0.1 to 0.9 = 0.8 × mean(310, 390) = 280 V
    assert ocv_integral(0.1, 0.9, [0.0, 1.0], [300.0, 400.0]) == pytest.approx(280.0)
    # a kink at 0.5 (300 → 350 → 360): exact trapezoids on both sides
    expected = 0.5 * (300 + 350) / 2 + 0.5 * (350 + 360) / 2
    assert ocv_integral(0.0, 1.0, [0.0, 0.5, 1.0], [300.0, 350.0, 360.0]) == pytest.approx(expected)


@given(st.floats(-200_000, 200_000), st.floats(200, 800), st.floats(0.0, 0.5),
       st.floats(1e-9, 1e-3))
def test_engine_battery_current_is_the_same_root(power, ocv, resistance, soc_per_amp):
    """The engine's current (kernels.battery.battery_current): (V − √(V² − 4RP))/(2R) where
    4R|P| > 1e-4·V², 2P/(V + √…) below and for R = 0 — the same root as the numpy function, to
    the first form's cancellation (≤ 2ε·V²/(4R|P|) ≤ 4.4e-12 relative), and the SOC it takes."""
    from tractive.engine.kernels.battery import battery_current as engine_current

    expected, ok = battery_current(power, ocv, resistance)
    if not ok:
        return
    current, dsoc = engine_current(power, ocv, resistance, soc_per_amp)
    assert current == pytest.approx(float(expected), rel=1e-11, abs=1e-12)
    assert ocv * current - resistance * current**2 == pytest.approx(power, rel=1e-9, abs=1e-6)
    assert dsoc == pytest.approx(current * soc_per_amp, rel=1e-15, abs=0.0)


def test_engine_battery_current_on_both_sides_of_its_switch():
    """Hand values: 36 kW at 360 V behind 0.1 Ω (4RP/V² = 0.111: the first form) and 3 W
    (9.3e-6: the second); both solve R·I² − V·I + P = 0."""
    from tractive.engine.kernels.battery import battery_current as engine_current

    for power in (36_000.0, 3.0):
        i, _ = engine_current(power, 360.0, 0.1, 1.0)
        exact = 2.0 * power / (360.0 + np.sqrt(360.0**2 - 0.4 * power))   # no cancellation
        assert i == pytest.approx(exact, rel=1e-12)
        assert 0.1 * i * i - 360.0 * i + power == pytest.approx(0.0, abs=1e-9)
    assert engine_current(36_000.0, 360.0, 0.0, 1.0)[0] == 100.0     # R = 0: P/V
