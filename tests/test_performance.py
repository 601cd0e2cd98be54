"""`tractive performance`: full-throttle runs against an independent fine-step integration, top
speed and start grade from their force balances, and the console script."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tractive
from tractive.studies.performance import (
    DRIVER_MASS_KG,
    drive_force_limits,
    full_throttle,
    max_grade_at_speed,
    max_start_grade,
    performance,
    performance_mass,
    performance_vehicle,
    top_speed,
)

G = 9.81


def reference_force(car, v, theta=0.0):
    """F_max written out from scratch: envelope at the wheels, and the driven tires' grip found by
    iterating the weight transfer to its fixed point (no closed form). The tyres pass the force
    less what accelerates the rotor and the driven wheels (half the wheels' inertia, all of it for
    AWD): F − m_drv·a ≤ μ·N_d."""
    dt, mot, tires, body = car.drivetrain, car.motor, car.tires, car.body
    w = dt.gear_ratio / tires.wheel_radius_m * v
    w = min(w, mot.max_speed_radps)
    t_env = min(mot.peak_torque_nm, mot.peak_power_w / w) if w > 0 else mot.peak_torque_nm
    f_env = t_env * dt.gear_ratio * dt.gear_efficiency / tires.wheel_radius_m
    m = car.mass_kg
    aero = 0.5 * 1.25 * body.drag_coefficient * body.frontal_area_m2 * v * v
    res = tires.rolling_resistance_coefficient * m * G * math.cos(theta) + m * G * math.sin(theta) + aero
    share = 1.0 if dt.drive == "AWD" else 0.5
    m_drv = (share * tires.wheel_inertia_kgm2
             + dt.gear_ratio**2 * mot.inertia_kgm2 / dt.gear_efficiency) / tires.wheel_radius_m**2
    f = f_env
    for _ in range(200):
        a = (f - res) / car.equivalent_mass_kg
        transfer = body.cg_height_m / body.wheelbase_m * (m * a + m * G * math.sin(theta) + aero)
        weight = m * G * math.cos(theta)
        if dt.drive == "FWD":
            load = weight * dt.drive_axle_weight_fraction - transfer
        elif dt.drive == "RWD":
            load = weight * dt.drive_axle_weight_fraction + transfer
        else:
            load = weight
        f_new = min(f_env, tires.friction_coefficient * min(max(load, 0.0), weight) + m_drv * a)
        if abs(f_new - f) < 1e-10:
            break
        f = 0.5 * (f + f_new)
    return f, res


def reference_time_to(car, v_target, v0=0.0, h=1e-3):
    """RK4 with a fixed 1 ms step of m_eq dv/dt = F_max − F_res; the crossing interpolated."""
    def accel(v):
        f, res = reference_force(car, v)
        return (f - res) / car.equivalent_mass_kg

    t, v = 0.0, v0
    while v < v_target:
        k1 = accel(v)
        k2 = accel(v + 0.5 * h * k1)
        k3 = accel(v + 0.5 * h * k2)
        k4 = accel(v + h * k3)
        v_new = v + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if v_new >= v_target:
            return t + h * (v_target - v) / (v_new - v)
        t, v = t + h, v_new
    return t


RWD = {"drivetrain.drive": "RWD", "drivetrain.drive_axle_weight_fraction": 0.45}


@pytest.mark.parametrize("updates", [{}, RWD, {"drivetrain.drive": "AWD",
                                               "drivetrain.drive_axle_weight_fraction": 1.0}])
def test_full_throttle_against_fine_step_integration(updates):
    car = tractive.load_vehicle("lecture").with_updates(updates)
    ours = full_throttle(car, target_mps=100 / 3.6, n_points=2).duration_s
    ref = reference_time_to(car, 100 / 3.6)
    assert ours == pytest.approx(ref, rel=5e-3)
    assert ours == pytest.approx(ref, rel=1e-4)   # measured: better than 1e-5


def test_forces_match_the_reference_on_a_grid():
    car = tractive.load_vehicle("lecture").with_updates(RWD)
    for v in (0.0, 5.0, 12.0, 30.0, 44.0):
        ours = float(drive_force_limits(car, v).max_n)
        assert ours == pytest.approx(reference_force(car, v)[0], rel=1e-8)


def test_top_speed_where_force_equals_resistance():
    car = tractive.load_vehicle("lecture").with_updates({"motor.max_speed_rpm": 20000.0})
    v, limit = top_speed(car)
    assert limit == "motor power"
    f, res = reference_force(car, v)
    assert f == pytest.approx(res, rel=1e-9)
    # the lecture car's motor runs out of speed first (12000 rpm: 159.7 km/h)
    v2, limit2 = top_speed(tractive.load_vehicle("lecture"))
    assert limit2 == "motor speed"
    assert v2 == pytest.approx(12000 * 2 * math.pi / 60 / 8.5 * 0.30, rel=1e-12)


def test_start_grade_from_the_force_balance_torque_limited():
    """Plenty of grip: T_peak·G·η/r = m·g·(sin θ + μ_rr cos θ)."""
    car = tractive.load_vehicle("lecture").with_updates(
        {"tires.friction_coefficient": 2.0, "motor.peak_torque_nm": 200.0})
    theta, limit = max_start_grade(car)
    assert limit == "motor torque"
    f0 = 200.0 * 8.5 * 0.95 / 0.30
    assert f0 == pytest.approx(1500 * G * (math.sin(theta) + 0.01 * math.cos(theta)), rel=1e-9)


def test_start_grade_from_the_force_balance_traction_limited():
    """FWD lecture car: μ·N_F(θ) = m·g·(sin θ + μ_rr cos θ), N_F with the grade's own transfer."""
    car = tractive.load_vehicle("lecture")
    theta, limit = max_start_grade(car)
    assert limit == "traction"
    m, h_l = 1500.0, 0.53 / 2.6
    load = m * G * math.cos(theta) * 0.6 - h_l * m * G * math.sin(theta)
    assert 0.9 * load == pytest.approx(m * G * (math.sin(theta) + 0.01 * math.cos(theta)), rel=1e-9)


