"""Bad input, refused before any work: a table-driven corpus over vehicle files, cycle files, every
command's flags and the Python API, and fuzzing of the TOML and CSV readers.

Every CLI case runs the real entry point (``tractive.cli.main``) in this process (a subprocess
each would make the corpus minutes long; a few real subprocesses at the end prove that nothing
but the one line reaches stderr) and asserts: exit status 2, exactly one stderr line, starting
with ``error:`` and naming the offending flag, key or file, no traceback, nothing on stdout, no
numpy warning, and no file left behind (the folder holds exactly the inputs it held before).
"""

from __future__ import annotations

import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tractive
from conftest import tree
from tractive.cycles import read_cycle_csv
from tractive.errors import InputError
from tractive.vehicle.files import load_vehicle
from tractive.vehicle.params import vehicle_from_dict

UNWRITABLE = "/proc"  # a folder nobody can create files in, not even root


@dataclass
class Case:
    id: str
    argv: list[str]
    fragments: tuple[str, ...]
    files: dict[str, str | bytes] = field(default_factory=dict)
    folders: tuple[str, ...] = ()


CASES: list[Case] = []


def case(id_: str, argv: list[str], *fragments: str, files=None, folders=()) -> None:
    CASES.append(Case(id_, argv, fragments, dict(files or {}), tuple(folders)))


# ---- vehicle files ---------------------------------------------------------------------------

def vehicle(id_: str, toml: str | bytes, *fragments: str, command=("effort",)) -> None:
    case(f"vehicle-{id_}", [*command, "--vehicle", "car.toml"], "car.toml", *fragments,
         files={"car.toml": toml})


vehicle("binary", b"\x00\x01\x02\xff\xfe", "not UTF-8")
vehicle("latin1", "name = 'Citro\u00ebn'\n".encode("latin-1"), "not UTF-8")
vehicle("malformed", "mass_kg = = 3\n", "malformed TOML")
vehicle("unclosed-table", "[body\ndrag_coefficient = 0.3\n", "malformed TOML")
vehicle("unknown-top-key", "masss_kg = 1500.0\n", "masss_kg", "unknown key")
vehicle("unknown-section", "[chassis]\nx = 1\n", "chassis", "unknown key")
vehicle("unknown-key-in-section", "[body]\ndrag_coeficient = 0.3\n", "body.drag_coeficient",
        "unknown key")
vehicle("string-number", "mass_kg = '1500'\n", "mass_kg", "expected a number")
vehicle("bool-number", "mass_kg = true\n", "mass_kg", "expected a number")
vehicle("nan", "mass_kg = nan\n", "mass_kg", "finite")
vehicle("inf", "mass_kg = inf\n", "mass_kg", "finite")
vehicle("section-is-value", "body = 3\n", "body", "table")
vehicle("array-for-number", "mass_kg = [1, 2]\n", "mass_kg", "expected a number")
vehicle("name-empty", "name = ''\n", "name")
vehicle("name-newline", 'name = "two\\nlines"\n', "name", "control characters")
vehicle("name-number", "name = 3\n", "name", "string")
vehicle("name-too-long", f"name = '{'x' * 300}'\n", "name")
for key, value, expected in [
    ("mass_kg", "0.0", "> 0"), ("mass_kg", "5.0", "at least 10 kg"),
    ("mass_kg", "1e308", "≤ 100000"), ("mass_kg", "1e6", "≤ 100000"), ("mass_kg", "-1500.0", "> 0"),
]:
    vehicle(f"{key}={value}", f"{key} = {value}\n", key, expected)
# the mass of the performance runs (docs/vehicle-file.md#mass-for-energy-and-mass-for-performance)
for id_, toml, fragments in [
    ("curb-zero", "curb_mass_kg = 0.0\n", ("curb_mass_kg", "> 0")),
    ("curb-grams", "curb_mass_kg = 5.0\n", ("curb_mass_kg", "at least 10 kg")),
    ("curb-huge", "curb_mass_kg = 1e6\n", ("curb_mass_kg", "≤ 100000")),
    ("curb-string", "curb_mass_kg = '1500'\n", ("curb_mass_kg", "expected a number")),
    ("payload-negative", "curb_mass_kg = 1500.0\nperformance_payload_kg = -75.0\n",
     ("performance_payload_kg", "≥ 0")),
    ("payload-without-curb", "performance_payload_kg = 75.0\n",
     ("performance_payload_kg", "without curb_mass_kg", "expected curb_mass_kg")),
    ("payload-sum", "curb_mass_kg = 90000.0\nperformance_payload_kg = 20000.0\n",
     ("curb_mass_kg + performance_payload_kg", "at most 100000")),
]:
    vehicle(f"performance-mass-{id_}", toml, *fragments, command=("performance",))
