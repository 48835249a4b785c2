"""Evaluation of the ch4-walk runs from the plant's ground truth (never seen by the controllers).

The ZMP comes from the feet's force/torque sensors and the plant's foot poses,
the tilt from the pelvis orientation; :func:`summarize` turns the three runs'
logs into the metrics and the figure ``walk.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial import ConvexHull  # noqa: E402

from bipedlab.sim.plant import Plant  # noqa: E402

CONTACT_N = 5.0  # a foot is in contact above this normal force [N]
FALL_TILT_RAD = 0.35  # fallen: pelvis tilted more than this


def _foot_frames(plant: Plant, qpos: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    data = mujoco.MjData(plant.model)
    out = {f.name: ([], []) for f in plant.spec.feet}
    for q in qpos:
        data.qpos[:] = q
        mujoco.mj_kinematics(plant.model, data)
        for f in plant.spec.feet:
            site = plant.model.site(f.name).id
            out[f.name][0].append(data.site_xpos[site].copy())
            out[f.name][1].append(data.site_xmat[site].reshape(3, 3).copy())
    return {k: (np.array(p), np.array(r)) for k, (p, r) in out.items()}


def zmp(plant: Plant, log: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    """World ZMP (force-weighted CoP of the feet, from the F/T sensors) and support margin [m] per tick.

    The sensor reads the force the foot exerts on the sole, about the sole centre:
    the ground force is its negative, so the CoP in the foot frame is
    (t_y / F, -t_x / F) with F = -f_z the normal ground force.
    """
    frames = _foot_frames(plant, log["qpos"])
    num, den = np.zeros((len(log["t"]), 2)), np.zeros(len(log["t"]))
    corners, contact = {}, {}
    for f in plant.spec.feet:
        w = log[f"wrench_{f.name}"]
        fz = -w[:, 2]
        contact[f.name] = fz > CONTACT_N
        safe = np.where(contact[f.name], -w[:, 2], -1.0)
        local = np.stack([w[:, 4] / safe, -w[:, 3] / safe, np.zeros(len(fz))], axis=1)
        pos, rot = frames[f.name]
        world = pos + np.einsum("tij,tj->ti", rot, local)
        num += np.where(contact[f.name][:, None], fz[:, None] * world[:, :2], 0.0)
        den += np.where(contact[f.name], fz, 0.0)
        hx, hy = f.half_size
        c = np.array([[sx * hx, sy * hy, 0.0] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
        corners[f.name] = pos[:, None, :2] + np.einsum("tij,cj->tci", rot, c)[:, :, :2]
    with np.errstate(invalid="ignore", divide="ignore"):
        p = num / den[:, None]
    margin = np.full(len(p), np.nan)
    for i in range(len(p)):
        pts = [corners[f.name][i] for f in plant.spec.feet if contact[f.name][i]]
        if pts and np.all(np.isfinite(p[i])):
            hull = ConvexHull(np.vstack(pts))
            margin[i] = -np.max(hull.equations[:, :2] @ p[i] + hull.equations[:, 2])
    return p, margin, {"contact": contact, "frames": frames}


def cop_in_support_frame(plant: Plant, log: dict, mask: np.ndarray, support: str) -> np.ndarray:
    """Mean ZMP over ``mask`` ticks, in the frame of the support foot ``support``, xy [m]."""
    p, _, extra = zmp(plant, {k: (v[mask] if isinstance(v, np.ndarray) and len(v) == len(mask) else v) for k, v in log.items()})
    pos, rot = extra["frames"][support]
    local = np.einsum("tji,tj->ti", rot[:, :2, :2], p - pos[:, :2])
    if not np.any(np.isfinite(local[:, 0])):
        return np.full(2, np.nan)  # no foot in contact in the window (fallen)
    return np.nanmean(local, axis=0)


def pelvis_tilt(qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pelvis roll (+ = toward the right, swing, foot) and total tilt from the vertical [rad] per tick, from MuJoCo qpos."""
    w, x, y, z = qpos[:, 3], qpos[:, 4], qpos[:, 5], qpos[:, 6]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    up_z = 1 - 2 * (x * x + y * y)
    return roll, np.arccos(np.clip(up_z, -1, 1))


def fell(log: dict) -> bool:
    """Pelvis tilted beyond FALL_TILT_RAD at some tick."""
    return bool(np.max(pelvis_tilt(log["qpos"])[1]) > FALL_TILT_RAD)


def _nanmin(x: np.ndarray) -> float:
    return float(np.nanmin(x)) if np.any(np.isfinite(x)) else float("nan")


