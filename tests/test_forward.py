"""The forward model: driver in the loop, limits never exceeded, energies as the backward model's,
SAE J2951 metrics, and `tractive cycle --model`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tractive
from tractive.cycles import DriveCycle
from tractive.engine.drivequality import check_tolerance, drive_quality
from tractive.engine.forward import DriverModel, ForwardResult, simulate_forward
from tractive.engine.summary import SUMMARY_KEYS
from tractive.physics.drivetrain import max_motor_torque
from tractive.physics.traction import drive_layout, driven_axle_load
from tractive.units import RPM_TO_RADPS

ENERGY_KEYS = ("energy_wheel_positive_j", "energy_wheel_negative_j", "energy_battery_j",
               "regen_recovered_j", "loss_gear_j", "loss_motor_j", "loss_battery_j",
               "loss_brakes_j", "energy_aux_j", "energy_aero_j", "energy_rolling_j")


def weak_car():
    return tractive.load_vehicle(None).with_updates(
        {"motor.peak_power_w": 20000.0, "motor.peak_torque_nm": 100.0})


@pytest.mark.parametrize("name", ["lecture", "tesla_model3_rwd_2022"])
@pytest.mark.parametrize("cycle", ["udds", "hwfet"])
def test_same_energies_as_backward_where_no_limit_binds(name, cycle):
    """No limit binding: the driver lands on every sample and the step is the backward one."""
    f = simulate_forward(name, cycle).summary
    b = tractive.simulate(name, cycle, model="backward").summary
    assert f["trace_met"] and b["trace_met"] and f["trace_miss_steps"] == 0
    for key in ENERGY_KEYS:
        assert f[key] == pytest.approx(b[key], rel=1e-12, abs=1e-6), key
    assert f["j2951_rmsse_mps"] == 0.0 and f["distance_missed_m"] == 0.0


def test_energies_within_one_percent_where_the_trace_is_met_with_limits():
    """The Zoe (in the lecture's air, 1.25 kg/m³) meets US06 within the tolerance band, at a
    limit for a step: the backward model (which imposes the trace) and the forward one agree
    within 1 % — in fact to about 1e-5."""
    zoe = tractive.load_vehicle("renault_zoe_ze50_2022").with_updates(
        {"environment.air_density_kg_per_m3": 1.25})
    f = simulate_forward(zoe, "us06").summary
    b = tractive.simulate(zoe, "us06", model="backward").summary
    assert f["trace_met"] and f["trace_miss_steps"] >= 1 and not b["trace_met"]
    diff = abs(f["energy_battery_j"] / b["energy_battery_j"] - 1)
    assert diff < 0.01
    assert diff < 1e-4  # the measured agreement: 1.3e-5


def test_weak_car_misses_us06_and_the_metrics_say_how():
    res = simulate_forward(weak_car(), "us06")
    s = res.summary
    assert set(SUMMARY_KEYS) <= set(s)
    assert not s["trace_met"] and s["longest_excursion_s"] >= 2.0
    assert s["limited_by_motor_steps"] > 0 and s["distance_missed_m"] > 100
    assert s["time_missed_s"] > 0 and s["distance_m"] < s["distance_target_m"]
    assert s["j2951_er_percent"] < 0 and s["j2951_dr_percent"] < 0 and s["j2951_iwr_percent"] < 0
    assert s["j2951_rmsse_kmh"] > 1
    assert np.all(res.series["speed_mps"] <= res.series["speed_target_mps"] + 1.0)


@pytest.mark.parametrize("car", ["weak", "rwd_hill"])
def test_energy_balance_closes(car):
    if car == "weak":
        vehicle, cycle = weak_car(), tractive.load_cycle("us06")
    else:
        vehicle = tractive.load_vehicle("lecture").with_updates(
            {"drivetrain.drive": "RWD", "drivetrain.drive_axle_weight_fraction": 0.45,
             "tires.friction_coefficient": 0.5, "battery.max_charge_power_w": 20000.0})
        base = tractive.load_cycle("udds")
        grade = 0.06 * np.sin(base.time_s / 80.0)
        cycle = DriveCycle(base.time_s, base.speed_mps, grade, name="hilly udds")
    s = simulate_forward(vehicle, cycle).summary
    parts = (s["energy_wheel_net_j"] + s["loss_gear_j"] + s["loss_motor_j"] + s["loss_battery_j"]
             + s["loss_brakes_j"] + s["energy_aux_j"])
    assert parts == pytest.approx(s["energy_battery_j"], rel=1e-9)
    terms = s["energy_rolling_j"] + s["energy_aero_j"] + s["energy_grade_j"] + s["energy_inertia_j"]
    assert terms == pytest.approx(s["energy_wheel_net_j"], rel=1e-9, abs=1e-3)
    assert s["loss_brakes_j"] >= -1e-6 and s["regen_recovered_j"] <= -s["energy_wheel_negative_j"]


def test_stall_on_a_hill_too_steep():
    """A 40 % ramp the weak car cannot climb: it stops within the step and is held, the energy
    balance still closes."""
    t = np.arange(0.0, 41.0)
    v = np.minimum(t, 10.0) * 1.0
    grade = np.where(t > 15, 0.4, 0.0)
    s = simulate_forward(weak_car(), DriveCycle(t, v, grade, name="ramp")).summary
    assert s["stalled_time_s"] > 0 and not s["trace_met"]
    parts = (s["energy_wheel_net_j"] + s["loss_gear_j"] + s["loss_motor_j"] + s["loss_battery_j"]
             + s["loss_brakes_j"] + s["energy_aux_j"])
    assert parts == pytest.approx(s["energy_battery_j"], rel=1e-9)
    terms = s["energy_rolling_j"] + s["energy_aero_j"] + s["energy_grade_j"] + s["energy_inertia_j"]
    assert terms == pytest.approx(s["energy_wheel_net_j"], rel=1e-9, abs=1e-3)


US06 = tractive.load_cycle("us06")
SHORT = DriveCycle(US06.time_s[:260], US06.speed_mps[:260],
                   0.08 * np.sin(US06.time_s[:260] / 30.0), name="us06 start, hilly")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    power=st.floats(15e3, 250e3), torque=st.floats(60.0, 600.0), mass=st.floats(900.0, 2500.0),
    mu=st.floats(0.2, 1.2), drive=st.sampled_from(["FWD", "RWD", "AWD"]),
    p_dis=st.floats(8e3, 300e3), p_chg=st.floats(2e3, 150e3), gear=st.floats(5.0, 12.0),
    kp=st.floats(0.2, 3.0),
)
def test_never_beyond_any_limit(power, torque, mass, mu, drive, p_dis, p_chg, gear, kp):
    car = tractive.load_vehicle("lecture").with_updates({
        "motor.peak_power_w": power, "motor.peak_torque_nm": torque, "mass_kg": mass,
        "tires.friction_coefficient": mu, "drivetrain.drive": drive,
        "battery.max_discharge_power_w": p_dis, "battery.max_charge_power_w": p_chg,
        "drivetrain.gear_ratio": gear, "auxiliary.power_w": 300.0})
    res = simulate_forward(car, SHORT, driver=DriverModel(proportional_gain_per_s=kp))
    s = res.series
    tol = 1e-9
    moving = s["moving_fraction"][1:] > 0
    w = s["motor_speed_rpm"][1:] * RPM_TO_RADPS
    t_max = max_motor_torque(w, torque, power, car.motor.max_speed_radps)
    tq = s["motor_torque_nm"][1:]
    assert np.all(np.abs(tq) <= t_max * (1 + tol) + 1e-9)
    # the battery: discharge and charge power at its terminals
    p_bus = s["power_battery_terminal_w"][1:]
    assert np.all(p_bus <= p_dis * (1 + tol) + 1e-6)
    assert np.all(p_bus >= -p_chg * (1 + tol) - 1e-6)
    # the tires: the force they pass to the road within μ·N_d of that step's load, where the
    # motor's force at the wheels less what accelerates the rotor and driven wheels (m_drv·a)
    # reaches the road; the grade is the route's where the car is (by position)
    veh = car
    accel = np.where(moving, s["acceleration_mps2"][1:] / np.where(moving, s["moving_fraction"][1:], 1), 0.0)
    theta = np.arctan(s["grade"][1:])
    load = driven_axle_load(mass, drive_layout(veh), veh.body.cg_height_m, veh.body.wheelbase_m,
                            accel, theta, s["force_aero_n"][1:], veh.environment.gravity_mps2)
    dtr = veh.drivetrain
    share = 1.0 if drive == "AWD" else 0.5
    m_drv = (share * veh.tires.wheel_inertia_kgm2
             + dtr.gear_ratio**2 * veh.motor.inertia_kgm2 / dtr.gear_efficiency) / veh.tires.wheel_radius_m**2
    k = dtr.gear_ratio * dtr.gear_efficiency / veh.tires.wheel_radius_m
    drive_force = np.where(tq > 0, tq * k - m_drv * accel, 0.0)
    regen_force = np.where(tq < 0, -tq * dtr.gear_ratio
                           / (dtr.gear_efficiency * veh.tires.wheel_radius_m) + m_drv * accel, 0.0)
    assert np.all(drive_force <= mu * load * (1 + tol) + 1e-6)
    assert np.all(regen_force <= mu * load * (1 + tol) + 1e-6)
    total = s["force_total_n"][1:] - (veh.equivalent_mass_kg - mass) * accel
    assert np.all(-total <= mu * mass * 9.81 * np.cos(theta) * (1 + tol) + 1e-6)
    assert np.all(s["speed_mps"] >= 0)


def test_j2951_hand_computed_case():
    """Constant target 10 m/s and driven 11 m/s for 100 s. After J2951's two 5-point passes the
    1001 samples read 0, 0, 3V/5, 4V/5, V … V, 4V/5, 3V/5, 0, 0, so (by hand):
    D = 0.1 s·995.8·V, IW = CE = ½·M_e·V² (no road load), ASC = 2V, RMSSE = ΔV·√(995/1001)."""
    t = np.arange(0.0, 101.0)
    target, driven = np.full(t.size, 10.0), np.full(t.size, 11.0)
    q = drive_quality(t, target, driven, lambda v: np.zeros_like(v), 1000.0)
    me = 1.015 * 1000.0
    assert q.distance_target_m == pytest.approx(99.58 * 10, rel=1e-12)
    assert q.inertial_work_target_j == pytest.approx(0.5 * me * 100, rel=1e-12)
    assert q.cycle_energy_driven_j == pytest.approx(0.5 * me * 121, rel=1e-12)
    assert q.asc_target_mps == pytest.approx(20.0, rel=1e-12)
    assert q.distance_rating_percent == pytest.approx(10.0, rel=1e-12)
    assert q.energy_rating_percent == pytest.approx(21.0, rel=1e-12)
    assert q.inertial_work_rating_percent == pytest.approx(21.0, rel=1e-12)
    assert q.absolute_speed_change_rating_percent == pytest.approx(10.0, rel=1e-12)
    assert q.energy_economy_rating_percent == pytest.approx((1 - 1.1 / 1.21) * 100, rel=1e-12)
    assert q.rmsse_mps == pytest.approx(math.sqrt(995 / 1001), rel=1e-12)


def test_j2951_road_load_part():
    """With a constant road load F0 the cycle energy adds F0 times the distance where the
    inertial force does not make the total negative."""
    t = np.arange(0.0, 101.0)
    v = np.full(t.size, 10.0)
    q = drive_quality(t, v, v, lambda s: np.full_like(s, 50.0), 1000.0)
    assert q.energy_rating_percent == 0.0 and q.rmsse_mps == 0.0
    assert q.cycle_energy_target_j > 50.0 * 99.58 * 10 * 0.99


def test_tolerance_band():
    """A 0 → 10 m/s step at t = 10 s (a ramp from 9 to 10 s) driven k seconds late: 1 s late
    stays in the ±1 s band; 2 s late leaves it from 10.1 s to 11.9 s (where the late ramp
    crosses 10 − 0.894 m/s), 1.9 s, accepted; 3 s late, 2.9 s, not."""
    t = np.arange(0.0, 21.0)
    target = np.where(t >= 10, 10.0, 0.0)
    assert check_tolerance(t, target, np.clip(target - 0.5, 0, None)).within
    one, two, three = (check_tolerance(t, target, np.where(t >= 10 + k, 10.0, 0.0))
                       for k in (1, 2, 3))
    assert one.within and one.time_outside_s == 0
    assert two.within and two.longest_excursion_s == pytest.approx(1.9, abs=1e-9)
    assert not three.within and three.longest_excursion_s == pytest.approx(2.9, abs=1e-9)
    assert three.time_below_s == pytest.approx(2.9) and three.time_above_s == 0


def test_bad_arguments():
    with pytest.raises(tractive.InputError, match="proportional_gain_per_s"):
        DriverModel(proportional_gain_per_s=0.0)
    with pytest.raises(tractive.InputError, match="driver"):
        simulate_forward("lecture", "udds", driver="fast")


def test_results_are_the_dataclasses_their_constructors_make():
    """The simulations make their frozen results without the dataclass ``__init__``
    (tractive.outputs.result.frozen_from_dict): every field set, nothing else, the objects the
    constructor makes from the same values; no class has a ``__post_init__`` that would be
    skipped. The forward summary's keys in order and typed."""
    import dataclasses

    from tractive.engine.drivequality import DriveQuality, ToleranceCheck
    from tractive.engine.forward import FORWARD_SUMMARY_KEYS

    for model in ("backward", "forward"):
        res = tractive.simulate(weak_car(), "us06", model=model)
        parts = [res] + ([res.quality, res.tolerance] if model == "forward" else [])
        for obj in parts:
            cls = type(obj)
            assert not hasattr(cls, "__post_init__")
            names = [f.name for f in dataclasses.fields(cls)]
            read = {"quality", "tolerance"} if cls is ForwardResult else set()
            assert set(vars(obj)) - read == set(names)     # (records made on first read)
            again = cls(**{n: getattr(obj, n) for n in names})
            assert all(getattr(again, n) is getattr(obj, n) for n in names), cls
    q, check = res.quality, res.tolerance                # (the forward result)
    assert res.quality is q and res.tolerance is check   # made once
    assert res.summary["trace_met"] is (check.within and not res.summary["battery_depleted"])
    assert check.excursions == res.summary["tolerance_excursions"]
    assert q.summary.items() <= res.summary.items()
    values = [getattr(q, f.name) for f in dataclasses.fields(DriveQuality)]
    assert DriveQuality.from_array(values) == DriveQuality.from_array(np.array(values)) == q
    row = [check.time_outside_s, check.longest_excursion_s, float(check.excursions),
           check.time_below_s, check.time_above_s, float(check.within)]
    assert ToleranceCheck.from_array(row) == ToleranceCheck.from_array(np.array(row)) == check
    assert check.excursions > 0 and type(check.excursions) is int and check.within is False
    summary = res.summary
    assert tuple(summary) == SUMMARY_KEYS + FORWARD_SUMMARY_KEYS
    assert summary["trace_met"] is False and summary["model"] == "forward"
    assert type(summary["tolerance_excursions"]) is int
    assert type(summary["trace_miss_steps"]) is int and type(summary["battery_depleted"]) is bool


def test_result_table_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    res = simulate_forward(weak_car(), "us06")
    df = res.to_dataframe()
    assert {"speed_target_mps", "speed_mps", "limited_by"} <= set(df.columns)
    assert set(df["limited_by"]) >= {"none", "motor"}
    axes = res.plot()
    axes.ravel()[0].figure.savefig(tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_cycle_cli_models(cli):
    fwd = cli("cycle", "--cycle", "hwfet", "--json").json()
    back = cli("cycle", "--cycle", "hwfet", "--json", "--model", "backward").json()
    assert fwd["model"] == "forward" and back["model"] == "backward"
    assert fwd["energy_battery_j"] == pytest.approx(back["energy_battery_j"], rel=1e-12)
    assert "j2951_rmsse_kmh" in fwd and fwd["trace_met"] is True
    cli("cycle", "--model", "sideways").assert_input_error("--model", "forward or backward")


def test_cycle_cli_weak_car_forward(cli, tmp_path):
    (tmp_path / "weak.toml").write_text("[motor]\npeak_power_w = 20000.0\npeak_torque_nm = 100.0\n")
    run = cli("cycle", "--vehicle", "weak.toml", "--cycle", "us06", cwd=tmp_path)
    assert run.returncode == 0 and "outside the tolerance band" in run.stdout
    assert "J2951" in run.stdout


@pytest.mark.parametrize("name", ["udds", "hwfet", "wltc_class3b", "us06"])
def test_the_plotted_tolerance_band_is_the_band(name):
    """The figure draws the band through its corners only: the same band (every dropped point
    lies on the line through its neighbours kept), far fewer points."""
    from tractive.engine.drivequality import tolerance_band
    from tractive.engine.plotting import band_vertices

    cycle = tractive.load_cycle(name)
    grid, lo, hi = tolerance_band(cycle.time_s, cycle.speed_mps)
    g, low, high = band_vertices(grid, lo, hi)
    assert g[0] == grid[0] and g[-1] == grid[-1] and g.size < grid.size / 5
    assert np.interp(grid, g, low) == pytest.approx(lo, abs=1e-6)        # m/s
    assert np.interp(grid, g, high) == pytest.approx(hi, abs=1e-6)
    few = np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.array([1.0, 2.0])
    assert all(a is b for a, b in zip(band_vertices(*few), few, strict=True))
