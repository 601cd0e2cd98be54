r"""The one time step, within every limit (numba): the motor's envelope and loss, the regeneration
fade, the grade by position, the resistances, the most drive and brake force of a step, and the
step itself — the demanded end speed when it is within every limit, else the end speed where the
tightest limit binds (bisection). The equations are in :mod:`tractive.engine.kernels.loop`.
"""

from __future__ import annotations

import math

from numba import njit

from .records import LIM_BATTERY, LIM_BRAKE_TRACTION, LIM_MOTOR, LIM_TRACTION, SERIES_INDEX

#: Relative slack within which a demand counts as within a limit (rounding, not physics).
SLACK = 1e-12
#: A drive force that exceeds the resistance of a car standing or stopping by less than this
#: share of its weight does not keep it moving (it is within the rounding of the forces).
CREEP = 1e-12


# --- tables ---------------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def _bilinear(x, y, xs, ys, z, nx, ny):
    """Bilinear interpolation on the first nx × ny points of a grid, clamped at the edges."""
    xc = min(max(x, xs[0]), xs[nx - 1])
    yc = min(max(y, ys[0]), ys[ny - 1])
    i = 0
    while i < nx - 2 and xs[i + 1] <= xc:
        i += 1
    j = 0
    while j < ny - 2 and ys[j + 1] <= yc:
        j += 1
    fx = (xc - xs[i]) / (xs[i + 1] - xs[i])
    fy = (yc - ys[j]) / (ys[j + 1] - ys[j])
    return (z[i, j] * (1 - fx) * (1 - fy) + z[i + 1, j] * fx * (1 - fy)
            + z[i, j + 1] * (1 - fx) * fy + z[i + 1, j + 1] * fx * fy)


@njit(cache=True, inline="always", error_model="numpy")
def motor_loss(torque, aw, p, mspd, mtrq, meff, mgen):
    r"""Motor and inverter loss [W] at shaft torque *torque* [N·m] and speed *aw* ≥ 0 [rad/s].

    .. math:: P_{loss} = k_c T^2 + k_i\omega + k_w\omega^3 + C

    (:func:`tractive.physics.powertrain.motor_loss`), or from the efficiency map,
    P_mech(1/η − 1) motoring and |P_mech|(1 − η) generating
    (:func:`tractive.physics.powertrain.map_motor_loss`); zero when the motor neither turns nor
    pulls.
    """
    if torque == 0.0 and aw == 0.0:
        return 0.0
    if p.has_map > 0.0:
        mech = abs(torque) * aw
        ns, nt = p.map_speeds, p.map_torques
        if torque >= 0.0 or p.has_generating_map <= 0.0:
            eta = _bilinear(aw, abs(torque), mspd, mtrq, meff, ns, nt)
        else:
            eta = _bilinear(aw, abs(torque), mspd, mtrq, mgen, ns, nt)
        if torque >= 0.0:
            return mech * (1.0 / eta - 1.0)
        return mech * (1.0 - eta)
    return model_loss(torque, aw, p)


@njit(cache=True, inline="always", error_model="numpy")
def model_loss(torque, aw, p):
    r"""The loss model's motor and inverter loss [W] (:func:`motor_loss` without a map):
    k_c T² + k_i ω + k_w ω³ + C, zero when the motor neither turns nor pulls."""
    if torque == 0.0 and aw == 0.0:
        return 0.0
    return p.loss_kc * torque * torque + p.loss_ki * aw + p.loss_kw * aw * aw * aw + p.loss_c0


@njit(cache=True, inline="always", error_model="numpy")
def envelope(aw, p):
    """T_max(ω) [N·m] (:func:`tractive.physics.drivetrain.max_motor_torque`): up to ω_max
    within the rounding of v·G/r (SLACK), so that a car held at its top speed has its torque."""
    if aw > p.max_speed_radps * (1.0 + SLACK):   # (ω_max itself, to rounding)
        return 0.0
    if aw * p.peak_torque_nm > p.peak_power_w:
        return p.peak_power_w / aw
    return p.peak_torque_nm


