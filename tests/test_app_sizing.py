"""The app's Sizing tab with Streamlit's AppTest: the numbers it shows are the library's, its
target boxes give one message for bad input, and it offers the sized vehicle file."""

from __future__ import annotations

import importlib.util
import tomllib

import pytest

from tractive.studies.sizing import SizingTargets, size_powertrain

if importlib.util.find_spec("streamlit") is None:  # pragma: no cover - CI installs the extra
    pytest.skip("Streamlit is not installed", allow_module_level=True)

from streamlit.testing.v1 import AppTest

SCRIPT = """
import matplotlib
matplotlib.use("Agg")
import streamlit as st
from tractive import load_vehicle
from tractive.app.sizing_tab import render
render(st, load_vehicle("lecture"))
"""


def _tab(**texts: str) -> AppTest:
    at = AppTest.from_string(SCRIPT, default_timeout=300)
    at.run()
    assert not at.exception, at.exception
    for key, value in texts.items():
        at.text_input(key=key).set_value(value)
    at.run()
    assert not at.exception, at.exception
    return at


def _metric(at: AppTest, label: str) -> float:
    return float(next(m.value for m in at.metric if m.label == label))


def test_sizing_tab_shows_the_library_answer_and_the_study():
    at = _tab(size_accel="", size_top="140", size_range="300", size_start="30")
    expected = size_powertrain("lecture", SizingTargets(top_speed_kmh=140.0,
                                                        start_grade_percent=30.0,
                                                        range_km=300.0, range_cycle="wltp"),
                               rtol=1e-3).summary
    assert _metric(at, "Motor peak power [kW]") == pytest.approx(
        expected["motor_peak_power_kw"], abs=0.05)
    assert _metric(at, "Usable battery [kWh]") == pytest.approx(
        expected["usable_energy_kwh"], abs=0.05)
    assert len(at.dataframe) == 2  # the targets, and the trade-off study
    table = at.dataframe[0].value
    assert list(table["target"]) == ["top_speed", "start_grade", "range"]
    assert table["met"].all()


def test_sizing_tab_bad_and_impossible_targets_give_one_message():
    at = _tab(size_accel="fast")
    assert [e.value for e in at.error] == [
        "error: 0–100 km/h = 'fast': expected a number (or nothing: no such target)"]
    at = _tab(size_start="70", size_accel="", size_top="", size_range="")
    assert len(at.error) == 1 and "Start grade at least [%] = 70" in at.error[0].value
    assert not at.metric


def test_sized_vehicle_file_downloads_and_loads():
    from tractive.studies.sizing import header_lines, vehicle_toml

    res = size_powertrain("lecture", SizingTargets(top_speed_kmh=150.0), rtol=1e-3)
    data = tomllib.loads(vehicle_toml(res.vehicle, header_lines(res)))
    assert data["drivetrain"]["gear_ratio"] == pytest.approx(res.vehicle.drivetrain.gear_ratio)


def test_the_page_has_the_sizing_tab_for_the_chosen_vehicle():
    from tractive.app import SCRIPT

    at = AppTest.from_file(str(SCRIPT), default_timeout=300)
    at.run()
    at.session_state["tab"] = "Sizing"
    at.run()
    assert not at.exception, at.exception
    # the default targets on the lecture car: 0–100 in 9 s, 150 km/h, 400 km WLTP
    expected = size_powertrain("lecture", SizingTargets(accel_0_100_s=9.0, top_speed_kmh=150.0,
                                                        range_km=400.0, range_cycle="wltp"),
                               rtol=1e-3).summary
    assert _metric(at, "Motor peak power [kW]") == pytest.approx(
        expected["motor_peak_power_kw"], abs=0.05)
    assert _metric(at, "Gear ratio") == pytest.approx(expected["gear_ratio"], abs=5e-4)

