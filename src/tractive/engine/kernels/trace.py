r"""The steps on the trace, before the loop (numba): the SOC-independent half of every step the
car makes where it follows the cycle, as a table the loop takes its steps from.

On a level route a step from the cycle's speed v_j to its next speed v_j+1 is the same step
wherever the car is along the road and whatever its SOC: its forces, its motor torque, speed,
envelope and loss, its tyres' bounds, its gear and brake powers and its bus power
P_bus = T·ω + P_loss + P_aux are functions of (v_j, v_j+1, Δt) and the vehicle only. They are
computed here for every step, in one pass over the cycle with no quantity carried from one step
to the next, by the very expressions of the loop's step (:func:`tractive.engine.kernels.loop.drive`,
whose docstring gives the equations), so that a step taken from the table is the loop's step bit
for bit. The loop takes a step from the table when the car is on the trace (its speed is the
cycle's and its driver demands the cycle's next speed), the row says that no SOC-independent limit
binds (motor envelope, the tyres driving and braking), and the battery's bounds of the moment
hold for the row's bus power (P_bus ≤ P_avail driving; −P_charge ≤ P_bus ≤ P_avail regenerating;
not beyond P_avail at all); otherwise it makes the whole step. The table's rows are
(:data:`TRACE_ROWS`).

For the loss model (no efficiency map) the pass is straight-line code over values: the
vehicle's fields as a tuple (:data:`Fields`), every branch one the compiler turns into a
selection, so that it runs four steps at a time in SIMD lanes (AVX2) — each lane the same
IEEE operations as the scalar code, so the same numbers bit for bit.
"""

from __future__ import annotations

from collections import namedtuple

from numba import njit

from .step import SLACK, driven_load, envelope, model_loss, motor_loss, regen_fade, resistance

#: The table's rows, one column per step. Written before the loop for a step on the trace:
#: what the battery must allow for the step to be taken from the table (−1 it may not be: a
#: SOC-independent limit binds; 0 nothing but P_bus ≤ P_avail·(1 + slack) + 1 nW; 1 driving:
#: P_bus ≤ P_avail; 2 regenerating: −P_charge ≤ P_bus ≤ P_avail), the bus power [W], the
#: distance moved [m], and the step's energies [J]: wheel (P_wheel·Δt), rolling, aerodynamic,
#: grade and inertia (F·Δx), gear, motor and friction-brake losses, the regeneration
#: (P_shaft + P_loss)·Δt where it recovers energy (else 0). The loop writes the energies of the
#: steps it makes itself over them, and those of the battery (chemical, its loss, the
#: auxiliaries served) for every step; the summary's sums are taken over the rows after the
#: loop (:func:`tractive.engine.kernels.loop.drive`, with :func:`table_sums`).
TRACE_ROWS = ("battery_class", "bus_w", "moved_m", "wheel_j", "rolling_j", "aero_j",
              "grade_j", "inertia_j", "gear_j", "motor_j", "brake_j", "regen_j", "chemical_j",
              "battery_loss_j", "aux_j")
N_TRACE = len(TRACE_ROWS)
T_CLASS, T_BUS, T_MOVED, T_WHEEL, T_ROLL, T_AERO, T_GRADE, T_INERT = range(8)
T_GEAR, T_MOTOR, T_BRAKE, T_REGEN, T_CHEM, T_LBATT, T_AUX = range(8, 15)


#: The vehicle's fields the step on the trace reads, as values (a tuple the compiler keeps in
#: registers: the record's fields would be read from memory at every step, the table's stores
#: possibly overwriting them for all it knows)
_FIELDS = ("wind_speed_mps", "has_road_load", "road_load_a_n", "road_load_b_n_per_mps",
           "road_load_c_n_per_mps2", "rolling_force_n", "aero_n_per_mps2", "mass_kg",
           "gravity_mps2", "max_speed_radps", "peak_torque_nm", "peak_power_w",
           "driven_static_fraction", "transfer_sign", "cg_height_over_wheelbase",
           "fade_full_speed_mps", "fade_zero_speed_mps", "loss_kc", "loss_ki", "loss_kw",
           "loss_c0", "equivalent_mass_kg", "friction_coefficient", "driven_rotating_mass_kg",
           "regen_share", "rotating_mass_kg", "gear_efficiency", "aux_power_w")
