r"""The dynamic equation for any tractive effort, integrated numerically.

.. math::

    m_{eq}\frac{dv}{dt} = F_{TE}(t, v) - F_{RR}(v) - F_G - F_{AD}(v),\qquad \frac{ds}{dt} = v

(lecture 12, "Dynamic Equation"; its "Variable tractive effort" case, which it leaves for later).
The resistance is :func:`tractive.physics.resistance.resistive_forces` — the same function every
other layer uses — so rolling resistance, grade, drag with wind, or coastdown coefficients all
apply. The effort is a motor torque or a tractive force, each a number, a callable ``f(t, v)``, a
:class:`TorqueTable` (a torque profile interpolated over time) or ``"full"`` (full throttle: the
most force the motor's envelope, the battery and the driven tyres give,
:func:`tractive.physics.limits.drive_force_limits`).

:func:`simulate_effort` integrates with :func:`scipy.integrate.solve_ivp` (DOP853, tight tolerances)
together with the energies at the wheels, at the motor shaft and lost to the resistance, and stops
at events: a target speed, a distance, a standstill, or a time limit. At standstill a car whose
effort cannot overcome the resistance is held (rolling resistance acting as static friction); it
never rolls backwards.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, fmt, require
from ..outputs.axes import three_axes
from ..outputs.result import Result
from ..physics import traction
from ..physics.climate import charge_power_factor, hot_power_factor
from ..physics.drivetrain import (
    max_motor_torque,
    motor_speed,
    motor_torque_from_tractive_force,
    tractive_force_from_motor_torque,
    wheel_speed,
)
from ..physics.limits import (
    WheelForceBounds,
    check_wind_speed,
    start_temperature_c,
    vehicle_motor_loss_w,
)
from ..physics.resistance import ResistiveForces, resistance_params, resistive_forces
from ..units import MPS_TO_KMH
from ..vehicle.params import Vehicle, check_vehicle

__all__ = ["FULL_THROTTLE", "MotionResult", "TorqueTable", "braking_grip_n", "charge_limit_w",
           "regen_power_w", "simulate_effort"]

Array = NDArray[np.float64]

#: Pass as ``motor_torque_nm`` for full throttle along the motor's torque–speed envelope.
FULL_THROTTLE = "full"

#: Speed below which a decelerating car counts as stopped [m/s] (a millionth of a mm/s).
_STANDSTILL_MPS = 1e-9


@dataclass(frozen=True)
class TorqueTable:
    """A motor-torque profile over time, interpolated linearly and held beyond its ends.

    Attributes
    ----------
    time_s : tuple of float
        Strictly increasing times [s] (at least one).
    torque_nm : tuple of float
        Motor torque at each time [N·m].
    """

    time_s: tuple[float, ...]
    torque_nm: tuple[float, ...]

    def __post_init__(self) -> None:
        t = np.asarray(self.time_s, dtype=float)
        q = np.asarray(self.torque_nm, dtype=float)
        require(t.ndim == 1 and t.size >= 1, "torque table time_s", list(self.time_s),
                "at least one time")
        require(q.shape == t.shape, "torque table torque_nm", list(self.torque_nm),
                f"{t.size} torques, one per time")
        require(bool(np.all(np.isfinite(t))) and bool(np.all(np.diff(t) > 0)),
                "torque table time_s", list(self.time_s), "finite, strictly increasing times")
        require(bool(np.all(np.isfinite(q))), "torque table torque_nm", list(self.torque_nm),
                "finite torques")
        object.__setattr__(self, "time_s", tuple(float(x) for x in t))
        object.__setattr__(self, "torque_nm", tuple(float(x) for x in q))

    def __call__(self, time_s: float, speed_mps: float = 0.0) -> float:
        """Torque at a time [N·m] (the speed is ignored)."""
        return float(np.interp(time_s, self.time_s, self.torque_nm))


Effort = float | str | Callable[[float, float], float]


@dataclass(frozen=True)
class MotionResult(Result):
    """A numerical solution of the dynamic equation, sampled on a time grid.

    Every array has one entry per time in :attr:`time_s` (uniform from 0 to the end, which is the
    event that ended the run).

    Attributes
    ----------
    time_s, speed_mps, distance_m, acceleration_mps2 : ndarray
        t [s], v [m/s], s [m], dv/dt [m/s²].
    motor_torque_nm, tractive_force_n : ndarray
        T_M [N·m] and F_TE [N] actually applied.
    force_rolling_n, force_grade_n, force_aero_n : ndarray
        The resistive terms [N].
    tractive_power_w, motor_power_w : ndarray
        P_TE = F_TE·v and P_M = T_M·ω_M [W].
    energy_wheel_j, energy_motor_j, energy_resistance_j : ndarray
        ∫P_TE dt, ∫P_M dt and ∫F_res·v dt from the start [J] (integrated with the motion).
    equivalent_mass_kg : float
        m_eq [kg].
    ended_by : str
        ``target speed``, ``distance``, ``standstill`` or ``time limit``.
    target_mps, target_distance_m : float or None
        The events asked for.
    n_evaluations : int
        Right-hand-side evaluations of the solver.
    """

    time_s: Array
    speed_mps: Array
    distance_m: Array
    acceleration_mps2: Array
    motor_torque_nm: Array
    tractive_force_n: Array
    force_rolling_n: Array
    force_grade_n: Array
    force_aero_n: Array
    tractive_power_w: Array
    motor_power_w: Array
    energy_wheel_j: Array
    energy_motor_j: Array
    energy_resistance_j: Array
    equivalent_mass_kg: float
    ended_by: str
    target_mps: float | None = None
    target_distance_m: float | None = None
    n_evaluations: int = 0

    @property
    def duration_s(self) -> float:
        """Length of the run [s]."""
        return float(self.time_s[-1])

    @property
    def kinetic_energy_gained_j(self) -> float:
        """½·m_eq·(v_end² − v_0²) [J], rotating parts included."""
        return 0.5 * self.equivalent_mass_kg * float(self.speed_mps[-1] ** 2
                                                     - self.speed_mps[0] ** 2)

    @property
    def summary(self) -> dict[str, Any]:
        """Times, distance, powers and energies of the run. The keys shared with
        ``tractive accel`` (``time_to_target_s``, ``distance_to_target_m``, ``peak_power_w``,
        ``average_power_w``, ``energy_wheel_j``, ``energy_motor_j``) mean the same; the first two
        are None unless the run ended at the target speed."""
        reached = self.ended_by == "target speed"
        p = self.tractive_power_w
        peak = float(p[np.argmax(np.abs(p))])
        duration = self.duration_s
        e_wheel = float(self.energy_wheel_j[-1])
        return {
            "time_to_target_s": duration if reached else None,
            "distance_to_target_m": float(self.distance_m[-1]) if reached else None,
            "peak_power_w": peak,
            "average_power_w": e_wheel / duration if duration > 0 else float("nan"),
            "energy_wheel_j": e_wheel,
            "energy_motor_j": float(self.energy_motor_j[-1]),
            "energy_resistance_j": float(self.energy_resistance_j[-1]),
            "kinetic_energy_gained_j": self.kinetic_energy_gained_j,
            "duration_s": duration,
            "final_speed_mps": float(self.speed_mps[-1]),
            "final_speed_kmh": float(self.speed_mps[-1]) * MPS_TO_KMH,
            "distance_m": float(self.distance_m[-1]),
            "max_motor_torque_nm": float(np.max(self.motor_torque_nm)),
            "ended_by": self.ended_by,
            "n_evaluations": self.n_evaluations,
        }

    PANELS = 3

    @property
    def series(self) -> dict[str, Array]:
        """The time series, one entry per time (the array attributes, and speed_kmh after
        speed_mps)."""
        cols = ["time_s", "speed_mps", "distance_m", "acceleration_mps2", "motor_torque_nm",
                "tractive_force_n", "force_rolling_n", "force_grade_n", "force_aero_n",
                "tractive_power_w", "motor_power_w", "energy_wheel_j", "energy_motor_j",
                "energy_resistance_j"]
        out = {c: getattr(self, c) for c in cols}
        out = {"time_s": out["time_s"], "speed_mps": out["speed_mps"],
               "speed_kmh": self.speed_mps * MPS_TO_KMH, **out}
        return out

    def _axes(self, ax, **options):
        """Three axes (speed, distance, power), or one (speed only): :func:`three_axes`."""
        return three_axes(ax)

    def _draw(self, axes):
        """Speed, distance and power (and motor torque) against time, the target marked.

        Parameters
        ----------
        ax : sequence of 3 Axes or one Axes, optional
            As :meth:`tractive.studies.dynamics.AccelResult.plot`.

        Returns
        -------
        matplotlib Figure
        """
        t = self.time_s
        axes[0].plot(t, self.speed_mps * MPS_TO_KMH, label="numeric (solve_ivp)")
        axes[0].set_ylabel("Speed [km/h]")
        if self.target_mps is not None:
            axes[0].axhline(self.target_mps * MPS_TO_KMH, color="0.5", ls="--", lw=0.8,
                            label=f"target {self.target_mps * MPS_TO_KMH:.4g} km/h")
        for a in axes:
            a.axvline(self.duration_s, color="0.5", ls="--", lw=0.8)
            a.grid(True, alpha=0.3)
        axes[0].legend(fontsize=8)
        if len(axes) > 1:
            axes[1].plot(t, self.distance_m)
            axes[1].set_ylabel("Distance [m]")
            axes[2].plot(t, self.tractive_power_w / 1000, label="$P_{TE}$ (wheels)")
            axes[2].plot(t, self.motor_power_w / 1000, label="$P_M$ (motor shaft)")
            axes[2].set_ylabel("Power [kW]")
            axes[2].legend(fontsize=8)
        axes[-1].set_xlabel("Time [s]")
        axes[0].set_title(f"Dynamic equation, numeric; ended by {self.ended_by} at "
                          f"{self.duration_s:.2f} s", fontsize=9)
        return axes[0].figure


def _effort_function(value: Effort | TorqueTable, name: str) -> Callable[[float, float], float]:
    if isinstance(value, str):
        raise InputError(f"{name} = {value!r}: expected a number, a callable f(t, v), a "
                         "TorqueTable, or 'full' for a motor torque")
    if callable(value):
        return value
    require(isinstance(value, (int, float)) and math.isfinite(value), name, value,
            "a finite number, a callable f(t, v) or a TorqueTable")
    constant = float(value)
    return lambda t, v: constant


def braking_grip_n(vehicle: Vehicle, speed_mps: ArrayLike, grade_rad: ArrayLike = 0.0,
                   wind_speed_mps: float | None = None) -> Array:
    r"""The most braking force B = −F_TE at the wheels before the driven tyres slide [N] ≥ 0.

    Braking is accelerating backward: this is
    :func:`tractive.physics.traction.traction_limited_force` of the mirrored car (F_res, F_AD and
    θ of the other sign, the load moving the other way: a front-driven car's front axle gains
    it), the B that solves B − m_drv(B + F_res)/m_eq = μ·N_d(a) with a = −(B + F_res)/m_eq.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    speed_mps, grade_rad : array_like
        v [m/s] ≥ 0 and θ [rad], uphill positive.
    wind_speed_mps : float, optional
        Headwind [m/s]; the vehicle's when omitted.

    Returns
    -------
    ndarray
        B_max [N] at each speed.
    """
    wind = vehicle.environment.wind_speed_mps if wind_speed_mps is None else wind_speed_mps
    res = resistive_forces(resistance_params(vehicle), speed_mps, grade_rad,
                           check_wind_speed(float(wind)))
    lay, body = traction.drive_layout(vehicle), vehicle.body
    return traction.traction_limited_force(
        vehicle.tires.friction_coefficient, vehicle.mass_kg, vehicle.equivalent_mass_kg,
        traction.DriveLayout(lay.static_fraction, -lay.transfer_sign), body.cg_height_m,
        body.wheelbase_m, -res.total_n, -np.asarray(grade_rad, dtype=float), -res.aero_n,
        vehicle.environment.gravity_mps2, traction.vehicle_driven_rotating_mass(vehicle))


def charge_limit_w(vehicle: Vehicle) -> float:
    """The most power the battery takes at the start [W]: ``battery.max_charge_power_w``, and with
    its temperature model on at most f_c·rate·E_usable, f_c the lesser of the cold and the hot
    pack's shares at its starting temperature (as the engine bounds regeneration)."""
    bat, bt, t0 = vehicle.battery, vehicle.battery_thermal, start_temperature_c(vehicle)
    if not bt.enabled:
        return float(bat.max_charge_power_w)
    share = min(float(charge_power_factor(t0, bt.charge_zero_c, bt.charge_full_c)),
                float(hot_power_factor(t0, bt.derate_start_c, bt.max_temperature_c)))
    return min(float(bat.max_charge_power_w), bt.max_charge_c_rate * bat.usable_energy_kwh * 1e3
               * share)


