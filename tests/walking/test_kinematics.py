"""Whole-body IK and the posture estimate from encoders + flat foot, against MuJoCo's true pose."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.sim.walk_loop import initial_state
from bipedlab.sim.plant import build_plant
from bipedlab.walking import WalkingController, WalkParams
from bipedlab.walking.ik import LegModel
from bipedlab.walking.qp_ik import IkTasks, PoseTarget, QpIk
from bipedlab.walking.posture import FlatFootParams, PostureEstimator, is_flat


@pytest.fixture(scope="module")
def legs(theta):
    return LegModel.build(build_model(theta))


def test_ik_reaches_targets(legs):
    """The walk's IK (QpIk with unit weights and no posture task, as WalkingController sets it up) meets its 18 equations."""
    ik = QpIk(legs, com_weight=1.0, trunk_weight=1.0, posture_weight=0.0, damping=1e-6)
    q0 = legs.q_of([0, 0, 0.86], np.eye(3), np.array([0, 0, -0.3, 0.6, -0.3, 0] * 2))
    ik.reset(q0)
    left, right, com = np.array([0.0, 0.05, 0.0]), np.array([0.2, -0.05, 0.04]), np.array([0.1, 0.01, 0.86])
    ik.solve(IkTasks(feet=(PoseTarget(left, np.eye(3)), PoseTarget(right, np.eye(3))), com=com, trunk_rot=np.eye(3), foot_weights=(1.0, 1.0)), 30)
    d = legs.model.createData()
    pin.framesForwardKinematics(legs.model, d, ik.q)
    assert np.allclose(d.oMf[legs.foot_frames[0]].translation, left, atol=1e-8)
    assert np.allclose(d.oMf[legs.foot_frames[1]].translation, right, atol=1e-8)
    assert np.allclose(pin.centerOfMass(legs.model, d, ik.q), com, atol=1e-8)
    assert np.allclose(d.oMf[legs.foot_frames[1]].rotation, np.eye(3), atol=1e-8)
    assert np.allclose(d.oMi[1].rotation, np.eye(3), atol=1e-8)


def test_posture_estimate_equals_mujoco_pose(theta, legs):
    """Tilted trunk, flat left foot: encoders + footprint give MuJoCo's trunk pose."""
    plant = build_plant(theta)
    robot = build_model(theta)
    names = tuple(theta.joint_names())
    acts = [plant.model.actuator(i).name for i in range(plant.model.nu)]
    ctrl = WalkingController(robot, WalkParams(), joint_names=names, actuator_names=acts)
    data = mujoco.MjData(plant.model)
    initial_state(plant, ctrl, data)
    rng = np.random.default_rng(3)
    for name in ctrl.legs.leg_joints[:6]:
        data.qpos[plant.joint_qpos_index[name]] += rng.uniform(-0.1, 0.1)
    mujoco.mj_kinematics(plant.model, data)
    # re-place the trunk so that the left sole is flat at its footprint again
    site = plant.model.site("l_foot").id
    R_f, p_f = data.site_xmat[site].reshape(3, 3), data.site_xpos[site].copy()
    tb = plant.model.body("torso").id
    R_b, p_b = data.xmat[tb].reshape(3, 3), data.xpos[tb].copy()
    R_new = R_f.T @ R_b
    p_new = np.array([0.0, 0.05, 0.0]) + R_f.T @ (p_b - p_f)
    data.qpos[:3] = p_new
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, R_new.ravel())
    data.qpos[3:7] = q
    mujoco.mj_kinematics(plant.model, data)
    assert np.allclose(data.site_xpos[site], [0.0, 0.05, 0.0], atol=1e-9)
    leg_q = np.array([data.qpos[plant.joint_qpos_index[n]] + (data.qpos[plant.joint_qpos_index[n + "_gap"]] if n + "_gap" in plant.joint_qpos_index else 0.0) for n in ctrl.legs.leg_joints])
    est = PostureEstimator(legs)
    assert est.update(leg_q, 0, np.array([0.0, 0.05]), flat=True)
    assert np.allclose(est.pos, data.xpos[tb], atol=1e-9)
    assert np.allclose(est.rot, data.xmat[tb].reshape(3, 3), atol=1e-9)
    assert not est.update(leg_q, 0, np.array([0.0, 0.05]), flat=False) and not est.valid


def test_flat_foot_condition_limits_the_foot_torques():
    p, half = FlatFootParams(fz_min=40.0, cop_fraction=0.8), (0.11, 0.06)
    assert is_flat(np.array([0.0, 0.0]), 200.0, half, p)
    assert not is_flat(np.array([0.0, 0.0]), 10.0, half, p)
    assert not is_flat(np.array([0.1, 0.0]), 200.0, half, p)
    assert not is_flat(np.array([0.0, 0.055]), 200.0, half, p)
