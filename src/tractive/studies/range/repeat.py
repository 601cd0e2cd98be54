"""Range by driving a cycle again and again until the usable SOC window is spent, the OCV and
the internal resistance evaluated at each step's SOC (:func:`repeat_range`)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...cycles import DriveCycle, load_cycle
from ...engine.simulate import CycleResult, simulate
from ...errors import InputError
from ...outputs.result import Result
from ...units import WH_TO_J
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .drivable import check_drives
from .label import range_from_consumption, run_cycle, usable_energy_at_start_j

__all__ = [
    "MAX_REPEATS",
    "RepeatRangeResult",
    "repeat_range",
]


@dataclass(frozen=True)
class RepeatRangeResult(Result):
    """Range by driving a cycle again and again until the usable SOC window is spent.

    Attributes
    ----------
    vehicle : Vehicle
    cycle : DriveCycle
        The single cycle that is repeated.
    result : CycleResult
        The simulation of the repetitions (its series hold the SOC trace).
    range_m : float
        Distance the car has driven when the SOC reaches soc_min [m]: the end of the step that
        empties the window, which the engine limits to the energy left (so the step's distance
        is what that energy carries the car, however long the step). ``tractive cycle`` on the
        same trip goes on by the car's coast to rest after it.
    time_s : float
        Time at that point [s].
    summary : dict
        ``range_repeat_km``, ``range_repeat_simple_km`` (the energy of the window from the start
        SOC, its bottom at the pack's starting temperature,
        :func:`~tractive.studies.range.label.usable_energy_at_start_j`, over the first cycle's
        consumption), ``range_repeat_difference_percent``, ``consumption_repeat_battery_wh_per_km``
        (the energy spent / range), ``consumption_repeat_grid_wh_per_km``, ``repeat_cycle``,
        ``repeat_cycles_driven`` (fractional), ``soc_start``, ``soc_end``, ``trace_met``,
        ``usable_energy_kwh``, ``repeat_soc_at_cycle_end`` (list),
        ``repeat_distance_at_cycle_end_km`` (list).
    """

    vehicle: Vehicle
    cycle: DriveCycle
    result: CycleResult = field(repr=False)
    range_m: float
    time_s: float
    summary: dict[str, Any] = field(repr=False)

    @property
    def series(self) -> dict[str, Any]:
        """The SOC trace up to the end of the range: time_s, distance_m (driven), speed_mps, soc,
        battery_voltage_v, battery_current_a, power_battery_chemical_w."""
        s = self.result.series
        keep = self.result.cycle.time_s <= self.time_s
        return {
            "time_s": s["time_s"][keep],
            "distance_m": s["distance_m"][keep],
            "speed_mps": s["speed_mps"][keep],
            "soc": s["soc"][keep],
            "battery_voltage_v": s["battery_voltage_v"][keep],
            "battery_current_a": s["battery_current_a"][keep],
            "power_battery_chemical_w": s["power_battery_chemical_w"][keep],
        }

    def _draw(self, ax):
        """SOC [%] against distance [km], with the window's lower limit and the range."""
        frame = self.series
        ax.plot(frame["distance_m"] / 1000, 100 * frame["soc"], lw=1.0, label="SOC")
        ax.axhline(100 * self.vehicle.battery.soc_min, color="0.5", lw=0.7, ls="--",
                   label="soc_min")
        ax.axvline(self.range_m / 1000, color="C3", lw=0.8,
                   label=f"range {self.range_m / 1000:.0f} km")
        ax.set_xlabel("Distance [km]")
        ax.set_ylabel("State of charge [%]")
        ax.set_title(f"{self.vehicle.name}: {self.cycle.name} repeated", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False, fontsize=8)
        return ax


#: Most repetitions of a cycle :func:`repeat_range` drives by default.
MAX_REPEATS = 2000

#: An SOC this close to soc_min counts as the window spent [-] (1e-9 of the capacity: far less
#: than one step of any cycle moves it, far more than the rounding of the step that empties it).
_SOC_EMPTY = 1e-9


