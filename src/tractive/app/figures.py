"""How the app draws a figure: under one lock, as SVG (the vector figure the report embeds).

Streamlit runs each browser session's script in its own thread, and matplotlib is not
thread-safe: two sessions drawing at once corrupt its shared state (its mathtext parser raised
``ParseException`` in one session while another drew, and the server then hung on stop). Every
figure of the app is therefore made, drawn and closed inside :data:`FIGURE_LOCK`; the numbers are
computed outside it.
"""

from __future__ import annotations

import io
import threading
from collections.abc import Callable
from typing import Any

#: Held while the app makes, draws and saves a matplotlib figure (one figure at a time).
FIGURE_LOCK = threading.Lock()


def plot_svg(draw: Callable[[Any], Any], size: tuple[float, float],
             subplots: tuple[int, int] = (1, 1), *, layout: bool = False,
             sharex: bool = False) -> str:
    """Make a figure, let *draw* fill its axes, and return it as SVG text.

    Parameters
    ----------
    draw : callable
        Called with the Axes (an array of Axes for more than one panel).
    size : (float, float)
        Figure size [in].
    subplots : (int, int)
        Rows and columns of panels.
    layout : bool
        Lay the figure out (``tight_layout``) after *draw*; the library's plots lay themselves
        out, so only figures the app composes itself need it.
    sharex : bool
        Panels share the time or speed axis.

    Returns
    -------
    str
        The SVG, its text kept as text (small, sharp at any zoom). One draw: Streamlit's
        ``st.pyplot`` draws a 200-dpi PNG with a tight bounding box (two draws and an encode),
        about half of a tab's run.
    """
    import matplotlib
    import matplotlib.pyplot as plt

    with FIGURE_LOCK:
        fig, axes = plt.subplots(*subplots, figsize=size, sharex=sharex)
        try:
            draw(axes)
            if layout:
                fig.tight_layout()
            buf = io.StringIO()
            with matplotlib.rc_context({"svg.fonttype": "none"}):
                fig.savefig(buf, format="svg", metadata={"Date": None})
        finally:
            plt.close(fig)
    text = buf.getvalue()
    return text[text.index("<svg"):]


def show_plot(st: Any, draw: Callable[[Any], Any], size: tuple[float, float],
              subplots: tuple[int, int] = (1, 1), **options: Any) -> None:
    """:func:`plot_svg`, shown on the page at the width of its column."""
    st.image(plot_svg(draw, size, subplots, **options), width="stretch")
