"""Sizing, layer 3: the smallest powertrain meeting the targets (:func:`size_powertrain`): the
estimates of :mod:`.estimates`, refined with :func:`scipy.optimize.brentq` against the real
models, motor and battery solved in turn until neither changes (the method is described in
:mod:`tractive.studies.sizing`)."""

from __future__ import annotations

import math
import os

import numpy as np

from ...errors import InputError, fmt
from ...units import KMH_TO_MPS, MPS_TO_KMH
from ...vehicle.files import load_vehicle
from ...vehicle.params import Vehicle
from .estimates import (
    PACK_SPECIFIC_ENERGY_WH_PER_KG,
    V100_MPS,
    acceleration_power_estimate_w,
    resistance_constants,
    start_grade_torque_nm,
    top_speed_power_w,
    traction_limited_start_grade,
    traction_limited_top_speed_mps,
)
from .limits import (
    ANY_MOTOR_NM,
    ANY_MOTOR_W,
    NoMotorError,
    any_motor,
    check_battery_accel,
    check_battery_cycle,
    least_root,
    power_window,
)
from .result import SizingResult
from .targets import SizingTargets, accel_check, design_vehicle, evaluate_targets, range_on_cycle

__all__ = [
    "GEAR_SPEED_MARGIN",
    "REFINE_RTOL",
    "size_powertrain",
]

#: The top speed a top-speed target's gear gives at ω_max, over the target [-].
GEAR_SPEED_MARGIN = 1.001
#: Relative tolerance of the refined motor power, torque and battery energy [-].
REFINE_RTOL = 2e-4
#: Relative tolerance of "the start-grade torque fixes the torque" (power = torque × ω_b
#: rounds p/ω_b a hair above the torque it came from) [-].
_TIED_RTOL = 1e-9

# --- layer 3: sizing -------------------------------------------------------------------------


def _layout(car: Vehicle) -> tuple[float, float, float]:
    from ...physics.traction import drive_layout

    lay = drive_layout(car)
    return lay.static_fraction, lay.transfer_sign, car.body.cg_height_m / car.body.wheelbase_m


def _rolling_coefficient(car: Vehicle) -> float:
    """μ_rr, or a/(m g) with coastdown coefficients."""
    g = car.environment.gravity_mps2
    if car.road_load is not None:
        return car.road_load.a_n / (car.mass_kg * g)
    return car.tires.rolling_resistance_coefficient


def _estimates(car: Vehicle, targets: SizingTargets) -> dict[str, float]:
    """The closed-form first estimates for *car* (its gear, mass and battery)."""
    dt, r = car.drivetrain, car.tires.wheel_radius_m
    out: dict[str, float] = {}
    alpha, beta, gamma = resistance_constants(car)
    meq = car.equivalent_mass_kg
    if targets.accel_0_100_s is not None:
        force, power = acceleration_power_estimate_w(V100_MPS, targets.accel_0_100_s, gamma / meq,
                                                     alpha, meq, dt.gear_efficiency)
        out["accel_force_n"] = float(force)
        out["accel_power_w"] = float(power)
    if targets.top_speed_kmh is not None:
        out["top_speed_power_w"] = float(top_speed_power_w(
            targets.top_speed_kmh * KMH_TO_MPS, alpha, beta, gamma, dt.gear_efficiency))
    if targets.start_grade_percent is not None:
        out["start_grade_torque_nm"] = float(start_grade_torque_nm(
            math.atan(targets.start_grade_percent / 100.0), car.mass_kg,
            _rolling_coefficient(car), dt.gear_ratio, dt.gear_efficiency, r,
            car.environment.gravity_mps2))
    for pct, kmh in targets.grades_at_speed:
        a, b, c = resistance_constants(car, math.atan(pct / 100.0))
        out[f"grade_at_speed_{kmh:g}_power_w"] = float(top_speed_power_w(
            kmh * KMH_TO_MPS, a, b, c, dt.gear_efficiency))
    return out


