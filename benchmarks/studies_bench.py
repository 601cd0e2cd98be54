"""The studies a user waits for: a full-throttle run, performance, sizing, the report, the app.

Run from the repository root::

    python benchmarks/studies_bench.py [--repeats 7] [--vehicle renault_zoe_ze50_2022] [--json F]

One process, wall clock, medians of ``--repeats`` runs of each (after one warm-up run, so that
imports and compiled kernels are not counted):

- ``full_throttle``: the run from rest to the top speed (DOP853 on the dynamic equation with
  every limit: :func:`tractive.studies.performance.full_throttle`);
- ``performance``: 0–100 km/h, top speed and start grade (:func:`tractive.performance`);
- ``size_own_targets``: :func:`tractive.studies.sizing.size_powertrain` to the car's own figures
  (the report's round trip);
- ``report``: :func:`tractive.report.build_report` for the vehicle, every section, to a
  temporary folder (fewer repeats: ``--report-repeats``);
- ``app_slider_move``: with Streamlit installed, one slider move on the app's drive-cycle tab
  (Streamlit's ``AppTest``: the script's run, its figure included, without a browser).

The machine and its load average are printed with the numbers: on a shared VM only numbers of
one process, or interleaved pairs, compare. To compare with an older version, run the same
command with ``PYTHONPATH=<that version's src>``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import tractive

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sweep_bench import machine  # the machine as the other benchmarks print it


def _median_s(run: Callable[[], Any], repeats: int) -> float:
    run()                                              # warm-up: imports, compiled kernels
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _app_move(repeats: int) -> float | None:
    try:
        from streamlit.testing.v1 import AppTest
    except ImportError:
        return None
    from tractive.app import SCRIPT

    at = AppTest.from_file(str(SCRIPT), default_timeout=300)
    at.run()
    at.session_state["tab"] = "Drive cycle: energy and range"
    at.run()
    values = iter([0.27 + 0.01 * (i % 20) for i in range(10 * repeats + 10)])
    return _median_s(lambda: at.slider(key="cd").set_value(next(values)).run(), repeats)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--report-repeats", type=int, default=3)
    parser.add_argument("--vehicle", default="renault_zoe_ze50_2022")
    parser.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.report_repeats < 1:
        parser.error("--repeats and --report-repeats: expected at least 1")

    from tractive.report import build_report
    from tractive.report.sizing import own_targets
    from tractive.studies.performance import full_throttle
    from tractive.studies.sizing import size_powertrain

    car = tractive.load_vehicle(args.vehicle)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        numbers = {
            "full_throttle_s": _median_s(lambda: full_throttle(car), args.repeats),
            "performance_s": _median_s(lambda: tractive.performance(car), args.repeats),
            "size_own_targets_s": _median_s(
                lambda: size_powertrain(car, own_targets(car), rtol=1e-3), args.repeats),
            "report_s": _median_s(
                lambda: build_report(car, Path(tmp) / f"r{time.perf_counter_ns()}"),
                args.report_repeats),
            "app_slider_move_s": _app_move(args.repeats),
        }
    info = {**machine(), "tractive": tractive.__file__, "vehicle": car.name,
            "load_before": load, "load_after": os.getloadavg()[0]}
    print(f"{info['vehicle']}; {info['cpu']}, {info['usable_cores']} cores, Python "
          f"{info['python']}; load average {info['load_before']:.2f} before, "
          f"{info['load_after']:.2f} after; medians")
    for key, value in numbers.items():
        shown = "(Streamlit not installed)" if value is None else f"{value:8.3f} s"
        print(f"  {key[:-2]:<20s} {shown}")
    if args.json is not None:
        args.json.write_text(json.dumps({"numbers": numbers, "machine": info}, indent=2) + "\n",
                             encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
