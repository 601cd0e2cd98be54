r"""The terms of the tractive effort, as pure vectorized functions.

The lecture (NPTEL *Electric Vehicles Part 1*, lecture 12) writes the total tractive effort as

.. math::

    F_{TE} = F_{RR} + F_G + F_{AD} + F_{LA} + F_{AA}
           = \mu_{rr} m g \cos\theta + m g \sin\theta
             + \tfrac12 \rho C_D A (v + v_{air})^2 + \left(m + \frac{J}{r^2}\right)\frac{dv}{dt}

Each term is one function here. All take and return SI values (N, W, m/s, rad, kg) and broadcast
over numpy arrays, so one call evaluates many speeds, time steps or vehicles at once. Signs: a
positive force opposes forward motion (it is what the powertrain must supply); a negative grade
angle is downhill; a positive wind speed is a headwind; a negative vehicle speed is reversing.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..units import (
    DRY_AIR_GAS_CONSTANT_J_PER_KGK,
    ISA_LAPSE_RATE_K_PER_M,
    ISA_SEA_LEVEL_PRESSURE_PA,
    ISA_SEA_LEVEL_TEMPERATURE_K,
    LECTURE_AIR_DENSITY_KG_PER_M3,
    LECTURE_GRAVITY_MPS2,
    STANDARD_GRAVITY_MPS2,
)
from .values import as_float

__all__ = [
    "aerodynamic_drag_force",
    "air_density",
    "grade_angle_from_degrees",
    "grade_angle_from_percent",
    "grade_angle_from_rise_run",
    "grade_force",
    "grade_percent_from_angle",
    "linear_acceleration_force",
    "motion_direction",
    "power",
    "pressure_at_altitude",
    "road_load_force",
    "rolling_resistance_force",
    "rotational_acceleration_force",
]

Array = NDArray[np.float64]


def motion_direction(speed_mps: ArrayLike) -> Array:
    """Direction of motion: −1 when reversing, +1 otherwise (standstill counts as forward).

    Rolling resistance and the constant coastdown term act against this direction.
    """
    return np.where(as_float(speed_mps) < 0.0, -1.0, 1.0)


def rolling_resistance_force(
    mass_kg: ArrayLike,
    rolling_resistance_coefficient: ArrayLike,
    grade_rad: ArrayLike = 0.0,
    gravity_mps2: ArrayLike = LECTURE_GRAVITY_MPS2,
    speed_mps: ArrayLike = 0.0,
) -> Array:
    r"""Rolling resistance force F_RR [N].

    .. math:: F_{RR} = \operatorname{sgn}(v)\,\mu_{rr}\, m\, g \cos\theta

    (lecture 12, "Tractive Effort"). It acts against the motion: positive when driving forward or
    at standstill, negative when reversing.

    Parameters
    ----------
    mass_kg : array_like
        Vehicle mass m [kg].
    rolling_resistance_coefficient : array_like
        μ_rr [-].
    grade_rad : array_like, optional
        Road angle θ [rad], positive uphill.
    gravity_mps2 : array_like, optional
        g [m/s²]; the lecture's 9.81 by default.
    speed_mps : array_like, optional
        Vehicle speed v [m/s]; only its sign matters.

    Returns
    -------
    ndarray
        F_RR [N].
    """
    m = as_float(mass_kg)
    return (
        motion_direction(speed_mps)
        * as_float(rolling_resistance_coefficient)
        * m
        * as_float(gravity_mps2)
        * np.cos(as_float(grade_rad))
    )


def road_load_force(
    speed_mps: ArrayLike,
    a_n: ArrayLike,
    b_n_per_mps: ArrayLike = 0.0,
    c_n_per_mps2: ArrayLike = 0.0,
    wind_speed_mps: ArrayLike = 0.0,
    grade_rad: ArrayLike = 0.0,
) -> tuple[Array, Array]:
    r"""Road load from coastdown coefficients, split into its rolling and aerodynamic parts [N].

    .. math::

        F_{rolling} &= \operatorname{sgn}(v)\,a\cos\theta + b\,v \\
        F_{aero}    &= c\,(v + v_{wind})\,\lvert v + v_{wind}\rvert

    This is the form regulators publish (SAE J2263/J1263 coastdown, the EPA Test Car List's
    target coefficients A, B, C). The constant term scales with the normal load (cos θ) like
    rolling resistance; the quadratic term sees the air speed, as aerodynamic drag does.

    Parameters
    ----------
    speed_mps : array_like
        Vehicle speed v [m/s].
    a_n, b_n_per_mps, c_n_per_mps2 : array_like
        Coefficients a [N], b [N/(m/s)], c [N/(m/s)²].
    wind_speed_mps : array_like, optional
        Headwind [m/s] (positive opposes the motion).
    grade_rad : array_like, optional
        Road angle θ [rad].

    Returns
    -------
    (ndarray, ndarray)
        The rolling part and the aerodynamic part [N].
    """
    v = as_float(speed_mps)
    air = v + as_float(wind_speed_mps)
    rolling = motion_direction(v) * as_float(a_n) * np.cos(
        as_float(grade_rad)
    ) + as_float(b_n_per_mps) * v
    aero = as_float(c_n_per_mps2) * air * np.abs(air)
    return rolling, aero


def grade_force(
    mass_kg: ArrayLike,
    grade_rad: ArrayLike,
    gravity_mps2: ArrayLike = LECTURE_GRAVITY_MPS2,
) -> Array:
    r"""Grade (hill-climbing) force F_G [N].

    .. math:: F_G = m\,g\sin\theta

    (lecture 12). Negative downhill, where gravity pushes the car forward.

    Parameters
    ----------
    mass_kg : array_like
        m [kg].
    grade_rad : array_like
        θ [rad], positive uphill.
    gravity_mps2 : array_like, optional
        g [m/s²].

    Returns
    -------
    ndarray
        F_G [N].
    """
    return (
        as_float(mass_kg)
        * as_float(gravity_mps2)
        * np.sin(as_float(grade_rad))
    )


def aerodynamic_drag_force(
    speed_mps: ArrayLike,
    drag_coefficient: ArrayLike,
    frontal_area_m2: ArrayLike,
    air_density_kg_per_m3: ArrayLike = LECTURE_AIR_DENSITY_KG_PER_M3,
    wind_speed_mps: ArrayLike = 0.0,
) -> Array:
    r"""Aerodynamic drag force F_AD [N].

    .. math:: F_{AD} = \tfrac12\,\rho\,C_D\,A\,(v + v_{wind})\,\lvert v + v_{wind}\rvert

    The lecture writes ½ρC_DA(v + v_air)²; the product with the absolute value keeps the sign
    right when a tailwind is faster than the car (the air then pushes it: F_AD < 0) and when
    reversing.

    Parameters
    ----------
    speed_mps : array_like
        Vehicle speed over the ground v [m/s].
    drag_coefficient : array_like
        C_D [-].
    frontal_area_m2 : array_like
        A [m²].
    air_density_kg_per_m3 : array_like, optional
        ρ [kg/m³]; the lecture's 1.25 by default.
    wind_speed_mps : array_like, optional
        Headwind v_wind [m/s]: positive opposes the motion, negative is a tailwind.

    Returns
    -------
    ndarray
        F_AD [N].
    """
    air = as_float(speed_mps) + as_float(wind_speed_mps)
    return (
        0.5
        * as_float(air_density_kg_per_m3)
        * as_float(drag_coefficient)
        * as_float(frontal_area_m2)
        * air
        * np.abs(air)
    )


def linear_acceleration_force(mass_kg: ArrayLike, acceleration_mps2: ArrayLike) -> Array:
    r"""Force to accelerate the vehicle's mass F_LA [N].

    .. math:: F_{LA} = m\,\frac{dv}{dt}

    Parameters
    ----------
    mass_kg : array_like
        m [kg].
    acceleration_mps2 : array_like
        dv/dt [m/s²].

    Returns
    -------
    ndarray
        F_LA [N].
    """
    return as_float(mass_kg) * as_float(acceleration_mps2)


def rotational_acceleration_force(
    inertia_kgm2: ArrayLike, wheel_radius_m: ArrayLike, acceleration_mps2: ArrayLike
) -> Array:
    r"""Force to spin up the rotating parts F_AA [N].

    .. math:: F_{AA} = \frac{J}{r^2}\,\frac{dv}{dt}

    with J the inertia of everything that turns, seen at the wheel axle (wheels plus the motor
    reflected through the gear, J = J_wheels + G²J_M/η_g; see
    :func:`tractive.physics.drivetrain.reflected_inertia`).

    Parameters
    ----------
    inertia_kgm2 : array_like
        J at the axle [kg·m²].
    wheel_radius_m : array_like
        r [m].
    acceleration_mps2 : array_like
        dv/dt [m/s²].

    Returns
    -------
    ndarray
        F_AA [N].
    """
    r = as_float(wheel_radius_m)
    a = as_float(acceleration_mps2)
    return as_float(inertia_kgm2) / (r * r) * a


def power(force_n: ArrayLike, speed_mps: ArrayLike) -> Array:
    r"""Power of a force at a speed, P = F·v [W] (the lecture's P_RR, P_G, P_AD, P_TE)."""
    return as_float(force_n) * as_float(speed_mps)


# --- grade helpers -----------------------------------------------------------------------------


def grade_angle_from_degrees(grade_deg: ArrayLike) -> Array:
    """Road angle θ [rad] from degrees."""
    return np.deg2rad(as_float(grade_deg))


def grade_angle_from_percent(grade_percent: ArrayLike) -> Array:
    r"""Road angle θ [rad] from a grade in percent: θ = atan(p/100)."""
    return np.arctan(as_float(grade_percent) / 100.0)


def grade_angle_from_rise_run(rise_over_run: ArrayLike) -> Array:
    r"""Road angle θ [rad] from rise over run (a fraction, as cycle files give it): θ = atan(g)."""
    return np.arctan(as_float(rise_over_run))


def grade_percent_from_angle(grade_rad: ArrayLike) -> Array:
    r"""Grade in percent, 100·tan θ, from the road angle θ [rad]."""
    return 100.0 * np.tan(as_float(grade_rad))


# --- air ---------------------------------------------------------------------------------------


def pressure_at_altitude(altitude_m: ArrayLike) -> Array:
    r"""Static pressure of the ISA troposphere at a geopotential altitude [Pa].

    .. math:: p = p_0\left(1 - \frac{L h}{T_0}\right)^{g_0/(R L)}

    with p₀ = 101 325 Pa, T₀ = 288.15 K, L = 0.0065 K/m (ICAO Standard Atmosphere, Doc 7488),
    valid below 11 km.
    """
    h = as_float(altitude_m)
    exponent = STANDARD_GRAVITY_MPS2 / (DRY_AIR_GAS_CONSTANT_J_PER_KGK * ISA_LAPSE_RATE_K_PER_M)
    return ISA_SEA_LEVEL_PRESSURE_PA * (
        1.0 - ISA_LAPSE_RATE_K_PER_M * h / ISA_SEA_LEVEL_TEMPERATURE_K
    ) ** exponent


def air_density(
    temperature_k: ArrayLike = ISA_SEA_LEVEL_TEMPERATURE_K,
    pressure_pa: ArrayLike | None = None,
    altitude_m: ArrayLike = 0.0,
) -> Array:
    r"""Density of dry air by the ideal-gas law [kg/m³].

    .. math:: \rho = \frac{p}{R_{air}\,T},\qquad R_{air} = 287.05\ \mathrm{J/(kg\,K)}

    Parameters
    ----------
    temperature_k : array_like, optional
        Air temperature T [K]; ISA sea level (288.15 K) by default.
    pressure_pa : array_like, optional
        Static pressure p [Pa]. When omitted it is the ISA pressure at *altitude_m*
        (:func:`pressure_at_altitude`).
    altitude_m : array_like, optional
        Altitude above sea level [m], used only when *pressure_pa* is omitted.

    Returns
    -------
    ndarray
        ρ [kg/m³]; 1.2250 at ISA sea level.
    """
    p = pressure_at_altitude(altitude_m) if pressure_pa is None else as_float(pressure_pa)
    return p / (DRY_AIR_GAS_CONSTANT_J_PER_KGK * as_float(temperature_k))
