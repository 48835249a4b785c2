"""The report's 3D replay viewer: page size of a 12-step walk, load and frame times, and the candidate libraries.

    python -m benchmarks.replay_viewer                       # the 12-step walk (simulated once into .bench/walk12)
    python -m benchmarks.replay_viewer --run DIR             # any run folder with a replay.npz
    python -m benchmarks.replay_viewer --meshcat-js main.min.js --viser-client index.html

Measured in headless Chromium (software WebGL, as in the tests), offline, the page opened
from file://. Candidates: this repo's three.js bundle (npm ``three``), MuJoCo Studio's web
viewer (``mujoco-studio-wasm``, installed with the ``mujoco`` wheel), and, when their files
are given, meshcat's bundled viewer (``meshcat`` wheel, ``viewer/dist/main.min.js``) and
viser's client (``viser`` wheel, ``client/build/index.html``). Writes
``benchmarks/results/replay_viewer.md``.
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
MB = 2**20


def _cdp():
    spec = importlib.util.spec_from_file_location("chromium_cdp", REPO / "tests" / "report" / "chromium_cdp.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _walk(folder: Path, steps: int) -> Path:
    if not (folder / "replay.npz").exists():
        shutil.rmtree(folder, ignore_errors=True)
        subprocess.run([sys.executable, "-m", "bipedlab.cli.main", "walk", "--controller", "thesis", "--steps", str(steps), "--out", str(folder)], check=True)
    return folder


def _ready(browser, session, timeout_s: float = 120.0) -> float:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if browser.evaluate(session, "!!(window.bipedlabReplay && window.bipedlabReplay.ready) || !!document.querySelector('.replay-error')"):
            return time.monotonic() - t0
        time.sleep(0.05)
    raise TimeoutError("viewer not ready")


FRAME_TIMES = """(() => { const v = window.bipedlabReplay.viewers[0]; const n = Math.min(v.n, 200); const t0 = performance.now();
  for (let i = 0; i < n; i++) { v.show(Math.floor(i * (v.n - 1) / Math.max(n - 1, 1))); v.renderer.render(v.scene, v.camera); }
  v.renderer.getContext().finish(); return {frames: v.n, ms_per_frame: (performance.now() - t0) / n}; })()"""


def measure_page(exe: str, page: Path, repeats: int) -> dict:
    cdp = _cdp()
    loads, readies, frames = [], [], []
    errors = []
    for _ in range(repeats):  # a fresh browser each time, as a person opening the page (in one browser, a
        # closed tab's software WebGL made the next viewer take a minute to start)
        with tempfile.TemporaryDirectory() as profile, cdp.Chromium(exe, Path(profile), timeout_s=300) as browser:
            t0 = time.monotonic()
            session = browser.open_page(page.as_uri(), offline=True)
            loads.append(time.monotonic() - t0)
            readies.append(loads[-1] + _ready(browser, session))
            frames.append(browser.evaluate(session, FRAME_TIMES))
            errors += browser.console_errors()
    return {"load_s": statistics.median(loads), "ready_s": statistics.median(readies), "frames": frames[0]["frames"],
            "ms_per_frame": statistics.median(f["ms_per_frame"] for f in frames), "errors": errors}


def measure_studio(exe: str) -> dict:
    """MuJoCo Studio's web viewer opened from file:// with no server, offline."""
    import mujoco_studio_wasm

    dist = Path(mujoco_studio_wasm.DIST_DIR)
    size = sum(p.stat().st_size for p in dist.iterdir() if p.is_file())
    cdp = _cdp()
    with tempfile.TemporaryDirectory() as profile, cdp.Chromium(exe, Path(profile), timeout_s=120) as browser:
        session = browser.open_page((dist / "index.html").as_uri(), offline=True)
        time.sleep(5.0)
        errors = browser.console_errors()
        canvas = browser.evaluate(session, "document.querySelectorAll('canvas').length")
    return {"bytes": size, "errors": errors, "canvases": canvas}


MESHCAT_PAGE = """<!DOCTYPE html><html><body><div id="pane" style="width:1200px;height:600px"></div><script>{js}</script><script>
const t0 = performance.now(); const viewer = new MeshCat.Viewer(document.getElementById("pane"));
viewer.handle_command({{type: "set_object", path: "/box", object: {{metadata: {{version: 4.5, type: "Object"}},
  geometries: [{{uuid: "g", type: "BoxGeometry", width: 0.2, height: 0.1, depth: 0.4}}], materials: [{{uuid: "m", type: "MeshLambertMaterial", color: 16711680}}],
  object: {{uuid: "o", type: "Mesh", geometry: "g", material: "m"}}}}}});
requestAnimationFrame(() => requestAnimationFrame(() => {{ window.meshcatReady = performance.now() - t0; }}));
</script></body></html>"""


def measure_meshcat(exe: str, js: Path) -> dict:
    cdp = _cdp()
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "meshcat.html"
        page.write_text(MESHCAT_PAGE.format(js=js.read_text(encoding="utf-8")))
        with cdp.Chromium(exe, Path(tmp) / "profile", timeout_s=120) as browser:
            t0 = time.monotonic()
            session = browser.open_page(page.as_uri(), offline=True)
            while not browser.evaluate(session, "window.meshcatReady || null") and time.monotonic() - t0 < 60:
                time.sleep(0.05)
            ready = time.monotonic() - t0
            errors = browser.console_errors()
    return {"bytes": js.stat().st_size, "ready_s": ready, "errors": errors}


