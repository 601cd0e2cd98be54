"""``tractive calibrate``: fit a vehicle to measured grid energy per km, write the fitted file."""

from __future__ import annotations

from pathlib import Path

import typer

from ._app import JSON_HELP, VEHICLE_HELP, app, console, emit_json, note


@app.command("calibrate")
def calibrate_command(
    vehicle: str = typer.Option(..., "--vehicle", help=VEHICLE_HELP),
    measured: list[str] = typer.Option(
        ..., "--measured", metavar="CYCLE=WH_PER_KM",
        help="Grid (wall) energy per km measured on a cycle, charger losses included, as the EPA "
             "measures it; repeat for more cycles.",
    ),
    fit: list[str] = typer.Option(
        None, "--fit", metavar="KEY",
        help="Parameter to fit (dotted key, repeatable; at most one per measurement). Default: "
             "drivetrain.gear_efficiency, then motor.losses.iron_fraction, then "
             "auxiliary.power_w, as many as there are measurements.",
    ),
    out: Path = typer.Option(..., "--out", help="The fitted vehicle file (TOML) to write."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Fit a few physical parameters of a vehicle so that it reproduces measured grid energy per
    km on named cycles, and write the fitted vehicle file (it loads anywhere a vehicle file
    does)."""
    from ..errors import InputError
    from ..outputs import check_output_path
    from ..studies.calibrate import calibrate, parse_measurement
    from ..studies.range import CannotDriveError
    from ..vehicle.files import load_vehicle, write_vehicle_file

    target = check_output_path(out, (".toml",), "--out")
    pairs = [parse_measurement(m) for m in measured]
    car = load_vehicle(vehicle)
    try:
        result = calibrate(car, pairs, fit or None)
    except CannotDriveError as exc:  # name the measurement whose cycle the car cannot drive
        from ..cycles import load_cycle

        given = [m for m, (name, _) in zip(measured, pairs, strict=True)
                 if load_cycle(name).name == exc.cycle]
        if given:
            raise InputError(f"--measured {given[0]}: {exc}") from None
        raise
    header = [f"Fitted by tractive calibrate from {vehicle} to "
              + ", ".join(f"{c} = {m:g} Wh/km" for c, m in result.measured_wh_per_km.items())
              + " (grid energy).",
              "Fitted: " + ", ".join(f"{k} = {v:.6g} (was {result.initial[k]:.6g})"
                                     for k, v in result.fitted.items()) + "."]
    written = write_vehicle_file(target, result.vehicle, header)
    summary = {**result.summary, "out": str(written)}
    if json_out:
        emit_json(summary)
    else:
        _print(summary)
    note(f"wrote {written}")


def _print(s: dict) -> None:
    from rich.table import Table

    table = Table(title=f"{s['vehicle']}: calibrated", show_header=True, box=None)
    for col in ("cycle", "measured Wh/km", "before", "fitted", "error"):
        table.add_column(col, justify="left" if col == "cycle" else "right")
    for cycle, m in s["measured_grid_wh_per_km"].items():
        table.add_row(cycle, f"{m:.1f}", f"{s['initial_error_percent'][cycle]:+.2f} %",
                      f"{s['predicted_grid_wh_per_km'][cycle]:.1f}",
                      f"{s['error_percent'][cycle]:+.3f} %")
    console().print(table)
    for key, value in s["fitted"].items():
        bound = " (at its bound)" if key in s["at_bound"] else ""
        console().print(f"{key} = {value:.6g} (was {s['initial'][key]:.6g}){bound}")
