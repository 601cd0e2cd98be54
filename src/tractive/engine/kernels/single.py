"""One vehicle over one cycle without a series, its summary row written in the order of its keys.

The calls :func:`tractive.simulate` makes for a single vehicle. Each runs the loop as
:func:`~tractive.engine.kernels.loop.run_one` (backward) or
:func:`~tractive.engine.kernels.loop.run_one_forward` (forward, with the J2951 metrics, the
tolerance check and the time missed) into an array of its own, then gathers what the summary
shows into *row* by *order* (``row[i] = out[order[i]]``: every number of the summary in the
order of its keys, then what else the caller reads; :class:`tractive.engine.summary.
SingleSummary` makes the order), and computes the keys that are not the engine's
(:func:`finish`). Both are here, not in numpy on the Python side, because
the call's Python side is what a cold cache makes slow: right after another program has run
(FASTSim's batch, in ``benchmarks/engine_bench.py``) one ``numpy.take`` and one ``numpy.empty``
cost ~45 µs between them, and the Python that made the summary from the row took ~37 µs
more; here the gather and the computed keys take well under a microsecond.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ...units import MPS_TO_KMH, WH_TO_J
from .loop import N_SUMMARY, run_alone, run_one_forward

#: Where a summary row holds what :func:`finish` reads and computes (one record per kind of row,
#: made by :class:`tractive.engine.summary.SingleSummary`): the distance driven, the battery's
#: and the grid's energy, the depletion flag and the value that says the trace was met (nonzero,
#: or zero with ``met_if_zero`` 1), which it reads; the duration, the two consumptions,
#: ``trace_met``, the start SOC, the target and missed distances, which it writes; and up to two
#: values in m/s that the summary gives in km/h (−1: none).
SLOTS = np.dtype([(name, np.intp) for name in (
    "distance", "energy_battery", "energy_grid", "depleted", "met_source", "met_if_zero",
    "duration", "consumption_battery", "consumption_grid", "trace_met", "soc_start", "target",
    "missed", "kmh_0", "kmh_1")])


@njit(cache=True, error_model="numpy")
def finish(row, slots, soc_start, duration_s, target_m):
    r"""The computed values of a summary row, in place (*slots*: :data:`SLOTS`, one record):

    .. math::

        c = \frac{E}{3600\,\mathrm{J/Wh}}\Big/\frac{d}{1000\,\mathrm{m/km}}\ [\mathrm{Wh/km}]
        \ (\text{NaN where } d = 0),\qquad d_{missed} = d_{target} - d

    ``trace_met`` 1.0 where the met value says so and the battery is not depleted, else 0.0;
    the start SOC, the cycle's duration [s] and distance [m] as given; km/h = m/s × 3.6."""
    s = slots[0]
    d = row[s.distance]
    if d > 0.0:
        row[s.consumption_battery] = row[s.energy_battery] / WH_TO_J / (d / 1000.0)
        row[s.consumption_grid] = row[s.energy_grid] / WH_TO_J / (d / 1000.0)
    else:
        row[s.consumption_battery] = row[s.consumption_grid] = np.nan
    met = (row[s.met_source] != 0.0) != (s.met_if_zero != 0)
    row[s.trace_met] = 1.0 if met and row[s.depleted] == 0.0 else 0.0
    row[s.soc_start] = soc_start
    row[s.duration] = duration_s
    row[s.target] = target_m
    row[s.missed] = target_m - d
    if s.kmh_0 >= 0:
        row[s.kmh_0] *= MPS_TO_KMH
    if s.kmh_1 >= 0:
        row[s.kmh_1] *= MPS_TO_KMH


@njit(cache=True, error_model="numpy")
def gather(out, order, row):
    """``row[i] = out[order[i]]`` for every i of *order*."""
    for i in range(order.size):
        row[i] = out[order[i]]


@njit(cache=True, error_model="numpy")
def backward_row(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, order,
                 slots, duration_s, target_m, row):
    """The backward model's run of the vehicle of row 0 of *params* (the numbers of
    :func:`~tractive.engine.kernels.loop.run_one` without a series), its engine summary
    gathered into *row* by *order* and finished (:func:`finish`) with the cycle's duration [s]
    and distance [m]."""
    off = dt.size < 0                   # False as a run-time value (see group.many_flags)
    summary = np.empty(N_SUMMARY)
    run_alone(dt, target, route, params, mspd, mtrq, meff, mgen, osoc, ov, dsoc, dv, off,
               1.0, 0.0, summary, np.empty(target.size), off)
    gather(summary, order, row)
    finish(row, slots, params[0].soc_start, duration_s, target_m)


@njit(cache=True, error_model="numpy")
def forward_row(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen, osoc,
                ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, size, order, slots, duration_s,
                target_m, row):
    """:func:`~tractive.engine.kernels.loop.run_one_forward` into an output of *size* numbers
    (the engine's summary, J2951, the tolerance check, the time missed), gathered into *row*
    by *order* and finished (:func:`finish`)."""
    out = np.empty(size)
    run_one_forward(time_s, dt, target, distance_m, route, params, mspd, mtrq, meff, mgen, osoc,
                    ov, dsoc, dv, kp, ki, terms, band, max_excursion_s, out)
    gather(out, order, row)
    finish(row, slots, params[0].soc_start, duration_s, target_m)
