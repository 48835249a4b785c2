"""Experiment ``ch5-walk``: theta walks 12 LIPM steps in MuJoCo (thesis sec. 5.4.4, Fig. 5.13-5.15)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from bipedlab.experiments.base import Experiment, ExperimentResult, progress
from bipedlab.experiments._walk_outputs import walk_metrics, write_log, write_plots
from bipedlab.models import load_robot
from bipedlab.experiments._replays import thesis_walk_replay
from bipedlab.sim.walk_loop import WalkSetup, make_plant, run_walk
from bipedlab.walking.params import WalkParams

VIDEO_FPS = 25


@dataclass(frozen=True, kw_only=True)
class WalkConfig:
    """Config of ``ch5-walk`` (defaults: the thesis's 12-step walk).

    Attributes:
        robot: built-in robot name or robot file (it must fit the walk: theta). steps: number of steps. d_step, d_feet, d_double: [m] (Fig. 5.13).
        k: lift-off velocity fraction (5.17). absorption_s: absorption phase [s].
        seed: random seed. video: write walk.mp4.
        backend: the 1 kHz tick: "auto" (compiled when built), "native" or "python" (see ``WalkSetup``).
    """

    robot: str = "theta"
    steps: int = 12
    d_step: float = 0.12
    d_feet: float = 0.10
    d_double: float = 0.06
    k: float = 0.85
    absorption_s: float = 0.3
    seed: int = 0
    video: bool = True
    backend: str = "auto"

    def params(self) -> WalkParams:
        return WalkParams(n_steps=self.steps, d_step=self.d_step, d_feet=self.d_feet, d_double=self.d_double, k=self.k, absorption_s=self.absorption_s)


def run_config(config: WalkConfig, out_dir: Path, *, progress: Callable[[float, float], None] | None = None) -> ExperimentResult:
    """Simulate the walk of ``config`` and write its files into ``out_dir``."""
    params = config.params()
    setup = WalkSetup(robot=config.robot, params=params, seed=config.seed, video_fps=VIDEO_FPS if config.video else 0, backend=config.backend)
    video_path = out_dir / "walk.mp4" if config.video else None
    outcome = run_walk(setup, progress=progress, video_path=video_path)
    metrics = walk_metrics(outcome, params)
    files = [write_log(outcome, out_dir / "log.npz")]
    files += write_plots(outcome, params, out_dir, load_robot(config.robot).feet[0].half_size)
    files += [p for p in [thesis_walk_replay(outcome.log, make_plant(setup), out_dir, title=f"{config.robot}: {params.n_steps}-step LIPM walk")] if p]
    if video_path is not None and video_path.exists():
        files.append(video_path)
    ok = not outcome.fell and outcome.steps_completed == params.n_steps
    comparison = [
        {"quantity": "steps without falling", "thesis": "12 (d_step 0.12, d_feet 0.1, d_double 0.06 m)", "measured": f"{outcome.steps_completed} of {params.n_steps}" + (" (fell)" if outcome.fell else ""), "agrees": ok},
        {"quantity": "absorption phase", "thesis": "3 s", "measured": f"{params.absorption_s} s", "agrees": None},
        {"quantity": "posture from encoders + flat foot (no IMU)", "thesis": "sufficient to walk", "measured": f"max error {metrics['posture_estimate_error_max_rad']:.3f} rad (tilt {metrics['posture_tilt_error_max_rad']:.3f} rad)", "agrees": ok},
    ]
    notes = (
        "Single support follows the ballistic LIPM arc as a reference tracked by whole-body IK + joint PD (the plant is "
        "torque-controlled MuJoCo); the ZMP error is the measured ZMP minus the support-foot centre (5.21). The first step "
        "is a half step from standing. Yaw is not observable with the flat-foot assumption (footprints are taken at yaw 0), "
        "so the full posture error contains the yaw drift; the tilt error is the roll/pitch part."
    )
    if outcome.fell:
        notes += f" The robot fell at t = {outcome.fall_time_s:.2f} s: {outcome.cause}."
    if outcome.interrupted:
        notes += f" Interrupted (Ctrl-C) at t = {outcome.duration_s:.2f} s: the files hold what was simulated until then."
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=notes)


def _run(config: WalkConfig, out_dir: Path) -> ExperimentResult:
    return run_config(config, out_dir)


@dataclass(frozen=True, kw_only=True)
class AbsorptionConfig:
    """Config of ``ch5-walk-absorption``: the 12-step walk for several absorption phases.

    Attributes:
        steps: steps per walk. absorption_s: durations to try [s]. seed: random seed.
    """

    steps: int = 12
    absorption_s: tuple[float, ...] = (0.0, 0.001, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 3.0)
    seed: int = 0


def run_absorption(config: AbsorptionConfig, out_dir: Path) -> ExperimentResult:
    """The shortest absorption phase that still walks ``steps`` steps without falling."""
    from bipedlab.outputs import write_json

    rows, shown = [], None
    for k, a in enumerate(sorted(config.absorption_s)):
        progress(k, len(config.absorption_s), f"absorption {a:g} s")
        params = WalkConfig(steps=config.steps, absorption_s=a, seed=config.seed, video=False).params()
        out = run_walk(WalkSetup(params=params, seed=config.seed))
        if out.interrupted:  # Ctrl-C: keep the finished durations, then stop
            write_json(out_dir / "absorption.json", rows)
            raise KeyboardInterrupt
        m = walk_metrics(out, params)
        if shown is None and not out.fell and out.steps_completed == config.steps:
            shown = (a, out.log)  # the replay shows the shortest absorption that walks
        rows.append({k: m[k] for k in ("absorption_s", "steps_completed", "fell", "fall_time_s", "duration_s", "mean_speed_m_s", "max_zmp_error_m", "min_zmp_margin_m")})
    write_json(out_dir / "absorption.json", rows)
    if shown is not None:
        thesis_walk_replay(shown[1], make_plant(WalkSetup()), out_dir, title=f"absorption {shown[0]:g} s, the shortest tried that walks")
    ok = [r["absorption_s"] for r in rows if not r["fell"] and r["steps_completed"] == config.steps]
    metrics = {"shortest_absorption_s": min(ok) if ok else None, "absorption_tried_s": [r["absorption_s"] for r in rows], "absorption_success": [not r["fell"] and r["steps_completed"] == config.steps for r in rows],
               "absorption_steps_completed": [r["steps_completed"] for r in rows], "absorption_mean_speed_m_s": [r["mean_speed_m_s"] for r in rows], "steps_planned": config.steps}
    comparison = [{"quantity": "absorption phase needed", "thesis": "3 s (fixed; shorter was on-going work)", "measured": f"{metrics['shortest_absorption_s']} s is the shortest tried that walks {config.steps} steps", "agrees": None}]
    notes = (
        "Each duration is one deterministic walk (no noise); see absorption.json for all runs. In this pattern generator "
        "the absorption phase first decelerates the CoM reference to rest within min(absorption_s, time to the centre line) "
        "and then holds it, so any positive duration, however short, restarts the next double support from rest; what "
        "separates walking from falling is this reset (without it, 0 s, the step-to-step plan oscillates), not the "
        "duration. The thesis's 3 s let the real robot settle after the impact; the simulated plant needs no settling time."
    )
    return ExperimentResult(metrics=metrics, files=[out_dir / "absorption.json"], comparison=comparison, notes=notes)


ABSORPTION = Experiment(
    name="ch5-walk-absorption",
    summary="shortest absorption phase after touch-down with which theta still walks 12 steps (thesis: 3 s)",
    config_type=AbsorptionConfig,
    run=run_absorption,
    fast_overrides={"steps": 1, "absorption_s": (0.3,)},
)

EXPERIMENT = Experiment(
    name="ch5-walk",
    summary="theta walks 12 LIPM steps in MuJoCo: pattern generator, ZMP landing correction, posture from encoders (sec. 5.4)",
    config_type=WalkConfig,
    run=_run,
    fast_overrides={"steps": 2, "video": False},
)

EXPERIMENTS = [EXPERIMENT, ABSORPTION]
