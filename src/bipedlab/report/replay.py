"""The 3D replay viewer in the page: replay files (``replay.npz``, ``replay_*.npz``) as interactive viewers.

A replay file (written by :func:`bipedlab.sim.replay_log.write_replay`) is read
and checked here with numpy alone; its arrays go into the page gzip-compressed
and base64-encoded, next to a JSON header, and ``viewer/viewer.js`` draws them
with three.js (bundled at install time by ``scripts/build-viewer.sh`` into
``_vendor/three.bundle.js``). A file that cannot be shown gives a message in
place of its viewer; the rest of the page is unaffected.
"""

from __future__ import annotations

import base64
import gzip
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.report.html_parts import esc

FORMAT = "bipedlab-replay/1"
"""The format tag this viewer reads (see :mod:`bipedlab.sim.replay_log`)."""
HERE = Path(__file__).parent
THREE_BUNDLE = HERE / "_vendor" / "three.bundle.js"
"""three.js and its OrbitControls as one script, built from the npm package at install time."""
VIEWER_JS = HERE / "viewer" / "viewer.js"
LAYERS = (("com", "CoM"), ("zmp", "ZMP"), ("support", "support polygon"), ("footprints", "footprints"),
          ("footsteps", "planned footsteps"), ("forces", "contact forces"))
_INT = ("geom_type", "geom_body", "geom_mesh", "mesh_face", "mesh_vertadr", "mesh_vertnum", "mesh_faceadr", "mesh_facenum")
_FLOAT = ("t", "body_pos", "body_quat", "geom_size", "geom_pos", "geom_quat", "geom_rgba", "mesh_vert")
_OPTIONAL = ("com", "zmp", "support", "footprints", "footsteps", "forces", "force_points")


def replay_files(folder: Path) -> tuple[Path, ...]:
    """The replay files of a run folder: ``replay.npz`` first, then ``replay_*.npz`` by name."""
    found = [p for p in folder.glob("replay*.npz") if p.is_file() and (p.name == "replay.npz" or p.name.startswith("replay_"))]
    return tuple(sorted(found, key=lambda p: (p.name != "replay.npz", p.name)))


@dataclass(frozen=True)
class Replay:
    """A checked replay: ``arrays`` by name (the viewer's), ``title``, ``frames`` and ``nbody``."""

    arrays: dict[str, np.ndarray]
    title: str
    frames: int
    nbody: int


def _bad(path: Path, why: str) -> ConfigError:
    return ConfigError(f"{path.name}: {why}", field="replay")


def load_replay(path: Path) -> Replay:
    """Read and check a replay file.

    Raises:
        ConfigError: the file is missing, not an npz, not a bipedlab replay, or its arrays are
            missing, of inconsistent shapes or not finite where the viewer needs numbers.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise _bad(path, "not found") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise _bad(path, f"not readable as a replay file ({exc})") from None
    tag = str(data["format"]) if "format" in data and data["format"].dtype.kind == "U" else None
    if tag != FORMAT:
        raise _bad(path, f"not a bipedlab replay (format {tag!r}, expected {FORMAT!r})")
    missing = [k for k in (*_INT, *_FLOAT) if k not in data]
    if missing:
        raise _bad(path, f"missing arrays {', '.join(missing)}")
    arrays = {k: np.asarray(data[k], dtype=np.int32 if k in _INT else np.float32) for k in (*_INT, *_FLOAT)}
    arrays |= {k: np.asarray(data[k], dtype=np.float32) for k in _OPTIONAL if k in data}
    _check(path, arrays)
    frames, nbody = arrays["body_pos"].shape[:2]
    return Replay(arrays, str(data.get("title", "")), int(frames), int(nbody))


def _check(path: Path, a: dict[str, np.ndarray]) -> None:
    n = len(a["t"])
    if n == 0 or a["body_pos"].ndim != 3 or a["body_pos"].shape[0] != n or a["body_pos"].shape[2] != 3:
        raise _bad(path, f"body_pos has shape {a['body_pos'].shape}, expected ({n}, nbody, 3) for {n} frames")
    nbody = a["body_pos"].shape[1]
    if a["body_quat"].shape != (n, nbody, 4):
        raise _bad(path, f"body_quat has shape {a['body_quat'].shape}, expected {(n, nbody, 4)}")
    for k in ("t", "body_pos", "body_quat"):
        if not np.isfinite(a[k]).all():
            raise _bad(path, f"{k} is not finite")
    g = len(a["geom_type"])
    for k, width in (("geom_size", 3), ("geom_pos", 3), ("geom_quat", 4), ("geom_rgba", 4)):
        if a[k].shape != (g, width):
            raise _bad(path, f"{k} has shape {a[k].shape}, expected {(g, width)} for {g} geoms")
    if len(a["geom_body"]) != g or len(a["geom_mesh"]) != g or (g and not 0 <= a["geom_body"].min() <= a["geom_body"].max() < nbody):
        raise _bad(path, f"geom_body must name one of the {nbody} bodies per geom")
    nmesh, nvert = len(a["mesh_vertadr"]), len(a["mesh_vert"])
    if (a["geom_mesh"] >= nmesh).any() or (nmesh and (a["mesh_vertadr"] + a["mesh_vertnum"]).max() > nvert):
        raise _bad(path, "mesh indices out of range")
    for k, width in (("com", 3), ("zmp", 3)):
        if k in a and a[k].shape != (n, width):
            raise _bad(path, f"{k} has shape {a[k].shape}, expected {(n, width)}")
    if ("forces" in a) and a.get("force_points", np.zeros(0)).shape != a["forces"].shape:
        raise _bad(path, "forces and force_points must have the same shape (n, c, 3)")


def _pack(replay: Replay) -> tuple[dict, str]:
    """The viewer's header and its arrays as base64 of one gzip-compressed buffer (4-byte aligned)."""
    chunks, arrays, offset = [], {}, 0
    for name, a in replay.arrays.items():
        raw = np.ascontiguousarray(a).tobytes()
        arrays[name] = {"dtype": "int32" if a.dtype == np.int32 else "float32", "offset": offset, "length": int(a.size)}
        chunks.append(raw)
        offset += len(raw)
    a = replay.arrays
    head = {
        "title": replay.title, "frames": replay.frames, "nbody": replay.nbody, "ngeom": int(len(a["geom_type"])),
        "support_width": int(a["support"].shape[1]) if "support" in a else 0,
        "contacts": int(a["forces"].shape[1]) if "forces" in a else 0, "arrays": arrays,
    }
    return head, base64.b64encode(gzip.compress(b"".join(chunks), compresslevel=9, mtime=0)).decode("ascii")


