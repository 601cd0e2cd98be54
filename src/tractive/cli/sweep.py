"""``tractive sweep``: a grid of vehicle variants over one or more drive cycles."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import typer

from ..outputs import figure_writer
from ._app import AMBIENT_HELP, HVAC_HELP, JSON_HELP, VEHICLE_HELP, app, emit_json, in_weather, note

VARY_HELP = (
    "KEY=START:STOP:COUNT (COUNT values, ends included) or KEY=V1,V2,... in the key's SI unit; "
    "repeat for a cartesian product. KEY: a dotted vehicle parameter (mass_kg, "
    "body.drag_coefficient, drivetrain.gear_ratio, ...)."
)


@app.command("sweep")
def sweep_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    vary: list[str] = typer.Option(..., "--vary", help=VARY_HELP),
    cycle: list[str] = typer.Option(["udds"], "--cycle", help="Cycle name or CSV; repeatable."),
    out: Path = typer.Option(None, "--out", help="Write the table to FILE.csv or FILE.parquet."),
    plot: Path = typer.Option(None, "--plot", help="Write a heat map (PNG or SVG)."),
    x: str = typer.Option(None, "--x", help="Heat map: the parameter along x (default: 1st)."),
    y: str = typer.Option(None, "--y", help="Heat map: the parameter along y (default: 2nd)."),
    value: str = typer.Option(
        "consumption_battery_wh_per_km", "--value", help="Heat map: the column shown."
    ),
    chunk_size: int = typer.Option(4096, "--chunk-size", help="Vehicles per chunk."),
    scheduler: str = typer.Option(
        None, "--scheduler", help="Run the chunks on this Dask scheduler (tcp://host:port)."
    ),
    max_memory_mb: float = typer.Option(
        None, "--max-memory-mb",
        help="Memory for what the sweep keeps, 8 bytes per vehicle-cycle [MB] (default: half "
        "the free).",
    ),
    ambient_c: float = typer.Option(None, "--ambient-c", help=AMBIENT_HELP),
    hvac: str = typer.Option(None, "--hvac", help=HVAC_HELP),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Simulate every combination of the varied parameters over the cycles."""
    from ..engine.summary import SUMMARY_KEYS
    from ..errors import InputError
    from ..outputs import check_output_path, write_all
    from ..studies.sweep.grid import density_in_file
    from ..studies.sweep.run import parse_vary, stream_sweep

    # everything about the outputs is checked before the simulation, which may take a while
    keys = [parse_vary(v)[0] for v in vary]
    if out is not None:
        check_output_path(out, (".csv", ".parquet"), "--out")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
        x = x or (keys[0] if keys else None)
        y = y or (keys[1] if len(keys) > 1 else None)
        if x is None or y is None:
            raise InputError("--plot: a heat map needs two varied parameters (--vary twice)")
        for name, opt in ((x, "--x"), (y, "--y")):
            if name not in keys:
                raise InputError(f"{opt} {name!r}: not a varied parameter; expected one of "
                                 f"{', '.join(keys)}")
        if x == y:
            raise InputError(f"--x and --y are both {x!r}: expected two different parameters")
        columns = [*keys, *SUMMARY_KEYS[1:]]
        if value not in columns:
            raise InputError(f"--value {value!r}: unknown column; expected one of "
                             f"{', '.join(columns)}")
        if out is not None and out.resolve() == plot.resolve():
            raise InputError(f"--out and --plot: both {str(out)!r}; expected two files")
    elif x is not None or y is not None:
        raise InputError(f"{'--x' if x is not None else '--y'}: only used with --plot (the heat "
                         "map's axes)")
    if max_memory_mb is not None and not (math.isfinite(max_memory_mb) and max_memory_mb > 0):
        raise InputError(f"--max-memory-mb = {max_memory_mb:g}: expected a positive number")
    if scheduler is not None:
        from ..studies.sweep.distributed import check_scheduler_address

        scheduler = check_scheduler_address(scheduler)
    budget = None if max_memory_mb is None else int(max_memory_mb * 1e6)
    # whether the file gives the air density: decided on the file, before --ambient-c makes it a
    # vehicle object (a varied outside air then moves the density unless the file gave it)
    keep_density = density_in_file(vehicle)
    if ambient_c is not None or hvac is not None:
        from ..vehicle.files import load_vehicle

        vehicle = in_weather(vehicle, load_vehicle(vehicle), ambient_c, hvac)

    # a range's grid as the user meant it (0.28, not linspace's 0.27999999999999997), so that the
    # vehicles, the table and the JSON all carry the numbers as typed
    vary = [_echoed_vary(v) for v in vary]

    # The table goes to --out chunk by chunk as it is computed (never held in memory); the
    # summary and the heat map are accumulated on the way. The sweep runs inside write_all's
    # writer of --out, so that --out and --plot are moved into place together, or neither.
    done: dict = {}

    def run(table_path: Path | None) -> None:
        with _progress() as progress:
            done["result"] = stream_sweep(
                vehicle, vary, cycle, out=table_path,
                heatmaps=[(x, y, value)] if plot is not None else [], chunk_size=chunk_size,
                scheduler=scheduler, max_memory_bytes=budget, progress=progress,
                keep_air_density=keep_density)

    outputs = []
    if out is not None:
        outputs.append((out, run))
    else:
        run(None)
    if plot is not None:
        outputs.append((plot, figure_writer(
            lambda ax: done["result"].plot(ax=ax, x=x, y=y, value=value), (7.5, 5.5))))
    written = write_all(outputs)
    result = done["result"]
    summary = _echo_summary(result.summary)
    if json_out:
        emit_json({**summary, "files": [str(p) for p in written]})
    else:
        _print(summary)
    for key, how in summary.get("derived", {}).items():
        note(f"{key}: {how}")
    for path in written:
        note(f"wrote {path}")


