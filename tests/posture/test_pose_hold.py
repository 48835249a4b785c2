"""PoseHold: Jacobi Compensation that holds a double-support pose (CoM to the soles' centre, foot and trunk held)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot
from bipedlab.posture import ComTask, Configuration, FrameTask, OrientationTask
from bipedlab.posture.biped import biped_legs
from bipedlab.posture.pose_hold import PoseHold, PoseHoldParams, foot_loaded


@pytest.fixture(scope="module")
def robot():
    spec = get_robot("prototype17")
    return build_model(spec), biped_legs(spec), spec.trunk


def _hold(robot, **params):
    model, legs, trunk = robot
    conf = Configuration(model, legs.joints)
    return conf, legs, trunk, PoseHold(conf, legs.support, legs.swing, trunk, PoseHoldParams(**params))


def test_kinematic_hold_moves_the_com_to_the_soles_centre_and_keeps_foot_and_trunk(robot):
    conf, legs, trunk, hold = _hold(robot, shift_s=0.5, gain_p=2.0, gain_d=0.0)
    q_plan = conf.q.copy()
    q_t = conf.joint_positions()
    com_task, foot_task = ComTask("xy", relative_to=legs.support), FrameTask(legs.swing, relative_to=legs.support)
    trunk_task = OrientationTask(trunk, ("x", "y"), relative_to=legs.support)
    foot0, trunk0 = foot_task.compute_position(conf), trunk_task.compute_position(conf)
    centre = 0.5 * foot0[:2]
    assert np.linalg.norm(com_task.compute_position(conf) - centre) > 1e-3  # the nominal pose is not already there
    hold.start(0.0, q_t, np.zeros(conf.n), q_plan)
    q_a = q_t.copy()
    for i in range(1500):  # perfect joint tracking, 6 s at 4 ms
        q_a = hold.step(i * 0.004, q_a, q_t).q_d
    conf.update_joints(q_a)
    np.testing.assert_allclose(com_task.compute_position(conf), centre, atol=2e-4)
    np.testing.assert_allclose(foot_task.compute_position(conf), foot0, atol=2e-4)  # the other foot stays on the ground
    np.testing.assert_allclose(trunk_task.compute_position(conf), trunk0, atol=2e-3)  # the trunk stays as planned


def test_com_target_is_a_smoothstep_from_the_start_to_the_centre(robot):
    conf, legs, trunk, hold = _hold(robot, shift_s=2.0)
    hold.start(1.0, conf.joint_positions(), np.zeros(conf.n), conf.q.copy())
    start, mid, end = hold.com_target(1.0), hold.com_target(2.0), hold.com_target(3.0)
    np.testing.assert_allclose(hold.com_target(0.0), start)  # before the start: the start
    np.testing.assert_allclose(mid, 0.5 * (start + end))
    np.testing.assert_allclose(hold.com_target(50.0), end)
    np.testing.assert_allclose(end, 0.5 * FrameTask(legs.swing, relative_to=legs.support).compute_position(conf)[:2])


def test_start_keeps_the_correction_so_far(robot):
    conf, _, _, hold = _hold(robot)
    q_c = np.full(conf.n, 0.01)
    hold.start(0.0, conf.joint_positions(), q_c, conf.q.copy())
    np.testing.assert_allclose(hold.compensator.q_c, q_c)


def test_bad_params_and_misuse(robot):
    for key, value in (("shift_s", 0.0), ("gain_p", -1.0), ("gain_d", float("nan"))):
        with pytest.raises(ConfigError, match=key):
            PoseHoldParams(**{key: value})
    conf, _, _, hold = _hold(robot)
    with pytest.raises(ConfigError, match="before start"):
        hold.step(0.0, conf.joint_positions(), conf.joint_positions())


def test_foot_loaded_reads_the_sole_force_sign():
    assert foot_loaded(np.array([0, 0, -50.0, 0, 0, 0]), 10.0)  # the foot pushes down on its sole
    assert not foot_loaded(np.array([0, 0, 50.0, 0, 0, 0]), 10.0)
    assert not foot_loaded(np.array([0, 0, -5.0, 0, 0, 0]), 10.0)
