"""The simulation loop of the fast (DCM) walk: plant, joint servo and drives, pushes, log, fall check.

``sim`` owns the loop. Every control period (default 4 ms, App. A's 250 Hz) it reads the
sensors, asks :class:`~bipedlab.walking.dcm_controller.DcmWalkingController` for joint targets
and feed-forward torques, and runs the joint servo

    tau_cmd = tau_ff + K_P (q_des - q) + K_D (qdot_des - qdot)

through the drives: an ideal torque source clipped at the joint's effort limit, or the DC
motor + H-bridge of :class:`bipedlab.joints.MotorDrive` (duty held for the control period,
current and back-EMF advanced every physics step, the bridge's current limit in the loop).
The plant's soles collide with each other as well as with the floor.
"""

from __future__ import annotations

import math
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from dataclasses import dataclass, field  # noqa: E402
from typing import Callable, Mapping  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from bipedlab.dynamics.pinocchio_model import build_model  # noqa: E402
from bipedlab.exceptions import ConfigError  # noqa: E402
from bipedlab.joints.design_drives import expand_joint_kinds  # noqa: E402
from bipedlab.joints.drive_set import Drive, JointDrives  # noqa: E402
from bipedlab.joints.foc_drive import FocParams  # noqa: E402
from bipedlab.joints.motor_drive import DriveParams, no_load_speed_rad_s, peak_torque_nm  # noqa: E402
from bipedlab.models import load_robot  # noqa: E402
from bipedlab.models.spec import RobotSpec  # noqa: E402
from bipedlab.sim.dcm_walk_log import TruthLog, sole_geoms  # noqa: E402
from bipedlab.sim.plant import Plant, build_plant  # noqa: E402
from bipedlab.sim.sensors import Push, SensorReader  # noqa: E402
from bipedlab.sim.walk_loop import FallCheck, WalkOutcome, _diverged, fall_cause  # noqa: E402
from bipedlab.walking.dcm_controller import DcmCommand, DcmWalkingController, WalkPhase  # noqa: E402
from bipedlab.walking.dcm_params import DcmWalkParams  # noqa: E402
from bipedlab.walking.footsteps import Footstep, StepPlan, VelocityCommand  # noqa: E402
from bipedlab.walking.ik import LegModel  # noqa: E402
from bipedlab.walking.leg_geometry import leg_geometry  # noqa: E402

LOG_DT = 0.01  # s


@dataclass(frozen=True, kw_only=True)
class DcmWalkSetup:
    """What to simulate.

    Attributes:
        robot: robot name or file, or a :class:`RobotSpec`.
        command: velocity command. steps: touch-downs.
        footsteps: a footstep list instead of the command's plan.
        overrides: walk parameters by name (:class:`DcmWalkParams`).
        pushes: forces on the trunk.
        drive: the joints' drives (DC :class:`DriveParams` or FOC :class:`FocParams`): one for all, or a mapping
            actuator name (or joint kind, ``knee`` for both knees) -> drive (joints not in it get ``default_drive``);
            None: ideal torque sources. A drive that states its reflected inertia sets its joint's armature.
        unlimited: with ideal drives, no effort or speed limit at all (a run that measures what a gait needs).
        control_dt: control and joint-servo period [s].
        video_fps: frames per second of the video, 0 for none.
        seed: seed of the sensor noise.
    """

    robot: str | RobotSpec = "prototype17"
    command: VelocityCommand = field(default_factory=VelocityCommand)
    steps: int = 10
    footsteps: tuple[Footstep, ...] | None = None
    overrides: dict = field(default_factory=dict)
    pushes: tuple[Push, ...] = ()
    drive: Drive | Mapping[str, Drive] | None = None
    default_drive: Drive | None = None
    unlimited: bool = False
    control_dt: float = 0.004
    video_fps: int = 0
    video_size: tuple[int, int] = (640, 480)
    seed: int = 0


