"""How numbers and names are shown to a human: labels with units, sensible digits, no ``-0``.

The JSON keys stay as they are (SI, unit suffixes); tables in the report, the app and the CLI show
:func:`describe_key`'s label and :func:`format_number`'s digits instead. A number the user gave
(a vehicle parameter) is shown by :func:`format_echo`, which only drops a conversion's
floating-point artefact (115.00000000000001 → 115), never a digit the user typed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .units import KWH_TO_J

__all__ = ["NO_TERMINAL_SPEED", "describe_key", "echo", "format_echo", "format_number", "scaled"]

#: What a table shows for the terminal speed v_T = √(K2/K1) of a car without drag (K1 = 0: C_D
#: or the road load's c zero), where the value is infinite.
NO_TERMINAL_SPEED = "none (no drag: the speed grows without bound)"

#: Key suffix → (unit shown, factor from the key's unit to the unit shown). Longest first.
_SUFFIXES: tuple[tuple[str, str, float], ...] = (
    ("_kwh_per_100mi", "kWh/100 mi", 1.0),
    ("_j_per_mol", "J/mol", 1.0),
    ("_wh_per_km", "Wh/km", 1.0),
    ("_kg_per_m3", "kg/m³", 1.0),
    ("_kg_per_s", "kg/s", 1.0),
    ("_w_per_m2", "W/m²", 1.0),
    ("_w_per_k", "W/K", 1.0),
    ("_j_per_k", "J/K", 1.0),
    ("_w_per_nm", "W/(N·m)", 1.0),
    ("_n_per_mps2", "N/(m/s)²", 1.0),
    ("_n_per_mps", "N/(m/s)", 1.0),
    ("_percent", "%", 1.0),
    ("_per_m", "1/m", 1.0),
    ("_kgm2", "kg·m²", 1.0),
    ("_mpge", "MPGe", 1.0),
    ("_mps2", "m/s²", 1.0),
    ("_kmh", "km/h", 1.0),
    ("_kwh", "kWh", 1.0),
    ("_rpm", "rpm", 1.0),
    ("_ohm", "Ω", 1.0),
    ("_pa", "Pa", 1.0),
    ("_mps", "m/s", 1.0),
    ("_deg", "°", 1.0),
    ("_m2", "m²", 1.0),
    ("_kg", "kg", 1.0),
    ("_nm", "N·m", 1.0),
    ("_km", "km", 1.0),
    ("_mi", "mi", 1.0),
    ("_j", "kWh", 1.0 / KWH_TO_J),
    ("_w", "kW", 1e-3),
    ("_n", "N", 1.0),
    ("_s", "s", 1.0),
    ("_m", "m", 1.0),
    ("_v", "V", 1.0),
    ("_c", "°C", 1.0),
)

#: Labels that read better than the generic one (key without its section → label).
_LABELS: dict[str, str] = {
    "mass_kg": "test mass",
    "drag_coefficient": "drag coefficient C_D",
    "frontal_area_m2": "frontal area A",
    "rolling_resistance_coefficient": "rolling resistance coefficient μ_rr",
    "gear_ratio": "gear ratio G",
    "gear_efficiency": "gear efficiency η_g",
    "k1_per_m": "K1 = ½ρC_DA/m_eq",
    "k2_mps2": "K2 = (F_TE − F_RR − F_G)/m_eq",
    "equivalent_mass_kg": "equivalent mass m_eq",
    "tractive_force_n": "tractive force F_TE",
    "motor_torque_nm": "motor torque T_M",
    "terminal_speed_mps": "terminal speed v_T",
    "time_to_target_s": "time to the target speed",
    "distance_to_target_m": "distance to the target speed",
    "terminal_power_w": "power at v_T",
    "energy_wheel_j": "energy at the wheels ΔE_TE",
    "energy_motor_j": "energy at the motor ΔE_M",
    "time_0_100_kmh_s": "0–100 km/h",
    "time_0_60_mph_s": "0–60 mph",
    "time_80_120_kmh_s": "80–120 km/h",
    "quarter_mile_s": "quarter mile",
    "quarter_mile_trap_speed_kmh": "quarter-mile trap speed",
    "max_start_grade_percent": "steepest start grade",
    "max_start_grade_deg": "steepest start grade",
    "motor_speed_limited_top_speed_kmh": "speed at the motor's top speed",
    "max_grade_at_speed_percent": "steepest grade at the climb speed",
    "speed_on_hold_grade_kmh": "speed held on the hold grade",
    "force_at_standstill_n": "force at the wheels at standstill",
    "traction_limited_up_to_kmh": "traction-limited up to",
    "usable_energy_kwh": "usable battery energy",
    "fuel_economy_epa_label_mpge": "EPA label fuel economy",
    "fuel_economy_epa_combined_unadjusted_mpge": "EPA combined fuel economy, unadjusted",
    "range_epa_label_km": "EPA label range",
    "range_epa_label_mi": "EPA label range",
    "range_wltp_km": "WLTP range",
    "range_repeat_km": "range, cycle repeated to soc_min",
    "range_repeat_simple_km": "range, by division",
    "repeat_cycles_driven": "cycles driven",
    "energy_battery_j": "battery energy (net)",
    "energy_grid_j": "grid energy (charger losses included)",
    "regen_recovered_j": "regenerated into the battery",
    # vehicle-file keys whose generic label would read badly (abbreviations, a unit as a word)
    "cg_height_m": "height of the centre of gravity",
    "soc_min": "SOC min",
    "soc_max": "SOC max",
    "initial_soc": "initial SOC",
    "ptc_efficiency": "PTC heater efficiency",
    "heat_pump_carnot_fraction": "heat pump's share of the Carnot COP",
    "cooling_carnot_fraction": "air conditioner's share of the Carnot COP",
    "max_charge_c_rate": "max charge rate [1/h]",
}


def describe_key(key: str, convert: bool = True) -> tuple[str, float]:
    """A JSON or vehicle-file key as a label with its unit, and the factor to that unit.

    With *convert* false the unit is the key's own (``_w`` stays W, ``_j`` J): for numbers the
    user gave, shown as given.

    >>> describe_key("body.frontal_area_m2")
    ('frontal area A [m²]', 1.0)
    >>> describe_key("energy_aero_j")[0]
    'energy aero [kWh]'
    """
    leaf = key.rsplit(".", 1)[-1]
    unit, factor, stem = "", 1.0, leaf
    for suffix, shown, scale in _SUFFIXES:
        if leaf.endswith(suffix) and len(leaf) > len(suffix):
            unit, factor, stem = shown, scale, leaf[: -len(suffix)]
            if not convert and scale != 1.0:
                unit, factor = {"_w": "W", "_j": "J"}[suffix], 1.0
            break
    label = _LABELS.get(leaf, stem.replace("_", " "))
    return (f"{label} [{unit}]" if unit else label), factor


def scaled(key: str, value: Any) -> Any:
    """*value* of *key* in the unit :func:`describe_key` shows (non-numbers unchanged)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        return value
    return float(value) * describe_key(key)[1]


