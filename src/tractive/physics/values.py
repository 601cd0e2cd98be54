"""How the physics functions read their inputs."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["as_float"]


def as_float(value: ArrayLike) -> Any:
    """*value* as float64: an ndarray for an array (a view when it is one already), a numpy
    scalar for a scalar.

    The same values either way; a numpy scalar's arithmetic is several times cheaper than a 0-d
    array's (about 0.14 µs an operation against 1.2 µs), which is what a function evaluated at one
    speed at a time costs: the right-hand side of an ODE solver (the full-throttle runs of
    performance and sizing). Ufuncs return numpy scalars for 0-d inputs anyway, so the results
    are those of ``np.asarray(value, dtype=float)``.
    """
    return np.asarray(value, dtype=float)[()]
