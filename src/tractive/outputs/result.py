"""The shape every result of a study shares: ``summary``, ``series``, ``to_dataframe()`` and
``plot(ax=None)``.

A result class derives from :class:`Result` and gives

- ``summary``: a dict of plain values (the keys of the command's ``--json``), a property or a
  dataclass field;
- ``series``: its table as named columns of equal length (a dict of arrays or lists; the
  columns and their order are those of ``to_dataframe()``);
- ``_draw(ax, **options)``: draw on the axes it is given and return them;
- optionally ``PANELS`` (how many axes ``plot`` draws on, default 1) and ``FIGSIZE`` (the size
  of the figure ``plot`` makes when it is given no axes [in]).

:class:`Result` implements the rest once: ``to_dataframe()`` is the ``series`` as a
:class:`pandas.DataFrame` (:func:`series_frame`), and ``plot(ax=None, **options)`` takes the
axes it is given, checked against ``PANELS``, or makes a new figure with that many
(:func:`figure_axes`), and draws on them. :func:`check_result` checks an object against the
protocol (the tests run it on every result class). pandas and matplotlib are imported only when
a table or a figure is asked for.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError

__all__ = ["Result", "check_result", "figure_axes", "frozen_instance", "series_frame"]

_WORDS = {1: "one", 2: "two", 3: "three", 4: "four"}


def series_frame(series: Mapping[str, Any]):
    """A :class:`pandas.DataFrame` of named columns (in their order), values as given."""
    import pandas as pd

    return pd.DataFrame(dict(series))


def figure_axes(ax, panels: int = 1, size: tuple[float, float] = (8.0, 4.0),
                layout: tuple[int, int] | None = None):
    """The axes a plot draws on: those given, or a new pyplot figure with *panels* of them.

    Parameters
    ----------
    ax : matplotlib Axes, sequence or array of Axes, or None
        Where to draw; *panels* axes (one Axes when *panels* is 1).
    panels : int
        How many axes the plot draws on.
    size : tuple of float
        Width and height of a new figure [in].
    layout : tuple of int, optional
        Rows and columns of a new figure's axes (default: one row of *panels*).

    Returns
    -------
    matplotlib Axes or list of Axes
        One Axes when *panels* is 1, else a list of *panels*.

    Raises
    ------
    InputError
        Another number of axes than *panels*.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(*(layout or (1, panels)), figsize=size)
    axes = list(np.ravel(ax)) if isinstance(ax, Sequence | np.ndarray) else [ax]
    if len(axes) != panels:
        raise InputError(f"ax: {len(axes)} axes given; expected {_WORDS.get(panels, panels)}")
    return axes[0] if panels == 1 else axes


def frozen_instance(cls: type, fields: Any = (), **more: Any) -> Any:
    """``cls(**fields, **more)`` for a frozen dataclass *cls* given every field (a mapping or
    (name, value) pairs, and keywords) and without a ``__post_init__``: the same object, without
    the ``object.__setattr__`` per field of a frozen dataclass's ``__init__`` (some 0.3 µs a
    field; a result is made on every simulation)."""
    obj = object.__new__(cls)
    obj.__dict__.update(fields, **more)
    return obj


def frozen_from_dict(cls: type, values: dict[str, Any]) -> Any:
    """:func:`frozen_instance` from a dict of every field that the caller gives up: the dict
    becomes the instance's ``__dict__`` (no copy; about half the time of keywords, 1.9 µs against
    3.6 µs for six fields on the development host)."""
    obj = object.__new__(cls)
    object.__setattr__(obj, "__dict__", values)
    return obj


class Result:
    """The shared result protocol (see the module): subclasses give ``summary``, ``series`` and
    ``_draw``; ``to_dataframe`` and ``plot`` are implemented here."""

    #: How many axes :meth:`plot` draws on.
    PANELS: ClassVar[int] = 1
    #: Size of the figure :meth:`plot` makes when it is given no axes [in].
    FIGSIZE: ClassVar[tuple[float, float]] = (8.0, 4.0)
    #: Rows and columns of that figure's axes (default: one row of :attr:`PANELS`).
    LAYOUT: ClassVar[tuple[int, int] | None] = None

    #: The result's table as named columns of equal length: a property or a dataclass field of
    #: the subclass (an annotation here, so that a dataclass field can give it).
    series: Mapping[str, Any]

    def to_dataframe(self):
        """The :attr:`series` as a :class:`pandas.DataFrame`, one column per series."""
        return series_frame(self.series)

    def _panels(self, **options) -> int:
        """How many axes :meth:`plot` draws on with these options (:attr:`PANELS`)."""
        return self.PANELS

    def _axes(self, ax, **options):
        """The axes :meth:`plot` draws on with these options (:func:`figure_axes` with
        :meth:`_panels`)."""
        return figure_axes(ax, self._panels(**options), self.FIGSIZE, self.LAYOUT)

    def _draw(self, ax, **options):
        raise NotImplementedError(f"{type(self).__name__} draws nothing")

    def plot(self, ax=None, **options):
        """Draw the result on *ax* (:attr:`PANELS` axes; a new figure when omitted).

        Returns
        -------
        matplotlib Axes or list of Axes
            The axes drawn on.
        """
        return self._draw(self._axes(ax, **options), **options)


def check_result(result: Any) -> list[str]:
    """What *result* lacks of the protocol (an empty list when it honours it): a ``summary``
    dict, a ``series`` mapping of columns of equal length, a ``to_dataframe()`` with those
    columns in that order, and a ``plot()`` that draws on the axes it is given and returns them
    (or their figure).
    """
    import matplotlib

    problems = []
    if not isinstance(result, Result):
        problems.append("not a tractive.outputs.result.Result")
    if not isinstance(getattr(result, "summary", None), dict):
        problems.append("summary is not a dict")
    series = result.series
    if not isinstance(series, Mapping) or not series:
        return [*problems, "series is not a non-empty mapping"]
    lengths = {k: len(v) for k, v in series.items()}
    if len(set(lengths.values())) != 1:
        problems.append(f"series columns of different lengths: {lengths}")
    else:
        frame = result.to_dataframe()
        if list(frame.columns) != list(series):
            problems.append(f"to_dataframe columns {list(frame.columns)} are not {list(series)}")
        elif len(frame) != next(iter(lengths.values())):
            problems.append("to_dataframe has another number of rows than the series")
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"figure.max_open_warning": 0}):
        fig = Figure()
        n = result._panels()
        given = list(np.ravel(fig.subplots(1, n))) if n > 1 else fig.subplots()
        drawn = result.plot(ax=given)
        if drawn is fig:
            drawn = given
        flat = list(np.ravel(drawn)) if isinstance(drawn, Sequence | np.ndarray) else [drawn]
        if not all(getattr(a, "figure", None) is fig for a in flat):
            problems.append("plot did not return the axes it was given (or their figure)")
        elif not any(a.lines or a.patches or a.collections or a.images for a in fig.axes):
            problems.append("plot drew nothing")
    return problems
