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
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.experiments.base import Experiment, ExperimentResult
from bipedlab.knee import EncoderParams, KneeCommand, KneeController, KneeDrive, KneeMode, KneeParams, KneePhase, KneeVariant, PDKneeController
from bipedlab.knee.invariance import minimum_switch_time, optimal_trajectory, switching_curve
from bipedlab.knee.switch_metrics import measure_switch
from bipedlab.sim.knee_rig import HANG_ANGLE, KneeRig, KneeRigOptions, RigLog, build_knee_rig, run_rig

_PHASES = list(KneePhase)
SWITCH_GOAL_S = 0.05  # thesis: "the switching time never exceeded 50 ms"
IMPACT_GOAL_RAD_S = 0.05


# --- shared pieces ---------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class RigSetup:
    """What a run varies on the rig and in the controller's model."""

    control_hz: float = 1000.0
    timestep_s: float = 0.0002
    brake_margin: float = 0.9
    a_brake_scale: float = 1.0  # controller's a_max,brake / the real one (misestimate)
    friction_scale: float = 1.0  # plant gear friction / nominal
    encoder_counts: int = 0  # 0 = ideal sensors; 65536 = the thesis' resolution
    encoder_noise_counts: float = 0.0
    spline_matches_velocity: bool = False  # True: blending spline starts with the shank's velocity error
    free_follows_shank: bool = False  # True: in free mode the drive follows the shank mid-gap (no waiting)
    seed: int = 0


def _check_setup(cfg: Any) -> None:
    if not (cfg.control_hz > 0 and math.isfinite(cfg.control_hz)):
        raise ConfigError(f"control_hz must be > 0, got {cfg.control_hz!r}", field="control_hz")
    if cfg.a_brake_scale <= 0:
        raise ConfigError(f"a_brake_scale must be > 0, got {cfg.a_brake_scale!r}", field="a_brake_scale")


def _rig(cfg: Any) -> KneeRig:
    nominal = KneeDrive()
    drive = dataclasses.replace(nominal, joint_friction_nm=nominal.joint_friction_nm * cfg.friction_scale)
    return build_knee_rig(KneeRigOptions(timestep_s=cfg.timestep_s, drive=drive))


def _params(cfg: Any, **extra: Any) -> KneeParams:
    """The controller's model: the nominal drive (it does not know the plant's friction), a_brake misestimated."""
    lagged = cfg.encoder_counts > 0 or cfg.encoder_noise_counts > 0  # velocities by backward differences
    extra.setdefault("spline_matches_velocity", cfg.spline_matches_velocity)
    extra.setdefault("free_follows_shank", cfg.free_follows_shank)
    base = KneeParams.from_drive(KneeDrive(), control_dt_s=1.0 / cfg.control_hz, brake_margin=cfg.brake_margin, lagged_velocity=lagged, **extra)
    return dataclasses.replace(base, a_max_brake_rad_s2=base.a_max_brake_rad_s2 * cfg.a_brake_scale)


def _encoder(cfg: Any) -> EncoderParams:
    quant = cfg.encoder_counts > 0 or cfg.encoder_noise_counts > 0
    return EncoderParams(counts_per_rev=cfg.encoder_counts, noise_counts=cfg.encoder_noise_counts, finite_difference=quant)


def _run(rig: KneeRig, data, ctrl, command: Callable[[float], KneeCommand], cfg: Any, duration_s: float, rng, **kw) -> RigLog:
    def tag() -> float:
        st = getattr(ctrl, "status", None)
        return 10.0 * _PHASES.index(st.phase) + st.side + 1 if st is not None else 0.0

    return run_rig(
        rig, data, lambda t, s: ctrl.step(t, s, command(t)), duration_s=duration_s, control_dt_s=1.0 / cfg.control_hz,
        encoder=_encoder(cfg), rng=rng, tag=tag, **kw,
    )


