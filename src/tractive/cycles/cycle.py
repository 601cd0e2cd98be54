"""The drive cycle: speed (and grade) against time, its steps, statistics, resampling and joining.

Conventions
-----------
A cycle is a list of samples ``(time_s[k], speed_mps[k], grade[k])``, k = 0 … n-1, with times
strictly increasing (uneven steps allowed). Between two samples the speed is taken as linear in
time: constant acceleration within each step, as the modal regulations define their cycles and as a
backward (speed-following) quasi-static simulation integrates them. Step ``j`` (j = 0 … n-2) runs
from sample j to sample j+1 and has

- duration ``dt_s[j] = t[j+1] - t[j]`` [s];
- acceleration ``acceleration_mps2[j] = (v[j+1] - v[j]) / dt_s[j]`` [m/s²] (the backward difference
  at its end, the average acceleration over the step);
- mean speed ``step_speed_mps[j] = (v[j] + v[j+1]) / 2`` [m/s] (exact for a linear speed);
- distance ``step_distance_m[j] = step_speed_mps[j] · dt_s[j]`` [m] (trapezoidal rule, exact for a
  linear speed);
- grade ``step_grade[j] = grade[j+1]`` (rise over run): a sample's grade is that of the road
  driven in the step that *ends* at it (the backward convention, as in FASTSim's cycles); the first
  sample's grade only describes where the vehicle stands at the start.

A simulation over the cycle evaluates the forces once per step with ``step_speed_mps``,
``acceleration_mps2`` and ``step_grade``, and multiplies powers by ``dt_s``.

Positions: ``distance_m[k]`` is the distance along the road from the start to sample k (so
``distance_m[0] = 0``); ``elevation_m[k]`` the height gained, each step climbing
``step_distance_m · sin(atan(step_grade))`` (distance is measured along the road, grade is rise over
run). Reading a file with ``elevation_m`` inverts that relation.

Statistics thresholds: a step is *idle* when the speed is below ``IDLE_SPEED_MPS`` (0.1 m/s) at both
of its ends; a *stop* is a sample below that speed right after one at or above it (a start from rest
is not a stop; coming to rest at the end is).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import InputError, fmt
from ..units import KMH_TO_MPS, MPH_TO_MPS, MPS_TO_KMH

__all__ = [
    "IDLE_SPEED_MPS",
    "MAX_ABS_GRADE",
    "SPEED_COLUMNS",
    "DriveCycle",
    "concat",
]

#: Below this speed [m/s] the vehicle counts as standing still (idle share, stops).
IDLE_SPEED_MPS = 0.1
#: Largest accepted |grade| (rise over run): 1.0 is 45°, beyond anything a road has; a grade given
#: in percent by mistake (e.g. 5 for 5 %) is caught by it.
MAX_ABS_GRADE = 1.0
#: Highest accepted cycle speed [m/s]: 500 km/h, beyond any road vehicle's; a trace in mm/s or
#: cm/s by mistake is caught by it.
MAX_SPEED_MPS = 500.0 / MPS_TO_KMH
#: Most samples a resampled or repeated cycle may have (80 MB per array; a month at 1 Hz is
#: 2.6 million), so that a mistyped step or count is refused rather than exhausting memory.
MAX_CYCLE_SAMPLES = 10_000_000
#: Accepted speed columns of a cycle file and their factor to m/s.
SPEED_COLUMNS: dict[str, float] = {
    "speed_mps": 1.0,
    "speed_kmh": KMH_TO_MPS,
    "speed_mph": MPH_TO_MPS,
}

def _frozen_array(values: Any, field_name: str, n: int | None = None) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{field_name}: expected a sequence of numbers") from None
    if arr.ndim != 1:
        raise InputError(f"{field_name}: expected a 1-D sequence, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise InputError(f"{field_name}: {arr.size} values, expected {n} (one per time sample)")
    arr.setflags(write=False)
    return arr


def first_index(mask: np.ndarray) -> int:
    """The index of the first true element of *mask* (which has one)."""
    return int(np.flatnonzero(mask)[0])


@dataclass(frozen=True, eq=False)
class DriveCycle:
    """A drive cycle: speed and road grade against time, validated and immutable.

    Parameters
    ----------
    time_s : array_like
        Sample times [s], strictly increasing, at least 2 (any start, uneven steps allowed).
    speed_mps : array_like
        Vehicle speed at each sample [m/s], 0 to ``MAX_SPEED_MPS`` (500 km/h).
    grade : array_like or None
        Road grade at each sample, rise over run (0.05 is 5 %), |grade| ≤ ``MAX_ABS_GRADE``; the
        grade of the step that ends at the sample (see the module notes). None: level road.
    name : str
        Short name, e.g. ``"udds"``.
    provenance : str
        Where the trace comes from.

    Raises
    ------
    InputError
        Fewer than 2 samples, lengths differ, a value is not finite, times do not strictly
        increase, a speed is negative or above ``MAX_SPEED_MPS`` (500 km/h) or a grade is out of
        range. A cycle that never moves is accepted here (a simulated car that cannot move off
        drives one); the file readers refuse it.
    """

    time_s: np.ndarray
    speed_mps: np.ndarray
    grade: np.ndarray | None = None
    name: str = "cycle"
    provenance: str = ""

    def __post_init__(self) -> None:
        t = _frozen_array(self.time_s, "time_s")
        if t.size < 2:
            raise InputError(f"time_s: {t.size} sample(s), expected at least 2")
        v = _frozen_array(self.speed_mps, "speed_mps", t.size)
        g = _frozen_array(
            np.zeros(t.size) if self.grade is None else self.grade, "grade", t.size
        )
        for arr, label in ((t, "time_s"), (v, "speed_mps"), (g, "grade")):
            bad = ~np.isfinite(arr)
            if bad.any():
                k = first_index(bad)
                raise InputError(f"{label}[{k}] = {fmt(float(arr[k]))}: expected a finite number")
        steps = np.diff(t)
        if (steps <= 0).any():
            k = first_index(steps <= 0) + 1
            raise InputError(
                f"time_s[{k}] = {fmt(float(t[k]))}: expected more than the previous time "
                f"{fmt(float(t[k - 1]))} (times must strictly increase)"
            )
        if (v < 0).any():
            k = first_index(v < 0)
            raise InputError(f"speed_mps[{k}] = {fmt(float(v[k]))}: expected >= 0")
        too_fast = v > MAX_SPEED_MPS * (1 + 1e-12)  # 500 km/h converted may round up an ulp
        if too_fast.any():
            k = first_index(too_fast)
            raise InputError(f"speed_mps[{k}] = {fmt(float(v[k]))}: expected at most "
                             f"{MAX_SPEED_MPS:.6g} m/s (500 km/h)")
        if (np.abs(g) > MAX_ABS_GRADE).any():
            k = first_index(np.abs(g) > MAX_ABS_GRADE)
            raise InputError(
                f"grade[{k}] = {fmt(float(g[k]))}: expected a rise-over-run fraction with "
                f"|grade| <= {MAX_ABS_GRADE:g} (0.05 is a 5 % grade)"
            )
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "speed_mps", v)
        object.__setattr__(self, "grade", g)
        object.__setattr__(self, "name", str(self.name))
        object.__setattr__(self, "provenance", str(self.provenance))

    def __reduce__(self) -> tuple[type[DriveCycle], tuple[Any, ...]]:
        """Copy and pickle through the constructor (:func:`copy.copy`, :func:`copy.deepcopy`,
        :mod:`pickle`), so that a copy is validated and its arrays are read-only like these.

        Returns
        -------
        tuple
            The class and its arguments: ``time_s`` [s], ``speed_mps`` [m/s], ``grade`` [-],
            ``name``, ``provenance`` (the cached derived values are computed again on use).
        """
        return (type(self), (self.time_s, self.speed_mps, self.grade, self.name,
                             self.provenance))

    # ---- construction helpers -------------------------------------------------------------

    @classmethod
    def from_kmh(
        cls,
        time_s: Any,
        speed_kmh: Any,
        grade: Any = None,
        name: str = "cycle",
        provenance: str = "",
    ) -> DriveCycle:
        """Build a cycle from speeds in km/h (converted exactly to m/s)."""
        speed = np.asarray(speed_kmh, dtype=float) * KMH_TO_MPS
        return cls(time_s, speed, grade, name=name, provenance=provenance)

    # ---- per-sample and per-step quantities ---------------------------------------------

    def __len__(self) -> int:
        return int(self.time_s.size)

    @property
    def speed_kmh(self) -> np.ndarray:
        """Speed at each sample [km/h]."""
        return self.speed_mps * MPS_TO_KMH

    @cached_property
    def dt_s(self) -> np.ndarray:
        """Duration of each step [s] (n-1 values)."""
        return _ro(np.diff(self.time_s))

    @cached_property
    def acceleration_mps2(self) -> np.ndarray:
        """Acceleration of each step, (v[j+1] - v[j]) / dt[j] [m/s²] (n-1 values)."""
        return _ro(np.diff(self.speed_mps) / self.dt_s)

    @cached_property
    def step_speed_mps(self) -> np.ndarray:
        """Mean speed of each step, (v[j] + v[j+1]) / 2 [m/s] (n-1 values)."""
        return _ro(0.5 * (self.speed_mps[1:] + self.speed_mps[:-1]))

    @cached_property
    def step_grade(self) -> np.ndarray:
        """Grade of each step (rise over run), ``grade[j+1]`` (n-1 values)."""
        return _ro(self.grade[1:].copy())

    @cached_property
    def step_distance_m(self) -> np.ndarray:
        """Distance of each step along the road (trapezoidal) [m] (n-1 values)."""
        return _ro(self.step_speed_mps * self.dt_s)

    @cached_property
    def distance_m(self) -> np.ndarray:
        """Distance from the start to each sample [m] (n values, starting at 0)."""
        return _ro(np.concatenate(([0.0], np.cumsum(self.step_distance_m))))

    @cached_property
    def elevation_m(self) -> np.ndarray:
        """Height gained from the start to each sample [m] (n values, starting at 0)."""
        rise = self.step_distance_m * np.sin(np.arctan(self.step_grade))
        return _ro(np.concatenate(([0.0], np.cumsum(rise))))

    @cached_property
    def duration_s(self) -> float:
        """Duration, last time minus first [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    @cached_property
    def total_distance_m(self) -> float:
        """Distance driven over the whole cycle [m]."""
        return float(self.distance_m[-1])

    # ---- statistics ---------------------------------------------------------------------

    @cached_property
    def stats(self) -> dict[str, float | int]:
        """Summary statistics (SI; thresholds in the module notes).

        Returns
        -------
        dict
            ``duration_s``, ``distance_m``, ``mean_speed_mps`` (distance over the whole duration),
            ``mean_moving_speed_mps`` (distance over the non-idle time), ``top_speed_mps``,
            ``idle_share`` (fraction of the duration in idle steps), ``idle_time_s``, ``stops``,
            ``max_acceleration_mps2``, ``max_deceleration_mps2`` (a positive number, the largest
            braking step), ``rms_acceleration_mps2`` (time-weighted over the whole duration),
            ``elevation_gain_m`` and ``elevation_loss_m`` (sum of the climbs and of the descents),
            ``samples``.
        """
        v, a, dt = self.speed_mps, self.acceleration_mps2, self.dt_s
        duration = self.duration_s
        distance = self.total_distance_m
        slow = v < IDLE_SPEED_MPS
        idle_steps = slow[:-1] & slow[1:]
        idle_time = float(np.sum(dt[idle_steps]))
        moving_time = duration - idle_time
        rise = np.diff(self.elevation_m)
        return {
            "duration_s": duration,
            "distance_m": distance,
            "mean_speed_mps": distance / duration,
            "mean_moving_speed_mps": distance / moving_time if moving_time > 0 else 0.0,
            "top_speed_mps": float(v.max()),
            "idle_share": idle_time / duration,
            "idle_time_s": idle_time,
            "stops": int(np.count_nonzero(~slow[:-1] & slow[1:])),
            "max_acceleration_mps2": max(float(a.max()), 0.0),
            "max_deceleration_mps2": max(float(-a.min()), 0.0),
            "rms_acceleration_mps2": math.sqrt(float(np.sum(a * a * dt)) / duration),
            "elevation_gain_m": float(np.sum(rise[rise > 0])),
            "elevation_loss_m": float(-np.sum(rise[rise < 0])) + 0.0,
            "samples": len(self),
        }

    # ---- transformations ----------------------------------------------------------------

    def resample(self, dt_s: float) -> DriveCycle:
        """The same cycle sampled every *dt_s* seconds by linear interpolation of the speed.

        The new times are ``t0, t0 + dt_s, …`` and the last time of the cycle (so the duration is
        kept; the last step may be shorter). Each new step takes the grade of the original step
        containing its midpoint. Refining a cycle on a grid that contains the original times keeps
        its distance exactly; coarsening cuts the peaks of the trace and changes it slightly.

        Parameters
        ----------
        dt_s : float
            New time step [s], > 0.
        """
        if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0):
            raise InputError(f"dt_s = {fmt(dt_s)}: expected a time step > 0 [s]")
        t0, t1 = float(self.time_s[0]), float(self.time_s[-1])
        if (t1 - t0) / dt_s > MAX_CYCLE_SAMPLES:
            raise InputError(
                f"dt_s = {fmt(dt_s)}: the {t1 - t0:g} s cycle would take more than "
                f"{MAX_CYCLE_SAMPLES:,} samples; expected a step of at least "
                f"{(t1 - t0) / MAX_CYCLE_SAMPLES:.3g} s"
            )
        n = math.floor((t1 - t0) / dt_s + 1e-9)
        t = t0 + dt_s * np.arange(n + 1)
        if t1 - t[-1] > 1e-9 * max(1.0, abs(t1)):
            t = np.append(t, t1)
        else:
            t[-1] = t1
        v = np.interp(t, self.time_s, self.speed_mps)
        mid = 0.5 * (t[1:] + t[:-1])
        step = np.clip(np.searchsorted(self.time_s, mid, side="left") - 1, 0, len(self) - 2)
        g_steps = self.step_grade[step]
        grade = np.concatenate(([self.grade[0]], g_steps))
        return DriveCycle(
            t, v, grade, name=self.name, provenance=f"{self.provenance} (resampled to {dt_s:g} s)"
        )

    def repeat(self, n: int) -> DriveCycle:
        """The cycle driven *n* times in a row (see :func:`concat`)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(f"n = {fmt(n)}: expected a whole number of repetitions >= 1")
        if int(n) * len(self) > MAX_CYCLE_SAMPLES:
            raise InputError(
                f"n = {int(n):,}: {len(self):,} samples repeated {int(n):,} times is more than "
                f"{MAX_CYCLE_SAMPLES:,}; expected at most {MAX_CYCLE_SAMPLES // len(self):,} "
                "repetitions"
            )
        if n == 1:
            return self
        out = concat([self] * int(n))
        return DriveCycle(
            out.time_s, out.speed_mps, out.grade, name=f"{self.name}*{int(n)}",
            provenance=f"{self.provenance} (repeated {int(n)} times)",
        )

    def __add__(self, other: object) -> DriveCycle:
        if not isinstance(other, DriveCycle):
            return NotImplemented
        return concat([self, other])

    def with_name(self, name: str, provenance: str | None = None) -> DriveCycle:
        """The same trace under another name (and provenance)."""
        return DriveCycle(
            self.time_s, self.speed_mps, self.grade, name=name,
            provenance=self.provenance if provenance is None else provenance,
        )

    # ---- output -------------------------------------------------------------------------

    def to_dataframe(self):  # pandas is imported lazily
        """The samples as a pandas DataFrame.

        Columns ``time_s``, ``speed_mps``, ``speed_kmh``, ``grade``, ``distance_m``,
        ``elevation_m`` and ``acceleration_mps2`` (the acceleration of the step ending at the
        sample; 0 at the first sample).
        """
        import pandas as pd

        return pd.DataFrame(
            {
                "time_s": self.time_s,
                "speed_mps": self.speed_mps,
                "speed_kmh": self.speed_kmh,
                "grade": self.grade,
                "distance_m": self.distance_m,
                "elevation_m": self.elevation_m,
                "acceleration_mps2": np.concatenate(([0.0], self.acceleration_mps2)),
            }
        )

    def plot(self, ax=None):  # matplotlib is imported lazily
        """Plot speed [km/h] against time [s] (and elevation when the road is not level).

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw; a new figure is made when omitted.

        Returns
        -------
        matplotlib Axes
        """
        if ax is None:
            import matplotlib

            if not os.environ.get("MPLBACKEND") and matplotlib.get_backend().lower() != "agg":
                matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(9, 3.5))
        ax.plot(self.time_s, self.speed_kmh, lw=1.2, label="speed")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("speed [km/h]")
        s = self.stats
        ax.set_title(
            f"{self.name}: {s['duration_s']:.0f} s, {s['distance_m'] / 1000:.2f} km, "
            f"max {s['top_speed_mps'] * MPS_TO_KMH:.1f} km/h"
        )
        ax.grid(True, alpha=0.3)
        if np.any(self.grade != 0):
            ax2 = ax.twinx()
            ax2.plot(self.time_s, self.elevation_m, color="tab:brown", lw=1.0, alpha=0.7)
            ax2.set_ylabel("elevation [m]")
        return ax

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"DriveCycle(name={self.name!r}, samples={len(self)}, duration_s={s['duration_s']:g}, "
            f"distance_m={s['distance_m']:.1f}, "
            f"top_speed_kmh={s['top_speed_mps'] * MPS_TO_KMH:.1f})"
        )


def _ro(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr


def concat(cycles: Iterable[DriveCycle], name: str | None = None) -> DriveCycle:
    """Drive cycles one after the other, each shifted to start where the previous one ends.

    The first sample of each following cycle is the last sample of the one before (they must
    have the same speed, usually standstill), so durations and distances add exactly and every
    step keeps its own grade.

    Parameters
    ----------
    cycles : iterable of DriveCycle
        At least one.
    name : str, optional
        Name of the result (default: the names joined with ``+``).

    Raises
    ------
    InputError
        A cycle does not start at the speed the previous one ends at.
    """
    items = list(cycles)
    if not items:
        raise InputError("concat: expected at least one cycle")
    for c in items:
        if not isinstance(c, DriveCycle):
            raise InputError(f"concat: expected DriveCycle objects, got {type(c).__name__}")
    if len(items) == 1 and name is None:
        return items[0]
    t_parts, v_parts, g_parts = [items[0].time_s], [items[0].speed_mps], [items[0].grade]
    end_t = float(items[0].time_s[-1])
    prev = items[0]
    for c in items[1:]:
        v_end, v_start = float(prev.speed_mps[-1]), float(c.speed_mps[0])
        if abs(v_end - v_start) > 1e-9 * max(1.0, v_end):
            raise InputError(
                f"cannot join {c.name!r} after {prev.name!r}: it starts at {v_start:.6g} m/s "
                f"where {prev.name!r} ends at {v_end:.6g} m/s (expected the same speed)"
            )
        t_parts.append(c.time_s[1:] - c.time_s[0] + end_t)
        v_parts.append(c.speed_mps[1:])
        g_parts.append(c.grade[1:])
        end_t += c.duration_s
        prev = c
    joined_name = name if name is not None else "+".join(c.name for c in items)
    provenance = "; ".join(dict.fromkeys(c.provenance for c in items if c.provenance))
    return DriveCycle(
        np.concatenate(t_parts), np.concatenate(v_parts), np.concatenate(g_parts),
        name=joined_name, provenance=provenance,
    )
