"""The summary of a run: its keys, and the engine's summary rows made into them.

:data:`SUMMARY_KEYS` are the keys of every result's ``summary`` (and of ``tractive cycle --json``);
:data:`SERIES_KEYS` the columns of its time series. The compiled loop writes one row of
:data:`tractive.engine.kernels.records.SUMMARY_FIELDS` per vehicle; the functions here add what is
computed from them (duration, consumption per km, the shortfall keys) and type each key (bool,
int, float), for one vehicle (:class:`SingleSummary`) or as columns for many
(:func:`summary_columns`).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np

from ..cycles import DriveCycle
from ..errors import InputError
from ..units import WH_TO_J
from .packing import compiled, single_calls

#: The simulation models: the demand of the one engine step.
MODELS = ("forward", "backward")
#: The model of :func:`simulate`, :func:`simulate_many` and ``tractive cycle`` by default.
DEFAULT_MODEL = "forward"

def check_model(model: str) -> str:
    """*model* if it is one of :data:`MODELS`, else an :class:`InputError` naming it."""
    if not isinstance(model, str) or model not in MODELS:
        raise InputError(f"model = {model!r}: expected one of {', '.join(MODELS)}")
    return model


#: The keys of :attr:`CycleResult.summary` (and of ``tractive cycle --model backward --json``),
#: in order; the forward model's summary has these and
#: :data:`tractive.engine.forward.FORWARD_SUMMARY_KEYS`.
SUMMARY_KEYS = (
    "cycle",
    "duration_s",
    "distance_m",
    "energy_wheel_positive_j",
    "energy_wheel_negative_j",
    "energy_battery_j",
    "energy_grid_j",
    "consumption_battery_wh_per_km",
    "consumption_grid_wh_per_km",
    "regen_recovered_j",
    "trace_met",
    "energy_wheel_net_j",
    "energy_rolling_j",
    "energy_aero_j",
    "energy_grade_j",
    "energy_inertia_j",
    "loss_gear_j",
    "loss_motor_j",
    "loss_battery_j",
    "loss_brakes_j",
    "energy_aux_j",
    "soc_start",
    "soc_end",
    "battery_depleted",
    "trace_miss_steps",
    "trace_miss_time_s",
    "max_force_shortfall_n",
    "max_power_shortfall_w",
    "max_motor_power_shortfall_w",
    "max_battery_power_shortfall_w",
    "limited_by_motor_steps",
    "limited_by_battery_steps",
    "limited_by_traction_steps",
    "limited_by_brake_traction_steps",
    "stalled_time_s",
    "distance_target_m",
    "distance_missed_m",
    "regen_refused_soc_j",
    "energy_aux_unserved_j",
    "energy_hvac_j",
    "energy_battery_heater_j",
    "energy_hvac_unserved_j",
    "temperature_cabin_end_c",
    "temperature_battery_end_c",
)

#: Per-sample time series of :meth:`CycleResult.to_dataframe` (step quantities are given at the
#: sample that ends the step; the first sample has zeros). ``speed_mps`` is the speed achieved,
#: ``speed_target_mps`` the cycle's; ``grade`` the route's at the car's position.
SERIES_KEYS = (
    "time_s",
    "speed_mps",
    "speed_target_mps",
    "distance_m",
    "acceleration_mps2",
    "grade",
    "force_rolling_n",
    "force_grade_n",
    "force_aero_n",
    "force_inertia_n",
    "force_total_n",
    "power_wheel_w",
    "motor_speed_rpm",
    "motor_torque_nm",
    "motor_max_torque_nm",
    "power_motor_shaft_w",
    "power_motor_electrical_w",
    "loss_gear_w",
    "loss_motor_w",
    "power_friction_brake_w",
    "power_aux_w",
    "power_battery_terminal_w",
    "loss_battery_w",
    "power_battery_chemical_w",
    "battery_current_a",
    "battery_ocv_v",
    "battery_voltage_v",
    "soc",
    "trace_miss",
    "force_shortfall_n",
    "power_hvac_w",
    "power_battery_heater_w",
    "temperature_cabin_c",
    "temperature_battery_c",
)



_BOOL_KEYS = frozenset({"trace_met", "battery_depleted"})
_INT_KEYS = frozenset({"trace_miss_steps", "limited_by_motor_steps", "limited_by_battery_steps",
                       "limited_by_traction_steps", "limited_by_brake_traction_steps"})


def _consumption(energy_j: np.ndarray, distance_m: np.ndarray) -> np.ndarray:
    """Energy per distance [Wh/km]; NaN where nothing was driven (undefined)."""
    # (a distance of a few ulps over an energy overflows to inf: defined, and no warning)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return np.where(distance_m > 0.0, energy_j / WH_TO_J / (distance_m / 1000.0), np.nan)


def backward_block(raw: np.ndarray, params: np.ndarray, cycle: DriveCycle) -> np.ndarray:
    """The fields of SUMMARY_KEYS after ``cycle`` (k rows) from engine summaries."""
    kb = compiled()
    f = kb.SUMMARY_INDEX

    def c(name: str) -> np.ndarray:
        return raw[:, f[name]]

    distance = c("distance_m")
    target = cycle.total_distance_m
    depleted = c("battery_depleted")
    met = ((c("limited_steps") == 0.0) & (depleted == 0.0)).astype(float)
    cols = {
        "duration_s": np.full(raw.shape[0], cycle.duration_s),
        "distance_m": distance,
        "consumption_battery_wh_per_km": _consumption(c("energy_battery_j"), distance),
        "consumption_grid_wh_per_km": _consumption(c("energy_grid_j"), distance),
        "trace_met": met,
        "soc_start": params["soc_start"],
        "trace_miss_steps": c("limited_steps"),
        "trace_miss_time_s": c("limited_time_s"),
        "distance_target_m": np.full(raw.shape[0], target),
        "distance_missed_m": target - distance,
    }
    out = np.empty((raw.shape[0], len(SUMMARY_KEYS) - 1))
    for i, key in enumerate(SUMMARY_KEYS[1:]):
        out[:, i] = cols[key] if key in cols else c(key)
    return out


class SingleSummary:
    """How one vehicle's summary is read from the row a compiled single call writes.

    The call (:mod:`tractive.engine.kernels.single`) gathers into its row, by :attr:`order`,
    every number of the summary in the order of its keys (:data:`SUMMARY_KEYS`, ``model``, then
    the model's own keys), the value that says the trace was met, and then whatever else the
    caller asks for (*tail*), and computes in place, at the places :attr:`slots` gives, the keys
    that are not the engine's (duration, consumption per km, ``trace_met``, the start SOC, the
    target and missed distances, the km/h values). Here the types (bool, int, text) are set on
    the row's list and the dict is made in one go.

    Parameters
    ----------
    keys : tuple of str
        Every summary key after :data:`SUMMARY_KEYS` and ``model`` (the model's own).
    index : mapping of str to int
        Where the call's output holds each of *keys* (an engine summary field at its own index
        in :data:`~tractive.engine.kernels.records.SUMMARY_FIELDS`).
    met : int
        Where it holds the value that says the trace was met: nonzero, or with *met_if_zero*
        zero (``trace_met`` is that and the battery not depleted).
    ints, kmh : optional
        Which of *keys* are counts; which are given in km/h from a value in m/s (two at most).
    tail : sequence of int, optional
        Outputs gathered after the summary's (at :attr:`tail` in the row), left as they are.
    """

    __slots__ = ("bools", "ints", "keys", "model", "order", "slots", "tail")

    #: the keys the call computes (their gathered values are placeholders)
    COMPUTED = ("duration_s", "consumption_battery_wh_per_km", "consumption_grid_wh_per_km",
                "trace_met", "soc_start", "distance_target_m", "distance_missed_m")
    #: the engine's counts among SUMMARY_KEYS
    COUNTS = ("trace_miss_steps", "limited_by_motor_steps", "limited_by_battery_steps",
              "limited_by_traction_steps", "limited_by_brake_traction_steps")

    def __init__(self, keys: Sequence[str], index: dict[str, int], met: int, *,
                 met_if_zero: bool = False, ints: Sequence[str] = (), kmh: Sequence[str] = (),
                 tail: Sequence[int] = ()) -> None:
        f = compiled().SUMMARY_INDEX
        own = dict(index, trace_miss_steps=f["limited_steps"],
                   trace_miss_time_s=f["limited_time_s"], cycle=0, model=0)
        own.update((k, 0) for k in self.COMPUTED)
        self.keys = (*SUMMARY_KEYS, "model", *keys)
        at = {k: i for i, k in enumerate(self.keys)}
        take = [own.get(k, f.get(k)) for k in self.keys] + [met]
        if None in take:
            raise ValueError(f"SingleSummary: no output for {self.keys[take.index(None)]!r}")
        if len(kmh) > 2:
            raise ValueError(f"SingleSummary: at most two km/h values, got {len(kmh)}")
        #: where the row's numbers come from in the call's output (np.intp)
        self.order = np.array([*take, *tail], dtype=np.intp)
        #: where *tail* starts in the row
        self.tail = len(take)
        kmh_at = [at[k] for k in kmh] + [-1] * (2 - len(kmh))
        slots = single_calls().SLOTS
        #: the places of what the call reads and computes (one record of kernels.single.SLOTS)
        self.slots = np.array([(
            at["distance_m"], at["energy_battery_j"], at["energy_grid_j"],
            at["battery_depleted"], len(take) - 1, int(met_if_zero), at["duration_s"],
            at["consumption_battery_wh_per_km"], at["consumption_grid_wh_per_km"],
            at["trace_met"], at["soc_start"], at["distance_target_m"],
            at["distance_missed_m"], *kmh_at)], dtype=slots)
        self.ints = tuple(at[k] for k in (*self.COUNTS, *ints))
        self.bools = (at["battery_depleted"], at["trace_met"])
        self.model = at["model"]

    def __call__(self, v: list[Any], cycle_name: str, model: str) -> dict[str, Any]:
        """The summary from *v*, the call's row as a list (changed in place: the summary's
        values, then the met value and the tail as they were), with the cycle's name and the
        model."""
        v[0], v[self.model] = cycle_name, model
        for i in self.bools:
            v[i] = v[i] != 0.0
        for i in self.ints:
            v[i] = int(v[i])
        return dict(zip(self.keys, v, strict=False))   # (the met value and the tail: left)


def summary_dict(cycle_name: str, values: Sequence[float]) -> dict[str, Any]:
    """One vehicle's summary from a row of :func:`backward_block` (SUMMARY_KEYS order)."""
    out: dict[str, Any] = {"cycle": cycle_name}
    for key, value in zip(SUMMARY_KEYS[1:], values, strict=True):
        out[key] = bool(value) if key in _BOOL_KEYS else int(value) if key in _INT_KEYS else value
    return out


def summary_columns(raw: np.ndarray, cycle_name: str) -> dict[str, Any]:
    """Columns of a summary table (SUMMARY_KEYS, typed) from rows of :func:`backward_block`."""
    columns: dict[str, Any] = {"cycle": [cycle_name] * raw.shape[0]}
    for i, key in enumerate(SUMMARY_KEYS[1:]):
        col = raw[:, i]
        columns[key] = (col > 0) if key in _BOOL_KEYS else (
            col.astype(np.int64) if key in _INT_KEYS else col)
    return columns


@cache
def backward_summary() -> SingleSummary:
    """The backward model's single-call summary (:class:`SingleSummary` of the engine's
    summary, :func:`tractive.engine.kernels.single.backward_row`)."""
    return SingleSummary((), {}, compiled().SUMMARY_INDEX["limited_steps"], met_if_zero=True)
