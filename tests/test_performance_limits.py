"""`tractive performance` within the car's physical limits, each with its hand calculation: the
speed limiter holds every full-throttle run, the pack's starting temperature sets the battery's
resistance and window, the sizing checks its 0–100 km/h target as performance reports it, and a
battery whose window cannot take the car to its power-limited top speed sets a lower one."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tractive
from tractive.physics.climate import GAS_CONSTANT_J_PER_MOLK
from tractive.physics.limits import WheelForceBounds, start_resistance_ohm
from tractive.studies.performance import (
    QUARTER_MILE_M,
    acceleration_time_s,
    full_throttle,
    performance,
    performance_vehicle,
    run_battery_energy_j,
    top_speed,
    window_energy_j,
)

V100 = 100.0 / 3.6


@pytest.fixture(scope="module")
def lecture():
    return tractive.load_vehicle("lecture")


@pytest.fixture(scope="module")
def limited(lecture):
    """The lecture car behind a 100 km/h limiter (its motor would take it to 159.7 km/h)."""
    return lecture.with_updates({"drivetrain.max_vehicle_speed_kmh": 100.0})


# --- 1. the speed limiter holds every run ------------------------------------------------------


def test_the_quarter_mile_is_run_behind_the_limiter():
    """The Bolt's limiter is 146.5 km/h: its quarter-mile trap speed was 152.4 km/h, faster than
    the car can go. Held at the limiter, the trap speed is 146.5 km/h and no sample of the run
    is above it."""
    bolt = tractive.load_vehicle("chevrolet_bolt_2020")
    s = performance(bolt).summary
    assert s["top_speed_kmh"] == pytest.approx(146.5)
    assert s["quarter_mile_trap_speed_kmh"] == pytest.approx(146.5, rel=1e-12)
    assert s["quarter_mile_trap_speed_kmh"] <= 146.5
    run = full_throttle(bolt, distance_m=QUARTER_MILE_M, n_points=2001)
    assert float(run.speed_mps.max()) <= bolt.speed_limit_mps


def test_a_limited_quarter_mile_by_hand(lecture, limited):
    """Behind a 100 km/h limiter the run is the free car's to 100 km/h (8.256 s, 132.47 m) and
    then 100 km/h held: t = 8.256 s + (402.336 − 132.47) m / 27.78 m/s = 17.971 s, trap speed
    100 km/h (it was 141.6 km/h, the free car's)."""
    free = full_throttle(lecture, target_mps=V100, n_points=2)
    assert free.duration_s == pytest.approx(8.25596, rel=1e-5)
    assert float(free.distance_m[-1]) == pytest.approx(132.467, rel=1e-5)
    hand = free.duration_s + (QUARTER_MILE_M - float(free.distance_m[-1])) / V100
    assert hand == pytest.approx(17.9712, rel=1e-5)
    s = performance(limited).summary
    assert s["quarter_mile_s"] == pytest.approx(hand, rel=1e-7)
    assert s["quarter_mile_trap_speed_kmh"] == pytest.approx(100.0, rel=1e-12)
    assert s["quarter_mile_trap_speed_kmh"] <= 100.0
    assert s["time_80_120_kmh_s"] is None          # 120 km/h is beyond the limiter
    assert s["top_speed_kmh"] == pytest.approx(100.0) and s["top_speed_limited_by"] == \
        "speed limiter"


def test_a_target_at_the_limiter_is_reached(lecture, limited):
    """A limiter is reached in a finite time (the car still accelerates at
    (F_max − F_res)/m_eq > 0 just below it): 0–100 km/h behind a 100 km/h limiter is the free
    car's 8.256 s (it was None, and 8.26 s behind a 100.01 km/h one); 100.01 km/h is never
    reached behind the 100 km/h one."""
    free = performance(lecture).summary["time_0_100_kmh_s"]
    assert free == pytest.approx(8.25596, rel=1e-5)
    at = performance(limited).summary["time_0_100_kmh_s"]
    assert at == pytest.approx(free, abs=1e-6)
    above = limited.with_updates({"drivetrain.max_vehicle_speed_kmh": 100.01})
    assert performance(above).summary["time_0_100_kmh_s"] == pytest.approx(free, rel=1e-9)
    run = full_throttle(limited, target_mps=V100, n_points=2)
    assert run.ended_by == "target speed" and float(run.speed_mps[-1]) == pytest.approx(V100)
    assert full_throttle(limited, target_mps=100.01 / 3.6, n_points=2,
                         t_max_s=60.0).ended_by == "time limit"
    assert acceleration_time_s(limited, 0.0, 100.01 / 3.6) is None


# --- 2. the pack at its starting temperature ---------------------------------------------------


def _cold30():
    """The lecture car with 10 kWh (R_ref = 0.3888 Ω derived) soaked at −30 °C (its air at
    1.452 kg/m³)."""
    from tractive.physics.climate import with_climate

    return with_climate(tractive.load_vehicle("lecture").with_updates(
        {"battery.usable_energy_kwh": 10.0}), -30.0)


def test_a_cold_pack_gives_the_power_of_its_cold_resistance():
    """At −30 °C, E_R = 14.6 kJ/mol: R/R_ref = exp[E_R/𝓡·(1/243.15 − 1/296.15)] = 3.6416, so
    R = 0.3888 × 3.6416 = 1.4159 Ω and V_oc²/4R = 400.38² / (4 × 1.4159) = 28.30 kW (it was
    103 kW, the pack at 23 °C)."""
    cold = _cold30()
    bt = cold.battery_thermal
    factor = math.exp(bt.resistance_activation_energy_j_per_mol / GAS_CONSTANT_J_PER_MOLK
                      * (1.0 / 243.15 - 1.0 / 296.15))
    assert factor == pytest.approx(3.6416, rel=1e-4)
    assert cold.battery.resistance_ohm == pytest.approx(0.3888, rel=1e-4)
    b = WheelForceBounds(cold, 0.0)
    assert b.resistance_ohm == pytest.approx(1.4159, rel=1e-4)
    assert start_resistance_ohm(cold) == b.resistance_ohm
    assert b.p_avail == pytest.approx(400.378**2 / (4 * 1.41587), rel=1e-4)
    assert b.p_avail == pytest.approx(28.30e3, rel=1e-3)
    # the chemical power through the cold resistance: P = 20 kW of shaft power and its losses
    p_bus = float(b._bus(np.asarray(100.0), np.asarray(200.0)))
    current = (b.ocv_v - math.sqrt(b.ocv_v**2 - 4 * 1.41587 * p_bus)) / (2 * 1.41587)
    assert float(b.chemical_power_w(100.0, 200.0)) == pytest.approx(b.ocv_v * current, rel=1e-4)


def test_a_cold_car_accelerates_as_a_warm_one_with_its_cold_resistance():
    """The same car with its temperature model off and R set to R(−30 °C) = 1.4159 Ω runs the
    same 0–100 km/h (its window is large enough either way): 32.88 s, not the 8.50 s of the pack
    at 23 °C."""
    cold = _cold30()
    same = cold.with_updates({"battery_thermal.enabled": False,
                              "battery.internal_resistance_ohm": start_resistance_ohm(cold)})
    t_cold = performance(cold).summary["time_0_100_kmh_s"]
    assert t_cold == pytest.approx(performance(same).summary["time_0_100_kmh_s"], rel=1e-9)
    assert t_cold == pytest.approx(32.88, rel=1e-3)


def test_a_cold_window_is_the_cold_ranges_window():
    """f_Q(−30 °C) = exp[−1500/𝓡·(1/243.15 − 1/296.15)] = 0.87565: the window's bottom rises to
    SOC 0.95 − 0.9 × 0.87565 = 0.16191, and from SOC 0.95 the window holds between
    0.87565 × 36 MJ = 31.52 MJ and 36 MJ (the OCV is lowest at its bottom): 31.89 MJ, what the
    cold ranges divide (it was the warm 36 MJ)."""
    from tractive.studies.range import usable_energy_at_start_j

    cold = _cold30()
    f_q = math.exp(-1500.0 / GAS_CONSTANT_J_PER_MOLK * (1.0 / 243.15 - 1.0 / 296.15))
    assert f_q == pytest.approx(0.87565, rel=1e-5)
    w = window_energy_j(cold)
    assert f_q * 36e6 < w < 36e6
    assert w == pytest.approx(31.889e6, rel=1e-4)
    assert w == usable_energy_at_start_j(cold, cold.battery.start_soc)
    assert window_energy_j(cold.with_updates({"battery_thermal.enabled": False})) == \
        pytest.approx(36e6)


def test_below_the_cold_window_there_is_no_performance():
    """From SOC 0.15 the −30 °C pack is below its window's bottom (0.1619): no traction power,
    as in the cycle engine (it gave times before)."""
    cold = _cold30().with_updates({"battery.initial_soc": 0.15})
    assert WheelForceBounds(cold, 0.0).p_avail == 0.0
    with pytest.raises(tractive.InputError, match="window its pack leaves"):
        performance(cold)


# --- 3. the sizing checks 0–100 km/h as performance reports it ---------------------------------


@pytest.mark.parametrize("energy_kwh", [50.0, 0.05])
def test_the_sizing_accel_check_is_performance_s_time(lecture, energy_kwh):
    """The check the sizing reports is performance's time: 8.256 s with 50 kWh; none with
    0.05 kWh (180 kJ < ½·1542·27.78² = 595 kJ), which the sizing called met in 8.256 s."""
    from tractive.studies.sizing.targets import accel_check

    car = lecture.with_updates({"battery.usable_energy_kwh": energy_kwh,
                                "battery.internal_resistance_ohm": 0.05})
    check = accel_check(car, 10.0)
    assert check.achieved == performance(car).summary["time_0_100_kmh_s"]
    assert check.met == (energy_kwh == 50.0)


def test_sizing_refuses_an_acceleration_its_range_battery_cannot_give(cli, tmp_path):
    """--range-km 1 on UDDS sizes a 0.107 kWh battery (386 kJ from a full start); 0–100 km/h
    adds ½·m_eq·v² = 461 kJ to the sized car: no motor makes the run on it. The sizing reported
    the 7 s target met (6.999 s) on a car performance gives no time."""
    out = tmp_path / "s.toml"
    (tmp_path / "lowR.toml").write_text('name = "low R base"\n[battery]\n'
                                        'usable_energy_kwh = 50.0\ninternal_resistance_ohm = 0.0\n')
    cli("size", "--vehicle", str(tmp_path / "lowR.toml"), "--accel-0-100-s", "7",
        "--range-km", "1", "--range-cycle", "udds", "--out", str(out)).assert_input_error(
        "--accel-0-100-s 7", "window", "kJ", "ideal motor", "--range-km")
    assert not out.exists()


# --- 4. a battery that cannot take the car to its top speed --------------------------------------


def test_a_small_window_sets_the_top_speed(lecture):
    """0.05 kWh = 180 kJ: the kinetic energy alone caps the speed at √(2 × 180 kJ / 1542 kg) =
    15.28 m/s = 55.0 km/h, and with the resistances and the losses the window runs out at
    46.08 km/h (it was 159.7 km/h, the motor's speed); the run to it takes the window."""
    tiny = lecture.with_updates({"battery.usable_energy_kwh": 0.05,
                                 "battery.internal_resistance_ohm": 0.05})
    window = window_energy_j(tiny)
    assert window == pytest.approx(180e3)
    cap = math.sqrt(2 * window / performance_vehicle(tiny).equivalent_mass_kg) * 3.6
    assert cap == pytest.approx(55.0, rel=1e-3)
    s = performance(tiny).summary
    assert s["top_speed_limited_by"] == "battery energy"
    assert s["top_speed_kmh"] < cap
    assert s["top_speed_kmh"] == pytest.approx(46.08, rel=1e-3)
    v, by = top_speed(tiny)
    assert (v * 3.6, by) == (pytest.approx(s["top_speed_kmh"], rel=1e-12), "battery energy")
    run = full_throttle(tiny, target_mps=v, n_points=4001)
    assert run_battery_energy_j(tiny, run, 0.0) == pytest.approx(window, rel=1e-3)
    assert s["speed_on_hold_grade_kmh"] < s["top_speed_kmh"]   # the 6 % grade: sooner spent
    full = performance(lecture).summary
    assert (full["top_speed_kmh"], full["top_speed_limited_by"]) == (
        pytest.approx(159.667, rel=1e-5), "motor speed")


def test_a_speed_limiter_comes_back_as_the_file_gives_it():
    """The interface's rule: a number the user gave comes back as given. 115 km/h through m/s
    and back is 115.00000000000001; at the limiter the summary gives the file's own number."""
    import tractive

    car = tractive.load_vehicle(None).with_updates({"drivetrain.max_vehicle_speed_kmh": 115.0})
    s = tractive.performance(car).summary
    assert s["top_speed_limited_by"] == "speed limiter"
    assert s["top_speed_kmh"] == 115.0 and s["speed_limiter_kmh"] == 115.0
    assert s["speed_on_hold_grade_kmh"] == 115.0
    tesla = tractive.performance(tractive.load_vehicle("tesla_model3_rwd_2022")).summary
    assert tesla["top_speed_kmh"] == 225.3