def _impossible(base: Vehicle, targets: SizingTargets, gear: float) -> None:
    """One InputError naming the first target no motor can give this body."""
    from ..performance import full_throttle, max_grade_at_speed

    f_d, s, hl = _layout(base)
    mu = base.tires.friction_coefficient
    limiter = base.drivetrain.max_vehicle_speed_kmh
    asked = ([("--top-speed-kmh", f"{targets.top_speed_kmh:g}", targets.top_speed_kmh)]
             if targets.top_speed_kmh is not None else [])
    asked += [("--grade-at-speed", f"{pct:g}@{kmh:g}", kmh) for pct, kmh in targets.grades_at_speed]
    for option, text, kmh in asked:
        if limiter is not None and kmh > limiter * (1.0 + 1e-12):
            raise InputError(
                f"{option} {text}: above the speed limiter of {base.name!r} "
                f"(drivetrain.max_vehicle_speed_kmh = {limiter:g}): no motor takes it past that; "
                f"expected at most {limiter:g} km/h (or a higher limit in the vehicle file)")
    if targets.start_grade_percent is not None:
        limit = 100.0 * float(traction_limited_start_grade(mu, f_d, s, hl,
                                                            _rolling_coefficient(base)))
        if targets.start_grade_percent > limit:
            raise InputError(
                f"--start-grade-percent {targets.start_grade_percent:g}: beyond the traction "
                f"limit of {base.name!r}: its driven tyres (μ = {mu:g}) start it on at most "
                f"{limit:.4g} % whatever the motor; expected at most that (or more grip, AWD)")
    if targets.top_speed_kmh is not None:
        alpha, beta, gamma = resistance_constants(base)
        v_lim = float(traction_limited_top_speed_mps(mu, base.mass_kg, f_d, s, hl, alpha, beta,
                                                     gamma, base.environment.gravity_mps2))
        if targets.top_speed_kmh * KMH_TO_MPS > v_lim:
            raise InputError(
                f"--top-speed-kmh {targets.top_speed_kmh:g}: no motor can give {base.name!r} "
                f"that speed: beyond {v_lim * MPS_TO_KMH:.4g} km/h its resistance exceeds what "
                f"its driven tyres can pass to the road (μ = {mu:g}); expected at most that")
    giant = any_motor(base, gear)
    if targets.accel_0_100_s is not None:
        run = full_throttle(giant, target_mps=V100_MPS, n_points=2)
        if run.ended_by == "target speed" and run.duration_s > targets.accel_0_100_s:
            raise InputError(
                f"--accel-0-100-s {targets.accel_0_100_s:g}: no motor can give {base.name!r} "
                f"that: at the traction limit of its driven tyres it takes {run.duration_s:.3g} "
                "s; expected at least that")
        if targets.range_km is None:  # (a range target sizes the battery: checked then)
            check_battery_accel(base, gear, targets.accel_0_100_s)
    for pct, kmh in targets.grades_at_speed:
        theta, _ = max_grade_at_speed(giant, kmh * KMH_TO_MPS)
        got = None if theta is None else 100 * math.tan(theta)
        if got is None or got < pct:
            limit = "no grade at all" if got is None else f"at most {got:.4g} %"
            raise InputError(
                f"--grade-at-speed {pct:g}@{kmh:g}: no motor can give {base.name!r} that: at "
                f"{kmh:g} km/h its driven tyres hold {limit}; expected at most that")


def _range_cycle_top_kmh(targets: SizingTargets) -> float | None:
    """The highest speed of the range target's cycle(s) [km/h]."""
    if targets.range_cycle is None:
        return None
    from ...cycles import load_cycle

    key = targets.range_cycle.strip().lower()
    names = {"epa": ("udds", "hwfet"), "wltp": ("wltc_class3b",)}.get(key, (targets.range_cycle,))
    return max(float(np.max(load_cycle(n).speed_kmh)) for n in names)


