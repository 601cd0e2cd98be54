"""The app's figures: one at a time under a lock (Streamlit runs sessions in threads and matplotlib
is not thread-safe), as SVG with the text kept as text."""

from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from tractive.app.figures import FIGURE_LOCK, plot_svg

APP = Path(__file__).parents[1] / "src" / "tractive" / "app"


def _draw(ax) -> None:
    assert FIGURE_LOCK.locked()                  # drawn under the lock
    ax.plot([0.0, 1.0, 2.0], [0.0, 1.0, 4.0])
    ax.set(xlabel=r"$v$ [m/s]", ylabel=r"$F_{TE}$ [N]", title=r"$\frac{1}{2}\rho C_D A v^2$")


def test_a_figure_is_drawn_under_the_lock_and_released():
    svg = plot_svg(_draw, (4, 3), layout=True)
    assert svg.startswith("<svg") and svg.rstrip().endswith("</svg>")
    assert not FIGURE_LOCK.locked()
    assert "[m/s]" in svg                        # text as text, not glyph paths


def test_a_failing_draw_releases_the_lock_and_closes_its_figure():
    import matplotlib.pyplot as plt

    before = len(plt.get_fignums())

    def broken(ax):
        raise RuntimeError("broken draw")

    try:
        plot_svg(broken, (4, 3))
    except RuntimeError:
        pass
    assert not FIGURE_LOCK.locked()
    assert len(plt.get_fignums()) == before


def test_sessions_drawing_at_once_all_get_their_figure():
    """Eight threads drawing mathtext figures at once (the app's sessions): no error, and every
    figure is the one a single thread draws."""
    alone = plot_svg(_draw, (4, 3), layout=True)
    with ThreadPoolExecutor(max_workers=8) as pool:
        figures = list(pool.map(lambda _: plot_svg(_draw, (4, 3), layout=True), range(32)))

    def strip_ids(svg: str) -> str:                # matplotlib's ids are random per figure
        return re.sub(r'([="]#?|url\(#)[a-z]?[0-9a-f]{8,}', r"\1", svg)

    assert all(strip_ids(f) == strip_ids(alone) for f in figures)


def test_the_app_draws_only_through_the_lock():
    for name in ("streamlit_app.py", "sizing_tab.py"):
        source = (APP / name).read_text(encoding="utf-8")
        assert "pyplot" not in source and "plt." not in source, name
        assert "show_plot(" in source, name
