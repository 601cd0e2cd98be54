r"""Axle loads with weight transfer, and the tires' traction limit on the driven axle.

A car accelerating (or standing on a hill) shifts load from its front axle to its rear. Taking
moments about the contact patches of a two-axle car of mass m, wheelbase L, centre of gravity at
height h and a static share f_F of its weight on the front axle (Gillespie, *Fundamentals of
Vehicle Dynamics*, SAE 1992, §2 "Acceleration Performance", eqs. 2-2 and 2-3, with no trailer and
the drag acting at the height of the centre of gravity):

.. math::

    N_F &= m g\cos\theta\, f_F - \frac{h}{L}\left(m a + m g \sin\theta + F_{AD}\right)\\
    N_R &= m g\cos\theta\,(1 - f_F) + \frac{h}{L}\left(m a + m g \sin\theta + F_{AD}\right)

Rolling resistance acts at the road and makes no moment about the contact patches. The most force
the tires of the driven axle can pass to the road is μ·N_driven (Gillespie eq. 2-6 and 2-7,
"traction-limited acceleration"); with both axles driven and an ideal split (AWD) it is
μ·m·g·cos θ. The same bound applies to braking through the driven axle (regeneration), and μ times
the whole normal load bounds the braking of all four wheels.

Because the load transfer depends on the acceleration, and the acceleration on the tractive force,
the traction-limited force solves F = μ·N_d(a(F)) with a = (F − F_res)/m_eq; it is linear in F and
has the closed form of :func:`traction_limited_force` (Gillespie eqs. 2-6, 2-7, here with the
rotating inertias in m_eq and the resistance kept).

Layouts are numbers here, not strings: the driven axle's static share f_d and the sign s of the
load it gains under acceleration (+1 rear-wheel drive, −1 front-wheel drive, 0 with every wheel
driven); :func:`drive_layout` reads them from a vehicle.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..units import LECTURE_GRAVITY_MPS2
from .values import as_float

if TYPE_CHECKING:  # only for the annotations: the physics reads a vehicle by attribute
    from ..vehicle.params import Vehicle

__all__ = [
    "DriveLayout",
    "axle_loads",
    "drive_layout",
    "driven_axle_load",
    "driven_rotating_mass",
    "traction_limit",
    "traction_limited_force",
    "vehicle_driven_rotating_mass",
]

Array = NDArray[np.float64]

#: Sign of the load the driven axle gains under acceleration, per drivetrain layout.
TRANSFER_SIGN = {"FWD": -1.0, "RWD": 1.0, "AWD": 0.0}
#: Share of the wheels' inertia on the driven axle(s): two wheels of four, or all four (AWD).
DRIVEN_WHEEL_SHARE = {"FWD": 0.5, "RWD": 0.5, "AWD": 1.0}


class DriveLayout(NamedTuple):
    """Where the drive goes, as numbers.

    Attributes
    ----------
    static_fraction : float
        f_d: share of the static weight on the driven axle(s) [-] (1 for AWD).
    transfer_sign : float
        s: +1 (RWD, the rear gains load when accelerating), −1 (FWD), 0 (AWD, both axles driven).
    """

    static_fraction: float
    transfer_sign: float


def drive_layout(vehicle: Vehicle) -> DriveLayout:
    """The driven axle's static share and transfer sign of a vehicle (AWD: 1 and 0).

    Parameters
    ----------
    vehicle : Vehicle
        Its ``drivetrain.drive`` and ``drivetrain.drive_axle_weight_fraction`` are used.

    Returns
    -------
    DriveLayout
    """
    dt = vehicle.drivetrain
    sign = TRANSFER_SIGN[dt.drive]
    return DriveLayout(1.0 if sign == 0.0 else float(dt.drive_axle_weight_fraction), sign)


def _weight_transfer(mass_kg: ArrayLike, cg_height_m: ArrayLike, wheelbase_m: ArrayLike,
                     acceleration_mps2: ArrayLike, grade_rad: ArrayLike, aero_force_n: ArrayLike,
                     gravity_mps2: ArrayLike) -> tuple[Array, Array]:
    r"""The normal weight m g cos θ [N] and the load moved to the rear axle [N],

    .. math:: \Delta N = \frac{h}{L}\,(m a + m g\sin\theta + F_{AD})

    (Gillespie eqs. 2-2 and 2-3; the one place this is computed, for :func:`axle_loads` and
    :func:`driven_axle_load`)."""
    m = as_float(mass_kg)
    g = as_float(gravity_mps2)
    theta = as_float(grade_rad)
    weight_normal = m * g * np.cos(theta)
    transfer = (as_float(cg_height_m) / as_float(wheelbase_m)) * (
        m * as_float(acceleration_mps2) + m * g * np.sin(theta)
        + as_float(aero_force_n)
    )
    return weight_normal, transfer


def axle_loads(
    mass_kg: ArrayLike,
    front_static_fraction: ArrayLike,
    cg_height_m: ArrayLike,
    wheelbase_m: ArrayLike,
    acceleration_mps2: ArrayLike = 0.0,
    grade_rad: ArrayLike = 0.0,
    aero_force_n: ArrayLike = 0.0,
    gravity_mps2: ArrayLike = LECTURE_GRAVITY_MPS2,
) -> tuple[Array, Array]:
    r"""Normal loads on the front and rear axles [N], with weight transfer.

    .. math::

        N_F = m g\cos\theta\, f_F - \frac{h}{L}\,(m a + m g\sin\theta + F_{AD}),\qquad
        N_R = m g\cos\theta - N_F

    (Gillespie, *Fundamentals of Vehicle Dynamics*, eqs. 2-2 and 2-3: moments about the contact
    patches, drag at the centre of gravity's height, no trailer, no aerodynamic lift). The loads
    are not clipped: a negative value means that axle has lifted off.

    Parameters
    ----------
    mass_kg : array_like
        m [kg].
    front_static_fraction : array_like
        f_F: share of the static weight on the front axle [-].
    cg_height_m, wheelbase_m : array_like
        h and L [m].
    acceleration_mps2 : array_like, optional
        a [m/s²], positive forward.
    grade_rad : array_like, optional
        θ [rad], positive uphill.
    aero_force_n : array_like, optional
        F_AD [N].
    gravity_mps2 : array_like, optional
        g [m/s²]; the lecture's 9.81 (:data:`tractive.units.LECTURE_GRAVITY_MPS2`) by default.

    Returns
    -------
    (ndarray, ndarray)
        N_F and N_R [N].
    """
    weight_normal, transfer = _weight_transfer(mass_kg, cg_height_m, wheelbase_m,
                                               acceleration_mps2, grade_rad, aero_force_n,
                                               gravity_mps2)
    front = weight_normal * as_float(front_static_fraction) - transfer
    return front, weight_normal - front


def driven_axle_load(
    mass_kg: ArrayLike,
    layout: DriveLayout,
    cg_height_m: ArrayLike,
    wheelbase_m: ArrayLike,
    acceleration_mps2: ArrayLike = 0.0,
    grade_rad: ArrayLike = 0.0,
    aero_force_n: ArrayLike = 0.0,
    gravity_mps2: ArrayLike = LECTURE_GRAVITY_MPS2,
) -> Array:
    r"""Normal load on the driven axle(s) [N], between 0 and the whole normal load.

    .. math::

        N_d = \operatorname{clip}\left(m g\cos\theta\, f_d
              + s\,\frac{h}{L}\,(m a + m g\sin\theta + F_{AD}),\ 0,\ m g\cos\theta\right)

    with f_d and s of :class:`DriveLayout` (for AWD f_d = 1, s = 0: N_d = m g cos θ). See
    :func:`axle_loads` for the source and the other parameters.
    """
    weight_normal, transfer = _weight_transfer(mass_kg, cg_height_m, wheelbase_m,
                                               acceleration_mps2, grade_rad, aero_force_n,
                                               gravity_mps2)
    load = weight_normal * layout.static_fraction + layout.transfer_sign * transfer
    return np.clip(load, 0.0, weight_normal)


def driven_rotating_mass(
    wheel_inertia_kgm2: ArrayLike,
    motor_inertia_kgm2: ArrayLike,
    gear_ratio: ArrayLike,
    gear_efficiency: ArrayLike,
    wheel_radius_m: ArrayLike,
    driven_wheel_share: ArrayLike,
) -> Array:
    r"""The rotating inertia the motor accelerates directly, as a mass at the road [kg].

    .. math:: m_{drv} = \frac{s_w J_{wheels} + G^2 J_M/\eta_g}{r^2}

    The motor's torque accelerates its rotor and the driven wheels before any of it reaches the
    road: the driven tyres pass only F − m_drv·a, which accelerates the car's mass and its
    non-driven wheels, (m + (1 − s_w)J_wheels/r²)·a = F_tyre − F_res. s_w is the share of the
    wheels' inertia on the driven axle(s) (:data:`DRIVEN_WHEEL_SHARE`); the rotor's reflected
    inertia G²J_M/η_g is that of :func:`tractive.physics.drivetrain.equivalent_mass` (the
    lecture's).
    """
    r = as_float(wheel_radius_m)
    rotor = (as_float(gear_ratio) ** 2 * as_float(motor_inertia_kgm2)
             / as_float(gear_efficiency))
    return (as_float(driven_wheel_share) * as_float(wheel_inertia_kgm2)
            + rotor) / (r * r)


def vehicle_driven_rotating_mass(vehicle: Vehicle) -> float:
    """:func:`driven_rotating_mass` of a vehicle [kg]."""
    dt, tires = vehicle.drivetrain, vehicle.tires
    return float(driven_rotating_mass(tires.wheel_inertia_kgm2, vehicle.motor.inertia_kgm2,
                                      dt.gear_ratio, dt.gear_efficiency, tires.wheel_radius_m,
                                      DRIVEN_WHEEL_SHARE[dt.drive]))


def traction_limit(friction_coefficient: ArrayLike, normal_load_n: ArrayLike) -> Array:
    r"""Most longitudinal force the tires of an axle can pass to the road, F = μ·N [N]
    (Gillespie eq. 2-6; μ the peak tire–road friction coefficient)."""
    return as_float(friction_coefficient) * as_float(normal_load_n)


def traction_limited_force(
    friction_coefficient: ArrayLike,
    mass_kg: ArrayLike,
    equivalent_mass_kg: ArrayLike,
    layout: DriveLayout,
    cg_height_m: ArrayLike,
    wheelbase_m: ArrayLike,
    resistance_n: ArrayLike,
    grade_rad: ArrayLike = 0.0,
    aero_force_n: ArrayLike = 0.0,
    gravity_mps2: ArrayLike = LECTURE_GRAVITY_MPS2,
    driven_rotating_mass_kg: ArrayLike = 0.0,
) -> Array:
    r"""The most tractive force the driven tires allow while the car accelerates under it [N].

    F is the force at the wheels (the motor's, T_W/r); the tyres pass F − m_drv·a of it (the rest
    accelerates the rotor and the driven wheels, :func:`driven_rotating_mass`). Solves
    F − m_drv·a = μ·N_d(a) with a = (F − F_res)/m_eq (the load transfer grows with the
    acceleration the force itself produces):

    .. math::

        F = \frac{\mu\left[m g\cos\theta\, f_d
              + s\frac{h}{L}\left(m g\sin\theta + F_{AD} - \frac{m}{m_{eq}}F_{res}\right)\right]
              - \frac{m_{drv}}{m_{eq}}F_{res}}
             {1 - \frac{m_{drv} + s\,\mu\,\frac{h}{L}\,m}{m_{eq}}}

    (Gillespie, *Fundamentals of Vehicle Dynamics*, eqs. 2-6 and 2-7, with the rotating inertias
    in m_eq and the resistance F_res = F_RR + F_G + F_AD kept). The driven load is clipped to
    [0, m g cos θ] (the tyre force to [0, μ m g cos θ]); where a rear-driven car's denominator
    vanishes (it would lift its front wheels first) the whole normal load is used.

    Parameters
    ----------
    friction_coefficient : array_like
        μ [-].
    mass_kg, equivalent_mass_kg : array_like
        m and m_eq [kg].
    layout : DriveLayout
        f_d and s.
    cg_height_m, wheelbase_m : array_like
        h and L [m].
    resistance_n : array_like
        F_res [N] at the speed and grade.
    grade_rad : array_like, optional
        θ [rad].
    aero_force_n : array_like, optional
        F_AD [N] (part of F_res; it also moves load).
    gravity_mps2 : array_like, optional
        g [m/s²]; the lecture's 9.81 (:data:`tractive.units.LECTURE_GRAVITY_MPS2`) by default.
    driven_rotating_mass_kg : array_like, optional
        m_drv [kg] (0: every rotating inertia is accelerated through the tyres).

    Returns
    -------
    ndarray
        F [N] ≥ 0.
    """
    mu = as_float(friction_coefficient)
    m = as_float(mass_kg)
    meq = as_float(equivalent_mass_kg)
    g = as_float(gravity_mps2)
    theta = as_float(grade_rad)
    hl = as_float(cg_height_m) / as_float(wheelbase_m)
    s = layout.transfer_sign
    mdrv = as_float(driven_rotating_mass_kg)
    res = as_float(resistance_n)
    weight_normal = m * g * np.cos(theta)
    numerator = mu * (weight_normal * layout.static_fraction + s * hl * (
        m * g * np.sin(theta) + as_float(aero_force_n) - m / meq * res)) \
        - mdrv / meq * res
    denominator = 1.0 - (mdrv + s * mu * hl * m) / meq
    # the bounds of the driven load, N_d = 0 and N_d = m g cos θ: F − m_drv (F − F_res)/m_eq = μN
    free = 1.0 - mdrv / meq
    upper = (mu * weight_normal - mdrv / meq * res) / free
    lifts = ~(denominator > 0.0)         # no divide where the denominator vanishes
    force = np.where(lifts, upper, numerator / np.where(lifts, 1.0, denominator))
    return np.maximum(np.minimum(force, upper), 0.0)
