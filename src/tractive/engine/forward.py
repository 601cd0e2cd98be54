r"""Forward simulation: a driver follows the cycle in a car with limits; its speed is integrated.

The backward model (:mod:`tractive.engine.simulate`) imposes the cycle's speed and flags the steps
where the car could not have done it. Here the speed is the car's own. At every step a driver model
(feed-forward of the demanded acceleration and the resistance, plus PI on the speed error with
anti-windup) asks for a force at the wheels; the car gives it within the motor's torque–speed
envelope, the battery's discharge power (after motor losses and auxiliaries) and the driven tires'
traction μ·N_d with weight transfer (:mod:`tractive.physics.traction`); braking takes regeneration
(within the generating envelope, the charge limit, the fade, the axle's share and the driven tires'
grip) and friction brakes (within μ·m·g·cos θ). The equation of motion is integrated with the step
conventions of the backward model (forces at the step's mean speed — the implicit midpoint rule
m_eq(v_{j+1} − v_j)/Δt = F − F_res(v̄)), so the energy bookkeeping is the same: with no limit
binding the two models give the same energies, and the energy balance closes the same way,

.. math::

    E_{battery} = E_{wheel,net} + L_{gear} + L_{motor} + L_{battery} + L_{brakes} + E_{aux},\qquad
    E_{wheel,net} = E_{RR} + E_{AD} + E_G + E_{inertia}

The result reports the achieved against the demanded speed, how long and where limits bound, the
EPA tolerance band (``trace_met``: no excursion of 2 s or more beyond 2 mph / 1 s of the trace),
the SAE J2951 drive-quality metrics (:mod:`tractive.engine.drivequality`) and the time and distance
missed. The time loop is compiled (:mod:`tractive.engine.kernels.loop`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..cycles import DriveCycle, load_cycle
from ..errors import InputError, require
from ..outputs.result import frozen_from_dict
from ..units import MPS_TO_KMH
from ..vehicle.files import load_vehicle
from ..vehicle.params import Vehicle
from .calls import EngineRun, Plan, plan
from .drivequality import (
    J2951_SUMMARY_KEYS,
    DriveQuality,
    ToleranceCheck,
    TraceTolerance,
)
from .packing import (
    DEFAULT_OCV,
    Memo,
    Packed,
    PairMemo,
    Route,
    compiled,
    direct,
    route,
    single_calls,
)
from .results import CycleFigures, Series
from .summary import SUMMARY_KEYS, SingleSummary

__all__ = [
    "FORWARD_SERIES_KEYS",
    "FORWARD_SUMMARY_KEYS",
    "DriverModel",
    "ForwardResult",
    "simulate_forward",
]

Array = NDArray[np.float64]

#: Keys the forward model adds to :data:`tractive.engine.simulate.SUMMARY_KEYS`.
FORWARD_SUMMARY_KEYS = (
    "model",
    "time_missed_s",
    "time_outside_tolerance_s",
    "longest_excursion_s",
    "tolerance_excursions",
    "max_speed_error_kmh",
    "j2951_er_percent",
    "j2951_dr_percent",
    "j2951_eer_percent",
    "j2951_ascr_percent",
    "j2951_iwr_percent",
    "j2951_rmsse_mps",
    "j2951_rmsse_kmh",
    "j2951_cycle_energy_target_j",
    "j2951_cycle_energy_driven_j",
    "j2951_inertial_work_target_j",
    "j2951_inertial_work_driven_j",
)

#: Per-sample series of :meth:`ForwardResult.to_dataframe` (step quantities at the sample that
#: ends the step; the first sample has zeros).
FORWARD_SERIES_KEYS = (
    "time_s", "speed_mps", "speed_target_mps", "distance_m", "grade",
    "acceleration_mps2", "force_rolling_n", "force_grade_n", "force_aero_n", "force_inertia_n",
    "force_total_n", "power_wheel_w", "motor_speed_rpm", "motor_torque_nm", "motor_max_torque_nm",
    "power_motor_shaft_w", "power_motor_electrical_w", "loss_gear_w", "loss_motor_w",
    "power_friction_brake_w", "power_aux_w", "power_battery_terminal_w", "loss_battery_w",
    "power_battery_chemical_w", "battery_current_a", "battery_ocv_v", "battery_voltage_v", "soc",
    "force_demand_n", "force_drive_limit_n", "force_brake_limit_n", "force_traction_limit_n",
    "normal_load_driven_n", "battery_power_limit_w", "battery_charge_limit_w", "limited_by",
    "moving_fraction", "power_hvac_w", "power_battery_heater_w", "temperature_cabin_c",
    "temperature_battery_c",
)

#: Codes of the ``limited_by`` series: which bound the car met at a step.
LIMITED_BY = {0: "none", 1: "motor", 2: "battery", 3: "traction", 4: "brake traction"}


@dataclass(frozen=True)
class DriverModel:
    r"""The driver: feed-forward plus PI on the speed error, with anti-windup.

    The driver asks for the end speed of each step

    .. math::

        v_{des} = v_j + \Delta t\,\Big(\frac{v_{c,j+1} - v_{c,j}}{\Delta t}
                  + K_p\,e_j + K_i\!\int e\,dt\Big),\qquad e_j = v_{c,j} - v_j

    and the force that takes (m_eq·a + F_res at the step's mean speed). K_p·Δt is capped at 1
    (a deadbeat correction of the error within one step); the integral only runs while the car
    gives what is asked (conditional integration) and is reset while the cycle stands still.

    Attributes
    ----------
    proportional_gain_per_s : float
        K_p [1/s], > 0. The default 1/s corrects an error within one step of a 1 Hz cycle.
    integral_gain_per_s2 : float
        K_i [1/s²], ≥ 0, with K_i·Δt² ≤ 0.25 for a stable loop at the cycle's longest step.
    """

    proportional_gain_per_s: float = 1.0
    integral_gain_per_s2: float = 0.1

    def __post_init__(self) -> None:
        kp, ki = self.proportional_gain_per_s, self.integral_gain_per_s2
        require(isinstance(kp, (int, float)) and not isinstance(kp, bool)
                and math.isfinite(kp) and kp > 0,
                "driver.proportional_gain_per_s", kp, "a finite gain > 0 1/s")
        require(isinstance(ki, (int, float)) and not isinstance(ki, bool)
                and math.isfinite(ki) and ki >= 0,
                "driver.integral_gain_per_s2", ki, "a finite gain ≥ 0 1/s²")


_DEFAULT_DRIVER = DriverModel()            # frozen: one instance serves every call
_DEFAULT_TOLERANCE = TraceTolerance()


@dataclass(frozen=True)
class ForwardResult(CycleFigures):
    """A vehicle driven over a cycle by the driver model.

    Attributes
    ----------
    vehicle : Vehicle
    cycle : DriveCycle
        The target (demanded) cycle.
    driven : DriveCycle
        The speed the car actually achieved, at the cycle's times.
    summary : dict
        :data:`tractive.engine.simulate.SUMMARY_KEYS` with the forward model's meanings (below) and
        :data:`FORWARD_SUMMARY_KEYS`. ``distance_m`` and the consumptions are of the distance
        driven; ``trace_met`` is the tolerance band kept (and the battery not depleted);
        ``trace_miss_steps`` and ``trace_miss_time_s`` count the steps at which a limit bound;
        ``max_force_shortfall_n`` is the most force the driver asked for and did not get,
        ``max_power_shortfall_w`` that times the mean speed it asked for.
    series : mapping of str to ndarray
        :data:`FORWARD_SERIES_KEYS`.
    quality : DriveQuality
        SAE J2951 metrics.
    tolerance : ToleranceCheck
        The EPA tolerance band check.
    engine_output : tuple of float
        The J2951 metrics and the tolerance check as the compiled run returned them, from which
        :attr:`quality` and :attr:`tolerance` are read (made on first read: the metrics
        themselves are computed in the run and are in ``summary``).
    """

    vehicle: Vehicle
    cycle: DriveCycle
    summary: dict[str, Any]
    series: Mapping[str, np.ndarray] = field(repr=False, compare=False)
    tolerance_spec: TraceTolerance = field(repr=False, default_factory=TraceTolerance)
    #: The compiled call's output (the engine's summary, the J2951 metrics, the tolerance check,
    #: the time missed; see ``_layout``): :attr:`quality` and :attr:`tolerance` read it.
    engine_output: tuple[float, ...] = field(repr=False, compare=False, default=())

    @cached_property
    def quality(self) -> DriveQuality:
        """The SAE J2951 drive-quality metrics (computed in the run; this is their record)."""
        layout = _layout()
        return DriveQuality.from_array(list(self.engine_output[:layout.tolerance - layout.quality]))

    @cached_property
    def tolerance(self) -> ToleranceCheck:
        """The EPA tolerance-band check (computed in the run; this is its record)."""
        layout = _layout()
        return ToleranceCheck.from_array(list(self.engine_output[layout.tolerance - layout.quality:
                                                                 layout.lag - layout.quality]))

    @property
    def driven(self) -> DriveCycle:
        """The speed the car achieved, at the cycle's times, as a cycle (on the route's grade)."""
        return DriveCycle(self.cycle.time_s, self.series["speed_mps"], self.cycle.grade,
                          name=f"{self.cycle.name} (driven)",
                          provenance=f"tractive forward model on {self.cycle.name}")

    def to_dataframe(self):
        """The time series as a table, one row per cycle sample (plus ``limited_by`` as text)."""
        import pandas as pd

        df = pd.DataFrame({k: self.series[k] for k in FORWARD_SERIES_KEYS})
        df["limited_by"] = [LIMITED_BY[int(c)] for c in self.series["limited_by"]]
        return df

    def _draw(self, ax, kind: str = "overview"):
        """Plot the result: ``plot(ax=None, kind="overview")``.

        Parameters
        ----------
        ax : matplotlib Axes or array of 4 Axes, optional
            Where to draw; a new figure when omitted.
        kind : {"overview", "speed", "force", "power", "soc", "energy"}
            See :func:`tractive.engine.plotting.plot_forward`; ``overview``: speed, force, power
            with SOC, and the energy bars.

        Returns
        -------
        matplotlib Axes or array of Axes
        """
        from .plotting import plot_forward

        return plot_forward(self, ax, kind)


def simulate_forward(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    cycle: DriveCycle | str | os.PathLike[str],
    *,
    driver: DriverModel | None = None,
    tolerance: TraceTolerance | None = None,
    initial_soc: float | None = None,
) -> ForwardResult:
    r"""Drive *vehicle* over *cycle* with the driver model, within every limit of the car.

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
        A vehicle, or what :func:`tractive.load_vehicle` takes.
    cycle : DriveCycle, str or path
        The demanded cycle, or what :func:`tractive.load_cycle` takes.
    driver : DriverModel, optional
        The driver's gains (the defaults of :class:`DriverModel` when omitted).
    tolerance : TraceTolerance, optional
        The speed–time band that decides ``trace_met`` (EPA's 2 mph, 1 s, excursions < 2 s).
    initial_soc : float, optional
        SOC at the start [-]; the battery's when omitted.

    Returns
    -------
    ForwardResult
        ``.summary`` (the keys of :data:`tractive.engine.simulate.SUMMARY_KEYS` and
        :data:`FORWARD_SUMMARY_KEYS`), ``.series``, ``.driven``, ``.quality``,
        ``.to_dataframe()``, ``.plot()``.

    Notes
    -----
    At no step does the applied force exceed the envelope, battery or traction bounds of that
    step; the energy balance closes to rounding. The grade is taken per step of time, as in the
    backward model (a car that falls behind meets the cycle's grade at the cycle's time).
    """
    driver = _DEFAULT_DRIVER if driver is None else driver
    tolerance = _DEFAULT_TOLERANCE if tolerance is None else tolerance
    if not isinstance(driver, DriverModel):
        raise InputError(f"driver: expected a DriverModel, got {type(driver).__name__}")
    if not isinstance(tolerance, TraceTolerance):
        raise InputError(f"tolerance: expected a TraceTolerance, got {type(tolerance).__name__}")
    car = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    cyc = cycle if isinstance(cycle, DriveCycle) else load_cycle(cycle)
    one = plan(_PLANS, car, cyc, initial_soc, (driver, tolerance), _forward_plan)
    one.call(*one.args)
    values, reader = one.row.tolist(), _layout().summary
    summary = reader(values, cyc.name, "forward")
    series = Series(None, one.extra, FORWARD_SERIES_KEYS,
                    run=EngineRun(one.packed, cyc, True, float(driver.proportional_gain_per_s),
                                  float(driver.integral_gain_per_s2)))
    return frozen_from_dict(ForwardResult, {
        "vehicle": car, "cycle": cyc, "summary": summary, "series": series,
        "tolerance_spec": tolerance, "engine_output": tuple(values[reader.tail:])})


#: The forward model's single calls, per vehicle and cycle (:func:`tractive.engine.calls.plan`).
_PLANS = PairMemo()


def _forward_plan(packed: Packed, r: Route, cycle: DriveCycle,
                  key: tuple[DriverModel, TraceTolerance]) -> Plan:
    """The plan of the compiled forward call
    (:func:`~tractive.engine.kernels.single.forward_row`) of one vehicle over *cycle* with the
    driver and tolerance band of *key*: the gains as floats (an integer gain would make numba
    compile another version)."""
    driver, tolerance = key
    terms, band = _quality_terms(cycle, tolerance)
    layout = _layout()
    reader = layout.summary
    row = np.empty(reader.order.size)
    args = (r.time_s, r.dt, r.target, r.distance_m, r.route, packed.params, packed.mspd,
            packed.mtrq, packed.meff, packed.mgen, packed.osoc, packed.ov, DEFAULT_OCV[0],
            DEFAULT_OCV[1], float(driver.proportional_gain_per_s),
            float(driver.integral_gain_per_s2), terms, band, float(tolerance.max_excursion_s),
            layout.size, reader.order, reader.slots, r.duration_s, r.total_distance_m, row)
    return Plan(key, direct(single_calls().forward_row, args), args, row, packed,
                {"time_s": cycle.time_s, "speed_target_mps": cycle.speed_mps})


@dataclass(frozen=True)
class _Layout:
    """The output of the compiled forward call: the engine's summary, the J2951 metrics from
    ``quality``, the tolerance check from ``tolerance``, the time missed at ``lag`` (``size``
    in all), and how :func:`simulate_forward` reads its summary from the row gathered from it
    (the J2951 and tolerance sections follow the summary's numbers, as the row's tail)."""

    size: int
    quality: int
    tolerance: int
    lag: int
    summary: SingleSummary


@lru_cache(maxsize=1)
def _layout() -> _Layout:
    kb, kt = compiled(), _kt()
    quality = kb.N_SUMMARY
    tolerance = quality + kb.J2951_SIZE
    lag = tolerance + kb.TOLERANCE_SIZE
    index = {"time_missed_s": lag, "time_outside_tolerance_s": tolerance + kt.T_OUTSIDE,
             "longest_excursion_s": tolerance + kt.T_LONGEST,
             "tolerance_excursions": tolerance + kt.T_COUNT,
             "max_speed_error_kmh": kb.SUMMARY_INDEX["max_speed_error_mps"]}
    kmh = ["max_speed_error_kmh"]
    for key, i, scale in _j2951_index():
        index[key] = quality + i
        if scale != 1.0:
            if scale != MPS_TO_KMH:
                raise ValueError(f"{key}: a unit other than km/h from m/s ({scale})")
            kmh.append(key)
    own = tuple(k for k in FORWARD_SUMMARY_KEYS if k not in SUMMARY_KEYS and k != "model")
    reader = SingleSummary(own, index, tolerance + kt.T_WITHIN,
                           ints=("tolerance_excursions",), kmh=kmh, tail=range(quality, lag))
    return _Layout(size=lag + 1, quality=quality, tolerance=tolerance, lag=lag, summary=reader)


_TERMS = Memo()     # per cycle: {(band speed, band time): (J2951 terms, tolerance band)}


def _quality_terms(cycle: DriveCycle, tolerance: TraceTolerance) -> tuple[Any, Any]:
    """The target's J2951 terms and tolerance band, computed once per cycle and tolerance, as
    plain tuples (the compiled code reads them by position; a named tuple would cost numba
    some 3 µs a call to type)."""
    per = _TERMS.get(cycle, _no_terms)
    key = (tolerance.speed_mps, tolerance.time_s)
    hit = per.get(key)
    if hit is None:
        kq = _kq()
        t = np.ascontiguousarray(cycle.time_s, dtype=float)
        v = np.ascontiguousarray(cycle.speed_mps, dtype=float)
        hit = per[key] = (tuple(kq.target_terms(t, v)),
                          tuple(_kt().tolerance_terms(t, v, float(key[0]), float(key[1]))))
    return hit


def _no_terms(_cycle: DriveCycle) -> dict[tuple[float, float], Any]:
    return {}


@lru_cache(maxsize=1)
def _kq() -> Any:
    """The compiled drive-quality module, :mod:`tractive.engine.kernels.j2951` (numba on first
    use)."""
    from .kernels import j2951

    return j2951


@lru_cache(maxsize=1)
def _kt() -> Any:
    """The compiled tolerance check, :mod:`tractive.engine.kernels.tolerance` (numba on first
    use)."""
    from .kernels import tolerance

    return tolerance


def _forward_extra(raw: Any, q: Any, t: Any, lag: Any) -> dict[str, Any]:
    """The forward model's own summary entries from the engine's summary, the J2951 metrics and
    the tolerance check (their compiled layouts): on one vehicle's rows, Python numbers; on
    the rows of many (2-D), one array per key."""
    kt = _kt()
    qi = _j2951_index()
    i_err = compiled().SUMMARY_INDEX["max_speed_error_mps"]
    if np.ndim(q) == 1:
        qv, tv = q.tolist(), t.tolist()
        out: dict[str, Any] = {
            "time_missed_s": float(lag),
            "time_outside_tolerance_s": tv[kt.T_OUTSIDE],
            "longest_excursion_s": tv[kt.T_LONGEST],
            "tolerance_excursions": int(tv[kt.T_COUNT]),
            "max_speed_error_kmh": raw.item(i_err) * MPS_TO_KMH,
        }
        for key, i, scale in qi:
            out[key] = qv[i] * scale if scale != 1.0 else qv[i]
        return out
    out = {
        "time_missed_s": lag,
        "time_outside_tolerance_s": t[:, kt.T_OUTSIDE],
        "longest_excursion_s": t[:, kt.T_LONGEST],
        "tolerance_excursions": t[:, kt.T_COUNT].astype(np.int64),
        "max_speed_error_kmh": raw[:, i_err] * MPS_TO_KMH,
    }
    for key, i, scale in qi:
        out[key] = q[:, i] * scale if scale != 1.0 else q[:, i]
    return out


@lru_cache(maxsize=1)
def _j2951_index() -> tuple[tuple[str, int, float], ...]:
    """(summary key, index in the compiled metrics, scale) of each J2951 summary entry."""
    index = {name: i for i, name in enumerate(_kq().J2951_FIELDS)}
    return tuple((key, index[name], scale) for key, name, scale in J2951_SUMMARY_KEYS)


def forward_block(packed, cars: Sequence[Vehicle], cycle: DriveCycle) -> dict[str, Any]:
    """Forward summary columns of packed vehicles (the default driver and tolerance), run in
    parallel: the keys of SUMMARY_KEYS and FORWARD_SUMMARY_KEYS, one array each."""
    kt = _kt()
    from .summary import backward_block, summary_columns

    kb = compiled()
    driver, tolerance = _DEFAULT_DRIVER, _DEFAULT_TOLERANCE
    r = route(cycle)
    terms, band = _quality_terms(cycle, tolerance)
    k = packed.params.shape[0]
    raw = np.empty((k, kb.N_SUMMARY))
    q = np.empty((k, kb.J2951_SIZE))
    t = np.empty((k, kb.TOLERANCE_SIZE))
    lag = np.empty(k)
    kb.run_many_forward(np.ascontiguousarray(cycle.time_s, dtype=float), r.dt, r.target,
                        np.ascontiguousarray(cycle.distance_m, dtype=float), r.route,
                        packed.params, packed.mspd, packed.mtrq, packed.meff, packed.mgen,
                        packed.osoc, packed.ov, DEFAULT_OCV[0], DEFAULT_OCV[1],
                        driver.proportional_gain_per_s, driver.integral_gain_per_s2, terms, band,
                        float(tolerance.max_excursion_s), raw, q, t, lag)
    columns = summary_columns(backward_block(raw, packed.params, cycle), cycle.name)
    columns["trace_met"] = (t[:, kt.T_WITHIN] != 0.0) & ~columns["battery_depleted"]
    columns["model"] = ["forward"] * k
    columns.update(_forward_extra(raw, q, t, lag))
    return columns


def forward_columns(blocks: Sequence[Mapping[str, Any]], cycle_name: str) -> dict[str, Any]:
    """Columns of a forward summary table from the blocks of :func:`forward_block`."""
    keys = list(SUMMARY_KEYS) + [k for k in FORWARD_SUMMARY_KEYS if k not in SUMMARY_KEYS]
    out: dict[str, Any] = {}
    for key in keys:
        parts = [b[key] for b in blocks]
        out[key] = ([x for p in parts for x in p] if key in ("cycle", "model")
                    else np.concatenate(parts))
    return out
