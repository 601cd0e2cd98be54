"""tractive: longitudinal dynamics and energy of electric vehicles.

The physics chain, from the lecture (NPTEL Electric Vehicles Part 1, lecture 12) onward:

- :mod:`tractive.physics.forces` — the terms of the tractive effort (pure, vectorized);
- :mod:`tractive.physics.drivetrain` — wheel, gear and motor relations;
- :mod:`tractive.vehicle` — validated, frozen parameter dataclasses;
- :mod:`tractive.physics.resistance` — the resistive forces of a given vehicle;
- :mod:`tractive.studies.effort` — the tractive-effort study against speed;
- :mod:`tractive.studies.dynamics` — the dynamic equation: closed forms for constant effort;
- :mod:`tractive.studies.motion` — the dynamic equation integrated for any effort (solve_ivp);
- :mod:`tractive.physics.powertrain` — motor losses, regeneration limits, the battery;
- :mod:`tractive.cycles` — drive cycles;
- :mod:`tractive.engine.simulate` — energy over a drive cycle, for one vehicle or many;
- :mod:`tractive.engine.forward` — a driver follows the cycle within the car's limits (SAE J2951
  metrics in :mod:`tractive.engine.drivequality`, weight transfer in
  :mod:`tractive.physics.traction`);
- :mod:`tractive.studies.performance` — acceleration, top speed and gradeability;
- :mod:`tractive.studies.roadload` — coastdown coefficients: units, μ_rr and C_D·A, coastdown fits;
- :mod:`tractive.studies.range` — range: EPA two-cycle, WLTP, the repeated cycle, ambient
  temperature, steady cruise;
- :mod:`tractive.studies.sizing` and :mod:`tractive.studies.tradeoff` — the motor, gear and
  battery a set of targets needs, and what moving away from it costs;
- :mod:`tractive.studies.sweep` — parameter sweeps over many vehicles;
- :mod:`tractive.vehicle.files` — vehicle files and presets (:func:`load_vehicle`; what a file
  leaves out of its powertrain is derived from what it gives in :mod:`tractive.vehicle.derive`);
- :mod:`tractive.report` and :mod:`tractive.app` — the HTML report and the interactive app.
"""

from __future__ import annotations

from .cycles import DriveCycle, load_cycle
from .engine.forward import DriverModel, ForwardResult, simulate_forward
from .engine.simulate import CycleResult, simulate, simulate_many
from .errors import InputError
from .studies.dynamics import (
    AccelResult,
    AccelStudy,
    ConstantEffort,
    accel_study,
    accelerate,
    coastdown,
)
from .studies.effort import EffortResult, speed_grid, tractive_effort
from .studies.motion import FULL_THROTTLE, MotionResult, TorqueTable, simulate_effort
from .studies.performance import PerformanceResult, performance
from .studies.range import RangeResult, RepeatRangeResult, epa_range, repeat_range, wltp_range
from .studies.roadload import CoastdownFit, coastdown_curve, fit_coastdown, road_load_from_us
from .vehicle.files import load_vehicle, preset_names, resolve_vehicle
from .vehicle.params import (
    Auxiliary,
    Battery,
    BatteryThermal,
    Body,
    Charger,
    Drivetrain,
    EfficiencyMap,
    Environment,
    Hvac,
    Motor,
    MotorLosses,
    Regen,
    RoadLoad,
    Tires,
    Vehicle,
)

__version__ = "0.1.0"

__all__ = [
    "FULL_THROTTLE",
    "AccelResult",
    "AccelStudy",
    "Auxiliary",
    "Battery",
    "BatteryThermal",
    "Body",
    "Charger",
    "CoastdownFit",
    "ConstantEffort",
    "CycleResult",
    "DriveCycle",
    "DriverModel",
    "Drivetrain",
    "EfficiencyMap",
    "EffortResult",
    "Environment",
    "ForwardResult",
    "Hvac",
    "InputError",
    "MotionResult",
    "Motor",
    "MotorLosses",
    "PerformanceResult",
    "RangeResult",
    "Regen",
    "RepeatRangeResult",
    "RoadLoad",
    "Tires",
    "TorqueTable",
    "Vehicle",
    "__version__",
    "accel_study",
    "accelerate",
    "coastdown",
    "coastdown_curve",
    "epa_range",
    "fit_coastdown",
    "load_cycle",
    "load_vehicle",
    "performance",
    "preset_names",
    "repeat_range",
    "resolve_vehicle",
    "road_load_from_us",
    "simulate",
    "simulate_effort",
    "simulate_forward",
    "simulate_many",
    "speed_grid",
    "tractive_effort",
    "wltp_range",
]
