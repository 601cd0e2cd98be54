"""The compiled SAE J2951 metrics and EPA tolerance check (tractive.engine.kernels.j2951) against the
plain-numpy reference (tractive.engine.drivequality), on the shipped cycles and on random traces, and
the conventions where the J2951 ratios are undefined."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numba import njit, prange

import tractive
from tractive.cycles import cycle_names, load_cycle
from tractive.engine.drivequality import (
    DriveQuality,
    ToleranceCheck,
    TraceTolerance,
    check_tolerance,
    cycle_quality_terms,
    drive_quality,
    j2951_road_load,
    tolerance_band,
)
from tractive.engine.kernels import j2951 as Q
from tractive.engine.kernels import tolerance as T
from tractive.physics.resistance import resistive_forces

# the J2951 quantities whose size sets the tolerance of each field (rating fields: percent)
ENERGY_FIELDS = ("cycle_energy_target_j", "cycle_energy_driven_j", "inertial_work_target_j",
                 "inertial_work_driven_j", "distance_target_m", "distance_driven_m",
                 "asc_target_mps", "asc_driven_mps", "rmsse_mps")
RATING_FIELDS = ("energy_rating_percent", "distance_rating_percent",
                 "energy_economy_rating_percent", "absolute_speed_change_rating_percent",
                 "inertial_work_rating_percent")
CARS = ((150.0, 0.0, 0.40, 1500.0), (95.0, 2.3, 0.31, 1100.0), (300.0, -4.0, 0.75, 2600.0))


def _arrays(cycle):
    return (np.ascontiguousarray(cycle.time_s, dtype=float),
            np.ascontiguousarray(cycle.speed_mps, dtype=float))


def _as_engine(*arrays):
    """The cycle's arrays as the engine passes them to the compiled metrics: contiguous, float,
    read-only (a cycle's arrays are), so that these tests call the very specializations the
    engine compiled (and the session's warm-up cached) rather than compiling their own."""
    out = []
    for a in arrays:
        a = np.ascontiguousarray(a, dtype=float).view()
        a.flags.writeable = False
        out.append(a)
    return out


def compiled(t, target, driven, f0, f1, f2, mass, terms=None):
    t, target = _as_engine(t, target)
    terms = tuple(Q.target_terms(t, target) if terms is None else terms)  # as the engine does
    out = np.full(Q.N_J2951, np.nan)
    Q.j2951_into(out, terms, t, target, np.array(driven, dtype=float), f0, f1, f2, mass)
    return out


def reference(t, target, driven, f0, f1, f2, mass):
    return drive_quality(t, target, driven, lambda v: f0 + f1 * v + f2 * v * v, mass)


def assert_matches(out, ref: DriveQuality):
    """Quantities to 1e-12 relative (absolute against the target's size where ~0); ratings
    (percent) to 1e-9 percentage points, i.e. 1e-11 of the quantity."""
    got = DriveQuality.from_array(out)
    assert np.all(np.isfinite(out))
    scale = {"cycle_energy": max(ref.cycle_energy_target_j, 1.0),
             "inertial_work": max(ref.inertial_work_target_j, 1.0),
             "distance": max(ref.distance_target_m, 1.0),
             "asc": max(ref.asc_target_mps, 1.0), "rmsse": 1.0}
    for name in ENERGY_FIELDS:
        floor = next(v for k, v in scale.items() if name.startswith(k))
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-12,
                                                   abs=1e-12 * floor), name
    for name in RATING_FIELDS:
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-9), name


def test_field_orders_are_the_result_classes():
    assert tuple(f.name for f in dataclasses.fields(DriveQuality)) == Q.J2951_FIELDS
    assert tuple(f.name for f in dataclasses.fields(ToleranceCheck)) == T.TOLERANCE_FIELDS


