"""Fixtures of the balance tests: theta's Pinocchio model, plant and state map, built once."""

from __future__ import annotations

import numpy as np
import pytest

import pinocchio as pin

from bipedlab.dynamics import build_model
from bipedlab.sim.plant import build_plant
from bipedlab.sim.state_map import StateMap


@pytest.fixture(scope="session")
def theta_robot(theta):
    return build_model(theta)


@pytest.fixture(scope="session")
def theta_plant(theta):
    return build_plant(theta)


@pytest.fixture(scope="session")
def theta_map(theta_plant, theta_robot):
    return StateMap(theta_plant, theta_robot)


def _link_sums(robot, q, v, a, *, exclude_joint=None):
    """Literal (2.6) ingredients summed over the bodies: S_F = sum(F_I + F_G) [N] and
    S_M = sum(p_i x (F_I + F_G) + M_I) [N m] about the world origin. ``exclude_joint``
    keeps only the weight of that joint's body (the FRI's motionless foot)."""
    import pinocchio as pin

    model, data = robot.model, robot.data()
    pin.forwardKinematics(model, data, q, v, a)
    g = np.array(model.gravity.linear)
    s_f, s_m = np.zeros(3), np.zeros(3)
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        R, c_loc = data.oMi[i].rotation, inertia.lever
        c = data.oMi[i].act(c_loc)
        w, alpha = data.v[i].angular, data.a[i].angular
        v_c = data.v[i].linear + np.cross(w, c_loc)
        acc_c = data.a[i].linear + np.cross(alpha, c_loc) + np.cross(w, v_c)
        I_w = R @ inertia.inertia @ R.T
        w_w, alpha_w = R @ w, R @ alpha
        f_i = -inertia.mass * (R @ acc_c)
        m_i = -(I_w @ alpha_w + np.cross(w_w, I_w @ w_w))
        if i == exclude_joint:
            f_i, m_i = np.zeros(3), np.zeros(3)
        f = f_i + inertia.mass * g
        s_f += f
        s_m += np.cross(c, f) + m_i
    return s_f, s_m


def _zmp_26(s_f, s_m, h=0.0):
    """Solve (2.6) for the point (px, py, h): horizontal part of S_M - p x S_F = 0."""
    py = (s_m[0] + h * s_f[1]) / s_f[2]
    px = (h * s_f[0] - s_m[1]) / s_f[2]
    return np.array([px, py, h])


@pytest.fixture(scope="session")
def link_sums():
    return _link_sums


@pytest.fixture(scope="session")
def zmp_26():
    return _zmp_26


class JointHold:
    """Joint PD holding theta's pose in a MuJoCo data, the knee clutch resting on its stop.

    Legs: kp 3000 N m/rad, kd 60 N m s/rad; arms and head: 200, 4 (light links: a
    higher kd with the explicit PD is unstable at dt = 1 ms).
    """

    def __init__(self, spec, plant, data):
        for side in "lr":  # loaded knee: the gap sits at its upper stop, the shank angle (drive + gap) is kept
            upper = spec.joint(f"{side}_knee_gap").upper
            ki, gi = plant.joint_qpos_index[f"{side}_knee"], plant.joint_qpos_index[f"{side}_knee_gap"]
            shank = data.qpos[ki] + data.qpos[gi]
            data.qpos[gi], data.qpos[ki] = upper, shank - upper
        self.names = [j.name for j in spec.moving_joints() if j.actuated]
        legs = {j for side in spec.legs for j in spec.legs[side]}
        self.qi = np.array([plant.joint_qpos_index[n] for n in self.names])
        self.vi = np.array([plant.joint_dof_index[n] for n in self.names])
        self.ai = np.array([plant.actuator_index[n] for n in self.names])
        self.kp = np.array([3000.0 if n in legs else 200.0 for n in self.names])
        self.kd = np.array([60.0 if n in legs else 4.0 for n in self.names])
        self.q0 = data.qpos[self.qi].copy()

    def apply(self, data, qref=None):
        qref = self.q0 if qref is None else qref
        data.ctrl[self.ai] = self.kp * (qref - data.qpos[self.qi]) - self.kd * data.qvel[self.vi]


@pytest.fixture(scope="session")
def joint_hold():
    return JointHold


def _leg_ik(robot, q, targets, joints, iters=30):
    """Joint angles of ``joints`` that put each foot frame at its target pose (base fixed)."""
    model, data = robot.model, robot.data()
    idx = [robot.joint_v_index[j] for j in joints]
    qidx = [robot.joint_q_index[j] for j in joints]
    q = q.copy()
    for _ in range(iters):
        pin.framesForwardKinematics(model, data, q)
        err, jac = [], []
        for name, target in targets.items():
            fid = robot.frame_id(name)
            err.append(pin.log6(data.oMf[fid].actInv(target)).vector)
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            jac.append(J[:, idx])
        e, J = np.concatenate(err), np.vstack(jac)
        if np.linalg.norm(e) < 1e-12:
            break
        q[qidx] += np.linalg.lstsq(J, e, rcond=None)[0]
    return q[qidx]


@pytest.fixture(scope="session")
def leg_ik():
    return _leg_ik
