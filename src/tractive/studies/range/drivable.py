"""Whether a car can drive a cycle at all: a study that divides by the distance driven (a
consumption, a range, a fit to a consumption) refuses a car that covers (almost) none of it
(:func:`check_drives`), and ``tractive cycle`` says so in words (:func:`drive_shortfall`).

The engine drives what it can: a car that cannot start on a grade beyond its tyres' grip, whose
motor cannot move it, or whose battery is spent in the first step stands still, and its
consumption per km is undefined (NaN). Those are facts about the car and the cycle, not a result
to divide by.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ...cycles import DriveCycle
from ...errors import InputError

__all__ = [
    "MIN_DRIVEN_SHARE",
    "CannotDriveError",
    "check_drives",
    "drive_shortfall",
    "drives",
]

#: A car that covers less than this share of a cycle's distance does not drive the cycle [-].
MIN_DRIVEN_SHARE = 0.01
#: The longest step [s] of a cycle on which a battery that runs empty early is a short range.
_FINE_STEP_S = 60.0


class CannotDriveError(InputError):
    """The vehicle covers (almost) none of the cycle: there is no consumption or range to give.

    Parameters
    ----------
    message : str
        One line (see :func:`check_drives`).
    cycle : str, optional
        The cycle's name (so that a command can name the option that gave it).
    """

    def __init__(self, message: str, cycle: str = "") -> None:
        super().__init__(message)
        self.cycle = cycle

    def __reduce__(self):
        return (type(self), (self.message, self.cycle))


def drives(summary: Mapping[str, Any], longest_step_s: float | None = None) -> bool:
    """Whether the car of a run's *summary* drives its cycle: False where it covered no
    distance (no finite consumption), or less than :data:`MIN_DRIVEN_SHARE` of the cycle's
    distance — unless its battery ran empty on the way (a small battery's range is short, not
    undriveable), and then only on a cycle sampled in steps of at most a minute (within a step
    of days the battery's energy, spread over the step, barely moves the car).

    Parameters
    ----------
    summary : mapping
        A run's summary (:attr:`tractive.CycleResult.summary`, or a row of a sweep's table):
        ``distance_m`` [m], ``distance_target_m`` [m], ``consumption_battery_wh_per_km``,
        ``battery_depleted``.
    longest_step_s : float, optional
        The cycle's longest step [s] (unknown: not checked).
    """
    driven = float(summary["distance_m"])
    target = float(summary["distance_target_m"])
    if target <= 0.0:  # a cycle that stands still: nothing to cover
        return True
    if not math.isfinite(float(summary["consumption_battery_wh_per_km"])):
        return False
    if driven >= MIN_DRIVEN_SHARE * target:
        return True
    return bool(summary.get("battery_depleted")) and not _coarse(longest_step_s)


def _coarse(longest_step_s: float | None) -> bool:
    return longest_step_s is not None and longest_step_s > _FINE_STEP_S


def _distance(m: float) -> str:
    return f"{m:.0f} m" if abs(m) < 1000.0 else f"{m / 1000.0:.4g} km"


def _held_back_by(summary: Mapping[str, Any], longest_step_s: float | None = None) -> str:
    """What limited the car, from the summary's limit counts [steps] (and the cycle's longest
    step [s], which says why a battery ran empty before the car got going)."""
    if summary.get("battery_depleted") and _coarse(longest_step_s):
        # the engine holds a step's power: the window, spread over a step of days, moves nothing
        return (f"its battery: the cycle's steps are up to {longest_step_s:.4g} s long, and its "
                "usable energy spread over one is too little power to carry the car far")
    parts = []
    for key, what in (("limited_by_traction_steps", "the grip of its driven tyres"),
                      ("limited_by_motor_steps", "its motor"),
                      ("limited_by_battery_steps", "its battery's power"),
                      ("limited_by_brake_traction_steps", "the grip of its tyres in braking")):
        n = int(summary.get(key, 0) or 0)
        if n:
            parts.append(f"{what} ({n} step{'s' if n != 1 else ''})")
    if summary.get("battery_depleted"):
        parts.append("its battery running empty")
    return ", ".join(parts) if parts else "its limits"


def drive_shortfall(summary: Mapping[str, Any], longest_step_s: float | None = None
                    ) -> str | None:
    """One plain sentence when the car of *summary* cannot drive its cycle (:func:`drives`),
    else None: what it covered of the cycle's distance and what held it back.

    Parameters
    ----------
    summary : mapping
        The run's summary (see :func:`drives`).
    longest_step_s : float, optional
        The cycle's longest step [s] (:attr:`tractive.DriveCycle.dt_s`), named when the battery
        ran empty within one.
    """
    if drives(summary, longest_step_s):
        return None
    driven = float(summary["distance_m"])
    target = float(summary["distance_target_m"])
    start = "could not move off" if driven <= 0.0 else "could not drive the cycle"
    share = "" if driven <= 0.0 else f" ({100.0 * driven / target:.2g} %)"
    return (f"the car {start}: it drove {_distance(driven)} of the cycle's {_distance(target)}"
            f"{share}, held back by {_held_back_by(summary, longest_step_s)}")


def check_drives(summary: Mapping[str, Any], vehicle: str, cycle: DriveCycle | str | None = None,
                 *, context: str = "") -> None:
    """Raise :class:`CannotDriveError` if the car cannot drive the cycle (:func:`drives`, with
    the longest step of *cycle* when it is a DriveCycle).

    Parameters
    ----------
    summary : mapping
        The run's summary (see :func:`drives`).
    vehicle : str
        The vehicle's name, for the message.
    cycle : DriveCycle or str, optional
        The cycle (its name and longest step go into the message), or its name (default: the
        summary's ``cycle``).
    context : str, optional
        What the car is, when it is not the vehicle as given (e.g. ``"with 80 kWh"``).

    Raises
    ------
    CannotDriveError
        One line: the vehicle, the cycle, the distance covered of the cycle's, what held the car
        back, and what was expected.
    """
    longest = None
    if isinstance(cycle, DriveCycle):
        name, longest = cycle.name, float(cycle.dt_s.max()) if cycle.dt_s.size else None
    else:
        name = cycle if cycle is not None else str(summary.get("cycle", "the cycle"))
    if drives(summary, longest):
        return
    driven = float(summary["distance_m"])
    target = float(summary["distance_target_m"])
    who = f"{vehicle!r}" + (f" {context}" if context else "")
    raise CannotDriveError(
        f"{who} cannot drive {name}: it covers {_distance(driven)} of the cycle's "
        f"{_distance(target)}, held back by {_held_back_by(summary, longest)}, so it has no "
        "consumption or range there; expected a cycle this car can drive (gentler grades, "
        "speeds or accelerations; steps of seconds) or a car that can drive it", name)
