"""The battery's shortcut on the trace (kernels.battery.within_bounds) takes the table's step
exactly as the full bounds would.

Where ``within_bounds`` holds, the loop takes a step from the table without the battery's power
bounds of the moment (no divide, no OCV energy): it claims that the full check
(``battery_limits`` then ``table_step``) would have taken the step and not flagged the window's
P_SOC, so that the SOC, the depleted flag and the table's battery rows are the same bit for bit.
Hypothesis draws batteries, OCV curves, steps and bus powers, small packs and full ones, near the
window's edges and at the power limits included, and holds the claim; the loops' results with
the shortcut are held to the reference and to the lockstep in test_engine_reference and
test_group.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tractive.engine.kernels import trace as tr
from tractive.engine.kernels.battery import (
    battery_limits,
    battery_state,
    clear_constants,
    longest_step,
    ocv_energy,
    segment_of,
    within_bounds,
)
from tractive.engine.kernels.tablestep import battery_of_step, table_step


def _curve(volts, knots):
    """An OCV curve in segments (knots, slope, intercept, ∫V ds) through *volts* at *knots*."""
    cs = np.asarray(knots, float)
    cv = np.asarray(volts, float)
    slope = np.diff(cv) / np.diff(cs)
    icept = cv[:-1] - slope * cs[:-1]
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (cv[:-1] + cv[1:]) * np.diff(cs))])
    return cs, slope, icept, cum


@st.composite
def _case(draw):
    n = draw(st.integers(2, 6))
    inner = sorted(draw(st.lists(st.floats(0.02, 0.98), min_size=n - 2, max_size=n - 2,
                                 unique=True)))
    knots = [0.0, *inner, 1.0]
    nominal = draw(st.floats(48.0, 800.0))
    volts = [nominal * draw(st.floats(0.7, 1.15)) for _ in knots]
    soc_min = draw(st.floats(0.0, 0.5))
    soc_max = draw(st.floats(soc_min + 0.05, 1.0))
    edge = draw(st.sampled_from(["any", "low", "high"]))
    if edge == "low":
        soc = soc_min + draw(st.floats(0.0, 1e-3))
    elif edge == "high":
        soc = soc_max - draw(st.floats(0.0, 1e-3))
    else:
        soc = draw(st.floats(soc_min, soc_max))
    energy_kwh = draw(st.sampled_from([0.05, 0.5, 3.0, 40.0, 100.0]))
    return dict(
        curve=_curve(volts, knots), soc_min=soc_min, soc_max=soc_max, soc=soc,
        cap=energy_kwh * 3.6e6 / nominal,
        res=draw(st.floats(1e-3, 1.0)),
        dts=np.array(draw(st.lists(st.floats(0.1, 10.0), min_size=1, max_size=4))),
        p_dis=draw(st.floats(1e3, 5e5)),
        chg_max=draw(st.floats(0.0, 3e5)),
        p_bus=draw(st.floats(-3e5, 5e5)),
        cls=draw(st.sampled_from([0.0, 1.0, 2.0])),
        aux=draw(st.floats(0.0, 3e3)),
    )


def _tab(p_bus, cls):
    tab = np.zeros((tr.N_TRACE, 1))
    tab[tr.T_BUS, 0], tab[tr.T_CLASS, 0] = p_bus, cls
    return tab


@settings(max_examples=400, deadline=None)
@given(_case())
def test_the_shortcut_takes_the_step_the_full_bounds_take(c):
    cs, slope, icept, cum = c["curve"]
    res, cap, soc, soc_lo, soc_max = c["res"], c["cap"], c["soc"], c["soc_min"], c["soc_max"]
    e_lo = ocv_energy(soc_lo, segment_of(soc_lo, cs), cs, slope, icept, cum)
    e_max = ocv_energy(soc_max, segment_of(soc_max, cs), cs, slope, icept, cum)
    v_lo, r_hi, p_clear = clear_constants(cs, slope, icept, res, 1.0 / cap,
                                          longest_step(c["dts"]), soc_lo, soc_max, c["chg_max"])
    for d in c["dts"]:
        seg, ocv, r_eff = battery_state(soc, 0, d, res, 1.0 / cap, cs, slope, icept)
        p_avail, p_chg, p_soc = battery_limits(
            soc, seg, ocv, r_eff, 1.0 / d, res, cap, soc_lo, e_lo, soc_max, e_max, c["p_dis"],
            c["chg_max"], cs, slope, icept, cum)
        # the bus power drawn freely, at the shortcut's own bound and on either side of the
        # full bounds
        probes = (c["p_bus"], p_clear, -0.5 * p_clear, 0.999 * p_avail, 1.001 * p_avail,
                  -0.999 * p_chg, -1.001 * p_chg)
        for p_bus in probes:
            if not within_bounds(p_bus, c["cls"], soc, ocv, r_eff, cap / d, soc_lo, soc_max,
                                 c["p_dis"], c["chg_max"], v_lo, r_hi, p_clear):
                continue
            full, short = _tab(p_bus, c["cls"]), _tab(p_bus, c["cls"])
            taken, soc_full, dep_full = table_step(
                full, 0, p_avail, p_chg, 0.0, soc, seg, ocv, r_eff, p_avail == p_soc, p_soc,
                soc_lo, 0.0, d, res, cap, 1.0 / cap, soc_lo, soc_max, c["aux"], cs, slope, icept)
            soc_short, dep_short = battery_of_step(
                short, 0, p_bus, soc, seg, ocv, r_eff, soc_lo, 0.0, d, res, cap, 1.0 / cap,
                soc_lo, soc_max, c["aux"], cs, slope, icept)
            assert taken
            assert (soc_short, dep_short) == (soc_full, dep_full)
            np.testing.assert_array_equal(short, full)
            # and the flag P_SOC would set cannot be set: the step is short of it
            assert not (p_avail == p_soc and p_bus >= p_soc * (1.0 - 1e-9))


def test_the_shortcut_holds_in_the_middle_of_the_window_and_not_at_its_edges():
    cs, slope, icept, _ = _curve([330.0, 380.0, 400.0], [0.0, 0.5, 1.0])
    cap = 40.0 * 3.6e6 / 360.0
    dts = np.ones(3)
    assert longest_step(dts) == 1.0 and longest_step(np.array([0.5, 2.5, 1.0])) == 2.5
    v_lo, r_hi, p_clear = clear_constants(cs, slope, icept, 0.1, 1.0 / cap, 1.0, 0.05, 0.95, 1e5)
    assert v_lo == 330.0 and p_clear == 0.5 * 330.0**2 / (4.0 * r_hi)

    def holds(soc, p_bus, cls):
        _, ocv, r_eff = battery_state(soc, 0, 1.0, 0.1, 1.0 / cap, cs, slope, icept)
        return within_bounds(p_bus, cls, soc, ocv, r_eff, cap, 0.05, 0.95, 2e5, 1e5, v_lo,
                             r_hi, p_clear)

    assert holds(0.5, 20e3, 1.0) and holds(0.5, -20e3, 2.0)
    assert not holds(0.5, 3e5, 1.0)            # beyond the most discharge power
    assert not holds(0.5, -2e5, 2.0)           # beyond the most charge power
    assert not holds(0.95, -1e3, 2.0)          # a full window takes no regeneration
    assert not holds(0.05 + 1e-9, 1e3, 1.0)    # an empty window's P_SOC is not the transfer limit
    off = clear_constants(cs, slope, icept, 0.1, 1.0 / cap, 1.0, 0.05, 0.95, -1.0)
    assert off == (np.inf, 0.0, -np.inf)
