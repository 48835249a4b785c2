"""ch4-walk: replaying the 6 s step on a plant that differs from the planner's model (thesis sec. 4.6).

``prototype17`` replays q_t (whole-body IK on the nominal model) under joint PD
at 250 Hz (:mod:`bipedlab.sim.pd_loop`). The plant differs as the thesis names:
a heavier torso than planned and gear backlash (a dead zone between the
commanded motor angle and the joint). Three runs:

1. without compensation: q_d = q_t;
2. online Jacobi Compensation of the CoM (and the swing foot) relative to the
   support foot from the measured joint angles, SR-inverse k = 1e-4;
3. teach-in: the replay stops every 2 s; an offset Δx_c of the CoM is entered
   for the keyframe (by a scripted operator who reads the CoP off the foot
   force/torque sensors while the robot stands still, from a file, or
   interactively), turned into Δq by Jacobi Compensation, stored, interpolated
   linearly and superposed on q_t.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.bounds import bounded
from bipedlab.exceptions import ConfigError
from bipedlab.outputs import read_json
from bipedlab.experiments._ch4_eval import cop_in_support_frame, fell, lyapunov_summary, summarize
from bipedlab.experiments.base import Experiment, ExperimentResult
from bipedlab.models import load_robot
from bipedlab.models.spec import RobotSpec
from bipedlab.posture import CompensationParams, ComTask, Configuration, FrameTask, JacobiCompensator, TeachInTable, cartesian_offset, lyapunov_check
from bipedlab.posture.pose_hold import PoseHold, PoseHoldParams, foot_loaded
from bipedlab.posture.biped import biped_legs
from bipedlab.posture.reference_step import StepParams, build_reference_step
from bipedlab.sim.pd_loop import LoopLog, PDLoop, PDLoopParams, Sensors
from bipedlab.sim.plant import Plant, build_plant
from bipedlab.sim.replay_log import write_replay
from bipedlab.sim.state_map import StateMap


@dataclass(frozen=True)
class WalkConfig:
    """Config of ch4-walk.

    Attributes:
        robot: built-in robot name or a .urdf / .xml path; needs two 6-joint legs, a left
            and a right foot with force/torque sensors, a trunk link and a floating base.
        torso_mass_factor: plant torso mass / planned torso mass [-] (unmodelled load).
        backlash_rad: dead-zone half-width of every leg joint [rad]
            (maxon GP 32 C: <= 0.7 deg no-load backlash).
        kp, kd: joint PD gains [N m/rad], [N m s/rad].
        ctrl_dt: control period [s] (250 Hz as on the robot).
        gain_p: Γ_P of the online compensation [1/s] (CoM x, y rows).
        gain_d: Γ_D of the online compensation [-] (CoM x, y rows).
        k: SR weight [(m/rad)^2].
        keyframe_dt_s: teach-in keyframe spacing [s].
        hold_s: how long the replay stands still at a keyframe [s].
        teach_rounds: operator corrections per keyframe.
        teach_in_file: JSON file of keyframe offsets to use instead of teaching (see :func:`load_teach_in`).
        interactive: prompt for Δx_c at each keyframe (stdin).
        tail_s: time simulated after the step with the last pose held [s].
        hold_shift_s: time in which the hold moves the CoM to the centre of the soles [s].
        touchdown_force_n: the swing foot has landed when its F/T sensor reads more than this [N].
    """

    robot: str = "prototype17"
    torso_mass_factor: float = 1.3
    backlash_rad: float = 0.012
    kp: float = 150.0
    kd: float = 1.5
    ctrl_dt: float = bounded(0.004, ge=1e-4, le=0.1, unit="s")
    gain_p: float = 0.5
    gain_d: float = 1.0
    k: float = 1e-4
    keyframe_dt_s: float = bounded(2.0, ge=0.1, le=60.0, unit="s")
    hold_s: float = bounded(1.0, ge=0.01, le=60.0, unit="s")
    teach_rounds: int = 3
    teach_in_file: str = ""
    interactive: bool = False
    tail_s: float = bounded(10.0, ge=0.0, le=600.0, unit="s")
    hold_shift_s: float = bounded(1.0, ge=0.01, le=60.0, unit="s")
    touchdown_force_n: float = bounded(10.0, ge=0.0, le=1e4, unit="N")

    def __post_init__(self) -> None:
        if self.torso_mass_factor <= 0 or self.backlash_rad < 0:
            raise ConfigError(f"torso_mass_factor must be > 0 and backlash_rad >= 0, got {self.torso_mass_factor}, {self.backlash_rad}", field="torso_mass_factor")
        if self.keyframe_dt_s <= 0 or self.hold_s <= 0 or self.teach_rounds < 0:
            raise ConfigError("keyframe_dt_s and hold_s must be > 0, teach_rounds >= 0", field="keyframe_dt_s")
        if not self.keyframe_dt_s >= 1e-3:  # the teach-in table has one keyframe per spacing: bounded work
            raise ConfigError(f"keyframe_dt_s must be >= 0.001 s (one teach-in keyframe per spacing), got {self.keyframe_dt_s!r}", field="keyframe_dt_s")
        for name in ("kp", "kd", "ctrl_dt", "gain_p", "gain_d", "k", "tail_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name in ("kp", "ctrl_dt") and v == 0):
                raise ConfigError(f"{name} must be finite and {'> 0' if name in ('kp', 'ctrl_dt') else '>= 0'}, got {v}", field=name)


def heavier_torso(spec: RobotSpec, factor: float) -> RobotSpec:
    """A new spec whose trunk link has ``factor`` times the mass (and inertia)."""
    links = []
    for link in spec.links:
        if link.name == spec.trunk:
            i = link.inertial
            link = dataclasses.replace(link, inertial=dataclasses.replace(i, mass=i.mass * factor, inertia=tuple(v * factor for v in i.inertia)))
        links.append(link)
    return dataclasses.replace(spec, name=f"{spec.name}_heavy_torso", links=tuple(links))


class _Replay:
    """Shared pieces of the three runs: models, plant, reference, loop."""

    def __init__(self, cfg: WalkConfig) -> None:
        spec = load_robot(cfg.robot)
        legs = biped_legs(spec, need_ft=True)
        if spec.trunk is None:
            raise ConfigError(f"robot {spec.name!r} does not fit: ch4-walk makes the trunk heavier, the robot names no trunk link", field="robot")
        self.support, self.swing, self.trunk = legs.support, legs.swing, spec.trunk
        self.cfg = cfg
        self.model = build_model(spec)
        self.step = build_reference_step(self.model, StepParams(support=legs.support, swing=legs.swing, sample_dt=cfg.ctrl_dt))
        self.plant: Plant = build_plant(heavier_torso(spec, cfg.torso_mass_factor))
        self.joints = tuple(spec.joint_names(actuated_only=True))
        self.legs = legs.joints
        self.hip_roll = next((j for j in self.legs[:6] if "hip_roll" in j), self.legs[1])  # plotted (support leg)
        self.leg_cols = np.array([self.joints.index(j) for j in self.legs])
        self.q_ref = self.step.q[:, [self.model.joint_q_index[j] for j in self.joints]]
        self.qdot_ref = np.gradient(self.q_ref, cfg.ctrl_dt, axis=0)
        backlash = np.array([cfg.backlash_rad if j in self.legs else 0.0 for j in self.joints])
        self.loop = PDLoop(self.plant, PDLoopParams(joints=self.joints, kp=cfg.kp, kd=cfg.kd, ctrl_dt=cfg.ctrl_dt, backlash_rad=tuple(backlash)))
        self.conf = Configuration(self.model, self.legs)
        self.tasks = [ComTask(relative_to=legs.support), FrameTask(legs.swing, relative_to=legs.support)]
        self.targets = []
        for q in self.step.q:
            self.conf.update(q)
            self.targets.append([t.compute_position(self.conf) for t in self.tasks])

    def index(self, t: float) -> int:
        return int(min(max(round(t / self.cfg.ctrl_dt), 0), len(self.step.t) - 1))

    def start(self):
        data = self.plant.make_data()
        data.qpos[:] = StateMap(self.plant, self.model).qpos_from_pinocchio(self.step.q[0])
        data.qvel[:] = 0
        mujoco.mj_forward(self.plant.model, data)
        return data

    def duration(self) -> float:
        return float(self.step.t[-1]) + self.cfg.tail_s


class _Hold:
    """The end pose held by Jacobi Compensation from the swing foot's touchdown (or the plan's end).

    Touchdown: the swing foot's F/T sensor reads more than ``touchdown_force_n`` after the
    planned swing has passed its apex (a foot that drags earlier in the swing does not count).
    """

    def __init__(self, rp: _Replay) -> None:
        cfg = rp.cfg
        params = PoseHoldParams(gain_p=cfg.gain_p, gain_d=cfg.gain_d, shift_s=cfg.hold_shift_s, compensation=CompensationParams(k=cfg.k, ctrl_dt=cfg.ctrl_dt))
        self.rp, self.hold = rp, PoseHold(rp.conf, rp.support, rp.swing, rp.trunk, params)
        self.apex_s = float(rp.step.t[int(np.argmax(rp.step.swing[:, 2]))])
        self.start_s: float | None = None

    def command(self, s: Sensors, q_t: np.ndarray, q_c: np.ndarray) -> np.ndarray | None:
        """q_d of the legs once the hold has started (None before): ``q_t`` the reference, ``q_c`` the correction so far."""
        rp = self.rp
        q_a = s.q[rp.leg_cols]
        if self.start_s is None:
            landed = s.t > self.apex_s and foot_loaded(s.wrenches[rp.swing], rp.cfg.touchdown_force_n)
            if not (landed or s.t > rp.step.t[-1]):
                return None
            self.start_s = s.t
            self.hold.start(s.t, q_a, q_c, rp.step.q[-1])
        return self.hold.step(s.t, q_a, q_t).q_d


def _feedforward(rp: _Replay, t: float, i: int) -> np.ndarray:
    return rp.qdot_ref[i] if t <= rp.step.t[-1] else np.zeros(len(rp.joints))


def _run_plain(rp: _Replay, offsets: TeachInTable | None = None) -> tuple[LoopLog, float | None]:
    """Replay q_t (+ teach-in offsets); with offsets the end pose is held by :class:`_Hold`. Returns the log and the hold's start [s]."""
    hold = _Hold(rp) if offsets is not None else None

    def ref(s: Sensors):
        i = rp.index(s.t)
        q_d = rp.q_ref[i].copy()
        if offsets is not None:
            q_c = offsets.offset(s.t)
            held = hold.command(s, q_d[rp.leg_cols], q_c)
            q_d[rp.leg_cols] = held if held is not None else q_d[rp.leg_cols] + q_c
        return q_d, _feedforward(rp, s.t, i)

    log = rp.loop.run(rp.start(), rp.duration(), ref)
    return log, (hold.start_s if hold else None)


