"""The sums of the step table's energy rows, and a single call's path (a group of one).

``kernels.trace.table_sums`` adds each row in reassociated partial sums: it must agree with an
exactly rounded sum (math.fsum) to the rounding of a sum of that many terms, split the wheel's
work by its sign (the positive and negative parts add up to the net work) and give +0.0 for no
energy at all. A single call without a series runs as a group of one
(``kernels.loop.run_alone``); it must give the numbers of the loop alone
(``kernels.loop.run``, which takes the same table) bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import tractive
from tractive.engine import packing
from tractive.engine.kernels import loop
from tractive.engine.kernels import trace as tr

ROWS = (tr.T_CHEM, tr.T_REGEN, tr.T_ROLL, tr.T_AERO, tr.T_GRADE, tr.T_INERT, tr.T_GEAR,
        tr.T_MOTOR, tr.T_LBATT, tr.T_BRAKE, tr.T_AUX)
ENERGIES = st.floats(-1e7, 1e7, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 1500).flatmap(
    lambda m: arrays(np.float64, (tr.N_TRACE, m), elements=ENERGIES)))
def test_row_sums_are_the_rows_sums(tab):
    pos, neg, net, *rest = tr.table_sums(tab)
    m = tab.shape[1]
    wheel = tab[tr.T_WHEEL]
    # a sum of m terms rounds to within m·ε of the sum of their magnitudes (any order)
    for value, terms in [(pos, wheel[wheel > 0.0]), (neg, wheel[wheel <= 0.0]), (net, wheel),
                         *((s, tab[r]) for s, r in zip(rest, ROWS, strict=True))]:
        bound = 2.0 * m * np.finfo(float).eps * float(np.abs(terms).sum())
        assert abs(value - math.fsum(terms)) <= bound
    assert pos >= 0.0 >= neg
    assert pos + neg == pytest.approx(net, rel=0.0, abs=4.0 * m * np.finfo(float).eps
                                      * float(np.abs(wheel).sum()))


def test_no_energy_sums_to_positive_zero():
    sums = tr.table_sums(np.zeros((tr.N_TRACE, 7)))
    assert all(s == 0.0 and math.copysign(1.0, s) == 1.0 for s in sums)
    # a cycle that stands still recovers no energy: +0.0, not -0.0 (the summary's sign)
    standing = tractive.DriveCycle(time_s=np.arange(30.0), speed_mps=np.zeros(30))
    for model in ("backward", "forward"):
        s = tractive.simulate("lecture", standing, model=model).summary
        assert math.copysign(1.0, s["regen_recovered_j"]) == 1.0


LECTURE = tractive.load_vehicle("lecture")
CARS = [LECTURE, tractive.load_vehicle("renault_zoe_ze50_2022"),
        LECTURE.with_updates({"motor.peak_power_w": 30e3, "motor.peak_torque_nm": 120.0}),
        LECTURE.with_updates({"battery.usable_energy_kwh": 0.6}),
        LECTURE.with_updates({"battery.soc_max": 1.0, "battery.initial_soc": 1.0})]


@pytest.mark.parametrize("cycle_name", ["udds", "us06"])
@pytest.mark.parametrize("forward", [False, True])
@pytest.mark.parametrize("car", range(len(CARS)))
def test_a_single_call_is_the_loop_alone(cycle_name, forward, car):
    cycle = tractive.load_cycle(cycle_name)
    r = packing.route(cycle)
    pk = packing.pack([CARS[car]], None)
    ds, dv = packing.DEFAULT_OCV
    out = {}
    for path in ("group of one", "loop"):
        raw = np.empty(loop.N_SUMMARY)
        speed = np.empty(r.target.size)
        args = (pk.mspd, pk.mtrq, pk.meff, pk.mgen, pk.osoc, pk.ov)
        if path == "loop":
            loop.run(r.dt, r.target, r.route, pk.params[0], *(a[0] for a in args), ds, dv,
                     forward, 1.0, 0.1, raw, speed, np.empty((0, loop.N_SERIES)), False)
        else:
            loop.run_one(r.dt, r.target, r.route, pk.params, *args, ds, dv, forward, 1.0, 0.1,
                         raw, speed, np.empty((0, loop.N_SERIES)), False)
        out[path] = raw, speed
    np.testing.assert_array_equal(out["group of one"][0], out["loop"][0])
    np.testing.assert_array_equal(out["group of one"][1], out["loop"][1])
