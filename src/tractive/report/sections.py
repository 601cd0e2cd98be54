"""The report's sections, one per study: the vehicle, the tractive effort, acceleration, the
drive cycles, range, range over the weather and performance, each through the same library calls
as the commands (so its numbers are theirs) and drawn with :mod:`.page`."""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..presentation import (
    NO_TERMINAL_SPEED,
    describe_key,
    format_echo,
    format_number,
    scaled,
)
from ..studies.compare import Quantity
from ..studies.performance import performance_mass_note
from ..units import KMH_TO_MPS, MPS_TO_KMH
from ..vehicle.params import Vehicle
from .page import (
    Figure,
    Section,
    overlay,
    quantity_table,
    summary_quantities,
    svg_text,
)

__all__ = [
    "accel_section",
    "cycle_section",
    "effort_section",
    "performance_section",
    "range_section",
    "vehicle_section",
    "weather_section",
]

def _cell(value: Any, digits: int | None = None) -> str:
    return html.escape(format_number(value, digits))


#: Significant digits of a derived vehicle value in the vehicle table (what the file gives is
#: shown as given).
DERIVED_DIGITS = 4


def _significant(value: float, digits: int = DERIVED_DIGITS) -> float:
    if value == 0.0 or not math.isfinite(value):
        return value
    return round(value, digits - 1 - math.floor(math.log10(abs(value))))


class DerivedQuantity(Quantity):
    """A vehicle value the file omits and the resolver derived from what it gives
    (:mod:`tractive.vehicle.derive`): rounded to :data:`DERIVED_DIGITS` significant digits and
    marked as derived."""

    def text(self) -> str:
        return f"{format_echo(self.value)} (derived)"


def _vehicle_quantities(car: Vehicle, sources: Mapping[str, str] | None = None
                        ) -> list[Quantity]:
    """The vehicle's parameters as table rows; with *sources* (the resolver's, dotted key →
    file/derived/default) the derived ones rounded and marked."""
    rows: list[Quantity] = [Quantity("name", car.name)]
    sources = sources or {}

    def walk(prefix: str, node: dict[str, Any]) -> None:
        for key, value in node.items():
            dotted = prefix + key
            if isinstance(value, dict):
                walk(f"{dotted}.", value)
            elif value is None:
                continue
            elif isinstance(value, tuple | list):
                text = (", ".join(format_echo(v) for v in value)
                        if not value or not isinstance(value[0], tuple | list)
                        else f"table {len(value)}×{len(value[0])}")
                rows.append(Quantity(f"{describe_key(dotted, False)[0]} ({dotted})", text))
            else:
                label = f"{describe_key(dotted, convert=False)[0]} ({dotted})"
                if sources.get(dotted) != "derived":
                    rows.append(Quantity(label, value, echo=True))
                elif isinstance(value, bool) or not isinstance(value, int | float):
                    rows.append(Quantity(label, f"{format_number(value)} (derived)"))
                else:
                    rows.append(DerivedQuantity(label, _significant(float(value)), echo=True))

    walk("", {k: v for k, v in car.to_dict().items() if k != "name"})
    rows.append(Quantity("equivalent mass m_eq [kg] (derived)", car.equivalent_mass_kg, 1))
    return rows


def vehicle_section(cars: Sequence[Vehicle],
                    sources: Sequence[Mapping[str, str] | None] | None = None) -> Section:
    """The vehicles' parameters; *sources*, one per car (None for a car given as a Vehicle),
    says which values the file gave and which were derived from them."""
    sources = list(sources) if sources is not None else [None] * len(cars)
    per_car = [_vehicle_quantities(c, src) for c, src in zip(cars, sources, strict=True)]
    if len(cars) > 1:   # align the rows: a parameter one vehicle file has and another lacks
        labels: list[str] = []
        for qs in per_car:
            labels += [q.label for q in qs if q.label not in labels]
        per_car = [[next((q for q in qs if q.label == lab), Quantity(lab, None)) for lab in labels]
                   for qs in per_car]
    return Section(
        "The vehicle" if len(cars) == 1 else "The vehicles",
        "Every parameter with its unit and, in brackets, its key in the vehicle file "
        "(docs/vehicle-file.md), as given. A value marked derived is one the file leaves out "
        "and tractive derives from what it gives (tractive vehicles --show lists each value's "
        f"source), shown to {DERIVED_DIGITS} significant digits. The equivalent mass is "
        "m + (J_wheels + G²·J_M/η_g)/r², the lecture's m + J/r².",
        tables=[("Parameters", quantity_table([c.name for c in cars], per_car))],
    )


