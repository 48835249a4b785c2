"""Replaying a whole-body gait (:mod:`bipedlab.gait.whole_body`) in MuJoCo under PD plus feed-forward.

The plant starts in the planned initial state (pelvis pose and twist, joints), gravity
tilted by the slope (level floor), and each actuator gets the planned torque plus a PD on
the planned joint trajectory, over ``steps`` consecutive (mirrored) steps. The tracking
error says how far the plan is from what MuJoCo's contact model and the PD make of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from bipedlab.gait.whole_body.problem import gravity_vector
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.models.spec import RobotSpec
from bipedlab.sim.plant import build_plant


@dataclass(frozen=True, kw_only=True)
class WholeBodyReplayParams:
    """PD gains and length of the replay.

    Attributes:
        kp: [N m/rad]; kd: [N m s/rad]; steps: consecutive steps replayed.
    """

    kp: float = 30.0
    kd: float = 0.5
    steps: int = 4


@dataclass(frozen=True)
class WholeBodyReplay:
    """Planned vs simulated joints.

    Attributes:
        t: sample times [s]; joints: compared joints; planned, simulated: (n, m) [rad].
        max_error_rad: max |simulated - planned| over time and joints.
        rms_error_rad: RMS of the same.
        first_step_max_error_rad: max |simulated - planned| over the first step.
        max_pelvis_tilt_error_rad: max |roll, pitch simulated - planned|.
        fell: the pelvis dropped below half its planned height.
        max_feedback_torque_nm: largest |PD torque|.
        qpos: MuJoCo positions per sample (n, nq) (for the replay file).
        model: the plant's ``MjModel`` (gravity tilted by the slope).
    """

    t: np.ndarray
    joints: tuple[str, ...]
    planned: np.ndarray
    simulated: np.ndarray
    max_error_rad: float
    rms_error_rad: float
    first_step_max_error_rad: float
    max_pelvis_tilt_error_rad: float
    fell: bool
    max_feedback_torque_nm: float
    qpos: np.ndarray
    model: mujoco.MjModel


def _root_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo free-joint qpos (7) and qvel (6, angular in the body frame) from Euler ZYX coordinates."""
    yaw, pitch, roll = q[3:6]
    rot = Rotation.from_euler("ZYX", [yaw, pitch, roll])
    Rz = Rotation.from_euler("z", yaw).as_matrix()
    Rzy = Rotation.from_euler("ZY", [yaw, pitch]).as_matrix()
    w_world = v[3] * np.array([0, 0, 1.0]) + v[4] * Rz[:, 1] + v[5] * Rzy[:, 0]
    qpos = np.concatenate([q[:3], rot.as_quat(scalar_first=True)])
    return qpos, np.concatenate([v[:3], rot.as_matrix().T @ w_world])


def replay_whole_body(result: WholeBodyResult, spec: RobotSpec, params: WholeBodyReplayParams | None = None) -> WholeBodyReplay:
    """Simulate ``params.steps`` steps of ``result`` in MuJoCo with feed-forward + PD."""
    prm = params or WholeBodyReplayParams()
    walk = result.walk(prm.steps)
    plant = build_plant(spec)
    m = plant.model
    m.opt.gravity[:] = gravity_vector(result.options.slope_deg)
    d = mujoco.MjData(m)
    free = [i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE][0]
    qa, va = int(m.jnt_qposadr[free]), int(m.jnt_dofadr[free])
    joints = result.joints
    jq = np.array([plant.joint_qpos_index[j] for j in joints])
    jv = np.array([plant.joint_dof_index[j] for j in joints])
    act = np.array([plant.actuator_index[j] for j in joints])
    ia = result.actuated
    q0, v0 = walk["q_full"][0], walk["v_full"][0]
    d.qpos[qa : qa + 7], d.qvel[va : va + 6] = _root_state(q0, v0)
    d.qpos[jq], d.qvel[jv] = q0[ia], v0[ia]
    mujoco.mj_forward(m, d)
    t_ref = walk["t"]
    ts, plan, sim, qpos, tilt, fb_max, fell = [], [], [], [], 0.0, 0.0, False
    z_ref = walk["q_full"][:, 2]
    for _ in range(int(np.floor(t_ref[-1] / m.opt.timestep))):
        t = d.time
        q_ref = np.array([np.interp(t, t_ref, walk["q_full"][:, i]) for i in ia])
        v_ref = np.array([np.interp(t, t_ref, walk["v_full"][:, i]) for i in ia])
        u_ff = np.array([np.interp(t, t_ref, walk["u"][:, k]) for k in range(len(joints))])
        fb = prm.kp * (q_ref - d.qpos[jq]) + prm.kd * (v_ref - d.qvel[jv])
        fb_max = max(fb_max, float(np.abs(fb).max()))
        d.ctrl[act] = u_ff + fb
        mujoco.mj_step(m, d)
        ts.append(d.time)
        plan.append([np.interp(d.time, t_ref, walk["q_full"][:, i]) for i in ia])
        sim.append(d.qpos[jq].copy())
        qpos.append(d.qpos.copy())
        ypr = Rotation.from_quat(d.qpos[qa + 3 : qa + 7], scalar_first=True).as_euler("ZYX")
        ref_tilt = [np.interp(d.time, t_ref, walk["q_full"][:, i]) for i in (4, 5)]
        tilt = max(tilt, float(np.abs(ypr[1:] - ref_tilt).max()))
        fell = fell or d.qpos[qa + 2] < 0.5 * np.interp(d.time, t_ref, z_ref)
    planned, simulated = np.array(plan), np.array(sim)
    err = simulated - planned
    return WholeBodyReplay(
        t=np.array(ts), joints=joints, planned=planned, simulated=simulated, max_error_rad=float(np.abs(err).max()),
        rms_error_rad=float(np.sqrt(np.mean(err**2))), first_step_max_error_rad=float(np.abs(err[np.array(ts) <= result.step_time_s + 1e-9]).max()), max_pelvis_tilt_error_rad=tilt, fell=bool(fell), max_feedback_torque_nm=fb_max,
        qpos=np.array(qpos), model=m,
    )
