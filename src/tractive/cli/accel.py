"""``tractive accel``: the dynamic equation under constant motor torque (closed form)."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from ..outputs import save_figure
from ..units import MPS_TO_KMH
from ._app import JSON_HELP, VEHICLE_HELP, app, console, emit_json, note

TORQUE_HELP = (
    "Constant motor torque [N·m] at the shaft. Default: the largest constant torque the motor's "
    "envelope allows all the way to the target, min(peak torque, peak power / shaft speed at the "
    "top speed of the run), and the battery's power and the driven tyres' grip at every speed of "
    "the run. Repeat it for a study of several torques."
)
VARY_HELP = (
    "Parameter study over one vehicle parameter: KEY=START:STOP:COUNT (COUNT values, ends "
    "included) or KEY=V1,V2,... KEY is a vehicle-file key such as mass_kg, "
    "body.drag_coefficient (or drag_coefficient, cd), drivetrain.gear_ratio (or gear_ratio)."
)
COMPARED = ("time_to_target_s", "distance_to_target_m", "peak_power_w", "average_power_w",
            "energy_wheel_j", "energy_motor_j")


@app.command("accel")
def accel_command(
    vehicle: str = typer.Option(None, "--vehicle", help=VEHICLE_HELP),
    motor_torque_nm: list[float] = typer.Option(None, "--motor-torque-nm", help=TORQUE_HELP),
    target_kmh: float = typer.Option(100.0, "--target-kmh", help="Target speed [km/h]."),
    initial_kmh: float = typer.Option(0.0, "--initial-kmh", help="Initial speed [km/h]."),
    grade_deg: float = typer.Option(0.0, "--grade-deg", help="Road angle [deg], uphill positive."),
    numeric: bool = typer.Option(
        False, "--numeric",
        help="Also integrate the dynamic equation numerically (solve_ivp) and show both and "
        "their relative difference.",
    ),
    vary: str = typer.Option(None, "--vary", help=VARY_HELP),
    json_out: bool = typer.Option(False, "--json", help=JSON_HELP),
    plot: Path = typer.Option(
        None, "--plot",
        help="Write a PNG or SVG: speed, distance and power against time with the target marked "
        "(for a study: every case's speed, and time, distance and energy against the parameter).",
    ),
) -> None:
    """The dynamic equation under constant motor torque, in closed form (the lecture's K1, K2).

    Time, distance, power and energy from the initial speed to the target speed; any initial
    speed, level or on a grade. Physically impossible runs (a target at or above the terminal
    speed, too little torque to move off, a torque above the motor's envelope) are errors that say
    why.
    """
    from ..errors import InputError, require
    from ..outputs import check_output_path
    from ..physics.forces import grade_angle_from_degrees
    from ..studies.dynamics import accel_study, accelerate
    from ..studies.effort import check_grade_deg
    from ..units import KMH_TO_MPS
    from ..vehicle.files import load_vehicle

    for name, value in (("--target-kmh", target_kmh), ("--initial-kmh", initial_kmh)):
        require(math.isfinite(value) and 0.0 <= value <= 1000.0, name, value,
                "a speed from 0 to 1000 km/h")
    require(target_kmh != initial_kmh, "--target-kmh", target_kmh,
            f"a speed other than --initial-kmh ({initial_kmh:g} km/h)")
    grade = grade_angle_from_degrees(check_grade_deg(grade_deg))
    torques = list(motor_torque_nm or [])
    for t in torques:
        require(math.isfinite(t), "--motor-torque-nm", t, "a finite torque in N·m")
    variation = _parse_vary(vary) if vary is not None else None
    study = variation is not None or len(torques) > 1
    if study and numeric:
        raise InputError("--numeric: compares one run; it cannot be combined with several "
                         "--motor-torque-nm or with --vary")
    if variation is not None and len(torques) > 1:
        raise InputError("--vary: a study varies one thing; give at most one --motor-torque-nm "
                         "with --vary")
    if plot is not None:
        check_output_path(plot, (".png", ".svg"), "--plot")
    car = load_vehicle(vehicle)
    target, initial = target_kmh * KMH_TO_MPS, initial_kmh * KMH_TO_MPS

    if study:
        result = accel_study(
            car,
            motor_torques_nm=None if variation else torques,
            vary=variation,
            motor_torque_nm=torques[0] if (variation and torques) else None,
            target_mps=target, initial_mps=initial, grade_rad=float(grade),
        )
        written = (save_figure(plot, lambda axes: result.plot(ax=axes), (10, 7), (2, 2))
                   if plot is not None else None)
        if json_out:
            emit_json(result.summary)
        else:
            _print_study(result, car.name, target_kmh, initial_kmh, grade_deg)
    else:
        result = accelerate(car, torques[0] if torques else None, target, initial, float(grade))
        num = result.numeric() if numeric else None
        written = (save_figure(plot, lambda axes: result.plot(ax=axes, numeric=num), (7, 8), (3, 1),
                               sharex=True) if plot is not None else None)
        summary = result.summary
        if json_out:
            out = dict(summary)
            if num is not None:
                out["numeric"] = num.summary
                out["relative_difference"] = result.relative_difference(num)
            emit_json(out)
        else:
            _print_run(result, car.name, num)
    if written is not None:
        note(f"wrote {written}")


def _parse_vary(spec: str) -> tuple[str, list[float]]:
    """``KEY=START:STOP:COUNT`` or ``KEY=V1,V2,...`` into (key, values)."""
    import numpy as np

    from ..errors import InputError
    from ..studies.dynamics import resolve_parameter

    expected = "KEY=START:STOP:COUNT or KEY=V1,V2,... (e.g. mass_kg=1200:2000:5)"
    key, sep, rhs = spec.partition("=")
    if not sep or not key.strip() or not rhs.strip():
        raise InputError(f"--vary {spec!r}: expected {expected}")
    parameter = resolve_parameter(key)
    try:
        if ":" in rhs:
            parts = rhs.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, count_text = float(parts[0]), float(parts[1]), parts[2].strip()
            count = int(count_text)
            if str(count) != count_text.lstrip("+"):
                raise ValueError
            if not (math.isfinite(start) and math.isfinite(stop)) or not 2 <= count <= 100:
                raise InputError(f"--vary {spec!r}: expected finite ends and a COUNT from 2 to "
                                 "100")
            values = [float(x) for x in np.linspace(start, stop, count)]
        else:
            values = [float(x) for x in rhs.split(",")]
            if not 1 <= len(values) <= 100 or not all(math.isfinite(v) for v in values):
                raise InputError(f"--vary {spec!r}: expected 1 to 100 finite values")
    except InputError:
        raise
    except ValueError:
        raise InputError(f"--vary {spec!r}: expected {expected}") from None
    return parameter, values


ROWS = (
    ("motor torque T_M", "motor_torque_nm", "N·m", 1.0),
    ("tractive force F_TE", "tractive_force_n", "N", 1.0),
    ("equivalent mass m_eq", "equivalent_mass_kg", "kg", 1.0),
    ("K1", "k1_per_m", "1/m", 1.0),
    ("K2", "k2_mps2", "m/s²", 1.0),
    ("terminal speed v_T", "terminal_speed_mps", "km/h", MPS_TO_KMH),
    ("time to target t_f", "time_to_target_s", "s", 1.0),
    ("distance to target", "distance_to_target_m", "m", 1.0),
    ("terminal power P_T", "terminal_power_w", "kW", 1e-3),
    ("peak power P_TE(pk)", "peak_power_w", "kW", 1e-3),
    ("average power P_TE(avg)", "average_power_w", "kW", 1e-3),
    ("energy at the wheels ΔE_TE", "energy_wheel_j", "kJ", 1e-3),
    ("energy at the motor ΔE_M", "energy_motor_j", "kJ", 1e-3),
)


def _num(x, k: float = 1.0) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    v = x * k
    return f"{v:.4e}" if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e7) else f"{v:,.4f}"


def _print_run(result, name: str, num) -> None:
    from rich.table import Table

    s = result.summary
    title = (f"{name}: constant motor torque, {s['initial_speed_kmh']:.4g} → "
             f"{s['target_speed_kmh']:.4g} km/h at θ = {s['grade_deg']:.4g}° ({s['regime']})")
    caption = ("motor torque: the default, the largest constant torque the envelope, the "
               "battery and the tyres allow to the target" if s["motor_torque_is_default"]
               else None)
    table = Table(title=title, caption=caption)
    table.add_column("quantity")
    table.add_column("unit")
    table.add_column("closed form", justify="right")
    if num is not None:
        table.add_column("numeric", justify="right")
        table.add_column("relative difference", justify="right")
        ns, diff = num.summary, result.relative_difference(num)
    for label, key, unit, k in ROWS:
        row = [label, unit, _num(s[key], k)]
        if num is not None:
            row += ([_num(ns[key], k), f"{diff[key]:.1e}"] if key in COMPARED else ["", ""])
        table.add_row(*row)
    console().print(table)


def _print_study(study, name: str, target_kmh: float, initial_kmh: float, grade_deg: float) -> None:
    from ..presentation import format_echo, format_number
    from ._app import table as new_table

    table = new_table(f"{name}: constant motor torque, {initial_kmh:.4g} → {target_kmh:.4g} km/h "
                      f"at θ = {grade_deg:.4g}°, varying {study.parameter}")
    for col in (study.parameter, "T_M\n[N·m]", "v_T\n[km/h]", "t_f\n[s]", "distance\n[m]",
                "P_TE peak\n[kW]", "ΔE_TE\n[kJ]", "ΔE_M\n[kJ]"):
        table.add_column(col, justify="right", overflow="fold")
    notes = []
    for value, r, err in zip(study.values, study.results, study.errors, strict=True):
        if r is None:
            notes.append(f"[{len(notes) + 1}] {study.parameter} = {format_echo(value)}: {err}")
            table.add_row(format_echo(value), f"— [{len(notes)}]", *[""] * 6)
            continue
        s = r.summary
        cells = [s["motor_torque_nm"], s["terminal_speed_mps"] * MPS_TO_KMH, s["time_to_target_s"],
                 s["distance_to_target_m"], s["peak_power_w"] / 1e3, s["energy_wheel_j"] / 1e3,
                 s["energy_motor_j"] / 1e3]
        table.add_row(format_echo(value), *(format_number(c, d) for c, d in
                                            zip(cells, (1, 1, 2, 1, 1, 1, 1), strict=True)))
    con = console()
    con.print(table)
    for line in notes:
        con.print(line, highlight=False, markup=False)
