"""Sizing, layer 2: the targets (:class:`SizingTargets`), design variants of a base vehicle
(:func:`design_vehicle`), and checking a car against every target with the very functions
``tractive performance`` and ``tractive range`` use (:func:`evaluate_targets`)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

from ...errors import InputError, fmt
from ...units import KMH_TO_MPS, MPS_TO_KMH
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .estimates import PACK_SPECIFIC_ENERGY_WH_PER_KG, V100_MPS, battery_mass_per_usable_kwh

__all__ = [
    "SizingTargets",
    "TargetCheck",
    "accel_check",
    "design_vehicle",
    "evaluate_targets",
    "parse_grade_at_speed",
    "range_on_cycle",
]

#: Battery power limits from this value up mean "not limiting" (the vehicle file's default).
_NOT_LIMITING_W = 1e9

def parse_grade_at_speed(text: str) -> tuple[float, float]:
    """``"6@120"`` → (6.0 %, 120.0 km/h), for ``--grade-at-speed PCT@KMH``."""
    pct, sep, kmh = str(text).partition("@")
    try:
        if not sep:
            raise ValueError
        values = float(pct), float(kmh)
    except ValueError:
        raise InputError(f"--grade-at-speed {text!r}: expected PCT@KMH, e.g. 6@100 (a 6 % grade "
                         "held at 100 km/h)") from None
    return values


def _check(value: float | None, flag: str, lo: float, hi: float, what: str) -> float | None:
    if value is None:
        return None
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not math.isfinite(value) or not lo < value <= hi):
        raise InputError(f"{flag} = {fmt(value)}: expected {what}")
    return float(value)


@dataclass(frozen=True)
class SizingTargets:
    """What the sized car must do. Each is optional; at least one is required.

    Attributes
    ----------
    accel_0_100_s : float, optional
        Most time from rest to 100 km/h at full throttle, level road, still air [s].
    top_speed_kmh : float, optional
        Least top speed, level road, still air [km/h].
    start_grade_percent : float, optional
        Steepest grade the car must start on [%].
    grades_at_speed : tuple of (float, float)
        (grade [%], speed [km/h]) pairs: grades the car must climb at a steady speed.
    range_km : float, optional
        Least range [km] on *range_cycle*.
    range_cycle : str, optional
        ``"epa"`` (the EPA label range, ``tractive range --method epa``), ``"wltp"`` (WLTC class
        3b, ``--method wltp``) or any cycle name or CSV (that cycle repeated until the window is
        spent, ``--method repeat --cycle NAME``).
    """

    accel_0_100_s: float | None = None
    top_speed_kmh: float | None = None
    start_grade_percent: float | None = None
    grades_at_speed: tuple[tuple[float, float], ...] = ()
    range_km: float | None = None
    range_cycle: str | None = None

    def __post_init__(self) -> None:
        _check(self.accel_0_100_s, "--accel-0-100-s", 0.0, 600.0, "a time in (0, 600] s")
        _check(self.top_speed_kmh, "--top-speed-kmh", 0.0, 1000.0, "a speed in (0, 1000] km/h")
        _check(self.start_grade_percent, "--start-grade-percent", 0.0, 1000.0,
               "a grade in (0, 1000] %")
        for pct, kmh in self.grades_at_speed:
            _check(pct, "--grade-at-speed grade", 0.0, 1000.0, "a grade in (0, 1000] %")
            _check(kmh, "--grade-at-speed speed", 0.0, 1000.0, "a speed in (0, 1000] km/h")
        _check(self.range_km, "--range-km", 0.0, 100_000.0, "a range in (0, 100000] km")
        if (self.range_km is None) != (self.range_cycle is None):
            raise InputError("--range-km and --range-cycle: give both (the range and the cycle it "
                             "is driven on: epa, wltp or a cycle name) or neither")
        if not (self.performance_targets or self.range_km is not None):
            raise InputError("no target: expected at least one of --accel-0-100-s, "
                             "--top-speed-kmh, --start-grade-percent, --grade-at-speed, "
                             "--range-km")

    @property
    def performance_targets(self) -> bool:
        """Whether any target sizes the motor."""
        return (self.accel_0_100_s is not None or self.top_speed_kmh is not None
                or self.start_grade_percent is not None or bool(self.grades_at_speed))

    def as_dict(self) -> dict[str, Any]:
        """The targets as plain values (the ``targets`` of the JSON summary)."""
        return {"accel_0_100_s": self.accel_0_100_s, "top_speed_kmh": self.top_speed_kmh,
                "start_grade_percent": self.start_grade_percent,
                "grades_at_speed": [{"grade_percent": p, "speed_kmh": v}
                                    for p, v in self.grades_at_speed],
                "range_km": self.range_km, "range_cycle": self.range_cycle}


def design_vehicle(base: Vehicle, *, power_w: float | None = None,
                   torque_nm: float | None = None, gear_ratio: float | None = None,
                   energy_kwh: float | None = None,
                   pack_specific_energy_wh_per_kg: float = PACK_SPECIFIC_ENERGY_WH_PER_KG,
                   name: str | None = None) -> Vehicle:
    r"""A variant of *base* with another motor rating, gear ratio or battery, validated.

    - the motor: peak power P; peak torque T (default P/ω_b, the base motor's base speed kept:
      the same motor scaled); the maximum speed is the base's;
    - the battery: usable energy E; the mass (and the curb mass, when given) grows by
      (E − E_base)·dm/dE
      (:func:`battery_mass_per_usable_kwh`); the power limits scale with E/E_base (unless they
      are the default "not limiting" 1e9 W), a given internal resistance with E_base/E (the same
      cells, more of them in parallel);
    - the gear ratio G (the reflected motor inertia follows through the equivalent mass).
    """
    updates: dict[str, Any] = {}
    mot = base.motor
    if power_w is not None:
        updates["motor.peak_power_w"] = float(power_w)
        updates["motor.peak_torque_nm"] = float(
            torque_nm if torque_nm is not None else power_w / mot.base_speed_radps)
    elif torque_nm is not None:
        updates["motor.peak_torque_nm"] = float(torque_nm)
    if gear_ratio is not None:
        updates["drivetrain.gear_ratio"] = float(gear_ratio)
    if energy_kwh is not None:
        bat = base.battery
        scale = energy_kwh / bat.usable_energy_kwh
        per_kwh = battery_mass_per_usable_kwh(pack_specific_energy_wh_per_kg, bat.soc_min,
                                              bat.soc_max)
        mass = base.mass_kg + (energy_kwh - bat.usable_energy_kwh) * per_kwh
        if mass <= 0:
            raise InputError(f"battery {energy_kwh:.4g} kWh: the car's mass would be "
                             f"{mass:.4g} kg; expected a larger battery")
        updates.update({"battery.usable_energy_kwh": float(energy_kwh), "mass_kg": float(mass)})
        if base.curb_mass_kg is not None:  # the pack's mass is the car's: its curb mass too
            updates["curb_mass_kg"] = float(base.curb_mass_kg + (mass - base.mass_kg))
        for key in ("max_discharge_power_w", "max_charge_power_w"):
            limit = getattr(bat, key)
            if limit < _NOT_LIMITING_W:  # the default 1e9 W means "not limiting": kept
                updates[f"battery.{key}"] = limit * scale
        if bat.internal_resistance_ohm is not None:
            updates["battery.internal_resistance_ohm"] = bat.internal_resistance_ohm / scale
    if name is not None:
        updates["name"] = name
    return base.with_updates(updates) if updates else base


# --- layer 2: checking a car against the targets ------------------------------------------------


@dataclass(frozen=True)
class TargetCheck:
    """One target, what the car achieves, and whether it is met.

    Attributes
    ----------
    key : str
        ``accel_0_100``, ``top_speed``, ``start_grade``, ``grade_at_speed_<kmh>`` or ``range``.
    label : str
        In words.
    unit : str
    required, achieved : float or None
        The target and the car's value (None: not reached at all).
    met : bool
    margin : float
        Relative surplus [-]: (achieved − required)/required, or (required − achieved)/required
        for a time; −1 when not reached at all. ≥ 0 when met.
    limited_by : str
        What limits the car's value (``motor power``, ``traction``, ``motor speed``…).
    """

    key: str
    label: str
    unit: str
    required: float
    achieved: float | None
    met: bool
    margin: float
    limited_by: str = ""


def range_on_cycle(car: Vehicle, cycle: str) -> tuple[float, bool, str]:
    """The range the target means [km], whether the trace was met, and the confirming key."""
    from ..range import epa_range, repeat_range, wltp_range

    key = cycle.strip().lower()
    if key == "epa":
        s = epa_range(car).summary
        return s["range_epa_label_km"], bool(s["trace_met_udds"] and s["trace_met_hwfet"]), \
            "range_epa_label_km"
    if key == "wltp":
        s = wltp_range(car).summary
        return s["range_wltp_km"], bool(s["trace_met_wltp"]), "range_wltp_km"
    s = repeat_range(car, cycle).summary
    return s["range_repeat_km"], bool(s["trace_met"]), "range_repeat_km"


def _margin(achieved: float | None, required: float, lower_is_better: bool = False) -> float:
    if achieved is None:
        return -1.0
    return (required - achieved) / required if lower_is_better else (achieved - required) / required


def accel_check(car: Vehicle, t_req: float) -> TargetCheck:
    """The 0–100 km/h target on *car*, with the function ``tractive performance`` reports its
    ``time_0_100_kmh_s`` by (:func:`tractive.studies.performance.acceleration_time_s`: the
    speed limit, and the battery's window holding the run's energy, included), so that a target
    met here is met there."""
    from ..performance import acceleration_time_s

    t = acceleration_time_s(car, 0.0, V100_MPS)
    m = _margin(t, t_req, lower_is_better=True)
    return TargetCheck("accel_0_100", "0–100 km/h", "s", t_req, t, t is not None and m >= 0, m)


def _top_check(car: Vehicle, kmh: float) -> TargetCheck:
    """The top-speed target on *car*, with :func:`tractive.studies.performance.top_speed` (what
    ``tractive performance`` reports: the battery's energy included)."""
    from ..performance import top_speed

    v, by = top_speed(car)
    m = _margin(v * MPS_TO_KMH, kmh)
    return TargetCheck("top_speed", "top speed", "km/h", kmh, v * MPS_TO_KMH, m >= 0, m, by)


def _start_check(car: Vehicle, pct: float) -> TargetCheck:
    from ..performance import max_start_grade

    theta, by = max_start_grade(car)
    got = 100.0 * math.tan(theta)
    m = _margin(got, pct)
    return TargetCheck("start_grade", "start grade", "%", pct, got, m >= 0, m, by)


def _climb_check(car: Vehicle, pct: float, kmh: float) -> TargetCheck:
    from ..performance import max_grade_at_speed

    theta, by = max_grade_at_speed(car, kmh * KMH_TO_MPS)
    got = None if theta is None else 100.0 * math.tan(theta)
    m = _margin(got, pct)
    return TargetCheck(f"grade_at_speed_{kmh:g}", f"grade at {kmh:g} km/h", "%", pct, got,
                       got is not None and m >= 0, m, by)


def _range_check(car: Vehicle, km: float, cycle: str) -> TargetCheck:
    got, trace, _ = range_on_cycle(car, cycle)
    m = _margin(got, km)
    return TargetCheck("range", f"range ({cycle})", "km", km, got, m >= 0 and trace, m,
                       "battery" if trace else "the motor cannot follow the cycle")


def evaluate_targets(vehicle: Vehicle | str | os.PathLike[str],
                     targets: SizingTargets) -> list[TargetCheck]:
    """Check a vehicle against every target with the performance and range functions (what
    ``tractive performance`` and ``tractive range`` report)."""
    car = load_vehicle(vehicle)
    out: list[TargetCheck] = []
    if targets.accel_0_100_s is not None:
        out.append(accel_check(car, targets.accel_0_100_s))
    if targets.top_speed_kmh is not None:
        out.append(_top_check(car, targets.top_speed_kmh))
    if targets.start_grade_percent is not None:
        out.append(_start_check(car, targets.start_grade_percent))
    for pct, kmh in targets.grades_at_speed:
        out.append(_climb_check(car, pct, kmh))
    if targets.range_km is not None:
        out.append(_range_check(car, targets.range_km, str(targets.range_cycle)))
    return out


