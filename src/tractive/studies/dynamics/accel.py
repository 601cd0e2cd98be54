r"""Constant-torque runs of a vehicle: :func:`accelerate`, :func:`coastdown` and their
:class:`AccelResult` (layer 3 of :mod:`tractive.studies.dynamics`).

The orchestration checks that the run is possible (the motor's envelope and the speed limiter,
the terminal speed, a torque that moves the car off, the tyres' grip driving and braking, the
battery's power, its charge limit and the energy of its window) and says plainly why not; the
result gives the summary of ``tractive accel``, the time series, a table and the lecture's
figures, and the same run integrated numerically
(:func:`tractive.studies.motion.simulate_effort`) for comparison.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import InputError, fmt, require
from ...outputs.axes import three_axes
from ...outputs.result import Result, series_frame
from ...physics.drivetrain import (
    max_motor_torque,
    motor_speed,
    tractive_force_from_motor_torque,
    wheel_speed,
)
from ...physics.resistance import resistive_forces
from ...presentation import echo
from ...units import KMH_TO_MPS, MPS_TO_KMH
from ...vehicle.params import Vehicle, check_vehicle
from .car_limits import check_braking, check_energy, check_limiter
from .constant_effort import ConstantEffort
from .power import motor_energy, motor_power

__all__ = [
    "AccelResult",
    "accelerate",
    "coastdown",
    "max_constant_torque",
]

Array = NDArray[np.float64]


# --- layer 3: acceleration runs ------------------------------------------------------------------


def max_constant_torque(vehicle: Vehicle, top_speed_mps: float) -> float:
    r"""The largest constant motor torque the envelope allows all the way to a road speed [N·m].

    T_max(ω(v)) is non-increasing in speed, so this is T_max at the top speed of the run:
    min(T_peak, P_peak/ω), or 0 beyond the motor's maximum speed
    (:func:`tractive.physics.drivetrain.max_motor_torque`).
    """
    m = vehicle.motor
    w = motor_speed(wheel_speed(top_speed_mps, vehicle.tires.wheel_radius_m),
                    vehicle.drivetrain.gear_ratio)
    return float(max_motor_torque(w, m.peak_torque_nm, m.peak_power_w, m.max_speed_radps))


def _car_bounds(vehicle: Vehicle, lo_mps: float, top_mps: float,
                grade_rad: float) -> tuple[NDArray[np.float64], NDArray[np.float64], Any]:
    """The run's speeds and the least of the battery's and the tyres' bounds on the force at the
    wheels there [N] (:func:`tractive.physics.limits.drive_force_limits`), with the bounds."""
    from ...physics.limits import drive_force_limits

    v = np.linspace(lo_mps, top_mps, 201)
    lim = drive_force_limits(vehicle, v, grade_rad, vehicle.environment.wind_speed_mps)
    return v, np.minimum(lim.battery_n, lim.traction_n), lim


def _force_of(vehicle: Vehicle, torque_nm: float) -> float:
    """F = T·G·η_g/r at the wheels [N] of a motoring torque [N·m]."""
    dt = vehicle.drivetrain
    return float(tractive_force_from_motor_torque(torque_nm, dt.gear_ratio, dt.gear_efficiency,
                                                  vehicle.tires.wheel_radius_m))


def _check_car(vehicle: Vehicle, torque_nm: float, lo_mps: float, top_mps: float,
               grade_rad: float) -> None:
    """Raise if a constant driving torque asks more force at the wheels than the tyres' grip
    or the battery's power give somewhere in [lo_mps, top_mps] (at the starting SOC)."""
    if torque_nm <= 0.0:
        return
    from ...physics.limits import check_battery_gives_power

    check_battery_gives_power(vehicle)
    force = _force_of(vehicle, torque_nm)
    v, least, lim = _car_bounds(vehicle, lo_mps, top_mps, grade_rad)
    if np.all(force <= least * (1.0 + 1e-9)):
        return
    hold = float(least.min()) / _force_of(vehicle, 1.0)
    hit = lim.exceeded(np.full(v.shape, force))
    if hit is not None:
        name, bound, over = hit
        i = int(np.argmax(over))
        raise InputError(
            f"motor torque {fmt(float(torque_nm))} N·m ({force:.4g} N at the wheels): beyond "
            f"{name} from {_kmh(float(v[i]))} on ({float(bound[i]):.4g} N there); at most "
            f"{max(hold, 0.0):.4g} N·m can be held up to {_kmh(top_mps)}")


