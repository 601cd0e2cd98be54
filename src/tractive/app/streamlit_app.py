"""The interactive app (``tractive app``): the lecture's studies and after them, with sliders.

A Streamlit script: every widget change reruns it top to bottom. All physics comes from the
library (:func:`tractive.tractive_effort`, :func:`tractive.accelerate`, :func:`tractive.simulate`,
:func:`tractive.performance`, :mod:`tractive.studies.range`); this file only reads the widgets,
validates what the user typed or uploaded, and shows the results. Nothing a user does here may
raise: bad input becomes a message (``st.error``) and the app keeps serving.

The chosen vehicle (a preset or an uploaded file) sets every slider: when the vehicle changes,
the sliders are reset to its values (:mod:`tractive.app.widgets`), and an untouched slider leaves
the vehicle exactly as it is, so the numbers are those of the CLI for the same vehicle.
"""

from __future__ import annotations

import hashlib
import io
import json
import tomllib

import numpy as np
import pandas as pd
import streamlit as st

import tractive
from tractive.app.figures import show_plot
from tractive.app.sizing_tab import render as render_sizing
from tractive.app.widgets import (
    SLIDERS,
    app_message,
    changed,
    slider_range,
    slider_values,
    vehicle_updates,
)
from tractive.cycles import cycle_names, read_cycle_csv
from tractive.errors import InputError
from tractive.physics.forces import grade_angle_from_degrees
from tractive.presentation import NO_TERMINAL_SPEED
from tractive.studies.dynamics import max_constant_torque
from tractive.studies.range import cycle_range, epa_range, repeat_range, wltp_range
from tractive.units import KMH_TO_MPS, MPS_TO_KMH, WH_TO_J
from tractive.vehicle.derive import resolve
from tractive.vehicle.params import Vehicle, vehicle_from_dict

#: Largest file a user may upload [bytes] (vehicle file or cycle CSV).
MAX_UPLOAD_BYTES = 2_000_000

st.set_page_config(page_title="tractive: EV longitudinal dynamics", layout="wide")
st.title("tractive — EV longitudinal dynamics")
st.caption("NPTEL Electric Vehicles Part 1, lecture 12, and after it. Choose a vehicle, move a "
           "slider: every number and curve follows.")


def _uploaded_text(upload, what: str) -> str | None:
    """The text of an uploaded file, or None with a message shown."""
    data = upload.getvalue()
    if len(data) > MAX_UPLOAD_BYTES:
        st.error(f"error: {upload.name}: {len(data)} bytes; expected a {what} of at most "
                 f"{MAX_UPLOAD_BYTES // 1000} kB")
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        st.error(f"error: {upload.name}: not UTF-8 text; expected a {what}")
        return None


def _parse_number(text: str, label: str, low: float, high: float) -> float | None:
    """A number typed by the user, checked; None with a message when it is not usable."""
    try:
        value = float(text.strip())
    except ValueError:
        st.error(f"error: {label} = {text!r}: expected a number")
        return None
    if not np.isfinite(value) or not low <= value <= high:
        st.error(f"error: {label} = {text.strip()}: expected a number from {low:g} to {high:g}")
        return None
    return value


#: The command line's words in the library's messages, as the app's page says them: the
#: Performance tab runs on level ground, so a grade is no way out there.
PERFORMANCE_WORDS = {"; choose a gentler --grade-deg": " (on level ground); give it more motor "
                     "torque or less mass (the sidebar's sliders) or choose another vehicle"}
#: The default constant torque of the dynamic equation, as tractive accel's (from rest to this).
DEFAULT_TARGET_KMH = 100.0


def _vehicle_key(car: Vehicle) -> str:
    """The vehicle as a JSON string: the cache key of the studies below."""
    return json.dumps(car.to_dict(), sort_keys=True)


@st.cache_resource(max_entries=64, show_spinner=False)
def _performance(key: str):
    return tractive.performance(vehicle_from_dict(json.loads(key), source="app"))


