r"""Range by the labels' rules: EPA two-cycle (city and highway, the 0.7 factor, the 55/45
combination) and WLTP, and the range on any one cycle (usable energy over consumption; the usable
energy of a cold pack's shrunk window when the battery's temperature model is on,
:func:`usable_energy_at_start_j`)."""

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
from ...physics.limits import start_temperature_c, usable_energy_at_start_j
from ...units import KWH_TO_J, MILE_M, WH_TO_J
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .drivable import check_drives

__all__ = [
    "EPA_CITY_WEIGHT",
    "EPA_HIGHWAY_WEIGHT",
    "EPA_LABEL_FACTOR",
    "KWH_PER_GALLON_EQUIVALENT",
    "RangeResult",
    "check_vehicle_for_cycle",
    "combined_fuel_economy",
    "combined_range",
    "cycle_range",
    "epa_range",
    "pack_start_temperature_c",
    "usable_energy_at_start_j",
    "wltp_range",
]

#: City share of the EPA combined values (40 CFR 600.206-12(a)(3): harmonic in fuel economy;
#: arithmetic in range, after the secondary sources quoted in docs/range-and-road-load.md).
EPA_CITY_WEIGHT = 0.55
#: Highway share of the EPA combined value.
EPA_HIGHWAY_WEIGHT = 0.45
#: EPA's derived 5-cycle adjustment for BEVs: multiplies unadjusted MPGe and range.
EPA_LABEL_FACTOR = 0.7
#: Energy of one gallon of gasoline for MPGe [kWh] (EPA, 40 CFR 600.002: 33.705 kWh/gal).
KWH_PER_GALLON_EQUIVALENT = 33.705

_WH_PER_KM_TO_KWH_PER_100MI = MILE_M / 1000.0 / 10.0  # Wh/km × this = kWh/100 mi


def _wh_per_km_to_mpge(wh_per_km: float) -> float:
    """Miles per gallon equivalent of a consumption from the grid [Wh/km]."""
    kwh_per_mile = wh_per_km * MILE_M / 1000.0 / 1000.0
    return KWH_PER_GALLON_EQUIVALENT / kwh_per_mile if kwh_per_mile > 0 else math.nan


def combined_fuel_economy(city: float, highway: float) -> float:
    r"""EPA's combined fuel economy: the 0.55/0.45 harmonic mean of city and highway.

    .. math:: FE_{comb} = \frac{1}{0.55/FE_{city} + 0.45/FE_{hwy}}

    (40 CFR 600.206-12(a)(3)(i): "harmonically averaging the FTP-based city and HFET-based
    highway fuel economy values ... weighted 0.55 and 0.45 respectively"). Any unit of distance
    per energy (MPGe, km/kWh); the same weights on consumptions per distance are an arithmetic
    mean. The Chevrolet Bolt EV 2020's label, 127 city and 108 highway MPGe, gives 117.7: the
    label's 118.
    """
    return 1.0 / (EPA_CITY_WEIGHT / city + EPA_HIGHWAY_WEIGHT / highway)


def combined_range(city_km: float, highway_km: float) -> float:
    r"""EPA's combined driving range: the 0.55/0.45 arithmetic mean of city and highway ranges.

    .. math:: R_{comb} = 0.55\,R_{city} + 0.45\,R_{hwy}

    Applied to the adjusted (label) ranges, 0.7 × the unadjusted ones (the derived 5-cycle factor
    multiplies range, :data:`EPA_LABEL_FACTOR`). Source: the secondary sources quoted in
    docs/range-and-road-load.md (the label's range "is a combined value, weighted 55% city and 45%
    highway"); 40 CFR 600.311-12, which sets the label's range, could not be retrieved. [km]
    """
    return EPA_CITY_WEIGHT * city_km + EPA_HIGHWAY_WEIGHT * highway_km


def check_vehicle_for_cycle(vehicle: Vehicle, cycle: DriveCycle) -> None:
    """Raise :class:`InputError` if the vehicle's road load is negative at a speed of the cycle.

    See :func:`tractive.studies.roadload.check_road_load_over_speeds`.
    """
    if vehicle.road_load is not None:
        from ..roadload import check_road_load_over_speeds

        check_road_load_over_speeds(
            vehicle.road_load, float(np.max(cycle.speed_mps)),
            where=f"road_load of {vehicle.name!r} on {cycle.name}",
        )


