"""One self-contained HTML report of every study for one vehicle.

:func:`build_report` runs the studies through the same library calls as the commands
(``tractive effort --study lecture``, ``tractive accel``, ``tractive cycle``, …), so its numbers are
theirs; it draws each figure once as SVG, writes it to ``figures/`` and inlines it into
``report.html`` (no network, no script). The numbers are also embedded as one JSON object
(``<script type="application/json" id="tractive-data">``), keyed like the commands' ``--json``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..vehicle.params import Vehicle
from .page import Section, clean_json, json_default, render_page
from .sections import (
    accel_section,
    cycle_section,
    effort_section,
    performance_section,
    range_section,
    vehicle_section,
    weather_section,
)
from .sizing import sizing_section

__all__ = ["REPORT_CYCLES", "Report", "build_report"]

#: The drive cycles the report simulates.
REPORT_CYCLES = ("udds", "hwfet", "wltc_class3b")


@dataclass(frozen=True)
class Report:
    """What :func:`build_report` wrote.

    Attributes
    ----------
    html_path : Path
        ``report.html``.
    figure_paths : list of Path
        The SVG files in ``figures/``.
    data : dict
        The numbers of every study, keyed like the commands' ``--json`` output.
    elapsed_s : float
        Wall time to build [s].
    """

    html_path: Path
    figure_paths: list[Path]
    data: dict[str, Any]
    elapsed_s: float

    @property
    def summary(self) -> dict[str, Any]:
        """Where the report is and what it holds."""
        per = self.data["vehicles"] if "vehicles" in self.data else [self.data]
        return {"report": str(self.html_path), "figures": [str(p) for p in self.figure_paths],
                "sections": list(per[0]), "vehicles": [d["vehicle"]["name"] for d in per],
                "elapsed_s": self.elapsed_s}


def _sizing_sections(cars: Sequence[Vehicle], data: list[dict[str, Any]], targets: Any
                     ) -> list[Section]:
    """One sizing section per vehicle (its figures' files numbered when there are several)."""
    if len(cars) == 1:
        return [sizing_section(cars[0], data[0], targets)]
    sections = []
    for i, (car, d) in enumerate(zip(cars, data, strict=True)):
        sec = sizing_section(car, d, targets)
        sec.title = f"{sec.title}: {car.name}"
        for fig in sec.figures:
            fig.name = f"{fig.name}_{i + 1}"
        sections.append(sec)
    return sections


def build_report(
    vehicle: Vehicle | str | Sequence[Vehicle | str | None] | None,
    out_dir: str | Path,
    cycles: Sequence[str] = REPORT_CYCLES,
    sizing_targets: Any = None,
) -> Report:
    """Run every study for *vehicle* (or several, side by side) and write ``out_dir/report.html``
    and ``out_dir/figures/``.

    Parameters
    ----------
    vehicle : Vehicle, str, None, or a list of them
        A vehicle, a vehicle file or a preset name (None: the lecture's car). A list of two or
        more compares them: each table gets a column per vehicle and the differences from the
        first, each figure the vehicles' curves overlaid.
    out_dir : path
        Folder for the report (created if needed).
    cycles : sequence of str
        Drive cycles to simulate.
    sizing_targets : tractive.studies.sizing.SizingTargets, optional
        Targets of the sizing section; by default the car's own 0–100 km/h time, top speed and
        WLTP range (a round trip).

    Returns
    -------
    Report
        ``data`` is keyed like the commands' ``--json``; with several vehicles it is
        ``{"vehicles": [one such object per vehicle]}``.
    """
    from ..outputs import check_output_folder, created_folder, write_all
    from ..studies.performance import performance
    from ..studies.sweep.grid import file_gives_density
    from ..vehicle.files import resolve_vehicle

    start = time.perf_counter()
    out = check_output_folder(out_dir, "--out", files=("report.html",), folders=("figures",))
    specs = list(vehicle) if isinstance(vehicle, list | tuple) else [vehicle]
    if not specs:
        raise InputError("--vehicle: expected at least one vehicle")
    # as the commands load them: what a file omits derived, and where each value came from (a
    # Vehicle object as it is, nothing said of its values' sources)
    resolved = [None if isinstance(v, Vehicle) else resolve_vehicle(v) for v in specs]
    cars = [v if r is None else r.vehicle for v, r in zip(specs, resolved, strict=True)]
    sources = [None if r is None else r.sources for r in resolved]
    keep_density = [r is not None and file_gives_density(r) for r in resolved]
    data = [{"vehicle": car.to_dict()} for car in cars]
    perf = []
    for car in cars:
        try:
            perf.append(performance(car))
        except InputError as exc:
            perf.append(exc)
    tops = [None if isinstance(p, InputError) else p.summary["top_speed_kmh"] for p in perf]
    sections = [
        vehicle_section(cars, sources),
        effort_section(cars, data),
        accel_section(cars, data, tops),
        cycle_section(cars, cycles, data),
        range_section(cars, data),
        weather_section(cars, data, keep_density),
        performance_section(cars, data, perf),
        *_sizing_sections(cars, data, sizing_targets),
    ]
    merged: dict[str, Any] = data[0] if len(cars) == 1 else {"vehicles": data}
    merged = clean_json(json.loads(json.dumps(merged, default=json_default)))
    elapsed = time.perf_counter() - start
    figures = [f for s in sections for f in s.figures]
    page = render_page(cars, sections, merged, elapsed)
    for f in figures:
        target = out / "figures" / f"{f.name}.svg"
        if target.exists() and not target.is_file():
            raise InputError(f"--out {str(out)!r}: {str(target)!r} exists and is not a file")
    with created_folder(out / "figures"):
        written = write_all([*((out / "figures" / f"{f.name}.svg",
                                lambda p, f=f: p.write_text(f.svg, encoding="utf-8"))
                               for f in figures),
                             (out / "report.html",
                              lambda p: p.write_text(page, encoding="utf-8"))])
    return Report(written[-1], written[:-1], merged, time.perf_counter() - start)
