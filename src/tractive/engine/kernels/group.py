r"""Vehicles in small groups over one cycle (numba): their steps on the trace in lockstep.

A step on the trace of a level route without the weather has its SOC-independent half in the
vehicle's table (:mod:`tractive.engine.kernels.trace`); what is left is the battery's half
(:func:`~tractive.engine.kernels.tablestep.table_step`), a chain of dependent operations from one
step's SOC to the next (the OCV segment, V_oc, the window's bounds, the square root of the
current, the SOC) that one vehicle runs at the latency of that chain, with the core's other units
idle. Several vehicles driving the same cycle have independent chains: here :data:`GROUP` of them
take step j one after the other, then step j + 1, so that the core runs their chains side by
side. The two lanes are written out, each vehicle's state a tuple of values the compiler keeps in
registers: a loop over the group's vehicles, their state in arrays and the views of their OCV
curves made at every step, ran no faster than one vehicle at a time (a step is some 250
instructions, about what the core holds in flight: the next vehicle's chain has to start within
it).

Each vehicle of a group stays in the lockstep while the loop
(:func:`tractive.engine.kernels.loop.drive`) would take its step from the table: the table is
usable (a level route, no weather, no series kept), the car is on the trace (it is, by
induction: every step taken from the table ends at the cycle's next speed), its driver demands
the cycle's next speed, the row's class is ≥ 0 and the battery's bounds hold. On the trace the
forward driver's speed error is 0: its integrator stays 0 and, its gains finite (K_p > 0,
K_i ≥ 0), it demands exactly the cycle's next speed, as the backward driver does; so the lockstep
is the same for both models and a vehicle leaves it with the integrator at 0. At the first
step where any of these fails the vehicle leaves the group with its state (the step, its SOC and
OCV segment, its position, the depleted flag; its speed is the cycle's)
and the loop drives it alone from that step on, exactly as it would have had it driven the
vehicle from the start: the same operations in the same order, so the same numbers bit for bit.
"""

from __future__ import annotations

from numba import njit

from . import trace as tr
from .battery import (
    battery_limits,
    battery_state,
    clear_constants,
    longest_step,
    ocv_energy,
    ocv_segments,
    segment_of,
    within_bounds,
)
from .tablestep import battery_of_step, table_step

#: Vehicles stepped side by side (the lanes of :func:`lockstep`; the last group of a call may hold
#: fewer)
GROUP = 2

#: A vehicle's state in the group (:func:`group_start`, :func:`lockstep`): the step where it left
#: the lockstep (−1 while in it; the cycle's steps when it never left), the SOC [-], its OCV
#: segment, the position [m], the depleted flag, whether the table is used (1) or not (0)
STATE = ("start", "soc", "segment", "position_m", "depleted", "table")
N_STATE = len(STATE)
S_START, S_SOC, S_SEG, S_X, S_DEPLETED, S_TABLE = range(N_STATE)

#: A vehicle's battery constants in the group: R [Ω], Q [C], 1/Q [1/C], the SOC window [-], the
#: OCV energy at its ends [V], the most discharge and charge power [W], the auxiliaries [W], the
#: constants of the battery's shortcut (V_lo [V], R_hi [Ω], P_clear [W]:
#: :func:`~tractive.engine.kernels.battery.clear_constants`), the knots of its OCV curve
CONSTANTS = ("res", "cap", "inv_cap", "soc_min", "soc_max", "e_min", "e_max", "p_dis", "p_chg",
             "aux", "v_lo", "r_hi", "p_clear", "knots")
N_CONST = len(CONSTANTS)
C_RES, C_CAP, C_INV_CAP, C_SOC_MIN, C_SOC_MAX, C_E_MIN, C_E_MAX = range(7)
C_P_DIS, C_P_CHG, C_AUX, C_V_LO, C_R_HI, C_P_CLEAR, C_NC = range(7, N_CONST)


