r"""The battery's half of a step taken from the table of steps on the trace (numba).

A step on the trace of a level route without the weather has its SOC-independent half in the
table (:mod:`tractive.engine.kernels.trace`): the bus power P_bus and what the battery must allow
for it (the row's class). What is left is the battery's: the bounds of the moment, the terminal
power P_term = P_bus + P_served (the HVAC and heater fed first; 0 without the weather), the
current and the SOC at the end of the step
(:func:`~tractive.engine.kernels.battery.battery_update`),

.. math::

    I = \frac{2P_{term}}{V_{oc} + \sqrt{V_{oc}^2 - 4R_{eff}P_{term}}},\qquad
    SOC \leftarrow SOC - I\,\Delta t/Q,\qquad P_{chem} = P_{term} + R I^2

(the equations of :mod:`tractive.engine.kernels.loop`), the depleted flag, and the step's battery
energies written to the table's rows. Two functions, inlined where they are called:
:func:`table_step` checks the bounds and takes the step with :func:`battery_of_step`, which the
callers also call alone where the bus power is certainly within the bounds
(:func:`~tractive.engine.kernels.battery.within_bounds`). The loop's step
(:func:`tractive.engine.kernels.loop.drive`) and the grouped pass over several vehicles
(:mod:`tractive.engine.kernels.group`) run the very same operations, so the same numbers bit for
bit.
"""

from __future__ import annotations

from numba import njit

from . import trace as tr
from .battery import battery_update
from .step import SLACK


@njit(cache=True, inline="always", error_model="numpy")
def table_step(tab, j, p_avail, p_chg, served, soc, seg, ocv, r_eff, soc_bound, p_soc, soc_lo,
               depleted, d, res, cap, inv_cap, soc_min, soc_max, aux, cs, slope, icept):
    """Take step j (a row of class ≥ 0) from the table *tab* if the battery's bounds allow it.

    Parameters
    ----------
    tab : ndarray (N_TRACE, m)
        The steps on the trace (:func:`~tractive.engine.kernels.trace.trace_table`); rows
        T_CHEM, T_LBATT and T_AUX of column j are written when the step is taken.
    j : int
        The step.
    p_avail, p_chg, served : float
        The most terminal power [W] left for the drive, the most charge power [W], the power
        served to the HVAC and the heater [W]
        (:func:`~tractive.engine.kernels.battery.battery_limits`).
    soc, seg, ocv, r_eff : float, int, float, float
        The SOC at the start of the step, its OCV segment, V_oc [V] and R_eff [Ω].
    soc_bound, p_soc : bool, float
        Whether P_avail is the window's P_SOC, and P_SOC [W].
    soc_lo : float
        The bottom of the usable window [-].
    depleted : float
        The depleted flag so far (0 or 1).
    d, res, cap, inv_cap, soc_min, soc_max, aux : float
        The step's duration [s], R [Ω], Q [C] and 1/Q, the SOC window [-], the auxiliaries [W].
    cs, slope, icept : ndarray
        The OCV curve in segments.

    Returns
    -------
    (taken, soc, depleted) : (bool, float, float)
        Whether the step was taken from the table (P_bus ≤ P_avail·(1 + slack) + 1 nW;
        P_bus ≤ P_avail for class ≠ 0; P_bus ≥ −P_charge for class 2; the caller checks that the
        car is on the trace and that the row's class is ≥ 0, i.e. that no SOC-independent limit
        binds), the SOC at its end and the depleted flag (unchanged when it was not).
    """
    p_bus, cls = tab[tr.T_BUS, j], tab[tr.T_CLASS, j]
    taken = p_bus <= p_avail * (1.0 + SLACK) + 1e-9 and (cls == 0.0 or p_bus <= p_avail) \
        and (cls != 2.0 or p_bus >= -p_chg)
    if taken:
        p_term = p_bus + served
        if soc_bound and p_term >= p_soc * (1.0 - 1e-9):
            depleted = 1.0
        soc, depleted = battery_of_step(tab, j, p_term, soc, seg, ocv, r_eff, soc_lo, depleted,
                                        d, res, cap, inv_cap, soc_min, soc_max, aux, cs, slope,
                                        icept)
    return taken, soc, depleted


@njit(cache=True, inline="always", error_model="numpy")
def battery_of_step(tab, j, p_term, soc, seg, ocv, r_eff, soc_lo, depleted, d, res, cap, inv_cap,
                    soc_min, soc_max, aux, cs, slope, icept):
    """The battery's half of step j taken from the table at terminal power *p_term* [W]: the
    SOC at its end and the depleted flag (set when the SOC reaches *soc_lo* discharging);
    rows T_CHEM, T_LBATT and T_AUX of column j written. The arguments are
    :func:`table_step`'s; the loop calls it alone where
    :func:`~tractive.engine.kernels.battery.within_bounds` holds (the step then certainly
    within the battery's bounds and short of P_SOC)."""
    current, soc = battery_update(p_term, soc, seg, ocv, r_eff, d, res, cap, inv_cap, soc_min,
                                  soc_max, cs, slope, icept)
    loss_batt = res * current * current
    if soc <= soc_lo + 1e-12 and p_term > 0.0:
        depleted = 1.0
    tab[tr.T_CHEM, j] = (p_term + loss_batt) * d
    tab[tr.T_LBATT, j] = loss_batt * d
    tab[tr.T_AUX, j] = aux * d
    return soc, depleted