def _choose_gear(base: Vehicle, targets: SizingTargets) -> tuple[float, str]:
    """The gear ratio and why: the largest that reaches the top-speed target (and the range
    cycle's top speed) at ω_max; without a top-speed target the base's, lowered if a target
    speed would exceed ω_max."""
    w_max, r = base.motor.max_speed_radps, base.tires.wheel_radius_m
    cycle_kmh = _range_cycle_top_kmh(targets)
    if targets.top_speed_kmh is not None:
        v, why = targets.top_speed_kmh, "top_speed"
        if cycle_kmh is not None and cycle_kmh > v:
            v, why = cycle_kmh, "range_cycle_speed"
        gear = w_max * r / (v * KMH_TO_MPS * GEAR_SPEED_MARGIN)
        return (gear, why) if gear <= 50 else (50.0, "the largest ratio a vehicle file allows")
    needed = [kmh for _, kmh in targets.grades_at_speed]
    if targets.accel_0_100_s is not None:
        needed.append(100.0 * 1.05)
    if cycle_kmh is not None:
        needed.append(cycle_kmh)
    gear = base.drivetrain.gear_ratio
    if needed:
        cap = w_max * r / (max(needed) * KMH_TO_MPS * GEAR_SPEED_MARGIN)
        if cap < gear:
            return cap, "the highest target speed at the motor's maximum speed"
    return gear, "kept from the base vehicle"


def _force_margin(car: Vehicle, speed_mps: float, grade_rad: float) -> float:
    """(F_max − F_res)/F_res at a steady speed on a grade [-]: ≥ 0 exactly when the car holds
    that speed there (what top_speed, max_grade_at_speed and max_start_grade solve for)."""
    from ..performance import drive_force_limits

    a, b, c = resistance_constants(car, grade_rad)
    res = a + b * speed_mps + c * speed_mps * speed_mps
    return float(drive_force_limits(car, speed_mps, grade_rad).max_n) / res - 1.0


def size_powertrain(
    base: Vehicle | str | os.PathLike[str] | None,
    targets: SizingTargets,
    *,
    pack_specific_energy_wh_per_kg: float = PACK_SPECIFIC_ENERGY_WH_PER_KG,
    max_rounds: int = 8,
    rtol: float = REFINE_RTOL,
) -> SizingResult:
    r"""The smallest motor, its gear and the smallest battery that meet every target.

    Parameters
    ----------
    base : Vehicle, str, path or None
        The base vehicle (what :func:`tractive.load_vehicle` takes): its body, tyres, layout,
        motor technology (maximum speed, base speed, losses) and battery chemistry are kept.
    targets : SizingTargets
    pack_specific_energy_wh_per_kg : float, optional
        e_pack [Wh/kg] for the battery's mass (:data:`PACK_SPECIFIC_ENERGY_WH_PER_KG`).
    max_rounds : int, optional
        Most motor–battery rounds.
    rtol : float, optional
        Relative tolerance of the power, torque and energy [-]: each is within that of the
        least value that meets its target (and the rounds stop when none moves by more).

    Returns
    -------
    SizingResult

    Raises
    ------
    InputError
        A target no motor or battery can meet (naming it and the limit), or bad input.
    """
    car0 = load_vehicle(base)
    if not (isinstance(pack_specific_energy_wh_per_kg, (int, float))
            and math.isfinite(pack_specific_energy_wh_per_kg)
            and 10.0 <= pack_specific_energy_wh_per_kg <= 2000.0):
        raise InputError(f"--pack-wh-per-kg = {fmt(pack_specific_energy_wh_per_kg)}: expected a "
                         "pack-level specific energy in [10, 2000] Wh/kg")
    e_pack = float(pack_specific_energy_wh_per_kg)
    if not (isinstance(rtol, float) and 1e-8 <= rtol <= 0.01):
        raise InputError(f"rtol = {fmt(rtol)}: expected a relative tolerance in [1e-8, 0.01]")
    if targets.range_cycle is not None and targets.range_cycle.strip().lower() not in (
            "epa", "wltp"):
        from ...cycles import load_cycle

        load_cycle(targets.range_cycle)  # an unknown cycle fails before any work
    gear, gear_why = _choose_gear(car0, targets)
    _impossible(car0, targets, gear)
    try:
        return _solve(car0, targets, gear, gear_why, e_pack, max_rounds, rtol)
    except NoMotorError:
        base_gear = car0.drivetrain.gear_ratio
        if gear_why not in ("top_speed", "range_cycle_speed") or not base_gear < gear:
            raise
        # the ratio for the top speed at ω_max turns the motor faster, losing more of a
        # battery's limited power: the base's own (smaller) ratio reaches that speed too
        why = (f"kept from the base vehicle (at the ratio {gear:.4g} that gives the top speed at "
               "the motor's maximum speed no motor meets the targets within the battery's "
               "power)")
        return _solve(car0, targets, base_gear, why, e_pack, max_rounds, rtol)