def effort_section(cars: Sequence[Vehicle], data: list[dict[str, Any]]) -> Section:
    from ..studies.effort import lecture_study, tractive_effort

    coasted = [c.name for c in cars if c.road_load is not None]
    names = [c.name for c in cars]
    speeds = np.array([50.0, 100.0]) * KMH_TO_MPS
    per_car = []
    for car in cars:
        e = tractive_effort(car, speeds, 0.0)
        qs = []
        for i, kmh in enumerate((50, 100)):
            qs += [Quantity(f"P_RR at {kmh} km/h [kW]", e.power_w(e.force_rolling_n)[i] / 1e3, 3),
                   Quantity(f"P_AD at {kmh} km/h [kW]", e.power_w(e.force_aero_n)[i] / 1e3, 3),
                   Quantity(f"P_TE at {kmh} km/h, level [kW]",
                            e.power_w(e.force_total_n)[i] / 1e3, 3)]
        per_car.append(qs)
    tables = [("Power of each term at steady speed on level road", quantity_table(names, per_car))]
    figures = []
    if len(cars) == 1 and not coasted:
        car = cars[0]
        study = lecture_study(car)
        data[0]["effort_study"] = study.summary
        captions = {
            "aero_wind": ("Aerodynamic drag power with and without a 10 km/h headwind",
                          "P_AD = ½ρC_DA(v + v_wind)|v + v_wind|·v against speed (lecture 12, "
                          "\"Tractive Effort – Simulation\", first figure)."),
            "aero_cd": ("Aerodynamic drag power for C_D = 0.26 and 0.4",
                        "P_AD = ½ρC_DAv³ for two drag coefficients (lecture 12, second figure)."),
            "power_grade_0deg": ("Power of each term on the flat",
                                 "P_G = mg sin θ·v, P_RR = μ_rr mg cos θ·v, P_AD and their sum "
                                 "P_TE at θ = 0° (lecture 12, third figure)."),
            "power_grade_plus3deg": ("Power of each term on a 3° climb",
                                     "The same terms at θ = +3°: the grade term dominates "
                                     "(lecture 12, fourth figure)."),
            "power_grade_minus3deg": ("Power of each term on a 3° descent",
                                      "At θ = −3° P_TE is negative: the power that could be "
                                      "regenerated, largest in magnitude near 87 km/h for the "
                                      "lecture's car (lecture 12, fifth figure)."),
        }
        figures = [
            Figure(f"effort_{name}", *captions[name],
                   svg_text(lambda ax, name=name: study.plot(name, ax=ax)))
            for name in study.FIGURES
        ]
        rows = [("quantity", "speed [km/h]", "the lecture says", "formulas give [kW]")]
        rows += [(html.escape(q.quantity), _cell(q.speed_kmh, 1), html.escape(q.lecture_words),
                  _cell(q.computed_kw, 3)) for q in study.quoted]
        tables.append(("The values the lecture quotes", rows))
    elif len(cars) > 1:
        grid = np.linspace(0.0, 120.0, 121) * KMH_TO_MPS

        def one(axes, i, car) -> None:
            for a, deg in zip(axes, (0.0, 3.0), strict=True):
                e = tractive_effort(car, grid, math.radians(deg))
                a.plot(grid * MPS_TO_KMH, e.power_w(e.force_total_n) / 1e3, color=f"C{i}",
                       label=car.name)
                a.set(xlabel="Speed [km/h]", ylabel="P_TE [kW]")
                a.set_title(f"Road-load power, θ = {deg:g}°", fontsize=9)

        figures = [Figure("effort_compare", "Road-load power of each vehicle",
                          "P_TE = P_RR + P_G + P_AD against speed at steady speed, on the flat "
                          "and on a 3° climb (lecture 12's terms).",
                          overlay(one, cars, (9.0, 3.6), (1, 2)))]
    intro = ("F_TE = F_RR + F_G + F_AD + F_LA + F_AA; at steady speed the acceleration terms "
             "vanish and P = F·v for each term.")
    if coasted:
        intro += (" " + ", ".join(coasted) + " given by coastdown coefficients, which replace "
                  "C_D and μ_rr: F_RR and F_AD are then the road load's a + b·v and c·v² parts, "
                  "and the lecture's C_D study does not apply.")
    return Section("Tractive effort against speed (the lecture's study)", intro, tables=tables,
                   figures=figures)


