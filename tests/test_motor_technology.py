"""The motor technology and a second motor (motor.type, motor.secondary_type) against
independent calculations: the two machines' losses computed one by one, the least-loss torque
split found numerically, and the engine's coefficients against the parameter classes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import tractive
from tractive.errors import InputError
from tractive.physics.powertrain import MACHINE_COPPER_FACTOR, machine_loss_factors, motor_loss
from tractive.vehicle import Vehicle

T_PEAK, P_PEAK, W_MAX = 400.0, 200_000.0, 16_000 * 2 * np.pi / 60
C_CU, F_I, F_W, C_0 = 58.5, 0.00284, 0.005, 0.34


def _loss(torque, w, t_peak, p_peak, copper=C_CU, iron=F_I, windage=F_W, const=C_0):
    return motor_loss(torque, w, t_peak, p_peak, W_MAX, copper, iron, windage, const)


def _combined(torque, w, primary, secondary, share):
    cu, fe, c0 = machine_loss_factors(primary, secondary, share)
    return _loss(torque, w, T_PEAK, P_PEAK, C_CU * cu, F_I * fe, F_W, C_0 * c0)


def test_one_permanent_magnet_motor_is_the_calibrated_model():
    assert [float(x) for x in machine_loss_factors("permanent_magnet", "none", 0.4)] == [1, 1, 1]


def test_induction_motor_doubles_the_copper_loss_hand_value():
    # at peak torque, standing: the copper loss c_cu·T_peak, twice for an induction machine
    # (stator and rotor cage: R_r' = R_s): 2 × 58.5 × 400 = 46 800 W, plus the constant
    # 0.34 × 400 = 136 W
    assert _combined(400.0, 0.0, "induction", "none", 0.4) == pytest.approx(46_936.0)
    assert _combined(0.0, 100.0, "induction", "none", 0.4) == pytest.approx(
        _loss(0.0, 100.0, T_PEAK, P_PEAK))                      # iron, windage, constant alike


@given(st.floats(0.05, 0.9), st.floats(-400.0, 400.0), st.floats(0.0, 1600.0))
def test_two_motors_of_one_technology_are_one_motor(share, torque, w):
    for kind in ("permanent_magnet",):
        assert _combined(torque, w, kind, kind, share) == pytest.approx(
            _loss(torque, w, T_PEAK, P_PEAK), rel=1e-12)


@given(st.floats(0.05, 0.9), st.floats(-400.0, 400.0), st.floats(1.0, 1600.0))
def test_an_idle_induction_second_motor_leaves_the_first_alone(share, torque, w):
    # independent: the first motor of (1 - s) of the size carries all the torque with its own
    # copper, iron and inverter losses; the second turns unpowered with its windage only
    first = _loss(torque, w, (1 - share) * T_PEAK, (1 - share) * P_PEAK)
    second = _loss(0.0, w, share * T_PEAK, share * P_PEAK, copper=0.0, iron=0.0, const=0.0)
    assert _combined(torque, w, "permanent_magnet", "induction", share) == pytest.approx(
        first + second, rel=1e-12)


@pytest.mark.parametrize("primary", ["induction", "wound_field"])
@pytest.mark.parametrize("share", [0.2, 0.4, 0.7])
def test_a_dragging_second_motor_shares_the_torque_for_the_least_copper_loss(primary, share):
    # independent: both machines energized; the split x of a torque T that minimizes
    # k1 x² + k2 (T - x)², found numerically, gives the combined copper coefficient
    t = 300.0
    k1 = MACHINE_COPPER_FACTOR[primary] * C_CU / ((1 - share) * T_PEAK)
    k2 = C_CU / (share * T_PEAK)
    best = minimize_scalar(lambda x: k1 * x**2 + k2 * (t - x) ** 2, bounds=(0, t),
                           method="bounded", options={"xatol": 1e-10})
    copper = _combined(t, 0.0, primary, "permanent_magnet", share) - C_0 * T_PEAK
    assert copper == pytest.approx(best.fun, rel=1e-9)


def test_effective_losses_are_what_the_engine_uses():
    base = Vehicle().with_updates({"drivetrain.drive": "AWD",
                                   "drivetrain.drive_axle_weight_fraction": 1.0})
    tech = base.with_updates({"motor.type": "wound_field", "motor.secondary_type": "induction",
                              "motor.secondary_share": 0.3})
    lo = tech.motor.effective_losses
    assert lo.copper_loss_w_per_nm == pytest.approx(C_CU * 2.0 / 0.7)
    assert lo.iron_fraction == pytest.approx(F_I * 0.7)
    assert lo.constant_loss_w_per_nm == pytest.approx(C_0 * 0.7)
    # the same losses given as a permanent-magnet motor's parameters: the same energy
    same = base.with_updates({"motor.losses.copper_loss_w_per_nm": lo.copper_loss_w_per_nm,
                              "motor.losses.iron_fraction": lo.iron_fraction,
                              "motor.losses.constant_loss_w_per_nm": lo.constant_loss_w_per_nm})
    for model in ("backward", "forward"):
        a = tractive.simulate(tech, "udds", model=model).summary
        b = tractive.simulate(same, "udds", model=model).summary
        assert a["energy_battery_j"] == pytest.approx(b["energy_battery_j"], rel=1e-12)
        assert a["loss_motor_j"] > tractive.simulate(base, "udds", model=model).summary[
            "loss_motor_j"]
    many = tractive.simulate_many([base, tech, same], "udds", model="backward")
    assert many["energy_battery_j"].iloc[1] == pytest.approx(many["energy_battery_j"].iloc[2],
                                                             rel=1e-12)


def test_a_second_motor_needs_all_wheel_drive():
    with pytest.raises(InputError, match=r"motor\.secondary_type.*AWD"):
        Vehicle().with_updates({"motor.secondary_type": "induction"})
    with pytest.raises(InputError, match=r"motor\.type"):
        Vehicle().with_updates({"motor.type": "brushed_dc"})


def test_a_second_drive_units_drag_adds_its_torque_times_the_speed():
    # hand value: 0.4 N·m at 1000 rad/s is 400 W, on top of the two motors' losses
    base = Vehicle().with_updates({"drivetrain.drive": "AWD",
                                   "drivetrain.drive_axle_weight_fraction": 1.0,
                                   "motor.secondary_type": "permanent_magnet"})
    drag = base.with_updates({"motor.secondary_drag_nm": 0.4})
    m0, m1 = base.motor, drag.motor

    def loss(m, t, w):
        lo = m.effective_losses
        return float(motor_loss(t, w, m.peak_torque_nm, m.peak_power_w, m.max_speed_radps,
                                lo.copper_loss_w_per_nm, lo.iron_fraction, lo.windage_fraction,
                                lo.constant_loss_w_per_nm))

    for t in (0.0, 150.0, -80.0):
        assert loss(m1, t, 1000.0) - loss(m0, t, 1000.0) == pytest.approx(400.0, rel=1e-12)
    # without a second motor the key has nothing to act on: refused, not ignored
    with pytest.raises(InputError, match="secondary_drag_nm"):
        Vehicle().with_updates({"motor.secondary_drag_nm": 0.4})
    # the engine: over a cycle, the drag's energy is T_d·∫ω dt at the motor (backward model,
    # same torques): compare with the series of the run without it
    a = tractive.simulate(base, "hwfet", model="backward")
    b = tractive.simulate(drag, "hwfet", model="backward")
    w = np.abs(np.asarray(a.series["motor_speed_rpm"])[1:]) * 2 * np.pi / 60
    assert b.summary["loss_motor_j"] - a.summary["loss_motor_j"] == pytest.approx(
        0.4 * w.sum(), rel=1e-9)                                # 1 s steps