def regen_power_w(vehicle: Vehicle, torque_nm: ArrayLike, speed_radps: ArrayLike) -> Array:
    r"""The electrical power a motor generating at a shaft torque T [N·m] < 0 and speed ω [rad/s]
    returns [W]: P = −T·ω − P_loss(T, ω), its shaft power less its losses (loss model or
    efficiency map); 0 where T ≥ 0. The auxiliaries are not netted off: they may be off, and
    :func:`charge_limit_w` must hold all the same."""
    t, w = np.asarray(torque_nm, dtype=float), np.asarray(speed_radps, dtype=float)
    return np.where(t < 0.0, -t * w - vehicle_motor_loss_w(vehicle, t, w), 0.0)


def simulate_effort(
    vehicle: Vehicle,
    *,
    motor_torque_nm: Effort | TorqueTable | None = None,
    tractive_force_n: float | Callable[[float, float], float] | None = None,
    initial_mps: float = 0.0,
    grade_rad: float = 0.0,
    wind_speed_mps: float | None = None,
    target_mps: float | None = None,
    distance_m: float | None = None,
    t_max_s: float = 3600.0,
    envelope: Literal["check", "clip", "ignore"] = "check",
    n_points: int = 401,
    rtol: float = 1e-11,
    atol: float = 1e-10,
    resistance: Callable[[float], ResistiveForces] | None = None,
) -> MotionResult:
    r"""Integrate the dynamic equation for any tractive effort (``scipy.integrate.solve_ivp``).

    .. math::

        m_{eq}\frac{dv}{dt} = F_{TE}(t, v) - F_{res}(v),\quad
        F_{TE} = \frac{G\eta_g}{r}T_M\ (T_M \ge 0),\ \frac{G}{\eta_g r}T_M\ (T_M < 0)

    with the energies integrated alongside:
    E_TE = ∫F_TE·v dt, E_M = ∫T_M·ω_M dt, E_res = ∫F_res·v dt.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    motor_torque_nm : float, callable, TorqueTable or "full"
        Motor torque T_M [N·m]: a constant, ``f(t [s], v [m/s]) -> N·m``, a :class:`TorqueTable`,
        or ``"full"`` (:data:`FULL_THROTTLE`: full throttle, the most force the envelope T_max(ω),
        the battery's power and the driven tyres' grip give at each speed).
    tractive_force_n : float or callable
        Or the tractive force F_TE [N] at the road, a constant or ``f(t, v) -> N`` (exactly one of
        the two). Its motor torque follows from the drivetrain.
    initial_mps : float, optional
        v_0 [m/s] ≥ 0.
    grade_rad : float, optional
        θ [rad].
    wind_speed_mps : float, optional
        Headwind [m/s]; the vehicle's when omitted.
    target_mps : float, optional
        Stop when the speed reaches this [m/s] (upward if above v_0, downward if below).
    distance_m : float, optional
        Stop after this distance [m].
    t_max_s : float, optional
        Stop at this time [s] at the latest.
    envelope : {"check", "clip", "ignore"}, optional
        What to do with a motor torque outside ±T_max(ω): raise :class:`InputError` saying when
        and at what speed (default; so do a driving force beyond the driven tyres' grip or what
        the battery's power drives, a braking force beyond their grip while braking
        (:func:`braking_grip_n`), a regeneration beyond the charge limit (:func:`charge_limit_w`)
        and a driving torque above the speed limiter), limit it to the envelope (as a motor
        controller would), or allow it (the car's limits unchecked).
    n_points : int, optional
        Points of the uniform output grid (the end point is the event).
    rtol, atol : float, optional
        Solver tolerances (relative; absolute in SI units of each state).
    resistance : callable, optional
        ``f(v [m/s]) -> ResistiveForces`` [N]: the resistance at a speed, for a tractive force that
        computes it too (:func:`tractive.studies.performance.full_throttle` passes its own, so
        each evaluation computes it once). By default
        :func:`~tractive.physics.resistance.resistive_forces` of *vehicle* at *grade_rad* and the
        wind. It should give that function's value: the integration uses it, but the result's
        force columns (and its acceleration) are computed from ``resistive_forces`` on the output
        grid, so another function gives a run whose columns do not match it.

    Returns
    -------
    MotionResult

    Raises
    ------
    InputError
        Bad arguments, a callable returning a non-finite value, or (``envelope="check"``) a torque
        above the motor's envelope.
    """
    from scipy.integrate import solve_ivp

    check_vehicle(vehicle)
    if (motor_torque_nm is None) == (tractive_force_n is None):
        raise InputError("give exactly one of motor_torque_nm and tractive_force_n")
    require(envelope in ("check", "clip", "ignore"), "envelope", envelope,
            "'check', 'clip' or 'ignore'")
    require(isinstance(initial_mps, (int, float)) and math.isfinite(initial_mps)
            and initial_mps >= 0, "initial_mps", initial_mps, "a finite speed ≥ 0 m/s")
    require(isinstance(grade_rad, (int, float)) and math.isfinite(grade_rad)
            and abs(grade_rad) < math.pi / 2, "grade_rad", grade_rad,
            "an angle strictly between -π/2 and π/2 rad")
    require(isinstance(t_max_s, (int, float)) and math.isfinite(t_max_s) and t_max_s > 0,
            "t_max_s", t_max_s, "a finite time > 0 s")
    require(isinstance(n_points, int) and n_points >= 2, "n_points", n_points, "an int ≥ 2")
    require(resistance is None or callable(resistance), "resistance", resistance,
            "a function of the speed returning ResistiveForces")
    if target_mps is not None:
        require(isinstance(target_mps, (int, float)) and math.isfinite(target_mps)
                and target_mps >= 0 and target_mps != initial_mps, "target_mps", target_mps,
                "a finite speed ≥ 0 m/s other than the initial speed")
    if distance_m is not None:
        require(isinstance(distance_m, (int, float)) and math.isfinite(distance_m)
                and distance_m > 0, "distance_m", distance_m, "a finite distance > 0 m")

    dt, motor = vehicle.drivetrain, vehicle.motor
    g_ratio, eta, radius = dt.gear_ratio, dt.gear_efficiency, vehicle.tires.wheel_radius_m
    meq = vehicle.equivalent_mass_kg
    wind = vehicle.environment.wind_speed_mps if wind_speed_mps is None else float(wind_speed_mps)
    params = resistance_params(vehicle)  # once, not at every step
    if resistance is None:
        def resistance_at(v: float) -> ResistiveForces:
            return resistive_forces(params, v, grade_rad, wind)
    else:
        resistance_at = resistance

    def omega(v):
        return motor_speed(wheel_speed(v, radius), g_ratio)

    def limit(v):
        return max_motor_torque(omega(v), motor.peak_torque_nm, motor.peak_power_w,
                                motor.max_speed_radps)

    full = isinstance(motor_torque_nm, str) and motor_torque_nm.strip().lower() == FULL_THROTTLE
    bounds = (WheelForceBounds(vehicle, check_wind_speed(wind))  # the car's: full, the checks
              if full or envelope == "check" else None)
    # full throttle: at the car's top speed a limiter holds it (the speed is capped there, the
    # force only balances the resistance: no chattering at the envelope's end)
    v_cap = vehicle.speed_limit_mps if full else math.inf
    if full:   # the most force the envelope, the battery and the driven tyres give
        def requested(t, v):
            f = float(bounds.limits(v, grade_rad).max_n)
            return min(f, float(resistance_at(v).total_n)) if v >= v_cap else f
        by_torque = False
    elif motor_torque_nm is not None:
        requested = _effort_function(motor_torque_nm, "motor_torque_nm")
        by_torque = True
    else:
        requested = _effort_function(tractive_force_n, "tractive_force_n")
        by_torque = False

    def torque_and_force(t: float, v: float) -> tuple[float, float, float]:
        """(requested torque, applied torque, applied tractive force)."""
        x = float(requested(t, v))
        if not math.isfinite(x):
            name = "motor_torque_nm" if by_torque else "tractive_force_n"
            raise InputError(f"{name}(t={fmt(float(t))}, v={fmt(float(v))}) = {fmt(x)}: "
                             "expected a finite number")
        if by_torque:
            tq = x
        else:
            tq = float(motor_torque_from_tractive_force(x, g_ratio, eta, radius))
        applied = float(np.clip(tq, -limit(v), limit(v))) if envelope == "clip" else tq
        if by_torque or applied != tq:
            force = float(tractive_force_from_motor_torque(applied, g_ratio, eta, radius))
        else:
            force = x
        return tq, applied, force

    def rhs(t: float, y: Array) -> list[float]:
        v = min(max(float(y[0]), 0.0), v_cap)
        _, tq, force = torque_and_force(t, v)
        res = float(resistance_at(v).total_n)
        a = (force - res) / meq if v < v_cap else min((force - res) / meq, 0.0)
        if y[0] <= 0.0 and a < 0.0:
            a = 0.0  # held at standstill
        return [a, v, force * v, tq * float(omega(v)), res * v]

    events = []
    names = []

    def standstill(t, y):
        return y[0] - _STANDSTILL_MPS

    standstill.terminal, standstill.direction = True, -1
    events.append(standstill)
    names.append("target speed" if target_mps == 0 else "standstill")
    if target_mps is not None and target_mps > 0:
        target = float(target_mps)

        def at_target(t, y):
            return y[0] - target

        at_target.terminal = True
        at_target.direction = 1 if target > initial_mps else -1
        events.append(at_target)
        names.append("target speed")
    if distance_m is not None:
        goal = float(distance_m)

        def at_distance(t, y):
            return y[1] - goal

        at_distance.terminal, at_distance.direction = True, 1
        events.append(at_distance)
        names.append("distance")

    y0 = [float(initial_mps), 0.0, 0.0, 0.0, 0.0]
    sol = solve_ivp(rhs, (0.0, float(t_max_s)), y0, method="DOP853", events=events,
                    dense_output=True, rtol=rtol, atol=atol)
    if sol.status < 0:  # pragma: no cover - DOP853 fails only on a broken right-hand side
        raise InputError(f"the integration failed: {sol.message}")
    ended_by, t_end = "time limit", float(sol.t[-1])
    hit = [(float(te[0]), name) for te, name in zip(sol.t_events, names, strict=True) if te.size]
    if hit:
        t_end, ended_by = min(hit)
    t = np.linspace(0.0, t_end, n_points)
    y = sol.sol(t)
    ends = {"target speed": (0, target_mps), "distance": (1, distance_m), "standstill": (0, 0)}
    if ended_by in ends:
        y[ends[ended_by][0], -1] = float(ends[ended_by][1])
    v = np.clip(y[0], 0.0, v_cap)
    tq_req, tq_app, force = np.empty_like(t), np.empty_like(t), np.empty_like(t)
    for i, (ti, vi) in enumerate(zip(t, v, strict=True)):
        tq_req[i], tq_app[i], force[i] = torque_and_force(float(ti), float(vi))
    if envelope == "check":
        check_t = np.concatenate([sol.t, t])
        check_v = np.concatenate([np.clip(sol.y[0], 0.0, v_cap), v])
        if isinstance(motor_torque_nm, TorqueTable):
            nodes = np.asarray(motor_torque_nm.time_s)
            nodes = nodes[(nodes >= 0) & (nodes <= t_end)]
            check_t = np.concatenate([check_t, nodes])
            check_v = np.concatenate([check_v, np.clip(sol.sol(nodes)[0], 0.0, v_cap)
                                      if nodes.size else nodes])
        efforts = [torque_and_force(float(a), float(b)) for a, b in zip(check_t, check_v,
                                                                         strict=True)]
        _check_envelope(check_t, check_v, [e[0] for e in efforts], limit)
        _check_car(check_t, check_v, np.array([e[2] for e in efforts]),
                   bounds.limits(check_v, grade_rad))
        _check_braking(vehicle, check_t, check_v, np.array([e[0] for e in efforts]),
                       np.array([e[2] for e in efforts]), grade_rad, wind)
    res = resistive_forces(params, v, grade_rad, wind)
    accel = (force - res.total_n) / meq
    accel = np.where((v <= 0.0) & (accel < 0.0), 0.0, accel)
    return MotionResult(
        time_s=t, speed_mps=v, distance_m=y[1], acceleration_mps2=accel,
        motor_torque_nm=tq_app, tractive_force_n=force,
        force_rolling_n=res.rolling_n, force_grade_n=res.grade_n, force_aero_n=res.aero_n,
        tractive_power_w=force * v, motor_power_w=tq_app * omega(v),
        energy_wheel_j=y[2], energy_motor_j=y[3], energy_resistance_j=y[4],
        equivalent_mass_kg=meq, ended_by=ended_by,
        target_mps=None if target_mps is None else float(target_mps),
        target_distance_m=None if distance_m is None else float(distance_m),
        n_evaluations=int(sol.nfev),
    )