def _run_online(rp: _Replay) -> tuple[LoopLog, dict, float | None]:
    # Γ_P on the CoM's horizontal rows only; the swing-foot rows get ẋ_c = 0 (held relative to the support foot, as in ch4-scara (c))
    gains = (rp.cfg.gain_p, rp.cfg.gain_p, 0.0, 0.0, 0.0, 0.0)
    gains_d = (rp.cfg.gain_d, rp.cfg.gain_d, 0.0, 0.0, 0.0, 0.0)
    comp = JacobiCompensator(rp.conf, rp.tasks, CompensationParams(gain_p=gains, gain_d=gains_d, k=rp.cfg.k, ctrl_dt=rp.cfg.ctrl_dt))
    hold = _Hold(rp)
    qdot_c, qdot_t = [], []  # per control tick of the step's compensation: its and the reference's joint rates

    def ref(s: Sensors):
        i = rp.index(s.t)
        q_d = rp.q_ref[i].copy()
        v_d = _feedforward(rp, s.t, i)
        held = hold.command(s, q_d[rp.leg_cols], comp.q_c)
        if held is not None:
            q_d[rp.leg_cols] = held
            return q_d, v_d
        cmd = comp.step(s.t, s.q[rp.leg_cols], q_d[rp.leg_cols], rp.targets[i])
        q_d[rp.leg_cols] = cmd.q_d
        qdot_c.append(cmd.qdot_c)
        qdot_t.append(v_d[rp.leg_cols])
        return q_d, v_d

    log = rp.loop.run(rp.start(), rp.duration(), ref)
    n = len(qdot_c)
    lyap = lyapunov_check(np.array(qdot_t), np.array(qdot_c), np.array(log.qdot)[:n, rp.leg_cols], rp.cfg.kd)
    return log, lyap, hold.start_s


