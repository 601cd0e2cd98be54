"""A single call of each model, and where the forward one's extra time goes.

Run from the repository root::

    python benchmarks/forward_bench.py [--repeats 40] [--batch 10] [--cycles udds,hwfet,us06]

One process, the calling thread's CPU time (``time.thread_time_ns``: on a shared machine it leaves
out the time spent waiting for a core), medians of ``--repeats`` samples of ``--batch`` calls each,
every variant interleaved sample by sample. Per cycle, for the FASTSim-matched Renault Zoe preset
and a weak car (20 kW, 100 N·m, which leaves the trace on US06):

- ``tractive.simulate(car, cycle, model=...)`` for both models: the whole call (the summary,
  for the forward model with its SAE J2951 metrics and tolerance check; the series are made on
  first read);
- the forward model's compiled call alone (``kernels.single.forward_row``: the loop, the J2951
  metrics, the tolerance check, the time missed, the summary's numbers gathered) and the
  backward model's (``backward_row``), called as the simulation calls them (their kept plans);
- the rest of a call is the Python around them: the plan's look-up, the summary, the result.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import tractive
from tractive.engine import forward as fw
from tractive.engine import simulate as sim


def compiled_calls(car, cyc):
    """The two models' compiled calls as the simulations make them: the plans they keep for
    this car and cycle (the machine code and its arguments, the summary row the output)."""
    tractive.simulate(car, cyc, model="forward")
    tractive.simulate(car, cyc, model="backward")
    fplan, bplan = fw._PLANS.peek(car, cyc), sim._PLANS.peek(car, cyc)

    def forward() -> None:
        fplan.call(*fplan.args)

    def backward() -> None:
        bplan.call(*bplan.args)

    return forward, backward


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--batch", type=int, default=10)
    ap.add_argument("--cycles", default="udds,hwfet,us06")
    opts = ap.parse_args()
    cars = {"zoe": tractive.load_vehicle("renault_zoe_ze50_2022"),
            "weak": tractive.load_vehicle(None).with_updates(
                {"motor.peak_power_w": 20000.0, "motor.peak_torque_nm": 100.0})}
    cases = {}
    for name in opts.cycles.split(","):
        cyc = tractive.load_cycle(name.strip())
        for label, car in cars.items():
            fwd, bwd = compiled_calls(car, cyc)
            cases[(label, cyc.name)] = {
                "forward": lambda car=car, cyc=cyc: tractive.simulate(car, cyc, model="forward"),
                "backward": lambda car=car, cyc=cyc: tractive.simulate(car, cyc,
                                                                       model="backward"),
                "forward compiled": fwd, "backward compiled": bwd}
    samples = {(case, k): [] for case, fns in cases.items() for k in fns}
    for fns in cases.values():
        for f in fns.values():
            for _ in range(3):
                f()
    load = os.getloadavg()[0]
    for _ in range(opts.repeats):
        for case, fns in cases.items():
            for k, f in fns.items():
                t0 = time.thread_time_ns()
                for _ in range(opts.batch):
                    f()
                samples[(case, k)].append((time.thread_time_ns() - t0) / opts.batch / 1e3)
    print(f"load average {load:.2f} before, {os.getloadavg()[0]:.2f} after; thread-time medians "
          f"of {opts.repeats} samples of {opts.batch} calls [µs]")
    print(f"{'car, cycle':16} {'forward':>9} {'backward':>9} {'fwd/bwd':>8} {'fwd comp.':>10} "
          f"{'bwd comp.':>10} {'fwd Python':>11} {'bwd Python':>11}")
    for case in cases:
        m = {k: statistics.median(samples[(case, k)]) for k in cases[case]}
        print(f"{case[0] + ', ' + case[1]:16} {m['forward']:9.1f} {m['backward']:9.1f} "
              f"{m['forward'] / m['backward']:8.3f} {m['forward compiled']:10.1f} "
              f"{m['backward compiled']:10.1f} {m['forward'] - m['forward compiled']:11.1f} "
              f"{m['backward'] - m['backward compiled']:11.1f}")


if __name__ == "__main__":
    main()
