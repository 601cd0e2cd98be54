r"""The battery and the weather of a step (numba): the cabin's and the pack's lumped temperatures,
the HVAC and the pack heater; the OCV curve in segments, the cell's current and SOC over a step,
and the SOC window as power bounds. The equations are in :mod:`tractive.engine.kernels.loop`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def battery_current(p_bus, ocv, res, soc_per_amp):
    r"""(current I [A], the SOC it takes I·soc_per_amp [-]) for a terminal power p_bus [W]
    (≤ V²/4R): the smaller root of R·I² − V·I + P = 0,

    .. math::

        I = \frac{V - \sqrt{V^2 - 4RP}}{2R} = \frac{2P}{V + \sqrt{V^2 - 4RP}}.

    The first form where 4R|P| > 1e-4·V²: no divide after the square root on the chain from
    one step's SOC to the next (1/(2R) needs only the segment's R, known early; 6–15 % off a
    vehicle's step in ``simulate_many``, docs/benchmarks.md); below that it would cancel (a
    relative error of 2ε·V²/(4R|P|)) and the second is taken, as for R = 0 (I = P/V)."""
    disc = ocv * ocv - 4.0 * res * p_bus
    if disc < 0.0:
        disc = 0.0
    root = math.sqrt(disc)
    if res > 0.0 and abs(4.0 * res * p_bus) > 1e-4 * (ocv * ocv):
        k = 0.5 / res
        return (ocv - root) * k, (ocv - root) * (k * soc_per_amp)
    current = 2.0 * p_bus / (ocv + root)
    return current, current * soc_per_amp


# --- the weather ----------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def lumped_step(t, ta, source, ua, c, d):
    """A lumped heat capacity after d with a constant source [°C] (exact:
    :func:`tractive.physics.climate.first_order_step`, as T + (T_a − T)·x·φ + S·(d/C)·φ)."""
    d_over_c = d / c
    x = ua * d_over_c
    phi = -math.expm1(-x) / x if x > 0.0 else 1.0
    return t + (ta - t) * x * phi + source * d_over_c * phi


@njit(cache=True, inline="always", error_model="numpy")
def heat_to_reach(t, ta, target, gains, ua, c, d):
    """The constant heat [W] that brings t to target in d
    (:func:`tractive.physics.climate.heat_to_reach`)."""
    d_over_c = d / c
    x = ua * d_over_c
    phi = -math.expm1(-x) / x if x > 0.0 else 1.0
    return (target - t - (ta - t) * x * phi) / (d_over_c * phi) - gains


@njit(cache=True, error_model="numpy")
def weather_at_step(d, t_cab, t_bat, p):
    """The weather's part of a step, from the cabin's and the pack's temperatures at its start:
    (HVAC heat to the cabin [W], HVAC electrical power [W], pack heater power [W],
    R/R_ref [-], usable share of the SOC window [-], charge-power share [-], discharge-power
    share [-]: a hot pack's derating, f_h, in the charge share too)
    (:mod:`tractive.physics.climate`)."""
    q_cab = p_hvac = p_heater = 0.0
    r_factor = q_factor = c_factor = h_factor = 1.0
    if p.hvac_on > 0.0:
        need = heat_to_reach(t_cab, p.ambient_c, p.cabin_setpoint_c, p.cabin_gains_w,
                             p.cabin_conductance_w_per_k, p.cabin_capacity_j_per_k, d)
        q_cab = min(max(need, -p.hvac_cool_max_w), p.hvac_heat_max_w)
        if q_cab > 0.0:
            p_hvac = p.hvac_blower_w + q_cab / p.hvac_cop_heating
        else:
            p_hvac = p.hvac_blower_w - q_cab / p.hvac_cop_cooling
    if p.battery_thermal_on > 0.0:
        inv = 1.0 / (t_bat + 273.15) - 1.0 / (p.battery_reference_c + 273.15)
        r_factor = math.exp(p.battery_er_over_r_k * inv)
        q_factor = min(1.0, math.exp(-p.battery_eq_over_r_k * inv))
        c_factor = min(max((t_bat - p.charge_zero_c) / (p.charge_full_c - p.charge_zero_c),
                           0.0), 1.0)
        h_factor = min(max((p.hot_max_c - t_bat) / (p.hot_max_c - p.hot_derate_c), 0.0), 1.0)
        c_factor = min(c_factor, h_factor)
        if p.battery_heater_w > 0.0:
            need = heat_to_reach(t_bat, p.ambient_c, p.battery_heater_setpoint_c, 0.0,
                                 p.battery_conductance_w_per_k, p.battery_capacity_j_per_k, d)
            p_heater = min(max(need, 0.0), p.battery_heater_w)
    return q_cab, p_hvac, p_heater, r_factor, q_factor, c_factor, h_factor


# --- the loop -------------------------------------------------------------------------------

@njit(cache=True, error_model="numpy")
def ocv_segments(p, osoc, ov, dsoc, dv):
    """The OCV curve of a vehicle as (SOC knots, slope [V], intercept [V], ∫V ds from the first
    knot to each knot [V]) per segment."""
    if p.has_ocv > 0.0:
        nc = p.ocv_points
        cs, cv, vscale = osoc[:nc], ov[:nc], 1.0
    else:
        nc = dsoc.size
        cs, cv, vscale = dsoc, dv, p.nominal_voltage_v
    slope = np.empty(nc - 1)
    icept = np.empty(nc - 1)
    cum = np.zeros(nc)
    for i in range(nc - 1):
        slope[i] = vscale * (cv[i + 1] - cv[i]) / (cs[i + 1] - cs[i])
        icept[i] = vscale * cv[i] - slope[i] * cs[i]
        cum[i + 1] = cum[i] + 0.5 * vscale * (cv[i] + cv[i + 1]) * (cs[i + 1] - cs[i])
    return cs, slope, icept, cum


@njit(cache=True, error_model="numpy")
def cell_step(p_bus, soc, seg, d, res, cap, cs, slope, icept):
    r"""(current [A], SOC at the end) for a terminal power *p_bus* [W] over a step of *d* s.

    The cells give Q·∫V_oc dSOC over the SOC they move, exactly (the curve is piecewise linear:
    the step may cross knots), and R·I² is lost: P·Δt = Q·(E(SOC_0) − E(SOC_1)) − R·I²·Δt with
    I = Q·(SOC_0 − SOC_1)/Δt. Within one segment (slope b) this is P = V_0·I − (R + ½b·Δt/Q)·I²;
    across a knot the quadratic is solved again from the knot on, with the charge and energy
    already moved. Beyond the maximum power transfer the largest power is taken (the callers keep
    P below it)."""
    q = cap
    qq = q * q / d
    n = cs.size
    k = seg
    s_at = soc
    u0 = 0.0        # SOC moved so far (discharge positive, charge negative, as a magnitude)
    acc = 0.0       # ∫V ds over it [V]
    charging = p_bus < 0.0
    pd = abs(p_bus) * d
    for _ in range(n + 1):
        b = slope[k]
        v_at = icept[k] + b * s_at
        if charging:   # Q(acc + V δ + bδ²/2) + R Q² (u0 + δ)²/Δt = |P|Δt
            qa = 0.5 * q * b + res * qq
            qb = q * v_at + 2.0 * res * qq * u0
            qc = q * acc + res * qq * u0 * u0 - pd
        else:          # Q(acc + V δ − bδ²/2) − R Q² (u0 + δ)²/Δt = PΔt
            qa = -(0.5 * q * b + res * qq)
            qb = q * v_at - 2.0 * res * qq * u0
            qc = q * acc - res * qq * u0 * u0 - pd
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0.0:
            disc = 0.0
        denom = qb + math.sqrt(disc)
        delta = -2.0 * qc / denom if denom > 0.0 else 0.0
        if delta < 0.0:
            delta = 0.0
        if charging:
            room = cs[k + 1] - s_at
            if delta <= room or k >= n - 2:
                u0 += delta
                s_at += delta
                break
            acc += v_at * room + 0.5 * b * room * room
            u0 += room
            s_at = cs[k + 1]
            k += 1
        else:
            room = s_at - cs[k]
            if delta <= room or k <= 0:
                u0 += delta
                s_at -= delta
                break
            acc += v_at * room - 0.5 * b * room * room
            u0 += room
            s_at = cs[k]
            k -= 1
    current = q * u0 / d
    return (-current if charging else current), s_at


@njit(cache=True, inline="always", error_model="numpy")
def ocv_energy(x, seg, cs, slope, icept, cum):
    """∫ V_oc ds from the curve's first knot to SOC x in segment seg [V] (exact: linear)."""
    v0 = icept[seg] + slope[seg] * cs[seg]
    vx = icept[seg] + slope[seg] * x
    return cum[seg] + 0.5 * (v0 + vx) * (x - cs[seg])


@njit(cache=True, error_model="numpy")
def segment_of(x, cs):
    """The OCV segment that holds SOC x."""
    seg = 0
    while seg < cs.size - 2 and x > cs[seg + 1]:
        seg += 1
    return seg


@njit(cache=True, inline="always", error_model="numpy")
def battery_state(soc, seg, d, res, inv_cap, cs, slope, icept):
    r"""(OCV segment, V_oc [V], R_eff [Ω]) at SOC *soc* for a step of *d* [s], the segment
    searched from *seg*.

    The step's chemical energy is Q·∫V_oc dSOC over the SOC it moves: within a segment (slope
    s), V_oc·I − ½·s·(Δt/Q)·I², an effective resistance R_eff = R + ½·s·Δt/Q added to R."""
    nc = cs.size
    while seg < nc - 2 and soc > cs[seg + 1]:
        seg += 1
    while seg > 0 and soc < cs[seg]:
        seg -= 1
    ocv = icept[seg] + slope[seg] * soc
    r_eff = res + 0.5 * slope[seg] * d * inv_cap
    return seg, ocv, r_eff


@njit(cache=True, inline="always", error_model="numpy")
def battery_limits(soc, seg, ocv, r_eff, inv_d, res, cap, soc_lo, e_lo, soc_max, e_max, p_dis,
                   chg_max, cs, slope, icept, cum):
    r"""The battery's power bounds at the start of a step (:func:`battery_state` gave seg, V_oc
    and R_eff): (P_avail, P_charge, P_SOC) [W].

    P_avail = min(P_discharge, 0.999999999·V_oc²/4R_eff, P_SOC), where P_SOC empties the window
    exactly within the step (I = (SOC − SOC_lo)·Q/Δt; the transfer limit where that current is
    beyond the maximum power point); P_charge = min(P_charge,max, the power that fills the
    window exactly within the step)."""
    p_transfer = ocv * ocv / (4.0 * r_eff) * (1.0 - 1e-9) if r_eff > 0.0 else np.inf
    e_soc = ocv_energy(soc, seg, cs, slope, icept, cum)
    cap_d = cap * inv_d
    i_dis = max(soc - soc_lo, 0.0) * cap_d
    if r_eff > 0.0 and 2.0 * r_eff * i_dis >= ocv:
        p_soc = p_transfer
    else:
        p_soc = max(e_soc - e_lo, 0.0) * cap_d - res * i_dis * i_dis
    p_avail = min(p_dis, p_transfer, p_soc)
    i_chg = max(soc_max - soc, 0.0) * cap_d
    p_chg = min(chg_max, max(e_max - e_soc, 0.0) * cap_d + res * i_chg * i_chg)
    return p_avail, p_chg, p_soc


@njit(cache=True, error_model="numpy")
def longest_step(dt):
    """The longest of the steps *dt* [s] (0 for none)."""
    d_max = 0.0
    for d in dt:
        d_max = max(d_max, d)
    return d_max


@njit(cache=True, error_model="numpy")
def clear_constants(cs, slope, icept, res, inv_cap, d_max, soc_lo, soc_max, chg_max, used=True):
    r"""A vehicle's constants for :func:`within_bounds` over a cycle whose longest step is
    *d_max* [s] (:func:`longest_step`): (V_lo [V], R_hi [Ω], P_clear [W]); the shortcut off
    where it is not *used*.

    V_lo is the lowest V_oc of the curve (at a knot: it is piecewise linear), R_hi the largest
    R_eff of a step, and P_clear = ½·V_lo²/(4·R_hi), half the smallest transfer limit
    V_oc²/4R_eff of any step at V_oc ≥ V_lo and R_eff ≤ R_hi. The shortcut is off (V_lo = ∞,
    P_clear = −∞) for a curve that does not cover the SOC window, a V_lo or R_hi ≤ 0, or a
    negative charge power."""
    if not used:
        return np.inf, 0.0, -np.inf
    nc = cs.size
    v_lo, s_hi = np.inf, 0.0
    for k in range(nc - 1):
        v_lo = min(v_lo, icept[k] + slope[k] * cs[k], icept[k] + slope[k] * cs[k + 1])
        s_hi = max(s_hi, slope[k])
    r_hi = res + 0.5 * s_hi * d_max * inv_cap
    if not (v_lo > 0.0 and r_hi > 0.0 and cs[0] <= soc_lo and soc_max <= cs[nc - 1]
            and chg_max >= 0.0 and v_lo < np.inf):
        return np.inf, 0.0, -np.inf
    return v_lo, r_hi, 0.5 * (v_lo * v_lo / (4.0 * r_hi))


@njit(cache=True, inline="always", error_model="numpy")
def within_bounds(p_bus, cls, soc, ocv, r_eff, cap_d, soc_lo, soc_max, p_dis, chg_max, v_lo,
                  r_hi, p_clear):
    r"""Whether a step on the trace of class *cls* and bus power *p_bus* [W] is certainly within
    the battery's bounds of the moment (:func:`battery_limits`) and certainly does not reach
    P_SOC, decided without them (no divide, no OCV energy): the step is then taken from the
    table as it would be with them (:func:`tractive.engine.kernels.tablestep.table_step`), the
    same operations, so the same numbers bit for bit.

    It holds when P_SOC is the transfer limit (2·R_eff·I_dis ≥ V_oc, the bound's own test),
    V_oc ≥ V_lo and R_eff ≤ R_hi (:func:`clear_constants`: the transfer limit is then at least
    2·P_clear, so P_bus ≤ P_clear is below P_avail and below P_SOC·(1 − 10⁻⁹)), P_bus ≤
    P_discharge, and, regenerating (class 2, P_bus < 0), −P_bus within P_charge,max and within
    half of V_lo·I_chg, I_chg = (SOC_max − SOC)·Q/Δt, a lower bound of the window's charge
    power Q·∫V_oc dSOC/Δt over (SOC, SOC_max] (V_oc ≥ V_lo there; the factor ½ covers the
    rounding of the integral, SOC_max − SOC ≥ 10⁻⁹)."""
    i_dis = max(soc - soc_lo, 0.0) * cap_d
    if not (r_eff > 0.0 and 2.0 * r_eff * i_dis >= ocv):
        return False
    if not (ocv >= v_lo and r_eff <= r_hi and p_bus <= p_dis and p_bus <= p_clear):
        return False
    if cls == 2.0 and p_bus < 0.0:
        gap = soc_max - soc
        return gap >= 1e-9 and -p_bus <= chg_max and -p_bus <= 0.5 * v_lo * (gap * cap_d)
    return True


@njit(cache=True, inline="always", error_model="numpy")
def battery_update(p_term, soc, seg, ocv, r_eff, d, res, cap, inv_cap, soc_min, soc_max, cs,
                   slope, icept):
    """(current [A], SOC at the end of the step) for a terminal power *p_term* [W]: exact within
    the segment (:func:`battery_current`), across a knot by :func:`cell_step`; the SOC clipped to
    [SOC_min, SOC_max] (rounding at the window's edge)."""
    current, dsoc = battery_current(p_term, ocv, r_eff, d * inv_cap)
    soc_new = soc - dsoc
    if (soc_new < cs[seg] and seg > 0) or (soc_new > cs[seg + 1] and seg < cs.size - 2):
        current, soc_new = cell_step(p_term, soc, seg, d, res, cap, cs, slope, icept)
    return current, min(max(soc_new, soc_min), soc_max)