def test_grade_at_speed_and_impossible_speed():
    car = tractive.load_vehicle("lecture")
    theta, _ = max_grade_at_speed(car, 80 / 3.6)
    f, res = reference_force(car, 80 / 3.6, theta)
    assert f == pytest.approx(res, rel=1e-7)
    assert max_grade_at_speed(car, 200 / 3.6)[0] is None   # beyond its top speed


def test_summary_and_table():
    r = performance("lecture")
    s = r.summary
    assert s["time_0_100_kmh_s"] == pytest.approx(reference_time_to(r.vehicle, 100 / 3.6), rel=1e-4)
    assert s["time_0_60_mph_s"] < s["time_0_100_kmh_s"]
    assert s["quarter_mile_s"] > s["time_0_100_kmh_s"]
    assert s["max_start_grade_percent"] == pytest.approx(100 * math.tan(max_start_grade(r.vehicle)[0]))
    df = r.to_dataframe()
    assert {"speed_kmh", "force_max_n", "resistance_10_percent_n"} <= set(df.columns)
    assert np.all(df["force_max_n"] <= df["force_envelope_n"] + 1e-9)


def test_cli_json_and_plot(cli, tmp_path):
    png = tmp_path / "p.png"
    run = cli("performance", "--vehicle", "tesla_model3_rwd_2022", "--json", "--plot", str(png))
    assert run.returncode == 0, run.stderr
    data = run.json()
    assert {"time_0_100_kmh_s", "top_speed_kmh", "max_start_grade_percent"} <= set(data)
    # Tesla: 140 mph (225 km/h), electronically limited; 0–60 mph in 5.8 s
    assert 5 < data["time_0_100_kmh_s"] < 8 and data["top_speed_limited_by"] == "speed limiter"
    assert png.read_bytes()[:4] == b"\x89PNG"
    table = cli("performance", "--grade-deg", "3", "--wind-kmh", "20")
    assert table.returncode == 0 and "0–100 km/h" in table.stdout


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--grade-deg", "95"], ["--grade-deg", "95"]),
        (["--grade-deg", "60"], ["cannot move off"]),
        (["--wind-kmh", "nan"], ["--wind-kmh"]),
        (["--vehicle", "nowhere.toml"], ["nowhere.toml"]),
        (["--plot", "x.gif"], ["--plot", ".gif"]),
        (["--climb-speed-kmh", "-5"], ["--climb-speed-kmh"]),
    ],
)
def test_cli_bad_input(cli, tmp_path, args, fragments):
    cli("performance", *args, cwd=tmp_path).assert_input_error(*fragments)
    assert list(tmp_path.iterdir()) == []