def accel_section(cars: Sequence[Vehicle], data: list[dict[str, Any]],
                   top_speeds: Sequence[float | None]) -> Section:
    from ..studies.dynamics import accelerate

    runs, notes = [], []
    for car, d, top in zip(cars, data, top_speeds, strict=True):
        try:
            run = accelerate(car)
        except InputError as exc:
            d["accel"] = {"error": str(exc)}
            notes.append(f"{html.escape(car.name)}: not possible ({html.escape(str(exc))}).")
            runs.append(None)
            continue
        d["accel"] = run.summary
        runs.append(run)
        v_t = run.summary["terminal_speed_mps"] * MPS_TO_KMH
        if not math.isfinite(v_t):
            notes.append(f"{html.escape(car.name)}: terminal speed v_T: {NO_TERMINAL_SPEED}; "
                         "the motor's power and speed limits end the climb of the real car "
                         "(Performance).")
        elif top is not None and v_t > top:
            notes.append(
                f"{html.escape(car.name)}: the terminal speed v_T = {v_t:.1f} km/h is above the "
                f"top speed of {top:.1f} km/h (Performance) with no contradiction: v_T is where "
                "this constant torque would balance rolling resistance and drag if the motor "
                "could hold it at any speed, while the motor's power and speed limits end the "
                "climb of the real car much earlier.")
    keys = ("motor_torque_nm", "tractive_force_n", "equivalent_mass_kg", "k1_per_m", "k2_mps2",
            "terminal_speed_kmh", "time_to_target_s", "distance_to_target_m", "peak_power_w",
            "average_power_w", "energy_wheel_j", "energy_motor_j")
    shown = [r for r in runs if r is not None]
    figures = []
    if len(cars) == 1 and shown:
        run = shown[0]
        figures.append(Figure(
            "accel_constant_torque", "Speed, distance and power under constant motor torque",
            "v(t) = v_T·tanh(K1·v_T·t), s(t) = ln(cosh(K1·v_T·t))/K1 and P_TE(t) = F_TE·v(t), "
            "with K1 = ½ρC_DA/m_eq and K2 = (G·η_g·T_M/r − μ_rr·mg·cos θ − mg·sin θ)/m_eq "
            "(lecture 12, \"Dynamic Equation\"); the target speed is marked.",
            svg_text(lambda axes: run.plot(ax=axes), size=(7.5, 7.0), subplots=(3, 1))))
    elif len(shown) > 1:
        def one(axes, i, run) -> None:
            if run is None:
                return
            f = run.to_dataframe()
            axes[0].plot(f["time_s"], f["speed_kmh"], color=f"C{i}", label=run.vehicle.name)
            axes[0].set(xlabel="Time [s]", ylabel="Speed [km/h]")
            axes[1].plot(f["time_s"], f["tractive_power_w"] / 1e3, color=f"C{i}",
                         label=run.vehicle.name)
            axes[1].set(xlabel="Time [s]", ylabel="P_TE [kW]")

        figures.append(Figure("accel_compare", "Constant-torque runs to 100 km/h",
                              "v(t) = v_T·tanh(K1·v_T·t) and P_TE(t) for each vehicle with its "
                              "largest constant torque up to 100 km/h.",
                              overlay(one, runs, (9.0, 3.6), (1, 2))))
    per_car = [summary_quantities(r.summary, keys) if r is not None else
               [Quantity(describe_key(k)[0], None) for k in keys] for r in runs]
    v_t_label = describe_key("terminal_speed_kmh")[0]
    per_car = [[Quantity(q.label, NO_TERMINAL_SPEED) if q.label == v_t_label and isinstance(
                q.value, float) and math.isinf(q.value) else q for q in qs] for qs in per_car]
    intro = ("From rest to 100 km/h with the largest constant torque the motor's envelope, the "
             "battery's power and the tyres' grip allow all the way (the default of tractive "
             "accel). ΔE_TE = t_f·P_avg at the wheels, "
             "ΔE_M = ΔE_TE/η_g at the motor shaft.")
    return Section(
        "The dynamic equation under constant motor torque",
        intro + "".join(f"</p><p>{n}" for n in notes),
        tables=[("Closed-form results", quantity_table([c.name for c in cars], per_car))],
        figures=figures,
    )


