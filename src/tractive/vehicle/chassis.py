"""The body, the tyres, the road load and the drivetrain of a vehicle (the ``[body]``,
``[tires]``, ``[road_load]`` and ``[drivetrain]`` sections of its file).
"""

from __future__ import annotations

from typing import Literal

from .fields import num, parameters


@parameters
class Body:
    """Aerodynamics and geometry of the body.

    Attributes
    ----------
    drag_coefficient : float
        C_D [-], 0 to 1.5 (0 switches drag off for idealized studies).
    frontal_area_m2 : float
        A [m²], positive, at most 15 (a large bus).
    cg_height_m : float
        Height of the centre of gravity above the road [m], for weight transfer; at most 5.
    wheelbase_m : float
        Distance between the axles [m], for weight transfer; 0.5 to 20.
    """

    drag_coefficient: num(ge=0.0, le=1.5) = 0.26
    frontal_area_m2: num(gt=0.0, le=15.0) = 2.2
    cg_height_m: num(gt=0.0, le=5.0) = 0.53
    wheelbase_m: num(ge=0.5, le=20.0) = 2.6


@parameters
class Tires:
    """Tires and wheels.

    Attributes
    ----------
    rolling_resistance_coefficient : float
        μ_rr [-], 0 to 0.1 (0 switches rolling resistance off for idealized studies).
    wheel_radius_m : float
        Rolling radius r [m], 0.05 to 2.
    wheel_inertia_kgm2 : float
        All wheels together, about their axles [kg·m²], 0 to 10 000.
    friction_coefficient : float
        Peak tire–road friction μ [-] for the traction limit (about 0.9 on dry asphalt, 0.05 on
        wet ice), 0.05 to 2.
    """

    rolling_resistance_coefficient: num(ge=0.0, le=0.1) = 0.01
    wheel_radius_m: num(ge=0.05, le=2.0) = 0.30
    wheel_inertia_kgm2: num(ge=0.0, le=10_000.0) = 0.0
    friction_coefficient: num(ge=0.05, le=2.0) = 0.9


@parameters
class RoadLoad:
    """Coastdown coefficients F = a + b·v + c·v²; when given they replace rolling resistance and
    aerodynamic drag (grade, inertia and wind still apply).

    Attributes
    ----------
    a_n : float
        Constant term a [N], 0 to 50 000.
    b_n_per_mps : float
        Linear term b [N/(m/s)], −1000 to 1000. May be slightly negative, as published fits
        sometimes are.
    c_n_per_mps2 : float
        Quadratic term c [N/(m/s)²], above 0 and at most 50.
    """

    a_n: num(ge=0.0, le=50_000.0) = 150.0
    b_n_per_mps: num(ge=-1000.0, le=1000.0) = 0.0
    c_n_per_mps2: num(gt=0.0, le=50.0) = 0.36

    def least_force(self, max_speed_mps: float) -> tuple[float, float]:
        r"""Where on [0, v_max] the road load is least, and its value: (v* [m/s], F(v*) [N]).

        With b < 0 the parabola's minimum is a − b²/(4c) at v* = −b/(2c) (a fit with a strongly
        negative b can predict a *pushing* road at speeds it never saw):

        .. math:: v^* = \min\bigl(\max(-b/2c,\ 0),\ v_{max}\bigr),\qquad
                  F(v^*) = a + b v^* + c v^{*2}
        """
        a, b, c = self.a_n, self.b_n_per_mps, self.c_n_per_mps2
        v_star = min(max(-b / (2.0 * c), 0.0), max(float(max_speed_mps), 0.0))
        return v_star, a + b * v_star + c * v_star * v_star


@parameters
class Drivetrain:
    """Single fixed gear between motor and driven wheels.

    Attributes
    ----------
    gear_ratio : float
        G = ω_M/ω_W [-], 0.1 to 50.
    gear_efficiency : float
        η_g [-], 0.5 to 1: divides the power going to the wheels, multiplies the power coming back.
    drive : {"FWD", "RWD", "AWD"}
        Which axle is driven.
    drive_axle_weight_fraction : float
        Share of the static weight on the driven axle [-] (1 for AWD), 0.1 to 1.
    max_vehicle_speed_kmh : float or None
        Electronic limit of the road speed [km/h] (a speed limiter, as most makers fit), or None
        for none: the top speed is then the lower of this and the motor's speed limit
        ω_max·r/G.
    """

    gear_ratio: num(ge=0.1, le=50.0) = 8.5
    gear_efficiency: num(ge=0.5, le=1.0) = 0.95
    drive: Literal["FWD", "RWD", "AWD"] = "FWD"
    drive_axle_weight_fraction: num(ge=0.1, le=1.0) = 0.6
    max_vehicle_speed_kmh: num(gt=0.0, le=1000.0) | None = None