@dataclass(kw_only=True)
class DcmWalkOutcome(WalkOutcome):
    """A DCM walk's result: :class:`~bipedlab.sim.walk_loop.WalkOutcome` and what its metrics need.

    Attributes:
        params: the walk parameters used. joint_names, effort_limits, velocity_limits: per actuator
            (limits inf where the file states none). wall_s: wall time of the loop [s].
        tick_cost_us: mean controller + servo command time per control tick [us].
        liftoff_t, last_touchdown_t: first lift-off and last touch-down [s] (None if none).
        plan: the footstep plan as the walk left it (adjusted steps included).
        drive_technology: the joints' drive models (``dc``, ``bldc``, ``dc+bldc``; None: ideal drives).
        recovery_steps: steps the controller appended to its plan to catch the DCM (``recovery``).
        realization: how well the inverse dynamics realized the DCM law
            (:meth:`~bipedlab.walking.realization.RealizationStats.metrics`; empty without inverse dynamics).
    """

    params: DcmWalkParams
    joint_names: tuple[str, ...]
    effort_limits: np.ndarray
    velocity_limits: np.ndarray
    wall_s: float
    tick_cost_us: float
    liftoff_t: float | None
    last_touchdown_t: float | None
    plan: StepPlan | None = None
    drive_technology: str | None = None
    recovery_steps: int = 0
    realization: dict = field(default_factory=dict)


@dataclass
class DcmWalkSim:
    """A built walk: plant and its state, sensors, controller, the walk parameters and each actuator's drive (None: ideal)."""

    plant: Plant
    data: mujoco.MjData
    reader: SensorReader
    controller: DcmWalkingController
    params: DcmWalkParams
    drives: dict[str, Drive] | None = None


def walk_params(spec: RobotSpec, overrides: dict | None = None, *, speed_m_s: float = 0.0) -> DcmWalkParams:
    """The walk parameters of ``spec`` for a forward speed (its leg geometry, then ``overrides``)."""
    legs = LegModel.build(build_model(spec))
    feet = {f.side: f for f in spec.feet}
    if any(feet[s].is_point for s in ("left", "right")):
        raise ConfigError(f"robot {spec.name!r} has point feet; the walk needs soles (a support area) to put its ZMP in", field="robot")
    return DcmWalkParams.for_robot(leg_geometry(legs, (feet["left"].half_size, feet["right"].half_size)), speed_m_s=speed_m_s, **(overrides or {}))


def _soles_collide(plant: Plant) -> None:
    """Let the sole geoms collide with each other, not only with the floor."""
    m = plant.model
    for g in (g for side in sole_geoms(plant) for g in side):
        m.geom_conaffinity[g] |= m.geom_contype[g]


def _firm_friction(plant: Plant) -> None:
    """Elliptic friction cones with impratio 10 (MuJoCo's advice against the slow slip of its soft contacts)."""
    plant.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    plant.model.opt.impratio = 10.0