def _solve(car0: Vehicle, targets: SizingTargets, gear: float, gear_why: str, e_pack: float,
           max_rounds: int, rtol: float) -> SizingResult:
    """:func:`size_powertrain` at gear ratio *gear*."""
    notes: list[str] = []
    w_base = car0.motor.base_speed_radps

    def build(p: float, t: float, e: float) -> Vehicle:
        return design_vehicle(car0, power_w=p, torque_nm=t, gear_ratio=gear, energy_kwh=e,
                              pack_specific_energy_wh_per_kg=e_pack)

    energy = car0.battery.usable_energy_kwh
    power, torque = car0.motor.peak_power_w, car0.motor.peak_torque_nm
    power_by = torque_by = "kept from the base vehicle (no target sizes it)"
    battery_by = "kept from the base vehicle (no range target)"
    state = {"power": power, "torque": torque, "energy": energy, "torque_min": 0.0,
             "power_by": power_by, "torque_by": torque_by, "battery_by": battery_by}

    def one_round(first: bool) -> None:
        st = state
        if targets.range_km is not None:
            st["energy"], st["battery_by"] = _size_battery(
                lambda e, p=st["power"], t=st["torque"]: build(p, t, e), st["energy"], targets,
                car0, rtol)
        if targets.performance_targets:
            (st["power"], st["torque"], st["torque_min"], st["power_by"],
             st["torque_by"]) = _size_motor(car0, targets, gear, st["energy"], e_pack, w_base,
                                            st["power"], st["torque_min"], first, rtol)
        if targets.range_km is not None:
            st["power"], st["torque"], trace_by = _follow_cycle(
                build, st["power"], st["torque"], st["energy"], w_base, st["torque_min"],
                targets, rtol)
            if trace_by:
                st["power_by"] = trace_by
                st["torque_by"] = _torque_by(st["power"], w_base, st["torque_min"])

    def sized_car() -> Vehicle:
        return design_vehicle(car0, power_w=state["power"], torque_nm=state["torque"],
                              gear_ratio=gear, energy_kwh=state["energy"],
                              pack_specific_energy_wh_per_kg=e_pack, name=f"{car0.name} (sized)")

    rounds = 0
    for rounds in range(1, max_rounds + 1):
        prev = (state["power"], state["torque"], state["energy"])
        one_round(rounds == 1)
        now = (state["power"], state["torque"], state["energy"])
        if all(abs(a - b) <= rtol * abs(b) for a, b in zip(now, prev, strict=True)):
            break
    else:
        notes.append(f"motor and battery still changing after {max_rounds} rounds")
    sized = sized_car()
    checks = evaluate_targets(sized, targets)
    for _ in range(3):  # a round more if the last one moved a coupled part across a target
        if all(c.met for c in checks):
            break
        rounds += 1
        one_round(False)
        sized = sized_car()
        checks = evaluate_targets(sized, targets)
    failed = [c for c in checks if not c.met]
    if failed:
        c = failed[0]
        raise InputError(f"{c.label}: the sizing did not converge ({c.achieved} {c.unit} against "
                         f"{c.required} {c.unit}); please report it")
    power_by, torque_by, battery_by = state["power_by"], state["torque_by"], state["battery_by"]
    binding = {"gear_ratio": gear_why}
    binding["motor_peak_power"] = power_by
    binding["motor_peak_torque"] = torque_by
    binding["battery"] = battery_by
    return SizingResult(base=car0, vehicle=sized, targets=targets, checks=checks,
                        estimates=_estimates(sized, targets), binding=binding,
                        pack_specific_energy_wh_per_kg=e_pack, iterations=rounds,
                        notes=tuple(notes))


