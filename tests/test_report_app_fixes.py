"""The report and the app compute what the commands compute, and say plainly what cannot be
computed: the weather study's air density, an uploaded file's derived values, the default
constant torque, a car without drag, a trade-off that cannot run, derived values in the vehicle
table, labels of every vehicle key, the first row of a series, the app's wording of messages."""

from __future__ import annotations

import importlib.util
import json
import math
import re

import numpy as np
import pandas as pd
import pytest

import tractive
from tractive.presentation import NO_TERMINAL_SPEED, describe_key

LECTURE = tractive.load_vehicle(None)

#: A car that drives the cycles but whose half-power trade-off design cannot drive WLTC; the
#: file gives the air density (so the weather study keeps it) and leaves the rest of the
#: powertrain to be derived.
WEAK_TOML = """mass_kg = 3000
[environment]
air_density_kg_per_m3 = 1.2
[motor]
peak_power_w = 5000.0
peak_torque_nm = 20.0
"""


def _data(html_text: str) -> dict:
    m = re.search(r'<script type="application/json" id="tractive-data">(.*?)</script>',
                  html_text, re.S)
    assert m, "no embedded data"
    return json.loads(m.group(1).replace("<\\/", "</"))


# --- 1. the weather section is `tractive range --method ambient / cruise` ---------------------

def test_weather_section_equals_the_cli_for_a_preset_that_gives_the_density(cli):
    from tractive.report.sections import CRUISE_TEMPERATURES_C, weather_section
    from tractive.studies.sweep.grid import file_gives_density
    from tractive.vehicle.files import resolve_vehicle

    resolved = resolve_vehicle("lecture")
    assert resolved.sources["environment.air_density_kg_per_m3"] == "file"
    data: list[dict] = [{}]
    weather_section([resolved.vehicle], data, [file_gives_density(resolved)])
    ambient = cli("range", "--vehicle", "lecture", "--method", "ambient", "--json").json()
    for key, value in data[0]["range_ambient"].items():
        assert ambient[key] == value, key
    assert ambient["range_ambient_hvac_off_km"][-1] == pytest.approx(500.7, abs=0.05)  # 40 °C
    for temp, got in zip(CRUISE_TEMPERATURES_C, data[0]["range_cruise"], strict=True):
        want = cli("range", "--vehicle", "lecture", "--method", "cruise", "--ambient-c",
                   f"{temp:g}", "--hvac", "on", "--json").json()
        assert got["cruise_best_speed_kmh"] == want["cruise_best_speed_kmh"]
        assert got["range_cruise_best_km"] == want["range_cruise_best_km"]
        assert [None if math.isnan(r) else r for r in got["range_cruise_km"]] == \
            want["range_cruise_km"]
    assert data[0]["range_cruise"][1]["cruise_best_speed_kmh"] == pytest.approx(55.87, abs=0.005)


# --- 5, 6, 1: a whole report on a car whose trade-off cannot drive WLTC -----------------------

@pytest.fixture(scope="module")
def weak_report(tmp_path_factory):
    from conftest import run_cli

    folder = tmp_path_factory.mktemp("weak")
    (folder / "weak.toml").write_text(WEAK_TOML, encoding="utf-8")
    run = run_cli("report", "--vehicle", "weak.toml", "--out", "R", cwd=folder)
    return folder, run


def test_a_trade_off_that_cannot_run_is_a_note_and_the_report_is_written(weak_report):
    folder, run = weak_report
    assert run.returncode == 0, run.stderr
    page = (folder / "R" / "report.html").read_text(encoding="utf-8")
    data = _data(page)
    failed = [k for k in ("tradeoff_battery", "tradeoff_motor", "tradeoff_gear")
              if "error" in data[k]]
    assert failed, "the weak car was meant to have a trade-off that cannot drive WLTC"
    for kind in failed:
        assert "cannot drive wltc_class3b" in data[kind]["error"]
        assert f"Trade-off {kind.removeprefix('tradeoff_')}: not possible: " in page
    # the sections after it are there, and the sizing itself
    assert "sizing" in data and "Performance" in page and "Range in the cold" in page


