"""``tractive cycle``: energy of a vehicle over a drive cycle."""

from __future__ import annotations

from pathlib import Path

import typer

from ..outputs import figure_writer
from ..units import KWH_TO_J
from ._app import (
    AMBIENT_HELP,
    HVAC_HELP,
    JSON_HELP,
    VEHICLE_HELP,
    app,
    console,
    emit_json,
    in_weather,
    note,
)

MODEL_HELP = (
    "forward (default): a driver model follows the cycle within the car's limits (motor "
    "envelope, battery power, traction); energies are of the speed actually driven, trace_met "
    "means the EPA tolerance band (2 mph, 1 s) was kept, and the SAE J2951 drive-quality metrics "
    "are reported. backward: the cycle's speed is imposed (quasi-static); trace_met means no step "
    "was beyond the limits."
)

CYCLE_HELP = (
    "Cycle name (`tractive cycles` lists them; case-insensitive) or a CSV file with time_s and "
    "speed_mps, speed_kmh or speed_mph (optional grade or elevation_m)."
)


@app.command("cycle")
def cycle_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    cycle: str = typer.Option("udds", "--cycle", help=CYCLE_HELP),
    initial_soc: float = typer.Option(
        None, "--initial-soc", help="SOC at the start, 0–1 (default: the battery's)."
    ),
    model: str = typer.Option("forward", "--model", help=MODEL_HELP),
    ambient_c: float = typer.Option(None, "--ambient-c", help=AMBIENT_HELP),
    hvac: str = typer.Option(None, "--hvac", help=HVAC_HELP),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    csv: Path = typer.Option(None, "--csv", help="Write the time series to this CSV file."),
    plot: Path = typer.Option(
        None, "--plot", help="Write speed, power, SOC and the energy breakdown to a PNG or SVG."
    ),
) -> None:
    """Energy of a vehicle over a drive cycle: wheels, every loss, battery and grid.

    By default a driver model drives the car forward (--model forward) so that trace_met says
    whether this car can actually follow the cycle."""
    from ..cycles import load_cycle
    from ..engine.simulate import MODELS, simulate
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..vehicle.files import load_vehicle

    chosen = str(model).strip().lower()
    if chosen not in MODELS:
        raise InputError(f"--model {model!r}: expected forward or backward")
    if csv is not None:
        check_output_path(csv, (".csv",), "--csv")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    car = in_weather(vehicle, load_vehicle(vehicle), ambient_c, hvac)
    cyc = load_cycle(cycle)
    try:
        result = simulate(car, cyc, model=chosen, initial_soc=initial_soc)
    except InputError as exc:  # name the flag the user typed, not the parameter behind it
        if str(exc).startswith("initial_soc"):
            raise InputError("--initial-soc" + str(exc).removeprefix("initial_soc")) from None
        raise
    summary = dict(result.summary)

    outputs = []
    if csv is not None:
        outputs.append((csv, lambda p: _echo_inputs(result.to_dataframe())
                        .to_csv(p, index=False)))
    if plot is not None:
        outputs.append((plot, figure_writer(lambda axes: result.plot(ax=axes), (11, 7), (2, 2))))
    written = write_all(outputs)
    if json_out:
        emit_json(summary)
    else:
        _print_summary(result, summary)
    for path in written:
        note(f"wrote {path}")


#: The time-series columns that repeat the cycle the user gave (not results).
INPUT_COLUMNS = ("time_s", "grade", "speed_target_mps")


def _echo_inputs(frame):
    """The cycle's own columns without float artefacts (15.000000000000002 → 15.0)."""
    import numpy as np

    for col in INPUT_COLUMNS:
        if col in frame.columns:
            values = frame[col].to_numpy(dtype=float)
            nonzero = values != 0.0
            out = values.copy()
            out[nonzero] = [float(f"{v:.12g}") for v in values[nonzero]]
            frame[col] = np.where(nonzero, out, 0.0)
    return frame


def _kwh(energy_j: float) -> str:
    """An energy [J] in kWh with three decimals, never ``-0.000``."""
    from ..presentation import format_number

    return format_number(energy_j / KWH_TO_J, 3)


