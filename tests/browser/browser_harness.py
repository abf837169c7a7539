"""Drive a yawkit dashboard in Debian's headless Chromium with Playwright.

Shared by the browser tests (``tests/browser/``) and
``benchmarks/bench_dashboard.py``. Playwright is only the driver here: it never
downloads a browser; it starts ``/usr/bin/chromium`` with a fresh profile and
flags that keep Chromium off the network. Every wait has a bound.

The widgets are found by the CSS classes of the dashboard's widget contract
(see :mod:`yawkit.dashboard`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # Chromium still looks up update.googleapis.com and accounts.google.com with the
    # flags above: resolve no host name at all (the dashboard is at 127.0.0.1)
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]
# CSS selectors of the widget contract (yawkit.dashboard)
PITCH = ".yawkit-pitch"
P_PERCENT = ".yawkit-p-percent"
OVERLAY = ".yawkit-overlay"
NUMBERS = ".yawkit-numbers"
REPORT_BUTTON = ".yawkit-report-button"
CASE_LABEL = ".yawkit-case"
HANDLE = ".noUi-handle"  # the keyboard-focusable handle of an ipywidgets 8 slider

# Installed into the page before a key press: timestamps (page clock, ms) of the
# key press, of the changed overlay image decoded and painted, and of the changed
# numbers. The image is the overlay element itself (ipywidgets Image) or an <img>
# inside it (an Output widget).
_RECORDER_JS = """
(sel) => {
  const overlay = document.querySelector(sel.overlay);
  const numbers = document.querySelector(sel.numbers);
  const imgOf = () => (overlay.tagName === 'IMG' ? overlay : overlay.querySelector('img'));
  const rec = {tKey: null, tImg: null, tNum: null, src0: imgOf() ? imgOf().src : null,
               num0: numbers.textContent, num1: null, pending: false, done: false};
  const finish = () => {
    if (rec.tImg !== null && rec.tNum !== null) {
      rec.done = true; obsImg.disconnect(); obsNum.disconnect();
    }
  };
  document.addEventListener('keydown', () => {
    if (rec.tKey === null) rec.tKey = performance.now();
  }, {capture: true, once: true});
  const obsImg = new MutationObserver(() => {
    const img = imgOf();
    if (rec.pending || rec.tKey === null || !img || img.src === rec.src0) return;
    rec.pending = true;
    img.decode().catch(() => null).then(() => requestAnimationFrame(() => {
      rec.tImg = performance.now(); finish();
    }));
  });
  const obsNum = new MutationObserver(() => {
    if (rec.tNum !== null || rec.tKey === null || numbers.textContent === rec.num0) return;
    rec.tNum = performance.now(); rec.num1 = numbers.textContent; finish();
  });
  obsImg.observe(overlay, {attributes: true, childList: true, subtree: true});
  obsNum.observe(numbers, {childList: true, subtree: true, characterData: true});
  window.__yawkitRecorder = rec;
}
"""


def missing_browser_tools() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    from importlib.util import find_spec

    for module, extra in (("playwright", "test"), ("voila", "test")):
        if find_spec(module) is None:
            return f"{module} is not installed (pip install -e '.[{extra}]')"
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        return f"{CHROMIUM} is missing (apt-get install chromium chromium-driver)"
    return None


@dataclass
class BrowserSession:
    """A Chromium page with its console log and the requests it was refused."""

    page: object
    console: list[dict] = field(default_factory=list)
    blocked: list[str] = field(default_factory=list)

    def js_errors(self) -> list[dict]:
        """Console messages of type error and uncaught page exceptions."""
        return [m for m in self.console if m["type"] in ("error", "pageerror")]


@contextmanager
def chromium_page(
    profile_dir: Path, allowed_origin: str, timeout_s: float = 20.0
) -> Iterator[BrowserSession]:
    """Headless Chromium with a fresh profile, as a Playwright page; always closed.

    Requests to anything but ``allowed_origin`` (the dashboard's
    ``http://127.0.0.1:PORT``) are aborted and listed in ``blocked``, so that
    the page can never reach the network. ``timeout_s`` [s] is the default
    bound of every Playwright wait.
    """
    from playwright.sync_api import sync_playwright

    origin = allowed_origin.rstrip("/")
    pw = sync_playwright().start()
    context = None
    try:
        context = pw.chromium.launch_persistent_context(
            str(profile_dir),  # a fresh --user-data-dir
            executable_path=str(CHROMIUM),
            headless=True,
            args=CHROMIUM_ARGS,
            timeout=30_000,
            viewport={"width": 1280, "height": 900},
        )
        context.set_default_timeout(timeout_s * 1000)
        session = BrowserSession(page=None)

        def route(r) -> None:
            url = r.request.url
            if url == origin or url.startswith(origin + "/"):
                r.continue_()
            else:
                session.blocked.append(url)
                r.abort()

        context.route("**/*", route)
        page = context.pages[0] if context.pages else context.new_page()
        page.on(
            "console",
            lambda m: session.console.append({"type": m.type, "text": m.text, "at": m.location}),
        )
        page.on(
            "pageerror",
            lambda e: session.console.append({"type": "pageerror", "text": str(e), "at": None}),
        )
        session.page = page
        yield session
    finally:
        try:
            if context is not None:
                context.close()
        finally:
            pw.stop()


def open_dashboard_timed(session: BrowserSession, url: str, timeout_s: float = 45.0) -> dict:
    """Load the dashboard; return when its widgets show and when its numbers are in [s].

    The case page renders progressively: the controls and the photo show
    first (``widgets``), the analysis then fills in the numbers (``ready``:
    the numbers element has text). Both are measured from the request.
    """
    page = session.page
    t0 = time.perf_counter()
    page.goto(url, wait_until="domcontentloaded", timeout=timeout_s * 1000)

    def left() -> float:
        return max(1.0, timeout_s - (time.perf_counter() - t0)) * 1000

    for sel in (PITCH, P_PERCENT):
        page.locator(f"{sel} {HANDLE}").wait_for(state="visible", timeout=left())
    page.locator(OVERLAY).first.wait_for(state="visible", timeout=left())
    t_widgets = time.perf_counter() - t0
    page.wait_for_function(
        "(sel) => { const el = document.querySelector(sel);"
        " return el !== null && el.textContent.trim().length > 0; }",
        arg=NUMBERS,
        timeout=left(),
    )
    page.locator(NUMBERS).first.wait_for(state="visible", timeout=left())
    return {"widgets": t_widgets, "ready": time.perf_counter() - t0}


def open_dashboard(session: BrowserSession, url: str, timeout_s: float = 45.0) -> float:
    """Load the dashboard and wait until its widgets and numbers are shown; return the time [s]."""
    return open_dashboard_timed(session, url, timeout_s)["ready"]


def slider_value(session: BrowserSession, slider: str) -> float:
    """The slider's value as its handle announces it (``aria-valuenow``)."""
    return float(session.page.locator(f"{slider} {HANDLE}").get_attribute("aria-valuenow"))


def room_key(session: BrowserSession, slider: str, prefer: str = "ArrowRight") -> str:
    """``prefer`` ("ArrowRight" or "ArrowLeft"), unless the slider is at that end."""
    handle = session.page.locator(f"{slider} {HANDLE}")
    now = float(handle.get_attribute("aria-valuenow"))
    if prefer == "ArrowRight" and now >= float(handle.get_attribute("aria-valuemax")):
        return "ArrowLeft"
    if prefer == "ArrowLeft" and now <= float(handle.get_attribute("aria-valuemin")):
        return "ArrowRight"
    return prefer


def overlay_png(session: BrowserSession) -> bytes:
    """A screenshot of the overlay image as shown (PNG bytes)."""
    return session.page.locator(OVERLAY).first.screenshot()


def press_and_measure(
    session: BrowserSession, slider: str, key: str = "ArrowRight", timeout_s: float = 10.0
) -> dict:
    """Press ``key`` on the focused slider and wait for the new image and numbers.

    Returns
    -------
    dict
        ``latency`` [s] from the key press to both the changed overlay image
        (decoded and painted) and the changed numbers being on the page, the
        two parts ``image`` and ``numbers`` [s], the slider value ``before``
        and ``after``, and the numbers' text ``text_before`` and ``text_after``.

    Raises
    ------
    AssertionError
        If the page did not show both changes within ``timeout_s`` [s]; the
        message tells which of them did not come.
    """
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    page = session.page
    handle = page.locator(f"{slider} {HANDLE}")
    before = slider_value(session, slider)
    handle.focus()
    page.evaluate(_RECORDER_JS, {"overlay": OVERLAY, "numbers": NUMBERS})
    page.keyboard.press(key)
    try:
        page.wait_for_function("window.__yawkitRecorder.done", timeout=timeout_s * 1000)
    except PlaywrightTimeout:
        rec = page.evaluate("window.__yawkitRecorder")
        raise AssertionError(
            f"{slider}: {key} moved the slider {before} -> {slider_value(session, slider)}, "
            f"but within {timeout_s:g} s the overlay image "
            f"{'changed' if rec['tImg'] is not None else 'did NOT change'} and the numbers "
            f"{'changed' if rec['tNum'] is not None else 'did NOT change'}"
        ) from None
    rec = page.evaluate("window.__yawkitRecorder")
    return {
        "latency": (max(rec["tImg"], rec["tNum"]) - rec["tKey"]) / 1000.0,
        "image": (rec["tImg"] - rec["tKey"]) / 1000.0,
        "numbers": (rec["tNum"] - rec["tKey"]) / 1000.0,
        "before": before,
        "after": slider_value(session, slider),
        "text_before": rec["num0"],
        "text_after": rec["num1"],
    }


def wait_for_new_file(folder: Path, before: set[str], timeout_s: float = 30.0) -> list[Path]:
    """Poll ``folder`` until a non-empty file not in ``before`` is there (bounded)."""
    deadline = time.monotonic() + timeout_s
    while True:
        if folder.is_dir():
            new = [
                p
                for p in folder.rglob("*")
                if p.is_file() and str(p) not in before and p.stat().st_size > 0
            ]
            if new:
                return new
        if time.monotonic() > deadline:
            return []
        time.sleep(0.1)


def files_in(folder: Path) -> set[str]:
    """Paths of the files under ``folder`` (empty if it does not exist)."""
    return {str(p) for p in folder.rglob("*") if p.is_file()} if folder.is_dir() else set()
