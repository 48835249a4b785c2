"""Foot rotation indicator: the ground point that would keep the stance foot still."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab import balance
from bipedlab.exceptions import ConfigError


def _foot_joint(robot, foot):
    return robot.model.frames[robot.frame_id(foot)].parentJoint


def test_at_rest_fri_is_zmp_is_gcom(theta_robot):
    q = theta_robot.nominal_q()
    zero = np.zeros(theta_robot.model.nv)
    for foot in ("l_foot", "r_foot"):
        np.testing.assert_allclose(balance.fri(theta_robot, q, zero, zero, foot), balance.gcom(theta_robot, q), atol=1e-12)


def test_fri_is_equation_2_6_without_the_foot_inertia(theta_robot, link_sums, zmp_26):
    rng = np.random.default_rng(11)
    q = theta_robot.nominal_q()  # both soles flat on z = 0
    for _ in range(5):
        v, a = rng.normal(size=theta_robot.model.nv), rng.normal(size=theta_robot.model.nv)
        for foot in ("l_foot", "r_foot"):
            expected = zmp_26(*link_sums(theta_robot, q, v, a, exclude_joint=_foot_joint(theta_robot, foot)))
            got = balance.fri(theta_robot, q, v, a, foot)
            np.testing.assert_allclose(got, expected, atol=1e-10)
        # with the foot moving the FRI is not the ZMP
        assert np.linalg.norm(balance.fri(theta_robot, q, v, a, "l_foot") - balance.zmp(theta_robot, q, v, a)) > 1e-6


def test_fri_equals_zmp_when_only_the_rest_of_the_body_moves(theta_robot):
    """Accelerate only the upper-body joints: the feet stay still, so FRI = ZMP."""
    rng = np.random.default_rng(12)
    q = theta_robot.nominal_q()
    v, a = np.zeros(theta_robot.model.nv), np.zeros(theta_robot.model.nv)
    for name in ("l_shoulder_pitch", "r_elbow", "neck_yaw", "l_shoulder_roll"):
        i = theta_robot.joint_v_index[name]
        v[i], a[i] = rng.normal(), rng.normal()
    np.testing.assert_allclose(balance.fri(theta_robot, q, v, a, "l_foot"), balance.zmp(theta_robot, q, v, a), atol=1e-12)


def test_fri_lies_on_a_tilted_sole_plane_with_zero_tangential_moment(theta_robot):
    rng = np.random.default_rng(13)
    q = theta_robot.q_from_joints({"l_ankle_roll": 0.3, "l_ankle_pitch": -0.4})
    v, a = rng.normal(size=theta_robot.model.nv), rng.normal(size=theta_robot.model.nv)
    p = balance.fri(theta_robot, q, v, a, "l_foot")
    data = theta_robot.data()
    pin.framesForwardKinematics(theta_robot.model, data, q)
    oMf = data.oMf[theta_robot.frame_id("l_foot")]
    n = oMf.rotation[:, 2]
    assert abs(np.dot(p - oMf.translation, n)) < 1e-12
    force, moment = balance.fri_wrench(theta_robot, q, v, a, "l_foot")
    m_p = balance.shift_moment(force, moment, np.zeros(3), p)
    np.testing.assert_allclose(m_p - np.dot(m_p, n) * n, 0.0, atol=1e-9)


def test_unknown_foot(theta_robot):
    zero = np.zeros(theta_robot.model.nv)
    with pytest.raises(ConfigError, match=r"`foot` must be one of \['l_foot', 'r_foot'\] for robot 'theta', got 'l_hand'"):
        balance.fri(theta_robot, theta_robot.nominal_q(), zero, zero, "l_hand")
