"""Vehicle parameters: defaults, presets, validation, with_updates, files."""

from __future__ import annotations

import dataclasses

import pytest

import tractive
from tractive.errors import InputError
from tractive.vehicle.files import load_vehicle, preset_names
from tractive.vehicle.params import Vehicle, parameter_names, vehicle_from_dict

SPEC_PRESETS = {
    "nissan_leaf_2016": (1636.03, 0.315, 2.755, 0.008, 80000.0),
    # the Bolt at the EPA test weight (ETW 3875 lb: ev-specs.csv's 1626.129 kg curb + 300 lb)
    "chevrolet_bolt_2020": (1757.7, 0.309, 2.396898, 0.0077672, 149140.0),
    # the Model 3's motor from Tesla's owner's manual (3D7: 194 kW), not FASTSim's 239 kW
    "tesla_model3_rwd_2022": (1752.0, 0.23, 2.22, 0.007, 194000.0),
    "renault_zoe_ze50_2022": (1600.0, 0.33, 2.5121646, 0.009, 100000.0),
}


def test_defaults_match_contract():
    v = Vehicle()
    assert (v.mass_kg, v.body.drag_coefficient, v.body.frontal_area_m2) == (1500.0, 0.26, 2.2)
    assert v.tires.wheel_radius_m == 0.30 and v.tires.wheel_inertia_kgm2 == 0.0
    assert (v.drivetrain.gear_ratio, v.drivetrain.gear_efficiency) == (8.5, 0.95)
    assert (v.motor.inertia_kgm2, v.motor.peak_power_w, v.motor.peak_torque_nm) == (0.05, 1e5, 300)
    assert v.motor.max_speed_rpm == 12000.0
    assert v.battery.usable_energy_kwh == 50.0 and v.battery.max_discharge_power_w == 1e9
    assert v.road_load is None


def test_lecture_preset_equals_defaults():
    assert load_vehicle("lecture") == Vehicle()
    assert load_vehicle(None) == Vehicle()
    assert load_vehicle("LECTURE") == Vehicle()


def test_equivalent_mass_contract_formula():
    v = Vehicle()
    # 1500 + (0 + 8.5² · 0.05 / 0.95) / 0.3² = 1500 + 3.80263 / 0.09
    assert v.equivalent_mass_kg == pytest.approx(1500 + 8.5**2 * 0.05 / 0.95 / 0.09, rel=1e-14)
    w = v.with_updates({"tires.wheel_inertia_kgm2": 3.26})
    assert w.equivalent_mass_kg == pytest.approx(v.equivalent_mass_kg + 3.26 / 0.09, rel=1e-14)


@pytest.mark.parametrize("name", sorted(SPEC_PRESETS))
def test_spec_presets_carry_ev_specs(name):
    v = load_vehicle(name)
    mass, cd, area, rr, power = SPEC_PRESETS[name]
    assert v.mass_kg == mass and v.body.drag_coefficient == cd
    assert v.body.frontal_area_m2 == area and v.tires.rolling_resistance_coefficient == rr
    assert v.motor.peak_power_w == power
    assert v.tires.wheel_inertia_kgm2 == pytest.approx(4 * 0.815)


# the makers' electronic speed limits (km/h) and the air density at the test's conditions
SPEED_LIMITS = {"nissan_leaf_2016": 90 * 1.609344, "chevrolet_bolt_2020": 91 * 1.609344,
                "tesla_model3_rwd_2022": 140 * 1.609344, "renault_zoe_ze50_2022": 140.0}


@pytest.mark.parametrize("name", sorted(SPEED_LIMITS))
def test_spec_presets_reach_the_makers_top_speed(name):
    from tractive.studies.performance import top_speed

    v = load_vehicle(name)
    speed, limited_by = top_speed(v)
    assert speed * 3.6 == pytest.approx(SPEED_LIMITS[name], rel=1e-3)
    assert limited_by == "speed limiter"
    # the EPA cars at SAE J2263's reference 98.21 kPa, 20 °C: ρ = p/(R·T)
    if not name.startswith("renault"):
        assert v.environment.air_density_kg_per_m3 == pytest.approx(
            98_210.0 / (287.05 * 293.15), abs=6e-4)


