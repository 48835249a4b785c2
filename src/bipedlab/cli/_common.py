"""Pieces shared by the CLI commands: console, output folders, the report hook."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

console = Console(stderr=False)
err_console = Console(stderr=True)

OUT_HELP = "Output folder (created); metrics.json and the run's files are written there."
ROBOT_HELP = "A built-in robot name (see `bipedlab robots`) or a path to a .urdf / .xml (MJCF) file."


def finish_run(out_dir: str | Path, *, report: bool = False) -> None:
    """End of a computing command: say where the results are; write the HTML report if asked."""
    out = Path(out_dir)
    console.print(f"results: {out / 'metrics.json'}")
    if report:
        from bipedlab.report import write_report  # the report layer (HTML page per run)

        console.print(f"report: {write_report(out)}")