def _teach(rp: _Replay, prompt) -> TeachInTable:
    """Teach keyframe offsets: replay to each keyframe, stand still, read the CoP, correct."""
    times = np.arange(0.0, rp.step.t[-1] + 1e-9, rp.cfg.keyframe_dt_s)
    offsets = np.zeros((len(times), len(rp.legs)))
    for k, tk in enumerate(times):  # every change below is to rows k: alike, so keyframe k starts from k-1's offset
        previous = None
        for _ in range(rp.cfg.teach_rounds + 1):
            table = TeachInTable(rp.legs, times, offsets)
            obs = _stand_at(rp, table, tk)
            if previous is not None and obs["fell_before_stop"]:
                offsets[k:] = previous  # the last correction made the replay fall earlier: undo it
                break
            correction = prompt(k, tk, obs) if _ < rp.cfg.teach_rounds else None
            if correction is None:
                break
            previous = offsets[k].copy()
            offsets[k:] += _joint_offset(rp, tk, table.offset(tk), correction)
    return TeachInTable(rp.legs, times, offsets)


def _joint_offset(rp: _Replay, tk: float, current: np.ndarray, correction) -> np.ndarray:
    """Δq for a keyframe: a CoM shift Δx_c (dx, dy) [m] through Jacobi Compensation, or Δq by joint name [rad]."""
    if isinstance(correction, dict):
        unknown = sorted(set(correction) - set(rp.legs))
        if unknown:
            raise ConfigError(f"teach-in: unknown joint(s) {unknown}; leg joints: {', '.join(rp.legs)}", field="teach_in")
        return np.array([float(correction.get(j, 0.0)) for j in rp.legs])
    dx = np.asarray(correction, dtype=float)
    if dx.shape != (2,) or not np.all(np.isfinite(dx)):
        raise ConfigError(f"teach-in: a CoM shift is (dx, dy) in m, got {correction!r}", field="teach_in")
    q = rp.q_ref[rp.index(tk)][rp.leg_cols] + current
    com_xy = [ComTask("xy", relative_to=rp.support), FrameTask(rp.swing, relative_to=rp.support)]
    return cartesian_offset(rp.conf, com_xy, q, np.concatenate([dx, np.zeros(3)]), k=rp.cfg.k)


