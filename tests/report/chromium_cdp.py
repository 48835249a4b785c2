"""A minimal Chrome DevTools Protocol client over ``--remote-debugging-pipe``.

No port, no websocket: Chromium reads commands from fd 3 and writes replies
and events to fd 4, each a JSON message ended by a NUL byte. Enough to load
a page, collect console errors, evaluate JavaScript and take a screenshot.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import queue
import shutil
import subprocess
import threading
import time
from pathlib import Path
from typing import Any

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--no-first-run", "--no-default-browser-check", "--mute-audio", "--hide-scrollbars",
    "--enable-unsafe-swiftshader",  # software WebGL for the 3D replay viewer (trusted local pages; no GPU here)
)


def find_chromium() -> str | None:
    """The Chromium executable: ``$BIPEDLAB_CHROMIUM``, else the first of :data:`CANDIDATES` on PATH."""
    env = os.environ.get("BIPEDLAB_CHROMIUM")
    if env:
        return env if Path(env).exists() else shutil.which(env)
    return next((p for p in map(shutil.which, CANDIDATES) if p), None)


class Chromium:
    """A headless Chromium driven over its DevTools pipe (use as a context manager)."""

    def __init__(self, exe: str, user_data_dir: Path, *, timeout_s: float = 60.0) -> None:
        self.timeout_s = timeout_s
        cmd_r, self._cmd_w = os.pipe()
        self._evt_r, evt_w = os.pipe()

        def _fds() -> None:  # in the child: our pipe ends become fds 3 (in) and 4 (out)
            a, b = fcntl.fcntl(cmd_r, fcntl.F_DUPFD, 10), fcntl.fcntl(evt_w, fcntl.F_DUPFD, 10)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={user_data_dir}", "--remote-debugging-pipe", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            preexec_fn=_fds, pass_fds=(3, 4),
        )
        os.close(cmd_r)
        os.close(evt_w)
        self.events: list[dict[str, Any]] = []
        self._replies: queue.Queue[dict[str, Any]] = queue.Queue()
        self._next_id = 0
        threading.Thread(target=self._read, daemon=True).start()
        self.stderr_lines: list[str] = []
        threading.Thread(target=self._drain_stderr, daemon=True).start()

    def _drain_stderr(self) -> None:
        for line in self.proc.stderr:  # type: ignore[union-attr]
            self.stderr_lines.append(line.decode(errors="replace").rstrip())

    def _read(self) -> None:
        buffer = b""
        while chunk := os.read(self._evt_r, 1 << 16):
            buffer += chunk
            *messages, buffer = buffer.split(b"\0")
            for raw in messages:
                msg = json.loads(raw)
                (self._replies.put if "id" in msg else self.events.append)(msg)

    def send(self, method: str, params: dict[str, Any] | None = None, *, session: str | None = None) -> dict[str, Any]:
        """Send one command and return its ``result`` (raises on a protocol error)."""
        self._next_id += 1
        msg: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        try:
            os.write(self._cmd_w, json.dumps(msg).encode() + b"\0")
        except BrokenPipeError:
            self.proc.wait(timeout=10)
            tail = "\n".join(self.stderr_lines[-10:])
            raise RuntimeError(f"Chromium exited with {self.proc.returncode} before {method}; stderr:\n{tail}") from None
        deadline = time.monotonic() + self.timeout_s
        while True:
            try:
                reply = self._replies.get(timeout=max(0.1, deadline - time.monotonic()))
            except queue.Empty:
                state = "running" if self.proc.poll() is None else f"exited with {self.proc.returncode}"
                tail = "\n".join(self.stderr_lines[-10:])
                raise TimeoutError(f"Chromium did not answer {method} within {self.timeout_s} s ({state}); stderr:\n{tail}") from None
            if reply["id"] == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def wait_event(self, method: str, *, timeout_s: float | None = None) -> dict[str, Any]:
        """Wait for the first event named ``method``."""
        deadline = time.monotonic() + (timeout_s or self.timeout_s)
        while time.monotonic() < deadline:
            found = next((e for e in self.events if e.get("method") == method), None)
            if found:
                return found
            time.sleep(0.05)
        raise TimeoutError(f"no {method} within {timeout_s or self.timeout_s} s")

    def open_page(self, url: str, *, width: int = 1400, height: int = 900, offline: bool = False) -> str:
        """Open ``url`` in a new tab with console/log and request capture on; returns the session id.

        ``offline``: the tab has no network at all (CDP network emulation), as on a machine without one.
        """
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(f"{domain}.enable", session=session)
        if offline:
            self.send("Network.emulateNetworkConditions", {"offline": True, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1}, session=session)
        self.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session=session)
        self.send("Page.navigate", {"url": url}, session=session)
        self.wait_event("Page.loadEventFired")
        return session

    def close_page(self, session: str) -> None:
        """Close the tab of ``session`` (an open tab keeps running its scripts and slows the next)."""
        target = self.send("Target.getTargetInfo", session=session)["targetInfo"]["targetId"]
        self.send("Target.closeTarget", {"targetId": target})

    def evaluate(self, session: str, expression: str) -> Any:
        """The JSON value of a JavaScript expression in the page."""
        result = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True}, session=session)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def requested_urls(self) -> list[str]:
        """Every URL the pages asked for so far (the page itself included)."""
        return [e["params"]["request"]["url"] for e in self.events if e.get("method") == "Network.requestWillBeSent"]

    def console_errors(self) -> list[str]:
        """Console errors, uncaught exceptions and error log entries seen so far."""
        errors = []
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append("console: " + " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
            elif e.get("method") == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                errors.append("exception: " + str(d.get("exception", {}).get("description", d.get("text"))))
            elif e.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                errors.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
        return errors

    def screenshot(self, session: str, path: Path, *, max_height: int = 16000) -> Path:
        """Save a full-page PNG screenshot (at most ``max_height`` CSS px tall)."""
        size = self.send("Page.getLayoutMetrics", session=session)["cssContentSize"]
        clip = {"x": 0, "y": 0, "width": size["width"], "height": min(size["height"], max_height), "scale": 1}
        data = self.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True, "clip": clip}, session=session)["data"]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        """Close the browser (kill it if it does not exit within 10 s)."""
        try:
            self.send("Browser.close")
        except Exception:  # noqa: BLE001 - best effort, the process is ended below anyway
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._cmd_w)

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