@st.cache_resource(max_entries=64, show_spinner=False)
def _epa(key: str):
    return epa_range(vehicle_from_dict(json.loads(key), source="app"))


@st.cache_resource(max_entries=64, show_spinner=False)
def _wltp(key: str):
    return wltp_range(vehicle_from_dict(json.loads(key), source="app"))


def _fmt(value, digits: int = 1, unit: str = "") -> str:
    if value is None:
        return "not reached"
    return f"{value:.{digits}f}" + (f" {unit}" if unit else "")


# --- the vehicle -------------------------------------------------------------------------------
with st.sidebar:
    st.header("Vehicle")
    preset = st.selectbox("Preset", tractive.preset_names(), index=0, key="preset")
    upload = st.file_uploader("…or a vehicle file (TOML)", type=["toml"], key="vehicle_file")
    base = tractive.load_vehicle(preset)
    vehicle_id = f"preset:{preset}"
    if upload is not None:
        text = _uploaded_text(upload, "TOML vehicle file")
        if text is not None:
            try:   # as the CLI reads a file: what it omits of the powertrain derived from it
                base = resolve(tomllib.loads(text.removeprefix("\ufeff")),
                               source=upload.name).vehicle
            except tomllib.TOMLDecodeError as exc:
                st.error(f"error: {upload.name}: malformed TOML ({exc}); showing {preset}")
            except RecursionError:
                st.error(f"error: {upload.name}: malformed TOML (nested too deeply); showing "
                         f"{preset}")
            except InputError as exc:
                st.error(f"error: {exc}; showing {preset}")
            else:
                digest = hashlib.sha256(text.encode()).hexdigest()[:16]
                vehicle_id = f"file:{upload.name}:{digest}"
                st.success(f"loaded {upload.name}: {base.name}")

    # a new vehicle resets every slider to its values (before the sliders are drawn)
    if st.session_state.get("_vehicle_id") != vehicle_id:
        st.session_state.update(slider_values(base))
        st.session_state["torque"] = None           # recomputed below from the new motor
        st.session_state["_vehicle_id"] = vehicle_id

    def _reset() -> None:
        st.session_state.update(slider_values(base))

    st.header("Parameters")
    st.caption(f"Sliders start at **{base.name}**'s values.")
    values = {}
    for spec in SLIDERS:
        start = slider_values(base)[spec.key]
        low, high = slider_range(spec, start)
        disabled = spec.road_load_replaces and base.road_load is not None
        values[spec.key] = st.slider(spec.label, low, high, step=spec.step, format=spec.fmt,
                                     key=spec.key, disabled=disabled)
    grade_deg = st.slider("Grade θ [°]", -10.0, 10.0, 0.0, 0.5, key="grade")
    st.button("Reset the sliders to this vehicle", on_click=_reset)

updates = vehicle_updates(base, values)
try:
    car = base.with_updates(updates) if updates else base
except InputError as exc:
    st.error(f"error: {exc}; showing {base.name} unchanged")
    car = base
moved = changed(base, values)
with st.sidebar:
    if base.road_load is not None:
        st.info("This vehicle gives coastdown coefficients ([road_load]); they replace C_D·A and "
                "μ_rr, so those sliders are off.")
    if moved:
        st.caption("Changed from the vehicle: " + "; ".join(moved))
    # default: tractive accel's, the largest constant torque the motor's envelope, the
    # battery's power and the tyres' grip hold from rest to 100 km/h on level ground, exactly
    # (not rounded to the slider's step: the numbers are the CLI's)
    try:
        default_torque = float(tractive.accelerate(
            car, target_mps=DEFAULT_TARGET_KMH * KMH_TO_MPS).summary["motor_torque_nm"])
    except InputError:   # no constant torque gets there: the envelope's, and the tab says why
        default_torque = float(max_constant_torque(car, DEFAULT_TARGET_KMH * KMH_TO_MPS))
    lowest = min(5.0, default_torque) if default_torque > 0.0 else 5.0
    default_torque = max(lowest, default_torque)
    if st.session_state.get("torque") is None:
        st.session_state["torque"] = default_torque
    torque = st.slider("Motor torque T_M [N·m] (constant, for the dynamic equation)", lowest,
                       max(2000.0, default_torque), step=5.0, format="%.1f", key="torque")
    st.caption(f"Default {default_torque:.4g} N·m: the largest constant torque the motor, the "
               f"battery and the tyres hold from rest to {DEFAULT_TARGET_KMH:g} km/h (tractive "
               "accel's).")

