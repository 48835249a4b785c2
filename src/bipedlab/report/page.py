"""The HTML page of one run folder: :func:`build_page`.

Each ``_section`` function turns one kind of content into a card, or ``""``
when the folder has none of it, so missing optional parts simply leave their
section out.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import bipedlab
from bipedlab.exceptions import ConfigError
from bipedlab.report.html_parts import esc, flatten, format_value, key_value_table, section, slug, table
from bipedlab.report.media import caption, image_html, video_html
from bipedlab.report.params import ReportParams
from bipedlab.report import replay as replay_module
from bipedlab.report.plots import PlotlyEmbedder
from bipedlab.report.replay import error_html, missing_bundle_message, viewer_html, viewer_scripts
from bipedlab.report.run_folder import RunFolder
from bipedlab.report.style import CSS
from bipedlab.report.sweep import detect_heatmap, heatmap_figure, read_sqlite
from bipedlab.report.tables import csv_html, markdown_html
from bipedlab.report.timeseries import SeriesCharts, json_series, npz_charts, series_charts
from bipedlab.report.units import unit_of

@dataclass(frozen=True)
class _Card:
    title: str
    anchor: str
    html: str


def _card(title: str, body: str, *, anchor: str | None = None, subtitle: str = "") -> _Card:
    anchor = anchor or slug(title)
    return _Card(title, anchor, section(title, body, anchor=anchor, subtitle=subtitle))


#: Charts are drawn while the page is still being parsed; redraw them at their final size.
_RESIZE = (
    "<script>window.addEventListener('load', function () { if (window.Plotly) "
    "document.querySelectorAll('.plotly-graph-div').forEach(function (d) { Plotly.Plots.resize(d); }); });</script>"
)

_AGREES = {True: ("agree", "yes"), False: ("disagree", "no"), None: ("unknown", "\u2014")}


def _comparison(run: RunFolder) -> _Card | None:
    exp = run.experiment or {}
    rows = [r for r in exp.get("comparison") or [] if isinstance(r, dict)]
    notes = exp.get("notes") or ""
    if not rows and not notes:
        return None
    body, title = "", "Thesis says / we measured"
    if rows:
        kinds = [_AGREES.get(r.get("agrees") if isinstance(r.get("agrees"), bool) else None) for r in rows]
        n_bad = sum(k[0] == "disagree" for k in kinds)
        n_ok = sum(k[0] == "agree" for k in kinds)
        badge = f'<span class="badge {"bad" if n_bad else "ok"}">{n_ok} of {len(rows)} agree</span>'
        cells = [(r.get("quantity", ""), r.get("thesis", ""), r.get("measured", ""), k[1]) for r, k in zip(rows, kinds)]
        body = f"<p class=\"muted\">{badge}</p>" + table(
            ("quantity", "thesis says", "we measured", "agrees"), cells, css_class="data compare", row_classes=[k[0] for k in kinds], align_numbers=False
        )
    if notes:
        body += f'<div class="notes">{esc(notes)}</div>'
    return _card(title if rows else "Notes", body, anchor="comparison")


def _parameters(run: RunFolder, series: dict[str, SeriesCharts], params: ReportParams) -> _Card | None:
    parts = []
    config = (run.experiment or {}).get("config")
    if isinstance(config, dict) and config:
        parts.append("<div><h3>experiment config</h3>" + key_value_table(config, headers=("parameter", "value")) + "</div>")
    for name, data in run.parameters.items():
        arrays = json_series(data)
        if arrays is not None:
            series[name] = series_charts(arrays, params)
            data = {k: v for k, v in data.items() if k not in arrays}
            if not data:
                continue
        shown = data if isinstance(data, dict) else {"value": data}
        parts.append(f"<div><h3>{esc(name)}</h3>" + key_value_table(shown, headers=("parameter", "value")) + "</div>")
    return _card("Parameters", f'<div class="two-col">{"".join(parts)}</div>') if parts else None


def _metrics(run: RunFolder) -> _Card | None:
    # Nested objects (e.g. the demo's per-robot summaries) get dotted keys, like the parameters.
    pairs = flatten({k: v for k, v in run.metrics.items() if k != "experiment"})
    rows = [(k, v, unit_of(k.rsplit(".", 1)[-1])) for k, v in pairs]
    if not rows:
        return None
    return _card("Metrics", table(("metric", "value", "unit (from key)"), rows, css_class="data kv", align_numbers=False), subtitle=f"metrics.json \u00b7 {len(rows)} values")


def _figures(run: RunFolder) -> _Card | None:
    if not run.images:
        return None
    return _card("Figures", '<div class="grid">' + "".join(image_html(p) for p in run.images) + "</div>")


def _videos(run: RunFolder, params: ReportParams, page_bytes: int) -> _Card | None:
    """The videos; each embedded while the page (``page_bytes`` without them) stays within ``params.page_max_bytes``."""
    if not run.videos:
        return None
    parts, left = [], params.page_max_bytes - page_bytes
    for p in run.videos:
        fits = 4 * p.stat().st_size // 3 + 1024 <= left
        limit = params.video_embed_max_bytes if fits else 0
        why = "" if fits or p.stat().st_size > params.video_embed_max_bytes else f"; embedded, the page would pass {params.page_max_bytes / 2**20:.0f} MB"
        parts.append(video_html(p, embed_max_bytes=limit, why_linked=why))
        if fits and p.stat().st_size <= params.video_embed_max_bytes:
            left -= 4 * p.stat().st_size // 3 + 1024
    return _card("Video", '<div class="grid">' + "".join(parts) + "</div>")


def _tables(run: RunFolder, params: ReportParams) -> _Card | None:
    parts = [f"<h3>{esc(caption(p))} <code>{esc(p.name)}</code></h3>" + csv_html(p, max_rows=params.max_table_rows) for p in run.tables]
    parts += [f"<h3>{esc(caption(p))} <code>{esc(p.name)}</code></h3>" + markdown_html(p) for p in run.markdown]
    return _card("Tables", "".join(parts)) if parts else None


def _series(run: RunFolder, extra: dict[str, SeriesCharts], params: ReportParams, embed: PlotlyEmbedder, problems: list[str]) -> _Card | None:
    shown_in_3d = ("qpos",) if run.replays else ()  # MuJoCo's raw positions (quaternion parts, gap joints): the replay shows them
    charts = {p.name: npz_charts(p, params, leave_out=shown_in_3d) for p in run.series} | extra
    parts = []
    for name, found in charts.items():
        problems.extend(f"{name}: {s}" for s in found.skipped)
        if not found.figures and not found.scalars:
            continue
        plots = "".join(embed(fig) for _, fig in found.figures)
        scalars = key_value_table(found.scalars) if found.scalars else ""
        if found.omitted:
            scalars += f'<p class="muted">not plotted (limit {params.max_charts_per_file} charts per file): {esc(", ".join(found.omitted))}</p>'
        grid = "plot-grid single" if len(found.figures) == 1 else "plot-grid"
        parts.append(f'<h3><code>{esc(name)}</code></h3><div class="{grid}">{plots}</div>{scalars}')
    return _card("Interactive plots", "".join(parts), subtitle="zoom: drag \u00b7 reset: double-click \u00b7 hide a trace: click its legend entry") if parts else None


def _sweeps(run: RunFolder, params: ReportParams, embed: PlotlyEmbedder, problems: list[str]) -> _Card | None:
    spec = params.heatmap
    named = [] if spec is None else [f for f in ("table", "x", "y", "value", "feasible") if getattr(spec, f) is not None]
    if named and not run.databases:
        raise ConfigError(
            f"heat-map {', '.join(named)} given, but {run.path} holds no sweep database (*.sqlite, *.sqlite3, *.db)",
            field=f"heatmap.{named[0]}",
        )
    parts = []
    for path in run.databases:
        try:
            tables = read_sqlite(path)
        except sqlite3.DatabaseError as exc:
            problems.append(f"{path.name}: not an SQLite database ({exc})")
            continue
        heat = detect_heatmap(tables, params.heatmap)
        if heat is not None:
            figure = embed(heatmap_figure(next(t for t in tables if t.name == heat.table), heat))
            parts.append(f'<h3>design space <code>{esc(path.name)}</code></h3><div class="plot-grid single">{figure}</div>')
        for t in sorted(tables, key=lambda t: heat is None or t.name != heat.table):
            if not t.rows:
                continue
            note = f'<p class="muted">first {params.max_table_rows} of {len(t.rows)} rows</p>' if len(t.rows) > params.max_table_rows else ""
            parts.append(f"<h3>{esc(t.name)} <code>{esc(path.name)}</code> \u00b7 {len(t.rows)} rows</h3>" + table(t.columns, t.rows[: params.max_table_rows]) + note)
    return _card("Sweep results", "".join(parts), anchor="sweep") if parts else None


def _replays(run: RunFolder, params: ReportParams) -> tuple[_Card | None, bool]:
    """The 3D replay viewers (or why each cannot be shown); True when a viewer needs the scripts."""
    listed = [f for f in (run.experiment or {}).get("files") or [] if isinstance(f, str) and Path(f).name.startswith("replay") and f.endswith(".npz")]
    missing = sorted({Path(f).name for f in listed} - {p.name for p in run.replays})
    parts = [error_html(f"{name}: listed in experiment.json but not in the folder", k, name) for k, name in enumerate(missing)]
    if not run.replays and not missing and params.replay_expected:
        parts.append(error_html(f"no replay file (replay.npz) in {run.path}: the run that wrote this folder did not record one", 0, "replay.npz"))
    built = replay_module.viewer_available()
    for k, path in enumerate(run.replays, start=len(parts)):
        parts.append(viewer_html(path, k) if built else error_html(missing_bundle_message(), k, path.name))
    if not parts:
        return None, False
    hint = "drag: orbit · scroll: zoom · right-drag: pan · hover a time chart below to set the pose"
    return _card("3D replay", "".join(parts), anchor="replay", subtitle=hint), built and bool(run.replays)


def _header(run: RunFolder, sections: list[tuple[str, str]]) -> str:
    exp = run.experiment or {}
    summary = exp.get("summary") or run.metrics.get("summary") or ""
    created = run.created.strftime("%Y-%m-%d %H:%M UTC") if run.created else "unknown date"
    meta = [f"run {created}", f"folder {run.path.resolve().name}"]
    if "robot" in run.metrics:
        meta.insert(0, f"robot {format_value(run.metrics['robot'])}")
    nav = "".join(f'<a href="#{esc(anchor)}">{esc(title)}</a>' for title, anchor in sections)
    return (
        f'<header class="top"><h1>{esc(run.name)}</h1>'
        + (f'<p class="summary">{esc(summary)}</p>' if summary else "")
        + '<div class="meta">' + "".join(f"<span>{esc(m)}</span>" for m in meta) + "</div>"
        + f'<nav class="toc">{nav}</nav></header>'
    )


def build_page(run: RunFolder, params: ReportParams | None = None) -> str:
    """The complete, self-contained HTML page of a run folder.

    Args:
        run: from :func:`~bipedlab.report.run_folder.load_run_folder`.
        params: page limits and heat-map columns (defaults: :class:`ReportParams`).

    Raises:
        ConfigError: ``params.heatmap`` names a table or column the sweep file lacks,
            or names columns while the folder holds no sweep database.
    """
    params = params or ReportParams()
    embed = PlotlyEmbedder()
    problems = [f"{name}: {why}" for name, why in run.problems]
    json_charts: dict[str, SeriesCharts] = {}
    replay_card, viewers = _replays(run, params)
    bodies = [
        _comparison(run),
        replay_card,
        _parameters(run, json_charts, params),
        _metrics(run),
        _figures(run),
        None,  # the videos: below, once the size of the rest is known
        _series(run, json_charts, params, embed, problems),
        _tables(run, params),
        _sweeps(run, params, embed, problems),
    ]
    scripts = viewer_scripts() if viewers else ""
    rest = sum(len(c.html) for c in bodies if c is not None) + len(scripts) + len(CSS)
    bodies[5] = _videos(run, params, rest)
    if problems:
        bodies.append(_card("Skipped", '<ul class="problems">' + "".join(f"<li>{esc(p)}</li>" for p in problems) + "</ul>"))
    cards = [c for c in bodies if c is not None]
    generated = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f'<meta name="generator" content="bipedlab {esc(bipedlab.__version__)}">'
        f"<title>{esc(run.name)} \u00b7 bipedlab report</title><style>{CSS}</style></head><body>"
        + _header(run, [(c.title, c.anchor) for c in cards])
        + "<main>" + "".join(c.html for c in cards) + "</main>"
        + _RESIZE
        + scripts
        + f"<footer>bipedlab {esc(bipedlab.__version__)} \u00b7 page generated {generated}</footer></body></html>\n"
    )
