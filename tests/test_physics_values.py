"""The physics reads its inputs with `as_float`: a scalar stays a (cheap) numpy scalar, an array
stays the array. A function evaluated one speed at a time, as an ODE solver does, gives the
numbers of the same function evaluated on the whole array."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tractive
from tractive.physics.limits import WheelForceBounds
from tractive.physics.resistance import resistance_params, resistive_forces
from tractive.physics.traction import traction_limited_force, vehicle_driven_rotating_mass
from tractive.physics.values import as_float


def test_as_float_keeps_arrays_and_makes_scalars():
    a = np.linspace(0.0, 1.0, 5)
    assert np.shares_memory(as_float(a), a)          # a view, never a copy
    assert as_float([1, 2]).dtype == np.float64 and list(as_float([1, 2])) == [1.0, 2.0]
    for x in (3, 3.0, np.float32(3.0), np.asarray(3.0)):
        y = as_float(x)
        assert isinstance(y, np.float64) and y == 3.0
    assert as_float(np.zeros((2, 3))).shape == (2, 3)
    swapped = np.array([1.5, 2.5], dtype=">f8")     # float64 of the other byte order: converted
    assert as_float(swapped).dtype == np.float64 and list(as_float(swapped)) == [1.5, 2.5]
    assert as_float(True) == 1.0 and isinstance(as_float(True), np.float64)


speeds = st.lists(st.floats(-10.0, 70.0, allow_nan=False), min_size=1, max_size=20)


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(speeds, st.floats(-0.3, 0.3), st.floats(-15.0, 15.0),
       st.sampled_from(["lecture", "tesla_model3_rwd_2022", "nissan_leaf_2016"]))
def test_one_speed_at_a_time_gives_the_arrays_numbers(v, grade, wind, name):
    car = tractive.load_vehicle(name)
    p = resistance_params(car)
    v = np.asarray(v)
    whole = resistive_forces(p, v, grade, wind)
    layout = WheelForceBounds(car, wind).layout
    args = (car.tires.friction_coefficient, car.mass_kg, car.equivalent_mass_kg, layout,
            car.body.cg_height_m, car.body.wheelbase_m)
    mdrv = vehicle_driven_rotating_mass(car)
    grip = traction_limited_force(*args, whole.total_n, grade, whole.aero_n,
                                  car.environment.gravity_mps2, mdrv)
    for i, vi in enumerate(v.tolist()):
        one = resistive_forces(p, vi, grade, wind)
        for got, want in zip(one, whole, strict=True):
            assert float(got) == pytest.approx(want[i], rel=1e-15, abs=1e-12)
        f = traction_limited_force(*args, float(one.total_n), grade, float(one.aero_n),
                                   car.environment.gravity_mps2, mdrv)
        assert float(f) == pytest.approx(grip[i], rel=1e-15, abs=1e-12)
