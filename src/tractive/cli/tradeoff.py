"""``tractive tradeoff``: battery, motor and gear trade-off studies, and a Pareto front."""

from __future__ import annotations

from pathlib import Path

import typer

from ..outputs import figure_writer
from ._app import JSON_HELP, VEHICLE_HELP, app, console, emit_json, note

KINDS = ("battery", "motor", "gear", "pareto")
VALUES_HELP = "START:STOP:COUNT (both ends included) or V1,V2,..."


@app.command("tradeoff")
def tradeoff_command(
    study: str = typer.Argument(..., help="battery, motor, gear or pareto."),
    vehicle: str = typer.Option(None, "--vehicle", help="Base " + VEHICLE_HELP),
    energy_kwh: str = typer.Option(
        None, "--energy-kwh",
        help=f"Usable battery energies [kWh], {VALUES_HELP} (battery default: 0.5–2× the base, "
             "7 values); the mass follows."),
    power_kw: str = typer.Option(
        None, "--power-kw",
        help=f"Motor peak powers [kW], {VALUES_HELP} (motor default: 0.5–2× the base, 7 "
             "values); the torque follows (base speed kept)."),
    gear: str = typer.Option(
        None, "--gear", help=f"Gear ratios, {VALUES_HELP} (gear default: 0.6–1.4× the base, 7)."),
    objective: list[str] = typer.Option(
        None, "--objective",
        help="pareto: an objective, twice (time_0_100_kmh_s, top_speed_kmh, "
             "max_start_grade_percent, consumption_battery_wh_per_km, range_km, mass_kg, "
             "usable_energy_kwh, motor_peak_power_kw)."),
    cycle: str = typer.Option("wltc_class3b", "--cycle",
                              help="Cycle of the consumption and the range (name or CSV)."),
    pack_wh_per_kg: float = typer.Option(
        160.0, "--pack-wh-per-kg", help="Pack-level specific energy [Wh/kg] for the mass."),
    scheduler: str = typer.Option(
        None, "--scheduler", help="Run the designs on this Dask scheduler (tcp://host:port)."),
    csv: Path = typer.Option(None, "--csv", help="Write the table (one row per design)."),
    plot: Path = typer.Option(None, "--plot", help="Write the study's figure (PNG or SVG)."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Trade-off studies around a vehicle: battery size against range, mass and consumption;
    motor power against 0–100 km/h and consumption; gear ratio against launch and top speed; or
    the Pareto front of two objectives over a grid of those knobs (the energy side through the
    sweep engine, with Dask when --scheduler is given)."""
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..studies.tradeoff import (
        battery_study,
        default_values,
        gear_study,
        motor_study,
        pareto_study,
        parse_values,
    )
    from ..vehicle.files import load_vehicle

    kind = study.strip().lower()
    if kind not in KINDS:
        raise InputError(f"study {study!r}: expected one of {', '.join(KINDS)}")
    if csv is not None:
        check_output_path(csv, (".csv",), "--csv")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    given = {"energy": energy_kwh, "power": power_kw, "gear": gear}
    flags = {"energy": "--energy-kwh", "power": "--power-kw", "gear": "--gear"}
    if kind != "pareto":
        own = {"battery": "energy", "motor": "power", "gear": "gear"}[kind]
        other = [flags[k] for k, v in given.items() if v is not None and k != own]
        if other:
            raise InputError(f"{other[0]}: the {kind} study varies only {flags[own]} (use "
                             "`tractive tradeoff pareto` to combine knobs)")
        if objective:
            raise InputError(f"--objective: only for the pareto study, not {kind}")
    values = {k: parse_values(v, flags[k]) for k, v in given.items() if v is not None}
    for knob, knob_values in values.items():
        _check_knob(knob, knob_values)
    if scheduler is not None:
        from ..studies.sweep.distributed import check_scheduler_address

        scheduler = check_scheduler_address(scheduler)
    base = load_vehicle(vehicle)
    from ..studies.range import CannotDriveError

    try:
        if kind == "battery":
            result = battery_study(base, values.get("energy") or default_values(base, "energy"),
                                   cycle, pack_specific_energy_wh_per_kg=pack_wh_per_kg,
                                   scheduler=scheduler)
        elif kind == "motor":
            result = motor_study(base, values.get("power") or default_values(base, "power"), cycle,
                                 scheduler=scheduler)
        elif kind == "gear":
            result = gear_study(base, values.get("gear") or default_values(base, "gear"), cycle,
                                scheduler=scheduler)
        else:
            if not objective or len(objective) != 2:
                raise InputError("--objective: the pareto study needs two, e.g. --objective "
                                 "time_0_100_kmh_s --objective range_km")
            if not values:
                values = {"power": default_values(base, "power", 5),
                          "energy": default_values(base, "energy", 5)}
            result = pareto_study(base, objective, powers_kw=values.get("power"),
                                  gear_ratios=values.get("gear"), energies_kwh=values.get("energy"),
                                  cycle=cycle, pack_specific_energy_wh_per_kg=pack_wh_per_kg,
                                  scheduler=scheduler)
    except CannotDriveError as exc:  # name the flag that gave the cycle it cannot drive
        raise InputError(f"--cycle {cycle}: {exc}") from None
    outputs = []
    if csv is not None:
        table = result.table
        outputs.append((csv, lambda p: table.to_csv(p, index=False)))
    if plot is not None:
        n = 1 if kind == "pareto" else len(result.panels)
        size = (7.5, 5.0) if kind == "pareto" else (4.2 * n + 1, 4.0)
        outputs.append((plot, figure_writer(lambda axes: result.plot(ax=axes), size, (1, n))))
    written = write_all(outputs)  # all or nothing
    if json_out:
        emit_json({**result.summary, "files": [str(p) for p in written]})
    else:
        _print(result)
    for path in written:
        note(f"wrote {path}")


#: Each knob: its option, the vehicle field it sets (section class, field), the factor from the
#: option's unit to the field's, and the option's unit.
KNOB_FIELDS = {
    "power": ("--power-kw", "Motor", "peak_power_w", 1000.0, " kW"),
    "energy": ("--energy-kwh", "Battery", "usable_energy_kwh", 1.0, " kWh"),
    "gear": ("--gear", "Drivetrain", "gear_ratio", 1.0, ""),
}


def _check_knob(knob: str, values: list[float]) -> None:
    """Each value of *knob* within the bounds of the vehicle field it sets, in the option's unit
    (``--power-kw 0.001``, not ``motor.peak_power_w = 1``)."""
    from .. import vehicle
    from ..errors import InputError, fmt

    option, cls_name, name, factor, unit = KNOB_FIELDS[knob]
    cls = getattr(vehicle, cls_name)
    checks = {"ge": (float.__ge__, "≥"), "gt": (float.__gt__, ">"), "le": (float.__le__, "≤"),
              "lt": (float.__lt__, "<")}
    for bound in cls.__pydantic_fields__[name].metadata:
        for attr, (ok, sign) in checks.items():
            limit = getattr(bound, attr, None)
            if limit is None:
                continue
            bad = [v for v in values if not ok(float(v) * factor, float(limit))]
            if bad:
                raise InputError(f"{option} = {fmt(float(bad[0]))}: expected values {sign} "
                                 f"{limit / factor:g}{unit}")


def _print(result) -> None:
    from rich.table import Table

    t = result.table
    cols = ["motor_peak_power_kw", "gear_ratio", "usable_energy_kwh", "mass_kg",
            "consumption_battery_wh_per_km", "range_km",
            *[c for c in ("time_0_100_kmh_s", "max_start_grade_percent", "top_speed_kmh")
              if c in t.columns]]
    heads = {"motor_peak_power_kw": "power kW", "gear_ratio": "gear",
             "usable_energy_kwh": "energy kWh", "mass_kg": "mass kg",
             "consumption_battery_wh_per_km": "Wh/km", "range_km": "range km",
             "time_0_100_kmh_s": "0–100 s", "max_start_grade_percent": "start %",
             "top_speed_kmh": "top km/h"}
    title = f"{result.vehicle.name}: {result.kind} study on {result.cycle}"
    table = Table(title=title)
    for c in cols:
        table.add_column(heads[c], justify="right")
    if result.kind == "pareto":
        table.add_column("front")
    for _, row in t.iterrows():
        cells = ["—" if row[c] != row[c] else f"{row[c]:.4g}" for c in cols]
        if not row["trace_met"]:
            cells[cols.index("range_km")] += " (!)"
        if result.kind == "pareto":
            cells.append("●" if row["pareto_optimal"] else "")
        table.add_row(*cells)
    console().print(table)
    if not t["trace_met"].all():
        note("(!): this design cannot follow the cycle (trace_met false)")
