r"""Performance from the motor's envelope: acceleration, top speed, gradeability.

The most force the wheels can give at a speed v on a grade θ, F_max(v, θ), is the least of the
motor's envelope, the battery's power and the driven tires' grip
(:func:`tractive.physics.limits.drive_force_limits`, re-exported here).

Full throttle integrates m_eq·dv/dt = F_max(v, θ) − F_res(v, θ) with
:func:`tractive.studies.motion.simulate_effort` (solve_ivp, DOP853). The top speed solves
F_max(v) = F_res(v) (or is the motor's speed limit); the largest start grade solves
F_max(0, θ) = m·g·(sin θ + μ_rr·cos θ) (docs/interface.md; with a ``[road_load]`` section its
a·cos θ replaces μ_rr·m·g·cos θ); the steepest grade at a speed solves F_max(v, θ) = F_res(v, θ)
for θ. Each says which bound binds.

Every run is held at the car's speed limit; a time exists only where the battery's window
(:func:`window_energy_j`) holds the run's chemical energy, and that window caps the top speed.

**The mass.** Makers quote acceleration for the car with its driver, not at a dynamometer's test
weight: a vehicle file that gives ``curb_mass_kg`` runs every function here at
curb + ``performance_payload_kg`` (75 kg by default: the driver of the EU's *mass in running
order*, Regulation (EU) No 1230/2012, Art. 2(4), which is the curb mass "including the mass of
the driver" taken as 75 kg; SAE J1491, *Vehicle Acceleration Measurement*, leaves the load to
the test), while ``mass_kg`` stays the mass of the energy and range results (the EPA's test
weight is curb + 300 lb, 40 CFR 1066.805(b)). Without ``curb_mass_kg`` the runs use ``mass_kg``
(:func:`performance_mass`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, require
from ..outputs.result import Result
from ..physics.limits import (
    BOUNDS,
    DriveForceLimits,
    WheelForceBounds,
    check_battery_gives_power,
    check_wind_speed,
    drive_force_limits,
    first_root,
    window_energy_j,
)
from ..physics.resistance import ResistiveForces, resistive_forces
from ..physics.traction import traction_limited_force, vehicle_driven_rotating_mass
from ..presentation import echo
from ..units import KMH_TO_MPS, MILE_M, MPH_TO_MPS, MPS_TO_KMH
from ..vehicle.files import load_vehicle
from ..vehicle.params import DRIVER_MASS_KG, Vehicle, check_vehicle
from .motion import MotionResult, simulate_effort

__all__ = [
    "DRIVER_MASS_KG",
    "QUARTER_MILE_M",
    "DriveForceLimits",
    "PerformanceResult",
    "acceleration_time_s",
    "drive_force_limits",
    "full_throttle",
    "max_grade_at_speed",
    "max_start_grade",
    "performance",
    "performance_mass",
    "performance_mass_note",
    "performance_vehicle",
    "speed_on_grade",
    "top_speed",
]

Array = NDArray[np.float64]

#: A quarter mile [m].
QUARTER_MILE_M = MILE_M / 4.0



def performance_mass(vehicle: Vehicle) -> tuple[float, str]:
    r"""The mass the performance runs use [kg], and why.

    .. math::

        m_\mathrm{perf} = \begin{cases} m_\mathrm{curb} + m_\mathrm{payload}
        & \text{when the file gives } m_\mathrm{curb} \\
        m & \text{otherwise} \end{cases}

    with m_payload = ``performance_payload_kg``, 75 kg (:data:`DRIVER_MASS_KG`, one driver as
    in the EU's mass in running order, Regulation (EU) No 1230/2012, Art. 2(4)) when not given,
    and m = ``mass_kg``, the test mass of the energy results.

    Returns
    -------
    (float, str)
        The mass [kg] and its basis: ``"curb_mass_kg + performance_payload_kg"`` or
        ``"mass_kg"``.
    """
    check_vehicle(vehicle)
    if vehicle.curb_mass_kg is None:
        return float(vehicle.mass_kg), "mass_kg"
    payload = (DRIVER_MASS_KG if vehicle.performance_payload_kg is None
               else vehicle.performance_payload_kg)
    return float(vehicle.curb_mass_kg + payload), "curb_mass_kg + performance_payload_kg"


def performance_vehicle(vehicle: Vehicle) -> Vehicle:
    """*vehicle* at its performance mass (:func:`performance_mass`): itself when that is its
    ``mass_kg``, else a copy with ``mass_kg`` set to it (everything else, derived values
    included, unchanged). Idempotent."""
    mass, _ = performance_mass(vehicle)
    if mass == vehicle.mass_kg:
        return vehicle
    return vehicle.with_updates({"mass_kg": mass})


def performance_mass_note(summary: dict[str, Any], short: bool = False) -> str:
    """One line saying which mass a performance summary used and why (the CLI's table row with
    *short*, the report's sentence without)."""
    mass, test = summary["performance_mass_kg"], summary["test_mass_kg"]
    if summary["performance_mass_basis"] == "mass_kg":
        if short:
            return f"{mass:.1f} kg (mass_kg; no curb_mass_kg)"
        return (f"{mass:.1f} kg, the vehicle's mass_kg (the file gives no curb_mass_kg, so "
                "acceleration runs at the mass of the energy results)")
    payload = mass - summary["curb_mass_kg"]
    if short:
        return f"{mass:.1f} kg = curb + {payload:g} kg (range: {test:.1f} kg)"
    return (f"{mass:.1f} kg = curb {summary['curb_mass_kg']:.1f} kg + {payload:.1f} kg payload, "
            f"as makers quote acceleration (with a driver); energy and range use the test mass "
            f"{test:.1f} kg")


def _check_grade(grade_rad: float) -> float:
    require(isinstance(grade_rad, (int, float)) and math.isfinite(grade_rad)
            and abs(grade_rad) < math.pi / 2, "grade_rad", grade_rad,
            "an angle strictly between -π/2 and π/2 rad")
    return float(grade_rad)


#: Top speeds reached in a finite time (a speed limit, not a force balance); the samples of the
#: run towards a top speed whose energy is accumulated, and the share of a force balance's top
#: speed (approached only asymptotically) it runs to (:func:`top_speed`).
_SPEED_LIMITS, _TOP_POINTS, _TOP_APPROACH = ("speed limiter", "motor speed"), 2001, 0.999


def _battery_energy_top_speed(car: WheelForceBounds, v_top: float, top_by: str, theta: float
                              ) -> tuple[float, str]:
    r"""*v_top*, or the speed where a full-throttle run from rest towards it has taken the
    battery's window (:func:`window_energy_j`) when that comes first, with "battery energy"."""
    vehicle = car.vehicle
    window = window_energy_j(vehicle)
    aim = v_top if top_by in _SPEED_LIMITS else _TOP_APPROACH * v_top

    def run_to(n_points: int) -> MotionResult:
        return full_throttle(vehicle, target_mps=aim, grade_rad=theta, wind_speed_mps=car.wind,
                             n_points=n_points)

    if window >= 0.5 * vehicle.equivalent_mass_kg * aim * aim:   # (else integrate at once)
        if window >= car.most_chemical_energy_j(run_to(2).duration_s):
            return v_top, top_by
    run = run_to(_TOP_POINTS)
    energy = car.chemical_energy_j(run.motor_torque_nm, run.speed_mps * car.w_per_v, run.time_s)
    if energy[-1] <= window:
        return v_top, top_by
    k = int(np.argmax(energy > window))   # E_{k−1} ≤ E_w < E_k: the speed between, linearly
    return float(np.interp(window, energy[k - 1:k + 1], run.speed_mps[k - 1:k + 1])), \
        "battery energy"


def top_speed(vehicle: Vehicle, grade_rad: float = 0.0,
              wind_speed_mps: float = 0.0) -> tuple[float, str]:
    r"""Top speed [m/s] on a grade, and what limits it.

    The speed where F_max(v, θ) = F_res(v, θ), or the speed limit where the wheels could still
    give more than the resistance there: the motor's, v = ω_max·r/G, or the electronic limit
    ``drivetrain.max_vehicle_speed_kmh`` when it is lower.

    Unless the battery's window E_w (:func:`window_energy_j`) runs out first: where the chemical
    energy E(t) = ∫₀ᵗ P_chem dt of a full-throttle run from rest towards that speed (to 99.9 % of
    a force balance's, approached only asymptotically; 2001 samples) reaches E_w, v(t*) is the top
    speed, "battery energy" (on level ground below √(2E_w/m_eq), as ½·m_eq·v² ≤ E).

    Returns
    -------
    (float, str)
        The speed [m/s] and the binding bound: "motor speed", "speed limiter", "motor power",
        "motor torque", "battery", "traction" or "battery energy" (or "cannot move off" at 0).
    """
    vehicle = performance_vehicle(vehicle)
    car = WheelForceBounds(vehicle, check_wind_speed(wind_speed_mps))
    theta = _check_grade(grade_rad)
    v, by = car.top_speed(theta)
    return (v, by) if v <= 0.0 else _battery_energy_top_speed(car, v, by, theta)


def speed_on_grade(vehicle: Vehicle, grade_rad: float,
                   wind_speed_mps: float = 0.0) -> tuple[float, str]:
    """The steady speed the car holds at full throttle on a grade [m/s], and what limits it
    (:func:`top_speed` on that grade)."""
    return top_speed(vehicle, grade_rad, wind_speed_mps)


def _grade_root(car: WheelForceBounds, speed: float) -> float | None:
    """Steepest θ in [0, π/2) with F_max(v, θ) ≥ F_res(v, θ); None when not even level."""
    def surplus(theta):
        return car.limits(speed, theta).max_n - car.resistance(speed, theta)

    if surplus(0.0) < 0.0:
        return None
    return first_root(surplus, 0.0, math.pi / 2 * (1 - 1e-9))


def max_start_grade(vehicle: Vehicle) -> tuple[float, str]:
    r"""The steepest grade the car can start on [rad], and what limits it.

    θ* solves F_max(0, θ*) = m·g·(sin θ* + μ_rr·cos θ*): the force the wheels can give at
    standstill (envelope at ω = 0, i.e. peak torque; the battery's power; the driven tires' grip
    μ·N_d on that grade's axle load, with the load the grade itself transfers) against gravity and
    rolling resistance (no drag at standstill). Report it as 100·tan θ* percent.

    Returns
    -------
    (float, str)
        θ* [rad] (0 if it cannot start on level ground) and "motor torque", "battery" or
        "traction".
    """
    car = WheelForceBounds(performance_vehicle(vehicle), 0.0)
    theta = _grade_root(car, 0.0)
    if theta is None:
        return 0.0, "cannot move off"
    name = BOUNDS[int(car.limits(0.0, theta).binding)]
    return theta, name


def max_grade_at_speed(vehicle: Vehicle, speed_mps: float,
                       wind_speed_mps: float = 0.0) -> tuple[float | None, str]:
    r"""The steepest grade the car can climb at a steady speed [rad], and what limits it.

    θ solves F_max(v, θ) = F_res(v, θ) (a = 0). None when the car cannot hold that speed even on
    level ground (also above its speed limit: the motor's, or ``drivetrain.max_vehicle_speed_kmh``).
    """
    require(isinstance(speed_mps, (int, float)) and math.isfinite(speed_mps) and speed_mps >= 0,
            "speed_mps", speed_mps, "a finite speed ≥ 0 m/s")
    car = WheelForceBounds(performance_vehicle(vehicle), check_wind_speed(wind_speed_mps))
    if speed_mps > car.vehicle.speed_limit_mps * (1.0 + 1e-12):   # the motor's or the limiter's
        return None, "cannot hold that speed on level ground"
    theta = _grade_root(car, float(speed_mps))
    if theta is None:
        return None, "cannot hold that speed on level ground"
    return theta, BOUNDS[int(car.limits(float(speed_mps), theta).binding)]


def full_throttle(
    vehicle: Vehicle,
    *,
    initial_mps: float = 0.0,
    target_mps: float | None = None,
    distance_m: float | None = None,
    grade_rad: float = 0.0,
    wind_speed_mps: float = 0.0,
    t_max_s: float = 600.0,
    n_points: int = 401,
) -> MotionResult:
    r"""Full throttle along the envelope, the battery's power and the traction limit.

    Integrates m_eq·dv/dt = F_max(v, θ) − F_res(v, θ)
    (:func:`tractive.studies.motion.simulate_effort` with the tractive force F_max), stopping at a
    target speed, a distance or *t_max_s*. At the speed limit v_lim (``Vehicle.speed_limit_mps``,
    the lower of ω_max·r/G and ``drivetrain.max_vehicle_speed_kmh``) the limiter holds the car, as
    in the cycle engine: F = min(F_max, F_res), and the speeds are bounded by v_lim. A limit is
    reached in a finite time: a *target_mps* at v_lim is reached (the run stops within 1e-9·v_lim
    of it, a time short by ~1e-9·v_lim/a), one above it never.

    Returns
    -------
    MotionResult
    """
    vehicle = performance_vehicle(vehicle)
    car = WheelForceBounds(vehicle, check_wind_speed(wind_speed_mps))
    theta = _check_grade(grade_rad)
    mot = vehicle.motor
    k, wv = car.k_force, car.w_per_v
    t_peak, p_peak, w_max = mot.peak_torque_nm, mot.peak_power_w, mot.max_speed_radps
    v_lim = vehicle.speed_limit_mps
    veh = vehicle
    mu, m, meq = veh.tires.friction_coefficient, veh.mass_kg, veh.equivalent_mass_kg
    h, wb, g = veh.body.cg_height_m, veh.body.wheelbase_m, veh.environment.gravity_mps2
    layout = car.layout
    params = car.params
    mdrv = vehicle_driven_rotating_mass(veh)

    last: list = [None, None]     # the resistance at the last speed: the force and the dynamic
                                  # equation both need it at each evaluation

    def resistance(v: float) -> ResistiveForces:
        if last[0] != v:
            last[:] = v, resistive_forces(params, v, theta, car.wind)
        return last[1]

    def force(t: float, v: float) -> float:
        w = min(wv * v, w_max)
        t_env = t_peak if w * t_peak <= p_peak else p_peak / w
        f = t_env * k
        if car.battery_binds:
            f = min(f, float(car.battery_torque(np.asarray(w), np.asarray(t_env))) * k)
        res = resistance(v)
        trac = float(traction_limited_force(mu, m, meq, layout, h, wb, res.total_n, theta,
                                            res.aero_n, g, mdrv))
        f = min(f, trac)
        if v >= v_lim or wv * v >= w_max:  # the speed limiter holds the car's speed limit
            f = min(f, float(res.total_n))
        return f

    at_limit = (isinstance(target_mps, (int, float)) and target_mps > initial_mps
                and v_lim * (1.0 - 1e-9) <= target_mps <= v_lim * (1.0 + 1e-12))
    aim = v_lim * (1.0 - 1e-9) if at_limit else target_mps
    run = simulate_effort(vehicle, tractive_force_n=force, initial_mps=initial_mps,
                          grade_rad=theta, wind_speed_mps=car.wind, target_mps=aim,
                          distance_m=distance_m, t_max_s=t_max_s, envelope="ignore",
                          n_points=n_points, rtol=1e-10, atol=1e-9, resistance=resistance)
    # the integrator's tolerance may carry the held speed a hair (~1e-9) past v_lim: not a car's
    speed = np.minimum(run.speed_mps, v_lim)
    if at_limit and run.ended_by == "target speed":   # the limiter's speed, reached
        speed[-1] = min(float(target_mps), v_lim)
        return replace(run, speed_mps=speed, target_mps=float(target_mps))
    return replace(run, speed_mps=speed) if np.any(speed != run.speed_mps) else run


@dataclass(frozen=True)
class PerformanceResult(Result):
    """Acceleration, top speed and gradeability of a vehicle.

    Attributes
    ----------
    vehicle : Vehicle
    grade_rad, wind_speed_mps : float
        The road and the wind of the acceleration runs and the top speed.
    summary : dict
        ``time_0_100_kmh_s``, ``top_speed_kmh``, ``max_start_grade_percent`` (docs/interface.md) and
        more, unit-suffixed; a time is None when the car never reaches that speed, or when its
        battery (from its starting SOC down to SOC_min, :func:`window_energy_j`) holds less than
        the run takes from it (:func:`run_battery_energy_j`: the motor's shaft energy, its losses,
        the auxiliaries and the battery's own loss).
        ``top_speed_kmh`` is :func:`top_speed` (the window's "battery energy" included).
    run : MotionResult
        The full-throttle run from rest (to 100 km/h, or as near the top speed as it gets).
    diagram_grades_percent : tuple of float
        The grades of the resistance curves in the tractive-effort diagram.

    Notes
    -----
    Two approximations (docs/theory.md, *Performance*): the runs take the battery's power at
    its starting charge (V_oc(SOC₀), V_oc²/4R and V_oc·I for the whole run: its OCV does not fall
    during a run, nor does the pack warm); ``time_80_120_kmh_s`` starts from a rolling 80 km/h
    with the battery's starting charge (not after the run from rest that got it there).
    """

    vehicle: Vehicle
    grade_rad: float
    wind_speed_mps: float
    summary: dict[str, Any]
    run: MotionResult = field(repr=False)
    diagram_grades_percent: tuple[float, ...] = (0.0, 5.0, 10.0, 20.0, 30.0)

    def diagram(self, n: int = 241) -> dict[str, Array]:
        """The tractive-effort diagram as arrays: speed [km/h], the bounds and F_max [N], and the
        resistance at each grade of :attr:`diagram_grades_percent` [N]."""
        v_top = self.vehicle.speed_limit_mps
        v = np.linspace(0.0, v_top, n)
        lim = drive_force_limits(self.vehicle, v, self.grade_rad, self.wind_speed_mps)
        out: dict[str, Array] = {
            "speed_kmh": v * MPS_TO_KMH,
            "force_envelope_n": lim.envelope_n,
            "force_battery_n": lim.battery_n,
            "force_traction_n": lim.traction_n,
            "force_max_n": lim.max_n,
        }
        car = WheelForceBounds(self.vehicle, self.wind_speed_mps)
        for pct in self.diagram_grades_percent:
            out[f"resistance_{pct:g}_percent_n"] = car.resistance(v, math.atan(pct / 100.0))
        return out

    PANELS = 2
    FIGSIZE = (12.0, 4.8)

    @property
    def series(self) -> dict[str, Array]:
        """The tractive-effort diagram, one entry per speed (:meth:`diagram`)."""
        return self.diagram()

    def _draw(self, axes):
        """The tractive-effort diagram and the full-throttle run.

        Parameters
        ----------
        ax : sequence of 2 Axes, optional

        Returns
        -------
        matplotlib Figure
        """
        d = self.diagram()
        v = d["speed_kmh"]
        a0 = axes[0]
        a0.plot(v, d["force_max_n"] / 1000, color="k", lw=1.8, label="most force at the wheels")
        a0.plot(v, d["force_envelope_n"] / 1000, color="C0", lw=0.9, ls="--",
                label="motor envelope")
        if np.isfinite(d["force_battery_n"]).any():
            a0.plot(v, d["force_battery_n"] / 1000, color="C2", lw=0.9, ls="--", label="battery")
        trac = d["force_traction_n"]
        a0.plot(v, trac / 1000, color="C3", lw=0.9, ls=":", label="traction μ·N")
        for i, pct in enumerate(self.diagram_grades_percent):
            a0.plot(v, d[f"resistance_{pct:g}_percent_n"] / 1000, color=f"C{4 + i % 6}", lw=0.8,
                    label=f"resistance, {pct:g} % grade")
        top = self.summary["top_speed_kmh"]
        a0.axvline(top, color="0.5", lw=0.7, ls="--")
        ymax = 1.15 * float(np.nanmax(np.minimum(d["force_envelope_n"], 1.5 * trac.max()))) / 1000
        a0.set_ylim(0, ymax)
        a0.set_xlim(0, v[-1])
        a0.set_xlabel("Speed [km/h]")
        a0.set_ylabel("Force [kN]")
        a0.set_title(f"Tractive-effort diagram; top speed {top:.0f} km/h "
                     f"({self.summary['top_speed_limited_by']})", fontsize=9)
        a0.grid(True, alpha=0.3)
        a0.legend(fontsize=7, frameon=False)
        a1 = axes[1]
        r = self.run
        a1.plot(r.time_s, r.speed_mps * MPS_TO_KMH, color="C0")
        t100 = self.summary["time_0_100_kmh_s"]
        if t100 is not None:
            a1.axhline(100, color="0.5", lw=0.7, ls="--")
            a1.axvline(t100, color="0.5", lw=0.7, ls="--")
            a1.annotate(f"0–100 km/h in {t100:.2f} s", (t100, 100), xytext=(5, -15),
                        textcoords="offset points", fontsize=8)
        a1.set_xlabel("Time [s]")
        a1.set_ylabel("Speed [km/h]")
        a1.set_title("Full throttle from rest", fontsize=9)
        a1.grid(True, alpha=0.3)
        fig = a0.figure
        fig.suptitle(self.vehicle.name, fontsize=10)
        fig.tight_layout()
        return fig


#: Samples of a run whose battery energy is integrated (:func:`run_battery_energy_j`): the
#: trapezoid's error on a full-throttle run is then well under 0.1 %.
_ENERGY_POINTS = 401


def run_battery_energy_j(vehicle: Vehicle, run: MotionResult, wind_speed_mps: float) -> float:
    r"""The chemical energy a full-throttle *run* takes from the battery [J]:
    :math:`\int P_{chem}\,dt` over the run's samples (trapezoid), P_chem the battery's chemical
    power for the motor's torque and speed at each sample, its losses and the auxiliaries
    (:meth:`tractive.physics.limits.WheelForceBounds.chemical_power_w`, at the starting OCV)."""
    bounds = WheelForceBounds(vehicle, wind_speed_mps)
    return float(bounds.chemical_energy_j(run.motor_torque_nm, run.speed_mps * bounds.w_per_v,
                                          run.time_s)[-1])


def _battery_lasts(vehicle: Vehicle, run: MotionResult, wind: float, again: Any) -> bool:
    """Whether the battery's window (:func:`window_energy_j`) holds what *run* (a run of two
    samples) takes from it: at once where the most the run can take fits
    (:meth:`~tractive.physics.limits.WheelForceBounds.most_chemical_energy_j`), else integrated
    over the run made again with more samples (``again(n_points)``)."""
    window = window_energy_j(vehicle)
    if window >= WheelForceBounds(vehicle, wind).most_chemical_energy_j(run.duration_s):
        return True
    return run_battery_energy_j(vehicle, again(_ENERGY_POINTS), wind) <= window


def _kmh(car: Vehicle, v: float, limited_by: str) -> float:
    """*v* in km/h; at the speed limiter its own number as the vehicle file gives it (115.0,
    not the 115.00000000000001 of the round trip through m/s)."""
    return car.drivetrain.max_vehicle_speed_kmh if limited_by == "speed limiter" else v * MPS_TO_KMH


def _time_between(vehicle: Vehicle, v0: float, v1: float, top: tuple[float, str], theta: float,
                  wind: float) -> float | None:
    """:func:`acceleration_time_s` with *top*, ``WheelForceBounds.top_speed`` of *vehicle*."""
    v_top, top_by = top
    # a speed limit is reached in a finite time (at it, the time), a force balance never
    if v1 > v_top * (1.0 + 1e-12) if top_by in _SPEED_LIMITS else v1 >= v_top * (1 - 1e-9):
        return None
    # the battery cannot give even the kinetic energy the run adds (every loss is on top of it)
    if window_energy_j(vehicle) < 0.5 * vehicle.equivalent_mass_kg * (v1 * v1 - v0 * v0):
        return None

    def again(n_points: int) -> MotionResult:
        return full_throttle(vehicle, initial_mps=v0, target_mps=v1, grade_rad=theta,
                             wind_speed_mps=wind, n_points=n_points)

    run = again(2)
    if run.ended_by != "target speed" or not _battery_lasts(vehicle, run, wind, again):
        return None
    return run.duration_s


def acceleration_time_s(vehicle: Vehicle, initial_mps: float, target_mps: float, *,
                        grade_rad: float = 0.0, wind_speed_mps: float = 0.0) -> float | None:
    r"""The full-throttle time from v₀ = *initial_mps* to v₁ = *target_mps* [m/s] on a grade
    [rad] in a headwind [m/s], as :func:`performance` reports its times (the sizing checks its
    target with it) [s]: :func:`full_throttle`'s, or None where the car never gets there (v₁ at
    or above a force balance's top speed, or above the speed limit; one at the limit is reached)
    or the window E_w (:func:`window_energy_j`) holds less than the run takes from it: less than
    ½·m_eq·(v₁² − v₀²), or than its chemical energy ∫P_chem dt (:func:`run_battery_energy_j`)."""
    car = performance_vehicle(vehicle)
    bounds = WheelForceBounds(car, check_wind_speed(wind_speed_mps))
    theta = _check_grade(grade_rad)
    top = bounds.top_speed(theta)
    if top[0] <= 0.0:
        return None
    return _time_between(car, float(initial_mps), float(target_mps), top, theta, bounds.wind)


def performance(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    *,
    grade_rad: float = 0.0,
    wind_speed_mps: float = 0.0,
    climb_speed_mps: float = 80.0 * KMH_TO_MPS,
    hold_grade_rad: float = math.atan(0.06),
) -> PerformanceResult:
    r"""Acceleration, top speed and gradeability from the envelope and the traction limit.

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
        A vehicle, or what :func:`tractive.load_vehicle` takes.
    grade_rad : float, optional
        Road angle of the acceleration runs and the top speed [rad] (level by default).
    wind_speed_mps : float, optional
        Headwind of the runs and the top speed [m/s] (still air by default, whatever the
        vehicle file says).
    climb_speed_mps : float, optional
        The speed for ``max_grade_at_speed_percent`` [m/s] (80 km/h by default).
    hold_grade_rad : float, optional
        The grade for ``speed_on_hold_grade_kmh`` [rad] (6 % by default).

    Returns
    -------
    PerformanceResult
    """
    given = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    car = performance_vehicle(given)
    mass, basis = performance_mass(car)
    theta = _check_grade(grade_rad)
    wind = check_wind_speed(wind_speed_mps)
    hold = _check_grade(hold_grade_rad)
    check_battery_gives_power(car)
    bounds = WheelForceBounds(car, wind)
    power_top = bounds.top_speed(theta)
    v_top, top_by = power_top
    if v_top <= 0.0:
        raise InputError(
            f"grade {math.tan(theta) * 100:.4g} %: {car.name!r} cannot move off on it (the most "
            f"force its wheels give at standstill is below the resistance); choose a gentler "
            "--grade-deg")
    v_top, top_by = _battery_energy_top_speed(bounds, v_top, top_by, theta)
    kmh100, mph60 = 100.0 * KMH_TO_MPS, 60.0 * MPH_TO_MPS
    t100 = _time_between(car, 0.0, kmh100, power_top, theta, wind)
    t60 = _time_between(car, 0.0, mph60, power_top, theta, wind)
    t80_120 = _time_between(car, 80.0 * KMH_TO_MPS, 120.0 * KMH_TO_MPS, power_top, theta, wind)
    def quarter_run(n_points: int) -> MotionResult:
        return full_throttle(car, distance_m=QUARTER_MILE_M, grade_rad=theta,
                             wind_speed_mps=wind, n_points=n_points)

    quarter = quarter_run(2)
    reached = (quarter.ended_by == "distance" and window_energy_j(car) >= 0.5 * (
        car.equivalent_mass_kg * float(quarter.speed_mps[-1]) ** 2)
        and _battery_lasts(car, quarter, wind, quarter_run))
    run_target = kmh100 if t100 is not None else 0.98 * v_top
    run = full_throttle(car, target_mps=run_target, grade_rad=theta, wind_speed_mps=wind)
    start, start_by = max_start_grade(car)
    climb, climb_by = max_grade_at_speed(car, climb_speed_mps, wind)
    v_hold, hold_by = speed_on_grade(car, hold, wind)
    lim = drive_force_limits(car, np.linspace(0.0, v_top, 2001), theta, wind)
    traction_speeds = lim.speed_mps[lim.binding == 3]
    f0 = drive_force_limits(car, 0.0, theta, wind)
    summary: dict[str, Any] = {
        "time_0_100_kmh_s": t100,
        "top_speed_kmh": _kmh(car, v_top, top_by),
        "max_start_grade_percent": 100.0 * math.tan(start),
        "time_0_60_mph_s": t60,
        "time_80_120_kmh_s": t80_120,
        "quarter_mile_s": quarter.duration_s if reached else None,
        "quarter_mile_trap_speed_kmh": float(quarter.speed_mps[-1]) * MPS_TO_KMH
        if reached else None,
        "top_speed_limited_by": top_by,
        "motor_speed_limited_top_speed_kmh": car.top_motor_speed_limited_mps * MPS_TO_KMH,
        "speed_limiter_kmh": car.drivetrain.max_vehicle_speed_kmh,
        "max_start_grade_deg": math.degrees(start),
        "start_grade_limited_by": start_by,
        "climb_speed_kmh": echo(climb_speed_mps * MPS_TO_KMH),
        "max_grade_at_speed_percent": None if climb is None else 100.0 * math.tan(climb),
        "max_grade_at_speed_limited_by": climb_by,
        "hold_grade_percent": echo(100.0 * math.tan(hold)),
        "speed_on_hold_grade_kmh": _kmh(car, v_hold, hold_by),
        "speed_on_hold_grade_limited_by": hold_by,
        "force_at_standstill_n": float(f0.max_n),
        "force_at_standstill_limited_by": BOUNDS[int(f0.binding)],
        "traction_limited_up_to_kmh": float(traction_speeds.max()) * MPS_TO_KMH
        if traction_speeds.size else 0.0,
        "grade_deg": echo(math.degrees(theta)),
        "wind_kmh": echo(wind * MPS_TO_KMH),
        "performance_mass_kg": mass,
        "performance_mass_basis": basis,
        "test_mass_kg": float(given.mass_kg),
        "curb_mass_kg": given.curb_mass_kg,
    }
    return PerformanceResult(vehicle=car, grade_rad=theta, wind_speed_mps=wind, summary=summary,
                             run=run)