@njit(cache=True, inline="always", error_model="numpy")
def regen_fade(vbar, p):
    """Share of the braking the motor may take at a mean speed [-]
    (:func:`tractive.physics.powertrain.regen_fade`)."""
    span = p.fade_full_speed_mps - p.fade_zero_speed_mps
    if span > 0.0:
        return min(max((vbar - p.fade_zero_speed_mps) / span, 0.0), 1.0)
    return 1.0 if vbar >= p.fade_full_speed_mps else 0.0



# --- the driver -----------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def driver_demand(forward, target, j, v, d, kp, ki, integ):
    r"""The driver's demand for step j: (speed error e [m/s], whether the cycle stands still,
    the demanded end speed v_des [m/s], the integrator ∫e dt [m], reset while it stands still).

    The backward driver demands the cycle's next speed; the forward one is a PI controller on
    e = v_cycle(t_j) − v with gains K_p [1/s] and K_i [1/s²] (the caller adds e·Δt to the
    integrator after a step the cycle does not stand still in):

    .. math::

        v_{des} = \max\bigl(0,\ v_{cycle}(t_{j+1}) - (1 - \min(K_p\Delta t, 1))\,e
                  + K_i\,\Delta t\,{\textstyle\int} e\,dt\bigr)
    """
    if not forward:
        return 0.0, False, target[j + 1], integ
    err = target[j] - v
    kp_dt = min(kp * d, 1.0)
    stopped = target[j] == 0.0 and target[j + 1] == 0.0
    if stopped:
        integ = 0.0
    v_des = target[j + 1] - (1.0 - kp_dt) * err + ki * d * integ
    if v_des < 0.0:
        v_des = 0.0
    return err, stopped, v_des, integ


# --- the route ------------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def seek(x, k, pos, nseg):
    """The route segment that holds position x, searching forward from segment k (the segment
    k with pos[k] ≤ x < pos[k+1]; zero-length segments are passed: standing, the one ahead)."""
    while k < nseg - 1 and x >= pos[k + 1]:
        k += 1
    return k


@njit(cache=True, inline="always", error_model="numpy")
def mean_grade(x0, x1, k0, pos, sn, cs, nseg):
    """(mean sin θ, mean cos θ) of the route over [x0, x1]; the grade at x0 when x1 ≤ x0.

    k0 is the segment of x0 (:func:`seek`). The mean is by length, so F_G·(x1 − x0) is
    m·g·(h(x1) − h(x0)) exactly."""
    if nseg == 0:
        return 0.0, 1.0
    k = k0
    if x1 <= x0 or k == nseg - 1 or x1 <= pos[k + 1]:
        return sn[k], cs[k]
    length = pos[k + 1] - x0
    acc_s = sn[k] * length
    acc_c = cs[k] * length
    k += 1
    while k < nseg - 1 and x1 > pos[k + 1]:
        length = pos[k + 1] - pos[k]
        acc_s += sn[k] * length
        acc_c += cs[k] * length
        k += 1
    length = x1 - pos[k]
    acc_s += sn[k] * length
    acc_c += cs[k] * length
    span = x1 - x0
    return acc_s / span, acc_c / span


# --- forces and limits of a step ------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def resistance(vbar, sin_t, cos_t, p):
    """(F_RR, F_G, F_AD) at a mean speed ≥ 0 [N] (:mod:`tractive.physics.forces`; the road-load
    coefficients a + b·v̄ + c·v_air|v_air| replace F_RR and F_AD when given)."""
    air = vbar + p.wind_speed_mps
    if p.has_road_load > 0.0:
        f_roll = p.road_load_a_n * cos_t + p.road_load_b_n_per_mps * vbar
        f_aero = p.road_load_c_n_per_mps2 * air * abs(air)
    else:
        f_roll = p.rolling_force_n * cos_t
        f_aero = p.aero_n_per_mps2 * air * abs(air)
    return f_roll, p.mass_kg * p.gravity_mps2 * sin_t, f_aero


