"""The compiled engine (both models) against an independent plain-Python implementation.

``engine_reference.reference_run`` re-implements the step specified in :mod:`tractive.engine.kernels.loop`
from the package's pure functions and the vehicle's own attributes, solving its implicit equations
by other means (bisection to the last float, Brent's method). The two must agree on every summary
value and every series to 1e-9 of the quantities involved, with every limit binding: the motor's
envelope, the battery's power and SOC window, the charge limit, the tyres' grip with weight
transfer, a wall the car cannot climb, a route whose grade changes along its distance. Then the
properties that hold whatever the numbers: the energy balance closes, SOC stays in its window, no
force goes beyond a limit, and without losses the battery gives exactly the wheels' energy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import tractive
from engine_reference import reference_run
from tractive.cycles import DriveCycle, concat
from tractive.engine.drivequality import TraceTolerance, check_tolerance, drive_quality
from tractive.engine.kernels.records import SERIES_ROWS
from tractive.engine.summary import SUMMARY_KEYS
from tractive.physics.climate import with_climate
from tractive.physics.powertrain import ocv_integral
from tractive.physics.resistance import resistive_forces
from tractive.units import KMH_TO_MPS, MPS_TO_KMH
from tractive.vehicle.params import vehicle_from_dict

RTOL = 1e-9
LECTURE = tractive.load_vehicle("lecture")

FORCE_SERIES = ("force_rolling_n", "force_grade_n", "force_aero_n", "force_inertia_n",
                "force_total_n", "force_demand_n", "force_drive_limit_n", "force_brake_limit_n",
                "force_traction_limit_n", "normal_load_driven_n", "force_shortfall_n")
POWER_SERIES = ("power_wheel_w", "power_motor_shaft_w", "power_motor_electrical_w",
                "loss_gear_w", "loss_motor_w", "power_friction_brake_w", "power_aux_w",
                "power_battery_terminal_w", "loss_battery_w", "power_battery_chemical_w",
                "battery_power_limit_w", "battery_charge_limit_w", "power_hvac_w",
                "power_battery_heater_w")
ENERGY_KEYS = ("energy_wheel_positive_j", "energy_wheel_negative_j", "energy_battery_j",
               "energy_grid_j", "regen_recovered_j", "energy_wheel_net_j", "energy_rolling_j",
               "energy_aero_j", "energy_grade_j", "energy_inertia_j", "loss_gear_j",
               "loss_motor_j", "loss_battery_j", "loss_brakes_j", "energy_aux_j",
               "regen_refused_soc_j", "energy_aux_unserved_j", "energy_hvac_j",
               "energy_battery_heater_j", "energy_hvac_unserved_j")
EXACT_KEYS = ("trace_met", "battery_depleted", "trace_miss_steps", "limited_by_motor_steps",
              "limited_by_battery_steps", "limited_by_traction_steps",
              "limited_by_brake_traction_steps")


def head(cycle: DriveCycle, n: int) -> DriveCycle:
    """The first n samples of a cycle."""
    return DriveCycle(cycle.time_s[:n], cycle.speed_mps[:n], cycle.grade[:n],
                      name=f"{cycle.name}[:{n}]")


def ramp(times, speeds_kmh, grade=None, name="crafted") -> DriveCycle:
    """A 1 Hz cycle through (time, speed) corners; *grade* a function of (time, speed)."""
    t = np.arange(0.0, times[-1] + 1.0)
    v = np.interp(t, times, speeds_kmh) * KMH_TO_MPS
    return DriveCycle(t, v, None if grade is None else grade(t, v), name=name)


def _series(result, key: str) -> np.ndarray:
    table = result.series.table()           # every engine row, the forward-only ones included
    return table[:, SERIES_ROWS.index(key)]


def _scales(car, cycle, ref) -> dict[str, float]:
    """What "near zero" means for each kind of quantity: 1e-9 of the forces, powers, energies,
    speeds and distances the run involves."""
    s = ref.series
    force = max([car.equivalent_mass_kg * car.environment.gravity_mps2]
                + [float(np.nanmax(np.abs(s[k]))) for k in FORCE_SERIES])
    speed = max(1.0, float(np.max(cycle.speed_mps)), float(np.max(s["speed_mps"])))
    power = max([force * speed] + [float(np.nanmax(np.abs(s[k]))) for k in POWER_SERIES])
    energy = power * cycle.duration_s + sum(abs(ref.summary[k]) for k in ENERGY_KEYS)
    distance = speed * cycle.duration_s + cycle.total_distance_m
    return {"force": force, "speed": speed, "power": power, "energy": energy,
            "distance": distance, "time": cycle.duration_s}


def _series_scale(key: str, sc: dict[str, float], ref) -> float:
    if key in FORCE_SERIES:
        return sc["force"]
    if key in POWER_SERIES:
        return sc["power"]
    if key == "speed_mps":
        return sc["speed"]
    if key == "distance_m":
        return sc["distance"]
    return max(1.0, float(np.nanmax(np.abs(ref.series[key]))))


def _summary_scale(key: str, sc: dict[str, float]) -> float:
    if key in ENERGY_KEYS:
        return sc["energy"]
    if key.endswith("_n"):
        return sc["force"]
    if key.endswith("_w"):
        return sc["power"]
    if key.endswith("_m"):
        return sc["distance"]
    if key.endswith("_s"):
        return sc["time"]
    if key.endswith("_mps"):
        return sc["speed"]
    if key.endswith("_wh_per_km"):
        return 1e5
    return 1.0


def forward_keys(car, cycle: DriveCycle, speed: np.ndarray, distance_m: float) -> dict:
    """The forward model's own summary keys from a speed trace, through the public functions
    of :mod:`tractive.engine.drivequality` (and the time lag, computed here)."""
    def road_load(v):
        return resistive_forces(car, v, 0.0, wind_speed_mps=0.0).total_n
    q = drive_quality(cycle.time_s, cycle.speed_mps, speed, road_load, car.mass_kg)
    tol = check_tolerance(cycle.time_s, cycle.speed_mps, speed, TraceTolerance())
    # the time at which the target first covered the distance driven (linear speed in a step)
    dist, t, v = cycle.distance_m, cycle.time_s, cycle.speed_mps
    if distance_m >= dist[-1]:
        lag = -(distance_m - dist[-1]) / v[-1] if v[-1] > 0 else 0.0
    else:
        k = max(int(np.searchsorted(dist, distance_m, side="left")), 1)
        a = (v[k] - v[k - 1]) / (t[k] - t[k - 1])
        s = distance_m - dist[k - 1]
        tau = s / v[k - 1] if abs(a) < 1e-12 and v[k - 1] > 0 else (
            0.0 if abs(a) < 1e-12 else (-v[k - 1] + math.sqrt(max(v[k - 1]**2 + 2 * a * s, 0)))
            / a)
        tau = min(max(tau, 0.0), t[k] - t[k - 1]) if dist[k] > dist[k - 1] else 0.0
        lag = t[-1] - (t[k - 1] + tau)
    return {"time_missed_s": lag, "time_outside_tolerance_s": tol.time_outside_s,
            "longest_excursion_s": tol.longest_excursion_s,
            "tolerance_excursions": tol.excursions, **q.summary}


def assert_agree(car, cycle: DriveCycle, model: str, *, initial_soc=None, quality=True):
    """Run the engine and the reference; every summary key and every series must agree."""
    ours = tractive.simulate(car, cycle, model=model, initial_soc=initial_soc)
    ref = reference_run(car, cycle, model=model, initial_soc=initial_soc)
    sc = _scales(car, cycle, ref)
    want = dict(ref.summary)
    if model == "forward":
        tol = check_tolerance(cycle.time_s, cycle.speed_mps, ref.series["speed_mps"],
                              TraceTolerance())
        want["trace_met"] = bool(tol.within and not want["battery_depleted"])
        want["max_speed_error_kmh"] = want["max_speed_error_mps"] * MPS_TO_KMH
        if quality:
            want.update(forward_keys(car, cycle, ref.series["speed_mps"], want["distance_m"]))
    keys = [k for k in SUMMARY_KEYS if k != "cycle"] + [
        k for k in want if k in ours.summary and k not in SUMMARY_KEYS]
    for key in keys:
        got, exp = ours.summary[key], want[key]
        if key.startswith("consumption_"):
            # a quotient: energy and distance are each held to the reference below; here the
            # identity (a tiny driven distance would turn their tolerances into a large one)
            energy = ours.summary["energy_" + key.split("_")[1] + "_j"]
            dist = ours.summary["distance_m"]
            if dist > 0:
                assert got == pytest.approx(energy / 3600.0 / (dist / 1000.0), rel=1e-12), key
            continue
        if key in EXACT_KEYS or isinstance(exp, bool):
            assert got == exp, (key, got, exp)
        elif isinstance(exp, float) and math.isnan(exp):
            assert math.isnan(got), (key, got)
        else:
            scale = _summary_scale(key, sc) if not key.startswith("j2951") else 1.0
            assert got == pytest.approx(exp, rel=RTOL, abs=RTOL * scale), (key, got, exp)
    # the terminal voltage P/I is undefined where (almost) no current flows: compared elsewhere
    # (the currents are held to an absolute floor of their run's scale: P/I is compared where
    # the current is well above it)
    amps = np.abs(ref.series["battery_current_a"])
    flowing = amps > max(1e-6, 1e-3 * float(np.nanmax(amps, initial=0.0)))
    # I(P) = 2P/(V + sqrt(V^2 - 4 R P)) is ill-conditioned near the maximum power transfer:
    # dI/dP = 1/(V - 2 R I) = 1/(2 V_t - V_oc). The powers agree to their tolerance; the
    # currents to that, times this slope, and the terminal voltages P/I as the currents
    v_t = np.nan_to_num(ref.series["battery_voltage_v"])
    slope = np.abs(2.0 * v_t - np.nan_to_num(ref.series["battery_ocv_v"]))
    p_tol = RTOL * _series_scale("power_battery_terminal_w", sc, ref)
    i_atol = RTOL * _series_scale("battery_current_a", sc, ref) + p_tol / np.maximum(slope,
                                                                                    1e-300)
    for key in SERIES_ROWS:
        got, exp = _series(ours, key), ref.series[key]
        rtol = RTOL
        atol = RTOL * _series_scale(key, sc, ref)
        if key == "battery_current_a":
            atol = i_atol
        elif key == "battery_voltage_v":   # P/I: the two root-finders' currents, divided
            got, exp, rtol = got[flowing], exp[flowing], 10 * RTOL
            atol = atol + np.abs(v_t[flowing]) * i_atol[flowing] / amps[flowing]
        if np.ndim(atol):
            bad = ~np.isclose(got, exp, rtol=rtol, atol=atol, equal_nan=True)
            assert not bad.any(), (model, key, np.flatnonzero(bad)[:5], got[bad][:5],
                                   exp[bad][:5])
            continue
        np.testing.assert_allclose(got, exp, rtol=rtol, atol=atol, equal_nan=True,
                                   err_msg=f"{model} {key}")
    return ours, ref


# --- the presets --------------------------------------------------------------------------

PRESET_CYCLES = {"lecture": "udds", "chevrolet_bolt_2020": "us06", "nissan_leaf_2016": "hwfet",
                 "renault_zoe_ze50_2022": "wltc_class3b", "tesla_model3_rwd_2022":
                 "real_trip_with_grade"}


def test_every_preset_is_covered():
    assert set(PRESET_CYCLES) == set(tractive.preset_names())


@pytest.mark.parametrize("model", ["backward", "forward"])
@pytest.mark.parametrize("preset", sorted(PRESET_CYCLES))
def test_presets_match_reference(preset, model):
    cycle = head(tractive.load_cycle(PRESET_CYCLES[preset]), 120)
    assert_agree(tractive.load_vehicle(preset), cycle, model)


# --- each limit binding -------------------------------------------------------------------

MAP = {"speed_rpm": [0.0, 3000.0, 9000.0, 15000.0], "torque_nm": [0.0, 50.0, 150.0, 400.0],
       "efficiency": [[0.70, 0.80, 0.85, 0.80], [0.85, 0.93, 0.95, 0.90],
                      [0.86, 0.94, 0.96, 0.91], [0.80, 0.90, 0.93, 0.88]],
       "generating_efficiency": [[0.68, 0.78, 0.84, 0.80], [0.84, 0.92, 0.94, 0.90],
                                 [0.85, 0.93, 0.95, 0.91], [0.80, 0.89, 0.92, 0.88]]}
LAUNCH = ramp([0, 2, 8, 12, 16, 22], [0, 0, 100, 100, 0, 0], name="launch and stop")


def _hill() -> DriveCycle:
    """60 km/h; +8 % for the first half of the route's distance, −8 % after."""
    t = np.arange(0.0, 121.0)
    v = np.interp(t, [0, 10, 110, 120], [0, 60, 60, 0]) * KMH_TO_MPS
    level = DriveCycle(t, v)
    grade = np.where(level.distance_m <= level.total_distance_m / 2, 0.08, -0.08)
    return DriveCycle(t, v, grade, name="hill")