def test_preset_list():
    names = preset_names()
    assert names[0] == "lecture"
    assert set(SPEC_PRESETS) <= set(names)


def test_with_updates_returns_new_validated_vehicle():
    v = tractive.load_vehicle()
    w = v.with_updates({"mass_kg": 1700.0, "body.drag_coefficient": 0.30})
    assert (w.mass_kg, w.body.drag_coefficient) == (1700.0, 0.30)
    assert v.mass_kg == 1500.0  # unchanged
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.mass_kg = 1.0  # type: ignore[misc]
    with pytest.raises(InputError, match=r"mass_kg = -1.*expected a value > 0"):
        v.with_updates({"mass_kg": -1.0})
    with pytest.raises(InputError, match=r"body\.drag_coef: unknown parameter"):
        v.with_updates({"body.drag_coef": 0.3})
    rl = v.with_updates({"road_load.a_n": 120.0, "road_load.c_n_per_mps2": 0.4}).road_load
    assert rl is not None and (rl.a_n, rl.c_n_per_mps2) == (120.0, 0.4)


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        ({"mass_kg": 0.0}, "mass_kg = 0: expected a value > 0"),
        ({"mass_kg": 5.0}, "mass_kg = 5: expected a test mass of at least 10 kg"),
        ({"mass_kg": "heavy"}, "mass_kg = 'heavy': expected a number"),
        ({"mass_kg": True}, "mass_kg = True: expected a number"),
        ({"body": {"frontal_area_m2": -2.2}}, "body.frontal_area_m2 = -2.2: expected a value > 0"),
        ({"tires": {"wheel_radius_m": 0}}, "tires.wheel_radius_m = 0: expected a value ≥ 0.05"),
        ({"body": {"drag_coefficient": 1.7}}, "body.drag_coefficient = 1.7: expected a value ≤ 1.5"),
        ({"tires": {"rolling_resistance_coefficient": 0.3}}, "expected a value ≤ 0.1"),
        ({"tires": {"rolling_resistance_coefficient": -0.01}}, "expected a value ≥ 0"),
        ({"drivetrain": {"gear_efficiency": 1.2}}, "drivetrain.gear_efficiency = 1.2"),
        ({"drivetrain": {"gear_efficiency": 0.0}}, "expected a value ≥ 0.5"),
        ({"motor": {"inertia_kgm2": -0.1}}, "motor.inertia_kgm2 = -0.1: expected a value ≥ 0"),
        ({"body": {"drag_coeficient": 0.3}}, "body.drag_coeficient = 0.3: unknown key (known keys of [body]: drag_coefficient"),
        ({"chassis": {}}, "chassis: unknown key"),
        ({"body": 3}, "body = 3: expected a table"),
        ({"drivetrain": {"drive": "4WD"}}, "expected one of 'FWD', 'RWD' or 'AWD'"),
        ({"environment": {"air_density_kg_per_m3": float("nan")}}, "expected a finite number"),
    ],
)
def test_validation_messages_name_field_value_and_expectation(data, fragment):
    with pytest.raises(InputError) as info:
        vehicle_from_dict(data, source="car.toml")
    message = str(info.value)
    assert message.startswith("car.toml: ")
    assert fragment in message
    assert "\n" not in message


def test_road_load_requires_positive_c():
    with pytest.raises(InputError, match=r"road_load.c_n_per_mps2 = 0: expected a value > 0"):
        vehicle_from_dict({"road_load": {"a_n": 100.0, "c_n_per_mps2": 0.0}})
    with pytest.raises(InputError, match=r"road_load.a_n = -1"):
        vehicle_from_dict({"road_load": {"a_n": -1.0, "c_n_per_mps2": 0.4}})


