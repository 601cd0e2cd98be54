"""Many vehicles in groups (tractive.engine.kernels.group) give each vehicle's numbers bit for bit.

simulate_many steps the vehicles of a group side by side while each takes its steps from its
table of steps on the trace, then drives each alone from the step where it left the trace. The
numbers must be those of one vehicle driven alone (simulate, run_one, run_one_forward) exactly:
the summary, the forward model's J2951 metrics, tolerance check and time missed. The vehicles are
mixed so that groups hold cars that never leave the trace, cars that leave it early or late (a
weak motor, slippery tyres, a small pack emptied, a full pack braking), cars that never use the
table (the weather on), a map and an OCV curve of their own, and a last group that is not full.
"""

from __future__ import annotations

import numpy as np
import pytest

import tractive
from tractive.engine import packing
from tractive.engine.drivequality import TraceTolerance
from tractive.engine.kernels import group, j2951, loop, tolerance
from tractive.physics.climate import with_climate
from tractive.vehicle.params import vehicle_from_dict

LECTURE = tractive.load_vehicle("lecture")
MAP = {"speed_rpm": [0.0, 3000.0, 9000.0, 15000.0], "torque_nm": [0.0, 50.0, 150.0, 400.0],
       "efficiency": [[0.70, 0.80, 0.85, 0.80], [0.85, 0.93, 0.95, 0.90],
                      [0.86, 0.94, 0.96, 0.91], [0.80, 0.90, 0.93, 0.88]]}


def _mixed():
    rng = np.random.default_rng(10)
    lecture = LECTURE.to_dict()
    cars = [
        LECTURE,
        tractive.load_vehicle("chevrolet_bolt_2020"),
        LECTURE.with_updates({"motor.peak_power_w": 30e3, "motor.peak_torque_nm": 120.0}),
        LECTURE.with_updates({"battery.usable_energy_kwh": 0.6}),
        LECTURE.with_updates({"tires.friction_coefficient": 0.3}),
        LECTURE.with_updates({"battery.soc_max": 1.0, "battery.initial_soc": 1.0}),
        with_climate(LECTURE, -7.0, True),
        vehicle_from_dict({**lecture, "motor": {**lecture["motor"], "efficiency_map": MAP}}),
        vehicle_from_dict({**lecture, "battery": {**lecture["battery"],
                                                  "ocv_soc": [0.0, 0.3, 0.7, 1.0],
                                                  "ocv_v": [300.0, 350.0, 370.0, 400.0]}}),
    ]
    for _ in range(12):
        cars.append(LECTURE.with_updates({
            "mass_kg": float(rng.uniform(900.0, 2600.0)),
            "motor.peak_power_w": float(rng.uniform(25e3, 200e3)),
            "battery.usable_energy_kwh": float(rng.choice([0.5, 1.5, 40.0])),
            "auxiliary.power_w": float(rng.uniform(0.0, 3000.0))}))
    return [cars[i] for i in rng.permutation(len(cars))]


CARS = _mixed()


def _cycle(name):
    if name == "brake":      # from 25 m/s to a stop: a full pack cannot take the regeneration
        speed = np.concatenate([np.linspace(25.0, 0.0, 51), np.zeros(10)])
        return tractive.DriveCycle(time_s=np.arange(speed.size, dtype=float), speed_mps=speed)
    return tractive.load_cycle(name)