def run_cycle(vehicle: Vehicle, cycle: DriveCycle, *, check: bool = True) -> CycleResult:
    """The backward run of a range method, refused (:func:`.drivable.check_drives`, unless not
    *check*) when the car cannot drive the cycle or the battery gains energy over it."""
    check_vehicle_for_cycle(vehicle, cycle)
    result = simulate(vehicle, cycle, model="backward")
    if check:
        check_drives(result.summary, vehicle.name, cycle)
    if result.summary["energy_battery_j"] <= 0:
        raise InputError(
            f"{vehicle.name!r} on {cycle.name}: the battery gains energy over the cycle "
            f"({result.summary['energy_battery_j']:.4g} J); expected a net consumption "
            "(a range needs one)"
        )
    return result


def _consumptions(result: CycleResult) -> tuple[float, float]:
    s = result.summary
    return s["consumption_battery_wh_per_km"], s["consumption_grid_wh_per_km"]


def range_from_consumption(usable_j: float, battery_wh_per_km: float) -> float:
    """Range [km] of *usable_j* [J] at a battery consumption [Wh/km]: R = E/c."""
    return usable_j / WH_TO_J / battery_wh_per_km


def pack_start_temperature_c(vehicle: Vehicle) -> float:
    """Temperature of the pack at the start of a run [°C].

    ``battery_thermal.initial_temperature_c``, or the ambient temperature (a soak) when omitted;
    the reference temperature when the battery's temperature model is off (as the engine takes
    it)."""
    bt = vehicle.battery_thermal
    if not bt.enabled:
        return bt.reference_temperature_c
    return start_temperature_c(vehicle)


@dataclass(frozen=True)
class RangeResult(Result):
    """Range by division: usable energy over the consumption on one or more cycles.

    Attributes
    ----------
    vehicle : Vehicle
    method : str
        ``"epa"``, ``"wltp"`` or ``"cycle"``.
    summary : dict
        Flat keys with unit suffixes (see :func:`epa_range`, :func:`wltp_range`).
    cycles : dict of str to CycleResult
        The simulations behind it (``udds``, ``hwfet`` or ``wltc_class3b``).
    """

    vehicle: Vehicle
    method: str
    summary: dict[str, Any]
    cycles: dict[str, CycleResult] = field(repr=False)

    FIGSIZE = (7.0, 3.5)

    @property
    def series(self) -> dict[str, list[Any]]:
        """One entry per cycle: cycle, distance_m, consumption_battery_wh_per_km,
        consumption_grid_wh_per_km, range_unadjusted_km, trace_met."""
        usable = usable_energy_at_start_j(self.vehicle)
        out: dict[str, list[Any]] = {k: [] for k in (
            "cycle", "distance_m", "consumption_battery_wh_per_km", "consumption_grid_wh_per_km",
            "range_unadjusted_km", "trace_met")}
        for name, res in self.cycles.items():
            bat, grid = _consumptions(res)
            for key, value in zip(out, (name, res.summary["distance_m"], bat, grid,
                                        range_from_consumption(usable, bat),
                                        res.summary["trace_met"]), strict=True):
                out[key].append(value)
        return out

    def _draw(self, ax):
        """Range per cycle (unadjusted) and, for EPA, combined and label, as bars [km]."""
        s = self.summary
        if self.method == "epa":
            names = ["city (UDDS)", "highway (HWFET)", "combined", "label (×0.7)"]
            values = [s["range_udds_unadjusted_km"], s["range_hwfet_unadjusted_km"],
                      s["range_epa_combined_unadjusted_km"], s["range_epa_label_km"]]
        elif self.method == "wltp":
            names, values = ["WLTC class 3b"], [s["range_wltp_km"]]
        else:
            names, values = [s["cycle"]], [s["range_km"]]
        bars = ax.barh(names, values, color="C0")
        for bar, value in zip(bars, values, strict=True):
            ax.text(bar.get_width(), bar.get_y() + bar.get_height() / 2, f" {value:.0f} km",
                    va="center", fontsize=8)
        ax.set_xlabel("Range [km]")
        ax.set_title(f"{self.vehicle.name}: {self.method.upper()} range on "
                     f"{s['usable_energy_start_kwh']:.4g} kWh usable", fontsize=10)
        ax.grid(True, axis="x", alpha=0.3)
        return ax


