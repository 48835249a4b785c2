"""The browser check of a page's 3D replay viewer: what a person would look for, measured on pixels.

:func:`viewer_problems` opens nothing itself: it takes a page already loaded in
:class:`~chromium_cdp.Chromium` and returns what is wrong (empty when all is well):
console errors, an error shown in place of the viewer, a blank canvas, a time slider
whose move does not change the rendered pixels.
"""

from __future__ import annotations

import base64
import io
import time

import numpy as np

READY = "(() => { const r = window.bipedlabReplay; const err = [...document.querySelectorAll('.replay-error')].map(e => e.textContent);" \
        " return (r && r.ready) || err.length ? {ready: !!(r && r.ready), viewers: r ? r.viewers.length : 0, errors: err} : null; })()"


def wait_for(browser, session, expression: str, *, timeout_s: float = 60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = browser.evaluate(session, expression)
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {expression}")


def canvas_pixels(browser, session, index: int = 0) -> np.ndarray:
    """The viewer canvas as it is on screen (a CDP screenshot of its box), RGB uint8 (h, w, 3)."""
    import imageio.v3 as iio

    box = browser.evaluate(session, f"(() => {{ const c = document.querySelectorAll('canvas.replay-canvas')[{index}]; c.scrollIntoView(); const r = c.getBoundingClientRect(); return {{x: r.x + window.scrollX, y: r.y + window.scrollY, w: r.width, h: r.height}}; }})()")
    clip = {"x": box["x"], "y": box["y"], "width": box["w"], "height": box["h"], "scale": 1}
    shot = browser.send("Page.captureScreenshot", {"format": "png", "clip": clip, "captureBeyondViewport": True}, session=session)["data"]
    return iio.imread(io.BytesIO(base64.b64decode(shot)))[..., :3]


def is_blank(pixels: np.ndarray) -> bool:
    """Fewer than 1 % of the pixels differ from the most common colour (an empty or one-colour canvas)."""
    flat = pixels.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    return counts.max() > 0.99 * len(flat) or len(colours) < 8


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels whose colour differs by more than 8 levels in some channel."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 8).mean())


def set_slider(browser, session, frame: int, index: int = 0) -> None:
    """Move the time slider like a user (value, then an ``input`` event) and wait two animation frames."""
    browser.evaluate(session, f"(() => {{ const s = document.querySelectorAll('input.replay-time')[{index}]; s.value = '{frame}'; s.dispatchEvent(new Event('input')); }})()")
    browser.evaluate(session, "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def viewer_problems(browser, session) -> list[str]:
    """What is wrong with the page's first viewer; ``[]`` when it loads cleanly, draws and follows its slider."""
    state = wait_for(browser, session, READY)
    problems = [f"error in place of the viewer: {e}" for e in state["errors"]]
    problems += browser.console_errors()
    if not state["viewers"]:
        return problems + ["no viewer started"]
    first = canvas_pixels(browser, session)
    if is_blank(first):
        problems.append("the viewer's canvas is blank")
    frames = int(browser.evaluate(session, "Number(document.querySelector('input.replay-time').max)"))
    set_slider(browser, session, frames // 2)
    moved = canvas_pixels(browser, session)
    if changed_fraction(first, moved) < 0.002:
        problems.append(f"moving the time slider to frame {frames // 2} changed {changed_fraction(first, moved):.4f} of the pixels")
    return problems
