"""Figures of a drive-cycle result: the time series and where the battery's energy went.

:meth:`tractive.CycleResult.plot` and :meth:`tractive.ForwardResult.plot` delegate here. Each
function draws on the Axes it is given (matplotlib is imported only when a figure is made) and
only reads the result; the energy bars are drawn from the summary's own terms, which sum to the
battery energy (``energy_battery_j``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import InputError
from ..units import KWH_TO_J, MPS_TO_KMH

__all__ = ["ENERGY_TERMS", "energy_bars", "energy_terms_kwh", "plot_cycle", "plot_forward"]

#: The terms of the energy bars: summary key, label, and whether it is a resistive term (True)
#: or a loss (False). Their sum is the battery's net energy ``energy_battery_j``.
ENERGY_TERMS: tuple[tuple[str, str, bool], ...] = (
    ("energy_rolling_j", "rolling resistance", True),
    ("energy_aero_j", "aerodynamic drag", True),
    ("energy_grade_j", "grade (m·g·Δh)", True),
    ("energy_inertia_j", "inertia (net ½m_eq·Δv²)", True),
    ("loss_gear_j", "gear loss", False),
    ("loss_motor_j", "motor and inverter loss", False),
    ("loss_battery_j", "battery loss (R·I²)", False),
    ("loss_brakes_j", "friction brakes", False),
    ("energy_aux_j", "auxiliary load", False),
    ("energy_hvac_j", "climate control (HVAC)", False),
    ("energy_battery_heater_j", "battery heater", False),
)

#: Colours: resistive terms blue, losses orange, the battery total dark grey.
RESISTIVE_COLOUR, LOSS_COLOUR, TOTAL_COLOUR = "C0", "C1", "0.25"


def energy_terms_kwh(summary: Mapping[str, Any]) -> list[tuple[str, float, bool]]:
    """The bars' terms from a cycle summary: (label, energy [kWh], resistive?)."""
    return [(label, float(summary[key]) / KWH_TO_J, resistive)
            for key, label, resistive in ENERGY_TERMS]


def _kwh_text(value: float) -> str:
    text = f"{value:+.3f}" if abs(value) >= 0.0005 else "0.000"
    return text.replace("+", "") if not text.startswith("-") else text.replace("-", "−")


def energy_bars(summary: Mapping[str, Any], ax, *, title: str | None = None):
    """A waterfall of where the battery's energy went over a cycle [kWh].

    Each resistive term (blue) and each loss (orange) is a bar that starts where the previous one
    ended; the last bar (grey) is the battery's net energy, from zero. Negative terms (a descent,
    a car slower at the end than at the start) run back to the left.

    .. math::

        E_{battery} = E_{RR} + E_{AD} + E_{G} + E_{inertia} + E_{gear} + E_{motor}
        + E_{battery\\,loss} + E_{brakes} + E_{aux} + E_{HVAC} + E_{heater}

    Parameters
    ----------
    summary : mapping
        A cycle summary (:attr:`tractive.CycleResult.summary`, ``tractive cycle --json``).
    ax : matplotlib Axes
    title : str, optional

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    InputError
        The terms do not add up to the battery energy (more than 1 J per kWh apart).
    """
    terms = energy_terms_kwh(summary)
    total = float(summary["energy_battery_j"]) / KWH_TO_J
    parts = sum(value for _, value, _ in terms)
    if not math.isclose(parts, total, rel_tol=1e-6, abs_tol=1e-6):
        raise InputError(f"energy breakdown: the terms add up to {parts:.6g} kWh, the battery "
                         f"gave {total:.6g} kWh; expected them equal")
    labels = [label for label, _, _ in terms] + ["battery energy (net)"]
    widths = [value for _, value, _ in terms] + [total]
    starts = [*np.concatenate([[0.0], np.cumsum(widths[:-1])])[:-1].tolist(), 0.0]
    colours = [RESISTIVE_COLOUR if r else LOSS_COLOUR for _, _, r in terms] + [TOTAL_COLOUR]
    y = np.arange(len(labels))[::-1]
    ax.barh(y, widths, left=starts, color=colours, height=0.7)
    ends = [s + w for s, w in zip(starts, widths, strict=True)]
    span = max(max(abs(v) for v in starts + ends), 1e-9)
    for yi, start, width in zip(y, starts, widths, strict=True):
        end = max(start, start + width)
        ax.text(end + 0.01 * span, yi, _kwh_text(width), va="center", fontsize=7)
    ax.set_yticks(y, labels, fontsize=7)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlim(min(0.0, *starts, *ends) - 0.02 * span, 1.18 * span)
    ax.set_xlabel("Energy [kWh]")
    ax.set_title(title or "Where the battery's energy went [kWh]", fontsize=9)
    ax.grid(True, axis="x", alpha=0.3)
    return ax


