"""The compiled engine's calls: one vehicle, packed rows, the limit columns of a kept series.

Each function hands packed inputs (:mod:`tractive.engine.packing`) to the compiled loop
(:mod:`tractive.engine.kernels.loop`) and returns its raw summary rows;
:mod:`tractive.engine.summary`
makes them into summaries.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..cycles import DriveCycle
from ..vehicle.params import Vehicle
from .packing import (
    DEFAULT_OCV,
    Packed,
    PairMemo,
    Route,
    compiled,
    direct,
    pack,
    route,
    single_calls,
)
from .summary import backward_block, backward_summary, check_model


def start_ocv(packed: Packed) -> float:
    """The open-circuit voltage [V] of the first packed vehicle at its starting SOC, as the
    engine takes it (:func:`~tractive.engine.kernels.battery.ocv_segments` and
    :func:`~tractive.engine.kernels.battery.battery_state`): the vehicle's own curve, or the
    default one scaled by its nominal voltage, linear between knots, the same operations in the
    same order (so the same float as the engine's OCV at the start of the first step)."""
    p = packed.params[0]
    if p["has_ocv"] > 0.0:
        n = int(p["ocv_points"])
        cs, cv, scale = packed.osoc[0, :n], packed.ov[0, :n], 1.0
    else:
        cs, cv, scale = DEFAULT_OCV[0], DEFAULT_OCV[1], float(p["nominal_voltage_v"])
    soc = float(p["soc_start"])
    seg = 0
    while seg < cs.size - 2 and soc > cs[seg + 1]:
        seg += 1
    slope = scale * (float(cv[seg + 1]) - float(cv[seg])) / (float(cs[seg + 1]) - float(cs[seg]))
    icept = scale * float(cv[seg]) - slope * float(cs[seg])
    return icept + slope * soc


def first_row(packed: Packed, cycle: DriveCycle) -> np.ndarray:
    """A series table for one vehicle with its first row (the cycle's start) written; the
    engine writes every later row. At the start no current flows: the OCV at the starting SOC
    (:func:`start_ocv`) is the terminal voltage too."""
    kb = compiled()
    rows = np.empty((cycle.speed_mps.size, kb.N_SERIES))
    rows[0] = 0.0
    idx = kb.SERIES_INDEX
    rows[0, idx["speed_mps"]] = cycle.speed_mps[0]
    rows[0, idx["soc"]] = packed.params[0]["soc_start"]
    rows[0, idx["battery_ocv_v"]] = rows[0, idx["battery_voltage_v"]] = start_ocv(packed)
    rows[0, idx["grade"]] = cycle.grade[0]
    rows[0, idx["temperature_cabin_c"]] = packed.params[0]["cabin_initial_c"]
    rows[0, idx["temperature_battery_c"]] = packed.params[0]["battery_initial_c"]
    return rows


def run_one(packed: Packed, cycle: DriveCycle, forward: bool, kp: float, ki: float,
             keep: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(engine summary, achieved speeds, series table or None) of one packed vehicle."""
    kb = compiled()
    r = route(cycle)
    raw = np.empty(kb.N_SUMMARY)
    speed = np.empty(r.target.size)
    rows = first_row(packed, cycle) if keep else np.empty((0, kb.N_SERIES))
    kb.run_one(r.dt, r.target, r.route, packed.params, packed.mspd, packed.mtrq, packed.meff,
               packed.mgen, packed.osoc, packed.ov, DEFAULT_OCV[0], DEFAULT_OCV[1], forward,
               kp, ki, raw, speed, rows, keep)
    return raw, speed, rows if keep else None


class Plan(NamedTuple):
    """One vehicle's compiled call over one cycle, as :func:`plan` keeps it for the next call:
    the machine code for its arguments' types (:func:`~tractive.engine.packing.direct`) and
    every argument, its output *row* the last (``call(*args)`` writes *row*).

    The row is the plan's own, written again by every call: read it before anything else can
    run the plan (a call holds the GIL throughout, and a plan's calls all write the same
    numbers: one vehicle, one cycle, one driver)."""

    #: what else the call depends on (the driver, the tolerance band), compared on each use
    key: Any
    call: Any
    args: tuple[Any, ...]
    row: np.ndarray
    packed: Packed
    #: the series' arrays that are the cycle's own (time, target speed)
    extra: dict[str, np.ndarray]


def plan(memo: PairMemo, car: Vehicle, cycle: DriveCycle, initial_soc: float | None, key: Any,
         make: Any) -> Plan:
    """*car*'s plan over *cycle* from *memo* if it was made with an equal *key*; else
    ``make(packed, route, cycle, key)`` (which must not keep *cycle*), kept in *memo* while the
    car and the cycle live (at the car's own initial SOC only: another is packed and checked
    each time). A call repeated with the same vehicle and cycle then looks up one entry instead
    of the packed vehicle, the route and the cycle's terms, and skips numba's dispatch."""
    if initial_soc is None:
        hit = memo.peek(car, cycle)
        if hit is not None and (hit.key is key or hit.key == key):
            return hit
    made = make(pack([car], initial_soc), route(cycle), cycle, key)
    if initial_soc is None:
        memo.put(car, cycle, made)
    return made


def backward_plan(packed: Packed, r: Route, cycle: DriveCycle, key: Any) -> Plan:
    """The plan of the backward model's single call
    (:func:`~tractive.engine.kernels.single.backward_row`, its row read by
    :func:`~tractive.engine.summary.backward_summary`)."""
    reader = backward_summary()
    row = np.empty(reader.order.size)
    args = (r.dt, r.target, r.route, packed.params, packed.mspd, packed.mtrq, packed.meff,
            packed.mgen, packed.osoc, packed.ov, DEFAULT_OCV[0], DEFAULT_OCV[1], reader.order,
            reader.slots, r.duration_s, r.total_distance_m, row)
    return Plan(key, direct(single_calls().backward_row, args), args, row, packed,
                {"time_s": cycle.time_s, "speed_target_mps": cycle.speed_mps})


class EngineRun:
    """One packed vehicle's run over a cycle, to be repeated on demand: its series table
    (:meth:`rows`, the engine run again keeping its rows: the same run, the same numbers) and the
    limit columns of that table (:meth:`fill_limits`), for a result's :class:`Series` made on
    first read."""

    __slots__ = ("cycle", "forward", "ki", "kp", "packed")

    def __init__(self, packed: Packed, cycle: DriveCycle, forward: bool, kp: float,
                 ki: float) -> None:
        self.packed, self.cycle, self.forward, self.kp, self.ki = packed, cycle, forward, kp, ki

    def rows(self) -> np.ndarray:
        """The series table of the run (every row the engine writes)."""
        return run_one(self.packed, self.cycle, self.forward, self.kp, self.ki, True)[2]

    def fill_limits(self, table: np.ndarray) -> None:
        """Fill the limit columns of *table* (made by :meth:`rows`)."""
        r, packed = route(self.cycle), self.packed
        compiled().limit_series(r.dt, r.route, packed.params, packed.mspd, packed.mtrq,
                               packed.meff, packed.mgen, table)


def run_rows(params: np.ndarray, structure: Vehicle, cycle: DriveCycle, *,
              model: str = "backward", kp: float = 1.0, ki: float = 0.1) -> np.ndarray:
    """Engine summaries (shape (k, len(SUMMARY_KEYS) − 1), the fields of SUMMARY_KEYS after
    ``cycle``) of k parameter records sharing *structure*'s efficiency map and OCV curve (see
    :func:`param_rows`)."""
    check_model(model)
    one = pack([structure], None)       # its one-row tables serve every record
    packed = Packed(params=np.ascontiguousarray(params), mspd=one.mspd, mtrq=one.mtrq,
                     meff=one.meff, mgen=one.mgen, osoc=one.osoc, ov=one.ov)
    raw = run_packed(packed, cycle, model == "forward", kp, ki)
    return backward_block(raw, packed.params, cycle)


def run_packed(packed: Packed, cycle: DriveCycle, forward: bool, kp: float,
                ki: float) -> np.ndarray:
    """Engine summaries (k, N_SUMMARY) of packed vehicles, in parallel."""
    kb = compiled()
    r = route(cycle)
    raw = np.empty((packed.params.shape[0], kb.N_SUMMARY))
    kb.run_many(r.dt, r.target, r.route, packed.params, packed.mspd, packed.mtrq, packed.meff,
                packed.mgen, packed.osoc, packed.ov, DEFAULT_OCV[0], DEFAULT_OCV[1], forward,
                kp, ki, raw)
    return raw
