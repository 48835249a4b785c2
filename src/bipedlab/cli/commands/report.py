"""`bipedlab report DIR`: write DIR/index.html, one self-contained page for the run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import typer

from bipedlab.cli._common import check_option, console


def report(
    folder: Path = typer.Argument(..., help="An output folder written by a bipedlab command (--out); must hold metrics.json."),
    heatmap_table: Optional[str] = typer.Option(None, "--heatmap-table", help="Sweep (SQLite) table for the heat map (default: autodetect)."),
    heatmap_x: Optional[str] = typer.Option(None, "--heatmap-x", help="Heat-map column on the horizontal axis (default: autodetect)."),
    heatmap_y: Optional[str] = typer.Option(None, "--heatmap-y", help="Heat-map column on the vertical axis (default: autodetect)."),
    heatmap_value: Optional[str] = typer.Option(None, "--heatmap-value", help="Heat-map colour column, e.g. drive_mass_kg (default: autodetect)."),
    heatmap_aggregate: str = typer.Option("min", "--heatmap-aggregate", help="Combine rows sharing a cell: min (e.g. lightest drive), max or mean."),
    video_embed_mb: float = typer.Option(50.0, "--video-embed-mb", help="Embed videos up to this size [MB]; larger ones are linked."),
) -> None:
    """Write FOLDER/index.html: parameters, metrics, figures, tables, video and interactive plots.

    The page is self-contained (works offline, opened from the file system).
    """
    from bipedlab.exceptions import ConfigError
    from bipedlab.report import Aggregate, HeatmapSpec, ReportParams, write_report

    try:
        aggregate = Aggregate(heatmap_aggregate.lower())
    except ValueError:
        raise ConfigError(
            f"--heatmap-aggregate must be one of {', '.join(a.value for a in Aggregate)}, got {heatmap_aggregate!r}", field="heatmap_aggregate"
        ) from None
    if not (math.isfinite(video_embed_mb) and video_embed_mb > 0):
        raise ConfigError(f"--video-embed-mb must be a finite number > 0, got {video_embed_mb:g}", field="video_embed_mb")
    check_option(video_embed_mb, "--video-embed-mb", gt=0.0, le=1e6, unit="MB")
    spec = HeatmapSpec(table=heatmap_table, x=heatmap_x, y=heatmap_y, value=heatmap_value, aggregate=aggregate)
    params = ReportParams(video_embed_max_bytes=max(1, int(video_embed_mb * 2**20)), heatmap=spec)
    try:
        page = write_report(folder, params)
    except RecursionError:
        raise ConfigError(f"{folder}: a JSON file there is nested too deep to read", field="folder") from None
    console.print(f"report: {page}")


def register(app: typer.Typer) -> None:
    app.command("report")(report)
