r"""Trade-off studies around a vehicle: battery, motor and gear, and a Pareto front.

Each study varies one design knob of :func:`tractive.studies.sizing.design_vehicle` — the usable
battery energy (its mass following it, :func:`tractive.studies.sizing.battery_mass_per_usable_kwh`),
the motor's rating (peak power, its base speed kept so the torque follows), or the gear ratio — and
reports, per design, what it does to the car:

- **battery** (:func:`battery_study`): range, mass and consumption on a cycle (and the 0–100 km/h
  time the extra mass costs);
- **motor** (:func:`motor_study`): the 0–100 km/h time and the consumption;
- **gear** (:func:`gear_study`): the launch (0–100 km/h time, steepest start grade, force at
  standstill) and the top speed, and the consumption;
- **pareto** (:func:`pareto_study`): a grid of the knobs, and the designs that are best in two
  objectives chosen by the user (none better in one without being worse in the other).

The energy side runs through :func:`tractive.studies.sweep.run.sweep` — the same compiled engine,
chunks and Dask scale-out (``scheduler``) as ``tractive sweep``. A design couples parameters (power
with torque, energy with mass and the battery's power limits), and a sweep grid is their cartesian
product, so the sweep evaluates the product of the coupled values and the study keeps the rows on
the coupling line (N² vehicle-cycles for N designs with two coupled keys: at the engine's cost per
vehicle-cycle, less than one full-throttle run). Range is the division R = E_usable/c_battery on
the cycle (``tractive range --method wltp`` on WLTC class 3b). The performance side
(0–100 km/h, top speed, start grade) runs :mod:`tractive.studies.performance` per design, on the
same Dask scheduler when one is given.

Every result has ``.summary``, ``.to_dataframe()`` and ``.plot(ax=None)``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, fmt
from ..outputs.result import Result, figure_axes
from ..units import KMH_TO_MPS, MPS_TO_KMH
from ..vehicle.files import load_vehicle
from ..vehicle.params import Vehicle
from .sizing import PACK_SPECIFIC_ENERGY_WH_PER_KG, design_vehicle

__all__ = [
    "OBJECTIVES",
    "TradeoffResult",
    "battery_study",
    "default_values",
    "gear_study",
    "motor_study",
    "pareto_front",
    "pareto_study",
    "parse_values",
]

#: Objectives of a Pareto study: column → (True if larger is better, label with unit).
OBJECTIVES: dict[str, tuple[bool, str]] = {
    "time_0_100_kmh_s": (False, "0–100 km/h [s]"),
    "top_speed_kmh": (True, "top speed [km/h]"),
    "max_start_grade_percent": (True, "steepest start grade [%]"),
    "consumption_battery_wh_per_km": (False, "consumption (battery) [Wh/km]"),
    "range_km": (True, "range [km]"),
    "mass_kg": (False, "mass [kg]"),
    "usable_energy_kwh": (False, "usable energy [kWh]"),
    "motor_peak_power_kw": (False, "motor peak power [kW]"),
}

#: The performance columns, and the ones only the sweep gives.
_PERFORMANCE = ("time_0_100_kmh_s", "top_speed_kmh", "max_start_grade_percent",
                "force_at_standstill_n")
_V100 = 100.0 * KMH_TO_MPS


# --- the designs -------------------------------------------------------------------------------


def _values(values: Sequence[float] | np.ndarray, name: str, lo: float, hi: float) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or arr.size < 1:
        raise InputError(f"{name}: expected at least one value")
    if arr.size > 200:
        raise InputError(f"{name}: {arr.size} values; expected at most 200 per knob")
    bad = [x for x in arr if not (math.isfinite(x) and lo < x <= hi)]
    if bad:
        raise InputError(f"{name} = {fmt(float(bad[0]))}: expected values in ({lo:g}, {hi:g}]")
    return arr


def _design(base: Vehicle, power_w: float | None, gear: float | None, energy: float | None,
            e_pack: float) -> Vehicle:
    return design_vehicle(base, power_w=power_w, gear_ratio=gear, energy_kwh=energy,
                          pack_specific_energy_wh_per_kg=e_pack)


def _design_columns(base: Vehicle, cars: Sequence[Vehicle]) -> dict[str, np.ndarray]:
    """Every parameter a design changes, as dotted keys (what the sweep varies): whatever
    :func:`~tractive.studies.sizing.design_vehicle` scales with the design (the battery's
    resistance with its energy, the curb mass with the mass, …), not a list that can miss one."""
    from ..engine.packing import scalar_values

    ref = scalar_values(base)
    rows = [scalar_values(c) for c in cars]
    cols = {k: np.array([r[k] for r in rows]) for k in ref}
    return {k: v for k, v in cols.items()
            if not np.array_equal(v, np.full(v.shape, ref[k]), equal_nan=True)}


def _sweep_designs(base: Vehicle, cars: Sequence[Vehicle], cycle: str,
                   scheduler: str | None) -> Any:
    """The sweep's summary row of each design on *cycle* (a DataFrame in design order)."""
    import pandas as pd

    from .sweep.run import sweep

    cols = _design_columns(base, cars)
    if not cols:  # every design is the base itself
        cols = {"mass_kg": np.array([base.mass_kg] * len(cars))}
    vary = {k: np.unique(v) for k, v in cols.items()}
    table = sweep(base, vary, cycle, scheduler=scheduler).table
    want = pd.DataFrame(cols)
    want["design"] = np.arange(len(cars))
    rows = want.merge(table, on=list(cols), how="left", validate="many_to_one")
    rows = rows.sort_values("design").reset_index(drop=True)
    if rows["distance_m"].isna().any():  # pragma: no cover - exact floats
        raise InputError("a design was not found in its sweep")
    # a design that covers (almost) none of the cycle has no consumption or range: refused,
    # naming it (its consumption would be NaN, and its range none)
    from ..cycles import load_cycle
    from .range import check_drives, drives

    cyc = load_cycle(cycle)
    longest = float(cyc.dt_s.max()) if len(cyc) > 1 else None
    for i, row in enumerate(rows.to_dict(orient="records")):
        if not drives(row, longest):
            design = ", ".join(f"{k} = {fmt(float(v[i]))}" for k, v in cols.items())
            check_drives(row, base.name, cyc, context=f"(design {i + 1} of {len(cars)}: {design})")
    return rows


