"""The traction motor: its ratings and envelope, its loss model and its efficiency map (the
``[motor]`` section of a vehicle file).
"""

from __future__ import annotations

import dataclasses
from typing import Literal

from ..physics.powertrain import (
    CONSTANT_LOSS_W_PER_NM,
    COPPER_LOSS_W_PER_NM,
    IRON_FRACTION,
    WINDAGE_FRACTION,
    machine_loss_factors,
)
from ..units import (
    RPM_TO_RADPS,
)
from .fields import (
    MAX_MOTOR_SPEED_RPM,
    MAX_MOTOR_TORQUE_NM,
    Axis,
    Grid,
    num,
    parameters,
    strictly_increasing,
)


@parameters
class MotorLosses:
    r"""The default physical loss model of the motor and its inverter, scaled to the rating.

    .. math::

        P_{loss}(T, \omega) = k_c T^2 + k_i \lvert\omega\rvert + k_w \lvert\omega\rvert^3 + C

    copper losses ∝ T², iron losses rising with speed, friction and windage ∝ ω³ and a constant
    (Larminie & Lowry, *Electric Vehicle Technology Explained*, 2nd ed., §7.3.2), scaled to the
    motor's size and rating so that one set of values describes motors of any size:

    .. math::

        k_c = \frac{c_{cu}}{T_{peak}},\quad
        k_i = f_i\,\frac{P_{peak}}{\omega_{base}} = f_i\,T_{peak},\quad
        k_w = f_w\,\frac{P_{peak}}{\omega_{max}^3},\quad C = c_0\,T_{peak}

    The copper and constant losses scale with the motor's *size*, i.e. its torque rating (the
    copper volume and the inverter current), not with its power: the I²R loss at a given torque
    does not grow with the base speed. The copper loss at peak torque is c_cu·T_peak, the no-load
    iron loss at base speed f_i·P_peak. The same losses apply motoring and generating; none when
    the motor neither turns nor gives torque.

    The defaults are calibrated once, for all vehicles, on 87 EPA 2022 dynamometer tests of
    battery-electric cars (``benchmarks/calibrate_epa.py``, docs/validation.md): the copper and
    iron terms are fitted, windage and the constant are literature-sized and fixed.

    Attributes
    ----------
    copper_loss_w_per_nm : float
        Copper loss at peak torque, per N·m of peak torque [W/(N·m)] (58: 23 kW for a 400 N·m
        motor at 400 N·m).
    iron_fraction : float
        No-load iron loss at base speed, as a share of peak power [-].
    windage_fraction : float
        Friction and windage loss at maximum speed, as a share of peak power [-].
    constant_loss_w_per_nm : float
        Constant (inverter, controls) loss while running, per N·m of peak torque [W/(N·m)].
    """

    copper_loss_w_per_nm: num(ge=0.0, le=1000.0) = COPPER_LOSS_W_PER_NM
    iron_fraction: num(ge=0.0, le=0.5) = IRON_FRACTION
    windage_fraction: num(ge=0.0, le=0.5) = WINDAGE_FRACTION
    constant_loss_w_per_nm: num(ge=0.0, le=100.0) = CONSTANT_LOSS_W_PER_NM


@parameters
class EfficiencyMap:
    """A measured motor (and inverter) efficiency table over shaft speed and torque.

    Interpolated bilinearly, held constant beyond its edges. Motoring takes P_elec = P_mech/η,
    generating P_elec = P_mech·η (with the generating table when given, else the same one at |T|).

    Attributes
    ----------
    speed_rpm : tuple of float
        Shaft speeds, strictly increasing, 0 to 100 000 [rpm].
    torque_nm : tuple of float
        Shaft torques, strictly increasing, 0 to 10⁶ [N·m].
    efficiency : tuple of tuple of float
        One row per speed, one column per torque, each from 0.01 to 1 [-].
    generating_efficiency : tuple of tuple of float, optional
        The same shape, for generating.
    """

    speed_rpm: Axis
    torque_nm: Axis
    efficiency: Grid
    generating_efficiency: Grid | None = None

    def __post_init__(self) -> None:
        for name, top in (("speed_rpm", MAX_MOTOR_SPEED_RPM), ("torque_nm", MAX_MOTOR_TORQUE_NM)):
            axis = getattr(self, name)
            if not strictly_increasing(axis) or axis[0] < 0 or axis[-1] > top:
                raise ValueError(f"{name}: expected strictly increasing values from 0 to {top:g}")
        shape = (len(self.speed_rpm), len(self.torque_nm))
        for name in ("efficiency", "generating_efficiency"):
            grid = getattr(self, name)
            if grid is None:
                continue
            rows = [len(r) for r in grid]
            if len(grid) != shape[0] or any(n != shape[1] for n in rows):
                raise ValueError(
                    f"{name}: expected {shape[0]} rows (one per speed) of {shape[1]} values "
                    f"(one per torque), got {len(grid)} rows of {sorted(set(rows))} values"
                )
            for i, row in enumerate(grid):
                for j, eta in enumerate(row):
                    if not (0.01 <= eta <= 1.0):
                        raise ValueError(
                            f"{name}[{i}][{j}] = {eta!r}: expected an efficiency from 0.01 to 1"
                        )


