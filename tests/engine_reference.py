r"""An independent, slow, plain-Python implementation of both simulation models, for tests.

It re-implements the time step specified in the docstring of :mod:`tractive.engine.kernels.loop` — the one
step both models share — and both of its drivers (backward: the cycle's next speed; forward: the
PI driver of :class:`tractive.engine.forward.DriverModel`), one step at a time in plain Python. Every
physical quantity comes from the package's pure functions (:mod:`tractive.physics.forces`,
:mod:`tractive.physics.drivetrain`, :mod:`tractive.physics.powertrain`, :mod:`tractive.physics.traction`) and from the
:class:`~tractive.vehicle.Vehicle`'s own attributes; nothing is taken from the engine's parameter
records, its route tables or its compiled helpers. The implicit equations of a bounded step are
solved here by other means than in the engine:

- the end speed of a step at a limit: bisection to the last float;
- the most torque the battery can feed: :func:`scipy.optimize.brentq` (the engine: the root of
  the loss model's quadratic, or bisection on an efficiency map);
- the share of the regenerative torque the battery can take: :func:`scipy.optimize.brentq`;
- the stopping time of a car that cannot keep moving: :func:`scipy.optimize.brentq` on
  τ·(F_res(τ) − F_lim(τ)) = m_eq·v (the engine: bisection);
- the route's grade over a step: the pure force functions evaluated on every route segment the
  step covers, weighted by the length covered (the engine: running sums of sin θ and cos θ);
- the battery's current: :func:`scipy.optimize.brentq` on the exact energy of the SOC moved,
  Q·∫V_oc ds from :func:`tractive.physics.powertrain.ocv_integral` (the engine: the quadratic of each
  segment of the OCV curve);
- the weather: the cabin's and the pack's heat balance, the HVAC's COPs and limits, the pack's
  resistance, usable window and charge derating from the pure functions of
  :mod:`tractive.physics.climate` (the engine: its own inline versions of them).

:func:`reference_run` returns the summary (the keys of :data:`tractive.engine.simulate.SUMMARY_KEYS`
that the engine computes, with the same meanings) and the per-sample series of
:data:`tractive.engine.kernels.loop.SERIES_ROWS`. ``tests/test_engine_reference.py`` holds the engine to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from tractive.cycles import DriveCycle
from tractive.physics.climate import (
    battery_heater_power,
    cabin_conductance,
    cabin_gains,
    capacity_factor,
    charge_power_factor,
    cooling_cop,
    first_order_step,
    heating_cop,
    hot_power_factor,
    hvac_step,
    resistance_factor,
)
from tractive.physics.drivetrain import (
    TOP_SPEED_ROUNDING,
    max_motor_torque,
    motor_torque_from_tractive_force,
    reflected_inertia,
    tractive_force_from_motor_torque,
)
from tractive.physics.forces import (
    aerodynamic_drag_force,
    grade_force,
    road_load_force,
    rolling_resistance_force,
)
from tractive.physics.powertrain import (
    map_motor_loss,
    motor_loss,
    ocv_integral,
    open_circuit_voltage,
    regen_fade,
)
from tractive.physics.traction import drive_layout, driven_axle_load, traction_limit
from tractive.units import KMH_TO_MPS, RPM_TO_RADPS
from tractive.vehicle.params import Vehicle

#: Relative slack within which the demanded step counts as within a limit (the engine's
#: convention: rounding, not physics), and the absolute slack [W] of the battery's bound.
SLACK = 1e-12
#: The share of V_oc²/4R the battery may deliver at most (the engine's margin below the
#: maximum power transfer, so that the current stays defined).
TRANSFER_MARGIN = 1.0 - 1e-9

# what bound a step
NONE, MOTOR, BATTERY, TRACTION, BRAKE_TRACTION = 0, 1, 2, 3, 4


def _f(x: Any) -> float:
    return float(np.asarray(x))


def _root(fun, lo: float, hi: float) -> float:
    """The root of fun in [lo, hi] (a sign change) by Brent's method, to 1e-15 of the interval."""
    return brentq(fun, lo, hi, xtol=1e-15 * (hi - lo), rtol=4 * np.finfo(float).eps,
                  maxiter=200)


def _bisect(pred, lo: float, hi: float) -> tuple[float, float]:
    """Shrink [lo, hi] (pred(lo) true, pred(hi) false) to adjacent floats."""
    for _ in range(2000):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