@pytest.mark.parametrize("name", cycle_names())
def test_shipped_cycles_met_and_deviating(name):
    """Every shipped cycle: the trace met (all ratings exactly 0), a slow stretch, a car that
    stops for good a third of the way in, against the numpy reference."""
    t, v = _arrays(load_cycle(name))
    terms = Q.target_terms(t, v)
    n = t.size
    slow = v.copy()
    slow[n // 4: n // 4 + 25] *= 0.93
    stop = np.where(np.arange(n) >= n // 3, 0.0, v)
    for f0, f1, f2, mass in CARS:
        met = compiled(t, v, v, f0, f1, f2, mass, terms)
        assert np.all(met[[Q.Q_ER, Q.Q_DR, Q.Q_EER, Q.Q_ASCR, Q.Q_IWR, Q.Q_RMSSE]] == 0.0)
        assert met[Q.Q_CE_T] == met[Q.Q_CE_D] and met[Q.Q_D_T] == met[Q.Q_D_D]
        assert_matches(met, reference(t, v, v, f0, f1, f2, mass))
        for driven in (slow, stop):
            assert_matches(compiled(t, v, driven, f0, f1, f2, mass, terms),
                           reference(t, v, driven, f0, f1, f2, mass))


def _random_trace(rng, n, dt_kind):
    if dt_kind == "1 Hz":
        t = np.arange(float(n))
    else:
        t = np.concatenate(([0.0], np.cumsum(rng.uniform(0.05, 2.5, n - 1)))) + rng.uniform(0, 5)
    v = np.clip(np.cumsum(rng.normal(0.0, 1.2, n)), 0.0, 38.0)
    v[rng.random(n) < 0.15] = 0.0  # stops
    if n > 12:
        v[:rng.integers(0, 6)] = 0.0
    return t, v


def _deviate(rng, t, v, mode):
    n = t.size
    d = v.copy()
    if mode == "equal":
        return d
    if mode == "stretches":
        for _ in range(rng.integers(1, 4)):
            a = rng.integers(0, n)
            b = min(n, a + rng.integers(1, 12))
            d[a:b] = np.clip(d[a:b] * rng.uniform(0.5, 1.2) + rng.normal(0, 0.5, b - a), 0, None)
        return d
    if mode == "single sample":
        d[rng.integers(0, n)] += rng.uniform(-0.5, 2.0)
        return np.clip(d, 0, None)
    if mode == "stops for good":
        d[rng.integers(0, n):] = 0.0
        return d
    if mode == "never moves":
        return np.zeros(n)
    if mode == "near the 0.03 m/s cut":
        return np.where(rng.random(n) < 0.5, 0.03, d)
    return np.clip(v + rng.normal(0, 1.0, n), 0, None)  # "everywhere"


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 260),
       dt_kind=st.sampled_from(["1 Hz", "uneven"]),
       mode=st.sampled_from(["equal", "stretches", "single sample", "stops for good",
                             "never moves", "near the 0.03 m/s cut", "everywhere"]),
       f0=st.floats(0.0, 600.0), f1=st.floats(-6.0, 12.0), f2=st.floats(0.05, 1.5),
       mass=st.floats(150.0, 40000.0))
def test_random_traces_match_the_reference(seed, n, dt_kind, mode, f0, f1, f2, mass):
    rng = np.random.default_rng(seed)
    t, v = _random_trace(rng, n, dt_kind)
    d = _deviate(rng, t, v, mode)
    assert_matches(compiled(t, v, d, f0, f1, f2, mass), reference(t, v, d, f0, f1, f2, mass))


def test_a_car_that_never_moves():
    """The wall: nothing driven. ER = DR = IWR = ASCR = −100 %, EER = ER (module convention),
    everything finite, in the compiled code and in the numpy reference alike."""
    t, v = _arrays(load_cycle("udds"))
    still = np.zeros_like(v)
    out = compiled(t, v, still, *CARS[0])
    ref = reference(t, v, still, *CARS[0])
    for q in (DriveQuality.from_array(out), ref):
        assert q.distance_driven_m == q.cycle_energy_driven_j == q.inertial_work_driven_j == 0.0
        assert q.asc_driven_mps == 0.0
        assert q.energy_rating_percent == q.distance_rating_percent == -100.0
        assert q.inertial_work_rating_percent == q.absolute_speed_change_rating_percent == -100.0
        assert q.energy_economy_rating_percent == -100.0
        assert q.rmsse_mps > 0


def test_a_target_standing_still():
    """A cycle that never moves: all target quantities are 0; driven standing still too gives
    0 % everywhere, a driven trace that moves +100 % (the module convention)."""
    t = np.arange(60.0)
    v = np.zeros_like(t)
    out = compiled(t, v, v, *CARS[1])
    assert np.all(out == 0.0)
    moving = np.where((t > 10) & (t < 30), 3.0, 0.0)
    out = compiled(t, v, moving, *CARS[1])
    ref = reference(t, v, moving, *CARS[1])
    for q in (DriveQuality.from_array(out), ref):
        assert q.cycle_energy_target_j == q.distance_target_m == 0.0
        assert q.distance_driven_m > 0
        assert q.energy_rating_percent == q.distance_rating_percent == 100.0
        assert q.inertial_work_rating_percent == q.absolute_speed_change_rating_percent == 100.0
        assert q.energy_economy_rating_percent == 0.0  # 1 − (1 + 1)/(1 + 1)
    assert_matches(out, ref)


