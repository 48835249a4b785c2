"""ch4-analysis: Jacobian measures along the 6 s step of prototype17 (thesis sec. 4.4-4.5, Figs. 4.6-4.10).

Along q_t(t) from whole-body IK (:mod:`bipedlab.posture.reference_step`), at
T = 4 ms, for J_CoM (3 x 12) and J_CoM,foot (6 x 12) on the 12 leg joints,
both relative to the support foot ``l_foot``: σ_1, σ_m and κ of J#, the
difference measure Δ (4.14), and κ and Γ (4.28) of the SR-inverse for
k in {0, 1e-6, 1e-5, 1e-4, 1e-3}.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bipedlab.dynamics.pinocchio_model import build_model  # noqa: E402
from bipedlab.bounds import bounded
from bipedlab.exceptions import ConfigError  # noqa: E402
from bipedlab.experiments.base import Experiment, ExperimentResult  # noqa: E402
from bipedlab.models import load_robot  # noqa: E402
from bipedlab.posture import ComTask, Configuration, FrameTask, trajectory_jacobians, trajectory_measures  # noqa: E402
from bipedlab.posture.biped import biped_legs  # noqa: E402
from bipedlab.posture.reference_step import StepParams, build_reference_step  # noqa: E402

KS = (0.0, 1e-6, 1e-5, 1e-4, 1e-3)


def k_name(k: float) -> str:
    """``1e-4`` style label of an SR weight (metric key suffix)."""
    return f"{k:.0e}".replace("e-0", "e-") if k > 0 else "0"


@dataclass(frozen=True)
class AnalysisConfig:
    """Config of ch4-analysis.

    Attributes:
        robot: built-in robot name or a .urdf / .xml path; needs two 6-joint legs,
            a left and a right foot and a floating base.
        sample_dt: T [s] (thesis: 4 ms).
        half_step_m: swing foot from -d to +d [m].
        lift_m: swing foot apex [m].
        stride: analyse every ``stride``-th sample (1 = all); Δ is always at T.
    """

    robot: str = "prototype17"
    sample_dt: float = bounded(0.004, ge=1e-4, le=0.1, unit="s")
    half_step_m: float = 0.04
    lift_m: float = 0.03
    stride: int = 1

    def __post_init__(self) -> None:
        if self.sample_dt <= 0 or self.stride < 1:
            raise ConfigError("sample_dt must be > 0 and stride >= 1", field="sample_dt")


def _plot(out: Path, t: np.ndarray, meas: dict, double_support_s: float) -> list[Path]:
    com, both = meas["com"], meas["com_foot"]
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    ax[0, 0].semilogy(t, com.sigma_1, label="σ_1 (J_CoM#)")
    ax[0, 0].semilogy(t, com.sigma_m, label="σ_m (J_CoM#)")
    ax[0, 0].semilogy(t, both.sigma_1, "--", label="σ_1 (J_CoM,foot#)")
    ax[0, 0].semilogy(t, both.sigma_m, "--", label="σ_m (J_CoM,foot#)")
    ax[0, 0].set_title("Fig. 4.6: singular values of J# [rad/m]")
    ax[0, 1].semilogy(t, com.kappa, "--", label="J_CoM")
    ax[0, 1].semilogy(t, both.kappa, label="J_CoM,foot")
    ax[0, 1].set_title("Fig. 4.7: condition number κ")
    ax[0, 2].plot(t, com.delta, label="J_CoM")
    ax[0, 2].plot(t, both.delta, label="J_CoM,foot")
    ax[0, 2].set_title("Fig. 4.8: difference measure Δ (T = 4 ms)")
    for k in KS:
        ax[1, 0].semilogy(t, both.kappa_sr[k], label=f"k = {k:g}")
        if k > 0:
            ax[1, 1].semilogy(t, both.gamma_sr[k], label=f"k = {k:g}")
    ax[1, 0].set_title("Fig. 4.9: κ of the SR-inverse (J_CoM,foot)")
    ax[1, 1].set_title("Fig. 4.10: error measure Γ (J_CoM,foot)")
    for k in KS[1:]:
        ax[1, 2].semilogy(t, com.gamma_sr[k], label=f"k = {k:g}")
    ax[1, 2].set_title("Γ for J_CoM")
    for a in ax.flat:
        a.set_xlabel("t [s]")
        a.axvline(double_support_s, color="grey", lw=0.5)
        a.legend(fontsize=7)
    fig.tight_layout()
    path = out / "jacobian_measures.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def run(cfg: AnalysisConfig, out: Path) -> ExperimentResult:
    spec = load_robot(cfg.robot)
    legs = biped_legs(spec)
    model = build_model(spec)
    step = build_reference_step(model, StepParams(support=legs.support, swing=legs.swing, sample_dt=cfg.sample_dt, half_step_m=cfg.half_step_m, lift_m=cfg.lift_m))
    conf = Configuration(model, legs.joints)
    qj = step.q[:, conf.q_index]
    sel = np.arange(0, len(step.t), cfg.stride)
    tasks = {
        "com": [ComTask(relative_to=legs.support)],
        "com_foot": [ComTask(relative_to=legs.support), FrameTask(legs.swing, relative_to=legs.support)],
    }
    meas = {}
    for name, ts in tasks.items():
        jac = trajectory_jacobians(conf, ts, qj)
        meas[name] = trajectory_measures(jac, KS, stride=cfg.stride)  # Δ over the IK's sampling time T
    t = step.t[sel]
    com, both = meas["com"], meas["com_foot"]
    metrics = {
        "kappa_max_pinv": float(both.kappa.max()),
        "kappa_max_pinv_com": float(com.kappa.max()),
        "delta_max": float(com.delta.max()),
        "delta_max_com_foot": float(both.delta.max()),
        "sigma_1_max_com_foot": float(both.sigma_1.max()),
        "samples": int(len(t)),
        "robot": spec.name,
    }
    for k in KS[1:]:
        metrics[f"kappa_max_sr_{k_name(k)}"] = float(both.kappa_sr[k].max())
        metrics[f"gamma_max_sr_{k_name(k)}"] = float(both.gamma_sr[k].max())
    np.savez(out / "jacobian_measures.npz", t=t, q_t=qj[sel], **{f"{n}_{f}": getattr(v, f) for n, v in meas.items() for f in ("sigma_1", "sigma_m", "kappa", "delta")},
             **{f"{n}_kappa_sr_{k:g}": v.kappa_sr[k] for n, v in meas.items() for k in KS}, **{f"{n}_gamma_sr_{k:g}": v.gamma_sr[k] for n, v in meas.items() for k in KS})
    kappas = [metrics[f"kappa_max_sr_{k_name(k)}"] for k in KS[1:]]
    gammas = [metrics[f"gamma_max_sr_{k_name(k)}"] for k in KS[1:]]
    corr = float(np.corrcoef(com.kappa, com.delta)[0, 1]) if len(t) > 2 else float("nan")
    metrics["corr_kappa_delta_com"] = corr
    comparison = [
        {"quantity": "larger Jacobian conditions worse (κ J_CoM,foot vs J_CoM)", "thesis": "worse (Fig. 4.7)", "measured": f"max κ {metrics['kappa_max_pinv']:.1f} vs {metrics['kappa_max_pinv_com']:.1f}", "agrees": metrics["kappa_max_pinv"] > metrics["kappa_max_pinv_com"]},
        {"quantity": "κ of the SR-inverse falls as k grows", "thesis": "yes (Fig. 4.9)", "measured": ", ".join(f"{k:g}: {v:.1f}" for k, v in zip(KS[1:], kappas)), "agrees": bool(np.all(np.diff(kappas) <= 1e-9))},
        {"quantity": "Γ grows with k", "thesis": "yes (Fig. 4.10)", "measured": ", ".join(f"{k:g}: {v:.2e}" for k, v in zip(KS[1:], gammas)), "agrees": bool(np.all(np.diff(gammas) >= 0))},
        {"quantity": "Δ large where J_CoM# is badly conditioned", "thesis": "yes (Figs. 4.7, 4.8)", "measured": f"corr(κ, Δ) over the step = {corr:.2f} (J_CoM)", "agrees": None},
    ]
    notes = (
        "The thesis's step comes from optimal control on the real robot's model; ours from whole-body IK on our "
        "prototype17 (link masses and lengths chosen, see the robot notes; another robot with --set robot=NAME|PATH), so the curves' shapes, not their values, are "
        "comparable. The thesis's Figs. 4.6-4.10 give no numbers in the text; comparisons are qualitative. "
        "Both Jacobians are relative to the support foot, so they depend on the 12 leg joints only."
    )
    return ExperimentResult(metrics=metrics, files=_plot(out, t, meas, step.double_support_s) + [out / "jacobian_measures.npz"], comparison=comparison, notes=notes)


EXPERIMENT = Experiment(
    name="ch4-analysis",
    summary="σ, κ, Δ of J_CoM and J_CoM,foot# along the 6 s step of prototype17; κ and Γ of the SR-inverse for k in {0..1e-3} (Figs. 4.6-4.10)",
    config_type=AnalysisConfig,
    run=run,
    fast_overrides={"stride": 10},
)
