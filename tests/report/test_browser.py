"""End to end: headless Chromium opens a generated page from the file system.

Checks that it loads without console errors, that figures, the video and the
interactive charts are there and render, and saves a full-page screenshot
(pytest tmp dir and ``out/test-artifacts/report.png``).
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import pytest

from bipedlab.report import write_report
from .chromium_cdp import CANDIDATES, Chromium, find_chromium
from .viewer_check import wait_for as _wait_for

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.browser, pytest.mark.timeout(180)]


@pytest.fixture(scope="module")
def chromium_exe():
    exe = find_chromium()
    if exe is None:
        pytest.skip(
            f"Chromium not found (looked for $BIPEDLAB_CHROMIUM and {', '.join(CANDIDATES)}); "
            "install it with `apt-get install -y chromium` (`make test` does) to run the browser test"
        )
    return exe


def test_page_loads_cleanly_in_chromium(chromium_exe, full_run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(full_run, folder)
    page = write_report(folder)
    with Chromium(chromium_exe, tmp_path / "profile") as browser:
        session = browser.open_page(page.as_uri())
        n_plots = _wait_for(browser, session, "document.querySelectorAll('.plotly-graph-div .main-svg').length >= 4 && document.querySelectorAll('.plotly-graph-div').length")
        video = _wait_for(browser, session, "(() => { const v = document.querySelector('video'); return v && v.readyState >= 1 && {ready: v.readyState, error: v.error && v.error.code, duration: v.duration, w: v.videoWidth}; })()")
        images = browser.evaluate(session, "[...document.images].map(i => i.complete && i.naturalWidth)")
        sections = browser.evaluate(session, "[...document.querySelectorAll('section.card')].map(s => s.id)")
        disagree = browser.evaluate(session, "getComputedStyle(document.querySelector('tr.disagree')).backgroundColor")
        shot = browser.screenshot(session, tmp_path / "report.png")
        errors = browser.console_errors()
    artifacts = REPO / "out" / "test-artifacts"
    artifacts.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, artifacts / "report.png")

    assert errors == []
    assert n_plots == 4
    assert images == [400, 400]  # both PNGs decoded (5 in x 80 dpi)
    assert video["error"] is None and video["duration"] == pytest.approx(1.2, abs=0.15) and video["w"] == 96
    assert sections == ["comparison", "parameters", "metrics", "figures", "video", "interactive-plots", "tables", "sweep"]
    assert disagree != "rgba(0, 0, 0, 0)"
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000


def test_console_error_check_is_not_vacuous(chromium_exe, tmp_path):
    page = tmp_path / "bad.html"
    page.write_text("<!DOCTYPE html><html><body><script>console.error('boom'); undefined_function();</script></body></html>")
    with Chromium(chromium_exe, tmp_path / "profile") as browser:
        browser.open_page(page.as_uri())
        time.sleep(0.3)
        errors = browser.console_errors()
    assert any("boom" in e for e in errors) and any("undefined_function" in e for e in errors)