def _phase_of(log: RigLog) -> np.ndarray:
    return (log.tag // 10).astype(int)


def _side_of(log: RigLog) -> np.ndarray:
    return (log.tag % 10).astype(int) - 1


def _savefig(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# --- ch5-knee-switch -------------------------------------------------------------------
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


def motor_optimum(drive: KneeDrive, q0: float, qdot0: float, shank_vel: float, side: int, dt: float = 1e-5) -> float:
    """Minimum switch time with the motor's torque-speed envelope (back-EMF), shank at constant speed [s]."""
    _, a_b = drive.max_accelerations()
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
    meas, opt, opt_motor, chatter = [], [], [], []
    for tr in trials:
        m = measure_switch(tr.log.t, tr.q, tr.qdot, tr.log.shank_vel, t_command=0.0, window_s=0.02)
        meas.append(m)
        opt.append(minimum_switch_time(2 * gap, tr.qdot0, a_a, a_b))
        opt_motor.append(motor_optimum(rig_drive, 2 * gap, tr.qdot0, tr.shank_vel0, tr.side))
        ph = _phase_of(tr.log)
        after = tr.log.t >= (tr.log.t[0] + (m.switch_time_s if math.isfinite(m.switch_time_s) else np.inf))
        chatter.append(int(np.sum((ph[1:] != ph[:-1]) & after[1:])))
    st = np.array([m.switch_time_s for m in meas])
    ok = np.isfinite(st)
    excess = st - np.array(opt)
    excess_motor = st - np.array(opt_motor)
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
    files = _plot_switch(hyb, pd, cfg, out)
    np.savez(out / "switch_trials.npz", **{f"trial{i}_{k}": getattr(tr.log, k) for i, tr in enumerate(hyb) for k in ("t", "theta_drive", "gap", "gap_vel")})
    files.append(out / "switch_trials.npz")
    m = metrics
    sample = 1.0 / cfg.control_hz
    comparison = [
        {"quantity": "switching time (max)", "thesis": "<= 50 ms (hardware)", "measured": f"{m['switch_time_max_s'] * 1e3:.1f} ms", "agrees": m["switch_time_max_s"] <= SWITCH_GOAL_S},
        {"quantity": "switching time vs analytical optimum (max excess)", "thesis": "time-optimal (goal: within one sample)", "measured": f"{m['switch_time_excess_max_s'] * 1e3:.1f} ms = {m['switch_time_excess_max_samples']:.1f} samples (optimum with back-EMF: {m['switch_time_optimal_motor_s'] * 1e3:.1f} ms mean)", "agrees": m["switch_time_excess_max_s"] <= sample},
        {"quantity": "relative velocity at contact (max)", "thesis": "contact without impact (goal <= 0.05 rad/s)", "measured": f"{m['impact_rel_velocity_max_rad_s']:.3f} rad/s (PD {m['pd_impact_rel_velocity_max_rad_s']:.2f})", "agrees": m["impact_rel_velocity_max_rad_s"] <= IMPACT_GOAL_RAD_S},
        {"quantity": "position overshoot / bounce after contact (max)", "thesis": "none", "measured": f"{m['overshoot_max_rad']:.2e} rad (PD {m['pd_overshoot_max_rad']:.3f} rad)", "agrees": m["overshoot_max_rad"] <= math.radians(0.1)},
        {"quantity": "PD baseline worse", "thesis": "conventional control fails", "measured": f"PD impact {m['pd_impact_rel_velocity_max_rad_s']:.2f} rad/s, bounce {math.degrees(m['pd_overshoot_max_rad']):.1f} deg", "agrees": m["pd_impact_rel_velocity_max_rad_s"] > 5 * max(m["impact_rel_velocity_max_rad_s"], 1e-3)},
    ]
    notes = (
        "Switch time = command to gap distance <= 2e-4 rad (2 encoder counts, the controller's contact tolerance); impact velocity = largest closing rate while "
        "touching (q <= 1e-5 rad) within 20 ms; overshoot = largest re-opening of the gap within 20 ms (the shank thrown off). "
        "The analytical optimum uses the plant's low-speed a_max,accel/a_max,brake; the motor's back-EMF caps the drive near "
        "9 rad/s, so the constant-acceleration optimum is not reachable - switch_time_optimal_motor_s integrates the "
        "torque-speed envelope instead. The switching curve uses brake_margin * a_max,brake (thesis' safety margin). "
        "alt_ metrics: the same trials with the other setting of spline_matches_velocity (thesis: s_dot(0) = 0; "
        "matching the shank's velocity avoids stopping a moving shank abruptly at contact)."
    )
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=notes)


# --- ch5-knee-contact ------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class ContactConfig(RigSetup):
    """Free -> extension -> pushed beyond -> released (Fig. 5.10); defaults = the full run.

    Attributes:
        duration_s: simulated time [s].
        shank_start_rad: initial shank offset from hanging (it swings in free mode) [rad].
        t_mode_s: time of the switch from free to extension [s].
        theta_cmd_rad: commanded angle, offset from hanging (negative = leg raised) [rad].
        spline_time_s: blending time of the initial error [s] (thesis: 0.4 s).
        push_torque_nm: external torque on the shank (negative = extending) [N m].
        push_start_s, push_end_s, push_ramp_s: when the hand pushes, and its ramps [s].
    """

    duration_s: float = 3.0
    shank_start_rad: float = 0.1
    t_mode_s: float = 0.3
    theta_cmd_rad: float = -0.5
    spline_time_s: float = 0.4
    push_torque_nm: float = -3.5
    push_start_s: float = 1.2
    push_end_s: float = 1.8
    push_ramp_s: float = 0.2


def _push(cfg: ContactConfig) -> Callable[[float], float]:
    def torque(t: float) -> float:
        r = cfg.push_ramp_s
        up = min(max((t - cfg.push_start_s) / r, 0.0), 1.0)
        down = min(max((cfg.push_end_s + r - t) / r, 0.0), 1.0)
        return cfg.push_torque_nm * min(up, down)

    return torque


def contact_run(cfg: ContactConfig, kind: str) -> tuple[RigLog, float]:
    """One Fig. 5.10 run; returns the log and the commanded angle [rad]."""
    _check_setup(cfg)
    if not cfg.spline_time_s > 0:
        raise ConfigError(f"spline_time_s must be > 0, got {cfg.spline_time_s!r}", field="spline_time_s")
    rig, params = _rig(cfg), _params(cfg)
    ctrl = KneeController(params) if kind == "hybrid" else PDKneeController(params)
    theta_cmd = HANG_ANGLE + cfg.theta_cmd_rad
    free = KneeCommand(mode=KneeMode.FREE, theta_cmd=theta_cmd)
    ext = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=theta_cmd, spline_time_s=cfg.spline_time_s)
    data = rig.make_data(theta_shank=HANG_ANGLE + cfg.shank_start_rad)
    log = _run(rig, data, ctrl, lambda t: free if t < cfg.t_mode_s else ext, cfg, cfg.duration_s, np.random.default_rng(cfg.seed), external_torque=_push(cfg))
    return log, theta_cmd


