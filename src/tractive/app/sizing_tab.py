"""The app's Sizing tab: targets in; the sized motor, gear and battery, what binds and the
trade-off studies out (``tractive size`` and ``tractive tradeoff`` in a page).

Kept apart from the page script, which only calls :func:`render` inside its tab.
"""

from __future__ import annotations

import functools
import json
from typing import Any

from ..errors import InputError
from ..vehicle.params import Vehicle, vehicle_from_dict
from .figures import show_plot
from .widgets import app_message

__all__ = ["render"]

#: The range cycles offered (what ``--range-cycle`` takes, as in ``tractive range``).
RANGE_CYCLES = ("wltp", "epa", "udds", "hwfet", "us06", "wltc_class3b")
#: Designs per trade-off study in the page.
DESIGNS = 7
#: The tab's fields by the flag of ``tractive size`` that gives the same target.
FIELD_LABELS = {
    "--accel-0-100-s": "0–100 km/h at most [s]",
    "--top-speed-kmh": "Top speed at least [km/h]",
    "--start-grade-percent": "Start grade at least [%]",
    "--grade-at-speed": "Grades at speed",
    "--range-km": "Range at least [km]",
    "--range-cycle": "Range on",
}
#: The flags in the library's messages (``--range-km 400: …``, ``--range-km = 0: …``, a list
#: of them) as the tab's fields are labelled; the pack's specific energy is the default's here
#: (no field sets it).
SIZING_WORDS = {
    **{f"{flag} = ": f"{label} = " for flag, label in FIELD_LABELS.items()},
    **{f"{flag} ": f"{label} = " for flag, label in FIELD_LABELS.items()},
    **FIELD_LABELS,
    "--grade-at-speed grade = ": "Grades at speed: grade = ",
    "--grade-at-speed speed = ": "Grades at speed: speed = ",
    " (--pack-wh-per-kg)": "",
}


def _targets(values: dict[str, Any]):
    from ..studies.sizing import SizingTargets, parse_grade_at_speed

    grades = tuple(parse_grade_at_speed(t) for t in values["grades"])
    return SizingTargets(accel_0_100_s=values["accel"], top_speed_kmh=values["top"],
                         start_grade_percent=values["start"], grades_at_speed=grades,
                         range_km=values["range"],
                         range_cycle=values["cycle"] if values["range"] is not None else None)


def _size(key: str, targets_key: str):
    from ..studies.sizing import size_powertrain

    return size_powertrain(vehicle_from_dict(json.loads(key), source="app"),
                           _targets(json.loads(targets_key)), rtol=1e-3)


def _study(key: str, kind: str):
    from ..studies.tradeoff import battery_study, default_values, gear_study, motor_study

    car = vehicle_from_dict(json.loads(key), source="app")
    if kind == "battery":
        return battery_study(car, default_values(car, "energy", DESIGNS))
    if kind == "motor":
        return motor_study(car, default_values(car, "power", DESIGNS))
    return gear_study(car, default_values(car, "gear", DESIGNS))


@functools.cache
def _cached(name: str):
    """The study functions wrapped once in Streamlit's resource cache."""
    import streamlit as st

    return st.cache_resource(max_entries=16, show_spinner=False)(
        {"size": _size, "study": _study}[name])


def _number(st, text: str, label: str, low: float, high: float) -> float | None:
    text = text.strip()
    if not text:
        return None
    try:
        value = float(text)
    except ValueError:
        st.error(f"error: {label} = {text!r}: expected a number (or nothing: no such target)")
        raise
    if not low < value <= high:
        st.error(f"error: {label} = {text}: expected a number above {low:g} and at most {high:g}")
        raise ValueError(label)
    return value


def render(st, car: Vehicle) -> None:
    """Draw the Sizing tab for *car* (the base vehicle) with Streamlit module *st*."""
    from ..studies.sizing import header_lines, vehicle_toml

    st.caption("The smallest motor (peak power and torque; the motor's maximum speed and base "
               "speed kept), gear ratio and usable battery energy (its mass growing at 160 Wh/kg "
               "of pack) that meet the targets, starting from this vehicle's body and tyres "
               "(tractive size). Leave a target empty to drop it.")
    cols = st.columns(3)
    texts = {
        "accel": cols[0].text_input("0–100 km/h at most [s]", "9", key="size_accel"),
        "top": cols[1].text_input("Top speed at least [km/h]", "150", key="size_top"),
        "start": cols[2].text_input("Start grade at least [%]", "", key="size_start"),
    }
    cols = st.columns(3)
    grade_text = cols[0].text_input("Grades at speed (PCT@KMH, comma-separated)", "",
                                    key="size_grades")
    texts["range"] = cols[1].text_input("Range at least [km]", "400", key="size_range")
    cycle = cols[2].selectbox("Range on", RANGE_CYCLES, index=0, key="size_cycle")
    try:
        values: dict[str, Any] = {
            "accel": _number(st, texts["accel"], "0–100 km/h", 0.0, 600.0),
            "top": _number(st, texts["top"], "top speed", 0.0, 1000.0),
            "start": _number(st, texts["start"], "start grade", 0.0, 1000.0),
            "range": _number(st, texts["range"], "range", 0.0, 100_000.0),
            "grades": [g.strip() for g in grade_text.split(",") if g.strip()],
            "cycle": cycle,
        }
        _targets(values)  # validates (one message naming the target)
    except InputError as exc:
        st.error(f"error: {app_message(exc, SIZING_WORDS)}")
        return
    except ValueError:
        return
    key = json.dumps(car.to_dict(), sort_keys=True)
    cached_size = _cached("size")
    try:
        with st.spinner("Sizing…"):
            result = cached_size(key, json.dumps(values, sort_keys=True))
    except InputError as exc:
        st.error(f"error: {app_message(exc, SIZING_WORDS)}")
        return
    s = result.summary
    cols = st.columns(4)
    cols[0].metric("Motor peak power [kW]", f"{s['motor_peak_power_kw']:.1f}")
    cols[1].metric("Motor peak torque [N·m]", f"{s['motor_peak_torque_nm']:.0f}")
    cols[2].metric("Gear ratio", f"{s['gear_ratio']:.3f}")
    cols[3].metric("Usable battery [kWh]", f"{s['usable_energy_kwh']:.1f}")
    b = s["binding"]
    st.caption(f"Power fixed by {b['motor_peak_power']}; torque by {b['motor_peak_torque']}; "
               f"gear by {b['gear_ratio']}; battery by {b['battery']}. Mass {s['mass_kg']:.0f} "
               f"kg ({s['battery_mass_change_kg']:+.0f} kg battery). Every target checked on "
               "the sized car with the performance and range functions:")
    st.dataframe(result.to_dataframe(), hide_index=True)
    show_plot(st, lambda axes: result.plot(ax=axes), (12, 4.8), (1, 2))
    st.download_button("Download the sized vehicle file (TOML)",
                       vehicle_toml(result.vehicle, header_lines(result)), "sized.toml",
                       "application/toml")

    st.markdown("**Trade-offs around this vehicle** (tractive tradeoff; consumption and range "
                "on WLTC class 3b)")
    kind = st.selectbox("Study", ("battery", "motor", "gear"), index=0, key="size_study")
    cached_study = _cached("study")
    try:
        with st.spinner("Running the study…"):
            study = cached_study(key, kind)
    except InputError as exc:
        st.error(f"error: {exc}")
        return
    n = len(study.panels)
    show_plot(st, lambda axes: study.plot(ax=axes), (3.4 * n + 1, 3.6), (1, n))
    st.dataframe(study.to_dataframe(), hide_index=True)
