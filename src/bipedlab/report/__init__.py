"""One HTML page per run folder, self-contained and offline (issue 10).

``write_report(out_dir)`` reads whatever the folder holds -- ``metrics.json``
(required), ``experiment.json``, other JSON parameters, ``*.png``, ``*.csv`` /
``*.md`` tables, ``*.mp4`` videos, ``*.npz`` time series, ``*.sqlite`` sweep
results -- and writes ``out_dir/index.html``. See ``docs/report.md``.
"""

from bipedlab.report.params import Aggregate, HeatmapSpec, ReportParams
from bipedlab.report.page import build_page
from bipedlab.report.run_folder import RunFolder, load_run_folder
from bipedlab.report.write_report import write_report

__all__ = [
    "Aggregate",
    "HeatmapSpec",
    "ReportParams",
    "RunFolder",
    "build_page",
    "load_run_folder",
    "write_report",
]