@njit(cache=True, error_model="numpy")
def group_start(dt, target, route, params, i0, own, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv,
                keep, tab, ocv, const, state):
    """Prepare the group of vehicles i0, i0 + 1, ... (one row of *tab*, *ocv*, *const* and
    *state* each) for :func:`lockstep`.

    Parameters
    ----------
    dt, target : ndarray (m,), ndarray (m + 1,)
        Step durations [s] and the cycle's speeds [m/s].
    route : tuple (pos, sin, cos, nseg)
        The route (:func:`tractive.engine.kernels.loop.drive`); the table is used only on a level
        one (nseg = 0).
    params : ndarray of :data:`~tractive.engine.kernels.records.VEHICLE`
        Every vehicle's record; the group's are rows i0 to i0 + g − 1.
    i0, own : int, bool
        The group's first vehicle; whether each vehicle has its own row of the tables (else all
        read row 0).
    mspd, mtrq, meff, mgen, osoc, ov : ndarray
        The efficiency maps and OCV curves (padded tables, one row per vehicle or one shared).
    dsoc, dv : ndarray
        The default OCV curve (SOC [-], V_oc per nominal volt [-]).
    keep : bool
        Whether a series is kept (then the table is not used).
    tab : ndarray (g, N_TRACE, m)
        Filled with each vehicle's steps on the trace
        (:func:`~tractive.engine.kernels.trace.trace_table`) where its table is used.
    ocv : ndarray (g, 4, n_knots)
        Filled with each vehicle's OCV curve in segments: knots [-], slope [V], intercept [V],
        ∫V_oc ds [V] (:func:`~tractive.engine.kernels.battery.ocv_segments`), padded.
    const : ndarray (g, N_CONST)
        Filled with each vehicle's battery constants (:data:`CONSTANTS`).
    state : ndarray (g, N_STATE)
        Filled with each vehicle's state at the cycle's start (:data:`STATE`).
    """
    level = route[3] == 0
    d_max = longest_step(dt)
    for q in range(tab.shape[0]):
        i = i0 + q
        t = i * own
        p = params[i]
        cs, slope, icept, cum = ocv_segments(p, osoc[t], ov[t], dsoc, dv)
        nc = cs.size
        ocv[q, 0, :nc] = cs
        ocv[q, 1, :nc - 1] = slope
        ocv[q, 2, :nc - 1] = icept
        ocv[q, 3, :nc] = cum
        c = const[q]
        c[C_RES], c[C_CAP], c[C_INV_CAP] = p.resistance_ohm, p.capacity_c, 1.0 / p.capacity_c
        c[C_SOC_MIN], c[C_SOC_MAX] = p.soc_min, p.soc_max
        c[C_E_MIN] = ocv_energy(p.soc_min, segment_of(p.soc_min, cs), cs, slope, icept, cum)
        c[C_E_MAX] = ocv_energy(p.soc_max, segment_of(p.soc_max, cs), cs, slope, icept, cum)
        c[C_P_DIS], c[C_P_CHG] = p.max_discharge_power_w, p.max_charge_power_w
        c[C_AUX], c[C_NC] = p.aux_power_w, float(nc)
        table = level and p.thermal_on <= 0.0 and not keep
        c[C_V_LO], c[C_R_HI], c[C_P_CLEAR] = clear_constants(
            cs, slope, icept, p.resistance_ohm, 1.0 / p.capacity_c, d_max, p.soc_min, p.soc_max,
            p.max_charge_power_w, table)
        if table:
            tr.trace_table(dt, target, p, mspd[t], mtrq[t], meff[t], mgen[t], tab[q])
        s = state[q]
        s[S_START] = -1.0 if table else 0.0
        s[S_SOC], s[S_SEG], s[S_X] = p.soc_start, 0.0, 0.0
        s[S_DEPLETED], s[S_TABLE] = 0.0, 1.0 if table else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def lane_of(state, ocv, const, tab, speed, lane, target):
    """Lane *lane*'s vehicle (the group's last where the group holds fewer): its state
    (in the lockstep, SOC, segment, position, depleted flag, the step where it left), its OCV
    segments, battery constants, table and speeds."""
    q = min(lane, state.shape[0] - 1)
    s, c = state[q], const[q]
    nc = int(c[C_NC])
    on = lane < state.shape[0] and s[S_START] < 0.0
    if on:
        speed[q, 0] = target[0]
    return ((on, s[S_SOC], int(s[S_SEG]), s[S_X], s[S_DEPLETED], 0),
            (ocv[q, 0, :nc], ocv[q, 1, :nc - 1], ocv[q, 2, :nc - 1], ocv[q, 3, :nc]),
            (c[C_RES], c[C_CAP], c[C_INV_CAP], c[C_SOC_MIN], c[C_SOC_MAX], c[C_E_MIN],
             c[C_E_MAX], c[C_P_DIS], c[C_P_CHG], c[C_AUX], c[C_V_LO], c[C_R_HI], c[C_P_CLEAR]),
            tab[q], speed[q])