def test_hand_computed_case():
    """Constant target 10 m/s and driven 11 m/s for 100 s, no road load (the case worked by hand
    in tests/test_forward.py): D_t = 995.8 m, IW_t = CE_t = ½·M_e·V², RMSSE = √(995/1001)."""
    t = np.arange(0.0, 101.0)
    q = DriveQuality.from_array(compiled(t, np.full(t.size, 10.0), np.full(t.size, 11.0),
                                         0.0, 0.0, 0.0, 1000.0))
    me = 1.015 * 1000.0
    assert q.distance_target_m == pytest.approx(995.8, rel=1e-12)
    assert q.inertial_work_target_j == pytest.approx(0.5 * me * 100, rel=1e-12)
    assert q.cycle_energy_driven_j == pytest.approx(0.5 * me * 121, rel=1e-12)
    assert q.energy_rating_percent == pytest.approx(21.0, rel=1e-12)
    assert q.energy_economy_rating_percent == pytest.approx((1 - 1.1 / 1.21) * 100, rel=1e-12)
    assert q.rmsse_mps == pytest.approx(np.sqrt(995 / 1001), rel=1e-12)


@pytest.mark.parametrize("car", tractive.preset_names())
def test_road_load_coefficients_are_the_level_resistance(car):
    """F0 + F1·V + F2·V² is the vehicle's level, still-air resistance, with or without
    coastdown coefficients."""
    preset = tractive.load_vehicle(car)
    coastdown = preset.with_updates({"road_load.a_n": 120.0, "road_load.b_n_per_mps": -0.8,
                                     "road_load.c_n_per_mps2": 0.41})
    for vehicle in (preset, coastdown):
        check_road_load(vehicle)


def check_road_load(vehicle):
    f0, f1, f2 = j2951_road_load(vehicle)
    v = np.linspace(0.0, 45.0, 19)
    expected = resistive_forces(vehicle, v, 0.0, wind_speed_mps=0.0).total_n
    assert f0 + f1 * v + f2 * v * v == pytest.approx(expected, rel=1e-13, abs=1e-9)


# --- the tolerance band -------------------------------------------------------------------------

def compiled_tolerance(t, target, driven, tol: TraceTolerance, band=None):
    t, target = _as_engine(t, target)
    band = tuple(T.tolerance_terms(t, target, tol.speed_mps, tol.time_s) if band is None
                 else band)                                           # as the engine does
    out = np.full(T.N_TOLERANCE, np.nan)
    T.tolerance_into(out, band, t, target, np.array(driven, dtype=float), tol.max_excursion_s)
    return ToleranceCheck.from_array(out)


def test_band_equals_the_reference():
    for name in ("udds", "us06", "real_trip_with_grade"):
        t, v = _arrays(load_cycle(name))
        for tol in (TraceTolerance(), TraceTolerance(0.5, 0.3, 1.0), TraceTolerance(0, 0, 0)):
            band = T.tolerance_terms(t, v, tol.speed_mps, tol.time_s)
            _, lo, hi = tolerance_band(t, v, tol)
            assert np.array_equal(band.lower_mps, lo) and np.array_equal(band.upper_mps, hi)
            assert band.target_outside[0] == 0


def test_tolerance_hand_case():
    """The step driven k seconds late (tests/test_forward.py): 1 s late inside, 2 s late out
    for 1.9 s (accepted), 3 s late out for 2.9 s (not)."""
    t = np.arange(0.0, 21.0)
    target = np.where(t >= 10, 10.0, 0.0)
    tol = TraceTolerance()
    one, two, three = (compiled_tolerance(t, target, np.where(t >= 10 + k, 10.0, 0.0), tol)
                       for k in (1, 2, 3))
    assert one.within and one.time_outside_s == 0
    assert two.within and two.longest_excursion_s == pytest.approx(1.9, abs=1e-9)
    assert not three.within and three.longest_excursion_s == pytest.approx(2.9, abs=1e-9)
    assert three.time_below_s == pytest.approx(2.9) and three.time_above_s == 0


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 260),
       dt_kind=st.sampled_from(["1 Hz", "uneven"]),
       mode=st.sampled_from(["equal", "stretches", "single sample", "stops for good",
                             "never moves", "everywhere"]),
       speed_tol=st.sampled_from([0.0, 0.3, 0.89408, 2.0]),
       time_tol=st.sampled_from([0.0, 0.25, 1.0, 2.5]),
       max_excursion=st.sampled_from([0.0, 0.5, 2.0]))