class Route:
    """The road of a cycle by position: its step grades laid along the cycle's own distance.

    Segment k runs from the position of sample k to that of sample k + 1 and has the grade of
    step k (``cycle.grade[k + 1]``, the grade of the step that ends at the sample); the first
    segment extends backwards and the last forwards without end.
    """

    def __init__(self, cycle: DriveCycle) -> None:
        self.pos = np.asarray(cycle.distance_m, dtype=float)
        self.theta = np.arctan(np.asarray(cycle.grade, dtype=float)[1:])
        self.level = not np.any(self.theta != 0.0)
        self.n = self.theta.size

    def _segment(self, x: float) -> int:
        """The segment holding x (pos[k] ≤ x < pos[k+1]; a zero-length segment is passed)."""
        k = int(np.searchsorted(self.pos, x, side="right")) - 1
        return min(max(k, 0), self.n - 1)

    def over(self, x0: float, x1: float) -> tuple[np.ndarray, np.ndarray]:
        """The angles θ [rad] of the segments [x0, x1] covers and the share of the distance in
        each (summing to 1); the segment at x0 alone when x1 ≤ x0 (standing: the grade ahead)."""
        if self.level:
            return np.zeros(1), np.ones(1)
        k0 = self._segment(x0)
        if x1 <= x0:
            return self.theta[k0:k0 + 1], np.ones(1)
        k1 = int(np.searchsorted(self.pos, x1, side="left")) - 1   # pos[k1] < x1 ≤ pos[k1 + 1]
        k1 = min(max(k1, k0), self.n - 1)
        if k1 == k0:
            return self.theta[k0:k0 + 1], np.ones(1)
        edges = np.concatenate(([x0], self.pos[k0 + 1:k1 + 1], [x1]))
        return self.theta[k0:k1 + 1], np.diff(edges) / (x1 - x0)


@dataclass
class Phase:
    """The motion of (part of) a step: from v0 to v1 in tau seconds from position x, and the
    forces of it at its mean speed over the road it covers."""

    v0: float
    v1: float
    tau: float
    vbar: float
    accel: float
    f_roll: float
    f_grade: float
    f_aero: float
    normal_n: float          # m·g·cos θ, averaged over the distance covered
    sin_mean: float
    cos_mean: float

    @property
    def resistance(self) -> float:
        return self.f_roll + self.f_grade + self.f_aero