def _performance_row(car: Vehicle, columns: tuple[str, ...]) -> dict[str, float | None]:
    """The performance of one design (a pure function: what a Dask worker runs)."""
    from .performance import drive_force_limits, full_throttle, max_start_grade, top_speed

    out: dict[str, float | None] = {}
    if "time_0_100_kmh_s" in columns:
        run = full_throttle(car, target_mps=_V100, n_points=2)
        out["time_0_100_kmh_s"] = run.duration_s if run.ended_by == "target speed" else None
    if "top_speed_kmh" in columns:
        out["top_speed_kmh"] = top_speed(car)[0] * MPS_TO_KMH
    if "max_start_grade_percent" in columns:
        out["max_start_grade_percent"] = 100.0 * math.tan(max_start_grade(car)[0])
    if "force_at_standstill_n" in columns:
        out["force_at_standstill_n"] = float(drive_force_limits(car, 0.0).max_n)
    return out


def _performance_rows(cars: Sequence[Vehicle], columns: tuple[str, ...],
                      scheduler: str | None) -> list[dict[str, float | None]]:
    if not columns:
        return [{} for _ in cars]
    if scheduler is None:
        return [_performance_row(c, columns) for c in cars]
    from .sweep.distributed import connect

    with connect(scheduler) as client:
        futures = client.map(_performance_row, list(cars), [columns] * len(cars), pure=False)
        return client.gather(futures)