@njit(cache=True, inline="always", error_model="numpy")
def driven_load(accel, sin_t, cos_t, f_aero, p):
    """N_d [N], clipped to [0, m g cos θ] (:func:`tractive.physics.traction.driven_axle_load`)."""
    weight = p.mass_kg * p.gravity_mps2 * cos_t
    load = weight * p.driven_static_fraction + p.transfer_sign * p.cg_height_over_wheelbase * (
        p.mass_kg * accel + p.mass_kg * p.gravity_mps2 * sin_t + f_aero)
    return min(max(load, 0.0), weight)


@njit(cache=True, error_model="numpy")
def battery_torque(aw, t_env, p_avail, p, mspd, mtrq, meff, mgen):
    """The most motoring torque in [0, t_env] whose bus power T·ω + loss + aux ≤ p_avail."""
    aux = p.aux_power_w
    if t_env * aw + motor_loss(t_env, aw, p, mspd, mtrq, meff, mgen) + aux <= p_avail:
        return t_env
    if motor_loss(0.0, aw, p, mspd, mtrq, meff, mgen) + aux >= p_avail:
        return 0.0
    if p.has_map <= 0.0:  # k_c T² + ω T + (idle + aux − P) = 0: the positive root
        kc = p.loss_kc
        rest = p.loss_ki * aw + p.loss_kw * aw * aw * aw + p.loss_c0 + aux - p_avail
        if rest >= 0.0:
            return 0.0
        if kc > 0.0:
            root = 2.0 * (-rest) / (aw + math.sqrt(aw * aw - 4.0 * kc * rest))
        else:
            root = -rest / aw
        root = min(max(root, 0.0), t_env)
        for _ in range(60):  # step down to the float that keeps the bound (rounding)
            if root * aw + motor_loss(root, aw, p, mspd, mtrq, meff, mgen) + aux <= p_avail:
                return root
            root = root * (1.0 - 2.3e-16) - 5e-324
            if root <= 0.0:
                return 0.0
        return 0.0
    lo, hi = 0.0, t_env
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid * aw + motor_loss(mid, aw, p, mspd, mtrq, meff, mgen) + aux <= p_avail:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy")
def need(v0, v1, d, x0, k0, route, p):
    """Force at the wheels for the step v0 → v1 from x0: m_eq·a + F_res(v̄, grade) [N]."""
    pos, sn, cs, nseg = route
    vbar = 0.5 * (v0 + v1)
    sin_t, cos_t = mean_grade(x0, x0 + vbar * d, k0, pos, sn, cs, nseg)
    f_roll, f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
    return p.equivalent_mass_kg * (v1 - v0) / d + f_roll + f_grade + f_aero


@njit(cache=True, error_model="numpy")
def drive_limit(v0, v1, d, x0, k0, route, p_avail, p, mspd, mtrq, meff, mgen):
    """(most force at the wheels, which bound, traction bound, N_d) for the step v0 → v1."""
    pos, sn, cs, nseg = route
    vbar = 0.5 * (v0 + v1)
    accel = (v1 - v0) / d
    sin_t, cos_t = mean_grade(x0, x0 + vbar * d, k0, pos, sn, cs, nseg)
    aw = p.gear_ratio / p.wheel_radius_m * vbar
    k_drive = p.wheel_radius_m / (p.gear_ratio * p.gear_efficiency)
    t_env = envelope(aw, p)
    t_bat = battery_torque(aw, t_env, p_avail, p, mspd, mtrq, meff, mgen)
    _f_roll, _f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
    load = driven_load(accel, sin_t, cos_t, f_aero, p)
    f_trac = p.friction_coefficient * load + p.driven_rotating_mass_kg * accel
    f_max, which = t_env / k_drive, LIM_MOTOR
    if t_bat / k_drive < f_max:
        f_max, which = t_bat / k_drive, LIM_BATTERY
    if f_trac < f_max:
        f_max, which = f_trac, LIM_TRACTION
    return f_max, which, f_trac, load