SECTION_BOUNDS = [
    ("body", "drag_coefficient", "2.5", "≤ 1.5"), ("body", "drag_coefficient", "-0.1", "≥ 0"),
    ("body", "frontal_area_m2", "0.0", "> 0"), ("body", "frontal_area_m2", "100.0", "≤ 15"),
    ("body", "cg_height_m", "0.0", "> 0"), ("body", "cg_height_m", "10.0", "≤ 5"),
    ("body", "wheelbase_m", "0.1", "≥ 0.5"), ("body", "wheelbase_m", "50.0", "≤ 20"),
    ("tires", "rolling_resistance_coefficient", "0.5", "≤ 0.1"),
    ("tires", "rolling_resistance_coefficient", "-0.01", "≥ 0"),
    ("tires", "wheel_radius_m", "0.001", "≥ 0.05"), ("tires", "wheel_radius_m", "5.0", "≤ 2"),
    ("tires", "wheel_inertia_kgm2", "1e308", "≤ 10000"),
    ("tires", "wheel_inertia_kgm2", "-1.0", "≥ 0"),
    ("tires", "friction_coefficient", "0.0", "≥ 0.05"),
    ("tires", "friction_coefficient", "5.0", "≤ 2"),
    ("road_load", "a_n", "-1.0", "≥ 0"), ("road_load", "a_n", "1e9", "≤ 50000"),
    ("road_load", "b_n_per_mps", "1e6", "≤ 1000"), ("road_load", "b_n_per_mps", "-1e6", "≥ -1000"),
    ("road_load", "c_n_per_mps2", "0.0", "> 0"), ("road_load", "c_n_per_mps2", "1e3", "≤ 50"),
    ("drivetrain", "gear_ratio", "0.0", "≥ 0.1"), ("drivetrain", "gear_ratio", "100.0", "≤ 50"),
    ("drivetrain", "gear_efficiency", "0.1", "≥ 0.5"),
    ("drivetrain", "gear_efficiency", "1.2", "≤ 1"),
    ("drivetrain", "drive_axle_weight_fraction", "0.0", "≥ 0.1"),
    ("drivetrain", "drive_axle_weight_fraction", "1.5", "≤ 1"),
    ("motor", "inertia_kgm2", "1e3", "≤ 100"), ("motor", "inertia_kgm2", "-1.0", "≥ 0"),
    ("motor", "peak_power_w", "1e308", "≤ 1e+09"), ("motor", "peak_power_w", "10.0", "≥ 100"),
    ("motor", "peak_torque_nm", "0.0", "≥ 1"), ("motor", "peak_torque_nm", "1e7", "≤ 1e+06"),
    ("motor", "max_speed_rpm", "10.0", "≥ 100"), ("motor", "max_speed_rpm", "1e7", "≤ 100000"),
    ("motor", "secondary_share", "0.0", "> 0"), ("motor", "secondary_share", "0.95", "≤ 0.9"),
    ("motor", "secondary_drag_nm", "-1.0", "≥ 0"),
    ("motor", "secondary_drag_nm", "1e4", "≤ 1000"),
    ("motor.losses", "copper_loss_w_per_nm", "1e4", "≤ 1000"),
    ("motor.losses", "iron_fraction", "0.9", "≤ 0.5"),
    ("motor.losses", "windage_fraction", "-0.1", "≥ 0"),
    ("motor.losses", "constant_loss_w_per_nm", "1e3", "≤ 100"),
    ("battery", "usable_energy_kwh", "0.0", "≥ 0.05"),
    ("battery", "max_discharge_power_w", "1e13", "≤ 1e+12"),
    ("battery", "max_discharge_power_w", "1.0", "≥ 100"),
    ("battery", "max_charge_power_w", "0.0", "> 0"),
    ("battery", "soc_max", "1.5", "≤ 1"), ("battery", "soc_min", "-0.1", "≥ 0"),
    ("battery", "nominal_voltage_v", "1.0", "≥ 10"),
    ("battery", "nominal_voltage_v", "1e5", "≤ 2000"),
    ("battery", "internal_resistance_ohm", "-1.0", "≥ 0"),
    ("battery", "internal_resistance_ohm", "1e4", "≤ 100"),
    ("regen", "driven_axle_braking_share", "2.0", "≤ 1"),
    ("regen", "fade_full_speed_mps", "100.0", "≤ 50"),
    ("auxiliary", "power_w", "1e9", "≤ 100000"), ("auxiliary", "power_w", "-1.0", "≥ 0"),
    ("charger", "efficiency", "0.0", "≥ 0.5"), ("charger", "efficiency", "2.0", "≤ 1"),
    ("environment", "air_density_kg_per_m3", "0.0", "> 0"),
    ("environment", "air_density_kg_per_m3", "10.0", "≤ 2"),
    ("environment", "gravity_mps2", "0.0", "≥ 1"), ("environment", "gravity_mps2", "100.0", "≤ 30"),
    ("environment", "wind_speed_mps", "1000.0", "≤ 100"),
]
vehicle("motor.type=unknown", '[motor]\ntype = "brushed_dc"\n', "motor.type",
        "permanent_magnet")
vehicle("motor.secondary_type without AWD",
        '[drivetrain]\ndrive = "FWD"\n[motor]\nsecondary_type = "induction"\n',
        "motor.secondary_type", "AWD")
for section, key, value, expected in SECTION_BOUNDS:
    vehicle(f"{section}.{key}={value}", f"[{section}]\n{key} = {value}\n", f"{section}.{key}",
            expected)
vehicle("usable-energy-1e308-range", "[battery]\nusable_energy_kwh = 1e308\n",
        "battery.usable_energy_kwh", "≤ 10000", command=("range", "--method", "repeat"))
vehicle("peak-power-1e308-performance", "[motor]\npeak_power_w = 1e308\n", "motor.peak_power_w",
        command=("performance",))
