"""End to end in headless Chromium: the page's 3D replay viewer, from file:// and offline.

The page loads without console errors and without asking for anything but itself, the
canvas is not blank, the time slider and a hover over a time chart change the rendered
pose; broken replays fail the same check (so it can fail), and pages without a replay
still open. Screenshot: ``out/test-artifacts/replay.png``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from bipedlab.report import write_report
from bipedlab.report.replay import THREE_BUNDLE
from .chromium_cdp import CANDIDATES, Chromium, find_chromium
from .replay_fixture import make_replay_run
from .viewer_check import READY, canvas_pixels, changed_fraction, viewer_problems, wait_for

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.browser, pytest.mark.timeout(240)]


@pytest.fixture(scope="module")
def chromium_exe():
    exe = find_chromium()
    if exe is None:
        pytest.skip(f"Chromium not found (looked for $BIPEDLAB_CHROMIUM and {', '.join(CANDIDATES)}); `make test` installs it")
    if not THREE_BUNDLE.is_file():
        pytest.fail(f"the viewer bundle {THREE_BUNDLE} is not built: run `bash scripts/build-viewer.sh` (make does)")
    return exe


@pytest.fixture
def browser(chromium_exe, tmp_path):
    """A fresh Chromium per test: in one browser, a closed tab's software WebGL can hold up the next viewer's start."""
    with Chromium(chromium_exe, tmp_path / "profile", timeout_s=120) as b:
        yield b


@pytest.fixture(scope="module")
def replay_run(tmp_path_factory) -> Path:
    return make_replay_run(tmp_path_factory.mktemp("replay") / "run")


@pytest.fixture(scope="module")
def bare_replay_run(tmp_path_factory) -> Path:
    """The same replay without time series (no plotly on the page: quick to load)."""
    return make_replay_run(tmp_path_factory.mktemp("bare") / "run", series=False)


def _page(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return write_report(dst)


def test_viewer_offline_draws_and_follows_the_slider_and_the_charts(browser, replay_run, tmp_path):
    page = _page(replay_run, tmp_path / "run")
    session = browser.open_page(page.as_uri(), offline=True)
    problems = viewer_problems(browser, session)
    urls = browser.requested_urls()
    # hovering the base_x chart near its right end sets the viewer to a late frame
    browser.evaluate(session, "window.bipedlabReplay.setTime(0)")
    before = canvas_pixels(browser, session)
    box = browser.evaluate(session, "(() => { const gd = [...document.querySelectorAll('.plotly-graph-div')].find(g => g.layout.title.text === 'base_x'); gd.scrollIntoView(); const r = gd.querySelector('.nsewdrag').getBoundingClientRect(); return {x: r.right - 3, y: r.top + r.height / 2}; })()")
    browser.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": box["x"], "y": box["y"]}, session=session)
    frame = wait_for(browser, session, "window.bipedlabReplay.viewers[0].frame > 40 && window.bipedlabReplay.viewers[0].frame")
    after = canvas_pixels(browser, session)
    layers = browser.evaluate(session, "[...document.querySelectorAll('input.replay-layer')].filter(b => !b.disabled).map(b => b.value)")
    browser.evaluate(session, "document.querySelector('#replay').scrollIntoView()")
    shot = browser.screenshot(session, tmp_path / "replay.png", max_height=1800)
    errors = browser.console_errors()
    browser.close_page(session)
    (REPO / "out" / "test-artifacts").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, REPO / "out" / "test-artifacts" / "replay.png")
    assert problems == []
    assert [u for u in urls if not u.startswith(("file:", "data:", "blob:"))] == []
    assert frame > 40 and changed_fraction(before, after) > 0.002
    assert layers == ["com", "zmp", "support", "footprints", "forces"]
    assert errors == []


def _corrupt_file(folder: Path) -> None:
    (folder / "replay.npz").write_bytes(b"PK\x03\x04 this is no zip")


def _damage_page_data(page: Path) -> None:
    """A valid file, its data damaged in the page: the browser cannot decompress it."""
    text = page.read_text()
    start = text.index('id="replay-0-data">') + len('id="replay-0-data">')
    page.write_text(text[:start] + "AAAA" + text[start + 4 :])


@pytest.mark.parametrize("where", ["file", "page"])
def test_a_broken_replay_fails_the_check(browser, bare_replay_run, tmp_path, where):
    folder = tmp_path / "run"
    shutil.copytree(bare_replay_run, folder)
    if where == "file":
        _corrupt_file(folder)
    page = write_report(folder)
    if where == "page":
        _damage_page_data(page)
    session = browser.open_page(page.as_uri())
    problems = viewer_problems(browser, session)
    sections = browser.evaluate(session, "[...document.querySelectorAll('section.card')].map(s => s.id)")
    browser.close_page(session)
    assert any("error in place of the viewer" in p for p in problems), problems
    assert "replay" in sections and "metrics" in sections  # the rest of the page is there


def test_the_check_passes_the_same_replay_unbroken(browser, bare_replay_run, tmp_path):
    session = browser.open_page(_page(bare_replay_run, tmp_path / "run").as_uri())
    problems = viewer_problems(browser, session)
    browser.close_page(session)
    assert problems == []


def test_pages_without_a_replay_still_open(browser, tmp_path):
    folder = tmp_path / "old"  # what a run wrote before replays existed
    folder.mkdir()
    (folder / "metrics.json").write_text('{"steps_completed": 12, "fell": false, "distance_m": 1.3}')
    (folder / "requirements.csv").write_text("joint,peak_torque_nm\nknee,1.2\n")
    page = write_report(folder)
    assert 'class="replay"' not in page.read_text() and "OrbitControls" not in page.read_text()
    session = browser.open_page(page.as_uri())
    wait_for(browser, session, "document.readyState === 'complete'")
    sections = browser.evaluate(session, "[...document.querySelectorAll('section.card')].map(s => s.id)")
    assert browser.console_errors() == [] and "replay" not in sections and "metrics" in sections
    assert browser.evaluate(session, READY) is None
