"""One vehicle over one cycle without a series, its summary row written in the order of its keys.

The calls :func:`tractive.simulate` makes for a single vehicle. Each runs the loop as
:func:`~tractive.engine.kernels.loop.run_one` (backward) or
:func:`~tractive.engine.kernels.loop.run_one_forward` (forward, with the J2951 metrics, the
tolerance check and the time missed) into an array of its own, then gathers what the summary
shows into *row* by *order* (``row[i] = out[order[i]]``: every number of the summary in the
order of its keys, then what else the caller reads; :class:`tractive.engine.summary.
SingleSummary` makes the order). The gather is here, not in numpy on the Python side, because
the call's Python side is what a cold cache makes slow: right after another program has run
(FASTSim's batch, in ``benchmarks/engine_bench.py``) one ``numpy.take`` and one ``numpy.empty``
cost ~40 µs between them, a loop over 80 numbers here well under one.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .loop import N_SUMMARY, run_alone, run_one_forward


@njit(cache=True, error_model="numpy")
def gather(out, order, row):
    """``row[i] = out[order[i]]`` for every i of *order*."""
    for i in range(order.size):
        row[i] = out[order[i]]


@njit(cache=True, error_model="numpy")
def backward_row(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, order,
                 row):
    """The backward model's run of the vehicle of row 0 of *params* (the numbers of
    :func:`~tractive.engine.kernels.loop.run_one` without a series), its engine summary
    gathered into *row* by *order*."""
    off = dt.size < 0                   # False as a run-time value (see group.many_flags)
    summary = np.empty(N_SUMMARY)
    run_alone(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, off,
               1.0, 0.0, summary, np.empty(target.size), off)
    gather(summary, order, row)


@njit(cache=True, error_model="numpy")
def forward_row(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen, osoc,
                ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, size, order, row):
    """:func:`~tractive.engine.kernels.loop.run_one_forward` into an output of *size* numbers
    (the engine's summary, J2951, the tolerance check, the time missed), gathered into *row*
    by *order*."""
    out = np.empty(size)
    run_one_forward(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen, osoc,
                    ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, out)
    gather(out, order, row)
