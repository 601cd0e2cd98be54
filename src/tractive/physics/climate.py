r"""The weather and the car: cabin climate control and a battery that feels the temperature.

Pure, vectorized functions (SI inside: temperatures in °C at the edges, K in the Arrhenius and
Carnot terms). The engine (:mod:`tractive.engine.kernels.loop`) evaluates the same equations inline
in its one time step; ``tests/engine_reference.py`` calls these functions to check it.

**The cabin** is one lumped heat capacity C at temperature T_c. It loses heat through its shell
(UA_shell) and with the outside air its ventilation takes in (ṁ·c_p), and gains the sun's and
the occupants' heat G; the HVAC adds Q (heating > 0, cooling < 0):

.. math::

    C\,\frac{dT_c}{dt} = Q + G - UA\,(T_c - T_a),\qquad UA = UA_{shell} + \dot m\,c_p

With Q held over a step of Δt this is solved exactly (:func:`first_order_step`):

.. math::

    T_c(t + \Delta t) = T_\infty + (T_c - T_\infty)\,e^{-UA\,\Delta t/C},\qquad
    T_\infty = T_a + \frac{Q + G}{UA}

The controller asks for the Q that brings the cabin to the set point at the end of the step
(:func:`heat_to_reach`), within the HVAC's thermal and electrical limits: an ideal controller
with saturation, so that a cold-soaked cabin warms at the heater's full power and then holds the
set point with the steady load UA·(T_set − T_a) − G.

**The HVAC's electrical power** is Q/COP plus the blower. A PTC heater's COP is its efficiency
(heat per electrical power, ≤ 1). A heat pump and the air conditioner reach a share η of the
Carnot COP between the cabin side and the outside, with the temperature lifts of their heat
exchangers (condenser ΔT_c = 15 K above the cabin air when heating, evaporator 10 K below the
outside; the A/C's evaporator 15 K below the cabin, its condenser 15 K above the outside):

.. math::

    COP_h = \eta_h\,\frac{T_{hi}}{T_{hi} - T_{lo}}
    \ (T_{hi} = T_{set} + 15\,K,\ T_{lo} = T_a - 10\,K),\qquad
    COP_c = \eta_c\,\frac{T_{lo}}{T_{hi} - T_{lo}}
    \ (T_{lo} = T_{set} - 15\,K,\ T_{hi} = T_a + 15\,K)

so the heating COP falls as the outside gets colder and the cooling COP as it gets hotter (the
Carnot-fraction form of FASTSim 3's ``HVACSystemForLumpedCabin``, ``frac_of_ideal_cop``). Both
are capped at :data:`MAX_COP`; a heat pump never does worse than the PTC heater (which takes over
below its lowest ambient temperature).

**The battery** at cell temperature T_b: internal resistance and usable capacity are
Arrhenius-type in the absolute temperature (the charge-transfer and electrolyte resistance of
lithium-ion cells follow Arrhenius laws: Jow et al., *J. Electrochem. Soc.* 165 (2018) A361;
the capacity delivered at low temperature falls with them, Jaguemont et al., *Applied Energy*
164 (2016) 99),

.. math::

    \frac{R(T_b)}{R_{ref}} = \exp\!\left[\frac{E_R}{\mathcal R}\left(\frac1{T_b} -
    \frac1{T_{ref}}\right)\right],\qquad
    f_Q(T_b) = \min\!\left(1,\ \exp\!\left[-\frac{E_Q}{\mathcal R}\left(\frac1{T_b} -
    \frac1{T_{ref}}\right)\right]\right)

and the charge power is derated linearly from full at T_full to none at T_zero (charging a cold
cell plates lithium; cell makers allow full-rate charging above 0 °C only). The pack is a lumped
heat capacity warmed by its own R·I² loss and its heater, cooled towards the outside:
C_b dT_b/dt = R I² + P_heater − UA_b (T_b − T_a), solved per step as the cabin is.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..units import CELSIUS_ZERO_K
from .forces import air_density

if TYPE_CHECKING:  # only for the annotations: the physics reads a vehicle by attribute
    from ..vehicle.params import Vehicle

#: Bounds of every temperature the models accept and a vehicle file may give [°C].
MIN_TEMPERATURE_C, MAX_TEMPERATURE_C = -50.0, 60.0

__all__ = [
    "AIR_HEAT_CAPACITY_J_PER_KGK",
    "GAS_CONSTANT_J_PER_MOLK",
    "MAX_COP",
    "MAX_TEMPERATURE_C",
    "MIN_TEMPERATURE_C",
    "ambient_air_density",
    "battery_heater_power",
    "cabin_conductance",
    "cabin_gains",
    "capacity_factor",
    "charge_power_factor",
    "cooling_cop",
    "first_order_step",
    "heat_to_reach",
    "heating_cop",
    "hvac_step",
    "resistance_factor",
    "with_climate",
]

Array = NDArray[np.float64]

#: Molar gas constant [J/(mol·K)] (CODATA 2018, exact).
GAS_CONSTANT_J_PER_MOLK = 8.314462618
#: Specific heat of air at constant pressure near 300 K [J/(kg·K)] (Incropera, Table A.4).
AIR_HEAT_CAPACITY_J_PER_KGK = 1007.0
#: Highest COP the heat pump or the air conditioner is credited with [-].
MAX_COP = 8.0
#: Temperature lifts of the heat exchangers [K] (see the module docstring).
HEATING_CONDENSER_LIFT_K, HEATING_EVAPORATOR_LIFT_K = 15.0, 10.0
COOLING_EVAPORATOR_LIFT_K, COOLING_CONDENSER_LIFT_K = 15.0, 15.0


def _a(x: ArrayLike) -> Array:
    return np.asarray(x, dtype=float)


def ambient_air_density(temperature_c: ArrayLike, pressure_pa: ArrayLike | None = None,
                        altitude_m: ArrayLike = 0.0) -> Array:
    r"""Density of the outside air [kg/m³] by the ideal-gas law, ρ = p/(R_air·T)
    (:func:`tractive.physics.forces.air_density`; p the ISA pressure at *altitude_m* when
    omitted)."""
    return air_density(_a(temperature_c) + CELSIUS_ZERO_K, pressure_pa, altitude_m)


def cabin_conductance(shell_conductance_w_per_k: ArrayLike,
                      fresh_air_kg_per_s: ArrayLike) -> Array:
    r"""Heat loss of the cabin per kelvin of inside-outside difference [W/K]:
    UA = UA_shell + ṁ·c_p."""
    return _a(shell_conductance_w_per_k) + _a(fresh_air_kg_per_s) * AIR_HEAT_CAPACITY_J_PER_KGK


def cabin_gains(solar_irradiance_w_per_m2: ArrayLike, solar_area_m2: ArrayLike,
                occupants: ArrayLike, heat_per_occupant_w: ArrayLike) -> Array:
    r"""Heat the sun and the occupants give the cabin [W]: G = I·A_sun + n·q_occ."""
    return (_a(solar_irradiance_w_per_m2) * _a(solar_area_m2)
            + _a(occupants) * _a(heat_per_occupant_w))


def first_order_step(temperature_c: ArrayLike, ambient_c: ArrayLike, source_w: ArrayLike,
                     conductance_w_per_k: ArrayLike, capacity_j_per_k: ArrayLike,
                     dt_s: ArrayLike) -> Array:
    r"""Temperature after Δt of a lumped heat capacity with a constant heat source [°C].

    .. math::

        C\,\frac{dT}{dt} = S - UA\,(T - T_a)\ \Rightarrow\
        T(\Delta t) = T_\infty + (T - T_\infty)\,e^{-UA\,\Delta t/C},\quad T_\infty = T_a + S/UA

    exactly (and T + S·Δt/C when UA = 0), evaluated as T + (T_a − T)·x·φ + S·(Δt/C)·φ with
    x = UA·Δt/C and φ = (1 − e^(−x))/x, accurate for any UA ≥ 0.
    """
    t, ta, s = _a(temperature_c), _a(ambient_c), _a(source_w)
    x, phi, d_over_c = _decay(conductance_w_per_k, capacity_j_per_k, dt_s)
    return t + (ta - t) * x * phi + s * d_over_c * phi


def _decay(conductance_w_per_k: ArrayLike, capacity_j_per_k: ArrayLike,
           dt_s: ArrayLike) -> tuple[Array, Array, Array]:
    """x = UA·Δt/C, φ = (1 − e^(−x))/x (1 at x = 0) and Δt/C: the step's exact solution as
    T + (T_a − T)·x·φ + S·(Δt/C)·φ, which stays accurate however small UA is."""
    d_over_c = _a(dt_s) / _a(capacity_j_per_k)
    x = _a(conductance_w_per_k) * d_over_c
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(x > 0.0, -np.expm1(-x) / np.where(x > 0.0, x, 1.0), 1.0)
    return x, phi, d_over_c


def heat_to_reach(temperature_c: ArrayLike, ambient_c: ArrayLike, target_c: ArrayLike,
                  gains_w: ArrayLike, conductance_w_per_k: ArrayLike,
                  capacity_j_per_k: ArrayLike, dt_s: ArrayLike) -> Array:
    r"""The constant heat [W] that brings a lumped capacity from *temperature_c* to *target_c*
    in Δt (the inverse of :func:`first_order_step`): with e = exp(−UA·Δt/C),

    .. math:: Q = UA\left(\frac{T_{set} - T\,e}{1 - e} - T_a\right) - G

    (C·(T_set − T)/Δt − G when UA = 0; evaluated in the form of :func:`first_order_step`).
    Negative: cooling.
    """
    t, ta, ts, g = _a(temperature_c), _a(ambient_c), _a(target_c), _a(gains_w)
    x, phi, d_over_c = _decay(conductance_w_per_k, capacity_j_per_k, dt_s)
    return (ts - t - (ta - t) * x * phi) / (d_over_c * phi) - g


def heating_cop(ambient_c: ArrayLike, setpoint_c: ArrayLike, heater: str = "ptc",
                ptc_efficiency: ArrayLike = 1.0, carnot_fraction: ArrayLike = 0.4,
                min_ambient_c: ArrayLike = -15.0) -> Array:
    r"""Heat per electrical power of the heater [-] (module docstring): the PTC heater's
    efficiency, or for a heat pump η_h·T_hi/(T_hi − T_lo), at least the PTC's and at most
    :data:`MAX_COP`, and the PTC's below *min_ambient_c*."""
    ptc = np.broadcast_to(_a(ptc_efficiency), np.broadcast_shapes(np.shape(ambient_c),
                                                                   np.shape(setpoint_c))) * 1.0
    if heater == "ptc":
        return ptc
    t_hi = _a(setpoint_c) + CELSIUS_ZERO_K + HEATING_CONDENSER_LIFT_K
    t_lo = _a(ambient_c) + CELSIUS_ZERO_K - HEATING_EVAPORATOR_LIFT_K
    lift = t_hi - t_lo
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(lift > 0.0, _a(carnot_fraction) * t_hi / lift, MAX_COP)
    cop = np.clip(cop, ptc, MAX_COP)
    return np.where(_a(ambient_c) < _a(min_ambient_c), ptc, cop)


