"""Thesis sec. 5.3.4: the backlash-clutch knee on the single-leg rig (Figs. 5.8-5.11).

``ch5-knee-switch`` (Figs. 5.8/5.9): contact side to contact side from varied shank
motion, hybrid invariance controller vs. a conventional PD (``pd_`` metrics).
``ch5-knee-contact`` (Fig. 5.10): free -> extension with a large initial error
blended out by the spline, a push beyond the commanded angle (free motion), release.
``ch5-knee-sweep`` (Fig. 5.11): a chirp about the hanging position tracked by the
position-controller variant. ``ch5-knee-robust``: the switch trials with a_max,brake
misestimated +-20 %, triple gear friction, 2^16-count encoders, encoders + noise.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bipedlab.experiments._ch5_knee_common import RigSetup
from bipedlab.experiments._ch5_knee_contact import ContactConfig, contact_metrics, contact_run, run_contact
from bipedlab.experiments._ch5_knee_sweep import SweepConfig, anticipation_time, run_sweep, sweep_metrics, sweep_run
from bipedlab.experiments._ch5_knee_switch import SwitchConfig, plant_optimum, run_switch, switch_metrics, switch_trials
from bipedlab.experiments.base import Experiment, ExperimentResult

__all__ = [
    "EXPERIMENTS", "ContactConfig", "RigSetup", "RobustConfig", "SweepConfig", "SwitchConfig", "anticipation_time",
    "contact_metrics", "contact_run", "plant_optimum", "robust_cases", "run_contact", "run_robust", "run_sweep",
    "run_switch", "sweep_metrics", "sweep_run", "switch_metrics", "switch_trials",
]


@dataclass(frozen=True, kw_only=True)
class RobustConfig(SwitchConfig):
    """The switch trials under model errors and sensor effects (one row per case)."""

    a_brake_misestimate: float = 0.2  # +- fraction
    friction_factor: float = 3.0  # plant gear friction x this
    noise_counts_std: float = 1.0  # encoder noise [counts] on top of 2^16 quantization


def robust_cases(cfg: RobustConfig) -> dict[str, SwitchConfig]:
    """The named variants of the switch trials."""
    base = SwitchConfig(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(SwitchConfig)})
    rep = dataclasses.replace
    return {
        "nominal": base,
        "a_brake_low": rep(base, a_brake_scale=1.0 - cfg.a_brake_misestimate),
        "a_brake_high": rep(base, a_brake_scale=1.0 + cfg.a_brake_misestimate),
        "friction_high": rep(base, friction_scale=cfg.friction_factor),
        "quantized": rep(base, encoder_counts=2**16),
        "quantized_noisy": rep(base, encoder_counts=2**16, encoder_noise_counts=cfg.noise_counts_std),
    }


def run_robust(cfg: RobustConfig, out: Path) -> ExperimentResult:
    """ch5-knee-robust: each case's switch metrics, prefixed by the case name."""
    metrics: dict[str, Any] = {"control_hz": cfg.control_hz}
    keys = ("switch_time_max_s", "switch_time_mean_s", "impact_rel_velocity_max_rad_s", "impact_rel_velocity_mean_rad_s",
            "overshoot_max_rad", "shank_velocity_jump_max_rad_s", "phase_changes_after_contact_max", "trials_reached")
    comparison = []
    for name, case in robust_cases(cfg).items():
        m = switch_metrics(switch_trials(case, "hybrid"), case, optima=False)
        metrics.update({f"{name}_{k}": m[k] for k in keys})
        stable = m["trials_reached"] == m["trials"] and m["phase_changes_after_contact_max"] <= 20
        comparison.append({
            "quantity": f"switching, {name}", "thesis": "stable, no chattering (margin on a_max,brake)",
            "measured": f"max {m['switch_time_max_s'] * 1e3:.1f} ms, impact max {m['impact_rel_velocity_max_rad_s']:.2f} rad/s, "
                        f"phase changes after contact <= {m['phase_changes_after_contact_max']}",
            "agrees": stable,
        })
    notes = (
        "a_brake_low/high: the controller's a_max,brake is 0.8/1.2 x the plant's (the switching curve still uses the 0.9 margin); "
        "friction_high: the plant's gear friction x3 (the controller is not told); quantized: 2^16 counts/rev on drive and shank, "
        "velocities by backward differences; quantized_noisy: plus Gaussian noise. 'Phase changes after contact' counts "
        "contact<->transition changes after the first contact within a trial (a chattering limit cycle would make it large; "
        "the shank's own motion away from the tappet makes a few)."
    )
    return ExperimentResult(metrics=metrics, comparison=comparison, notes=notes)


EXPERIMENTS = [
    Experiment(
        name="ch5-knee-switch",
        summary="Backlash-clutch knee: time-optimal contact switching vs PD (thesis Figs. 5.8, 5.9)",
        config_type=SwitchConfig,
        run=run_switch,
        fast_overrides={"trials": 4},
    ),
    Experiment(
        name="ch5-knee-contact",
        summary="Backlash-clutch knee: free -> extension with spline blending, pushed beyond, release (Fig. 5.10)",
        config_type=ContactConfig,
        run=run_contact,
        fast_overrides={"duration_s": 2.4},
    ),
    Experiment(
        name="ch5-knee-sweep",
        summary="Backlash-clutch knee: chirp tracked by the position-controller variant vs PD (Fig. 5.11)",
        config_type=SweepConfig,
        run=run_sweep,
        fast_overrides={"duration_s": 3.0, "f_end_hz": 1.0},
    ),
    Experiment(
        name="ch5-knee-robust",
        summary="Backlash-clutch knee: switching with a_max,brake +-20 %, high friction, 2^16 encoders, noise",
        config_type=RobustConfig,
        run=run_robust,
        fast_overrides={"trials": 2},
    ),
]
