"""`bipedlab posture ...`: online posture correction (thesis ch. 4) from the command line.

Thin wrappers over the chapter-4 experiments with the options a user reaches
for: ``walk --interactive`` (teach-in at the keyboard) and
``walk --teach-in-file F`` (replay stored or hand-written offsets).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from bipedlab.cli._common import OUT_HELP, ROBOT_HELP, console, finish_run

posture_app = typer.Typer(help="Online posture correction: Jacobi Compensation, its analysis, teach-in (thesis ch. 4).", no_args_is_help=True)


def _run(name: str, out: Path, overrides: dict, fast: bool, report: bool) -> None:
    from bipedlab import experiments

    exp = experiments.get(name)
    result = exp.execute(out, exp.make_config(overrides, fast=fast))
    for row in result.comparison:
        console.print(f"  {row['quantity']}: thesis {row['thesis']} | measured {row['measured']}")
    finish_run(out, report=report)


@posture_app.command("walk")
def walk(
    out: Path = typer.Option(..., "--out", help=OUT_HELP),
    robot: str = typer.Option("prototype17", "--robot", help=ROBOT_HELP + " Needs two 6-joint legs, feet with F/T sensors, a trunk."),
    interactive: bool = typer.Option(False, "--interactive", help="Teach in at the keyboard: at each keyframe enter a CoM shift 'dx,dy' [mm] or 'joint=rad,...'."),
    teach_in_file: Optional[Path] = typer.Option(None, "--teach-in-file", help="JSON offsets to replay instead of teaching (a stored teach_in.json or operator entries)."),
    torso_mass_factor: float = typer.Option(1.3, "--torso-mass-factor", help="Plant torso mass / planned torso mass."),
    backlash: float = typer.Option(0.012, "--backlash", help="Dead-zone half-width of every leg joint [rad]."),
    fast: bool = typer.Option(False, "--fast", help="The reduced variant of the test suite."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Replay the 6 s step (default prototype17) without, with online, and with teach-in compensation (ch4-walk)."""
    overrides = {"robot": robot, "interactive": interactive, "torso_mass_factor": torso_mass_factor, "backlash_rad": backlash}
    if teach_in_file is not None:
        overrides["teach_in_file"] = str(teach_in_file)
    _run("ch4-walk", out, overrides, fast, report)


@posture_app.command("analyze")
def analyze(
    out: Path = typer.Option(..., "--out", help=OUT_HELP),
    robot: str = typer.Option("prototype17", "--robot", help=ROBOT_HELP + " Needs two 6-joint legs and two feet."),
    fast: bool = typer.Option(False, "--fast", help="Every 10th sample only."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """σ, κ, Δ, Γ of J_CoM and J_CoM,foot along the 6 s step (ch4-analysis)."""
    _run("ch4-analysis", out, {"robot": robot}, fast, report)


@posture_app.command("scara")
def scara(
    out: Path = typer.Option(..., "--out", help=OUT_HELP),
    fast: bool = typer.Option(False, "--fast", help="Shorter simulation."),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Jacobi Compensation on the 4-DoF Scara: J_foot, J_hip, J_foot,hip (ch4-scara)."""
    _run("ch4-scara", out, {}, fast, report)


def register(app: typer.Typer) -> None:
    app.add_typer(posture_app, name="posture")
