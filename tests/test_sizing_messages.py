"""tractive size: the refusals name the real limit (the battery's power, not the motor), a
target the battery allows is sized, the binding text agrees with itself, and docs/commands.md
says what a tiny range target does."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tractive.cli import main

DOC = Path(__file__).resolve().parents[1] / "docs" / "commands.md"

#: The lecture car with a battery of 0.5 Ω: V_oc²/4R = (400.4 V)²/2 Ω = 80.15 kW at SOC 0.95.
RESISTIVE = 'mass_kg = 1500\n[battery]\nusable_energy_kwh = 50\ninternal_resistance_ohm = 0.5\n'
#: The lecture car with its battery capped at 40 kW.
CAPPED = "[battery]\nmax_discharge_power_w = 40000\n"


def _file(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def _refused(capsys, tmp_path: Path, *args: str) -> str:
    """The one `error:` line of a refused `tractive size` (and nothing written)."""
    out = tmp_path / "sized.toml"
    with pytest.raises(SystemExit) as exc:
        main(["size", *args, "--out", str(out)])
    err = capsys.readouterr().err
    assert exc.value.code == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("note:")]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert not out.exists()
    return lines[0]


def _sized(capsys, tmp_path: Path, *args: str) -> dict:
    with pytest.raises(SystemExit) as exc:
        main(["size", *args, "--out", str(tmp_path / "sized.toml"), "--json"])
    captured = capsys.readouterr()
    assert exc.value.code == 0, captured.err
    return json.loads(captured.out)


def test_a_time_no_motor_gives_within_the_batterys_power_names_the_battery(capsys, tmp_path):
    car = _file(tmp_path, "rcar.toml", RESISTIVE)
    line = _refused(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "9.5")
    for fragment in ("--accel-0-100-s 9.5", "battery", "whatever the motor", "80.15 kW",
                     "V_oc²/4R", "0.5 Ω", "ideal motor", "9.779 s", "internal_resistance_ohm"):
        assert fragment in line, line
    assert "MW" not in line


def test_a_time_only_a_lossless_motor_gives_names_the_battery_and_the_best_motor(capsys,
                                                                                 tmp_path):
    # 10 s: a lossless motor would take 9.78 s within 80.15 kW, but a motor of the base's kind
    # loses more of it the larger it is: the best (about 290 kW) takes 10.11 s
    car = _file(tmp_path, "rcar.toml", RESISTIVE)
    line = _refused(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "10")
    for fragment in ("--accel-0-100-s 10", "battery", "80.15 kW", "larger motor loses",
                     "10.11 s", "expected at least that"):
        assert fragment in line, line
    assert "MW" not in line


def test_with_a_range_target_the_range_sized_battery_is_named(capsys, tmp_path):
    car = _file(tmp_path, "rcar.toml", RESISTIVE)
    line = _refused(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "10",
                    "--range-km", "300", "--range-cycle", "udds")
    for fragment in ("--accel-0-100-s 10", "kWh battery the --range-km 300 target sizes",
                     "kW (V_oc²/4R", "ideal motor"):
        assert fragment in line, line
    assert "MW" not in line


def test_a_power_cap_is_named_and_a_time_within_it_is_sized(capsys, tmp_path):
    car = _file(tmp_path, "pcar.toml", CAPPED)
    line = _refused(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "19")
    for fragment in ("--accel-0-100-s 19", "at most 40 kW", "max_discharge_power_w", "19.46 s"):
        assert fragment in line, line
    data = _sized(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "21",
                  "--top-speed-kmh", "150")
    assert data["all_met"]
    assert {t["target"] for t in data["targets"]} == {"accel_0_100", "top_speed"}


def test_a_time_the_battery_allows_is_sized(capsys, tmp_path):
    # the base does 10.32 s within 80.15 kW: 10.4 s is sized, not refused
    car = _file(tmp_path, "rcar.toml", RESISTIVE)
    data = _sized(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "10.4")
    assert data["all_met"]
    (accel,) = data["targets"]
    assert accel["achieved"] <= 10.4


def test_a_cycle_beyond_the_batterys_power_names_the_battery(capsys, tmp_path):
    car = _file(tmp_path, "pcar.toml", CAPPED)
    line = _refused(capsys, tmp_path, "--vehicle", car, "--range-km", "300",
                    "--range-cycle", "wltp")
    for fragment in ("--range-cycle wltp", "battery", "max_discharge_power_w", "ideal motor"):
        assert fragment in line, line


def test_a_start_grade_alone_fixes_power_and_torque_alike(capsys, tmp_path):
    data = _sized(capsys, tmp_path, "--start-grade-percent", "44")
    assert data["binding"]["motor_peak_power"] == "start_grade (power = torque × base speed)"
    assert data["binding"]["motor_peak_torque"] == "start_grade"


def test_commands_doc_says_what_a_tiny_range_does(capsys, tmp_path):
    text = " ".join(DOC.read_text(encoding="utf-8").split())
    assert "0.05 kWh, already takes" not in text
    assert "`tractive size --range-km 0.1 --range-cycle wltp` sizes a 4.32 kWh battery" in text
    data = _sized(capsys, tmp_path, "--range-km", "0.1", "--range-cycle", "wltp")
    assert data["usable_energy_kwh"] == pytest.approx(4.32, abs=0.005)
    assert data["binding"]["battery"].startswith("range_cycle_trace")


def test_a_battery_bound_top_speed_keeps_the_base_gear_when_the_top_speed_gear_cannot(
        capsys, tmp_path):
    # 50 kW battery, 55 kW motor: the car does 16.19 s and 171.6 km/h (battery-limited). At the
    # ratio that gives 171.6 km/h at ω_max the motor turns faster and loses more of the 50 kW:
    # no power meets both; the base's own ratio does
    car = _file(tmp_path, "q.toml", "[motor]\npeak_power_w = 55000\n"
                "[battery]\nmax_discharge_power_w = 50000\n")
    data = _sized(capsys, tmp_path, "--vehicle", car, "--accel-0-100-s", "16.2",
                  "--top-speed-kmh", "171.6")
    assert data["all_met"]
    assert data["binding"]["gear_ratio"].startswith("kept from the base vehicle (at the ratio")
    assert "MW" not in json.dumps(data)
