"""``tractive report``: one self-contained HTML page with every study for a vehicle."""

from __future__ import annotations

from pathlib import Path

import typer

from ._app import (
    JSON_HELP,
    OUT_FOLDER,
    PATH_METAVAR,
    VEHICLE_HELP,
    app,
    emit_json,
    note,
    note_derived,
)


@app.command("report")
def report_command(
    vehicle: list[str] = typer.Option(
        None, "--vehicle",
        help=VEHICLE_HELP + " Repeat it to compare vehicles side by side (a column per vehicle "
        "and the differences from the first, the curves overlaid).",
    ),
    out: Path = typer.Option(..., "--out", parser=OUT_FOLDER,
                             metavar=PATH_METAVAR, help="Folder for report.html and figures/."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Write DIR/report.html: the vehicle, the lecture's studies, drive cycles and more; with
    several --vehicle, the vehicles side by side."""
    from ..report import build_report

    result = build_report(list(vehicle) if vehicle else None, out)
    for spec in vehicle or [None]:
        note_derived(spec)
    if json_out:
        emit_json(result.summary)
    else:
        note(f"wrote {result.html_path} and {len(result.figure_paths)} figures "
             f"in {result.elapsed_s:.1f} s")
