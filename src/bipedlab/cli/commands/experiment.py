"""`bipedlab experiment list` and `bipedlab experiment run NAME --out DIR`."""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer
from rich.table import Table

from bipedlab.cli._common import OUT_HELP, console, finish_run
from bipedlab.exceptions import ConfigError

experiment_app = typer.Typer(help="Thesis experiments re-run in simulation.", no_args_is_help=True)


@experiment_app.command("list")
def list_() -> None:
    """List the experiments."""
    from bipedlab import experiments

    table = Table(title="experiments")
    table.add_column("name")
    table.add_column("what")
    for name in experiments.names():
        table.add_row(name, experiments.get(name).summary)
    console.print(table)


def _parse_sets(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set expects KEY=VALUE, got {item!r}", field="set")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


@experiment_app.command("run")
def run(
    name: str = typer.Argument(..., help="Experiment name (see `bipedlab experiment list`)."),
    out: Path = typer.Option(..., "--out", help=OUT_HELP),
    set_: List[str] = typer.Option([], "--set", help="Override a config field: KEY=VALUE (repeatable)."),
    fast: bool = typer.Option(False, "--fast", help="The reduced variant the test suite runs."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Run one experiment and write its metrics, data and figures to --out."""
    from bipedlab import experiments

    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from bipedlab.experiments.base import set_progress

    exp = experiments.get(name)
    config = exp.make_config(_parse_sets(set_), fast=fast)
    columns = (SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(name, total=None)
        set_progress(lambda done, total, text: bar.update(task, completed=done, total=total, description=f"{name}: {text}" if text else name))
        try:
            result = exp.execute(out, config)
        finally:
            set_progress(None)
    for row in result.comparison:
        console.print(f"  {row.get('quantity')}: thesis {row.get('thesis')} | measured {row.get('measured')}")
    if result.notes:
        console.print(result.notes)
    finish_run(out, report=report)


def register(app: typer.Typer) -> None:
    app.add_typer(experiment_app, name="experiment")
