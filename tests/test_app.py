"""The app's every widget path, with Streamlit's AppTest (no browser, no server).

The numbers the page shows are checked against the library's own for the same vehicle, so the
app can never again show the lecture car's numbers under another vehicle's name.
"""

from __future__ import annotations

import functools
import importlib.util
import math

import numpy as np
import pytest

import tractive
from tractive.app import SCRIPT
from tractive.app.widgets import SLIDERS, slider_values, vehicle_updates
from tractive.studies.range import cycle_range, epa_range
from tractive.units import KMH_TO_MPS
from tractive.vehicle.derive import resolve

if importlib.util.find_spec("streamlit") is None:  # pragma: no cover - CI installs the extra
    pytest.skip("Streamlit is not installed", allow_module_level=True)

from streamlit.testing.v1 import AppTest

SUV_TOML = b"""
name = "My e-SUV"
mass_kg = 2300.0
[body]
drag_coefficient = 0.34
frontal_area_m2 = 2.9
[tires]
rolling_resistance_coefficient = 0.011
[drivetrain]
gear_ratio = 9.7
[motor]
peak_power_w = 150000.0
peak_torque_nm = 350.0
[battery]
usable_energy_kwh = 77.0
"""


def _app() -> AppTest:
    at = AppTest.from_file(str(SCRIPT), default_timeout=180)
    at.run()
    assert not at.exception, at.exception
    return at


def show(at: AppTest, tab: str) -> AppTest:
    """Open a tab (only the open tab runs: st.tabs(on_change="rerun"))."""
    if "tab" in at.session_state and at.session_state["tab"] == tab:
        return at
    at.session_state["tab"] = tab
    at.run()
    assert not at.exception, at.exception
    return at


def metric(at: AppTest, label: str) -> float:
    for m in at.metric:
        if m.label == label:
            return float(m.value)
    raise AssertionError(f"no metric {label!r}: {[m.label for m in at.metric]}")


def sliders(at: AppTest) -> dict[str, float]:
    return {spec.key: at.slider(key=spec.key).value for spec in SLIDERS}


def _power_at_100_kw(car, term: str) -> float:
    e = tractive.tractive_effort(car, np.array([100.0 * KMH_TO_MPS]), 0.0)
    return float(e.power_w(getattr(e, term))[0]) / 1000


def p_ad_kw(car) -> float:
    return _power_at_100_kw(car, "force_aero_n")


def p_te_kw(car) -> float:
    return _power_at_100_kw(car, "force_total_n")


@functools.cache
def _udds(car) -> float:
    return cycle_range(car, "udds").summary["consumption_battery_wh_per_km"]


@functools.cache
def _ranges(car) -> tuple[float, float]:
    return (epa_range(car).summary["range_epa_label_km"],
            tractive.wltp_range(car).summary["range_wltp_km"])


@functools.cache
def _top_speed(car) -> float:
    return tractive.performance(car).summary["top_speed_kmh"]


def assert_numbers_are_of(at: AppTest, car, tabs=("cycle", "range", "performance")) -> None:
    """The headline numbers of each tab are the library's for *car* (to the digits shown)."""
    assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(p_ad_kw(car), abs=6e-4)
    if "cycle" in tabs:
        show(at, "Drive cycle: energy and range")
        assert metric(at, "Consumption, battery [Wh/km]") == pytest.approx(_udds(car), abs=0.06)
    if "range" in tabs:
        show(at, "Range")
        epa_label, wltp = _ranges(car)
        assert metric(at, "EPA label range [km]") == pytest.approx(epa_label, abs=0.6)
        assert metric(at, "WLTP range [km]") == pytest.approx(wltp, abs=0.6)
    if "performance" in tabs:
        show(at, "Performance")
        assert metric(at, "Top speed [km/h]") == pytest.approx(_top_speed(car), abs=0.06)


def test_untouched_app_shows_the_lecture_car():
    at = _app()
    car = tractive.load_vehicle(None)
    assert at.selectbox(key="preset").value == "lecture"
    assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(7.662, abs=1e-3)  # ½ρC_DAv³
    assert sliders(at) == slider_values(car)
    assert_numbers_are_of(at, car)
    assert not at.error


