"""The interactive app in a real browser: headless Debian Chromium driven by Playwright.

Marked ``browser``: CI runs these (``.ci/run`` installs chromium, Playwright and Streamlit); a
developer may skip them with ``-m 'not browser'``.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from conftest import skip_or_fail

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
#: Upper bounds of every wait, for a busy 2-core machine (several test workers, Numba compiling
#: on the app's first run, Chromium starting). They only bound a hang: each wait returns as soon
#: as its condition holds, which normally takes seconds.
WAIT_S = 300.0
WAIT_MS = WAIT_S * 1000
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    if importlib.util.find_spec("streamlit") is None:
        skip_or_fail("Streamlit is not installed")
    if importlib.util.find_spec("playwright") is None:
        skip_or_fail("Playwright is not installed")
    if not Path(CHROMIUM).exists():
        skip_or_fail("Debian's chromium is not installed")
    port = _free_port()
    env = {**os.environ, "STREAMLIT_BROWSER_GATHER_USAGE_STATS": "false"}
    proc = subprocess.Popen([sys.executable, "-m", "tractive", "app", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with urllib.request.urlopen(f"{url}/_stcore/health", timeout=5) as r:
                if r.read() == b"ok":
                    break
        except OSError:
            time.sleep(0.3)
    else:
        proc.kill()
        pytest.fail("the app did not start: " + proc.stdout.read().decode(errors="replace"))
    yield url
    proc.terminate()
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()


@pytest.fixture
def page(server):
    from playwright import sync_api

    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, timeout=WAIT_MS)
        try:
            pg = browser.new_page(viewport={"width": 1300, "height": 1000})
            pg.set_default_timeout(WAIT_MS)             # every locator action and wait
            pg.set_default_navigation_timeout(WAIT_MS)
            pg.goto(server)
            pg.get_by_text("P_AD at 100 km/h [kW]").wait_for(timeout=WAIT_MS)
            wait_idle(pg)
            yield pg
        finally:
            browser.close()


def wait_idle(page, marker: str = "Download the curves (CSV)", timeout_ms: float = WAIT_MS
              ) -> None:
    """Wait until the script's run has finished: *marker*, the last element of the open tab, is on
    the page (only the open tab runs)."""
    page.get_by_text(marker).first.wait_for(state="attached", timeout=timeout_ms)
    page.wait_for_timeout(300)


def metric(page, label: str) -> float:
    box = page.locator('[data-testid="stMetric"]').filter(has_text=label)
    return float(box.locator('[data-testid="stMetricValue"]').inner_text())


def wait_for_metric(page, label: str, predicate, timeout_s: float = WAIT_S) -> float:
    deadline = time.monotonic() + timeout_s
    value = metric(page, label)
    while not predicate(value) and time.monotonic() < deadline:
        page.wait_for_timeout(200)
        value = metric(page, label)
    return value


def test_doubling_cd_doubles_aero_power(page, tmp_path):
    label = "P_AD at 100 km/h [kW]"
    before = metric(page, label)
    assert before == pytest.approx(7.662, abs=1e-3)   # the lecture's car: ½ρC_DAv³
    slider = page.get_by_role("slider", name="Drag coefficient C_D")
    slider.focus()
    for _ in range(26):                               # 0.26 → 0.52 in steps of 0.01
        page.keyboard.press("ArrowRight")
    after = wait_for_metric(page, label, lambda v: abs(v - before) > 1e-9)
    after = wait_for_metric(page, label, lambda v: abs(v - 2 * before) < 2e-3)
    # P_AD ∝ C_D: doubling C_D doubles P_AD, and P_TE rises by exactly P_AD's share
    assert after == pytest.approx(2 * before, abs=2e-3)
    assert metric(page, "P_TE at 100 km/h [kW]") == pytest.approx(11.750 + before, abs=3e-3)
    page.screenshot(path=str(tmp_path / "app.png"))
    assert (tmp_path / "app.png").stat().st_size > 10_000


def test_malformed_cycle_upload_gives_a_message(page, server, tmp_path):
    page.get_by_role("tab", name="Drive cycle: energy and range").click()
    wait_idle(page, "Download the time series (CSV)")
    garbage = tmp_path / "garbage.csv"
    garbage.write_bytes(b"time_s,speed_mps\n0,0\n1,banana\n\x00\x01\x02")
    page.locator('[data-testid="stFileUploaderDropzoneInput"]').nth(1).set_input_files(
        str(garbage))
    alert = page.locator('[data-testid="stAlert"]').filter(has_text="error:")
    alert.first.wait_for(timeout=WAIT_MS)
    text = alert.first.inner_text()
    assert "garbage.csv" in text
    assert "Traceback" not in page.content()
    with urllib.request.urlopen(f"{server}/_stcore/health", timeout=5) as r:
        assert r.read() == b"ok"                     # still serving


def test_bad_target_speed_gives_a_message(page):
    page.get_by_role("tab", name="Dynamic equation").click()
    box = page.get_by_label("Target speed [km/h]")
    box.wait_for(timeout=WAIT_MS)
    alert = page.locator('[data-testid="stAlert"]').filter(has_text="target speed")
    for typed in ["", "-5", "1e9", "fast"]:
        box.fill(typed)
        box.press("Enter")    # Streamlit commits a text input on Enter (or when it loses focus)
        shown = f"target speed = {typed!r}" if typed in ("", "fast") else f"= {typed}:"
        alert.filter(has_text=shown).first.wait_for(timeout=WAIT_MS)
        assert "expected a number" in alert.first.inner_text(), typed
        assert "Traceback" not in page.content()


def test_choosing_a_preset_moves_the_sliders_and_the_numbers(page):
    """The defect a user met: the Model 3 chosen, the lecture car's numbers shown."""
    select = page.locator('[data-testid="stSidebar"] [data-testid="stSelectbox"]').first
    select.click()
    page.get_by_role("option", name="tesla_model3_rwd_2022").click()
    # ½ρC_DA·v³ with the Model 3's C_D 0.23, A 2.22 m² and ρ 1.167 kg/m³ (SAE J2263): 6.386 kW
    value = wait_for_metric(page, "P_AD at 100 km/h [kW]", lambda v: abs(v - 6.386) < 2e-3)
    assert value == pytest.approx(6.386, abs=1e-3)
    box = page.locator('[data-testid="stSlider"]').filter(has_text="Drag coefficient C_D")
    thumb = box.locator('[data-testid="stSliderThumbValue"]')
    deadline = time.monotonic() + WAIT_S
    while thumb.inner_text().strip() != "0.230" and time.monotonic() < deadline:
        page.wait_for_timeout(200)
    assert thumb.inner_text().strip() == "0.230"     # the slider's format: three decimals
    assert page.get_by_text("Tesla Model 3 RWD (2022)").first.is_visible()


def test_performance_tab_shows_its_numbers(page):
    page.get_by_role("tab", name="Performance").click()
    page.get_by_text("Top speed [km/h]").first.wait_for(timeout=WAIT_MS)
    top = wait_for_metric(page, "Top speed [km/h]", lambda v: v > 0)
    assert top == pytest.approx(159.7, abs=0.1)   # the lecture car, motor speed-limited
    assert page.locator('[data-testid="stImage"], [data-testid="stPlotlyChart"], img').count() > 0
