"""The case page (notebook 03 in Voilà) used as an analyst would, in headless Chromium.

One server and one page for the module (the analysis of the sample case runs
once): the layout, an exact typed tread pitch, the status following the
controls, the report recording the pitch pattern, and the click tool writing
a centreline. Every wait is bounded.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from browser_harness import (
    HANDLE,
    NUMBERS,
    OVERLAY,
    P_PERCENT,
    PITCH,
    REPORT_BUTTON,
    chromium_page,
    missing_browser_tools,
    open_dashboard_timed,
    room_key,
)
from conftest import TARGET

pytestmark = pytest.mark.browser

STATUS = ".yawkit-status"
PITCH_TEXT = ".yawkit-pitch-text input"
LIVE = ".yawkit-live"
CLOSEUP = ".yawkit-closeup"
PATTERN = ".yawkit-pattern select"
REPORT_STATUS = ".yawkit-report-status"
DIGITISE_CANVAS = ".yawkit-digitise-canvas"
DIGITISE_STATUS = ".yawkit-digitise-status"


@pytest.fixture(scope="module")
def case_page(tmp_path_factory):
    """(dashboard, browser session, timings) on notebook 03 with the sample case."""
    import os

    why = missing_browser_tools()
    if why is not None:
        if os.environ.get("CI"):
            pytest.fail(f"browser test tools missing under CI: {why}")
        pytest.skip(why)
    from yawkit.dashboard import launch

    tmp = tmp_path_factory.mktemp("case_page")
    board = launch(
        TARGET.case,
        TARGET.notebook,
        report_dir=tmp / "report",
        log_path=tmp / "voila.log",
        startup_timeout=60.0,
    )
    try:
        with chromium_page(tmp / "chromium-profile", board.url, timeout_s=30.0) as session:
            timings = open_dashboard_timed(session, board.url, timeout_s=150.0)
            session.page.locator(f"{DIGITISE_CANVAS} canvas").last.wait_for(
                state="visible", timeout=60_000
            )
            try:
                yield board, session, timings
            finally:
                try:
                    session.page.screenshot(path=str(tmp / "last_page.png"), full_page=True)
                    print(f"--- last page: {tmp / 'last_page.png'}")
                except Exception as exc:
                    print(f"--- no screenshot: {exc}")
    finally:
        board.stop(timeout=10.0)
        print(board.log_text()[-3000:])


def _wait_text(page, selector: str, pattern: str, timeout_s: float = 20.0) -> str:
    """Wait (bounded) until the element's text matches ``pattern``; return the text."""
    deadline = time.monotonic() + timeout_s
    text = ""
    while time.monotonic() < deadline:
        text = page.locator(selector).first.inner_text()
        if re.search(pattern, text):
            return text
        time.sleep(0.1)
    raise AssertionError(f"{selector}: no {pattern!r} within {timeout_s:g} s; it shows {text!r}")


def _box(page, selector: str) -> dict:
    return page.locator(selector).first.bounding_box()


def test_layout_is_a_case_tool(case_page, latency_log):
    _, session, timings = case_page
    page = session.page
    latency_log(
        f"case page: widgets shown {timings['widgets']:.1f} s, "
        f"numbers in {timings['ready']:.1f} s after the request"
    )
    text = page.locator("body").inner_text()
    # no developer prose and no code: the notebook's notes are hidden cells
    assert "plain function" not in text and "import os" not in text
    assert "Critical speed (eq. 1)" in page.locator(LIVE).inner_text()
    # the status sits with the controls: below the sliders, in their column
    pitch, p_pct, status = _box(page, PITCH), _box(page, P_PERCENT), _box(page, STATUS)
    numbers, live = _box(page, NUMBERS), _box(page, LIVE)
    assert status["y"] > pitch["y"] and status["y"] > p_pct["y"]
    assert status["x"] < live["x"] and abs(status["x"] - pitch["x"]) < 50
    assert "T = 32.65 mm" in page.locator(STATUS).inner_text()
    # photo with overlay, and a close-up next to the comparison numbers
    overlay, closeup = _box(page, OVERLAY), _box(page, CLOSEUP)
    assert overlay["width"] > 600 and closeup["width"] > 200 and closeup["height"] > 200
    assert closeup["y"] > overlay["y"] and numbers["x"] > closeup["x"]
    assert "close-up" in page.locator("body").inner_text().lower()
    assert session.js_errors() == [] and session.blocked == []