vehicle("drive-4wd", "[drivetrain]\ndrive = '4WD'\n", "drivetrain.drive", "FWD")
vehicle("soc-window-inverted", "[battery]\nsoc_min = 0.9\nsoc_max = 0.5\n", "soc_min < soc_max")
vehicle("initial-soc-outside", "[battery]\ninitial_soc = 0.99\n", "initial_soc", "window")
vehicle("ocv-half", "[battery]\nocv_soc = [0.0, 1.0]\n", "ocv_soc and ocv_v")
vehicle("ocv-lengths", "[battery]\nocv_soc = [0.0, 0.5, 1.0]\nocv_v = [300.0, 400.0]\n",
        "ocv_soc has 3 points")
vehicle("ocv-negative", "[battery]\nocv_soc = [0.0, 1.0]\nocv_v = [-1.0, 400.0]\n", "ocv_v")
vehicle("ocv-huge", "[battery]\nocv_soc = [0.0, 1.0]\nocv_v = [300.0, 1e6]\n", "ocv_v")
vehicle("fade-inverted", "[regen]\nfade_zero_speed_mps = 5.0\nfade_full_speed_mps = 2.0\n",
        "fade_zero_speed_mps")
MAP = "[motor.efficiency_map]\nspeed_rpm = {s}\ntorque_nm = [0.0, 300.0]\nefficiency = {e}\n"
vehicle("map-rows", MAP.format(s="[0.0, 6000.0]", e="[[0.9, 0.9], [0.9]]"), "efficiency",
        "rows")
vehicle("map-zero", MAP.format(s="[0.0, 6000.0]", e="[[0.9, 0.0], [0.9, 0.9]]"), "efficiency[0][1]")
vehicle("map-decreasing", MAP.format(s="[6000.0, 0.0]", e="[[0.9, 0.9], [0.9, 0.9]]"), "speed_rpm")
vehicle("map-too-fast", MAP.format(s="[0.0, 1e9]", e="[[0.9, 0.9], [0.9, 0.9]]"), "speed_rpm")
vehicle("map-one-point", MAP.format(s="[0.0]", e="[[0.9, 0.9]]"), "speed_rpm")
vehicle("map-string", MAP.format(s="['a', 'b']", e="[[0.9, 0.9], [0.9, 0.9]]"), "speed_rpm")

case("vehicle-missing-file", ["effort", "--vehicle", "nope.toml"], "nope.toml", "not found")
case("vehicle-folder", ["effort", "--vehicle", "adir.toml"], "adir.toml", "folder",
     folders=("adir.toml",))
case("vehicle-empty-name", ["effort", "--vehicle", ""], "--vehicle ''", "empty")
case("vehicle-blank-name", ["cycle", "--vehicle", "   "], "--vehicle", "empty")
case("vehicle-newline-in-path", ["effort", "--vehicle", "two\nlines.toml"], r"two\nlines.toml")
case("vehicle-unknown-preset", ["accel", "--vehicle", "teslaa"], "teslaa", "presets")

# ---- cycle files ----------------------------------------------------------------------------

def cycle_file(id_: str, text: str | bytes, *fragments: str) -> None:
    case(f"cycle-{id_}", ["cycle", "--cycle", "c.csv", "--model", "backward"], "c.csv",
         *fragments, files={"c.csv": text})


cycle_file("empty", "", "empty file")
cycle_file("binary", b"time_s,speed_mps\n\x00\x01", "binary")
cycle_file("latin1", "time_s,speed_kmh,caf\u00e9\n0,0,1\n1,1,1\n".encode("latin-1"), "UTF-8")
cycle_file("no-time", "t,speed_mps\n0,0\n1,1\n", "no time_s")
cycle_file("no-speed", "time_s,v\n0,0\n1,1\n", "speed column")
cycle_file("two-speeds", "time_s,speed_mps,speed_kmh\n0,0,0\n1,1,3.6\n", "speed_mps, speed_kmh")
cycle_file("duplicate-column", "time_s,time_s,speed_mps\n0,0,0\n1,1,1\n", "appears twice")
cycle_file("not-a-number", "time_s,speed_mps\n0,0\n1,banana\n", "line 3", "banana")
cycle_file("empty-cell", "time_s,speed_mps\n0,0\n1,\n", "line 3", "empty cell")
cycle_file("nan-cell", "time_s,speed_mps\n0,0\n1,nan\n", "line 3", "finite")
cycle_file("inf-cell", "time_s,speed_mps\n0,0\n1,inf\n", "line 3", "finite")
cycle_file("negative-speed", "time_s,speed_mps\n0,0\n1,-3\n", "line 3", ">= 0")
cycle_file("mm-per-s", "time_s,speed_mps\n0,0\n1,30000\n2,0\n", "line 3", "500 km/h")
cycle_file("kmh-600", "time_s,speed_kmh\n0,0\n1,600\n2,0\n", "line 3", "speed_kmh", "500 km/h")
cycle_file("time-backwards", "time_s,speed_mps\n0,0\n2,1\n1,0\n", "line 4", "strictly increase")
cycle_file("one-row", "time_s,speed_mps\n0,0\n", "1 data row")
cycle_file("never-moves", "time_s,speed_kmh\n0,0\n1,0\n2,0\n", "every speed is 0")
cycle_file("grade-percent", "time_s,speed_mps,grade\n0,0,5\n1,1,5\n", "grade", "rise-over-run")
cycle_file("grade-and-elevation", "time_s,speed_mps,grade,elevation_m\n0,0,0,0\n1,1,0,0\n",
           "both grade and elevation_m")