def _check_car(t: Array, v: Array, force: Array, lim: Any) -> None:
    """Raise if a driving force at the wheels is beyond the driven tyres' grip or what the
    battery's power drives (:class:`tractive.physics.limits.WheelForceBounds`) at some point."""
    hit = lim.exceeded(force, atol_n=1e-9)
    if hit is not None:
        name, bound, bad = hit
        order = np.argsort(t)
        i = order[np.argmax(bad[order])]
        raise InputError(
            f"tractive force {force[i]:.4g} N at t = {t[i]:.4g} s, {v[i] * MPS_TO_KMH:.4g} "
            f"km/h: beyond {name} (at most {float(bound[i]):.4g} N there); lower the effort")


def _check_braking(car: Vehicle, t: Array, v: Array, torque: Array, force: Array,
                   grade_rad: float, wind: float) -> None:
    """Raise at the first point of the run with a braking force beyond :func:`braking_grip_n`, a
    regeneration beyond :func:`charge_limit_w`, or a driving torque above the speed limiter."""
    w = v * car.drivetrain.gear_ratio / car.tires.wheel_radius_m
    regen = regen_power_w(car, torque, w)
    grip = braking_grip_n(car, v, grade_rad, wind) if (force < 0).any() else np.inf
    v_lim = car.speed_limit_mps if car.speed_limit_mps < car.top_motor_speed_limited_mps else None
    for bad, text in (
            ((force < 0) & (-force > grip * (1 + 1e-9) + 1e-9), lambda i: (
                f"tractive force {force[i]:.4g} N (braking): beyond the driven tyres' grip "
                f"while braking (at most {grip[i]:.4g} N there)")),
            (regen > charge_limit_w(car) * (1 + 1e-9) + 1e-9, lambda i: (
                f"motor torque {torque[i]:.4g} N·m: regenerates {regen[i] / 1e3:.4g} kW, beyond "
                f"the battery's charge limit ({charge_limit_w(car) / 1e3:.4g} kW)")),
            ((torque > 0) & (v > (v_lim or np.inf) * (1 + 1e-9)), lambda i: (
                f"motor torque {torque[i]:.4g} N·m: above the car's speed limiter (drivetrain."
                f"max_vehicle_speed_kmh = {car.drivetrain.max_vehicle_speed_kmh:g} km/h)"))):
        if bad.any():
            order = np.argsort(t)
            i = order[np.argmax(bad[order])]
            raise InputError(f"{text(i)} at t = {t[i]:.4g} s, {v[i] * MPS_TO_KMH:.4g} km/h; "
                             "lower the effort")


def _check_envelope(t: ArrayLike, v: ArrayLike, torque: list[float], limit) -> None:
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    tq = np.abs(np.asarray(torque, dtype=float))
    lim = limit(v)
    bad = tq > lim * (1.0 + 1e-9) + 1e-9
    if not bad.any():
        return
    order = np.argsort(t)
    i = order[np.argmax(bad[order])]
    raise InputError(
        f"motor torque {torque[i]:.4g} N·m at t = {t[i]:.4g} s, {v[i] * MPS_TO_KMH:.4g} km/h: "
        f"above the motor's envelope (at most {float(lim[i]):.4g} N·m there); lower it or use "
        "envelope='clip'"
    )
