"""The simulation loop of the gait-library walk: plant (level or tilted floor), joint servo and drives, log, fall check.

Every control period it reads the sensors, asks :class:`~bipedlab.walking.library_walk.LibraryWalkController`
for the inverse dynamics' torques and the references, and runs :class:`~bipedlab.sim.dcm_walk.JointServo`
(feed-forward plus a share of the PD, through ideal or DC drives). The plant starts in the first gait's
first state (a walk from a moving start), its stance sole on the ground.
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
from bipedlab.joints.motor_drive import DriveParams, no_load_speed_rad_s  # noqa: E402
from bipedlab.models import load_robot  # noqa: E402
from bipedlab.models.spec import RobotSpec  # noqa: E402
from bipedlab.sim.dcm_walk import DcmWalkSetup, JointServo, _firm_friction, _video, controller_limits, joint_drives, servo_gains, walk_params, with_drive_inertia  # noqa: E402
from bipedlab.sim.plant import build_plant  # noqa: E402
from bipedlab.sim.sensors import SensorReader  # noqa: E402
from bipedlab.sim.walk_loop import FallCheck, fall_cause  # noqa: E402
from bipedlab.walking.library_walk import LibraryPhase, LibraryWalkController, LibraryWalkParams  # noqa: E402
from bipedlab.walking.wbc import WbcGains  # noqa: E402

LOG_DT = 0.01  # s
STAND_S = 1.0  # the standing after the last step that the walk must survive [s]


@dataclass(frozen=True, kw_only=True)
class LibraryWalkSetup:
    """What to simulate.

    Attributes:
        robot: robot name or spec (the library's robot). lookup: ``lookup(speed, step_time) -> WholeBodyResult``.
        params: the walk. drive: DC drive(s) as in :class:`~bipedlab.sim.dcm_walk.DcmWalkSetup`, None: ideal
            torque sources at the spec's limits. unlimited: ideal drives without any limit (what the walk needs).
        wbc_gains: :class:`~bipedlab.walking.wbc.WbcGains` of the inverse dynamics (None: the controller's). control_dt: control period [s].
        video_fps: frames per second of the video (0: none). seed: sensor noise seed.
    """

    robot: str | RobotSpec = "prototype17"
    lookup: Callable | None = None
    params: LibraryWalkParams = field(default_factory=LibraryWalkParams)
    drive: DriveParams | Mapping[str, DriveParams] | None = None
    default_drive: DriveParams | None = None
    unlimited: bool = False
    wbc_gains: WbcGains | None = None
    control_dt: float = 0.004
    video_fps: int = 0
    video_size: tuple[int, int] = (640, 480)
    seed: int = 0


@dataclass(kw_only=True)
class LibraryWalkOutcome:
    """Result: fall, steps, the log (time along axis 0), limits per actuator, wall time.

    The log (every ``LOG_DT``): ``torque`` what the drives gave the joints [N m], ``torque_cmd`` the servo's command,
    ``torque_ff`` its feed-forward part (the inverse dynamics' torques; the rest of ``torque_cmd`` is the PD),
    ``current_ratio`` each drive's |current| over its current limit (0 for ideal drives).
    """

    fell: bool
    fall_time_s: float | None
    cause: str | None
    steps_completed: int
    stood: bool
    duration_s: float
    log: dict[str, np.ndarray]
    joint_names: tuple[str, ...]
    effort_limits: np.ndarray
    velocity_limits: np.ndarray
    drive_technology: str | None  # dc, bldc or dc+bldc: the drive models in the loop (None: ideal drives)
    wall_s: float
    stop_t: float | None
    interrupted: bool = False
    frames: list = field(default_factory=list)
    plant: object = None  # the plant walked on (its model for the 3D replay; the floor tilted as walked)


def _start(plant, ctrl: LibraryWalkController, data: mujoco.MjData, slope_deg: float) -> None:
    """The plant in the controller's start state, its stance (left) sole on the ground."""
    m = plant.model
    q, v = ctrl.initial_state()
    data.qpos[:3] = q[:3]
    data.qpos[3:7] = (q[6], q[3], q[4], q[5])
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, data.qpos[3:7])
    data.qvel[:3] = R.reshape(3, 3) @ v[:3]
    data.qvel[3:6] = v[3:6]
    for name, qi, vi in zip(ctrl.names, ctrl.legs.joint_q_index, ctrl.legs.joint_v_index):
        data.qpos[plant.joint_qpos_index[name]] = q[qi]
        data.qvel[plant.joint_dof_index[name]] = v[vi]
    mujoco.mj_forward(m, data)
    site = m.site(next(f.name for f in plant.spec.feet if f.side == "left")).id
    p = data.site_xpos[site]
    data.qpos[2] -= p[2] - p[0] * math.tan(math.radians(slope_deg))
    mujoco.mj_forward(m, data)


def build_library_walk(setup: LibraryWalkSetup):
    """Plant, sensor reader, controller and servo of ``setup``, the plant in the start state."""
    if setup.lookup is None:
        raise ConfigError("the library walk needs a gait lookup (e.g. GaitLibrary.open(DIR).lookup)", field="lookup")
    spec = setup.robot if isinstance(setup.robot, RobotSpec) else load_robot(setup.robot)
    dsetup = DcmWalkSetup(robot=spec, drive=setup.drive, default_drive=setup.default_drive, unlimited=setup.unlimited, control_dt=setup.control_dt)
    drives = joint_drives(spec, dsetup)
    spec = with_drive_inertia(spec, drives)  # plant and controller: the joints feel their drives' rotors
    plant = build_plant(spec, slope_deg=setup.params.slope_deg)
    _firm_friction(plant)
    m = plant.model
    if drives is not None or setup.unlimited:
        m.actuator_ctrllimited[:] = 0
    ratio = setup.control_dt / m.opt.timestep
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError(f"control_dt = {setup.control_dt} s is not a multiple of the plant timestep {m.opt.timestep} s", field="control_dt")
    reader = SensorReader(plant, None, np.random.default_rng(setup.seed), foot_sensors_required=False)
    actuators = [m.actuator(i).name for i in range(m.nu)]
    ctrl_spec, line = controller_limits(spec, dsetup, drives)
    effort = {j.name: (j.effort_limit or np.inf) for j in ctrl_spec.joints}
    vmax = {j.name: (j.velocity_limit or np.inf) for j in ctrl_spec.joints}
    ctrl = LibraryWalkController(build_model(ctrl_spec), setup.lookup, setup.params, joint_names=reader.joint_names, actuator_names=actuators,
                                 dt=setup.control_dt, effort_limit=effort, velocity_limit=vmax, motor_line=line, gains=setup.wbc_gains)
    data = mujoco.MjData(m)
    _start(plant, ctrl, data, setup.params.slope_deg)
    ctrl.reset(0.0)
    kp, kd, kp_air, kd_air = servo_gains(spec, walk_params(spec), actuators, ctrl.legs.leg_joints, setup.control_dt)
    servo = JointServo(plant, kp, kd, drives, kp_swing=kp_air, kd_swing=kd_air, unlimited=setup.unlimited and drives is None)
    vel = np.array([float(no_load_speed_rad_s(drives[a])) for a in actuators]) if drives is not None else np.array([spec.joint(a).velocity_limit or np.inf for a in actuators], float)
    if setup.unlimited and drives is None:
        vel = np.full(len(actuators), np.inf)
    return plant, data, reader, ctrl, servo, vel


def run_library_walk(setup: LibraryWalkSetup, *, progress: Callable[[float, float], None] | None = None,
                     observer: Callable[..., None] | None = None) -> LibraryWalkOutcome:
    """Simulate the walk and ``STAND_S`` of standing after it; a fall ends it early. Ctrl-C keeps what was simulated.

    Args:
        setup: the walk.
        progress: called with (simulated time, planned time) [s] every 0.1 s simulated.
        observer: called after each controller tick with (the tick's time [s], the controller, its command, the sensor
            readings, the plant's ``MjData``), before the servo's torques reach the plant: a probe of the experiment's
            (never of the controller's), e.g. the landing probe of ``benchmarks/library_walk_landing.py``.
    """
    plant, data, reader, ctrl, servo, vel_limits = build_library_walk(setup)
    m, spec, p = plant.model, plant.spec, setup.params
    actuators = [m.actuator(i).name for i in range(m.nu)]
    enc = np.array([reader.joint_names.index(a) for a in actuators])
    trunk = m.body(spec.trunk or spec.root_link).id
    fallen = FallCheck.at_start(data, trunk, slope_deg=p.slope_deg)
    t_plan = len(ctrl.speeds) * p.step_time_s + STAND_S
    t_max = t_plan + 1.0
    dt, sub = m.opt.timestep, int(round(setup.control_dt / m.opt.timestep))
    rows, fell, fall_t, cause, interrupted = [], False, None, None, False
    next_log, next_prog = 0.0, 0.0
    wall0 = time.perf_counter()
    renderer, cam, frames = _video(plant, setup, trunk)
    next_frame = 0.0
    try:
        while data.time < t_max - 1e-9:
            t = float(data.time)
            sensors = reader.read(data)
            cmd = ctrl.step(t, sensors)
            if observer is not None:
                observer(t, ctrl, cmd, sensors, data)
            servo.command(sensors.joint_pos[enc], sensors.joint_vel[enc], cmd)
            for _ in range(sub):
                servo.apply(data, dt)
                mujoco.mj_step(m, data)
            t = float(data.time)
            if t >= next_log - 1e-9:
                rows.append((t, data.subtree_com[1].copy(), data.xpos[trunk].copy(), cmd.com_ref, cmd.step, cmd.phase is LibraryPhase.STOP,
                             data.qvel[servo.dof].copy(), data.ctrl.copy(), servo.tau_cmd.copy(), np.clip(cmd.tau_ff, -servo.limit, servo.limit), servo.current_ratio.copy(),
                             data.qpos.copy()))
                next_log += LOG_DT
            if renderer is not None and t >= next_frame - 1e-9:
                renderer.update_scene(data, cam)
                frames.append(renderer.render().copy())
                next_frame += 1.0 / setup.video_fps
            if progress is not None and t >= next_prog:
                progress(t, t_plan)
                next_prog += 0.1
            if fallen(data):
                fell, fall_t, cause = True, t, fall_cause(data, trunk)
                break
            if ctrl.t_stop is not None and t >= ctrl.t_stop + STAND_S:
                break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if renderer is not None:
            renderer.close()
    cols = ("t", "com_true", "trunk_pos", "com_ref", "step", "stopped", "joint_vel", "torque", "torque_cmd", "torque_ff", "current_ratio", "qpos")
    log = {k: np.array(v) for k, v in zip(cols, zip(*rows))} if rows else {k: np.zeros(0) for k in cols}
    stood = bool(not fell and not interrupted and ctrl.t_stop is not None and data.time >= ctrl.t_stop + STAND_S - 1e-6)
    return LibraryWalkOutcome(fell=fell, fall_time_s=fall_t, cause=cause, steps_completed=min(ctrl.k if not fell else max(ctrl.k - 1, 0), p.steps),
                              stood=stood, duration_s=float(data.time), log=log, joint_names=tuple(actuators), effort_limits=servo.limit.copy(),
                              velocity_limits=vel_limits, drive_technology=servo.drive.technology if servo.drive is not None else None,
                              wall_s=time.perf_counter() - wall0, stop_t=ctrl.t_stop, interrupted=interrupted,
                              frames=frames, plant=plant)