def _trace_row(s) -> str:
    if s["model"] == "forward":
        if s["trace_met"]:
            text = "yes (within 2 mph / 1 s"
            if s["trace_miss_steps"]:
                text += f"; {s['trace_miss_steps']} steps at a limit"
            return text + ")"
        return (f"no: {s['time_outside_tolerance_s']:.1f} s outside the tolerance band (longest "
                f"{s['longest_excursion_s']:.1f} s), {s['trace_miss_steps']} steps at a limit, "
                f"{s['distance_missed_m']:.0f} m and {s['time_missed_s']:.1f} s behind"
                + (", battery depleted" if s["battery_depleted"] else ""))
    if s["trace_met"]:
        return "yes"
    return (f"no: {s['trace_miss_steps']} steps ({s['trace_miss_time_s']:.0f} s) beyond the "
            f"limits, short by up to {s['max_force_shortfall_n']:.0f} N"
            + (", battery depleted" if s["battery_depleted"] else ""))


def _print_summary(result, s) -> None:
    from rich.table import Table

    from ..studies.range import drive_shortfall

    table = Table(title=f"{result.vehicle.name} on {s['cycle']}", show_header=False, box=None)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("duration", f"{s['duration_s']:.0f} s"),
        ("distance", f"{s['distance_m'] / 1000:.3f} km"),
        ("model", s["model"]),
        ("trace met", _trace_row(s)),
        ("wheel energy, positive / negative",
         f"{_kwh(s['energy_wheel_positive_j'])} / "
         f"{_kwh(s['energy_wheel_negative_j'])} kWh"),
        ("  rolling / aero / grade / inertia",
         f"{_kwh(s['energy_rolling_j'])} / {_kwh(s['energy_aero_j'])} / "
         f"{_kwh(s['energy_grade_j'])} / {_kwh(s['energy_inertia_j'])} kWh"),
        ("losses: gear / motor / battery / brakes",
         f"{_kwh(s['loss_gear_j'])} / {_kwh(s['loss_motor_j'])} / "
         f"{_kwh(s['loss_battery_j'])} / {_kwh(s['loss_brakes_j'])} kWh"),
        ("auxiliary", f"{_kwh(s['energy_aux_j'])} kWh"),
        ("regenerated into the battery", f"{_kwh(s['regen_recovered_j'])} kWh"),
        ("battery energy (net)", f"{_kwh(s['energy_battery_j'])} kWh"),
        ("grid energy (charger losses incl.)", f"{_kwh(s['energy_grid_j'])} kWh"),
        ("consumption, battery", _per_km(s, "consumption_battery_wh_per_km")),
        ("consumption, grid", _per_km(s, "consumption_grid_wh_per_km")),
        ("SOC", f"{100 * s['soc_start']:.1f} % → {100 * s['soc_end']:.1f} %"),
    ]
    if s["model"] == "forward":
        rows.append(("SAE J2951: ER / DR / EER", f"{s['j2951_er_percent']:+.2f} / "
                     f"{s['j2951_dr_percent']:+.2f} / {s['j2951_eer_percent']:+.2f} %"))
        rows.append(("SAE J2951: ASCR / IWR / RMSSE", f"{s['j2951_ascr_percent']:+.2f} / "
                     f"{s['j2951_iwr_percent']:+.2f} % / {s['j2951_rmsse_kmh']:.2f} km/h"))
    for row in rows:
        table.add_row(*row)
    con = console()
    con.print(table)
    shortfall = drive_shortfall(s, float(result.cycle.dt_s.max()) if len(result.cycle) > 1
                                else None)
    if shortfall:  # one plain line, however narrow the terminal
        con.print(shortfall[0].upper() + shortfall[1:] + ".", soft_wrap=True)


def _per_km(s, key: str) -> str:
    """A consumption [Wh/km], or why there is none (the car drove no distance)."""
    import math

    value = s[key]
    if math.isfinite(value):
        return f"{value:.1f} Wh/km"
    return f"none: the car drove {s['distance_m']:.0f} m"
