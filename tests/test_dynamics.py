"""The dynamic equation: closed forms against solve_ivp in every regime, the lecture's identities,
energies, impossible runs, and the numerical solution for any effort."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

import tractive
from tractive import InputError
from tractive.physics.drivetrain import max_motor_torque, motor_torque_from_tractive_force
from tractive.physics.limits import drive_force_limits
from tractive.physics.resistance import resistive_forces
from tractive.studies.dynamics import (
    ConstantEffort,
    accel_study,
    accelerate,
    average_power,
    coastdown,
    distance,
    distance_to_speed,
    distance_to_stop,
    k1_per_m,
    k2_mps2,
    lecture_average_power,
    lecture_peak_power,
    max_constant_torque,
    peak_power,
    resolve_parameter,
    road_load_quadratic,
    speed,
    terminal_speed,
    time_to_speed,
    time_to_stop,
    time_to_terminal_fraction,
)
from tractive.studies.motion import FULL_THROTTLE, TorqueTable, simulate_effort
from tractive.units import KMH_TO_MPS
from tractive.vehicle.files import load_vehicle
from tractive.vehicle.params import Vehicle

REL = 1e-6  # closed form against numerics (the solver runs at rtol 1e-11)
LECTURE = Vehicle()


def _ode(k1, k2, v0, vs, t_end, events=None):
    """Independent integration of dv/dt = K2 − K1 (v + vs)², ds/dt = v."""
    return solve_ivp(lambda t, y: [k2 - k1 * (y[0] + vs) ** 2, y[0]], (0.0, t_end), [v0, 0.0],
                     method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True, events=events)


# --- layer 1 against an independent ODE solution, every regime --------------------------------

k1s = st.floats(1e-5, 1e-2)
shifts = st.one_of(st.just(0.0), st.floats(-3.0, 10.0))


@settings(max_examples=40, deadline=None)
@given(k1=k1s, k2=st.floats(0.05, 5.0), v0_frac=st.floats(0.0, 0.95), tgt=st.floats(0.05, 0.95),
       vs=shifts)
def test_tanh_regime_matches_ode(k1, k2, v0_frac, tgt, vs):
    u_t = math.sqrt(k2 / k1)
    assume(u_t - vs > 0.5)
    v_t = u_t - vs
    v0 = v0_frac * v_t
    assume(k2 - k1 * (v0 + vs) ** 2 > 0)  # accelerating from v0 (tanh form with offset)
    vf = v0 + tgt * (v_t - v0)
    t_f = float(time_to_speed(vf, k1, k2, v0, vs))
    sol = _ode(k1, k2, v0, vs, t_f)
    assert sol.y[0, -1] == pytest.approx(vf, rel=REL)
    assert sol.y[1, -1] == pytest.approx(float(distance_to_speed(vf, k1, k2, v0, vs)), rel=REL,
                                         abs=1e-9)
    t = np.linspace(0, t_f, 7)
    num = sol.sol(t)
    assert speed(t, k1, k2, v0, vs) == pytest.approx(num[0], rel=REL, abs=1e-9)
    assert distance(t, k1, k2, v0, vs) == pytest.approx(num[1], rel=REL, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(k1=k1s, k2=st.floats(0.05, 5.0), over=st.floats(1.05, 3.0), tgt=st.floats(0.05, 0.95),
       vs=shifts)
def test_coth_regime_slows_toward_terminal_speed(k1, k2, over, tgt, vs):
    u_t = math.sqrt(k2 / k1)
    assume(u_t - vs > 0.5)
    v_t = u_t - vs
    v0 = (u_t * over) - vs  # air speed above U: decelerating
    vf = v_t + tgt * (v0 - v_t)
    t_f = float(time_to_speed(vf, k1, k2, v0, vs))
    assert 0 < t_f < math.inf
    sol = _ode(k1, k2, v0, vs, t_f)
    assert sol.y[0, -1] == pytest.approx(vf, rel=REL)
    assert float(distance_to_speed(vf, k1, k2, v0, vs)) == pytest.approx(sol.y[1, -1], rel=REL)
    t = np.linspace(0, 3 * t_f, 9)
    num = _ode(k1, k2, v0, vs, 3 * t_f).sol(t)
    v = speed(t, k1, k2, v0, vs)
    assert v == pytest.approx(num[0], rel=REL)
    assert distance(t, k1, k2, v0, vs) == pytest.approx(num[1], rel=REL, abs=1e-9)
    assert np.all(np.diff(v) < 0) and np.all(v > v_t)  # from above, toward v_T
    # a speed at or below v_T is never reached from above
    assert time_to_speed(v_t * 0.999, k1, k2, v0, vs) == math.inf


@settings(max_examples=40, deadline=None)
@given(k1=k1s, k2=st.floats(-5.0, -1e-3), v0=st.floats(0.5, 60.0), vs=shifts)
def test_k2_negative_stops_in_finite_time_and_distance(k1, k2, v0, vs):
    assume(v0 + vs >= 0)
    t_stop = float(time_to_stop(k1, k2, v0, vs))
    s_stop = float(distance_to_stop(k1, k2, v0, vs))
    assert 0 < t_stop < math.inf and 0 < s_stop < math.inf

    def stopped(t, y):
        return y[0]

    stopped.terminal, stopped.direction = True, -1
    sol = _ode(k1, k2, v0, vs, 10 * t_stop + 10, events=stopped)
    assert sol.t_events[0][0] == pytest.approx(t_stop, rel=REL)
    assert sol.y_events[0][0][1] == pytest.approx(s_stop, rel=REL)
    t = np.linspace(0, t_stop, 6)
    num = sol.sol(t)
    assert speed(t, k1, k2, v0, vs) == pytest.approx(num[0], rel=REL, abs=1e-7 * v0)
    assert distance(t, k1, k2, v0, vs) == pytest.approx(num[1], rel=REL, abs=1e-9)
    # held at standstill afterwards
    assert speed(2 * t_stop, k1, k2, v0, vs) == 0.0
    assert distance(2 * t_stop, k1, k2, v0, vs) == pytest.approx(s_stop)


def test_k2_negative_tan_form_without_shift():
    k1, k2, v0 = 2.3e-4, -0.1, 30.0
    w = math.sqrt(-k2 / k1)
    t = np.linspace(0, 50, 11)
    assert speed(t, k1, k2, v0) == pytest.approx(
        w * np.tan(np.arctan(v0 / w) - math.sqrt(-k1 * k2) * t), rel=1e-12)
    assert time_to_stop(k1, k2, v0) == pytest.approx(math.atan(v0 / w) / math.sqrt(-k1 * k2))
    assert distance_to_stop(k1, k2, v0) == pytest.approx(math.log(1 + v0**2 / w**2) / (2 * k1))


@settings(max_examples=30, deadline=None)
@given(k1=k1s, v0=st.floats(1.0, 60.0), frac=st.floats(0.05, 0.95))
def test_k2_zero_decays_as_hyperbola(k1, v0, frac):
    vf = frac * v0
    t_f = float(time_to_speed(vf, k1, 0.0, v0))
    assert t_f == pytest.approx((1 / vf - 1 / v0) / k1, rel=1e-12)
    sol = _ode(k1, 0.0, v0, 0.0, t_f)
    assert sol.y[0, -1] == pytest.approx(vf, rel=REL)
    assert float(distance(t_f, k1, 0.0, v0)) == pytest.approx(sol.y[1, -1], rel=REL)
    assert float(distance_to_speed(vf, k1, 0.0, v0)) == pytest.approx(sol.y[1, -1], rel=REL)
    assert speed(t_f, k1, 0.0, v0) == pytest.approx(v0 / (1 + k1 * v0 * t_f), rel=1e-12)
    assert time_to_stop(k1, 0.0, v0) == math.inf  # approaches standstill, never reaches it
    # continuous across K2 = 0 (a K2 whose effect over t_f is negligible)
    eps = 1e-10 * k1 * vf * vf
    assert speed(t_f, k1, eps, v0) == pytest.approx(vf, rel=1e-6)
    assert speed(t_f, k1, -eps, v0) == pytest.approx(vf, rel=1e-6)


@settings(max_examples=30, deadline=None)
@given(k2=st.floats(-3.0, 3.0), v0=st.floats(0.0, 40.0), t=st.floats(0.0, 30.0))
def test_k1_zero_is_uniform_acceleration(k2, v0, t):
    assume(abs(k2) > 1e-3)
    t_stop = v0 / -k2 if k2 < 0 else math.inf
    te = min(t, t_stop)
    assert float(speed(t, 0.0, k2, v0)) == pytest.approx(max(v0 + k2 * te, 0.0), abs=1e-9)
    assert float(distance(t, 0.0, k2, v0)) == pytest.approx(v0 * te + 0.5 * k2 * te * te,
                                                            rel=1e-12, abs=1e-9)
    # and the drag forms tend to it as K1 → 0 without cancellation
    if k2 > 0:
        assert float(speed(t, 1e-14, k2, v0)) == pytest.approx(v0 + k2 * t, rel=1e-6)
        assert float(distance(t, 1e-14, k2, v0)) == pytest.approx(v0 * t + 0.5 * k2 * t * t,
                                                                  rel=1e-6, abs=1e-12)


def test_vectorized_over_regimes_at_once():
    k1 = np.array([2e-4, 2e-4, 2e-4, 0.0, 2e-4])
    k2 = np.array([2.0, 0.05, -0.2, 1.0, 0.0])
    v0 = np.array([0.0, 40.0, 20.0, 5.0, 10.0])
    t = np.array([[1.0], [10.0]])
    v = speed(t, k1, k2, v0)
    assert v.shape == (2, 5)
    for j in range(5):
        for i in range(2):
            assert v[i, j] == pytest.approx(float(speed(t[i, 0], k1[j], k2[j], v0[j])))


def test_unreachable_targets_are_infinite():
    k1, k2 = 2e-4, 1.0
    v_t = math.sqrt(k2 / k1)
    assert time_to_speed(v_t, k1, k2) == math.inf
    assert time_to_speed(1.5 * v_t, k1, k2) == math.inf
    assert distance_to_speed(1.5 * v_t, k1, k2) == math.inf
    assert time_to_speed(5.0, k1, -0.1, 2.0) == math.inf  # decelerating, target above
    assert time_to_speed(3.0, k1, k2, 3.0) == 0.0


# --- the lecture's identities -------------------------------------------------------------------


@given(k1=k1s, k2=st.floats(0.01, 10.0))
def test_lecture_identities(k1, k2):
    v_t = float(terminal_speed(k1, k2))
    assert v_t == pytest.approx(math.sqrt(k2 / k1))
    assert math.sqrt(k1 * k2) == pytest.approx(k1 * v_t, rel=1e-14)  # the handwritten note
    t98 = float(time_to_speed(0.98 * v_t, k1, k2))
    assert t98 == pytest.approx(math.atanh(0.98) / (k1 * v_t), rel=1e-10)
    assert t98 == pytest.approx(2.3 / (k1 * v_t), rel=2e-3)  # the slide's rounded 2.3
    assert float(time_to_terminal_fraction(k1, k2, 0.98)) == pytest.approx(t98, rel=1e-12)
    t = np.linspace(0, 3 * t98, 7)
    assert speed(t, k1, k2) == pytest.approx(v_t * np.tanh(k1 * v_t * t), rel=1e-12, abs=1e-12)
    assert distance(t, k1, k2) == pytest.approx(np.log(np.cosh(k1 * v_t * t)) / k1, rel=1e-9,
                                                abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(torque=st.floats(20.0, 127.0), target_kmh=st.floats(20.0, 100.0))
def test_lecture_power_formulas_on_the_lecture_car(torque, target_kmh):
    r = accelerate(LECTURE, torque, target_kmh * KMH_TO_MPS)
    mo, s = r.motion, r.summary
    k1, k2, t_f = mo.k1_per_m, mo.k2_mps2, r.time_to_target_s
    assume(0 < t_f < math.inf)
    # P_TE(pk) = P_T tanh(√(K1K2) t_f)
    assert s["peak_power_w"] == pytest.approx(
        float(lecture_peak_power(s["terminal_power_w"], t_f, k1, k2)), rel=1e-10)
    # the average-power formula is the integral of P_TE over [0, t_f]
    integral, _ = quad(lambda t: mo.tractive_force_n * float(speed(t, k1, k2)), 0.0, t_f,
                       epsabs=0, epsrel=1e-12)
    assert s["average_power_w"] * t_f == pytest.approx(integral, rel=1e-9)
    assert float(lecture_average_power(s["terminal_power_w"], t_f, k1, k2)) == pytest.approx(
        integral / t_f, rel=1e-9)
    assert float(average_power(mo.tractive_force_n, t_f, k1, k2)) == pytest.approx(
        s["average_power_w"], rel=1e-12)
    # ΔE_TE = t_f P_avg, ΔE_M = ΔE_TE / η_g
    assert s["energy_wheel_j"] == pytest.approx(t_f * s["average_power_w"], rel=1e-12)
    assert s["energy_motor_j"] == pytest.approx(s["energy_wheel_j"] / 0.95, rel=1e-12)
    assert float(peak_power(mo.tractive_force_n, t_f, k1, k2)) == pytest.approx(
        s["peak_power_w"], rel=1e-9)


def test_lecture_k1_k2_definitions():
    car = load_vehicle("lecture")
    r = accelerate(car, 100.0)
    m_eq = 1500 + 8.5**2 * 0.05 / (0.95 * 0.30**2)  # m + G² J_M /(η_g r²)
    f_te = 8.5 / 0.30 * 0.95 * 100.0  # (G/r) η_g T_M
    assert r.summary["equivalent_mass_kg"] == pytest.approx(m_eq, rel=1e-14)
    assert r.summary["tractive_force_n"] == pytest.approx(f_te, rel=1e-14)
    assert r.summary["k1_per_m"] == pytest.approx(0.5 * 1.25 * 0.26 * 2.2 / m_eq, rel=1e-14)
    assert r.summary["k2_mps2"] == pytest.approx((f_te - 0.01 * 1500 * 9.81) / m_eq, rel=1e-14)
    assert float(k1_per_m(1.25, 0.26, 2.2, m_eq)) == pytest.approx(r.summary["k1_per_m"])
    assert float(k2_mps2(f_te, 1500, 0.01, 0.0, m_eq)) == pytest.approx(r.summary["k2_mps2"])
    assert r.summary["speed_shift_mps"] == 0.0 and r.summary["regime"] == "tanh"


# --- energy ------------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(mass=st.floats(800, 3000), j_m=st.floats(0.0, 0.2), j_w=st.floats(0.0, 3.0),
       torque=st.floats(20.0, 120.0), v0=st.floats(0.0, 20.0), dv=st.floats(1.0, 20.0))
def test_without_resistance_wheel_energy_is_kinetic_energy_with_rotating_parts(
        mass, j_m, j_w, torque, v0, dv):
    car = LECTURE.with_updates({
        "mass_kg": mass, "motor.inertia_kgm2": j_m, "tires.wheel_inertia_kgm2": j_w,
        "body.drag_coefficient": 0.0, "tires.rolling_resistance_coefficient": 0.0,
        "motor.peak_torque_nm": 1e4, "motor.peak_power_w": 1e8,
    })
    r = accelerate(car, torque, v0 + dv, v0)
    m_eq = mass + (j_w + 8.5**2 * j_m / 0.95) / 0.3**2
    kinetic = 0.5 * m_eq * ((v0 + dv) ** 2 - v0**2)
    assert r.summary["energy_wheel_j"] == pytest.approx(kinetic, rel=1e-12)
    assert r.motion.regime == "no_drag"
    num = r.numeric()
    assert num.summary["energy_wheel_j"] == pytest.approx(kinetic, rel=REL)
    assert num.summary["energy_resistance_j"] == pytest.approx(0.0, abs=1e-6 * kinetic)


def test_numeric_energy_balance_with_resistance():
    num = simulate_effort(LECTURE, motor_torque_nm=FULL_THROTTLE, target_mps=27.0)
    s = num.summary
    assert s["energy_wheel_j"] == pytest.approx(
        s["kinetic_energy_gained_j"] + s["energy_resistance_j"], rel=1e-8)
    assert s["energy_motor_j"] == pytest.approx(s["energy_wheel_j"] / 0.95, rel=1e-8)


# --- vehicles: closed forms against simulate_effort (which uses resistive_forces) -------------

cars = st.builds(
    dict,
    mass_kg=st.floats(600.0, 4000.0),
    cd=st.floats(0.0, 0.6),
    area=st.floats(1.5, 3.5),
    mu=st.floats(0.0, 0.03),
    radius=st.floats(0.25, 0.4),
    gear=st.floats(4.0, 12.0),
    eta=st.floats(0.7, 1.0),
    j_m=st.floats(0.0, 0.2),
    wind=st.floats(0.0, 8.0),
    road_load=st.one_of(st.none(), st.tuples(st.floats(50, 300), st.floats(-2.0, 10.0),
                                             st.floats(0.2, 0.8))),
)


def _vehicle(p: dict) -> Vehicle:
    data = {
        "mass_kg": p["mass_kg"],
        "body": {"drag_coefficient": p["cd"], "frontal_area_m2": p["area"]},
        "tires": {"rolling_resistance_coefficient": p["mu"], "wheel_radius_m": p["radius"]},
        "drivetrain": {"gear_ratio": p["gear"], "gear_efficiency": p["eta"]},
        "motor": {"inertia_kgm2": p["j_m"]},
        "environment": {"wind_speed_mps": p["wind"]},
    }
    if p["road_load"] is not None:
        a, b, c = p["road_load"]
        data["road_load"] = {"a_n": a, "b_n_per_mps": b, "c_n_per_mps2": c}
    from tractive.vehicle.params import vehicle_from_dict

    return vehicle_from_dict(data)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=cars, v=st.floats(0.0, 60.0), grade=st.floats(-0.1, 0.1))
def test_road_load_quadratic_is_resistive_forces(p, v, grade):
    car = _vehicle(p)
    alpha, beta, gamma = road_load_quadratic(car, grade)
    total = float(resistive_forces(car, v, grade).total_n)
    assert alpha + beta * v + gamma * v * v == pytest.approx(total, rel=1e-12, abs=1e-9)


def _numeric(car, mo, grade, **kw):
    torque = float(motor_torque_from_tractive_force(
        mo.tractive_force_n, car.drivetrain.gear_ratio, car.drivetrain.gear_efficiency,
        car.tires.wheel_radius_m))
    return simulate_effort(car, motor_torque_nm=torque, initial_mps=mo.initial_mps,
                           grade_rad=grade, envelope="ignore", n_points=9, **kw)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=cars, grade=st.floats(-0.08, 0.12), extra=st.floats(50.0, 4000.0),
       v0_frac=st.floats(0.0, 0.9), tgt=st.floats(0.1, 0.9))
def test_vehicle_speeding_up_matches_numeric(p, grade, extra, v0_frac, tgt):
    car = _vehicle(p)
    alpha = road_load_quadratic(car, grade)[0]
    f_te = max(alpha, 0.0) + extra  # more than the constant resistance: K2 > 0
    mo0 = ConstantEffort.from_vehicle(car, tractive_force_n=f_te, grade_rad=grade)
    v_t = mo0.terminal_speed_mps
    assume(v_t > 1.0)
    v_t_eff = min(v_t, 80.0)
    v0 = v0_frac * v_t_eff
    vf = v0 + tgt * (v_t_eff - v0)
    assume(vf - v0 > 0.05)
    mo = ConstantEffort.from_vehicle(car, tractive_force_n=f_te, grade_rad=grade, initial_mps=v0)
    t_f = float(mo.time_to_speed(vf))
    # a heavy car on a small surplus force can take longer than the default horizon
    num = _numeric(car, mo, grade, target_mps=vf, t_max_s=2.0 * t_f + 10.0)
    assert num.ended_by == "target speed"
    assert num.duration_s == pytest.approx(t_f, rel=REL)
    assert num.distance_m[-1] == pytest.approx(float(mo.distance_to_speed(vf)), rel=REL)
    assert num.speed_mps == pytest.approx(mo.speed(num.time_s), rel=REL, abs=1e-9)
    assert num.distance_m == pytest.approx(mo.distance(num.time_s), rel=REL, abs=1e-6)
    assert num.energy_wheel_j[-1] == pytest.approx(float(mo.wheel_energy(t_f)), rel=REL)
    assert num.energy_motor_j[-1] == pytest.approx(float(mo.motor_energy(t_f)), rel=REL)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=cars, grade=st.floats(-0.08, 0.12), extra=st.floats(50.0, 2000.0),
       over=st.floats(1.1, 2.5), tgt=st.floats(0.1, 0.9))
def test_vehicle_above_terminal_speed_matches_numeric(p, grade, extra, over, tgt):
    car = _vehicle(p)
    assume(p["cd"] > 0 or p["road_load"] is not None)
    f_te = max(road_load_quadratic(car, grade)[0], 0.0) + extra
    v_t = ConstantEffort.from_vehicle(car, tractive_force_n=f_te, grade_rad=grade)\
        .terminal_speed_mps
    assume(1.0 < v_t < 60.0)
    v0 = over * v_t
    vf = v_t + tgt * (v0 - v_t)
    mo = ConstantEffort.from_vehicle(car, tractive_force_n=f_te, grade_rad=grade, initial_mps=v0)
    assert mo.regime == "coth"
    num = _numeric(car, mo, grade, target_mps=vf)
    assert num.ended_by == "target speed"
    assert num.duration_s == pytest.approx(float(mo.time_to_speed(vf)), rel=REL)
    assert num.distance_m[-1] == pytest.approx(float(mo.distance_to_speed(vf)), rel=REL)
    assert num.speed_mps == pytest.approx(mo.speed(num.time_s), rel=REL)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=cars, grade=st.floats(-0.02, 0.12), short=st.floats(0.05, 1.0), v0=st.floats(1.0, 45.0))
def test_vehicle_stopping_matches_numeric(p, grade, short, v0):
    car = _vehicle(p)
    alpha = road_load_quadratic(car, grade)[0]
    assume(alpha > 20.0)
    f_te = alpha * (1 - short)  # less than the constant resistance: K2 < 0 (0: a coastdown)
    mo = ConstantEffort.from_vehicle(car, tractive_force_n=f_te, grade_rad=grade, initial_mps=v0)
    t_stop = mo.time_to_stop_s
    assume(t_stop < 3000.0)
    num = _numeric(car, mo, grade)
    assert num.ended_by == "standstill"
    assert num.duration_s == pytest.approx(t_stop, rel=REL)
    assert num.distance_m[-1] == pytest.approx(mo.distance_to_stop_m, rel=REL)
    assert num.speed_mps == pytest.approx(mo.speed(num.time_s), rel=REL, abs=1e-6 * v0)


@settings(max_examples=15, deadline=None)
@given(mass=st.floats(900, 2500), v0_kmh=st.floats(20, 150), grade=st.floats(-0.005, 0.08))
def test_coastdown_is_zero_torque(mass, v0_kmh, grade):
    car = LECTURE.with_updates({"mass_kg": mass})
    r = coastdown(car, v0_kmh * KMH_TO_MPS, grade_rad=grade)
    assert r.motion.tractive_force_n == 0.0 and r.motion.regime == "k2_negative"
    assert r.summary["energy_wheel_j"] == 0.0
    num = r.numeric()
    assert num.ended_by == "target speed"
    assert num.duration_s == pytest.approx(r.time_to_target_s, rel=REL)
    assert num.distance_m[-1] == pytest.approx(r.distance_to_target_m, rel=REL)


def test_downhill_coastdown_never_stops():
    # on −0.1 rad gravity beats rolling resistance: the car coasts up to √(F/c)
    f = 1500 * 9.81 * (math.sin(0.1) - 0.01 * math.cos(0.1))
    v_t_kmh = math.sqrt(f / (0.5 * 1.25 * 0.26 * 2.2)) * 3.6
    with pytest.raises(InputError, match=rf"does not slow down .*v_T = {v_t_kmh:.4g} km/h"):
        coastdown(LECTURE, 20.0, grade_rad=-0.1)
    r = coastdown(LECTURE, 80.0, 70.0, grade_rad=-0.1)  # from above v_T: slows toward it
    assert r.motion.regime == "coth" and r.time_to_target_s > 0


# --- impossible runs, said plainly --------------------------------------------------------------


def test_target_at_or_above_terminal_speed():
    mo = ConstantEffort.from_vehicle(LECTURE, 10.0)
    v_t_kmh = mo.terminal_speed_mps * 3.6
    with pytest.raises(InputError, match=rf"terminal speed v_T = {v_t_kmh:.4g} km/h"):
        accelerate(LECTURE, 10.0, 100 * KMH_TO_MPS)
    with pytest.raises(InputError, match="terminal speed"):
        accelerate(LECTURE, 10.0, mo.terminal_speed_mps)


def test_too_little_torque_says_the_torque_needed():
    grade = math.radians(5)
    need = (0.01 * 1500 * 9.81 * math.cos(grade) + 1500 * 9.81 * math.sin(grade)) * 0.3 / (
        8.5 * 0.95)
    with pytest.raises(InputError, match=rf"move the car off.*needs more than {need:.4g} N·m"):
        accelerate(LECTURE, 0.99 * need, 50 * KMH_TO_MPS, grade_rad=grade)
    assert accelerate(LECTURE, 1.01 * need, 10 * KMH_TO_MPS, grade_rad=grade).time_to_target_s > 0


def test_torque_above_envelope_says_where():
    # 300 N·m is the peak torque; P_peak/T = 333 rad/s at the shaft = 42.35 km/h at the road
    v_corner_kmh = 100e3 / 300 / 8.5 * 0.3 * 3.6
    with pytest.raises(InputError, match=rf"envelope from {v_corner_kmh:.4g} km/h on"):
        accelerate(LECTURE, 300.0, 100 * KMH_TO_MPS)
    with pytest.raises(InputError, match="peak torque 300"):
        accelerate(LECTURE, 301.0, 10 * KMH_TO_MPS)
    with pytest.raises(InputError, match="above the motor's top speed"):
        accelerate(LECTURE, 10.0, 200 * KMH_TO_MPS)
    assert accelerate(LECTURE, 250.0, 40 * KMH_TO_MPS).summary["peak_power_w"] > 0


def test_constant_torque_beyond_the_grip_or_the_battery_is_refused():
    """300 N·m through the 8.5 gear, 0.95 and 0.3 m is 8075 N at the front wheels; their grip
    at a standstill is μ·N_f less what the weight transfer takes, about 6900 N: the run cannot
    be made. With a 10 kW battery the lecture's default torque is the battery's at the target
    (≈ 10 kW less the auxiliaries at 100 km/h), and the car tends to below 100 km/h with it."""
    with pytest.raises(InputError, match="beyond the driven tyres' grip from 0 km/h on"):
        accelerate(LECTURE, 300.0, 40 * KMH_TO_MPS)
    weak = LECTURE.with_updates({"battery.max_discharge_power_w": 10e3})
    with pytest.raises(InputError, match="beyond what the battery's power drives"):
        accelerate(weak, 100.0, 100 * KMH_TO_MPS)
    with pytest.raises(InputError, match="at a constant torque it never gets there"):
        accelerate(weak)
    empty = LECTURE.with_updates({"battery.initial_soc": LECTURE.battery.soc_min})
    with pytest.raises(InputError, match="no traction power"):
        accelerate(empty)
    ice = LECTURE.with_updates({"tires.friction_coefficient": 0.05})
    held = accelerate(ice)                       # the most torque the grip holds all the way
    grip = drive_force_limits(ice, np.linspace(0.0, 100 * KMH_TO_MPS, 201)).traction_n.min()
    assert held.motor_torque_nm * 8.5 * 0.95 / 0.3 == pytest.approx(grip, rel=1e-9)


def test_default_torque_is_the_envelope_at_the_target():
    r = accelerate(LECTURE)
    w = 100 * KMH_TO_MPS / 0.3 * 8.5
    assert r.motor_torque_nm == pytest.approx(100e3 / w, rel=1e-12)
    assert r.summary["motor_torque_is_default"] is True
    assert max_constant_torque(LECTURE, 10.0) == 300.0


def test_bad_arguments():
    for kwargs in ({"target_mps": -1.0}, {"initial_mps": math.nan}, {"grade_rad": 2.0},
                   {"target_mps": 0.0}, {"motor_torque_nm": math.inf}):
        with pytest.raises(InputError):
            accelerate(LECTURE, **kwargs)


def test_tailwind_faster_than_car_is_outside_closed_form():
    car = LECTURE.with_updates({"environment.wind_speed_mps": -5.0})
    with pytest.raises(InputError, match="tailwind"):
        accelerate(car, 100.0, 20.0)
    assert accelerate(car, 100.0, 20.0, initial_mps=6.0).time_to_target_s > 0


# --- results -----------------------------------------------------------------------------------


def test_accel_result_outputs():
    r = accelerate(LECTURE, 100.0, 80 * KMH_TO_MPS, 20 * KMH_TO_MPS, math.radians(2))
    df = r.to_dataframe(51)
    assert len(df) == 51 and df["time_s"].iloc[-1] == pytest.approx(r.time_to_target_s)
    assert df["speed_kmh"].iloc[0] == pytest.approx(20) and df["speed_kmh"].iloc[-1] == 80
    assert np.all(np.diff(df["speed_mps"]) > 0)
    total = df["force_rolling_n"] + df["force_grade_n"] + df["force_aero_n"]
    m_eq = r.summary["equivalent_mass_kg"]
    assert np.allclose(df["acceleration_mps2"] * m_eq, df["tractive_force_n"] - total, rtol=1e-9)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = r.plot(numeric=r.numeric())
    assert len(fig.axes) == 3
    plt.close(fig)


def test_study_over_torques_and_mass():
    study = accel_study(LECTURE, motor_torques_nm=[40.0, 80.0, 120.0, 250.0])
    times = [r.time_to_target_s for r in study.results if r is not None]
    assert times == sorted(times, reverse=True) and len(times) == 3
    assert study.results[3] is None and "envelope" in study.errors[3]
    df = study.to_dataframe()
    assert list(df["motor_torque_nm"]) == [40.0, 80.0, 120.0, 250.0]
    vary = accel_study(LECTURE, vary=("mass", [1200.0, 1600.0, 2000.0]), motor_torque_nm=100.0)
    assert vary.parameter == "mass_kg"
    t = [r.time_to_target_s for r in vary.results]
    assert t == sorted(t)
    assert resolve_parameter("gear_ratio") == "drivetrain.gear_ratio"
    assert resolve_parameter("cd") == "body.drag_coefficient"
    with pytest.raises(InputError, match="unknown parameter"):
        resolve_parameter("colour")
    with pytest.raises(InputError, match="every case"):
        accel_study(LECTURE, motor_torques_nm=[1.0, 400.0], grade_rad=0.2)


# --- the numerical solution for any effort ------------------------------------------------------


def test_full_throttle_follows_the_envelope_within_the_grip():
    """Full throttle is the most force the car gives: the lecture car's front tyres cannot pass
    its 300 N·m at a standstill (8075 N at the wheels against about 6900 N of grip), so up to
    the speed where the grip stops binding it is the tyres', then the envelope's."""
    num = simulate_effort(LECTURE, motor_torque_nm=FULL_THROTTLE, target_mps=100 * KMH_TO_MPS)
    w = num.speed_mps / 0.3 * 8.5
    limit = max_motor_torque(w, 300.0, 100e3, 12000 * math.pi / 30)
    assert np.all(num.motor_torque_nm <= limit * (1 + 1e-12))
    perf = tractive.performance(LECTURE).summary
    grip_up_to = perf["traction_limited_up_to_kmh"] * KMH_TO_MPS
    assert 0.0 < grip_up_to < 100 * KMH_TO_MPS
    free = num.speed_mps > grip_up_to * 1.01
    assert num.motor_torque_nm[free] == pytest.approx(limit[free], rel=1e-12)
    assert num.motor_torque_nm[0] < 0.9 * 300.0
    # the full-throttle run of `tractive performance`, and faster than any constant torque
    assert num.duration_s == pytest.approx(perf["time_0_100_kmh_s"], rel=1e-6)
    assert num.duration_s < accelerate(LECTURE).time_to_target_s


def test_an_effort_beyond_the_grip_or_the_battery_says_so():
    with pytest.raises(InputError, match="at t = 0 s, 0 km/h: beyond the driven tyres' grip"):
        simulate_effort(LECTURE, motor_torque_nm=290.0, target_mps=30 * KMH_TO_MPS)
    weak = LECTURE.with_updates({"battery.max_discharge_power_w": 10e3})
    with pytest.raises(InputError, match="beyond what the battery's power drives"):
        simulate_effort(weak, motor_torque_nm=100.0, target_mps=60 * KMH_TO_MPS)


def test_torque_table_and_callable_agree_with_constants():
    table = TorqueTable((0.0, 100.0), (90.0, 90.0))
    a = simulate_effort(LECTURE, motor_torque_nm=table, target_mps=25.0)
    b = simulate_effort(LECTURE, motor_torque_nm=lambda t, v: 90.0, target_mps=25.0)
    c = accelerate(LECTURE, 90.0, 25.0)
    assert a.duration_s == pytest.approx(c.time_to_target_s, rel=REL)
    assert b.duration_s == pytest.approx(c.time_to_target_s, rel=REL)
    f = c.motion.tractive_force_n
    d = simulate_effort(LECTURE, tractive_force_n=lambda t, v: f, target_mps=25.0)
    assert d.duration_s == pytest.approx(c.time_to_target_s, rel=REL)


def test_torque_ramp_waits_at_standstill_then_moves():
    ramp = TorqueTable((0.0, 10.0), (0.0, 100.0))  # moves off once T > 5.467 N·m, at t ≈ 0.55 s
    num = simulate_effort(LECTURE, motor_torque_nm=ramp, distance_m=50.0)
    assert num.ended_by == "distance" and num.distance_m[-1] == pytest.approx(50.0)
    assert num.motor_torque_nm[5] == pytest.approx(ramp(num.time_s[5]))
    early = num.time_s < 0.5
    assert np.all(num.speed_mps[early] == 0.0)
    assert np.all(num.speed_mps >= 0.0)


def test_numeric_envelope_check_and_clip():
    with pytest.raises(InputError, match=r"km/h: above the motor's envelope") as info:
        simulate_effort(LECTURE, motor_torque_nm=250.0, target_mps=30.0)
    # first outside the envelope just past the corner P_peak/T = 400 rad/s = 50.82 km/h
    where_kmh = float(info.value.message.split(" km/h")[0].rsplit(" ", 1)[1])
    assert where_kmh == pytest.approx(100e3 / 250 / 8.5 * 0.3 * 3.6, rel=5e-3)
    clipped = simulate_effort(LECTURE, motor_torque_nm=250.0, target_mps=30.0, envelope="clip")
    w = clipped.speed_mps / 0.3 * 8.5
    assert np.all(clipped.motor_torque_nm <= max_motor_torque(w, 300, 100e3, 1257) + 1e-9)
    with pytest.raises(InputError, match="finite"):
        simulate_effort(LECTURE, motor_torque_nm=lambda t, v: math.nan, target_mps=3.0)
    with pytest.raises(InputError, match="strictly increasing"):
        TorqueTable((0.0, 0.0), (1.0, 2.0))
    with pytest.raises(InputError, match="exactly one"):
        simulate_effort(LECTURE)


def test_numeric_result_outputs():
    num = simulate_effort(LECTURE, motor_torque_nm=80.0, initial_mps=10.0, t_max_s=5.0,
                          n_points=11)
    assert num.ended_by == "time limit" and num.duration_s == 5.0
    df = num.to_dataframe()
    assert len(df) == 11 and {"speed_kmh", "energy_motor_j", "force_aero_n"} <= set(df.columns)
    assert num.summary["time_to_target_s"] is None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = num.plot()
    assert len(fig.axes) == 3
    plt.close(fig)


def test_plots_take_one_axes_or_three():
    """AccelResult.plot and MotionResult.plot share tractive.axes.three_axes: three axes get the
    three panels, one gets the speed only, any other number is an InputError."""
    from matplotlib.figure import Figure

    r = accelerate(LECTURE, 100.0)
    numeric = r.numeric()
    for result in (r, numeric):
        fig = Figure()
        axes = fig.subplots(3, 1)
        assert result.plot(ax=axes) is fig
        assert [len(a.lines) > 0 for a in axes] == [True, True, True]
        one = Figure().subplots()
        assert result.plot(ax=one) is one.figure and len(one.lines) >= 1
        with pytest.raises(InputError, match="2 axes given; expected one Axes or three"):
            result.plot(ax=Figure().subplots(2, 1))


def test_a_given_resistance_is_used_and_checked():
    """simulate_effort(resistance=...) integrates with the resistance it is given: the default's
    own function gives the same run bit for bit, a doubled one a slower car."""
    from tractive.physics.resistance import ResistiveForces, resistance_params

    car = load_vehicle("lecture")
    params = resistance_params(car)

    def same(v):
        return resistive_forces(params, v, 0.02, car.environment.wind_speed_mps)

    def doubled(v):
        return ResistiveForces(*(2.0 * np.asarray(f) for f in same(v)))

    plain = simulate_effort(car, tractive_force_n=2500.0, grade_rad=0.02, target_mps=20.0)
    given_same = simulate_effort(car, tractive_force_n=2500.0, grade_rad=0.02, target_mps=20.0,
                                 resistance=same)
    assert given_same.duration_s == plain.duration_s
    assert np.array_equal(given_same.speed_mps, plain.speed_mps)
    heavier = simulate_effort(car, tractive_force_n=2500.0, grade_rad=0.02, target_mps=20.0,
                              resistance=doubled)
    assert heavier.duration_s > plain.duration_s
    with pytest.raises(InputError, match="resistance"):
        simulate_effort(car, tractive_force_n=2500.0, resistance=3.0)
