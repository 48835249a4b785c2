"""Tables from files: ``*.csv`` (requirements, selection ranking) and ``*.md``."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from markdown_it import MarkdownIt

from bipedlab.report.html_parts import esc, table


def csv_html(path: Path, *, max_rows: int) -> str:
    """A CSV file (first row = header) as an HTML table of at most ``max_rows`` rows.

    The delimiter (``,`` ``;`` or tab) is sniffed. A file that is not a
    table gives a short note instead of raising.
    """
    text = path.read_text(encoding="utf-8", errors="replace")
    if not text.strip():
        return f'<p class="muted">{esc(path.name)} is empty.</p>'
    try:
        dialect = csv.Sniffer().sniff(text[:4096], delimiters=",;\t")
    except csv.Error:
        dialect = csv.excel
    rows = list(csv.reader(io.StringIO(text), dialect))
    header, body = rows[0], [r for r in rows[1:] if r]
    width = len(header)
    body = [(r + [""] * width)[:width] for r in body]
    note = ""
    if len(body) > max_rows:
        note = f'<p class="muted">first {max_rows} of {len(body)} rows</p>'
        body = body[:max_rows]
    return table(header, body) + note


def markdown_html(path: Path) -> str:
    """A Markdown file (tables and prose) as HTML; raw HTML in it is escaped."""
    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    rendered = md.render(path.read_text(encoding="utf-8", errors="replace"))
    rendered = rendered.replace("<table>", '<table class="data">')
    return f'<div class="markdown">{rendered}</div>'
