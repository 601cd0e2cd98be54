r"""How well a driven speed trace follows its target: SAE J2951 metrics and the EPA tolerance band.

**SAE J2951** (*Drive Quality Evaluation for Chassis Dynamometer Testing*, JAN2014) compares the
driven trace ("d") with the target schedule ("t") through the energy a vehicle would spend on
each. The procedure, as EPA's REVS/ALPHA implementation ``REVS_SAEJ2951.m`` carries it out:

1. Resample both traces at 10 Hz (linear interpolation), then smooth each with two passes of a
   centred 5-point moving average (the first and last two points of each pass are zero), and set
   speeds ≤ 0.03 m/s to zero.
2. Acceleration by central differences, a_i = (V_{i+1} − V_{i−1})/0.2 s; distance increments
   d_i = V_i·0.1 s (from the second point on); road load F_RL = F0 + F1·V + F2·V² (the vehicle's
   target coefficients); inertia force F_I = M_e·a with M_e = 1.015·ETW (the test mass plus 1.5 %
   for the rotating parts).
3. .. math::

       CE &= \sum_i \max(F_{RL,i} + F_{I,i},\,0)\, d_i \quad\text{(cycle energy)},\qquad
       IW = \sum_{F_{I,i} \ge 0} F_{I,i}\, d_i \quad\text{(inertial work)}\\
       D &= \sum_i d_i,\qquad ASC = 0.1\,\mathrm{s}\sum_i \lvert a_i\rvert\\
       ER &= \frac{CE_d - CE_t}{CE_t},\ DR = \frac{D_d - D_t}{D_t},\
       EER = 1 - \frac{1 + DR}{1 + ER},\ ASCR = \frac{ASC_d - ASC_t}{ASC_t},\
       IWR = \frac{IW_d - IW_t}{IW_t}\\
       RMSSE &= \sqrt{\tfrac1N\textstyle\sum_i (V_{d,i} - V_{t,i})^2}

   (the ratings in percent). Here the whole cycle is one phase; ``REVS_SAEJ2951.m`` zeroes the
   target where the *driven* speed is ≤ 0.03 m/s, which this module does not copy: each trace is
   truncated where it itself is slow.

Where these quotients are undefined J2951 says nothing; this module (and the compiled
:mod:`tractive.engine.kernels.j2951`) define them so that every result is finite:

* a rating whose target quantity is 0 (a target standing still) is 0 % when the driven one is 0
  too and +100 % when it is not (the value of (x_d − x_t)/max(x_d, x_t): all of it is excess);
* a car that does not move has D_d = CE_d = IW_d = ASC_d = 0, so ER = DR = IWR = ASCR = −100 %;
* with no driven cycle energy (1 + ER = 0) EER is set to ER: EER is the energy error left once
  the distance error is taken out, and with nothing driven there is no distance to take out, so
  the whole energy error is reported — finite, and as far outside any tolerance as ER, so no
  filter on |EER| passes a car that did not move.

The functions here are the plain-numpy reference (any road-load function); the simulator uses
:mod:`tractive.engine.kernels.j2951`, compiled, per-cycle terms computed once and a driven trace
costing only where it leaves the target, equal to these to rounding (tests/test_quality.py).

The **EPA speed tolerance** (40 CFR 600.109-08(b)(2), 86.115): at any time the speed must lie
between 2 mph below the lowest and 2 mph above the highest point of the trace within 1 s of that
time; excursions shorter than 2 s are accepted. :func:`tolerance_band` evaluates it on the same
10 Hz grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, require
from ..outputs.result import frozen_instance
from ..units import MPH_TO_MPS, MPS_TO_KMH
from ..vehicle.params import Vehicle

__all__ = [
    "J2951_MASS_FACTOR",
    "DriveQuality",
    "ToleranceCheck",
    "TraceTolerance",
    "check_tolerance",
    "cycle_quality_terms",
    "drive_quality",
    "j2951_road_load",
    "j2951_smooth",
    "tolerance_band",
]

Array = NDArray[np.float64]

#: M_e = 1.015·ETW: SAE J2951's equivalent mass for the inertial work.
J2951_MASS_FACTOR = 1.015
#: SAE J2951's sample period [s].
J2951_PERIOD_S = 0.1
#: Speeds at or below this are set to zero after smoothing [m/s].
J2951_ZERO_SPEED_MPS = 0.03


def _grid(time_s: Array) -> Array:
    """0.1-s sample times from the start to the end of a trace (J2951's 10 Hz)."""
    n = math.floor((time_s[-1] - time_s[0]) / J2951_PERIOD_S + 1e-9) + 1
    return time_s[0] + J2951_PERIOD_S * np.arange(n)


def j2951_smooth(speed_mps: ArrayLike) -> Array:
    """Two passes of SAE J2951's centred 5-point moving average (zero at the two ends of each pass),
    then speeds ≤ 0.03 m/s set to 0 [m/s]."""
    v = np.asarray(speed_mps, dtype=float)
    for _ in range(2):
        out = np.zeros_like(v)
        if v.size >= 5:  # the five terms summed in order (a running sum would carry rounding)
            out[2:-2] = (v[:-4] + v[1:-3] + v[2:-2] + v[3:-1] + v[4:]) / 5.0
        v = out
    v[v <= J2951_ZERO_SPEED_MPS] = 0.0
    return v


@dataclass(frozen=True)
class DriveQuality:
    """SAE J2951 drive-quality metrics of a driven trace against its target.

    Attributes
    ----------
    energy_rating_percent, distance_rating_percent, energy_economy_rating_percent : float
        ER, DR, EER [%].
    absolute_speed_change_rating_percent, inertial_work_rating_percent : float
        ASCR, IWR [%].
    rmsse_mps : float
        Root-mean-square speed error [m/s].
    cycle_energy_target_j, cycle_energy_driven_j : float
        CE_t, CE_d [J].
    inertial_work_target_j, inertial_work_driven_j : float
        IW_t, IW_d [J].
    distance_target_m, distance_driven_m : float
        D_t, D_d [m] (of the smoothed 10 Hz traces).
    asc_target_mps, asc_driven_mps : float
        ASC_t, ASC_d [m/s].
    """

    energy_rating_percent: float
    distance_rating_percent: float
    energy_economy_rating_percent: float
    absolute_speed_change_rating_percent: float
    inertial_work_rating_percent: float
    rmsse_mps: float
    cycle_energy_target_j: float
    cycle_energy_driven_j: float
    inertial_work_target_j: float
    inertial_work_driven_j: float
    distance_target_m: float
    distance_driven_m: float
    asc_target_mps: float
    asc_driven_mps: float

    @classmethod
    def from_array(cls, values: ArrayLike) -> DriveQuality:
        """From the compiled metrics (:data:`tractive.engine.kernels.j2951.J2951_FIELDS` order;
        an array, or a list of floats)."""
        v = values if isinstance(values, list) else np.asarray(values, dtype=float).tolist()
        return frozen_instance(cls, zip(_QUALITY_NAMES, v[:_N_QUALITY], strict=True))

    @property
    def summary(self) -> dict[str, Any]:
        """The metrics with the key names of ``tractive cycle --json`` (``j2951_*``)."""
        return {key: getattr(self, name) * scale if scale != 1.0 else getattr(self, name)
                for key, name, scale in J2951_SUMMARY_KEYS}


_QUALITY_NAMES = tuple(f.name for f in fields(DriveQuality))
_N_QUALITY = len(_QUALITY_NAMES)


#: The ``j2951_*`` summary keys: (key, attribute of :class:`DriveQuality` — the same name in
#: :data:`tractive.engine.kernels.j2951.J2951_FIELDS` — and the factor from its unit to the key's).
J2951_SUMMARY_KEYS = (
    ("j2951_er_percent", "energy_rating_percent", 1.0),
    ("j2951_dr_percent", "distance_rating_percent", 1.0),
    ("j2951_eer_percent", "energy_economy_rating_percent", 1.0),
    ("j2951_ascr_percent", "absolute_speed_change_rating_percent", 1.0),
    ("j2951_iwr_percent", "inertial_work_rating_percent", 1.0),
    ("j2951_rmsse_mps", "rmsse_mps", 1.0),
    ("j2951_rmsse_kmh", "rmsse_mps", MPS_TO_KMH),
    ("j2951_cycle_energy_target_j", "cycle_energy_target_j", 1.0),
    ("j2951_cycle_energy_driven_j", "cycle_energy_driven_j", 1.0),
    ("j2951_inertial_work_target_j", "inertial_work_target_j", 1.0),
    ("j2951_inertial_work_driven_j", "inertial_work_driven_j", 1.0),
)


def j2951_road_load(vehicle: Vehicle) -> tuple[float, float, float]:
    """J2951's road-load coefficients (F0 [N], F1 [N/(m/s)], F2 [N/(m/s)²]) of a vehicle: its
    resistance on level ground in still air, F_RL(V) = F0 + F1·V + F2·V² for V ≥ 0.

    The ``[road_load]`` coefficients a, b, c when the vehicle has them, else
    F0 = μ_rr·m·g, F1 = 0, F2 = ½·ρ·C_D·A (:func:`tractive.physics.resistance.resistive_forces` with
    no grade and no wind).
    """
    if vehicle.road_load is not None:
        rl = vehicle.road_load
        return float(rl.a_n), float(rl.b_n_per_mps), float(rl.c_n_per_mps2)
    f0 = (vehicle.tires.rolling_resistance_coefficient * vehicle.mass_kg
          * vehicle.environment.gravity_mps2)
    f2 = (0.5 * vehicle.environment.air_density_kg_per_m3 * vehicle.body.drag_coefficient
          * vehicle.body.frontal_area_m2)
    return float(f0), 0.0, float(f2)


class _TermsCache:
    """The compiled per-cycle terms of the last few (time, target, tolerance) seen, found by a
    cheap fingerprint and confirmed by comparing the arrays (so a hit is exact)."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._entries: dict[tuple, list[tuple[Array, Array, Any]]] = {}
        self._order: list[tuple] = []

    def get(self, time_s: Array, target_mps: Array, band: TraceTolerance):
        from .kernels import j2951, tolerance  # numba: imported when first needed

        key = (time_s.size, float(time_s[0]), float(time_s[-1]), float(target_mps.sum()),
               float(target_mps[time_s.size // 2]), band)
        for t, v, terms in self._entries.get(key, ()):
            if np.array_equal(t, time_s) and np.array_equal(v, target_mps):
                return terms
        terms = (j2951.target_terms(time_s, target_mps),
                 tolerance.tolerance_terms(time_s, target_mps, float(band.speed_mps),
                                           float(band.time_s)))
        self._entries.setdefault(key, []).append((time_s.copy(), target_mps.copy(), terms))
        self._order.append(key)
        if len(self._order) > self._size:
            old = self._order.pop(0)
            self._entries[old].pop(0)
            if not self._entries[old]:
                del self._entries[old]
        return terms


_TERMS_CACHE = _TermsCache(32)


def cycle_quality_terms(
    time_s: ArrayLike, target_mps: ArrayLike, tolerance: TraceTolerance | None = None
):
    """The per-cycle terms of the compiled metrics: ``(J2951Target, ToleranceBand)`` of
    :func:`tractive.engine.kernels.j2951.target_terms` and
    :func:`tractive.engine.kernels.tolerance.tolerance_terms`.

    Computed once per (times, target, tolerance) and kept for the last 32 such cycles (a hit
    costs a fingerprint and an exact comparison of the arrays, a few µs; the computation some
    hundred µs on UDDS).
    """
    tolerance = TraceTolerance() if tolerance is None else tolerance
    t = np.ascontiguousarray(time_s, dtype=float)
    v = np.ascontiguousarray(target_mps, dtype=float)
    require(t.ndim == 1 and t.size >= 2 and v.shape == t.shape, "cycle traces",
            (t.shape, v.shape), "two 1-d arrays of the same length ≥ 2")
    return _TERMS_CACHE.get(t, v, tolerance)


def _ratio(driven: float, target: float) -> float:
    """(driven − target)/target [%]; 0 when both are 0, +100 % when only the target is 0."""
    if target != 0.0:
        return (driven - target) / target * 100.0
    return 0.0 if driven == 0.0 else math.copysign(100.0, driven)


def drive_quality(
    time_s: ArrayLike,
    target_mps: ArrayLike,
    driven_mps: ArrayLike,
    road_load_n,
    test_mass_kg: float,
) -> DriveQuality:
    r"""SAE J2951 metrics of a driven trace against its target (see the module notes).

    Parameters
    ----------
    time_s : array_like
        Sample times of both traces [s], strictly increasing.
    target_mps, driven_mps : array_like
        Target (schedule) and driven speed at those times [m/s].
    road_load_n : callable
        F_RL(V) [N] for an array of speeds [m/s]: the vehicle's road load on level ground
        (J2951's target coefficients F0 + F1·V + F2·V²).
    test_mass_kg : float
        ETW [kg]; M_e = 1.015·ETW.

    Returns
    -------
    DriveQuality
    """
    t = np.asarray(time_s, dtype=float)
    vt = np.asarray(target_mps, dtype=float)
    vd = np.asarray(driven_mps, dtype=float)
    require(t.ndim == 1 and t.size >= 2 and vt.shape == t.shape and vd.shape == t.shape,
            "drive_quality traces", (t.shape, vt.shape, vd.shape),
            "three 1-d arrays of the same length ≥ 2")
    require(bool(np.all(np.diff(t) > 0)), "time_s", "not increasing", "strictly increasing times")
    require(isinstance(test_mass_kg, (int, float)) and test_mass_kg > 0, "test_mass_kg",
            test_mass_kg, "a mass > 0 kg")
    grid = _grid(t)
    me = J2951_MASS_FACTOR * float(test_mass_kg)
    out = {}
    for label, trace in (("t", vt), ("d", vd)):
        v = j2951_smooth(np.interp(grid, t, trace))
        a = np.zeros_like(v)
        a[1:-1] = (v[2:] - v[:-2]) / (2.0 * J2951_PERIOD_S)
        dist = v * J2951_PERIOD_S
        dist[0] = 0.0
        f_rl = np.asarray(road_load_n(v), dtype=float)
        f_i = me * a
        out[label] = {
            "v": v,
            "ce": float(np.sum(np.maximum(f_rl + f_i, 0.0) * dist)),
            "iw": float(np.sum(np.where(f_i >= 0.0, f_i, 0.0) * dist)),
            "d": float(np.sum(dist)),
            "asc": float(np.sum(np.abs(a)) * J2951_PERIOD_S),
        }
    td, dd = out["t"], out["d"]
    er = _ratio(dd["ce"], td["ce"])
    dr = _ratio(dd["d"], td["d"])
    # 1 + ER = CE_d/CE_t and 1 + DR = D_d/D_t (the ratings' conventions where the target is 0);
    # nothing driven (no driven cycle energy): EER = ER, see the module notes
    if dd["ce"] > 0.0:
        ratio_e = dd["ce"] / td["ce"] if td["ce"] != 0.0 else er / 100.0 + 1.0
        ratio_d = dd["d"] / td["d"] if td["d"] != 0.0 else dr / 100.0 + 1.0
        eer = (1.0 - ratio_d / ratio_e) * 100.0
    else:
        eer = er
    return DriveQuality(
        energy_rating_percent=er,
        distance_rating_percent=dr,
        energy_economy_rating_percent=eer,
        absolute_speed_change_rating_percent=_ratio(dd["asc"], td["asc"]),
        inertial_work_rating_percent=_ratio(dd["iw"], td["iw"]),
        rmsse_mps=float(np.sqrt(np.mean((dd["v"] - td["v"]) ** 2))),
        cycle_energy_target_j=td["ce"], cycle_energy_driven_j=dd["ce"],
        inertial_work_target_j=td["iw"], inertial_work_driven_j=dd["iw"],
        distance_target_m=td["d"], distance_driven_m=dd["d"],
        asc_target_mps=td["asc"], asc_driven_mps=dd["asc"],
    )


@dataclass(frozen=True)
class TraceTolerance:
    """The speed–time tolerance a driven trace must keep (EPA: 2 mph and 1 s; excursions under
    2 s accepted).

    Attributes
    ----------
    speed_mps : float
        Band half-width in speed [m/s] (2 mph = 0.89408 m/s).
    time_s : float
        Band half-width in time [s].
    max_excursion_s : float
        An excursion outside the band shorter than this is accepted [s] (0: none).
    """

    speed_mps: float = 2.0 * MPH_TO_MPS
    time_s: float = 1.0
    max_excursion_s: float = 2.0

    def __post_init__(self) -> None:
        for name in ("speed_mps", "time_s", "max_excursion_s"):
            value = getattr(self, name)
            require(isinstance(value, (int, float)) and not isinstance(value, bool)
                    and math.isfinite(value) and value >= 0,
                    f"tolerance.{name}", value, "a finite value ≥ 0")


@dataclass(frozen=True)
class ToleranceCheck:
    """Where a driven trace left the tolerance band (on the 10 Hz grid).

    Attributes
    ----------
    time_outside_s : float
        Total time outside the band [s].
    longest_excursion_s : float
        Longest continuous time outside [s].
    excursions : int
        Number of separate excursions.
    time_below_s, time_above_s : float
        Time below and above the band [s].
    within : bool
        No excursion as long as the tolerance's ``max_excursion_s`` (or any, when it is 0).
    """

    time_outside_s: float
    longest_excursion_s: float
    excursions: int
    time_below_s: float
    time_above_s: float
    within: bool

    @classmethod
    def from_array(cls, values: ArrayLike) -> ToleranceCheck:
        """From the compiled check (in the order of
        :data:`tractive.engine.kernels.tolerance.TOLERANCE_FIELDS`)."""
        v = values if isinstance(values, list) else np.asarray(values, dtype=float).tolist()
        return frozen_instance(cls, time_outside_s=v[0], longest_excursion_s=v[1],
                               excursions=int(v[2]), time_below_s=v[3], time_above_s=v[4],
                               within=v[5] != 0.0)


def tolerance_band(
    time_s: ArrayLike,
    target_mps: ArrayLike,
    tolerance: TraceTolerance | None = None,
    grid_s: ArrayLike | None = None,
) -> tuple[Array, Array, Array]:
    r"""The lower and upper speed limits of the tolerance band [m/s].

    .. math::

        v_{lo}(t) = \min_{|s - t|\le\Delta t} v(s) - \Delta v,\qquad
        v_{hi}(t) = \max_{|s - t|\le\Delta t} v(s) + \Delta v

    (40 CFR 600.109-08(b)(2)), evaluated on a grid (the 10 Hz grid from the start by default) with
    the target interpolated linearly; the window extremes are taken over the target's samples in
    the window and its values at the window's ends.

    Returns
    -------
    (ndarray, ndarray, ndarray)
        Grid times [s], lower and upper limits [m/s] (the lower limit not below 0).
    """
    tolerance = TraceTolerance() if tolerance is None else tolerance
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(target_mps, dtype=float)
    grid = _grid(t) if grid_s is None else np.asarray(grid_s, dtype=float)
    w = float(tolerance.time_s)
    lo_end, hi_end = np.interp(grid - w, t, v), np.interp(grid + w, t, v)
    vmin, vmax = np.minimum(lo_end, hi_end), np.maximum(lo_end, hi_end)
    first = np.searchsorted(t, grid - w, side="left")
    last = np.searchsorted(t, grid + w, side="right")
    # the samples inside each window: a sparse table gives range minima and maxima
    n = t.size
    levels_min, levels_max = [v.copy()], [v.copy()]
    span = 1
    while 2 * span <= n:
        prev_min, prev_max = levels_min[-1], levels_max[-1]
        levels_min.append(np.minimum(prev_min[:-span], prev_min[span:]))
        levels_max.append(np.maximum(prev_max[:-span], prev_max[span:]))
        span *= 2
    count = last - first
    has = count > 0
    k = np.zeros_like(count)
    k[has] = np.floor(np.log2(count[has])).astype(int)
    for level in np.unique(k[has]):
        sel = has & (k == level)
        a, b = first[sel], last[sel] - (1 << int(level))
        vmin[sel] = np.minimum(vmin[sel], np.minimum(levels_min[level][a], levels_min[level][b]))
        vmax[sel] = np.maximum(vmax[sel], np.maximum(levels_max[level][a], levels_max[level][b]))
    return grid, np.maximum(vmin - tolerance.speed_mps, 0.0), vmax + tolerance.speed_mps


def check_tolerance(
    time_s: ArrayLike,
    target_mps: ArrayLike,
    driven_mps: ArrayLike,
    tolerance: TraceTolerance | None = None,
) -> ToleranceCheck:
    """Check a driven trace against the target's tolerance band (:func:`tolerance_band`).

    Both traces are interpolated linearly on the 10 Hz grid; each grid point outside the band
    counts for 0.1 s.
    """
    tolerance = TraceTolerance() if tolerance is None else tolerance
    t = np.asarray(time_s, dtype=float)
    d = np.asarray(driven_mps, dtype=float)
    if d.shape != t.shape:
        raise InputError(f"driven_mps: {d.size} values, expected {t.size} (one per time)")
    grid, lo, hi = tolerance_band(t, target_mps, tolerance)
    vd = np.interp(grid, t, d)
    eps = 1e-9
    below, above = vd < lo - eps, vd > hi + eps
    out = below | above
    step = J2951_PERIOD_S
    edges = np.diff(np.concatenate(([0], out.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    count = int(starts.size)
    longest = int((ends - starts).max()) if count else 0
    longest_s = longest * step
    limit = tolerance.max_excursion_s
    within = longest == 0 if limit <= 0 else longest_s < limit - 1e-9
    return ToleranceCheck(
        time_outside_s=float(out.sum() * step), longest_excursion_s=float(longest_s),
        excursions=int(count), time_below_s=float(below.sum() * step),
        time_above_s=float(above.sum() * step), within=bool(within),
    )
