r"""The car's limits on a constant-torque run that the motor's envelope does not give
(layer 3 of :mod:`tractive.studies.dynamics`, for :func:`~tractive.studies.dynamics.accelerate`).

- the speed limiter, ``drivetrain.max_vehicle_speed_kmh``: no drive beyond it
  (:func:`check_limiter`);
- a braking (negative) torque: the driven tyres' grip while braking, with the load the
  deceleration moves (:func:`tractive.studies.motion.braking_grip_n`), and the battery's charge
  limit on the electrical power the motor returns, its shaft power less its losses
  (:func:`tractive.studies.motion.regen_power_w`, :func:`tractive.studies.motion.charge_limit_w`)
  (:func:`check_braking`);
- the battery's energy: the run's chemical energy within the window above SOC_min
  (:func:`run_chemical_energy_j`, :func:`check_energy`).

Each raises :class:`~tractive.errors.InputError` saying what was asked, the limit, and where.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...errors import InputError, fmt
from ...physics.drivetrain import tractive_force_from_motor_torque
from ...physics.limits import WheelForceBounds, window_energy_j
from ...units import MPS_TO_KMH
from ...vehicle.params import Vehicle
from .constant_effort import ConstantEffort

__all__ = ["ENERGY_POINTS", "check_braking", "check_energy", "check_limiter",
           "run_chemical_energy_j"]

#: Samples of a run whose chemical energy is integrated, as the performance study's
#: (:func:`tractive.studies.performance.run_battery_energy_j`).
ENERGY_POINTS = 401

#: The load braking moves, in words, per ``drivetrain.drive``.
_MOVED = {"FWD": "the load braking moves onto the driven front axle included",
          "RWD": "the load braking moves off the driven rear axle taken away",
          "AWD": "every wheel driven"}


def _kmh(v_mps: float) -> str:
    return f"{v_mps * MPS_TO_KMH:.4g} km/h"


def check_limiter(vehicle: Vehicle, torque_nm: float, initial_mps: float,
                  target_mps: float) -> None:
    """Raise if a driving torque [N·m] > 0 is asked above the car's speed limiter
    (``drivetrain.max_vehicle_speed_kmh``, where it is below the motor's top speed, whose own
    limit is the envelope's) anywhere between the initial and the target speed [m/s]. The
    limiter gives no drive beyond it; braking and coasting from above it are not refused."""
    limiter = vehicle.drivetrain.max_vehicle_speed_kmh
    v_lim, top = vehicle.speed_limit_mps, max(initial_mps, target_mps)
    if (torque_nm <= 0.0 or limiter is None or v_lim >= vehicle.top_motor_speed_limited_mps
            or top <= v_lim * (1.0 + 1e-12)):
        return
    which = "target speed" if target_mps >= initial_mps else "initial speed"
    raise InputError(
        f"{which} {_kmh(top)}: above the car's speed limiter "
        f"(drivetrain.max_vehicle_speed_kmh = {fmt(limiter)} km/h), which gives no drive beyond "
        f"it; expected a speed at most {fmt(limiter)} km/h (the motor alone would allow "
        f"{_kmh(vehicle.top_motor_speed_limited_mps)})")


def check_braking(vehicle: Vehicle, torque_nm: float, lo_mps: float, top_mps: float,
                  grade_rad: float, descending: bool) -> None:
    r"""Raise if a constant braking torque T [N·m] < 0 asks more braking force at the wheels,
    B = −T·G/(η_g r), than the driven tyres' grip while braking gives, or returns more
    electrical power, −T·ω − P_loss(T, ω), than the battery's charge limit takes, at some speed
    in [lo_mps, top_mps] [m/s] (201 speeds; θ = *grade_rad* [rad]). *descending*: the run goes
    down from top_mps, so the first speed it fails at is the highest.

    The message gives the most braking torque held over the whole run: min B_max·η_g·r/G for the
    grip, by bisection on the torque for the charge limit.
    """
    if torque_nm >= 0.0:
        return
    from ..motion import braking_grip_n, charge_limit_w, regen_power_w

    dt, r = vehicle.drivetrain, vehicle.tires.wheel_radius_m
    v = np.linspace(lo_mps, top_mps, 201)
    order = np.arange(v.size)[::-1] if descending else np.arange(v.size)
    force = float(tractive_force_from_motor_torque(torque_nm, dt.gear_ratio, dt.gear_efficiency,
                                                   r))
    per_nm = force / torque_nm                   # braking force per N·m of braking torque [N]
    span = f"from {_kmh(top_mps)} down to {_kmh(lo_mps)}"
    grip = braking_grip_n(vehicle, v, grade_rad, vehicle.environment.wind_speed_mps)
    bad = -force > grip * (1.0 + 1e-9)
    if bad.any():
        i = order[np.argmax(bad[order])]
        raise InputError(
            f"motor torque {fmt(float(torque_nm))} N·m ({force:.4g} N at the wheels, braking): "
            f"beyond the driven tyres' grip while braking at {_kmh(float(v[i]))} "
            f"({float(grip[i]):.4g} N there, {_MOVED[dt.drive]}); at most "
            f"{float(grip.min()) / per_nm:.4g} N·m of braking can be held {span}")
    w = v * dt.gear_ratio / r
    limit = charge_limit_w(vehicle)
    regen = regen_power_w(vehicle, torque_nm, w)
    bad = regen > limit * (1.0 + 1e-9)
    if not bad.any():
        return
    i = order[np.argmax(bad[order])]
    lo_nm, hi_nm = 0.0, -float(torque_nm)       # the most braking torque within the limit
    for _ in range(60):
        mid = 0.5 * (lo_nm + hi_nm)
        if np.all(regen_power_w(vehicle, -mid, w) <= limit):
            lo_nm = mid
        else:
            hi_nm = mid
    raise InputError(
        f"motor torque {fmt(float(torque_nm))} N·m: regenerates {float(regen[i]) / 1e3:.4g} kW "
        f"at {_kmh(float(v[i]))} (shaft power {-float(torque_nm) * float(w[i]) / 1e3:.4g} kW "
        f"less the motor's losses), beyond the battery's charge limit of {limit / 1e3:.4g} kW "
        f"(battery.max_charge_power_w); at most {lo_nm:.4g} N·m of braking stays within it {span}")


def run_chemical_energy_j(vehicle: Vehicle, time_s: ArrayLike, speed_mps: ArrayLike,
                          torque_nm: ArrayLike) -> NDArray[np.float64]:
    r"""The chemical energy a run takes from the battery from its start to each sample [J],

    .. math:: E_{chem}(t) = \int_0^t P_{chem}(T_M, \omega_M)\,dt

    (trapezoid over the samples: t [s] increasing, v [m/s], T_M [N·m]), P_chem the battery's
    chemical power with the motor's losses, the auxiliaries and the battery's own loss, at the
    starting OCV (:meth:`tractive.physics.limits.WheelForceBounds.chemical_energy_j`).

    Returns
    -------
    ndarray
        E_chem [J] at each sample (0 at the first).
    """
    bounds = WheelForceBounds(vehicle, 0.0)     # the chemical power does not depend on the wind
    return bounds.chemical_energy_j(np.asarray(torque_nm, dtype=float),
                                    np.asarray(speed_mps, dtype=float) * bounds.w_per_v, time_s)


def check_energy(vehicle: Vehicle, motion: ConstantEffort, torque_nm: float, target_mps: float,
                 time_s: float) -> None:
    """Raise if a driving run (T_M [N·m] > 0 from v_0 to *target_mps* [m/s] in *time_s* [s])
    takes more chemical energy than the battery's window above SOC_min holds
    (:func:`run_chemical_energy_j` on :data:`ENERGY_POINTS` samples of the closed form, against
    :func:`tractive.physics.limits.window_energy_j`), saying where the window runs out."""
    if torque_nm <= 0.0:
        return

    t = np.linspace(0.0, time_s, ENERGY_POINTS)
    v = motion.speed(t)
    v[-1] = target_mps
    used = run_chemical_energy_j(vehicle, t, v, np.full(t.shape, float(torque_nm)))
    window = window_energy_j(vehicle)
    out = used > window * (1.0 + 1e-9)
    if not out.any():
        return
    i = int(np.argmax(out))                      # ≥ 1: used[0] = 0
    k = (window - used[i - 1]) / (used[i] - used[i - 1])   # the integral is linear in between
    bat = vehicle.battery
    raise InputError(
        f"motor torque {fmt(float(torque_nm))} N·m from {_kmh(motion.initial_mps)} to "
        f"{_kmh(target_mps)}: the run takes {float(used[-1]) / 1e3:.4g} kJ of chemical energy "
        f"from the battery (shaft power, motor losses, auxiliaries and the battery's own loss), "
        f"more than the {window / 1e3:.4g} kJ its window holds from SOC {bat.start_soc:.4g} down "
        f"to soc_min {bat.soc_min:.4g}; it runs out at t = {t[i - 1] + k * (t[i] - t[i - 1]):.4g} "
        f"s, {_kmh(float(v[i - 1] + k * (v[i] - v[i - 1])))}")
