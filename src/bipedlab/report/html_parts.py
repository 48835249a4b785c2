"""Small HTML building blocks: escaping, number formatting, tables, sections.

Every function returns an HTML fragment as a string and escapes what it is given.
"""

from __future__ import annotations

import html
import json
import math
import re
from typing import Any, Iterable, Mapping, Sequence

_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def esc(text: Any) -> str:
    """``text`` as escaped HTML (attribute-safe)."""
    return html.escape(str(text), quote=True)


def slug(text: str) -> str:
    """An HTML id made from ``text`` (lowercase letters, digits and dashes)."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def is_number(value: Any) -> bool:
    """True for ints/floats (not bools) and strings that read as a number."""
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return isinstance(value, str) and bool(_NUMBER.match(value.strip()))


def format_value(value: Any, *, max_items: int = 8) -> str:
    """A short human-readable text for a metric or parameter value.

    Floats get 6 significant digits, ``None`` an em dash, booleans yes/no;
    long lists are summarized by their length.
    """
    if value is None:
        return "\u2014"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        if len(value) > max_items:
            return f"[{len(value)} values]"
        return "[" + ", ".join(format_value(v, max_items=max_items) for v in value) + "]"
    if isinstance(value, Mapping):
        text = json.dumps(value, default=str)
        return text if len(text) <= 120 else f"{{{len(value)} entries}}"
    return str(value)


def _numeric_columns(rows: list[Sequence[Any]], width: int) -> list[bool]:
    columns = []
    for i in range(width):
        cells = [r[i] for r in rows if i < len(r) and r[i] not in (None, "")]
        columns.append(bool(cells) and all(is_number(c) for c in cells))
    return columns


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[Any]],
    *,
    css_class: str = "data",
    row_classes: Sequence[str] | None = None,
    align_numbers: bool = True,
) -> str:
    """An HTML table; all-numeric columns are right-aligned (class ``num``).

    Args:
        headers: column titles.
        rows: cell values (formatted with :func:`format_value`, then escaped).
        css_class: class of the ``<table>``.
        row_classes: optional class per row (e.g. ``"disagree"``).
        align_numbers: right-align columns that hold only numbers.
    """
    rows = list(rows)
    numeric = _numeric_columns(rows, len(headers)) if align_numbers else [False] * len(headers)
    num = [' class="num"' if n else "" for n in numeric] + [""] * max(0, max((len(r) for r in rows), default=0) - len(headers))
    head = "".join(f"<th{num[i]}>{esc(h)}</th>" for i, h in enumerate(headers))
    body = []
    for k, row in enumerate(rows):
        cls = f' class="{esc(row_classes[k])}"' if row_classes and row_classes[k] else ""
        cells = "".join(f"<td{num[i]}>{esc(format_value(v))}</td>" for i, v in enumerate(row))
        body.append(f"<tr{cls}>{cells}</tr>")
    return f'<div class="table-wrap"><table class="{esc(css_class)}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table></div>'


def flatten(data: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """Nested dicts as ``(dotted.key, value)`` pairs; lists stay values."""
    if not isinstance(data, Mapping):
        return [(prefix or "value", data)]
    pairs: list[tuple[str, Any]] = []
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping) and value:
            pairs.extend(flatten(value, name))
        else:
            pairs.append((name, value))
    return pairs


def key_value_table(data: Mapping[str, Any], *, headers: tuple[str, str] = ("name", "value")) -> str:
    """A two-column table of a (possibly nested) dict, keys in their given order."""
    return table(headers, flatten(data), css_class="data kv", align_numbers=False)


def section(title: str, body: str, *, anchor: str | None = None, subtitle: str = "") -> str:
    """A titled ``<section>`` card; ``anchor`` (default: slug of the title) is its id."""
    sub = f'<p class="subtitle">{esc(subtitle)}</p>' if subtitle else ""
    return f'<section class="card" id="{esc(anchor or slug(title))}"><h2>{esc(title)}</h2>{sub}{body}</section>'
