"""Images and videos in the page: data URIs so the page stands alone."""

from __future__ import annotations

import base64
from pathlib import Path

from bipedlab.report.html_parts import esc

_MIME = {
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".svg": "image/svg+xml",
    ".mp4": "video/mp4",
    ".webm": "video/webm",
}


def data_uri(path: Path) -> str:
    """``data:<mime>;base64,...`` of a file (MIME type from its suffix)."""
    mime = _MIME.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def caption(path: Path) -> str:
    """A readable caption from a file name: ``torque_knee.png`` -> ``torque knee``."""
    return path.stem.replace("_", " ").replace("-", " ")


def image_html(path: Path) -> str:
    """A ``<figure>`` with the image embedded and its file name as caption."""
    return (
        f'<figure class="figure"><img src="{data_uri(path)}" alt="{esc(caption(path))}" loading="eager">'
        f"<figcaption>{esc(caption(path))} <code>{esc(path.name)}</code></figcaption></figure>"
    )


def video_html(path: Path, *, embed_max_bytes: int, why_linked: str = "") -> str:
    """A ``<video>`` element: embedded up to ``embed_max_bytes`` [bytes], else linked relatively.

    A linked video plays only while the file stays next to ``index.html``; ``why_linked``
    is added to its caption.
    """
    size = path.stat().st_size
    mime = _MIME.get(path.suffix.lower(), "video/mp4")
    if size <= embed_max_bytes:
        src, note = data_uri(path), "embedded"
    else:
        src, note = esc(path.name), f"linked ({size / 2**20:.0f} MB{why_linked}, keep it next to index.html)"
    return (
        f'<figure class="video"><video controls muted loop playsinline preload="auto">'
        f'<source src="{src}" type="{mime}">Your browser cannot play {esc(path.name)}.</video>'
        f'<figcaption>{esc(caption(path))} <code>{esc(path.name)}</code> \u00b7 {esc(note)}</figcaption></figure>'
    )
