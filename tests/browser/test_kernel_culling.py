"""Kernels of pages that are gone are stopped; the kernel of an open page is kept.

The stand-in notebook (fast), a server whose culler runs every second with a
short idle timeout, and headless Chromium. A page closed without its
``beforeunload`` handler (a crashed or killed browser tab: Voilà is not told)
leaves its kernel to the culler. (A page closed normally tells Voilà itself.)

The timeout must outlast the page's own loading: the kernel starts with the
request, and until the page's scripts connect to it, it is idle and
unconnected (on 2 busy cores that took over 3 s).
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from browser_harness import PITCH, chromium_page, open_dashboard

from yawkit.dashboard import _alive, _descendants, launch

pytestmark = pytest.mark.browser

STANDIN = Path(__file__).resolve().parent / "standin_dashboard.ipynb"
IDLE_S = 12.0


def _kernels(board) -> list[int]:
    """Kernel processes below the Voilà process."""
    out = []
    for pid in _descendants(board.process.pid):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if b"ipykernel" in cmd and _alive(pid):
            out.append(pid)
    return out


def _wait(pred, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(0.2)
    return pred()


@pytest.fixture
def culling_board(browser_tools, case_file, tmp_path):
    board = launch(
        case_file,
        STANDIN,
        report_dir=tmp_path / "report",
        log_path=tmp_path / "voila.log",
        cull_idle_timeout=IDLE_S,
        cull_interval=1.0,
    )
    try:
        yield board
    finally:
        board.stop(timeout=10.0)
        print(board.log_text()[-3000:])


def test_killed_page_kernel_is_culled(culling_board, tmp_path):
    board = culling_board
    with chromium_page(tmp_path / "profile", board.url) as session:
        open_dashboard(session, board.url, timeout_s=60.0)
        kernels = _kernels(board)
        assert len(kernels) == 1, f"one page, one kernel; found {kernels}"
        # an open page is connected: idle for longer than the timeout, it is kept
        session.page.locator(f"{PITCH} .noUi-handle").focus()
        time.sleep(IDLE_S + 2.0)
        assert _kernels(board) == kernels, "the culler stopped the kernel of an open page"
        session.page.close(run_before_unload=False)  # no word to Voilà
        assert _wait(lambda: not _kernels(board), IDLE_S + 15.0), (
            f"the kernel {kernels} of the closed page still runs"
        )
    assert "Culling 'idle' kernel" in board.log_text()  # nobody told Voilà: its culler did it
    assert board.running  # the server itself stays up for the next page
