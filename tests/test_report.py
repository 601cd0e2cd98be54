"""`tractive report`: one self-contained page whose numbers are the commands' numbers."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest


def _data(html_text: str) -> dict:
    m = re.search(r'<script type="application/json" id="tractive-data">(.*?)</script>',
                  html_text, re.S)
    assert m, "no embedded data"
    return json.loads(m.group(1).replace("<\\/", "</"))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    from conftest import run_cli

    out = tmp_path_factory.mktemp("report")
    run = run_cli("report", "--vehicle", "renault_zoe_ze50_2022", "--out", str(out), "--json")
    assert run.returncode == 0, run.stderr
    return out, run.json()


def test_report_files(report):
    out, summary = report
    page = (out / "report.html").read_text(encoding="utf-8")
    assert summary["report"].endswith("report.html")
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert len(figures) == len(summary["figures"]) >= 13
    for name in figures:
        assert f'id="fig-{Path(name).stem}"' in page      # each file is also inline
    # self-contained: no external resources, no scripts to run
    assert not re.search(r'(src|href)="(https?:)?//', page)
    assert "<script" not in page.replace('<script type="application/json"', "")
    assert page.count("<figcaption>") == len(figures)
    assert summary["elapsed_s"] > 0.0                   # reported (its size is for benchmarks)
    assert not [p for p in out.rglob(".*")]              # no temp files left


def test_report_numbers_equal_cli_json(report, cli, tmp_path):
    out, _ = report
    data = _data((out / "report.html").read_text(encoding="utf-8"))
    for cycle in ("udds", "hwfet", "wltc_class3b"):
        cli_json = cli("cycle", "--vehicle", "renault_zoe_ze50_2022", "--cycle", cycle,
                       "--json").json()
        assert data["cycles"][cycle] == cli_json, cycle
    assert data["accel"] == cli("accel", "--vehicle", "renault_zoe_ze50_2022", "--json").json()
    study = cli("effort", "--vehicle", "renault_zoe_ze50_2022", "--study", "lecture", "--out",
                str(tmp_path / "s"), "--json").json()
    assert data["effort_study"]["quoted"] == study["quoted"]
    assert data["performance"] == cli("performance", "--vehicle", "renault_zoe_ze50_2022",
                                      "--json").json()
    assert data["range"] == cli("range", "--vehicle", "renault_zoe_ze50_2022", "--method", "all",
                                "--json").json()


def test_report_cruise_is_the_studys(report):
    """The steady-cruise rows are cruise_range's numbers at 20 °C and 0 °C, cabin heated (the
    study's ideal-gas density), and the cold moves the best speed up."""
    import tractive
    from tractive.physics.climate import with_climate
    from tractive.studies.range import cruise_range

    out, summary = report
    data = _data((out / "report.html").read_text(encoding="utf-8"))
    mild, cold = data["range_cruise"]
    car = tractive.load_vehicle("renault_zoe_ze50_2022")
    for got, temp in ((mild, 20.0), (cold, 0.0)):
        # the preset gives its air density: kept, as `tractive range --method cruise` keeps it
        want = cruise_range(with_climate(car, temp, True, keep_density=True)).summary
        assert got["cruise_best_speed_kmh"] == pytest.approx(want["cruise_best_speed_kmh"],
                                                             rel=1e-12)
        assert got["range_cruise_km"] == pytest.approx(want["range_cruise_km"], rel=1e-12)
    assert cold["cruise_best_speed_kmh"] > mild["cruise_best_speed_kmh"]
    assert any(f.endswith("range_cruise.svg") for f in summary["figures"])


def test_report_bad_input(cli, tmp_path):
    (tmp_path / "file").write_text("x")
    cli("report", "--out", str(tmp_path / "file")).assert_input_error("--out", "not a folder")
    cli("report", "--vehicle", "nope", "--out", str(tmp_path / "r")).assert_input_error("nope")
    assert not (tmp_path / "r").exists()


@pytest.mark.browser
def test_report_renders_in_chromium_without_errors(report):
    from conftest import skip_or_fail

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(chromium).exists():
        skip_or_fail("Debian's chromium is not installed")
    try:
        from playwright import sync_api
    except ImportError:
        skip_or_fail("Playwright is not installed")
    out, _ = report
    errors: list[str] = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"])
        try:
            context = browser.new_context(offline=True)
            page = context.new_page()
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            requests: list[str] = []
            page.on("request", lambda r: requests.append(r.url))
            page.goto((out / "report.html").as_uri())
            page.wait_for_load_state("load")
            assert page.locator("figure svg").count() >= 13
            box = page.locator("#fig-cycle_udds svg").bounding_box()
            assert box is not None and box["width"] > 300 and box["height"] > 200
            page.screenshot(path=str(out / "screenshot.png"), full_page=False)
        finally:
            browser.close()
    assert errors == []
    assert all(u.startswith("file://") for u in requests), requests


def _tables_text(page: str) -> str:
    """The report's table cells, without figures or the embedded data."""
    cells = re.findall(r"<t[dh]>(.*?)</t[dh]>", page, re.S)
    return "\n".join(cells)


def test_report_tables_read_without_the_docs(report):
    out, _ = report
    page = (out / "report.html").read_text(encoding="utf-8")
    text = _tables_text(page)
    assert not re.search(r"\de[+-]\d", text), "an exponent in a table"
    assert not re.search(r"-0(\.0+)?(?!\.?\d*[1-9])\b", text), "a negative zero in a table"
    # human labels with units, not JSON keys
    for label in ("battery energy (net) [kWh]", "consumption, battery [Wh/km]",
                  "top speed [km/h]", "EPA label range [km]", "terminal speed [km/h]"):
        assert label in text, label
    for key in ("energy_battery_j", "time_0_100_kmh_s", "range_epa_label_km"):
        assert f"<td>{key}</td>" not in page, key
    # the vehicle's numbers as the user gave them, with the vehicle file's key alongside
    assert "drag coefficient C_D (body.drag_coefficient)" in text
    # terminal speed above top speed: the report says why
    assert "terminal speed v_T" in page and "no contradiction" in page