def viewer_html(path: Path, index: int) -> str:
    """One viewer for the replay at ``path``, or the reason it cannot be shown in its place."""
    try:
        replay = load_replay(path)
    except ConfigError as exc:
        return error_html(str(exc), index, path.name)
    head, data = _pack(replay)
    rid = f"replay-{index}"
    layers = "".join(f'<label><input type="checkbox" class="replay-layer" value="{k}" checked> {esc(label)}</label>' for k, label in LAYERS)
    title = esc(replay.title or path.name)
    return (
        f'<div class="replay" data-replay="{rid}"><h3>{title} <code>{esc(path.name)}</code></h3>'
        '<div class="replay-stage"><canvas class="replay-canvas"></canvas></div>'
        '<div class="replay-bar"><button type="button" class="replay-play">\u25b6 play</button>'
        '<input type="range" class="replay-time" min="0" max="0" step="1" value="0">'
        '<span class="replay-clock"></span>'
        '<select class="replay-speed"><option value="0.25">0.25\u00d7</option><option value="0.5">0.5\u00d7</option>'
        '<option value="1" selected>1\u00d7</option><option value="2">2\u00d7</option></select>'
        '<label><input type="checkbox" class="replay-follow" checked> follow</label>'
        '<button type="button" class="replay-reset">reset view</button></div>'
        f'<div class="replay-layers">{layers}</div>'
        f'<script type="application/json" id="{rid}-head">{_json_in_html(head)}</script>'
        f'<script type="application/octet-stream" id="{rid}-data">{data}</script></div>'
    )


def error_html(message: str, index: int, name: str) -> str:
    """The message shown in place of a viewer."""
    return f'<div class="replay failed" id="replay-error-{index}"><h3><code>{esc(name)}</code></h3><p class="replay-error">The 3D replay cannot be shown: {esc(message)}</p></div>'


def _json_in_html(data: dict) -> str:
    return json.dumps(data, separators=(",", ":")).replace("</", "<\\/")


def viewer_available() -> bool:
    """Whether the viewer's scripts are there (the three.js bundle is built at install time)."""
    return THREE_BUNDLE.is_file() and VIEWER_JS.is_file()


def viewer_scripts() -> str:
    """three.js and the viewer, inline (once per page); an empty string when they are not there."""
    if not viewer_available():
        return ""
    return f"<script>{THREE_BUNDLE.read_text(encoding='utf-8')}</script><script>{VIEWER_JS.read_text(encoding='utf-8')}</script>"


def missing_bundle_message() -> str:
    """Why the viewer cannot run when :data:`THREE_BUNDLE` is missing, and how to build it."""
    return ("the viewer's JavaScript is not built (three.js bundle missing: run `bash scripts/build-viewer.sh`, "
            "which `make` runs; it needs npm)")