def test_every_preset_sets_every_slider_and_every_number():
    at = _app()
    tabs = ("cycle", "range", "performance")
    for i, name in enumerate([*tractive.preset_names()[1:], "lecture"]):
        at.selectbox(key="preset").select(name).run()
        assert not at.exception, at.exception
        car = tractive.load_vehicle(name)
        assert sliders(at) == slider_values(car), name
        assert any(car.name in c.value for c in at.sidebar.caption)   # the sliders say whose
        assert_numbers_are_of(at, car, tabs=(tabs[i % 3],))           # each tab, in turn
    tesla = tractive.load_vehicle("tesla_model3_rwd_2022")
    # the preset's air density is SAE J2263's reference 98.21 kPa, 20 °C: 1.167 kg/m³
    assert p_ad_kw(tesla) == pytest.approx(0.5 * 1.167 * 0.23 * 2.22 * (100 / 3.6) ** 3 / 1000)


def test_a_new_vehicle_resets_the_moved_sliders():
    at = _app()
    at.slider(key="cd").set_value(0.40).run()
    at.slider(key="mass").set_value(2000.0).run()
    assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(7.662 * 0.40 / 0.26, abs=1e-3)
    assert any("Changed from the vehicle" in c.value for c in at.sidebar.caption)
    at.selectbox(key="preset").select("nissan_leaf_2016").run()
    leaf = tractive.load_vehicle("nissan_leaf_2016")
    assert sliders(at) == slider_values(leaf)
    assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(p_ad_kw(leaf), abs=6e-4)
    assert not any("Changed from the vehicle" in c.value for c in at.sidebar.caption)


def test_the_reset_button_restores_the_vehicle():
    at = _app()
    at.slider(key="motor_power").set_value(200.0).run()
    at.slider(key="battery").set_value(80.0).run()
    assert sliders(at) != slider_values(tractive.load_vehicle(None))
    at.button[0].click().run()
    assert sliders(at) == slider_values(tractive.load_vehicle(None))


def test_an_uploaded_vehicle_file_sets_every_widget_and_number():
    at = _app()
    at.file_uploader(key="vehicle_file").set_value(("suv.toml", SUV_TOML, "text/plain")).run()
    assert not at.exception, at.exception
    # resolved as the CLI resolves a file: what it omits is derived
    suv = resolve(__import__("tomllib").loads(SUV_TOML.decode()), source="suv.toml").vehicle
    assert any("My e-SUV" in s.value for s in at.success)
    values = sliders(at)
    assert values == slider_values(suv)
    assert values["mass"] == 2300.0 and values["cd"] == 0.34 and values["motor_power"] == 150.0
    assert_numbers_are_of(at, suv)
    # the CLI's number for the same file (tractive cycle --model backward), not the lecture car's
    show(at, "Drive cycle: energy and range")
    assert metric(at, "Consumption, battery [Wh/km]") == pytest.approx(
        tractive.simulate(suv, "udds").summary["consumption_battery_wh_per_km"], abs=0.06)
    # removing the file goes back to the preset, sliders and all
    at.file_uploader(key="vehicle_file").set_value(None).run()
    assert sliders(at) == slider_values(tractive.load_vehicle("lecture"))


def test_a_bad_vehicle_file_gives_a_message_and_keeps_the_preset():
    at = _app()
    for content, fragment in [(b"mass_kg = [1, 2", "malformed TOML"),
                              (b"mass_kg = -5.0\n", "mass_kg"),
                              (b"\xff\xfe\x00", "not UTF-8")]:
        at.file_uploader(key="vehicle_file").set_value(("bad.toml", content, "text/plain")).run()
        assert not at.exception, at.exception
        errors = [e.value for e in at.error]
        assert any(e.startswith("error:") and "bad.toml" in e and fragment in e
                   for e in errors), errors
        assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(7.662, abs=1e-3)
        assert sliders(at) == slider_values(tractive.load_vehicle(None))


def test_road_load_vehicle_turns_off_the_sliders_it_replaces():
    text = b'name = "Coasted"\n[road_load]\na_n = 150.0\nb_n_per_mps = 0.0\nc_n_per_mps2 = 0.36\n'
    at = _app()
    at.file_uploader(key="vehicle_file").set_value(("coast.toml", text, "text/plain")).run()
    assert not at.exception, at.exception
    for key in ("cd", "area", "crr"):
        assert at.slider(key=key).disabled
    assert not at.slider(key="mass").disabled
    assert any("[road_load]" in i.value for i in at.info)
    # F_AD = c·v² at 100 km/h: P_AD = c·v³
    assert metric(at, "P_AD at 100 km/h [kW]") == pytest.approx(0.36 * (100 / 3.6) ** 3 / 1000,
                                                               abs=6e-4)