#: The rows of the cycle tables: summary key, digits (in the unit describe_key shows).
_CYCLE_KEYS: tuple[tuple[str, int | None], ...] = (
    ("distance_m", 0), ("trace_met", None), ("energy_wheel_positive_j", 3),
    ("energy_wheel_negative_j", 3), ("energy_rolling_j", 3), ("energy_aero_j", 3),
    ("energy_grade_j", 3), ("energy_inertia_j", 3), ("loss_gear_j", 3), ("loss_motor_j", 3),
    ("loss_battery_j", 3), ("loss_brakes_j", 3), ("energy_aux_j", 3), ("regen_recovered_j", 3),
    ("energy_battery_j", 3), ("energy_grid_j", 3), ("consumption_battery_wh_per_km", 1),
    ("consumption_grid_wh_per_km", 1), ("soc_end", 4),
)

_CYCLE_LABELS = {
    "distance_m": "distance [m]", "energy_wheel_positive_j": "wheel energy, positive [kWh]",
    "energy_wheel_negative_j": "wheel energy, negative (braking) [kWh]",
    "energy_rolling_j": "rolling resistance [kWh]", "energy_aero_j": "aerodynamic drag [kWh]",
    "energy_grade_j": "grade m·g·Δh [kWh]", "energy_inertia_j": "inertia, net [kWh]",
    "loss_gear_j": "gear loss [kWh]", "loss_motor_j": "motor and inverter loss [kWh]",
    "loss_battery_j": "battery loss [kWh]", "loss_brakes_j": "friction brakes [kWh]",
    "energy_aux_j": "auxiliary load [kWh]",
    "consumption_battery_wh_per_km": "consumption, battery [Wh/km]",
    "consumption_grid_wh_per_km": "consumption, grid [Wh/km]", "soc_end": "SOC at the end",
    "trace_met": "trace met",
}


def _cycle_quantities(summary: dict[str, Any]) -> list[Quantity]:
    out = []
    for key, digits in _CYCLE_KEYS:
        label = _CYCLE_LABELS.get(key) or describe_key(key)[0]
        out.append(Quantity(label, scaled(key, summary[key]), digits))
    return out