def _evaluate(kind: str, base: Vehicle, cars: list[Vehicle], cycle: str,
              performance_columns: tuple[str, ...], scheduler: str | None) -> Any:
    """One row per design: its parameters, the sweep's consumption and the performance."""
    import pandas as pd

    sweep_rows = _sweep_designs(base, cars, cycle, scheduler)
    perf = pd.DataFrame(_performance_rows(cars, performance_columns, scheduler),
                        index=range(len(cars)))
    table = pd.DataFrame({
        "motor_peak_power_kw": [c.motor.peak_power_w / 1000.0 for c in cars],
        "motor_peak_torque_nm": [c.motor.peak_torque_nm for c in cars],
        "gear_ratio": [c.drivetrain.gear_ratio for c in cars],
        "usable_energy_kwh": [c.battery.usable_energy_kwh for c in cars],
        "mass_kg": [c.mass_kg for c in cars],
        "consumption_battery_wh_per_km": sweep_rows["consumption_battery_wh_per_km"].to_numpy(),
        "consumption_grid_wh_per_km": sweep_rows["consumption_grid_wh_per_km"].to_numpy(),
    })
    table["range_km"] = table["usable_energy_kwh"] * 1000.0 / table[
        "consumption_battery_wh_per_km"]
    table["trace_met"] = sweep_rows["trace_met"].astype(bool).to_numpy()
    for col in perf.columns:
        table[col] = perf[col].to_numpy(dtype=float)  # None → NaN (never reached)
    return table


# --- the result --------------------------------------------------------------------------------


@dataclass(frozen=True)
class TradeoffResult(Result):
    """A trade-off study: one row per design.

    Attributes
    ----------
    kind : str
        ``battery``, ``motor``, ``gear`` or ``pareto``.
    vehicle : Vehicle
        The base vehicle.
    cycle : str
        The cycle of the consumption and range.
    x : str
        The varied column (the first of several for ``pareto``).
    panels : tuple of str
        The columns plotted against *x* (for ``pareto``: the two objectives).
    table : pandas.DataFrame
        Per design: ``motor_peak_power_kw``, ``motor_peak_torque_nm``, ``gear_ratio``,
        ``usable_energy_kwh``, ``mass_kg``, ``consumption_battery_wh_per_km``,
        ``consumption_grid_wh_per_km``, ``range_km``, ``trace_met``, the performance columns
        of the study, and for ``pareto`` ``pareto_optimal``.
    pack_specific_energy_wh_per_kg : float
    """

    kind: str
    vehicle: Vehicle
    cycle: str
    x: str
    panels: tuple[str, ...]
    table: Any = field(repr=False)
    pack_specific_energy_wh_per_kg: float = PACK_SPECIFIC_ENERGY_WH_PER_KG
    varied: tuple[str, ...] = ()

    @property
    def series(self) -> dict[str, Any]:
        """The table's columns (one entry per design)."""
        return {c: self.table[c].to_numpy() for c in self.table.columns}

    def to_dataframe(self):
        """The table (a copy)."""
        return self.table.copy()

    @property
    def summary(self) -> dict[str, Any]:
        """The study, each panel column's range over the designs, and the table's rows."""
        t = self.table
        out: dict[str, Any] = {
            "study": self.kind,
            "vehicle": self.vehicle.name,
            "cycle": self.cycle,
            "designs": len(t),
            "varied": list(self.varied),
            "pack_specific_energy_wh_per_kg": self.pack_specific_energy_wh_per_kg,
            "ranges": {c: [float(t[c].min()), float(t[c].max())] for c in self.panels
                       if t[c].notna().any()},
            "trace_met_count": int(t["trace_met"].sum()),
            "rows": _records(t),
        }
        if self.kind == "pareto":
            out["objectives"] = list(self.panels)
            out["front"] = _records(t[t["pareto_optimal"]])
        return out

    def _panels(self, **options) -> int:
        """One panel per column of :attr:`panels` (one for ``pareto``)."""
        return 1 if self.kind == "pareto" else len(self.panels)

    def _axes(self, ax, **options) -> list:
        n = self._panels()
        axes = figure_axes(ax, n, (4.2 * n + 1, 4.0))
        return axes if n > 1 else [axes]

    def _draw(self, axes):
        """The study's figure: each panel column against the varied knob, or (``pareto``) the
        designs in the plane of the two objectives with the front.

        Parameters
        ----------
        ax : Axes or sequence of Axes, optional
            As many as :attr:`panels` (one for ``pareto``).

        Returns
        -------
        matplotlib Figure
        """
        t = self.table
        if self.kind == "pareto":
            _plot_pareto(axes[0], t, self.panels, self.vehicle.name, self.cycle)
        else:
            label_x = _LABELS.get(self.x, self.x)
            for a, col in zip(axes, self.panels, strict=True):
                a.plot(t[self.x], t[col], "o-", color="C0", ms=3.5)
                bad = ~t["trace_met"]
                if bad.any():
                    a.plot(t[self.x][bad], t[col][bad], "x", color="C3",
                           label="cannot follow the cycle")
                    a.legend(fontsize=7, frameon=False)
                a.set_xlabel(label_x)
                a.set_ylabel(_LABELS.get(col, col))
                a.grid(True, alpha=0.3)
            axes[0].figure.suptitle(f"{self.vehicle.name}: {self.kind} study "
                                    f"(consumption and range on {self.cycle})", fontsize=10)
        fig = axes[0].figure
        fig.tight_layout()
        return fig


