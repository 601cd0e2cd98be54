r"""Fit a vehicle to energy measurements: ``tractive calibrate``.

A user who has measured a car's grid (wall) energy per km on one or more standard cycles — as the
EPA measures it on a dynamometer, charger losses included — fits a few of the vehicle's physical
parameters so that tractive reproduces those measurements:

.. math::

    \min_{x \in [x_{lo}, x_{hi}]} \sum_k \left(\frac{E_k(x)}{M_k} - 1\right)^2

with E_k(x) the simulated ``consumption_grid_wh_per_km`` on cycle k (:func:`tractive.simulate`)
and M_k the measurement, by :func:`scipy.optimize.least_squares` (trust-region reflective, within
the bounds of :data:`FIT_BOUNDS`). With one measurement one parameter is fitted, with more up to as
many as there are measurements, in the order of :data:`DEFAULT_FIT` unless the user names them.

The default order is chosen on the EPA 2022 tests (``benchmarks/calibrate_epa.py --transfer``,
docs/validation.md): fitted on a car's city test and used to predict its highway test and back,
the drivetrain (gear) efficiency transfers best of the physical candidates (median 2.0 %, against
2.4 % for the auxiliary load, 2.6 % for the constant loss, 3.4–3.7 % for the charger efficiency
and the copper and iron losses): it scales the energy to the wheels and the energy back from
them as the lumped loss between motor and road does. The iron loss (∝ speed) then separates the
highway from the city, and the auxiliary load the time at rest. A default parameter that ends at
its bound without reproducing the measurements gives way to the next default (the gear
efficiency cannot exceed 1: a car more efficient than a lossless gear makes the generic motor
has a better motor, fitted by its iron loss); on the EPA tests this lowers the transfer's 90th
percentile from 6.7 to 6.1 % (docs/validation.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..cycles import load_cycle
from ..errors import InputError
from ..outputs.result import Result
from ..vehicle.params import Vehicle, parameter_names
from .range import check_drives

__all__ = ["DEFAULT_FIT", "FIT_BOUNDS", "CalibrationResult", "calibrate", "parse_measurement"]

#: The parameters fitted by default, in order: the first n for n measurements.
DEFAULT_FIT = (
    "drivetrain.gear_efficiency",
    "motor.losses.iron_fraction",
    "auxiliary.power_w",
)
#: Physical bounds of each parameter that may be fitted (others: :data:`_RELATIVE_BOUNDS` of its
#: value). Copper loss at peak torque up to 400 W per N·m (a quarter of the rating's power lost
#: at peak torque for a 250 N·m, 3000 rpm-base motor); iron loss up to 5 % of the rating at base
#: speed; an auxiliary load up to 3 kW (climate control on); charger 0.70–1; gear (with whatever
#: the model lumps between motor and road) 0.80–1.
FIT_BOUNDS: Mapping[str, tuple[float, float]] = {
    "motor.losses.copper_loss_w_per_nm": (1.0, 400.0),
    "motor.losses.iron_fraction": (0.0, 0.05),
    "motor.losses.windage_fraction": (0.0, 0.1),
    "motor.losses.constant_loss_w_per_nm": (0.0, 20.0),
    "auxiliary.power_w": (0.0, 3000.0),
    "charger.efficiency": (0.70, 1.0),
    "drivetrain.gear_efficiency": (0.80, 1.0),
    "tires.rolling_resistance_coefficient": (0.003, 0.03),
    "body.drag_coefficient": (0.15, 0.8),
    "road_load.a_n": (0.0, 2000.0),
    "road_load.c_n_per_mps2": (0.05, 2.0),
    "regen.driven_axle_braking_share": (0.0, 1.0),
}
#: Bounds of a parameter not in :data:`FIT_BOUNDS`: this factor below and above its value.
_RELATIVE_BOUNDS = 3.0
#: The fit must reproduce every measurement within this relative error [-].
TOLERANCE = 0.005


def parse_measurement(text: str) -> tuple[str, float]:
    """``"udds=150.2"`` → ("udds", 150.2) [Wh/km]; the cycle is a name or a CSV path."""
    name, sep, value = text.rpartition("=")
    if not sep or not name.strip():
        raise InputError(f"--measured {text!r}: expected CYCLE=WH_PER_KM, e.g. udds=145.3")
    try:
        wh = float(value)
    except ValueError:
        raise InputError(f"--measured {text!r}: {value!r} is not a number of Wh/km") from None
    if not (math.isfinite(wh) and 1.0 <= wh <= 10_000.0):
        raise InputError(f"--measured {text!r}: expected a consumption from 1 to 10000 Wh/km")
    return name.strip(), wh


@dataclass(frozen=True)
class CalibrationResult(Result):
    """A fitted vehicle and how well it reproduces the measurements: its ``series`` is one row
    per measured cycle (measured, before and after the fit), its ``plot`` the three side by side.

    Attributes
    ----------
    vehicle : Vehicle
        The fitted vehicle (every other value as given).
    fitted : dict
        Fitted key → value.
    initial : dict
        Fitted key → its value before the fit.
    measured_wh_per_km, predicted_wh_per_km, initial_wh_per_km : dict
        Cycle → grid energy per km [Wh/km]: measured, with the fitted values, before the fit.
    """

    vehicle: Vehicle
    fitted: dict[str, float]
    initial: dict[str, float]
    measured_wh_per_km: dict[str, float]
    predicted_wh_per_km: dict[str, float]
    initial_wh_per_km: dict[str, float]
    at_bound: tuple[str, ...] = field(default=())

    @property
    def summary(self) -> dict[str, Any]:
        """Plain values (the ``tractive calibrate --json`` object)."""
        errors = {c: 100.0 * (self.predicted_wh_per_km[c] / m - 1.0)
                  for c, m in self.measured_wh_per_km.items()}
        before = {c: 100.0 * (self.initial_wh_per_km[c] / m - 1.0)
                  for c, m in self.measured_wh_per_km.items()}
        return {
            "vehicle": self.vehicle.name,
            "fitted": dict(self.fitted),
            "initial": dict(self.initial),
            "at_bound": list(self.at_bound),
            "measured_grid_wh_per_km": dict(self.measured_wh_per_km),
            "predicted_grid_wh_per_km": dict(self.predicted_wh_per_km),
            "error_percent": errors,
            "initial_error_percent": before,
            "max_abs_error_percent": max(abs(e) for e in errors.values()),
        }

    @property
    def series(self) -> dict[str, list]:
        """One row per measured cycle: the grid energy per km measured, before and after the
        fit [Wh/km], and the fit's error [%]."""
        cycles = list(self.measured_wh_per_km)
        return {
            "cycle": cycles,
            "measured_grid_wh_per_km": [self.measured_wh_per_km[c] for c in cycles],
            "initial_grid_wh_per_km": [self.initial_wh_per_km[c] for c in cycles],
            "predicted_grid_wh_per_km": [self.predicted_wh_per_km[c] for c in cycles],
            "error_percent": [100.0 * (self.predicted_wh_per_km[c] / self.measured_wh_per_km[c]
                                       - 1.0) for c in cycles],
        }

    def _draw(self, ax):
        """Bars per cycle: measured, the vehicle as given, the fitted vehicle [Wh/km]."""
        s = self.series
        x = np.arange(len(s["cycle"]))
        for i, (key, label) in enumerate((("measured_grid_wh_per_km", "measured"),
                                          ("initial_grid_wh_per_km", "before the fit"),
                                          ("predicted_grid_wh_per_km", "fitted"))):
            ax.bar(x + (i - 1) * 0.27, s[key], width=0.27, label=label)
        ax.set_xticks(x, s["cycle"])
        ax.set_ylabel("Grid energy [Wh/km]")
        ax.set_title(f"{self.vehicle.name}: fitted {', '.join(self.fitted)}", fontsize=9)
        ax.legend(frameon=False, fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
        return ax


def _bounds(vehicle: Vehicle, key: str, value: float) -> tuple[float, float]:
    if key in FIT_BOUNDS:
        return FIT_BOUNDS[key]
    if value <= 0:
        raise InputError(f"--fit {key}: its value is {value:g}; only a positive parameter "
                         "without documented bounds can be fitted (within ×1/3 … ×3)")
    return value / _RELATIVE_BOUNDS, value * _RELATIVE_BOUNDS


def _value(vehicle: Vehicle, key: str) -> float:
    node: Any = vehicle
    for part in key.split("."):
        node = getattr(node, part, None)
    if not isinstance(node, (int, float)) or isinstance(node, bool):
        raise InputError(f"--fit {key}: the vehicle has no value for it (give it in the file)")
    return float(node)


def calibrate(
    vehicle: Vehicle,
    measurements: Sequence[tuple[str, float]],
    fit: Sequence[str] | None = None,
    strict: bool = True,
) -> CalibrationResult:
    """Fit *vehicle*'s parameters to measured grid energy per km.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle to fit.
    measurements : sequence of (cycle, Wh/km)
        Each a cycle (name or CSV path) and the grid energy per km measured on it [Wh/km].
    fit : sequence of str, optional
        Dotted keys to fit (:func:`tractive.vehicle.parameter_names`); by default the first
        ``len(measurements)`` of :data:`DEFAULT_FIT`. At most one per measurement.
    strict : bool
        Raise when the fit cannot reproduce the measurements within 0.5 % (the default);
        otherwise return the best fit within the bounds (for validation studies).

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InputError
        An unknown or duplicated key or cycle, more keys than measurements, a cycle the car
        cannot drive (:class:`~tractive.studies.range.CannotDriveError`: it covers less than 1 %
        of it, so it has no consumption there), or a fit that cannot reproduce the measurements
        within 0.5 % inside the bounds (the message names the parameter at its bound).
    """
    from scipy.optimize import least_squares

    from ..engine.simulate import simulate

    if not measurements:
        raise InputError("--measured: give at least one CYCLE=WH_PER_KM")
    cycles = {}
    for name, wh in measurements:
        cycle = load_cycle(name)
        if cycle.name in cycles:
            raise InputError(f"--measured {name}: that cycle is measured twice")
        cycles[cycle.name] = (cycle, float(wh))
    keys = list(fit) if fit else list(DEFAULT_FIT[: min(len(cycles), len(DEFAULT_FIT))])
    known = set(parameter_names())
    for key in keys:
        if key not in known:
            raise InputError(f"--fit {key}: unknown parameter; expected one of "
                             f"{', '.join(sorted(known))}")
    if len(set(keys)) != len(keys):
        raise InputError(f"--fit {', '.join(keys)}: a parameter is named twice")
    if len(keys) > len(cycles):
        raise InputError(f"--fit: {len(keys)} parameters from {len(cycles)} measurement"
                         f"{'s' if len(cycles) > 1 else ''}; fit at most one per measurement")
    if any(k.startswith("road_load.") for k in keys) and vehicle.road_load is None:
        raise InputError("--fit road_load.*: the vehicle has no [road_load] section")
    measured = np.array([wh for _, wh in cycles.values()])
    names = list(cycles)

    def fit_keys(keys: list[str], start_car: Vehicle) -> dict[str, Any]:
        x0 = np.array([_value(start_car, k) for k in keys])
        bounds = np.array([_bounds(vehicle, k, v) for k, v in zip(keys, x0, strict=True)])
        lo, hi = bounds[:, 0], bounds[:, 1]

        def car_at(x: np.ndarray) -> Vehicle:
            return start_car.with_updates(dict(zip(keys, map(float, x), strict=True)))

        def consumption(x: np.ndarray) -> np.ndarray:
            car = car_at(x)
            out = []
            for c, _ in cycles.values():
                run = simulate(car, c, model="backward").summary
                # a car that cannot drive a measured cycle has no consumption to fit to it
                check_drives(run, vehicle.name, c, context="" if np.array_equal(x, x0) else
                             "with " + ", ".join(f"{k} = {v:.6g}"
                                                 for k, v in zip(keys, x, strict=True)))
                out.append(run["consumption_grid_wh_per_km"])
            return np.array(out)

        def residual(x: np.ndarray) -> np.ndarray:
            return consumption(x) / measured - 1.0

        initial = consumption(x0)
        start = np.clip(x0, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))
        sol = least_squares(residual, start, bounds=(lo, hi),
                            x_scale=np.maximum(hi - lo, 1e-12), diff_step=1e-4, xtol=1e-10,
                            ftol=1e-12, gtol=1e-12, max_nfev=200)
        x = sol.x
        predicted = consumption(x)
        # at a bound: within a millionth of the parameter's range of it (the solver stays
        # inside the bounds and stops within its tolerances of one, e.g. 2e-9 W of 0 W)
        at_bound = tuple(k for k, v, a, b in zip(keys, x, lo, hi, strict=True)
                         if min(v - a, b - v) <= 1e-6 * (b - a))
        return {"keys": keys, "x0": x0, "x": x, "lo": lo, "hi": hi, "car": car_at(x),
                "initial": initial, "predicted": predicted, "at_bound": at_bound,
                "worst": float(np.max(np.abs(predicted / measured - 1.0)))}

    got = fit_keys(keys, vehicle)
    if not fit:
        # The default parameters in order. One that ends at its bound without reproducing the
        # measurements is the wrong lever for this car (e.g. one more efficient than a lossless
        # gear can make the generic motor): the next default not yet fitted replaces it, the
        # first back at the file's value, and is kept when it reproduces them better.
        spare = [k for k in DEFAULT_FIT if k not in keys]
        while got["worst"] > TOLERANCE and got["at_bound"] and spare:
            stuck = got["at_bound"][0]
            trial = fit_keys([spare.pop(0) if k == stuck else k for k in got["keys"]], vehicle)
            if trial["worst"] < got["worst"]:
                got = trial
    keys, x, lo, hi = got["keys"], got["x"], got["lo"], got["hi"]
    predicted, at_bound, worst = got["predicted"], got["at_bound"], got["worst"]
    if strict and worst > TOLERANCE:
        detail = ", ".join(f"{c} {p:.1f} Wh/km against {m:g} measured"
                           for c, p, m in zip(names, predicted, measured, strict=True))
        bound = (f"; {', '.join(at_bound)} at its bound "
                 f"({', '.join(f'{lo[keys.index(k)]:g}–{hi[keys.index(k)]:g}' for k in at_bound)})"
                 if at_bound else "")
        raise InputError(
            f"--measured: fitting {', '.join(keys)} cannot reproduce the measurements within "
            f"{100 * TOLERANCE:g} % ({detail}){bound}; fit other parameters (--fit KEY) or check "
            "the measurements and the vehicle")
    x0, initial = got["x0"], got["initial"]
    return CalibrationResult(
        vehicle=got["car"],
        fitted=dict(zip(keys, map(float, x), strict=True)),
        initial=dict(zip(keys, map(float, x0), strict=True)),
        measured_wh_per_km=dict(zip(names, map(float, measured), strict=True)),
        predicted_wh_per_km=dict(zip(names, map(float, predicted), strict=True)),
        initial_wh_per_km=dict(zip(names, map(float, initial), strict=True)),
        at_bound=at_bound,
    )