def _size_battery(build, energy: float, targets: SizingTargets, car0: Vehicle,
                  rtol: float) -> tuple[float, str]:
    """Least usable energy with a range ≥ the target (the mass growing with it), within the
    batteries a vehicle file allows (:func:`battery_energy_limits`), and what fixes it.

    A smaller battery is also a weaker one (its power limits and resistance scale with it): if
    the car follows the range cycle with *energy*, a smaller battery must still follow it, and
    where that binds rather than the range, it is what fixes the battery. (A larger battery
    that loses the cycle through its mass is the motor's to follow: :func:`_follow_cycle`.)"""
    from ..range import CannotDriveError

    req = float(targets.range_km)  # type: ignore[arg-type]
    cycle = str(targets.range_cycle)
    _check_repetitions(req, cycle)
    e_lo, e_hi = battery_energy_limits(build, energy)
    what = f"--range-km {req:g}: no battery gives {car0.name!r} that on {cycle}"
    expected = ("expected a shorter range, or a lighter pack (--pack-wh-per-kg) or car")

    follows: dict[float, bool] = {}

    def range_km(e: float) -> float:
        try:
            got, follows[e], _ = range_on_cycle(build(e), cycle)
        except CannotDriveError:  # a battery too small (or too heavy) to drive the cycle
            if e == energy:
                raise
            got, follows[e] = 0.0, False
        return got

    got = range_km(energy)
    weak = follows[energy]  # the car follows the cycle: a battery too weak to must not

    def margin(e: float) -> float:
        m = range_km(e) / req - 1.0
        return m if not weak or e >= energy or follows[e] else min(m, -1.0)

    # the division with the consumption of the current battery
    guess = min(max(energy * req / got if got > 0.0 else 2.0 * energy, e_lo), e_hi)
    # the range saturates as the battery carries its own mass: refuse a target beyond it, with
    # the most it approaches (E/R = a + bE through the last two batteries: R → 1/b)
    hi = min(max(guess, energy) * 1.5, e_hi)
    r_hi = range_km(hi)
    while r_hi < req:
        if hi >= e_hi:
            mass = build(e_hi).mass_kg
            raise InputError(
                f"{what}: the battery's own mass eats what a larger one adds, and the largest "
                f"battery a vehicle file allows, {e_hi:.5g} kWh (the car then {mass:.0f} kg), "
                f"gives about {r_hi:.4g} km at most; {expected}")
        nxt = min(hi * 2.0, e_hi)
        r_next = range_km(nxt)
        if r_next <= r_hi * 1.01 and nxt < e_hi:
            best = _asymptote((hi, r_hi), (nxt, r_next))
            best = max(best if math.isfinite(best) else r_hi, r_hi, r_next)
            raise InputError(f"{what}: the battery's own mass eats what a larger one adds "
                             f"(about {best:.4g} km at most); {expected}")
        hi, r_hi = nxt, r_next
    e = least_root(margin, guess, lo_limit=e_lo, hi_limit=hi, what=what, step=0.05, rtol=rtol)
    if e <= e_lo and margin(e_lo) > rtol:
        raise InputError(
            f"--range-km {req:g}: the smallest battery a vehicle file allows, {e_lo:.4g} kWh, "
            f"already takes {car0.name!r} {range_km(e_lo):.4g} km on {cycle}; expected a range "
            "of at least that")
    if range_km(e) / req - 1.0 > 4.0 * rtol:  # a smaller battery goes far enough: too weak
        return e, "range_cycle_trace (the battery's power follows its energy)"
    return e, "range"