_LABELS = {
    "usable_energy_kwh": "usable battery energy [kWh]",
    "motor_peak_power_kw": "motor peak power [kW]",
    "motor_peak_torque_nm": "motor peak torque [N·m]",
    "gear_ratio": "gear ratio G [-]",
    "mass_kg": "mass [kg]",
    "range_km": "range [km]",
    "consumption_battery_wh_per_km": "consumption (battery) [Wh/km]",
    "consumption_grid_wh_per_km": "consumption (grid) [Wh/km]",
    "time_0_100_kmh_s": "0–100 km/h [s]",
    "top_speed_kmh": "top speed [km/h]",
    "max_start_grade_percent": "steepest start grade [%]",
    "force_at_standstill_n": "force at standstill [N]",
}


def _records(frame) -> list[dict[str, Any]]:
    out = []
    for rec in frame.to_dict(orient="records"):
        out.append({k: (None if isinstance(v, float) and not math.isfinite(v) else
                        (bool(v) if isinstance(v, np.bool_) else v)) for k, v in rec.items()})
    return out


def _plot_pareto(ax, t, objectives: tuple[str, ...], name: str, cycle: str) -> None:
    a, b = objectives
    ax.scatter(t[a], t[b], s=14, color="0.6", label="designs")
    front = t[t["pareto_optimal"]].sort_values(a)
    ax.plot(front[a], front[b], "o-", color="C3", ms=5, label="Pareto front")
    ax.set_xlabel(OBJECTIVES[a][1] + (" (higher is better)" if OBJECTIVES[a][0] else ""))
    ax.set_ylabel(OBJECTIVES[b][1] + (" (higher is better)" if OBJECTIVES[b][0] else ""))
    ax.set_title(f"{name}: {len(front)} of {len(t)} designs on the front ({cycle})", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, frameon=False)


# --- the studies --------------------------------------------------------------------------------


def _common(vehicle, cycle, pack):
    base = load_vehicle(vehicle)
    if not (isinstance(pack, (int, float)) and math.isfinite(pack) and 10 <= pack <= 2000):
        raise InputError(f"--pack-wh-per-kg = {fmt(pack)}: expected a pack-level specific energy "
                         "in [10, 2000] Wh/kg")
    from ..cycles import load_cycle

    cyc = load_cycle(cycle)
    return base, cyc.name if isinstance(cycle, str) else cycle, float(pack)