class Car:
    """The quantities of one vehicle the step needs, from its attributes and the pure functions."""

    def __init__(self, vehicle: Vehicle, initial_soc: float | None = None) -> None:
        c = vehicle
        self.vehicle = c
        self.m = c.mass_kg
        self.g = c.environment.gravity_mps2
        self.meq = c.equivalent_mass_kg
        tires, dt, mot, b = c.tires, c.drivetrain, c.motor, c.battery
        self.r, self.gear, self.eta = tires.wheel_radius_m, dt.gear_ratio, dt.gear_efficiency
        # the inertia the motor accelerates directly: its rotor and the driven wheels
        driven_wheels = tires.wheel_inertia_kgm2 * (1.0 if dt.drive == "AWD" else 0.5)
        self.m_drv = _f((driven_wheels + reflected_inertia(mot.inertia_kgm2, self.gear, self.eta))
                        / self.r**2)
        self.m_rot = self.meq - self.m
        self.mu = tires.friction_coefficient
        self.layout = drive_layout(c)
        self.h, self.wb = c.body.cg_height_m, c.body.wheelbase_m
        self.wind = c.environment.wind_speed_mps
        self.share = c.regen.driven_axle_braking_share
        self.fade_full, self.fade_zero = c.regen.fade_full_speed_mps, c.regen.fade_zero_speed_mps
        self.aux = c.auxiliary.power_w
        self.p_dis, self.p_chg_max = b.max_discharge_power_w, b.max_charge_power_w
        self.p_dis_now = self.p_dis                  # (less where a hot pack is derated)
        self.soc_min, self.soc_max = b.soc_min, b.soc_max
        self.soc0 = b.start_soc if initial_soc is None else float(initial_soc)
        self.res = b.resistance_ohm
        self.curve = b.ocv_curve
        self.capacity_c = b.usable_energy_j / ocv_integral(b.soc_min, b.soc_max, *self.curve)
        self.charger_eff = c.charger.efficiency
        self.w_max = mot.max_speed_rpm * RPM_TO_RADPS     # (the loss model's ω_max)
        # the top speed at the motor: its own limit, or the speed limiter's when lower
        v_lim = dt.max_vehicle_speed_kmh
        self.w_top = self.w_max if v_lim is None else min(
            self.w_max, self.gear / self.r * v_lim * KMH_TO_MPS)
        self.mot = mot
        self.res_ref, self.soc_lo, self.chg_max = self.res, self.soc_min, self.p_chg_max
        hv, bt, env = c.hvac, c.battery_thermal, c.environment
        self.hvac, self.pack = hv, bt
        self.ambient = env.ambient_temperature_c
        self.thermal = hv.enabled or bt.enabled
        self.cabin0 = self.ambient if hv.cabin_initial_c is None else hv.cabin_initial_c
        self.pack0 = (bt.reference_temperature_c if not bt.enabled else self.ambient
                      if bt.initial_temperature_c is None else bt.initial_temperature_c)
        self.ua_cabin = _f(cabin_conductance(hv.shell_conductance_w_per_k, hv.fresh_air_kg_per_s))
        self.gains = _f(cabin_gains(hv.solar_irradiance_w_per_m2, hv.solar_area_m2,
                                    hv.occupants, hv.heat_per_occupant_w))
        self.cop_h = _f(heating_cop(self.ambient, hv.setpoint_c, hv.heater, hv.ptc_efficiency,
                                    hv.heat_pump_carnot_fraction, hv.heat_pump_min_ambient_c))
        self.cop_c = _f(cooling_cop(self.ambient, hv.setpoint_c, hv.cooling_carnot_fraction))

    def weather(self, t_cab: float, t_pack: float, d: float) -> tuple[float, float, float]:
        """(heat to the cabin, HVAC electrical power, pack heater power) [W] at the start of a
        step; sets the pack's resistance, window bottom and charge limit at its temperature."""
        hv, bt = self.hvac, self.pack
        q = p_hvac = p_heater = 0.0
        if hv.enabled:
            q, p_hvac = (_f(x) for x in hvac_step(
                t_cab, self.ambient, d, setpoint_c=hv.setpoint_c,
                conductance_w_per_k=self.ua_cabin, gains_w=self.gains,
                capacity_j_per_k=hv.cabin_heat_capacity_j_per_k, cop_heating=self.cop_h,
                cop_cooling=self.cop_c, max_heating_power_w=hv.max_heating_power_w,
                max_cooling_power_w=hv.max_cooling_power_w,
                max_electrical_power_w=hv.max_electrical_power_w,
                blower_power_w=hv.blower_power_w))
        if bt.enabled:
            ref = bt.reference_temperature_c
            self.res = self.res_ref * _f(resistance_factor(
                t_pack, bt.resistance_activation_energy_j_per_mol, ref))
            share = _f(capacity_factor(t_pack, bt.capacity_activation_energy_j_per_mol, ref))
            self.soc_lo = self.soc_max - (self.soc_max - self.soc_min) * share
            rate = bt.max_charge_c_rate * self.vehicle.battery.usable_energy_kwh * 1000.0
            hot = _f(hot_power_factor(t_pack, bt.derate_start_c, bt.max_temperature_c))
            self.chg_max = min(self.p_chg_max, rate * min(_f(charge_power_factor(
                t_pack, bt.charge_zero_c, bt.charge_full_c)), hot))
            self.p_dis_now = self.p_dis * hot        # a hot pack's derating
            p_heater = _f(battery_heater_power(t_pack, self.ambient, bt.heater_setpoint_c,
                                               bt.heater_power_w, bt.conductance_to_ambient_w_per_k,
                                               bt.heat_capacity_j_per_k, d))
        return q, p_hvac, p_heater

    # --- forces ---------------------------------------------------------------------------

    def phase(self, route: Route, x: float, v0: float, v1: float, tau: float) -> Phase:
        vbar = 0.5 * (v0 + v1)
        accel = (v1 - v0) / tau if tau > 0.0 else 0.0
        theta, share = route.over(x, x + vbar * tau)
        c = self.vehicle
        rl = c.road_load
        if rl is None:
            roll = rolling_resistance_force(self.m, c.tires.rolling_resistance_coefficient, theta,
                                            self.g, vbar)
            aero = _f(aerodynamic_drag_force(vbar, c.body.drag_coefficient,
                                             c.body.frontal_area_m2,
                                             c.environment.air_density_kg_per_m3, self.wind))
        else:
            roll, aero_k = road_load_force(vbar, rl.a_n, rl.b_n_per_mps, rl.c_n_per_mps2,
                                           self.wind, theta)
            aero = _f(aero_k[0] if np.ndim(aero_k) else aero_k)
        f_roll = _f(np.sum(share * roll))
        f_grade = _f(np.sum(share * grade_force(self.m, theta, self.g)))
        normal = _f(np.sum(share * self.m * self.g * np.cos(theta)))
        return Phase(v0, v1, tau, vbar, accel, f_roll, f_grade, aero, normal,
                     _f(np.sum(share * np.sin(theta))), _f(np.sum(share * np.cos(theta))))

    def need(self, route: Route, x: float, v0: float, v1: float, tau: float) -> float:
        ph = self.phase(route, x, v0, v1, tau)
        return self.meq * ph.accel + ph.resistance

    def driven_load(self, ph: Phase, accel: float) -> float:
        """N_d [N] on the road the phase covers: the pure function at the angle and gravity that
        give its mean sin θ and cos θ (m·g·cos θ and m·g·sin θ averaged over the distance)."""
        norm = math.hypot(ph.sin_mean, ph.cos_mean)
        return _f(driven_axle_load(self.m, self.layout, self.h, self.wb, accel,
                                   math.atan2(ph.sin_mean, ph.cos_mean), ph.f_aero,
                                   self.g * norm))

    def brake_limit(self, ph: Phase) -> float:
        """The most braking force of the four tyres (a magnitude) [N]; the brakes slow the
        rotating parts directly."""
        return max(_f(traction_limit(self.mu, ph.normal_n)) - self.m_rot * ph.accel, 0.0)

    # --- the motor ------------------------------------------------------------------------

    def envelope(self, w: float) -> float:
        m = self.mot
        return _f(max_motor_torque(w, m.peak_torque_nm, m.peak_power_w, self.w_top))

    def loss(self, torque: float, w: float) -> float:
        m = self.mot
        emap = m.efficiency_map
        if emap is not None:
            return _f(map_motor_loss(torque, w, np.asarray(emap.speed_rpm) * RPM_TO_RADPS,
                                     emap.torque_nm, emap.efficiency,
                                     emap.generating_efficiency))
        lo = m.effective_losses
        return _f(motor_loss(torque, w, m.peak_torque_nm, m.peak_power_w, self.w_max,
                             lo.copper_loss_w_per_nm, lo.iron_fraction, lo.windage_fraction,
                             lo.constant_loss_w_per_nm))

    def force_from_torque(self, torque: float) -> float:
        return _f(tractive_force_from_motor_torque(torque, self.gear, self.eta, self.r))

    def torque_from_force(self, force: float) -> float:
        return _f(motor_torque_from_tractive_force(force, self.gear, self.eta, self.r))

    def motor_speed(self, vbar: float) -> float:
        return self.gear / self.r * vbar

    def battery_torque(self, w: float, t_env: float, p_avail: float) -> float:
        """The most motoring torque in [0, t_env] whose bus power T·ω + loss + aux ≤ p_avail."""
        def excess(t: float) -> float:
            return t * w + self.loss(t, w) + self.aux - p_avail
        if excess(t_env) <= 0.0:
            return t_env
        if excess(0.0) >= 0.0:
            return 0.0
        return _root(excess, 0.0, t_env)

    def drive_limit(self, ph: Phase, p_avail: float) -> tuple[float, int, float, float]:
        """(most force at the wheels, which bound, the traction bound, N_d) of a phase."""
        w = self.motor_speed(ph.vbar)
        t_env = self.envelope(w)
        t_bat = self.battery_torque(w, t_env, p_avail)
        load = self.driven_load(ph, ph.accel)
        f_trac = _f(traction_limit(self.mu, load)) + self.m_drv * ph.accel
        best, which = self.force_from_torque(t_env), MOTOR
        f_bat = self.force_from_torque(t_bat)
        if f_bat < best:
            best, which = f_bat, BATTERY
        if f_trac < best:
            best, which = f_trac, TRACTION
        return best, which, f_trac, load

    # --- the battery ----------------------------------------------------------------------

    def ocv(self, soc: float) -> float:
        return _f(open_circuit_voltage(soc, *self.curve))

    def ocv_slope(self, soc: float) -> float:
        """dV_oc/dSOC of the curve's segment that holds *soc* (the one below, at a knot) [V]."""
        xs, ys = (np.asarray(c, dtype=float) for c in self.curve)
        i = int(np.clip(np.searchsorted(xs, soc, side="left") - 1, 0, xs.size - 2))
        return float((ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]))

    def window_energy(self, low: float, high: float) -> float:
        """∫ V_oc ds over [low, high] [V] (exact for the piecewise-linear curve)."""
        return ocv_integral(low, high, *self.curve) if high > low else 0.0

    def power_limits(self, soc: float, ocv: float, d: float) -> tuple[float, float, float]:
        """(P_avail, P_charge, P_SOC) [W] for a step of d seconds from *soc*: the most the bus
        may draw (discharge limit, maximum power transfer, what empties the window within the
        step) and the most it may return (charge limit, what fills the window). The cells give
        Q·∫V_oc dSOC over the SOC a step moves, so the terminal power of a current I within the
        segment is V·I − (R + ½·slope·d/Q)·I²: the transfer limit is V²/4R_eff."""
        r, q = self.res, self.capacity_c
        r_eff = r + 0.5 * self.ocv_slope(soc) * d / q
        transfer = ocv * ocv / (4.0 * r_eff) * TRANSFER_MARGIN if r_eff > 0.0 else math.inf
        i_dis = max(soc - self.soc_lo, 0.0) * q / d
        if r_eff > 0.0 and i_dis >= ocv / (2.0 * r_eff):
            p_soc = transfer
        else:  # the window's charge in one step: Q·∫V ds/d − R·I²
            p_soc = q / d * self.window_energy(self.soc_lo, soc) - r * i_dis**2
        i_chg = max(self.soc_max - soc, 0.0) * q / d
        p_chg = min(self.chg_max, q / d * self.window_energy(soc, self.soc_max) + r * i_chg**2)
        return min(self.p_dis_now, transfer, p_soc), p_chg, p_soc

    def cell_step(self, p_bus: float, soc: float, d: float) -> tuple[float, float]:
        """(current [A], SOC at the end) for a terminal power *p_bus* over d seconds: the root
        of P·d = Q·∫V_oc ds − R·I²·d (discharge) or −P·d = Q·∫V_oc ds + R·I²·d (charge) over
        the SOC moved, by brentq (the engine: the quadratic of each segment)."""
        if p_bus == 0.0:
            return 0.0, soc
        q, r = self.capacity_c, self.res
        xs = self.curve[0]
        if p_bus > 0.0:
            def f(u: float) -> float:
                return q * self.window_energy(soc - u, soc) - r * (q * u / d) ** 2 * d \
                    - p_bus * d
            # the low-current root: below the vertex of the power curve (the most power the cells
            # give, V/(slope + 2RQ/d) of SOC within the segment); a power at the transfer limit
            # touches the vertex, and rounding must not send the search to the far root
            curve = self.ocv_slope(soc) + 2.0 * r * q / d
            top = min(self.ocv(soc) / curve if curve > 0.0 else math.inf, soc - xs[0])
            hi = min(2.0 * p_bus * d / (q * self.ocv(soc)), top)
            while f(hi) < 0.0 and hi < top:
                hi = min(2.0 * hi, top)
        else:
            def f(u: float) -> float:
                return q * self.window_energy(soc, soc + u) + r * (q * u / d) ** 2 * d \
                    + p_bus * d
            hi = min(-2.0 * p_bus * d / (q * self.ocv(soc)), xs[-1] - soc)
            while f(hi) < 0.0 and hi < xs[-1] - soc:
                hi = min(2.0 * hi, xs[-1] - soc)
        u = brentq(f, 0.0, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500) \
            if f(hi) > 0.0 else hi
        # the SOC moved as the floats hold it (the integral above was taken over those bounds)
        end = soc - u if p_bus > 0.0 else soc + u
        current = q * abs(soc - end) / d
        return (current, end) if p_bus > 0.0 else (-current, end)


