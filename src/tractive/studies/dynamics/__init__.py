r"""The dynamic equation under a constant effort: the lecture's closed forms, and beyond.

The lecture (NPTEL *Electric Vehicles Part 1*, lecture 12, "Dynamic Equation") writes Newton's law
for the car with its rotating parts reflected to the road,

.. math::

    \left(m + \frac{G^2}{\eta_g r^2} J_M\right)\frac{dv}{dt}
      = \frac{G}{r}\eta_g T_M - \mu_{rr} m g\cos\theta - m g\sin\theta - \tfrac12\rho C_D A v^2

and, for a constant motor torque T_M ("Constant Input effort"),

.. math::

    \frac{dv}{dt} = -K_1 v^2 + K_2,\qquad
    K_1 = \frac{\tfrac12\rho C_D A}{m_{eq}},\qquad
    K_2 = \frac{F_{TE} - \mu_{rr} m g\cos\theta - m g\sin\theta}{m_{eq}}

with F_TE = (G/r)·η_g·T_M and m_eq the equivalent mass
(:func:`tractive.physics.drivetrain.equivalent_mass`).
Starting from rest it solves this as v(t) = v_T·tanh(K_1 v_T t) with v_T = √(K_2/K_1).

This module solves the slightly more general

.. math:: \frac{dv}{dt} = K_2 - K_1\,(v + v_s)^2,\qquad v \ge 0

exactly, for every sign of K_2, every initial speed and K_1 ≥ 0. The *speed shift* v_s is zero in
the lecture; it is how a headwind w (drag ½ρC_DA(v + w)²) and the linear term b·v of coastdown
coefficients F = a + b·v + c·v² enter without approximation: completing the square,
c(v + w)² + b·v = c(v + h)² + c(w² − h²) with h = w + b/(2c), so v_s = h and the constant
c(w² − h²) moves into K_2. With v_s = 0, K_1 and K_2 are exactly the lecture's.

Regimes (u = v + v_s, U = √(K_2/K_1)):

- **tanh** (K_2 > 0, u_0 < U): the car speeds up toward the terminal speed (the lecture's case,
  with an offset when it does not start from rest);
- **coth** (K_2 > 0, u_0 > U): it starts faster than the terminal speed and slows toward it;
- **K_2 = 0**: the effort just balances the constant resistances; drag slows the car as
  u_0/(1 + K_1 u_0 t), never quite stopping;
- **K_2 < 0**: the effort is less than the constant resistances (a coastdown is T_M = 0): the car
  decelerates along a tan curve and stops in a finite time and distance;
- **K_1 = 0** (no drag): uniform acceleration K_2.

Layers: pure vectorized closed forms (:func:`speed`, :func:`distance`, :func:`time_to_speed`, …);
a frozen :class:`ConstantEffort` that builds K_1, K_2 and v_s from a vehicle; the orchestration
:func:`accelerate` (and :func:`coastdown`) returning an :class:`AccelResult`, and
:func:`accel_study` for parameter studies. The numerical solution for any effort (full throttle,
a torque table, a callable) is :func:`tractive.studies.motion.simulate_effort`.

After a standstill (K_2 < 0, or a deceleration in the coth regime that reaches v = 0) the closed
forms hold the car at rest: rolling resistance at standstill is taken as static, and rolling back
down a hill is outside this model.

The package's modules follow those layers: :mod:`~tractive.studies.dynamics.closed_form` (K_1, K_2,
v(t), s(t), times and distances), :mod:`~tractive.studies.dynamics.power` (powers and energies),
:mod:`~tractive.studies.dynamics.constant_effort` (:func:`road_load_quadratic`,
:class:`ConstantEffort`), :mod:`~tractive.studies.dynamics.accel` (:func:`accelerate`,
:func:`coastdown`, :class:`AccelResult`; the car's limits beyond the motor's envelope it checks
are :mod:`~tractive.studies.dynamics.car_limits`) and :mod:`~tractive.studies.dynamics.study`
(:func:`accel_study`, :class:`AccelStudy`). Every public name but the checks of ``car_limits``
is importable from :mod:`tractive.studies.dynamics` itself.
"""

from __future__ import annotations

from .accel import AccelResult, accelerate, coastdown, max_constant_torque
from .closed_form import (
    distance,
    distance_to_speed,
    distance_to_stop,
    k1_per_m,
    k2_mps2,
    speed,
    terminal_speed,
    time_to_speed,
    time_to_stop,
    time_to_terminal_fraction,
)
from .constant_effort import ConstantEffort, road_load_quadratic
from .power import (
    average_power,
    lecture_average_power,
    lecture_peak_power,
    motor_energy,
    motor_power,
    peak_power,
    terminal_power,
    tractive_power,
    wheel_energy,
)
from .study import PARAMETER_ALIASES, AccelStudy, accel_study, resolve_parameter  # noqa: F401

__all__ = [
    "AccelResult",
    "AccelStudy",
    "ConstantEffort",
    "accel_study",
    "accelerate",
    "average_power",
    "coastdown",
    "distance",
    "distance_to_speed",
    "distance_to_stop",
    "k1_per_m",
    "k2_mps2",
    "lecture_average_power",
    "lecture_peak_power",
    "max_constant_torque",
    "motor_energy",
    "motor_power",
    "peak_power",
    "resolve_parameter",
    "road_load_quadratic",
    "speed",
    "terminal_power",
    "terminal_speed",
    "time_to_speed",
    "time_to_stop",
    "time_to_terminal_fraction",
    "tractive_power",
    "wheel_energy",
]
