"""`bipedlab sweep design`: gait + drive selection over a grid of masses, speeds and voltages."""

from __future__ import annotations

import time
from enum import Enum
from pathlib import Path
from typing import List, Optional

import typer

from bipedlab.cli._common import OUT_HELP, check_option, console, err_console, finish_run
from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.sweep.grid import MAX_POINTS

sweep_app = typer.Typer(help="Design sweeps (local process pool, or a Ray cluster with --ray).", no_args_is_help=True)


class EvaluatorKind(str, Enum):
    gait = "gait"
    analytic = "analytic"


@sweep_app.command("design")
def design(
    masses: str = typer.Option(..., "--masses", help="Total robot masses before drives [kg]: START:STOP:STEP or a list."),
    speeds: str = typer.Option(..., "--speeds", help="Forward speeds [m/s]: START:STOP:STEP or a list."),
    voltages: str = typer.Option("30,42,48", "--voltages", help="Supply voltages [V], comma-separated."),
    out: Path = typer.Option(..., "--out", help=OUT_HELP + " sweep.sqlite there makes the sweep resumable."),
    evaluator: EvaluatorKind = typer.Option(EvaluatorKind.gait, "--evaluator", help="gait (optimal control) or analytic (closed-form step, fast)."),
    robot: str = typer.Option("planar5-12kg", "--robot", help="Planar biped (gait evaluator): a built-in name or a .urdf / .xml that fits."),
    power: float = typer.Option(20.0, "--power", help="Per-joint power bound P_W [W]."),
    nodes: int = typer.Option(30, "--nodes", help="Collocation nodes (gait evaluator)."),
    margin: float = typer.Option(0.1, "--margin", help="Required selection headroom (fraction)."),
    same_drive: bool = typer.Option(False, "--same-drive", help="One drive type for all joints."),
    max_iterations: int = typer.Option(4, "--max-iterations", help="Co-design iterations per point."),
    catalog: List[Path] = typer.Option([], "--catalog", help="Extra catalog CSV (repeatable)."),
    workers: int = typer.Option(1, "--workers", help="Local worker processes."),
    ray: Optional[str] = typer.Option(None, "--ray", help="Run on Ray: 'auto' (running cluster), HOST:PORT, or 'local' (private instance)."),
    max_points: int = typer.Option(MAX_POINTS, "--max-points", help="Refuse a grid of more points than this (a bound against typos like 10:20:1e-9)."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Evaluate every (mass, speed, voltage) point; results go to DIR/sweep.sqlite as they finish."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from bipedlab.outputs import ensure_dir, write_metrics
    from bipedlab.sweep import Backend, Evaluator, SweepSpec, SweepStore, parse_list, parse_range, run_sweep
    from bipedlab.sweep.summary import closest_rows, plot_sweep, sweep_metrics, write_csv

    check_option(max_points, "--max-points", ge=1, le=10**9, integer=True)
    axes = parse_range(masses, "masses", max_points=max_points), parse_range(speeds, "speeds", max_points=max_points), parse_list(voltages, "voltages")
    size = len(axes[0]) * len(axes[1]) * len(axes[2])
    if size > max_points:
        raise ConfigError(f"the sweep has {size} points ({' x '.join(str(len(a)) for a in axes)}), more than --max-points {max_points}", field="max_points")
    if evaluator is EvaluatorKind.gait:
        from bipedlab.models import load_robot

        load_robot(robot)  # an unknown robot or a bad file: exit 2 now, not "infeasible" at every point
    spec = SweepSpec(masses_kg=axes[0], speeds_m_s=axes[1], voltages_v=axes[2],
                     evaluator=Evaluator(evaluator.value), robot=str(Path(robot).resolve()) if Path(robot).is_file() else robot, power_w=power, nodes=nodes, margin=margin, same_drive=same_drive,
                     max_iterations=max_iterations, catalog_files=tuple(str(p.resolve()) for p in catalog))
    out = ensure_dir(out)
    backend = Backend.RAY if ray else Backend.LOCAL
    with SweepStore(out / "sweep.sqlite") as store:
        store.bind(spec)
        already = len(store.done())
        total = len(spec.points())
        columns = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
        t0 = time.perf_counter()
        try:
            with Progress(*columns, console=console, transient=False) as progress:
                task = progress.add_task("sweep", total=total, completed=already)
                n = run_sweep(spec, store, backend=backend, workers=workers, ray_address=ray or "auto",
                              on_row=lambda row: progress.advance(task))
        except KeyboardInterrupt:
            rows = store.rows()
            write_metrics(out, {**sweep_metrics(spec, rows), "interrupted": True, "points_this_run": len(rows) - already, "points_resumed": already})
            err_console.print(f"interrupted: {len(rows)} of {total} points kept in {store.path}; run the same command to resume")
            raise
        elapsed = time.perf_counter() - t0
        rows = store.rows()
    write_csv(rows, out / "sweep.csv")
    plot_sweep(spec, rows, out / "sweep.png")
    metrics = sweep_metrics(spec, rows)
    metrics.update(points_this_run=n, points_resumed=already, elapsed_s=elapsed, backend=backend.value,
                   workers=workers if backend is Backend.LOCAL else None, ray_address=ray,
                   points_per_min=(60.0 * n / elapsed) if n and elapsed > 0 else None)
    write_metrics(out, metrics)
    console.print(f"{metrics['points_feasible']} of {metrics['points_done']} points feasible ({n} evaluated now, {already} resumed); table: {out / 'sweep.csv'}")
    if not metrics["feasible"]:
        near = closest_rows(rows)
        for r in near:
            console.print(f"  closest: {r['mass_kg']:g} kg, {r['speed_m_s']:g} m/s, {r['voltage_v']:g} V: margin {r['min_margin']:+.2f}; {r['closest_json']}")
        first = near[0] if near else None
        where = f"closest: {first['mass_kg']:g} kg, {first['speed_m_s']:g} m/s, {first['voltage_v']:g} V, margin {first['min_margin']:+.2f}" if first else "no point produced a gait"
        raise InfeasibleProblem(f"no feasible drive at any sweep point; {where}")
    finish_run(out, report=report)


def register(app: typer.Typer) -> None:
    app.add_typer(sweep_app, name="sweep")
