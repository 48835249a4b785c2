"""Experiment ``ch5-walk-robustness``: the LIPM walk under pushes, model error and sensor errors.

Seeded trials per condition: lateral and sagittal trunk pushes of several
impulses at random phases of the walk, +-10 % link-mass error in the plant,
force/torque sensor noise, encoder quantization. Reports the success rate per
condition and the largest push survived in every trial, per direction.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.experiments.base import Experiment, ExperimentResult, progress
from bipedlab.outputs import write_json
from bipedlab.sim.sensors import Push, SensorNoise
from bipedlab.experiments._replays import thesis_walk_replay
from bipedlab.sim.walk_loop import WalkSetup, make_plant, run_walk
from bipedlab.walking.params import WalkParams

PUSH_S = 0.1  # s, duration of a push


@dataclass(frozen=True, kw_only=True)
class RobustnessConfig:
    """Config of ``ch5-walk-robustness`` (defaults: the full study).

    Attributes:
        steps: steps per trial. trials: seeded trials per condition.
        impulses_ns: push impulses [N s] (each applied for 0.1 s).
        mass_error: relative link-mass error of the plant. force_std_n, torque_std_nm: F/T noise.
        encoder_counts: encoder counts per revolution. absorption_s: absorption phase [s].
        workers: parallel processes. seed: base seed.
    """

    steps: int = 6
    trials: int = 2
    impulses_ns: tuple[float, ...] = (5.0, 10.0, 20.0, 30.0)
    mass_error: float = 0.10
    force_std_n: float = 2.0
    torque_std_nm: float = 0.2
    encoder_counts: int = 4096
    absorption_s: float = 0.3
    workers: int = 1
    seed: int = 0

    def __post_init__(self) -> None:
        if self.trials < 1 or self.workers < 1:
            raise ConfigError("`trials` and `workers` must be >= 1", field="trials")
        if not self.impulses_ns or not all(i > 0 and np.isfinite(i) for i in self.impulses_ns):
            raise ConfigError(f"`impulses_ns` must be finite numbers > 0 N s, got {self.impulses_ns!r}", field="impulses_ns")
        if self.steps < 1:
            raise ConfigError(f"`steps` must be >= 1, got {self.steps}", field="steps")


def _conditions(cfg: RobustnessConfig) -> list[tuple[str, dict]]:
    conds: list[tuple[str, dict]] = [("nominal", {}), (f"mass_error_{cfg.mass_error:g}", {"mass_error": cfg.mass_error})]
    conds.append(("ft_noise", {"noise": SensorNoise(force_std=cfg.force_std_n, torque_std=cfg.torque_std_nm)}))
    conds.append(("encoder_quantization", {"noise": SensorNoise(encoder_counts=cfg.encoder_counts)}))
    for direction in ("lateral", "sagittal"):
        for imp in cfg.impulses_ns:
            conds.append((f"push_{direction}_{imp:g}ns", {"push": (direction, imp)}))
    return conds


def _trial(args: tuple) -> dict:
    name, kw, cfg, trial = args
    params = WalkParams(n_steps=cfg.steps, absorption_s=cfg.absorption_s)
    seed = cfg.seed + 1000 * trial + sum(map(ord, name))
    rng = np.random.default_rng(seed)
    pushes: tuple[Push, ...] = ()
    if "push" in kw:
        direction, imp = kw["push"]
        t_push = float(rng.uniform(1.6, 1.6 + 2.9 * (cfg.steps - 1)))  # a random phase between the first lift-off and the last step
        sign = float(rng.choice([-1.0, 1.0]))
        f = sign * imp / PUSH_S
        pushes = (Push(t_s=t_push, duration_s=PUSH_S, force=(0.0, f, 0.0) if direction == "lateral" else (f, 0.0, 0.0)),)
    setup = WalkSetup(params=params, noise=kw.get("noise", SensorNoise()), pushes=pushes, mass_error=kw.get("mass_error", 0.0), seed=seed)
    out = run_walk(setup)
    if out.interrupted:
        raise KeyboardInterrupt
    ok = not out.fell and out.steps_completed == cfg.steps
    return {"condition": name, "trial": trial, "seed": seed, "success": ok, "steps": out.steps_completed, "fall_time_s": out.fall_time_s,
            "cause": out.cause, "push_t_s": pushes[0].t_s if pushes else None, "push_force_n": pushes[0].force if pushes else None,
            "_log": out.log}


def run(cfg: RobustnessConfig, out_dir: Path) -> ExperimentResult:
    jobs = [(name, kw, cfg, k) for name, kw in _conditions(cfg) for k in range(cfg.trials)]
    if cfg.workers > 1:
        with ProcessPoolExecutor(cfg.workers) as pool:
            rows = list(pool.map(_trial, jobs))
    else:
        rows = []
        try:
            for k, j in enumerate(jobs):
                progress(k, len(jobs), f"{j[0]} trial {j[3] + 1}")
                rows.append(_trial(j))
        except KeyboardInterrupt:  # keep the finished trials
            write_json(out_dir / "trials.json", [{k: v for k, v in x.items() if k != "_log"} for x in rows])
            raise
    shown = next((x for x in rows if not x["success"]), rows[0])  # the replay shows the first fall (else the first trial)
    thesis_walk_replay(shown["_log"], make_plant(WalkSetup()), out_dir, title=f"{shown['condition']}, trial {shown['trial']}" + (f": fell at {shown['fall_time_s']:.2f} s" if shown["fall_time_s"] is not None else ""))
    rows = [{k: v for k, v in x.items() if k != "_log"} for x in rows]
    metrics: dict = {}
    for name, _ in _conditions(cfg):
        r = [x for x in rows if x["condition"] == name]
        metrics[f"success_rate_{name}"] = sum(x["success"] for x in r) / len(r)
    for direction in ("lateral", "sagittal"):
        survived = [imp for imp in cfg.impulses_ns if metrics[f"success_rate_push_{direction}_{imp:g}ns"] == 1.0]
        metrics[f"max_push_{direction}_ns"] = max(survived) if survived else 0.0
    metrics["trials_per_condition"] = cfg.trials
    metrics["steps_per_trial"] = cfg.steps
    write_json(out_dir / "trials.json", rows)
    files = [out_dir / "trials.json", _plot(cfg, metrics, out_dir)]
    comparison = [
        {"quantity": "robustness", "thesis": "not quantified (walked 12 steps on the real robot)", "measured": f"nominal {metrics['success_rate_nominal']:.0%}, max push lateral {metrics['max_push_lateral_ns']:g} N s, sagittal {metrics['max_push_sagittal_ns']:g} N s", "agrees": None},
    ]
    notes = (f"{cfg.trials} seeded trials of {cfg.steps} steps per condition; pushes on the trunk for {PUSH_S} s at a random time after the first "
             "lift-off with a random sign. 'max push' is the largest impulse that every trial survived.")
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=notes)


def _plot(cfg: RobustnessConfig, metrics: dict, out_dir: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n, _ in _conditions(cfg)]
    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.bar(range(len(names)), [metrics[f"success_rate_{n}"] for n in names], color="C0")
    ax.set_xticks(range(len(names)), names, rotation=40, ha="right", fontsize=8)
    ax.set(ylabel="success rate", ylim=(0, 1.05), title=f"walk robustness ({cfg.trials} trials x {cfg.steps} steps)")
    fig.tight_layout()
    path = out_dir / "success_rates.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


EXPERIMENT = Experiment(
    name="ch5-walk-robustness",
    summary="LIPM walk of theta under trunk pushes, +-10% mass error, F/T noise and encoder quantization: success rates",
    config_type=RobustnessConfig,
    run=run,
    fast_overrides={"steps": 2, "trials": 1, "impulses_ns": (10.0,)},
)