def cooling_cop(ambient_c: ArrayLike, setpoint_c: ArrayLike,
                carnot_fraction: ArrayLike = 0.3) -> Array:
    r"""Heat removed per electrical power of the air conditioner [-]:
    η_c·T_lo/(T_hi − T_lo), T_lo = T_set − 15 K, T_hi = T_a + 15 K, at most :data:`MAX_COP`."""
    t_lo = _a(setpoint_c) + CELSIUS_ZERO_K - COOLING_EVAPORATOR_LIFT_K
    t_hi = _a(ambient_c) + CELSIUS_ZERO_K + COOLING_CONDENSER_LIFT_K
    lift = t_hi - t_lo
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(lift > 0.0, _a(carnot_fraction) * t_lo / lift, MAX_COP)
    return np.minimum(cop, MAX_COP)


def hvac_step(cabin_c: ArrayLike, ambient_c: ArrayLike, dt_s: ArrayLike, *,
              setpoint_c: ArrayLike, conductance_w_per_k: ArrayLike, gains_w: ArrayLike,
              capacity_j_per_k: ArrayLike, cop_heating: ArrayLike, cop_cooling: ArrayLike,
              max_heating_power_w: ArrayLike, max_cooling_power_w: ArrayLike,
              max_electrical_power_w: ArrayLike, blower_power_w: ArrayLike
              ) -> tuple[Array, Array]:
    r"""(heat Q [W], electrical power [W]) of the climate control over one step.

    Q is :func:`heat_to_reach` of the set point, within the thermal limits and the electrical
    one: heating at most min(Q_heat,max, (P_el,max − P_blower)·COP_h), cooling at most
    min(Q_cool,max, (P_el,max − P_blower)·COP_c). The electrical power is P_blower + Q/COP_h
    heating, P_blower + |Q|/COP_c cooling.
    """
    need = heat_to_reach(cabin_c, ambient_c, setpoint_c, gains_w, conductance_w_per_k,
                         capacity_j_per_k, dt_s)
    room = np.maximum(_a(max_electrical_power_w) - _a(blower_power_w), 0.0)
    heat_max = np.minimum(_a(max_heating_power_w), room * _a(cop_heating))
    cool_max = np.minimum(_a(max_cooling_power_w), room * _a(cop_cooling))
    q = np.clip(need, -cool_max, heat_max)
    electric = _a(blower_power_w) + np.where(q > 0.0, q / _a(cop_heating),
                                             -q / _a(cop_cooling))
    return q, electric


