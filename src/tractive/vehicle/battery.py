"""The battery and what draws on it or fills it: the pack and its OCV curve, regenerative
braking, the auxiliary load and the charger (``[battery]``, ``[regen]``, ``[auxiliary]``,
``[charger]``).
"""

from __future__ import annotations

from ..units import (
    KWH_TO_J,
)
from .fields import Axis, Fraction, num, parameters, strictly_increasing

#: Open-circuit voltage of a generic NMC lithium-ion cell over SOC, normalized to its 3.7 V
#: nominal (shape after typical NMC/graphite cell data, e.g. Samsung INR18650-25R at C/20).
DEFAULT_OCV_SOC = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
DEFAULT_OCV_PER_NOMINAL = tuple(
    v / 3.7 for v in (3.00, 3.30, 3.45, 3.55, 3.62, 3.67, 3.72, 3.79, 3.87, 3.95, 4.05, 4.18)
)
#: Share of the power lost in the internal resistance at a 1 C discharge, for the default
#: resistance (R = f·V_nom²/E_usable·1 h): about 3 % for automotive packs.
DEFAULT_LOSS_AT_1C = 0.03


@parameters
class Battery:
    """Traction battery: an open-circuit voltage curve over SOC behind an internal resistance.

    Attributes
    ----------
    usable_energy_kwh : float
        Energy available between soc_min and soc_max, at open-circuit voltage [kWh], 0.05 to
        10 000.
    max_discharge_power_w : float
        Most power the battery can give at its terminals [W], 100 W to 1 TW (default 1 GW: not
        limiting).
    max_charge_power_w : float
        Most power it can take back at its terminals, e.g. from regeneration [W], above 0 and at
        most 1 TW (default: not limiting).
    soc_min, soc_max : float
        The usable SOC window [-], 0 ≤ soc_min < soc_max ≤ 1.
    initial_soc : float or None
        SOC at the start of a simulation [-]; soc_max when omitted.
    nominal_voltage_v : float
        Nominal pack voltage [V], 10 to 2000; scales the default OCV curve.
    internal_resistance_ohm : float or None
        Pack resistance [Ω], 0 to 100; when omitted, the resistance that loses 3 % of the power
        at 1 C, R = 0.03·V_nom²/(E_usable/1 h).
    ocv_soc, ocv_v : tuple of float or None
        The open-circuit voltage curve: SOC points (strictly increasing, spanning the window) and
        voltages [V] (above 0, at most 3000, never falling as the SOC rises: a cell's OCV does
        not drop as it is charged; flat segments allowed); when omitted, a generic NMC curve
        scaled to nominal_voltage_v.
    """

    usable_energy_kwh: num(ge=0.05, le=10_000.0) = 50.0
    max_discharge_power_w: num(ge=100.0, le=1e12) = 1e9
    max_charge_power_w: num(gt=0.0, le=1e12) = 1e9
    soc_min: Fraction = 0.05
    soc_max: Fraction = 0.95
    initial_soc: Fraction | None = None
    nominal_voltage_v: num(ge=10.0, le=2000.0) = 360.0
    internal_resistance_ohm: num(ge=0.0, le=100.0) | None = None
    ocv_soc: Axis | None = None
    ocv_v: Axis | None = None

    def __post_init__(self) -> None:
        if not self.soc_min < self.soc_max:
            raise ValueError(
                f"soc_min = {self.soc_min:g} and soc_max = {self.soc_max:g}: expected "
                "soc_min < soc_max (an SOC window)"
            )
        if self.initial_soc is not None and not (
            self.soc_min <= self.initial_soc <= self.soc_max
        ):
            raise ValueError(
                f"initial_soc = {self.initial_soc:g}: expected a value in the window "
                f"[{self.soc_min:g}, {self.soc_max:g}]"
            )
        if (self.ocv_soc is None) != (self.ocv_v is None):
            raise ValueError("ocv_soc and ocv_v: give both (the curve) or neither")
        if self.ocv_soc is not None and self.ocv_v is not None:
            if len(self.ocv_soc) != len(self.ocv_v):
                raise ValueError(
                    f"ocv_soc has {len(self.ocv_soc)} points but ocv_v {len(self.ocv_v)}: "
                    "expected one voltage per SOC point"
                )
            if not strictly_increasing(self.ocv_soc):
                raise ValueError("ocv_soc: expected strictly increasing SOC points")
            if self.ocv_soc[0] > self.soc_min or self.ocv_soc[-1] < self.soc_max:
                raise ValueError(
                    f"ocv_soc spans [{self.ocv_soc[0]:g}, {self.ocv_soc[-1]:g}]: expected it to "
                    f"cover the window [{self.soc_min:g}, {self.soc_max:g}]"
                )
            if min(self.ocv_v) <= 0 or max(self.ocv_v) > 3000.0:
                raise ValueError("ocv_v: expected voltages above 0 and at most 3000 V")
            s, v = self.ocv_soc, self.ocv_v
            for i in range(len(v) - 1):
                if v[i + 1] < v[i]:
                    raise ValueError(
                        f"ocv_v falls from {v[i]:g} V at SOC {s[i]:g} to {v[i + 1]:g} V at SOC "
                        f"{s[i + 1]:g}: "
                        "expected an open-circuit voltage that never falls as the SOC rises "
                        "(flat segments allowed)")
            if self.ocv_soc[0] < 0 or self.ocv_soc[-1] > 1:
                raise ValueError("ocv_soc: expected SOC points from 0 to 1")

    @property
    def usable_energy_j(self) -> float:
        """Usable energy [J]."""
        return self.usable_energy_kwh * KWH_TO_J

    @property
    def start_soc(self) -> float:
        """SOC at the start of a simulation [-]."""
        return self.soc_max if self.initial_soc is None else self.initial_soc

    @property
    def ocv_curve(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The OCV curve (SOC points [-], voltages [V]) in use."""
        if self.ocv_soc is not None and self.ocv_v is not None:
            return self.ocv_soc, self.ocv_v
        return DEFAULT_OCV_SOC, tuple(x * self.nominal_voltage_v for x in DEFAULT_OCV_PER_NOMINAL)

    @property
    def resistance_ohm(self) -> float:
        """Internal resistance in use [Ω]."""
        if self.internal_resistance_ohm is not None:
            return self.internal_resistance_ohm
        return DEFAULT_LOSS_AT_1C * self.nominal_voltage_v**2 / (self.usable_energy_kwh * 1000.0)


@parameters
class Regen:
    """Regenerative braking.

    The motor takes the braking power the wheels give up, within its generating envelope and the
    battery's charge limit, times the driven axle's share and a low-speed fade; friction brakes take
    the rest.

    Attributes
    ----------
    driven_axle_braking_share : float
        Share of the braking the driven axle may take regeneratively [-]: 1 for series (blended)
        braking, where the motor brakes first and the friction brakes add what it cannot; the
        axle's brake-force share for a parallel system.
    fade_full_speed_mps : float
        Above this speed regeneration is not faded [m/s], 0 to 50.
    fade_zero_speed_mps : float
        Below this speed there is no regeneration [m/s], 0 to 50; linear in between.
    """

    driven_axle_braking_share: Fraction = 1.0
    fade_full_speed_mps: num(ge=0.0, le=50.0) = 3.0
    fade_zero_speed_mps: num(ge=0.0, le=50.0) = 0.5

    def __post_init__(self) -> None:
        if self.fade_zero_speed_mps > self.fade_full_speed_mps:
            raise ValueError(
                f"fade_zero_speed_mps = {self.fade_zero_speed_mps:g} above fade_full_speed_mps = "
                f"{self.fade_full_speed_mps:g}: expected zero ≤ full"
            )


@parameters
class Auxiliary:
    """Auxiliary (accessory) loads on the traction battery.

    Attributes
    ----------
    power_w : float
        Constant electrical load [W] (lights, controls, pumps; no climate control). The default
        300 W is the order of a dynamometer test's load with the climate control off (12 V
        electronics, coolant pumps, fans); see docs/validation.md.
    """

    power_w: num(ge=0.0, le=100_000.0) = 300.0


@parameters
class Charger:
    """The on-board charger, between the grid and the battery.

    Attributes
    ----------
    efficiency : float
        Battery energy in over grid energy drawn [-], 0.5 to 1. The default 0.90 is the wall-to-
        battery efficiency of Level 2 charging (the on-board charger plus the battery's own
        charging losses; 0.85–0.92 measured), and reproduces the EPA tests' wall energy
        (docs/validation.md).
    """

    efficiency: num(ge=0.5, le=1.0) = 0.9