cycle_file("elevation-standing", "time_s,speed_mps,elevation_m\n0,0,0\n1,0,2\n2,1,2\n",
           "stands still")
cycle_file("elevation-cliff", "time_s,speed_mps,elevation_m\n0,1,0\n1,1,100\n", "elevation_m",
           "|grade|")
cycle_file("short-row", "time_s,speed_mps\n0,0\n1\n2,0\n", "line 3", "field")
case("cycle-unknown-name", ["cycle", "--cycle", "udss"], "udss", "known cycles")
case("cycle-empty-name", ["cycle", "--cycle", ""], "cycle ''", "empty")
case("cycle-missing-file", ["cycle", "--cycle", "nope.csv"], "nope.csv", "not found")
case("cycle-folder", ["cycle", "--cycle", "d.csv"], "d.csv", "folder", folders=("d.csv",))
case("cycles-show-unknown", ["cycles", "--show", "wltc9"], "wltc9", "known cycles")
case("range-repeat-never-moves", ["range", "--method", "repeat", "--cycle", "c.csv"], "c.csv",
     "every speed is 0", files={"c.csv": "time_s,speed_mps\n0,0\n10,0\n"})
case("sweep-cycle-mm-per-s", ["sweep", "--vary", "mass_kg=1200,1400", "--cycle", "c.csv"],
     "c.csv", "500 km/h", files={"c.csv": "time_s,speed_mps\n0,0\n1,30000\n"})

# ---- outputs: checked before any work, nothing left behind ------------------------------------

for command in (["effort"], ["cycle"], ["range", "--method", "all"],
                ["roadload", "coastdown"]):
    name = command[0] if command[0] != "roadload" else "coastdown"
    case(f"{name}-csv-unwritable-folder", [*command, "--csv", f"{UNWRITABLE}/x.csv"],
         "--csv", UNWRITABLE, "cannot write")
    case(f"{name}-csv-missing-folder", [*command, "--csv", "no/such/x.csv"], "--csv",
         "does not exist")
    case(f"{name}-csv-is-a-folder", [*command, "--csv", "out.csv"], "--csv", "is a folder",
         folders=("out.csv",))
    case(f"{name}-plot-suffix", [*command, "--plot", "x.jpg"], "--plot", ".jpg")
    case(f"{name}-csv-ok-plot-unwritable", [*command, "--csv", "ok.csv", "--plot",
                                             f"{UNWRITABLE}/x.png"], "--plot", "cannot write")
case("accel-plot-unwritable", ["accel", "--plot", f"{UNWRITABLE}/a.png"], "--plot")
case("performance-plot-gif", ["performance", "--plot", "p.gif"], "--plot", ".gif")
case("fit-plot-folder-missing", ["roadload", "fit", "c.csv", "--mass-kg", "1500", "--plot",
                                 "no/x.png"], "--plot", "does not exist",
     files={"c.csv": "time_s,speed_kmh\n0,100\n1,99\n2,98\n3,97\n4,96\n5,95\n"})
case("effort-csv-empty-name", ["effort", "--csv", ""], "--csv")
case("effort-csv-newline", ["effort", "--csv", "a\nb/x.csv"], r"a\nb", "does not exist")
case("study-out-unwritable", ["effort", "--study", "lecture", "--out", f"{UNWRITABLE}/s"],
     "--out", "cannot write")
case("study-out-is-a-file", ["effort", "--study", "lecture", "--out", "f"], "--out",
     "not a folder", files={"f": "x"})
case("study-figure-is-a-folder", ["effort", "--study", "lecture", "--out", "s"], "--out",
     "aero_cd.png", folders=("s", "s/aero_cd.png"))
case("report-out-is-a-file", ["report", "--out", "f"], "--out", "not a folder", files={"f": "x"})
case("report-html-is-a-folder", ["report", "--out", "r"], "report.html", "not a file",
     folders=("r", "r/report.html"))
case("report-figures-is-a-file", ["report", "--out", "r"], "figures", "not a folder",
     files={"r/figures": "x"})
case("report-out-unwritable", ["report", "--out", f"{UNWRITABLE}/r"], "--out", "cannot write")
case("report-bad-vehicle-no-folder", ["report", "--out", "r", "--vehicle", "nope"], "nope")
case("sweep-out-xlsx", ["sweep", "--vary", "mass_kg=1200,1400", "--out", "s.xlsx"], "--out",
     ".xlsx")
case("sweep-out-unwritable", ["sweep", "--vary", "mass_kg=1200,1400", "--out",
                              f"{UNWRITABLE}/s.csv"], "--out", "cannot write")
case("sweep-plot-unwritable", ["sweep", "--vary", "mass_kg=1200,1400", "--vary",
                               "body.drag_coefficient=0.2,0.3", "--out", "ok.csv", "--plot",
                               f"{UNWRITABLE}/h.png"], "--plot", "cannot write")

# ---- every command's flags ------------------------------------------------------------------

