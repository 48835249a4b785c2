"""`bipedlab joints ...`: the board layout, the firmware tests, a live link check."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from bipedlab.cli._common import OUT_HELP, ROBOT_HELP, console, finish_run

joints_app = typer.Typer(help="The joint loop as on the robot: boards, firmware, link (thesis appendix A).", no_args_is_help=True)


@joints_app.command("layout")
def layout(robot: str = typer.Argument("prototype17", help=ROBOT_HELP)) -> None:
    """Which joint is on which channel of which 4-motor board."""
    from bipedlab.joints.rig import board_layout_for
    from bipedlab.models import load_robot

    lay = board_layout_for(load_robot(robot))
    table = Table(title=f"{robot}: {len(lay.boards)} boards")
    for col in ("board", "ch 0", "ch 1", "ch 2", "ch 3"):
        table.add_column(col)
    for bid in lay.board_ids:
        table.add_row(str(bid), *[n or "-" for n in lay.channels(bid)])
    console.print(table)


@joints_app.command("firmware-test")
def firmware_test() -> None:
    """Build the firmware core and run its C unit tests (make -C firmware test)."""
    from bipedlab.exceptions import BipedlabError
    from bipedlab.joints.emulator import firmware_dir

    proc = subprocess.run(["make", "-s", "-C", str(firmware_dir()), "test"], capture_output=True, text=True)
    console.print(proc.stdout.strip())
    if proc.returncode != 0:
        raise BipedlabError(f"firmware tests failed: {proc.stderr.strip() or proc.stdout.strip().splitlines()[-1]}")


@joints_app.command("link")
def link(
    boards: int = typer.Option(2, "--boards", help="Number of emulated boards (1..5)."),
    duration_s: float = typer.Option(5.0, "--duration", help="Wall-clock run [s]."),
    out: Optional[Path] = typer.Option(None, "--out", help=OUT_HELP),
) -> None:
    """Run free-running board emulators against the host driver (appA-timing's defaults: one event loop, SCHED_FIFO where allowed, socket links); print the cycle statistics."""
    from bipedlab.experiments.appA_timing import TimingConfig, measure, summarize_boards
    from bipedlab.outputs import write_metrics

    per_board = measure(boards, TimingConfig(duration_s=duration_s, board_counts=(boards,)))
    table = Table(title=f"{boards} boards, {duration_s:g} s")
    for col in ("board", "cycles", "mean [ms]", "var [ms^2]", "max [ms]", "missed", "host [us]", "bad CRC", "lost"):
        table.add_column(col, justify="right")
    for b, s in per_board.items():
        table.add_row(str(b), str(s["cycles"]), f"{s['cycle_mean_ms']:.4f}", f"{s['cycle_var_ms2']:.4f}", f"{s['cycle_max_ms']:.2f}", str(s["missed_cycles"]), f"{s['host_handling_mean_us']:.0f}", str(s["link"]["bad_crc"]), str(s["link"]["lost"]))
    console.print(table)
    if out is not None:
        summary = {"boards": boards, **summarize_boards(per_board)}  # aggregated as in appA-timing
        write_metrics(out, {**summary, **{f"board{b}_{k}": v for b, s in per_board.items() for k, v in s.items() if k != "link"}})
        finish_run(out)


def register(app: typer.Typer) -> None:
    app.add_typer(joints_app, name="joints")