def load_teach_in(rp: _Replay, path: str) -> TeachInTable:
    """A teach-in file: a stored :class:`TeachInTable` (``joints`` + ``dq_rad`` rows), or operator entries.

    Operator entries: ``{"keyframes": [{"t_s": 2.0, "dx_com_m": [0.0, 0.01]}, {"t_s": 4.0, "dq_rad":
    {"l_hip_roll": 0.02}}]}``; as when teaching, each keyframe starts from the previous one's offset.
    """
    try:
        raw = read_json(path, what="teach-in file")
    except ConfigError as exc:
        raise ConfigError(str(exc), field="teach_in_file") from None
    if isinstance(raw, dict) and "joints" in raw:
        table = TeachInTable.load(path)
        if table.joints != rp.legs:
            raise ConfigError(f"teach-in file joints {table.joints} differ from the leg joints {rp.legs}", field="teach_in_file")
        return table
    try:
        entries = sorted(raw["keyframes"], key=lambda e: float(e["t_s"]))
        times = np.array([float(e["t_s"]) for e in entries])
    except (KeyError, TypeError, ValueError):
        raise ConfigError(f"teach-in file {path!r}: expected {{'keyframes': [{{'t_s': .., 'dx_com_m' or 'dq_rad': ..}}]}}", field="teach_in_file") from None
    offsets = np.zeros((len(entries), len(rp.legs)))
    for k, e in enumerate(entries):  # rows k: change alike: each keyframe starts from the previous one's offset
        correction = e.get("dq_rad", e.get("dx_com_m"))
        if correction is None:
            raise ConfigError(f"teach-in file {path!r}: keyframe at t = {times[k]} s has neither dx_com_m nor dq_rad", field="teach_in_file")
        offsets[k:] += _joint_offset(rp, times[k], offsets[k], correction)
    return TeachInTable(rp.legs, times, offsets)