def resistance_factor(temperature_c: ArrayLike, activation_energy_j_per_mol: ArrayLike,
                      reference_c: ArrayLike) -> Array:
    r"""R(T)/R(T_ref) = exp[E_R/𝓡 · (1/T − 1/T_ref)] [-] (module docstring)."""
    t = _a(temperature_c) + CELSIUS_ZERO_K
    t_ref = _a(reference_c) + CELSIUS_ZERO_K
    return np.exp(_a(activation_energy_j_per_mol) / GAS_CONSTANT_J_PER_MOLK
                  * (1.0 / t - 1.0 / t_ref))


def capacity_factor(temperature_c: ArrayLike, activation_energy_j_per_mol: ArrayLike,
                    reference_c: ArrayLike) -> Array:
    r"""Share of the usable energy a cell at T gives [-]:
    min(1, exp[−E_Q/𝓡 · (1/T − 1/T_ref)])."""
    t = _a(temperature_c) + CELSIUS_ZERO_K
    t_ref = _a(reference_c) + CELSIUS_ZERO_K
    return np.minimum(1.0, np.exp(-_a(activation_energy_j_per_mol) / GAS_CONSTANT_J_PER_MOLK
                                  * (1.0 / t - 1.0 / t_ref)))


def charge_power_factor(temperature_c: ArrayLike, zero_c: ArrayLike,
                        full_c: ArrayLike) -> Array:
    r"""Share of the charge (regeneration) power a cell at T takes [-]: 0 at or below T_zero,
    1 from T_full, linear in between."""
    t, z, f = _a(temperature_c), _a(zero_c), _a(full_c)
    return np.clip((t - z) / (f - z), 0.0, 1.0)