def cycle_section(cars: Sequence[Vehicle], cycles: Sequence[str], data: list[dict[str, Any]]
                   ) -> Section:
    from ..engine.forward import simulate_forward
    from ..engine.plotting import energy_terms_kwh

    results = [{name: simulate_forward(car, name) for name in cycles} for car in cars]
    for d, per in zip(data, results, strict=True):
        d["cycles"] = {name: {**r.summary, "model": "forward"} for name, r in per.items()}
    caption = ("A driver model follows the cycle within the car's limits (forward simulation); "
               "at each step F_TE = F_RR + F_G + F_AD + m_eq·dv/dt (lecture 12's terms), then "
               "gear, motor losses, regeneration within its limits, auxiliary load and the "
               "battery (OCV + R). The drive limit is the most force the wheels can give (motor "
               "envelope, battery power, traction). Bars: the energy of each resistive term "
               "(blue) and each loss (orange), one after the other, adding up to the battery's "
               "net energy (grey) [kWh].")
    figures, tables = [], []
    names = [c.name for c in cars]
    if len(cars) == 1:
        per = results[0]
        for name, result in per.items():
            figures.append(Figure(
                f"cycle_{name}", f"{name}: speed, force, power and SOC, and where the energy went",
                caption, svg_text(lambda ax, r=result: r.plot(ax=ax), size=(10.0, 6.6),
                              subplots=(2, 2), layout=False)))
        qs = {name: _cycle_quantities(r.summary) for name, r in per.items()}
        rows: list[tuple[str, ...]] = [("quantity", *cycles)]
        for i, q in enumerate(qs[cycles[0]]):
            rows.append((html.escape(q.label), *(html.escape(qs[c][i].text()) for c in cycles)))
        tables.append(("Energy over each cycle", rows))
    else:
        for name in cycles:
            tables.append((f"Energy over {name}",
                           quantity_table(names, [_cycle_quantities(per[name].summary)
                                          for per in results])))
            runs = [per[name] for per in results]

            def draw(axes, runs=runs) -> None:
                for i, r in enumerate(runs):
                    s = r.series
                    axes[0].plot(s["time_s"], s["speed_mps"] * MPS_TO_KMH, lw=0.8,
                                 color=f"C{i}", label=r.vehicle.name)
                    axes[1].plot(s["time_s"], 100 * s["soc"], lw=0.9, color=f"C{i}",
                                 label=r.vehicle.name)
                axes[0].set(xlabel="Time [s]", ylabel="Speed driven [km/h]")
                axes[1].set(xlabel="Time [s]", ylabel="State of charge [%]")
                for a in axes[:2]:
                    a.grid(True, alpha=0.3)
                    a.legend(fontsize=7, frameon=False)
                # one stacked bar per vehicle: its terms and losses, end to end
                ax = axes[2]
                for i, r in enumerate(runs):
                    left = 0.0
                    for j, (label, value, resistive) in enumerate(energy_terms_kwh(r.summary)):
                        ax.barh(i, value, left=left, color=f"C{j}",
                                edgecolor="white", lw=0.5, label=label if i == 0 else None,
                                hatch="" if resistive else "//")
                        left += value
                    ax.plot([left, left], [i - 0.4, i + 0.4], color="k", lw=1.2)
                    ax.text(left, i, f" {left:.3f} kWh", va="center", fontsize=7)
                ax.set_yticks(range(len(runs)), [r.vehicle.name for r in runs], fontsize=7)
                ax.set_xlabel("Energy [kWh] (black tick: the battery's net energy)")
                ax.legend(fontsize=6, frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0))
                ax.set_xlim(0, 1.15 * ax.get_xlim()[1])
                ax.grid(True, axis="x", alpha=0.3)

            figures.append(Figure(
                f"cycle_{name}_compare", f"{name}: the vehicles side by side",
                "Speed driven and SOC of each vehicle, and one stacked bar per vehicle: its "
                "resistive terms (plain) and losses (hatched) end to end, adding up to its "
                "battery's net energy (the black tick) [kWh]. " + caption.split(". ")[0] + ".",
                svg_text(draw, size=(9.0, 7.0 + 0.3 * len(runs)), subplots=(3, 1))))
    return Section(
        "Drive cycles: variable tractive effort",
        "The lecture ends by announcing variable tractive effort over driving cycles: here the "
        "vehicle follows " + ", ".join(cycles) + " (tractive cycle --cycle NAME --json gives the "
        "same numbers, in J and m).",
        tables=tables,
        figures=figures,
    )


