"""The one result protocol (tractive.outputs.result): every result class of the studies derives
from Result and honours it — a summary dict, series of equal length, to_dataframe() with those
columns in that order, plot(ax) drawing on the axes it is given.

Every class of tractive.studies with a table or a figure is found by walking the package, so a new
result class that does not derive from Result, or that this file builds no instance of, fails here.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import matplotlib
import numpy as np
import pandas as pd
import pytest

import tractive
import tractive.studies
from tractive.cycles import DriveCycle
from tractive.errors import InputError
from tractive.outputs.result import Result, check_result, figure_axes, series_frame
from tractive.studies.calibrate import calibrate
from tractive.studies.range import ambient_range, cruise_range, cycle_range
from tractive.studies.sizing import SizingTargets, size_powertrain
from tractive.studies.sweep.results import StreamedSweep, SweepResult
from tractive.studies.sweep.run import stream_sweep, sweep
from tractive.studies.tradeoff import TradeoffResult

matplotlib.use("Agg")

LECTURE = tractive.load_vehicle("lecture")
#: A small pack, so that the repeated-cycle ranges end after a few repetitions.
SMALL = LECTURE.with_updates({"battery.usable_energy_kwh": 0.3})
#: 30 s: up to 36 km/h and back to rest.
SHORT = DriveCycle([0.0, 10.0, 20.0, 30.0], [0.0, 10.0, 10.0, 0.0], name="short")

#: Classes with a table or a figure that are not results of one study: the lecture's study draws
#: several named figures (``plot(figure, ax)``), each an EffortResult's.
NOT_RESULTS = {"LectureStudy"}


def _study_classes() -> set[type]:
    found = set()
    for info in pkgutil.walk_packages(tractive.studies.__path__, "tractive.studies."):
        module = importlib.import_module(info.name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if (cls.__module__ == module.__name__ and cls.__name__ not in NOT_RESULTS
                    and (hasattr(cls, "to_dataframe") or hasattr(cls, "plot"))):
                found.add(cls)
    return found


#: A two-by-two grid: the smallest sweep with a heat map.
VARY = ["mass_kg=1200,1400", "body.drag_coefficient=0.25,0.3"]
HEATMAP = ("mass_kg", "body.drag_coefficient", "consumption_battery_wh_per_km")


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> list:
    curve = tractive.coastdown_curve(LECTURE, 25.0)
    table = tmp_path_factory.mktemp("sweep") / "sweep.csv"
    return [
        tractive.tractive_effort(LECTURE, np.linspace(0.0, 30.0, 7)),
        tractive.accelerate(LECTURE, 120.0),
        tractive.accel_study(LECTURE, motor_torques_nm=[100.0, 120.0]),
        tractive.simulate_effort(LECTURE, motor_torque_nm=120.0, target_mps=20.0),
        tractive.performance(LECTURE),
        cycle_range(LECTURE, SHORT),
        tractive.repeat_range(SMALL, SHORT),
        ambient_range(SMALL, "udds", (20.0, 23.0)),
        cruise_range(LECTURE, (40.0, 60.0, 80.0), duration_s=60.0),
        curve,
        tractive.fit_coastdown(curve.time_s, curve.speed_mps, LECTURE.mass_kg),
        size_powertrain(LECTURE, SizingTargets(top_speed_kmh=120.0)),
        # a motor study's shape (running one takes minutes: tests/test_tradeoff.py does)
        TradeoffResult("motor", LECTURE, "udds", "motor_peak_power_kw", ("time_0_100_kmh_s",),
                       pd.DataFrame({"motor_peak_power_kw": [60.0, 80.0],
                                     "time_0_100_kmh_s": [11.2, 8.9],
                                     "trace_met": [True, True]})),
        sweep(LECTURE, VARY, SHORT),
        calibrate(LECTURE, [("udds", 140.0), ("hwfet", 150.0)]),
        stream_sweep(LECTURE, VARY, SHORT, out=table, heatmaps=[HEATMAP]),
    ]


def test_every_result_class_derives_from_result_and_is_built_here(results):
    classes = _study_classes()
    assert len(classes) >= 12, classes
    assert {c for c in classes if not issubclass(c, Result)} == set()
    assert {type(r) for r in results} == classes


def test_every_result_honours_the_protocol(results):
    problems = {type(r).__name__: check_result(r) for r in results}
    assert {k: v for k, v in problems.items() if v} == {}


@pytest.mark.filterwarnings("ignore:Tight layout not applied")   # a small test figure
@pytest.mark.parametrize("model", ["backward", "forward"])
def test_the_engines_results_honour_the_protocol_too(model):
    """CycleResult and ForwardResult: four panels for the overview, one for another kind."""
    from matplotlib.figure import Figure

    result = tractive.simulate(LECTURE, SHORT, model=model)
    assert isinstance(result, Result) and check_result(result) == []
    frame = result.to_dataframe()
    assert list(frame.columns) == list(result.series) and len(frame) == SHORT.time_s.size
    one = Figure().subplots()
    assert result.plot(ax=one, kind="speed") is one
    with pytest.raises(InputError, match="ax: 1 axes given; expected four"):
        result.plot(ax=[one])
    with pytest.raises(InputError, match="kind 'bogus'"):
        result.plot(ax=one, kind="bogus")


def test_a_streamed_sweep_reads_its_table_back(results, tmp_path):
    memory, streamed = _of(results, SweepResult), _of(results, StreamedSweep)
    back = streamed.to_dataframe()
    assert list(back.columns) == list(memory.table.columns)
    np.testing.assert_allclose(back["energy_battery_j"], memory.table["energy_battery_j"],
                               rtol=1e-15)
    ax = streamed.plot()                                 # the heat map it kept
    assert HEATMAP[2] in ax.get_title()
    nothing = stream_sweep(LECTURE, VARY, SHORT)
    with pytest.raises(InputError, match="wrote no table"):
        nothing.to_dataframe()
    one_key = sweep(LECTURE, ["mass_kg=1200,1400"], SHORT)
    with pytest.raises(InputError, match="a heat map needs two varied parameters"):
        one_key.plot()


def test_to_dataframe_is_the_series(results):
    for r in results:
        frame, series = r.to_dataframe(), r.series
        for key, column in series.items():
            values = frame[key].to_numpy()
            expected = np.asarray(column)
            if expected.dtype.kind == "f":
                np.testing.assert_array_equal(values.astype(float), expected, err_msg=key)
            else:
                assert list(values) == list(expected), (type(r).__name__, key)


def _of(results, cls):
    return next(r for r in results if isinstance(r, cls))


def test_plot_without_axes_makes_a_figure_with_the_panels(results):
    import matplotlib.pyplot as plt

    perf = _of(results, tractive.PerformanceResult)
    axes = figure_axes(None, 2, (6.0, 3.0))
    assert len(axes) == 2 and axes[0].figure is axes[1].figure
    assert tuple(axes[0].figure.get_size_inches()) == (6.0, 3.0)
    fig = perf.plot()
    assert len(fig.axes) == 2
    plt.close("all")


def test_plot_refuses_another_number_of_axes(results):
    from matplotlib.figure import Figure

    one = Figure().subplots()
    with pytest.raises(InputError, match="ax: 1 axes given; expected two"):
        _of(results, tractive.PerformanceResult).plot(ax=[one])
    with pytest.raises(InputError, match="ax: 2 axes given; expected one"):
        _of(results, tractive.EffortResult).plot(ax=[one, one])


def test_check_result_finds_what_is_missing():
    class Broken(Result):
        @property
        def summary(self):
            return {"a": 1}

        @property
        def series(self):
            return {"x": [1.0, 2.0], "y": [1.0]}

        def _draw(self, ax):
            return ax

    problems = check_result(Broken())
    assert any("different lengths" in p for p in problems), problems
    assert any("drew nothing" in p for p in problems), problems


def test_series_frame_keeps_order_and_values():
    frame = series_frame({"b": [1, 2], "a": ["x", "y"]})
    assert list(frame.columns) == ["b", "a"]
    pd.testing.assert_frame_equal(frame, pd.DataFrame({"b": [1, 2], "a": ["x", "y"]}))


@pytest.mark.parametrize("model", ["backward", "forward"])
def test_the_engines_results_compare_by_what_was_simulated(model):
    """Two runs of the same vehicle over the same cycle are equal (vehicle, cycle and summary);
    another cycle is not; the series, made on first read, take no part (and raise nothing)."""
    first = tractive.simulate("lecture", "hwfet", model=model)
    again = tractive.simulate("lecture", "hwfet", model=model)
    assert first == again and first is not again
    first.series["speed_mps"]                        # one made, the other not: still equal
    assert first == again
    assert first != tractive.simulate("lecture", "udds", model=model)


def test_frozen_from_dict_is_the_constructors_object_and_stays_frozen():
    import dataclasses

    from tractive.outputs.result import frozen_from_dict

    @dataclasses.dataclass(frozen=True)
    class Pair:
        left: float
        right: tuple

    values = {"left": 1.5, "right": (2, 3)}
    made = frozen_from_dict(Pair, values)
    assert made == Pair(1.5, (2, 3)) and vars(made) is values and made.right is values["right"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.left = 2.0