def _asymptote(a: tuple[float, float], b: tuple[float, float]) -> float:
    """The range R(E) = E/(α + βE) through two (energy [kWh], range [km]) points tends to as E
    grows, 1/β [km] (inf where it does not saturate)."""
    (e1, r1), (e2, r2) = a, b
    if not (r1 > 0.0 and r2 > 0.0 and e2 != e1):
        return math.inf
    beta = (e2 / r2 - e1 / r1) / (e2 - e1)
    return 1.0 / beta if beta > 0.0 else math.inf


def battery_energy_limits(build, energy: float) -> tuple[float, float]:
    """The least and the most usable energy [kWh] a vehicle file allows the design *build(e)*
    (its mass and the scaled power limits and resistance following the battery), given that
    *energy* is allowed: the battery's own bounds, narrowed by bisection to where the design is
    valid.

    Parameters
    ----------
    build : callable
        Usable energy [kWh] → Vehicle (raising :class:`InputError` where invalid).
    energy : float
        A usable energy [kWh] whose design is valid.

    Returns
    -------
    (float, float)
        E_min, E_max [kWh].
    """
    from ...vehicle.battery import Battery

    lo_e, hi_e = 0.05, 10_000.0
    for meta in Battery.__pydantic_fields__["usable_energy_kwh"].metadata:
        lo_e = float(getattr(meta, "ge", lo_e))
        hi_e = float(getattr(meta, "le", hi_e))

    def valid(e: float) -> bool:
        try:
            build(e)
        except InputError:
            return False
        return True

    def edge(good: float, bad: float) -> float:
        for _ in range(60):  # to a millionth (relative) of the good end
            if abs(good - bad) <= 1e-6 * abs(good):
                break
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if valid(mid) else (good, mid)
        return good

    low = lo_e if valid(lo_e) else edge(energy, lo_e)
    high = hi_e if valid(hi_e) else edge(energy, hi_e)
    return low, high


def _check_repetitions(req_km: float, cycle: str) -> None:
    """Refuse a range the repeated-cycle method cannot reach within its repetitions."""
    if cycle.strip().lower() in ("epa", "wltp"):
        return
    from ...cycles import load_cycle
    from ..range import MAX_REPEATS

    one = load_cycle(cycle)
    # (the method needs a quarter more repetitions than the range, to be sure of reaching it)
    most = (MAX_REPEATS - 1) / 1.25 * one.total_distance_m / 1000.0
    if req_km > most:
        raise InputError(
            f"--range-km {req_km:g}: that is {1000.0 * req_km / one.total_distance_m:.4g} "
            f"repetitions of {cycle} ({one.total_distance_m / 1000.0:.4g} km each); expected at "
            f"most {most:.4g} km on it (a longer cycle or a shorter range)")


