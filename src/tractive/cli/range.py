"""``tractive range``: how far a vehicle goes (EPA two-cycle, WLTP, repeated cycle)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from ..outputs import figure_writer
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
    note_derived,
)
from ._road_load import ROAD_LOAD_SI_HELP, ROAD_LOAD_US_HELP, vehicle_with_road_load

METHODS = ("epa", "wltp", "repeat", "ambient", "cruise", "all")


@app.command("range")
def range_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    method: str = typer.Option(
        "all", "--method",
        help="epa (UDDS + HWFET, 55/45, label ×0.7), wltp (WLTC class 3b), repeat (the --cycle "
             "driven until the usable SOC window is spent), ambient (the repeat range at −20 to "
             "40 °C, climate control off and on), cruise (the range at steady speeds of 10 to "
             "130 km/h in the weather of --ambient-c and --hvac, and the speed that goes "
             "furthest) or all (epa, wltp and repeat).",
    ),
    cycle: str = typer.Option("udds", "--cycle", help="Cycle for --method repeat (name or CSV)."),
    road_load_us: str = typer.Option(None, "--road-load-us", help=ROAD_LOAD_US_HELP),
    road_load_si: str = typer.Option(None, "--road-load", help=ROAD_LOAD_SI_HELP),
    ambient_c: float = typer.Option(None, "--ambient-c", help=AMBIENT_HELP),
    hvac: str = typer.Option(None, "--hvac", help=HVAC_HELP),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    csv: Path = typer.Option(None, "--csv", help="Write the repeat method's SOC trace to a CSV."),
    plot: Path = typer.Option(None, "--plot", help="Write the ranges (and SOC trace) to PNG/SVG."),
) -> None:
    """Range on the usable battery energy: EPA two-cycle (unadjusted, combined, label), WLTP, and
    the cycle repeated until the battery's window is spent (with the SOC trace); in the weather
    of --ambient-c and --hvac, or against the outside temperature (--method ambient)."""
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..studies.range import CannotDriveError, range_summary, vehicle_range

    key = method.strip().lower()
    if key not in METHODS:
        raise InputError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    methods = ("epa", "wltp", "repeat") if key == "all" else (key,)
    if key == "ambient" and (ambient_c is not None or hvac is not None):
        raise InputError(f"{'--ambient-c' if ambient_c is not None else '--hvac'}: --method "
                         "ambient sets the temperature and the climate control itself")
    if csv is not None:
        check_output_path(csv, (".csv",), "--csv")
        if "repeat" not in methods:
            raise InputError("--csv: the SOC trace comes from --method repeat (or all)")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    car = in_weather(vehicle, vehicle_with_road_load(vehicle, road_load_us, road_load_si),
                     ambient_c, hvac)
    note_derived(vehicle)
    keep = False
    if key == "ambient":
        from ..studies.sweep.grid import density_in_file

        keep = density_in_file(vehicle)   # a density the vehicle file gives is kept
    try:
        results = vehicle_range(car, methods, cycle, keep_density=keep)
    except CannotDriveError as exc:  # name the flag that gave the cycle the car cannot drive
        from ..cycles import load_cycle

        if {"repeat", "ambient"} & set(methods) and exc.cycle == load_cycle(cycle).name:
            raise InputError(f"--cycle {cycle}: {exc}") from None
        raise

    summary = range_summary(car, results)
    outputs = []
    if csv is not None:
        outputs.append((csv, lambda p: results["repeat"].to_dataframe().to_csv(p, index=False)))
    if plot is not None:
        outputs.append((plot, figure_writer(_draw(results), (8, 3.2 * len(results)),
                                            (len(results), 1))))
    written = write_all(outputs)
    if json_out:
        emit_json(summary)
    else:
        _print(summary)
    for path in written:
        note(f"wrote {path}")


def _draw(results):
    def draw(axes) -> None:
        for ax, res in zip(np.ravel(axes), results.values(), strict=True):
            res.plot(ax=ax)

    return draw


def _print(s: dict) -> None:
    from rich.table import Table

    table = Table(title=f"Range of {s['vehicle']} on {s['usable_energy_kwh']:g} kWh usable",
                  show_header=False, box=None)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = []
    if "range_epa_label_km" in s:
        rows += [
            ("EPA city (UDDS), unadjusted",
             f"{s['consumption_udds_grid_wh_per_km']:.1f} Wh/km grid, "
             f"{s['consumption_udds_battery_wh_per_km']:.1f} battery → "
             f"{s['range_udds_unadjusted_km']:.0f} km"),
            ("EPA highway (HWFET), unadjusted",
             f"{s['consumption_hwfet_grid_wh_per_km']:.1f} Wh/km grid, "
             f"{s['consumption_hwfet_battery_wh_per_km']:.1f} battery → "
             f"{s['range_hwfet_unadjusted_km']:.0f} km"),
            ("EPA combined 55/45, unadjusted",
             f"{s['consumption_epa_combined_grid_wh_per_km']:.1f} Wh/km grid; ranges → "
             f"{s['range_epa_combined_unadjusted_km']:.0f} km"),
            ("EPA label (×0.7)",
             f"{s['range_epa_label_km']:.0f} km ({s['range_epa_label_mi']:.0f} mi), "
             f"{s['consumption_epa_label_grid_kwh_per_100mi']:.1f} kWh/100 mi, "
             f"{s['fuel_economy_epa_label_mpge']:.0f} MPGe "
             f"({s['fuel_economy_udds_label_mpge']:.0f} city, "
             f"{s['fuel_economy_hwfet_label_mpge']:.0f} highway)"),
        ]
    if "range_wltp_km" in s:
        rows.append(("WLTP (WLTC class 3b)",
                     f"{s['consumption_wltp_grid_wh_per_km']:.1f} Wh/km grid, "
                     f"{s['consumption_wltp_battery_wh_per_km']:.1f} battery → "
                     f"{s['range_wltp_km']:.0f} km"))
    if "range_repeat_km" in s:
        diff = s["range_repeat_difference_percent"]
        against = f"; {diff:+.2f} % against the division" if diff == diff else ""
        rows.append((f"{s['repeat_cycle']} repeated to soc_min",
                     f"{s['range_repeat_km']:.0f} km ({s['repeat_cycles_driven']:.1f} cycles"
                     f"{against})"))
    if "range_ambient_hvac_on_km" in s:
        rows.append((f"{s['ambient_cycle']} repeated, from a soak", "HVAC off / on"))
        for t, off, on in zip(s["ambient_temperatures_c"], s["range_ambient_hvac_off_km"],
                              s["range_ambient_hvac_on_km"], strict=True):
            rows.append((f"  at {t:+.0f} °C", f"{off:.0f} km / {on:.0f} km"))
        rows.append(("  standard test (23 °C, no HVAC)",
                     f"{s['range_ambient_reference_km']:.0f} km"))
    if "cruise_best_speed_kmh" in s:
        weather = (f"{s['cruise_ambient_temperature_c']:g} °C, HVAC "
                   f"{'on' if s['cruise_hvac'] else 'off'}")
        rows.append((f"steady cruise ({weather})", "range"))
        for v, r in zip(s["cruise_speeds_kmh"], s["range_cruise_km"], strict=True):
            rows.append((f"  at {v:g} km/h", "cannot hold it" if r != r else f"{r:.0f} km"))
        rows.append(("  best speed", f"{s['cruise_best_speed_kmh']:.1f} km/h → "
                                     f"{s['range_cruise_best_km']:.0f} km "
                                     f"({s['consumption_cruise_best_battery_wh_per_km']:.1f} "
                                     "Wh/km battery)"))
    for key in ("trace_met_udds", "trace_met_hwfet", "trace_met_wltp"):
        if key in s and not s[key]:
            name = key.removeprefix("trace_met_")
            rows.append(("warning", f"the vehicle could not follow {name}"))
    for row in rows:
        table.add_row(*row)
    console().print(table)