def summarize(rp: Any, logs: dict[str, dict], out: Path) -> tuple[dict, list[Path]]:
    """Metrics of the runs in ``logs`` (fell, ZMP margins, tilt, swing-foot contact, tracking) and ``walk.png``.

    ``rp`` is the experiment's replay (plant, reference step, joint names, support and swing foot).
    """
    metrics: dict = {}
    upright_of: dict[str, np.ndarray] = {}
    fig, ax = plt.subplots(2, 2, figsize=(13, 8))
    for name, log in logs.items():
        p, margin, extra = zmp(rp.plant, log)
        roll, tilt = pelvis_tilt(log["qpos"])
        ss = (log["t"] > rp.step.t[0] + rp.step.double_support_s) & (log["t"] <= rp.step.t[-1])
        metrics[f"fell_{name}"] = bool(np.max(tilt) > FALL_TILT_RAD)
        upright = upright_of[name] = np.cumsum(tilt > FALL_TILT_RAD) == 0  # until it falls: afterwards margins and tilts mean nothing
        metrics[f"fall_time_{name}_s"] = float(log["t"][np.argmax(~upright)]) if not upright.all() else None  # None: did not fall
        metrics[f"min_zmp_margin_{name}_m"] = _nanmin(margin[upright])
        alone = upright & ss & extra["contact"][rp.support] & ~extra["contact"][rp.swing]  # on the support foot only
        metrics[f"min_zmp_margin_single_support_{name}_m"] = _nanmin(margin[alone])
        metrics[f"max_tilt_toward_swing_{name}_rad"] = float(max(np.max(roll[upright]), 0.0))
        metrics[f"swing_contact_fraction_{name}"] = float(np.mean(extra["contact"][rp.swing][ss]))
        ax[0, 0].plot(log["t"], roll, label=name)
        ax[0, 1].plot(log["t"], margin, label=name)
        ax[1, 0].plot(log["t"], -log[f"wrench_{rp.swing}"][:, 2], label=name)
        ax[1, 1].plot(log["t"], log["q"][:, rp.joints.index(rp.hip_roll)], label=f"{name} (measured)")
        np.savez(out / f"walk_{name}.npz", zmp=p, margin=margin, roll=roll, **log)
    base, upright = logs["without"], upright_of["without"]
    err = np.abs(base["q_d"][upright][:, rp.leg_cols] - base["q"][upright][:, rp.leg_cols])
    metrics["max_tracking_error_rad"] = float(err.max())
    ax[1, 1].plot(rp.step.t, rp.q_ref[:, rp.joints.index(rp.hip_roll)], "k--", label="q_t")
    titles = ("pelvis roll [rad] (+ = toward the swing foot)", "ZMP margin [m] (F/T sensors)", "swing-foot normal force [N]", f"{rp.hip_roll} [rad] (support leg)")
    for a, title in zip(ax.flat, titles):
        a.set_title(title)
        a.set_xlabel("t [s]")
        a.axvline(rp.step.double_support_s, color="grey", lw=0.5)
        a.legend(fontsize=7)
    fig.tight_layout()
    path = out / "walk.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return metrics, [path] + [out / f"walk_{n}.npz" for n in logs]


def lyapunov_summary(rp: Any, t: np.ndarray, lyap, out: Path) -> tuple[dict, Path]:
    """Where (4.21) and (4.22) hold along the online run: metrics per phase and a figure."""
    t = t[: len(lyap.holds)]
    ds = t <= rp.step.t[0] + rp.step.double_support_s
    joints = np.mean(lyap.holds_elementwise, axis=1)
    metrics = {
        "lyapunov_holds_fraction": lyap.fraction_holds,
        "lyapunov_holds_fraction_double_support": float(np.mean(lyap.holds[ds])),
        "lyapunov_holds_fraction_single_support": float(np.mean(lyap.holds[~ds])) if np.any(~ds) else float("nan"),
        "lyapunov_elementwise_fraction": lyap.fraction_elementwise,
        "lyapunov_elementwise_joint_fraction": float(np.mean(joints)),
    }
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax[0].plot(t, lyap.rhs - lyap.lhs, lw=0.8)
    ax[0].fill_between(t, 0, 1, where=~lyap.holds, color="red", alpha=0.2, transform=ax[0].get_xaxis_transform(), label="(4.21) violated")
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].set_ylabel("q̇_a'K_d q̇_a - (q̇_t+q̇_c)'K_d q̇_a [W]")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, joints)
    ax[1].set_ylabel("joints meeting (4.22)")
    ax[1].set_xlabel("t [s]")
    fig.suptitle("Lyapunov condition along the online-compensation run")
    fig.tight_layout()
    path = out / "lyapunov.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return metrics, path