theta = float(grade_angle_from_degrees(grade_deg))
wind_kmh = car.environment.wind_speed_mps * MPS_TO_KMH
st.subheader(car.name + (" (modified)" if moved else ""))

# the headline numbers, above the tabs so that they show whichever tab is open
at100 = tractive.tractive_effort(car, np.array([100.0 * KMH_TO_MPS]), theta)
cols = st.columns(4)
cols[0].metric("P_AD at 100 km/h [kW]", f"{at100.power_w(at100.force_aero_n)[0] / 1000:.3f}")
cols[1].metric("P_RR at 100 km/h [kW]", f"{at100.power_w(at100.force_rolling_n)[0] / 1000:.3f}")
cols[2].metric("P_G at 100 km/h [kW]", f"{at100.power_w(at100.force_grade_n)[0] / 1000:.3f}")
cols[3].metric("P_TE at 100 km/h [kW]", f"{at100.power_w(at100.force_total_n)[0] / 1000:.3f}")

#: The tabs; only the open one runs (on_change="rerun"), so a slider move costs one study.
TABS = ("Power against speed", "Dynamic equation", "Drive cycle: energy and range",
        "Performance", "Range", "Compare vehicles", "Sizing")
effort_tab, accel_tab, cycle_tab, perf_tab, range_tab, compare_tab, sizing_tab = st.tabs(
    TABS, key="tab", on_change="rerun")
speeds = tractive.speed_grid(120.0, 1.0) * KMH_TO_MPS

# --- the lecture's power-against-speed study ---------------------------------------------------
with effort_tab:
    if effort_tab.open:
        study = tractive.tractive_effort(car, speeds, theta)
        if car.road_load is None:
            aero = f"C_D = {car.body.drag_coefficient:g}, A = {car.body.frontal_area_m2:g} m²"
        else:
            aero = "coastdown coefficients"

        def draw_effort(ax) -> None:
            study.plot(ax=ax)
            ax.set_title(f"{car.name}: θ = {grade_deg:g}°, wind {wind_kmh:g} km/h, {aero}",
                         fontsize=9)

        show_plot(st, draw_effort, (8, 4), layout=True)
        st.download_button("Download the curves (CSV)", study.to_dataframe().to_csv(index=False),
                           "tractive_effort.csv", "text/csv")

# --- the dynamic equation ----------------------------------------------------------------------
with accel_tab:
    if accel_tab.open:
        target_text = st.text_input("Target speed [km/h]", "100", key="target")
        target = _parse_number(target_text, "target speed", 1.0, 500.0)
        if target is not None:
            try:
                run = tractive.accelerate(car, motor_torque_nm=torque,
                                          target_mps=target * KMH_TO_MPS, grade_rad=theta)
            except InputError as exc:
                st.error(f"error: {exc}")
            else:
                s = run.summary
                cols = st.columns(4)
                v_t = s["terminal_speed_mps"] * MPS_TO_KMH
                cols[0].metric("Terminal speed v_T [km/h]",
                               f"{v_t:.1f}" if np.isfinite(v_t) else "none")
                cols[1].metric(f"Time to {target:g} km/h [s]", f"{s['time_to_target_s']:.2f}")
                cols[2].metric("Distance [m]", f"{s['distance_to_target_m']:.1f}")
                cols[3].metric("Energy at the motor [kJ]", f"{s['energy_motor_j'] / 1000:.1f}")
                st.caption(f"K1 = {s['k1_per_m']:.4g} 1/m, K2 = {s['k2_mps2']:.4g} m/s²; "
                           "v(t) = v_T·tanh(K1·v_T·t) (lecture 12, \"Dynamic Equation\"). v_T "
                           "is where this constant torque balances drag: it ignores the motor's "
                           "power and speed limits, so it can exceed the top speed of the "
                           "Performance tab." + ("" if np.isfinite(v_t) else
                                                 f" Here v_T: {NO_TERMINAL_SPEED}."))
                show_plot(st, lambda axes: run.plot(ax=axes), (8, 7), (3, 1), layout=True,
                          sharex=True)
                st.download_button("Download the run (CSV)", run.to_dataframe().to_csv(index=False),
                                   "tractive_accel.csv", "text/csv")

