"""The report's page: figures drawn once as SVG text, tables of quantities, sections, and the
HTML page with its embedded JSON (:func:`render_page`). The section builders (:mod:`.sections`,
:mod:`.sizing`) and :func:`~tractive.report.build.build_report` share these pieces."""

from __future__ import annotations

import dataclasses
import html
import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import __version__
from ..presentation import describe_key, format_number
from ..studies.compare import Quantity, comparison_rows
from ..vehicle.params import Vehicle

__all__ = [
    "Figure",
    "Section",
    "clean_json",
    "json_default",
    "number_cell",
    "overlay",
    "quantity_table",
    "render_page",
    "summary_quantities",
    "svg_text",
]

@dataclass
class Figure:
    """One figure of the report: a file name, a caption and its SVG text."""

    name: str
    title: str
    caption: str
    svg: str


@dataclass
class Section:
    """A titled part of the report: paragraphs, tables (rows of cells) and figures."""

    title: str
    intro: str = ""
    tables: list[tuple[str, list[tuple[str, ...]]]] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)


def svg_text(draw: Callable[[Any], None], size: tuple[float, float] = (7.5, 4.0),
             subplots: tuple[int, int] = (1, 1), layout: bool = True) -> str:
    """Draw on a new figure and return it as SVG text (text kept as text: small files).

    *layout* False for a result's own ``plot``, which lays its figure out itself: a second
    ``tight_layout`` would draw the figure once more for the same layout.
    """
    import matplotlib

    from ..outputs import new_figure

    with matplotlib.rc_context({"svg.fonttype": "none", "font.size": 9}):
        fig, ax = new_figure(size, subplots)
        draw(ax)
        if layout:
            fig.tight_layout()
        buf = io.StringIO()
        fig.savefig(buf, format="svg")
    text = buf.getvalue()
    return text[text.index("<svg"):]


def number_cell(value: Any, digits: int | None = None) -> str:
    """A value for an HTML table cell (escaped): see :func:`tractive.presentation.format_number`
    (four significant digits by default)."""
    return html.escape(format_number(value, None if digits == 4 else digits))


def quantity_table(names: Sequence[str], per_car: Sequence[Sequence[Quantity]]
                   ) -> list[tuple[str, ...]]:
    """One vehicle: quantity and value; several: a column per vehicle and the differences."""
    if len(names) == 1:
        rows: list[tuple[str, ...]] = [("quantity", "value")]
        rows += [(html.escape(q.label), html.escape(q.text())) for q in per_car[0]]
        return rows
    return [tuple(html.escape(c) for c in row) for row in comparison_rows(names, per_car)]


def summary_quantities(summary: dict[str, Any], keys: Sequence[str] | None = None
                        ) -> list[Quantity]:
    """A study's summary as labelled quantities in display units (lists and flags left out)."""
    out = []
    for key in keys if keys is not None else list(summary):
        value = summary.get(key)
        if isinstance(value, list | tuple | dict) or key.endswith("_is_default"):
            continue
        label, factor = describe_key(key)
        if isinstance(value, bool) or not isinstance(value, int | float):
            out.append(Quantity(label, value))
        else:
            out.append(Quantity(label, float(value) * factor))
    return out


def overlay(draw_one: Callable[[Any, int, Any], None], cars: Sequence[Any], size, subplots
             ) -> str:
    def draw(axes) -> None:
        for i, item in enumerate(cars):
            draw_one(axes, i, item)
        for a in np.ravel(axes):
            a.grid(True, alpha=0.3)
            a.legend(fontsize=7, frameon=False)

    return svg_text(draw, size=size, subplots=subplots)


_STYLE = """
body{font-family:system-ui,-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;max-width:1000px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em;margin-bottom:0}h2{font-size:1.25em;border-bottom:1px solid #ccc;
padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ddd;padding:.25em .6em;text-align:right}
th:first-child,td:first-child{text-align:left}th{background:#f3f3f3}
figure{margin:1.2em 0}figure svg{max-width:100%;height:auto}
figcaption{font-size:.88em;color:#444;margin-top:.3em}
nav a{margin-right:1em}.meta{color:#666;font-size:.9em}
"""


def render_page(cars: Sequence[Vehicle], sections: list[Section], data: dict[str, Any],
            elapsed_s: float) -> str:
    title = " vs ".join(c.name for c in cars)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>tractive report: {html.escape(title)}</title>",
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>tractive report: {html.escape(title)}</h1>",
        f'<p class="meta">Built by tractive {html.escape(__version__)} in {elapsed_s:.1f} s. '
        "Every figure is also a file in <code>figures/</code>; every number is embedded below "
        "as JSON (<code>#tractive-data</code>), keyed like the commands' <code>--json</code> "
        "(SI units: J, m, W)"
        + ("; with several vehicles, one object per vehicle under <code>vehicles</code>, and "
           "each table has a column per vehicle and its difference from the first"
           if len(cars) > 1 else "") + ".</p>",
        "<nav>" + "".join(f'<a href="#s{i}">{html.escape(s.title)}</a>'
                          for i, s in enumerate(sections)) + "</nav>",
    ]
    for i, sec in enumerate(sections):
        parts.append(f'<section id="s{i}"><h2>{html.escape(sec.title)}</h2>')
        if sec.intro:
            parts.append(f"<p>{sec.intro}</p>")
        for title, rows in sec.tables:
            head, *body = rows
            parts.append(f"<table><caption>{html.escape(title)}</caption><thead><tr>"
                         + "".join(f"<th>{h}</th>" for h in head)
                         + "</tr></thead><tbody>")
            for row in body:
                parts.append("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>")
            parts.append("</tbody></table>")
        for fig in sec.figures:
            parts.append(f'<figure id="fig-{fig.name}">{fig.svg}<figcaption><b>'
                         f"{html.escape(fig.title)}.</b> {html.escape(fig.caption)}"
                         f" (file: figures/{fig.name}.svg)</figcaption></figure>")
        parts.append("</section>")
    payload = json.dumps(data, allow_nan=False, default=json_default).replace("</", "<\\/")
    parts.append(f'<script type="application/json" id="tractive-data">{payload}</script>')
    parts.append("</body></html>")
    return "\n".join(parts)


def json_default(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    if dataclasses.is_dataclass(value):
        return dataclasses.asdict(value)
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def clean_json(value: Any) -> Any:
    """Non-finite floats to None, so the embedded JSON is strict."""
    if isinstance(value, dict):
        return {k: clean_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean_json(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
