"""How the physics functions read their inputs."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["as_float"]

_FLOAT64 = np.dtype(np.float64)


def as_float(value: ArrayLike) -> Any:
    """*value* as float64: an ndarray for an array (a view when it is one already), a numpy
    scalar for a scalar.

    The same values either way; a numpy scalar's arithmetic is several times cheaper than a 0-d
    array's (about 0.14 µs an operation against 1.2 µs), which is what a function evaluated at one
    speed at a time costs: the right-hand side of an ODE solver (the full-throttle runs of
    performance and sizing). Ufuncs return numpy scalars for 0-d inputs anyway, so the results
    are those of ``np.asarray(value, dtype=float)``. The common inputs (a float64 array or
    scalar, a float) take a few tenths of a µs instead of ``np.asarray``'s.
    """
    kind = type(value)
    if kind is np.float64:
        return value
    if kind is np.ndarray and value.dtype is _FLOAT64:
        return value[()]
    if kind is float:
        return np.float64(value)
    return np.asarray(value, dtype=float)[()]
