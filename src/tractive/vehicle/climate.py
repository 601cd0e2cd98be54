"""The surroundings and the climate control: ambient conditions and air density, the cabin's
HVAC and the pack's thermal model (``[environment]``, ``[hvac]``, ``[battery_thermal]``).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ..physics.climate import MAX_TEMPERATURE_C, MIN_TEMPERATURE_C
from ..units import (
    LECTURE_AIR_DENSITY_KG_PER_M3,
    LECTURE_GRAVITY_MPS2,
)
from .fields import num, parameters

#: Ambient temperature of a standard test [°C]: the WLTP Type 1 test's 23 °C (UN GTR No. 15,
#: 296 K ± 5 K), within the EPA FTP's 20–30 °C (40 CFR 86.130-78).
STANDARD_AMBIENT_C = 23.0
#: Bounds of every temperature a vehicle file gives [°C] (those the climate models accept).
Temperature = num(ge=MIN_TEMPERATURE_C, le=MAX_TEMPERATURE_C)


@parameters
class Environment:
    """Air, gravity and the weather.

    Attributes
    ----------
    air_density_kg_per_m3 : float
        ρ [kg/m³], above 0 and at most 2; the lecture's 1.25 by default. A vehicle file that
        gives the ambient temperature, pressure or altitude but not the density gets the density
        of the ideal-gas law, ρ = p/(R·T) (:func:`tractive.physics.forces.air_density`,
        :mod:`tractive.vehicle.derive`).
    gravity_mps2 : float
        g [m/s²], 1 to 30 (the Moon's 1.62 to beyond Jupiter's); the lecture's 9.81 by default.
    wind_speed_mps : float
        Wind along the road [m/s], −100 to 100; positive is a headwind, opposing the motion.
    ambient_temperature_c : float
        Outside air temperature [°C], −50 to +60; 23 °C by default, the WLTP Type 1 test's
        temperature (UN GTR No. 15), within the EPA FTP's 20–30 °C. It drives the cabin's heat
        load (:class:`Hvac`) and the battery's temperature (:class:`BatteryThermal`).
    pressure_pa : float or None
        Static air pressure [Pa], 30 000 to 110 000; when omitted, the ISA pressure at
        *altitude_m* (:func:`tractive.physics.forces.pressure_at_altitude`).
    altitude_m : float
        Altitude above sea level [m], −500 to 6000 (for the ISA pressure).
    """

    air_density_kg_per_m3: num(gt=0.0, le=2.0) = LECTURE_AIR_DENSITY_KG_PER_M3
    gravity_mps2: num(ge=1.0, le=30.0) = LECTURE_GRAVITY_MPS2
    wind_speed_mps: num(ge=-100.0, le=100.0) = 0.0
    ambient_temperature_c: Temperature = STANDARD_AMBIENT_C
    pressure_pa: num(ge=30_000.0, le=110_000.0) | None = None
    altitude_m: num(ge=-500.0, le=6000.0) = 0.0


@parameters
class Hvac:
    r"""Cabin climate control: a lumped cabin, its heat load, and a heater or air conditioner.

    The cabin (heat capacity C) exchanges heat with the outside through its shell (UA_shell) and
    the fresh air it takes in (ṁ·c_p), gains the sun's and the occupants' heat, and the HVAC adds
    Q (positive heating, negative cooling):

    .. math::

        C\,\frac{dT_c}{dt} = Q + (UA_{shell} + \dot m c_p)(T_a - T_c) + G_{sun} + G_{occ}

    (:mod:`tractive.physics.climate`). Q brings the cabin to the set point as fast as the thermal
    and electrical limits allow. The electrical power is Q/COP (a PTC heater: COP = its efficiency;
    a heat pump or the air conditioner: a share of the Carnot COP between the cabin and the
    outside, falling as the outside gets colder, or hotter) plus the blower.

    Defaults: set point 22 °C and the cabin's heat capacity from FASTSim 3.1's thermal 2020
    Chevrolet Bolt EV (295.15 K, 74 400 J/K); the electrical limit of its HVAC (5 kW); occupant
    heat 70 W sensible (ASHRAE Handbook — Fundamentals, ch. 18, seated, light work); the rest
    see docs/vehicle-file.md and docs/validation.md.

    Attributes
    ----------
    enabled : bool
        Whether the climate control runs (off by default, as in the standard dynamometer tests).
    setpoint_c : float
        Cabin set point [°C], 10 to 35.
    heater : {"ptc", "heat_pump"}
        A resistive (PTC) heater, or a heat pump (the PTC heater below heat_pump_min_ambient_c).
    shell_conductance_w_per_k : float
        UA of the cabin's shell (roof, doors, glass) [W/K], 0 to 2000.
    fresh_air_kg_per_s : float
        Outside air the ventilation takes in [kg/s], 0 to 1.
    solar_irradiance_w_per_m2 : float
        Sunshine on the car [W/m²], 0 to 1500 (EPA SC03: 850 W/m²).
    solar_area_m2 : float
        Effective area through which the sun heats the cabin (glazing area × transmittance)
        [m²], 0 to 20.
    occupants : float
        People in the car, 0 to 100.
    heat_per_occupant_w : float
        Sensible heat of one occupant [W], 0 to 500.
    cabin_heat_capacity_j_per_k : float
        C of the cabin (air, seats, trim) [J/K], 1000 to 10⁷.
    cabin_initial_c : float or None
        Cabin temperature at the start [°C]; the ambient temperature (a soak) when omitted.
    max_heating_power_w, max_cooling_power_w : float
        Most heat the HVAC adds or removes [W], 0 to 50 000.
    max_electrical_power_w : float
        Most electrical power the HVAC draws, blower included [W], 0 to 50 000, at least
        blower_power_w (the heater or compressor gets what the blower leaves).
    ptc_efficiency : float
        Heat per electrical power of the PTC heater [-], above 0 and at most 1.
    heat_pump_carnot_fraction, cooling_carnot_fraction : float
        Share of the Carnot COP the heat pump and the air conditioner reach [-], above 0 and at
        most 1 (COP ≤ 0 is refused).
    heat_pump_min_ambient_c : float
        Below this outside temperature the heat pump stops and the PTC heater heats [°C].
    blower_power_w : float
        Electrical power of the blower while the HVAC runs [W], 0 to 2000 and at most
        max_electrical_power_w.
    """

    enabled: bool = Field(default=False, strict=True)
    setpoint_c: num(ge=10.0, le=35.0) = 22.0
    heater: Literal["ptc", "heat_pump"] = "ptc"
    shell_conductance_w_per_k: num(ge=0.0, le=2000.0) = 80.0
    fresh_air_kg_per_s: num(ge=0.0, le=1.0) = 0.03
    solar_irradiance_w_per_m2: num(ge=0.0, le=1500.0) = 0.0
    solar_area_m2: num(ge=0.0, le=20.0) = 1.0
    occupants: num(ge=0.0, le=100.0) = 1.0
    heat_per_occupant_w: num(ge=0.0, le=500.0) = 70.0
    cabin_heat_capacity_j_per_k: num(ge=1000.0, le=1e7) = 74_400.0
    cabin_initial_c: Temperature | None = None
    max_heating_power_w: num(ge=0.0, le=50_000.0) = 6000.0
    max_cooling_power_w: num(ge=0.0, le=50_000.0) = 6000.0
    max_electrical_power_w: num(ge=0.0, le=50_000.0) = 5000.0
    ptc_efficiency: num(gt=0.0, le=1.0) = 1.0
    heat_pump_carnot_fraction: num(gt=0.0, le=1.0) = 0.4
    cooling_carnot_fraction: num(gt=0.0, le=1.0) = 0.3
    heat_pump_min_ambient_c: Temperature = -15.0
    blower_power_w: num(ge=0.0, le=2000.0) = 150.0

    def __post_init__(self) -> None:
        # the electrical limit holds the heater's or compressor's power to what the blower
        # leaves; a blower beyond it would draw more than the limit on its own
        if self.blower_power_w > self.max_electrical_power_w:
            raise ValueError(
                f"blower_power_w = {self.blower_power_w:g} W above max_electrical_power_w = "
                f"{self.max_electrical_power_w:g} W: expected blower_power_w ≤ "
                "max_electrical_power_w (the limit is the most the HVAC draws, blower included)")


@parameters
class BatteryThermal:
    r"""The battery's temperature and what it does to the battery.

    The pack (heat capacity C_b) is warmed by its own R·I² loss and a heater, and exchanges heat
    with the outside (UA_b):

    .. math:: C_b\,\frac{dT_b}{dt} = R I^2 + P_{heater} - UA_b\,(T_b - T_a)

    At cell temperature T_b the internal resistance and the usable capacity are Arrhenius-type
    (:mod:`tractive.physics.climate`),

    .. math::

        R(T) = R\,e^{\frac{E_R}{\mathcal R}\left(\frac1T - \frac1{T_{ref}}\right)},\qquad
        f_Q(T) = \min\left(1,\
        e^{-\frac{E_Q}{\mathcal R}\left(\frac1T - \frac1{T_{ref}}\right)}\right)

    (f_Q shrinks the SOC window from below), and the charge power (regeneration), at most
    max_charge_c_rate·E_usable, is derated linearly from full at charge_full_c to none at
    charge_zero_c (lithium plating: cells are
    charged above 0 °C at their full rate only).

    Defaults: heat capacity and conductance of FASTSim 3.1's thermal 2020 Chevrolet Bolt EV
    (193 500 J/K, 58.3 W/K); E_R fitted to that resource's battery efficiency over temperature
    at 1 C (0 °C against 23 °C: R ×1.65); E_Q an assumption, f_Q(−20 °C) = 0.90, of the order
    of what reviews report for NMC cells at moderate rates (Jaguemont et al., *Applied Energy*
    164 (2016) 99); docs/validation.md compares the result with measured range.

    Attributes
    ----------
    enabled : bool
        Whether the battery's temperature is simulated (off by default: the battery is at the
        reference temperature, as in the standard tests; on when a vehicle file gives
        ``environment.ambient_temperature_c``, or with ``--ambient-c``).
    reference_temperature_c : float
        Temperature at which ``battery.internal_resistance_ohm`` and the usable energy hold [°C].
    resistance_activation_energy_j_per_mol : float
        E_R [J/mol], 0 to 200 000.
    capacity_activation_energy_j_per_mol : float
        E_Q [J/mol], 0 to 100 000.
    heat_capacity_j_per_k : float
        C_b [J/K], 1000 to 10⁸.
    conductance_to_ambient_w_per_k : float
        UA_b [W/K], 0 to 10 000.
    initial_temperature_c : float or None
        Pack temperature at the start [°C]; the ambient temperature (a soak) when omitted.
    heater_power_w : float
        Electrical power of the pack heater [W], 0 to 50 000 (0: none).
    heater_setpoint_c : float
        The heater holds the pack at this temperature at least [°C], −20 to 45.
    charge_zero_c, charge_full_c : float
        Charge (regeneration) power is none at or below charge_zero_c and full from charge_full_c
        up [°C], linear in between.
    max_charge_c_rate : float
        The full charge power of a warm pack, as a rate of its usable energy [1/h], above 0 and
        at most 20 (2: 100 kW for 50 kWh); the charge power is at most
        f_c(T_b)·rate·E_usable (and ``battery.max_charge_power_w``).
    derate_start_c, max_temperature_c : float
        A hot pack's power, discharge and charge, is derated linearly from full at
        derate_start_c to none at max_temperature_c [°C] (45 and 60 °C: the management system
        keeps the cells within their safe range, about −20 to 60 °C, best below 45 °C;
        Automotive World, "Temperature remains a key challenge for battery-electric CVs",
        2023): a pack that would heat beyond it stops giving power, it does not drive on.
    """

    enabled: bool = Field(default=False, strict=True)
    reference_temperature_c: Temperature = STANDARD_AMBIENT_C
    resistance_activation_energy_j_per_mol: num(ge=0.0, le=200_000.0) = 14_600.0
    capacity_activation_energy_j_per_mol: num(ge=0.0, le=100_000.0) = 1_500.0
    heat_capacity_j_per_k: num(ge=1000.0, le=1e8) = 193_500.0
    conductance_to_ambient_w_per_k: num(ge=0.0, le=10_000.0) = 58.3
    initial_temperature_c: Temperature | None = None
    heater_power_w: num(ge=0.0, le=50_000.0) = 0.0
    heater_setpoint_c: num(ge=-20.0, le=45.0) = 7.0
    charge_zero_c: Temperature = -20.0
    charge_full_c: Temperature = 10.0
    max_charge_c_rate: num(gt=0.0, le=20.0) = 2.0
    derate_start_c: Temperature = 45.0
    max_temperature_c: Temperature = 60.0

    def __post_init__(self) -> None:
        if self.charge_zero_c >= self.charge_full_c:
            raise ValueError(
                f"charge_zero_c = {self.charge_zero_c:g} not below charge_full_c = "
                f"{self.charge_full_c:g}: expected zero < full"
            )
        if self.derate_start_c >= self.max_temperature_c:
            raise ValueError(
                f"derate_start_c = {self.derate_start_c:g} not below max_temperature_c = "
                f"{self.max_temperature_c:g}: expected the derating to start below the pack's "
                "highest temperature"
            )
