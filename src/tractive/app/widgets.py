"""The app's vehicle sliders, without Streamlit: which parameter each one sets, in which unit.

Every slider starts at the chosen vehicle's own value (never the lecture car's), and its range
is widened to hold that value. :func:`vehicle_updates` turns the sliders' values back into the
vehicle file's dotted keys, and gives only those the user moved away from the vehicle, so an
untouched app computes exactly what the CLI computes for the same vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..units import MPS_TO_KMH
from ..vehicle.params import Vehicle

__all__ = ["SLIDERS", "SliderSpec", "app_message", "changed", "slider_range", "slider_values",
           "vehicle_updates"]


@dataclass(frozen=True)
class SliderSpec:
    """One vehicle slider.

    Attributes
    ----------
    key : str
        The Streamlit widget key.
    label : str
        The label, with the unit in brackets.
    parameter : str
        The vehicle file's dotted key it sets.
    scale : float
        Slider value = parameter value × scale (e.g. 1e-3 for W → kW).
    low, high, step : float
        The usual range and step of the slider (in the slider's unit); the range is widened to
        hold the vehicle's value.
    fmt : str
        The printf format Streamlit shows.
    road_load_replaces : bool
        True when coastdown coefficients ([road_load]) replace the parameter.
    """

    key: str
    label: str
    parameter: str
    scale: float
    low: float
    high: float
    step: float
    fmt: str = "%.2f"
    road_load_replaces: bool = False

    def value_of(self, vehicle: Vehicle) -> float:
        """The vehicle's value in the slider's unit."""
        node: object = vehicle
        for part in self.parameter.split("."):
            node = getattr(node, part)
        return _echo(float(node) * self.scale)


def _echo(value: float) -> float:
    """A unit conversion's result without its floating-point artefact (115.00000000000001 →
    115.0): rounded to 12 significant digits, far below any slider's step."""
    if value == 0.0 or not math.isfinite(value):
        return value
    return float(f"{value:.12g}")


#: The vehicle sliders, in the order the sidebar shows them.
SLIDERS: tuple[SliderSpec, ...] = (
    SliderSpec("mass", "Mass m [kg]", "mass_kg", 1.0, 500.0, 4000.0, 10.0, "%.0f"),
    SliderSpec("cd", "Drag coefficient C_D", "body.drag_coefficient", 1.0, 0.10, 0.80, 0.01,
               "%.3f", road_load_replaces=True),
    SliderSpec("area", "Frontal area A [m²]", "body.frontal_area_m2", 1.0, 1.0, 5.0, 0.05,
               "%.3f", road_load_replaces=True),
    SliderSpec("crr", "Rolling resistance μ_rr", "tires.rolling_resistance_coefficient", 1.0,
               0.002, 0.030, 0.001, "%.4f", road_load_replaces=True),
    SliderSpec("gear", "Gear ratio G", "drivetrain.gear_ratio", 1.0, 3.0, 15.0, 0.1, "%.2f"),
    SliderSpec("motor_power", "Motor peak power [kW]", "motor.peak_power_w", 1e-3, 20.0, 600.0,
               5.0, "%.1f"),
    SliderSpec("motor_torque", "Motor peak torque [N·m]", "motor.peak_torque_nm", 1.0, 50.0,
               1200.0, 5.0, "%.0f"),
    SliderSpec("battery", "Battery usable energy [kWh]", "battery.usable_energy_kwh", 1.0, 5.0,
               200.0, 0.5, "%.1f"),
    SliderSpec("wind", "Headwind [km/h] (negative: tailwind)", "environment.wind_speed_mps",
               MPS_TO_KMH, -30.0, 30.0, 1.0, "%.0f"),
)


def slider_values(vehicle: Vehicle) -> dict[str, float]:
    """Widget key → the vehicle's value in the slider's unit."""
    return {spec.key: spec.value_of(vehicle) for spec in SLIDERS}


def slider_range(spec: SliderSpec, value: float) -> tuple[float, float]:
    """The slider's range, widened to hold *value* (a vehicle beyond the usual range)."""
    return min(spec.low, value), max(spec.high, value)


def vehicle_updates(vehicle: Vehicle, values: Mapping[str, float]) -> dict[str, float]:
    """The dotted-key updates for the sliders the user moved away from *vehicle*'s values.

    Parameters
    ----------
    vehicle : Vehicle
        The chosen vehicle (preset or uploaded file).
    values : mapping
        Widget key → slider value (slider unit).

    Returns
    -------
    dict
        Dotted key → value in the vehicle file's unit; empty when nothing was moved. Sliders
        that a [road_load] section replaces are left out.
    """
    out: dict[str, float] = {}
    for spec in SLIDERS:
        if spec.key not in values:
            continue
        if spec.road_load_replaces and vehicle.road_load is not None:
            continue
        value = float(values[spec.key])
        if value != spec.value_of(vehicle):
            out[spec.parameter] = _echo(value / spec.scale)
    return out


def changed(vehicle: Vehicle, values: Mapping[str, float]) -> list[str]:
    """Human lines 'label: vehicle's value → slider value' for every moved slider."""
    lines = []
    for spec in SLIDERS:
        if spec.key in values and float(values[spec.key]) != spec.value_of(vehicle):
            lines.append(f"{spec.label}: {spec.value_of(vehicle):g} → {float(values[spec.key]):g}")
    return lines


def app_message(message: object, words: Mapping[str, str]) -> str:
    """A library message (an :class:`~tractive.errors.InputError`'s text) worded for the app:
    each of *words*' texts, the command line's flags and their advice, replaced by the app's
    (the widget's label), longest first so that a flag is not replaced inside a longer one."""
    text = str(message)
    for old in sorted(words, key=len, reverse=True):
        text = text.replace(old, words[old])
    return text