@njit(cache=True, error_model="numpy")
def stall_limit(v0, tau, x0, k0, route, p_avail, p, mspd, mtrq, meff, mgen):
    """The most drive force while stopping from v0 within tau (mean speed v0/2) [N]."""
    pos, sn, cs, nseg = route
    vbar = 0.5 * v0
    accel = -v0 / tau
    sin_t, cos_t = mean_grade(x0, x0 + vbar * tau, k0, pos, sn, cs, nseg)
    aw = p.gear_ratio / p.wheel_radius_m * vbar
    k_drive = p.wheel_radius_m / (p.gear_ratio * p.gear_efficiency)
    t_env = envelope(aw, p)
    t_bat = battery_torque(aw, t_env, p_avail, p, mspd, mtrq, meff, mgen)
    _f_roll, _f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
    f_trac = (p.friction_coefficient * driven_load(accel, sin_t, cos_t, f_aero, p)
              + p.driven_rotating_mass_kg * accel)
    return max(min(t_env / k_drive, t_bat / k_drive, f_trac), 0.0)


@njit(cache=True, error_model="numpy")
def brake_limit(v0, v1, d, x0, k0, route, p):
    """The most braking force the four tyres allow for the step v0 → v1, as a magnitude [N]:
    μ·m·g·cos θ − (m_eq − m)·a (the brakes slow the rotating parts directly), and 0 where
    spinning the wheels up takes more than the grip (no tyre slip: the car coasts)."""
    pos, sn, cs, nseg = route
    vbar = 0.5 * (v0 + v1)
    _sin_t, cos_t = mean_grade(x0, x0 + vbar * d, k0, pos, sn, cs, nseg)
    accel = (v1 - v0) / d
    return max(p.friction_coefficient * p.mass_kg * p.gravity_mps2 * cos_t
               - p.rotating_mass_kg * accel, 0.0)


@njit(cache=True, error_model="numpy")
def bounded_step(v, v_des, f_des, d, x, k, route, p_avail, p, mspd, mtrq, meff, mgen):
    """The step the car can make when the demand v → v_des is beyond a limit.

    Returns (v1, frac, which): the end speed, the moving fraction of the step (< 1 when the car
    stops within it) and the bound that bound."""
    if f_des > 0.0:
        f0, w0, _t0, _l0 = drive_limit(v, 0.0, d, x, k, route, p_avail, p, mspd, mtrq, meff,
                                       mgen)
        if need(v, 0.0, d, x, k, route, p) >= f0 - CREEP * p.mass_kg * p.gravity_mps2:
            # it cannot keep moving (a margin below 1e-12 of its weight moves nothing: within
            # the rounding of the forces): it stops after tau, then the brakes hold it
            if v <= 0.0:
                return 0.0, 0.0, w0
            pos, sn, cs, nseg = route
            # the stopping time: tau*(F_res(tau) - F_lim(tau)) = m_eq*v, bracketed in (0, d]
            lo_t, hi_t = 0.0, d
            for _ in range(2000):
                mid = 0.5 * (lo_t + hi_t)
                if mid <= lo_t or mid >= hi_t:
                    break
                sin_t, cos_t = mean_grade(x, x + 0.5 * v * mid, k, pos, sn, cs, nseg)
                fr, fg, fa = resistance(0.5 * v, sin_t, cos_t, p)
                f_lim = stall_limit(v, mid, x, k, route, p_avail, p, mspd, mtrq, meff, mgen)
                if mid * (fr + fg + fa - f_lim) < p.equivalent_mass_kg * v:
                    lo_t = mid
                else:
                    hi_t = mid
            tau = hi_t
            return 0.0, tau / d, w0
        lo, hi = 0.0, v_des
        for _ in range(2000):
            mid = 0.5 * (lo + hi)
            if mid <= lo or mid >= hi:
                break
            fm, _w, _t, _l = drive_limit(v, mid, d, x, k, route, p_avail, p, mspd, mtrq, meff,
                                         mgen)
            if need(v, mid, d, x, k, route, p) < fm:
                lo = mid
            else:
                hi = mid
        _f, which, _t, _l = drive_limit(v, hi, d, x, k, route, p_avail, p, mspd, mtrq, meff,
                                        mgen)
        return lo, 1.0, which
    # braking beyond the tyres: the step's end speed where the demand meets the grip
    lo, hi = v_des, v
    grow = 1.0
    for _ in range(200):
        if need(v, hi, d, x, k, route, p) >= -brake_limit(v, hi, d, x, k, route, p):
            break
        hi = v + grow  # a steep descent: it speeds up even with the brakes on
        grow *= 2.0
    for _ in range(2000):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if need(v, mid, d, x, k, route, p) < -brake_limit(v, mid, d, x, k, route, p):
            lo = mid
        else:
            hi = mid
    # (where the grip is 0 the step coasts: need ≈ 0 to the bisection's last digit; the side
    # with need ≤ 0 keeps it a braking step, no drive torque from the motor)
    return (lo if need(v, hi, d, x, k, route, p) > 0.0 else hi), 1.0, LIM_BRAKE_TRACTION