def _descent() -> DriveCycle:
    return ramp([0, 150], [60, 60], lambda t, v: np.full(t.size, -0.06), name="descent")


def _wall() -> DriveCycle:
    return ramp([0, 10, 40], [0, 30, 30], lambda t, v: np.where(t > 15, 0.5, 0.0), name="wall")


def _udds_twice() -> DriveCycle:
    part = head(tractive.load_cycle("udds"), 140)
    return concat([part, part], name="udds[:140] twice")


CASES = {
    "weak_motor_us06": (
        LECTURE.with_updates({"motor.peak_power_w": 30000.0, "motor.peak_torque_nm": 120.0}),
        lambda: head(tractive.load_cycle("us06"), 200)),
    "small_battery_emptied": (
        LECTURE.with_updates({"battery.usable_energy_kwh": 0.15,
                              "battery.internal_resistance_ohm": 0.05}), _udds_twice),
    "descent_full_window": (
        LECTURE.with_updates({"battery.soc_max": 1.0, "battery.initial_soc": 0.98,
                              "battery.usable_energy_kwh": 8.0}), _descent),
    "charge_limited": (LECTURE.with_updates({"battery.max_charge_power_w": 5000.0}),
                       lambda: head(tractive.load_cycle("udds"), 200)),
    "low_mu_fwd": (LECTURE.with_updates({"tires.friction_coefficient": 0.3,
                                         "tires.wheel_inertia_kgm2": 3.0}), lambda: LAUNCH),
    "low_mu_rwd": (LECTURE.with_updates({"tires.friction_coefficient": 0.3,
                                         "tires.wheel_inertia_kgm2": 3.0,
                                         "drivetrain.drive": "RWD"}), lambda: LAUNCH),
    "low_mu_awd": (LECTURE.with_updates({"tires.friction_coefficient": 0.3,
                                         "tires.wheel_inertia_kgm2": 3.0,
                                         "drivetrain.drive": "AWD"}), lambda: LAUNCH),
    "wall": (LECTURE.with_updates({"motor.peak_torque_nm": 150.0}), _wall),
    "hill_by_position": (LECTURE.with_updates({"motor.peak_power_w": 25000.0}), _hill),
    "road_load_wind": (
        LECTURE.with_updates({"road_load.a_n": 130.0, "road_load.b_n_per_mps": 1.2,
                              "road_load.c_n_per_mps2": 0.41,
                              "environment.wind_speed_mps": 3.0}),
        lambda: head(tractive.load_cycle("us06"), 150)),
    "efficiency_map": (
        vehicle_from_dict({**LECTURE.to_dict(),
                           "motor": {**LECTURE.to_dict()["motor"], "efficiency_map": MAP}}),
        lambda: head(tractive.load_cycle("us06"), 150)),
    "custom_ocv": (
        LECTURE.with_updates({"battery.ocv_soc": (0.0, 0.5, 1.0),
                              "battery.ocv_v": (300.0, 350.0, 400.0),
                              "battery.internal_resistance_ohm": 0.2}),
        lambda: head(tractive.load_cycle("udds"), 150)),
    # a light, low-grip car that stops right where the route steepens (found by hypothesis):
    # its stopping time solves τ·(F_res(τ) − F_lim(τ)) = m_eq·v with F_res jumping with τ
    "stall_at_grade_change": (
        LECTURE.with_updates({
            "mass_kg": 483.9571080310273, "body.drag_coefficient": 0.7689046456339945,
            "body.frontal_area_m2": 1.0512372299393231, "body.cg_height_m": 1.3090417262950573,
            "body.wheelbase_m": 7.879637369055318,
            "tires.rolling_resistance_coefficient": 0.01576121827034985,
            "tires.wheel_radius_m": 0.45062872063744114,
            "tires.wheel_inertia_kgm2": 0.11272357059217405,
            "tires.friction_coefficient": 0.11715693655910576,
            "drivetrain.gear_ratio": 1.7437079144223278,
            "drivetrain.gear_efficiency": 0.9360001696367904, "drivetrain.drive": "RWD",
            "drivetrain.drive_axle_weight_fraction": 0.5577691230920092,
            "motor.inertia_kgm2": 0.07935180411579797, "motor.peak_power_w": 108358.38125310751,
            "motor.peak_torque_nm": 120.66811959592023, "motor.max_speed_rpm": 13353.422098196457,
            "motor.losses.copper_loss_w_per_nm": 41.85080081488775,
            "motor.losses.iron_fraction": 0.0022375301757256885,
            "motor.losses.windage_fraction": 0.019483806838693617,
            "motor.losses.constant_loss_w_per_nm": 0.018397992818953712,
            "battery.usable_energy_kwh": 5.486664525546285,
            "battery.max_discharge_power_w": 7057.441539533476,
            "battery.max_charge_power_w": 26302.87151465862,
            "battery.soc_min": 0.11506947435706993, "battery.soc_max": 0.7405934032816718,
            "battery.initial_soc": 0.2887955928601025,
            "battery.nominal_voltage_v": 656.0961369540563,
            "regen.driven_axle_braking_share": 0.3419554811774038,
            "regen.fade_full_speed_mps": 5.386850953978982,
            "regen.fade_zero_speed_mps": 1.548593882226223, "auxiliary.power_w": 2526.625314130075,
            "charger.efficiency": 0.9134982965907456,
            "environment.air_density_kg_per_m3": 0.8627965960344689,
            "environment.wind_speed_mps": 8.025590355618537}),
        lambda: DriveCycle(
            np.arange(0.0, 31.0, 2.0),
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.009786110812057, 0.0, 0.0, 0.7601998486744965,
             2.816358184227524, 5.909916396269222, 0.0, 0.0, 9.967866634735712,
             10.033758879538672, 0.0],
            [-0.00458504767504436, -0.12563959444251188, 0.09296047243044214,
             0.2423957819582752, 0.23188965120716604, 0.04232792802304058, 0.2605831620107509,
             0.6, 0.11530868933164279, 0.6, -0.14161295084854403, 0.02308218873029289,
             0.14886867293020845, -0.14650574345525644, -0.14101034079654332,
             -0.172108384764477], name="stop at a grade change")),
    "battery_limited_launch": (
        LECTURE.with_updates({"battery.max_discharge_power_w": 3000.0}),
        lambda: DriveCycle(np.arange(6.0), [0.0, 3.0, 6.0, 6.0, 3.0, 0.0], name="launch")),
    # the weather: a cold-soaked cabin warming at the heater's full power, the pack's
    # resistance, window and cold regeneration at its temperature
    "cold_ptc": (with_climate(LECTURE, -20.0, True), lambda: head(tractive.load_cycle("udds"), 240)),
    # a hot-soaked cabin in the sun, the air conditioner at its limits, a warm pack
    "hot_ac_sun": (
        with_climate(LECTURE, 40.0, True).with_updates({
            "hvac.solar_irradiance_w_per_m2": 850.0, "hvac.cabin_initial_c": 55.0,
            "hvac.max_cooling_power_w": 3000.0}),
        lambda: head(tractive.load_cycle("us06"), 150)),
    # a heat pump, a pack heater and a tiny battery: the window's bottom rises with the cold, the
    # pack empties and the HVAC and the heater get only what is left
    "cold_heat_pump_emptied": (
        with_climate(LECTURE, -10.0, True).with_updates({
            "hvac.heater": "heat_pump", "battery.usable_energy_kwh": 0.12,
            "battery.internal_resistance_ohm": 0.1,
            "battery_thermal.heater_power_w": 2000.0, "battery_thermal.heat_capacity_j_per_k":
            5000.0, "battery_thermal.conductance_to_ambient_w_per_k": 2.0}), _udds_twice),
    # a small passive pack on US06 at 35 °C: it heats past 45 °C within a minute and its power
    # is derated to none at 60 °C (the BMS's f_h), where it would have driven on hotter
    "hot_pack_derated": (
        with_climate(LECTURE, 35.0, False).with_updates({
            "battery.usable_energy_kwh": 10.0, "battery_thermal.heat_capacity_j_per_k": 3000.0,
            "battery_thermal.conductance_to_ambient_w_per_k": 0.0}),
        lambda: head(tractive.load_cycle("us06"), 300)),
    # 10 m/s held on a 45° descent on ice with heavy wheels: spinning the wheels up takes more
    # than the tyres' grip, so there is none left to brake with (the car coasts, nothing drives)
    "icy_descent_no_grip": (
        LECTURE.with_updates({"tires.friction_coefficient": 0.05,
                              "tires.wheel_inertia_kgm2": 4.0}),
        lambda: DriveCycle(np.arange(30.0), np.full(30, 10.0), np.full(30, -1.0),
                           name="icy 45° descent")),
    # 200 km/h asked for down 8 %: the car brakes to hold its top speed (the motor's, then a
    # speed limiter's)
    "overspeed_descent": (LECTURE, lambda: _overspeed()),
    "overspeed_descent_limiter": (
        LECTURE.with_updates({"drivetrain.max_vehicle_speed_kmh": 120.0}), lambda: _overspeed()),
    # parked on an 8 % slope on ice (tan θ > μ): the model holds it, and says the tyres cannot
    "parked_on_ice": (LECTURE.with_updates({"tires.friction_coefficient": 0.05}),
                      lambda: DriveCycle(np.arange(20.0), np.zeros(20), np.full(20, -0.08),
                                         name="parked, 8 % down")),
}