@parameters
class Motor:
    """Traction motor (with its inverter), at its shaft.

    It can give T_max(ω) = min(peak_torque_nm, peak_power_w/ω) up to max_speed_rpm, motoring or
    generating.

    Attributes
    ----------
    inertia_kgm2 : float
        Rotor inertia J_M [kg·m²], 0 to 100.
    peak_power_w : float
        Peak shaft power [W], 100 W to 1 GW (large enough to stand for "not limiting").
    peak_torque_nm : float
        Peak shaft torque [N·m], 1 to 10⁶ (large enough to stand for "not limiting").
    max_speed_rpm : float
        Maximum shaft speed [rpm], 100 to 100 000.
    losses : MotorLosses
        The physical loss model, used unless an efficiency map is given. Its values describe a
        permanent-magnet machine; ``type`` and a second motor scale them
        (:attr:`effective_losses`).
    efficiency_map : EfficiencyMap or None
        A measured efficiency table, replacing the loss model.
    type : {"permanent_magnet", "induction", "wound_field"}
        The machine's technology, which shapes its losses
        (:func:`tractive.physics.powertrain.machine_loss_factors`): an induction or wound-field
        (electrically excited synchronous) machine loses twice the copper loss of a
        permanent-magnet machine at a torque (rotor cage or field winding), and, unpowered, none
        of the magnets' drag.
    secondary_type : {"none", "permanent_magnet", "induction", "wound_field"}
        The technology of a second motor on the other axle (AWD only), or "none". The ratings
        above are the two motors' sums. A second motor that drags unpowered (permanent magnet)
        runs with the first, sharing the torque; one that does not (induction, wound field) is
        off in light driving and the first carries the torque alone.
    secondary_share : float
        The second motor's share of the peak torque and power [-], above 0 and at most 0.9
        (0.4: Tesla Model 3 AWD front 158 of 377 kW, Volkswagen ID.4 AWD front 80 of 220 kW,
        Audi e-tron 55 front 135 of 300 kW, 0.35–0.45).
    secondary_drag_nm : float
        The second drive unit's load-independent drag at the motor's shaft [N·m], 0 to 1000:
        its reduction gear's oil churning, seals and bearings, which turn with the car whether
        the second motor is powered or not (the first drive unit's are in the loss model's
        iron term). It adds T_d·ω to the loss. Only with a ``secondary_type`` and without an
        efficiency map (a measured map holds all the losses: fold the second drive unit's drag
        into it).
    """

    inertia_kgm2: num(ge=0.0, le=100.0) = 0.05
    peak_power_w: num(ge=100.0, le=1e9) = 100_000.0
    peak_torque_nm: num(ge=1.0, le=MAX_MOTOR_TORQUE_NM) = 300.0
    max_speed_rpm: num(ge=100.0, le=MAX_MOTOR_SPEED_RPM) = 12_000.0
    losses: MotorLosses = MotorLosses()
    efficiency_map: EfficiencyMap | None = None
    type: Literal["permanent_magnet", "induction", "wound_field"] = "permanent_magnet"
    secondary_type: Literal["none", "permanent_magnet", "induction", "wound_field"] = "none"
    secondary_share: num(gt=0.0, le=0.9) = 0.4
    secondary_drag_nm: num(ge=0.0, le=1000.0) = 0.0

    def __post_init__(self) -> None:
        if self.secondary_drag_nm > 0.0 and self.secondary_type == "none":
            raise ValueError(
                f"secondary_drag_nm = {self.secondary_drag_nm:g} N·m with secondary_type = "
                "'none': expected a secondary_type for the second drive unit whose drag it is "
                "(or secondary_drag_nm = 0)")
        if self.secondary_drag_nm > 0.0 and self.efficiency_map is not None:
            raise ValueError(
                f"secondary_drag_nm = {self.secondary_drag_nm:g} N·m with an efficiency_map: "
                "expected secondary_drag_nm = 0 (the map replaces the loss model: fold the "
                "second drive unit's drag into the map's efficiencies)")

    @property
    def effective_losses(self) -> MotorLosses:
        """The loss parameters of all the motors as one, with the technology and a second
        motor folded in (:func:`tractive.physics.powertrain.machine_loss_factors`); ``losses``
        itself for one permanent-magnet motor."""
        if self.type == "permanent_magnet" and self.secondary_type == "none":
            return self.losses
        cu, fe, c0 = (float(x) for x in machine_loss_factors(
            self.type, self.secondary_type, self.secondary_share))
        lo = self.losses
        drag = 0.0 if self.secondary_type == "none" else self.secondary_drag_nm
        return dataclasses.replace(
            lo, copper_loss_w_per_nm=lo.copper_loss_w_per_nm * cu,
            iron_fraction=lo.iron_fraction * fe + drag / self.peak_torque_nm,
            constant_loss_w_per_nm=lo.constant_loss_w_per_nm * c0)

    @property
    def max_speed_radps(self) -> float:
        """Maximum shaft speed [rad/s]."""
        return self.max_speed_rpm * RPM_TO_RADPS

    @property
    def base_speed_radps(self) -> float:
        """Corner of the envelope, where peak torque meets peak power [rad/s]."""
        return self.peak_power_w / self.peak_torque_nm