FLAGS = [
    ("effort", ["--speed-max-kmh", "0"], "--speed-max-kmh"),
    ("effort", ["--speed-max-kmh", "nan"], "--speed-max-kmh"),
    ("effort", ["--speed-max-kmh", "1e9"], "--speed-max-kmh"),
    ("effort", ["--speed-max-kmh", "fast"], "--speed-max-kmh"),
    ("effort", ["--step-kmh", "0"], "--step-kmh"),
    ("effort", ["--step-kmh", "1e-9"], "--step-kmh"),
    ("effort", ["--grade-deg", "95"], "--grade-deg"),
    ("effort", ["--grade-deg", "inf"], "--grade-deg"),
    ("effort", ["--wind-kmh", "1000"], "--wind-kmh"),
    ("effort", ["--drag-coefficient", "5"], "--drag-coefficient = 5"),
    ("effort", ["--drag-coefficient", "nan"], "--drag-coefficient"),
    ("effort", ["--drag-coefficient", "0.3", "--vehicle", "rl.toml"], "--drag-coefficient"),
    ("effort", ["--study", "nope", "--out", "s"], "--study"),
    ("effort", ["--study", "lecture"], "--study", "--out"),
    ("effort", ["--out", "s"], "--out", "--study"),
    ("effort", ["--study", "lecture", "--out", "s", "--csv", "x.csv"], "--csv"),
    ("effort", ["--speed", "3"], "--speed"),
    ("accel", ["--target-kmh", "2000"], "--target-kmh"),
    ("accel", ["--target-kmh", "-1"], "--target-kmh"),
    ("accel", ["--initial-kmh", "100"], "--target-kmh"),
    ("accel", ["--motor-torque-nm", "nan"], "--motor-torque-nm"),
    ("accel", ["--motor-torque-nm", "1e9"], "torque"),
    ("accel", ["--motor-torque-nm", "1"], "move"),
    ("accel", ["--vary", "mass_kg=1000:2000:0"], "--vary", "COUNT from 2 to 100"),
    ("accel", ["--vary", "mass_kg"], "--vary"),
    ("accel", ["--vary", "wingspan=1,2"], "wingspan"),
    ("accel", ["--vary", "mass_kg=1,2"], "mass_kg"),
    ("accel", ["--vary", "mass_kg=1000,2000", "--numeric"], "--numeric"),
    ("accel", ["--grade-deg", "100"], "--grade-deg"),
    ("cycle", ["--model", "sideways"], "--model"),
    ("cycle", ["--initial-soc", "2"], "--initial-soc"),
    ("cycle", ["--initial-soc", "nan"], "--initial-soc"),
    ("range", ["--method", "fast"], "--method"),
    ("range", ["--method", "epa", "--csv", "x.csv"], "--csv", "repeat"),
    ("range", ["--road-load-us", "1,2"], "--road-load-us"),
    ("range", ["--road-load-us", "30,0.1,0.02", "--road-load", "100,1,0.4"], "--road-load"),
    ("range", ["--road-load", "-1,0,0.4"], "--road-load"),
    ("range", ["--road-load", "100,0,0"], "--road-load"),
    ("range", ["--method", "repeat", "--cycle", "nope"], "nope"),
    ("performance", ["--grade-deg", "90"], "--grade-deg"),
    ("performance", ["--wind-kmh", "1e4"], "--wind-kmh"),
    ("performance", ["--climb-speed-kmh", "-5"], "--climb-speed-kmh"),
    ("performance", ["--hold-grade-percent", "-200"], "--hold-grade-percent"),
    ("roadload convert", ["a,b,c"], "coefficients"),
    ("roadload convert", ["1,2"], "coefficients"),
    ("roadload convert", ["30,0.1,0.02", "--units", "lbf,mph"], "--units"),
    ("roadload convert", ["30,0.1,0.02", "--units", "lbf,lbf/furlong,lbf/mph^2"], "furlong"),
    ("roadload estimate", ["30,0.1,0.02", "--mass-kg", "0"], "mass"),
    ("roadload estimate", ["30,0.1,0.02", "--mass-kg", "nan"], "mass"),
    ("roadload estimate", ["30,0.1,0.02", "--mass-kg", "1500", "--air-density", "0"], "density"),
    ("roadload coastdown", ["--step-s", "1e-9"], "--step-s", "samples"),
    ("roadload coastdown", ["--step-s", "0"], "--step-s"),
    ("roadload coastdown", ["--from-kmh", "0"], "--from-kmh"),
    ("roadload coastdown", ["--to-kmh", "200"], "--to-kmh"),
    ("roadload fit", ["nope.csv", "--mass-kg", "1500"], "nope.csv"),
    ("roadload fit", ["c.csv", "--mass-kg", "-1"], "mass"),
    ("sweep", ["--vary", "mass_kg=1:2:0"], "--vary", "COUNT"),
    ("sweep", ["--vary", "wingspan=1,2"], "wingspan"),
    ("sweep", ["--vary", "mass_kg=1e308"], "mass_kg"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--plot", "h.png"], "--plot", "two varied"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--vary", "body.drag_coefficient=0.2,0.3",
               "--plot", "h.png", "--x", "gear"], "--x", "gear"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--vary", "body.drag_coefficient=0.2,0.3",
               "--plot", "h.png", "--value", "speed"], "--value", "speed"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--x", "mass_kg"], "--x", "--plot"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--chunk-size", "0"], "--chunk-size"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--max-memory-mb", "-1"], "--max-memory-mb"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--max-memory-mb", "nan"], "--max-memory-mb"),
    ("sweep", ["--vary", "mass_kg=1200,1400", "--cycle", "udds", "--cycle", "udds"], "--cycle"),
    ("app", ["--port", "0"], "--port"),
    ("app", ["--port", "70000"], "--port"),
    ("app", ["--host", ""], "--host"),
    ("vehicles", ["extra"], "extra"),
    ("cycles", ["--json", "--bogus"], "--bogus"),
    ("nosuchcommand", [], "nosuchcommand"),
]
ROAD_LOAD_CAR = "[road_load]\na_n = 150.0\nc_n_per_mps2 = 0.36\n"
COASTDOWN_CSV = "time_s,speed_kmh\n0,100\n1,99\n2,98\n3,97\n4,96\n5,95\n"
for i, (command, args, *fragments) in enumerate(FLAGS):
    case(f"flag-{command.replace(' ', '-')}-{i}", [*command.split(), *args], *fragments,
         files={"rl.toml": ROAD_LOAD_CAR, "c.csv": COASTDOWN_CSV})


