"""``tractive size``: the smallest motor, gear and battery that meet the targets."""

from __future__ import annotations

from pathlib import Path

import typer

from ..outputs import figure_writer
from ._app import JSON_HELP, VEHICLE_HELP, app, console, emit_json, note


@app.command("size")
def size_command(
    vehicle: str = typer.Option(None, "--vehicle", help="Base " + VEHICLE_HELP),
    accel_0_100_s: float = typer.Option(
        None, "--accel-0-100-s", help="Most time from rest to 100 km/h [s] (level, still air)."),
    top_speed_kmh: float = typer.Option(None, "--top-speed-kmh", help="Least top speed [km/h]."),
    start_grade_percent: float = typer.Option(
        None, "--start-grade-percent", help="Steepest grade to start on [%]."),
    grade_at_speed: list[str] = typer.Option(
        None, "--grade-at-speed",
        help="PCT@KMH: a grade to climb at a steady speed, e.g. 6@100; repeatable."),
    range_km: float = typer.Option(None, "--range-km", help="Least range [km] on --range-cycle."),
    range_cycle: str = typer.Option(
        None, "--range-cycle",
        help="epa (EPA label range), wltp (WLTC class 3b) or a cycle name or CSV (driven "
             "repeatedly until the battery's window is spent)."),
    pack_wh_per_kg: float = typer.Option(
        160.0, "--pack-wh-per-kg",
        help="Pack-level specific energy [Wh/kg]: the battery's mass grows by 1000/(this × SOC "
             "window) kg per usable kWh."),
    out: Path = typer.Option(..., "--out", help="Write the sized vehicle file (TOML) here."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    plot: Path = typer.Option(
        None, "--plot", help="Write the sized car's diagram and the target margins (PNG/SVG)."),
) -> None:
    """Size the motor (peak power and torque), the gear ratio and the battery (usable energy,
    its mass included) of a base vehicle so that it meets every target, and write the sized
    vehicle file; `tractive performance` and `tractive range` on it confirm each target."""
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..studies.range import CannotDriveError
    from ..studies.sizing import (
        SizingTargets,
        header_lines,
        parse_grade_at_speed,
        size_powertrain,
        vehicle_toml,
    )

    check_output_path(out, (".toml",), "--out")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    targets = SizingTargets(
        accel_0_100_s=accel_0_100_s, top_speed_kmh=top_speed_kmh,
        start_grade_percent=start_grade_percent,
        grades_at_speed=tuple(parse_grade_at_speed(t) for t in grade_at_speed or ()),
        range_km=range_km, range_cycle=range_cycle)
    try:
        result = size_powertrain(vehicle, targets, pack_specific_energy_wh_per_kg=pack_wh_per_kg)
    except CannotDriveError as exc:  # only the range target drives a cycle
        raise InputError(f"--range-cycle {range_cycle}: {exc}") from None
    text = vehicle_toml(result.vehicle, header_lines(result))
    outputs = [(out, lambda p: p.write_text(text, encoding="utf-8"))]
    if plot is not None:
        outputs.append((plot, figure_writer(lambda axes: result.plot(ax=axes), (12, 4.8),
                                            (1, 2))))
    written = write_all(outputs)  # all or nothing
    if json_out:
        emit_json({**result.summary, "files": [str(p) for p in written]})
    else:
        _print(result)
    for path in written:
        note(f"wrote {path}")


def _value(value, unit: str) -> str:
    if value is None:
        return "not reached"
    return f"{value:.4g} {unit}"


def _print(result) -> None:
    from rich.table import Table

    s = result.summary
    head = Table(title=f"{s['vehicle']}: sized powertrain", show_header=False, box=None)
    head.add_column("part")
    head.add_column("value", justify="right")
    head.add_column("fixed by")
    b = s["binding"]
    head.add_row("motor peak power", f"{s['motor_peak_power_kw']:.2f} kW", b["motor_peak_power"])
    head.add_row("motor peak torque", f"{s['motor_peak_torque_nm']:.1f} N·m",
                 b["motor_peak_torque"])
    head.add_row("motor base / max speed",
                 f"{s['motor_base_speed_rpm']:.0f} / {s['motor_max_speed_rpm']:.0f} rpm",
                 "kept from the base motor")
    head.add_row("gear ratio", f"{s['gear_ratio']:.4g}", b["gear_ratio"])
    head.add_row("usable battery energy", f"{s['usable_energy_kwh']:.2f} kWh", b["battery"])
    head.add_row("mass", f"{s['mass_kg']:.1f} kg",
                 f"{s['battery_mass_change_kg']:+.1f} kg battery at "
                 f"{s['battery_mass_per_usable_kwh_kg']:.3g} kg/kWh usable")
    con = console()
    con.print(head)
    table = Table(title="Targets (checked with the performance and range functions)")
    for col in ("target", "required", "achieved", "margin", "limited by", "binds"):
        table.add_column(col, justify="left" if col in ("target", "limited by") else "right")
    for row in s["targets"]:
        table.add_row(row["label"], _value(row["required"], row["unit"]),
                      _value(row["achieved"], row["unit"]), f"{row['margin_percent']:+.3f} %",
                      row["limited_by"], "yes" if row["binds"] else "")
    con.print(table)
