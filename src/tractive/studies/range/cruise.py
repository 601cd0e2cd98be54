r"""Range against a steady cruising speed, in the vehicle's weather (:func:`cruise_range`): the
speed that goes furthest.

At a steady speed v the battery gives, per metre driven, the road load and the drivetrain's
losses at that speed plus everything that runs by the hour — the auxiliaries, the climate control,
the motor's idle losses — divided by the speed:

.. math::

    \frac{E}{d}(v) = F_{RL}(v) + \frac{P_{loss}(v)}{v} + \frac{P_{aux} + P_{HVAC}}{v},
    \qquad R(v) = \frac{E_{usable}}{E/d}

The drag grows with v, the hourly loads fall as 1/v: the range has a maximum between them. For a
road load a + b·v + c·v² and a constant hourly load P (no drivetrain losses) it is where
d(E/d)/dv = 0,

.. math:: 2c\,v^3 + b\,v^2 = P

so a heated cabin in the cold (P of a few kW instead of a few hundred W) moves the best speed up
by the cube root of the load's ratio. Geotab's fleet data (4,200 EVs, 5.2 million trips) show the
same: the best speed of a typical sedan about 19 mph at 68 °F and about 37 mph at 32 °F
(docs/validation.md, "Fleet data").
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...cycles import DriveCycle
from ...engine.simulate import simulate
from ...errors import InputError
from ...outputs.result import Result
from ...units import KMH_TO_MPS, KWH_TO_J, MPS_TO_KMH
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .label import range_from_consumption, usable_energy_at_start_j

__all__ = [
    "CRUISE_SPEEDS_KMH",
    "CruiseRangeResult",
    "cruise_range",
]

#: The steady speeds of the study [km/h].
CRUISE_SPEEDS_KMH = tuple(float(v) for v in range(10, 135, 5))
#: How long each cruise lasts [s].
CRUISE_DURATION_S = 3600.0
#: The best speed is found to within this [km/h].
BEST_SPEED_TOLERANCE_KMH = 0.01


@dataclass(frozen=True)
class CruiseRangeResult(Result):
    """Range against a steady speed.

    Attributes
    ----------
    vehicle : Vehicle
        The vehicle as driven (the cabin starting at its set point when the HVAC is on).
    speeds_kmh : tuple of float
    summary : dict
        ``cruise_speeds_kmh``, ``range_cruise_km`` and ``consumption_cruise_battery_wh_per_km``
        (lists, one value per speed; NaN at a speed the car cannot hold for the whole cruise),
        ``cruise_duration_s``, ``cruise_best_speed_kmh``, ``range_cruise_best_km``,
        ``consumption_cruise_best_battery_wh_per_km``, ``cruise_ambient_temperature_c``,
        ``cruise_hvac``, ``usable_energy_kwh`` and ``usable_energy_start_kwh`` (the energy the
        ranges divide, :func:`tractive.studies.range.label.usable_energy_at_start_j`).
    """

    vehicle: Vehicle
    speeds_kmh: tuple[float, ...]
    summary: dict[str, Any] = field(repr=False)

    FIGSIZE = (7.0, 4.0)

    @property
    def series(self) -> dict[str, Any]:
        """One entry per speed: speed_kmh, range_km, consumption_battery_wh_per_km."""
        s = self.summary
        return {"speed_kmh": s["cruise_speeds_kmh"], "range_km": s["range_cruise_km"],
                "consumption_battery_wh_per_km": s["consumption_cruise_battery_wh_per_km"]}

    def _draw(self, ax):
        """Range [km] against the steady speed [km/h], the best speed marked."""
        s = self.summary
        weather = (f"{s['cruise_ambient_temperature_c']:g} °C, climate control "
                   f"{'on' if s['cruise_hvac'] else 'off'}")
        ax.plot(s["cruise_speeds_kmh"], s["range_cruise_km"], "o-", ms=3, color="C0",
                label=weather)
        ax.plot([s["cruise_best_speed_kmh"]], [s["range_cruise_best_km"]], "*", ms=12,
                color="C3", label=f"best: {s['cruise_best_speed_kmh']:.1f} km/h, "
                                  f"{s['range_cruise_best_km']:.0f} km")
        ax.set_xlabel("Steady speed [km/h]")
        ax.set_ylabel("Range [km]")
        ax.set_title(f"{self.vehicle.name}: range at a steady speed", fontsize=9)
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False, fontsize=8)
        return ax


def _cruise(car: Vehicle, speed_mps: float, duration_s: float) -> tuple[float, bool]:
    """Battery consumption [Wh/km] of a steady cruise at *speed_mps*, and whether the car held
    it."""
    t = np.linspace(0.0, duration_s, round(duration_s) + 1)
    cycle = DriveCycle(time_s=t, speed_mps=np.full(t.size, speed_mps),
                       name=f"cruise at {speed_mps * MPS_TO_KMH:g} km/h")
    s = simulate(car, cycle, model="backward").summary
    return s["consumption_battery_wh_per_km"], bool(s["trace_met"])


def _held(car: Vehicle, speed_mps: float, duration_s: float) -> float:
    """The cruise's consumption [Wh/km], or infinity where the car cannot hold the speed (the
    search for the best speed never settles on a cruise the car did not make)."""
    wh_per_km, held = _cruise(car, speed_mps, duration_s)
    return wh_per_km if held else math.inf


def _number(value: Any, name: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: {value!r}: expected a number") from None


def cruise_range(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    speeds_kmh: tuple[float, ...] = CRUISE_SPEEDS_KMH,
    *,
    duration_s: float = CRUISE_DURATION_S,
) -> CruiseRangeResult:
    r"""The range at each steady speed, and the speed that goes furthest.

    Each speed is a cruise of *duration_s* at that speed from the start (no acceleration), in the
    vehicle's weather (:func:`tractive.physics.climate.with_climate` sets it; with the HVAC on
    the cabin starts at its set point: a car already warm, the steady state); the range is the
    usable energy over the cruise's battery consumption, R = E_usable/(E/d), as the single-cycle
    ranges are (:func:`tractive.studies.range.label.range_from_consumption`); with the battery's
    temperature model on, the usable energy of the window the pack's starting temperature leaves
    (:func:`tractive.studies.range.label.usable_energy_at_start_j`). The best speed is
    the minimum of E/d, bracketed by the grid and found by bounded Brent search to
    0.01 km/h (:func:`scipy.optimize.minimize_scalar`).

    .. math:: \frac{E}{d}(v) = F_{RL}(v) + \frac{P_{loss}(v) + P_{aux} + P_{HVAC}}{v}

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
    speeds_kmh : tuple of float, optional
        Steady speeds [km/h], each > 0, at least three (10 to 130 km/h by 5 by default).
    duration_s : float, optional
        How long each cruise lasts [s], at least 60.

    Raises
    ------
    InputError
        Fewer than three speeds, a speed ≤ 0, a duration below 60 s, or a car that can hold
        none of the speeds.
    """
    from scipy.optimize import minimize_scalar

    car = load_vehicle(vehicle)
    speeds = tuple(_number(v, "speeds_kmh") for v in speeds_kmh)
    if len(speeds) < 3:
        raise InputError(f"speeds_kmh: {len(speeds)} speed(s), expected at least 3")
    for v in speeds:
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"speeds_kmh: {v!r}: expected a speed > 0 km/h")
    speeds = tuple(sorted(set(speeds)))
    duration_s = _number(duration_s, "duration_s")
    if not (math.isfinite(duration_s) and duration_s >= 60.0):
        raise InputError(f"duration_s = {duration_s!r}: expected at least 60 s")
    if car.hvac.enabled:
        car = car.with_updates({"hvac.cabin_initial_c": car.hvac.setpoint_c})
    usable_j = usable_energy_at_start_j(car)
    per_km = [_held(car, v * KMH_TO_MPS, duration_s) for v in speeds]
    grid = np.array([math.nan if math.isinf(e) else e for e in per_km])
    if np.all(np.isnan(grid)):
        raise InputError(f"speeds_kmh: {car.name} cannot hold any of {speeds[0]:g} to "
                         f"{speeds[-1]:g} km/h for {duration_s:g} s")
    i = int(np.nanargmin(grid))
    lo = speeds[max(i - 1, 0)] * KMH_TO_MPS
    hi = speeds[min(i + 1, len(speeds) - 1)] * KMH_TO_MPS
    best = minimize_scalar(lambda v: _held(car, v, duration_s), bounds=(lo, hi),
                           method="bounded",
                           options={"xatol": BEST_SPEED_TOLERANCE_KMH * KMH_TO_MPS})
    best_v, best_e = float(best.x), float(best.fun)
    if best_e > grid[i]:          # the grid's point is better than the search found
        best_v, best_e = speeds[i] * KMH_TO_MPS, float(grid[i])

    def km(wh_per_km: float) -> float:
        return math.nan if math.isnan(wh_per_km) else range_from_consumption(usable_j,
                                                                            wh_per_km)

    summary = {
        "vehicle": car.name,
        "usable_energy_kwh": car.battery.usable_energy_kwh,
        "usable_energy_start_kwh": usable_j / KWH_TO_J,
        "cruise_ambient_temperature_c": car.environment.ambient_temperature_c,
        "cruise_hvac": car.hvac.enabled,
        "cruise_duration_s": float(duration_s),
        "cruise_speeds_kmh": list(speeds),
        "range_cruise_km": [km(e) for e in grid],
        "consumption_cruise_battery_wh_per_km": [float(e) for e in grid],
        "cruise_best_speed_kmh": best_v * MPS_TO_KMH,
        "range_cruise_best_km": km(best_e),
        "consumption_cruise_best_battery_wh_per_km": best_e,
    }
    return CruiseRangeResult(car, speeds, summary)