def run_main(argv: list[str]) -> tuple[int, str, str, list[warnings.WarningMessage]]:
    from conftest import call_main

    return call_main(argv, every_warning=True)


def test_the_corpus_is_large():
    assert len(CASES) >= 120
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_error_line_exit_2_and_nothing_written(c: Case, in_tmp: Path,
                                                                monkeypatch):
    for folder in c.folders:
        (in_tmp / folder).mkdir(parents=True)
    for name, content in c.files.items():
        path = in_tmp / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
    before = tree(in_tmp)
    # numpy warnings are hidden from users by main(); here they must not happen at all
    monkeypatch.setattr("tractive.cli._NUMPY_FLOAT_WARNINGS", r"^$")
    code, out, err, caught = run_main(c.argv)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, (code, out, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), err
    assert "Traceback" not in err and "internal error" not in err
    assert out == ""
    for fragment in c.fragments:
        assert fragment in lines[0], (fragment, lines[0])
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)], \
        [str(w.message) for w in caught]
    assert tree(in_tmp) == before, "a file was left behind"


# ---- the Python API --------------------------------------------------------------------------

CAR = tractive.load_vehicle("lecture")
NAN = float("nan")
API = [
    ("effort-nan-speed", lambda: tractive.tractive_effort(CAR, [0, NAN, 10]), "speed_mps[1]"),
    ("effort-grade-degrees", lambda: tractive.tractive_effort(CAR, [1.0], 100.0), "grade_rad"),
    ("effort-text-speed", lambda: tractive.tractive_effort(CAR, "fast"), "speed_mps"),
    ("effort-negative-speed", lambda: tractive.tractive_effort(CAR, [-5.0]), "speed_mps[0]"),
    ("effort-huge-speed", lambda: tractive.tractive_effort(CAR, [1e308]), "speed_mps[0]"),
    ("effort-2d", lambda: tractive.tractive_effort(CAR, [[1.0, 2.0]]), "speed_mps"),
    ("effort-empty", lambda: tractive.tractive_effort(CAR, []), "speed_mps"),
    ("effort-wind-nan", lambda: tractive.tractive_effort(CAR, 1.0, 0.0, NAN), "wind_speed_mps"),
    ("effort-accel-inf", lambda: tractive.tractive_effort(CAR, 1.0, 0.0, None, math.inf),
     "acceleration_mps2"),
    ("effort-not-a-vehicle", lambda: tractive.tractive_effort("lecture", 1.0), "vehicle"),
    ("accel-none-vehicle", lambda: tractive.accelerate(None), "vehicle"),
    ("accel-nan-torque", lambda: tractive.accelerate(CAR, NAN), "torque"),
    ("accel-text-target", lambda: tractive.accelerate(CAR, None, "x"), "target_mps"),
    ("coastdown-nan", lambda: tractive.coastdown(CAR, NAN), "initial_mps"),
    ("coastdown-curve-huge", lambda: tractive.coastdown_curve(CAR, 1e308), "initial_mps"),
    ("coastdown-curve-step", lambda: tractive.coastdown_curve(CAR, 30.0, time_step_s=1e-9),
     "time_step_s"),
    ("performance-grade", lambda: tractive.performance(CAR, grade_rad=2.0), "grade_rad"),
    ("performance-wind", lambda: tractive.performance(CAR, wind_speed_mps=math.inf),
     "wind_speed_mps"),
    ("road-load-text", lambda: tractive.road_load_from_us("a", 0.0, 0.02), "a_lbf"),
    ("road-load-nan", lambda: tractive.road_load_from_us(30.0, NAN, 0.02), "b_lbf_per_mph"),
    ("epa-range-int", lambda: tractive.epa_range(3), "3"),
    ("repeat-range-max", lambda: tractive.repeat_range(CAR, max_repeats=-1), "max_repeats"),
    ("load-cycle-int", lambda: tractive.load_cycle(3), "cycle 3"),
    ("load-cycle-empty", lambda: tractive.load_cycle(""), "cycle ''"),
    ("load-vehicle-int", lambda: tractive.load_vehicle(3), "3"),
    ("load-vehicle-empty", lambda: tractive.load_vehicle(""), "''"),
    ("cycle-too-fast", lambda: tractive.DriveCycle([0, 1], [0, 1e4]), "speed_mps[1]"),
    ("cycle-text", lambda: tractive.DriveCycle("ab", [0, 1]), "time_s"),
    ("cycle-repeat-huge", lambda: tractive.load_cycle("udds").repeat(10**9), "n ="),
    ("cycle-resample-tiny", lambda: tractive.load_cycle("udds").resample(1e-9), "dt_s"),
    ("speed-grid-text", lambda: tractive.speed_grid("x"), "--speed-max-kmh"),
    ("simulate-soc", lambda: tractive.simulate(CAR, "udds", initial_soc=2.0), "initial_soc"),
    ("with-updates-list", lambda: CAR.with_updates([("mass_kg", 1.0)]), "mapping"),
    ("with-updates-int-key", lambda: CAR.with_updates({1: 2.0}), "key 1"),
    ("with-updates-unknown", lambda: CAR.with_updates({"body.cd": 0.3}), "body.cd"),
    ("with-updates-text", lambda: CAR.with_updates({"mass_kg": "x"}), "mass_kg"),
    ("with-updates-section", lambda: CAR.with_updates({"body": 3}), "body"),
    ("vehicle-negative-mass", lambda: tractive.Vehicle(mass_kg=-1.0), "mass_kg"),
    ("vehicle-unknown-key", lambda: tractive.Vehicle(masss=1.0), "masss"),
    ("vehicle-nested-dict", lambda: tractive.Vehicle(body={"drag_coefficient": 5.0}),
     "body.drag_coefficient"),
    ("body-text", lambda: tractive.Body(drag_coefficient="x"), "drag_coefficient"),
    ("battery-window", lambda: tractive.Battery(soc_min=0.9, soc_max=0.5), "soc_min"),
    ("motor-huge", lambda: tractive.Motor(peak_power_w=1e308), "peak_power_w"),
    ("tires-radius", lambda: tractive.Tires(wheel_radius_m=0.0), "wheel_radius_m"),
    ("road-load-class", lambda: tractive.RoadLoad(c_n_per_mps2=-1.0), "c_n_per_mps2"),
    ("environment-g", lambda: tractive.Environment(gravity_mps2=NAN), "gravity_mps2"),
    ("map-class", lambda: tractive.EfficiencyMap((0.0, 1.0), (0.0, 1.0), ((0.9,),)),
     "efficiency"),
]


