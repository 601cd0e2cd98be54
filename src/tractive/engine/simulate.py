r"""Energy over a drive cycle: one engine, two drivers (backward and forward).

The lecture ends by announcing "variable tractive effort … depending on the driving cycle"; this is
that. Both models run the same compiled time step (:mod:`tractive.engine.kernels.loop`): given the
state (speed, position along the route, SOC) and a *demanded* end speed, it applies every limit —
the motor's envelope, the battery's power and its SOC window, regeneration limits and the low-speed
fade, the tyres' traction with weight transfer — and returns the *achieved* motion and its power
flows. The models differ only in the demand:

- ``model="backward"`` (speed-following, quasi-static): the cycle's next speed. Where that is
  beyond a limit the car drives at what it can and asks for the cycle's speed again at the next
  step (it catches up in speed as soon as it can, as FASTSim does); each such step is a trace miss.
- ``model="forward"`` (the default, as ``tractive cycle``'s): a driver model
  (:class:`tractive.engine.forward.DriverModel`) closes the loop on the speed error; the result adds
  the EPA tolerance band and the SAE J2951 drive-quality metrics (:mod:`tractive.engine.forward`).

For each step j (from sample j to j+1, duration Δt) the lecture's force terms are evaluated at the
step's mean speed v̄ = (v_j + v_{j+1})/2 with the step's acceleration a = (v_{j+1} − v_j)/Δt, so
that the inertia term's energy m_eq·a·v̄·Δt is exactly the change of kinetic energy
½m_eq(v_{j+1}² − v_j²):

.. math::

    F_{TE} = F_{RR}(\bar v) + F_G + F_{AD}(\bar v) + m_{eq}\,a,\qquad P_{wheel} = F_{TE}\,\bar v

with the grade looked up by position along the route. Then, as the power flows: the gear
(÷η_g driving, ×η_g braking), the motor's losses at its torque and speed, regenerative braking
(within the generating envelope, the battery's charge power and SOC window, a low-speed fade and
the driven axle's share; friction brakes take the rest), the auxiliary load, and the battery
(open-circuit voltage over SOC behind an internal resistance). The same code runs one vehicle
(:func:`simulate`) or thousands in parallel (:func:`simulate_many`).

Energy bookkeeping closes exactly: battery (chemical) energy = net wheel energy + gear + motor +
battery + friction-brake losses + auxiliary energy + (with the weather model on) the climate
control's and the pack heater's electrical energy.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..cycles import DriveCycle, load_cycle
from ..errors import InputError
from ..outputs.result import frozen_from_dict
from ..vehicle.files import load_vehicle
from ..vehicle.params import Vehicle
from .calls import EngineRun, backward_plan, plan, run_packed
from .forward import forward_block, forward_columns, simulate_forward
from .packing import PairMemo, check_initial_soc, pack
from .results import CycleResult, Series
from .summary import (
    DEFAULT_MODEL,
    MODELS,
    SUMMARY_KEYS,
    backward_block,
    backward_summary,
    check_model,
    summary_columns,
)

__all__ = ["DEFAULT_MODEL", "MODELS", "SUMMARY_KEYS", "CycleResult", "simulate", "simulate_many"]


Array = NDArray[np.float64]

#: The backward model's single calls, per vehicle and cycle (:func:`tractive.engine.calls.plan`).
_PLANS = PairMemo()




def _load(vehicle: Vehicle | str | os.PathLike[str] | None, cycle: Any) -> tuple[Vehicle, Any]:
    car = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
    cyc = cycle if isinstance(cycle, DriveCycle) else load_cycle(cycle)
    return car, cyc




def simulate(
    vehicle: Vehicle | str | os.PathLike[str] | None,
    cycle: DriveCycle | str | os.PathLike[str],
    *,
    model: str = DEFAULT_MODEL,
    initial_soc: float | None = None,
    driver: Any = None,
    tolerance: Any = None,
):
    r"""Simulate *vehicle* over *cycle* and account for its energy, within every limit of the car.

    Parameters
    ----------
    vehicle : Vehicle, str, path or None
        A vehicle, or what :func:`tractive.load_vehicle` takes.
    cycle : DriveCycle, str or path
        A cycle, or what :func:`tractive.load_cycle` takes (a name or a CSV file).
    model : {"forward", "backward"}
        ``forward`` (the default, as ``tractive cycle``'s): a driver follows the cycle
        (:func:`tractive.engine.forward.simulate_forward`); ``backward``: the cycle's speed is
        demanded step by step, the car catching up in speed where it could not follow.
    initial_soc : float, optional
        SOC at the start [-]; the battery's ``initial_soc`` (or ``soc_max``) when omitted.
    driver, tolerance : optional
        The forward model's :class:`~tractive.engine.forward.DriverModel` and
        :class:`~tractive.engine.drivequality.TraceTolerance` (forward only).

    Returns
    -------
    ForwardResult or CycleResult
        ``.summary`` (the ``tractive cycle`` keys and more), ``.series``, ``.to_dataframe()``,
        ``.plot()``.

    Notes
    -----
    The energy balance closes exactly (to rounding):
    E_battery = E_wheel,net + L_gear + L_motor + L_battery + L_brakes + E_aux + E_HVAC
    + E_battery_heater, the last two (``energy_hvac_j``, ``energy_battery_heater_j``) zero with
    the weather model off.
    """
    if model == "forward":
        return simulate_forward(vehicle, cycle, driver=driver, tolerance=tolerance,
                                   initial_soc=initial_soc)
    check_model(model)
    if driver is not None or tolerance is not None:
        raise InputError("driver and tolerance: only the forward model takes them")
    car, cyc = _load(vehicle, cycle)
    one = plan(_PLANS, car, cyc, initial_soc, None, backward_plan)
    one.call(*one.args)
    summary = backward_summary()(one.row.tolist(), cyc.name, "backward")
    series = Series(None, one.extra, run=EngineRun(one.packed, cyc, False, 1.0, 0.0))
    return frozen_from_dict(CycleResult, {"vehicle": car, "cycle": cyc, "summary": summary,
                                          "series": series})


def simulate_many(
    vehicles: Sequence[Vehicle],
    cycle: DriveCycle | str | os.PathLike[str],
    *,
    model: str = DEFAULT_MODEL,
    initial_soc: float | None = None,
    chunk_size: int = 1024,
):
    """Simulate many vehicles over one cycle, in parallel, in bounded memory.

    Gives the same numbers as :func:`simulate` with the same *model* for each vehicle.

    Parameters
    ----------
    vehicles : sequence of Vehicle
    cycle : DriveCycle, str or path
    model : {"forward", "backward"}
        As in :func:`simulate` (forward by default).
    initial_soc : float, optional
        As in :func:`simulate`.
    chunk_size : int, optional
        Vehicles per block: memory grows with chunk_size (a summary row per vehicle).

    Returns
    -------
    pandas.DataFrame
        One row per vehicle (in order), a ``vehicle`` column with its name, then the summary keys
        of that model (numbers; ``cycle`` and ``model`` as text).
    """
    import pandas as pd

    check_model(model)
    cars = list(vehicles) if not isinstance(vehicles, Vehicle) else [vehicles]
    if not cars:
        raise InputError("vehicles: expected at least one vehicle")
    for i, car in enumerate(cars):
        if not isinstance(car, Vehicle):
            raise InputError(
                f"vehicles[{i}]: expected a tractive.Vehicle, got {type(car).__name__}"
            )
    if isinstance(chunk_size, bool) or not (isinstance(chunk_size, int) and chunk_size > 0):
        raise InputError(f"chunk_size = {chunk_size!r}: expected a positive integer")
    _, cyc = _load(cars[0], cycle)
    check_initial_soc(cars, initial_soc)
    blocks: list[Any] = []
    for start in range(0, len(cars), chunk_size):
        block = cars[start:start + chunk_size]
        packed = pack(block, initial_soc)
        if model == "forward":

            blocks.append(forward_block(packed, block, cyc))
        else:
            raw = run_packed(packed, cyc, False, 1.0, 0.0)
            blocks.append(backward_block(raw, packed.params, cyc))
    columns: dict[str, Any] = {"vehicle": [c.name for c in cars]}
    if model == "forward":
        columns.update(forward_columns(blocks, cyc.name))
    else:
        columns.update(summary_columns(np.concatenate(blocks), cyc.name))
        columns["model"] = ["backward"] * len(cars)
    return pd.DataFrame(columns)   # one construction (an insert copies every column)
