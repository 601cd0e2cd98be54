"""What is promised immutable stays so: a result's series arrays (before and after its limit
columns are filled), a copied or unpickled drive cycle's arrays, and the driver's gains and the
tolerance band, which refuse bools as the rest of the package does."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

import tractive
from tractive import DriveCycle, DriverModel, InputError
from tractive.engine.drivequality import TraceTolerance
from tractive.engine.forward import FORWARD_SERIES_KEYS
from tractive.engine.packing import compiled
from tractive.engine.results import _LIMIT_COLUMNS, Series

MODELS = ("forward", "backward")


def _assert_read_only(arr: np.ndarray, key: str) -> None:
    assert not arr.flags.writeable, key
    with pytest.raises(ValueError):
        arr[:] = 0.0


# ---- a result's series ----------------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_every_series_array_is_read_only_before_and_after_the_limits_are_filled(model):
    r = tractive.simulate("lecture", "hwfet", model=model)
    speed = r.series["speed_mps"]            # before the table's limit columns are filled
    kept = speed.copy()
    _assert_read_only(speed, "speed_mps")
    np.testing.assert_array_equal(r.series["speed_mps"], kept)
    if model == "forward":
        np.testing.assert_array_equal(r.driven.speed_mps, kept)
    early = {k: r.series[k] for k in r.series if k not in _LIMIT_COLUMNS}
    for key, arr in early.items():
        _assert_read_only(arr, key)
    if "force_drive_limit_n" in r.series:    # the forward model's: reading one fills them
        assert np.all(r.series["force_drive_limit_n"][1:] > 0.0)
    assert not r.series.table().flags.writeable  # filled (the backward model's: here)
    for key, arr in early.items():           # handed out before the fill: still read-only
        _assert_read_only(arr, key)
    for key in r.series:                     # and every array after it
        _assert_read_only(r.series[key], key)
    np.testing.assert_array_equal(speed, kept)


def test_the_limit_columns_are_filled_whichever_is_read_first():
    by_key = tractive.simulate("lecture", "us06", model="forward")
    by_table = tractive.simulate("lecture", "us06", model="forward")
    by_table.series.table()
    assert _LIMIT_COLUMNS <= set(by_key.series)
    for key in sorted(_LIMIT_COLUMNS):
        got = by_key.series[key]
        _assert_read_only(got, key)
        np.testing.assert_array_equal(got, by_table.series[key])
        assert np.any(got != 0.0), key


def test_the_fill_writes_the_table_after_read_only_views_were_handed_out():
    rows = tractive.simulate("lecture", "udds", model="forward").series.table().copy()
    column = compiled().SERIES_INDEX["force_drive_limit_n"]
    blank = rows.copy()
    blank[:, column] = 0.0

    def fill(table):
        table[:, column] = rows[:, column]       # the fill writes the table itself

    time = np.arange(len(rows), dtype=float)     # a writable extra array
    series = Series(None, {"time_s": time}, FORWARD_SERIES_KEYS, fill=fill, make=blank.copy)
    speed = series["speed_mps"]                  # before the fill
    _assert_read_only(speed, "speed_mps")
    _assert_read_only(series["time_s"], "time_s")
    assert time.flags.writeable                  # the owner's array is left as it was
    np.testing.assert_array_equal(series["time_s"], time)
    limit = series["force_drive_limit_n"]
    np.testing.assert_array_equal(limit, rows[:, column])
    _assert_read_only(limit, "force_drive_limit_n")
    _assert_read_only(speed, "speed_mps")
    np.testing.assert_array_equal(speed, rows[:, compiled().SERIES_INDEX["speed_mps"]])


# ---- a copied or unpickled drive cycle ------------------------------------------------------

def _graded() -> DriveCycle:
    base = tractive.load_cycle("udds")
    grade = 0.03 * np.sin(np.linspace(0.0, 6.0, len(base)))
    return DriveCycle(base.time_s, base.speed_mps, grade, name="udds graded",
                      provenance="udds with a test grade")


COPIES = {
    "deepcopy": copy.deepcopy,
    "copy": copy.copy,
    "pickle": lambda c: pickle.loads(pickle.dumps(c)),
}


@pytest.mark.parametrize("how", sorted(COPIES))
def test_a_copied_cycle_is_read_only_and_equal(how):
    orig = _graded()
    want = orig.stats                            # a cached value, computed before the copy
    made = COPIES[how](orig)
    assert isinstance(made, DriveCycle) and made is not orig
    for name in ("time_s", "speed_mps", "grade"):
        arr = getattr(made, name)
        _assert_read_only(arr, name)
        np.testing.assert_array_equal(arr, getattr(orig, name))
    assert (made.name, made.provenance) == (orig.name, orig.provenance)
    assert made.stats == want
    for name in ("dt_s", "distance_m", "elevation_m", "step_grade"):
        np.testing.assert_array_equal(getattr(made, name), getattr(orig, name))
        _assert_read_only(getattr(made, name), name)


def _numbers(summary):
    return {k: v for k, v in summary.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)}


@pytest.mark.parametrize("how", sorted(COPIES))
def test_a_copied_cycle_simulates_to_the_same_numbers(how):
    car = tractive.load_vehicle("lecture")
    orig = _graded()
    made = COPIES[how](orig)
    for model in MODELS:
        want = _numbers(tractive.simulate(car, orig, model=model).summary)
        got = _numbers(tractive.simulate(car, made, model=model).summary)
        assert got.keys() == want.keys()
        assert all(got[k] == want[k] or (math.isnan(got[k]) and math.isnan(want[k]))
                   for k in want), model


# ---- bools refused as gains and tolerances --------------------------------------------------

@pytest.mark.parametrize(("kwargs", "field"), [
    ({"proportional_gain_per_s": True}, "driver.proportional_gain_per_s"),
    ({"integral_gain_per_s2": False}, "driver.integral_gain_per_s2"),
])
def test_the_driver_refuses_a_bool_gain(kwargs, field):
    value = next(iter(kwargs.values()))
    with pytest.raises(InputError) as err:
        DriverModel(**kwargs)
    assert str(err.value).startswith(f"{field} = {value!r}: expected a finite gain")


def test_the_driver_still_takes_numbers():
    assert DriverModel(1, 0) == DriverModel(1.0, 0.0)


@pytest.mark.parametrize("name", ["speed_mps", "time_s", "max_excursion_s"])
@pytest.mark.parametrize("value", [True, False])
def test_the_tolerance_refuses_a_bool(name, value):
    with pytest.raises(InputError) as err:
        TraceTolerance(**{name: value})
    assert str(err.value) == f"tolerance.{name} = {value!r}: expected a finite value ≥ 0"


def test_the_tolerance_still_takes_numbers():
    assert TraceTolerance(1, 0, 2) == TraceTolerance(1.0, 0.0, 2.0)