def _echoed_vary(text: str) -> str:
    """``KEY=START:STOP:COUNT`` as the explicit list ``KEY=V1,V2,…`` of its values without
    floating-point artefacts (a list as given is returned unchanged)."""
    from ..presentation import echo
    from ..studies.sweep.run import parse_vary

    key, values = parse_vary(text)
    if ":" not in str(text).partition("=")[2]:
        return text
    return f"{key}=" + ",".join(repr(echo(v)) for v in values)


def _echo_summary(summary: dict) -> dict:
    from ..presentation import echo

    out = dict(summary)
    if "parameter_values" in out:
        out["parameter_values"] = {k: [echo(v) for v in vals]
                                   for k, vals in out["parameter_values"].items()}
    if "per_cycle" in out:
        out["per_cycle"] = {
            name: {**s, "best": {k: echo(v) for k, v in s.get("best", {}).items()}}
            if "best" in s else s for name, s in out["per_cycle"].items()}
    return out


class _progress:
    """A rich progress bar on stderr, shown only for work that takes a while."""

    def __enter__(self):
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        self._bar = Progress(TextColumn("sweep"), BarColumn(), TextColumn("{task.completed:,.0f}"
                             "/{task.total:,.0f} vehicle-cycles"), TimeRemainingColumn(),
                             console=Console(file=sys.stderr), transient=True)
        self._task = None
        self._started = False
        return self

    def __call__(self, done: int, total: int) -> None:
        if not self._started and done < total:
            self._bar.start()
            self._started = True
            self._task = self._bar.add_task("sweep", total=total)
        if self._task is not None:
            self._bar.update(self._task, completed=done)

    def __exit__(self, *exc) -> None:
        if self._started:
            self._bar.stop()


def _print(summary: dict) -> None:
    lines = [f"{summary['vehicle']}: {summary['vehicles']:,} vehicles × "
             f"{len(summary['cycles'])} cycle(s) in {summary['elapsed_s']:.2f} s"]
    for name, s in summary["per_cycle"].items():
        best = ", ".join(f"{k} = {v:g}" for k, v in s["best"].items())
        lines.append(f"  {name}: {s['consumption_battery_wh_per_km_min']:.1f}–"
                     f"{s['consumption_battery_wh_per_km_max']:.1f} Wh/km (median "
                     f"{s['consumption_battery_wh_per_km_median']:.1f}); trace met by "
                     f"{s['trace_met_count']:,}; lowest at {best}")
    sys.stdout.write("\n".join(lines) + "\n")