def _overspeed() -> DriveCycle:
    t = np.arange(120.0)
    return DriveCycle(t, np.minimum(t, 200.0 * KMH_TO_MPS), np.full(t.size, -0.08),
                      name="200 km/h down 8 %")


@pytest.fixture(scope="module")
def runs():
    """Each crafted case in both models, engine and reference (computed once)."""
    cache: dict = {}

    def get(name: str, model: str):
        if (name, model) not in cache:
            car, make = CASES[name]
            cycle = make()
            cache[name, model] = (car, cycle, *assert_agree(car, cycle, model))
        return cache[name, model]
    return get


@pytest.mark.parametrize("model", ["backward", "forward"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_limits_match_reference(runs, name, model):
    car, cycle, ours, _ref = runs(name, model)
    _assert_invariants(car, cycle, ours)


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_weak_motor_is_held_to_its_envelope(runs, model):
    car, _cycle, ours, _ref = runs("weak_motor_us06", model)
    s = ours.summary
    assert s["limited_by_motor_steps"] > 0 and s["max_motor_power_shortfall_w"] > 0
    assert not s["trace_met"]
    shaft = _series(ours, "power_motor_shaft_w")
    assert shaft.max() <= car.motor.peak_power_w * (1 + 1e-9)


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_small_battery_stops_at_soc_min(runs, model):
    car, cycle, ours, _ref = runs("small_battery_emptied", model)
    s, b = ours.summary, car.battery
    assert s["battery_depleted"] and not s["trace_met"]
    assert s["soc_end"] == pytest.approx(b.soc_min, abs=1e-12)
    # the charge drawn is the window's, exactly: Σ I·Δt = Q·(SOC_start − SOC_end)
    q = b.usable_energy_j / ocv_integral(b.soc_min, b.soc_max, *b.ocv_curve)
    drawn = float(np.sum(_series(ours, "battery_current_a")[1:] * cycle.dt_s))
    assert drawn == pytest.approx(q * (s["soc_start"] - s["soc_end"]), rel=1e-9)
    # at soc_min there is no traction power: the car stops and misses the rest of the trace
    empty = _series(ours, "soc")[:-1] <= b.soc_min + 1e-12      # steps that start empty
    assert empty.sum() > 10
    assert np.all(_series(ours, "power_motor_shaft_w")[1:][empty] <= 0.0)
    assert s["distance_missed_m"] > 0.0
    assert s["limited_by_battery_steps"] > 0


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_descent_regeneration_above_soc_max_goes_to_the_brakes(runs, model):
    car, _cycle, ours, _ref = runs("descent_full_window", model)
    s = ours.summary
    assert s["soc_end"] == 1.0
    assert np.all(_series(ours, "soc") <= car.battery.soc_max)
    assert s["regen_refused_soc_j"] > 1e5
    assert s["loss_brakes_j"] > s["regen_refused_soc_j"]
    assert not s["battery_depleted"] and s["trace_met"]


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_charge_limit_holds(runs, model):
    car, _cycle, ours, _ref = runs("charge_limited", model)
    terminal = _series(ours, "power_battery_terminal_w")
    assert terminal.min() >= -car.battery.max_charge_power_w * (1 + 1e-12)
    assert terminal.min() <= -0.999 * car.battery.max_charge_power_w   # and it binds


@pytest.mark.parametrize("model", ["backward", "forward"])
@pytest.mark.parametrize("drive", ["fwd", "rwd", "awd"])
def test_low_mu_launch_is_traction_limited(runs, drive, model):
    _car, _cycle, ours, _ref = runs(f"low_mu_{drive}", model)
    s = ours.summary
    assert s["limited_by_traction_steps"] > 0 and s["limited_by_brake_traction_steps"] > 0


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_wall_is_not_climbed(runs, model):
    car, cycle, ours, _ref = runs("wall", model)
    s = ours.summary
    assert not s["trace_met"] and s["stalled_time_s"] > 0.0
    x = _series(ours, "distance_m")
    at_wall = float(np.interp(15.0, cycle.time_s, cycle.distance_m))
    assert x[-1] < at_wall + 30.0                         # it stops a few metres up the wall
    assert np.all(_series(ours, "speed_mps")[-10:] == 0.0)
    # no energy for motion that did not happen: the grade energy is m·g·Δh of the distance driven
    rise = np.interp(x[-1], cycle.distance_m, cycle.elevation_m)
    g = car.environment.gravity_mps2
    assert s["energy_grade_j"] == pytest.approx(car.mass_kg * g * rise, rel=1e-9)


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_hill_grade_is_looked_up_by_position(runs, model):
    car, cycle, ours, _ref = runs("hill_by_position", model)
    s = ours.summary
    assert s["limited_by_motor_steps"] > 0
    rise = np.interp(s["distance_m"], cycle.distance_m, cycle.elevation_m)
    g = car.environment.gravity_mps2
    assert s["energy_grade_j"] == pytest.approx(car.mass_kg * g * rise, rel=1e-9, abs=1e-3)


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_a_hot_pack_is_derated_to_none_at_its_highest_temperature(runs, model):
    """f_h(T) = (60 − T)/(60 − 45) between 45 and 60 °C: each step's terminal power (less the
    HVAC and heater, off here) is at most P_dis·f_h(T at the step's start), so the pack stops
    giving power at 60 °C and cannot heat much beyond (one step's R·I² at most)."""
    car, _cycle, ours, _ref = runs("hot_pack_derated", model)
    temp = _series(ours, "temperature_battery_c")
    assert temp.max() > 59.0 and temp.max() < 61.0
    share = np.clip((60.0 - temp[:-1]) / 15.0, 0.0, 1.0)
    bus = _series(ours, "power_battery_terminal_w")[1:]
    assert np.all(bus <= car.battery.max_discharge_power_w * share * (1 + 1e-9) + 1e-6)
    assert ours.summary["limited_by_battery_steps"] > 50 and not ours.summary["trace_met"]


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_no_grip_to_brake_with_means_no_drive_torque(runs, model):
    """By hand: the brakes can give −F ≤ μ·m·g·cos θ − (m_eq − m)·a; spinning these wheels up at
    the descent's a ≈ g·sin θ (6.9 m/s²) takes (m_eq − m)·a ≈ 87·6.5 = 560 N > μ·m·g·cos θ =
    0.05·1500·9.81·0.707 = 520 N. With no grip to brake with the car coasts: the motor neither
    drives nor regenerates beyond rounding, the gear loses nothing, and it speeds up by
    m_eq·a = m·g·sin θ − F_RR − F_AD."""
    car, _cycle, ours, _ref = runs("icy_descent_no_grip", model)
    s = ours.summary
    assert not s["trace_met"] and s["limited_by_brake_traction_steps"] > 0
    assert _series(ours, "power_motor_shaft_w").max() <= 1e-6
    assert s["loss_gear_j"] >= 0.0
    v = _series(ours, "speed_mps")
    assert v[-1] > 100.0                              # it cannot hold 10 m/s
    coasting = (_series(ours, "force_brake_limit_n") == 0.0)[1:]
    assert coasting[:6].all()          # at first (then the drag slows the spin-up: grip again)
    f = _series(ours, "force_total_n")[1:]
    assert np.all(np.abs(f[coasting]) <= 1e-6 * car.mass_kg * 9.81)


@pytest.mark.parametrize("model", ["backward", "forward"])
@pytest.mark.parametrize("name", ["overspeed_descent", "overspeed_descent_limiter"])
def test_top_speed_is_held_on_a_descent(runs, name, model):
    """The lecture car's motor turns at most 12 000 rpm: 12 000·2π/60·r/G = 159.7 km/h (or the
    limiter's 120 km/h). Down 8 % the car would speed up beyond it by gravity: it brakes to hold
    it, F = F_RR + F_G + F_AD at the held speed (a = 0), a trace miss limited by the motor."""
    car, _cycle, ours, _ref = runs(name, model)
    s = ours.summary
    v_top = car.speed_limit_mps
    v = _series(ours, "speed_mps")
    assert v.max() <= v_top * (1 + 1e-12)
    assert _series(ours, "motor_speed_rpm").max() <= (v_top * car.drivetrain.gear_ratio
                                                        / car.tires.wheel_radius_m
                                                        * 60 / (2 * math.pi)) * (1 + 1e-9)
    held = np.flatnonzero((v[:-1] == v.max()) & (v[1:] == v.max())) + 1
    assert held.size > 20
    theta = math.atan(-0.08)
    res = resistive_forces(tractive.physics.resistance.resistance_params(car), v_top, theta,
                           car.environment.wind_speed_mps)
    assert _series(ours, "force_total_n")[held] == pytest.approx(float(res.total_n), rel=1e-9)
    assert float(res.total_n) < 0.0                  # braking (regeneration, then the brakes)
    assert np.all(_series(ours, "power_motor_shaft_w")[held] < 0.0)
    assert not s["trace_met"] and s["limited_by_motor_steps"] >= held.size


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_parked_on_a_slope_beyond_the_grip_is_said(runs, model):
    """tan θ = 0.08 > μ = 0.05: the brakes cannot hold it (m·g·sin θ = 1173 N against
    μ·m·g·cos θ = 733 N). Nothing here slides, so the car stays, and every step says a limit
    bound (the backward model's trace is then not met; the forward model's is its speed band's,
    which a car at rest keeps)."""
    _car, cycle, ours, _ref = runs("parked_on_ice", model)
    s = ours.summary
    assert s["distance_m"] == 0.0 and s["trace_met"] == (model == "forward")
    assert s["limited_by_brake_traction_steps"] == cycle.time_s.size - 1
    dry = tractive.simulate(LECTURE, cycle, model=model).summary
    assert dry["trace_met"] and dry["limited_by_brake_traction_steps"] == 0


def test_battery_limited_launch_moves_off(runs):
    """A battery that cannot feed the motor's peak torque at standstill still launches the car:
    at ω = 0 the motor gives the torque whose copper and constant losses the battery can feed."""
    _car, _cycle, ours, _ref = runs("battery_limited_launch", "backward")
    assert ours.summary["distance_m"] > 3.0
    assert _series(ours, "speed_mps")[1] > 0.5


# --- invariants ---------------------------------------------------------------------------

def _assert_invariants(car, cycle: DriveCycle, result) -> None:
    """What must hold for any vehicle on any cycle: the energy balance closes, SOC stays in its
    window, every loss is a loss, and no force or power goes beyond a limit at any step."""
    s = result.summary
    b = car.battery
    sc = max(abs(s[k]) for k in ENERGY_KEYS) + 1.0
    balance = (s["energy_wheel_net_j"] + s["loss_gear_j"] + s["loss_motor_j"]
               + s["loss_battery_j"] + s["loss_brakes_j"] + s["energy_aux_j"]
               + s["energy_hvac_j"] + s["energy_battery_heater_j"])
    assert s["energy_battery_j"] == pytest.approx(balance, rel=1e-9, abs=1e-9 * sc)
    terms = (s["energy_rolling_j"] + s["energy_aero_j"] + s["energy_grade_j"]
             + s["energy_inertia_j"])
    assert s["energy_wheel_net_j"] == pytest.approx(terms, rel=1e-9, abs=1e-9 * sc)
    # the inertia term is the change of kinetic energy, the grade term m·g·Δh of the route
    v = _series(result, "speed_mps")
    assert s["energy_inertia_j"] == pytest.approx(
        0.5 * car.equivalent_mass_kg * (v[-1]**2 - v[0]**2), rel=1e-9, abs=1e-9 * sc)
    rise = np.interp(s["distance_m"], cycle.distance_m, cycle.elevation_m)
    if s["distance_m"] > cycle.total_distance_m:    # beyond the route's end: its last grade
        theta = math.atan(cycle.grade[-1])
        rise = cycle.elevation_m[-1] + math.sin(theta) * (s["distance_m"]
                                                          - cycle.total_distance_m)
    g = car.environment.gravity_mps2
    assert s["energy_grade_j"] == pytest.approx(car.mass_kg * g * rise, rel=1e-9,
                                                abs=1e-9 * sc)
    soc = _series(result, "soc")
    assert np.all(soc >= b.soc_min) and np.all(soc <= b.soc_max)
    for key in ("loss_gear_w", "loss_motor_w", "loss_battery_w", "power_friction_brake_w"):
        assert _series(result, key).min() >= -1e-9 * sc, key
    f = _series(result, "force_total_n")
    tol = 1e-9 * (car.equivalent_mass_kg * g + np.abs(f).max())
    driving = (_series(result, "power_wheel_w") > 0) & (_series(result, "moving_fraction") > 0)
    assert np.all(f[driving] <= _series(result, "force_drive_limit_n")[driving] + tol)
    braking = _series(result, "power_wheel_w") < 0
    assert np.all(-f[braking] <= _series(result, "force_brake_limit_n")[braking] + tol)
    torque, t_max = _series(result, "motor_torque_nm"), _series(result, "motor_max_torque_nm")
    assert np.all(np.abs(torque) <= t_max * (1 + 1e-9) + 1e-9)
    # the limits are what is left for the drive and the auxiliaries once the HVAC and the pack
    # heater are fed
    bus = (_series(result, "power_battery_terminal_w") - _series(result, "power_hvac_w")
           - _series(result, "power_battery_heater_w"))[1:]
    p_tol = 1e-9 * (np.abs(bus).max() + 1.0)
    assert np.all(bus <= _series(result, "battery_power_limit_w")[1:] + p_tol)
    assert np.all(bus >= -_series(result, "battery_charge_limit_w")[1:] - p_tol)


# --- random vehicles on random cycles -----------------------------------------------------

def _log(lo: float, hi: float):
    return st.floats(math.log(lo), math.log(hi)).map(math.exp)


@st.composite
def vehicles(draw):
    """Vehicles the vehicle file accepts, from a moped to a truck, on Earth and elsewhere, with
    batteries from nearly empty to large and every limit within reach."""
    u = {
        "mass_kg": draw(_log(300.0, 40000.0)),
        "body.drag_coefficient": draw(st.floats(0.0, 1.0)),
        "body.frontal_area_m2": draw(st.floats(1.0, 10.0)),
        "body.cg_height_m": draw(st.floats(0.2, 2.0)),
        "body.wheelbase_m": draw(st.floats(1.5, 8.0)),
        "tires.rolling_resistance_coefficient": draw(st.floats(0.0, 0.03)),
        "tires.wheel_radius_m": draw(st.floats(0.2, 0.6)),
        "tires.wheel_inertia_kgm2": draw(st.sampled_from([0.0, 1.0, 3.0, 15.0])),
        "tires.friction_coefficient": draw(_log(0.1, 1.5)),
        "drivetrain.gear_ratio": draw(_log(1.0, 20.0)),
        "drivetrain.gear_efficiency": draw(st.floats(0.7, 1.0)),
        "drivetrain.drive": draw(st.sampled_from(["FWD", "RWD", "AWD"])),
        "drivetrain.drive_axle_weight_fraction": draw(st.floats(0.3, 0.8)),
        "motor.inertia_kgm2": draw(st.floats(0.0, 0.2)),
        "motor.peak_power_w": draw(_log(5e3, 4e5)),
        "motor.peak_torque_nm": draw(_log(30.0, 1500.0)),
        "motor.max_speed_rpm": draw(_log(3000.0, 20000.0)),
        "motor.losses.copper_loss_w_per_nm": draw(st.floats(0.0, 200.0)),
        "motor.losses.iron_fraction": draw(st.floats(0.0, 0.02)),
        "motor.losses.windage_fraction": draw(st.floats(0.0, 0.02)),
        "motor.losses.constant_loss_w_per_nm": draw(st.floats(0.0, 2.0)),
        "battery.usable_energy_kwh": draw(_log(0.05, 100.0)),
        "battery.max_discharge_power_w": draw(_log(1e3, 5e5)),
        "battery.max_charge_power_w": draw(_log(1e3, 3e5)),
        "battery.nominal_voltage_v": draw(st.floats(48.0, 800.0)),
        "regen.driven_axle_braking_share": draw(st.floats(0.0, 1.0)),
        "auxiliary.power_w": draw(st.floats(0.0, 3000.0)),
        "charger.efficiency": draw(st.floats(0.8, 1.0)),
        "environment.wind_speed_mps": draw(st.floats(-15.0, 15.0)),
        "environment.air_density_kg_per_m3": draw(st.floats(0.8, 1.4)),
        "environment.gravity_mps2": draw(st.sampled_from([9.81, 1.62, 24.8])),
    }
    lo, hi = sorted(draw(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2, unique=True)))
    u["battery.soc_min"], u["battery.soc_max"] = lo, hi
    u["battery.initial_soc"] = lo + draw(st.floats(0.0, 1.0)) * (hi - lo)
    resistance = draw(st.one_of(st.none(), st.just(0.0), _log(1e-3, 2.0)))
    if resistance is not None:
        u["battery.internal_resistance_ohm"] = resistance
    f0, f1 = sorted(draw(st.lists(st.floats(0.0, 6.0), min_size=2, max_size=2)))
    u["regen.fade_zero_speed_mps"], u["regen.fade_full_speed_mps"] = f0, f1
    if draw(st.booleans()):
        a, c = draw(st.floats(0.0, 500.0)), draw(st.floats(0.1, 1.0))
        # b ≥ −2√(a·c): the road load a + b·v + c·v² never negative (the vehicle refuses that)
        u.update({"road_load.a_n": a,
                  "road_load.b_n_per_mps": draw(st.floats(max(-2.0, -1.99 * (a * c) ** 0.5),
                                                          5.0)),
                  "road_load.c_n_per_mps2": c})
    return LECTURE.with_updates(u)


@st.composite
def cycles(draw):
    """Short cycles (a few dozen samples, steps of 0.1–3 s), stops included, random grades up
    to walls."""
    n = draw(st.integers(3, 24))
    if draw(st.booleans()):
        dt = np.full(n - 1, draw(st.sampled_from([0.1, 0.5, 1.0, 2.0])))
    else:
        dt = np.asarray(draw(st.lists(st.floats(0.2, 3.0), min_size=n - 1, max_size=n - 1)))
    t = np.concatenate(([0.0], np.cumsum(dt)))
    v = np.asarray(draw(st.lists(st.one_of(st.just(0.0), st.floats(0.0, 45.0)),
                                 min_size=n, max_size=n)))
    g = np.asarray(draw(st.lists(st.one_of(st.just(0.0), st.floats(-0.3, 0.3), st.just(0.6)),
                                 min_size=n, max_size=n)))
    return DriveCycle(t, v, g, name="random")


# The same 15 random vehicles and cycles on every run (derandomized, no shrinking), so the suite
# never flakes. Exploring further (360 more random examples, shrinking off) found the cases kept
# in tests/test_engine_reference_found.py, all fixed.
@settings(max_examples=15, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(car=vehicles(), cycle=cycles(), model=st.sampled_from(["backward", "forward"]))
def test_random_vehicles_match_reference(car, cycle, model):
    ours, _ref = assert_agree(car, cycle, model, quality=False)
    _assert_invariants(car, cycle, ours)


def test_standing_at_the_maximum_power_transfer_agrees():
    """A heavy car with a 42 N·m motor on a 60 % wall, whose 0.95 Ω pack cannot feed even its
    2.6 kW auxiliaries (V²/4R ≈ 2.3 kW): it stands, the pack gives its maximum power. There the
    current is ill-conditioned in the power (found by exploring: the engine and the reference
    differed by 1.6e-8 in the current with the powers equal to 1e-12)."""
    car = LECTURE.with_updates({
        "mass_kg": 4238.261896489599, "body.drag_coefficient": 1e-10,
        "body.frontal_area_m2": 7.020084677539305, "body.cg_height_m": 0.3,
        "body.wheelbase_m": 7.336766913580053,
        "tires.rolling_resistance_coefficient": 0.004187072500974976,
        "tires.wheel_radius_m": 0.29396977749315667, "tires.wheel_inertia_kgm2": 0.0,
        "tires.friction_coefficient": 0.3549381612565253,
        "drivetrain.gear_ratio": 6.340575860892377, "drivetrain.gear_efficiency": 0.8195092356467691,
        "drivetrain.drive": "FWD", "drivetrain.drive_axle_weight_fraction": 1 / 3,
        "motor.inertia_kgm2": 0.09711527054401702, "motor.peak_power_w": 110509.11839745166,
        "motor.peak_torque_nm": 42.364279899104325, "motor.max_speed_rpm": 16769.930314765632,
        "motor.losses.copper_loss_w_per_nm": 128.3189439778636,
        "motor.losses.iron_fraction": 0.0, "motor.losses.windage_fraction": 0.0075012236576057914,
        "motor.losses.constant_loss_w_per_nm": 0.6884041825297823,
        "battery.usable_energy_kwh": 2.8474393849227173,
        "battery.max_discharge_power_w": 110424.78440394883,
        "battery.max_charge_power_w": 238390.6403287745, "battery.soc_min": 0.3185311956424988,
        "battery.soc_max": 0.6418759137596436, "battery.initial_soc": 0.632010676034136,
        "battery.nominal_voltage_v": 94.00378490547835,
        "battery.internal_resistance_ohm": 0.9485561298635952,
        "regen.driven_axle_braking_share": 0.0019781528794018404,
        "regen.fade_full_speed_mps": 2.2, "regen.fade_zero_speed_mps": 1.6674162701607207,
        "auxiliary.power_w": 2572.26608235412, "charger.efficiency": 0.8,
        "environment.air_density_kg_per_m3": 1.33342216120541,
        "environment.wind_speed_mps": -6.7838291208793375})
    t = np.arange(12) * 0.5
    v = np.array([0.0, 0.0, 0.9, 0.0, 32.4170096, 0.0, 0.0, 0.0, 38.4343778, 0.0, 0.0, 0.0])
    g = np.array([-0.206190441, 0.0, 0.6, 0.0, -0.296745244, 0.0, 0.0, 0.0, 0.6, 0.6, 0.6,
                  -0.0917519176])
    cycle = DriveCycle(t, v, g, name="wall")
    for model in ("backward", "forward"):
        ours, _ref = assert_agree(car, cycle, model, quality=False)
        _assert_invariants(car, cycle, ours)
        assert ours.summary["energy_aux_unserved_j"] > 0.0     # the pack cannot feed them all


# --- without losses -----------------------------------------------------------------------

LOSSLESS = LECTURE.with_updates({
    "drivetrain.gear_efficiency": 1.0, "battery.internal_resistance_ohm": 0.0,
    "auxiliary.power_w": 0.0, "motor.losses.copper_loss_w_per_nm": 0.0,
    "motor.losses.iron_fraction": 0.0, "motor.losses.windage_fraction": 0.0,
    "motor.losses.constant_loss_w_per_nm": 0.0, "regen.fade_full_speed_mps": 0.0,
    "regen.fade_zero_speed_mps": 0.0, "battery.soc_min": 0.0, "battery.soc_max": 1.0,
    "battery.initial_soc": 0.5, "tires.friction_coefficient": 2.0})


@pytest.mark.parametrize("model", ["backward", "forward"])
@pytest.mark.parametrize("cycle_name", ["udds", "real_trip_with_grade"])
def test_without_losses_battery_energy_is_wheel_energy(cycle_name, model):
    cycle = tractive.load_cycle(cycle_name)
    s = tractive.simulate(LOSSLESS, cycle, model=model).summary
    for key in ("loss_gear_j", "loss_motor_j", "loss_battery_j", "loss_brakes_j",
                "energy_aux_j"):
        assert s[key] == pytest.approx(0.0, abs=1e-9 * s["energy_wheel_positive_j"]), key
    assert s["energy_battery_j"] == pytest.approx(s["energy_wheel_net_j"], rel=1e-9)
    # and the wheels' energy is the resistances' plus the change of kinetic energy
    assert s["energy_wheel_net_j"] == pytest.approx(
        s["energy_rolling_j"] + s["energy_aero_j"] + s["energy_grade_j"]
        + s["energy_inertia_j"], rel=1e-9,
        abs=1e-9 * s["energy_wheel_positive_j"])


def test_without_losses_matches_reference():
    cycle = head(tractive.load_cycle("real_trip_with_grade"), 150)
    for model in ("backward", "forward"):
        ours, ref = assert_agree(LOSSLESS, cycle, model)
        wheel = float(np.sum(ref.series["power_wheel_w"][1:] * cycle.dt_s))
        assert ours.summary["energy_battery_j"] == pytest.approx(wheel, rel=1e-9)
