"""Single calls repeated with the same vehicle and cycle: the kept plan and the direct machine code.

``simulate`` keeps, per vehicle and cycle, the compiled call's arguments and the machine code for
their types (``tractive.engine.calls.plan``, ``tractive.engine.packing.direct``). What must hold:
the numbers are those of numba's own dispatch; a plan is reused only for an equal driver and
tolerance band, never for another initial SOC, and is dropped with its vehicle or cycle.
"""

from __future__ import annotations

import gc

import numpy as np
import pytest

import tractive
from tractive.cycles import DriveCycle
from tractive.engine import forward as fwd
from tractive.engine import simulate as sim
from tractive.engine.drivequality import TraceTolerance
from tractive.engine.forward import DriverModel
from tractive.engine.packing import direct
from tractive.errors import InputError


@pytest.fixture()
def car():
    return tractive.load_vehicle("lecture").with_updates({"mass_kg": 1333.0})


@pytest.fixture()
def hwfet():
    return tractive.load_cycle("hwfet")


def _numbers(summary):
    return {k: v for k, v in summary.items() if isinstance(v, float | int | bool)}


@pytest.mark.parametrize("model", ["forward", "backward"])
def test_repeated_calls_equal_the_dispatched_call(car, hwfet, model):
    memo = fwd._PLANS if model == "forward" else sim._PLANS
    first = tractive.simulate(car, hwfet, model=model)
    plan = memo.peek(car, hwfet)
    assert plan is not None
    single = tractive.engine.packing.single_calls()
    dispatcher = single.forward_row if model == "forward" else single.backward_row
    assert plan.call is not dispatcher                   # its machine code, not the dispatcher
    again = tractive.simulate(car, hwfet, model=model)
    assert memo.peek(car, hwfet) is plan                 # one plan, reused
    assert _numbers(again.summary) == _numbers(first.summary)
    np.testing.assert_array_equal(again.series["speed_mps"], first.series["speed_mps"])
    # numba's dispatcher, called with the plan's arguments and a row of its own: the same bits
    row = np.empty(plan.row.size)
    dispatcher(*plan.args[:-1], row)
    assert row.tolist() == plan.row.tolist()
    # and the loop's own call: the row is its output gathered in the order of the keys, the
    # computed keys at their slots
    kb = tractive.engine.packing.compiled()
    if model == "forward":
        layout = fwd._layout()
        out = np.empty(layout.size)
        kb.run_one_forward(*plan.args[:-6], out)
        reader = layout.summary
        assert list(again.engine_output) == out[layout.quality:layout.lag].tolist()
    else:
        out = np.empty(kb.N_SUMMARY)
        kb.run_one(*plan.args[:-5], False, 1.0, 0.0, out, np.empty(hwfet.speed_mps.size),
                   np.empty((0, kb.N_SERIES)), False)
        reader = tractive.engine.summary.backward_summary()
    s = reader.slots[0]
    computed = {int(s[k]) for k in ("duration", "consumption_battery", "consumption_grid",
                                    "trace_met", "soc_start", "target", "missed", "kmh_0",
                                    "kmh_1")}
    gathered = [i for i in range(row.size) if i not in computed]
    assert row[gathered].tolist() == out[reader.order[gathered]].tolist()
    assert again.summary["energy_battery_j"] == out[kb.SUMMARY_INDEX["energy_battery_j"]]
    d = out[kb.SUMMARY_INDEX["distance_m"]]
    assert again.summary["consumption_battery_wh_per_km"] == (
        out[kb.SUMMARY_INDEX["energy_battery_j"]] / 3600.0 / (d / 1000.0))
    assert again.summary["distance_missed_m"] == hwfet.total_distance_m - d
    if model == "forward":
        assert again.summary["max_speed_error_kmh"] == (
            out[kb.SUMMARY_INDEX["max_speed_error_mps"]] * 3.6)


def test_direct_is_the_overload_for_exactly_those_types(hwfet):
    single = tractive.engine.packing.single_calls()
    car = tractive.load_vehicle(None)
    tractive.simulate(car, hwfet, model="backward")
    plan = sim._PLANS.peek(car, hwfet)
    sig = tuple(single.backward_row.typeof_pyval(a) for a in plan.args)
    assert direct(single.backward_row, plan.args) is single.backward_row.overloads[sig].entry_point
    assert plan.call is single.backward_row.overloads[sig].entry_point


def test_direct_tells_apart_what_numba_types_apart():
    import numba

    @numba.njit
    def total(x, scale):
        return x.sum() * scale

    frozen = np.arange(4.0)
    frozen.setflags(write=False)
    writable, ints = np.arange(4.0), np.arange(4)
    codes = {}
    for args in ((frozen, 2.0), (writable, 2.0), (ints, 2.0), (writable, 2)):
        total(*args)                                   # compiled by numba's dispatch
        code = direct(total, args)
        sig = tuple(total.typeof_pyval(a) for a in args)
        assert code is total.overloads[sig].entry_point
        assert code(*args) == total(*args) == 12.0
        codes[sig] = code
    assert len(codes) == 4                             # four types, four machine codes
    assert direct(total, (np.arange(5.0), 3.0)) is codes[tuple(
        total.typeof_pyval(a) for a in (writable, 2.0))]


def test_not_a_compiled_function_is_called_as_it_is():
    def plain(x):
        return x + 1

    assert direct(plain, (1,)) is plain


