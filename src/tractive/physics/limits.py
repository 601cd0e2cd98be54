r"""The bounds on the force at the wheels at full throttle, and which one binds.

The most force the wheels can give at a speed v on a grade θ is the least of three bounds:

.. math::

    F_{max}(v, \theta) = \min\Big(\frac{G\eta_g}{r}T_{max}(\omega_M),\
        \frac{G\eta_g}{r}T_{bat}(\omega_M),\ F_{trac}(v, \theta)\Big),\qquad
        \omega_M = \frac{G}{r}v

- the envelope T_max(ω) = min(T_peak, P_peak/ω) up to ω_max
  (:func:`tractive.physics.drivetrain.max_motor_torque`);
- the battery: the most torque whose bus power T·ω + P_loss(T, ω) + P_aux stays within the
  discharge limit and the maximum power transfer V_oc²/4R (at the starting SOC, and with the
  battery's temperature model on R = R(T₀) at the pack's starting temperature T₀ and a hot pack's
  derating f_h(T₀), as the cycle engine takes them at its first step; none at all at the bottom
  of the SOC window, SOC ≤ SOC_min, or of the window a cold pack leaves, SOC ≤ SOC_lo(T₀));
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
from .climate import capacity_factor, hot_power_factor, resistance_factor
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
    ocv_integral,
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
    "first_root",
    "start_resistance_ohm",
    "start_temperature_c",
    "start_window_bottom_soc",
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


def vehicle_motor_loss_w(vehicle: Vehicle, torque_nm: ArrayLike,
                         speed_radps: ArrayLike) -> Array:
    """The loss of *vehicle*'s motor and inverter at a shaft torque T [N·m] and speed ω [rad/s]
    [W]: its efficiency map where it has one
    (:func:`tractive.physics.powertrain.map_motor_loss`), else its loss model
    (:func:`tractive.physics.powertrain.motor_loss`, with the type's and a second drive unit's
    effective coefficients)."""
    mot = vehicle.motor
    emap = mot.efficiency_map
    if emap is None:
        lo = mot.effective_losses
        return motor_loss(torque_nm, speed_radps, mot.peak_torque_nm, mot.peak_power_w,
                          mot.max_speed_radps, lo.copper_loss_w_per_nm, lo.iron_fraction,
                          lo.windage_fraction, lo.constant_loss_w_per_nm)
    return map_motor_loss(torque_nm, speed_radps, np.asarray(emap.speed_rpm) * RPM_TO_RADPS,
                          emap.torque_nm, emap.efficiency, emap.generating_efficiency)


class WheelForceBounds:
    r"""A vehicle's constants for the force bounds (computed once per study).

    The battery is taken at its starting SOC and, with its temperature model on
    (``battery_thermal.enabled``), at the pack's starting temperature T₀
    (:func:`start_temperature_c`), as the cycle engine takes it at its first step
    (:mod:`tractive.physics.climate`):

    .. math::

        R(T_0) = R_{ref}\,\exp\!\Big[\frac{E_R}{\mathcal R}\Big(\frac1{T_0} -
        \frac1{T_{ref}}\Big)\Big],\qquad
        P_{avail} = f_h(T_0)\,\min\Big(P_{dis,max},\ \frac{V_{oc}^2}{4R}\Big)

    (:func:`~tractive.physics.climate.resistance_factor`,
    :func:`~tractive.physics.climate.hot_power_factor`), and none where the SOC is at the bottom
    of its window, SOC ≤ SOC_min, or of the window the cold leaves,
    SOC ≤ SOC_lo = SOC_max − (SOC_max − SOC_min)·f_Q(T₀)
    (:func:`~tractive.physics.climate.capacity_factor`).

    Attributes
    ----------
    ocv_v : float
        V_oc at the starting SOC [V].
    resistance_ohm : float
        R at the pack's starting temperature [Ω] (R_ref with the temperature model off).
    p_avail : float
        The most bus power the battery gives at the start [W] (``inf`` when nothing limits it).
    """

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
        r = start_resistance_ohm(vehicle)   # R(T₀) with the temperature model on
        self.ocv_v, self.resistance_ohm = ocv, r
        self.p_avail = min(bat.max_discharge_power_w, ocv * ocv / (4.0 * r) * (1 - 1e-9)
                           if r > 0 else math.inf)
        if bat.start_soc <= start_window_bottom_soc(vehicle):   # no traction power (P_SOC = 0)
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
        return vehicle_motor_loss_w(self.vehicle, torque, w)

    def _bus(self, torque: Array, w: Array) -> Array:
        return torque * w + self._loss(torque, w) + self.aux

    def chemical_power_w(self, torque_nm: ArrayLike, speed_radps: ArrayLike) -> Array:
        r"""The battery's chemical power with the motor at a shaft torque and speed [W]: the bus
        power P = T·ω + P_loss(T, ω) + P_aux drawn at the starting OCV through the internal
        resistance R (:attr:`resistance_ohm`: at the pack's starting temperature with the
        temperature model on; :func:`tractive.physics.powertrain.battery_current`),

        .. math:: P_{chem} = V_{oc}\,I,\qquad I = \frac{2P}{V_{oc} + \sqrt{V_{oc}^2 - 4RP}}
        """
        t = np.asarray(torque_nm, dtype=float)
        w = np.asarray(speed_radps, dtype=float)
        current, _ok = battery_current(self._bus(t, w), self.ocv_v, self.resistance_ohm)
        return self.ocv_v * current

    def chemical_energy_j(self, torque_nm: ArrayLike, speed_radps: ArrayLike,
                          time_s: ArrayLike) -> Array:
        r"""The chemical energy a run's samples take from the battery, from its first sample to
        each [J]: E_k = ∫₀^{t_k} P_chem dt by the trapezoid (:meth:`chemical_power_w`)."""
        power = self.chemical_power_w(torque_nm, speed_radps)
        steps = 0.5 * (power[1:] + power[:-1]) * np.diff(np.asarray(time_s, dtype=float))
        return np.concatenate(([0.0], np.cumsum(steps)))

    def most_chemical_energy_j(self, duration_s: float) -> float:
        r"""An upper bound on the chemical energy a full-throttle run of *duration_s* takes [J].

        The chemical power V_oc·I of a bus power P within V_oc²/4R is at most 2P
        (I = 2P/(V_oc + √(V_oc² − 4RP)) ≤ 2P/V_oc), and P at most the battery's power and the bus
        power along the motor's envelope (its largest value on 2001 speeds, 1 % added for what
        lies between them): E ≤ 2·min(P_avail, 1.01·max P_bus,env)·t.
        """
        mot = self.vehicle.motor
        w = np.linspace(0.0, mot.max_speed_radps, 2001)
        t_env = max_motor_torque(w, mot.peak_torque_nm, mot.peak_power_w, mot.max_speed_radps)
        bus = 1.01 * float(np.max(self._bus(t_env, w)))
        return 2.0 * min(self.p_avail, bus) * duration_s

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

    def top_speed(self, grade_rad: float) -> tuple[float, str]:
        """The top speed the force bounds allow on a grade [m/s], and its bound: the first speed
        where F_max(v, θ) = F_res(v, θ) (:func:`first_root`), else the speed limit v_lim
        (``Vehicle.speed_limit_mps``: "speed limiter" where the electronic limit is below the
        motor's, else "motor speed"); 0 and "cannot move off" where F_max(0) ≤ F_res(0)."""
        vehicle, theta = self.vehicle, grade_rad
        v_max = vehicle.speed_limit_mps
        at_limit = ("speed limiter" if v_max < vehicle.top_motor_speed_limited_mps
                    else "motor speed")

        def surplus(v):
            return self.limits(v, theta).max_n - self.resistance(v, theta)

        if surplus(0.0) <= 0.0:
            return 0.0, "cannot move off"
        root = first_root(surplus, 0.0, v_max * (1 - 1e-12))
        if root is None:
            return v_max, at_limit
        return root, BOUNDS[int(self.limits(root, theta).binding)]


def first_root(fun, lo: float, hi: float, n: int = 400) -> float | None:
    """The first sign change of *fun* from positive to non-positive on [lo, hi] (an n-point grid),
    refined by brentq; *lo* where it is not positive there, None where it never changes sign.

    *fun* is vectorized: the n grid points are evaluated in one call, the refinement on scalars.
    """
    from scipy.optimize import brentq

    xs = np.linspace(lo, hi, n)
    ys = np.broadcast_to(np.asarray(fun(xs), dtype=float), xs.shape)
    bad = np.flatnonzero(ys <= 0.0)
    if bad.size == 0:
        return None
    k = int(bad[0])
    if k == 0:
        return lo
    return float(brentq(lambda x: float(fun(x)), xs[k - 1], xs[k], xtol=1e-12,
                        rtol=4 * np.finfo(float).eps))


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


def start_resistance_ohm(vehicle: Vehicle) -> float:
    r"""The battery's internal resistance at the start of a run [Ω]: R_ref with its temperature
    model off, else at the pack's starting temperature T₀ (:func:`start_temperature_c`),
    R(T₀) = R_ref·exp[E_R/𝓡·(1/T₀ − 1/T_ref)]
    (:func:`tractive.physics.climate.resistance_factor`, as the cycle engine's first step)."""
    bat, bt = vehicle.battery, vehicle.battery_thermal
    r = bat.resistance_ohm
    if not bt.enabled:
        return r
    return r * float(resistance_factor(start_temperature_c(vehicle),
                                       bt.resistance_activation_energy_j_per_mol,
                                       bt.reference_temperature_c))


def start_window_bottom_soc(vehicle: Vehicle) -> float:
    r"""The bottom of the SOC window at the start of a run [-]: SOC_min, or with the battery's
    temperature model on the bottom the cold raises it to at the pack's starting temperature T₀,

    .. math:: SOC_{lo} = SOC_{max} - (SOC_{max} - SOC_{min})\,f_Q(T_0)

    (:func:`tractive.physics.climate.capacity_factor`; SOC_min exactly when f_Q = 1), as the
    cycle engine takes it at its first step."""
    bat, bt = vehicle.battery, vehicle.battery_thermal
    if not bt.enabled:
        return bat.soc_min
    f_q = float(capacity_factor(start_temperature_c(vehicle),
                                bt.capacity_activation_energy_j_per_mol,
                                bt.reference_temperature_c))
    return bat.soc_min if f_q >= 1.0 else bat.soc_max - (bat.soc_max - bat.soc_min) * f_q


def usable_energy_at_start_j(vehicle: Vehicle, soc_start: float | None = None) -> float:
    r"""The energy the battery gives from *soc_start* down to the bottom of its usable window,
    the window as the pack's starting temperature leaves it [J] (at open-circuit voltage).

    With the battery's temperature model off the window is [SOC_min, SOC_max]. With it on the pack
    starts at :func:`start_temperature_c` T₀, and the cold shrinks the window from below to the
    share f_Q(T₀) of its width (:func:`start_window_bottom_soc`), as the engine does at each step:

    .. math::

        E = E_{usable}\,\frac{\int_{SOC_{lo}}^{SOC_{start}} V_{oc}\,ds}
                              {\int_{SOC_{min}}^{SOC_{max}} V_{oc}\,ds}

    From SOC_max this is E_usable for a warm pack and, as the OCV never falls with SOC and the cut
    is at the curve's low end, between f_Q·E_usable and E_usable for a cold one (the lecture car
    soaked at −20 °C: f_Q = 0.9017, E = 0.9102 × 50 kWh = 45.51 kWh). The pack's warming over a
    run (its own R·I² losses) is not counted.

    Parameters
    ----------
    vehicle : Vehicle
    soc_start : float, optional
        SOC the energy is counted from [-] (soc_max when omitted); none below SOC_lo.

    Returns
    -------
    float
        The energy [J], 0 to E_usable.
    """
    b = vehicle.battery
    top = b.soc_max if soc_start is None else soc_start
    low = start_window_bottom_soc(vehicle)          # (a warm pack's window exactly)
    if top <= low:
        return 0.0
    if low == b.soc_min and top == b.soc_max:
        return b.usable_energy_j
    soc_pts, volts = b.ocv_curve
    whole = ocv_integral(b.soc_min, b.soc_max, soc_pts, volts)
    return b.usable_energy_j * ocv_integral(low, top, soc_pts, volts) / whole


def window_energy_j(vehicle: Vehicle) -> float:
    """The chemical energy the battery can still give from its starting SOC [J]
    (:func:`usable_energy_at_start_j` from ``battery.start_soc``): what a run may take."""
    return usable_energy_at_start_j(vehicle, vehicle.battery.start_soc)


def check_battery_gives_power(vehicle: Vehicle) -> None:
    """Raise :class:`~tractive.errors.InputError` if the battery gives no traction power at the
    start: at the bottom of its SOC window (SOC ≤ SOC_min), or, with its temperature model on,
    at the bottom of the window a cold pack leaves (SOC ≤ SOC_lo, :func:`start_window_bottom_soc`)
    or a pack at its highest temperature (``battery_thermal.max_temperature_c``, derated to none):
    a run from there is none."""
    bat, bt = vehicle.battery, vehicle.battery_thermal
    if bat.start_soc <= bat.soc_min:
        raise InputError(
            f"battery: {vehicle.name!r} starts at SOC {bat.start_soc:.4g}, the bottom of its "
            f"window (soc_min = {bat.soc_min:.4g}): the battery gives no traction power there; "
            "expected a battery.initial_soc above soc_min")
    low = start_window_bottom_soc(vehicle)
    if bat.start_soc <= low:
        raise InputError(
            f"battery: {vehicle.name!r} starts at SOC {bat.start_soc:.4g}, at or below the "
            f"bottom of the window its pack leaves at {start_temperature_c(vehicle):.4g} °C "
            f"(SOC {low:.4g}: the cold's capacity factor): the battery gives no traction power "
            "there; expected a higher battery.initial_soc or a warmer pack")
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