def test_file_round_trip(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(
        'name = "Test car"\nmass_kg = 1200\n[body]\ndrag_coefficient = 0.3\n'
        "[road_load]\na_n = 130.0\nb_n_per_mps = 1.5\nc_n_per_mps2 = 0.38\n",
        encoding="utf-8",
    )
    v = load_vehicle(path)
    assert v.name == "Test car" and v.mass_kg == 1200.0 and v.body.drag_coefficient == 0.3
    assert v.road_load is not None and v.road_load.b_n_per_mps == 1.5
    assert vehicle_from_dict(v.to_dict()) == v
    assert load_vehicle(str(path)) == v


def test_file_errors(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_vehicle(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("mass_kg = = 3\n", encoding="utf-8")
    with pytest.raises(InputError, match="malformed TOML"):
        load_vehicle(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError, match="not UTF-8"):
        load_vehicle(binary)
    with pytest.raises(InputError, match="no such file or preset; presets: lecture"):
        load_vehicle("no_such_car")


def test_parameter_names_are_all_settable():
    v = Vehicle()
    data = v.to_dict()
    for name in parameter_names():
        node = data
        for part in name.split(".")[:-1]:
            node = node.get(part) or {}
        current = node.get(name.split(".")[-1])
        value = 0.4 if current is None else current   # road_load.*, optional values
        if name == "battery.initial_soc":
            value = 0.5
        elif name == "environment.pressure_pa":
            value = 101325.0
        elif name == "curb_mass_kg":
            value = 1400.0
        updates = {name: value}
        if name == "performance_payload_kg":   # carried on top of a curb mass
            updates["curb_mass_kg"] = 1400.0
        assert v.with_updates(updates) is not None, name


def test_an_unknown_key_of_a_part_lists_that_parts_keys():
    """A section built on its own (tractive.Body(...)) names its own keys, not the vehicle's."""
    with pytest.raises(InputError) as err:
        tractive.Body(drag_coeficient=0.3)
    message = str(err.value)
    assert message.startswith("Body: drag_coeficient = 0.3: unknown key (known keys: ")
    assert "drag_coefficient" in message and "frontal_area_m2" in message
    assert "mass_kg" not in message


def test_a_road_load_that_pushes_the_car_is_refused():
    """F = 10 − 50·v + 0.36·v² N is negative from 0.2 to 139 m/s: least at v* = 50/0.72 =
    69.4 m/s, beyond the lecture car's 44.35 m/s top speed, so at the top speed itself:
    10 − 50·44.35 + 0.36·44.35² = −1499 N. A published fit with a slightly negative b whose
    minimum stays positive is kept."""
    lec = tractive.load_vehicle("lecture")
    with pytest.raises(InputError, match=r"road_load: F = a \+ b·v \+ c·v² = -1499 N .*159\.7 km/h"):
        lec.with_updates({"road_load.a_n": 10.0, "road_load.b_n_per_mps": -50.0,
                          "road_load.c_n_per_mps2": 0.36})
    ok = lec.with_updates({"road_load.a_n": 150.0, "road_load.b_n_per_mps": -2.0,
                           "road_load.c_n_per_mps2": 0.4})
    v_star, f_min = ok.road_load.least_force(ok.speed_limit_mps)
    assert v_star == pytest.approx(2.0 / 0.8) and f_min == pytest.approx(150.0 - 4.0 / 1.6)
    # the speed limiter bounds the speeds the car can drive: 150 − 20·v + 0.5·v² is negative
    # between 10 and 30 m/s (36 and 108 km/h) only, so a car limited to 30 km/h never meets it
    slow = {"road_load.a_n": 150.0, "road_load.b_n_per_mps": -20.0,
            "road_load.c_n_per_mps2": 0.5, "drivetrain.max_vehicle_speed_kmh": 30.0}
    assert lec.with_updates(slow).road_load.a_n == 150.0
    with pytest.raises(InputError, match="road load ≥ 0"):
        lec.with_updates({**slow, "drivetrain.max_vehicle_speed_kmh": 100.0})
