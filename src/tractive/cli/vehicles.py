"""``tractive vehicles``: list the built-in presets, or show one vehicle's every parameter."""

from __future__ import annotations

import typer

from ._app import JSON_HELP, app, console, emit_json


@app.command("vehicles")
def vehicles_command(
    show: str = typer.Option(
        None, "--show", metavar="NAME|FILE",
        help="Show every resolved parameter of this preset or vehicle file, with its source: "
             "file (given), derived (from what the file gives) or default.",
    ),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """List the built-in vehicle presets (use a name with --vehicle), or --show one vehicle."""
    from ..vehicle.files import load_vehicle, preset_names

    if show is not None:
        _show(show, json_out)
        return
    rows = []
    for name in preset_names():
        v = load_vehicle(name)
        row = {"preset": name, "name": v.name}
        for key, value in _listed(v).items():
            row[key] = value
        # the flat names of earlier versions, kept for scripts that read them (CHANGELOG)
        for old, key in LEGACY_KEYS.items():
            row[old] = row[key]
        rows.append(row)
    if json_out:
        emit_json({"vehicles": rows})
        return
    from ..presentation import format_echo
    from ._app import table as new_table

    table = new_table("Vehicle presets (--vehicle NAME)")
    table.add_column("preset\n  name", min_width=21, overflow="fold")
    for header in ("mass\n[kg]", "C_D", "A\n[m²]", "μ_rr", "motor\n[kW]", "battery\n[kWh]"):
        table.add_column(header, justify="right", no_wrap=True)
    for r in rows:
        table.add_row(
            f"{r['preset']}\n  {r['name']}", f"{r['mass_kg']:.0f}",
            format_echo(r["body.drag_coefficient"]), f"{r['body.frontal_area_m2']:.2f}",
            f"{r['tires.rolling_resistance_coefficient']:.4f}",
            f"{r['motor.peak_power_w'] / 1000:.0f}",
            format_echo(r["battery.usable_energy_kwh"]),
        )
    console().print(table)


def _show(source: str, json_out: bool) -> None:
    from ..vehicle.files import resolve_vehicle

    resolved = resolve_vehicle(source, option="--show")
    params = resolved.parameters()
    if json_out:
        emit_json({"name": resolved.vehicle.name, "parameters": params})
        return
    from rich.table import Table

    table = Table(title=f"{resolved.vehicle.name} ({source}): every parameter and its source")
    for col in ("parameter", "value", "source"):
        table.add_column(col, justify="right" if col == "value" else "left")
    for key, entry in params.items():
        table.add_row(key, _text(entry["value"]), entry["source"])
    console().print(table)
    if resolved.derived:
        console().print(f"derived from what the file gives: {', '.join(resolved.derived)} "
                        "(docs/vehicle-file.md, 'Derived values', gives the rules)")


def _text(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        if len(value) > 6 or (value and isinstance(value[0], list)):
            return f"({len(value)} values)"
        return ", ".join(_text(v) for v in value)
    if isinstance(value, dict):
        return "(table)"
    return str(value)


#: The listing's parameters, by the vehicle file's dotted keys.
LISTED_KEYS = ("mass_kg", "body.drag_coefficient", "body.frontal_area_m2",
               "tires.rolling_resistance_coefficient", "motor.peak_power_w",
               "motor.peak_torque_nm", "drivetrain.gear_ratio", "battery.usable_energy_kwh")

#: Old flat JSON key → the dotted key that replaced it (both are in the JSON).
LEGACY_KEYS = {"drag_coefficient": "body.drag_coefficient",
               "frontal_area_m2": "body.frontal_area_m2",
               "rolling_resistance_coefficient": "tires.rolling_resistance_coefficient",
               "motor_peak_power_w": "motor.peak_power_w",
               "usable_energy_kwh": "battery.usable_energy_kwh"}


def _listed(vehicle) -> dict[str, float]:
    out = {}
    for key in LISTED_KEYS:
        node = vehicle
        for part in key.split("."):
            node = getattr(node, part)
        out[key] = node
    return out
