"""Files of a simulated walk: metrics, ``log.npz`` and plots (Fig. 5.13 and friends); the loop streams ``walk.mp4``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bipedlab.balance import cost_of_transport
from bipedlab.sim.walk_loop import WalkOutcome
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import Phase

_SINGLE = list(Phase).index(Phase.SINGLE)


def walk_metrics(out: WalkOutcome, params: WalkParams) -> dict:
    """The flat metrics of a walk (keys documented in docs/walking.md)."""
    L = out.log
    t, ph = L["t"], L["phase"]
    walking = np.nonzero(ph == _SINGLE)[0]
    if len(walking):
        i0, i1 = walking[0], walking[-1]
        dist = float(L["com_true"][i1, 0] - L["com_true"][i0, 0])
        speed = dist / max(float(t[i1] - t[i0]), 1e-9)
    else:
        dist, speed = 0.0, 0.0
    ss = ph == _SINGLE
    zerr = np.linalg.norm(L["zmp"][ss] - L["zmp_ref"][ss], axis=1) if ss.any() else np.zeros(1)
    valid = L["posture_valid"].astype(bool)
    err = L["posture_error_rad"][valid] if valid.any() else np.full(1, np.nan)
    tilt = np.abs(L["base_rpy_true"][:, :2] - L["base_rpy_est"][:, :2])[valid].max(axis=1) if valid.any() else np.full(1, np.nan)
    total_dist = float(L["com_true"][-1, 0] - L["com_true"][0, 0])
    margin = L["zmp_margin"][np.isfinite(L["zmp_margin"])]
    steps = footprint_spacing(L["feet"])
    return {
        "steps_completed": out.steps_completed,
        "steps_planned": params.n_steps,
        "fell": out.fell,
        "fall_time_s": out.fall_time_s,
        "fall_cause": out.cause,
        "interrupted": out.interrupted,
        "tick_backend": out.backend,
        "duration_s": out.duration_s,
        "distance_m": total_dist,
        "mean_speed_m_s": speed,
        "mean_step_length_m": float(steps[1:].mean()) if len(steps) > 1 else None,
        "max_zmp_error_m": float(np.nanmax(zerr)),
        "mean_zmp_error_m": float(np.nanmean(zerr)),
        "min_zmp_margin_m": float(margin.min()) if len(margin) else None,
        "posture_estimate_error_max_rad": float(np.nanmax(err)),
        "posture_tilt_error_max_rad": float(np.nanmax(tilt)),
        "posture_estimate_valid_fraction": float(valid.mean()),
        "absorption_s": params.absorption_s,
        "cost_of_transport_mech": cost_of_transport(out.energy_j, mass_kg=out.mass_kg, distance_m=total_dist) if total_dist > 0.05 else None,
        "mechanical_work_j": out.energy_j,
        "d_step_m": params.d_step,
        "d_feet_m": params.d_feet,
        "d_double_m": params.d_double,
        "k": params.k,
    }


def footprint_spacing(feet: np.ndarray) -> np.ndarray:
    """Sagittal distances [m] between consecutive footprints from the logged feet (n, 2, 2)."""
    prints: list[np.ndarray] = []
    for row in feet:
        for f in row:
            if not any(np.allclose(f, q, atol=1e-6) for q in prints[-3:]):
                prints.append(np.array(f))
    xs = np.sort([p[0] for p in prints])
    return np.diff(xs)[1:] if len(xs) > 2 else np.zeros(0)


def write_log(out: WalkOutcome, path: Path) -> Path:
    np.savez_compressed(path, **out.log, phase_names=np.array([p.value for p in Phase]))
    return path


def write_plots(out: WalkOutcome, params: WalkParams, out_dir: Path, half_size: tuple[float, float]) -> list[Path]:
    """GCoM path over the footprints and lines a-d (Fig. 5.13), ZMP, knee modes, joint torques."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L, files = out.log, []
    # Fig. 5.13: GCoM over the footprints
    fig, ax = plt.subplots(figsize=(11, 3.6))
    prints = {tuple(np.round(f, 4)) for row in L["feet"] for f in row}
    for x, y in sorted(prints):
        ax.add_patch(plt.Rectangle((x - half_size[0], y - half_size[1]), 2 * half_size[0], 2 * half_size[1], fill=False, color="0.5", lw=0.8))
    x0, x1 = float(L["com_true"][:, 0].min()) - 0.15, float(L["com_true"][:, 0].max()) + 0.2
    for y, name in ((params.d_feet / 2, "a"), (params.d_double / 2, "b"), (-params.d_double / 2, "c"), (-params.d_feet / 2, "d")):
        ax.axhline(y, color="0.7", ls="--" if name in "bc" else "-", lw=0.8)
        ax.text(x0, y, f" {name}", va="bottom", fontsize=8)
    ax.plot(L["com_ref"][:, 0], L["com_ref"][:, 1], "C1", lw=1, label="GCoM reference (LIPM)")
    ax.plot(L["com_true"][:, 0], L["com_true"][:, 1], "C0", lw=1.5, label="GCoM (MuJoCo)")
    ax.plot(L["zmp"][:, 0], L["zmp"][:, 1], "C3", lw=0.5, alpha=0.6, label="ZMP (F/T sensors)")
    ax.set(xlim=(x0, x1), xlabel="x [m]", ylabel="y [m]", title="GCoM over the footprints (cf. Fig. 5.13)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper right")
    files.append(_save(fig, out_dir / "gcom_path.png"))
    # ZMP
    fig, axs = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for i, lab in enumerate("xy"):
        axs[i].plot(L["t"], L["zmp"][:, i], "C3", lw=0.8, label="ZMP measured")
        axs[i].plot(L["t"], L["zmp_ref"][:, i], "k", lw=0.8, label="ZMP ideal (LIPM)")
        axs[i].plot(L["t"], L["com_true"][:, i], "C0", lw=0.8, label="GCoM")
        axs[i].set_ylabel(f"{lab} [m]")
    axs[0].legend(fontsize=7)
    axs[2].plot(L["t"], np.clip(L["zmp_margin"], -0.05, None), "C2")
    axs[2].axhline(0, color="k", lw=0.5)
    axs[2].set(ylabel="ZMP margin in\nsupport polygon [m]", xlabel="t [s]")
    files.append(_save(fig, out_dir / "zmp.png"))
    # knee modes and phases
    fig, ax = plt.subplots(figsize=(10, 3))
    ax.step(L["t"], L["knee_modes"][:, 0] + 0.05, where="post", label="left knee")
    ax.step(L["t"], L["knee_modes"][:, 1] - 0.05, where="post", label="right knee")
    ax.set(yticks=[-1, 1], yticklabels=["flexion", "extension"], xlabel="t [s]", title="knee clutch modes")
    ax.legend(fontsize=7)
    files.append(_save(fig, out_dir / "knee_modes.png"))
    # joint torques
    fig, ax = plt.subplots(figsize=(10, 4))
    tau = L["torque"]
    for j in range(tau.shape[1]):
        ax.plot(L["t"], tau[:, j], lw=0.6)
    ax.set(xlabel="t [s]", ylabel="torque [N m]", title="joint torques (all actuators)")
    files.append(_save(fig, out_dir / "joint_torques.png"))
    # posture estimate
    fig, ax = plt.subplots(figsize=(10, 3))
    for i, lab in enumerate(("roll", "pitch", "yaw")):
        ax.plot(L["t"], L["base_rpy_true"][:, i], f"C{i}", lw=1, label=f"{lab} true")
        ax.plot(L["t"], L["base_rpy_est"][:, i], f"C{i}--", lw=1, label=f"{lab} estimated")
    ax.set(xlabel="t [s]", ylabel="[rad]", title="trunk orientation: encoders + flat foot vs MuJoCo")
    ax.legend(fontsize=7, ncol=3)
    files.append(_save(fig, out_dir / "posture_estimate.png"))
    return files


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