def test_pitch_starts_at_the_measured_T_and_keeps_a_typed_value(case_page):
    _, session, _ = case_page
    page = session.page
    box = page.locator(PITCH_TEXT)
    # the case's marks give T = 32.65 mm; the tire file's mean pitch is 31.1 mm
    assert float(box.input_value()) == pytest.approx(32.65, abs=1e-9)
    for typed in ("33.17", "32.65"):
        box.fill(typed)
        box.press("Enter")
        _wait_text(page, STATUS, rf"✓ T = {re.escape(typed)} mm", 30.0)
        assert box.input_value() == typed
    # the slider shows the nearest step, the box keeps the exact value
    shown = float(page.locator(f"{PITCH} {HANDLE}").get_attribute("aria-valuenow"))
    assert abs(shown - 32.65) < 0.3


def test_status_follows_the_sliders(case_page):
    _, session, _ = case_page
    page = session.page
    before = _wait_text(page, STATUS, "✓", 30.0)
    p0 = float(re.search(r"p% = ([0-9.]+)", before).group(1))
    key = room_key(session, P_PERCENT, "ArrowRight")
    page.locator(f"{P_PERCENT} {HANDLE}").focus()
    page.keyboard.press(key)
    p1 = p0 + (1 if key == "ArrowRight" else -1)
    after = _wait_text(page, STATUS, rf"✓ .*p% = {p1:g},", 30.0)
    assert after != before
    # the live numbers follow mu: eq. (1), v = sqrt(mu g r), grows with mu
    live0 = page.locator(LIVE).inner_text()
    key = room_key(session, ".yawkit-mu", "ArrowRight")
    page.locator(f".yawkit-mu {HANDLE}").focus()
    page.keyboard.press(key)
    _wait_text(page, STATUS, r"✓ .*mu = (0\.96|0\.94),", 30.0)
    live1 = page.locator(LIVE).inner_text()
    # per mark: wheel, radius, the eq. (1) speed
    v0 = [float(v) for v in re.findall(r"^[FR][LR]\s+[0-9.]+\s+([0-9.]+)", live0, re.M)]
    v1 = [float(v) for v in re.findall(r"^[FR][LR]\s+[0-9.]+\s+([0-9.]+)", live1, re.M)]
    assert len(v0) == len(v1) == 4
    v0, v1 = np.array(v0), np.array(v1)
    ratio = np.sqrt((0.96 if key == "ArrowRight" else 0.94) / 0.95)
    # a 1 % change of mu moves v by ~0.3 km/h; the table shows 0.1 km/h
    np.testing.assert_allclose(v1 - v0, v0 * (ratio - 1.0), atol=0.11)


def test_report_button_records_the_pitch_pattern(case_page):
    board, session, _ = case_page
    page = session.page
    page.locator(PATTERN).select_option(label="3-pitch sequence (0.85 / 1.00 / 1.15)")
    _wait_text(page, STATUS, r"✓ .*3-pitch sequence \(0\.85", 30.0)
    page.locator(REPORT_BUTTON).first.click()
    # the report (PDF typeset by matplotlib) takes ~40 s of CPU on its own
    _wait_text(page, REPORT_STATUS, r"wrote .*report\.html", 300.0)
    html = (board.report_dir / "report.html").read_text(encoding="utf-8")
    assert "repeating 0.85 / 1.00 / 1.15 (relative to T)" in html
    # the typed T, not 32.5
    assert re.search(r"simulated tread pitch \[mm\]</td>\s*<td>32\.65<", html), html[:3000]


def test_click_tool_adds_points_and_writes_a_centreline(case_page):
    from yawkit.io.georef import read_world_file
    from yawkit.io.tables import read_xy_csv

    board, session, _ = case_page
    page = session.page
    page.locator(".yawkit-digitise-wheel button", has_text="RR").click()
    _wait_text(page, DIGITISE_STATUS, r"RR: 0 points", 20.0)
    canvas = page.locator(f"{DIGITISE_CANVAS} canvas").last
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()
    for i, fx in enumerate((0.3, 0.45, 0.6)):
        canvas.click(position={"x": fx * box["width"], "y": 0.5 * box["height"]})
        _wait_text(page, DIGITISE_STATUS, rf"RR: {i + 1} points", 20.0)
    page.locator(".yawkit-digitise-save").click()
    _wait_text(page, DIGITISE_STATUS, r"saved .*centerline_RR\.csv", 20.0)
    path = board.report_dir / "centerlines" / "centerline_RR.csv"
    xy = read_xy_csv(path)
    georef = read_world_file(TARGET.case.parent / "orthophoto.jgw")
    px = georef.world_to_pixel(xy)
    assert len(xy) == 3
    # clicked left to right on one height: columns grow in click order, rows agree
    assert np.all(np.diff(px[:, 0]) > 10) and np.ptp(px[:, 1]) < 3
    h, w = 1342, 5408  # the sample photo (sample_data/make_samples.py)
    assert np.all((px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h))
    assert session.js_errors() == []