def test_the_report_weather_keeps_the_density_the_file_gives(weak_report):
    """The report's range at 40 °C, climate control off, is the repeat range of the car at 40 °C
    with the file's air density (as tractive range --method ambient keeps it; the whole CLI
    comparison is the lecture's above)."""
    from tractive.physics.climate import with_climate
    from tractive.studies.range import repeat_range

    folder, run = weak_report
    assert run.returncode == 0, run.stderr
    data = _data((folder / "R" / "report.html").read_text(encoding="utf-8"))
    s = data["range_ambient"]
    assert s["ambient_temperatures_c"][-1] == 40.0
    car = tractive.load_vehicle(folder / "weak.toml")
    hot = with_climate(car, 40.0, False, keep_density=True)
    assert hot.environment.air_density_kg_per_m3 == 1.2
    assert s["range_ambient_hvac_off_km"][-1] == repeat_range(hot, "udds").summary[
        "range_repeat_km"]


def test_the_vehicle_table_marks_derived_values_and_rounds_them(weak_report):
    from tractive.vehicle.files import resolve_vehicle

    folder, run = weak_report
    assert run.returncode == 0, run.stderr
    page = (folder / "R" / "report.html").read_text(encoding="utf-8")
    resolved = resolve_vehicle(folder / "weak.toml")
    radius = resolved.vehicle.tires.wheel_radius_m
    assert resolved.sources["tires.wheel_radius_m"] == "derived"
    assert f"{radius:.9f}"[:11] not in page                      # no artefact digits
    assert f"<td>{radius:.4g} (derived)</td>" in page            # 4 significant digits
    assert "<td>20 (derived)</td>" not in page and "<td>20</td>" in page   # as given
    assert "<td>3000</td>" in page


def test_the_comparison_of_a_derived_value_is_rounded_too():
    import tomllib

    from tractive.report.sections import vehicle_section
    from tractive.vehicle.derive import resolve
    from tractive.vehicle.files import resolve_vehicle
    from tractive.vehicle.params import vehicle_from_dict

    data = tomllib.loads(WEAK_TOML)
    lecture, weak = resolve_vehicle("lecture"), resolve(data, "weak")
    section = vehicle_section([lecture.vehicle, weak.vehicle], [lecture.sources, weak.sources])
    rows = {r[0]: r for r in section.tables[0][1]}
    assert rows["peak torque [N·m] (motor.peak_torque_nm)"][1:] == ("300", "20", "-280")
    gear = rows["gear ratio G (drivetrain.gear_ratio)"]
    assert gear[2] == "9 (derived)"
    radius = rows["wheel radius [m] (tires.wheel_radius_m)"]
    r = weak.vehicle.tires.wheel_radius_m
    assert radius[2] == f"{float(f'{r:.4g}'):g} (derived)"
    assert radius[3] == f"{float(f'{r:.4g}') - lecture.vehicle.tires.wheel_radius_m:+.12g}"
    assert len(radius[3]) <= 8                                   # not +0.052975256
    # a Vehicle object: nothing said of its sources, every value as given
    plain = vehicle_section([vehicle_from_dict(data)])
    assert "derived)" not in "".join(row[1] for row in plain.tables[0][1])


# --- 4. no drag: no infinite terminal speed shown ---------------------------------------------

def test_report_without_drag_says_there_is_no_terminal_speed():
    from tractive.report.sections import accel_section

    car = LECTURE.with_updates({"body.drag_coefficient": 0.0})
    data: list[dict] = [{}]
    section = accel_section([car], data, [150.0])
    text = section.intro + json.dumps(section.tables)
    assert "inf" not in text.replace("info", "")
    assert NO_TERMINAL_SPEED in section.intro
    row = next(r for r in section.tables[0][1] if r[0].startswith("terminal speed"))
    assert row[1] == NO_TERMINAL_SPEED


# --- 7. every vehicle key has a label with a unit, not words --------------------------------