def _overview_axes(ax, n: int = 4):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(2, 2, figsize=(11, 7))
    axes = np.asarray(ax).ravel()
    if axes.size != n:
        raise InputError(f"ax: the overview needs {n} axes (or none)")
    return ax, axes


def _single_axes(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4))
    return ax


def _time_axes(ax) -> None:
    ax.set_xlabel("Time [s]")
    ax.grid(True, alpha=0.3)


def _power_panel(result, ax, *, with_soc: bool) -> None:
    s = result.series
    t = s["time_s"]
    ax.plot(t, s["power_wheel_w"] / 1000, lw=0.8, label="wheels")
    ax.plot(t, s["power_battery_chemical_w"] / 1000, lw=0.8, label="battery")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_ylabel("Power [kW]")
    if with_soc:
        soc_ax = ax.twinx()
        soc_ax.plot(t, 100 * s["soc"], lw=0.9, color="0.35", ls="--", label="SOC (right)")
        soc_ax.set_ylabel("State of charge [%]")
        lines = ax.get_lines()[:2] + soc_ax.get_lines()
        ax.legend(lines, [ln.get_label() for ln in lines], frameon=False, fontsize=8)
    else:
        ax.legend(frameon=False, fontsize=8)
    _time_axes(ax)


def _shared_panel(result, ax, kind: str):
    """The panels both models' results draw alike: power, SOC, the energy bars."""
    if kind == "power":
        _power_panel(result, ax, with_soc=False)
        return ax
    if kind == "soc":
        ax.plot(result.series["time_s"], 100 * result.series["soc"], lw=0.9)
        ax.set_ylabel("State of charge [%]")
        _time_axes(ax)
        return ax
    return energy_bars(result.summary, ax)


def plot_cycle(result, ax=None, kind: str = "overview"):
    """Plot a :class:`tractive.CycleResult` (the backward model).

    Parameters
    ----------
    result : CycleResult
    ax : matplotlib Axes or array of 4 Axes, optional
        Where to draw; a new figure when omitted.
    kind : {"overview", "speed", "power", "soc", "energy"}
        ``overview`` draws all four panels (speed, power, SOC, the energy bars).

    Returns
    -------
    matplotlib Axes or array of Axes
    """
    kinds = ("speed", "power", "soc", "energy")
    if kind == "overview":
        ax, axes = _overview_axes(ax)
        for a, k in zip(axes, kinds, strict=True):
            plot_cycle(result, a, k)
        axes[0].figure.suptitle(f"{result.vehicle.name} on {result.cycle.name}", fontsize=10)
        axes[0].figure.tight_layout()
        return np.asarray(ax)
    if kind not in kinds:
        raise InputError(f"kind {kind!r}: expected overview, {', '.join(kinds)}")
    ax = _single_axes(ax)
    s = result.series
    t = s["time_s"]
    if kind == "speed":
        ax.plot(t, s["speed_mps"] * MPS_TO_KMH, lw=0.9)
        miss = s["trace_miss"] > 0
        if miss.any():
            ax.plot(t[miss], s["speed_mps"][miss] * MPS_TO_KMH, "r.", ms=3, label="trace missed")
            ax.legend(frameon=False)
        ax.set_ylabel("Speed [km/h]")
    else:
        return _shared_panel(result, ax, kind)
    _time_axes(ax)
    return ax