def range_section(cars: Sequence[Vehicle], data: list[dict[str, Any]]) -> Section:
    from ..studies.range import range_summary, vehicle_range

    all_results, per_car = [], []
    for car, d in zip(cars, data, strict=True):
        results = vehicle_range(car, ("epa", "wltp", "repeat"), "udds")
        s = range_summary(car, results)
        d["range"] = s
        all_results.append(results)
        keys = [k for k in s if k.startswith(("range_", "consumption_", "fuel_economy_"))]
        per_car.append(summary_quantities(s, keys))
    names = [c.name for c in cars]
    captions = {
        "epa": "EPA two-cycle: unadjusted UDDS and HWFET consumption, their 55/45 combination "
               "and the label's 0.7 adjustment, range on the usable energy "
               "(40 CFR 600; docs/range-and-road-load.md).",
        "wltp": "WLTP: the WLTC class 3b cycle's consumption and the range on the usable energy.",
        "repeat": "UDDS repeated until the battery's usable window is spent, with "
                  "SOC-dependent voltage and losses: the SOC trace against distance."}
    if len(cars) == 1:
        figures = [Figure(f"range_{name}", f"Range: {name}", captions[name],
                          svg_text(lambda ax, r=res: r.plot(ax=ax), size=(7.5, 3.4)))
                   for name, res in all_results[0].items()]
    else:
        def draw(axes) -> None:
            kinds = [("EPA label", "range_epa_label_km"), ("WLTP", "range_wltp_km"),
                     ("UDDS repeated", "range_repeat_km")]
            width = 0.8 / len(cars)
            for i, d in enumerate(data):
                x = np.arange(len(kinds)) + (i - (len(cars) - 1) / 2) * width
                vals = [d["range"][k] for _, k in kinds]
                axes[0].bar(x, vals, width, color=f"C{i}", label=cars[i].name)
                rep = all_results[i]["repeat"].to_dataframe()
                axes[1].plot(rep["distance_m"] / 1000, 100 * rep["soc"], color=f"C{i}",
                             label=cars[i].name)
            axes[0].set_xticks(range(len(kinds)), [k for k, _ in kinds])
            axes[0].set_ylabel("Range [km]")
            axes[1].set(xlabel="Distance [km]", ylabel="State of charge [%]",
                        title="UDDS repeated to soc_min")
            for a in axes:
                a.grid(True, alpha=0.3)
                a.legend(fontsize=7, frameon=False)

        figures = [Figure("range_compare", "Range of each vehicle",
                          captions["epa"] + " " + captions["repeat"],
                          svg_text(draw, size=(9.0, 3.6), subplots=(1, 2)))]
    return Section(
        "Range",
        "Range = usable battery energy / consumption, by the EPA two-cycle method, by WLTP, and "
        "by driving a cycle over and over until the window is spent (tractive range gives the "
        "same numbers).",
        tables=[("Consumption and range", quantity_table(names, per_car))],
        figures=figures,
    )


#: The outside temperatures of the report's steady-cruise study [°C] (a mild day, a freezing one).
CRUISE_TEMPERATURES_C = (20.0, 0.0)