Fields = namedtuple("Fields", _FIELDS)


# no reference counting (_nrt=False, as the loop): it allocates nothing
@njit(cache=True, error_model="numpy", _nrt=False)
def trace_table(dt, target, p, mspd, mtrq, meff, mgen, tab):
    """Fill *tab* (:data:`N_TRACE` × m) with the steps on the trace of a level route."""
    # the vehicle's constants once (the stores to the table may alias the record, for all the
    # compiler knows: it would read and divide them again at every step)
    gear_over_r = p.gear_ratio / p.wheel_radius_m
    k_drive = p.wheel_radius_m / (p.gear_ratio * p.gear_efficiency)
    k_regen = p.wheel_radius_m * p.gear_efficiency / p.gear_ratio
    if p.has_map > 0.0:
        for j in range(dt.size):
            trace_step(j, dt, target, p, mspd, mtrq, meff, mgen, tab, gear_over_r, k_drive,
                       k_regen, True)
    else:   # the loss model: no branch left that the compiler cannot turn into a selection
        q = Fields(p.wind_speed_mps, p.has_road_load, p.road_load_a_n, p.road_load_b_n_per_mps,
                   p.road_load_c_n_per_mps2, p.rolling_force_n, p.aero_n_per_mps2, p.mass_kg,
                   p.gravity_mps2, p.max_speed_radps, p.peak_torque_nm, p.peak_power_w,
                   p.driven_static_fraction, p.transfer_sign, p.cg_height_over_wheelbase,
                   p.fade_full_speed_mps, p.fade_zero_speed_mps, p.loss_kc, p.loss_ki,
                   p.loss_kw, p.loss_c0, p.equivalent_mass_kg, p.friction_coefficient,
                   p.driven_rotating_mass_kg, p.regen_share, p.rotating_mass_kg,
                   p.gear_efficiency, p.aux_power_w)
        for j in range(dt.size):
            trace_step(j, dt, target, q, mspd, mtrq, meff, mgen, tab, gear_over_r, k_drive,
                       k_regen, False)