def battery_study(vehicle: Vehicle | str | os.PathLike[str] | None,
                  energies_kwh: Sequence[float], cycle: str = "wltc_class3b", *,
                  pack_specific_energy_wh_per_kg: float = PACK_SPECIFIC_ENERGY_WH_PER_KG,
                  acceleration: bool = True, scheduler: str | None = None) -> TradeoffResult:
    """Battery size against range, mass and consumption (and the 0–100 km/h time).

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
    energies_kwh : sequence of float
        Usable energies [kWh]; the mass follows each
        (:func:`tractive.studies.sizing.design_vehicle`).
    cycle : str
        The cycle of the consumption and the range (division).
    acceleration : bool
        Also the 0–100 km/h time of each design.
    scheduler : str, optional
        A Dask scheduler address.
    """
    base, name, pack = _common(vehicle, cycle, pack_specific_energy_wh_per_kg)
    energies = _values(energies_kwh, "--energy-kwh", 0.0, 10_000.0)
    cars = [_design(base, None, None, float(e), pack) for e in energies]
    perf = ("time_0_100_kmh_s",) if acceleration else ()
    table = _evaluate("battery", base, cars, cycle, perf, scheduler)
    panels = ("range_km", "mass_kg", "consumption_battery_wh_per_km", *perf)
    return TradeoffResult("battery", base, name, "usable_energy_kwh", panels, table, pack,
                          ("usable_energy_kwh",))


def motor_study(vehicle: Vehicle | str | os.PathLike[str] | None, powers_kw: Sequence[float],
                cycle: str = "wltc_class3b", *, scheduler: str | None = None) -> TradeoffResult:
    """Motor power (its base speed kept, so the torque follows) against the 0–100 km/h time and
    the consumption."""
    base, name, pack = _common(vehicle, cycle, PACK_SPECIFIC_ENERGY_WH_PER_KG)
    powers = _values(powers_kw, "--power-kw", 0.0, 50_000.0)
    cars = [_design(base, 1000.0 * float(p), None, None, pack) for p in powers]
    table = _evaluate("motor", base, cars, cycle, ("time_0_100_kmh_s",), scheduler)
    return TradeoffResult("motor", base, name, "motor_peak_power_kw",
                          ("time_0_100_kmh_s", "consumption_battery_wh_per_km"), table, pack,
                          ("motor_peak_power_kw",))


def gear_study(vehicle: Vehicle | str | os.PathLike[str] | None, gear_ratios: Sequence[float],
               cycle: str = "wltc_class3b", *, scheduler: str | None = None) -> TradeoffResult:
    """Gear ratio against the launch (0–100 km/h, steepest start grade) and the top speed (and
    the consumption)."""
    base, name, pack = _common(vehicle, cycle, PACK_SPECIFIC_ENERGY_WH_PER_KG)
    gears = _values(gear_ratios, "--gear", 0.0, 50.0)
    cars = [_design(base, None, float(g), None, pack) for g in gears]
    perf = ("time_0_100_kmh_s", "max_start_grade_percent", "top_speed_kmh")
    table = _evaluate("gear", base, cars, cycle, (*perf, "force_at_standstill_n"), scheduler)
    return TradeoffResult("gear", base, name, "gear_ratio",
                          (*perf, "consumption_battery_wh_per_km"), table, pack,
                          ("gear_ratio",))


def pareto_front(values_a: Sequence[float], values_b: Sequence[float], larger_is_better_a: bool,
                 larger_is_better_b: bool) -> np.ndarray:
    """The non-dominated points of two objectives: True where no other point is at least as good
    in both and better in one. NaN (never reached) is worst.

    Returns
    -------
    ndarray of bool
    """
    a = np.asarray(values_a, dtype=float) * (-1.0 if larger_is_better_a else 1.0)
    b = np.asarray(values_b, dtype=float) * (-1.0 if larger_is_better_b else 1.0)
    if a.ndim != 1 or a.shape != b.shape:
        raise InputError(f"pareto_front: {a.shape} and {b.shape} values: expected two lists of "
                         "the same length, one value per point")
    a = np.where(np.isnan(a), np.inf, a)
    b = np.where(np.isnan(b), np.inf, b)
    le = (a[None, :] <= a[:, None]) & (b[None, :] <= b[:, None])
    lt = (a[None, :] < a[:, None]) | (b[None, :] < b[:, None])
    dominated = np.any(le & lt, axis=1)
    return ~dominated & np.isfinite(a) & np.isfinite(b)


