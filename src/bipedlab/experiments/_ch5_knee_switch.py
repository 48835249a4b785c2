"""ch5-knee-switch (thesis Figs. 5.8, 5.9): contact side to contact side from varied shank motion, hybrid vs PD."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.experiments._ch5_knee_common import (
    _PHASES, IMPACT_GOAL_RAD_S, SWITCH_GOAL_S, RigSetup, _check_setup, _params, _phase_of, _plt, _rig, _run, _savefig,
)
from bipedlab.experiments.base import ExperimentResult
from bipedlab.knee import KneeCommand, KneeController, KneeDrive, KneeMode, KneePhase, PDKneeController
from bipedlab.knee.invariance import minimum_switch_time, optimal_trajectory, switching_curve
from bipedlab.knee.switch_metrics import measure_switch
from bipedlab.sim.knee_rig import HANG_ANGLE, RigLog


@dataclass(frozen=True, kw_only=True)
class SwitchConfig(RigSetup):
    """Switching trials (defaults = the full run).

    Attributes:
        trials: number of switches (alternating extension/flexion targets).
        trial_duration_s: simulated time per trial [s].
        shank_angle_spread_rad, shank_vel_spread_rad_s: initial shank state about hanging (uniform +-).
        closing_vel_max_rad_s: initial closing rate of the gap, uniform in [-this, 0] [rad/s].
        cmd_offset_rad: commanded angle beyond the start, in the new pushing direction [rad].
    """

    trials: int = 24
    trial_duration_s: float = 0.15
    shank_angle_spread_rad: float = 0.4
    shank_vel_spread_rad_s: float = 2.0
    closing_vel_max_rad_s: float = 2.0
    cmd_offset_rad: float = 0.2


@dataclass(frozen=True)
class _Trial:
    side: int
    theta_s0: float
    shank_vel0: float
    qdot0: float
    log: RigLog
    q: np.ndarray
    qdot: np.ndarray


def switch_trials(cfg: SwitchConfig, kind: str) -> list[_Trial]:
    """Run ``cfg.trials`` switches with the ``"hybrid"`` or ``"pd"`` controller (same initial states)."""
    _check_setup(cfg)
    if cfg.trials < 1:
        raise ConfigError(f"trials must be >= 1, got {cfg.trials!r}", field="trials")
    rig, params = _rig(cfg), _params(cfg)
    gap = params.theta_gap_rad
    rng = np.random.default_rng(cfg.seed)
    states = [
        (1 if i % 2 == 0 else -1, HANG_ANGLE + rng.uniform(-1, 1) * cfg.shank_angle_spread_rad,
         rng.uniform(-1, 1) * cfg.shank_vel_spread_rad_s, -rng.uniform(0, 1) * cfg.closing_vel_max_rad_s)
        for i in range(cfg.trials)
    ]
    sensor_rng = np.random.default_rng(cfg.seed + 1)
    out = []
    for side, th0, w0, qd0 in states:
        ctrl = KneeController(params) if kind == "hybrid" else PDKneeController(params)
        data = rig.make_data(theta_shank=th0, theta_drive=th0 + side * gap, shank_vel=w0, drive_vel=w0 + side * qd0)
        cmd = KneeCommand(mode=KneeMode.EXTENSION if side > 0 else KneeMode.FLEXION, theta_cmd=th0 - side * cfg.cmd_offset_rad)
        log = _run(rig, data, ctrl, lambda t: cmd, cfg, cfg.trial_duration_s, sensor_rng)
        out.append(_Trial(side, th0, w0, qd0, log, gap - side * log.gap, -side * log.gap_vel))
    return out


def motor_optimum(
    drive: KneeDrive, q0: float, qdot0: float, shank_vel: float, side: int, dt: float = 1e-5, *, a_brake_rad_s2: float | None = None
) -> float:
    """Minimum switch time with the motor's torque-speed envelope (back-EMF), shank at constant speed [s].

    Full torque towards contact through ``drive.joint_torque`` (current and voltage limits, gear
    efficiency, friction) until the state meets the braking parabola of ``a_brake_rad_s2``
    (default: the drive's low-speed a_max,brake), then that constant brake.
    """
    a_b = drive.max_accelerations()[1] if a_brake_rad_s2 is None else a_brake_rad_s2
    q, v, w, t = q0, qdot0, shank_vel + side * qdot0, 0.0
    while t < 1.0:
        if v < 0 and q <= switching_curve(v, a_b):
            return t - v / a_b
        acc = (drive.joint_torque(-side * 1e3, w) - drive.joint_friction_nm * math.copysign(1.0, w)) / drive.inertia_kgm2
        w += acc * dt
        v += side * acc * dt
        q += v * dt
        t += dt
    return math.nan


def switch_metrics(trials: list[_Trial], cfg: SwitchConfig, prefix: str = "") -> dict[str, float]:
    """Aggregate metrics of a list of trials (see docs/knee.md for the definitions)."""
    rig_drive = _rig(cfg).options.drive
    a_a, a_b = rig_drive.max_accelerations()
    gap = _params(cfg).theta_gap_rad
    # The controller's own limits: the drive it models (the nominal one) and its switching curve,
    # brake_margin x its a_max,brake (which a_brake_scale misestimates): the best its design can do.
    ctrl_drive, ctrl_brake = KneeDrive(), _params(cfg).a_brake_curve_rad_s2
    meas, opt, opt_motor, opt_ctrl, chatter = [], [], [], [], []
    for tr in trials:
        m = measure_switch(tr.log.t, tr.q, tr.qdot, tr.log.shank_vel, t_command=0.0, window_s=0.02)
        meas.append(m)
        opt.append(minimum_switch_time(2 * gap, tr.qdot0, a_a, a_b))
        opt_motor.append(motor_optimum(rig_drive, 2 * gap, tr.qdot0, tr.shank_vel0, tr.side))
        opt_ctrl.append(motor_optimum(ctrl_drive, 2 * gap, tr.qdot0, tr.shank_vel0, tr.side, a_brake_rad_s2=ctrl_brake))
        ph = _phase_of(tr.log)
        after = tr.log.t >= (tr.log.t[0] + (m.switch_time_s if math.isfinite(m.switch_time_s) else np.inf))
        chatter.append(int(np.sum((ph[1:] != ph[:-1]) & after[1:])))
    st = np.array([m.switch_time_s for m in meas])
    ok = np.isfinite(st)
    excess = st - np.array(opt)
    excess_motor = st - np.array(opt_motor)
    excess_ctrl = st - np.array(opt_ctrl)
    g = lambda arr, f: float(f(arr[ok])) if ok.any() else math.nan  # noqa: E731
    return {
        f"{prefix}trials": len(trials),
        f"{prefix}trials_reached": int(ok.sum()),
        f"{prefix}switch_time_max_s": g(st, np.max),
        f"{prefix}switch_time_mean_s": g(st, np.mean),
        f"{prefix}switch_time_optimal_s": float(np.nanmean(opt)),
        f"{prefix}switch_time_optimal_motor_s": float(np.nanmean(opt_motor)),
        f"{prefix}switch_time_excess_max_s": g(excess, np.max),
        f"{prefix}switch_time_excess_max_samples": g(excess, np.max) * cfg.control_hz,
        f"{prefix}switch_time_excess_motor_max_samples": g(excess_motor, np.max) * cfg.control_hz,
        f"{prefix}switch_time_excess_motor_mean_samples": g(excess_motor, np.mean) * cfg.control_hz,
        f"{prefix}switch_time_optimal_controller_s": float(np.nanmean(opt_ctrl)),
        f"{prefix}switch_time_excess_controller_max_samples": g(excess_ctrl, np.max) * cfg.control_hz,
        f"{prefix}switch_time_excess_controller_mean_samples": g(excess_ctrl, np.mean) * cfg.control_hz,
        f"{prefix}impact_rel_velocity_max_rad_s": g(np.array([m.impact_rel_velocity_rad_s for m in meas]), np.max),
        f"{prefix}impact_rel_velocity_mean_rad_s": g(np.array([m.impact_rel_velocity_rad_s for m in meas]), np.mean),
        f"{prefix}overshoot_max_rad": g(np.array([m.overshoot_rad for m in meas]), np.max),
        f"{prefix}penetration_max_rad": g(np.array([m.penetration_rad for m in meas]), np.max),
        f"{prefix}shank_velocity_jump_max_rad_s": g(np.array([m.shank_velocity_jump_rad_s for m in meas]), np.max),
        f"{prefix}phase_changes_after_contact_max": int(max(chatter)),
    }


def _plot_switch(trials: list[_Trial], pd_trials: list[_Trial], cfg: SwitchConfig, out: Path) -> list[Path]:
    plt = _plt()
    params = _params(cfg)
    a_a, a_b = _rig(cfg).options.drive.max_accelerations()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    v = np.linspace(-12, 0, 200)
    for ax, trs, title in ((axes[0], trials, "hybrid invariance controller"), (axes[1], pd_trials, "conventional PD")):
        for tr in trs:
            m = measure_switch(tr.log.t, tr.q, tr.qdot, t_command=0.0)
            end = tr.log.t <= (m.switch_time_s + 0.005 if math.isfinite(m.switch_time_s) else 0.05)
            ax.plot(np.degrees(tr.q[end]), tr.qdot[end], lw=0.8, alpha=0.7)
        ax.plot(np.degrees([switching_curve(x, params.a_brake_curve_rad_s2) for x in v]), v, "k--", lw=1.5, label="switching curve (5.3), margin")
        ax.plot(np.degrees([switching_curve(x, a_b) for x in v]), v, "k:", lw=1, label="a_max,brake of the plant")
        qs, vs = optimal_trajectory(2 * params.theta_gap_rad, trials[0].qdot0, a_a, a_b)
        ax.plot(np.degrees(qs), vs, "r-", lw=1, alpha=0.6, label="time-optimal (trial 1)")
        ax.set_xlabel("q [deg] (distance to contact)")
        ax.set_title(title)
        ax.axhline(0, color="grey", lw=0.5)
    axes[0].set_ylabel("dq/dt [rad/s]")
    axes[0].legend(fontsize=7, loc="lower right")
    files = [_savefig(fig, out / "switch_phase_plane.png")]
    tr = trials[0]
    fig, ax = plt.subplots(figsize=(7, 3.8))
    t_ms = tr.log.t * 1e3
    ax.plot(t_ms, np.degrees(tr.log.theta_drive - tr.theta_s0), label="driven part")
    ax.plot(t_ms, np.degrees(tr.log.theta_shank - tr.theta_s0), label="shank")
    trans = _phase_of(tr.log) == _PHASES.index(KneePhase.TRANSITION)
    ax.fill_between(t_ms, 0, 1, where=trans, color="orange", alpha=0.2, transform=ax.get_xaxis_transform(), label="transition mode")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("angle - shank start [deg]")
    ax.legend(fontsize=8)
    ax.set_xlim(0, 100)
    files.append(_savefig(fig, out / "switch_time_domain.png"))
    return files


def run_switch(cfg: SwitchConfig, out: Path) -> ExperimentResult:
    """ch5-knee-switch: hybrid and PD on the same initial states."""
    hyb, pd = switch_trials(cfg, "hybrid"), switch_trials(cfg, "pd")
    metrics = {"control_hz": cfg.control_hz, **switch_metrics(hyb, cfg), **switch_metrics(pd, cfg, "pd_")}
    # the same trials with the velocity-matching blending spline (vm_): the other setting of the flag
    vm_cfg = dataclasses.replace(cfg, spline_matches_velocity=not cfg.spline_matches_velocity)
    vm = switch_metrics(switch_trials(vm_cfg, "hybrid"), vm_cfg, "alt_")
    metrics["alt_spline_matches_velocity"] = vm_cfg.spline_matches_velocity
    metrics.update({k: vm[k] for k in vm if k.endswith(("switch_time_max_s", "impact_rel_velocity_max_rad_s", "impact_rel_velocity_mean_rad_s", "overshoot_max_rad", "shank_velocity_jump_max_rad_s", "phase_changes_after_contact_max"))})
    # the same trials with the velocity-matching spline and the final approach (fa_), unless that is the main run
    if not (cfg.spline_matches_velocity and cfg.final_approach):
        fa_cfg = dataclasses.replace(cfg, spline_matches_velocity=True, final_approach=True)
        metrics.update(switch_metrics(switch_trials(fa_cfg, "hybrid"), fa_cfg, "fa_"))
    files = _plot_switch(hyb, pd, cfg, out)
    np.savez(out / "switch_trials.npz", **{f"trial{i}_{k}": getattr(tr.log, k) for i, tr in enumerate(hyb) for k in ("t", "theta_drive", "gap", "gap_vel")})
    files.append(out / "switch_trials.npz")
    m = metrics
    sample = 1.0 / cfg.control_hz
    comparison = [
        {"quantity": "switching time (max)", "thesis": "<= 50 ms (hardware)", "measured": f"{m['switch_time_max_s'] * 1e3:.1f} ms", "agrees": m["switch_time_max_s"] <= SWITCH_GOAL_S},
        {"quantity": "switching time vs analytical optimum (max excess)", "thesis": "time-optimal (goal: within one sample)", "measured": f"{m['switch_time_excess_max_s'] * 1e3:.1f} ms = {m['switch_time_excess_max_samples']:.1f} samples (optimum with back-EMF: {m['switch_time_optimal_motor_s'] * 1e3:.1f} ms mean)", "agrees": m["switch_time_excess_max_s"] <= sample},
        {"quantity": "switching time vs the optimum for the controller's own limits (max / mean excess)", "thesis": "time-optimal (goal: within one sample)", "measured": f"{m['switch_time_excess_controller_max_samples']:.1f} / {m['switch_time_excess_controller_mean_samples']:.1f} samples over {m['switch_time_optimal_controller_s'] * 1e3:.1f} ms mean (motor envelope, brake_margin x a_max,brake)", "agrees": m["switch_time_excess_controller_max_samples"] <= 1.0},
        {"quantity": "relative velocity at contact (max)", "thesis": "contact without impact (goal <= 0.05 rad/s)", "measured": f"{m['impact_rel_velocity_max_rad_s']:.3f} rad/s (PD {m['pd_impact_rel_velocity_max_rad_s']:.2f})", "agrees": m["impact_rel_velocity_max_rad_s"] <= IMPACT_GOAL_RAD_S},
        {"quantity": "position overshoot / bounce after contact (max)", "thesis": "none", "measured": f"{m['overshoot_max_rad']:.2e} rad (PD {m['pd_overshoot_max_rad']:.3f} rad)", "agrees": m["overshoot_max_rad"] <= math.radians(0.1)},
        {"quantity": "PD baseline worse", "thesis": "conventional control fails", "measured": f"PD impact {m['pd_impact_rel_velocity_max_rad_s']:.2f} rad/s, bounce {math.degrees(m['pd_overshoot_max_rad']):.1f} deg", "agrees": m["pd_impact_rel_velocity_max_rad_s"] > 5 * max(m["impact_rel_velocity_max_rad_s"], 1e-3)},
    ]
    notes = (
        "Switch time = command to gap distance <= 2e-4 rad (2 encoder counts, the controller's contact tolerance); impact velocity = largest closing rate while "
        "touching (q <= 1e-5 rad) within 20 ms; overshoot = largest re-opening of the gap within 20 ms (the shank thrown off). "
        "The analytical optimum uses the plant's low-speed a_max,accel/a_max,brake; the motor's back-EMF caps the drive near "
        "9 rad/s, so the constant-acceleration optimum is not reachable - switch_time_optimal_motor_s integrates the "
        "torque-speed envelope instead. The switching curve uses brake_margin * a_max,brake (thesis' safety margin); "
        "switch_time_optimal_controller_s is the optimum for the limits the controller itself works with (the same motor "
        "envelope, braking on its own curve brake_margin * a_max,brake), the fair yardstick for 'within one sample'. "
        "alt_ metrics: the same trials with the other setting of spline_matches_velocity (thesis: s_dot(0) = 0; "
        "matching the shank's velocity avoids stopping a moving shank abruptly at contact). fa_ metrics: the same trials "
        "with the velocity-matching spline and final_approach (the landing ends 1e-4 rad short, then the relative velocity "
        "is set per sample to -(q/2T + 0.005 rad/s) with the shank's acceleration fed forward; contact when touching)."
    )
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=notes)