def contact_metrics(log: RigLog, theta_cmd: float, cfg: ContactConfig, prefix: str = "") -> dict[str, float]:
    """max jump at the mode change, final error, torque through the tappets while pushed beyond."""
    t = log.t
    change = (t >= cfg.t_mode_s) & (t <= cfg.t_mode_s + cfg.spline_time_s)
    beyond = (t >= cfg.push_start_s + cfg.push_ramp_s) & (t <= cfg.push_end_s)
    final = t >= t[-1] - 0.2
    err = theta_cmd - log.theta_shank
    return {
        f"{prefix}max_jump_rad_s2": float(np.max(np.abs(log.shank_acc[change]))),
        f"{prefix}final_error_rad": float(np.mean(np.abs(err[final]))),
        f"{prefix}free_mode_interaction_nm": float(np.max(np.abs(log.gap_torque[beyond]))),
        f"{prefix}free_mode_interaction_rms_nm": float(np.sqrt(np.mean(log.gap_torque[beyond] ** 2))),
        f"{prefix}shank_beyond_max_rad": float(np.max(np.maximum(theta_cmd - log.theta_shank, 0.0)[beyond])),
        f"{prefix}return_impact_nm": float(np.max(np.abs(log.gap_torque[t >= cfg.push_end_s]))),
    }


