"""Figures of a DCM walk (``metrics.json`` of ``bipedlab walk --controller mpc``) and its plots."""

from __future__ import annotations

import math

import numpy as np

from bipedlab.sim.dcm_walk import DcmWalkOutcome, DcmWalkSetup
from bipedlab.walking.footsteps import StepPlan


def _finite_or_none(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _com_speed(t: np.ndarray, com: np.ndarray, i0: int, i1: int) -> float | None:
    """The CoM's mean horizontal speed from log sample ``i0`` to ``i1`` [m/s] (straight line; None over no time)."""
    return float(np.linalg.norm(com[i1, :2] - com[i0, :2]) / (t[i1] - t[i0])) if t[i1] > t[i0] else None


def walk_trajectory(out: DcmWalkOutcome, plan: StepPlan, robot: str | None = None):
    """The joints' speeds and applied torques over the walk's steady steps (from the start of the second step's single
    support to the touch-down before the closing step), as a :class:`~bipedlab.actuators.trajectory.Trajectory` for
    ``bipedlab design --trajectory``, with the robot's name, mass and the CoM speed over those steps; None if fewer
    than four steps landed or the walk fell before."""
    from bipedlab.actuators.trajectory import Trajectory

    t = out.log["t"]
    landed = [e for e in plan.ss_end if e <= out.duration_s]
    n = len(plan.steps) - plan.appended  # the planned steps (recovery steps after them are no steady walking)
    if out.fell or len(landed) < 4 or n < 4 or not len(t):
        return None
    t0, t1 = plan.ss_start[1], plan.ss_end[n - 2]
    i0, i1 = int(np.searchsorted(t, t0)), int(np.searchsorted(t, t1))
    if i1 - i0 < 10:
        return None
    sl = slice(i0, i1)
    speed = _com_speed(t, out.log["com_true"], i0, i1 - 1)
    return Trajectory(t[sl] - t[i0], out.log["joint_vel"][sl], out.log["torque"][sl], tuple(out.joint_names),
                      robot=robot, speed_m_s=speed if speed else None, mass_kg=out.mass_kg)


def walk_metrics(setup: DcmWalkSetup, out: DcmWalkOutcome, plan: StepPlan) -> dict:
    """The issue's keys: controller, steps, fall, speed, cadence, step length, torque/speed ratios, ZMP margin, cost, parameters."""
    log = out.log
    t = log["t"]
    com = log["com_true"]
    t0, t1 = out.liftoff_t, out.last_touchdown_t
    speed = freq = step_len = None
    if t0 is not None and t1 is not None and t1 > t0 and len(t):
        i0, i1 = int(np.searchsorted(t, t0)), min(int(np.searchsorted(t, t1)), len(t) - 1)
        speed = _com_speed(t, com, i0, i1)
        n_landed = sum(1 for x in plan.ss_end if x <= t1)
        freq = n_landed / (t1 - t0)
    steady = None  # CoM speed between the second touch-down and the last but one (the start's ramp and the closing step left out)
    downs = [x for x in plan.ss_end if t1 is not None and x <= t1]
    if len(downs) >= 4 and len(t):
        j0, j1 = int(np.searchsorted(t, downs[1])), min(int(np.searchsorted(t, downs[-2])), len(t) - 1)
        steady = _com_speed(t, com, j0, j1)
    landed = [s for s, e in zip(plan.steps, plan.ss_end) if e <= out.duration_s]
    if len(landed) >= 3:
        # sagittal spacing of consecutive footprints along the heading (after the first half step, before the closing one)
        mid = landed[1:-1]
        d = [abs((b.x - a.x) * math.cos(b.yaw) + (b.y - a.y) * math.sin(b.yaw)) for a, b in zip(mid, mid[1:])]
        step_len = float(np.mean(d)) if d else None
    known_e = np.isfinite(out.effort_limits)  # joints whose file states an effort limit
    ratio_tau = np.abs(log["torque"][:, known_e]) / out.effort_limits[known_e] if len(t) else np.zeros((0, int(known_e.sum())))
    ratio_cmd = np.abs(log["torque_cmd"][:, known_e]) / out.effort_limits[known_e] if len(t) else ratio_tau
    known_v = np.isfinite(out.velocity_limits)  # joints whose file states a speed limit
    ratio_v = np.abs(log["joint_vel"][:, known_v]) / out.velocity_limits[known_v] if len(t) else np.zeros((0, int(known_v.sum())))
    margins = log["zmp_margin"][np.isfinite(log["zmp_margin"])] if len(t) else np.zeros(0)
    worst_tau = int(np.flatnonzero(known_e)[np.argmax(ratio_tau.max(axis=0))]) if ratio_tau.size else None
    worst_v = int(np.flatnonzero(known_v)[np.argmax(ratio_v.max(axis=0))]) if ratio_v.size else None
    dist = float(np.linalg.norm(com[-1, :2] - com[0, :2])) if len(t) else 0.0
    m = {
        "controller": "mpc",
        "method": "DCM on a receding footstep plan + ankle-CoP feed-forward + step adjustment + whole-body inverse dynamics (QP) or QP IK (inverse_dynamics)",
        "robot": setup.robot if isinstance(setup.robot, str) else setup.robot.name,
        "steps_planned": len(plan.steps) - plan.appended,
        "recovery_steps": plan.appended,
        "steps_completed": out.steps_completed,
        "fell": out.fell,
        "fall_time_s": out.fall_time_s,
        "fall_cause": out.cause,
        "interrupted": out.interrupted,
        "duration_s": out.duration_s,
        "distance_m": dist,
        "mean_speed_m_s": speed,
        "steady_speed_m_s": steady,
        "step_frequency_hz": freq,
        "mean_step_length_m": step_len,
        "commanded_speed_m_s": float(setup.command.vx),
        "commanded_lateral_m_s": float(setup.command.vy),
        "commanded_yaw_rate_rad_s": float(setup.command.yaw_rate),
        "max_torque_ratio": float(ratio_tau.max()) if ratio_tau.size else None,
        "max_torque_ratio_joint": out.joint_names[worst_tau] if worst_tau is not None else None,
        "max_torque_demand_ratio": float(ratio_cmd.max()) if ratio_cmd.size else None,
        "max_speed_ratio": float(ratio_v.max()) if ratio_v.size else None,
        "max_speed_ratio_joint": out.joint_names[worst_v] if worst_v is not None else None,
        "min_zmp_margin_m": float(margins.min()) if margins.size else None,
        "mass_kg": out.mass_kg,
        "mechanical_work_j": out.energy_j,
        "cost_of_transport_mech": out.energy_j / (out.mass_kg * 9.81 * dist) if dist > 0.05 else None,
        "real_time_factor": out.duration_s / out.wall_s if out.wall_s > 0 else None,
        "tick_cost_us": out.tick_cost_us,
        "control_dt_s": setup.control_dt,
        "drive": out.drive_technology or ("free" if setup.unlimited else "ideal"),
        "max_current_ratio": float(log["current_ratio"].max()) if out.drive_technology and len(t) else None,
        "push_count": len(setup.pushes),
        "pushes": [{"t_s": p.t_s, "force_n": list(p.force), "duration_s": p.duration_s, "impulse_ns": p.impulse_ns} for p in setup.pushes],  # -> pushes.json
    }
    m.update(out.realization)
    m.update({f"walk_{k}": v for k, v in out.params.as_dict().items()})
    return {k: (_finite_or_none(v) if isinstance(v, float) else v) for k, v in m.items()}


def plot_walk(out: DcmWalkOutcome, plan: StepPlan, path) -> None:
    """CoM, DCM, reference DCM, desired ZMP and true CoP over the footprints (top view), and lateral over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    log = out.log
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 7))
    hy = 0.5 * out.params.min_foot_spacing_m / 1.3  # the sole half width (min spacing = 1.3 sole widths)
    for s in list(plan.start) + [s for s, e in zip(plan.steps, plan.ss_end) if e <= out.duration_s]:
        ax.add_patch(Rectangle((s.x - 1.5 * hy, s.y - hy), 3 * hy, 2 * hy, angle=math.degrees(s.yaw), rotation_point="center", fill=False, color="C0" if s.side == 0 else "C3"))
    if len(log["t"]):
        ax.plot(log["com_true"][:, 0], log["com_true"][:, 1], "k-", lw=1, label="CoM (true)")
        ax.plot(log["dcm"][:, 0], log["dcm"][:, 1], "C2-", lw=0.8, label="DCM (estimated)")
        ax.plot(log["dcm_ref"][:, 0], log["dcm_ref"][:, 1], "C1--", lw=0.8, label="DCM reference")
        ax.plot(log["cop_true"][:, 0], log["cop_true"][:, 1], "C4.", ms=1.5, label="CoP (true)")
        t = log["t"]
        bx.plot(t, log["dcm"][:, 1], "C2-", label="DCM y")
        bx.plot(t, log["dcm_ref"][:, 1], "C1--", label="DCM ref y")
        bx.plot(t, log["zmp_des"][:, 1], "C0-", lw=0.7, label="desired ZMP y")
        bx.plot(t, log["cop_true"][:, 1], "C4.", ms=1.5, label="CoP y (true)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7)
    bx.set_xlabel("t [s]")
    bx.set_ylabel("y [m]")
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