def build_dcm_walk(setup: DcmWalkSetup) -> DcmWalkSim:
    """Plant, sensors and controller of ``setup``, the plant in the start pose.

    Raises:
        ConfigError: the robot cannot walk (no soles, legs not of 5/6 joints, cannot stand at the
            CoM height) or a bad parameter.
    """
    spec = setup.robot if isinstance(setup.robot, RobotSpec) else load_robot(setup.robot)
    if "left" not in spec.legs or "right" not in spec.legs:
        raise ConfigError(f"robot {spec.name!r} has no left and right legs to walk with", field="robot")
    params = walk_params(spec, setup.overrides, speed_m_s=setup.command.vx if setup.footsteps is None else 0.0)
    drives = joint_drives(spec, setup)
    spec = with_drive_inertia(spec, drives)  # plant and controller: the joints feel their drives' rotors
    if setup.footsteps is None:
        params.check_reach(setup.command)  # a command the legs cannot reach: an error before anything runs
    plant = build_plant(spec)
    _soles_collide(plant)
    _firm_friction(plant)
    m = plant.model
    if drives is not None or setup.unlimited:  # the drive model (or nothing) limits the torque, not the spec's ctrlrange
        m.actuator_ctrllimited[:] = 0
    for push in setup.pushes:
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, push.body) < 0:
            raise ConfigError(f"push body {push.body!r} is not a body of robot {spec.name!r}", field="pushes")
    ratio = setup.control_dt / m.opt.timestep
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError(f"control_dt = {setup.control_dt} s is not a multiple of the plant timestep {m.opt.timestep} s", field="control_dt")
    reader = SensorReader(plant, None, np.random.default_rng(setup.seed), foot_sensors_required=False)  # the DCM walk reads no F/T but for an early touch-down
    actuators = [m.actuator(i).name for i in range(m.nu)]
    missing = sorted(set(expand_joint_kinds(dict(setup.drive), actuators)) - set(actuators)) if isinstance(setup.drive, Mapping) else []
    if missing:
        raise ConfigError(f"drives given for {', '.join(missing)}, which robot {spec.name!r} does not actuate", field="drive")
    ctrl_spec, line = controller_limits(spec, setup, drives)
    ctrl = DcmWalkingController(build_model(ctrl_spec), params, joint_names=reader.joint_names, actuator_names=actuators, command=setup.command,
                                steps=setup.steps, footsteps=list(setup.footsteps) if setup.footsteps else None, dt=setup.control_dt, motor_line=line)
    data = mujoco.MjData(m)
    pos, legs = ctrl.standing_pose()
    data.qpos[:] = plant.model.key_qpos[0] if m.nkey else data.qpos
    data.qpos[:3] = pos
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    for name, val in zip(ctrl.joint_names, legs):
        gap = plant.spec.joint(name + "_gap") if name + "_gap" in plant.joint_qpos_index else None
        if gap is not None and not gap.actuated:  # a clutch knee: the shank angle is the drive's plus the gap, closed on its stop
            data.qpos[plant.joint_qpos_index[name]] = val - gap.upper
            data.qpos[plant.joint_qpos_index[name + "_gap"]] = gap.upper
        else:
            data.qpos[plant.joint_qpos_index[name]] = val
    data.qvel[:] = 0.0
    mujoco.mj_forward(m, data)
    ctrl.reset(0.0)
    return DcmWalkSim(plant, data, reader, ctrl, params, drives)


def joint_drives(spec: RobotSpec, setup: DcmWalkSetup) -> dict[str, Drive] | None:
    """The drive of every actuated joint (None: ideal drives); a mapping's joint kinds (``knee``) serve both sides."""
    if setup.drive is None:
        return None
    names = [j.name for j in spec.joints if j.actuated and j.moving]
    if isinstance(setup.drive, (DriveParams, FocParams)):
        return {n: setup.drive for n in names}
    default = setup.default_drive
    given = expand_joint_kinds(dict(setup.drive), names)
    out = {}
    for n in names:
        d = given.get(n, default)
        if d is None:
            raise ConfigError(f"joint {n!r} has no drive (give one, or a default drive)", field="drive")
        out[n] = d
    return out


def with_drive_inertia(spec: RobotSpec, drives: dict[str, Drive] | None) -> RobotSpec:
    """``spec`` with each joint's armature the reflected inertia of its drive, where the drive states one (the
    robot's own armature stands for drives that do not: ideal drives, hand-made records)."""
    from dataclasses import replace

    if not drives:
        return spec
    return replace(spec, joints=tuple(replace(j, armature=drives[j.name].reflected_inertia_kgm2)
                                      if j.name in drives and drives[j.name].reflected_inertia_kgm2 > 0 else j for j in spec.joints))


def controller_limits(spec: RobotSpec, setup: DcmWalkSetup, drives: dict[str, Drive] | None) -> tuple[RobotSpec, dict | None]:
    """The robot as the controller sees its drives: with DC or FOC drives, each joint's effort limit is its drive's
    torque at its current limit and its speed limit the drive's no-load speed (and the voltage line goes to the
    inverse dynamics); unlimited ideal drives have no limits; else the spec's."""
    from dataclasses import replace

    if drives is not None:
        joints = tuple(replace(j, effort_limit=float(peak_torque_nm(drives[j.name])), velocity_limit=float(no_load_speed_rad_s(drives[j.name])))
                       if j.name in drives else j for j in spec.joints)
        line = {n: (float(d.stall_torque_per_duty_nm), float(no_load_speed_rad_s(d))) for n, d in drives.items()}
        return replace(spec, joints=joints), line
    if setup.unlimited:
        return replace(spec, joints=tuple(replace(j, effort_limit=None, velocity_limit=None) if j.actuated else j for j in spec.joints)), None
    return spec, None