@njit(cache=True, inline="always", error_model="numpy")
def trace_step(j, dt, target, p, mspd, mtrq, meff, mgen, tab, gear_over_r, k_drive, k_regen,
               use_map):
    """Fill column j of *tab* with step j on the trace of a level route.

    Straight-line code, each helper evaluated once: on the trace the demanded step and the
    step as driven are the same step (v_j+1 = v_des, the same mean speed, acceleration and
    forces), so the loop's envelope, motor loss and driven-axle load of the demand are those of
    the step as driven; a standing step (v_j = v_j+1 = 0, moving fraction 0) has the same mean
    speed and acceleration (0) too."""
    meq, mu, m_drv = p.equivalent_mass_kg, p.friction_coefficient, p.driven_rotating_mass_kg
    sin_t, cos_t = 0.0, 1.0
    d = dt[j]
    v, v_des = target[j], target[j + 1]
    vbar = 0.5 * (v + v_des)
    accel = (v_des - v) * (1.0 / d)
    standing = (v == 0.0) & (v_des == 0.0)
    frac = 0.0 if standing else 1.0
    f_roll, f_grade, f_aero = resistance(vbar, sin_t, cos_t, p)
    f_inertia = meq * accel
    f_total = f_roll + f_grade + f_aero + f_inertia       # the demand's force, F_des
    moved = vbar * d * frac
    p_wheel = f_total * vbar * frac
    w_motor = gear_over_r * vbar
    aw = abs(w_motor)
    t_max = envelope(aw, p)
    load = driven_load(accel, sin_t, cos_t, f_aero, p)
    drive = p_wheel > 0.0
    t_regen = max(f_total * p.regen_share * regen_fade(vbar, p) * k_regen, -t_max,
                  -max(mu * load - m_drv * accel, 0.0) * k_regen)
    torque = f_total * k_drive if drive else (t_regen if p_wheel < 0.0 else 0.0)
    # within the SOC-independent limits: the motor's envelope and the driven tyres driving,
    # the four tyres braking (the loop's demand checks)
    ok_drive = ((f_total * k_drive <= t_max * (1.0 + SLACK))
                & (f_total <= (mu * load + m_drv * accel) * (1.0 + SLACK)) & drive)
    lim = mu * p.mass_kg * p.gravity_mps2 * cos_t - p.rotating_mass_kg * accel
    ok_brake = not -f_total > lim * (1.0 + SLACK)
    ok = standing | (ok_drive if f_total > 0.0 else (ok_brake if f_total < 0.0 else True))
    ok = ok & (gear_over_r * v_des <= p.max_speed_radps * (1.0 + SLACK))   # (the loop's cap)
    if standing:
        loss_motor = 0.0
    elif use_map:
        loss_motor = motor_loss(torque, aw, p, mspd, mtrq, meff, mgen)
    else:
        loss_motor = model_loss(torque, aw, p)
    shaft = torque * w_motor * frac
    to_motor = p_wheel if drive else shaft / p.gear_efficiency
    if (not drive) & (torque != 0.0):
        cls = 2.0
    elif (f_total > 0.0) & (not standing):
        cls = 1.0
    else:
        cls = 0.0
    tab[T_CLASS, j] = cls if ok else -1.0
    tab[T_BUS, j] = shaft + loss_motor + p.aux_power_w
    tab[T_MOVED, j] = moved
    tab[T_WHEEL, j] = p_wheel * d
    tab[T_ROLL, j], tab[T_AERO, j] = f_roll * moved, f_aero * moved
    tab[T_GRADE, j], tab[T_INERT, j] = f_grade * moved, f_inertia * moved
    tab[T_GEAR, j] = (shaft - to_motor) * d
    tab[T_MOTOR, j] = loss_motor * d
    tab[T_BRAKE, j] = (to_motor - p_wheel) * d
    tab[T_REGEN, j] = (shaft + loss_motor) * d if (shaft < 0.0) & (shaft + loss_motor < 0.0) \
        else 0.0


# reassociated sums (fastmath "reassoc": partial sums in SIMD lanes; HWFET's rows in 0.9 µs
# against 2.1 µs as running sums; the same numbers to a few ulps, and no less accurate)
@njit(cache=True, error_model="numpy", fastmath={"reassoc"})
def table_sums(tab):
    """The sums over the steps of the table's energy rows [J]: (the wheel's positive, negative
    and net work, then rows T_CHEM, T_REGEN, T_ROLL, T_AERO, T_GRADE, T_INERT, T_GEAR, T_MOTOR,
    T_LBATT, T_BRAKE, T_AUX), each row's sum as partial sums added together."""
    pos = neg = net = 0.0
    for j in range(tab.shape[1]):
        w = tab[T_WHEEL, j]
        pos += w if w > 0.0 else 0.0
        neg += 0.0 if w > 0.0 else w
        net += w
    return (pos, neg, net, _row_sum(tab, T_CHEM), _row_sum(tab, T_REGEN),
            _row_sum(tab, T_ROLL), _row_sum(tab, T_AERO), _row_sum(tab, T_GRADE),
            _row_sum(tab, T_INERT), _row_sum(tab, T_GEAR), _row_sum(tab, T_MOTOR),
            _row_sum(tab, T_LBATT), _row_sum(tab, T_BRAKE), _row_sum(tab, T_AUX))


@njit(cache=True, inline="always", error_model="numpy", fastmath={"reassoc"})
def _row_sum(tab, row):
    total = 0.0
    for j in range(tab.shape[1]):
        total += tab[row, j]
    return total