def hot_power_factor(temperature_c: ArrayLike, derate_start_c: ArrayLike,
                     max_c: ArrayLike) -> Array:
    r"""Share of its power a hot pack gives or takes [-]: 1 up to T_derate, 0 from T_max, linear
    in between (the battery management's derating that keeps the cells below T_max).

    .. math:: f_h(T) = \min\bigl(1,\ \max\bigl(0,\ (T_{max} - T)/(T_{max} - T_{derate})\bigr)\bigr)
    """
    t, a, z = _a(temperature_c), _a(derate_start_c), _a(max_c)
    return np.clip((z - t) / (z - a), 0.0, 1.0)


def battery_heater_power(temperature_c: ArrayLike, ambient_c: ArrayLike,
                         setpoint_c: ArrayLike, heater_power_w: ArrayLike,
                         conductance_w_per_k: ArrayLike, capacity_j_per_k: ArrayLike,
                         dt_s: ArrayLike) -> Array:
    r"""Power of the pack heater over a step [W]: what brings the pack to its set point at the
    end of the step (:func:`heat_to_reach`, its own loss not counted), within [0, P_heater]."""
    need = heat_to_reach(temperature_c, ambient_c, setpoint_c, 0.0, conductance_w_per_k,
                         capacity_j_per_k, dt_s)
    return np.clip(need, 0.0, _a(heater_power_w))


def _check_temperature(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or not MIN_TEMPERATURE_C <= value <= MAX_TEMPERATURE_C:
        raise InputError(f"{name} {value!r}: expected a temperature from "
                         f"{MIN_TEMPERATURE_C:g} to {MAX_TEMPERATURE_C:g} °C")
    return float(value)


def with_climate(vehicle: Vehicle, ambient_c: float | None = None, hvac: bool | None = None, *,
                 keep_density: bool = False, option: str = "ambient_c") -> Vehicle:
    """The vehicle in other weather, or with its climate control switched on or off.

    Parameters
    ----------
    vehicle : Vehicle
    ambient_c : float, optional
        Outside temperature [°C], −50 to +60: sets ``environment.ambient_temperature_c``,
        switches the battery's temperature model on (``battery_thermal.enabled``) and, unless
        *keep_density*, sets the air density by the ideal-gas law at that temperature and the
        environment's pressure (:func:`ambient_air_density`).
    hvac : bool, optional
        Sets ``hvac.enabled``.
    keep_density : bool
        Keep the vehicle's air density (a vehicle file that gives it explicitly).
    option : str
        The flag or argument named in an error message.

    Returns
    -------
    Vehicle
        A new, validated vehicle (the same one when nothing changes).
    """
    updates: dict[str, Any] = {}
    if ambient_c is not None:
        t = _check_temperature(ambient_c, option)
        env = vehicle.environment
        updates["environment.ambient_temperature_c"] = t
        updates["battery_thermal.enabled"] = True
        if not keep_density:
            updates["environment.air_density_kg_per_m3"] = float(
                ambient_air_density(t, env.pressure_pa, env.altitude_m))
    if hvac is not None:
        if not isinstance(hvac, bool):
            raise InputError(f"hvac = {hvac!r}: expected True or False (on or off)")
        updates["hvac.enabled"] = hvac
    return vehicle.with_updates(updates) if updates else vehicle