@pytest.mark.parametrize("convert", [False, True])
def test_every_vehicle_key_reads_as_a_label(convert):
    from tractive.vehicle.params import parameter_names

    # a unit left as a word (the road load's a, b, c are the coefficients' names)
    units = {"w", "kw", "j", "k", "kg", "s", "m", "m2", "mol", "pa", "v", "n", "nm", "mps"}
    for key in parameter_names():
        label = describe_key(key, convert)[0]
        words = label.split("[")[0].split()
        assert "per" not in words or key.endswith("heat_per_occupant_w"), (key, label)
        assert not units & set(words), (key, label)
        assert label.count("[") <= 1 and "_" not in label.replace("C_D", "").replace(
            "μ_rr", "").replace("η_g", ""), (key, label)
    assert describe_key("hvac.shell_conductance_w_per_k")[0] == "shell conductance [W/K]"
    assert describe_key("hvac.fresh_air_kg_per_s")[0] == "fresh air [kg/s]"
    assert describe_key("hvac.solar_irradiance_w_per_m2")[0] == "solar irradiance [W/m²]"
    assert describe_key("hvac.cabin_heat_capacity_j_per_k")[0] == "cabin heat capacity [J/K]"
    assert describe_key("battery_thermal.resistance_activation_energy_j_per_mol")[0] == \
        "resistance activation energy [J/mol]"
    assert describe_key("battery_thermal.max_charge_c_rate")[0] == "max charge rate [1/h]"
    assert describe_key("environment.pressure_pa")[0] == "pressure [Pa]"


# --- 8. the first row of a series has the OCV and the terminal voltage -----------------------

CURVE = {"battery.ocv_soc": [0.0, 0.3, 0.55, 0.8, 1.0],
         "battery.ocv_v": [300.0, 340.0, 352.5, 371.0, 400.0]}


@pytest.mark.parametrize("updates", [{}, {"battery.initial_soc": 0.437}, CURVE,
                                     {**CURVE, "battery.initial_soc": 0.55},
                                     {**CURVE, "battery.initial_soc": 0.61}])
@pytest.mark.parametrize("model", ["backward", "forward"])
def test_first_row_has_the_ocv_at_the_starting_soc(updates, model):
    car = LECTURE.with_updates(updates)
    s = tractive.simulate(car, "udds", model=model).to_dataframe()
    assert s["speed_mps"][0] == 0.0 and s["speed_mps"][1] == 0.0     # standing at the start
    assert np.isfinite(s["battery_ocv_v"][0]) and np.isfinite(s["battery_voltage_v"][0])
    # the engine's OCV at the start of the first step: the same float
    assert s["battery_ocv_v"][0] == s["battery_ocv_v"][1]
    assert s["battery_voltage_v"][0] == s["battery_ocv_v"][0]
    assert s["battery_current_a"][0] == 0.0
    soc0 = car.battery.start_soc
    assert s["battery_ocv_v"][0] == pytest.approx(np.interp(soc0, *car.battery.ocv_curve),
                                                  rel=1e-12)


def test_cycle_csv_has_no_empty_first_value(cli, tmp_path):
    run = cli("cycle", "--csv", str(tmp_path / "s.csv"))
    assert run.returncode == 0, run.stderr
    frame = pd.read_csv(tmp_path / "s.csv")
    first = frame.iloc[0]
    assert not first[["battery_ocv_v", "battery_voltage_v"]].isna().any()
    assert first["battery_ocv_v"] == frame["battery_ocv_v"].iloc[1]


# --- 9. the app's words for the library's messages ------------------------------------------

def test_app_messages_name_the_app_fields_not_the_flags():
    from tractive.app.sizing_tab import SIZING_WORDS
    from tractive.app.widgets import app_message
    from tractive.studies.sizing import SizingTargets, size_powertrain

    with pytest.raises(tractive.InputError) as caught:
        size_powertrain(LECTURE, SizingTargets(range_km=4000.0, range_cycle="wltp"), rtol=1e-3)
    text = app_message(caught.value, SIZING_WORDS)
    assert text.startswith("Range at least [km] = 4000: ") and "--" not in text
    listed = app_message("no target: expected at least one of --accel-0-100-s, "
                         "--top-speed-kmh, --start-grade-percent, --grade-at-speed, --range-km",
                         SIZING_WORDS)
    assert "--" not in listed and "Top speed at least [km/h]" in listed
    assert app_message("--grade-at-speed grade = 2000: expected", SIZING_WORDS) == \
        "Grades at speed: grade = 2000: expected"