def epa_range(vehicle: Vehicle | str | os.PathLike[str] | None) -> RangeResult:
    r"""EPA two-cycle range and consumption: unadjusted, adjusted (×0.7), combined 55/45.

    .. math::

        R_{cycle} = \frac{E_{usable}}{c_{cycle,battery}},\quad
        R_{label} = 0.55\cdot 0.7\,R_{UDDS} + 0.45\cdot 0.7\,R_{HWFET},

        c_{comb} = 0.55\,c_{UDDS} + 0.45\,c_{HWFET},\quad c_{label} = c_{comb}/0.7,\quad
        FE_{label} = 0.7\,FE_{comb}

    The consumptions and fuel economies combine as 40 CFR 600.206-12(a)(3) and 600.210-12 say
    (:func:`combined_fuel_economy`); the ranges as the label's range is combined
    (:func:`combined_range`, after the secondary sources quoted in docs/range-and-road-load.md).
    Each cycle is simulated once from the battery's initial SOC. E_usable is the energy of the
    usable window at the pack's starting temperature (:func:`usable_energy_at_start_j`): the
    battery's ``usable_energy_kwh``, and less for a pack that starts cold with the battery's
    temperature model on (the window shrunk from below by f_Q).

    Returns
    -------
    RangeResult
        ``summary`` keys: ``consumption_{udds,hwfet,epa_combined}_{battery,grid}_wh_per_km``,
        ``consumption_epa_label_{battery,grid}_wh_per_km``,
        ``consumption_epa_label_grid_kwh_per_100mi``, ``fuel_economy_epa_combined_unadjusted_mpge``,
        ``fuel_economy_epa_label_mpge``, ``fuel_economy_{udds,hwfet}_label_mpge``,
        ``range_{udds,hwfet,epa_combined}_unadjusted_km``, ``range_{udds,hwfet}_label_km``,
        ``range_epa_label_km``, ``range_epa_label_mi``, ``usable_energy_kwh``,
        ``usable_energy_start_kwh`` (E_usable: the energy the ranges divide,
        :func:`usable_energy_at_start_j`),
        ``epa_label_factor``, ``epa_city_weight``, ``trace_met_udds``, ``trace_met_hwfet``.
        ``range_epa_combined_unadjusted_km`` is the 55/45 mean of the unadjusted ranges, so that
        ``range_epa_label_km`` = 0.7 × it.
    """
    car = load_vehicle(vehicle)
    city = run_cycle(car, load_cycle("udds"))
    hwy = run_cycle(car, load_cycle("hwfet"))
    usable = usable_energy_at_start_j(car)
    c_bat, c_grid = _consumptions(city)
    h_bat, h_grid = _consumptions(hwy)
    comb_bat = EPA_CITY_WEIGHT * c_bat + EPA_HIGHWAY_WEIGHT * h_bat
    comb_grid = EPA_CITY_WEIGHT * c_grid + EPA_HIGHWAY_WEIGHT * h_grid
    r_city, r_hwy = range_from_consumption(usable, c_bat), range_from_consumption(usable, h_bat)
    r_comb = combined_range(r_city, r_hwy)
    r_label = combined_range(EPA_LABEL_FACTOR * r_city, EPA_LABEL_FACTOR * r_hwy)
    mpge_city, mpge_hwy = _wh_per_km_to_mpge(c_grid), _wh_per_km_to_mpge(h_grid)
    summary = {
        "vehicle": car.name,
        "usable_energy_kwh": car.battery.usable_energy_kwh,
        "usable_energy_start_kwh": usable / KWH_TO_J,
        "consumption_udds_battery_wh_per_km": c_bat,
        "consumption_udds_grid_wh_per_km": c_grid,
        "consumption_hwfet_battery_wh_per_km": h_bat,
        "consumption_hwfet_grid_wh_per_km": h_grid,
        "consumption_epa_combined_battery_wh_per_km": comb_bat,
        "consumption_epa_combined_grid_wh_per_km": comb_grid,
        "consumption_epa_label_battery_wh_per_km": comb_bat / EPA_LABEL_FACTOR,
        "consumption_epa_label_grid_wh_per_km": comb_grid / EPA_LABEL_FACTOR,
        "consumption_epa_label_grid_kwh_per_100mi":
            comb_grid / EPA_LABEL_FACTOR * _WH_PER_KM_TO_KWH_PER_100MI,
        "fuel_economy_epa_combined_unadjusted_mpge": combined_fuel_economy(mpge_city, mpge_hwy),
        "fuel_economy_udds_label_mpge": EPA_LABEL_FACTOR * mpge_city,
        "fuel_economy_hwfet_label_mpge": EPA_LABEL_FACTOR * mpge_hwy,
        "fuel_economy_epa_label_mpge": EPA_LABEL_FACTOR * combined_fuel_economy(mpge_city,
                                                                                mpge_hwy),
        "range_udds_unadjusted_km": r_city,
        "range_hwfet_unadjusted_km": r_hwy,
        "range_epa_combined_unadjusted_km": r_comb,
        "range_udds_label_km": EPA_LABEL_FACTOR * r_city,
        "range_hwfet_label_km": EPA_LABEL_FACTOR * r_hwy,
        "range_epa_label_km": r_label,
        "range_epa_label_mi": r_label * 1000.0 / MILE_M,
        "epa_label_factor": EPA_LABEL_FACTOR,
        "epa_city_weight": EPA_CITY_WEIGHT,
        "trace_met_udds": city.summary["trace_met"],
        "trace_met_hwfet": hwy.summary["trace_met"],
    }
    return RangeResult(car, "epa", summary, {"udds": city, "hwfet": hwy})