def pareto_study(vehicle: Vehicle | str | os.PathLike[str] | None,
                 objectives: Sequence[str], *, powers_kw: Sequence[float] | None = None,
                 gear_ratios: Sequence[float] | None = None,
                 energies_kwh: Sequence[float] | None = None, cycle: str = "wltc_class3b",
                 pack_specific_energy_wh_per_kg: float = PACK_SPECIFIC_ENERGY_WH_PER_KG,
                 scheduler: str | None = None) -> TradeoffResult:
    """Every combination of the given knobs, and the Pareto front of two objectives.

    Parameters
    ----------
    objectives : two of :data:`OBJECTIVES`
        E.g. ``("time_0_100_kmh_s", "range_km")``.
    powers_kw, gear_ratios, energies_kwh : sequence of float, optional
        The knobs' values; a knob not given is the base's.
    """
    base, name, pack = _common(vehicle, cycle, pack_specific_energy_wh_per_kg)
    objs = tuple(objectives)
    if len(objs) != 2 or objs[0] == objs[1]:
        raise InputError(f"--objective {list(objs)}: expected two different objectives, e.g. "
                         "--objective time_0_100_kmh_s --objective range_km")
    for o in objs:
        if o not in OBJECTIVES:
            raise InputError(f"--objective {o!r}: expected one of {', '.join(OBJECTIVES)}")
    knobs: dict[str, np.ndarray] = {}
    if powers_kw is not None:
        knobs["motor_peak_power_kw"] = _values(powers_kw, "--power-kw", 0.0, 50_000.0)
    if gear_ratios is not None:
        knobs["gear_ratio"] = _values(gear_ratios, "--gear", 0.0, 50.0)
    if energies_kwh is not None:
        knobs["usable_energy_kwh"] = _values(energies_kwh, "--energy-kwh", 0.0, 10_000.0)
    if not knobs:
        raise InputError("pareto: expected at least one of --power-kw, --gear, --energy-kwh")
    n = math.prod(len(v) for v in knobs.values())
    if n > 2000:
        raise InputError(f"pareto: {n} designs; expected at most 2000 (fewer values per knob)")
    grids = np.meshgrid(*knobs.values(), indexing="ij")
    points = {k: g.ravel() for k, g in zip(knobs, grids, strict=True)}
    cars = []
    for i in range(n):
        p = points.get("motor_peak_power_kw")
        g = points.get("gear_ratio")
        e = points.get("usable_energy_kwh")
        cars.append(_design(base, None if p is None else 1000.0 * float(p[i]),
                            None if g is None else float(g[i]),
                            None if e is None else float(e[i]), pack))
    perf = tuple(c for c in _PERFORMANCE if c in objs)
    table = _evaluate("pareto", base, cars, cycle, perf, scheduler)
    table["pareto_optimal"] = pareto_front(table[objs[0]], table[objs[1]], OBJECTIVES[objs[0]][0],
                                           OBJECTIVES[objs[1]][0])
    return TradeoffResult("pareto", base, name, next(iter(knobs)), objs, table, pack,
                          tuple(knobs))


def parse_values(text: str, option: str) -> list[float]:
    """``START:STOP:COUNT`` (both ends included) or ``V1,V2,…`` for a knob option."""
    from .sweep.run import parse_vary

    try:
        _, values = parse_vary(f"mass_kg={text}")
    except InputError as exc:
        message = str(exc).replace("--vary mass_kg=", f"{option} ", 1)
        raise InputError(message.replace("--vary mass_kg", option, 1)) from None
    return [float(v) for v in values]


def default_values(base: Vehicle, knob: str, count: int = 7) -> list[float]:
    """A knob's default values around the base: 0.5–2× its power or energy, 0.6–1.4× its gear."""
    if knob == "power":
        centre, lo, hi = base.motor.peak_power_w / 1000.0, 0.5, 2.0
    elif knob == "energy":
        centre, lo, hi = base.battery.usable_energy_kwh, 0.5, 2.0
    elif knob == "gear":
        centre, lo, hi = base.drivetrain.gear_ratio, 0.6, 1.4
    else:  # pragma: no cover - the callers pass one of the three
        raise InputError(f"knob {knob!r}: expected power, energy or gear")
    return [float(v) for v in np.linspace(lo * centre, hi * centre, count)]

