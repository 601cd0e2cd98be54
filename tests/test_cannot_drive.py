"""A car that cannot drive a cycle is told so plainly, and the ranges a car can drive are ones a
real car could: the repeated-cycle range on coarsely sampled trips, a 50 % grade beyond the
lecture car's grip, and the sizing's unreachable (or trivially reached) range targets.

The expectations are hand calculations on the lecture car (1500 kg, m_eq 1542.25 kg, C_D 0.26,
A 2.2 m², μ_rr 0.01, ρ 1.25 kg/m³, g 9.81 m/s², 50 kWh usable, traction-limited start grade
44.78 %).
"""

from __future__ import annotations

import math

import pytest

import tractive
from conftest import run_cli
from tractive.errors import InputError
from tractive.studies.range import (
    CannotDriveError,
    cycle_range,
    drive_shortfall,
    drives,
    repeat_range,
)

LECTURE = tractive.load_vehicle(None)

#: 10 h at 100 km/h: up in 60 s, then sampled hourly (or every minute), down in 60 s.
HOURLY = "time_s,speed_kmh\n0,0\n60,100\n" + "".join(
    f"{3600 * i},100\n" for i in range(1, 11)) + "36060,0\n"
MINUTE = "time_s,speed_kmh\n0,0\n" + "".join(
    f"{t},100\n" for t in range(60, 36001, 60)) + "36060,0\n"
#: 50 % grade, beyond the lecture car's 44.78 % start grade.
STEEP = "time_s,speed_kmh,grade\n0,0,0\n10,50,0.5\n20,50,0.5\n30,0,0\n"
#: Half a million seconds to 50 km/h and as long back: one step needs far more than 50 kWh.
LONG = "time_s,speed_kmh\n0,0\n500000,50\n1000000,0\n"


def coast_distance_m(car, v0_mps: float) -> float:
    """How far the car rolls from v0 with no drive: m_eq dv/dt = −(F_rr + k v²), k = ½ρC_DA,
    integrated: x = m_eq/(2k) · ln(1 + k v0²/F_rr)."""
    k = 0.5 * car.environment.air_density_kg_per_m3 * car.body.drag_coefficient \
        * car.body.frontal_area_m2
    f_rr = car.tires.rolling_resistance_coefficient * car.mass_kg * car.environment.gravity_mps2
    return car.equivalent_mass_kg / (2 * k) * math.log(1 + k * v0_mps**2 / f_rr)


def one_error_line(run, *fragments: str) -> str:
    assert run.returncode == 2, (run.returncode, run.stdout, run.stderr)
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), run.stderr
    assert "Traceback" not in run.stderr and not run.stdout
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


# --- 1. the repeated-cycle range counts only what the last step's energy drives -----------------


def test_coast_down_hand_calculation():
    # m_eq/(2k) = 1542.25/0.715 = 2157 m; ln(1 + 0.3575·27.78²/147.15) = ln(2.875) = 1.056
    assert coast_distance_m(LECTURE, 100 / 3.6) == pytest.approx(2277.6, abs=0.5)


@pytest.mark.parametrize("text", [HOURLY, MINUTE], ids=["hourly", "minute"])
def test_repeat_range_agrees_with_the_trip_driven_once(tmp_path, text):
    """The trip is longer than the range (1000 km on 50 kWh), so ``tractive cycle`` drives it
    until the battery is spent and the car rolls to rest. The repeat range ends where the window
    is spent: at most the coast from 100 km/h (2.28 km) short of the cycle's distance, and the
    division of the usable energy by the trip's consumption agrees to 0.5 %. (Before the fix the
    hourly trip gave 499 km: the whole last hour's 100 km counted.)"""
    path = tmp_path / "trip.csv"
    path.write_text(text, encoding="utf-8")
    rep = repeat_range(LECTURE, path)
    driven = tractive.simulate(LECTURE, path).summary  # the forward model, as `tractive cycle`
    assert driven["battery_depleted"]
    gap_m = driven["distance_m"] - rep.range_m
    assert 0.0 <= gap_m <= coast_distance_m(LECTURE, 100 / 3.6)
    assert abs(rep.summary["range_repeat_difference_percent"]) < 0.5
    assert 360.0 < rep.summary["range_repeat_km"] < 385.0
    # the window is spent exactly, and the consumption times the range is the usable energy
    assert rep.summary["soc_end"] == LECTURE.battery.soc_min
    assert rep.summary["consumption_repeat_battery_wh_per_km"] * rep.summary[
        "range_repeat_km"] == pytest.approx(50_000.0 * 1.0, rel=1e-9)
    # the trace (the SOC against the distance driven) ends at the range
    assert rep.series["distance_m"][-1] == pytest.approx(rep.range_m)


