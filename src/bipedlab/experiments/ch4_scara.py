"""ch4-scara: Jacobi Compensation on the planar 4-DoF Scara (thesis sec. 4.3, Fig. 4.4).

``scara4`` in MuJoCo under independent joint PD (4.6) at 250 Hz with a constant
reference q_t; Jacobi Compensation (pseudoinverse, e = x_d - x_a) on top:
(a) J_foot moves the swing foot outwards, (b) J_hip moves the hip rightwards
(+x) -- the swing foot drifts along, (c) J_foot,hip (4.10) moves the hip while
the foot is commanded to rest -- it stays.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bipedlab.dynamics.pinocchio_model import build_model  # noqa: E402
from bipedlab.exceptions import ConfigError  # noqa: E402
from bipedlab.experiments.base import Experiment, ExperimentResult  # noqa: E402
from bipedlab.models import get_robot  # noqa: E402
from bipedlab.posture import CompensationParams, Configuration, FrameTask, InverseKind, JacobiCompensator  # noqa: E402
from bipedlab.sim.pd_loop import PDLoop, PDLoopParams  # noqa: E402
from bipedlab.sim.plant import build_plant  # noqa: E402

JOINTS = ("q1", "q2", "hip", "q4")
POINTS = ("l_foot", "link2", "hip_point", "link4", "r_foot")


@dataclass(frozen=True)
class ScaraConfig:
    """Config of ch4-scara.

    Attributes:
        duration_s: simulated time per case [s].
        foot_shift_m: outward (+x) shift of the swing foot in case (a) [m].
        hip_shift_m: rightward (+x) shift of the hip in cases (b) and (c) [m].
        gain_p: Γ_P [1/s].
        kp, kd: joint PD gains [N m/rad], [N m s/rad].
        ctrl_dt: control period [s] (250 Hz).
        settle_band: settling band as a fraction of the commanded shift.
    """

    duration_s: float = 6.0
    foot_shift_m: float = 0.3
    hip_shift_m: float = 0.3
    gain_p: float = 2.0
    kp: float = 500.0
    kd: float = 50.0
    ctrl_dt: float = 0.004
    settle_band: float = 0.05

    def __post_init__(self) -> None:
        if self.duration_s <= 0 or self.ctrl_dt <= 0:
            raise ConfigError("duration_s and ctrl_dt must be > 0", field="duration_s")
        if not 0 < self.settle_band < 1:
            raise ConfigError(f"settle_band must be in (0, 1), got {self.settle_band}", field="settle_band")


def _simulate(cfg: ScaraConfig, model, plant, tasks, targets) -> dict[str, np.ndarray]:
    conf = Configuration(model, JOINTS)
    comp = JacobiCompensator(conf, tasks, CompensationParams(gain_p=cfg.gain_p, inverse=InverseKind.PSEUDO, ctrl_dt=cfg.ctrl_dt, velocity_limit=10.0))
    loop = PDLoop(plant, PDLoopParams(joints=JOINTS, kp=cfg.kp, kd=cfg.kd, ctrl_dt=cfg.ctrl_dt))
    q_t = conf.joint_positions()
    data = plant.make_data()
    log = loop.run(data, cfg.duration_s, lambda s: comp.step(s.t, s.q, q_t, targets).q_d).arrays()
    eval_conf = Configuration(model, JOINTS)
    pts = []
    for q in log["q"]:
        eval_conf.update_joints(q)
        pts.append([eval_conf.placement(eval_conf.frame_id(p))[1][:2].copy() for p in POINTS])
    return {"t": log["t"], "points": np.array(pts)}


def _settling_time(t: np.ndarray, err: np.ndarray, band: float) -> float:
    outside = np.nonzero(err > band)[0]
    if len(outside) == 0:
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else float("nan")


def _plot(out: Path, cases: dict[str, dict]) -> list[Path]:
    fig, axes = plt.subplots(2, 3, figsize=(13, 8))
    for col, (name, res) in enumerate(cases.items()):
        ax = axes[0, col]
        for k, style in ((0, "k--"), (-1, "b-")):
            p = res["points"][k]
            ax.plot(p[:, 0], p[:, 1], style, marker="o", label="initial" if k == 0 else "final")
        ax.set_aspect("equal")
        ax.set_title(name)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(fontsize=8)
        ax = axes[1, col]
        for idx, label in ((2, "hip"), (4, "foot")):
            for d, ls in ((0, "-"), (1, "--")):
                ax.plot(res["t"], res["points"][:, idx, d], ls, label=f"{label} {'xy'[d]}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("position [m]")
        ax.legend(fontsize=8)
    fig.suptitle("Jacobi Compensation on the 4-DoF Scara (cf. thesis Fig. 4.4)")
    fig.tight_layout()
    path = out / "scara_cases.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def run(cfg: ScaraConfig, out: Path) -> ExperimentResult:
    spec = get_robot("scara4")
    model, plant = build_model(spec), build_plant(spec)
    q0 = model.nominal_q()
    foot0, hip0 = model.frame_position(q0, "r_foot")[:2], model.frame_position(q0, "hip_point")[:2]
    dx = np.array([1.0, 0.0])
    foot, hip = FrameTask("r_foot", "xy"), FrameTask("hip_point", "xy")
    cases = {
        "(a) J_foot: foot outwards": _simulate(cfg, model, plant, [foot], [foot0 + cfg.foot_shift_m * dx]),
        "(b) J_hip: hip rightwards": _simulate(cfg, model, plant, [hip], [hip0 + cfg.hip_shift_m * dx]),
        "(c) J_foot,hip: hip, foot at rest": _simulate(cfg, model, plant, [foot, hip], [foot0, hip0 + cfg.hip_shift_m * dx]),
    }
    a, b, c = cases.values()
    drift = lambda res: float(np.max(np.linalg.norm(res["points"][:, 4] - foot0, axis=1)))  # noqa: E731
    hip_err_c = np.linalg.norm(c["points"][:, 2] - (hip0 + cfg.hip_shift_m * dx), axis=1)
    foot_err_a = np.linalg.norm(a["points"][:, 4] - (foot0 + cfg.foot_shift_m * dx), axis=1)
    metrics = {
        "foot_error_final_m": float(foot_err_a[-1]),
        "foot_drift_hip_only_m": drift(b),
        "foot_drift_hip_only_final_m": float(np.linalg.norm(b["points"][-1, 4] - foot0)),
        "foot_drift_hip_and_foot_m": drift(c),
        "hip_error_final_m": float(hip_err_c[-1]),
        "hip_error_final_hip_only_m": float(np.linalg.norm(b["points"][-1, 2] - (hip0 + cfg.hip_shift_m * dx))),
        "settling_time_s": _settling_time(c["t"], hip_err_c, cfg.settle_band * cfg.hip_shift_m),
        "settling_time_foot_s": _settling_time(a["t"], foot_err_a, cfg.settle_band * cfg.foot_shift_m),
    }
    np.savez(out / "scara_cases.npz", **{f"case{i}_{k}": v for i, res in enumerate(cases.values()) for k, v in res.items()})
    comparison = [
        {"quantity": "(a) foot reaches the target, settling fast and stable", "thesis": "yes (Fig. 4.4b)", "measured": f"final error {metrics['foot_error_final_m']:.2e} m, settled in {metrics['settling_time_foot_s']:.2f} s", "agrees": metrics["foot_error_final_m"] < 0.01},
        {"quantity": "(b) J_hip: the other foot is displaced", "thesis": "yes (Fig. 4.4a)", "measured": f"foot drift {metrics['foot_drift_hip_only_m']:.3f} m (max), {metrics['foot_drift_hip_only_final_m']:.3f} m at the end", "agrees": metrics["foot_drift_hip_only_m"] > 0.05},
        {"quantity": "(c) J_foot,hip: foot stays, hip moves", "thesis": "yes (Fig. 4.4c,d)", "measured": f"foot drift {metrics['foot_drift_hip_and_foot_m']:.2e} m, hip error {metrics['hip_error_final_m']:.2e} m", "agrees": metrics["foot_drift_hip_and_foot_m"] < 0.02 and metrics["hip_error_final_m"] < 0.01},
    ]
    notes = (
        "Correction law used: xdot_c = Gamma_P (x_d - x_a); the thesis' (4.7) writes x_a - x_d, which with positive "
        "gains diverges. The initial A-shaped pose is our choice (Fig. 4.3 gives none numerically); the thesis had to "
        "reduce the hip shift in (c) to stay clear of the singularity of J_foot,hip, for our pose the same 0.3 m is reachable. "
        "Foot drift is measured from the encoder angles through the (exact) kinematics."
    )
    return ExperimentResult(metrics=metrics, files=_plot(out, cases) + [out / "scara_cases.npz"], comparison=comparison, notes=notes)


EXPERIMENT = Experiment(
    name="ch4-scara",
    summary="Jacobi Compensation on the 4-DoF Scara: foot outwards, hip with J_hip (foot drifts), hip with J_foot,hip (foot stays) (Fig. 4.4)",
    config_type=ScaraConfig,
    run=run,
    fast_overrides={"duration_s": 3.0},
)
