"""Trade-off studies: each design's row agrees with the performance and range functions on that
design; the trends the physics demands; the Pareto front is exactly the non-dominated set; the
command's table, figure and errors. Short cycles and few designs keep it fast."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tractive.cli import main
from tractive.errors import InputError
from tractive.studies.performance import full_throttle, max_start_grade, top_speed
from tractive.studies.range import cycle_range
from tractive.studies.sizing import PACK_SPECIFIC_ENERGY_WH_PER_KG, design_vehicle
from tractive.studies.tradeoff import (
    battery_study,
    gear_study,
    motor_study,
    pareto_front,
    pareto_study,
    parse_values,
)
from tractive.units import KMH_TO_MPS
from tractive.vehicle.files import load_vehicle

LECTURE = load_vehicle("lecture")
SHORT = "wltc_class3_low"  # 589 s


def test_battery_study_rows_are_the_range_of_each_design():
    res = battery_study(LECTURE, [30.0, 50.0, 80.0], SHORT)
    t = res.to_dataframe()
    per_kwh = 1000 / (PACK_SPECIFIC_ENERGY_WH_PER_KG * 0.9)
    np.testing.assert_allclose(t["mass_kg"], 1500 + (t["usable_energy_kwh"] - 50) * per_kwh)
    for _, row in t.iterrows():
        car = design_vehicle(LECTURE, energy_kwh=row["usable_energy_kwh"])
        s = cycle_range(car, SHORT).summary
        assert row["range_km"] == pytest.approx(s["range_km"], rel=1e-9)
        assert row["consumption_battery_wh_per_km"] == pytest.approx(
            s["consumption_battery_wh_per_km"], rel=1e-9)
    # heavier battery: more range, more consumption, slower
    assert t["range_km"].is_monotonic_increasing
    assert t["consumption_battery_wh_per_km"].is_monotonic_increasing
    assert t["time_0_100_kmh_s"].is_monotonic_increasing
    s = res.summary
    assert s["study"] == "battery" and s["designs"] == 3 and len(s["rows"]) == 3
    assert set(s["ranges"]) == {"range_km", "mass_kg", "consumption_battery_wh_per_km",
                                "time_0_100_kmh_s"}


def test_motor_study_rows_are_the_performance_of_each_design():
    res = motor_study(LECTURE, [60.0, 100.0, 160.0], SHORT)
    t = res.to_dataframe()
    np.testing.assert_allclose(t["motor_peak_torque_nm"], t["motor_peak_power_kw"] * 3.0)
    assert t["time_0_100_kmh_s"].is_monotonic_decreasing
    car = design_vehicle(LECTURE, power_w=160e3)
    run = full_throttle(car, target_mps=100 * KMH_TO_MPS, n_points=2)
    assert t["time_0_100_kmh_s"].iloc[-1] == pytest.approx(run.duration_s, rel=1e-12)


def test_gear_study_launch_and_top_speed():
    res = gear_study(LECTURE, [6.0, 8.5, 11.0], SHORT)
    t = res.to_dataframe()
    assert t["top_speed_kmh"].is_monotonic_decreasing
    for _, row in t.iterrows():
        car = LECTURE.with_updates({"drivetrain.gear_ratio": row["gear_ratio"]})
        assert row["top_speed_kmh"] == pytest.approx(top_speed(car)[0] * 3.6, rel=1e-12)
        assert row["max_start_grade_percent"] == pytest.approx(
            100 * math.tan(max_start_grade(car)[0]), rel=1e-12)
    # a taller gear (6) gives less force at standstill: the motor torque binds, not traction
    assert t["force_at_standstill_n"].iloc[0] == pytest.approx(300 * 6 * 0.95 / 0.3)
    assert t["force_at_standstill_n"].iloc[0] < t["force_at_standstill_n"].iloc[1]


def test_pareto_front_by_hand():
    # minimise a, maximise b
    a = [1.0, 2.0, 3.0, 2.0, 4.0, np.nan]
    b = [1.0, 3.0, 3.0, 2.0, 5.0, 9.0]
    assert pareto_front(a, b, False, True).tolist() == [True, True, False, False, True, False]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 20), st.integers(0, 20)), min_size=1, max_size=30))
def test_pareto_front_is_exactly_the_non_dominated_set(points):
    a = np.array([p[0] for p in points], float)
    b = np.array([p[1] for p in points], float)
    front = pareto_front(a, b, False, False)
    assert front.any()
    for i in range(len(a)):
        dominated = any(a[j] <= a[i] and b[j] <= b[i] and (a[j] < a[i] or b[j] < b[i])
                        for j in range(len(a)))
        assert front[i] == (not dominated)


def test_pareto_study_front_and_errors():
    res = pareto_study(LECTURE, ["consumption_battery_wh_per_km", "range_km"],
                       powers_kw=[80.0, 120.0], energies_kwh=[40.0, 60.0], cycle=SHORT)
    t = res.to_dataframe()
    assert len(t) == 4 and "time_0_100_kmh_s" not in t  # only what the objectives need
    front = t[t["pareto_optimal"]]
    # the least consumption (smallest battery, smaller motor) and the longest range are on it
    assert t["consumption_battery_wh_per_km"].idxmin() in front.index
    assert t["range_km"].idxmax() in front.index
    assert res.summary["front"] and res.summary["objectives"] == [
        "consumption_battery_wh_per_km", "range_km"]
    with pytest.raises(InputError, match="--objective 'speed'"):
        pareto_study(LECTURE, ["speed", "range_km"], powers_kw=[80.0])
    with pytest.raises(InputError, match="two different"):
        pareto_study(LECTURE, ["range_km", "range_km"], powers_kw=[80.0])
    with pytest.raises(InputError, match="at least one of"):
        pareto_study(LECTURE, ["mass_kg", "range_km"])


def test_parse_values():
    assert parse_values("10:30:3", "--power-kw") == [10.0, 20.0, 30.0]
    assert parse_values("7,9", "--gear") == [7.0, 9.0]
    with pytest.raises(InputError, match="--gear"):
        parse_values("7:x:3", "--gear")
    with pytest.raises(InputError, match="--energy-kwh"):
        battery_study(LECTURE, [-5.0], SHORT)


def test_cli_tradeoff_writes_table_and_figure(tmp_path, capsys):
    csv, fig = tmp_path / "motor.csv", tmp_path / "motor.png"
    with pytest.raises(SystemExit) as exc:
        main(["tradeoff", "motor", "--power-kw", "70:130:3", "--cycle", SHORT, "--csv", str(csv),
              "--plot", str(fig), "--json"])
    out = capsys.readouterr()
    assert exc.value.code == 0, out.err
    data = json.loads(out.out)
    assert data["study"] == "motor" and data["designs"] == 3
    assert data["files"] == [str(csv), str(fig)]
    assert csv.read_text().splitlines()[0].startswith("motor_peak_power_kw,")
    assert fig.stat().st_size > 5000


@pytest.mark.parametrize(("args", "fragment"), [
    (["battery", "--power-kw", "100"], "varies only --energy-kwh"),
    (["pareto", "--objective", "range_km"], "needs two"),
    (["gear", "--objective", "range_km"], "only for the pareto"),
    (["wheels"], "expected one of battery, motor, gear, pareto"),
    (["gear", "--gear", "0:5:3"], "--gear"),
    (["motor", "--csv", "out.txt"], "--csv"),
])
def test_cli_tradeoff_bad_input(args, fragment, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["tradeoff", *args])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert exc.value.code == 2 and len(lines) == 1 and lines[0].startswith("error: "), err
    assert fragment in lines[0]


@pytest.mark.distributed
def test_pareto_on_a_local_cluster_matches_local():
    if not os.environ.get("CI"):
        pytest.importorskip("dask.distributed")
    from dask.distributed import LocalCluster

    kwargs = dict(powers_kw=[80.0, 120.0], energies_kwh=[40.0, 60.0], cycle=SHORT)
    objectives = ["time_0_100_kmh_s", "range_km"]
    local = pareto_study(LECTURE, objectives, **kwargs).to_dataframe()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        remote = pareto_study(LECTURE, objectives, scheduler=cluster.scheduler_address,
                              **kwargs).to_dataframe()
    assert local.columns.tolist() == remote.columns.tolist()
    for col in local.columns:
        assert local[col].tolist() == remote[col].tolist(), col


def test_battery_rows_equal_a_direct_run_of_each_design(tmp_path):
    """A design scales more than the listed knobs: the pack's resistance goes with 1/E
    (design_vehicle). With 0.5 Ω at 50 kWh the 25 kWh design has 1.0 Ω and the 100 kWh one
    0.25 Ω: each row's consumption is that design's own backward run, not the base's 0.5 Ω."""
    import tractive
    from tractive.studies.sizing import design_vehicle
    from tractive.studies.tradeoff import battery_study, pareto_front

    base = tractive.Vehicle(mass_kg=1500.0, battery=tractive.Battery(
        usable_energy_kwh=50.0, internal_resistance_ohm=0.5))
    table = battery_study(base, [25.0, 50.0, 100.0], cycle="udds").table
    for e, got in zip((25.0, 50.0, 100.0), table["consumption_battery_wh_per_km"], strict=True):
        car = design_vehicle(base, energy_kwh=e)
        want = tractive.simulate(car, "udds", model="backward").summary
        assert got == pytest.approx(want["consumption_battery_wh_per_km"], rel=1e-12)
    with pytest.raises(tractive.InputError, match="same length"):
        pareto_front([1.0, 2.0], [3.0], True, True)