def test_every_cycle_figure_has_the_energy_bars_and_they_add_up(report):
    from tractive.engine.plotting import ENERGY_TERMS

    out, _ = report
    data = _data((out / "report.html").read_text(encoding="utf-8"))
    for cycle, summary in data["cycles"].items():
        svg = (out / "figures" / f"cycle_{cycle}.svg").read_text(encoding="utf-8")
        assert "Where the battery" in svg and "battery energy (net)" in svg, cycle
        for _, label, _ in ENERGY_TERMS:
            assert label.replace("&", "&amp;").split(" (")[0] in svg, (cycle, label)
        parts = sum(summary[key] for key, _, _ in ENERGY_TERMS)
        assert parts == pytest.approx(summary["energy_battery_j"], rel=1e-9), cycle


def test_energy_bars_refuse_a_breakdown_that_does_not_add_up():
    from tractive.engine.plotting import ENERGY_TERMS, energy_bars
    from tractive.errors import InputError
    from tractive.outputs import new_figure

    summary = {key: 1.0e6 for key, _, _ in ENERGY_TERMS}
    n = len(ENERGY_TERMS)                                 # 11 terms (HVAC and heater included)
    summary["energy_battery_j"] = n * 1.0e6
    _, ax = new_figure((4, 3), (1, 1))
    energy_bars(summary, ax)                              # n terms of 1 MJ: n MJ
    widths = [p.get_width() for p in ax.patches]
    assert widths[-1] == pytest.approx(n / 3.6)          # the total bar: n MJ = n/3.6 kWh
    assert sum(widths[:-1]) == pytest.approx(widths[-1])
    summary["energy_battery_j"] = (n - 1) * 1.0e6
    with pytest.raises(InputError, match="add up"):
        energy_bars(summary, new_figure((4, 3), (1, 1))[1])


def test_drive_limit_does_not_drop_to_zero_at_stops():
    import tractive
    from tractive.engine.plotting import drive_limit_n
    from tractive.studies.performance import drive_force_limits

    car = tractive.load_vehicle(None)
    result = tractive.simulate_forward(car, "udds")
    standing = result.series["speed_mps"] == 0.0
    assert standing.any() and (result.series["force_drive_limit_n"][standing] == 0).any()
    limit = drive_limit_n(result)
    assert (limit > 0).all()
    filled = standing & (result.series["force_drive_limit_n"] == 0.0)
    assert limit[filled] == pytest.approx(float(drive_force_limits(car, 0.0).max_n))
    kept = ~filled
    assert (limit[kept] == result.series["force_drive_limit_n"][kept]).all()


def test_cycle_plot_has_the_energy_bars(cli, tmp_path):
    for model in ("forward", "backward"):
        svg = tmp_path / f"{model}.svg"
        cli("cycle", "--model", model, "--plot", str(svg))
        text = svg.read_text(encoding="utf-8")
        assert "battery energy (net)" in text and "aerodynamic drag" in text, model


def test_report_compares_vehicles_side_by_side(tmp_path):
    from tractive.report import build_report

    result = build_report(["lecture", "tesla_model3_rwd_2022"], tmp_path / "cmp",
                          cycles=("udds",))
    vehicles = result.data["vehicles"]
    assert [v["vehicle"]["name"] for v in vehicles] == ["Lecture example car",
                                                        "Tesla Model 3 RWD (2022)"]
    page = result.html_path.read_text(encoding="utf-8")
    # every study's table (the per-vehicle sizing sections have their own layout)
    heads = [h for h in re.findall(r"<thead><tr>(.*?)</tr>", page, re.S)
             if h.startswith("<th>quantity</th>")]
    assert len(heads) >= 6
    assert all("Tesla Model 3 RWD (2022) − Lecture example car" in h for h in heads)
    assert page.count("Sizing: ") >= 2                    # a sizing section per vehicle
    # the mass row: both values, and the difference exactly as the files give it
    row = re.search(r"<tr><td>test mass \[kg\] \(mass_kg\)</td>(.*?)</tr>", page).group(1)
    assert re.findall(r"<td>(.*?)</td>", row) == ["1500", "1752", "+252"]
    # each vehicle's numbers are the single-vehicle numbers
    import tractive

    tesla = tractive.load_vehicle("tesla_model3_rwd_2022")
    assert vehicles[1]["cycles"]["udds"]["energy_battery_j"] == pytest.approx(
        tractive.simulate_forward(tesla, "udds").summary["energy_battery_j"], rel=1e-12)
    names = {p.name for p in result.figure_paths}
    assert {"cycle_udds_compare.svg", "performance_compare.svg", "range_compare.svg"} <= names
    svg = (tmp_path / "cmp" / "figures" / "performance_compare.svg").read_text()
    assert "Lecture example car" in svg and "Tesla Model 3 RWD (2022)" in svg   # overlaid


def test_report_with_a_bad_second_vehicle_fails_before_any_work(cli, tmp_path):
    cli("report", "--vehicle", "lecture", "--vehicle", "nope", "--out",
        str(tmp_path / "r")).assert_input_error("nope")
    assert not (tmp_path / "r").exists()