def test_each_slider_sets_its_parameter():
    # moved on the tab with nothing to draw until a vehicle is chosen: each move reruns the
    # script for the headline numbers only; the drive cycle follows once, with every slider moved
    at = show(_app(), "Compare vehicles")
    base = tractive.load_vehicle(None)
    moved = {}
    for spec in SLIDERS:
        if spec.key == "battery":
            continue                         # the range test below moves it
        start = slider_values(base)[spec.key]
        new = start + 5 * spec.step if start + 5 * spec.step <= spec.high else start - 5 * spec.step
        at.slider(key=spec.key).set_value(new).run()
        assert not at.exception, at.exception
        updates = vehicle_updates(base, {spec.key: new})
        assert list(updates) == [spec.parameter]
        assert updates[spec.parameter] == pytest.approx(new / spec.scale, rel=1e-12)
        moved[spec.key] = new
        assert {k: sliders(at)[k] for k in moved} == moved    # each moved one keeps its value
        # every slider moved so far, together
        car = base.with_updates(vehicle_updates(base, sliders(at)))
        assert_numbers_are_of(at, car, tabs=())
        assert metric(at, "P_TE at 100 km/h [kW]") == pytest.approx(p_te_kw(car), abs=6e-4)
    assert_numbers_are_of(at, car, tabs=("cycle",))


def test_battery_slider_sets_the_range():
    at = show(_app(), "Range")
    before = metric(at, "EPA label range [km]")
    at.slider(key="battery").set_value(75.0).run()
    car = tractive.load_vehicle(None).with_updates({"battery.usable_energy_kwh": 75.0})
    assert_numbers_are_of(at, car, tabs=("range",))
    # range = usable energy / consumption: 1.5 × the energy, a little more than 1.5 × the range
    # (the bigger pack's lower resistance loses less)
    assert 1.5 * before - 1 <= metric(at, "EPA label range [km]") <= 1.52 * before


def test_grade_and_constant_torque_sliders():
    at = _app()
    at.slider(key="grade").set_value(3.0).run()
    car = tractive.load_vehicle(None)
    # P_G = m·g·sin θ·v at 100 km/h
    assert metric(at, "P_G at 100 km/h [kW]") == pytest.approx(
        1500 * 9.81 * math.sin(math.radians(3.0)) * 100 / 3.6 / 1000, abs=6e-4)
    at.slider(key="grade").set_value(0.0).run()
    show(at, "Dynamic equation")
    at.slider(key="torque").set_value(120.0).run()
    run = tractive.accelerate(car, motor_torque_nm=120.0, target_mps=100 * KMH_TO_MPS)
    assert metric(at, "Time to 100 km/h [s]") == pytest.approx(run.summary["time_to_target_s"],
                                                               abs=6e-3)


def test_bad_target_speed_gives_a_message():
    at = show(_app(), "Dynamic equation")
    for typed in ["", "-5", "1e9", "fast"]:
        at.text_input(key="target").input(typed).run()
        assert not at.exception
        assert any("target speed" in e.value and "expected a number" in e.value
                   for e in at.error), typed


def test_cycle_choice_and_repeat_range_follow_the_selection():
    at = show(_app(), "Drive cycle: energy and range")
    car = tractive.load_vehicle(None)
    at.selectbox(key="cycle").select("hwfet").run()
    assert metric(at, "Consumption, battery [Wh/km]") == pytest.approx(
        cycle_range(car, "hwfet").summary["consumption_battery_wh_per_km"], abs=0.06)
    show(at, "Range")
    at.selectbox(key="repeat_cycle").select("hwfet").run()
    assert metric(at, "Range repeating hwfet [km]") == pytest.approx(
        tractive.repeat_range(car, "hwfet").summary["range_repeat_km"], abs=0.6)


def test_compare_tab_lines_vehicles_up_with_differences():
    at = show(_app(), "Compare vehicles")
    at.multiselect(key="compare_with").select("tesla_model3_rwd_2022").run()
    assert not at.exception, at.exception
    frame = at.dataframe[0].value
    lecture, tesla = tractive.load_vehicle(None), tractive.load_vehicle("tesla_model3_rwd_2022")
    assert list(frame.columns) == ["quantity", lecture.name, tesla.name,
                                   f"{tesla.name} − {lecture.name}"]
    row = frame[frame["quantity"] == "P_AD at 100 km/h [kW]"].iloc[0]
    assert float(row[lecture.name]) == pytest.approx(p_ad_kw(lecture), abs=6e-4)
    assert float(row[tesla.name]) == pytest.approx(p_ad_kw(tesla), abs=6e-4)
    assert float(row.iloc[3]) == pytest.approx(p_ad_kw(tesla) - p_ad_kw(lecture), abs=1.2e-3)