# --- the step ---------------------------------------------------------------------------------

def _bounded_drive(car: Car, route: Route, x: float, v: float, v_des: float, d: float,
                   p_avail: float) -> tuple[float, float, int]:
    """The step the car makes when the demanded drive is beyond a limit: (v1, frac, which)."""
    stop = car.phase(route, x, v, 0.0, d)
    f0, w0, _t, _l = car.drive_limit(stop, p_avail)
    if car.meq * stop.accel + stop.resistance >= f0 - 1e-12 * car.m * car.g:
        # it cannot keep moving (a margin below 1e-12 of its weight moves nothing): it stops
        # after τ with τ·(F_res − F_lim) = m_eq·v (mean speed v/2 over the distance v·τ/2),
        # then the brakes hold it; at rest it stays
        if v <= 0.0:
            return 0.0, 0.0, w0

        def stall(tau: float) -> float:
            ph = car.phase(route, x, v, 0.0, tau)
            f_lim = max(car.drive_limit(ph, p_avail)[0], 0.0)
            return tau * (ph.resistance - f_lim) - car.meq * v
        if stall(d) <= 0.0:
            return 0.0, 1.0, w0
        # (to the last digits of τ itself: a car creeping at 1e-38 m/s stops within 1e-39 s)
        tau = brentq(stall, 0.0, d, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=2000)
        return 0.0, tau / d, w0

    def feasible(v1: float) -> bool:
        ph = car.phase(route, x, v, v1, d)
        return car.meq * ph.accel + ph.resistance < car.drive_limit(ph, p_avail)[0]

    lo, hi = _bisect(feasible, 0.0, v_des)
    return lo, 1.0, car.drive_limit(car.phase(route, x, v, hi, d), p_avail)[1]


