"""The report's sizing section: the targets, the sized powertrain, what binds, the trade-offs.

A separate builder (:func:`sizing_section`) that :mod:`.build` calls. It runs
the same library calls as ``tractive size`` and ``tractive tradeoff``, so its numbers are theirs.
"""

from __future__ import annotations

import html
from typing import Any

from ..errors import InputError
from ..vehicle.params import Vehicle
from .page import Figure, Section, number_cell, svg_text

__all__ = ["own_targets", "sizing_section"]

#: Designs per trade-off study in the report (few: the report stays quick).
REPORT_DESIGNS = 4


def own_targets(car: Vehicle, data: dict[str, Any] | None = None):
    """The car's own figures as targets: its 0–100 km/h time, top speed and WLTP range.

    Sizing a car to its own figures is a round trip: it shows which figure fixes which part, and
    how far the car's motor and battery are from the least that gives those figures. The
    report's own performance and range numbers (``data``) are used when it has them.
    """
    from ..studies.performance import performance
    from ..studies.range import wltp_range
    from ..studies.sizing import SizingTargets

    data = data or {}
    perf = data.get("performance")
    if not (isinstance(perf, dict) and "top_speed_kmh" in perf):
        perf = performance(car).summary
    rng = data.get("range")
    wltp = rng.get("range_wltp_km") if isinstance(rng, dict) else None
    if wltp is None:
        wltp = wltp_range(car).summary["range_wltp_km"]
    return SizingTargets(accel_0_100_s=perf["time_0_100_kmh_s"],
                         top_speed_kmh=perf["top_speed_kmh"], range_km=wltp, range_cycle="wltp")


def sizing_section(car: Vehicle, data: dict[str, Any], targets=None, *,
                   studies: bool = True, rtol: float = 1e-3):
    """The report section: sizing *car* (as the base) to *targets* (default: its own figures,
    :func:`own_targets`), and the battery, motor and gear trade-offs around it.

    Fills ``data["sizing"]`` (the ``tractive size --json`` object) and
    ``data["tradeoff_<study>"]`` (the ``tractive tradeoff STUDY --json`` objects).
    """
    from ..studies.sizing import size_powertrain
    from ..studies.tradeoff import battery_study, default_values, gear_study, motor_study

    tables: list[tuple[str, list[tuple[str, ...]]]] = []
    figures: list[Figure] = []
    notes = []
    try:
        goal = own_targets(car, data) if targets is None else targets
        result = size_powertrain(car, goal, rtol=rtol)
    except InputError as exc:   # said, and the trade-offs below still run
        data["sizing"] = {"error": str(exc)}
        notes.append(f"Not possible for this vehicle: {html.escape(str(exc))}")
    else:
        data["sizing"] = result.summary
        tables, figure = _sized_tables(result)
        figures.append(figure)
    if studies:
        runs = (
            ("battery", lambda: battery_study(car, default_values(car, "energy", REPORT_DESIGNS),
                                              acceleration=False),
             "Battery size against range, mass and consumption (WLTC class 3b): the battery's "
             "mass grows with its energy, so the range grows less than the energy."),
            ("motor", lambda: motor_study(car, default_values(car, "power", REPORT_DESIGNS)),
             "Motor power (torque following at the base speed) against the 0–100 km/h time and "
             "the consumption on WLTC class 3b."),
            ("gear", lambda: gear_study(car, default_values(car, "gear", REPORT_DESIGNS)),
             "Gear ratio against the launch (0–100 km/h, steepest start grade), the top speed "
             "(the motor's speed limit) and the consumption on WLTC class 3b."),
        )
        for kind, run, caption in runs:
            try:    # a design the study cannot run (a cycle it cannot drive): said, not fatal
                study = run()
            except InputError as exc:
                data[f"tradeoff_{kind}"] = {"error": str(exc)}
                notes.append(f"Trade-off {kind}: not possible: {html.escape(str(exc))}")
                continue
            data[f"tradeoff_{kind}"] = study.summary
            n = len(study.panels)
            figures.append(Figure(f"tradeoff_{kind}", f"Trade-off: {kind}", caption,
                                  svg_text(lambda axes, st=study: st.plot(ax=axes),
                                           size=(3.2 * n + 1.0, 3.4), subplots=(1, n),
                                           layout=False)))
    intro = ("The smallest motor, gear and battery for the targets (tractive size), starting "
             "from this vehicle's body, tyres and motor technology")
    intro += (": here its own 0–100 km/h time, top speed and WLTP range, a round trip that "
              "shows which figure fixes which part." if targets is None else ".")
    if notes and data["sizing"].get("error"):
        intro = notes.pop(0)
    intro += "".join(f"</p><p>{n}" for n in notes)
    return Section("Sizing", intro, tables=tables, figures=figures)


def _sized_tables(result) -> tuple[list[tuple[str, list[tuple[str, ...]]]], Figure]:
    """The targets and sized-powertrain tables and the figure of a sizing *result*."""
    s = result.summary
    base = result.base
    target_rows = [("target", "required", "achieved", "margin", "limited by", "binds")]
    target_rows += [(html.escape(r["label"]), f"{number_cell(r['required'])} {r['unit']}",
                     f"{number_cell(r['achieved'])} {r['unit']}", f"{r['margin_percent']:+.3f} %",
                     html.escape(r["limited_by"]), "yes" if r["binds"] else "")
                    for r in s["targets"]]
    b = s["binding"]
    parts = [("part", "sized", "base vehicle", "fixed by"),
             ("motor peak power", f"{s['motor_peak_power_kw']:.2f} kW",
              f"{base.motor.peak_power_w / 1000:.2f} kW", html.escape(b["motor_peak_power"])),
             ("motor peak torque", f"{s['motor_peak_torque_nm']:.1f} N·m",
              f"{base.motor.peak_torque_nm:.1f} N·m", html.escape(b["motor_peak_torque"])),
             ("gear ratio", f"{s['gear_ratio']:.4g}", f"{base.drivetrain.gear_ratio:.4g}",
              html.escape(b["gear_ratio"])),
             ("usable battery energy", f"{s['usable_energy_kwh']:.2f} kWh",
              f"{base.battery.usable_energy_kwh:.2f} kWh", html.escape(b["battery"])),
             ("mass", f"{s['mass_kg']:.1f} kg", f"{base.mass_kg:.1f} kg",
              f"battery at {s['battery_mass_per_usable_kwh_kg']:.3g} kg per usable kWh "
              f"({s['pack_specific_energy_wh_per_kg']:g} Wh/kg pack)")]
    figure = Figure(
        "sizing", "The sized car against its targets",
        "Left: the sized car's most force at the wheels (motor envelope through the gear, the "
        "battery, the tyres' traction limit) against the resistance on the target grades, with "
        "the top-speed target. Right: each target's achieved value as a share of the required "
        "one; red bars bind (100 %: just met).",
        svg_text(lambda axes: result.plot(ax=axes), size=(11.0, 4.4), subplots=(1, 2),
                 layout=False))
    return [("Targets", target_rows), ("Sized powertrain", parts)], figure
