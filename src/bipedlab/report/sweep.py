"""Sweep results in SQLite: every table, and a heat map of the design space.

The sweep's table layout is not fixed, so the heat map's columns are
autodetected (two grid-parameter columns and a value column) unless a
:class:`~bipedlab.report.params.HeatmapSpec` names them.
"""

from __future__ import annotations

import math
import re
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go

from bipedlab.exceptions import ConfigError
from bipedlab.report.params import Aggregate, HeatmapSpec

FEASIBLE_NAMES = ("feasible", "is_feasible", "ok", "success", "converged")
_ID = re.compile(r"^(id|rowid|index|idx|seed|run|run_id|.*_id)$", re.IGNORECASE)
_PARAM_HINT = re.compile(r"mass|speed|velocity|vel|step|length|height|period|gain|freq|ratio|kp|kd|width", re.IGNORECASE)
_VALUE_HINT = re.compile(r"lightest|drive|motor|gear|cost|objective|value|result|energy|power|torque", re.IGNORECASE)
MAX_GRID_LEVELS = 60


@dataclass(frozen=True)
class SqliteTable:
    """One table of a results database.

    Attributes:
        name: table name.
        columns: column names, in table order.
        rows: all rows (tuples in column order).
        numeric: columns whose non-null values are all numbers.
    """

    name: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]
    numeric: tuple[str, ...]

    def column(self, name: str) -> list[Any]:
        """The values of one column."""
        i = self.columns.index(name)
        return [r[i] for r in self.rows]