@njit(cache=True, inline="always", error_model="numpy")
def lane_step(lane, j, d, inv_d, t1, segments, constants, tab, speed):
    """Step j of a lane's vehicle from its table, as the loop would (where
    :func:`~tractive.engine.kernels.battery.within_bounds` holds, without the battery's bounds;
    else with them (:func:`~tractive.engine.kernels.battery.battery_limits`), then
    :func:`~tractive.engine.kernels.tablestep.table_step`), or its leaving the lockstep."""
    on, soc, seg, x, depleted, start = lane
    if not on:
        return lane
    cs, slope, icept, cum = segments
    res, cap, inv_cap, soc_min, soc_max, e_min, e_max, p_dis, p_chg_max, aux, v_lo, r_hi, \
        p_clear = constants
    seg, v_oc, r_eff = battery_state(soc, seg, d, res, inv_cap, cs, slope, icept)
    cls = tab[tr.T_CLASS, j]
    taken = cls >= 0.0 and within_bounds(tab[tr.T_BUS, j], cls, soc, v_oc, r_eff, cap * inv_d,
                                         soc_min, soc_max, p_dis, p_chg_max, v_lo, r_hi, p_clear)
    if taken:
        soc, depleted = battery_of_step(tab, j, tab[tr.T_BUS, j], soc, seg, v_oc, r_eff, soc_min,
                                        depleted, d, res, cap, inv_cap, soc_min, soc_max, aux,
                                        cs, slope, icept)
    elif cls >= 0.0:
        p_avail, p_chg, p_soc = battery_limits(soc, seg, v_oc, r_eff, inv_d, res, cap, soc_min,
                                               e_min, soc_max, e_max, p_dis, p_chg_max, cs,
                                               slope, icept, cum)
        taken, soc, depleted = table_step(
            tab, j, p_avail, p_chg, 0.0, soc, seg, v_oc, r_eff, p_avail == p_soc, p_soc, soc_min,
            depleted, d, res, cap, inv_cap, soc_min, soc_max, aux, cs, slope, icept)
    if taken:
        x += tab[tr.T_MOVED, j]
        speed[j + 1] = t1
        return on, soc, seg, x, depleted, start
    return False, soc, seg, x, depleted, j


@njit(cache=True, inline="always", error_model="numpy")
def lane_end(state, lane, a, m):
    """Write lane *lane*'s vehicle's state where it left the lockstep (m: it never did)."""
    if lane < state.shape[0] and state[lane, S_START] < 0.0:
        on, soc, seg, x, depleted, start = a
        s = state[lane]
        s[S_SOC], s[S_SEG], s[S_X], s[S_DEPLETED] = soc, float(seg), x, depleted
        s[S_START] = float(m) if on else float(start)


# no reference counting (_nrt=False, as the loop): it allocates nothing
@njit(cache=True, error_model="numpy", _nrt=False)
def lockstep(dt, target, tab, ocv, const, state, speed):
    """Step the group's vehicles side by side while each takes its steps from its table.

    Two lanes, written out (each lane's state in registers; a group of fewer vehicles leaves
    the last lanes idle), each lane's step the loop's (:func:`lane_step`).

    Parameters
    ----------
    dt, target : ndarray (m,), ndarray (m + 1,)
        Step durations [s] and the cycle's speeds [m/s].
    tab, ocv, const : ndarray
        From :func:`group_start`; the battery's rows of *tab* (T_CHEM, T_LBATT, T_AUX) are
        written for every step taken (:func:`~tractive.engine.kernels.tablestep.table_step`).
    state : ndarray (g, N_STATE), g ≤ GROUP
        Each vehicle's state (:data:`STATE`), on return the state at the start of the step where
        it left the lockstep (``state[q, S_START]``; m when it never did).
    speed : ndarray (g, m + 1)
        The achieved speeds [m/s], written for the steps taken here.
    """
    m = dt.size
    a0, o0, c0, t0, v0 = lane_of(state, ocv, const, tab, speed, 0, target)
    a1, o1, c1, t1_, v1 = lane_of(state, ocv, const, tab, speed, 1, target)
    for j in range(m):
        if not (a0[0] or a1[0]):
            break
        d = dt[j]
        inv_d = 1.0 / d
        t1 = target[j + 1]      # both drivers' demand on the trace (see the module)
        a0 = lane_step(a0, j, d, inv_d, t1, o0, c0, t0, v0)
        a1 = lane_step(a1, j, d, inv_d, t1, o1, c1, t1_, v1)
    lane_end(state, 0, a0, m)
    lane_end(state, 1, a1, m)


@njit(cache=True, error_model="numpy")
def many_flags(mspd, summaries):
    """(each vehicle has its own row of the tables, keep no series) for the loops over vehicles.

    The tables hold one row when no vehicle has its own efficiency map or OCV curve; ``keep`` is
    False computed at run time rather than written as a constant, so that the loop is called
    with the very argument types of the single-vehicle calls and compiled once (a literal False
    would compile a second specialization of the whole step)."""
    return mspd.shape[0] > 1, summaries.shape[0] < 0


@njit(cache=True, error_model="numpy")
def road_load_coefficients(p):
    """(F0, F1, F2) of the vehicle's road load on level ground in still air [N, N·s/m, N·s²/m²]
    (SAE J2951's target coefficients)."""
    if p.has_road_load > 0.0:
        return p.road_load_a_n, p.road_load_b_n_per_mps, p.road_load_c_n_per_mps2
    return p.rolling_force_n, 0.0, p.aero_n_per_mps2
