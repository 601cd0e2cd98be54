r"""The one compiled time step of tractive, and the loop that drives it (numba).

Both simulation models run this loop; they differ only in the speed their driver *demands* at the
end of each step:

- **backward** (:func:`tractive.simulate` with ``model="backward"``): the cycle's next speed,
  v_des = v_cycle,j+1, from wherever the car is. Where that is infeasible the car drives at the
  achievable speed and asks for the cycle's speed again at the next step, so it catches up as soon
  as it can (the trace-miss treatment of FASTSim: it catches up in speed, not in distance);
- **forward** (``model="forward"``): a driver, feed-forward plus PI on the speed error with
  anti-windup (:class:`tractive.engine.forward.DriverModel`),

  .. math::

      v_{des} = v_{c,j+1} - (1 - K_p\Delta t)\,e_j + K_i\Delta t\textstyle\int e\,dt,
      \qquad e_j = v_{c,j} - v_j

  With no speed error the two demands are the same number, so where both follow the trace they
  give the same results bit for bit.

**The step** (from sample j to j+1, duration Δt; state: speed v_j ≥ 0, position x_j along the
route, SOC). Forces at the step's mean speed v̄ = (v_j + v_{j+1})/2 and the step's acceleration
a = (v_{j+1} − v_j)/Δt, so that the inertia term's energy m_eq·a·v̄·Δt is exactly the change of
kinetic energy ½m_eq(v_{j+1}² − v_j²) (the implicit midpoint rule):

.. math::

    F = m_{eq}\,a + F_{RR}(\bar v) + F_G + F_{AD}(\bar v),\qquad P_{wheel} = F\,\bar v

The grade is the route's, looked up by **position**: the mean of sin θ (and cos θ) over the
distance the step actually covers, [x_j, x_j + v̄Δt] (the route is the cycle's grade column laid
along the cycle's own distance), so that Σ F_G·Δx = m·g·Δh of the route at the distance driven.
Standing, the grade just ahead counts.

The demanded step is taken when it is within every limit; otherwise the step's end speed solves
F(v_{j+1}) = F_lim(v_{j+1}) by bisection (to 1e-13), where F_lim is the tightest of

1. the motor's envelope at ω = G·v̄/r: T ≤ T_max(ω) = min(T_peak, P_peak/ω), 0 beyond ω_max;
2. the battery: the bus power T·ω + P_loss(T, ω) + P_aux at most
   P_avail = min(P_discharge, 0.999999999·V_oc²/4R_eff, P_SOC), where P_SOC is the terminal
   power that empties the window exactly within the step (I = (SOC − SOC_min)·Q/Δt): **at
   SOC_min the traction power is zero** (and what the motor's idle losses and the auxiliaries
   cannot get, they do not get: the pack is disconnected);
3. the driven tyres: the force they pass to the road, F − m_drv·a, at most μ·N_d(a) (weight
   transfer, :mod:`tractive.physics.traction`), where m_drv = (J_driven wheels + G²J_M/η_g)/r²
   is the inertia the motor accelerates directly — the tyre force accelerates m and the non-driven
   wheels only;
4. braking, the four tyres: −(F − (m_eq − m)·a) ≤ μ·m·g·cos θ, and F ≤ 0 where spinning the
   wheels up takes more than that grip (a steep icy descent: the car coasts; no tyre slip).

If even the most force cannot keep the car moving (a wall; a margin below 1e-12 of the car's
weight counts as none: it is within the rounding of the forces), it stops within the step after
τ = m_eq·v_j/(F_res − F_lim) and the brakes hold it; a car at rest that cannot move off stays.
A demand beyond the top speed ω_max·r/G (motor or limiter) is held at it (braking on a descent;
limited by the motor); a car standing where |F_G| > μ·m·g·cos θ stays, limited by braking
traction (nothing here slides).

**The power flow** of the step as driven: driving, T = F·r/(G·η_g); braking, the regenerative
torque T = max(F·share·fade(v̄)·r·η_g/G, −T_max(ω), −(μN_d − m_drv·a)·r·η_g/G) (the driven
axle's share, the low-speed fade, the generating envelope, the driven tyres' grip), scaled down
where the bus power leaves [−P_charge, P_avail] to where it meets the bound it passed (the bus
power is convex in the share of the torque kept, so it crosses the bound once: bisection), or to
none where even the idle motor and the auxiliaries need more than P_avail, where
P_charge = min(P_charge,max, the power that fills the window exactly within the step):
**regeneration above SOC_max goes to the friction brakes**; where the regeneration is weaker
than the auxiliaries and the pack cannot give the rest (at SOC_min), the motor still brakes fully
and feeds them, and they get only what it and the pack give. The gear loses (1 − η_g) of what
passes it; the friction brakes take the rest of the braking. The battery is V_oc(SOC) behind R; the
chemical energy of a step is exactly Q·∫V_oc dSOC over the SOC it moves (V_oc is linear in SOC
within a segment of the curve, slope s), so with ΔSOC = I·Δt/Q the terminal power is
P = V_oc·I − (R + ½·s·Δt/Q)·I² (V_oc at the start of the step):

.. math::

    I = \frac{2P}{V_{oc} + \sqrt{V_{oc}^2 - 4R_{eff}P}},\quad R_{eff} = R + \tfrac12 s\,\Delta t/Q,
    \quad P_{chem} = P + R I^2,\quad SOC \leftarrow SOC - I\,\Delta t/Q

— so a battery never gives more than its usable energy, nor takes more than its window holds
(P_SOC above is Q·∫V_oc dSOC to SOC_min per Δt, less R·I²). SOC never leaves
[SOC_min, SOC_max].

**The weather** (:mod:`tractive.physics.climate`; only when the vehicle's climate control or battery
temperature model is on, one branch per step otherwise). At the start of each step, from the
cabin's temperature T_c and the pack's T_b: the HVAC's heat Q (what brings the cabin to its set
point within the step, within its limits) and electrical power P_HVAC = P_blower + Q/COP; the
pack heater's power; the pack's resistance R·exp[E_R/𝓡(1/T_b − 1/T_ref)], which replaces R in
everything above, the usable share f_Q(T_b) of the SOC window (its bottom rises to
SOC_max − (SOC_max − SOC_min)·f_Q, which replaces SOC_min in P_SOC), the charge power (at most
its share f_c of a rate of the usable energy) and, hot, both powers' share f_h (none at T_max).
The HVAC and the heater are fed first: P_avail and P_charge shift by what they draw, so the
terminal power is the drive's and the auxiliaries' plus theirs (what the pack cannot give, they
do not get). After the step the cabin and the pack move by the exact solution of
C·dT/dt = S − UA·(T − T_a) with the step's heat: Q and the sun's and occupants' gains for the
cabin, R·I² and the heater for the pack.

**The steps on the trace** (:mod:`tractive.engine.kernels.trace`): on a level route without the
weather, where the car is on the trace, the step binds no SOC-independent limit and the battery's
bounds hold for its bus power, the loop takes the step's SOC-independent half from a table made
before the loop, by the same expressions (the bounds not even computed where the bus power is
certainly within them, :func:`~tractive.engine.kernels.battery.within_bounds`); the energies
are summed after the loop, row by row (:func:`~tractive.engine.kernels.trace.table_sums`).

Energy bookkeeping closes exactly: E_battery = E_wheel,net + L_gear + L_motor + L_battery +
L_brakes + E_aux + E_HVAC + E_heater, and E_wheel,net = E_RR + E_AD + E_G + E_inertia.

Parameters travel as one numpy record per vehicle (:data:`VEHICLE`, read as ``p.mass_kg``),
the efficiency map and OCV curve as padded tables. ``tests/engine_reference.py`` re-implements
the step in plain numpy from :mod:`tractive.physics` (forces, powertrain, traction); the tests
hold the two to 1e-9 on random vehicles and cycles with limits binding.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ...units import RADPS_TO_RPM
from . import group as gr
from . import trace as tr
from .battery import (
    battery_limits,
    battery_state,
    battery_update,
    clear_constants,
    longest_step,
    lumped_step,
    ocv_energy,
    ocv_segments,
    segment_of,
    weather_at_step,
    within_bounds,
)
from .group import GROUP, many_flags, road_load_coefficients
from .j2951 import N_J2951, j2951_into
from .records import (  # noqa: F401  (the records' names: read from here too)
    LIM_BATTERY,
    LIM_BRAKE_TRACTION,
    LIM_MOTOR,
    LIM_NONE,
    LIM_TRACTION,
    N_SERIES,
    N_SUMMARY,
    SERIES_INDEX,
    SERIES_ROWS,
    SUMMARY_FIELDS,
    SUMMARY_INDEX,
    VEHICLE,
)
from .step import (  # noqa: F401  (limit_series: the compiled calls read it from here)
    SLACK,
    bounded_step,
    driven_load,
    driver_demand,
    envelope,
    limit_series,
    mean_grade,
    motor_loss,
    regen_fade,
    resistance,
    seek,
)
from .tablestep import battery_of_step, table_step
from .tolerance import N_TOLERANCE, time_lag, tolerance_into


@njit(cache=True, error_model="numpy")
def run(dt, target, route, p, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, forward, kp, ki,
        summary, speed_out, series, keep):
    """:func:`drive`, the OCV curve (*osoc*, *ov*; else *dsoc*, *dv*) made into segments."""
    cs, slope, icept, cum = ocv_segments(p, osoc, ov, dsoc, dv)
    # the steps on the trace, computed before the loop (kernels.trace): a level route, no weather
    table = route[3] == 0 and p.thermal_on <= 0.0 and not keep
    zero = np.int64(0)      # typed int64, not the literal 0: drive() is compiled once for all calls
    tab = np.empty((tr.N_TRACE, dt.size))
    if table:
        tr.trace_table(dt, target, p, mspd, mtrq, meff, mgen, tab)
    drive(dt, target, route, p, mspd, mtrq, meff, mgen, cs, slope, icept, cum, forward, kp, ki,
          summary, speed_out, series, keep, tab, table, zero, p.soc_start, zero, 0.0, 0.0, 0.0)


# _nrt=False, no reference counting (nothing allocated; counting arrays cost ~15 % of a step)
@njit(cache=True, error_model="numpy", _nrt=False)
def drive(dt, target, route, p, mspd, mtrq, meff, mgen, cs, slope, icept, cum, forward, kp, ki,
          summary, speed_out, series, keep, tab, table, j0, soc, seg, x, integ, depleted):
    """Drive one vehicle through the cycle: fill *summary*, the achieved speeds *speed_out*
    and, when *keep*, the per-sample *series*.

    Parameters
    ----------
    dt : ndarray (m,)
        Step durations [s].
    target : ndarray (m + 1,)
        The cycle's speeds [m/s].
    route : tuple (pos, sin, cos, nseg)
        Route positions [m] (m + 1) and each segment's sin θ and cos θ (nseg = m, or 0 when
        the route is level).
    p : record of :data:`VEHICLE`
    mspd, mtrq, meff, mgen : ndarray
        The efficiency map (speeds [rad/s], torques [N·m], motoring and generating efficiency).
    cs, slope, icept, cum : ndarray
        The OCV curve in segments (:func:`~tractive.engine.kernels.battery.ocv_segments`).
    forward : bool
        The forward driver (PI with gains kp [1/s], ki [1/s²]); else the backward one.
    tab, table : ndarray (N_TRACE, m), bool
        The steps on the trace (:func:`~tractive.engine.kernels.trace.trace_table`), used when
        *table*: a step on the trace within the row's limits and the battery's is taken from it.
    j0, soc, seg, x, integ, depleted : int, float, int, float, float, float
        The first step to make, on the trace (0 at the cycle's start; the steps before it were
        taken from the table, :mod:`~tractive.engine.kernels.group`), and the state there: the
        SOC [-], its OCV segment, the position [m], the driver's integrator [m], the depleted flag.
    """
    m = dt.size
    pos, sn, cs_route, nseg = route
    mass, grav = p.mass_kg, p.gravity_mps2
    r, gear, eta = p.wheel_radius_m, p.gear_ratio, p.gear_efficiency
    meq = p.equivalent_mass_kg
    gear_over_r = gear / r
    k_drive = r / (gear * eta)
    k_regen = r * eta / gear
    mu = p.friction_coefficient
    aux = p.aux_power_w
    res = res_ref = p.resistance_ohm
    cap = p.capacity_c
    inv_cap = 1.0 / cap
    soc_min, soc_max = p.soc_min, p.soc_max
    p_dis, p_chg_max = p.max_discharge_power_w, p.max_charge_power_w
    e_min = ocv_energy(soc_min, segment_of(soc_min, cs), cs, slope, icept, cum)
    e_max = ocv_energy(soc_max, segment_of(soc_max, cs), cs, slope, icept, cum)
    k = 0
    v = target[j0]
    speed_out[j0] = v
    e_refused = e_unserved = 0.0
    lim_steps = lim_time = f_short_max = stall_time = 0.0
    p_short_motor = p_short_batt = err_max = 0.0
    n_motor = n_batt = n_trac = n_brake = 0.0
    thermal = p.thermal_on > 0.0
    t_cab, t_bat = p.cabin_initial_c, p.battery_initial_c
    soc_lo, e_lo, chg_max, dis_max = soc_min, e_min, p_chg_max, p_dis
    q_cab = p_hvac = p_heater = p_load = e_hvac = e_heater = e_hvac_unserved = 0.0
    shortcut = table and j0 < m     # (off with no step left after a cycle in the lockstep)
    v_lo, r_hi, p_clear = clear_constants(cs, slope, icept, res, inv_cap, longest_step(dt) if
                                          shortcut else 0.0, soc_min, soc_max, p_chg_max, shortcut)
    for j in range(j0, m):
        d = dt[j]
        inv_d = 1.0 / d
        if thermal:   # the weather: HVAC and pack heater loads, the pack at its temperature
            q_cab, p_hvac, p_heater, r_factor, q_factor, c_factor, h_factor = weather_at_step(
                d, t_cab, t_bat, p)
            p_load = p_hvac + p_heater
            res = res_ref * r_factor
            soc_lo = soc_max - (soc_max - soc_min) * q_factor
            e_lo = ocv_energy(soc_lo, segment_of(soc_lo, cs), cs, slope, icept, cum)
            chg_max = min(p_chg_max, p.charge_rate_w * c_factor)
            dis_max = p_dis * h_factor                    # a hot pack's derating
        # the driver's demand
        err, stopped, v_des, integ = driver_demand(forward, target, j, v, d, kp, ki, integ)
        capped = gear_over_r * v_des > p.max_speed_radps * (1.0 + SLACK)   # held at the top
        v_des = p.max_speed_radps / gear_over_r if capped else v_des

        # the battery at the start of the step: V_oc(SOC), and on the trace within the table's
        # limits and certainly within the battery's bounds, the table's step without them
        seg, ocv, r_eff = battery_state(soc, seg, d, res, inv_cap, cs, slope, icept)
        on_table = table and v == target[j] and v_des == target[j + 1] \
            and tab[tr.T_CLASS, j] >= 0.0
        taken = on_table and within_bounds(tab[tr.T_BUS, j], tab[tr.T_CLASS, j], soc, ocv, r_eff,
                                           cap * inv_d, soc_lo, soc_max, dis_max, chg_max, v_lo,
                                           r_hi, p_clear)
        if taken:
            soc, depleted = battery_of_step(tab, j, tab[tr.T_BUS, j], soc, seg, ocv, r_eff, soc_lo,
                                            depleted, d, res, cap, inv_cap, soc_min, soc_max, aux,
                                            cs, slope, icept)
        else:   # the window's power limits
            p_avail, p_chg, p_soc = battery_limits(soc, seg, ocv, r_eff, inv_d, res, cap, soc_lo,
                                                   e_lo, soc_max, e_max, dis_max, chg_max, cs,
                                                   slope, icept, cum)
            soc_bound = p_avail == p_soc
            window_chg = p_chg < chg_max
            # the HVAC and the pack heater are fed first: what is left drives (and regeneration
            # may charge that much more); 0 without the weather
            served = 0.0
            if thermal:
                served = min(p_load, max(p_avail, 0.0))
                p_avail -= served
                p_chg += served
            if on_table:   # the table's step, if the battery's bounds allow it
                taken, soc, depleted = table_step(
                    tab, j, p_avail, p_chg, served, soc, seg, ocv, r_eff, soc_bound, p_soc,
                    soc_lo, depleted, d, res, cap, inv_cap, soc_min, soc_max, aux, cs, slope,
                    icept)
        if taken:
            if forward and not stopped:
                integ += err * d
            x += tab[tr.T_MOVED, j]
            v = v_des
            speed_out[j + 1] = v
            continue

        # the demanded step, if it is within every limit
        k = seek(x, k, pos, nseg) if nseg > 0 else 0
        vbar = 0.5 * (v + v_des)
        accel = (v_des - v) * inv_d
        sin_t, cos_t = mean_grade(x, x + vbar * d, k, pos, sn, cs_route, nseg)
        f_roll, f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
        f_des = f_roll + f_grade + f_aero + meq * accel
        which = LIM_MOTOR if capped else LIM_NONE
        frac = 1.0
        v1 = v_des
        have_loss = False
        demand_loss = 0.0
        if v == 0.0 and v_des == 0.0:                     # standing; the brakes hold it
            frac = 0.0                                    # (where the tyres can: else said)
            which = LIM_BRAKE_TRACTION if abs(f_grade) > mu * mass * grav * cos_t * (
                1.0 + SLACK) else which
        elif f_des > 0.0:
            aw = gear_over_r * vbar
            torque = f_des * k_drive
            t_env = envelope(aw, p)
            ok = torque <= t_env * (1.0 + SLACK)
            if ok:
                demand_loss = motor_loss(torque, aw, p, mspd, mtrq, meff, mgen)
                have_loss = True
                bus = torque * aw + demand_loss + aux
                ok = bus <= p_avail
            if ok:
                load = driven_load(accel, sin_t, cos_t, f_aero, p)
                ok = f_des <= (mu * load + p.driven_rotating_mass_kg * accel) * (1.0 + SLACK)
            if not ok:
                v1, frac, which = bounded_step(v, v_des, f_des, d, x, k, route, p_avail, p,
                                               mspd, mtrq, meff, mgen)
        elif f_des < 0.0:
            lim = max(mu * mass * grav * cos_t - p.rotating_mass_kg * accel, 0.0)
            if -f_des > lim * (1.0 + SLACK):
                v1, frac, which = bounded_step(v, v_des, f_des, d, x, k, route, p_avail, p,
                                               mspd, mtrq, meff, mgen)

        # the step as driven
        if frac < 1.0:                                    # stopping within it (or standing)
            vbar = 0.5 * v
            accel = -v / (frac * d) if frac > 0.0 else 0.0
        elif v1 != v_des:
            vbar = 0.5 * (v + v1)
            accel = (v1 - v) * inv_d
        if v1 != v_des or frac < 1.0:
            have_loss = False
            sin_t, cos_t = mean_grade(x, x + vbar * d * frac, k, pos, sn, cs_route, nseg)
            f_roll, f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
        f_inertia = meq * accel
        f_total = f_roll + f_grade + f_aero + f_inertia
        moved = vbar * d * frac
        p_wheel = f_total * vbar * frac
        w_motor = gear_over_r * vbar
        aw = abs(w_motor)
        t_max = envelope(aw, p)
        drive = p_wheel > 0.0
        if drive:
            torque = f_total * k_drive
        elif p_wheel < 0.0:
            load = driven_load(accel, sin_t, cos_t, f_aero, p)
            grip = mu * load - p.driven_rotating_mass_kg * accel
            torque = max(f_total * p.regen_share * regen_fade(vbar, p) * k_regen, -t_max,
                         -max(grip, 0.0) * k_regen)
        else:
            torque = 0.0
        shaft = torque * w_motor * frac
        if have_loss and drive and torque == f_des * k_drive:
            loss_motor = demand_loss                      # the demanded step, as computed
        elif frac > 0.0:
            loss_motor = motor_loss(torque, aw, p, mspd, mtrq, meff, mgen) * frac
        else:
            loss_motor = 0.0
        aux_served = aux
        p_bus = shaft + loss_motor + aux
        if (not drive) and torque != 0.0 and p_bus > p_avail and shaft + loss_motor < 0.0:
            # regeneration weaker than the auxiliaries with a pack that cannot give the rest
            # (at SOC_min): the motor brakes fully and feeds them; they get what it gives and
            # what the pack can, no more
            aux_served = min(aux, max(p_avail, 0.0) - (shaft + loss_motor))
            p_bus = shaft + loss_motor + aux_served
        elif (not drive) and torque != 0.0 and (p_bus < -p_chg or p_bus > p_avail):
            # regeneration within the battery's charge power and its window (less of it: the
            # friction brakes take the rest), or, where the motor's losses at low speed would
            # cost more than braking returns, within what the battery can give
            # the share k of the torque whose bus power meets the bound it passed (a convex
            # function of k crosses it once in [0, 1]); none where even the idle motor and the
            # auxiliaries are more than the pack can give
            full = shaft
            over = p_bus < -p_chg                         # too much regeneration
            lo, hi = 0.0, 1.0
            if not over and motor_loss(0.0, aw, p, mspd, mtrq, meff, mgen) * frac + aux \
                    > p_avail:
                hi = 0.0
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                tq = torque * mid
                pb = tq * w_motor * frac + motor_loss(tq, aw, p, mspd, mtrq, meff, mgen) * frac \
                    + aux
                if (pb >= -p_chg) if over else (pb <= p_avail):
                    lo = mid
                else:
                    hi = mid
            torque *= lo
            shaft = torque * w_motor * frac
            loss_motor = motor_loss(torque, aw, p, mspd, mtrq, meff, mgen) * frac \
                if frac > 0.0 else 0.0
            p_bus = shaft + loss_motor + aux
            if window_chg:
                e_refused += (shaft - full) * d
        if p_bus > p_avail * (1.0 + SLACK) + 1e-9:
            # the pack cannot even feed the motor's idle losses and the auxiliaries: it is
            # disconnected; the motor gives no torque (a braking car uses its brakes)
            torque = 0.0
            shaft = 0.0
            loss_motor = 0.0
            aux_served = min(aux, max(p_avail, 0.0))
            p_bus = aux_served
            if which == LIM_NONE:
                which = LIM_BATTERY
        to_motor = p_wheel if drive else shaft / eta
        loss_gear = shaft - to_motor
        friction = to_motor - p_wheel

        p_term = p_bus + served                           # the terminals: drive, aux, HVAC
        current, soc = battery_update(p_term, soc, seg, ocv, r_eff, d, res, cap, inv_cap,
                                      soc_min, soc_max, cs, slope, icept)
        loss_batt = res * current * current
        p_chem = p_term + loss_batt
        if soc_bound and (which == LIM_BATTERY or p_term >= p_soc * (1.0 - 1e-9)):
            depleted = 1.0
        if soc <= soc_lo + 1e-12 and p_term > 0.0:
            depleted = 1.0

        # the forward driver's integrator only runs while the car does what it is asked
        if forward and which == LIM_NONE and not stopped:
            integ += err * d
        short = 0.0
        if which == LIM_BRAKE_TRACTION:
            short = max(f_total - f_des, 0.0)
        elif which != LIM_NONE:
            short = max(f_des - f_total, 0.0)
            p_short = max(f_des * 0.5 * (v + v_des) - p_wheel, 0.0)
            if which == LIM_MOTOR:
                p_short_motor = max(p_short_motor, p_short)
            elif which == LIM_BATTERY:
                p_short_batt = max(p_short_batt, p_short)
        if which != LIM_NONE:
            lim_steps += 1.0
            lim_time += d
            n_motor += 1.0 if which == LIM_MOTOR else 0.0
            n_batt += 1.0 if which == LIM_BATTERY else 0.0
            n_trac += 1.0 if which == LIM_TRACTION else 0.0
            n_brake += 1.0 if which == LIM_BRAKE_TRACTION else 0.0
        f_short_max = max(f_short_max, short)
        if frac < 1.0 and v > 0.0:
            stall_time += d * (1.0 - frac)

        # the step's energies, summed after the loop
        tab[tr.T_WHEEL, j] = p_wheel * d
        tab[tr.T_CHEM, j] = p_chem * d
        tab[tr.T_REGEN, j] = (shaft + loss_motor) * d \
            if shaft < 0.0 and shaft + loss_motor < 0.0 else 0.0
        tab[tr.T_ROLL, j], tab[tr.T_AERO, j] = f_roll * moved, f_aero * moved
        tab[tr.T_GRADE, j], tab[tr.T_INERT, j] = f_grade * moved, f_inertia * moved
        tab[tr.T_GEAR, j], tab[tr.T_MOTOR, j] = loss_gear * d, loss_motor * d
        tab[tr.T_LBATT, j], tab[tr.T_BRAKE, j] = loss_batt * d, friction * d
        tab[tr.T_AUX, j] = aux_served * d
        e_unserved += (aux - aux_served) * d
        if thermal:   # the cabin and the pack over the step, with the heat they were given
            share = served / p_load if p_load > 0.0 else 1.0
            e_hvac += p_hvac * share * d
            e_heater += p_heater * share * d
            e_hvac_unserved += (p_load - served) * d
            t_cab = lumped_step(t_cab, p.ambient_c, q_cab * share + p.cabin_gains_w,
                                p.cabin_conductance_w_per_k, p.cabin_capacity_j_per_k, d)
            if p.battery_thermal_on > 0.0:
                t_bat = lumped_step(t_bat, p.ambient_c, loss_batt + p_heater * share,
                                    p.battery_conductance_w_per_k, p.battery_capacity_j_per_k,
                                    d)

        if keep:
            row = series[j + 1]
            row[0], row[1], row[2] = v1, x + moved, sin_t / cos_t
            row[3], row[4], row[5], row[6] = accel * frac, f_roll, f_grade, f_aero
            row[7], row[8], row[9] = f_inertia, f_total, p_wheel
            row[10], row[11], row[12] = w_motor * RADPS_TO_RPM, torque, t_max
            row[13], row[14], row[15] = shaft, shaft + loss_motor, loss_gear
            row[16], row[17], row[18] = loss_motor, friction, aux_served
            row[19], row[20], row[21] = p_term, loss_batt, p_chem
            row[22], row[23] = current, ocv
            row[24] = p_term / current if current != 0.0 else ocv
            row[25], row[26] = soc, f_des
            row[27] = row[28] = row[29] = row[30] = np.nan   # filled by limit_series()
            row[31], row[32], row[33] = p_avail, p_chg, float(which)
            row[34], row[35], row[36] = frac, 1.0 if which != LIM_NONE else 0.0, short
            share = served / p_load if p_load > 0.0 else 1.0
            row[37], row[38] = p_hvac * share, p_heater * share
            row[39], row[40] = t_cab, t_bat

        x += moved
        v = v1
        speed_out[j + 1] = v
        err_max = max(err_max, abs(target[j + 1] - v))
    (e_pos, e_neg, e_net, e_bat, e_regen, e_roll, e_aero, e_grade, e_inert, l_gear, l_motor,
     l_batt, l_brake, e_aux) = tr.table_sums(tab)          # the steps' energies
    e_regen = 0.0 - e_regen                                  # (+0.0 for none)
    e_grid = (e_bat if e_bat > 0.0 else 0.0) / p.charger_efficiency
    out = (x, e_pos, e_neg, e_bat, e_grid, e_regen, e_net, e_roll, e_aero, e_grade, e_inert,
           l_gear, l_motor, l_batt, l_brake, e_aux, soc, depleted, lim_steps, lim_time,
           f_short_max, max(p_short_motor, p_short_batt), p_short_motor, p_short_batt,
           stall_time, n_motor, n_batt, n_trac, n_brake, e_refused, e_unserved, err_max,
           e_hvac, e_heater, e_hvac_unserved, t_cab, t_bat)
    for i in range(N_SUMMARY):
        summary[i] = out[i]


@njit(cache=True, error_model="numpy")
def run_one(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, forward, kp,
            ki, summary, speed_out, series, keep):
    """:func:`run` of row 0 of *params* (an array of records passes faster than one record);
    with no series kept, as a group of one (:func:`run_alone`: the same numbers)."""
    if keep:
        run(dt, target, route, params[0], mspd[0], mtrq[0], meff[0], mgen[0], osoc[0], ov[0],
            dsoc, dv, forward, kp, ki, summary, speed_out, series, keep)
    else:
        run_alone(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv,
                   forward, kp, ki, summary, speed_out, keep)


@njit(cache=True, error_model="numpy")
def run_alone(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, forward,
               kp, ki, summary, speed_out, keep):
    """Row 0 of *params* driven as a group of one, no series kept (:func:`run_group`: its steps
    on the trace in the lockstep's first lane), into views of the 1-d *summary* and *speed_out*."""
    run_group(dt, target, route, params, 0, keep, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv,
              forward, kp, ki, summary.reshape((1, summary.size)),  # own = False: row 0 anyway
              speed_out.reshape((1, speed_out.size)), keep)


@njit(cache=True, error_model="numpy")
def run_one_forward(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen, osoc,
                    ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, out):
    """The forward driver's :func:`run` of the vehicle of row 0 of *params* (no series), its
    J2951 metrics, tolerance check and time missed [s] (as :func:`run_many_forward`), all in
    one array *out*: the summary (N_SUMMARY), J2951_SIZE, TOLERANCE_SIZE, then the time."""
    p = params[0]
    keep = dt.size < 0                  # False and True as run-time values (see many_flags)
    a, b = N_SUMMARY, N_SUMMARY + N_J2951
    speed = np.empty(target.size)
    run_alone(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, not keep,
               kp, ki, out[:a], speed, keep)
    f0, f1, f2 = road_load_coefficients(p)
    j2951_into(out[a:b], terms, time_s, target, speed, f0, f1, f2, p.mass_kg)
    tolerance_into(out[b:b + N_TOLERANCE], band, time_s, target, speed, max_excursion_s)
    out[b + N_TOLERANCE] = time_lag(time_s, target, distance_m, out[0])


@njit(cache=True, error_model="numpy")
def run_group(dt, target, route, params, i0, own, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv,
              forward, kp, ki, summaries, speed, keep):
    """:func:`run` for vehicles i0, i0 + 1, ... (one row of *speed* each: the achieved speeds):
    their steps on the trace side by side (:mod:`~tractive.engine.kernels.group`), then each
    alone with :func:`drive` from the step where it left them; the numbers of :func:`run`."""
    g = speed.shape[0]
    tab = np.empty((g, tr.N_TRACE, dt.size))
    ocv = np.empty((g, 4, max(osoc.shape[1], dsoc.size)))
    const, state = np.empty((g, gr.N_CONST)), np.empty((g, gr.N_STATE))
    gr.group_start(dt, target, route, params, i0, own, mspd, mtrq, meff, mgen, osoc, ov, dsoc,
                   dv, keep, tab, ocv, const, state)
    gr.lockstep(dt, target, tab, ocv, const, state, speed)
    for q in range(g):
        i, t, s = i0 + q, (i0 + q) * own, state[q]
        nc = int(const[q, gr.C_NC])
        drive(dt, target, route, params[i], mspd[t], mtrq[t], meff[t], mgen[t], ocv[q, 0, :nc],
              ocv[q, 1, :nc - 1], ocv[q, 2, :nc - 1], ocv[q, 3, :nc], forward, kp, ki,
              summaries[i], speed[q], np.empty((0, N_SERIES)), keep, tab[q], s[gr.S_TABLE] > 0.0,
              int(s[gr.S_START]), s[gr.S_SOC], int(s[gr.S_SEG]), s[gr.S_X], 0.0,
              s[gr.S_DEPLETED])


@njit(cache=True, parallel=True, error_model="numpy")
def run_many(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, forward,
             kp, ki, summaries):
    """Drive k vehicles through the cycle in parallel, in groups of GROUP (:func:`run_group`);
    one summary row each (no series)."""
    n, k = dt.size + 1, params.shape[0]
    own, keep = many_flags(mspd, summaries)
    for b in prange((k + GROUP - 1) // GROUP):
        speed = np.empty((min(GROUP, k - b * GROUP), n))
        run_group(dt, target, route, params, b * GROUP, own, mspd, mtrq, meff, mgen, osoc, ov,
                  dsoc, dv, forward, kp, ki, summaries, speed, keep)


@njit(cache=True, parallel=True, error_model="numpy")
def run_many_forward(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen,
                     osoc, ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, summaries,
                     quality, tolerance, lag):
    """Drive k vehicles through the cycle with the forward driver, in parallel (in groups, as
    :func:`run_many`): the engine's summary, the J2951 metrics
    (:func:`tractive.engine.kernels.j2951.j2951_into`), the tolerance check
    (:func:`tractive.engine.kernels.tolerance.tolerance_into`) and the time missed, one row
    each."""
    n, k = dt.size + 1, params.shape[0]
    own, keep = many_flags(mspd, summaries)
    forward = not keep                  # True, as a run-time value (see many_flags)
    for b in prange((k + GROUP - 1) // GROUP):
        speed = np.empty((min(GROUP, k - b * GROUP), n))
        run_group(dt, target, route, params, b * GROUP, own, mspd, mtrq, meff, mgen, osoc, ov,
                  dsoc, dv, forward, kp, ki, summaries, speed, keep)
        for q in range(speed.shape[0]):
            i = b * GROUP + q
            p = params[i]
            f0, f1, f2 = road_load_coefficients(p)
            j2951_into(quality[i], terms, time_s, target, speed[q], f0, f1, f2, p.mass_kg)
            tolerance_into(tolerance[i], band, time_s, target, speed[q], max_excursion_s)
            lag[i] = time_lag(time_s, target, distance_m, summaries[i, 0])


J2951_SIZE = N_J2951
TOLERANCE_SIZE = N_TOLERANCE
