"""Vehicles and cycles packed for the compiled engine: one parameter record per vehicle
(:data:`tractive.engine.kernels.records.VEHICLE`), its padded tables (efficiency map, OCV curve),
and a cycle's route (time steps, target speeds, grade by position).

:func:`param_rows` is the one place where a vehicle's engine parameters are derived from its
dataclasses (equivalent mass, loss coefficients, battery capacity, weather terms); it works on
columns, so a sweep builds the rows of 10⁶ vehicles without building the vehicles
(:mod:`tractive.studies.sweep.grid`). Rows and routes are cached per (immutable) vehicle and cycle.
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any

import numpy as np

from ..cycles import DriveCycle
from ..errors import InputError
from ..physics.drivetrain import equivalent_mass
from ..physics.powertrain import loss_coefficients, machine_loss_factors, ocv_integral
from ..physics.traction import DRIVEN_WHEEL_SHARE, TRANSFER_SIGN, driven_rotating_mass
from ..units import KMH_TO_MPS, RPM_TO_RADPS
from ..vehicle.battery import DEFAULT_OCV_PER_NOMINAL, DEFAULT_OCV_SOC
from ..vehicle.params import Vehicle, parameter_names


@cache
def compiled() -> Any:
    """The compiled engine, :mod:`tractive.engine.kernels.loop` (numba is imported on first use
    only)."""
    from .kernels import loop

    return loop


@cache
def single_calls() -> Any:
    """The compiled single calls, :mod:`tractive.engine.kernels.single` (numba on first use)."""
    from .kernels import single

    return single


#: (dispatcher, fingerprints of the arguments' types) → machine code (:func:`direct`)
_DIRECT: dict[tuple[Any, tuple[bytes, ...]], Any] = {}


@cache
def _fingerprint() -> Any:
    """numba's own fingerprint of a value's type (what its dispatcher computes on every call;
    bytes, in C), or None where numba does not give it."""
    try:
        from numba._dispatcher import compute_fingerprint
    except ImportError:          # (a numba without it: the dispatcher is called instead)
        return None
    return compute_fingerprint


def direct(dispatcher: Any, args: tuple[Any, ...]) -> Any:
    """The machine code of the compiled *dispatcher* for exactly the numba types of *args*
    (compiled, or loaded from numba's cache, if need be), to be called with arguments of those
    same types without numba's dispatch.

    Dispatching types every argument on each call: for the forward call's 26 arrays that is
    ~1.5 µs warm and ~19 µs on caches another program has just evicted (a forward HWFET call
    right after FASTSim's, ``benchmarks/engine_bench.py``). A caller that keeps its arguments
    for repeated calls (:class:`PairMemo`) looks the code up once, here: by the fingerprints
    numba's dispatcher itself uses (~3 µs for 27 arguments), the types computed only for a
    combination not seen before. Where numba gives no fingerprint, or there is no compiler (a
    plain Python function), it is *dispatcher* itself.
    """
    typeof, fingerprint = getattr(dispatcher, "typeof_pyval", None), _fingerprint()
    if typeof is None or fingerprint is None:
        return dispatcher
    try:
        key = (dispatcher, tuple(map(fingerprint, args)))
    except (TypeError, ValueError, NotImplementedError):   # a value it cannot fingerprint
        return dispatcher
    code = _DIRECT.get(key)
    if code is None:
        code = _DIRECT[key] = dispatcher.compile(tuple(map(typeof, args)))
    return code


@lru_cache(maxsize=256)
def _capacity_c(usable_j: float, soc_min: float, soc_max: float,
                curve: tuple[tuple[float, ...], tuple[float, ...]]) -> float:
    """Charge capacity Q = E_usable / ∫ V_oc ds over the window [C]."""
    return usable_j / ocv_integral(soc_min, soc_max, curve[0], curve[1])


def scalar_values(c: Vehicle) -> dict[str, float]:
    """Every scalar parameter of *c* by dotted key (:func:`tractive.vehicle.parameter_names`);
    ``nan`` stands for an omitted optional value (``battery.initial_soc``, …), and the
    ``road_load.*`` keys are absent when the vehicle has no road-load section."""
    out: dict[str, float] = {}
    for key, parts in _parameter_paths():
        node: Any = c
        for part in parts:
            node = getattr(node, part) if node is not None else None
        if node is None and key.startswith("road_load."):
            continue
        out[key] = math.nan if node is None else float(node)
    return out


@lru_cache(maxsize=1)
def _parameter_paths() -> tuple[tuple[str, tuple[str, ...]], ...]:
    return tuple((key, tuple(key.split("."))) for key in parameter_names())


_BATTERY_KEYS = ("usable_energy_kwh", "soc_min", "soc_max", "initial_soc", "nominal_voltage_v",
                 "internal_resistance_ohm")



def param_rows(values: Mapping[str, Any], structure: Vehicle) -> np.ndarray:
    """The engine's parameter records of n vehicles, vectorized: the one place where the engine's
    derived quantities (equivalent mass, aerodynamic constant, charge capacity, resistance, …)
    are computed from vehicle parameters.

    Parameters
    ----------
    values : mapping of str to float or array of shape (n,)
        Every key of :func:`scalar_values` (SI, ``nan`` for an omitted optional value); scalars
        broadcast.
    structure : Vehicle
        Supplies what is not a scalar parameter and is shared by all rows: the drive layout,
        whether there is a road-load section, an efficiency map, a measured OCV curve.

    Returns
    -------
    ndarray of :data:`tractive.engine.kernels.loop.VEHICLE` records, shape (n,)
    """
    kb = compiled()

    n = max((len(x) for x in values.values() if np.ndim(x)), default=1)

    def col(key: str) -> np.ndarray:  # shape () or (n,): numpy broadcasts
        return np.asarray(values[key], dtype=float)

    rows = np.zeros(n, dtype=kb.VEHICLE)
    mass, g = col("mass_kg"), col("environment.gravity_mps2")
    radius = col("tires.wheel_radius_m")
    gear, eta = col("drivetrain.gear_ratio"), col("drivetrain.gear_efficiency")
    rows["mass_kg"], rows["gravity_mps2"] = mass, g
    rows["rolling_force_n"] = col("tires.rolling_resistance_coefficient") * mass * g
    rows["aero_n_per_mps2"] = (0.5 * col("environment.air_density_kg_per_m3")
                               * col("body.drag_coefficient") * col("body.frontal_area_m2"))
    rows["wind_speed_mps"] = col("environment.wind_speed_mps")
    if structure.road_load is not None:
        rows["has_road_load"], rows["road_load_a_n"] = 1.0, col("road_load.a_n")
        rows["road_load_b_n_per_mps"] = col("road_load.b_n_per_mps")
        rows["road_load_c_n_per_mps2"] = col("road_load.c_n_per_mps2")
    meq = equivalent_mass(mass, radius, col("tires.wheel_inertia_kgm2"), col("motor.inertia_kgm2"),
                          gear, eta)
    drive = structure.drivetrain.drive
    rows["equivalent_mass_kg"] = meq
    rows["rotating_mass_kg"] = meq - mass
    rows["driven_rotating_mass_kg"] = driven_rotating_mass(
        col("tires.wheel_inertia_kgm2"), col("motor.inertia_kgm2"), gear, eta, radius,
        DRIVEN_WHEEL_SHARE[drive])
    rows["wheel_radius_m"], rows["gear_ratio"], rows["gear_efficiency"] = radius, gear, eta
    rows["peak_torque_nm"] = col("motor.peak_torque_nm")
    rows["peak_power_w"] = col("motor.peak_power_w")
    # the motor's speed limit, and the electronic road-speed limit at the motor when given
    rows["max_speed_radps"] = np.fmin(col("motor.max_speed_rpm") * RPM_TO_RADPS,
                                      gear / radius * col("drivetrain.max_vehicle_speed_kmh")
                                      * KMH_TO_MPS)
    # the loss model's coefficients k_c, k_i, k_w, C
    # (tractive.physics.powertrain.loss_coefficients), the motor technology and a second motor
    # folded in (Motor.effective_losses)
    cu, fe, c0 = machine_loss_factors(structure.motor.type, structure.motor.secondary_type,
                                      col("motor.secondary_share"))
    (rows["loss_kc"], rows["loss_ki"], rows["loss_kw"], rows["loss_c0"]) = loss_coefficients(
        col("motor.peak_torque_nm"), col("motor.peak_power_w"),
        col("motor.max_speed_rpm") * RPM_TO_RADPS, col("motor.losses.copper_loss_w_per_nm") * cu,
        col("motor.losses.iron_fraction") * fe
        + (0.0 if structure.motor.secondary_type == "none"
           else col("motor.secondary_drag_nm") / col("motor.peak_torque_nm")),
        col("motor.losses.windage_fraction"),
        col("motor.losses.constant_loss_w_per_nm") * c0)
    rows["max_discharge_power_w"] = col("battery.max_discharge_power_w")
    rows["max_charge_power_w"] = col("battery.max_charge_power_w")
    rows["regen_share"] = col("regen.driven_axle_braking_share")
    rows["fade_full_speed_mps"] = col("regen.fade_full_speed_mps")
    rows["fade_zero_speed_mps"] = col("regen.fade_zero_speed_mps")
    rows["aux_power_w"] = col("auxiliary.power_w")
    rows["nominal_voltage_v"] = col("battery.nominal_voltage_v")
    rows["charger_efficiency"] = col("charger.efficiency")
    rows["friction_coefficient"] = col("tires.friction_coefficient")
    rows["cg_height_over_wheelbase"] = col("body.cg_height_m") / col("body.wheelbase_m")
    sign = TRANSFER_SIGN[drive]
    rows["transfer_sign"] = sign
    rows["driven_static_fraction"] = (1.0 if sign == 0.0
                                      else col("drivetrain.drive_axle_weight_fraction"))
    # the battery's derived values, from the Battery class itself, once per distinct battery
    table = np.empty((n, len(_BATTERY_KEYS)))
    for i, key in enumerate(_BATTERY_KEYS):
        table[:, i] = col(f"battery.{key}")
    table[np.isnan(table)] = -1.0
    if n == 1 or (table == table[0]).all():
        unique, inverse = table[:1], np.zeros(n, dtype=np.int64)
    else:
        unique, inverse = np.unique(table, axis=0, return_inverse=True)
    derived = np.empty((len(unique), 5))
    for i, u in enumerate(unique):
        changes = {k: (None if x == -1.0 else float(x)) for k, x in zip(_BATTERY_KEYS, u,
                                                                          strict=True)}
        b = dataclasses.replace(structure.battery, **changes)
        derived[i] = (b.start_soc, b.soc_min, b.soc_max, b.resistance_ohm,
                      _capacity_c(b.usable_energy_j, b.soc_min, b.soc_max, b.ocv_curve))
    picked = derived[np.ravel(inverse)]
    rows["soc_start"], rows["soc_min"], rows["soc_max"] = picked[:, 0], picked[:, 1], picked[:, 2]
    rows["resistance_ohm"], rows["capacity_c"] = picked[:, 3], picked[:, 4]
    _weather_rows(rows, col, structure)
    mot, b = structure.motor, structure.battery
    emap = mot.efficiency_map
    rows["has_map"] = float(emap is not None)
    rows["has_generating_map"] = float(emap is not None
                                       and emap.generating_efficiency is not None)
    rows["map_speeds"] = 2 if emap is None else len(emap.speed_rpm)
    rows["map_torques"] = 2 if emap is None else len(emap.torque_nm)
    rows["has_ocv"] = float(b.ocv_soc is not None)
    rows["ocv_points"] = 2 if b.ocv_soc is None else len(b.ocv_soc)
    return rows


def _weather_rows(rows: np.ndarray, col: Any, structure: Vehicle) -> None:
    """The weather's fields of the engine's records (:mod:`tractive.physics.climate`): the cabin's
    heat balance, the HVAC's COPs and limits at the ambient temperature, the pack's thermal
    model."""
    from ..physics.climate import (
        GAS_CONSTANT_J_PER_MOLK,
        cabin_conductance,
        cabin_gains,
        cooling_cop,
        heating_cop,
    )

    hv, bt = structure.hvac, structure.battery_thermal
    rows["hvac_on"] = float(hv.enabled)
    rows["battery_thermal_on"] = float(bt.enabled)
    rows["thermal_on"] = float(hv.enabled or bt.enabled)
    ambient = col("environment.ambient_temperature_c")
    setpoint = col("hvac.setpoint_c")
    rows["ambient_c"], rows["cabin_setpoint_c"] = ambient, setpoint
    cabin0 = col("hvac.cabin_initial_c")
    rows["cabin_initial_c"] = np.where(np.isnan(cabin0), ambient, cabin0)
    rows["cabin_conductance_w_per_k"] = cabin_conductance(col("hvac.shell_conductance_w_per_k"),
                                                          col("hvac.fresh_air_kg_per_s"))
    rows["cabin_gains_w"] = cabin_gains(col("hvac.solar_irradiance_w_per_m2"),
                                        col("hvac.solar_area_m2"), col("hvac.occupants"),
                                        col("hvac.heat_per_occupant_w"))
    rows["cabin_capacity_j_per_k"] = col("hvac.cabin_heat_capacity_j_per_k")
    cop_h = heating_cop(ambient, setpoint, hv.heater, col("hvac.ptc_efficiency"),
                        col("hvac.heat_pump_carnot_fraction"), col("hvac.heat_pump_min_ambient_c"))
    cop_c = cooling_cop(ambient, setpoint, col("hvac.cooling_carnot_fraction"))
    blower = col("hvac.blower_power_w")
    room = np.maximum(col("hvac.max_electrical_power_w") - blower, 0.0)
    rows["hvac_cop_heating"], rows["hvac_cop_cooling"] = cop_h, cop_c
    rows["hvac_heat_max_w"] = np.minimum(col("hvac.max_heating_power_w"), room * cop_h)
    rows["hvac_cool_max_w"] = np.minimum(col("hvac.max_cooling_power_w"), room * cop_c)
    rows["hvac_blower_w"] = blower
    reference = col("battery_thermal.reference_temperature_c")
    pack0 = col("battery_thermal.initial_temperature_c")
    rows["battery_reference_c"] = reference
    rows["battery_initial_c"] = (np.where(np.isnan(pack0), ambient, pack0) if bt.enabled
                                 else reference)
    rows["battery_er_over_r_k"] = (col("battery_thermal.resistance_activation_energy_j_per_mol")
                                   / GAS_CONSTANT_J_PER_MOLK)
    rows["battery_eq_over_r_k"] = (col("battery_thermal.capacity_activation_energy_j_per_mol")
                                   / GAS_CONSTANT_J_PER_MOLK)
    rows["battery_capacity_j_per_k"] = col("battery_thermal.heat_capacity_j_per_k")
    rows["battery_conductance_w_per_k"] = col("battery_thermal.conductance_to_ambient_w_per_k")
    rows["battery_heater_w"] = col("battery_thermal.heater_power_w")
    rows["battery_heater_setpoint_c"] = col("battery_thermal.heater_setpoint_c")
    rows["charge_zero_c"] = col("battery_thermal.charge_zero_c")
    rows["charge_full_c"] = col("battery_thermal.charge_full_c")
    rows["charge_rate_w"] = (col("battery_thermal.max_charge_c_rate")
                             * col("battery.usable_energy_kwh") * 1000.0)
    rows["hot_derate_c"] = col("battery_thermal.derate_start_c")
    rows["hot_max_c"] = col("battery_thermal.max_temperature_c")


def _vehicle_row(c: Vehicle) -> np.ndarray:
    """The engine's parameter record of one vehicle, shape (1,) (cached: vehicles are
    immutable)."""
    cached = _ROWS.peek(c)
    if cached is not None:
        return cached
    row = param_rows(scalar_values(c), c)
    row.setflags(write=False)
    _ROWS.put(c, row)
    return row


def _structure_key(c: Vehicle) -> tuple[Any, ...]:
    emap = c.motor.efficiency_map
    return (c.road_load is not None, c.drivetrain.drive, c.motor.type, c.motor.secondary_type,
            emap is not None,
            emap is not None and emap.generating_efficiency is not None,
            None if emap is None else (len(emap.speed_rpm), len(emap.torque_nm)),
            c.battery.ocv_soc, c.battery.ocv_v, c.hvac.enabled, c.hvac.heater,
            c.battery_thermal.enabled)


def vehicle_rows(cars: Sequence[Vehicle]) -> np.ndarray:
    """The parameter records of many vehicles: one vectorized :func:`param_rows` call per group
    of vehicles that share a structure (drive layout, road-load section, map, OCV curve); cached
    per vehicle (the cached one-row records' bytes joined, 0.4 µs a vehicle: ``np.concatenate``
    of record arrays compares their 70-field dtypes, ~100 µs a vehicle)."""
    rows: list[Any] = [None] * len(cars)
    groups: dict[tuple[Any, ...], list[int]] = {}
    peek = _ROWS.peek
    for i, c in enumerate(cars):
        cached = peek(c)
        if cached is None:
            groups.setdefault(_structure_key(c), []).append(i)
        else:
            rows[i] = cached
    for idx in groups.values():
        scalars = [scalar_values(cars[i]) for i in idx]
        values = {key: np.array([sv[key] for sv in scalars]) for key in scalars[0]}
        made = param_rows(values, cars[idx[0]])
        for j, i in enumerate(idx):
            frozen = made[j:j + 1].copy()
            frozen.setflags(write=False)
            _ROWS.put(cars[i], frozen)
            rows[i] = frozen
    return np.frombuffer(bytearray().join([r.tobytes() for r in rows]), dtype=compiled().VEHICLE)


DEFAULT_OCV = (np.asarray(DEFAULT_OCV_SOC, dtype=float),
                np.asarray(DEFAULT_OCV_PER_NOMINAL, dtype=float))


@dataclass(frozen=True)
class Packed:
    """The engine's inputs for k vehicles: one parameter record each, and padded tables."""

    params: np.ndarray
    mspd: np.ndarray
    mtrq: np.ndarray
    meff: np.ndarray
    mgen: np.ndarray
    osoc: np.ndarray
    ov: np.ndarray
    #: the first vehicle's SOC at the start (a Python float: one vehicle's summary reads it)
    soc_start: float = math.nan


class Memo:
    """Values computed once per immutable object (a vehicle, a cycle) and dropped with it.

    An object seen before is found by identity, without hashing it (a frozen vehicle's hash
    walks all its parameters, and a weak dictionary's look-up then compares the vehicle with
    itself field by field: ~20 µs); an equal object not seen before finds the value by equality.
    """

    def __init__(self) -> None:
        self._table: weakref.WeakKeyDictionary[Any, Any] = weakref.WeakKeyDictionary()
        self._ids: dict[int, tuple[weakref.ref[Any], Any]] = {}   # id → (weak reference, value)

    def peek(self, key: Any) -> Any:
        """The value for *key*, or None when there is none yet."""
        hit = self._ids.get(id(key))
        if hit is not None and hit[0]() is key:
            return hit[1]
        value = self._table.get(key)
        if value is not None:
            self._remember(key, value)
        return value

    def put(self, key: Any, value: Any) -> None:
        """Keep *value* for *key* (and every object equal to it)."""
        self._table[key] = value
        self._remember(key, value)

    def get(self, key: Any, make: Any) -> Any:
        """The value for *key*, from ``make(key)`` the first time."""
        hit = self._ids.get(id(key))          # (peek's first look, without the call)
        if hit is not None and hit[0]() is key:
            return hit[1]
        value = self._table.get(key)
        if value is None:
            value = make(key)
            self._table[key] = value
        self._remember(key, value)
        return value

    def _remember(self, key: Any, value: Any) -> None:
        ids, kid = self._ids, id(key)

        def forget(ref: weakref.ref[Any]) -> None:   # the object is gone: so is its entry
            if ids.get(kid, (None,))[0] is ref:
                del ids[kid]

        ids[kid] = (weakref.ref(key, forget), value)


class PairMemo:
    """One value per pair of live immutable objects (a vehicle and a cycle), found by their
    identities (no hashing of either) and dropped with either of them; a new value for a pair
    replaces its old one (a caller keeps in the value what else it depends on and checks it)."""

    def __init__(self) -> None:
        # (id(a), id(b)) → (weak reference to a, weak reference to b, value)
        self._ids: dict[tuple[int, int], tuple[weakref.ref[Any], weakref.ref[Any], Any]] = {}

    def peek(self, a: Any, b: Any) -> Any:
        """The value for the pair (*a*, *b*), or None when there is none."""
        hit = self._ids.get((id(a), id(b)))
        if hit is not None and hit[0]() is a and hit[1]() is b:
            return hit[2]
        return None

    def put(self, a: Any, b: Any, value: Any) -> None:
        """Keep *value* for the pair (*a*, *b*) while both live."""
        ids, key = self._ids, (id(a), id(b))

        def forget(ref: weakref.ref[Any]) -> None:   # a or b is gone: so is the entry
            entry = ids.get(key)
            if entry is not None and (entry[0] is ref or entry[1] is ref):
                ids.pop(key, None)

        ids[key] = (weakref.ref(a, forget), weakref.ref(b, forget), value)

    def __len__(self) -> int:
        return len(self._ids)


_PACKED = Memo()
_ROWS = Memo()


def check_initial_soc(cars: Sequence[Vehicle], initial_soc: float | None) -> None:
    if initial_soc is None:
        return
    if isinstance(initial_soc, bool) or not isinstance(initial_soc, int | float) \
            or not math.isfinite(initial_soc):
        raise InputError(f"initial_soc = {initial_soc!r}: expected a number in the battery's "
                         "SOC window")
    for c in cars:
        b = c.battery
        if not b.soc_min <= initial_soc <= b.soc_max:
            raise InputError(
                f"initial_soc = {initial_soc:g}: expected a value in the battery's window "
                f"[{b.soc_min:g}, {b.soc_max:g}] of {c.name!r}"
            )


def pack(cars: Sequence[Vehicle], initial_soc: float | None) -> Packed:
    """The engine's inputs for k vehicles (cached for one vehicle at its own initial SOC)."""
    check_initial_soc(cars, initial_soc)
    if len(cars) == 1 and initial_soc is None:
        return _PACKED.get(cars[0], _pack_alone)
    return _pack_uncached(cars, initial_soc)


def _pack_alone(car: Vehicle) -> Packed:
    return _pack_uncached([car], None)


def _pack_uncached(cars: Sequence[Vehicle], initial_soc: float | None) -> Packed:
    k = len(cars)
    params = vehicle_rows(cars) if k > 1 else _vehicle_row(cars[0]).copy()
    if initial_soc is not None:
        params["soc_start"] = initial_soc
    special = np.flatnonzero((params["has_map"] != 0.0) | (params["has_ocv"] != 0.0)).tolist()
    maps = {i: cars[i].motor.efficiency_map for i in special}
    curves = {i: cars[i].battery for i in special if cars[i].battery.ocv_soc is not None}
    ns = max([len(m.speed_rpm) for m in maps.values() if m] + [2])
    nt = max([len(m.torque_nm) for m in maps.values() if m] + [2])
    no = max([len(b.ocv_soc) for b in curves.values()] + [2])
    # without special vehicles one dummy row serves them all (the loops over vehicles read row
    # 0 of a one-row table)
    rows = k if special else 1
    mspd, mtrq = np.ones((rows, ns)), np.ones((rows, nt))
    meff = np.ones((rows, ns, nt))
    mgen = np.ones_like(meff)
    osoc, ov = np.ones((rows, no)), np.ones((rows, no))
    for i, emap in maps.items():
        if emap is None:
            continue
        nsp, ntq = len(emap.speed_rpm), len(emap.torque_nm)
        mspd[i, :nsp] = np.asarray(emap.speed_rpm) * RPM_TO_RADPS
        mtrq[i, :ntq] = emap.torque_nm
        meff[i, :nsp, :ntq] = emap.efficiency
        if emap.generating_efficiency is not None:
            mgen[i, :nsp, :ntq] = emap.generating_efficiency
    for i, b in curves.items():
        osoc[i, :len(b.ocv_soc)] = b.ocv_soc
        ov[i, :len(b.ocv_soc)] = b.ocv_v
    return Packed(params=params, mspd=mspd, mtrq=mtrq, meff=meff, mgen=mgen, osoc=osoc, ov=ov,
                   soc_start=float(params['soc_start'][0]))


@dataclass(frozen=True)
class Route:
    """A cycle as the engine takes it: step durations, target speeds, the route by position."""

    dt: np.ndarray
    target: np.ndarray
    route: tuple[np.ndarray, np.ndarray, np.ndarray, int]
    time_s: np.ndarray
    distance_m: np.ndarray
    #: the cycle's duration [s] and distance [m] (Python floats: a summary reads them)
    duration_s: float = math.nan
    total_distance_m: float = math.nan


_ROUTES = Memo()


def route(cycle: DriveCycle) -> Route:
    """The engine's inputs of a cycle (cached: cycles are immutable). The route: the positions
    of the cycle's samples along the road [m] and each segment's sin θ, cos θ (θ = atan(grade)
    of the step); a level cycle has no segments (the engine then skips the look-up)."""
    return _ROUTES.get(cycle, _route_uncached)


def _route_uncached(cycle: DriveCycle) -> Route:
    g = np.ascontiguousarray(cycle.step_grade, dtype=float)
    pos = np.ascontiguousarray(cycle.distance_m, dtype=float)
    if np.any(g != 0.0):
        sec = np.sqrt(1.0 + g * g)
        route = (pos, g / sec, 1.0 / sec, int(g.size))
    else:
        route = (pos, np.zeros(1), np.ones(1), 0)
    out = Route(dt=np.ascontiguousarray(cycle.dt_s, dtype=float),
                 target=np.ascontiguousarray(cycle.speed_mps, dtype=float), route=route,
                 time_s=np.ascontiguousarray(cycle.time_s, dtype=float), distance_m=pos,
                 duration_s=float(cycle.duration_s),
                 total_distance_m=float(cycle.total_distance_m))
    return out
