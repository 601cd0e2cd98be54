"""``tractive effort``: tractive force and power against speed (the lecture's study)."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from ..outputs import figure_writer
from ..units import MPS_TO_KMH
from ._app import (
    JSON_HELP,
    OUT_FOLDER,
    PATH_METAVAR,
    VEHICLE_HELP,
    app,
    console,
    emit_json,
    note,
)

STUDIES = ("lecture",)


@app.command("effort")
def effort_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    speed_max_kmh: float = typer.Option(100.0, "--speed-max-kmh", help="Highest speed [km/h]."),
    step_kmh: float = typer.Option(1.0, "--step-kmh", help="Speed step [km/h]."),
    grade_deg: float = typer.Option(0.0, "--grade-deg", help="Road angle [deg], uphill positive."),
    wind_kmh: float = typer.Option(
        None, "--wind-kmh",
        help="Wind [km/h], headwind positive (default: still air, not the vehicle file's wind).",
    ),
    drag_coefficient: float = typer.Option(
        None, "--drag-coefficient", help="C_D, overriding the vehicle's."
    ),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    csv: Path = typer.Option(None, "--csv", help="Write the table to this CSV file."),
    plot: Path = typer.Option(None, "--plot", help="Write the power curves to a PNG or SVG."),
    study: str = typer.Option(
        None, "--study", help="Run a whole study: 'lecture' writes every figure of the lecture."
    ),
    out: Path = typer.Option(None, "--out", parser=OUT_FOLDER,
                             metavar=PATH_METAVAR,
                             help="Folder for --study outputs (created if needed)."),
) -> None:
    """Tractive force and power of each resistive term against speed, 0 to the maximum."""
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..physics.forces import grade_angle_from_degrees
    from ..studies.effort import check_grade_deg, lecture_study, speed_grid, tractive_effort
    from ..units import KMH_TO_MPS
    from ..vehicle.files import load_vehicle

    grid_kmh = speed_grid(speed_max_kmh, step_kmh)
    grade = check_grade_deg(grade_deg)
    if wind_kmh is not None and not abs(wind_kmh) <= 360.0:
        raise InputError(f"--wind-kmh = {wind_kmh}: expected a wind between -360 and 360 km/h")
    if csv is not None:
        check_output_path(csv, (".csv",), "--csv")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    car = load_vehicle(vehicle)
    if drag_coefficient is not None:
        if car.road_load is not None:
            raise InputError(
                f"--drag-coefficient: vehicle {car.name!r} uses [road_load] coefficients, which "
                "replace C_D; remove one or the other"
            )
        try:
            car = car.with_updates({"body.drag_coefficient": drag_coefficient})
        except InputError as exc:  # name the flag the user typed
            message = str(exc).replace("body.drag_coefficient", "--drag-coefficient", 1)
            raise InputError(message) from None

    if study is not None:
        unused = (("--csv", csv is not None), ("--plot", plot is not None),
                  ("--grade-deg", grade_deg != 0.0), ("--wind-kmh", wind_kmh is not None))
        for flag, given in unused:
            if given:
                raise InputError(
                    f"{flag}: not used with --study; the lecture's study sets its own grades and "
                    "winds and writes its figures and CSV files into --out"
                )
        _run_study(study, out, car, speed_max_kmh, step_kmh, json_out, lecture_study)
        return
    if out is not None:
        raise InputError("--out: only used with --study; use --csv or --plot for one curve set")

    wind = 0.0 if wind_kmh is None else wind_kmh * KMH_TO_MPS  # still air, as `performance`
    result = tractive_effort(car, grid_kmh * KMH_TO_MPS, grade_angle_from_degrees(grade), wind,
                             label=car.name)
    outputs = []
    if csv is not None:
        outputs.append((csv, lambda p: result.to_dataframe().to_csv(p, index=False)))
    if plot is not None:
        outputs.append((plot, figure_writer(_draw(result, car.name, grade,
                                                  result.wind_speed_mps))))
    written = write_all(outputs)
    if json_out:
        emit_json(result.summary)
    else:
        _print_table(result, car.name, grade)
    for path in written:
        note(f"wrote {path}")


def _run_study(study, out, car, speed_max_kmh, step_kmh, json_out, lecture_study) -> None:
    from ..errors import InputError

    if study.lower() not in STUDIES:
        raise InputError(f"--study {study!r}: unknown study; expected one of {', '.join(STUDIES)}")
    if out is None:
        raise InputError("--study: needs --out DIR, the folder for the figures and CSV files")
    from ..outputs import check_output_folder, created_folder, write_lecture_study
    from ..studies.effort import LectureStudy

    files = tuple(f"{figure}.png" for figure in LectureStudy.FIGURES)
    check_output_folder(out, "--out", files=(*files, "curves.csv", "quoted_values.csv"))
    result = lecture_study(car, speed_max_kmh, step_kmh)
    with created_folder(out):
        files = write_lecture_study(result, out)
    if json_out:
        emit_json({**result.summary, "files": [str(f) for f in files]})
        return
    from rich.table import Table

    table = Table(title="The lecture's quoted values, from the formulas")
    for col in ("quantity", "speed km/h", "lecture says", "computed kW"):
        table.add_column(col, justify="left" if col in ("quantity", "lecture says") else "right")
    for q in result.quoted:
        table.add_row(q.quantity, f"{q.speed_kmh:.1f}", q.lecture_words, f"{q.computed_kw:.2f}")
    con = console()
    con.print(table)
    for f in files:
        con.print(f"wrote {f}")


def _draw(result, name: str, grade_deg: float, wind_mps: float):
    def draw(ax) -> None:
        result.plot(ax=ax)
        ax.set_title(
            f"{name}: power of each term, θ = {grade_deg:g}°, wind {wind_mps * MPS_TO_KMH:g} km/h",
            fontsize=9,
        )

    return draw


def _print_table(result, name: str, grade_deg: float) -> None:
    from rich.table import Table

    n = len(result.speed_mps)
    stride = 1 if n <= 26 else math.ceil((n - 1) / 20)
    rows = list(range(0, n, stride))
    if rows[-1] != n - 1:
        rows.append(n - 1)
    s = result.summary
    caption = None if stride == 1 else f"every {stride}th of {n} speeds; --csv writes all"
    table = Table(title=f"{name}: tractive effort at θ = {grade_deg:g}°", caption=caption)
    cols = [("speed km/h", "speed_kmh", 1.0), ("F_RR N", "force_rolling_n", 1.0),
            ("F_G N", "force_grade_n", 1.0), ("F_AD N", "force_aero_n", 1.0),
            ("F_TE N", "force_total_n", 1.0), ("P_RR kW", "power_rolling_w", 1e-3),
            ("P_G kW", "power_grade_w", 1e-3), ("P_AD kW", "power_aero_w", 1e-3),
            ("P_TE kW", "power_total_w", 1e-3)]
    for label, _, _ in cols:
        table.add_column(label, justify="right")
    for i in rows:
        table.add_row(*(f"{s[key][i] * k:.1f}" if k == 1.0 else f"{s[key][i] * k:.2f}"
                        for _, key, k in cols))
    console().print(table)