def _plot_contact(logs: dict[str, RigLog], theta_cmd: float, cfg: ContactConfig, out: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for ax, (name, log) in zip(axes[:2], logs.items()):
        ax.plot(log.t, np.degrees(log.theta_shank - HANG_ANGLE), label="shank")
        ax.plot(log.t, np.degrees(log.theta_drive - HANG_ANGLE), label="driven part")
        ax.axhline(np.degrees(theta_cmd - HANG_ANGLE), color="k", ls="--", lw=1, label="commanded")
        if name == "hybrid":
            free = _phase_of(log) == _PHASES.index(KneePhase.FREE)
            ax.fill_between(log.t, 0, 1, where=free, color="green", alpha=0.12, transform=ax.get_xaxis_transform(), label="free mode")
        ax.axvspan(cfg.push_start_s, cfg.push_end_s + cfg.push_ramp_s, color="grey", alpha=0.1)
        ax.set_ylabel("angle from hanging [deg]")
        ax.set_title(f"{name} controller")
        ax.legend(fontsize=7, loc="lower right")
    for name, log in logs.items():
        axes[2].plot(log.t, log.gap_torque, label=f"{name}: torque through the tappets")
    axes[2].set_ylabel("[N m]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=7)
    return _savefig(fig, out / "contact_mode.png")


def run_contact(cfg: ContactConfig, out: Path) -> ExperimentResult:
    """ch5-knee-contact: hybrid vs PD."""
    log, theta_cmd = contact_run(cfg, "hybrid")
    pd_log, _ = contact_run(cfg, "pd")
    alt_cfg = dataclasses.replace(cfg, free_follows_shank=not cfg.free_follows_shank)
    alt_log, _ = contact_run(alt_cfg, "hybrid")
    m = {
        "control_hz": cfg.control_hz, **contact_metrics(log, theta_cmd, cfg), **contact_metrics(pd_log, theta_cmd, cfg, "pd_"),
        **contact_metrics(alt_log, theta_cmd, cfg, "alt_"), "alt_free_follows_shank": alt_cfg.free_follows_shank,
    }
    files = [_plot_contact({"hybrid": log, "PD": pd_log}, theta_cmd, cfg, out)]
    np.savez(out / "contact.npz", t=log.t, theta_drive=log.theta_drive, theta_shank=log.theta_shank, pd_theta_drive=pd_log.theta_drive, pd_theta_shank=pd_log.theta_shank)
    files.append(out / "contact.npz")
    comparison = [
        {"quantity": "initial error blended out smoothly", "thesis": "no jump (spline s(t), 0.4 s)", "measured": f"max shank acceleration {m['max_jump_rad_s2']:.1f} rad/s^2 (PD {m['pd_max_jump_rad_s2']:.0f})", "agrees": m["max_jump_rad_s2"] < m["pd_max_jump_rad_s2"]},
        {"quantity": "free motion beyond the commanded angle", "thesis": "driven part follows, no interaction", "measured": f"max {m['free_mode_interaction_nm']:.3f} N m through the tappets (PD {m['pd_free_mode_interaction_nm']:.2f})", "agrees": m["free_mode_interaction_nm"] < 0.05},
        {"quantity": "position control resumes", "thesis": "shank back at the commanded angle", "measured": f"final error {math.degrees(m['final_error_rad']):.2f} deg (PD {math.degrees(m['pd_final_error_rad']):.2f})", "agrees": m["final_error_rad"] < math.radians(0.5)},
    ]
    notes = (
        "max_jump_rad_s2: largest |shank acceleration| between the mode change and the end of the spline; "
        "free_mode_interaction_nm: largest |gap-limit torque| while the hand holds the shank beyond the commanded angle; "
        "final_error_rad: mean |theta_cmd - theta_shank| over the last 0.2 s; return_impact_nm: largest |gap-limit torque| "
        "after the hand lets go (the returning shank meets the drive). The PD baseline has no spline and no free mode. "
        "alt_ metrics: the other setting of free_follows_shank (thesis: the drive waits at the commanded contact point; "
        "following the shank mid-gap and re-engaging by a transition softens the return)."
    )
    return ExperimentResult(metrics=m, files=files, comparison=comparison, notes=notes)


# --- ch5-knee-sweep --------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class SweepConfig(RigSetup):
    """A chirp about the hanging position, position-controller variant (Fig. 5.11).

    Attributes:
        amplitude_rad: sine amplitude [rad].
        f_start_hz, f_end_hz: chirp frequencies [Hz] (linear in time).
        duration_s: simulated time [s].
        band_edges_hz: frequency bands of the metrics [Hz].
        spline_time_s: blending time the "planner" asks for at each side change [s]: short,
            since in this variant switching sides is part of tracking, not a planned mode change.
    """

    amplitude_rad: float = 0.3
    spline_time_s: float = 0.02
    f_start_hz: float = 0.2
    f_end_hz: float = 3.0
    duration_s: float = 20.0
    band_edges_hz: tuple[float, ...] = (0.2, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)


def _chirp(cfg: SweepConfig) -> Callable[[float], tuple[float, float, float]]:
    k = (cfg.f_end_hz - cfg.f_start_hz) / cfg.duration_s

    def ref(t: float) -> tuple[float, float, float]:
        phase = 2 * math.pi * (cfg.f_start_hz * t + 0.5 * k * t * t)
        f = cfg.f_start_hz + k * t
        return HANG_ANGLE + cfg.amplitude_rad * math.sin(phase), cfg.amplitude_rad * math.cos(phase) * 2 * math.pi * f, f

    return ref


def anticipation_time(params: KneeParams) -> float:
    """One switching time: the analytical minimum time across the whole gap from rest [s]."""
    return minimum_switch_time(2 * params.theta_gap_rad, 0.0, params.a_max_accel_rad_s2, params.a_brake_curve_rad_s2)


def sweep_run(cfg: SweepConfig, kind: str, *, anticipate: bool = False) -> tuple[RigLog, np.ndarray, np.ndarray]:
    """One chirp run; returns the log, the commanded angle and the frequency at each sample.

    ``anticipate``: the side is chosen on the error predicted one switching time ahead
    (:func:`anticipation_time`) instead of the present error (the thesis' rule).
    """
    _check_setup(cfg)
    if not (0 < cfg.f_start_hz < cfg.f_end_hz):
        raise ConfigError(f"need 0 < f_start_hz < f_end_hz, got {cfg.f_start_hz!r}, {cfg.f_end_hz!r}", field="f_end_hz")
    rig = _rig(cfg)
    params = _params(cfg, variant=KneeVariant.POSITION)
    if anticipate:
        params = dataclasses.replace(params, anticipation_s=anticipation_time(params))
    ctrl = KneeController(params) if kind == "hybrid" else PDKneeController(params, ignore_gap=True)
    ref = _chirp(cfg)

    def command(t: float) -> KneeCommand:
        th, th_dot, _ = ref(t)
        return KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=th, theta_cmd_dot=th_dot, spline_time_s=cfg.spline_time_s)

    log = _run(rig, rig.make_data(), ctrl, command, cfg, cfg.duration_s, np.random.default_rng(cfg.seed))
    cmd = np.array([ref(t)[0] for t in log.t])
    freq = np.array([ref(t)[2] for t in log.t])
    return log, cmd, freq


def sweep_metrics(log: RigLog, cmd: np.ndarray, freq: np.ndarray, cfg: SweepConfig, prefix: str = "") -> dict[str, float]:
    """Tracking error and mode switches (contact-side changes) per frequency band."""
    err = cmd - log.theta_shank
    side = _side_of(log)
    flips = np.concatenate([[False], (side[1:] != side[:-1]) & (side[1:] != 0) & (side[:-1] != 0)])
    out: dict[str, float] = {f"{prefix}rms_error_rad": float(np.sqrt(np.mean(err**2)))}
    edges = [e for e in cfg.band_edges_hz if cfg.f_start_hz <= e <= cfg.f_end_hz]
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (freq >= lo) & (freq < hi)
        if not band.any():
            continue
        key = f"{lo:g}_{hi:g}hz".replace(".", "p")
        out[f"{prefix}rms_error_rad_{key}"] = float(np.sqrt(np.mean(err[band] ** 2)))
        out[f"{prefix}max_error_rad_{key}"] = float(np.max(np.abs(err[band])))
        out[f"{prefix}mode_switches_{key}"] = int(np.sum(flips[band]))
    return out


def _plot_sweep(logs: dict[str, tuple[RigLog, np.ndarray, np.ndarray]], out: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(len(logs) + 1, 1, figsize=(10, 2.4 * (len(logs) + 1)), sharex=True)
    for ax, (name, (log, cmd, _)) in zip(axes, logs.items()):
        ax.plot(log.t, np.degrees(cmd - HANG_ANGLE), "k--", lw=0.8, label="commanded")
        ax.plot(log.t, np.degrees(log.theta_shank - HANG_ANGLE), lw=0.8, label="shank")
        ax.set_ylabel("[deg]")
        ax.set_title(name)
        ax.legend(fontsize=7, loc="upper left")
    for name, (log, cmd, _) in logs.items():
        axes[-1].plot(log.t, np.degrees(cmd - log.theta_shank), lw=0.6, label=f"{name} error")
    axes[-1].set_ylabel("error [deg]")
    axes[-1].set_xlabel("t [s] (frequency rises linearly)")
    axes[-1].legend(fontsize=7)
    return _savefig(fig, out / "sweep.png")


def run_sweep(cfg: SweepConfig, out: Path) -> ExperimentResult:
    """ch5-knee-sweep: position-controller variant vs a PD on the drive that ignores the gap."""
    hyb, pd, ant = sweep_run(cfg, "hybrid"), sweep_run(cfg, "pd"), sweep_run(cfg, "hybrid", anticipate=True)
    m = {"control_hz": cfg.control_hz, **sweep_metrics(*hyb, cfg), **sweep_metrics(*pd, cfg, "pd_"), **sweep_metrics(*ant, cfg, "ant_")}
    m["ant_anticipation_s"] = anticipation_time(_params(cfg))
    files = [_plot_sweep({"hybrid, position-controller variant (thesis: side from the present error)": hyb,
                          "the same, side from the error one switching time ahead": ant, "PD on the drive": pd}, out)]
    band_keys = [k for k in m if k.startswith("rms_error_rad_")]
    worst = max((m[k] for k in band_keys), default=math.nan)
    diverged = not all(math.isfinite(m[k]) and m[k] < cfg.amplitude_rad for k in band_keys)
    comparison = [
        {"quantity": "stable over the frequency range", "thesis": "works stably over a very large frequency domain", "measured": f"worst band RMS error {math.degrees(worst):.2f} deg (amplitude {math.degrees(cfg.amplitude_rad):.0f} deg)", "agrees": not diverged},
        {"quantity": "tracking vs PD on the drive", "thesis": "(no baseline in the thesis)", "measured": f"RMS {math.degrees(m['rms_error_rad']):.2f} deg (anticipating: {math.degrees(m['ant_rms_error_rad']):.2f}) vs PD {math.degrees(m['pd_rms_error_rad']):.2f} deg", "agrees": m["rms_error_rad"] < m["pd_rms_error_rad"]},
    ]
    notes = (
        "Mode switches = changes of the contact side (extension <-> flexion) of the position-controller variant, per band. "
        "The thesis' rule switches once the shank is beyond the commanded angle; it then needs a whole transition "
        "(~30 ms) during which nothing brakes the shank, and above the shank's pendulum frequency the amplitude grows. "
        "ant_ metrics: the side is chosen on the error predicted one switching time ahead (ant_anticipation_s)."
    )
    return ExperimentResult(metrics=m, files=files, comparison=comparison, notes=notes)


# --- ch5-knee-robust -------------------------------------------------------------------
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
        m = switch_metrics(switch_trials(case, "hybrid"), case)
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