# ---- the mass of the performance runs (curb + payload when the file gives a curb mass) -------

def test_performance_mass_by_hand():
    bolt = tractive.load_vehicle("chevrolet_bolt_2020")
    # GM's curb weight 3563 lb + a 75 kg driver; the range keeps the EPA test weight (3875 lb)
    assert bolt.curb_mass_kg == pytest.approx(3563 * 0.45359237, abs=0.05)
    assert bolt.mass_kg == pytest.approx(3875 * 0.45359237, abs=0.05)
    assert performance_mass(bolt) == (1616.1 + 75.0, "curb_mass_kg + performance_payload_kg")
    assert DRIVER_MASS_KG == 75.0
    lecture = tractive.Vehicle()
    assert performance_mass(lecture) == (1500.0, "mass_kg")
    assert performance_vehicle(lecture) is lecture
    car = tractive.Vehicle(mass_kg=1800.0, curb_mass_kg=1500.0, performance_payload_kg=0.0)
    assert performance_mass(car) == (1500.0, "curb_mass_kg + performance_payload_kg")
    at = performance_vehicle(car)
    assert at.mass_kg == 1500.0 and performance_vehicle(at) is at   # idempotent
    assert at.motor == car.motor and at.tires == car.tires            # nothing else changes


def test_runs_at_the_performance_mass_and_energy_at_the_test_mass():
    """A file with a curb mass accelerates exactly as the same car whose mass_kg is curb +
    payload, and is quicker than at its heavier test mass; its energy results do not move."""
    base = tractive.Vehicle(mass_kg=1800.0)
    with_curb = base.with_updates({"curb_mass_kg": 1600.0})
    light = base.with_updates({"mass_kg": 1675.0})
    v = 100 / 3.6
    t_curb = full_throttle(with_curb, target_mps=v, n_points=2).duration_s
    assert t_curb == full_throttle(light, target_mps=v, n_points=2).duration_s
    assert t_curb == pytest.approx(reference_time_to(light, v), rel=1e-4)
    t_test = full_throttle(base, target_mps=v, n_points=2).duration_s
    assert t_curb < t_test
    assert max_start_grade(with_curb) == max_start_grade(light)
    e_curb = tractive.simulate(with_curb, "udds").summary["energy_battery_j"]
    assert e_curb == tractive.simulate(base, "udds").summary["energy_battery_j"]


def test_time_rises_with_the_payload():
    times = [full_throttle(tractive.Vehicle(curb_mass_kg=1400.0, performance_payload_kg=p),
                           target_mps=100 / 3.6, n_points=2).duration_s
             for p in (0.0, 75.0, 300.0)]
    assert times[0] < times[1] < times[2]


def test_sizing_a_battery_moves_the_curb_mass_with_the_test_mass():
    from tractive.studies.sizing.targets import design_vehicle

    car = tractive.load_vehicle("chevrolet_bolt_2020")
    bigger = design_vehicle(car, energy_kwh=80.0)
    added = bigger.mass_kg - car.mass_kg
    assert added > 0
    assert bigger.curb_mass_kg == pytest.approx(car.curb_mass_kg + added, rel=1e-12)


