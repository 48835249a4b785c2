"""A user's file and the spec read from it describe the same robot.

The consistency test compares the spec's own two exports; this compares the
spec with the *user's* file as Pinocchio (URDF) and MuJoCo (MJCF) read it
directly: joint-space mass matrix and frame placements at random
configurations, to 1e-9. The files have what the bundled examples lack:
rotated joint frames, oblique axes, inertial frames with rpy, a continuous
joint, a massive link on a rotated fixed joint, a massless dummy root and
sensor frames on fixed joints.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.models import load_robot
from bipedlab.models.mjcf import to_mjcf
from bipedlab.sim.plant import build_plant

from .oblique_robot import oblique_robot

TOL = 1e-9


def _v(a) -> str:
    return " ".join(repr(float(x)) for x in a)


def _full_inertia(rng):
    R = pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, size=3))
    dx, dy, dz = rng.uniform(0.05, 0.3, size=3)  # principal moments of a box: physically consistent
    return R @ np.diag([dy**2 + dz**2, dx**2 + dz**2, dx**2 + dy**2]) / 12.0 @ R.T


def _user_urdf(seed: int = 5) -> str:
    """A 2-leg, 7-link URDF with every feature the importer must carry over."""
    rng = np.random.default_rng(seed)
    links, joints = ['<link name="base_link"/>'], []
    joints.append('<joint name="base_fix" type="fixed"><parent link="base_link"/><child link="pelvis"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>')
    bodies = ["pelvis", "l_thigh", "l_shank", "l_foot_link", "r_thigh", "r_shank", "r_plate", "r_foot_link"]
    for n in bodies:
        I = _full_inertia(rng)
        links.append(
            f'<link name="{n}"><inertial><origin xyz="{_v(rng.uniform(-0.05, 0.05, 3))}" rpy="{_v(rng.uniform(-1, 1, 3))}"/>'
            f'<mass value="{rng.uniform(0.5, 3):.6f}"/><inertia ixx="{I[0, 0]:.17g}" iyy="{I[1, 1]:.17g}" izz="{I[2, 2]:.17g}" '
            f'ixy="{I[0, 1]:.17g}" ixz="{I[0, 2]:.17g}" iyz="{I[1, 2]:.17g}"/></inertial>'
            f'<visual><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><geometry><box size="0.05 0.05 0.2"/></geometry></visual></link>'
        )
    chain = [
        ("l_hip", "revolute", "pelvis", "l_thigh"), ("l_knee", "continuous", "l_thigh", "l_shank"), ("l_ankle", "revolute", "l_shank", "l_foot_link"),
        ("r_hip", "revolute", "pelvis", "r_thigh"), ("r_knee", "revolute", "r_thigh", "r_shank"),
        ("r_plate_fix", "fixed", "r_shank", "r_plate"), ("r_ankle", "revolute", "r_plate", "r_foot_link"),
    ]
    for name, jtype, parent, child in chain:
        axis = rng.normal(size=3)
        extra = "" if jtype == "fixed" else f'<axis xyz="{_v(axis / np.linalg.norm(axis))}"/>'
        if jtype == "revolute":
            extra += '<limit lower="-1.5" upper="1.5" effort="50" velocity="8"/>'
        joints.append(
            f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_v(rng.uniform(-0.2, 0.2, 3))}" rpy="{_v(rng.uniform(-np.pi, np.pi, 3))}"/>{extra}</joint>'
        )
    for side, parent in (("l", "l_foot_link"), ("r", "r_foot_link")):  # massless sole frames on fixed joints
        links.append(f'<link name="{side}_sole"/>')
        joints.append(f'<joint name="{side}_sole_fix" type="fixed"><parent link="{parent}"/><child link="{side}_sole"/>'
                      f'<origin xyz="{_v(rng.uniform(-0.05, 0.05, 3))}" rpy="{_v(rng.uniform(-0.5, 0.5, 3))}"/></joint>')
    links.append('<link name="imu_link"/>')
    joints.append('<joint name="imu_fix" type="fixed"><parent link="pelvis"/><child link="imu_link"/><origin xyz="0.02 0 0.1" rpy="0.3 -0.4 0.5"/></joint>')
    return '<?xml version="1.0"?>\n<robot name="user_bot">' + "".join(links + joints) + "</robot>\n"


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


def test_urdf_import_matches_pinocchio_reading_the_file(tmp_path):
    path = tmp_path / "user_bot.urdf"
    path.write_text(_user_urdf())
    direct = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    ddata = direct.createData()
    robot = build_model(load_robot(path))
    rdata = robot.data()
    assert robot.spec.mass == pytest.approx(sum(i.mass for i in direct.inertias), rel=1e-12)
    names = [direct.names[j] for j in range(2, direct.njoints)]
    di = [direct.idx_vs[direct.getJointId(n)] for n in names]
    ri = [robot.joint_v_index[n] for n in names]
    rng = np.random.default_rng(0)
    frames = ["l_sole", "r_sole", "imu_link"]
    for _ in range(20):
        qd = pin.randomConfiguration(direct, -np.ones(direct.nq), np.ones(direct.nq))
        qd[3:7] /= np.linalg.norm(qd[3:7])
        qr = pin.neutral(robot.model)
        qr[:7] = qd[:7]
        for n in names:  # a continuous joint is (cos, sin) in Pinocchio's direct reading
            jd = direct.getJointId(n)
            a = rng.uniform(-1.5, 1.5)
            if direct.nqs[jd] == 2:
                qd[direct.idx_qs[jd]: direct.idx_qs[jd] + 2] = (np.cos(a), np.sin(a))
            else:
                qd[direct.idx_qs[jd]] = a
            qr[robot.joint_q_index[n]] = a
        Md, Mr = _sym(pin.crba(direct, ddata, qd)), _sym(pin.crba(robot.model, rdata, qr))
        idx_d, idx_r = list(range(6)) + di, list(range(6)) + ri
        np.testing.assert_allclose(Mr[np.ix_(idx_r, idx_r)], Md[np.ix_(idx_d, idx_d)], rtol=0, atol=TOL * np.abs(Md).max())
        pin.framesForwardKinematics(direct, ddata, qd)
        pin.framesForwardKinematics(robot.model, rdata, qr)
        for f in frames:
            np.testing.assert_allclose(rdata.oMf[robot.frame_id(f)].translation, ddata.oMf[direct.getFrameId(f)].translation, atol=TOL)
        np.testing.assert_allclose(rdata.oMf[robot.frame_id("imu_link")].rotation, ddata.oMf[direct.getFrameId("imu_link")].rotation, atol=TOL)
        np.testing.assert_allclose(pin.centerOfMass(robot.model, rdata, qr), pin.centerOfMass(direct, ddata, qd), atol=TOL)


def test_rotated_sole_frame_keeps_its_orientation(tmp_path):
    path = tmp_path / "user_bot.urdf"
    path.write_text(_user_urdf())
    direct = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    ddata = direct.createData()
    robot = build_model(load_robot(path))
    rdata = robot.data()
    pin.framesForwardKinematics(direct, ddata, pin.neutral(direct))
    pin.framesForwardKinematics(robot.model, rdata, pin.neutral(robot.model))
    for f in ("l_sole", "r_sole"):
        np.testing.assert_allclose(rdata.oMf[robot.frame_id(f)].rotation, ddata.oMf[direct.getFrameId(f)].rotation, atol=TOL)


def test_mjcf_import_matches_mujoco_reading_the_file(tmp_path):
    """An MJCF with rotated bodies, oblique axes and full inertias (written from the synthetic robot)."""
    path = tmp_path / "oblique.xml"
    path.write_text(to_mjcf(oblique_robot()))
    direct = mujoco.MjModel.from_xml_path(str(path))
    dd = mujoco.MjData(direct)
    plant = build_plant(load_robot(path))
    pd = plant.make_data()
    names = [direct.joint(j).name for j in range(1, direct.njnt)]
    dq = [int(direct.jnt_qposadr[direct.joint(n).id]) for n in names]
    dv = [int(direct.jnt_dofadr[direct.joint(n).id]) for n in names]
    pq = [plant.joint_qpos_index[n] for n in names]
    pv = [plant.joint_dof_index[n] for n in names]
    rng = np.random.default_rng(1)
    for _ in range(20):
        dd.qpos[:7] = np.r_[rng.normal(size=3), rng.normal(size=4)]
        dd.qpos[3:7] /= np.linalg.norm(dd.qpos[3:7])
        for i in dq:
            dd.qpos[i] = rng.uniform(-0.3, 0.3)
        pd.qpos[:7] = dd.qpos[:7]
        pd.qpos[pq] = dd.qpos[dq]
        mujoco.mj_forward(direct, dd)
        mujoco.mj_forward(plant.model, pd)
        Md, Mp = np.zeros((direct.nv, direct.nv)), np.zeros((plant.model.nv, plant.model.nv))
        mujoco.mj_fullM(direct, dd, Md)
        mujoco.mj_fullM(plant.model, pd, Mp)
        idx_d, idx_p = list(range(6)) + dv, list(range(6)) + pv
        np.testing.assert_allclose(Mp[np.ix_(idx_p, idx_p)], Md[np.ix_(idx_d, idx_d)], rtol=0, atol=TOL * np.abs(Md).max())
        for s in ("tool", "on_fixed", "l_foot", "r_foot"):
            np.testing.assert_allclose(pd.site(s).xpos, dd.site(s).xpos, atol=TOL)
            np.testing.assert_allclose(pd.site(s).xmat, dd.site(s).xmat, atol=TOL)
        np.testing.assert_allclose(pd.subtree_com[0], dd.subtree_com[0], atol=TOL)