def weather_section(cars: Sequence[Vehicle], data: list[dict[str, Any]],
                    keep_density: Sequence[bool] | None = None) -> Section:
    """Range against the outside temperature, climate control off and on
    (:func:`tractive.studies.range.ambient_range`, as ``tractive range --method ambient``), and
    the best steady speed on a mild and a freezing day with the cabin heated
    (:func:`tractive.studies.range.cruise_range`, as ``tractive range --method cruise
    --ambient-c T --hvac on``).

    *keep_density*, one flag per car: keep the car's air density at every temperature rather
    than the ideal-gas law's, as the commands do for a vehicle file that gives it
    (:func:`tractive.studies.sweep.grid.file_gives_density`); all False by default (a
    :class:`Vehicle` object: nothing says where its density came from)."""
    from ..physics.climate import with_climate
    from ..studies.range import ambient_range, cruise_range

    keeps = list(keep_density) if keep_density is not None else [False] * len(cars)
    studies = []
    cruises = []
    for car, d, keep in zip(cars, data, keeps, strict=True):
        study = ambient_range(car, "udds", keep_density=keep)
        d["range_ambient"] = study.summary
        studies.append(study)
        runs = [cruise_range(with_climate(car, t, True, keep_density=keep))
                for t in CRUISE_TEMPERATURES_C]
        d["range_cruise"] = [r.summary for r in runs]
        cruises.append(runs)
    temps = studies[0].summary["ambient_temperatures_c"]
    names = [c.name for c in cars]
    per_car = []
    for st in studies:
        s = st.summary
        rows = [Quantity(f"range at {t:+.0f} °C, HVAC off / on [km]",
                         f"{off:.0f} / {on:.0f}")
                for t, off, on in zip(temps, s["range_ambient_hvac_off_km"],
                                      s["range_ambient_hvac_on_km"], strict=True)]
        rows.append(Quantity("standard test (23 °C, no HVAC) [km]",
                             f"{s['range_ambient_reference_km']:.0f}"))
        per_car.append(rows)
    for rows, runs in zip(per_car, cruises, strict=True):
        for run in runs:
            c = run.summary
            rows.append(Quantity(
                f"best steady speed at {c['cruise_ambient_temperature_c']:+.0f} °C, HVAC on "
                "[km/h] (range [km])",
                f"{c['cruise_best_speed_kmh']:.0f} ({c['range_cruise_best_km']:.0f})"))
    caption = ("The repeat range on UDDS from a soak at each outside temperature: the air's "
               "density (by the ideal-gas law, unless the vehicle file gives it: then the file's, "
               "as tractive range keeps it), the battery's resistance, usable window and cold "
               "regeneration "
               "(climate control off), and the cabin's heating or air conditioning to its set "
               "point (on); docs/vehicle-file.md, docs/validation.md.")
    if len(cars) == 1:
        figure = Figure("range_ambient", "Range against the outside temperature", caption,
                        svg_text(lambda ax: studies[0].plot(ax=ax), size=(7.5, 3.8)))
    else:
        def draw(ax) -> None:
            for i, st in enumerate(studies):
                s = st.summary
                ax.plot(temps, s["range_ambient_hvac_off_km"], "o-", color=f"C{i}",
                        label=f"{cars[i].name}, HVAC off")
                ax.plot(temps, s["range_ambient_hvac_on_km"], "s--", color=f"C{i}",
                        label=f"{cars[i].name}, HVAC on")
            ax.set(xlabel="Outside temperature [°C]", ylabel="Range [km]")
            ax.set_ylim(bottom=0.0)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, frameon=False)

        figure = Figure("range_ambient_compare", "Range against the outside temperature",
                        caption, svg_text(draw, size=(7.5, 4.0)))
    def draw_cruise(ax) -> None:
        for i, runs in enumerate(cruises):
            for run, style in zip(runs, ("-", "--"), strict=True):
                c = run.summary
                label = f"{c['cruise_ambient_temperature_c']:+.0f} °C"
                if len(cars) > 1:
                    label = f"{cars[i].name}, {label}"
                ax.plot(c["cruise_speeds_kmh"], c["range_cruise_km"], style, color=f"C{i}",
                        label=label)
                ax.plot([c["cruise_best_speed_kmh"]], [c["range_cruise_best_km"]], "*",
                        ms=10, color=f"C{i}")
        ax.set(xlabel="Steady speed [km/h]", ylabel="Range [km]")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, frameon=False)

    cruise = Figure("range_cruise", "Range at a steady speed, cabin heated (★ the best speed)",
                    "An hour at each steady speed with the climate control on and the cabin at "
                    "its set point, on a mild and a freezing day (the air's density as in the "
                    "study above): the drag grows with the speed, the heater's hourly load is "
                    "spread over more kilometres, so the best speed rises in the cold "
                    "(docs/validation.md compares it with fleet data).",
                    svg_text(draw_cruise, size=(7.5, 3.8)))
    return Section(
        "Range in the cold and the heat",
        "How far the car goes from a soak at each outside temperature, with the climate control "
        "off and on (tractive range --method ambient gives the same numbers), and at a steady "
        "speed on a mild and a freezing day with the cabin heated (tractive range --method "
        "cruise --ambient-c T --hvac on gives the same numbers).",
        tables=[("Range against the outside temperature", quantity_table(names, per_car))],
        figures=[figure, cruise],
    )


