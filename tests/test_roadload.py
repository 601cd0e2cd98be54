"""Coastdown coefficients: units, the inverse estimate, coastdown curves and the fit; the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tractive
from tractive.errors import InputError
from tractive.studies.roadload import (
    check_road_load_over_speeds,
    coastdown_curve,
    coefficient_from_si,
    coefficient_to_si,
    estimate_resistance,
    fit_coastdown,
    fit_coastdown_csv,
    parse_coefficients,
    road_load_from_us,
    road_load_to_us,
    unit_factor,
)
from tractive.units import LBF_TO_N, MPH_TO_MPS
from tractive.vehicle.params import RoadLoad

# BMW i4 eDrive40 (18" wheels), EPA 2022 Test Car List target coefficients
I4 = (33.9, 0.034, 0.01668)


def test_us_factors_are_the_exact_definitions():
    assert unit_factor("lbf") == (0.45359237 * 9.80665, 0)
    assert unit_factor("lbf/mph") == (LBF_TO_N / (1609.344 / 3600), 1)
    assert unit_factor("lbf/mph^2") == (LBF_TO_N / MPH_TO_MPS**2, 2)
    for spelling in ("lbf/mph2", "lbf/mph²", "LBF / MPH^2", "lbf/(mph)^2"):
        assert unit_factor(spelling) == unit_factor("lbf/mph^2")
    assert unit_factor("N/(km/h)^2") == (pytest.approx(3.6**2, rel=1e-15), 2)
    assert unit_factor("N/(m/s)") == (1.0, 1)


@pytest.mark.parametrize("unit", ["lbf", "lbf/mph", "lbf/mph^2", "N/(km/h)", "kgf/kmh^2", "kN"])
def test_conversions_round_trip(unit):
    values = np.array([-3.7, 0.0, 1e-6, 0.0123, 42.0, 1.5e4])
    si = coefficient_to_si(values, unit)
    back = coefficient_from_si(si, unit)
    np.testing.assert_allclose(back, values, rtol=1e-15, atol=0)


def test_us_road_load_round_trips_and_matches_hand_values():
    rl = road_load_from_us(*I4)
    assert rl.a_n == pytest.approx(33.9 * 4.4482216152605, rel=1e-15)
    assert rl.c_n_per_mps2 == pytest.approx(0.01668 * 4.4482216152605 / 0.44704**2, rel=1e-15)
    np.testing.assert_allclose(road_load_to_us(rl), I4, rtol=1e-14)


@pytest.mark.parametrize("unit", ["furlong", "lbf/furlong", "lbf/mph^3x", "", "N/"])
def test_unknown_unit_raises_naming_it(unit):
    with pytest.raises(InputError, match="unit"):
        unit_factor(unit)


def test_unit_of_the_wrong_order_is_refused():
    with pytest.raises(InputError, match="speed power 1"):
        coefficient_to_si(1.0, "lbf/mph", order=2)


@pytest.mark.parametrize("coefficients, fragment", [
    ((-1.0, 0.1, 0.02), "a = -4.44822 N: expected a ≥ 0"),
    ((30.0, 0.1, 0.0), "expected c > 0"),
    ((30.0, 0.1, -0.01), "expected c > 0"),
])
def test_non_physical_us_coefficients_raise(coefficients, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(")):
        road_load_from_us(*coefficients)


def test_parse_coefficients_rejects_malformed_text():
    with pytest.raises(InputError, match="three numbers"):
        parse_coefficients("1,2", "--road-load-us")
    with pytest.raises(InputError, match="B = 'x'"):
        parse_coefficients("1,x,3", "--road-load-us")


def test_negative_force_within_the_speeds_driven_is_refused():
    # b strongly negative: F(v) = 50 − 12 v + 0.4 v² is negative between 5 and 25 m/s
    rl = RoadLoad(a_n=50.0, b_n_per_mps=-12.0, c_n_per_mps2=0.4)
    check_road_load_over_speeds(rl, 4.0)  # below the negative region: fine
    with pytest.raises(InputError, match="at v = 15 m/s"):
        check_road_load_over_speeds(rl, 30.0)


def test_estimate_recovers_mu_and_drag_area():
    car = tractive.load_vehicle("lecture")
    a = car.tires.rolling_resistance_coefficient * car.mass_kg * car.environment.gravity_mps2
    c = 0.5 * car.environment.air_density_kg_per_m3 * car.body.drag_coefficient * 2.2
    est = estimate_resistance(RoadLoad(a_n=a, b_n_per_mps=0.0, c_n_per_mps2=c), car.mass_kg,
                              frontal_area_m2=2.2)
    assert est.rolling_resistance_coefficient == pytest.approx(0.01, rel=1e-14)
    assert est.drag_area_m2 == pytest.approx(0.26 * 2.2, rel=1e-14)
    assert est.drag_coefficient == pytest.approx(0.26, rel=1e-14)
    assert est.clamped == () and est.warnings == ()


def test_estimate_never_returns_a_negative_silently():
    with pytest.raises(InputError, match="a ≥ 0"):
        estimate_resistance((-20.0, 3.0, 0.4), 1500.0)
    with pytest.raises(InputError, match="c > 0"):
        estimate_resistance((100.0, 3.0, -0.1), 1500.0)
    est = estimate_resistance((-20.0, 3.0, -0.1), 1500.0, clamp=True)
    assert est.rolling_resistance_coefficient == 0.0 and est.drag_area_m2 == 0.0
    assert set(est.clamped) == {"rolling_resistance_coefficient", "drag_area_m2"}
    assert len(est.warnings) == 2 and all("clamped" in w for w in est.warnings)


def _i4_vehicle():
    rl = road_load_from_us(*I4)
    return tractive.load_vehicle("lecture").with_updates({
        "mass_kg": 2268.0, "road_load.a_n": rl.a_n, "road_load.b_n_per_mps": rl.b_n_per_mps,
        "road_load.c_n_per_mps2": rl.c_n_per_mps2})


def test_coastdown_curve_obeys_the_equation_of_motion():
    car = _i4_vehicle()
    curve = coastdown_curve(car, 115 / 3.6, final_mps=15 / 3.6, time_step_s=0.1)
    rl = car.road_load
    t, v = curve.time_s, curve.speed_mps
    assert v[0] == pytest.approx(115 / 3.6) and v[-1] == pytest.approx(15 / 3.6)
    assert np.all(np.diff(v) < 0)
    # m_eq dv/dt = −F(v), checked by central differences on the closed-form samples
    dvdt = (v[2:] - v[:-2]) / (t[2:] - t[:-2])
    force = rl.a_n + rl.b_n_per_mps * v[1:-1] + rl.c_n_per_mps2 * v[1:-1] ** 2
    np.testing.assert_allclose(-car.equivalent_mass_kg * dvdt[:-1], force[:-1], rtol=2e-4)
    # the distance is the integral of the speed
    assert curve.distance_m[-1] == pytest.approx(np.trapezoid(v, t), rel=1e-4)


def test_fit_recovers_a_simulated_curves_coefficients_to_0_1_percent():
    car = _i4_vehicle()
    rl = car.road_load
    curve = coastdown_curve(car, 115 / 3.6, final_mps=15 / 3.6, time_step_s=0.1)
    fit = fit_coastdown(curve.time_s, curve.speed_mps, car.equivalent_mass_kg)
    for got, want in ((fit.a_n, rl.a_n), (fit.b_n_per_mps, rl.b_n_per_mps),
                      (fit.c_n_per_mps2, rl.c_n_per_mps2)):
        assert got == pytest.approx(want, rel=1e-3)
    assert fit.road_load is not None and fit.warnings == ()
    assert fit.rms_speed_error_mps < 1e-6


def test_fit_with_measurement_noise_stays_close():
    car = _i4_vehicle()
    curve = coastdown_curve(car, 115 / 3.6, final_mps=15 / 3.6, time_step_s=0.1)
    rng = np.random.default_rng(7)
    noisy = curve.speed_mps + rng.normal(0.0, 0.02, curve.speed_mps.size)  # 0.07 km/h logger
    fit = fit_coastdown(curve.time_s, noisy, car.equivalent_mass_kg)
    f_true = car.road_load.a_n + car.road_load.c_n_per_mps2 * 25.0**2
    f_fit = fit.a_n + fit.b_n_per_mps * 25.0 + fit.c_n_per_mps2 * 25.0**2
    assert f_fit == pytest.approx(f_true + car.road_load.b_n_per_mps * 25.0, rel=0.01)
    assert fit.rms_speed_error_mps == pytest.approx(0.02, rel=0.1)


def test_fit_from_csv_in_kmh(tmp_path):
    car = _i4_vehicle()
    curve = coastdown_curve(car, 120 / 3.6, final_mps=10 / 3.6, time_step_s=0.5)
    path = tmp_path / "coast.csv"
    rows = "\n".join(f"{t:.6f},{v * 3.6:.10f}" for t, v in zip(curve.time_s, curve.speed_mps,
                                                                 strict=True))
    path.write_text("time_s,speed_kmh\n" + rows + "\n", encoding="utf-8")
    fit = fit_coastdown_csv(path, car.equivalent_mass_kg)
    assert fit.c_n_per_mps2 == pytest.approx(car.road_load.c_n_per_mps2, rel=1e-3)
    assert fit.a_n == pytest.approx(car.road_load.a_n, rel=1e-3)


def test_fit_rejects_bad_series():
    with pytest.raises(InputError, match="at least 5"):
        fit_coastdown([0, 1, 2], [3, 2, 1], 1500.0)
    with pytest.raises(InputError, match="deceleration"):
        fit_coastdown(np.arange(10.0), np.linspace(10, 20, 10), 1500.0)
    with pytest.raises(InputError, match="mass_kg"):
        fit_coastdown(np.arange(10.0), np.linspace(20, 10, 10), -1.0)


# --- through the console script ----------------------------------------------------------------


def test_cli_convert_json(cli):
    run = cli("roadload", "convert", "33.9,0.034,0.01668", "--json")
    assert run.returncode == 0, run.stderr
    data = run.json()
    rl = road_load_from_us(*I4)
    assert data["a_n"] == pytest.approx(rl.a_n, rel=1e-12)
    assert data["c_lbf_per_mph2"] == pytest.approx(0.01668, rel=1e-12)
    assert data["f2_n_per_kmh2"] == pytest.approx(rl.c_n_per_mps2 / 3.6**2, rel=1e-12)


def test_cli_estimate_and_fit(cli, tmp_path):
    run = cli("roadload", "estimate", "33.9,0.034,0.01668", "--mass-kg", "2268", "--json")
    assert run.returncode == 0, run.stderr
    assert 0.005 < run.json()["rolling_resistance_coefficient"] < 0.01
    csv = tmp_path / "curve.csv"
    run = cli("roadload", "coastdown", "--road-load-us", "33.9,0.034,0.01668", "--csv", str(csv))
    assert run.returncode == 0, run.stderr
    mass = tractive.load_vehicle("lecture").equivalent_mass_kg
    run = cli("roadload", "fit", str(csv), "--mass-kg", str(mass), "--json")
    assert run.returncode == 0, run.stderr
    assert run.json()["c_lbf_per_mph2"] == pytest.approx(0.01668, rel=1e-3)


@pytest.mark.parametrize("args, fragments", [
    (("roadload", "convert", "1,2,3", "--units", "lbf,lbf/furlong,lbf/mph^2"),
     ("unknown speed unit 'furlong'",)),
    (("roadload", "convert", "--", "-5,0.1,0.02"), ("a = -22.2411 N", "expected a ≥ 0")),
    (("roadload", "convert", "30,0.1,0"), ("expected c > 0",)),
    (("roadload", "estimate", "--mass-kg", "1500", "--", "-5,0.1,0.02"), ("a ≥ 0", "--clamp")),
    (("range", "--road-load-us=-5,0.1,0.02", "--method", "epa"), ("--road-load-us", "a ≥ 0")),
    (("range", "--road-load-us", "30,0.1,-0.02", "--method", "wltp"), ("expected c > 0",)),
    # F = 10 − 3 v[mph] + 0.05 v² lbf is negative between about 3.5 and 56 mph (least at 30 mph,
    # 48.28 km/h): within the speeds the car can drive, so no vehicle has it
    (("range", "--road-load-us", "10,-3,0.05", "--method", "epa"),
     ("road_load", "48.28 km/h", "expected a road load ≥ 0")),
])
def test_cli_bad_road_loads_give_one_error_line(cli, args, fragments):
    cli(*args).assert_input_error(*fragments)


def test_cli_fit_of_a_bad_file(cli, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("time_s,speed_mps\n0,30\n1,nan\n", encoding="utf-8")
    cli("roadload", "fit", str(path), "--mass-kg", "1500").assert_input_error("bad.csv")


def test_coastdown_to_a_stop_ends_at_zero_speed():
    car = _i4_vehicle()
    curve = coastdown_curve(car, 50 / 3.6)
    assert curve.speed_mps[-1] == 0.0 and math.isfinite(curve.summary["time_s"])


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--from-kmh", "10", "--to-kmh", "20"], ["--to-kmh = 20", "below --from-kmh"]),
        (["--from-kmh", "0"], ["--from-kmh = 0"]),
        (["--step-s", "0"], ["--step-s = 0"]),
    ],
)
def test_coastdown_cli_names_the_flags(cli, args, fragments):
    cli("roadload", "coastdown", *args).assert_input_error(*fragments)
