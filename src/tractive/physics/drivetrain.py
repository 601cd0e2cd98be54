r"""The drivetrain relations of the lecture, as pure vectorized functions.

A single fixed gear of ratio G and efficiency η_g links the motor to the driven wheels of radius r
(lecture 12, "Dynamic Equation: Vehicle Propulsion System"):

.. math::

    \omega_W = \frac{v}{r},\quad T_W = F_{TE}\,r,\quad \omega_M = G\,\omega_W,\quad
    T_M = \frac{T_W}{G\,\eta_g},\quad J_{axle} = \frac{G^2}{\eta_g} J_M

All functions are SI in, SI out, and broadcast over numpy arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .values import as_float

__all__ = [
    "TOP_SPEED_ROUNDING",
    "clip_motor_torque",
    "equivalent_mass",
    "max_motor_torque",
    "motor_speed",
    "motor_torque_from_tractive_force",
    "motor_torque_from_wheel_torque",
    "reflected_inertia",
    "tractive_force_from_motor_torque",
    "wheel_speed",
    "wheel_torque",
    "wheel_torque_from_motor_torque",
]

#: ω_max counts to within this share (the rounding of ω = v·G/r at the top speed: a car held at
#: exactly its top speed still has its torque; the engine's kernels use the same 1e-12, SLACK)
TOP_SPEED_ROUNDING = 1e-12

Array = NDArray[np.float64]


def wheel_speed(speed_mps: ArrayLike, wheel_radius_m: ArrayLike) -> Array:
    r"""Angular speed of the wheels ω_W = v/r [rad/s]."""
    return as_float(speed_mps) / as_float(wheel_radius_m)


def wheel_torque(tractive_force_n: ArrayLike, wheel_radius_m: ArrayLike) -> Array:
    r"""Torque at the driven axle T_W = F_TE·r [N·m]."""
    return as_float(tractive_force_n) * as_float(wheel_radius_m)


def motor_speed(wheel_speed_radps: ArrayLike, gear_ratio: ArrayLike) -> Array:
    r"""Angular speed of the motor shaft ω_M = G·ω_W [rad/s]."""
    return as_float(wheel_speed_radps) * as_float(gear_ratio)


def motor_torque_from_wheel_torque(
    wheel_torque_nm: ArrayLike, gear_ratio: ArrayLike, gear_efficiency: ArrayLike
) -> Array:
    r"""Motor torque needed for (or produced by) a wheel torque [N·m].

    The gear loss is on the right side of the power flow (lecture 12, "Using Power Balance",
    T_M ω_M = T_W ω_W / η_g when driving):

    .. math::

        T_M = \begin{cases}
              T_W / (G\,\eta_g) & T_W \ge 0 \text{ (the motor drives the wheels)}\\
              T_W\,\eta_g / G   & T_W < 0 \text{ (the wheels drive the motor)}
              \end{cases}
    """
    t = as_float(wheel_torque_nm)
    g = as_float(gear_ratio)
    eta = as_float(gear_efficiency)
    return np.where(t >= 0.0, t / (g * eta), t * eta / g)


def wheel_torque_from_motor_torque(
    motor_torque_nm: ArrayLike, gear_ratio: ArrayLike, gear_efficiency: ArrayLike
) -> Array:
    r"""Wheel torque delivered by (or absorbed through) a motor torque [N·m].

    The inverse of :func:`motor_torque_from_wheel_torque`:
    T_W = G·η_g·T_M when motoring (T_M ≥ 0), G·T_M/η_g when generating.
    """
    t = as_float(motor_torque_nm)
    g = as_float(gear_ratio)
    eta = as_float(gear_efficiency)
    return np.where(t >= 0.0, t * g * eta, t * g / eta)


def reflected_inertia(
    motor_inertia_kgm2: ArrayLike, gear_ratio: ArrayLike, gear_efficiency: ArrayLike
) -> Array:
    r"""Motor inertia seen at the driven axle [kg·m²].

    .. math:: J_{axle} = \frac{G^2}{\eta_g} J_M

    (lecture 12, "Using energy balance": ½J_Mω_M² = ½J_axleω_axle², with the gear loss carried by
    the motor).
    """
    g = as_float(gear_ratio)
    return g * g * as_float(motor_inertia_kgm2) / as_float(gear_efficiency)


def equivalent_mass(
    mass_kg: ArrayLike,
    wheel_radius_m: ArrayLike,
    wheel_inertia_kgm2: ArrayLike = 0.0,
    motor_inertia_kgm2: ArrayLike = 0.0,
    gear_ratio: ArrayLike = 1.0,
    gear_efficiency: ArrayLike = 1.0,
) -> Array:
    r"""Mass plus the rotating inertias reflected to the road [kg].

    .. math:: m_{eq} = m + \frac{J_{wheels} + G^2 J_M/\eta_g}{r^2}

    the denominator of the lecture's dynamic equation (its m + G²J_m/(η_g r²), with the wheels'
    own inertia added).
    """
    r = as_float(wheel_radius_m)
    j = as_float(wheel_inertia_kgm2) + reflected_inertia(
        motor_inertia_kgm2, gear_ratio, gear_efficiency
    )
    return as_float(mass_kg) + j / (r * r)


def tractive_force_from_motor_torque(
    motor_torque_nm: ArrayLike,
    gear_ratio: ArrayLike,
    gear_efficiency: ArrayLike,
    wheel_radius_m: ArrayLike,
) -> Array:
    r"""Tractive force at the road from a motor torque, F_TE = T_W/r [N].

    .. math::

        F_{TE} = \begin{cases} \dfrac{G\,\eta_g}{r} T_M & T_M \ge 0 \text{ (motoring)}\\[1ex]
                               \dfrac{G}{\eta_g\,r} T_M & T_M < 0 \text{ (generating)}
                 \end{cases}

    (lecture 12, "Dynamic Equation": the term (G/r)·η_g·T_M of the dynamic equation).
    """
    return wheel_torque_from_motor_torque(motor_torque_nm, gear_ratio, gear_efficiency) / (
        as_float(wheel_radius_m)
    )


def motor_torque_from_tractive_force(
    tractive_force_n: ArrayLike,
    gear_ratio: ArrayLike,
    gear_efficiency: ArrayLike,
    wheel_radius_m: ArrayLike,
) -> Array:
    r"""Motor torque for a tractive force at the road [N·m]: T_M = F_TE·r/(G·η_g) when driving,
    F_TE·r·η_g/G when the wheels drive the motor (inverse of
    :func:`tractive_force_from_motor_torque`)."""
    return motor_torque_from_wheel_torque(
        wheel_torque(tractive_force_n, wheel_radius_m), gear_ratio, gear_efficiency
    )


def max_motor_torque(
    motor_speed_radps: ArrayLike,
    peak_torque_nm: ArrayLike,
    peak_power_w: ArrayLike,
    max_speed_radps: ArrayLike,
) -> Array:
    r"""The motor's torque–speed envelope: the most torque it can give at a shaft speed [N·m].

    .. math::

        T_{max}(\omega) = \begin{cases}
            \min\left(T_{peak},\ P_{peak}/\lvert\omega\rvert\right) &
                \lvert\omega\rvert \le \omega_{max}\\
            0 & \lvert\omega\rvert > \omega_{max}\ (\text{to within } 10^{-12})
        \end{cases}

    constant torque up to the base speed ω_b = P_peak/T_peak, constant power above it, nothing
    beyond the maximum speed (docs/interface.md, ``[motor]``). The same magnitude bounds motoring
    (T > 0) and generating (T < 0): the allowed torques are −T_max ≤ T ≤ T_max.

    Parameters
    ----------
    motor_speed_radps : array_like
        Shaft speed ω [rad/s]; its sign does not matter.
    peak_torque_nm : array_like
        T_peak [N·m].
    peak_power_w : array_like
        P_peak [W].
    max_speed_radps : array_like
        ω_max [rad/s].

    Returns
    -------
    ndarray
        T_max(ω) ≥ 0 [N·m].
    """
    w = np.abs(as_float(motor_speed_radps))
    t_peak = as_float(peak_torque_nm)
    p_peak = as_float(peak_power_w)
    with np.errstate(divide="ignore", over="ignore"):
        power_limited = np.where(w > 0.0, p_peak / np.where(w > 0.0, w, 1.0), np.inf)
    limit = np.minimum(t_peak, power_limited)
    return np.where(w <= as_float(max_speed_radps) * (1.0 + TOP_SPEED_ROUNDING), limit, 0.0)



def clip_motor_torque(
    motor_torque_nm: ArrayLike,
    motor_speed_radps: ArrayLike,
    peak_torque_nm: ArrayLike,
    peak_power_w: ArrayLike,
    max_speed_radps: ArrayLike,
) -> Array:
    r"""A requested motor torque limited to the envelope, −T_max(ω) ≤ T ≤ T_max(ω) [N·m]
    (see :func:`max_motor_torque`)."""
    limit = max_motor_torque(motor_speed_radps, peak_torque_nm, peak_power_w, max_speed_radps)
    return np.clip(as_float(motor_torque_nm), -limit, limit)