def test_cli_repeat_range_on_the_hourly_trip_is_not_overstated(tmp_path):
    (tmp_path / "hourly.csv").write_text(HOURLY, encoding="utf-8")
    run = run_cli("range", "--method", "repeat", "--cycle", "hourly.csv", "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    rep = run.json()["range_repeat_km"]
    cyc = run_cli("cycle", "--cycle", "hourly.csv", "--json", cwd=tmp_path).json()
    assert rep <= cyc["distance_m"] / 1000.0 <= rep + coast_distance_m(LECTURE, 100 / 3.6) / 1e3


def test_a_cycle_whose_one_step_outlasts_the_battery_is_refused(tmp_path):
    """Over a step of 500 000 s the battery's 50 kWh is 360 W, less than the 300 W auxiliary
    load and the road load at any useful speed: the car covers nothing of the 6944 km asked —
    not a range of 6.9 million km, nor one of 0 km."""
    (tmp_path / "long.csv").write_text(LONG, encoding="utf-8")
    with pytest.raises(CannotDriveError, match="steps are up to 5e"):
        repeat_range(LECTURE, tmp_path / "long.csv")
    run = run_cli("range", "--method", "repeat", "--cycle", "long.csv", cwd=tmp_path)
    one_error_line(run, "--cycle long.csv", "cannot drive long", "0 m of the cycle's 6944 km")


def test_the_reported_billion_second_file_gives_no_range(tmp_path):
    (tmp_path / "huge.csv").write_text("time_s,speed_kmh\n0,0\n1e9,50\n2e9,0\n", encoding="utf-8")
    run = run_cli("range", "--method", "repeat", "--cycle", "huge.csv", cwd=tmp_path)
    line = one_error_line(run, "huge")
    assert "6944444" not in line


# --- 2. a car that cannot drive a cycle -----------------------------------------------------------


def test_the_steep_cycle_is_beyond_the_lecture_cars_grip():
    from tractive.studies.performance import max_start_grade

    theta, _ = max_start_grade(LECTURE)
    assert math.tan(theta) == pytest.approx(0.4478, abs=1e-4) and math.tan(theta) < 0.5


def test_drives_and_the_sentence_from_a_summary():
    stuck = {"distance_m": 0.0, "distance_target_m": 277.8, "consumption_battery_wh_per_km":
             math.nan, "battery_depleted": False, "limited_by_traction_steps": 2}
    assert not drives(stuck)
    assert drive_shortfall(stuck) == ("the car could not move off: it drove 0 m of the cycle's "
                                      "278 m, held back by the grip of its driven tyres (2 steps)")
    # 2 m of 277.8 m: 0.72 %, under 1 %
    crawl = {**stuck, "distance_m": 2.0, "consumption_battery_wh_per_km": 900.0}
    assert not drives(crawl) and "(0.72 %)" in drive_shortfall(crawl)
    # a small battery spent early on a finely sampled cycle is a short range, not a refusal
    spent = {**crawl, "battery_depleted": True}
    assert drives(spent, longest_step_s=1.0) and not drives(spent, longest_step_s=5e5)
    assert drives({**stuck, "distance_m": 3.0, "consumption_battery_wh_per_km": 500.0})


def test_cycle_command_says_the_car_could_not_move_off(tmp_path):
    (tmp_path / "steep.csv").write_text(STEEP, encoding="utf-8")
    for model in ("forward", "backward"):
        run = run_cli("cycle", "--cycle", "steep.csv", "--model", model, cwd=tmp_path,
                      columns=80)
        assert run.returncode == 0, run.stderr  # a legitimate result: the trace not met
        assert "nan" not in run.stdout.lower()
        assert run.stdout.count("none: the car drove 0 m") == 2  # battery and grid
        lines = [ln for ln in run.stdout.splitlines() if "could not move off" in ln]
        assert lines == ["The car could not move off: it drove 0 m of the cycle's 278 m, held "
                         "back by the grip of its driven tyres (2 steps)."], run.stdout
    data = run_cli("cycle", "--cycle", "steep.csv", "--json", cwd=tmp_path).json()
    assert data["distance_m"] == 0.0 and data["consumption_battery_wh_per_km"] is None


def test_a_cycle_the_car_drives_gets_no_such_line(tmp_path):
    run = run_cli("cycle", "--cycle", "hwfet", cwd=tmp_path)
    assert run.returncode == 0 and "could not" not in run.stdout


def test_range_methods_refuse_the_steep_cycle(tmp_path):
    (tmp_path / "steep.csv").write_text(STEEP, encoding="utf-8")
    with pytest.raises(CannotDriveError) as err:
        cycle_range(LECTURE, tmp_path / "steep.csv")
    assert isinstance(err.value, InputError) and err.value.cycle == "steep"
    run = run_cli("range", "--method", "repeat", "--cycle", "steep.csv", cwd=tmp_path)
    line = one_error_line(run, "--cycle steep.csv", "cannot drive steep", "0 m of the cycle's "
                          "278 m", "grip of its driven tyres")
    assert "repetitions" not in line


def test_size_refuses_the_steep_cycle(tmp_path):
    (tmp_path / "steep.csv").write_text(STEEP, encoding="utf-8")
    run = run_cli("size", "--range-km", "300", "--range-cycle", "steep.csv", "--out", "s.toml",
                  cwd=tmp_path)
    line = one_error_line(run, "--range-cycle steep.csv", "cannot drive steep")
    assert "repetitions" not in line and not (tmp_path / "s.toml").exists()


def test_tradeoff_refuses_the_steep_cycle_naming_the_design(tmp_path):
    (tmp_path / "steep.csv").write_text(STEEP, encoding="utf-8")
    run = run_cli("tradeoff", "battery", "--cycle", "steep.csv", "--energy-kwh", "40,60",
                  cwd=tmp_path)
    line = one_error_line(run, "cannot drive steep", "design 1 of 2",
                          "battery.usable_energy_kwh = 40")
    assert "not found in its sweep" not in line


def test_calibrate_refuses_the_steep_cycle(tmp_path):
    (tmp_path / "steep.csv").write_text(STEEP, encoding="utf-8")
    run = run_cli("calibrate", "--vehicle", "lecture", "--measured", "steep.csv=120", "--out",
                  "c3.toml", cwd=tmp_path)
    line = one_error_line(run, "--measured steep.csv=120", "cannot drive steep")
    assert "internal error" not in line and not (tmp_path / "c3.toml").exists()


# --- 3. the sizing's range targets ----------------------------------------------------------------


@pytest.mark.parametrize("cycle", ["wltp", "udds", "epa"])
def test_an_unreachable_range_says_the_most_any_battery_gives(tmp_path, cycle):
    """5000 km: every range cycle gives the same kind of message, with the most a battery gives
    (the battery's mass, 6.94 kg per usable kWh at 160 Wh/kg and a 90 % window, eats what it
    adds: about 2000 km for the lecture car), and never a vehicle file's key."""
    run = run_cli("size", "--range-km", "5000", "--range-cycle", cycle, "--out", "s.toml",
                  cwd=tmp_path)
    line = one_error_line(run, "--range-km 5000", f"no battery gives 'Lecture example car' that "
                          f"on {cycle}", "the battery's own mass eats what a larger one adds",
                          "km at most", "expected a shorter range")
    assert "mass_kg" not in line and "expected a value" not in line
    most = float(line.split("about ")[1].split(" km")[0])
    assert 1000.0 < most < 5000.0


def test_a_range_the_smallest_battery_exceeds_names_it(tmp_path):
    """Without internal resistance the pack's power does not shrink with it: 0.05 kWh (the
    smallest a vehicle file allows) at about 0.1 kWh/km on UDDS drives about 0.4–0.5 km (its
    first 505 s carry more than their share of the cycle's energy), more than the 0.1 km
    asked."""
    (tmp_path / "car.toml").write_text("[battery]\ninternal_resistance_ohm = 0.0\n",
                                       encoding="utf-8")
    run = run_cli("size", "--vehicle", "car.toml", "--range-km", "0.1", "--range-cycle", "udds",
                  "--out", "s.toml", cwd=tmp_path)
    line = one_error_line(run, "--range-km 0.1", "the smallest battery a vehicle file allows, "
                          "0.05 kWh", "on udds", "expected a range of at least that")
    assert "battery.usable_energy_kwh" not in line
    km = float(line.split("already takes 'Lecture example car' ")[1].split(" km")[0])
    assert 0.3 < km < 0.7


def test_a_tiny_range_is_sized_by_the_battery_that_can_power_the_cycle(tmp_path):
    """With the default resistance (3 % lost at 1 C) a 0.05 kWh pack gives at most
    V²/4R = 360²/(4·77.8 Ω) = 417 W: it cannot power UDDS. The sizing returns the battery that
    follows the cycle and goes the 0.1 km, not an internal validation message: the resistance
    scales as 1/E, so the most power grows as E (417 W per 0.05 kWh: 8.3 kW per kWh), and the
    UDDS's peak of about 30 kW at the battery needs a few kWh."""
    run = run_cli("size", "--range-km", "0.1", "--range-cycle", "udds", "--out", "s.toml",
                  "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    data = run.json()
    (check,) = data["targets"]
    assert check["met"] and check["achieved"] >= 0.1
    assert 1.0 < data["usable_energy_kwh"] < 10.0
    assert "trace" in data["binding"]["battery"]


def test_tradeoff_names_the_cycle_a_design_cannot_drive(tmp_path):
    """A 2.5 kW, 10 N·m design of a 3-tonne car cannot move off on the WLTC: the error names the
    flag that gave the cycle, as range, size and calibrate do."""
    (tmp_path / "weak.toml").write_text(
        'name = "Weak car"\nmass_kg = 3000\n[motor]\npeak_power_w = 5000.0\n'
        "peak_torque_nm = 20.0\n", encoding="utf-8")
    run = run_cli("tradeoff", "motor", "--vehicle", "weak.toml", "--power-kw", "2.5,5",
                  cwd=tmp_path)
    run.assert_input_error("--cycle wltc_class3b:", "cannot drive", "held back by its motor")