def _check_not_too_hot(car: Vehicle, res: Any, name: str) -> None:
    """Raise if the pack got so hot that its power was derated (``battery_thermal``'s
    derate_start_c to max_temperature_c) before its window was spent: the car cannot follow the
    cycle there, so there is no range to the window's end."""
    bt = car.battery_thermal
    if not bt.enabled:
        return
    hot = float(np.max(res.series["temperature_battery_c"]))
    if hot > bt.derate_start_c:
        raise InputError(
            f"{name}: the pack heats to {hot:.3g} °C, where its power is derated (from "
            f"battery_thermal.derate_start_c = {bt.derate_start_c:g} to none at "
            f"max_temperature_c = {bt.max_temperature_c:g} °C), before its window is spent: "
            "the car cannot follow the cycle from there on and has no range to the window's "
            "end; expected a pack that sheds its heat "
            "(battery_thermal.conductance_to_ambient_w_per_k) or a milder cycle or day")


def repeat_range(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    cycle: DriveCycle | str | os.PathLike[str] = "udds",
    *,
    max_repeats: int = MAX_REPEATS,
) -> RepeatRangeResult:
    r"""Drive *cycle* repeatedly from the initial SOC until the SOC reaches soc_min.

    The number of repetitions is estimated from the first cycle's consumption (with a 25 %
    margin) and the whole sequence is simulated at once; the range is the distance the car has
    driven at the end of the step in which the SOC reaches soc_min (the engine limits that step's
    power to the energy left, so however coarse the cycle's steps, the last one counts only the
    distance that energy drives the car). It differs from the simple
    division E_window / c_first-cycle (E_window: the window's energy from the start SOC,
    :func:`~tractive.studies.range.label.usable_energy_at_start_j`) by the change of the
    battery's I²R losses as its voltage falls with SOC (and by where in the last cycle the
    window ends; with the weather, by the pack's warming and the climate control's warm-up).

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
    cycle : DriveCycle, str or path, optional
        The cycle to repeat (UDDS by default, as EPA's multi-cycle city test).
    max_repeats : int, optional
        Refuse ranges longer than this many cycles.

    Raises
    ------
    InputError
        The road load is negative at a speed of the cycle; the cycle gives energy back on the net;
        more than *max_repeats* cycles would be needed;
        :class:`~tractive.studies.range.drivable.CannotDriveError` where the car cannot drive the
        cycle (it covers less than 1 % of it: a grade beyond its grip, a battery spent in the
        first step), unless its climate control spent the battery while it stood (range 0 km).
    """
    if (isinstance(max_repeats, bool) or not isinstance(max_repeats, int)
            or not 1 <= max_repeats <= 100_000):
        raise InputError(f"max_repeats = {max_repeats!r}: expected a whole number from 1 to "
                         "100 000")
    car = load_vehicle(vehicle)
    one = cycle if isinstance(cycle, DriveCycle) else load_cycle(cycle)
    # with the weather the window's bottom moves with the pack's temperature (and the HVAC's
    # warm-up makes the first cycle the dearest): the range ends where the battery is spent
    weather = car.hvac.enabled or car.battery_thermal.enabled
    first = run_cycle(car, one, check=False)
    s1 = first.summary
    # a car that stood while its climate control spent the battery has a range: 0 km; any other
    # that covers (almost) none of the cycle cannot drive it (there is no range to give)
    if not (weather and s1["battery_depleted"]
            and s1["energy_hvac_j"] + s1["energy_battery_heater_j"] > 0.0):
        check_drives(s1, car.name, one)
    b = car.battery
    start_soc = b.start_soc
    # the window left from the start SOC, as energy (the OCV-weighted share of the window, its
    # bottom where the pack's starting temperature puts it)
    window_j = usable_energy_at_start_j(car, start_soc)
    per_cycle = first.summary["energy_battery_j"]
    estimate = window_j / per_cycle
    if not math.isfinite(estimate) or estimate * 1.25 + 1 > max_repeats:
        raise InputError(
            f"{one.name}: about {estimate:.0f} repetitions would be needed, more than "
            f"max_repeats = {max_repeats}; expected a longer cycle or a smaller battery"
        )
    n = math.ceil(estimate * 1.25) + 1
    for _ in range(6):
        long = one.repeat(n)
        res = simulate(car, long, model="backward")
        soc = res.series["soc"]
        # (the step that empties the window may leave it an ulp above soc_min)
        below = np.nonzero(soc <= b.soc_min + _SOC_EMPTY)[0]
        if (res.summary["battery_depleted"] if weather else below.size):
            break
        _check_not_too_hot(car, res, one.name)
        n *= 2
        if n > max_repeats:  # pragma: no cover - the estimate's margin makes this rare
            raise InputError(f"{one.name}: the window is not spent after {n // 2} repetitions")
    else:  # pragma: no cover
        raise InputError(f"{one.name}: the window is not spent after {n} repetitions")
    t = long.time_s
    driven = res.series["distance_m"]  # the car's own position, not the cycle's
    if weather:
        # the distance the car drove until it could not go on (it coasts to a stop), and the
        # energy the battery gave until then (the HVAC's included)
        range_m = float(res.summary["distance_m"])
        k = int(np.nonzero(driven >= range_m)[0][0])
        time_at = float(t[k])
        spent = float(np.sum(res.series["power_battery_chemical_w"][1:k + 1] * long.dt_s[:k]))
        soc_end = float(soc[k])
    else:
        # the step that empties the window is limited to the energy left in it (the engine's
        # P_SOC): the car drives what that energy carries it, not the cycle's whole step
        k = int(below[0])
        range_m = float(driven[k])
        time_at = float(t[k])
        spent = window_j
        soc_end = b.soc_min
    simple_km = range_from_consumption(window_j, first.summary["consumption_battery_wh_per_km"])
    range_km = range_m / 1000.0
    # a car whose battery is spent before it moves (a tiny cold pack feeding the heater) has
    # driven 0 km: its consumption per km is not defined (NaN: null in the JSON)
    bat_per_km = spent / WH_TO_J / range_km if range_km > 0.0 else math.nan
    # the grid energy to refill what was driven: the charger's efficiency on the battery energy
    grid_per_km = bat_per_km / car.charger.efficiency
    ends = np.arange(1, n + 1) * (len(one.time_s) - 1)  # the last sample of each repetition
    ends = ends[ends < k]
    summary = {
        "vehicle": car.name,
        "usable_energy_kwh": b.usable_energy_kwh,
        "repeat_cycle": one.name,
        "range_repeat_km": range_km,
        "range_repeat_simple_km": simple_km,
        "range_repeat_difference_percent": (100.0 * (range_km / simple_km - 1.0)
                                            if 0.0 < simple_km < math.inf else math.nan),
        "consumption_repeat_battery_wh_per_km": bat_per_km,
        "consumption_repeat_grid_wh_per_km": grid_per_km,
        "repeat_cycles_driven": range_m / one.total_distance_m,
        "repeat_time_s": time_at,
        "soc_start": start_soc,
        "soc_end": soc_end,
        "trace_met": bool(range_m > 0.0 and _followed(res.series["trace_miss"], k, weather)),
        "repeat_soc_at_cycle_end": [float(soc[i]) for i in ends],
        "repeat_distance_at_cycle_end_km": [float(driven[i]) / 1000.0 for i in ends],
    }
    return RepeatRangeResult(car, one, res, range_m, time_at, summary)


def _followed(miss: np.ndarray, k: int, weather: bool) -> bool:
    """Whether the car followed the trace up to sample *k*: with the weather (k where it came to
    rest) no step missed it; without, the steps that miss it are at most the last ones, where
    the battery's last energy could not carry the car (the end of the range, not a miss)."""
    steps = np.nonzero(miss[1:k + 1])[0] + 1
    if weather or steps.size == 0:
        return steps.size == 0
    return bool(steps[-1] == k and steps.size == k - steps[0] + 1)