def _stand_at(rp: _Replay, table: TeachInTable, tk: float) -> dict:
    """Replay to ``tk``, hold the keyframe pose for ``hold_s``; CoP vs planned CoM (support-foot frame)."""
    i_k = rp.index(tk)

    def ref(s: Sensors):
        i = min(rp.index(s.t), i_k)
        q_d = rp.q_ref[i].copy()
        q_d[rp.leg_cols] += table.offset(min(s.t, tk))
        return q_d, rp.qdot_ref[i] if s.t < tk else np.zeros(len(q_d))

    log = rp.loop.run(rp.start(), tk + rp.cfg.hold_s, ref).arrays()
    # what the operator sees: the CoP once the stopped robot has settled, or right after the stop if it tips over
    tipped = bool(fell(log))
    window = (log["t"] >= tk) & (log["t"] <= tk + 0.25 * rp.cfg.hold_s) if tipped else log["t"] >= tk + 0.6 * rp.cfg.hold_s
    cop = cop_in_support_frame(rp.plant, log, window, rp.support)
    before = {k: (v[log["t"] < tk] if isinstance(v, np.ndarray) and len(v) == len(log["t"]) else v) for k, v in log.items()}
    return {
        "cop_xy_m": cop,
        "com_plan_xy_m": rp.targets[i_k][0][:2],
        "fell": tipped,
        "single_support": bool(rp.step.support_phase[i_k]) and i_k < len(rp.step.t) - 1,
        "fell_before_stop": bool(len(before["t"]) and fell(before)),
    }


def _scripted_operator(k: int, t: float, obs: dict) -> np.ndarray | None:
    """Stand-in for the thesis's human, who makes the stopped pose statically stable.

    As in sec. 4.6.2 ("the compensation mainly affects the support phase, where the
    robot has to be balanced on the left leg"): a single-support pose, or any pose
    that tips over, gets the CoM shifted by the offset of the measured CoP from the
    planned CoM; a double-support pose that stands is kept.
    """
    if not (obs["fell"] or obs["single_support"]) or not np.all(np.isfinite(obs["cop_xy_m"])):
        return None
    return obs["com_plan_xy_m"] - obs["cop_xy_m"]


def _console_operator(k: int, t: float, obs: dict) -> np.ndarray | dict | None:
    state = "fell before the stop" if obs.get("fell_before_stop") else ("tipped over" if obs["fell"] else "stands")
    print(f"keyframe {k} at t = {t:.1f} s: CoP {np.round(obs['cop_xy_m'] * 1e3, 1)} mm, planned CoM {np.round(obs['com_plan_xy_m'] * 1e3, 1)} mm (support-foot frame); {state}")
    try:
        raw = input("  CoM shift 'dx,dy' [mm], or joint offsets 'joint=rad,...' (empty = keep): ").strip()
    except (EOFError, OSError):  # stdin ended, closed or unreadable (e.g. a detached job)
        raise ConfigError("--interactive needs an operator on stdin, but stdin ended or cannot be read; give offsets with --teach-in-file instead",
                          field="interactive") from None
    if not raw:
        return None
    try:
        if "=" in raw:
            return {name.strip(): float(val) for name, val in (item.split("=", 1) for item in raw.split(","))}
        vals = [float(v) for v in raw.split(",")]
    except ValueError:
        raise ConfigError(f"cannot read {raw!r}: expected 'dx,dy' in mm or 'joint=rad,...'", field="interactive") from None
    if len(vals) != 2:
        raise ConfigError(f"expected two numbers dx,dy in mm, got {raw!r}", field="interactive")
    return np.array(vals) * 1e-3


def _keep(out: Path, name: str, log: dict) -> dict:
    np.savez(out / f"walk_{name}.npz", **log)  # raw log; summarize() rewrites it with the ZMP and tilt added
    return log


