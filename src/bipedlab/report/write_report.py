"""The report's entry point: :func:`write_report` (``DIR/index.html``)."""

from __future__ import annotations

from pathlib import Path

from bipedlab.report.page import build_page
from bipedlab.report.params import ReportParams
from bipedlab.report.run_folder import load_run_folder


def write_report(out_dir: str | Path, params: ReportParams | None = None) -> Path:
    """Write ``out_dir/index.html``: one self-contained page for the run in ``out_dir``.

    The page embeds everything (images and videos as data URIs, plotly's
    JavaScript inline once), so it opens offline from the file system.

    Args:
        out_dir: an output folder written by a ``bipedlab`` command (``--out``).
        params: page limits and heat-map columns; defaults to :class:`ReportParams`.

    Returns:
        The path of ``out_dir/index.html``.

    Raises:
        ConfigError: the folder does not exist, ``metrics.json`` is missing or
            corrupt, or ``params.heatmap`` names a column the sweep lacks.
    """
    run = load_run_folder(out_dir)
    page = build_page(run, params)
    path = Path(out_dir) / "index.html"
    tmp = path.with_name(".index.html.tmp")
    tmp.write_text(page, encoding="utf-8")
    tmp.replace(path)
    return path