def test_a_plan_is_reused_for_an_equal_driver_only(car, hwfet):
    base = tractive.simulate(car, hwfet)
    plan = fwd._PLANS.peek(car, hwfet)
    same = tractive.simulate(car, hwfet, driver=DriverModel(1.0, 0.1),
                             tolerance=TraceTolerance())
    assert fwd._PLANS.peek(car, hwfet) is plan
    assert _numbers(same.summary) == _numbers(base.summary)
    # a slack driver in a car that cannot follow US06 catches up later: other numbers, and a
    # plan of its own (which the default driver's then replaces)
    weak, us06 = car.with_updates({"motor.peak_power_w": 25e3}), tractive.load_cycle("us06")
    tight = tractive.simulate(weak, us06)
    slack = tractive.simulate(weak, us06, driver=DriverModel(0.2, 0.0))
    assert fwd._PLANS.peek(weak, us06).key[0] == DriverModel(0.2, 0.0)
    assert slack.summary["time_missed_s"] > tight.summary["time_missed_s"] + 1.0
    assert _numbers(tractive.simulate(weak, us06).summary) == _numbers(tight.summary)
    assert fwd._PLANS.peek(weak, us06).key[0] == DriverModel()


def test_integer_gains_are_passed_as_floats(car, hwfet):
    single = tractive.engine.packing.single_calls()
    tractive.simulate(car, hwfet)
    count = len(single.forward_row.overloads)
    a = tractive.simulate(car, hwfet, driver=DriverModel(1, 0))
    b = tractive.simulate(car, hwfet, driver=DriverModel(1.0, 0.0))
    assert len(single.forward_row.overloads) == count      # no version for int64 gains
    assert _numbers(a.summary) == _numbers(b.summary)


def test_another_initial_soc_is_checked_every_time(car, hwfet):
    tractive.simulate(car, hwfet, initial_soc=0.9)
    assert fwd._PLANS.peek(car, hwfet) is None             # kept only at the car's own SOC
    with pytest.raises(InputError, match="initial_soc"):
        tractive.simulate(car, hwfet, initial_soc=True)
    low = tractive.simulate(car, hwfet, initial_soc=0.5, model="backward")
    own = tractive.simulate(car, hwfet, model="backward")
    assert low.summary["soc_start"] == 0.5
    assert own.summary["soc_start"] == pytest.approx(car.battery.initial_soc or
                                                     car.battery.soc_max)
    assert tractive.simulate(car, hwfet, initial_soc=0.5,
                             model="backward").summary == low.summary


def test_plans_go_with_their_vehicle_and_cycle(car):
    t = np.arange(0.0, 61.0)
    cyc = DriveCycle(t, np.minimum(t, 20.0) / 2.0, name="ramp")
    gc.collect()              # (the earlier tests' vehicles and cycles go first)
    for model in ("forward", "backward"):
        tractive.simulate(car, cyc, model=model)
    assert fwd._PLANS.peek(car, cyc) is not None and sim._PLANS.peek(car, cyc) is not None
    n_fwd, n_bwd = len(fwd._PLANS), len(sim._PLANS)
    del cyc
    gc.collect()
    assert len(fwd._PLANS) == n_fwd - 1 and len(sim._PLANS) == n_bwd - 1
    other, udds = car.with_updates({"mass_kg": 1400.0}), tractive.load_cycle("udds")
    tractive.simulate(other, udds)
    n = len(fwd._PLANS)
    del other
    gc.collect()
    assert len(fwd._PLANS) == n - 1


def test_a_plan_does_not_keep_its_cycle_alive(car):
    import weakref

    cyc = DriveCycle(np.arange(0.0, 31.0), np.full(31, 10.0), name="flat")
    ref = weakref.ref(cyc)
    result = tractive.simulate(car, cyc)
    del result, cyc
    gc.collect()
    assert ref() is None


@pytest.mark.parametrize("model", ["forward", "backward"])
def test_single_summary_equals_the_many_vehicle_table(car, model):
    """The single call's summary (one gather, computed keys set in place) against the table of
    ``simulate_many`` (numpy columns): every key, value and type, a car that follows, one that
    cannot, and a wall it cannot climb (nothing driven: the consumptions undefined)."""
    t = np.arange(0.0, 61.0)
    wall = DriveCycle(t, np.minimum(t, 10.0), np.full(61, 0.5), name="wall")
    weak = car.with_updates({"motor.peak_power_w": 20e3, "battery.usable_energy_kwh": 2.0})
    parked = DriveCycle(t, np.zeros(61), name="parked")
    for cycle in (tractive.load_cycle("us06"), wall, parked):
        table = tractive.simulate_many([car, weak], cycle, model=model)
        for i, c in enumerate((car, weak)):
            summary = tractive.simulate(c, cycle, model=model).summary
            assert list(summary) == [k for k in table.columns if k != "vehicle"]
            row = table.iloc[i]
            for key, value in summary.items():
                other = row[key]
                if isinstance(value, str):
                    assert other == value, key
                elif isinstance(value, bool):
                    assert bool(other) is value, key
                elif isinstance(value, int):
                    assert int(other) == value and float(other).is_integer(), key
                elif np.isnan(value):
                    assert np.isnan(other), key
                else:
                    assert isinstance(value, float), key
                    assert other == pytest.approx(value, rel=1e-12, abs=1e-9), key
    assert tractive.simulate(car, wall, model=model).summary["distance_m"] < 50.0
    assert np.isnan(tractive.simulate(car, parked, model=model).summary[
        "consumption_battery_wh_per_km"])
