r"""The road resistance of a given vehicle: the lecture's force terms evaluated with its parameters.

This is the one place that decides how a :class:`~tractive.vehicle.Vehicle` turns into resistive
forces, so every later layer (the effort study, the dynamic equation, drive cycles) agrees:

.. math::

    F_{res}(v, \theta) = F_{RR} + F_G + F_{AD}

with F_RR and F_AD from μ_rr and C_D·A, or — when the vehicle has a ``[road_load]`` section — from
the coastdown coefficients a + b·v + c·v² instead (grade and wind still apply).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .forces import aerodynamic_drag_force, grade_force, road_load_force, rolling_resistance_force
from .values import as_float

if TYPE_CHECKING:  # only for the annotations: the physics reads a vehicle by attribute
    from ..vehicle.params import Vehicle

__all__ = ["ResistanceParams", "ResistiveForces", "resistance_params", "resistive_forces"]


class ResistiveForces(NamedTuple):
    """The resistive terms [N], each an array broadcast over the inputs."""

    rolling_n: NDArray[np.float64]
    grade_n: NDArray[np.float64]
    aero_n: NDArray[np.float64]

    @property
    def total_n(self) -> NDArray[np.float64]:
        """F_RR + F_G + F_AD [N]."""
        return self.rolling_n + self.grade_n + self.aero_n


class ResistanceParams(NamedTuple):
    """A vehicle's (or a stack of vehicles') resistance parameters as arrays.

    Built by :func:`resistance_params`; each field has shape ``(k, 1)`` for k vehicles so that it
    broadcasts against time along the last axis, or is a 0-d array for one vehicle.
    """

    mass_kg: NDArray[np.float64]
    gravity_mps2: NDArray[np.float64]
    rolling_resistance_coefficient: NDArray[np.float64]
    drag_coefficient: NDArray[np.float64]
    frontal_area_m2: NDArray[np.float64]
    air_density_kg_per_m3: NDArray[np.float64]
    wind_speed_mps: NDArray[np.float64]
    road_load_a_n: NDArray[np.float64]
    road_load_b_n_per_mps: NDArray[np.float64]
    road_load_c_n_per_mps2: NDArray[np.float64]
    has_road_load: NDArray[np.bool_]


def resistance_params(vehicles: Vehicle | Sequence[Vehicle]) -> ResistanceParams:
    """Collect the resistance parameters of one vehicle (0-d arrays) or many (shape (k, 1))."""
    many = not hasattr(vehicles, "mass_kg")  # a sequence of vehicles, not one
    cars = list(vehicles) if many else [vehicles]

    def col(values: list[float], dtype: type = float) -> NDArray:
        arr = np.asarray(values, dtype=dtype)
        return arr[:, None] if many else arr.reshape(())

    rl = [c.road_load for c in cars]
    return ResistanceParams(
        mass_kg=col([c.mass_kg for c in cars]),
        gravity_mps2=col([c.environment.gravity_mps2 for c in cars]),
        rolling_resistance_coefficient=col([c.tires.rolling_resistance_coefficient for c in cars]),
        drag_coefficient=col([c.body.drag_coefficient for c in cars]),
        frontal_area_m2=col([c.body.frontal_area_m2 for c in cars]),
        air_density_kg_per_m3=col([c.environment.air_density_kg_per_m3 for c in cars]),
        wind_speed_mps=col([c.environment.wind_speed_mps for c in cars]),
        road_load_a_n=col([r.a_n if r else 0.0 for r in rl]),
        road_load_b_n_per_mps=col([r.b_n_per_mps if r else 0.0 for r in rl]),
        road_load_c_n_per_mps2=col([r.c_n_per_mps2 if r else 0.0 for r in rl]),
        has_road_load=col([r is not None for r in rl], dtype=bool),
    )


def resistive_forces(
    vehicle: Vehicle | ResistanceParams,
    speed_mps: ArrayLike,
    grade_rad: ArrayLike = 0.0,
    wind_speed_mps: ArrayLike | None = None,
    air_density_kg_per_m3: ArrayLike | None = None,
) -> ResistiveForces:
    r"""Rolling, grade and aerodynamic forces on *vehicle* [N].

    Parameters
    ----------
    vehicle : Vehicle or ResistanceParams
        Its mass, tires, body (or road load) and environment are used; a
        :class:`ResistanceParams` of k vehicles evaluates them all at once (shape (k, n)).
    speed_mps : array_like
        Speed over the ground v [m/s].
    grade_rad : array_like, optional
        Road angle θ [rad], positive uphill.
    wind_speed_mps : array_like, optional
        Headwind [m/s]; the vehicle's ``environment.wind_speed_mps`` when omitted.
    air_density_kg_per_m3 : array_like, optional
        ρ [kg/m³]; the vehicle's ``environment.air_density_kg_per_m3`` when omitted.

    Returns
    -------
    ResistiveForces
        ``rolling_n``, ``grade_n``, ``aero_n`` (and ``total_n``).
    """
    p = vehicle if isinstance(vehicle, ResistanceParams) else resistance_params(vehicle)
    wind = p.wind_speed_mps if wind_speed_mps is None else as_float(wind_speed_mps)
    rho = p.air_density_kg_per_m3 if air_density_kg_per_m3 is None else as_float(
        air_density_kg_per_m3)
    v = as_float(speed_mps)
    theta = as_float(grade_rad)
    fg = grade_force(p.mass_kg, theta, p.gravity_mps2)
    rolling = rolling_resistance_force(
        p.mass_kg, p.rolling_resistance_coefficient, theta, p.gravity_mps2, v
    )
    aero = aerodynamic_drag_force(v, p.drag_coefficient, p.frontal_area_m2, rho, wind)
    if np.asarray(p.has_road_load).any():
        rl_rolling, rl_aero = road_load_force(
            v, p.road_load_a_n, p.road_load_b_n_per_mps, p.road_load_c_n_per_mps2, wind, theta
        )
        rolling = np.where(p.has_road_load, rl_rolling, rolling)
        aero = np.where(p.has_road_load, rl_aero, aero)
    if np.shape(rolling) == np.shape(fg) == np.shape(aero):
        # the common case (and the scalar one, at each step of an integration): the terms are
        # new float arrays of one shape already, so no broadcast copies
        return ResistiveForces(np.asarray(rolling), np.asarray(fg), np.asarray(aero))
    shape = np.broadcast_shapes(np.shape(rolling), np.shape(fg), np.shape(aero))
    return ResistiveForces(
        np.broadcast_to(rolling, shape).astype(float),
        np.broadcast_to(fg, shape).astype(float),
        np.broadcast_to(aero, shape).astype(float),
    )