def cycle_range(vehicle: Vehicle | str | os.PathLike[str] | None,
                cycle: DriveCycle | str | os.PathLike[str]) -> RangeResult:
    r"""Range on one cycle's consumption: R = E_usable / c_battery.

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
    cycle : DriveCycle, str or path
        A cycle or what :func:`tractive.load_cycle` takes.

    Returns
    -------
    RangeResult
        ``summary`` keys: ``cycle``, ``usable_energy_kwh``, ``usable_energy_start_kwh``
        (E_usable: the energy divided, :func:`usable_energy_at_start_j`),
        ``consumption_battery_wh_per_km``,
        ``consumption_grid_wh_per_km``, ``range_km``, ``trace_met``.

    Raises
    ------
    InputError
        The battery gains energy over the cycle (no consumption, no range);
        :class:`~tractive.studies.range.drivable.CannotDriveError` where the car cannot drive
        the cycle (it covers less than 1 % of its distance).
    """
    car = load_vehicle(vehicle)
    cyc = cycle if isinstance(cycle, DriveCycle) else load_cycle(cycle)
    res = run_cycle(car, cyc)
    bat, grid = _consumptions(res)
    usable = usable_energy_at_start_j(car)
    summary = {
        "vehicle": car.name,
        "cycle": cyc.name,
        "usable_energy_kwh": car.battery.usable_energy_kwh,
        "usable_energy_start_kwh": usable / KWH_TO_J,
        "consumption_battery_wh_per_km": bat,
        "consumption_grid_wh_per_km": grid,
        "range_km": range_from_consumption(usable, bat),
        "trace_met": res.summary["trace_met"],
    }
    return RangeResult(car, "cycle", summary, {cyc.name: res})


def wltp_range(vehicle: Vehicle | str | os.PathLike[str] | None) -> RangeResult:
    r"""WLTP range: consumption on WLTC class 3b and R = E_usable / c_battery.

    Returns
    -------
    RangeResult
        ``summary`` keys: ``consumption_wltp_battery_wh_per_km``,
        ``consumption_wltp_grid_wh_per_km``, ``range_wltp_km``, ``usable_energy_kwh``,
        ``usable_energy_start_kwh``,
        ``trace_met_wltp``.
    """
    one = cycle_range(vehicle, "wltc_class3b")
    s = one.summary
    summary = {
        "vehicle": s["vehicle"],
        "usable_energy_kwh": s["usable_energy_kwh"],
        "usable_energy_start_kwh": s["usable_energy_start_kwh"],
        "consumption_wltp_battery_wh_per_km": s["consumption_battery_wh_per_km"],
        "consumption_wltp_grid_wh_per_km": s["consumption_grid_wh_per_km"],
        "range_wltp_km": s["range_km"],
        "trace_met_wltp": s["trace_met"],
    }
    return RangeResult(one.vehicle, "wltp", summary, one.cycles)