# --- performance -------------------------------------------------------------------------------
with perf_tab:
    if perf_tab.open:
        try:
            perf = _performance(_vehicle_key(car))
        except InputError as exc:
            st.error(f"error: {app_message(exc, PERFORMANCE_WORDS)}")
        else:
            p = perf.summary
            cols = st.columns(4)
            cols[0].metric("0–100 km/h [s]", _fmt(p["time_0_100_kmh_s"], 2))
            cols[1].metric("Top speed [km/h]", _fmt(p["top_speed_kmh"], 1))
            cols[2].metric("Steepest start grade [%]", _fmt(p["max_start_grade_percent"], 1))
            cols[3].metric("0–60 mph [s]", _fmt(p["time_0_60_mph_s"], 2))
            st.caption(f"Top speed limited by {p['top_speed_limited_by']}; start grade limited by "
                       f"{p['start_grade_limited_by']}; on level ground in still air "
                       "(tractive performance gives the same numbers).")
            show_plot(st, lambda axes: perf.plot(ax=axes), (12, 4.8), (1, 2))

# --- range -------------------------------------------------------------------------------------
with range_tab:
    if range_tab.open:
        try:
            epa, wltp = _epa(_vehicle_key(car)), _wltp(_vehicle_key(car))
        except InputError as exc:
            st.error(f"error: {exc}")
        else:
            e, w = epa.summary, wltp.summary
            cols = st.columns(4)
            cols[0].metric("EPA label range [km]", f"{e['range_epa_label_km']:.0f}")
            cols[1].metric("EPA combined, unadjusted [km]",
                           f"{e['range_epa_combined_unadjusted_km']:.0f}")
            cols[2].metric("WLTP range [km]", f"{w['range_wltp_km']:.0f}")
            cols[3].metric("EPA label [MPGe]", f"{e['fuel_economy_epa_label_mpge']:.0f}")
            st.caption(f"On {car.battery.usable_energy_kwh:g} kWh usable (tractive range gives the "
                       "same numbers).")
            repeat_name = st.selectbox("Cycle driven over and over", cycle_names(),
                                       index=cycle_names().index("udds"), key="repeat_cycle")
            try:
                rep = repeat_range(car, repeat_name)
            except InputError as exc:
                st.error(f"error: {exc}")
            else:
                r = rep.summary
                st.metric(f"Range repeating {repeat_name} [km]", f"{r['range_repeat_km']:.0f}")
                st.caption(f"{r['repeat_cycles_driven']:.1f} cycles until the SOC reaches soc_min; "
                           f"{r['range_repeat_difference_percent']:+.2f} % against the division.")

                def draw_range(axes) -> None:
                    epa.plot(ax=axes[0])
                    rep.plot(ax=axes[1])

                show_plot(st, draw_range, (12, 3.6), (1, 2), layout=True)

