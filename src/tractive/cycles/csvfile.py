"""Reading a drive cycle from a CSV file: columns ``time_s``, a speed column (``speed_mps``,
``speed_kmh`` or ``speed_mph``), and optionally ``grade`` or ``elevation_m``; every cell checked,
one :class:`~tractive.errors.InputError` line naming the line and the column of the first bad one.
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..outputs.files import read_input_file
from .cycle import (
    MAX_ABS_GRADE,
    MAX_CYCLE_SAMPLES,
    MAX_SPEED_MPS,
    SPEED_COLUMNS,
    DriveCycle,
    first_index,
)

__all__ = ["MAX_CYCLE_DURATION_S", "MAX_CYCLE_FILE_BYTES", "read_cycle_csv"]

#: Largest cycle file read [bytes]: a month at 1 Hz is some 40 MB of CSV.
MAX_CYCLE_FILE_BYTES = 64 * 2**20
#: Longest cycle a file may give [s]: the drive-quality metrics (SAE J2951) follow the trace at
#: 10 Hz, and :data:`MAX_CYCLE_SAMPLES` of those last 10^6 s (11.6 days). A time column in ms,
#: or a typing slip such as 1e9, is refused by it rather than exhausting memory.
MAX_CYCLE_DURATION_S = MAX_CYCLE_SAMPLES * 0.1


def _parse_number(cell: str, where: str, column: str) -> float:
    text = cell.strip()
    if not text:
        raise InputError(f"{where}, column {column}: empty cell, expected a number")
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}, column {column}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where}, column {column}: {text!r}, expected a finite number")
    return value


def read_cycle_csv(
    source: str | os.PathLike[str], text: str | None = None, name: str | None = None,
    provenance: str | None = None,
) -> DriveCycle:
    """Read a drive cycle from a CSV file.

    Format: a header line, then one line per sample. Columns: ``time_s`` [s], exactly one of
    ``speed_mps``, ``speed_kmh``, ``speed_mph``, and optionally ``grade`` (rise over run) *or*
    ``elevation_m`` [m] (converted to the grade of each step over its distance). Other columns
    are ignored; blank lines and lines starting with ``#`` are skipped; time steps may be uneven.

    Parameters
    ----------
    source : path
        The file (named in every error message).
    text : str, optional
        The file's content, when already read (``source`` then only names it).
    name : str, optional
        Name of the cycle (default: the file's stem).
    provenance : str, optional
        Provenance (default: the file path).

    Raises
    ------
    InputError
        One line naming the file, the line/column and what was expected: file missing, not a
        regular file, larger than :data:`MAX_CYCLE_FILE_BYTES` or not text, empty, missing or
        duplicate columns, a non-numeric, empty or non-finite cell, a negative speed or one above
        500 km/h, a cycle that never moves, times not strictly increasing, fewer than 2 data rows
        or more than ``MAX_CYCLE_SAMPLES``, a cycle longer than :data:`MAX_CYCLE_DURATION_S`, an
        elevation change larger than the distance driven.
    """
    path = Path(source)
    label = str(path) if str(path).isprintable() else repr(str(path))
    if text is None:
        raw = read_input_file(path, label, "CSV file", MAX_CYCLE_FILE_BYTES)
        if b"\x00" in raw:
            raise InputError(f"{label}: binary file, expected CSV text")
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise InputError(f"{label}: not UTF-8 text, expected a CSV file") from None
    lines = [
        (i + 1, line)
        for i, line in enumerate(io.StringIO(text).read().splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    expected_cols = "a header with time_s and one of " + "/".join(SPEED_COLUMNS)
    if not lines:
        raise InputError(f"{label}: empty file, expected {expected_cols}")
    header_line, header_text = lines[0]
    header = [h.strip().lower() for h in next(csv.reader([header_text]))]
    seen: set[str] = set()
    for h in header:
        if h and h in seen and (h in SPEED_COLUMNS or h in ("time_s", "grade", "elevation_m")):
            raise InputError(f"{label}: line {header_line}: column {h} appears twice")
        seen.add(h)
    if "time_s" not in header:
        raise InputError(f"{label}: line {header_line}: no time_s column, expected {expected_cols}")
    speed_cols = [h for h in header if h in SPEED_COLUMNS]
    if len(speed_cols) != 1:
        found = ", ".join(speed_cols) if speed_cols else "none"
        raise InputError(
            f"{label}: line {header_line}: expected exactly one speed column "
            f"({'/'.join(SPEED_COLUMNS)}), found {found}"
        )
    if "grade" in header and "elevation_m" in header:
        raise InputError(
            f"{label}: line {header_line}: both grade and elevation_m given, expected at most one"
        )
    speed_col = speed_cols[0]
    road_col = "grade" if "grade" in header else "elevation_m" if "elevation_m" in header else None
    wanted = ["time_s", speed_col] + ([road_col] if road_col else [])
    index = {c: header.index(c) for c in wanted}
    rows = lines[1:]
    if len(rows) < 2:
        raise InputError(
            f"{label}: {len(rows)} data row(s), expected at least 2 "
            "(a cycle needs a start and an end)"
        )
    if len(rows) > MAX_CYCLE_SAMPLES:
        raise InputError(f"{label}: {len(rows):,} data rows, expected at most "
                         f"{MAX_CYCLE_SAMPLES:,}")
    values = {c: np.empty(len(rows)) for c in wanted}
    for r, (line_no, line_text) in enumerate(rows):
        cells = next(csv.reader([line_text]))
        where = f"{label}: line {line_no}"
        for c in wanted:
            k = index[c]
            if k >= len(cells):
                raise InputError(
                    f"{where}: {len(cells)} field(s), expected a value in column {c} "
                    f"(field {k + 1} of {len(header)})"
                )
            values[c][r] = _parse_number(cells[k], where, c)
    t = values["time_s"]
    steps = np.diff(t)
    if (steps <= 0).any():
        r = first_index(steps <= 0) + 1
        raise InputError(
            f"{label}: line {rows[r][0]}, column time_s: {t[r]:g} is not after the previous "
            f"time {t[r - 1]:g} (times must strictly increase)"
        )
    if t[-1] - t[0] > MAX_CYCLE_DURATION_S:
        raise InputError(
            f"{label}: column time_s: the cycle lasts {t[-1] - t[0]:g} s (line {rows[0][0]} at "
            f"{t[0]:g} s to line {rows[-1][0]} at {t[-1]:g} s), expected at most "
            f"{MAX_CYCLE_DURATION_S:,.0f} s ({MAX_CYCLE_DURATION_S / 86400:.3g} days; is the time "
            "in another unit?)"
        )
    speed_raw = values[speed_col]
    if (speed_raw < 0).any():
        r = first_index(speed_raw < 0)
        raise InputError(
            f"{label}: line {rows[r][0]}, column {speed_col}: {speed_raw[r]:g}, expected >= 0"
        )
    speed = speed_raw * SPEED_COLUMNS[speed_col]
    if (speed > MAX_SPEED_MPS * (1 + 1e-12)).any():
        r = first_index(speed > MAX_SPEED_MPS * (1 + 1e-12))
        top = MAX_SPEED_MPS / SPEED_COLUMNS[speed_col]
        raise InputError(
            f"{label}: line {rows[r][0]}, column {speed_col}: {speed_raw[r]:g}, expected at most "
            f"{top:.6g} (500 km/h; is the speed in another unit?)"
        )
    speed = np.minimum(speed, MAX_SPEED_MPS)
    if road_col == "grade":
        grade = values["grade"]
        bad = np.abs(grade) > MAX_ABS_GRADE
        if bad.any():
            r = first_index(bad)
            raise InputError(
                f"{label}: line {rows[r][0]}, column grade: {grade[r]:g}, expected a rise-over-run "
                f"fraction with |grade| <= {MAX_ABS_GRADE:g} (0.05 is a 5 % grade)"
            )
    elif road_col == "elevation_m":
        line_numbers = [ln for ln, _ in rows]
        grade = _grade_from_elevation(t, speed, values["elevation_m"], label, line_numbers)
    else:
        grade = None
    if not (speed > 0).any():
        raise InputError(
            f"{label}: column {speed_col}: every speed is 0, expected a cycle that moves "
            "(a consumption per km needs a distance)"
        )
    return DriveCycle(
        t, speed, grade,
        name=name if name is not None else path.stem,
        provenance=provenance if provenance is not None else f"file {label}",
    )


def _grade_from_elevation(
    t: np.ndarray, v: np.ndarray, elevation: np.ndarray, label: str, line_numbers: list[int]
) -> np.ndarray:
    """Per-sample grade from elevations: each step's rise over its run (distance along the road)."""
    d = 0.5 * (v[1:] + v[:-1]) * np.diff(t)
    rise = np.diff(elevation)
    moving = d > 0
    still_rise = ~moving & (np.abs(rise) > 1e-9)
    if still_rise.any():
        j = first_index(still_rise)
        raise InputError(
            f"{label}: line {line_numbers[j + 1]}, column elevation_m: the elevation changes by "
            f"{rise[j]:g} m while the vehicle stands still, expected no change"
        )
    sin_theta = np.zeros_like(d)
    sin_theta[moving] = rise[moving] / d[moving]
    too_steep = np.abs(sin_theta) >= math.sin(math.atan(MAX_ABS_GRADE)) + 1e-12
    if too_steep.any():
        j = first_index(too_steep)
        raise InputError(
            f"{label}: line {line_numbers[j + 1]}, column elevation_m: a rise of {rise[j]:g} m "
            f"over {d[j]:g} m driven, expected |grade| <= {MAX_ABS_GRADE:g}"
        )
    step_grade = np.tan(np.arcsin(sin_theta))
    # Standing still: the vehicle stands on the grade of the road it last drove (or will drive).
    if moving.any():
        idx = np.where(moving, np.arange(moving.size), -1)
        idx = np.maximum.accumulate(idx)
        idx[idx < 0] = first_index(moving)
        step_grade = step_grade[idx]
    return np.concatenate(([step_grade[0]], step_grade))


