"""`bipedlab library build|show`: a gait library over speed, step time and slope (thesis sec. 4.1)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from bipedlab.cli._common import OUT_HELP, check_option, console, err_console, finish_run

MAX_WORKERS = 1024  # local worker processes at most

library_app = typer.Typer(help="Gait libraries: whole-body gaits on a grid, interpolated by lookup.", no_args_is_help=True)


@library_app.command("build")
def build(
    robot: str = typer.Option("prototype17", "--robot", help="A floating-base biped with two flat feet (built-in name or robot file)."),
    speeds: str = typer.Option(..., "--speeds", help="Speeds [m/s]: A:B:N (N values from A to B) or a list."),
    step_times: str = typer.Option(..., "--step-times", help="Step times [s]: A:B:N or a list."),
    slopes: str = typer.Option("0", "--slopes", help="Ground slopes [deg], positive uphill: A:B:N or a list."),
    turn_rates: str = typer.Option("0", "--turn-rates", help="Turn rates [rad/s], A:B:N or a list (a non-zero rate builds one stride of two steps per gait, docs/gait.md)."),
    nodes: int = typer.Option(16, "--nodes", help="Collocation nodes per step."),
    cost: str = typer.Option("torque", "--cost", help="torque | joule | specific-resistance | balance, or weights."),
    power: Optional[float] = typer.Option(None, "--power", help="Per-joint power bound P_W [W] (default free)."),
    max_iterations: int = typer.Option(500, "--max-iterations", help="IPOPT iterations per solve at most (a point that needs more is stored as failed)."),
    workers: int = typer.Option(1, "--workers", help="Local worker processes."),
    resolve: bool = typer.Option(True, "--resolve/--no-resolve", help="Re-solve each point from its neighbour by the parametric step first "
                                 "(IPOPT's warm start when the step is not accepted; status Parametric_Step when it is); --no-resolve: IPOPT's warm start alone."),
    ray: Optional[str] = typer.Option(None, "--ray", help="Run on Ray: 'auto' (running cluster), HOST:PORT, or 'local'."),
    check_points: int = typer.Option(10, "--check-points", help="Off-grid points solved directly to measure the interpolation error (0: skip)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the off-grid check points."),
    out: Path = typer.Option(..., "--out", help=OUT_HELP + " library.sqlite there makes the build resumable."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Solve every grid point (re-solved or warm-started from solved neighbours) into DIR/library.sqlite."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from bipedlab.gait.whole_body.problem import whole_body_model
    from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library, parse_axis
    from bipedlab.library.show import library_metrics
    from bipedlab.outputs import ensure_dir, write_metrics
    from bipedlab.sweep.runner import Backend

    check_option(check_points, "--check-points", ge=0, le=10_000, integer=True)
    check_option(workers, "--workers", ge=1, le=MAX_WORKERS, integer=True)
    spec = LibrarySpec(robot=str(Path(robot).resolve()) if Path(robot).is_file() else robot, speeds_m_s=parse_axis(speeds, "speeds"),
                       step_times_s=parse_axis(step_times, "step-times"), slopes_deg=parse_axis(slopes, "slopes"),
                       turn_rates_rad_s=parse_axis(turn_rates, "turn-rates"), nodes=nodes, cost=cost, power_w=power, max_iterations=max_iterations)
    whole_body_model(spec.robot)  # a robot that does not fit: exit 2 now, not a failure at every point
    out = ensure_dir(out)
    with LibraryStore(out / STORE_FILE) as store:
        store.bind(spec)
        already, total = len(store.done()), len(spec.points())
        columns = (TextColumn("library"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
        failed = [sum(1 for r in store.rows() if not r["converged"])]
        t0 = time.perf_counter()
        try:
            with Progress(*columns, console=console) as progress:
                task = progress.add_task("library", total=total, completed=already, failed=failed[0])

                def on_row(row):
                    failed[0] += 0 if row.get("converged") else 1
                    progress.update(task, advance=1, failed=failed[0])

                summary = build_library(spec, store, backend=Backend.RAY if ray else Backend.LOCAL, workers=workers, ray_address=ray or "auto", on_row=on_row, resolve=resolve)
        except KeyboardInterrupt:
            rows = store.rows()
            write_metrics(out, {**library_metrics(spec, rows), "interrupted": True, "build_time_s": time.perf_counter() - t0, "points_resumed": already})
            err_console.print(f"interrupted: {len(rows)} of {total} points kept in {store.path}; run the same command to resume")
            raise
        rows = store.rows()
    metrics = {**library_metrics(spec, rows), "build_time_s": summary.elapsed_s, "points_this_run": summary.solved_this_run, "points_resumed": summary.resumed}
    metrics.update(_check(out, check_points, seed))
    write_metrics(out, metrics)
    console.print(f"{metrics['gaits']} gaits, {metrics['failed']} failed, in {summary.elapsed_s:.1f} s ({summary.resumed} resumed); "
                  f"interpolation error: joints {metrics['interp_error_joint_rms_rad']} rad RMS, torques {metrics['interp_error_torque_rms_nm']} N m RMS")
    finish_run(out, report=report)


def _check(out: Path, count: int, seed: int) -> dict:
    import numpy as np

    from bipedlab.exceptions import ConfigError
    from bipedlab.library import GaitLibrary
    from bipedlab.library.check import check_interpolation, off_grid_points

    keys = ("interp_error_joint_rms_rad", "interp_error_torque_rms_nm", "interp_violation_max", "interp_check_points", "interp_check_failed", "lookup_time_s")
    if count == 0:
        return dict.fromkeys(keys)
    try:
        lib = GaitLibrary.open(out)
    except ConfigError:  # nothing converged: nothing to interpolate
        return dict.fromkeys(keys)
    with console.status(f"interpolation check at {count} off-grid points..."):
        chk = check_interpolation(lib, off_grid_points(lib, count, np.random.default_rng(seed)))
    n = len(chk.joint_rms_rad)
    return {
        "interp_error_joint_rms_rad": float(np.sqrt(np.mean(chk.joint_rms_rad**2))) if n else None,
        "interp_error_torque_rms_nm": float(np.sqrt(np.mean(chk.torque_rms_nm**2))) if n else None,
        "interp_violation_max": float(chk.violation.max()) if n else None,
        "interp_check_points": n, "interp_check_failed": chk.failed, "lookup_time_s": chk.lookup_time_s,
    }


@library_app.command("show")
def show(
    library: Path = typer.Argument(..., help="A library folder (with library.sqlite)."),
    out: Optional[Path] = typer.Option(None, "--out", help=OUT_HELP + " coverage.md, heatmap.png there; default DIR/show."),
    report: bool = typer.Option(False, "--report", help="Also write OUT/index.html."),
) -> None:
    """Coverage per axis, failures with the solver's status, and a heat map of the cost."""
    from bipedlab.library import STORE_FILE, LibraryStore
    from bipedlab.library.show import coverage_markdown, library_metrics, plot_heatmap
    from bipedlab.outputs import ensure_dir, write_metrics, write_text

    with LibraryStore(library / STORE_FILE, readonly=True) as store:
        spec = store.spec()
        rows = store.rows()
    metrics = library_metrics(spec, rows)
    dest = ensure_dir(out or library / "show")
    md = coverage_markdown(spec, rows)
    write_text(dest / "coverage.md", f"# Gait library {library}\n\n{metrics['gaits']} gaits, {metrics['failed']} failed, {metrics['pending']} pending of {metrics['grid_points']}\n\n" + md)
    plot_heatmap(spec, rows, dest / "heatmap.png")
    write_metrics(dest, metrics)
    console.print(f"{spec.robot}: {metrics['gaits']} gaits, {metrics['failed']} failed, {metrics['pending']} pending of {metrics['grid_points']} grid points")
    console.print(md)
    finish_run(dest, report=report)


def register(app: typer.Typer) -> None:
    app.add_typer(library_app, name="library")
