r"""The bounds on the force at the wheels at full throttle, and which one binds.

The most force the wheels can give at a speed v on a grade θ is the least of three bounds:

.. math::

    F_{max}(v, \theta) = \min\Big(\frac{G\eta_g}{r}T_{max}(\omega_M),\
        \frac{G\eta_g}{r}T_{bat}(\omega_M),\ F_{trac}(v, \theta)\Big),\qquad
        \omega_M = \frac{G}{r}v

- the envelope T_max(ω) = min(T_peak, P_peak/ω) up to ω_max
  (:func:`tractive.physics.drivetrain.max_motor_torque`);
- the battery: the most torque whose bus power T·ω + P_loss(T, ω) + P_aux stays within the
  discharge limit and the maximum power transfer V_oc²/4R (at the starting SOC; none at all at
  the bottom of the SOC window, SOC ≤ SOC_min);
- the driven tires' grip with the weight transfer that the acceleration under that very force
  produces (:func:`tractive.physics.traction.traction_limited_force`, Gillespie eqs. 2-6, 2-7).

The performance study (:mod:`tractive.studies.performance`) integrates and solves with these
bounds; the engine's figures read them for a car standing still.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, require
from ..units import RPM_TO_RADPS
from .climate import hot_power_factor
from .drivetrain import max_motor_torque
from .powertrain import (
    CONSTANT_LOSS_W_PER_NM,
    COPPER_LOSS_W_PER_NM,
    IRON_FRACTION,
    WINDAGE_FRACTION,
    battery_current,
    loss_coefficients,
    map_motor_loss,
    motor_loss,
    open_circuit_voltage,
)
from .resistance import resistance_params, resistive_forces
from .traction import drive_layout, traction_limited_force, vehicle_driven_rotating_mass

if TYPE_CHECKING:  # only for the annotations: the physics reads a vehicle by attribute
    from ..vehicle.params import Vehicle

__all__ = [
    "BOUNDS",
    "DriveForceLimits",
    "WheelForceBounds",
    "battery_limited_torque",
    "check_battery_gives_power",
    "check_wind_speed",
    "drive_force_limits",
    "start_temperature_c",
]

Array = NDArray[np.float64]

#: Names of the bounds, in the order of :class:`DriveForceLimits`'s ``binding`` codes.
BOUNDS = ("motor torque", "motor power", "battery", "traction", "motor speed")


@dataclass(frozen=True)
class DriveForceLimits:
    """The bounds on the force at the wheels at some speeds [N], and which one binds.

    Attributes
    ----------
    speed_mps : ndarray
        v [m/s].
    envelope_n, battery_n, traction_n : ndarray
        Each bound [N] (``inf`` where the battery cannot bind).
    max_n : ndarray
        F_max, the least of them [N].
    binding : ndarray of int
        Index into :data:`BOUNDS` of the binding bound at each speed (envelope split into its
        torque and power parts; "motor speed" beyond ω_max).
    """

    speed_mps: Array
    envelope_n: Array
    battery_n: Array
    traction_n: Array
    max_n: Array
    binding: NDArray[np.int64]

    def exceeded(self, force_n: ArrayLike, atol_n: float = 0.0
                 ) -> tuple[str, Array, NDArray[np.bool_]] | None:
        """The first of the driven tyres' grip and the battery's bound that a driving force
        [N] (> 0) exceeds somewhere (beyond 1e-9 of it, plus *atol_n* [N]): (its words, the
        bound [N], where), or None when it exceeds neither."""
        f = np.asarray(force_n, dtype=float)
        for name, bound in (("the driven tyres' grip", self.traction_n),
                            ("what the battery's power drives", self.battery_n)):
            bad = (f > 0.0) & (f > bound * (1.0 + 1e-9) + atol_n)
            if bad.any():
                return name, bound, bad
        return None

    def binding_names(self) -> list[str]:
        """The binding bound at each speed, as words."""
        return [BOUNDS[int(i)] for i in np.ravel(self.binding)]


class WheelForceBounds:
    """A vehicle's constants for the force bounds (computed once per study)."""

    def __init__(self, vehicle: Vehicle, wind_speed_mps: float) -> None:
        self.vehicle = vehicle
        dt, mot, bat = vehicle.drivetrain, vehicle.motor, vehicle.battery
        self.k_force = dt.gear_ratio * dt.gear_efficiency / vehicle.tires.wheel_radius_m
        self.w_per_v = dt.gear_ratio / vehicle.tires.wheel_radius_m
        self.wind = float(wind_speed_mps)
        self.params = resistance_params(vehicle)
        self.layout = drive_layout(vehicle)
        soc_points, volts = bat.ocv_curve
        ocv = float(open_circuit_voltage(bat.start_soc, soc_points, volts))
        r = bat.resistance_ohm
        self.ocv_v, self.resistance_ohm = ocv, r
        self.p_avail = min(bat.max_discharge_power_w, ocv * ocv / (4.0 * r) * (1 - 1e-9)
                           if r > 0 else math.inf)
        if bat.start_soc <= bat.soc_min:    # the window's bottom: no traction power (P_SOC = 0)
            self.p_avail = 0.0
        bt = vehicle.battery_thermal
        if bt.enabled:                       # a hot pack at the start is derated (f_h)
            self.p_avail *= float(hot_power_factor(start_temperature_c(vehicle),
                                                   bt.derate_start_c, bt.max_temperature_c))
        self.aux = vehicle.auxiliary.power_w
        # does the battery ever bind? (bus power along the envelope, on a fine speed grid)
        w = np.linspace(0.0, mot.max_speed_radps, 2001)
        t_env = max_motor_torque(w, mot.peak_torque_nm, mot.peak_power_w, mot.max_speed_radps)
        self.battery_binds = bool(np.any(self._bus(t_env, w) > self.p_avail))

    def _loss(self, torque: Array, w: Array) -> Array:
        mot = self.vehicle.motor
        emap = mot.efficiency_map
        if emap is None:
            lo = mot.effective_losses
            return motor_loss(torque, w, mot.peak_torque_nm, mot.peak_power_w,
                              mot.max_speed_radps, lo.copper_loss_w_per_nm, lo.iron_fraction,
                              lo.windage_fraction, lo.constant_loss_w_per_nm)
        return map_motor_loss(torque, w, np.asarray(emap.speed_rpm) * RPM_TO_RADPS,
                              emap.torque_nm, emap.efficiency, emap.generating_efficiency)

    def _bus(self, torque: Array, w: Array) -> Array:
        return torque * w + self._loss(torque, w) + self.aux

    def chemical_power_w(self, torque_nm: ArrayLike, speed_radps: ArrayLike) -> Array:
        r"""The battery's chemical power with the motor at a shaft torque and speed [W]: the bus
        power P = T·ω + P_loss(T, ω) + P_aux drawn at the starting OCV through the internal
        resistance (:func:`tractive.physics.powertrain.battery_current`),

        .. math:: P_{chem} = V_{oc}\,I,\qquad I = \frac{2P}{V_{oc} + \sqrt{V_{oc}^2 - 4RP}}
        """
        t = np.asarray(torque_nm, dtype=float)
        w = np.asarray(speed_radps, dtype=float)
        current, _ok = battery_current(self._bus(t, w), self.ocv_v, self.resistance_ohm)
        return self.ocv_v * current

    def battery_torque(self, w: Array, t_env: Array) -> Array:
        """The most torque in [0, T_max] within the battery's power [N·m]: in closed form for the
        loss model (:func:`battery_limited_torque`), by bisection for an efficiency map."""
        if not self.battery_binds:
            return np.full(np.shape(w), np.inf)
        mot = self.vehicle.motor
        if mot.efficiency_map is None:
            lo = mot.effective_losses
            return battery_limited_torque(w, t_env, self.p_avail - self.aux, mot.peak_torque_nm,
                                          mot.peak_power_w, mot.max_speed_radps,
                                          lo.copper_loss_w_per_nm, lo.iron_fraction,
                                          lo.windage_fraction, lo.constant_loss_w_per_nm)
        return self.battery_torque_bisection(w, t_env)

    def battery_torque_bisection(self, w: Array, t_env: Array) -> Array:
        """The most torque in [0, T_max] whose bus power stays within the battery's [N·m], by
        bisection on the bus power (60 halvings: to the rounding of T_max); any loss model."""
        lo, hi = np.zeros_like(t_env), np.array(t_env, dtype=float)
        ok = self._bus(hi, w) <= self.p_avail
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            inside = self._bus(mid, w) <= self.p_avail
            lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
        return np.where(ok, t_env, lo)

    def limits(self, v: ArrayLike, grade_rad: ArrayLike) -> DriveForceLimits:
        veh = self.vehicle
        mot = veh.motor
        v = np.asarray(v, dtype=float)
        w = self.w_per_v * v
        t_env = max_motor_torque(w, mot.peak_torque_nm, mot.peak_power_w, mot.max_speed_radps)
        env = t_env * self.k_force
        bat = self.battery_torque(w, t_env) * self.k_force
        res = resistive_forces(self.params, v, grade_rad, self.wind)
        trac = traction_limited_force(
            veh.tires.friction_coefficient, veh.mass_kg, veh.equivalent_mass_kg, self.layout,
            veh.body.cg_height_m, veh.body.wheelbase_m, res.total_n, grade_rad, res.aero_n,
            veh.environment.gravity_mps2, vehicle_driven_rotating_mass(veh))
        env, bat, trac = np.broadcast_arrays(env, bat, trac)
        fmax = np.minimum(np.minimum(env, bat), trac)
        power_part = w * mot.peak_torque_nm > mot.peak_power_w
        code = np.where(power_part, 1, 0)
        code = np.where(bat < env, 2, code)
        code = np.where(trac < np.minimum(env, bat), 3, code)
        code = np.where(np.broadcast_to(w > mot.max_speed_radps, code.shape), 4, code)
        return DriveForceLimits(np.broadcast_to(v, env.shape).astype(float), env, bat, trac,
                                fmax, code.astype(np.int64))

    def resistance(self, v: ArrayLike, grade_rad: ArrayLike) -> Array:
        return resistive_forces(self.params, v, grade_rad, self.wind).total_n