class JointServo:
    """PD + feed-forward per actuator at the control rate, through ideal drives or each joint's DC or FOC drive.

    Args:
        plant: the plant. actuators: actuator (= joint) names in command order.
        kp, kd: gains [N m/rad, N m s/rad] per actuator. drive: one drive for all, one per actuator name, or None (ideal).
    """

    def __init__(self, plant: Plant, kp: np.ndarray, kd: np.ndarray, drive: Drive | dict[str, Drive] | None, *, kp_swing: np.ndarray | None = None,
                 kd_swing: np.ndarray | None = None, unlimited: bool = False) -> None:
        m = plant.model
        self.kp, self.kd = kp, kd
        self.kp_swing = kp if kp_swing is None else kp_swing
        self.kd_swing = kd if kd_swing is None else kd_swing
        names = [m.actuator(i).name for i in range(m.nu)]
        self.limit = np.where(m.actuator_ctrllimited.astype(bool), m.actuator_ctrlrange[:, 1], np.inf)  # an unknown effort limit: unbounded motor
        if unlimited:
            self.limit = np.full(m.nu, np.inf)
        self.dof = np.array([m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        self.qadr = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        if drive is not None:
            self.drive = JointDrives([drive[n] for n in names] if isinstance(drive, dict) else [drive] * m.nu)
            self.limit = self.drive.peak_torque_nm.copy()  # what the drives can give: the torque at their current limits
        else:
            self.drive = None
        self.duty = np.zeros(m.nu)
        self.tau_cmd = np.zeros(m.nu)
        self._neg_limit = -self.limit
        self._tau_out = np.zeros(m.nu)
        self.current_ratio = np.zeros(m.nu)  # |current| / the drive's current limit, last physics step (0: ideal drives)
        self._gains: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}  # swing mask -> (kp, kd), made once per mask

    def command(self, q: np.ndarray, v: np.ndarray, cmd: DcmCommand) -> None:
        """Latch the torque command of this control period from encoder readings ``q``, ``v``."""
        key = np.asarray(cmd.swing, bool).tobytes()
        gains = self._gains.get(key)
        if gains is None:
            gains = self._gains[key] = (np.where(cmd.swing, self.kp_swing, self.kp), np.where(cmd.swing, self.kd_swing, self.kd))
        kp, kd = gains
        tau = cmd.tau_ff + cmd.stiffness * (kp * (cmd.q_des - q) + kd * (cmd.v_des - v))
        lim = cmd.torque_limit
        tau = np.minimum(np.maximum(tau, -lim), lim)
        if not np.isfinite(tau).all():
            raise ConfigError("the walking controller produced a non-finite joint command; nothing was sent to the joints", field="controller")
        self.tau_cmd = tau
        if self.drive is not None:
            self.duty = self.drive.command_for(tau, v)
        else:  # ideal drives: the torque of every physics step of this period, at the drives' limits
            self._tau_out = np.minimum(np.maximum(tau, self._neg_limit), self.limit)

    def apply(self, data: mujoco.MjData, dt: float) -> np.ndarray:
        """Torques for the next physics step [N m] (written to ``data.ctrl``)."""
        if self.drive is None:
            tau = self._tau_out
        else:
            o = self.drive.step(self.duty, data.qvel[self.dof], dt)
            tau = o.torque_nm
            self.current_ratio = np.abs(o.current_a) / self.drive.current_limit_a
        data.ctrl[:] = tau
        return tau


def servo_gains(spec: RobotSpec, params: DcmWalkParams, actuators: list[str], legs: tuple[str, ...], control_dt: float) -> tuple[np.ndarray, ...]:
    """Joint PD gains (kp, kd, kp_swing, kd_swing) [N m/rad, N m s/rad].

    Stiffness from the robot's mass and CoM height (legs; a tenth elsewhere), damping ``kd_s`` x
    stiffness. A joint that carries the robot moves its whole weight, one in the air only what hangs
    on it: there (the swing leg, the arms) the gains are kept within what the zero-order hold at
    ``control_dt`` keeps stable for the joint's own inertia I (its diagonal of the mass matrix at the
    nominal pose, armature included): kd dt / I <= 1 and kp dt^2 / I <= 1/4.
    """
    import pinocchio as pin

    robot = build_model(spec)
    M = pin.crba(robot.model, robot.data(), robot.nominal_q())
    inertia = np.array([M[robot.joint_v_index[a], robot.joint_v_index[a]] for a in actuators])
    scale = params.kp_nm_rad_per_kg_m * spec.mass * params.com_height_m
    kp = np.array([scale if a in legs else 0.1 * scale for a in actuators])
    kd = params.kd_s * kp
    kp_air = np.minimum(kp, 0.25 * inertia / control_dt**2)
    kd_air = np.minimum(kd, inertia / control_dt)
    legs_mask = np.array([a in legs for a in actuators])
    return np.where(legs_mask, kp, kp_air), np.where(legs_mask, kd, kd_air), kp_air, kd_air


Observer = Callable[[float, DcmWalkingController, DcmCommand], None]


def run_dcm_walk(setup: DcmWalkSetup, *, progress: Callable[[float, float], None] | None = None, max_time_s: float | None = None,
                 sim: DcmWalkSim | None = None, stand_s: float = 0.5, observer: Observer | None = None) -> DcmWalkOutcome:
    """Simulate the walk; a fall ends it early (a result, not an error). Ctrl-C keeps what was simulated.

    Args:
        sim: the walk already built (:func:`build_dcm_walk`) from a setup that differs from ``setup`` at most
            in its pushes, in its start state; default: built here.
        stand_s: how long the robot must stand after the plan's end [s] (once its controller is done) before the
            walk ends; a fall in that time is the walk's (without ``max_time_s`` the simulation runs at least that long).
        observer: called after each controller tick with (the tick's time [s], the controller, its command), before the
            servo's torques reach the plant (``sim.data`` still holds the state the tick's sensors were read from): an
            experiment's probe of the controller's estimates (e.g. walk-push's), outside ``tick_cost_us``. It must not
            change the controller or the plant's state.
    """
    if not (math.isfinite(stand_s) and stand_s >= 0.0):
        raise ConfigError(f"stand_s must be a finite time >= 0 s, got {stand_s!r}", field="stand_s")
    sim = sim if sim is not None else build_dcm_walk(setup)
    plant, data, reader, ctrl, params = sim.plant, sim.data, sim.reader, sim.controller, sim.params
    m = plant.model
    spec = plant.spec
    actuators = [m.actuator(i).name for i in range(m.nu)]
    kp, kd, kp_air, kd_air = servo_gains(spec, params, actuators, ctrl.legs.leg_joints, setup.control_dt)
    drives = sim.drives
    servo = JointServo(plant, kp, kd, drives, kp_swing=kp_air, kd_swing=kd_air, unlimited=setup.unlimited and drives is None)
    enc_idx = np.array([reader.joint_names.index(a) for a in actuators])
    trunk = m.body(spec.trunk or spec.root_link).id
    fallen = FallCheck.at_start(data, trunk)
    t_plan = ctrl.plan.t_end  # recovery steps move the plan's end
    t_max = max_time_s if max_time_s is not None else t_plan + max(1.0, stand_s + 0.5)
    dt = m.opt.timestep
    sub = int(round(setup.control_dt / dt))
    truth = TruthLog(plant, trunk, servo.dof)
    power = _PowerLog(m.nu, m.nv, servo.dof, dt)
    renderer, cam, frames = _video(plant, setup, trunk)
    fell, fall_t, cause, interrupted = False, None, None, False
    next_log, next_frame, next_prog = 0.0, 0.0, 0.0
    tick_s, ticks = 0.0, 0
    wall0 = time.perf_counter()
    cmd = None
    try:
        while data.time < t_max - 1e-9:
            t = t_tick = float(data.time)
            sensors = reader.read(data)
            c0 = time.perf_counter()
            cmd = ctrl.step(t, sensors)
            servo.command(sensors.joint_pos[enc_idx], sensors.joint_vel[enc_idx], cmd)
            tick_s += time.perf_counter() - c0
            ticks += 1
            if observer is not None:
                observer(t, ctrl, cmd)
            for _ in range(sub):
                if setup.pushes:
                    data.xfrc_applied[:] = 0.0
                    for push in setup.pushes:
                        push.apply(m, data)
                tau = servo.apply(data, dt)
                mujoco.mj_step(m, data)
                power.add(tau, data.qvel)
            t = float(data.time)
            if t >= next_log - 1e-9:
                truth.row(data, cmd, servo)
                next_log += LOG_DT
            if renderer is not None and t >= next_frame - 1e-9:
                renderer.update_scene(data, cam)
                frames.append(renderer.render().copy())
                next_frame += 1.0 / setup.video_fps
            if progress is not None and t >= next_prog:
                progress(t, t_plan)
                next_prog += 0.1
            if fallen(data):
                # MuJoCo resets a diverged state (its time too): the fall is at the tick's start then
                fell, fall_t, cause = True, (t_tick if _diverged(data) else t), fall_cause(data, trunk)
                break
            if ctrl.plan.t_end > t_plan:  # steps were appended
                t_max += ctrl.plan.t_end - t_plan if max_time_s is None else 0.0
                t_plan = ctrl.plan.t_end
            if cmd.phase is WalkPhase.DONE and t >= t_plan + stand_s:
                break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if renderer is not None:
            renderer.close()
    log = truth.columns()
    energy = power.energy_j()
    wall = time.perf_counter() - wall0
    plan = ctrl.plan
    t_end = float(fall_t) if fell and fall_t is not None and data.time < fall_t else float(data.time)  # MuJoCo resets a diverged state's time
    landed = [t for t in plan.ss_end if t <= t_end]
    return DcmWalkOutcome(
        fell=fell, fall_time_s=fall_t, cause=cause, steps_completed=ctrl.touchdowns if not fell else sum(1 for t in plan.ss_end[: ctrl.touchdowns]),
        duration_s=t_end, log=log, frames=frames, energy_j=energy, mass_kg=float(m.body_mass.sum()), params=params,
        joint_names=tuple(actuators), effort_limits=servo.limit.copy(),
        velocity_limits=(np.array([float(no_load_speed_rad_s(drives[a])) for a in actuators]) if drives is not None else
                         np.full(len(actuators), np.inf) if setup.unlimited else np.array([spec.joint(a).velocity_limit or np.inf for a in actuators], float)),
        wall_s=wall, tick_cost_us=1e6 * tick_s / max(ticks, 1),
        liftoff_t=plan.ss_start[0] if plan.steps and plan.ss_start[0] <= t_end else None,
        last_touchdown_t=landed[-1] if landed else None, plan=plan, interrupted=interrupted,
        drive_technology=servo.drive.technology if servo.drive is not None else None, recovery_steps=plan.appended,
        realization=ctrl.realization.metrics() if ctrl.wbc is not None else {},
    )


class _PowerLog:
    """The drives' energy sum(|tau qdot|) dt [J] over the physics steps: each step's torques and ``qvel`` copied into a
    block of rows (plain copies; the actuated dofs ``dof`` are picked when a block is summed), the block's per-step sums
    added to the total in step order when it is full and at the end (the same sums, in the same order, as one per step)."""

    def __init__(self, nu: int, nv: int, dof: np.ndarray, dt: float, *, block: int = 4096) -> None:
        self.tau, self.qvel, self.dof, self.dt, self.n, self._energy = np.empty((block, nu)), np.empty((block, nv)), dof, dt, 0, 0.0

    def add(self, tau: np.ndarray, qvel: np.ndarray) -> None:
        """Log one physics step's torques [N m] (actuator order) and the plant's ``qvel`` after it."""
        n = self.n
        if n == len(self.tau):
            self._fold()
            n = 0
        self.tau[n] = tau
        self.qvel[n] = qvel
        self.n = n + 1

    def _fold(self) -> None:
        dt, energy = self.dt, self._energy
        for p in np.abs(self.tau[: self.n] * self.qvel[: self.n, self.dof]).sum(axis=1).tolist():
            energy += p * dt
        self._energy, self.n = energy, 0

    def energy_j(self) -> float:
        """The energy of the steps logged so far [J]."""
        self._fold()
        return self._energy


def _video(plant: Plant, setup: DcmWalkSetup, trunk: int):
    if not setup.video_fps:
        return None, None, []
    w, h = setup.video_size
    renderer = mujoco.Renderer(plant.model, height=h, width=w)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = trunk
    size = float(plant.model.stat.extent)
    cam.distance, cam.azimuth, cam.elevation = 1.6 * size, 130.0, -15.0
    return renderer, cam, []