def _same(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


@pytest.mark.parametrize("cycle_name", ["udds", "us06", "brake"])
@pytest.mark.parametrize("model", ["backward", "forward"])
def test_simulate_many_is_simulate_bit_for_bit(cycle_name, model):
    cycle = _cycle(cycle_name)
    table = tractive.simulate_many(CARS, cycle, model=model, chunk_size=len(CARS) - 2)
    alone = [tractive.simulate(car, cycle, model=model).summary for car in CARS]
    for key, value in alone[0].items():
        if isinstance(value, bool | float | int | np.number) and key in table.columns:
            want = [s[key] for s in alone]
            assert _same(table[key].to_numpy(dtype=float), want), key


def _kernel_rows(cars, cycle, forward):
    """(run_many or run_many_forward's rows, run_one or run_one_forward's rows) of *cars*."""
    r = packing.route(cycle)
    pk = packing.pack(cars, None)
    ds, dv = packing.DEFAULT_OCV
    k = len(cars)
    if not forward:
        many = np.empty((k, loop.N_SUMMARY))
        loop.run_many(r.dt, r.target, r.route, pk.params, pk.mspd, pk.mtrq, pk.meff, pk.mgen,
                      pk.osoc, pk.ov, ds, dv, False, 1.0, 0.1, many)
        one = np.empty_like(many)
        for i in range(k):
            t = i if pk.mspd.shape[0] > 1 else 0
            loop.run_one(r.dt, r.target, r.route, pk.params[i:i + 1], pk.mspd[t:t + 1],
                         pk.mtrq[t:t + 1], pk.meff[t:t + 1], pk.mgen[t:t + 1], pk.osoc[t:t + 1],
                         pk.ov[t:t + 1], ds, dv, False, 1.0, 0.1, one[i], np.empty(r.target.size),
                         np.empty((0, loop.N_SERIES)), False)
        return many, one
    tol = TraceTolerance()
    time_s = np.ascontiguousarray(cycle.time_s, dtype=float)
    speed = np.ascontiguousarray(cycle.speed_mps, dtype=float)
    terms = tuple(j2951.target_terms(time_s, speed))
    band = tuple(tolerance.tolerance_terms(time_s, speed, float(tol.speed_mps),
                                           float(tol.time_s)))
    dist = np.ascontiguousarray(cycle.distance_m, dtype=float)
    raw, q = np.empty((k, loop.N_SUMMARY)), np.empty((k, loop.J2951_SIZE))
    t_, lag = np.empty((k, loop.TOLERANCE_SIZE)), np.empty(k)
    loop.run_many_forward(time_s, r.dt, r.target, dist, r.route, pk.params, pk.mspd, pk.mtrq,
                          pk.meff, pk.mgen, pk.osoc, pk.ov, ds, dv, 1.0, 0.1, terms, band,
                          float(tol.max_excursion_s), raw, q, t_, lag)
    many = np.hstack([raw, q, t_, lag[:, None]])
    one = np.empty_like(many)
    for i in range(k):
        t = i if pk.mspd.shape[0] > 1 else 0
        loop.run_one_forward(time_s, r.dt, r.target, dist, r.route, pk.params[i:i + 1],
                             pk.mspd[t:t + 1], pk.mtrq[t:t + 1], pk.meff[t:t + 1],
                             pk.mgen[t:t + 1], pk.osoc[t:t + 1], pk.ov[t:t + 1], ds, dv, 1.0,
                             0.1, terms, band, float(tol.max_excursion_s), one[i])
    return many, one


@pytest.mark.parametrize("shared", [False, True])
@pytest.mark.parametrize("cycle_name", ["udds", "us06"])
@pytest.mark.parametrize("forward", [False, True])
def test_the_groups_are_the_single_vehicle_kernels(cycle_name, forward, shared):
    """The kernels' rows, summary and (forward) J2951, tolerance and time missed, exactly; with
    each vehicle's own tables, and with one row of tables shared (as a sweep's)."""
    cars = [c for c in CARS if c.motor.efficiency_map is None and c.battery.ocv_soc is None] \
        if shared else CARS
    many, one = _kernel_rows(cars, _cycle(cycle_name), forward)
    assert _same(many, one)


def test_the_mixed_vehicles_leave_the_trace_and_fill_a_last_group_partly():
    """The comparisons above are made with vehicles that leave the lockstep early, late and
    never, and a last group that is not full."""
    assert len(CARS) % group.GROUP != 0
    i = loop.SUMMARY_INDEX
    many, _ = _kernel_rows(CARS, _cycle("us06"), False)
    limited = many[:, i["limited_steps"]]
    assert (limited > 0).sum() >= 3 and (limited == 0).sum() >= 3
    assert many[:, i["battery_depleted"]].max() == 1.0