def _bounded_brake(car: Car, route: Route, x: float, v: float, v_des: float,
                   d: float) -> tuple[float, float, int]:
    """The step the car makes when the demanded braking is beyond the four tyres' grip."""
    def feasible(v1: float) -> bool:     # the braking this end speed takes is within the grip
        ph = car.phase(route, x, v, v1, d)
        return car.meq * ph.accel + ph.resistance >= -car.brake_limit(ph)
    hi = v
    while not feasible(hi):              # a steep descent: it speeds up even with the brakes on
        hi = 2.0 * hi + 1.0
    lo, hi = _bisect(lambda s: not feasible(s), v_des, hi)
    # no grip left to brake with (spinning the wheels up takes it all): the step coasts, kept
    # on the side that needs no drive force
    ph = car.phase(route, x, v, hi, d)
    return (lo if car.meq * ph.accel + ph.resistance > 0.0 else hi), 1.0, BRAKE_TRACTION


SERIES = ("speed_mps", "distance_m", "grade", "acceleration_mps2", "force_rolling_n",
          "force_grade_n", "force_aero_n", "force_inertia_n", "force_total_n", "power_wheel_w",
          "motor_speed_rpm", "motor_torque_nm", "motor_max_torque_nm", "power_motor_shaft_w",
          "power_motor_electrical_w", "loss_gear_w", "loss_motor_w", "power_friction_brake_w",
          "power_aux_w", "power_battery_terminal_w", "loss_battery_w",
          "power_battery_chemical_w", "battery_current_a", "battery_ocv_v", "battery_voltage_v",
          "soc", "force_demand_n", "force_drive_limit_n", "force_brake_limit_n",
          "force_traction_limit_n", "normal_load_driven_n", "battery_power_limit_w",
          "battery_charge_limit_w", "limited_by", "moving_fraction", "trace_miss",
          "force_shortfall_n", "power_hvac_w", "power_battery_heater_w", "temperature_cabin_c",
          "temperature_battery_c")


@dataclass
class ReferenceResult:
    summary: dict[str, float]
    series: dict[str, np.ndarray]


