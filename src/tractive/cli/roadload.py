"""``tractive roadload``: coastdown coefficients — convert units, estimate μ_rr and C_D·A,
simulate a coastdown, fit a, b, c to a measured one."""

from __future__ import annotations

from pathlib import Path

import typer

from ..outputs import figure_writer
from ..units import LECTURE_AIR_DENSITY_KG_PER_M3, LECTURE_GRAVITY_MPS2
from ._app import JSON_HELP, VEHICLE_HELP, app, console, emit_json, named_as_typed, note
from ._road_load import ROAD_LOAD_SI_HELP, ROAD_LOAD_US_HELP, vehicle_with_road_load

roadload_app = typer.Typer(
    name="roadload",
    help="Coastdown coefficients F = a + b·v + c·v²: convert, estimate μ_rr and C_D·A, simulate "
    "a coastdown, fit a measured one.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
app.add_typer(roadload_app, name="roadload")

UNITS_HELP = ("Units of the three values, comma-separated (force: N, kN, lbf, kgf; speed: m/s, "
              "km/h, mph; e.g. 'lbf,lbf/mph,lbf/mph^2' or 'N,N/(km/h),N/(km/h)^2').")


#: estimate_resistance's arguments and the options of `roadload estimate` that give them.
ESTIMATE_OPTIONS = {"mass_kg": "--mass-kg", "frontal_area_m2": "--frontal-area-m2",
                    "air_density_kg_per_m3": "--air-density", "gravity_mps2": "--gravity"}


def _three(text: str, option: str, units: str):
    from ..errors import InputError
    from ..studies.roadload import parse_coefficients

    names = [u.strip() for u in units.split(",")]
    if len(names) != 3:
        raise InputError(f"--units {units!r}: expected three units, for a, b and c")
    return parse_coefficients(text, option, names)


def _all_units(rl) -> dict:
    from ..studies.roadload import coefficient_from_si

    out = {"a_n": rl.a_n, "b_n_per_mps": rl.b_n_per_mps, "c_n_per_mps2": rl.c_n_per_mps2}
    for suffix, units in (("lbf", ("lbf", "lbf/mph", "lbf/mph^2")),
                          ("kmh", ("N", "N/(km/h)", "N/(km/h)^2"))):
        vals = [float(coefficient_from_si(v, u, i)) for i, (v, u) in
                enumerate(zip((rl.a_n, rl.b_n_per_mps, rl.c_n_per_mps2), units, strict=True))]
        if suffix == "lbf":
            out.update(a_lbf=vals[0], b_lbf_per_mph=vals[1], c_lbf_per_mph2=vals[2])
        else:
            out.update(f0_n=vals[0], f1_n_per_kmh=vals[1], f2_n_per_kmh2=vals[2])
    return out


def _print_table(title: str, rows: list[tuple[str, str]]) -> None:
    from rich.table import Table

    table = Table(title=title, show_header=False, box=None)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for row in rows:
        table.add_row(*row)
    console().print(table)


@roadload_app.command("convert")
def convert_command(
    values: str = typer.Argument(
        ..., help="Three coefficients A,B,C in --units (a ≥ 0 and c > 0: a physical road load)."
    ),
    units: str = typer.Option("lbf,lbf/mph,lbf/mph^2", "--units", help=UNITS_HELP),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Convert coefficients to SI, EPA US units and the km/h units of UNECE GTR 15 (f0, f1, f2)."""
    rl = _three(values, "coefficients", units)
    out = _all_units(rl)
    if json_out:
        emit_json(out)
        return
    _print_table("Road load F = a + b·v + c·v²", [
        ("SI", f"a = {out['a_n']:.6g} N, b = {out['b_n_per_mps']:.6g} N/(m/s), "
               f"c = {out['c_n_per_mps2']:.6g} N/(m/s)²"),
        ("EPA (US)", f"A = {out['a_lbf']:.6g} lbf, B = {out['b_lbf_per_mph']:.6g} lbf/mph, "
                     f"C = {out['c_lbf_per_mph2']:.6g} lbf/mph²"),
        ("GTR 15 (km/h)", f"f0 = {out['f0_n']:.6g} N, f1 = {out['f1_n_per_kmh']:.6g} N/(km/h), "
                          f"f2 = {out['f2_n_per_kmh2']:.6g} N/(km/h)²"),
    ])


@roadload_app.command("estimate")
def estimate_command(
    values: str = typer.Argument(..., help="Three coefficients A,B,C in --units."),
    mass_kg: float = typer.Option(..., "--mass-kg", help="Test mass [kg]."),
    units: str = typer.Option("lbf,lbf/mph,lbf/mph^2", "--units", help=UNITS_HELP),
    frontal_area_m2: float = typer.Option(None, "--frontal-area-m2", help="A [m²], for C_D."),
    air_density: float = typer.Option(LECTURE_AIR_DENSITY_KG_PER_M3, "--air-density",
                                      help="ρ of the coastdown [kg/m³]."),
    gravity: float = typer.Option(LECTURE_GRAVITY_MPS2, "--gravity", help="g [m/s²]."),
    clamp: bool = typer.Option(
        False, "--clamp", help="Clamp a negative a or c to 0 with a warning instead of failing."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
) -> None:
    """Estimate μ_rr = a/(m g) and C_D·A = 2c/ρ from coastdown coefficients."""
    from ..errors import InputError
    from ..studies.roadload import coefficient_to_si, estimate_resistance

    names = [u.strip() for u in units.split(",")]
    parts = [p.strip() for p in values.split(",")]
    if len(names) != 3 or len(parts) != 3:
        raise InputError(f"coefficients {values!r} in --units {units!r}: expected three of each")
    try:
        raw = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"coefficients {values!r}: expected three numbers") from None
    si = tuple(float(coefficient_to_si(v, u, i)) for i, (v, u) in
               enumerate(zip(raw, names, strict=True)))
    try:
        est = estimate_resistance(si, mass_kg, gravity_mps2=gravity,
                                  air_density_kg_per_m3=air_density,
                                  frontal_area_m2=frontal_area_m2, clamp=clamp)
    except InputError as exc:  # name the options, not the function's arguments
        raise named_as_typed(exc, ESTIMATE_OPTIONS) from None
    if json_out:
        emit_json(est.summary)
        return
    rows = [("μ_rr", f"{est.rolling_resistance_coefficient:.5f}"),
            ("C_D·A", f"{est.drag_area_m2:.4f} m²")]
    if est.drag_coefficient is not None:
        rows.append(("C_D", f"{est.drag_coefficient:.4f}"))
    rows.append(("b·v / F at 80 km/h", f"{100 * est.linear_share_at_reference:.1f} %"))
    _print_table("Resistance from coastdown coefficients", rows)
    for warning in est.warnings:
        note(f"warning: {warning}")


@roadload_app.command("coastdown")
def coastdown_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    road_load_us: str = typer.Option(None, "--road-load-us", help=ROAD_LOAD_US_HELP),
    road_load_si: str = typer.Option(None, "--road-load", help=ROAD_LOAD_SI_HELP),
    from_kmh: float = typer.Option(115.0, "--from-kmh", help="Initial speed [km/h]."),
    to_kmh: float = typer.Option(15.0, "--to-kmh", help="Final speed [km/h] (0: to a stop)."),
    step_s: float = typer.Option(0.1, "--step-s", help="Sampling interval [s]."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    csv: Path = typer.Option(None, "--csv", help="Write the speed–time curve to a CSV file."),
    plot: Path = typer.Option(None, "--plot", help="Plot the curve to a PNG or SVG file."),
) -> None:
    """Simulate a coastdown (zero motor torque): the speed–time curve a test track records."""
    import math

    from ..errors import InputError, require
    from ..outputs import check_output_path, write_all
    from ..studies.roadload import coastdown_curve
    from ..units import KMH_TO_MPS

    require(math.isfinite(from_kmh) and 0.0 < from_kmh <= 1000.0, "--from-kmh", from_kmh,
            "a speed above 0 and at most 1000 km/h")
    require(math.isfinite(to_kmh) and 0.0 <= to_kmh < from_kmh, "--to-kmh", to_kmh,
            f"a speed from 0 to below --from-kmh ({from_kmh:g} km/h)")
    require(math.isfinite(step_s) and 0.0 < step_s <= 60.0, "--step-s", step_s,
            "an interval above 0 and at most 60 s")
    if csv is not None:
        check_output_path(csv, (".csv",), "--csv")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    car = vehicle_with_road_load(vehicle, road_load_us, road_load_si)
    try:
        curve = coastdown_curve(car, from_kmh * KMH_TO_MPS, final_mps=to_kmh * KMH_TO_MPS,
                                time_step_s=step_s)
    except InputError as exc:  # name the flags the user typed
        text = str(exc)
        for name, flag in (("time_step_s = ", "--step-s = "), ("final_mps = ", "--to-kmh: ")):
            if text.startswith(name):
                raise InputError(flag + text.removeprefix(name)) from None
        raise
    outputs = []
    if csv is not None:
        outputs.append((csv, lambda p: curve.to_dataframe().to_csv(p, index=False)))
    if plot is not None:
        outputs.append((plot, _plot(curve)))
    written = write_all(outputs)
    if json_out:
        emit_json({**curve.summary, "time_s_series": curve.time_s,
                   "speed_mps_series": curve.speed_mps})
    else:
        s = curve.summary
        _print_table(f"Coastdown of {car.name}", [
            ("from → to", f"{s['initial_speed_kmh']:.1f} → {s['final_speed_kmh']:.1f} km/h"),
            ("time", f"{s['time_s']:.2f} s"), ("distance", f"{s['distance_m']:.1f} m"),
            ("decelerating mass", f"{s['equivalent_mass_kg']:.1f} kg")])
    for path in written:
        note(f"wrote {path}")


@roadload_app.command("fit")
def fit_command(
    file: Path = typer.Argument(..., help="CSV with time_s and speed_mps, speed_kmh or speed_mph."),
    mass_kg: float = typer.Option(
        ..., "--mass-kg", help="Decelerating mass [kg]: test mass plus rotating inertia as mass."),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    plot: Path = typer.Option(None, "--plot", help="Plot measured and fitted curves (PNG/SVG)."),
) -> None:
    """Fit a, b, c to a measured coastdown (least squares on the closed-form solution)."""
    from ..outputs import check_output_path, write_all
    from ..studies.roadload import fit_coastdown_csv

    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    fit = fit_coastdown_csv(file, mass_kg)
    written = write_all([(plot, _plot(fit))] if plot is not None else [])
    if json_out:
        emit_json(fit.summary)
    else:
        s = fit.summary
        _print_table(f"Coastdown fit of {file}", [
            ("SI", f"a = {s['a_n']:.6g} N, b = {s['b_n_per_mps']:.6g} N/(m/s), "
                   f"c = {s['c_n_per_mps2']:.6g} N/(m/s)²"),
            ("EPA (US)", f"A = {s['a_lbf']:.6g} lbf, B = {s['b_lbf_per_mph']:.6g} lbf/mph, "
                         f"C = {s['c_lbf_per_mph2']:.6g} lbf/mph²"),
            ("RMS speed error", f"{s['rms_speed_error_mps']:.4g} m/s over {s['samples']} samples"),
        ])
    for warning in fit.warnings:
        note(f"warning: {warning}")
    for path in written:
        note(f"wrote {path}")


def _plot(obj):
    return figure_writer(lambda ax: obj.plot(ax=ax), (8, 4))