def band_vertices(grid: np.ndarray, lo: np.ndarray, hi: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The band's corners: the points of *grid* where *lo* or *hi* bends, and the ends.

    The tolerance band is piecewise linear on its 10 Hz grid; the points in between its corners
    lie on the straight lines joining them, so dropping them draws the same band. A UDDS band
    keeps about a tenth of its points (1 285 of 13 691; its SVG path was three quarters of the
    report's cycle figure).
    """
    if grid.size < 3:
        return grid, lo, hi
    keep = np.ones(grid.size, dtype=bool)
    step = np.diff(grid)
    inner = np.zeros(grid.size - 2, dtype=bool)
    for y in (lo, hi):
        slope = np.diff(y) / step
        scale = np.maximum(np.abs(slope[1:]), np.abs(slope[:-1]))
        inner |= np.abs(slope[1:] - slope[:-1]) > 1e-9 * np.maximum(scale, 1.0)
    keep[1:-1] = inner
    return grid[keep], lo[keep], hi[keep]


def drive_limit_n(result) -> np.ndarray:
    """The drive limit at the wheels at each sample [N], with the standstill limit where the car
    stands (the simulation leaves it at 0 there: nothing was asked of the drive)."""
    from ..physics.limits import drive_force_limits

    s = result.series
    limit = np.array(s["force_drive_limit_n"], dtype=float)
    standing = (s["speed_mps"] == 0.0) & (limit == 0.0)
    if standing.any():
        grade = np.arctan(np.asarray(s["grade"], dtype=float)[standing])
        limit[standing] = drive_force_limits(result.vehicle, np.zeros(grade.size), grade).max_n
    return limit


def plot_forward(result, ax=None, kind: str = "overview"):
    """Plot a :class:`tractive.ForwardResult` (the driver model).

    Parameters
    ----------
    result : ForwardResult
    ax : matplotlib Axes or array of 4 Axes, optional
        Where to draw; a new figure when omitted.
    kind : {"overview", "speed", "force", "power", "soc", "energy"}
        ``speed``: demanded and achieved speed with the tolerance band and the limited steps;
        ``force``: the driver's demand against the drive limit; ``power``: wheels and battery
        (with the SOC on a right-hand axis in the overview); ``energy``: the energy bars;
        ``overview``: speed, force, power with SOC, energy.

    Returns
    -------
    matplotlib Axes or array of Axes
    """
    from .drivequality import tolerance_band

    kinds = ("speed", "force", "power", "soc", "energy")
    if kind == "overview":
        ax, axes = _overview_axes(ax)
        plot_forward(result, axes[0], "speed")
        plot_forward(result, axes[1], "force")
        _power_panel(result, axes[2], with_soc=True)
        energy_bars(result.summary, axes[3])
        s = result.summary
        axes[0].figure.suptitle(
            f"{result.vehicle.name} on {result.cycle.name} (forward): trace "
            f"{'met' if s['trace_met'] else 'missed'}, RMSSE {s['j2951_rmsse_kmh']:.2f} km/h, "
            f"ER {s['j2951_er_percent']:+.2f} %", fontsize=10)
        axes[0].figure.tight_layout()
        return np.asarray(ax)
    if kind not in kinds:
        raise InputError(f"kind {kind!r}: expected overview, {', '.join(kinds)}")
    ax = _single_axes(ax)
    s = result.series
    t = s["time_s"]
    if kind == "speed":
        grid, lo, hi = band_vertices(*tolerance_band(t, s["speed_target_mps"],
                                                     result.tolerance_spec))
        ax.fill_between(grid, lo * MPS_TO_KMH, hi * MPS_TO_KMH, color="0.85", lw=0,
                        label="tolerance band")
        ax.plot(t, s["speed_target_mps"] * MPS_TO_KMH, lw=0.8, color="k", label="demanded")
        ax.plot(t, s["speed_mps"] * MPS_TO_KMH, lw=0.9, color="C1", label="achieved")
        lim = s["limited_by"] > 0
        if lim.any():
            ax.plot(t[lim], s["speed_mps"][lim] * MPS_TO_KMH, "r.", ms=2.5, label="at a limit")
        ax.set_ylabel("Speed [km/h]")
        ax.legend(frameon=False, fontsize=8)
    elif kind == "force":
        ax.plot(t, s["force_demand_n"] / 1000, lw=0.7, label="driver's demand")
        ax.plot(t, s["force_total_n"] / 1000, lw=0.7, label="applied")
        ax.plot(t, drive_limit_n(result) / 1000, lw=0.7, ls="--", label="drive limit")
        ax.set_ylabel("Force at the wheels [kN]")
        ax.legend(frameon=False, fontsize=8)
    else:
        return _shared_panel(result, ax, kind)
    _time_axes(ax)
    return ax
