"""`bipedlab gait`: optimize one walking step and write its requirements (thesis sec. 3.3)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from bipedlab.cli._common import OUT_HELP, console, finish_run
from bipedlab.exceptions import ConfigError


def _parse_cost(text: str) -> dict[str, float]:
    """``"joule"`` or ``"torque=1,balance=0.1"`` -> {name: weight}."""
    out: dict[str, float] = {}
    for part in text.split(","):
        name, _, weight = part.strip().partition("=")
        try:
            out[name.strip()] = float(weight) if weight else 1.0
        except ValueError:
            raise ConfigError(f"cost: cannot read weight {weight!r} of {name!r}", field="cost") from None
    return out


def gait(
    robot: str = typer.Option("planar5-12kg", "--robot", help="A planar point-foot biped: planar5-12kg, planar5-18kg, rabbit5, or a .urdf / .xml whose .bipedlab.toml sets root = \"planar\", two point feet and mirrored legs."),
    speed: float = typer.Option(0.555, "--speed", help="Average forward speed [m/s]."),
    power: Optional[float] = typer.Option(20.0, "--power", help="Per-joint power bound P_W [W] (3.1)."),
    cost: str = typer.Option("torque", "--cost", help="torque | joule | specific-resistance | balance, or weights: 'joule=1,balance=0.1'."),
    nodes: int = typer.Option(40, "--nodes", help="Collocation nodes N (>= 5)."),
    collocation: str = typer.Option("trapezoidal", "--collocation", help="trapezoidal | hermite-simpson."),
    step_length: Optional[float] = typer.Option(None, "--step-length", help="Fixed step length [m] (default: free)."),
    step_time: Optional[float] = typer.Option(None, "--step-time", help="Fixed step duration [s] (default: free)."),
    clearance: float = typer.Option(0.02, "--clearance", help="Swing-foot height at mid-step [m]."),
    mu: float = typer.Option(0.7, "--mu", help="Friction coefficient (B.5)."),
    replay: bool = typer.Option(True, "--replay/--no-replay", help="Replay the torques (+ light PD) in MuJoCo and report the deviation."),
    out: Path = typer.Option(..., "--out", help=OUT_HELP),
    report: bool = typer.Option(False, "--report", help="Also write DIR/index.html."),
) -> None:
    """Optimize one periodic step by direct collocation; write trajectory, requirements table, figures."""
    from bipedlab.gait import GaitOptions, build_gait, requirements_table, solve_gait
    from bipedlab.gait.files import write_step
    from bipedlab.gait.replay import replay_in_mujoco
    from bipedlab.outputs import write_metrics

    options = GaitOptions(
        robot=robot, speed_m_s=speed, power_w=power, cost=_parse_cost(cost), nodes=nodes, collocation=collocation,
        step_length_m=step_length, step_time_s=step_time, clearance_m=clearance, mu=mu,
    )
    with console.status("building the collocation problem..."):
        problem = build_gait(options)
    with console.status("solving with IPOPT..."):
        result = solve_gait(problem)
    rep = None
    if replay:
        with console.status("replaying in MuJoCo..."):
            rep = replay_in_mujoco(result, problem.spec)
    metrics, _ = write_step(result, out, replay=rep)
    write_metrics(out, metrics)
    console.print(
        f"{result.solver_status} in {result.iterations} iterations, {result.solve_time_s:.3f} s: "
        f"step {result.step_length_m:.3f} m in {result.step_time_s:.3f} s, cost {result.cost:.4g}, "
        f"max |torque| {metrics['max_torque_nm']:.2f} N m, max |power| {metrics['max_power_w']:.2f} W"
    )
    if rep is not None and not rep.torques_plausible:
        console.print(
            f"[yellow]warning:[/yellow] the planned torques do not carry the step: the replay needed "
            f"{rep.max_feedback_torque_nm:.3g} N m of feedback, the plan's largest torque is {rep.max_planned_torque_nm:.3g} N m "
            f"(replay_torques_plausible false)"
        )
    console.print(requirements_table(result).to_markdown())
    finish_run(out, report=report)


def register(app: typer.Typer) -> None:
    app.command("gait")(gait)
