"""Limits of the weather and the powertrain that a vehicle or a range must keep: the cold pack's
usable energy in the closed-form ranges, the HVAC's electrical limit with its blower, a second
drive unit's drag only where it counts, an OCV curve that does not fall, and the ambient study's
standard-test reference really at 23 °C.

Hand values for the lecture car's pack (50 kWh usable, window 0.05–0.95, the default NMC curve
× 360/3.7 V, E_Q = 1500 J/mol, T_ref = 23 °C) soaked at −20 °C:

- f_Q = exp[−1500/8.314462618 · (1/253.15 − 1/296.15)] = exp(−0.10347) = 0.90170;
- the window's bottom SOC_lo = 0.95 − 0.9 · 0.90170 = 0.138470;
- ∫V ds over the window, in cell volts: 0.16875 (0.05–0.1) + 0.35 + 0.3585 + 0.3645 + 0.3695
  + 0.3755 + 0.383 + 0.391 + 0.4 + 0.204125 (0.9–0.95) = 3.364875; the part cut off,
  0.05–0.13847, is 0.16875 + 0.03847 · (3.45 + 3.48847)/2 = 0.30221, so the cold window holds
  1 − 0.30221/3.364875 = 0.91019 of the usable energy: 45.51 kWh (more than f_Q · 50 = 45.09
  kWh, as the part cut off is at the curve's low-voltage end).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import tractive
from tractive.errors import InputError
from tractive.physics.climate import capacity_factor, with_climate
from tractive.studies.range import (
    ambient_range,
    cruise_range,
    cycle_range,
    epa_range,
    repeat_range,
    usable_energy_at_start_j,
    wltp_range,
)
from tractive.vehicle.climate import STANDARD_AMBIENT_C

LECTURE = tractive.load_vehicle("lecture")
COLD = with_climate(LECTURE, -20.0, keep_density=True)   # as `--ambient-c -20`: the file's ρ
F_Q = math.exp(-1500.0 / 8.314462618 * (1.0 / 253.15 - 1.0 / 296.15))   # 0.90170
COLD_SHARE = 1.0 - 0.30221 / 3.364875                                 # 0.91019 (docstring)


# --- 1. the closed-form ranges divide the cold pack's usable energy ---------------------------

def test_the_cold_window_holds_the_hand_share_of_the_usable_energy():
    """f_Q(−20 °C) = 0.90170 (the engine's q_factor), and the window from SOC_lo = 0.13847 to
    0.95 holds 0.91019 × 50 kWh = 45.51 kWh (module docstring), between f_Q·E and E."""
    assert float(capacity_factor(-20.0, 1500.0, 23.0)) == pytest.approx(F_Q, rel=1e-12)
    assert F_Q == pytest.approx(0.90170, abs=1e-5)
    e = usable_energy_at_start_j(COLD)
    assert e == pytest.approx(COLD_SHARE * 50.0 * 3.6e6, rel=2e-5)
    assert F_Q * 50.0 * 3.6e6 < e < 50.0 * 3.6e6


def test_a_warm_pack_or_the_model_off_keeps_the_whole_usable_energy():
    """Exactly E_usable = 50 kWh = 1.8e8 J: the model off, a soak at 23 °C (f_Q = 1) and a pack
    warmer than the reference (f_Q = min(1, e^{+…}) = 1)."""
    for car in (LECTURE, with_climate(LECTURE, STANDARD_AMBIENT_C), with_climate(LECTURE, 40.0),
                LECTURE.with_updates({"battery_thermal.initial_temperature_c": -20.0})):
        assert usable_energy_at_start_j(car) == 1.8e8
    # from a lower start SOC: the OCV-weighted share of the window above soc_min
    half = usable_energy_at_start_j(LECTURE, 0.5)
    assert half == pytest.approx(1.8e8 * 1.61125 / 3.364875, rel=1e-12)  # ∫ 0.05–0.5 / whole


def test_the_pack_starts_at_its_own_initial_temperature_not_the_ambient():
    """A pack pre-warmed to 23 °C in −20 °C air has the whole window at the start; a pack at
    −20 °C in 23 °C air (the model on) the cold window's 0.91019 × 50 kWh."""
    warm_pack = COLD.with_updates({"battery_thermal.initial_temperature_c": 23.0})
    assert usable_energy_at_start_j(warm_pack) == 1.8e8
    cold_pack = with_climate(LECTURE, 23.0).with_updates(
        {"battery_thermal.initial_temperature_c": -20.0})
    assert usable_energy_at_start_j(cold_pack) == usable_energy_at_start_j(COLD)


def test_cycle_ranges_in_the_cold_divide_the_cold_window():
    """UDDS at −20 °C (the lecture's ρ = 1.25 kept, as ``tractive range --ambient-c -20``):
    R = 45.51 kWh / c = 45 510/138.54 = 328.5 km, not 50 kWh / c = 360.9 km; consumption × range
    = usable_energy_start_kwh exactly, for every single-cycle range."""
    r = cycle_range(COLD, "udds").summary
    assert r["usable_energy_kwh"] == 50.0
    assert r["usable_energy_start_kwh"] == pytest.approx(COLD_SHARE * 50.0, rel=2e-5)
    assert r["range_km"] * r["consumption_battery_wh_per_km"] == pytest.approx(
        1000.0 * r["usable_energy_start_kwh"], rel=1e-12)
    assert r["range_km"] <= COLD_SHARE * 50_000.0 / r["consumption_battery_wh_per_km"] * 1.00002
    assert r["range_km"] == pytest.approx(328.5, abs=0.5)

    epa = epa_range(COLD)
    s = epa.summary
    e_wh = 1000.0 * s["usable_energy_start_kwh"]
    for cyc in ("udds", "hwfet"):
        assert s[f"range_{cyc}_unadjusted_km"] == pytest.approx(
            e_wh / s[f"consumption_{cyc}_battery_wh_per_km"], rel=1e-12)
    assert s["range_epa_label_km"] == pytest.approx(
        0.7 * (0.55 * s["range_udds_unadjusted_km"] + 0.45 * s["range_hwfet_unadjusted_km"]),
        rel=1e-12)
    assert epa.series["range_unadjusted_km"][0] == s["range_udds_unadjusted_km"]

    w = wltp_range(COLD).summary
    assert w["range_wltp_km"] == pytest.approx(
        1000.0 * w["usable_energy_start_kwh"] / w["consumption_wltp_battery_wh_per_km"],
        rel=1e-12)


def test_warm_ranges_still_divide_the_whole_usable_energy():
    """The standard test (model off): R = 50 000 Wh / c exactly, the figures of before."""
    s = cycle_range(LECTURE, "hwfet").summary
    assert s["usable_energy_start_kwh"] == 50.0
    assert s["range_km"] == 50_000.0 / s["consumption_battery_wh_per_km"]


def test_cruise_ranges_in_the_cold_divide_the_cold_window():
    """Three one-minute cruises at −20 °C: each range is 45.51 kWh over its consumption."""
    s = cruise_range(COLD, (40.0, 60.0, 80.0), duration_s=60.0).summary
    assert s["usable_energy_start_kwh"] == pytest.approx(COLD_SHARE * 50.0, rel=2e-5)
    for km, wh in zip(s["range_cruise_km"], s["consumption_cruise_battery_wh_per_km"],
                      strict=True):
        assert km * wh == pytest.approx(1000.0 * s["usable_energy_start_kwh"], rel=1e-12)


def test_the_repeat_ranges_division_uses_the_cold_window():
    """A 2 kWh pack at −20 °C: range_repeat_simple_km = 0.91019 × 2 kWh / the first UDDS's
    consumption (before: the whole 2 kWh)."""
    car = COLD.with_updates({"battery.usable_energy_kwh": 2.0})
    r = repeat_range(car, "udds")
    first = tractive.simulate(car, "udds", model="backward").summary
    assert r.summary["range_repeat_simple_km"] == pytest.approx(
        COLD_SHARE * 2000.0 / first["consumption_battery_wh_per_km"], rel=2e-5)


# --- 2. the HVAC draws at most its electrical limit, blower included --------------------------

def test_a_blower_above_the_electrical_limit_is_refused():
    base = with_climate(LECTURE, -10.0, True)
    with pytest.raises(InputError, match=r"hvac.*blower_power_w = 1000 W.*"
                                         r"max_electrical_power_w = 100 W"):
        base.with_updates({"hvac.max_electrical_power_w": 100.0, "hvac.blower_power_w": 1000.0})
    with pytest.raises(InputError, match=r"blower_power_w = 150 W.*max_electrical_power_w = 0 W"):
        base.with_updates({"hvac.max_electrical_power_w": 0.0})
    # at the limit: the blower alone, no heat (room for the heater = 0 W)
    assert base.with_updates({"hvac.max_electrical_power_w": 150.0}).hvac.blower_power_w == 150.0


def test_the_hvac_never_draws_more_than_its_limit():
    """−10 °C, the cabin cold-soaked: the heater wants far more than 1 kW, the limit holds the
    HVAC's electrical power to 1000 W (150 W blower + 850 W of PTC heat at COP 1)."""
    car = with_climate(LECTURE, -10.0, True).with_updates({"hvac.max_electrical_power_w": 1000.0})
    p = np.asarray(tractive.simulate(car, "udds", model="backward").series["power_hvac_w"])
    assert np.nanmax(p) == pytest.approx(1000.0, rel=1e-12)
    assert np.nanmax(p) <= 1000.0 * (1 + 1e-12)


@pytest.mark.parametrize("preset", tractive.preset_names())
def test_the_presets_still_load(preset):
    car = tractive.load_vehicle(preset)
    assert car.hvac.blower_power_w <= car.hvac.max_electrical_power_w
    with_climate(car, -10.0, True)


# --- 3. a second drive unit's drag only where the loss model counts it ------------------------

AWD = {"drivetrain.drive": "AWD", "drivetrain.drive_axle_weight_fraction": 1.0,
       "motor.secondary_type": "permanent_magnet"}
MAP = {"speed_rpm": (0.0, 12000.0), "torque_nm": (0.0, 300.0),
       "efficiency": ((0.9, 0.9), (0.9, 0.9))}


def test_secondary_drag_without_a_second_motor_is_refused(tmp_path):
    with pytest.raises(InputError, match=r"motor.*secondary_drag_nm = 5 N·m.*secondary_type "
                                         r"= 'none'"):
        LECTURE.with_updates({"motor.secondary_drag_nm": 5.0})
    path = tmp_path / "drag.toml"
    path.write_text('name = "drag"\n[motor]\nsecondary_drag_nm = 5.0\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"secondary_drag_nm = 5 N·m"):
        tractive.load_vehicle(path)
    # with a second motor it is taken (and 0 N·m is always fine)
    assert LECTURE.with_updates({**AWD, "motor.secondary_drag_nm": 5.0}).motor.secondary_drag_nm
    assert LECTURE.with_updates({"motor.secondary_drag_nm": 0.0}) == LECTURE


def test_secondary_drag_with_an_efficiency_map_is_refused():
    """The map path takes P_elec = P_mech/η and never reads the loss model: a drag there would
    be ignored, so it must be folded into the map."""
    with pytest.raises(InputError, match=r"secondary_drag_nm = 0.4 N·m with an efficiency_map.*"
                                         r"fold"):
        LECTURE.with_updates({**AWD, "motor.secondary_drag_nm": 0.4,
                              "motor.efficiency_map": MAP})
    mapped = LECTURE.with_updates({**AWD, "motor.efficiency_map": MAP})
    assert mapped.motor.secondary_drag_nm == 0.0


# --- 5. the OCV does not fall as the SOC rises ------------------------------------------------

@pytest.mark.parametrize(("soc", "volts", "fragment"), [
    ((0.0, 0.5, 1.0), (300.0, 250.0, 400.0), "falls from 300 V at SOC 0 to 250 V at SOC 0.5"),
    ((0.0, 1.0), (400.0, 300.0), "falls from 400 V at SOC 0 to 300 V at SOC 1"),
    ((0.0, 0.5, 0.9, 1.0), (300.0, 350.0, 400.0, 399.0), "falls from 400 V at SOC 0.9 to 399 V"),
])
def test_a_falling_ocv_curve_is_refused(soc, volts, fragment):
    with pytest.raises(InputError, match=r"battery.*ocv_v " + fragment.replace(".", r"\.")):
        LECTURE.with_updates({"battery.ocv_soc": soc, "battery.ocv_v": volts})


def test_flat_ocv_segments_are_allowed():
    flat = LECTURE.with_updates({"battery.ocv_soc": (0.0, 0.5, 1.0),
                                 "battery.ocv_v": (350.0, 350.0, 400.0)})
    assert flat.battery.ocv_curve == ((0.0, 0.5, 1.0), (350.0, 350.0, 400.0))


# --- 4. the ambient study's standard test is at 23 °C -----------------------------------------

def test_the_ambient_reference_is_the_car_at_23_c_whatever_its_own_weather():
    """A 2 kWh car in −10 °C air (ρ = 101 325/(287.05 · 263.15) = 1.3414 kg/m³): its reference is
    the repeat range at 23 °C, ρ = 101 325/(287.05 · 296.15) = 1.1919 kg/m³, HVAC and pack model
    off — the same as for the same car given 23 °C — not its −10 °C density's."""
    small = LECTURE.with_updates({"battery.usable_energy_kwh": 2.0})
    cold = with_climate(small, -10.0)           # ρ by the ideal-gas law, as a file without ρ
    assert cold.environment.air_density_kg_per_m3 == pytest.approx(1.3414, abs=1e-4)
    ref = ambient_range(cold, "udds", (-10.0,)).summary["range_ambient_reference_km"]
    standard = with_climate(small, 23.0).with_updates({"battery_thermal.enabled": False})
    assert standard.environment.air_density_kg_per_m3 == pytest.approx(1.1919, abs=1e-4)
    assert ref == repeat_range(standard, "udds").summary["range_repeat_km"]
    at_own = repeat_range(cold.with_updates({"battery_thermal.enabled": False}), "udds")
    assert ref > at_own.summary["range_repeat_km"]     # thinner air at 23 °C: less drag
    # keep_density: the car's own density, still 23 °C and the weather off
    kept = ambient_range(cold, "udds", (-10.0,), keep_density=True).summary
    assert kept["range_ambient_reference_km"] == at_own.summary["range_repeat_km"]



def test_the_hot_derating_factor_and_the_repeat_range_that_cannot_be_driven():
    """f_h = 1 up to 45 °C, (60 − T)/15 between, 0 from 60 °C; a passive pack (no conductance)
    that heats to 60 °C before its window is spent has no range to its window's end, said."""
    import tractive
    from tractive.physics.climate import hot_power_factor, with_climate
    from tractive.studies.range import repeat_range

    assert list(hot_power_factor([20.0, 45.0, 52.5, 60.0, 70.0], 45.0, 60.0)) == [
        1.0, 1.0, 0.5, 0.0, 0.0]
    car = with_climate(tractive.load_vehicle(None), 35.0, False).with_updates({
        "battery.usable_energy_kwh": 10.0, "battery_thermal.heat_capacity_j_per_k": 30000.0,
        "battery_thermal.conductance_to_ambient_w_per_k": 0.0})
    with pytest.raises(tractive.InputError, match=r"derated .* before its window is spent"):
        repeat_range(car, "us06")
    with pytest.raises(tractive.InputError, match="derate_start_c = 60 not below"):
        tractive.load_vehicle(None).with_updates({"battery_thermal.derate_start_c": 60.0})


def test_the_ambient_study_starts_every_temperature_from_a_soak(tmp_path):
    """The study is documented as from a soak at each outside temperature: a file's own starting
    temperatures of the cabin and the pack (its weather, not the study's) do not carry over."""
    from tractive.studies.range import ambient_range

    warm = tmp_path / "warm.toml"
    warm.write_text('name = "w"\nmass_kg = 1500\n[hvac]\ncabin_initial_c = 40.0\n'
                    "[battery_thermal]\ninitial_temperature_c = 40.0\n", encoding="utf-8")
    plain = tmp_path / "plain.toml"
    plain.write_text('name = "w"\nmass_kg = 1500\n', encoding="utf-8")
    a = ambient_range(warm, temperatures_c=(-10.0,)).summary
    b = ambient_range(plain, temperatures_c=(-10.0,)).summary
    assert a["range_ambient_hvac_on_km"] == b["range_ambient_hvac_on_km"]
    assert a["range_ambient_hvac_off_km"] == b["range_ambient_hvac_off_km"]


def test_performance_of_a_hot_soaked_pack():
    """At 52.5 °C the pack gives half its power (f_h = (60 − 52.5)/15): with a 120 kW
    discharge limit the lecture car's 100 kW motor then gets at most 60 kW from it, so it is
    slower than at 23 °C (where the air is denser); at 60 °C the pack gives none, which is
    said."""
    import tractive
    from tractive.physics.climate import with_climate

    lec = tractive.load_vehicle("lecture").with_updates(
        {"battery.max_discharge_power_w": 120e3})
    mild = tractive.performance(with_climate(lec, 23.0, False)).summary
    hot = tractive.performance(with_climate(lec, 52.5, False)).summary
    assert hot["time_0_100_kmh_s"] > mild["time_0_100_kmh_s"]
    assert hot["force_at_standstill_limited_by"] in ("battery", "traction", "motor torque")
    with pytest.raises(tractive.InputError, match="derated to no power"):
        tractive.performance(with_climate(lec, 60.0, False))
