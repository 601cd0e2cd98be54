"""Range against the outside temperature, climate control off and on, from a soak at each
temperature (:func:`ambient_range`)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

from ...cycles import DriveCycle, load_cycle
from ...errors import InputError
from ...outputs.result import Result
from ...vehicle.climate import STANDARD_AMBIENT_C
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .repeat import RepeatRangeResult, repeat_range

__all__ = [
    "AMBIENT_STUDY_TEMPERATURES_C",
    "AmbientRangeResult",
    "ambient_range",
]

#: The outside temperatures of the range-against-temperature study [°C].
AMBIENT_STUDY_TEMPERATURES_C = (-20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 40.0)


@dataclass(frozen=True)
class AmbientRangeResult(Result):
    """Range against the outside temperature, with the climate control off and on.

    Attributes
    ----------
    vehicle : Vehicle
    cycle : DriveCycle
    temperatures_c : tuple of float
    ranges : dict of bool to list of RepeatRangeResult
        The repeat range at each temperature, without (False) and with (True) the HVAC.
    summary : dict
        ``ambient_temperatures_c``, ``ambient_cycle``, ``range_ambient_hvac_off_km``,
        ``range_ambient_hvac_on_km``, ``consumption_ambient_hvac_off_battery_wh_per_km``,
        ``consumption_ambient_hvac_on_battery_wh_per_km`` (lists, one value per temperature) and
        ``range_ambient_reference_km`` (the standard test: the repeat range at 23 °C, the air
        density as at the study's temperatures, the climate control and the battery's
        temperature model off).
    """

    vehicle: Vehicle
    cycle: DriveCycle
    temperatures_c: tuple[float, ...]
    ranges: dict[bool, list[RepeatRangeResult]] = field(repr=False)
    summary: dict[str, Any] = field(repr=False)

    FIGSIZE = (7.0, 4.0)

    @property
    def series(self) -> dict[str, Any]:
        """One entry per temperature: ambient_temperature_c, range_hvac_off_km, range_hvac_on_km
        and the consumptions."""
        s = self.summary
        return {
            "ambient_temperature_c": s["ambient_temperatures_c"],
            "range_hvac_off_km": s["range_ambient_hvac_off_km"],
            "range_hvac_on_km": s["range_ambient_hvac_on_km"],
            "consumption_hvac_off_battery_wh_per_km":
                s["consumption_ambient_hvac_off_battery_wh_per_km"],
            "consumption_hvac_on_battery_wh_per_km":
                s["consumption_ambient_hvac_on_battery_wh_per_km"]}

    def _draw(self, ax):
        """Range [km] against the outside temperature [°C], HVAC off and on, and the standard
        test's range."""
        s = self.summary
        t = s["ambient_temperatures_c"]
        ax.plot(t, s["range_ambient_hvac_off_km"], "o-", color="C0", label="climate control off")
        ax.plot(t, s["range_ambient_hvac_on_km"], "s-", color="C3", label="climate control on "
                f"({self.vehicle.hvac.setpoint_c:g} °C cabin)")
        ax.axhline(s["range_ambient_reference_km"], color="0.5", lw=0.8, ls="--",
                   label="standard test (23 °C, no HVAC)")
        ax.set_xlabel("Outside temperature [°C]")
        ax.set_ylabel("Range [km]")
        ax.set_title(f"{self.vehicle.name}: {self.cycle.name} repeated, from a soak at the "
                     "outside temperature", fontsize=9)
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False, fontsize=8)
        return ax


def ambient_range(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    cycle: DriveCycle | str | os.PathLike[str] = "udds",
    temperatures_c: tuple[float, ...] = AMBIENT_STUDY_TEMPERATURES_C,
    *,
    keep_density: bool = False,
) -> AmbientRangeResult:
    r"""The repeat range (:func:`repeat_range`) at each outside temperature, the cabin's
    climate control off and on, from a soak at that temperature (:mod:`tractive.physics.climate`:
    air density, the battery's resistance, usable window and cold regeneration, the HVAC's power).

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
    cycle : DriveCycle, str or path, optional
        The cycle repeated (UDDS by default).
    temperatures_c : tuple of float, optional
        Outside temperatures [°C], each from −50 to 60 (−20 to 40 °C by default).
    keep_density : bool, optional
        Keep the vehicle's air density rather than the ideal-gas law's at each temperature.

    The reference, ``range_ambient_reference_km``, is the standard test's repeat range: the car
    at :data:`~tractive.vehicle.climate.STANDARD_AMBIENT_C` (23 °C, the air density of the
    ideal-gas law there unless *keep_density*), whatever the vehicle's own ambient temperature,
    with the climate control off and the battery's temperature model off (the pack at its
    reference temperature, the whole window usable).
    """
    from ...physics.climate import with_climate

    car = load_vehicle(vehicle)
    one = cycle if isinstance(cycle, DriveCycle) else load_cycle(cycle)
    temps = tuple(temperatures_c)
    if not temps:
        raise InputError("temperatures_c: expected at least one temperature")
    ranges: dict[bool, list[RepeatRangeResult]] = {False: [], True: []}
    # from a soak at each temperature: the cabin and the pack start at it, whatever starting
    # temperatures the vehicle gives (they describe its own weather, not the study's)
    soaked = car.with_updates({"hvac.cabin_initial_c": None,
                               "battery_thermal.initial_temperature_c": None})
    for on in (False, True):
        for t in temps:
            ranges[on].append(repeat_range(
                with_climate(soaked, t, on, keep_density=keep_density,
                             option="temperatures_c"), one))
    # the standard test: the car at 23 °C (its air density as at every temperature above), the
    # climate control off and the pack at its reference temperature (its model off)
    reference = repeat_range(with_climate(
        car, STANDARD_AMBIENT_C, False, keep_density=keep_density,
        option="temperatures_c").with_updates({"battery_thermal.enabled": False}), one)
    summary = {
        "vehicle": car.name,
        "usable_energy_kwh": car.battery.usable_energy_kwh,
        "ambient_cycle": one.name,
        "ambient_temperatures_c": list(temps),
        "range_ambient_hvac_off_km": [r.summary["range_repeat_km"] for r in ranges[False]],
        "range_ambient_hvac_on_km": [r.summary["range_repeat_km"] for r in ranges[True]],
        "consumption_ambient_hvac_off_battery_wh_per_km": [
            r.summary["consumption_repeat_battery_wh_per_km"] for r in ranges[False]],
        "consumption_ambient_hvac_on_battery_wh_per_km": [
            r.summary["consumption_repeat_battery_wh_per_km"] for r in ranges[True]],
        "range_ambient_reference_km": reference.summary["range_repeat_km"],
    }
    return AmbientRangeResult(car, one, temps, ranges, summary)