# --- 2, 3, 4, 9 in the app (AppTest) ---------------------------------------------------------

if importlib.util.find_spec("streamlit") is not None:
    from streamlit.testing.v1 import AppTest
else:  # pragma: no cover - CI installs the extra
    AppTest = None

needs_streamlit = pytest.mark.skipif(AppTest is None, reason="Streamlit is not installed")

#: A file that gives the mass and the motor's power only: the gear, the wheel radius, the torque
#: and the motor's top speed are derived.
DERIVED_TOML = b"""name = "Derived car"
mass_kg = 1900.0
[motor]
peak_power_w = 120000.0
"""


def _app():
    from tractive.app import SCRIPT

    at = AppTest.from_file(str(SCRIPT), default_timeout=180)
    at.run()
    assert not at.exception, at.exception
    return at


def _show(at, tab: str):
    at.session_state["tab"] = tab
    at.run()
    assert not at.exception, at.exception
    return at


def _metric(at, label: str) -> str:
    return next(m.value for m in at.metric if m.label == label)


@needs_streamlit
def test_app_upload_derives_what_the_file_omits_as_the_cli(tmp_path):
    from tractive.app.widgets import SLIDERS, slider_values
    from tractive.vehicle.files import resolve_vehicle

    path = tmp_path / "derived.toml"
    path.write_bytes(DERIVED_TOML)
    resolved = resolve_vehicle(path)
    car = resolved.vehicle
    assert {"drivetrain.gear_ratio", "tires.wheel_radius_m", "motor.peak_torque_nm",
            "motor.max_speed_rpm"} <= set(resolved.derived)
    at = _app()
    at.file_uploader(key="vehicle_file").set_value(("derived.toml", DERIVED_TOML,
                                                    "text/plain")).run()
    assert not at.exception, at.exception
    assert {s.key: at.slider(key=s.key).value for s in SLIDERS} == slider_values(car)
    _show(at, "Performance")
    assert float(_metric(at, "Top speed [km/h]")) == pytest.approx(
        tractive.performance(car).summary["top_speed_kmh"], abs=0.06)
    assert float(_metric(at, "0–100 km/h [s]")) == pytest.approx(
        tractive.performance(car).summary["time_0_100_kmh_s"], abs=6e-3)


@needs_streamlit
def test_app_default_torque_is_tractive_accels(cli):
    at = _show(_app(), "Dynamic equation")
    want = cli("accel", "--json").json()
    assert at.slider(key="torque").value == want["motor_torque_nm"]    # not rounded to a step
    assert float(_metric(at, "Time to 100 km/h [s]")) == pytest.approx(
        want["time_to_target_s"], abs=6e-3)
    assert not at.error


@needs_streamlit
def test_app_without_drag_shows_no_infinite_terminal_speed():
    at = _app()
    text = b'name = "No drag"\n[body]\ndrag_coefficient = 0.0\n'
    at.file_uploader(key="vehicle_file").set_value(("nodrag.toml", text, "text/plain")).run()
    _show(at, "Dynamic equation")
    assert not at.error, [e.value for e in at.error]
    assert _metric(at, "Terminal speed v_T [km/h]") == "none"
    assert any(NO_TERMINAL_SPEED in c.value for c in at.caption)
    assert not any("inf" == m.value for m in at.metric)


@needs_streamlit
def test_app_performance_error_on_level_ground_names_no_flag():
    at = _app()
    text = (b'name = "Stuck"\nmass_kg = 3000.0\n[drivetrain]\ngear_ratio = 1.0\n'
            b'[tires]\nwheel_radius_m = 0.3\n'
            b'[motor]\npeak_torque_nm = 1.0\nmax_speed_rpm = 10000.0\n')
    at.file_uploader(key="vehicle_file").set_value(("stuck.toml", text, "text/plain")).run()
    assert not at.exception, at.exception
    _show(at, "Performance")
    errors = [e.value for e in at.error]
    assert any("cannot move off" in e for e in errors), errors
    assert not any("--" in e for e in errors), errors