def _blocked(errors: list[str]) -> str:
    """What the errors say, without this machine's paths: the files the page could not load."""
    import re

    names = sorted({Path(u).name for e in errors for u in re.findall(r"file://[^\s']+", e)})
    return f"its page could not load {', '.join(names)} from file://" if names else (errors[0][:80] if errors else "-")


def _shown(argv: list[str]) -> str:
    """The command line with file arguments cut to their names (no machine paths in the results)."""
    return " ".join(Path(a).name if "/" in a and not a.startswith(".bench") else a for a in argv)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", type=Path, help="run folder with replay.npz (default: the 12-step walk in .bench/walk12)")
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--meshcat-js", type=Path, help="meshcat's viewer/dist/main.min.js (from `pip download meshcat`)")
    ap.add_argument("--viser-client", type=Path, help="viser's client/build/index.html (from `pip download viser`)")
    args = ap.parse_args(argv if argv is not None else [])
    from bipedlab.report import write_report
    from bipedlab.report.replay import THREE_BUNDLE, VIEWER_JS

    exe = _cdp().find_chromium()
    if exe is None:
        raise SystemExit("benchmarks.replay_viewer: Chromium not found")
    run = args.run or _walk(REPO / ".bench" / f"walk{args.steps}", args.steps)
    page = write_report(run).resolve()
    text = page.read_text()
    replay_bytes = sum(len(s) for s in text.split('id="replay-0-data">')[1:2]) and len(text.split('id="replay-0-data">')[1].split("</script>")[0])
    video = sum(p.stat().st_size for p in run.glob("*.mp4"))
    m = measure_page(exe, page, 1)
    with tempfile.TemporaryDirectory() as tmp:  # the viewer alone: metrics.json and the replay, no plots, no video
        alone = Path(tmp) / "alone"
        alone.mkdir()
        for name in ("metrics.json", "replay.npz"):
            shutil.copyfile(run / name, alone / name)
        m_alone = measure_page(exe, write_report(alone).resolve(), args.repeats)
    studio = measure_studio(exe)
    rows = [
        ("three.js 0.187 (npm `three`, esbuild bundle) + viewer.js, this page", f"{(THREE_BUNDLE.stat().st_size + VIEWER_JS.stat().st_size) / MB:.2f}",
         "yes" if not m["errors"] else "errors: " + "; ".join(m["errors"][:2]), f"{m_alone['ready_s']:.2f} s to the first frame of the replay (page with the viewer alone)"),
        ("MuJoCo Studio web viewer (`mujoco-studio-wasm` 4.2, in the mujoco wheel)", f"{studio['bytes'] / MB:.2f}",
         f"no: {len(studio['errors'])} console errors ({_blocked(studio['errors'])}); it streams the UI and state from its Python server over websockets",
         "n/a (needs its server)"),
    ]
    if args.meshcat_js:
        mc = measure_meshcat(exe, args.meshcat_js)
        rows.append(("meshcat 0.3.2 (`meshcat` wheel, bundled three.js)", f"{mc['bytes'] / MB:.2f}", "yes" if not mc["errors"] else "errors", f"{mc['ready_s']:.2f} s to a first box (empty page otherwise)"))
    if args.viser_client:
        rows.append(("viser 1.1.1 client (`viser` wheel)", f"{args.viser_client.stat().st_size / MB:.2f}", "no: the scene comes from the viser server over a websocket (or a .viser recording fetched over HTTP)", "n/a"))
    lines = [
        "# replay_viewer",
        "",
        f"Command: `.venv/bin/python -m benchmarks.replay_viewer {_shown(argv or [])}` (main.min.js from `pip download meshcat==0.3.2`,"
        f" index.html from `pip download viser==1.1.1`). Machine: {platform.machine()}, Python {platform.python_version()},"
        f" load average {__import__('os').getloadavg()[0]:.0f} from other jobs, {time.strftime('%Y-%m-%d')};",
        "2 shared cores; headless Chromium with software WebGL (SwiftShader), offline, page from file://. The whole page is loaded once, "
        f"the viewer alone {args.repeats} times (medians); frame time over 200 frames spread over the replay.",
        "",
        f"### The page of `{run.name}` ({m['frames']} replay frames)",
        "",
        "| part | size [MB] |",
        "|---|---|",
        f"| whole page (index.html) | {page.stat().st_size / MB:.2f} |",
        f"| replay data in the page (gzip + base64) | {replay_bytes / MB:.2f} |",
        f"| replay.npz | {(run / 'replay.npz').stat().st_size / MB:.2f} |",
        f"| video file(s) ({'embedded' if 'embedded</figcaption>' in text else 'linked: embedded, the page would pass 20 MB'}) | {video / MB:.2f} |",
        "",
        f"Whole page: load event {m['load_s']:.2f} s, viewer ready {m['ready_s']:.2f} s. The viewer alone (metrics.json + replay.npz):",
        f"load event {m_alone['load_s']:.2f} s, ready {m_alone['ready_s']:.2f} s; one frame (pose update + render) {m_alone['ms_per_frame']:.2f} ms",
        f"({1000 / m_alone['ms_per_frame']:.0f} frames/s possible with software WebGL).",
        "",
        "### Viewer libraries",
        "",
        "| library | script bytes [MB] | works offline from file:// | time |",
        "|---|---|---|---|",
        *[f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows],
        "",
    ]
    out = HERE / "results" / "replay_viewer.md"
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