# --- a drive cycle -----------------------------------------------------------------------------
with cycle_tab:
    if cycle_tab.open:
        name = st.selectbox("Cycle", cycle_names(), index=cycle_names().index("udds"),
                            key="cycle")
        cycle_upload = st.file_uploader(
            "…or your own cycle (CSV: time_s and speed_mps, speed_kmh or speed_mph; optional grade "
            "or elevation_m)", type=["csv", "txt"], key="cycle_file")
        cycle = tractive.load_cycle(name)
        if cycle_upload is not None:
            text = _uploaded_text(cycle_upload, "CSV drive cycle")
            cycle = None
            if text is not None:
                try:
                    cycle = read_cycle_csv(cycle_upload.name, text=text)
                    st.success(f"loaded {cycle_upload.name}: {len(cycle)} samples, "
                               f"{cycle.total_distance_m / 1000:.2f} km")
                except InputError as exc:
                    st.error(f"error: {exc}")
        if cycle is not None:
            try:
                ranged = cycle_range(car, cycle)
            except InputError as exc:
                st.error(f"error: {exc}")
            else:
                r = ranged.summary
                result = ranged.cycles[cycle.name]
                s = result.summary
                cols = st.columns(4)
                cols[0].metric("Consumption, battery [Wh/km]",
                               f"{r['consumption_battery_wh_per_km']:.1f}")
                cols[1].metric("Consumption, grid [Wh/km]",
                               f"{r['consumption_grid_wh_per_km']:.1f}")
                cols[2].metric("Range on this cycle [km]", f"{r['range_km']:.0f}")
                cols[3].metric("Trace met", "yes" if s["trace_met"] else "no")
                st.caption(f"Battery energy {s['energy_battery_j'] / WH_TO_J / 1000:.3f} kWh over "
                           f"{s['distance_m'] / 1000:.2f} km; range = usable energy "
                           f"({car.battery.usable_energy_kwh:g} kWh) / battery consumption "
                           "(tractive.studies.range.cycle_range).")
                show_plot(st, lambda axes: result.plot(ax=axes), (10, 6.5), (2, 2))
                buf = io.StringIO()
                result.to_dataframe().to_csv(buf, index=False)
                st.download_button("Download the time series (CSV)", buf.getvalue(),
                                   f"tractive_{cycle.name}.csv", "text/csv")

# --- side by side ------------------------------------------------------------------------------
with compare_tab:
    if compare_tab.open:
        from tractive.studies.compare import comparison_rows, headline_numbers

        others = st.multiselect("Compare this vehicle with", tractive.preset_names(),
                                key="compare_with")
        if not others:
            st.caption("Choose one or more presets: their numbers sit next to this vehicle's, with "
                       "the differences.")
        else:
            cars = [car, *(tractive.load_vehicle(n) for n in others)]
            try:
                numbers = [headline_numbers(c, performance=_performance(_vehicle_key(c)),
                                            epa=_epa(_vehicle_key(c)), wltp=_wltp(_vehicle_key(c)))
                           for c in cars]
            except InputError as exc:
                st.error(f"error: {app_message(exc, PERFORMANCE_WORDS)}")
            else:
                names = [c.name for c in cars]
                header, *body = comparison_rows(names, numbers)
                st.dataframe(pd.DataFrame(body, columns=header), hide_index=True)
                curves = []
                for c in cars:
                    eff = tractive.tractive_effort(c, speeds, theta)
                    diagram = _performance(_vehicle_key(c)).diagram()
                    curves.append((c.name, eff.power_w(eff.force_total_n) / 1000,
                                   diagram["speed_kmh"], diagram["force_max_n"] / 1000))

                def draw_compare(axes) -> None:
                    for i, (label, power_kw, diagram_kmh, force_kn) in enumerate(curves):
                        axes[0].plot(speeds * MPS_TO_KMH, power_kw, color=f"C{i}", label=label)
                        axes[1].plot(diagram_kmh, force_kn, color=f"C{i}", label=label)
                    axes[0].set(xlabel="Speed [km/h]", ylabel="P_TE [kW]",
                                title="Road-load power at steady speed")
                    axes[1].set(xlabel="Speed [km/h]", ylabel="Force [kN]",
                                title="Most force at the wheels")
                    for a in axes:
                        a.grid(True, alpha=0.3)
                        a.legend(fontsize=8, frameon=False)

                show_plot(st, draw_compare, (12, 4.2), (1, 2), layout=True)

# --- sizing: the motor, gear and battery for targets, and the trade-offs (tractive.app.sizing_tab)
with sizing_tab:
    if sizing_tab.open:
        render_sizing(st, car)