@pytest.mark.parametrize(("name", "call", "fragment"), API, ids=[a[0] for a in API])
def test_api_raises_one_line_input_error_naming_the_argument(name, call, fragment):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)   # and no numpy warning on the way
        with pytest.raises(InputError) as info:
            call()
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "\n" not in message and "pydantic" not in message
    assert fragment in message, message
    assert any(w in message for w in ("expected", "not found", "unknown")), message


def test_a_zero_distance_cycle_can_still_be_built_in_python():
    """The forward model builds the driven cycle of a car that stalls: the constructor must
    accept a cycle that never moves (only the file readers refuse one)."""
    still = tractive.DriveCycle([0.0, 1.0, 2.0], [0.0, 0.0, 0.0])
    assert still.total_distance_m == 0.0


def test_parameter_bounds_are_documented():
    doc = (Path(__file__).parents[1] / "docs" / "vehicle-file.md").read_text(encoding="utf-8")
    for _section, key, _value, _expected in SECTION_BOUNDS:
        row = next(line for line in doc.splitlines() if line.startswith(f"| `{key}`"))
        assert "–" in row or "≤" in row, row            # an upper bound in the range column


# ---- fuzzing the readers ---------------------------------------------------------------------

KEYS = ["name", "mass_kg", "body", "tires", "motor", "battery", "drag_coefficient",
        "wheel_radius_m", "peak_power_w", "soc_min", "soc_max", "ocv_soc", "ocv_v", "drive",
        "efficiency_map", "losses", "road_load", "a_n", "c_n_per_mps2", "x"]
SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**63, 2**63 - 1),
    st.text(max_size=20), st.booleans(), st.sampled_from([0.0, -0.0, 1e308, 5e-324, 0.5, 1.0]))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)),
    max_leaves=12)
SECTIONS = ["body", "tires", "road_load", "drivetrain", "motor", "battery", "regen", "auxiliary",
            "charger", "environment"]


@st.composite
def vehicle_dicts(draw):
    data = draw(st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=4))
    for section in draw(st.lists(st.sampled_from(SECTIONS), max_size=3, unique=True)):
        keys = st.sampled_from([*KEYS, "gear_ratio", "usable_energy_kwh", "initial_soc"])
        data[section] = draw(st.dictionaries(keys, VALUES, max_size=4))
    return data


TOML_SNIPPETS = st.sampled_from([
    "mass_kg = 1500.0", "mass_kg = nan", "mass_kg = -inf", "mass_kg = 1e999", "[body]",
    "[motor.losses]", "[[body]]", "drag_coefficient = 0.3", "drag_coefficient = '0.3'",
    "x = [1, 2", "= 3", "[battery]", "ocv_soc = [0.0, 1.0]", "ocv_v = [1.0]", "name = \"\\u0000\"",
    "name = \"\"\"a\nb\"\"\"", "mass_kg = 9223372036854775807", "mass_kg = 0x10", "a.b.c = 1",
    "[motor.efficiency_map]", "speed_rpm = [0.0, 1.0]", "efficiency = [[0.9]]", "\x00", "",
])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=vehicle_dicts())
def test_structured_garbage_vehicle_gives_a_vehicle_or_an_input_error(data):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            car = vehicle_from_dict(data, source="fuzz.toml")
        except InputError as exc:
            assert "\n" not in str(exc) and str(exc).startswith("fuzz.toml: ")
        else:
            assert math.isfinite(car.equivalent_mass_kg)


