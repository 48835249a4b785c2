"""URDF (Pinocchio) and MJCF (MuJoCo) views of every robot describe the same robot.

Run over the built-in robots and over a user's robot read from a URDF and an MJCF file.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.models import RootType
from bipedlab.sim.plant import build_plant
from bipedlab.sim.state_map import StateMap

RTOL = 1e-8


def _rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / max(np.linalg.norm(b), 1e-12)


def _random_qpos(plant, spec, rng):
    qpos = plant.make_data().qpos.copy()
    for j in spec.moving_joints():
        qpos[plant.joint_qpos_index[j.name]] = rng.uniform(max(j.lower, -np.pi), min(j.upper, np.pi))  # unlimited joints: one turn
    if spec.root is RootType.FLOATING:
        qpos[0:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        qpos[3:7] = quat / np.linalg.norm(quat)
    elif spec.root is RootType.PLANAR:
        for name in ("root_x", "root_z", "root_pitch"):
            qpos[plant.joint_qpos_index[name]] = rng.uniform(-1, 1)
    return qpos


@pytest.fixture(scope="module")
def pair(spec_any):
    plant = build_plant(spec_any)
    robot = build_model(spec_any)
    return spec_any, plant, robot, StateMap(plant, robot)


def test_total_mass(pair):
    spec, plant, robot, _ = pair
    mj_mass = float(np.sum(plant.model.body_mass))
    pin_mass = float(sum(inert.mass for inert in robot.model.inertias))
    assert mj_mass == pytest.approx(spec.mass, rel=RTOL)
    assert pin_mass == pytest.approx(spec.mass, rel=RTOL)


def test_com_mass_matrix_and_foot_jacobians_at_random_configurations(pair):
    spec, plant, robot, smap = pair
    rng = np.random.default_rng(7)
    data = mujoco.MjData(plant.model)
    pdata = robot.data()
    worst = {"com": 0.0, "M": 0.0, "J": 0.0}
    frames = [f.name for f in spec.feet] + [f.name for f in spec.frames]
    for _ in range(20):
        data.qpos[:] = _random_qpos(plant, spec, rng)
        mujoco.mj_forward(plant.model, data)
        q = smap.q_from_mujoco(data.qpos)
        T = smap.velocity_transform(data.qpos)
        # CoM (2.1)
        com_pin = pin.centerOfMass(robot.model, pdata, q)
        worst["com"] = max(worst["com"], _rel(data.subtree_com[0], com_pin))
        # joint-space mass matrix, in MuJoCo's velocity coordinates
        M_mj = np.zeros((plant.model.nv, plant.model.nv))
        mujoco.mj_fullM(plant.model, data, M_mj)
        M_pin = pin.crba(robot.model, pdata, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        worst["M"] = max(worst["M"], _rel(M_mj, T.T @ M_pin @ T))
        # foot (and other) frame Jacobians, world-aligned, at the frame origin
        pin.computeJointJacobians(robot.model, pdata, q)
        pin.updateFramePlacements(robot.model, pdata)
        for name in frames:
            jacp = np.zeros((3, plant.model.nv))
            jacr = np.zeros((3, plant.model.nv))
            mujoco.mj_jacSite(plant.model, data, jacp, jacr, plant.model.site(name).id)
            J = pin.getFrameJacobian(robot.model, pdata, robot.frame_id(name), pin.LOCAL_WORLD_ALIGNED) @ T
            worst["J"] = max(worst["J"], _rel(np.vstack([jacp, jacr]), J))
            np.testing.assert_allclose(data.site(name).xpos, pdata.oMf[robot.frame_id(name)].translation, atol=1e-9)
            # orientation too: the Jacobians above are world-aligned, so they do not see a frame's rotation
            np.testing.assert_allclose(data.site(name).xmat.reshape(3, 3), pdata.oMf[robot.frame_id(name)].rotation, atol=1e-9)
    assert worst["com"] < RTOL, worst
    assert worst["M"] < RTOL, worst
    assert worst["J"] < RTOL, worst


def test_state_map_round_trip(pair):
    spec, plant, robot, smap = pair
    rng = np.random.default_rng(1)
    qpos = _random_qpos(plant, spec, rng)
    qvel = rng.normal(size=plant.model.nv)
    q = smap.q_from_mujoco(qpos)
    v = smap.v_from_mujoco(qpos, qvel)
    np.testing.assert_allclose(smap.qpos_from_pinocchio(q), qpos, atol=1e-12)
    np.testing.assert_allclose(smap.qvel_from_pinocchio(q, v), qvel, atol=1e-12)


def test_numpy_kinematics_match_pinocchio(pair):
    from bipedlab.models.kinematics import link_poses
    from bipedlab.models.summary import nominal_com

    spec, plant, robot, _ = pair
    q = robot.nominal_q()
    np.testing.assert_allclose(nominal_com(spec), robot.com(q), atol=1e-12)
    pdata = robot.data()
    pin.framesForwardKinematics(robot.model, pdata, q)
    for name, T in link_poses(spec).items():
        np.testing.assert_allclose(pdata.oMf[robot.frame_id(name)].homogeneous, T, atol=1e-12)