def test_cli_says_which_mass(cli):
    run = cli("performance", "--vehicle", "chevrolet_bolt_2020", "--json")
    assert run.returncode == 0, run.stderr
    data = run.json()
    assert data["performance_mass_kg"] == pytest.approx(1691.1)
    assert data["performance_mass_basis"] == "curb_mass_kg + performance_payload_kg"
    assert data["test_mass_kg"] == pytest.approx(1757.7) and data["curb_mass_kg"] == 1616.1
    # GM: 0–60 mph in 6.5 s (with its driver); within 7 % at curb + driver
    assert data["time_0_60_mph_s"] == pytest.approx(6.5, rel=0.07)
    table = cli("performance")
    assert table.returncode == 0
    assert "1500.0 kg (mass_kg; no curb_mass_kg)" in table.stdout


def test_show_lists_the_payload_the_performance_runs_carry():
    """With a curb mass and no payload, the listing shows the driver the runs carry (75 kg)."""
    from tractive.vehicle.files import resolve_vehicle

    bolt = resolve_vehicle("chevrolet_bolt_2020").parameters()
    assert bolt["performance_payload_kg"] == {"value": 75.0, "source": "default"}
    assert bolt["curb_mass_kg"] == {"value": 1616.1, "source": "file"}
    lecture = resolve_vehicle("lecture").parameters()
    assert lecture["performance_payload_kg"] == {"value": None, "source": "default"}


def test_at_the_bottom_of_the_soc_window_there_is_no_performance():
    """At SOC_min the battery gives no traction power (P_SOC = 0), as in the cycle engine, which
    does not move such a car at all: no acceleration time, no top speed, said plainly."""
    lec = tractive.load_vehicle("lecture")
    empty = lec.with_updates({"battery.initial_soc": lec.battery.soc_min})
    assert tractive.simulate(empty, "udds").summary["distance_m"] == 0.0
    with pytest.raises(tractive.InputError, match="no traction power"):
        tractive.performance(empty)
    just_above = lec.with_updates({"battery.initial_soc": lec.battery.soc_min + 0.01})
    assert tractive.performance(just_above).summary["time_0_100_kmh_s"] == pytest.approx(
        tractive.performance(lec).summary["time_0_100_kmh_s"], rel=1e-9)


def test_a_battery_without_the_run_s_kinetic_energy_gives_no_time():
    """0.05 kWh = 180 kJ, and 0–60 mph adds ½·m_eq·v² = ½·1542·26.82² ≈ 555 kJ at the wheels
    alone: no battery of that size makes the run, whatever its power."""
    from tractive.studies.performance import window_energy_j

    lec = tractive.load_vehicle("lecture")
    tiny = lec.with_updates({"battery.usable_energy_kwh": 0.05})
    assert window_energy_j(tiny) == pytest.approx(0.05 * 3.6e6 * (
        (tiny.battery.start_soc - tiny.battery.soc_min)
        / (tiny.battery.soc_max - tiny.battery.soc_min)), rel=0.05)
    s = tractive.performance(tiny).summary
    assert s["time_0_60_mph_s"] is None and s["time_0_100_kmh_s"] is None
    assert s["quarter_mile_s"] is None
    assert window_energy_j(lec) == pytest.approx(lec.battery.usable_energy_j)  # a full start
    assert tractive.performance(lec).summary["time_0_60_mph_s"] is not None


def _with_window(car, energy_j):
    """*car* with its usable energy set so that its window from the start holds *energy_j*,
    its battery's resistance kept (a smaller pack would derive a larger one)."""
    from tractive.studies.performance import window_energy_j

    full = window_energy_j(car)
    return car.with_updates({"battery.usable_energy_kwh":
                             car.battery.usable_energy_kwh * energy_j / full,
                             "battery.internal_resistance_ohm": car.battery.resistance_ohm})