@dataclass(frozen=True)
class Heatmap:
    """Resolved heat-map columns (see :func:`detect_heatmap`)."""

    table: str
    x: str
    y: str
    value: str
    aggregate: Aggregate
    feasible: str | None


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def read_sqlite(path: Path) -> list[SqliteTable]:
    """Every table of an SQLite file, opened read-only.

    Raises:
        sqlite3.DatabaseError: the file is not an SQLite database.
    """
    con = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
    try:
        names = [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table' AND name NOT LIKE 'sqlite_%' ORDER BY name")]
        tables = []
        for name in names:
            cur = con.execute(f'SELECT * FROM "{name.replace(chr(34), chr(34) * 2)}"')
            columns = tuple(d[0] for d in cur.description)
            rows = tuple(tuple(r) for r in cur.fetchall())
            numeric = tuple(
                c for i, c in enumerate(columns)
                if any(r[i] is not None for r in rows) and all(r[i] is None or _is_num(r[i]) for r in rows)
            )
            tables.append(SqliteTable(name, columns, rows, numeric))
        return tables
    finally:
        con.close()


def _levels(table: SqliteTable, column: str) -> int:
    return len({v for v in table.column(column) if v is not None})


def _covers(table: SqliteTable, a: str, b: str) -> bool:
    cells = set(zip(table.column(a), table.column(b)))
    return len(cells) >= 0.5 * _levels(table, a) * _levels(table, b)


def _grid_pair(table: SqliteTable, candidates: list[str], fixed: str | None) -> tuple[str, str] | None:
    """First grid pair ``(a, b)``, parameter-like names first; ``fixed`` must be in it."""
    if fixed is not None:
        pairs = [(fixed, c) for c in candidates if c != fixed]
    else:
        pairs = [(a, b) for i, a in enumerate(candidates) for b in candidates[i + 1:]]
    pairs.sort(key=lambda p: -sum(bool(_PARAM_HINT.search(c)) for c in p))  # stable: column order breaks ties
    return next((p for p in pairs if _covers(table, *p)), None)


def _check_column(table: SqliteTable, column: str, role: str) -> None:
    if column not in table.numeric:
        raise ConfigError(
            f"heat-map {role} column {column!r} is not a numeric column of table {table.name!r}; "
            f"numeric columns: {', '.join(table.numeric) or 'none'}",
            field=role,
        )


def _detect_in(table: SqliteTable, spec: HeatmapSpec) -> Heatmap | None:
    for given, role in ((spec.x, "x"), (spec.y, "y"), (spec.value, "value"), (spec.feasible, "feasible")):
        if given is not None:
            _check_column(table, given, role)
    feasible = spec.feasible or next((c for c in table.numeric if c.lower() in FEASIBLE_NAMES), None)
    usable = [c for c in table.numeric if c != feasible and not _ID.match(c) and c != spec.value]
    if spec.x and spec.y:
        y, x = spec.y, spec.x
    else:
        grid = [c for c in usable if 2 <= _levels(table, c) <= MAX_GRID_LEVELS]
        pair = _grid_pair(table, grid, spec.x or spec.y)
        if pair is None:
            return None
        y, x = (pair[1], pair[0]) if spec.x else pair
    rest = [c for c in usable if c not in (x, y)]
    value = spec.value or next((c for c in rest if _VALUE_HINT.search(c)), rest[0] if rest else None)
    if value is None:
        return None
    return Heatmap(table.name, x, y, value, spec.aggregate, feasible)


def detect_heatmap(tables: list[SqliteTable], spec: HeatmapSpec | None = None) -> Heatmap | None:
    """Choose the heat map's table and columns.

    Grid parameters are numeric columns with 2..60 distinct values whose
    combinations cover at least half of their grid (names such as ``mass`` or
    ``speed`` preferred, else column order); the value is the first other
    numeric column whose name suggests a result (``drive``, ``motor``, ``cost``,
    ...), else the first other numeric column. Id-like columns (``id``,
    ``seed``, ``*_id``) are never used; a ``feasible`` column filters rows.

    Args:
        tables: from :func:`read_sqlite`.
        spec: columns to use instead of autodetection (any field may be ``None``).

    Returns:
        The heat map, or ``None`` when no table has a grid.

    Raises:
        ConfigError: ``spec`` names a table or column that does not exist or is not numeric.
    """
    spec = spec or HeatmapSpec()
    if spec.table is not None:
        chosen = [t for t in tables if t.name == spec.table]
        if not chosen:
            raise ConfigError(f"no table {spec.table!r} for the heat map; tables: {', '.join(t.name for t in tables) or 'none'}", field="table")
        tables = chosen
    named = [c for c in (spec.x, spec.y, spec.value, spec.feasible) if c is not None]
    if named and len(tables) > 1:
        having = [t for t in tables if all(c in t.columns for c in named)]
        if not having:
            listing = "; ".join(f"{t.name}: {', '.join(t.numeric) or 'none'}" for t in tables)
            raise ConfigError(f"no table has the heat-map columns {', '.join(named)}; numeric columns by table: {listing}", field="heatmap")
        tables = having
    for table in tables:
        found = _detect_in(table, spec)
        if found is not None:
            return found
    return None


def _reduce(values: list[float], aggregate: Aggregate) -> float:
    if not values:
        return math.nan
    return {Aggregate.MIN: min, Aggregate.MAX: max, Aggregate.MEAN: lambda v: sum(v) / len(v)}[aggregate](values)


def heatmap_figure(table: SqliteTable, heatmap: Heatmap) -> go.Figure:
    """The value over the (x, y) grid; cells without a feasible row are empty."""
    xs, ys = (sorted({v for v in table.column(c) if v is not None}) for c in (heatmap.x, heatmap.y))
    cells: dict[tuple[Any, Any], list[float]] = {}
    feasible = table.column(heatmap.feasible) if heatmap.feasible else [1] * len(table.rows)
    for x, y, v, ok in zip(table.column(heatmap.x), table.column(heatmap.y), table.column(heatmap.value), feasible):
        if v is not None and ok and not (isinstance(v, float) and math.isnan(v)):
            cells.setdefault((x, y), []).append(float(v))
    z = np.array([[_reduce(cells.get((x, y), []), heatmap.aggregate) for x in xs] for y in ys])
    fig = go.Figure(
        go.Heatmap(
            x=[f"{x:g}" for x in xs], y=[f"{y:g}" for y in ys], z=np.where(np.isnan(z), None, z).tolist(),
            colorscale="Viridis", colorbar=dict(title=dict(text=heatmap.value, side="right")),
            texttemplate="%{z:.3g}" if z.size <= 400 else None, hoverongaps=False, xgap=1, ygap=1,
        )
    )
    which = f"{heatmap.aggregate.value} {heatmap.value}" + (" (feasible rows)" if heatmap.feasible else "")
    blank = " · blank: no feasible row" if heatmap.feasible and np.isnan(z).any() else ""
    fig.update_layout(
        title=dict(text=f"{which} over {heatmap.y} \u00d7 {heatmap.x}{blank}", font=dict(size=14)),
        xaxis=dict(title=heatmap.x, type="category"), yaxis=dict(title=heatmap.y, type="category"), height=460,
    )
    return fig