def _kmh(v_mps: float) -> str:
    return f"{v_mps * MPS_TO_KMH:.4g} km/h"


def _road_speed(vehicle: Vehicle, motor_speed_radps: float) -> float:
    return motor_speed_radps / vehicle.drivetrain.gear_ratio * vehicle.tires.wheel_radius_m


def _check_envelope(vehicle: Vehicle, torque_nm: float, top_mps: float) -> None:
    """Raise if a constant torque leaves the motor's envelope somewhere in [0, top_mps]."""
    m = vehicle.motor
    tq = abs(torque_nm)
    limit = max_constant_torque(vehicle, top_mps)
    if tq <= limit * (1.0 + 1e-12):
        return
    v_max_motor = _road_speed(vehicle, m.max_speed_radps)
    if top_mps > v_max_motor:
        raise InputError(
            f"target speed {_kmh(top_mps)}: above the motor's top speed; at "
            f"{fmt(m.max_speed_rpm)} rpm the car runs {_kmh(v_max_motor)}"
        )
    if tq > m.peak_torque_nm:
        raise InputError(
            f"motor torque {fmt(float(torque_nm))} N·m: above the motor's envelope at every speed "
            f"(peak torque {fmt(m.peak_torque_nm)} N·m); at most {limit:.4g} N·m can be held up to "
            f"{_kmh(top_mps)}"
        )
    v_from = _road_speed(vehicle, m.peak_power_w / tq)
    raise InputError(
        f"motor torque {fmt(float(torque_nm))} N·m: above the motor's envelope from "
        f"{_kmh(v_from)} on (peak power {fmt(m.peak_power_w / 1000)} kW / shaft speed), and the "
        f"run goes to {_kmh(top_mps)}; at most {limit:.4g} N·m can be held up to {_kmh(top_mps)}"
    )


def _check_speed(value: float, name: str) -> float:
    require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0, name, value,
            "a finite speed ≥ 0 m/s")
    return float(value)