def reference_run(vehicle: Vehicle, cycle: DriveCycle, *, model: str = "backward",
                  initial_soc: float | None = None, kp: float = 1.0,
                  ki: float = 0.1) -> ReferenceResult:
    """Drive *vehicle* through *cycle* with the backward or the forward (PI, gains kp [1/s],
    ki [1/s²]) driver, step by step."""
    forward = model == "forward"
    car = Car(vehicle, initial_soc)
    route = Route(cycle)
    target = np.asarray(cycle.speed_mps, dtype=float)
    dts = np.asarray(cycle.dt_s, dtype=float)
    n = target.size
    s = {k: np.zeros(n) for k in SERIES}
    s["speed_mps"][0] = target[0]
    s["soc"][0] = car.soc0
    s["battery_ocv_v"][0] = s["battery_voltage_v"][0] = car.ocv(car.soc0)   # no current yet
    s["grade"][0] = cycle.grade[0]
    t_cab, t_pack = car.cabin0, car.pack0
    s["temperature_cabin_c"][0], s["temperature_battery_c"][0] = t_cab, t_pack
    tot = dict.fromkeys(("e_pos", "e_neg", "e_net", "e_bat", "e_regen", "e_roll", "e_aero",
                         "e_grade", "e_inert", "l_gear", "l_motor", "l_batt", "l_brake",
                         "e_aux", "refused", "unserved", "lim_steps", "lim_time",
                         "f_short", "p_short_motor", "p_short_batt", "stall", "err", "hvac",
                         "heater", "hvac_unserved"), 0.0)
    counts = {MOTOR: 0, BATTERY: 0, TRACTION: 0, BRAKE_TRACTION: 0}
    depleted = False
    soc, v, x, integ = car.soc0, float(target[0]), 0.0, 0.0
    for j in range(n - 1):
        d = float(dts[j])
        ocv = car.ocv(soc)
        q_cab = p_hvac = p_heater = 0.0
        if car.thermal:
            q_cab, p_hvac, p_heater = car.weather(t_cab, t_pack, d)
        p_avail, p_chg, p_soc = car.power_limits(soc, ocv, d)
        soc_bound, window_chg = p_avail == p_soc, p_chg < car.chg_max
        # the HVAC and the pack heater first; the drive and the auxiliaries get the rest
        load = p_hvac + p_heater
        served = min(load, max(p_avail, 0.0))
        p_avail, p_chg = p_avail - served, p_chg + served

        # the driver's demand
        if forward:
            err = target[j] - v
            stopped = target[j] == 0.0 and target[j + 1] == 0.0
            if stopped:
                integ = 0.0
            v_des = max(target[j + 1] - (1.0 - min(kp * d, 1.0)) * err + ki * d * integ, 0.0)
        else:
            err, stopped, v_des = 0.0, False, float(target[j + 1])
        # beyond the top speed the demand is the top speed (a descent brakes to hold it)
        capped = car.motor_speed(v_des) > car.w_top * (1.0 + TOP_SPEED_ROUNDING)
        if capped:
            v_des = car.w_top / (car.gear / car.r)

        # the demanded step, if within every limit
        want = car.phase(route, x, v, v_des, d)
        f_des = car.meq * want.accel + want.resistance
        which, frac, v1 = (MOTOR if capped else NONE), 1.0, v_des
        if v == 0.0 and v_des == 0.0:
            frac = 0.0
            # held by the brakes; on a slope the tyres cannot hold, the step says so
            if abs(want.f_grade) > _f(traction_limit(car.mu, want.normal_n)) * (1.0 + SLACK):
                which = BRAKE_TRACTION
        elif f_des > 0.0:
            w = car.motor_speed(want.vbar)
            torque = car.torque_from_force(f_des)
            ok = torque <= car.envelope(w) * (1.0 + SLACK)
            ok = ok and torque * w + car.loss(torque, w) + car.aux <= p_avail
            ok = ok and f_des <= (_f(traction_limit(car.mu, car.driven_load(want, want.accel)))
                                  + car.m_drv * want.accel) * (1.0 + SLACK)
            if not ok:
                v1, frac, which = _bounded_drive(car, route, x, v, v_des, d, p_avail)
        elif f_des < 0.0 and -f_des > car.brake_limit(want) * (1.0 + SLACK):
            v1, frac, which = _bounded_brake(car, route, x, v, v_des, d)

        # the step as driven
        if frac < 1.0:
            ph = car.phase(route, x, v, 0.0, frac * d)
            ph.accel = -v / (frac * d) if frac > 0.0 else 0.0
        else:
            ph = car.phase(route, x, v, v1, d)
        f_inertia = car.meq * ph.accel
        f_total = ph.resistance + f_inertia
        moved = ph.vbar * d * frac
        p_wheel = f_total * ph.vbar * frac
        w = car.motor_speed(ph.vbar)
        t_max = car.envelope(w)
        drive = p_wheel > 0.0
        if drive:
            torque = car.torque_from_force(f_total)
        elif p_wheel < 0.0:
            grip = _f(traction_limit(car.mu, car.driven_load(ph, ph.accel))) - car.m_drv * ph.accel
            fade = _f(regen_fade(ph.vbar, car.fade_full, car.fade_zero))
            torque = max(car.torque_from_force(f_total * car.share * fade), -t_max,
                         car.torque_from_force(-max(grip, 0.0)))
        else:
            torque = 0.0

        def bus(t: float, w: float = w, frac: float = frac) -> float:
            return t * w * frac + (car.loss(t, w) * frac if frac > 0.0 else 0.0) + car.aux
        p_bus = bus(torque)
        aux_served = car.aux
        motor_bus = p_bus - car.aux                 # the motor's electrical power, with losses
        if not drive and torque != 0.0 and p_bus > p_avail and motor_bus < 0.0:
            # the regeneration feeds the auxiliaries the pack cannot (at SOC_min)
            aux_served = min(car.aux, max(p_avail, 0.0) - motor_bus)
            p_bus = motor_bus + aux_served
        elif not drive and torque != 0.0 and (p_bus < -p_chg or p_bus > p_avail):
            # less regeneration: what the battery can take (the friction brakes take the rest),
            # or, where the motor's losses would cost more than braking returns, what it can give
            full = torque * w * frac
            # (the most of it within [−P_charge, P_avail]: too much regeneration always has a
            # root, since without torque the bus draws ≥ 0; too little, only if the idle bus fits)
            # which bound it passed, by name: with P_charge = P_avail = 0 (a hot pack's, or a
            # cold empty one's) the two have the same value
            over = p_bus < -p_chg
            bound = -p_chg if over else p_avail
            if not over and bus(0.0) > p_avail:
                scale = 0.0
            else:
                scale = _root(lambda k, t=torque, b=bound: bus(t * k) - b, 0.0, 1.0)
            torque *= scale
            p_bus = bus(torque)
            if window_chg:
                tot["refused"] += (torque * w * frac - full) * d
        shaft = torque * w * frac
        loss_motor = car.loss(torque, w) * frac if frac > 0.0 else 0.0
        if p_bus > p_avail * (1.0 + SLACK) + 1e-9:
            # the pack cannot feed even the idle losses and the auxiliaries: disconnected
            torque = shaft = loss_motor = 0.0
            aux_served = min(car.aux, max(p_avail, 0.0))
            p_bus = aux_served
            if which == NONE:
                which = BATTERY
        to_motor = p_wheel if drive else shaft / car.eta
        loss_gear = shaft - to_motor
        friction = to_motor - p_wheel
        p_term = p_bus + served
        current, soc_end = car.cell_step(p_term, soc, d)
        p_chem = p_term + car.res * current * current
        soc = min(max(soc_end, car.soc_min), car.soc_max)
        if soc_bound and (which == BATTERY or p_term >= p_soc * (1.0 - 1e-9)):
            depleted = True
        if soc <= car.soc_lo + 1e-12 and p_term > 0.0:
            depleted = True
        share = served / load if load > 0.0 else 1.0
        if car.thermal:
            hv, bt = car.hvac, car.pack
            t_cab = _f(first_order_step(t_cab, car.ambient, q_cab * share + car.gains,
                                        car.ua_cabin, hv.cabin_heat_capacity_j_per_k, d))
            if bt.enabled:
                t_pack = _f(first_order_step(t_pack, car.ambient,
                                             car.res * current * current + p_heater * share,
                                             bt.conductance_to_ambient_w_per_k,
                                             bt.heat_capacity_j_per_k, d))
        tot["hvac"] += p_hvac * share * d
        tot["heater"] += p_heater * share * d
        tot["hvac_unserved"] += (load - served) * d
        if forward and which == NONE and not stopped:
            integ += err * d

        short = 0.0
        if which == BRAKE_TRACTION:
            short = max(f_total - f_des, 0.0)
        elif which != NONE:
            short = max(f_des - f_total, 0.0)
            p_short = max(f_des * 0.5 * (v + v_des) - p_wheel, 0.0)
            if which == MOTOR:
                tot["p_short_motor"] = max(tot["p_short_motor"], p_short)
            elif which == BATTERY:
                tot["p_short_batt"] = max(tot["p_short_batt"], p_short)
        if which != NONE:
            tot["lim_steps"] += 1
            tot["lim_time"] += d
            counts[which] += 1
        tot["f_short"] = max(tot["f_short"], short)
        if frac < 1.0 and v > 0.0:
            tot["stall"] += d * (1.0 - frac)

        tot["e_pos" if p_wheel > 0.0 else "e_neg"] += p_wheel * d
        tot["e_net"] += p_wheel * d
        tot["e_bat"] += p_chem * d
        if shaft < 0.0 and shaft + loss_motor < 0.0:
            tot["e_regen"] -= (shaft + loss_motor) * d
        tot["e_roll"] += ph.f_roll * moved
        tot["e_aero"] += ph.f_aero * moved
        tot["e_grade"] += ph.f_grade * moved
        tot["e_inert"] += f_inertia * moved
        tot["l_gear"] += loss_gear * d
        tot["l_motor"] += loss_motor * d
        tot["l_batt"] += (p_chem - p_term) * d
        tot["l_brake"] += friction * d
        tot["e_aux"] += aux_served * d
        tot["unserved"] += (car.aux - aux_served) * d

        # the series row of the sample that ends the step
        i = j + 1
        row = {"speed_mps": v1, "distance_m": x + moved, "grade": ph.sin_mean / ph.cos_mean,
               "acceleration_mps2": ph.accel * frac, "force_rolling_n": ph.f_roll,
               "force_grade_n": ph.f_grade, "force_aero_n": ph.f_aero,
               "force_inertia_n": f_inertia, "force_total_n": f_total, "power_wheel_w": p_wheel,
               "motor_speed_rpm": w / RPM_TO_RADPS, "motor_torque_nm": torque,
               "motor_max_torque_nm": t_max, "power_motor_shaft_w": shaft,
               "power_motor_electrical_w": shaft + loss_motor, "loss_gear_w": loss_gear,
               "loss_motor_w": loss_motor, "power_friction_brake_w": friction,
               "power_aux_w": aux_served, "power_battery_terminal_w": p_term,
               "loss_battery_w": p_chem - p_term, "power_battery_chemical_w": p_chem,
               "battery_current_a": current, "battery_ocv_v": ocv,
               "battery_voltage_v": p_term / current if current != 0.0 else ocv, "soc": soc,
               "force_demand_n": f_des, "battery_power_limit_w": p_avail,
               "battery_charge_limit_w": p_chg, "limited_by": float(which),
               "moving_fraction": frac, "trace_miss": float(which != NONE),
               "force_shortfall_n": short, "power_hvac_w": p_hvac * share,
               "power_battery_heater_w": p_heater * share, "temperature_cabin_c": t_cab,
               "temperature_battery_c": t_pack}
        if frac < 1.0 and v > 0.0:       # stopping within the step: the limits of that phase
            stop = car.phase(route, x, v, 0.0, frac * d)
            lim = max(car.drive_limit(stop, p_avail)[0], 0.0)
            row["force_drive_limit_n"] = lim
            row["force_traction_limit_n"] = lim
            row["normal_load_driven_n"] = car.driven_load(stop, ph.accel * frac)
        else:
            lim, _w, f_trac, load = car.drive_limit(car.phase(route, x, v, v1, d), p_avail)
            row["force_drive_limit_n"] = lim
            row["force_traction_limit_n"] = f_trac
            row["normal_load_driven_n"] = load
        row["force_brake_limit_n"] = car.brake_limit(car.phase(route, x, v, v1, d))
        for key, value in row.items():
            s[key][i] = value

        x += moved
        v = v1
        tot["err"] = max(tot["err"], abs(target[j + 1] - v))

    summary = {
        "distance_m": x,
        "energy_wheel_positive_j": tot["e_pos"],
        "energy_wheel_negative_j": tot["e_neg"],
        "energy_battery_j": tot["e_bat"],
        "energy_grid_j": max(tot["e_bat"], 0.0) / car.charger_eff,
        "regen_recovered_j": tot["e_regen"],
        "energy_wheel_net_j": tot["e_net"],
        "energy_rolling_j": tot["e_roll"],
        "energy_aero_j": tot["e_aero"],
        "energy_grade_j": tot["e_grade"],
        "energy_inertia_j": tot["e_inert"],
        "loss_gear_j": tot["l_gear"],
        "loss_motor_j": tot["l_motor"],
        "loss_battery_j": tot["l_batt"],
        "loss_brakes_j": tot["l_brake"],
        "energy_aux_j": tot["e_aux"],
        "soc_start": car.soc0,
        "soc_end": soc,
        "battery_depleted": depleted,
        "trace_miss_steps": int(tot["lim_steps"]),
        "trace_miss_time_s": tot["lim_time"],
        "max_force_shortfall_n": tot["f_short"],
        "max_power_shortfall_w": max(tot["p_short_motor"], tot["p_short_batt"]),
        "max_motor_power_shortfall_w": tot["p_short_motor"],
        "max_battery_power_shortfall_w": tot["p_short_batt"],
        "limited_by_motor_steps": counts[MOTOR],
        "limited_by_battery_steps": counts[BATTERY],
        "limited_by_traction_steps": counts[TRACTION],
        "limited_by_brake_traction_steps": counts[BRAKE_TRACTION],
        "stalled_time_s": tot["stall"],
        "regen_refused_soc_j": tot["refused"],
        "energy_aux_unserved_j": tot["unserved"],
        "max_speed_error_mps": tot["err"],
        "energy_hvac_j": tot["hvac"],
        "energy_battery_heater_j": tot["heater"],
        "energy_hvac_unserved_j": tot["hvac_unserved"],
        "temperature_cabin_end_c": t_cab,
        "temperature_battery_end_c": t_pack,
        "duration_s": cycle.duration_s,
        "distance_target_m": cycle.total_distance_m,
        "distance_missed_m": cycle.total_distance_m - x,
    }
    summary["consumption_battery_wh_per_km"] = (
        summary["energy_battery_j"] / 3600.0 / (x / 1000.0) if x > 0 else math.nan)
    summary["consumption_grid_wh_per_km"] = (
        summary["energy_grid_j"] / 3600.0 / (x / 1000.0) if x > 0 else math.nan)
    if not forward:
        summary["trace_met"] = tot["lim_steps"] == 0 and not depleted
    return ReferenceResult(summary=summary, series=s)
