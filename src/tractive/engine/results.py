"""The backward model's result: the summary, the time series (made on first read), the energy
breakdown and the figures (:class:`CycleResult`, :class:`Series`, :func:`energy_breakdown`).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..cycles import DriveCycle
from ..outputs.result import Result, figure_axes
from ..vehicle.params import Vehicle
from .packing import compiled
from .summary import SERIES_KEYS

Array = NDArray[np.float64]

#: Held while a :class:`Series` makes its rows or fills its limit columns on first read, so that
#: threads reading one result (a cache shared by an app's sessions, a thread pool) make them once
#: and never see a half-filled table.
_MAKING = threading.RLock()

_LIMIT_COLUMNS = frozenset({"force_drive_limit_n", "force_brake_limit_n",
                            "force_traction_limit_n", "normal_load_driven_n"})


class Series(Mapping[str, np.ndarray]):
    """The per-sample time series of a simulation, as a read-only mapping of name to array.

    Every array it returns is read-only (writing one raises ValueError), whether or not the
    table's limit columns are filled yet.

    The engine writes every quantity of a step into one row of a table; the arrays are views of
    its columns (row 0 is the cycle's first sample, row j + 1 the sample that ends step j).
    *keys* are the names it offers, in order; *extra* the arrays that are not columns of the
    table (the cycle's times and target speeds, …; the mapping is kept, not copied). *table*
    may be None with *make* given: the engine's run is repeated on first use, keeping the rows
    (the same run: the same numbers), so that a simulation whose series nobody reads does not
    pay for them; *fill* computes the limit columns on first use of one of them. *run* (an
    :class:`~tractive.engine.calls.EngineRun`) gives both: its ``rows`` and ``fill_limits``.
    """

    __slots__ = ("_extra", "_fill", "_keys", "_make", "_table")

    def __init__(self, table: Array | None, extra: dict[str, np.ndarray],
                 keys: Sequence[str] = SERIES_KEYS, fill: Any = None, make: Any = None, *,
                 run: Any = None) -> None:
        if run is not None:        # an engine run (tractive.engine.calls.EngineRun)
            make, fill = run.rows, run.fill_limits
        if table is None and make is None:
            raise ValueError("Series: a table or a way to make it")
        self._table = table
        self._make = make
        self._extra = extra
        self._keys = keys if isinstance(keys, tuple) else tuple(keys)
        self._fill = fill              # computes the limit columns on first use
        if fill is None and table is not None:
            table.setflags(write=False)

    def _rows(self) -> np.ndarray:
        if self._table is None:
            with _MAKING:
                if self._table is None:          # not made by another thread meanwhile
                    table = self._make()
                    if self._fill is None:
                        table.setflags(write=False)
                    self._table = table
                    self._make = None
        return self._table

    def __getitem__(self, key: str) -> np.ndarray:
        if key in self._extra:
            return _read_only(self._extra[key])
        if key not in self._keys:
            raise KeyError(key)
        if key in _LIMIT_COLUMNS:
            column = self.table()[:, compiled().SERIES_INDEX[key]]
        else:
            column = self._rows()[:, compiled().SERIES_INDEX[key]]
        # a view of the table, which stays writable until its limit columns are filled: the
        # view itself is read-only, and sees the filled values (the fill writes the table)
        column.flags.writeable = False
        return column

    def table(self) -> np.ndarray:
        """Every row the engine writes, one column per name of
        :data:`tractive.engine.kernels.loop.SERIES_ROWS` (read-only), the limit columns filled."""
        table = self._rows()
        if self._fill is not None:
            with _MAKING:
                if self._fill is not None:       # not filled by another thread meanwhile
                    self._fill(table)
                    table.setflags(write=False)
                    self._fill = None
        return table

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)


def _read_only(arr: np.ndarray) -> np.ndarray:
    """*arr* if it is read-only, else a read-only view of it (the same memory; its owner may
    still write it)."""
    if not isinstance(arr, np.ndarray) or not arr.flags.writeable:
        return arr
    view = arr.view()
    view.flags.writeable = False
    return view


def energy_breakdown(summary: Mapping[str, Any]) -> dict[str, float]:
    """Where the battery's energy went [J], from a cycle summary: each resistive term (rolling,
    aero, grade, inertia) and each loss (gear, motor, battery, brakes) and the auxiliary load."""
    s = summary
    return {
        "rolling": s["energy_rolling_j"], "aero": s["energy_aero_j"],
        "grade": s["energy_grade_j"], "inertia": s["energy_inertia_j"],
        "gear": s["loss_gear_j"], "motor": s["loss_motor_j"],
        "battery": s["loss_battery_j"], "brakes": s["loss_brakes_j"],
        "aux": s["energy_aux_j"], "hvac": s["energy_hvac_j"],
        "battery_heater": s["energy_battery_heater_j"],
    }


class CycleFigures(Result):
    """The figures of a cycle result: the overview (four panels, 2 × 2) or one panel (``kind``);
    and its energy breakdown (the summary's terms)."""

    summary: dict[str, Any]

    def energy_breakdown(self) -> dict[str, float]:
        """Where the battery's energy went [J]: each resistive term and each loss."""
        return energy_breakdown(self.summary)

    def _panels(self, kind: str = "overview", **options) -> int:
        return 4 if kind == "overview" else 1

    def _axes(self, ax, kind: str = "overview", **options):
        if kind == "overview":
            return np.asarray(figure_axes(ax, 4, (11.0, 7.0), (2, 2)), dtype=object).reshape(2, 2)
        return figure_axes(ax, 1)


@dataclass(frozen=True)
class CycleResult(CycleFigures):
    """The energy of one vehicle over one drive cycle.

    Attributes
    ----------
    vehicle : Vehicle
    cycle : DriveCycle
    summary : dict
        The keys of :data:`SUMMARY_KEYS`: the stable ``tractive cycle`` keys, the energy of each
        resistive term, every loss, the auxiliary energy, SOC at start and end, and the trace
        misses. Energies in J (``energy_wheel_negative_j`` ≤ 0: what the wheels gave up braking).
    series : dict of str to ndarray
        Per-sample time series (:data:`SERIES_KEYS`).
    """

    vehicle: Vehicle
    cycle: DriveCycle
    summary: dict[str, Any]
    series: Series = field(repr=False, compare=False)

    def _draw(self, ax, kind: str = "overview"):
        """Plot the result: ``plot(ax=None, kind="overview")``.

        Parameters
        ----------
        ax : matplotlib Axes or array of 4 Axes, optional
            Where to draw; a new figure when omitted.
        kind : {"overview", "speed", "power", "soc", "energy"}
            ``overview`` draws all four panels (speed, power, SOC, energy breakdown).

        Returns
        -------
        matplotlib Axes or array of Axes
        """
        from .plotting import plot_cycle

        return plot_cycle(self, ax, kind)