def test_a_battery_without_the_run_s_chemical_energy_gives_no_time():
    """The window must hold what the run takes from the battery, not only its kinetic energy:
    for the lecture car 0–100 km/h adds ½·m_eq·v² = 595.0 kJ, its shaft energy is 669.1 kJ
    (the resistances too) and its chemical energy 786.0 kJ (the motor's losses, the
    auxiliaries, the battery's own loss): a window of 1.15 × 595 kJ gave a time before, and
    no car can make the run on it."""
    from tractive.studies.performance import (
        full_throttle,
        performance_vehicle,
        run_battery_energy_j,
        window_energy_j,
    )

    lec = performance_vehicle(tractive.load_vehicle("lecture"))
    v1 = 100.0 / 3.6
    kinetic = 0.5 * lec.equivalent_mass_kg * v1**2
    assert kinetic == pytest.approx(595004.4, rel=1e-6)
    run = full_throttle(lec, target_mps=v1, n_points=401)
    need = run_battery_energy_j(lec, run, 0.0)
    assert float(run.energy_motor_j[-1]) == pytest.approx(669127.3, rel=1e-6)
    assert need == pytest.approx(786.0e3, rel=1e-3)
    short = _with_window(lec, 1.15 * kinetic)
    assert window_energy_j(short) == pytest.approx(1.15 * kinetic, rel=1e-9)
    s = tractive.performance(short).summary
    assert s["time_0_100_kmh_s"] is None and s["quarter_mile_s"] is None
    # 0–60 mph adds 555 kJ of kinetic energy, under the window too, but takes more than it
    run60 = full_throttle(short, target_mps=60 * 0.44704, n_points=401)
    assert 0.5 * lec.equivalent_mass_kg * (60 * 0.44704) ** 2 < window_energy_j(short)
    assert run_battery_energy_j(short, run60, 0.0) > window_energy_j(short)
    assert s["time_0_60_mph_s"] is None
    half = _with_window(lec, 1.05 * run_battery_energy_j(short, run60, 0.0))
    assert tractive.performance(half).summary["time_0_60_mph_s"] is not None
    enough = _with_window(lec, 1.05 * need)
    assert tractive.performance(enough).summary["time_0_100_kmh_s"] == pytest.approx(
        tractive.performance(lec).summary["time_0_100_kmh_s"], rel=1e-9)


def test_a_lossless_run_takes_its_shaft_energy_from_the_battery():
    """With no motor loss, no auxiliaries and no battery resistance the chemical energy is the
    shaft energy integrated with the motion (the trapezoid on 401 samples to 1e-5)."""
    from tractive.studies.performance import full_throttle, run_battery_energy_j

    lossless = tractive.load_vehicle("lecture").with_updates({
        "motor.losses.copper_loss_w_per_nm": 0.0, "motor.losses.iron_fraction": 0.0,
        "motor.losses.windage_fraction": 0.0, "motor.losses.constant_loss_w_per_nm": 0.0,
        "auxiliary.power_w": 0.0, "battery.internal_resistance_ohm": 0.0})
    run = full_throttle(lossless, target_mps=100.0 / 3.6, n_points=401)
    assert run_battery_energy_j(lossless, run, 0.0) == pytest.approx(
        float(run.energy_motor_j[-1]), rel=1e-5)


def test_the_speed_limiter_bounds_grades_at_speed_and_sizing(cli, tmp_path):
    """The Bolt's limiter holds it at 146.5 km/h: no grade can be held at 150 km/h, and no motor
    sizing takes it past that; at exactly the limiter's speed the car holds it (a cruise at its
    top speed is a cruise, not a trace miss)."""
    from tractive.cycles import DriveCycle

    bolt = tractive.load_vehicle("chevrolet_bolt_2020")
    s = tractive.performance(bolt, climb_speed_mps=150.0 / 3.6).summary
    assert s["max_grade_at_speed_percent"] is None
    assert s["top_speed_kmh"] == pytest.approx(146.5)
    for flag, value in (("--top-speed-kmh", "160"), ("--grade-at-speed", "6@160")):
        cli("size", "--vehicle", "chevrolet_bolt_2020", flag, value, "--out",
            str(tmp_path / "s.toml")).assert_input_error(flag, "speed limiter", "146.5")
    limited = tractive.load_vehicle("lecture").with_updates(
        {"drivetrain.max_vehicle_speed_kmh": 100.0})
    t = np.arange(0.0, 121.0)
    cruise = DriveCycle(t, np.full(t.size, 100.0 / 3.6), name="100 km/h")
    for model in ("backward", "forward"):
        r = tractive.simulate(limited, cruise, model=model).summary
        assert r["trace_met"] and r["limited_by_motor_steps"] == 0
