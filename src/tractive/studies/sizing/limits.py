"""Sizing: what no motor can change. The "any motor" variant of a base vehicle (a lossless
motor too strong to matter), the battery's power limit in words, the quickest 0–100 km/h any
motor gives within that power, and the best motor of the base's kind when no power meets
every target (the margins are not monotone in the power once the battery binds: a larger motor
loses more of the battery's power)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ...errors import InputError
from ...vehicle.params import Vehicle
from .estimates import V100_MPS
from .targets import SizingTargets

__all__ = [
    "ANY_MOTOR_NM",
    "ANY_MOTOR_W",
    "NoMotorError",
    "any_motor",
    "battery_limit_text",
    "battery_power_w",
    "best_power",
    "check_battery_accel",
    "check_battery_cycle",
    "fastest_accel_s",
    "least_root",
    "more_power_hint",
    "power_window",
]

#: Huge motor for the "can any motor do it" checks [W], [N·m].
ANY_MOTOR_W, ANY_MOTOR_NM = 5e7, 1e6
#: Relative tolerance of the refined motor power, torque and battery energy [-] (the sizing's
#: default).
_RTOL = 2e-4


class NoMotorError(InputError):
    """No motor power meets the performance targets (at that gear ratio)."""


def any_motor(base: Vehicle, gear: float, *, keep_battery: bool = False) -> Vehicle:
    """The base with a lossless motor too strong to matter at gear ratio *gear*; its battery
    never limits, unless *keep_battery* (then the base battery's power limits are kept)."""
    updates: dict[str, object] = {"motor.peak_power_w": ANY_MOTOR_W,
                                  "motor.peak_torque_nm": ANY_MOTOR_NM,
                                  "motor.efficiency_map": None,
                                  "motor.losses.copper_loss_w_per_nm": 0.0,
                                  "motor.losses.iron_fraction": 0.0,
                                  "motor.losses.windage_fraction": 0.0,
                                  "motor.losses.constant_loss_w_per_nm": 0.0,
                                  "drivetrain.gear_ratio": gear}
    if not keep_battery:
        updates.update({"battery.internal_resistance_ohm": 0.0,
                        "battery.max_discharge_power_w": 1e12})
    return base.with_updates(updates)


def battery_power_w(car: Vehicle) -> float:
    """The most electrical power *car*'s battery gives at the start of a run [W] (what the
    performance functions use): min(max_discharge_power_w, V_oc²/4R), V_oc at the starting
    charge, derated when the pack starts hot."""
    from ...physics.limits import WheelForceBounds

    return float(WheelForceBounds(car, 0.0).p_avail)


def battery_limit_text(car: Vehicle) -> str:
    """"at most 80.15 kW (V_oc²/4R = …)": the battery's power limit and where it comes from
    (R at the pack's starting temperature with its temperature model on,
    :func:`tractive.physics.limits.start_resistance_ohm`)."""
    from ...physics.limits import (
        start_resistance_ohm,
        start_temperature_c,
        start_window_bottom_soc,
    )
    from ...physics.powertrain import open_circuit_voltage

    bat = car.battery
    p = battery_power_w(car)
    if bat.start_soc <= bat.soc_min:
        return ("no traction power at all (it starts at the bottom of its window, "
                "start_soc ≤ soc_min)")
    if bat.start_soc <= start_window_bottom_soc(car):
        return ("no traction power at all (it starts at the bottom of the window its cold pack "
                "leaves)")
    soc, volts = bat.ocv_curve
    v = float(open_circuit_voltage(bat.start_soc, soc, volts))
    r = start_resistance_ohm(car)
    peak = v * v / (4.0 * r) if r > 0 else math.inf
    if bat.max_discharge_power_w <= peak:
        why = f"battery.max_discharge_power_w = {bat.max_discharge_power_w:.6g} W"
        full = bat.max_discharge_power_w
    else:
        given = "" if bat.internal_resistance_ohm is not None else " (derived)"
        if r != bat.resistance_ohm:   # R(T₀) of a pack that starts cold or warm
            given += (f", R at the pack's starting {start_temperature_c(car):.4g} °C; "
                      f"{bat.resistance_ohm:.4g} Ω at "
                      f"{car.battery_thermal.reference_temperature_c:g} °C")
        why = (f"V_oc²/4R = ({v:.4g} V)²/(4 × {r:.4g} Ω{given}), the open-circuit voltage at its "
               f"starting charge, SOC {bat.start_soc:g}")
        full = peak
    if p < full * (1.0 - 1e-6):
        why += f", derated from {full / 1000:.4g} kW by the pack's starting temperature"
    return f"at most {p / 1000:.4g} kW ({why})"


def more_power_hint(car: Vehicle) -> str:
    """What gives *car*'s battery more power, for an error's "expected …"."""
    bat = car.battery
    if bat.max_discharge_power_w <= battery_power_w(car) * (1.0 + 1e-6):
        return "a higher battery.max_discharge_power_w"
    return "a battery with more power: a lower internal_resistance_ohm or a higher voltage"


def fastest_accel_s(base: Vehicle, gear: float) -> float | None:
    """The quickest 0–100 km/h any motor gives *base* at gear ratio *gear* within its
    battery's power [s] (a lossless motor too strong to matter); None when none reaches
    100 km/h."""
    from ..performance import full_throttle

    run = full_throttle(any_motor(base, gear, keep_battery=True), target_mps=V100_MPS,
                        n_points=2, t_max_s=600.0)
    return run.duration_s if run.ended_by == "target speed" else None


def _whose_battery(car: Vehicle, range_km: float | None) -> str:
    if range_km is None:
        return f"the battery of {car.name!r}"
    return (f"the {car.battery.usable_energy_kwh:.4g} kWh battery the --range-km "
            f"{range_km:g} target sizes (its power grows with its energy; the battery is "
            "sized for the range and its cycle only)")


def check_battery_accel(car: Vehicle, gear: float, t_req: float, *,
                        range_km: float | None = None) -> None:
    r"""Refuse a 0–100 km/h time no motor gives within *car*'s battery (*range_km*: the
    battery was sized for that range): its power (:func:`fastest_accel_s`), or its energy, the
    window from the starting charge (:func:`tractive.studies.performance.window_energy_j`) too
    small for even an ideal motor's run (the check of
    :func:`tractive.studies.performance.acceleration_time_s`: the kinetic energy
    ½·m_eq·v² alone, or the run's chemical energy)."""
    from ..performance import (
        acceleration_time_s,
        full_throttle,
        performance_vehicle,
        run_battery_energy_j,
        window_energy_j,
    )

    whose = _whose_battery(car, range_km)
    if math.isfinite(battery_power_w(car)):
        best = fastest_accel_s(car, gear)
        if best is None or best > t_req:
            more = more_power_hint(car)
            took = ("no motor takes it to 100 km/h" if best is None
                    else f"even an ideal motor (any size, no losses) takes {best:.4g} s")
            expect = "a battery that can" if best is None else f"at least {best:.4g} s"
            raise InputError(
                f"--accel-0-100-s {t_req:g}: beyond {whose}, whatever the motor: it gives "
                f"{battery_limit_text(car)}, and within that {took}; expected {expect} (or "
                f"{more})")
    ideal = any_motor(car, gear, keep_battery=True)
    if acceleration_time_s(ideal, 0.0, V100_MPS) is not None:
        return
    run = full_throttle(ideal, target_mps=V100_MPS, n_points=401)
    if run.ended_by != "target speed":   # (the power check above says so where it can)
        raise InputError(f"--accel-0-100-s {t_req:g}: beyond {whose}: no motor takes it to "
                         "100 km/h; expected a battery that can")
    heavy = performance_vehicle(ideal)
    kinetic = 0.5 * heavy.equivalent_mass_kg * V100_MPS**2
    need = max(run_battery_energy_j(heavy, run, 0.0), kinetic)
    larger = ("a longer --range-km, which sizes a larger battery" if range_km is not None
              else "a larger battery.usable_energy_kwh or a higher battery.initial_soc")
    raise InputError(
        f"--accel-0-100-s {t_req:g}: beyond {whose}, whatever the motor: its window from its "
        f"starting charge holds {window_energy_j(heavy) / 1000:.4g} kJ, and even an ideal motor "
        f"(any size, no losses) takes {need / 1000:.4g} kJ from it to 100 km/h (½·m_eq·v² = "
        f"{kinetic / 1000:.4g} kJ at the wheels alone); expected {larger}")


def check_battery_cycle(car: Vehicle, cycle: str, range_km: float | None) -> None:
    """Refuse a range cycle no motor follows within *car*'s battery power (its battery: the
    one sized for *range_km*)."""
    from ..range.drivable import CannotDriveError
    from .targets import range_on_cycle

    if not math.isfinite(battery_power_w(car)):
        return
    try:
        met = range_on_cycle(any_motor(car, car.drivetrain.gear_ratio, keep_battery=True),
                             cycle)[1]
    except CannotDriveError:
        met = False
    if not met:
        raise InputError(
            f"--range-cycle {cycle}: beyond the {car.battery.usable_energy_kwh:.4g} kWh battery "
            f"the --range-km {range_km:g} target sizes, whatever the motor: it gives "
            f"{battery_limit_text(car)}, and within that even an ideal motor (any size, no "
            f"losses) falls behind the cycle's speed trace; expected a gentler cycle (or "
            f"{more_power_hint(car)})")


def best_power(margins: Callable[[float], dict[str, float]], lo: float, hi: float
               ) -> tuple[float, dict[str, float]]:
    """The motor power in [lo, hi] with the largest least margin (a scan on a log grid, then
    a bounded search around its best point): (power, its margins)."""
    from scipy.optimize import minimize_scalar

    grid = np.geomspace(lo, hi, 15)
    worst = [min(margins(float(p)).values()) for p in grid]
    i = int(np.argmax(worst))
    a, b = math.log(grid[max(i - 1, 0)]), math.log(grid[min(i + 1, len(grid) - 1)])
    res = minimize_scalar(lambda x: -min(margins(math.exp(x)).values()), bounds=(a, b),
                          method="bounded", options={"xatol": 2e-4, "maxiter": 20})
    p = float(math.exp(res.x)) if -float(res.fun) > worst[i] else float(grid[i])
    return p, margins(p)


def least_root(fun, x0: float, *, lo_limit: float, hi_limit: float, what: str,
          step: float = 0.5, rtol: float = _RTOL) -> float:
    """The least x in [lo_limit, hi_limit] with fun(x) ≥ rtol/2 (fun increasing): bracket
    around x0 (steps growing from *step*, never outside the limits), then brentq; returns a
    point where that holds (lo_limit itself when it does there).

    The floor rtol/2 keeps a binding target met (by 0.5–1.5 rtol) when the other part moves
    within rtol in the next motor–battery round."""
    from scipy.optimize import brentq

    raw, floor = fun, rtol / 2.0

    def fun(x: float) -> float:
        return raw(x) - floor

    x0 = min(max(x0, lo_limit), hi_limit)
    f0 = fun(x0)
    factor = 1.0 + step
    if f0 >= 0:
        hi, lo = x0, max(x0 / factor, lo_limit)
        while lo < hi and fun(lo) >= 0:
            if lo <= lo_limit:
                return lo
            factor *= factor
            hi, lo = lo, max(lo / factor, lo_limit)
        if lo >= hi:  # x0 is the lower limit
            return hi
    else:
        lo, hi = x0, min(x0 * factor, hi_limit)
        while fun(hi) < 0:
            if hi >= hi_limit:
                raise InputError(what)
            factor *= factor
            lo, hi = hi, min(hi * factor, hi_limit)
    x = float(brentq(fun, lo, hi, rtol=rtol / 4, xtol=1e-12))
    for _ in range(20):  # brentq's answer may sit a hair below the boundary
        if fun(x) >= 0:
            return x
        x *= 1.0 + rtol / 4
    return hi  # pragma: no cover - hi always satisfies fun ≥ 0


def power_window(margins, targets: SizingTargets, rtol: float, car_of, gear: float) -> float:
    """The least power meeting every target when the root search found none (the margins rise
    and then fall with the power): the best power of a scan, then down to the least one; or
    :class:`NoMotorError` naming the target the best motor misses and the battery's limit."""
    from ...physics.limits import WheelForceBounds
    from .targets import evaluate_targets

    floor = rtol / 2.0
    p_batt = battery_power_w(car_of(1e5))
    # a motor much below the battery's power wastes it, one far above loses it all
    lo, hi = ((max(0.2 * p_batt, 1e3), min(20.0 * p_batt, ANY_MOTOR_W)) if math.isfinite(p_batt)
              else (1e3, ANY_MOTOR_W))
    p_best, best = best_power(margins, lo, hi)
    if min(best.values()) >= floor:
        lo = p_best
        while lo > 1.0 and min(margins(lo).values()) >= floor:
            lo = max(lo / 1.5, 1.0)
        return least_root(lambda x: min(margins(x).values()), p_best, lo_limit=lo,
                          hi_limit=p_best, rtol=rtol, what="")
    car = car_of(p_best)
    checks = evaluate_targets(car, replace(targets, range_km=None, range_cycle=None))
    worst = min(checks, key=lambda c: c.margin)
    if worst.key == "accel_0_100":
        option, got = f"--accel-0-100-s {worst.required:g}", "takes"
    elif worst.key == "top_speed":
        option, got = f"--top-speed-kmh {worst.required:g}", "reaches"
    else:
        pct, kmh = next((p, k) for p, k in targets.grades_at_speed
                        if worst.key == f"grade_at_speed_{k:g}")
        option, got = f"--grade-at-speed {pct:g}@{kmh:g}", "holds"
    achieved = ("never" if worst.achieved is None
                else f"{worst.achieved:.4g} {worst.unit}")
    bound = "at least" if worst.key == "accel_0_100" else "at most"
    others = " with the other targets" if len(checks) > 1 else ""
    motor = f"≈ {p_best / 1000:.4g} kW at gear ratio {gear:.4g}"
    if WheelForceBounds(car, 0.0).battery_binds:
        whose = (f"the battery of {car.name!r}" if targets.range_km is None else
                 f"the {car.battery.usable_energy_kwh:.4g} kWh battery sized for the range")
        raise NoMotorError(
            f"{option}: beyond {whose} with this kind of motor: it gives "
            f"{battery_limit_text(car)}, and a larger motor loses more of it; the best motor"
            f"{others} ({motor}) {got} {achieved}; expected {bound} that (or "
            f"{more_power_hint(car)})")
    raise NoMotorError(
        f"{option}: no motor of the base's kind meets it{others}: the best ({motor}) {got} "
        f"{achieved}; expected {bound} that")