def performance_section(cars: Sequence[Vehicle], data: list[dict[str, Any]], results
                         ) -> Section:
    per_car = []
    for d, result in zip(data, results, strict=True):
        if isinstance(result, InputError):
            d["performance"] = {"error": str(result)}
            per_car.append(None)
            continue
        d["performance"] = result.summary
        qs = summary_quantities(result.summary)
        if result.summary["traction_limited_up_to_kmh"] == 0.0:   # never the binding bound
            qs = [Quantity(q.label, "not traction-limited") if q.label.startswith(
                "traction-limited") else q for q in qs]
        per_car.append(qs)
    ok = [i for i, q in enumerate(per_car) if q is not None]
    if not ok:
        return Section("Performance", "Not possible: " + "; ".join(
            html.escape(d["performance"]["error"]) for d in data))
    template = per_car[ok[0]]
    per_car = [q if q is not None else [Quantity(t.label, None) for t in template]
               for q in per_car]
    caption = ("Left: the most force the wheels can give against speed — the motor's envelope "
               "T_max(ω) = min(T_peak, P_peak/ω) through the gear, F = G·η_g·T_max/r, bounded by "
               "the tires' traction limit μ·N_driven with weight transfer — and the road's "
               "resistance F_RR + F_G + F_AD at several grades; where they cross is the top "
               "speed on that grade. Right: full throttle from rest along that bound, "
               "integrating the dynamic equation dv/dt = (F − F_RR − F_G − F_AD)/m_eq "
               "(lecture 12).")
    if len(cars) == 1:
        result = results[0]
        figures = [Figure("performance", "The tractive-effort diagram and the full-throttle run",
                          caption, svg_text(lambda axes: result.plot(ax=axes), size=(11.0, 4.4),
                                        subplots=(1, 2), layout=False))]
    else:
        def one(axes, i, result) -> None:
            if isinstance(result, InputError):
                return
            d = result.diagram()
            name = result.vehicle.name
            axes[0].plot(d["speed_kmh"], d["force_max_n"] / 1e3, color=f"C{i}", label=name)
            axes[0].plot(d["speed_kmh"], d["resistance_0_percent_n"] / 1e3, color=f"C{i}",
                         ls=":", lw=0.8)
            axes[0].set(xlabel="Speed [km/h]", ylabel="Force [kN]",
                        title="Most force at the wheels; dotted: level-road resistance")
            axes[1].plot(result.run.time_s, result.run.speed_mps * MPS_TO_KMH, color=f"C{i}",
                         label=name)
            axes[1].set(xlabel="Time [s]", ylabel="Speed [km/h]", title="Full throttle from rest")

        figures = [Figure("performance_compare", "Tractive-effort diagrams and full-throttle runs",
                          caption, overlay(one, results, (11.0, 4.4), (1, 2)))]
    masses = "; ".join(f"{html.escape(c.name)}: {html.escape(performance_mass_note(r.summary))}"
                       for c, r in zip(cars, results, strict=True)
                       if not isinstance(r, InputError))
    return Section(
        "Performance",
        "Acceleration, top speed and gradeability from the motor's envelope and the traction "
        "limit, on level ground in still air (tractive performance gives the same numbers). "
        f"Mass of the runs: {masses}.",
        tables=[("Performance", quantity_table([c.name for c in cars], per_car))],
        figures=figures,
    )