# columns the limit pass reads and writes (integers: numba freezes them)
_I_SPEED, _I_DISTANCE = SERIES_INDEX["speed_mps"], SERIES_INDEX["distance_m"]
_I_POWER_LIMIT, _I_FRACTION = SERIES_INDEX["battery_power_limit_w"], SERIES_INDEX["moving_fraction"]
_I_ACCEL, _I_GRADE, _I_AERO = (SERIES_INDEX["acceleration_mps2"], SERIES_INDEX["grade"],
                               SERIES_INDEX["force_aero_n"])
_I_DRIVE, _I_BRAKE = SERIES_INDEX["force_drive_limit_n"], SERIES_INDEX["force_brake_limit_n"]
_I_TRACTION, _I_LOAD = SERIES_INDEX["force_traction_limit_n"], SERIES_INDEX["normal_load_driven_n"]


@njit(cache=True, error_model="numpy")
def limit_series(dt, route, params, mspd, mtrq, meff, mgen, series):
    """Fill the limit columns of a kept series (the most drive force, the tyres' bound, the
    driven axle's load, the braking bound at each step) from the states it holds; the loop
    leaves them for this pass so that a simulation whose limits nobody plots does not pay for
    them. The vehicle is row 0 of *params* and of its tables."""
    p = params[0]
    mspd, mtrq, meff, mgen = mspd[0], mtrq[0], meff[0], mgen[0]
    pos, sn, cs, nseg = route
    i_v, i_x, i_pa, i_fr = _I_SPEED, _I_DISTANCE, _I_POWER_LIMIT, _I_FRACTION
    i_acc, i_aero = _I_ACCEL, _I_AERO
    i_drive, i_brake, i_trac, i_load = _I_DRIVE, _I_BRAKE, _I_TRACTION, _I_LOAD
    k = 0
    for j in range(dt.size):
        d = dt[j]
        v, v1 = series[j, i_v], series[j + 1, i_v]
        x = series[j, i_x]
        p_avail, frac = series[j + 1, i_pa], series[j + 1, i_fr]
        if nseg > 0:
            k = seek(x, k, pos, nseg)
        row = series[j + 1]
        if frac < 1.0 and v > 0.0:
            lim = stall_limit(v, max(frac * d, 1e-300), x, k, route, p_avail, p, mspd, mtrq,
                              meff, mgen)
            sin_t, cos_t = mean_grade(x, x + 0.5 * v * frac * d, k, pos, sn, cs, nseg)
            row[i_drive] = row[i_trac] = lim
            row[i_load] = driven_load(row[i_acc], sin_t, cos_t, row[i_aero], p)
        else:
            lim_f, _w, f_trac, load = drive_limit(v, v1, d, x, k, route, p_avail, p, mspd,
                                                  mtrq, meff, mgen)
            row[i_drive], row[i_trac], row[i_load] = lim_f, f_trac, load
        row[i_brake] = brake_limit(v, v1, d, x, k, route, p)