def run(cfg: WalkConfig, out: Path) -> ExperimentResult:
    rp = _Replay(cfg)
    table = load_teach_in(rp, cfg.teach_in_file) if cfg.teach_in_file else None  # bad files fail before simulating
    logs = {"without": _keep(out, "without", _run_plain(rp)[0].arrays())}  # each run's log is written when it ends (Ctrl-C keeps it)
    online_log, lyap, hold_online = _run_online(rp)
    logs["with_online"] = _keep(out, "with_online", online_log.arrays())
    if table is None:
        table = _teach(rp, _console_operator if cfg.interactive else _scripted_operator)
    table.save(out / "teach_in.json")
    teach_log, hold_teach = _run_plain(rp, table)
    logs["with_teach_in"] = _keep(out, "with_teach_in", teach_log.arrays())
    metrics, files = summarize(rp, logs, out)
    files += [write_replay(out / f"replay_{name}.npz", rp.plant.model, log["t"], log["qpos"], feet=rp.plant.spec.feet, zmp=np.load(out / f"walk_{name}.npz").get("zmp"),
                           title=f"ch4-walk, {name.replace('_', ' ')}") for name, log in logs.items()]  # the ZMP: summarize() added it to the file
    lyap_metrics, lyap_fig = lyapunov_summary(rp, logs["with_online"]["t"], lyap, out)
    metrics.update(lyap_metrics)
    files.append(lyap_fig)
    metrics["max_teach_in_offset_rad"] = float(np.abs(table.offsets).max())
    metrics["simulated_s"] = rp.duration()
    metrics["step_s"] = float(rp.step.t[-1])
    metrics["hold_s"] = cfg.tail_s
    for name, start in (("with_online", hold_online), ("with_teach_in", hold_teach)):
        metrics[f"hold_start_{name}_s"] = start  # the swing foot's measured touchdown (or the plan's end); null: never held
    files.append(out / "teach_in.json")
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison(metrics), notes=NOTES)


def _at(m: dict, run: str) -> str:
    t = m.get(f"fall_time_{run}_s")
    return f" (at t = {t:.2f} s)" if isinstance(t, float) and t == t else ""


def comparison(m: dict) -> list[dict]:
    return [
        {"quantity": "joint tracking error without compensation", "thesis": "<= 0.025 rad (Fig. 4.11a)", "measured": f"{m['max_tracking_error_rad']:.3f} rad", "agrees": m["max_tracking_error_rad"] <= 0.025},
        {"quantity": "without compensation the robot tilts toward the swing foot", "thesis": "yes, swing foot drags (sec. 4.6.1)", "measured": f"tilt {m['max_tilt_toward_swing_without_rad']:.3f} rad, swing foot in contact {100 * m['swing_contact_fraction_without']:.0f} % of single support, fell: {m['fell_without']}", "agrees": m["max_tilt_toward_swing_without_rad"] > 0.02 or m["fell_without"]},
        {"quantity": "online Jacobi Compensation keeps the robot up", "thesis": "proposed (sec. 4.2); hardware used teach-in", "measured": f"fell: {m['fell_with_online']}{_at(m, 'with_online')} within the simulated {m['simulated_s']:.1f} s (step + final pose held {m['simulated_s'] - m['step_s']:.1f} s), min ZMP margin {m['min_zmp_margin_with_online_m'] * 1e3:.1f} mm", "agrees": not m["fell_with_online"]},
        {"quantity": "online compensation: less tilt toward the swing foot, more margin on one foot", "thesis": "CoM shifted over the support foot improves stability (sec. 4.6)", "measured": f"tilt {m['max_tilt_toward_swing_with_online_rad']:.3f} vs {m['max_tilt_toward_swing_without_rad']:.3f} rad; min margin on the support foot alone {m['min_zmp_margin_single_support_with_online_m'] * 1e3:.1f} vs {m['min_zmp_margin_single_support_without_m'] * 1e3:.1f} mm", "agrees": m["max_tilt_toward_swing_with_online_rad"] < m["max_tilt_toward_swing_without_rad"] and m["min_zmp_margin_single_support_with_online_m"] > m["min_zmp_margin_single_support_without_m"]},
        {"quantity": "teach-in improves stability", "thesis": "significant improvement (sec. 4.6.2)", "measured": f"fell: {m['fell_with_teach_in']}{_at(m, 'with_teach_in')}, min ZMP margin {m['min_zmp_margin_with_teach_in_m'] * 1e3:.1f} mm vs {m['min_zmp_margin_without_m'] * 1e3:.1f} mm without", "agrees": (not m["fell_with_teach_in"]) and m["min_zmp_margin_with_teach_in_m"] > m["min_zmp_margin_without_m"] + 1e-3},
        {"quantity": "Lyapunov condition (4.21) along the online run", "thesis": "stable if posture altered slowly (sec. 4.4.2)", "measured": f"holds at {100 * m['lyapunov_holds_fraction']:.0f} % of ticks ({100 * m['lyapunov_holds_fraction_double_support']:.0f} % in double, {100 * m['lyapunov_holds_fraction_single_support']:.0f} % in single support); element-wise bound (4.22) for all joints at {100 * m['lyapunov_elementwise_fraction']:.1f} % of ticks, per joint {100 * m['lyapunov_elementwise_joint_fraction']:.0f} %", "agrees": None},
    ]