@dataclass(frozen=True)
class AccelResult(Result):
    """A constant-torque run from an initial speed to a target speed, in closed form.

    Attributes
    ----------
    vehicle : Vehicle
        The vehicle.
    motion : ConstantEffort
        K_1, K_2, v_s, F_TE and v_0 of the run.
    motor_torque_nm : float
        T_M [N·m].
    grade_rad : float
        θ [rad].
    target_mps : float
        v_f [m/s].
    time_to_target_s : float
        t_f [s].
    distance_to_target_m : float
        s(t_f) [m].
    torque_is_default : bool
        Whether T_M was chosen by :func:`accelerate` (the largest constant torque the envelope
        allows up to the top speed of the run).
    """

    vehicle: Vehicle
    motion: ConstantEffort
    motor_torque_nm: float
    grade_rad: float
    target_mps: float
    time_to_target_s: float
    distance_to_target_m: float
    torque_is_default: bool = False

    @property
    def initial_mps(self) -> float:
        """v_0 [m/s]."""
        return self.motion.initial_mps

    @property
    def peak_power_w(self) -> float:
        """F_TE·max(v_0, v_f) [W]."""
        return self.motion.tractive_force_n * max(self.initial_mps, self.target_mps)

    @property
    def energy_wheel_j(self) -> float:
        """ΔE_TE = F_TE·s_f [J]."""
        return self.motion.tractive_force_n * self.distance_to_target_m

    @property
    def energy_motor_j(self) -> float:
        """ΔE_M = ΔE_TE/η_g [J] (×η_g when regenerating)."""
        return float(motor_energy(self.energy_wheel_j, self.motion.gear_efficiency))

    @property
    def average_power_w(self) -> float:
        """ΔE_TE/t_f [W]."""
        return self.energy_wheel_j / self.time_to_target_s

    @property
    def summary(self) -> dict[str, Any]:
        """The JSON keys of ``tractive accel`` (docs/interface.md), then a few more (the run's
        inputs, km/h conveniences, the regime, the lecture's 98 % time)."""
        mo = self.motion
        v_t = mo.terminal_speed_mps
        t98 = float(mo.time_to_speed(0.98 * v_t)) if 0 < v_t < math.inf else math.nan
        return {
            "k1_per_m": mo.k1_per_m,
            "k2_mps2": mo.k2_mps2,
            "equivalent_mass_kg": mo.equivalent_mass_kg,
            "tractive_force_n": mo.tractive_force_n,
            "terminal_speed_mps": v_t,
            "time_to_target_s": self.time_to_target_s,
            "distance_to_target_m": self.distance_to_target_m,
            "terminal_power_w": mo.terminal_power_w,
            "peak_power_w": self.peak_power_w,
            "average_power_w": self.average_power_w,
            "energy_wheel_j": self.energy_wheel_j,
            "energy_motor_j": self.energy_motor_j,
            "motor_torque_nm": self.motor_torque_nm,
            "motor_torque_is_default": self.torque_is_default,
            "initial_speed_kmh": echo(self.initial_mps * MPS_TO_KMH),
            "target_speed_kmh": echo(self.target_mps * MPS_TO_KMH),
            "terminal_speed_kmh": v_t * MPS_TO_KMH,
            "grade_deg": echo(math.degrees(self.grade_rad)),
            "speed_shift_mps": mo.shift_mps,
            "regime": mo.regime,
            "time_to_98_percent_terminal_s": t98,
        }

    def time_series(self, n_points: int = 201) -> dict[str, Array]:
        """The run sampled at *n_points* times from 0 to t_f (see :meth:`to_dataframe`)."""
        require(isinstance(n_points, int) and n_points >= 2, "n_points", n_points, "an int ≥ 2")
        mo = self.motion
        t = np.linspace(0.0, self.time_to_target_s, n_points)
        v = mo.speed(t)
        v[-1] = self.target_mps
        s = mo.distance(t)
        s[-1] = self.distance_to_target_m
        res = resistive_forces(self.vehicle, v, self.grade_rad)
        p_te = mo.tractive_force_n * v
        return {
            "time_s": t,
            "speed_mps": v,
            "speed_kmh": v * MPS_TO_KMH,
            "distance_m": s,
            "acceleration_mps2": mo.acceleration(v),
            "tractive_force_n": np.full_like(t, mo.tractive_force_n),
            "force_rolling_n": res.rolling_n,
            "force_grade_n": res.grade_n,
            "force_aero_n": res.aero_n,
            "tractive_power_w": p_te,
            "motor_power_w": motor_power(p_te, mo.gear_efficiency),
            "energy_wheel_j": mo.tractive_force_n * s,
            "energy_motor_j": motor_energy(mo.tractive_force_n * s, mo.gear_efficiency),
        }

    PANELS = 3

    @property
    def series(self) -> dict[str, Array]:
        """The run at 201 times (:meth:`time_series`)."""
        return self.time_series()

    def to_dataframe(self, n_points: int = 201):
        """The run as a table, one row per time: time_s, speed_mps, speed_kmh, distance_m,
        acceleration_mps2, tractive_force_n, force_rolling_n, force_grade_n, force_aero_n,
        tractive_power_w, motor_power_w, energy_wheel_j, energy_motor_j."""
        return series_frame(self.time_series(n_points))

    def numeric(self, **options: Any):
        """The same run integrated numerically (:func:`tractive.studies.motion.simulate_effort`).

        Returns
        -------
        MotionResult
        """
        from ..motion import simulate_effort

        return simulate_effort(
            self.vehicle, motor_torque_nm=self.motor_torque_nm, initial_mps=self.initial_mps,
            grade_rad=self.grade_rad, target_mps=self.target_mps, **options)

    def relative_difference(self, numeric) -> dict[str, float]:
        """(numeric − closed form)/|closed form| of the keys both summaries share: time and
        distance to the target, peak and average power, energies at the wheels and the motor.

        Parameters
        ----------
        numeric : MotionResult
            From :meth:`numeric`.
        """
        mine, theirs = self.summary, numeric.summary
        out = {}
        for key in ("time_to_target_s", "distance_to_target_m", "peak_power_w",
                    "average_power_w", "energy_wheel_j", "energy_motor_j"):
            a, b = mine[key], theirs[key]
            if b is None or not math.isfinite(a):
                out[key] = float("nan")
            else:
                out[key] = (b - a) / abs(a) if a != 0 else float(b - a)
        return out

    def _axes(self, ax, **options):
        """Three axes (speed, distance, power), or one (speed only): :func:`three_axes`."""
        return three_axes(ax)

    def _draw(self, axes, numeric=None):
        """Speed, distance and power against time, with the target marked (the lecture's figures).

        Parameters
        ----------
        ax : matplotlib Axes or sequence of 3 Axes, optional
            Three axes get speed, distance and power; a single one gets the speed only; a new
            figure with three panels when omitted.
        numeric : MotionResult, optional
            A numerical solution to overlay (markers).

        Returns
        -------
        matplotlib Figure
        """
        ts = self.time_series()
        t, tf = ts["time_s"], self.time_to_target_s
        label = f"closed form, T_M = {self.motor_torque_nm:.4g} N·m"
        axes[0].plot(t, ts["speed_kmh"], label=label)
        axes[0].axhline(self.target_mps * MPS_TO_KMH, color="0.5", ls="--", lw=0.8)
        v_t = self.motion.terminal_speed_mps
        if 0 < v_t <= 1.5 * max(self.target_mps, self.initial_mps):  # when it fits the scale
            axes[0].axhline(v_t * MPS_TO_KMH, color="C3", ls=":", lw=0.8,
                            label=f"$v_T$ = {v_t * MPS_TO_KMH:.1f} km/h")
        axes[0].set_ylabel("Speed [km/h]")
        for a in axes:
            a.axvline(tf, color="0.5", ls="--", lw=0.8)
            a.grid(True, alpha=0.3)
        axes[0].annotate(f"target {self.target_mps * MPS_TO_KMH:.4g} km/h at {tf:.2f} s",
                         (tf, self.target_mps * MPS_TO_KMH), textcoords="offset points",
                         xytext=(-8, -14), ha="right", fontsize=8)
        if numeric is not None:
            step = max(1, len(numeric.time_s) // 25)
            axes[0].plot(numeric.time_s[::step], numeric.speed_mps[::step] * MPS_TO_KMH, "o",
                         ms=3, mfc="none", label="numeric (solve_ivp)")
        if len(axes) > 1:
            axes[1].plot(t, ts["distance_m"])
            axes[1].set_ylabel("Distance [m]")
            axes[2].plot(t, ts["tractive_power_w"] / 1000, label="$P_{TE}$ (wheels)")
            axes[2].plot(t, ts["motor_power_w"] / 1000, label="$P_M$ (motor shaft)")
            axes[2].set_ylabel("Power [kW]")
            axes[2].legend(fontsize=8)
            if numeric is not None:
                axes[1].plot(numeric.time_s[::step], numeric.distance_m[::step], "o", ms=3,
                             mfc="none")
                axes[2].plot(numeric.time_s[::step], numeric.tractive_power_w[::step] / 1000,
                             "o", ms=3, mfc="none")
        axes[-1].set_xlabel("Time [s]")
        axes[0].legend(fontsize=8)
        axes[0].set_title(f"{self.vehicle.name}: constant motor torque, "
                          f"{self.initial_mps * MPS_TO_KMH:.4g} → "
                          f"{self.target_mps * MPS_TO_KMH:.4g} km/h", fontsize=9)
        return axes[0].figure


def accelerate(
    vehicle: Vehicle,
    motor_torque_nm: float | None = None,
    target_mps: float = 100.0 * KMH_TO_MPS,
    initial_mps: float = 0.0,
    grade_rad: float = 0.0,
) -> AccelResult:
    r"""Run the car at a constant motor torque from an initial to a target speed (closed form).

    The lecture's "Constant Input effort" solution with its K_1 and K_2, from any initial speed
    (tanh form below the terminal speed, coth form above it; see :class:`ConstantEffort`).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    motor_torque_nm : float, optional
        T_M [N·m] at the motor shaft. When omitted: the largest constant torque the motor's
        envelope allows all the way to the top speed of the run (:func:`max_constant_torque`),
        i.e. min(T_peak, P_peak/ω) at max(v_0, v_f), and that the battery's power (at its
        starting SOC) and the driven tyres' grip allow at every speed of the run
        (:func:`tractive.physics.limits.drive_force_limits`).
    target_mps : float, optional
        v_f [m/s]; 100 km/h by default. May be below v_0 (the car slows toward it).
    initial_mps : float, optional
        v_0 [m/s].
    grade_rad : float, optional
        θ [rad], uphill positive.

    Returns
    -------
    AccelResult

    Raises
    ------
    InputError
        Bad values; or a physically impossible run, said plainly: a target at or beyond the
        terminal speed (its value in km/h), too little torque to move off (the torque needed), a
        torque above the motor's envelope, the tyres' grip or the battery's power somewhere in
        the run (from which speed), a driving torque above the speed limiter
        (``drivetrain.max_vehicle_speed_kmh``), a braking torque beyond the driven tyres' grip
        while braking or whose regeneration is beyond the battery's charge limit, a run that takes
        more chemical energy than the battery's window holds (where it runs out), a tailwind
        faster than the car (outside the closed form: use
        :func:`tractive.studies.motion.simulate_effort`).
    """
    check_vehicle(vehicle)
    target = _check_speed(target_mps, "target_mps")
    v0 = _check_speed(initial_mps, "initial_mps")
    require(isinstance(grade_rad, (int, float)) and math.isfinite(grade_rad)
            and abs(grade_rad) < math.pi / 2, "grade_rad", grade_rad,
            "an angle strictly between -π/2 and π/2 rad")
    require(target != v0, "target speed", target * MPS_TO_KMH,
            f"a speed (km/h) other than the initial speed {v0 * MPS_TO_KMH:g} km/h")
    top = max(target, v0)
    default = motor_torque_nm is None
    limited = False
    if default:   # the largest the envelope, the battery and the tyres hold all the way
        _v, least, _lim = _car_bounds(vehicle, min(target, v0), top, grade_rad)
        envelope = max_constant_torque(vehicle, top)
        torque = min(envelope, max(float(least.min()), 0.0) / _force_of(vehicle, 1.0))
        limited = torque < envelope
        if torque <= 0:
            _check_envelope(vehicle, 1.0, top)
            _check_car(vehicle, 1.0, min(target, v0), top, grade_rad)
    else:
        require(isinstance(motor_torque_nm, (int, float)) and math.isfinite(motor_torque_nm),
                "motor torque (N·m)", motor_torque_nm, "a finite number")
        torque = float(motor_torque_nm)
    _check_envelope(vehicle, torque, top)
    check_limiter(vehicle, torque, v0, target)
    _check_car(vehicle, torque, min(target, v0), top, grade_rad)
    check_braking(vehicle, torque, min(target, v0), top, grade_rad, target < v0)
    wind = vehicle.environment.wind_speed_mps
    if min(target, v0) + wind < 0:
        raise InputError(
            f"wind {wind * MPS_TO_KMH:g} km/h: a tailwind faster than the car (at "
            f"{_kmh(min(target, v0))}) is outside the closed form (it assumes the air comes from "
            "ahead); integrate numerically instead (tractive.studies.motion.simulate_effort)"
        )
    motion = ConstantEffort.from_vehicle(vehicle, torque, grade_rad=grade_rad, initial_mps=v0)
    if limited and not math.isfinite(float(motion.time_to_speed(target))):
        raise InputError(
            f"target speed {_kmh(target)}: the largest constant motor torque the battery's power "
            f"and the driven tyres' grip hold all the way to it is {torque:.4g} N·m, and with it "
            f"the car tends to {_kmh(motion.terminal_speed_mps)}: at a constant torque it never "
            "gets there (tractive performance runs it at full throttle)")
    _check_reachable(vehicle, motion, torque, target, grade_rad)
    t_f = float(motion.time_to_speed(target))
    s_f = float(motion.distance_to_speed(target))
    check_energy(vehicle, motion, torque, target, t_f)
    return AccelResult(vehicle, motion, torque, float(grade_rad), target, t_f, s_f, default)


def _hold_torque(vehicle: Vehicle, grade_rad: float, speed_mps: float) -> float:
    """Motor torque that balances the resistance at a speed [N·m] (motoring relation)."""
    from ...physics.drivetrain import motor_torque_from_tractive_force

    dt = vehicle.drivetrain
    f = float(resistive_forces(vehicle, speed_mps, grade_rad).total_n)
    return float(motor_torque_from_tractive_force(f, dt.gear_ratio, dt.gear_efficiency,
                                                  vehicle.tires.wheel_radius_m))


def _check_reachable(vehicle: Vehicle, motion: ConstantEffort, torque: float, target: float,
                     grade_rad: float) -> None:
    if math.isfinite(float(motion.time_to_speed(target))):
        return
    v0 = motion.initial_mps
    t_txt = f"{fmt(torque)} N·m"
    v_t = motion.terminal_speed_mps
    if target > v0:
        if motion.acceleration(v0) <= 0:
            need = _hold_torque(vehicle, grade_rad, v0)
            if v0 == 0:
                raise InputError(
                    f"motor torque {t_txt}: too little to move the car off (it gives "
                    f"{motion.tractive_force_n:.4g} N at the wheels against "
                    f"{float(resistive_forces(vehicle, 0.0, grade_rad).total_n):.4g} N of rolling "
                    f"resistance and grade); it needs more than {need:.4g} N·m"
                )
            raise InputError(
                f"motor torque {t_txt}: too little to accelerate from {_kmh(v0)} (the car slows "
                f"down); holding {_kmh(v0)} needs {need:.4g} N·m, reaching {_kmh(target)} more "
                f"than {_hold_torque(vehicle, grade_rad, target):.4g} N·m"
            )
        raise InputError(
            f"target speed {_kmh(target)}: at or above the terminal speed v_T = {_kmh(v_t)} "
            f"reached with a constant motor torque of {t_txt}, so never reached; lower the target "
            f"or raise the torque (above {_hold_torque(vehicle, grade_rad, target):.4g} N·m)"
        )
    if motion.acceleration(v0) >= 0:
        toward = (f" (it tends to its terminal speed v_T = {_kmh(v_t)})"
                  if 0 < v_t < math.inf else "")
        raise InputError(
            f"target speed {_kmh(target)}: below the initial speed {_kmh(v0)}, but with a "
            f"constant motor torque of {t_txt} the car does not slow down{toward}; slowing "
            f"needs less than {_hold_torque(vehicle, grade_rad, v0):.4g} N·m"
        )
    if 0 < v_t < math.inf:
        raise InputError(
            f"target speed {_kmh(target)}: at or below the terminal speed v_T = {_kmh(v_t)}; with "
            f"a constant motor torque of {t_txt} the car slows from {_kmh(v0)} only toward v_T"
        )
    raise InputError(
        f"target speed {_kmh(target)}: never reached; with a constant motor torque of {t_txt} "
        "the car slows toward it only asymptotically"
    )


def coastdown(
    vehicle: Vehicle,
    initial_mps: float,
    final_mps: float = 0.0,
    grade_rad: float = 0.0,
) -> AccelResult:
    r"""Coast with zero motor torque from *initial_mps* down to *final_mps* (default: a stop).

    T_M = 0 gives F_TE = 0 and K_2 = −(μ_rr m g cos θ + m g sin θ)/m_eq < 0 on level ground: the
    K_2 < 0 regime, v(t) = W·tan(atan(v_0/W) − √(−K_1K_2)·t) with W = √(−K_2/K_1), stopping after

    .. math::

        t_{stop} = \frac{\arctan(v_0/W)}{\sqrt{-K_1K_2}},\qquad
        s_{stop} = \frac{1}{2K_1}\ln\left(1 + \frac{v_0^2}{W^2}\right)

    Downhill (K_2 > 0) the car coasts toward a terminal speed instead; a final speed it cannot
    reach raises :class:`InputError`. The result's energies are zero (no effort).

    Returns
    -------
    AccelResult
    """
    check_vehicle(vehicle)
    v0 = _check_speed(initial_mps, "initial_mps")
    require(v0 > 0, "initial_mps", v0, "a speed > 0 m/s to coast from")
    return accelerate(vehicle, 0.0, target_mps=final_mps, initial_mps=v0, grade_rad=grade_rad)
