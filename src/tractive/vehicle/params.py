"""Vehicle parameters: small frozen dataclasses that validate themselves.

The sections and keys are those of the vehicle file (docs/interface.md, docs/vehicle-file.md). Every
field has a documented default; the defaults together are the lecture's example car (1500 kg,
C_D 0.26, A 2.2 m², μ_rr 0.01, ρ 1.25 kg/m³, g 9.81 m/s²) with a plausible powertrain.

Construction validates: a wrong type, a value out of its physical range or an unknown key raises
:class:`tractive.errors.InputError` naming the field (``body.drag_coefficient``), the value and the
accepted range. Instances are immutable; :meth:`Vehicle.with_updates` returns a new, validated one.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from functools import cached_property
from typing import Any

from pydantic import Field, TypeAdapter, ValidationError

from ..errors import InputError, fmt
from ..physics.drivetrain import equivalent_mass, reflected_inertia
from ..units import KMH_TO_MPS, MPS_TO_KMH
from .battery import Auxiliary, Battery, Charger, Regen
from .chassis import Body, Drivetrain, RoadLoad, Tires
from .climate import BatteryThermal, Environment, Hvac
from .fields import MIN_MASS_KG, num, parameters, validation_message
from .motor import EfficiencyMap, Motor, MotorLosses

__all__ = [
    "Auxiliary",
    "Battery",
    "BatteryThermal",
    "Body",
    "Charger",
    "Drivetrain",
    "EfficiencyMap",
    "Environment",
    "Hvac",
    "Motor",
    "MotorLosses",
    "Regen",
    "RoadLoad",
    "Tires",
    "Vehicle",
    "check_vehicle",
    "vehicle_from_dict",
]

#: What performance runs carry on top of ``curb_mass_kg`` when ``performance_payload_kg`` is
#: not given [kg]: one driver, as the EU's mass in running order counts (Regulation (EU)
#: No 1230/2012, Annex I).
DRIVER_MASS_KG = 75.0


@parameters
class Vehicle:
    """A vehicle: mass and its parts. All defaults together are the lecture's example car.

    Attributes
    ----------
    name : str
        Display name: 1 to 200 characters, no control characters (it is printed in one line).
    mass_kg : float
        Test mass m [kg], 10 to 100 000: the mass of the energy and range results (a
        dynamometer's test weight: curb + 300 lb for the EPA, 40 CFR 1066.805).
    curb_mass_kg : float or None
        The curb mass [kg], when known: with it, acceleration, top speed and gradeability run at
        curb + ``performance_payload_kg``, the mass makers quote them at
        (:func:`tractive.studies.performance.performance_mass`); ``mass_kg`` stays the mass of
        the energy results.
    performance_payload_kg : float or None
        What the performance runs carry on top of ``curb_mass_kg`` [kg]; needs ``curb_mass_kg``;
        75 kg (one driver, EU 1230/2012's mass in running order) when not given.
    body, tires, drivetrain, motor, battery, regen, auxiliary, charger
        The parts (see their classes).
    environment, hvac, battery_thermal
        The weather, the climate control and the battery's temperature (see their classes).
    road_load : RoadLoad or None
        Coastdown coefficients replacing rolling resistance and drag, when given.
    """

    name: str = Field(default="Lecture example car", strict=True, min_length=1, max_length=200,
                      pattern=r"^[^\x00-\x1f\x7f]*\S[^\x00-\x1f\x7f]*$")
    mass_kg: num(gt=0.0, le=100_000.0) = 1500.0
    body: Body = Body()
    tires: Tires = Tires()
    road_load: RoadLoad | None = None
    drivetrain: Drivetrain = Drivetrain()
    motor: Motor = Motor()
    battery: Battery = Battery()
    regen: Regen = Regen()
    auxiliary: Auxiliary = Auxiliary()
    charger: Charger = Charger()
    environment: Environment = Environment()
    hvac: Hvac = Hvac()
    battery_thermal: BatteryThermal = BatteryThermal()
    curb_mass_kg: num(gt=0.0, le=100_000.0) | None = None
    performance_payload_kg: num(ge=0.0, le=100_000.0) | None = None

    def __post_init__(self) -> None:
        if self.mass_kg < MIN_MASS_KG:
            raise ValueError(f"mass_kg = {self.mass_kg:g}: expected a test mass of at least "
                             f"{MIN_MASS_KG:g} kg (is it in tonnes?)")
        if self.curb_mass_kg is not None and self.curb_mass_kg < MIN_MASS_KG:
            raise ValueError(f"curb_mass_kg = {self.curb_mass_kg:g}: expected a curb mass of at "
                             f"least {MIN_MASS_KG:g} kg (is it in tonnes?)")
        if self.performance_payload_kg is not None and self.curb_mass_kg is None:
            raise ValueError(
                f"performance_payload_kg = {self.performance_payload_kg:g} without curb_mass_kg: "
                "expected curb_mass_kg too (the payload is carried on top of the curb mass)")
        if (self.curb_mass_kg or 0.0) + (self.performance_payload_kg or 0.0) > 100_000.0:
            raise ValueError(
                f"curb_mass_kg + performance_payload_kg = {self.curb_mass_kg:g} + "
                f"{self.performance_payload_kg:g} kg: expected at most 100000 kg together")
        if self.road_load is not None:    # the road never pushes, at any speed the car reaches
            v_star, f_min = self.road_load.least_force(self.speed_limit_mps)
            if f_min < 0.0:
                rl = self.road_load
                raise ValueError(
                    f"road_load: F = a + b·v + c·v² = {f_min:.4g} N at v = {v_star:.4g} m/s "
                    f"({v_star * MPS_TO_KMH:.4g} km/h), within the speeds the car can drive "
                    f"(0–{self.speed_limit_mps * MPS_TO_KMH:.4g} km/h; a = {rl.a_n:.4g} N, b = "
                    f"{rl.b_n_per_mps:.4g} N/(m/s), c = {rl.c_n_per_mps2:.4g} N/(m/s)²); expected "
                    "a road load ≥ 0 at every one (the road does not push the car)")
        if self.motor.secondary_type != "none" and self.drivetrain.drive != "AWD":
            raise ValueError(
                f"motor.secondary_type = {self.motor.secondary_type!r} with drivetrain.drive = "
                f"{self.drivetrain.drive!r}: expected drivetrain.drive = 'AWD' for a second "
                "motor (or secondary_type = 'none')")

    @cached_property
    def axle_inertia_kgm2(self) -> float:
        """Inertia of all that turns, seen at the driven axle [kg·m²]: J_wheels + G²J_M/η_g."""
        return float(
            self.tires.wheel_inertia_kgm2
            + reflected_inertia(
                self.motor.inertia_kgm2, self.drivetrain.gear_ratio, self.drivetrain.gear_efficiency
            )
        )

    @cached_property
    def equivalent_mass_kg(self) -> float:
        """m + (J_wheels + G²J_M/η_g)/r² [kg] (docs/interface.md; the lecture's m + J/r²)."""
        return float(
            equivalent_mass(
                self.mass_kg,
                self.tires.wheel_radius_m,
                self.tires.wheel_inertia_kgm2,
                self.motor.inertia_kgm2,
                self.drivetrain.gear_ratio,
                self.drivetrain.gear_efficiency,
            )
        )

    @property
    def top_motor_speed_limited_mps(self) -> float:
        """Road speed at the motor's maximum shaft speed [m/s]."""
        return self.motor.max_speed_radps / self.drivetrain.gear_ratio * self.tires.wheel_radius_m

    @property
    def speed_limit_mps(self) -> float:
        """The highest road speed the car may reach [m/s]: the lower of the motor's speed limit
        ω_max·r/G and the electronic limit ``drivetrain.max_vehicle_speed_kmh`` (when given)."""
        v_motor = self.top_motor_speed_limited_mps
        v_elec = self.drivetrain.max_vehicle_speed_kmh
        return v_motor if v_elec is None else min(v_motor, v_elec * KMH_TO_MPS)

    def to_dict(self) -> dict[str, Any]:
        """The vehicle as nested plain dicts (the vehicle-file layout); ``road_load`` omitted when
        absent."""
        data = dataclasses.asdict(self)
        if data["road_load"] is None:
            del data["road_load"]
        return data

    def with_updates(self, updates: Mapping[str, Any]) -> Vehicle:
        """A new validated vehicle with some values changed.

        Parameters
        ----------
        updates : mapping
            Dotted keys to new values, e.g. ``{"mass_kg": 1700.0, "body.drag_coefficient": 0.30}``.
            ``"road_load.a_n"`` creates a road-load section if the vehicle has none.

        Notes
        -----
        The values are set as given, and nothing else: the rules a vehicle file's omitted values
        are derived by (``tractive.vehicle.derive``) do not run again. In particular a new
        ``environment.ambient_temperature_c`` changes neither the air density nor
        ``battery_thermal.enabled``; for other weather use
        :func:`tractive.physics.climate.with_climate`, which sets all three as a file would.

        Raises
        ------
        InputError
            An unknown key, a wrong type or a value out of range.
        """
        if not isinstance(updates, Mapping):
            raise InputError(
                f"with_updates: updates = {fmt(updates)}: expected a mapping of dotted parameter "
                'names to values, e.g. {"mass_kg": 1700.0}'
            )
        data = self.to_dict()
        for key, value in updates.items():
            if not isinstance(key, str) or not key.strip():
                raise InputError(f"with_updates: key {fmt(key)}: expected a dotted parameter name "
                                 "such as 'mass_kg' or 'body.drag_coefficient'")
            parts = key.split(".")
            node = data
            for i, part in enumerate(parts[:-1]):
                child = node.get(part)
                if child is None and part == "road_load" and i == 0:
                    child = node[part] = {}
                if not isinstance(child, dict):
                    raise InputError(
                        f"{key}: unknown parameter; expected one of {', '.join(parameter_names())}"
                    )
                node = child
            if parts[-1] not in node and not (parts[0] == "road_load" and len(parts) == 2):
                raise InputError(
                    f"{key}: unknown parameter; expected one of {', '.join(parameter_names())}"
                )
            node[parts[-1]] = value
        return vehicle_from_dict(data)


_ADAPTER = TypeAdapter(Vehicle)


_SECTIONS: dict[str, type] = {
    "body": Body,
    "tires": Tires,
    "road_load": RoadLoad,
    "drivetrain": Drivetrain,
    "motor": Motor,
    "battery": Battery,
    "regen": Regen,
    "auxiliary": Auxiliary,
    "charger": Charger,
    "environment": Environment,
    "hvac": Hvac,
    "battery_thermal": BatteryThermal,
}


def _numeric_fields(cls: type, prefix: str) -> list[str]:
    hints = typing.get_type_hints(cls, include_extras=True)
    names: list[str] = []
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        inner = [t for t in typing.get_args(hint) if dataclasses.is_dataclass(t)]
        if dataclasses.is_dataclass(hint) or inner:
            names += _numeric_fields(hint if dataclasses.is_dataclass(hint) else inner[0],
                                     f"{prefix}{f.name}.")
        elif "float" in str(hint) and "tuple" not in str(hint):
            names.append(prefix + f.name)
    return names


def parameter_names() -> list[str]:
    """Every scalar numeric vehicle parameter as a dotted key (``mass_kg``,
    ``body.drag_coefficient``, ``motor.losses.copper_loss_w_per_nm``…), the keys of
    :meth:`Vehicle.with_updates` and of parameter sweeps."""
    return [n for n in _numeric_fields(Vehicle, "") if not n.startswith("motor.efficiency_map")]


def vehicle_from_dict(data: Mapping[str, Any], source: str = "") -> Vehicle:
    """Build and validate a :class:`Vehicle` from nested dicts (a parsed vehicle file).

    Raises
    ------
    InputError
        With *source* (a file name) and the dotted field in the message.
    """
    try:
        vehicle = _ADAPTER.validate_python(dict(data))
    except ValidationError as exc:
        raise InputError(validation_message(exc, source, Vehicle)) from None
    if not math.isfinite(vehicle.equivalent_mass_kg):  # pragma: no cover - guarded by bounds
        raise InputError(f"{source}: equivalent mass is not finite")
    return vehicle


def check_vehicle(vehicle: Any, name: str = "vehicle") -> Any:
    """*vehicle* if it is a :class:`tractive.Vehicle`, else :class:`InputError`."""
    if not isinstance(vehicle, Vehicle):
        raise InputError(f"{name} = {fmt(vehicle)[:60]}: expected a tractive.Vehicle "
                         "(tractive.load_vehicle gives one from a file or a preset name)")
    return vehicle