def _size_motor(car0: Vehicle, targets: SizingTargets, gear: float, energy: float,
                e_pack: float, w_base: float, power: float, torque_min_prev: float,
                first: bool, rtol: float) -> tuple[float, float, float, str, str]:
    """Least torque for the start grade, then the least power for the rest (torque tied to it
    by the base speed, never below the start-grade torque).

    The searches use force margins at the target speeds and grades (one evaluation of the
    force bounds each) and the full-throttle run for the 0–100 km/h time; the result is then
    confirmed with the performance functions themselves (:func:`evaluate_targets`)."""
    def car_with(p: float, t: float) -> Vehicle:
        return design_vehicle(car0, power_w=p, torque_nm=t, gear_ratio=gear, energy_kwh=energy,
                              pack_specific_energy_wh_per_kg=e_pack)

    probe = car_with(power, max(power / w_base, torque_min_prev))
    est = _estimates(probe, targets)
    step = 0.5 if first else 0.02
    torque_min = 0.0
    if targets.start_grade_percent is not None:
        pct = targets.start_grade_percent
        theta = math.atan(pct / 100.0)
        torque_min = least_root(lambda t: _force_margin(car_with(power, t), 0.0, theta),
                           torque_min_prev or est["start_grade_torque_nm"], lo_limit=1e-3,
                           hi_limit=ANY_MOTOR_NM, step=step, rtol=rtol,
                           what=f"--start-grade-percent {pct:g}: no motor torque starts the car")

    def margins(p: float, full: bool = False) -> dict[str, float]:
        car = car_with(p, max(p / w_base, torque_min))
        out = {}
        if targets.top_speed_kmh is not None:
            out["top_speed"] = _force_margin(car, targets.top_speed_kmh * KMH_TO_MPS, 0.0)
        for pct, kmh in targets.grades_at_speed:
            out[f"grade_at_speed_{kmh:g}"] = _force_margin(car, kmh * KMH_TO_MPS,
                                                           math.atan(pct / 100.0))
        if targets.accel_0_100_s is not None and (full or min(out.values(), default=0.0) >= 0):
            out["accel_0_100"] = accel_check(car, targets.accel_0_100_s).margin
        return out

    power_targets = (targets.accel_0_100_s is not None or targets.top_speed_kmh is not None
                     or bool(targets.grades_at_speed))
    if power_targets:
        if first:
            guesses = [v for k, v in est.items() if k.endswith("_power_w")]
            # the constant-effort estimate overstates what a constant-power motor needs
            guess = max(0.75 * est.get("accel_power_w", 0.0),
                        *[v for k, v in est.items() if k.endswith("_power_w")
                          and k != "accel_power_w"], 0.0) if guesses else power
        else:
            guess = power
        if targets.range_km is not None and targets.accel_0_100_s is not None:
            check_battery_accel(probe, gear, targets.accel_0_100_s, range_km=targets.range_km)
        try:
            p = least_root(lambda x: min(margins(x).values()), guess, lo_limit=1.0,
                      hi_limit=ANY_MOTOR_W, step=step, rtol=rtol, what="")
        except InputError:  # none found: the margins fall again once the battery binds
            p = power_window(lambda x: margins(x, full=True), targets, rtol,
                              lambda x: car_with(x, max(x / w_base, torque_min)), gear)
        final = margins(p)
        power_by = min(final, key=final.__getitem__)
    else:
        p = torque_min * w_base
        power_by = "start_grade (power = torque × base speed)"
    torque = max(p / w_base, torque_min)
    return p, torque, torque_min, power_by, _torque_by(p, w_base, torque_min)


def _torque_by(power: float, w_base: float, torque_min: float) -> str:
    """What fixes the torque max(P/ω_b, T_start): the start grade when its torque is the larger
    (or equal, to rounding: P = T_start·ω_b gives back P/ω_b a hair above T_start)."""
    if torque_min > 0 and torque_min >= power / w_base * (1.0 - _TIED_RTOL):
        return "start_grade"
    return "base speed kept (torque = power / base speed)"


def _follow_cycle(build, power: float, torque: float, energy: float, w_base: float,
                  torque_min: float, targets: SizingTargets, rtol: float
                  ) -> tuple[float, float, str]:
    """Raise the motor until it follows the range cycle, if it does not (refusing a cycle no
    motor follows within the battery's power)."""
    from ..range.drivable import CannotDriveError

    cycle = str(targets.range_cycle)
    car = build(power, torque, energy)
    if range_on_cycle(car, cycle)[1]:
        return power, torque, ""

    def follows(p: float) -> float:
        try:
            met = range_on_cycle(build(p, max(p / w_base, torque_min), energy), cycle)[1]
        except CannotDriveError:  # a motor so large its losses take all the battery's power
            met = False
        return 1.0 if met else -1.0

    check_battery_cycle(car, cycle, targets.range_km)
    lo, hi = power, power * 2.0
    while follows(hi) < 0:
        lo, hi = hi, hi * 2.0
        if hi > ANY_MOTOR_W:
            raise InputError(f"--range-cycle {cycle}: no motor follows that cycle")
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if follows(mid) > 0 else (mid, hi)
    return hi, max(hi / w_base, torque_min), "range_cycle_trace"
