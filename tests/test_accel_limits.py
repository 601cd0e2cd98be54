"""The car's hard limits in the constant-torque study (`tractive accel`, :func:`accelerate`) and in
the numerical run of any effort (:func:`simulate_effort`): the speed limiter, the battery's energy
window, and braking (negative) torques against the driven tyres' grip and the charge limit.

Each limit has its hand calculation here; every case refused below was accepted before.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from tractive.errors import InputError
from tractive.physics.traction import drive_layout, driven_axle_load
from tractive.studies.dynamics import accel_study, accelerate
from tractive.studies.motion import (
    braking_grip_n,
    charge_limit_w,
    regen_power_w,
    simulate_effort,
)
from tractive.units import KMH_TO_MPS
from tractive.vehicle.files import load_vehicle
from tractive.vehicle.params import Vehicle

#: The default car (m = 1500 kg, C_D·A = 0.26·2.2 m², r = 0.3 m, G = 8.5, η_g = 0.95, J_M =
#: 0.05 kg·m², 300 N·m / 100 kW / 12 000 rpm, FWD with 60 % of its weight on the front axle, h =
#: 0.53 m, L = 2.6 m) with μ = 0.1 and a 5 kW charge limit: the QA's ice.toml.
ICE_TOML = "name = \"icy\"\n[tires]\nfriction_coefficient = 0.1\n[battery]\n" \
           "max_charge_power_w = 5000.0\n"
#: A 0.05 kWh pack (180 kJ) with R = 0.05 Ω: the QA's tiny.toml.
TINY_TOML = "name = \"tiny pack\"\n[battery]\nusable_energy_kwh = 0.05\n" \
            "internal_resistance_ohm = 0.05\n"

V100 = 100 * KMH_TO_MPS          # 27.778 m/s
V10 = 10 * KMH_TO_MPS
M, G_ACC, MEQ = 1500.0, 9.81, 1500.0 + 8.5**2 * 0.05 / (0.95 * 0.3**2)   # m_eq = 1542.25 kg
M_DRV = 8.5**2 * 0.05 / (0.95 * 0.3**2)   # the rotor reflected to the road, 42.25 kg
HL = 0.53 / 2.6                            # h/L = 0.2038
OMEGA100 = V100 / 0.3 * 8.5                # 787.04 rad/s at 100 km/h


def _car(tmp_path, text: str, name: str = "car.toml") -> tuple[Vehicle, str]:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_vehicle(str(path)), str(path)


# --- 1. the speed limiter ------------------------------------------------------------------------


def test_target_above_the_speed_limiter_is_refused(cli):
    """The Bolt's limiter is 146.5 km/h; its motor alone would allow 8 810 rpm·r/G = 152.4 km/h.
    150 km/h was accepted (a default torque of 164.2 N·m, 24.3 s); now refused, naming the
    limiter. Below it the run is unchanged."""
    bolt = load_vehicle("chevrolet_bolt_2020")
    assert bolt.drivetrain.max_vehicle_speed_kmh == 146.5
    assert bolt.top_motor_speed_limited_mps / KMH_TO_MPS == pytest.approx(152.36, abs=0.01)
    with pytest.raises(InputError, match=r"target speed 150 km/h: above the car's speed limiter "
                                         r"\(drivetrain.max_vehicle_speed_kmh = 146.5 km/h\)"):
        accelerate(bolt, target_mps=150 * KMH_TO_MPS)
    with pytest.raises(InputError, match="speed limiter"):
        accelerate(bolt, 50.0, target_mps=100 * KMH_TO_MPS, initial_mps=148 * KMH_TO_MPS)
    assert accelerate(bolt, target_mps=146 * KMH_TO_MPS).time_to_target_s > 0
    # braking or coasting from above the limiter is not the limiter's business (it cuts drive)
    assert accelerate(bolt, 0.0, target_mps=100 * KMH_TO_MPS,
                      initial_mps=150 * KMH_TO_MPS).time_to_target_s > 0
    cli("accel", "--vehicle", "chevrolet_bolt_2020", "--target-kmh", "150").assert_input_error(
        "speed limiter", "146.5 km/h")


def test_numeric_run_refuses_a_driving_torque_beyond_the_limiter():
    """Default car with a 120 km/h limiter (motor: 1256.6 rad/s·0.3/8.5 = 159.7 km/h): 60 N·m
    (1615 N at the wheels, v_T = 230.7 km/h) to 130 km/h is refused past 120 km/h."""
    car = Vehicle().with_updates({"drivetrain.max_vehicle_speed_kmh": 120.0})
    with pytest.raises(InputError, match="speed limiter"):
        simulate_effort(car, motor_torque_nm=60.0, target_mps=130 * KMH_TO_MPS)
    with pytest.raises(InputError, match="speed limiter"):
        accelerate(car, 60.0, target_mps=130 * KMH_TO_MPS)
    run = simulate_effort(car, motor_torque_nm=60.0, target_mps=119 * KMH_TO_MPS)
    assert run.ended_by == "target speed"


# --- 2. the battery's energy window --------------------------------------------------------------


def _chemical_energy_by_quad(car: Vehicle, torque: float, t_f: float, k1: float,
                             k2: float) -> float:
    """∫ V_oc·I dt over v(t) = v_T·tanh(√(K1K2)·t), I = 2P/(V_oc + √(V_oc² − 4RP)) and
    P = Tω + k_c T² + k_i ω + k_w ω³ + C + P_aux (the loss model written out), by quad."""
    mo = car.motor
    kc, ki = 58.5 / 300.0, 0.00284 * 300.0
    kw, c0 = 0.005 * 100e3 / mo.max_speed_radps**3, 0.34 * 300.0
    soc, volts = car.battery.ocv_curve
    v_oc = float(np.interp(0.95, soc, volts))          # 400.38 V at SOC_max
    r = car.battery.resistance_ohm
    v_t = math.sqrt(k2 / k1)

    def power(t):
        w = v_t * math.tanh(math.sqrt(k1 * k2) * t) / 0.3 * 8.5
        p = torque * w + kc * torque**2 + ki * w + kw * w**3 + c0 + 300.0
        return v_oc * 2 * p / (v_oc + math.sqrt(v_oc * v_oc - 4 * r * p))

    return quad(power, 0.0, t_f, epsabs=0, epsrel=1e-10, limit=200)[0]


def test_a_run_beyond_the_battery_window_is_refused(tmp_path, cli):
    """0→100 km/h at the default 127.06 N·m (3420 N) takes 683.7 kJ at the motor shaft; the
    kinetic energy alone is ½·1542.25·27.78² = 595.0 kJ, the chemical energy with the motor's
    losses, 300 W of auxiliaries and the pack's R·I² 753.6 kJ. A 0.05 kWh pack holds 180 kJ
    (start at SOC_max: the whole window). Was accepted; now refused, and it runs out before
    √(2·180 kJ/m_eq) = 15.28 m/s = 55.0 km/h (where even the kinetic energy would have used it)."""
    tiny, path = _car(tmp_path, TINY_TOML)
    assert 0.5 * MEQ * V100**2 == pytest.approx(595.0e3, rel=1e-4)
    with pytest.raises(InputError, match=r"753.6 kJ of chemical energy.*more than the 180 kJ") \
            as caught:
        accelerate(tiny)
    v_out = float(str(caught.value).rsplit(", ", 1)[1].removesuffix(" km/h"))
    assert v_out < math.sqrt(2 * 180e3 / MEQ) / KMH_TO_MPS   # 55.0 km/h
    cli("accel", "--vehicle", path).assert_input_error("753.6 kJ", "180 kJ")


def test_the_energy_counts_the_losses_not_only_the_shaft(tmp_path):
    """A 0.2 kWh (720 kJ) pack holds the shaft's 683.7 kJ but not the chemical 753.6 kJ (by quad
    on the closed form, independently of the code's 401-sample trapezoid): refused; 0.22 kWh
    (792 kJ) holds it."""
    tiny, _ = _car(tmp_path, TINY_TOML)
    big = tiny.with_updates({"battery.usable_energy_kwh": 0.22})
    run = accelerate(big)
    assert run.energy_motor_j == pytest.approx(683.7e3, rel=1e-4)
    s = run.summary
    e_chem = _chemical_energy_by_quad(big, run.motor_torque_nm, run.time_to_target_s,
                                      s["k1_per_m"], s["k2_mps2"])
    assert e_chem == pytest.approx(753.6e3, rel=2e-4)
    assert 720e3 < e_chem < 792e3
    with pytest.raises(InputError, match=r"753.6 kJ.*720 kJ"):
        accelerate(tiny.with_updates({"battery.usable_energy_kwh": 0.2}))
    # the study keeps the impossible case with its reason
    study = accel_study(tiny, vary=("battery.usable_energy_kwh", [0.2, 0.22]))
    assert study.results[0] is None and "720 kJ" in study.errors[0]
    assert study.results[1] is not None


# --- 3. braking: the driven tyres' grip and the charge limit -------------------------------------


def _grip_by_hand(v: float, front_driven: bool) -> float:
    """B_max at a speed on level ground, μ = 0.1: B(1 − (m_drv ∓ μ(h/L)m)/m_eq) =
    μ[0.6·m·g ∓ (h/L)(F_AD − (m/m_eq)F_res)] + (m_drv/m_eq)F_res (− front-driven, + rear)."""
    f_ad = 0.5 * 1.25 * 0.26 * 2.2 * v * v
    f_res = 0.01 * M * G_ACC + f_ad
    s = -1.0 if front_driven else 1.0
    num = 0.1 * (0.6 * M * G_ACC + s * HL * (f_ad - M / MEQ * f_res)) + M_DRV / MEQ * f_res
    return num / (1.0 - (M_DRV - s * 0.1 * HL * M) / MEQ)


def test_braking_grip_gains_load_on_the_front_axle(tmp_path):
    """At 100 km/h: F_AD = 275.85 N, F_res = 423.0 N; front-driven B_max = 897.25/0.95278 =
    941.7 N, its tyres passing B − m_drv(B + F_res)/m_eq = 904.3 N > the static μ·0.6·m·g =
    882.9 N (the front gains load braking); rear-driven 898.5 N, its tyres 862.3 N < 882.9 N
    (the rear loses it). At B_max the tyre force is μ·N_d of driven_axle_load."""
    ice, _ = _car(tmp_path, ICE_TOML)
    rwd = ice.with_updates({"drivetrain.drive": "RWD"})
    fwd_b, rwd_b = float(braking_grip_n(ice, V100)), float(braking_grip_n(rwd, V100))
    assert fwd_b == pytest.approx(_grip_by_hand(V100, True), rel=1e-12)
    assert fwd_b == pytest.approx(941.72, abs=0.01)
    assert rwd_b == pytest.approx(_grip_by_hand(V100, False), rel=1e-12)
    assert rwd_b == pytest.approx(898.53, abs=0.01)
    f_res = 0.01 * M * G_ACC + 0.5 * 1.25 * 0.26 * 2.2 * V100**2
    static = 0.1 * 0.6 * M * G_ACC                                    # 882.9 N
    for car, b, above in ((ice, fwd_b, True), (rwd, rwd_b, False)):
        a = -(b + f_res) / MEQ
        tyre = b - M_DRV * (b + f_res) / MEQ
        load = float(driven_axle_load(M, drive_layout(car), 0.53, 2.6, a, 0.0,
                                      0.5 * 1.25 * 0.26 * 2.2 * V100**2, G_ACC))
        assert tyre == pytest.approx(0.1 * load, rel=1e-12)
        assert (tyre > static) is above
    awd = ice.with_updates({"drivetrain.drive": "AWD"})   # every wheel: μ·m·g, m_drv of 4 wheels
    assert float(braking_grip_n(awd, 0.0)) >= 0.1 * M * G_ACC


def test_braking_torque_beyond_the_grip_is_refused(tmp_path, cli):
    """−127 N·m gives F_TE = −127·8.5/(0.95·0.3) = −3787.7 N (the braking relation ÷η_g): at
    100 km/h a = −(3787.7 + 423.0)/1542.25 = −2.730 m/s², the front axle carries 8829 +
    (h/L)(m·2.730 − 275.85) = 9607.6 N, grip 960.8 N against a tyre force of 3672 N. Was
    accepted (9.55 s to 10 km/h); now refused, in the closed form and numerically. The most
    braking held from 100 down to 10 km/h is min B_max·η_g·r/G (at 10 km/h)."""
    ice, path = _car(tmp_path, ICE_TOML)
    force = -127 * 8.5 / (0.95 * 0.3)
    a = (force - 423.0) / MEQ
    assert 0.1 * (0.6 * M * G_ACC + HL * (M * -a - 275.85)) == pytest.approx(960.8, abs=0.1)
    hold = _grip_by_hand(V10, True) * 0.95 * 0.3 / 8.5
    with pytest.raises(InputError, match=rf"grip while braking at 100 km/h \(941.7 N there.*"
                                         rf"at most {hold:.4g} N·m of braking"):
        accelerate(ice, -127.0, target_mps=V10, initial_mps=V100)
    with pytest.raises(InputError, match="grip while braking"):
        simulate_effort(ice, motor_torque_nm=-127.0, initial_mps=V100, target_mps=V10)
    cli("accel", "--vehicle", path, "--initial-kmh", "100", "--target-kmh", "10",
        "--motor-torque-nm", "-127").assert_input_error("grip while braking", "941.7 N")
    # driving the other way is refused as before (grip 888.4 N, the front unloaded)
    cli("accel", "--vehicle", path, "--initial-kmh", "10", "--target-kmh", "100",
        "--motor-torque-nm", "127").assert_input_error("driven tyres' grip", "888.4 N")


def test_regeneration_beyond_the_charge_limit_is_refused(tmp_path, cli):
    """−25 N·m (745.6 N at the wheels, within the 941.7 N grip) at ω = 787.04 rad/s: shaft
    19 676 W less the loss k_c T² + k_i ω + k_w ω³ + C = 121.9 + 670.6 + 122.8 + 102 = 1017.3 W
    returns 18 659 W > 5 kW (battery.max_charge_power_w). Was accepted; now refused. −5 N·m
    returns 3935 − 900.3 = 3035 W and passes."""
    ice, path = _car(tmp_path, ICE_TOML)
    assert charge_limit_w(ice) == 5000.0
    loss = 58.5 / 300 * 25**2 + 0.852 * OMEGA100 \
        + 0.005 * 100e3 * (OMEGA100 / (12000 * math.pi / 30))**3 + 102.0
    assert loss == pytest.approx(1017.3, abs=0.1)
    assert float(regen_power_w(ice, -25.0, OMEGA100)) == pytest.approx(
        25 * OMEGA100 - loss, rel=1e-12)
    assert 25 * OMEGA100 - loss == pytest.approx(18659, abs=1)
    with pytest.raises(InputError, match=r"regenerates 18.66 kW at 100 km/h.*charge limit of "
                                         r"5 kW"):
        accelerate(ice, -25.0, target_mps=V10, initial_mps=V100)
    with pytest.raises(InputError, match="charge limit"):
        simulate_effort(ice, motor_torque_nm=-25.0, initial_mps=V100, target_mps=V10)
    cli("accel", "--vehicle", path, "--initial-kmh", "100", "--target-kmh", "10",
        "--motor-torque-nm", "-25").assert_input_error("charge limit", "18.66 kW")
    assert float(regen_power_w(ice, -5.0, OMEGA100)) == pytest.approx(3035, abs=1)
    ok = accelerate(ice, -5.0, target_mps=V10, initial_mps=V100)
    assert ok.motion.tractive_force_n == pytest.approx(-5 * 8.5 / (0.95 * 0.3), rel=1e-12)
    assert ok.numeric().ended_by == "target speed"


def test_cold_pack_takes_no_charge():
    """With the temperature model on, a pack at −25 °C (charge_zero_c −20 °C) takes none: any
    regeneration is refused; at 23 °C it takes min(1e9 W, 2/h·50 kWh) = 100 kW."""
    warm = Vehicle().with_updates({"battery_thermal.enabled": True})
    assert charge_limit_w(warm) == pytest.approx(100e3)
    cold = warm.with_updates({"battery_thermal.initial_temperature_c": -25.0})
    assert charge_limit_w(cold) == 0.0
    with pytest.raises(InputError, match="charge limit of 0 kW"):
        accelerate(cold, -10.0, target_mps=V10, initial_mps=V100)


def test_lecture_runs_are_unchanged():
    """The lecture's car (μ = 0.9, no charge limit, 50 kWh): 0→100 km/h at 127.06 N·m in
    13.4771 s, and −127 N·m from 100 to 10 km/h (grip 10 051 N > 3788 N) both still run."""
    car = Vehicle()
    assert accelerate(car).time_to_target_s == pytest.approx(13.4771, abs=1e-4)
    assert accelerate(car, -127.0, target_mps=V10, initial_mps=V100).time_to_target_s \
        == pytest.approx(9.5547, abs=1e-4)


def test_full_throttle_is_held_at_the_top_speed_without_chattering():
    """At the motor's top speed (the lecture car: ω_max·r/G = 1256.6·0.3/8.5 = 44.35 m/s,
    159.7 km/h) the envelope ends; full throttle is held there by a limiter (the force only
    balances the resistance), as at a speed limiter (the Bolt's 146.5 km/h). Before, the
    integration chattered at the envelope's end and an hour's run never returned."""
    from tractive.studies.motion import simulate_effort

    car = load_vehicle(None)
    run = simulate_effort(car, motor_torque_nm="full")          # t_max_s: an hour
    assert run.ended_by == "time limit" and run.duration_s == 3600.0
    assert run.speed_mps.max() == pytest.approx(car.speed_limit_mps, rel=1e-12)
    assert car.speed_limit_mps * 3.6 == pytest.approx(159.67, abs=0.01)
    assert run.n_evaluations < 20000
    bolt = load_vehicle("chevrolet_bolt_2020")
    held = simulate_effort(bolt, motor_torque_nm="full", t_max_s=60.0)
    assert held.speed_mps.max() * 3.6 == pytest.approx(146.5, rel=1e-12)
    assert simulate_effort(car, motor_torque_nm="full", target_mps=100 / 3.6).duration_s == \
        pytest.approx(8.256, abs=1e-3)