def _with_file(content: bytes, suffix: str, read):
    fd, name = tempfile.mkstemp(suffix=suffix)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(content)
        return read(name)
    finally:
        os.unlink(name)


def _only_input_error(read, content: bytes, suffix: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            _with_file(content, suffix, read)
        except InputError as exc:
            assert "\n" not in str(exc)


@settings(max_examples=150, deadline=None)
@given(content=st.one_of(st.binary(max_size=300),
                         st.lists(TOML_SNIPPETS, max_size=8).map(
                             lambda lines: "\n".join(lines).encode())))
def test_random_bytes_as_a_vehicle_file_give_a_vehicle_or_an_input_error(content):
    _only_input_error(load_vehicle, content, ".toml")


CELLS = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                  st.sampled_from(["", "0", "-1", "1e400", "abc", "nan", "  3 ", "1,2", "\"5\"",
                                   "0x10", "1e-320", "30000"]))
COLUMNS = st.sampled_from(["time_s", "speed_mps", "speed_kmh", "speed_mph", "grade",
                           "elevation_m", "TIME_S", "x", ""])


@st.composite
def csv_texts(draw):
    header = draw(st.lists(COLUMNS, min_size=1, max_size=4))
    rows = draw(st.lists(st.lists(CELLS, min_size=0, max_size=5), max_size=6))
    lines = [",".join(header), *(",".join(r) for r in rows)]
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(["# note", "", " "])))
    return "\n".join(lines).encode()


@settings(max_examples=200, deadline=None)
@given(content=st.one_of(st.binary(max_size=300), csv_texts()))
def test_random_cycle_files_give_a_cycle_or_an_input_error(content):
    _only_input_error(read_cycle_csv, content, ".csv")


# ---- a few real subprocesses: nothing but the one line on stderr ----------------------------

@pytest.mark.parametrize("args", [
    ["effort", "--vehicle", "car.toml"],
    ["performance", "--vehicle", "car.toml"],
    ["cycle", "--cycle", "c.csv"],
    ["effort", "--csv", f"{UNWRITABLE}/x.csv"],
    ["effort", "--vehicle", "two\nlines.toml"],
], ids=["overflowing-inertia", "huge-motor", "cycle-in-mm-per-s", "unwritable", "newline"])
def test_console_script_prints_only_one_error_line(cli, tmp_path, args):
    (tmp_path / "car.toml").write_text("[tires]\nwheel_inertia_kgm2 = 1e308\n"
                                       if args[0] == "effort" else
                                       "[motor]\npeak_power_w = 1e308\n")
    (tmp_path / "c.csv").write_text("time_s,speed_mps\n0,0\n1,30000\n2,0\n")
    before = tree(tmp_path)
    run = cli(*args, cwd=tmp_path, process=True)
    run.assert_input_error()
    assert "Warning" not in run.stderr
    assert tree(tmp_path) == before


# ---- the output helpers themselves -----------------------------------------------------------

def test_write_all_leaves_nothing_when_a_later_writer_fails(tmp_path):
    from tractive.outputs import write_all

    (tmp_path / "old.csv").write_text("old")

    def boom(path):
        Path(path).write_text("partial")
        raise OSError(28, "No space left on device")

    with pytest.raises(InputError, match=r"b\.png.*No space left on device.*nothing was written"):
        write_all([(tmp_path / "a.csv", lambda p: Path(p).write_text("a")),
                   (tmp_path / "old.csv", lambda p: Path(p).write_text("new")),
                   (tmp_path / "b.png", boom)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.csv"]
    assert (tmp_path / "old.csv").read_text() == "old"


def test_write_all_writes_every_file_or_refuses_the_same_path_twice(tmp_path):
    from tractive.outputs import write_all

    written = write_all([(tmp_path / "a.csv", lambda p: Path(p).write_text("a")),
                         (tmp_path / "b.csv", lambda p: Path(p).write_text("b"))])
    assert [p.read_text() for p in written] == ["a", "b"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.csv"]   # no temp files
    with pytest.raises(InputError, match="given twice"):
        write_all([(tmp_path / "c.csv", print), (tmp_path / "c.csv", print)])
    assert not (tmp_path / "c.csv").exists()


def test_output_checks_need_the_format_library(tmp_path, monkeypatch):
    import importlib.util

    from tractive.outputs import check_output_path

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyarrow" else real(name, *a))
    with pytest.raises(InputError, match=r"--out .*\.parquet needs pyarrow"):
        check_output_path(tmp_path / "t.parquet", (".csv", ".parquet"), "--out")
    assert check_output_path(tmp_path / "t.csv", (".csv", ".parquet"), "--out").name == "t.csv"
    assert list(tmp_path.iterdir()) == []                    # the probe file is gone


def test_sweep_without_pyarrow_is_refused_before_the_simulation(in_tmp, monkeypatch):
    import importlib.util

    import tractive.studies.sweep.run

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyarrow" else real(name, *a))
    for name in ("sweep", "stream_sweep"):
        monkeypatch.setattr(tractive.studies.sweep.run, name, lambda *a, **k: pytest.fail("simulated"),
                            raising=False)
    code, _out, err, _ = run_main(["sweep", "--vary", "mass_kg=1200,1400", "--vary",
                                  "body.drag_coefficient=0.2,0.3", "--out", "s.parquet",
                                  "--plot", "h.png"])
    assert code == 2 and "pyarrow" in err and err.count("\n") == 1
    assert list(in_tmp.iterdir()) == []