def _no_negative_zero(text: str) -> str:
    if text.startswith("-") and not any(c in "123456789" for c in text):
        return text[1:]
    return text


def format_number(value: Any, digits: int | None = None) -> str:
    """A result for a table: *digits* decimals, or four significant digits when None; never an
    exponent for an ordinary magnitude, never ``-0``; None and non-finite as a dash, booleans as
    yes/no, strings as they are."""
    if value is None:
        return "—"
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    value = float(value)
    if not math.isfinite(value):
        return "—"
    if digits is None:
        if value == 0.0:
            return "0"
        magnitude = math.floor(math.log10(abs(value)))
        if magnitude < -4 or magnitude > 12:
            return _no_negative_zero(f"{value:.3e}")
        digits = max(0, 3 - magnitude)
    return _no_negative_zero(f"{value:,.{digits}f}")


def echo(value: float) -> float:
    """A number the user gave, after a unit conversion, without the conversion's artefact:
    rounded to 12 significant digits (float64 carries about 16), so 115.00000000000001 → 115.0
    while every digit a user types survives."""
    value = float(value)
    if value == 0.0 or not math.isfinite(value):
        return 0.0 if value == 0.0 else value
    return float(f"{value:.12g}")


def format_echo(value: Any) -> str:
    """A number the user gave, as they gave it (no rounding beyond :func:`echo`)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        return format_number(value)
    return _no_negative_zero(f"{echo(value):.12g}")