def battery_limited_torque(
    speed_radps: ArrayLike,
    max_torque_nm: ArrayLike,
    shaft_and_loss_power_w: ArrayLike,
    peak_torque_nm: ArrayLike,
    peak_power_w: ArrayLike,
    max_speed_radps: ArrayLike,
    copper_loss_w_per_nm: ArrayLike = COPPER_LOSS_W_PER_NM,
    iron_fraction: ArrayLike = IRON_FRACTION,
    windage_fraction: ArrayLike = WINDAGE_FRACTION,
    constant_loss_w_per_nm: ArrayLike = CONSTANT_LOSS_W_PER_NM,
) -> Array:
    r"""The most shaft torque in [0, T_max] whose shaft power and motor loss (the loss model of
    :func:`tractive.physics.powertrain.motor_loss`) stay within a power [N·m].

    With the loss model the bus power less the auxiliaries is quadratic in the torque,

    .. math::

        T\omega + k_c T^2 + k_i\omega + k_w\omega^3 + C \le P
        \quad\Rightarrow\quad
        T^* = rac{2q}{\omega + \sqrt{\omega^2 + 4 k_c q}},\qquad
        q = P - k_i\omega - k_w\omega^3 - C

    (the root of k_c T² + ωT − q = 0 written without cancellation), so
    T = min(T_max, max(T*, 0)): none when even the turning motor's idle loss exceeds P (q < 0),
    T_max where the envelope is within it. At a standstill with P ≥ 0 and a zero torque the
    motor loses nothing (it neither turns nor pulls).

    Parameters
    ----------
    speed_radps : array_like
        Shaft speed ω ≥ 0 [rad/s].
    max_torque_nm : array_like
        The envelope T_max at that speed [N·m].
    shaft_and_loss_power_w : array_like
        P: the battery's available power less the auxiliary load [W].
    peak_torque_nm, peak_power_w, max_speed_radps, copper_loss_w_per_nm, iron_fraction, \
windage_fraction, constant_loss_w_per_nm : array_like
        The motor's rating and loss parameters (:func:`tractive.physics.powertrain.motor_loss`).

    Returns
    -------
    ndarray
        T [N·m], 0 ≤ T ≤ T_max.

    Notes
    -----
    Source: the loss model of Larminie & Lowry, *Electric Vehicle Technology Explained*, 2nd ed.,
    §7.3.2, eq. 7.23, solved for the torque; tests/test_limits.py holds it to a bisection on the
    bus power.
    """
    w = np.abs(np.asarray(speed_radps, dtype=float))
    t_max = np.asarray(max_torque_nm, dtype=float)
    kc, ki, kw, c0 = loss_coefficients(peak_torque_nm, peak_power_w, max_speed_radps,
                                       copper_loss_w_per_nm, iron_fraction, windage_fraction,
                                       constant_loss_w_per_nm)
    q = np.asarray(shaft_and_loss_power_w, dtype=float) - (ki * w + kw * w**3 + c0)
    root = np.sqrt(np.maximum(w * w + 4.0 * kc * q, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        t_star = np.where(q > 0.0, 2.0 * q / (w + root), 0.0)
    # standing with no copper loss, any torque costs the same (q ≥ 0 of it: all of it fits)
    t_star = np.where((w == 0.0) & (kc == 0.0) & (q >= 0.0), np.inf, t_star)
    return np.minimum(t_max, np.maximum(t_star, 0.0))


def check_wind_speed(wind: float) -> float:
    require(isinstance(wind, (int, float)) and math.isfinite(wind) and abs(wind) <= 100,
            "wind_speed_mps", wind, "a finite wind speed within ±100 m/s")
    return float(wind)


def start_temperature_c(vehicle: Vehicle) -> float:
    """The pack's temperature at the start [°C]: ``battery_thermal.initial_temperature_c``, or
    the ambient temperature (a soak) when omitted."""
    bt = vehicle.battery_thermal
    return (vehicle.environment.ambient_temperature_c if bt.initial_temperature_c is None
            else bt.initial_temperature_c)


def check_battery_gives_power(vehicle: Vehicle) -> None:
    """Raise :class:`~tractive.errors.InputError` if the battery gives no traction power at the
    start: at the bottom of its SOC window (SOC ≤ SOC_min), or, with its temperature model on,
    a pack at its highest temperature (``battery_thermal.max_temperature_c``, derated to none):
    a run from there is none."""
    bat, bt = vehicle.battery, vehicle.battery_thermal
    if bat.start_soc <= bat.soc_min:
        raise InputError(
            f"battery: {vehicle.name!r} starts at SOC {bat.start_soc:.4g}, the bottom of its "
            f"window (soc_min = {bat.soc_min:.4g}): the battery gives no traction power there; "
            "expected a battery.initial_soc above soc_min")
    if bt.enabled and start_temperature_c(vehicle) >= bt.max_temperature_c:
        raise InputError(
            f"battery_thermal: {vehicle.name!r}'s pack starts at "
            f"{start_temperature_c(vehicle):.4g} °C, at or above its max_temperature_c = "
            f"{bt.max_temperature_c:g} °C: derated to no power; expected a cooler pack "
            "(battery_thermal.initial_temperature_c) or day")


def drive_force_limits(
    vehicle: Vehicle,
    speed_mps: ArrayLike,
    grade_rad: ArrayLike = 0.0,
    wind_speed_mps: float = 0.0,
) -> DriveForceLimits:
    r"""The bounds on the force at the wheels at full throttle (see the module notes) [N].

    Parameters
    ----------
    vehicle : Vehicle
    speed_mps : array_like
        v [m/s] ≥ 0.
    grade_rad : array_like, optional
        θ [rad].
    wind_speed_mps : float, optional
        Headwind [m/s] (it moves load through the drag, and enters F_res).

    Returns
    -------
    DriveForceLimits
    """
    return WheelForceBounds(vehicle, check_wind_speed(wind_speed_mps)).limits(speed_mps, grade_rad)