def test_random_tolerance_checks_match_the_reference(seed, n, dt_kind, mode, speed_tol,
                                                     time_tol, max_excursion):
    rng = np.random.default_rng(seed)
    t, v = _random_trace(rng, n, dt_kind)
    d = _deviate(rng, t, v, mode)
    tol = TraceTolerance(speed_tol, time_tol, max_excursion)
    assert compiled_tolerance(t, v, d, tol) == check_tolerance(t, v, d, tol)


def test_tolerance_of_a_target_outside_its_own_band():
    """A (nonsensical) negative target is below its band's floor of 0: the check then examines
    every point, and still equals the reference."""
    t, v = _as_engine(np.arange(30.0), np.where(np.arange(30.0) > 10, 5.0, -1.0))
    band = T.tolerance_terms(t, v, 0.5, 1.0)
    assert band.target_outside[0] > 0
    tol = TraceTolerance(0.5, 1.0, 2.0)
    for d in (v, np.clip(v, 0, None), v + 0.7):
        assert compiled_tolerance(t, v, d, tol, band) == check_tolerance(t, v, d, tol)


# --- inside a parallel loop ---------------------------------------------------------------------

@njit(parallel=True, cache=True)
def _many(terms, band, t, target, driven, cars, max_excursion_s):
    quality = np.empty((driven.shape[0], Q.N_J2951))
    tolerance = np.empty((driven.shape[0], T.N_TOLERANCE))
    for i in prange(driven.shape[0]):
        Q.j2951_into(quality[i], terms, t, target, driven[i], cars[i, 0], cars[i, 1],
                     cars[i, 2], cars[i, 3])
        T.tolerance_into(tolerance[i], band, t, target, driven[i], max_excursion_s)
    return quality, tolerance


def test_inside_prange():
    """Many vehicles in a numba prange loop give each vehicle's own result."""
    t, v = _arrays(load_cycle("hwfet"))
    rng = np.random.default_rng(7)
    driven = np.array([_deviate(rng, t, v, m) for m in
                       ("equal", "stretches", "stops for good", "never moves", "everywhere")] * 2)
    cars = np.array([CARS[i % 3] for i in range(driven.shape[0])])
    tol = TraceTolerance()
    t, v = _as_engine(t, v)
    terms = tuple(Q.target_terms(t, v))
    band = tuple(T.tolerance_terms(t, v, tol.speed_mps, tol.time_s))
    quality, tolerance = _many(terms, band, t, v, driven, cars, tol.max_excursion_s)
    for i in range(driven.shape[0]):
        # (to rounding: the vectorised sums may be ordered differently in the parallel build)
        alone = compiled(t, v, driven[i], *cars[i], terms)
        assert quality[i] == pytest.approx(alone, rel=1e-13, abs=1e-12)
        assert ToleranceCheck.from_array(tolerance[i]) == check_tolerance(t, v, driven[i], tol)


def test_cycle_terms_are_kept_per_cycle():
    """cycle_quality_terms computes the per-cycle terms once per (times, target, tolerance): the
    same arrays (or equal copies) give the same objects, a changed target or tolerance new ones
    equal to a fresh computation."""
    t, v = _arrays(load_cycle("us06"))
    first = cycle_quality_terms(t, v)
    assert cycle_quality_terms(t.copy(), v.copy()) is first
    changed = v.copy()
    changed[100] += 0.5
    changed.flags.writeable = False          # as a cycle's arrays (one compiled specialization)
    other = cycle_quality_terms(t, changed)
    assert other is not first
    assert np.array_equal(other[0].speed_mps, Q.target_terms(t, changed).speed_mps)
    tol = TraceTolerance(1.0, 0.5, 1.0)
    terms, band = cycle_quality_terms(t, v, tol)
    assert terms is not first[0]
    assert np.array_equal(band.lower_mps, T.tolerance_terms(t, v, 1.0, 0.5).lower_mps)
