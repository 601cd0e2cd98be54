"""A result read from several threads at once (an app's sessions sharing a cache, a thread pool):
its series are made once and every thread reads the same numbers."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import tractive
from tractive.engine.forward import FORWARD_SERIES_KEYS
from tractive.engine.results import Series

THREADS = 8


def _together(read):
    """*read()* from THREADS threads released at the same moment."""
    start = threading.Barrier(THREADS)

    def one(_):
        start.wait()
        return read()

    with ThreadPoolExecutor(max_workers=THREADS) as pool:
        return list(pool.map(one, range(THREADS)))


def test_a_series_is_made_once_however_many_threads_read_it_first():
    rows = tractive.simulate("lecture", "udds", model="forward").series.table().copy()
    calls = {"make": 0, "fill": 0}

    def make():
        calls["make"] += 1
        time.sleep(0.05)             # widen the window in which a second thread would make too
        return rows.copy()

    def fill(table):
        calls["fill"] += 1
        time.sleep(0.05)

    series = Series(None, {}, FORWARD_SERIES_KEYS, fill=fill, make=make)
    speeds = _together(lambda: series["speed_mps"])
    limits = _together(lambda: series["force_drive_limit_n"])
    assert calls == {"make": 1, "fill": 1}
    assert all(s is speeds[0] or np.array_equal(s, speeds[0]) for s in speeds)
    assert all(np.array_equal(x, limits[0]) for x in limits)
    assert not series.table().flags.writeable


def test_threads_reading_one_result_get_the_single_threaded_numbers():
    for model in ("backward", "forward"):
        want = tractive.simulate("lecture", "us06", model=model).to_dataframe()
        shared = tractive.simulate("lecture", "us06", model=model)
        frames = _together(shared.to_dataframe)
        assert all(f.equals(want) for f in frames), model
