r"""The grid of a parameter sweep, and the evaluation of one chunk of it.

A :class:`Grid` is the cartesian product of some vehicle parameters' values (``--vary``
specifications parsed by :func:`parse_vary`); :func:`evaluate_chunk` simulates a run of
consecutive grid points over one cycle, a pure function of picklable inputs.
:mod:`tractive.studies.sweep.run` evaluates the chunks in this process or hands them to
:mod:`tractive.studies.sweep.distributed`, which sends them to a Dask cluster; the latter imports
this module, not :mod:`tractive.studies.sweep.run`, so the two do not import each other in a circle.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...cycles import DriveCycle
from ...errors import InputError, fmt
from ...vehicle.params import Vehicle, parameter_names

__all__ = ["Grid", "check_key", "evaluate_chunk", "iter_chunk_bounds", "parse_vary"]

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _number(text: str, key: str) -> float:
    text = text.strip()
    if not re.fullmatch(_NUMBER, text):
        raise InputError(f"--vary {key}: {text!r} is not a number")
    return float(text)


def parse_vary(text: str) -> tuple[str, np.ndarray]:
    """Parse ``KEY=START:STOP:COUNT`` (COUNT values, both ends included) or ``KEY=V1,V2,…``.

    Parameters
    ----------
    text : str
        The specification; values in the key's SI unit.

    Returns
    -------
    key : str
        A name of :func:`tractive.vehicle.parameter_names`.
    values : ndarray
        The values, in the given order.

    Raises
    ------
    InputError
        An unknown key (the valid ones are listed), a malformed or empty range or list, an inverted
        range (START > STOP), a range of several values with START = STOP, or of one value with
        START < STOP (it would never reach STOP).
    """
    key, sep, spec = str(text).partition("=")
    key = key.strip()
    if not sep:
        raise InputError(f"--vary {text!r}: expected KEY=START:STOP:COUNT or KEY=V1,V2,...")
    check_key(key)
    spec = spec.strip()
    if not spec:
        raise InputError(f"--vary {key}: empty; expected START:STOP:COUNT or V1,V2,...")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise InputError(f"--vary {key}={spec}: expected START:STOP:COUNT (three fields)")
        start, stop = _number(parts[0], key), _number(parts[1], key)
        if not re.fullmatch(r"\+?\d+", parts[2].strip()):
            raise InputError(f"--vary {key}={spec}: COUNT = {parts[2].strip()!r}: expected a "
                             "whole number of values")
        count = int(parts[2])
        if count < 1:
            raise InputError(f"--vary {key}={spec}: COUNT = {count}: the range is empty; "
                             "expected at least 1 value")
        if start > stop:
            raise InputError(f"--vary {key}={spec}: START = {fmt(start)} > STOP = {fmt(stop)}: "
                             "the range is inverted; expected START ≤ STOP")
        if count > 1 and start == stop:
            raise InputError(f"--vary {key}={spec}: START = STOP = {fmt(start)} with COUNT = "
                             f"{count}: the range is empty; expected START < STOP (or COUNT 1)")
        if count == 1 and start != stop:
            raise InputError(f"--vary {key}={spec}: COUNT = 1 would give only START = "
                             f"{fmt(start)}, not STOP = {fmt(stop)}; expected a COUNT from 2 "
                             "(or START = STOP, or a list V1,V2,...)")
        return key, np.linspace(start, stop, count)
    items = [p for p in spec.split(",")]
    if any(not p.strip() for p in items):
        raise InputError(f"--vary {key}={spec}: an empty item in the list; expected V1,V2,...")
    return key, np.array([_number(p, key) for p in items])


def check_key(key: str) -> str:
    """*key* if it is a sweepable parameter, else an :class:`InputError` listing the valid ones."""
    names = parameter_names()
    if key not in names:
        raise InputError(f"--vary {key!r}: unknown parameter; expected one of {', '.join(names)}")
    return key


@dataclass(frozen=True)
class Grid:
    """The cartesian product of some parameters' values.

    Attributes
    ----------
    keys : tuple of str
        Dotted parameter keys, the slowest-varying first.
    values : tuple of ndarray
        Each key's values [SI].
    """

    keys: tuple[str, ...]
    values: tuple[np.ndarray, ...]
    #: Each point's air density follows its ambient temperature, pressure and altitude by the
    #: ideal-gas law (:func:`weather_grid`), as ``--ambient-c`` makes it follow one temperature.
    density_from_ambient: bool = False

    @classmethod
    def from_spec(cls, vary: Mapping[str, Sequence[float]] | Sequence[str]) -> Grid:
        """A grid from ``{key: values}`` or from ``["KEY=START:STOP:COUNT", …]``."""
        pairs: list[tuple[str, np.ndarray]] = []
        if isinstance(vary, Mapping):
            for key, vals in vary.items():
                arr = np.atleast_1d(np.asarray(vals, dtype=float))
                if arr.size == 0:
                    raise InputError(f"vary {check_key(key)}: no values; expected at least one")
                pairs.append((check_key(key), arr))
        else:
            pairs = [parse_vary(t) for t in vary]
        if not pairs:
            raise InputError("vary: no parameter to vary; expected at least one KEY=...")
        keys = [k for k, _ in pairs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise InputError(f"--vary {dup[0]}: given twice; expected each parameter once")
        for key, arr in pairs:
            if not np.isfinite(arr).all():
                raise InputError(f"--vary {key}: expected finite numbers")
        return cls(tuple(keys), tuple(arr for _, arr in pairs))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def size(self) -> int:
        """Number of points (exact, as a Python int: it may exceed int64 in a mistaken grid)."""
        return math.prod(self.shape)

    def points(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """The values of points start … stop − 1 (C order: the last key varies fastest)."""
        idx = np.unravel_index(np.arange(start, stop), self.shape)
        return {k: v[i] for k, v, i in zip(self.keys, self.values, idx, strict=True)}


def evaluate_chunk(structure: Vehicle, grid: Grid, cycle: DriveCycle, start: int,
                   stop: int) -> np.ndarray:
    """Summaries of grid points start … stop − 1 over *cycle*: shape (n, len(SUMMARY_KEYS) − 1).

    A pure function of picklable inputs (what a Dask worker runs). *structure* is the validated
    vehicle at the grid's first point (:func:`validate_grid`).
    """
    from ...engine.calls import run_rows
    from ...engine.packing import param_rows, scalar_values

    values: dict[str, Any] = scalar_values(structure)
    values.update(grid.points(start, stop))
    return run_rows(param_rows(derived_values(values, grid), structure), structure, cycle)


#: The keys of the outside air; varying one of them moves the air density with it.
AMBIENT_KEYS = ("environment.ambient_temperature_c", "environment.pressure_pa",
                "environment.altitude_m")
DENSITY_KEY = "environment.air_density_kg_per_m3"


def density_in_file(vehicle: Any) -> bool:
    """Whether the vehicle file (or preset) *vehicle* names gives the air density explicitly
    (False for a :class:`~tractive.vehicle.Vehicle` object: nothing says where its came from)."""
    if isinstance(vehicle, Vehicle):
        return False
    from ...vehicle.files import resolve_vehicle

    return file_gives_density(resolve_vehicle(vehicle))


def file_gives_density(resolved: Any) -> bool:
    """Whether a resolved vehicle file (:func:`tractive.vehicle.files.resolve_vehicle`) gives the
    air density itself."""
    return resolved.sources.get(DENSITY_KEY) == "file"


def weather_grid(base: Vehicle, grid: Grid, keep_air_density: bool) -> tuple[Vehicle, Grid]:
    """The base vehicle and the grid of a sweep over the outside air, as ``--ambient-c`` treats
    one temperature (:func:`tractive.physics.climate.with_climate`): varying
    ``environment.ambient_temperature_c`` switches the battery's temperature model on; varying
    any of :data:`AMBIENT_KEYS` (and not the density) lets each point's density follow, unless
    *keep_air_density*."""
    varied = set(grid.keys)
    if "environment.ambient_temperature_c" in varied and not base.battery_thermal.enabled:
        base = base.with_updates({"battery_thermal.enabled": True})
    if varied & set(AMBIENT_KEYS) and DENSITY_KEY not in varied and not keep_air_density:
        grid = dataclasses.replace(grid, density_from_ambient=True)
    return base, grid


def derived_notes(grid: Grid) -> dict[str, str]:
    """What a sweep derived rather than took from the vehicle (the summary's ``derived``)."""
    varied = set(grid.keys)
    notes = {}
    if "environment.ambient_temperature_c" in varied:
        notes["battery_thermal.enabled"] = ("on: the battery's temperature follows each point's "
                                            "environment.ambient_temperature_c")
    if grid.density_from_ambient:
        notes[DENSITY_KEY] = ("each point's, by the ideal-gas law at its ambient temperature, "
                              "pressure and altitude")
    elif varied & set(AMBIENT_KEYS) and DENSITY_KEY not in varied:
        notes[DENSITY_KEY] = "the vehicle file's, kept at every point"
    return notes


def derived_values(values: dict[str, Any], grid: Grid) -> dict[str, Any]:
    r"""*values* (dotted key → scalar or array) with what the grid derives from them: with
    :attr:`Grid.density_from_ambient`, the air density of each point by the ideal-gas law,

    .. math:: \rho = \frac{p}{R_{air}\,(T_a + 273.15)}

    at its ambient temperature T_a and pressure p (the ISA pressure at its altitude where the
    pressure is not given: NaN), as :func:`tractive.physics.climate.with_climate` sets it for
    one temperature. Source: the ideal-gas law for dry air
    (:func:`tractive.physics.forces.air_density`).
    """
    if not grid.density_from_ambient:
        return values
    from ...physics.climate import ambient_air_density
    from ...physics.forces import pressure_at_altitude

    t = np.asarray(values["environment.ambient_temperature_c"], dtype=float)
    alt = np.asarray(values["environment.altitude_m"], dtype=float)
    p = np.asarray(values["environment.pressure_pa"], dtype=float)
    p = np.where(np.isnan(p), pressure_at_altitude(alt), p)
    out = dict(values)
    out[DENSITY_KEY] = ambient_air_density(t, p, alt)
    return out


def iter_chunk_bounds(n: int, chunk_size: int) -> Iterator[tuple[int, int]]:
    """(start, stop) of each chunk of n points."""
    for s in range(0, n, chunk_size):
        yield s, min(n, s + chunk_size)


# --- how big a grid is, before any work ----------------------------------------------------

#: Most grid corners checked together (2^10); beyond, pairs of keys.
MAX_CORNER_KEYS = 10
#: Bytes per result row besides the summary floats (cycle and varied columns, index, overhead).
_ROW_OVERHEAD_BYTES = 64
#: Bytes a streamed sweep keeps per vehicle-cycle: its battery consumption (float64).
STREAM_ROW_BYTES = 8

def estimate_result_bytes(n_rows: int, n_keys: int) -> int:
    """Memory of a result table of *n_rows* rows [bytes]: summary floats, varied values, cycle."""
    from ...engine.summary import SUMMARY_KEYS

    return int(n_rows) * (8 * (len(SUMMARY_KEYS) + n_keys) + _ROW_OVERHEAD_BYTES)


def _available_bytes() -> int:
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 4 * 2**30


def _human(nbytes: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if nbytes < 1000 or unit == "PB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1000
    return f"{nbytes:.3g} PB"  # pragma: no cover


def check_memory(grid: Grid, n_cycles: int, max_memory_bytes: int | None, *,
                 bytes_per_row: int | None = None, what: str = "the results") -> int:
    """Refuse a grid whose kept results would not fit in memory; return the budget [bytes].

    *bytes_per_row*: memory per vehicle-cycle (default: a row of the in-memory table,
    :func:`estimate_result_bytes`); *what*: what that memory holds, for the message.
    """
    budget = max_memory_bytes if max_memory_bytes is not None else _available_bytes() // 2
    rows = grid.size * n_cycles

    def need_of(r: int) -> int:
        return (estimate_result_bytes(r, len(grid.keys)) if bytes_per_row is None
                else r * bytes_per_row)

    need = need_of(rows)
    if need > budget:
        fit = max(1, budget // need_of(n_cycles))
        dims = " × ".join(f"{len(v)} {k}" for k, v in zip(grid.keys, grid.values, strict=True))
        raise InputError(
            f"grid: {dims} × {n_cycles} cycle{'s' if n_cycles > 1 else ''} = {rows:.4g} rows "
            f"need about {_human(need)} for {what}, more than the {_human(budget)} allowed "
            f"(--max-memory-mb; default half the free memory); expected a smaller grid: split it "
            f"into chunks of at most {fit:.4g} vehicles (a --vary range in parts, one run each)"
        )
    return budget