NOTES = (
    "Plant error (default): the torso is 1.3 x as heavy as planned and every leg joint has a 0.012 rad backlash dead "
    "zone (we ran torso factors 1.0, 1.3 and 1.5 and report all three in docs/posture.md). The encoders read the joint "
    "side: the online compensation sees the sag but not the mass error (its CoM model is the planner's). Without "
    "compensation the robot tilts toward the swing foot in single support (as in the thesis) and, with the 1.3 torso, "
    "falls at the end of the step (with 1.0 it falls 0.14 s after the step, over the support sole's outer edge; with "
    "1.5 it falls over the support-foot side during the step). "
    "max_tracking_error_rad, tilts and ZMP margins are taken until a fall (fall_time_*_s). "
    "After the step the end pose is held for tail_s (10 s by default). The plan's end pose keeps the CoM over the "
    "support foot, 40 mm from its sole's outer edge, and is not statically stable on this plant: replayed open loop the "
    "robot tips over that edge. The compensated runs hold it by Jacobi Compensation (posture.pose_hold.PoseHold: the "
    "CoM to the centre of the two soles within hold_shift_s, the other foot and the trunk's roll and pitch held) from "
    "the swing foot's measured touchdown (F/T above touchdown_force_n after the planned swing's apex) or the plan's "
    "end; the teach-in offsets apply until then. With the 1.3 torso both compensated runs stand the 10 s, the run "
    "without falls at 5.44 s (before the hold existed all three fell with --set tail_s=1). "
    "Online compensation: the CoM (x, y) relative to the support foot, the swing foot held (xdot_c = 0 on its rows). "
    "Integral-only correction (Gamma_D = 0) with Gamma_P = 5 1/s made the robot FALL (torso 1.0): it drives the lightly "
    "damped whole-body sway mode on the ankle PD (estimated from K_P, K_D, mass and CoM height: about 1.4 Hz, damping "
    "ratio about 0.07) unstable -- the 'alter the posture slowly' caveat of sec. 4.4; Gamma_P = 1 and 0.5 1/s alone left "
    "the tilt nearly unchanged. With the Gamma_D term of (4.7), Gamma_D = 1 (these four settings are all we tried), the "
    "robot stays up for all three torso factors and tilts less toward the swing foot. "
    "Teach-in: the scripted operator (a human in the thesis) stops the replay every 2 s; as in sec. 4.6.2 it corrects "
    "single-support poses, and any pose that tips over, by shifting the CoM by the offset of the measured CoP from the "
    "planned CoM (Jacobi Compensation on the model gives the joint offsets), and undoes a correction after which the "
    "replay falls earlier. With the 1.3 torso it keeps the robot up with offsets below 0.02 rad; with 1.0 it changes "
    "little; with 1.5 the replay falls before the single-support keyframe and nothing is taught. The minimum ZMP "
    "margins are about 0 in every run (the CoP touches a sole edge at some instant: lift-off, early touch-down), so "
    "they do not separate the runs; the outcomes are sensitive to details of the plan (e.g. the lift profile). "
    "`--set interactive=true` asks for the shifts on stdin, `--set teach_in_file=PATH` replays stored offsets "
    "(the taught table is always written to teach_in.json). ZMP and tilt are evaluated from the plant (F/T sensors + "
    "ground-truth foot poses), not by the controllers."
)


EXPERIMENT = Experiment(
    name="ch4-walk",
    summary="prototype17 replays the 6 s step on a plant with a heavier torso and backlash: without, with online Jacobi Compensation, with teach-in (sec. 4.6)",
    config_type=WalkConfig,
    run=run,
    fast_overrides={"teach_rounds": 1, "hold_s": 0.6, "tail_s": 2.0},
)
