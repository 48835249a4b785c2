"""Task coordinates: finite-difference Jacobians, the fused stack, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot
from bipedlab.posture import ComTask, Configuration, FrameTask, stack
from bipedlab.posture.tasks import StackedTask


@pytest.fixture(scope="module")
def proto_conf(prototype17):
    model = build_model(prototype17)
    legs = [j for side in ("left", "right") for j in prototype17.legs[side]]
    return Configuration(model, legs)


@pytest.fixture(scope="module")
def scara_conf():
    return Configuration(build_model(get_robot("scara4")), ("q1", "q2", "hip", "q4"))


def _fd(conf, task, q0, h=1e-6):
    out = np.zeros((task.dim, conf.n))
    for i in range(conf.n):
        dq = np.zeros(conf.n)
        dq[i] = h
        conf.update_joints(q0 + dq)
        a = task.compute_position(conf)
        conf.update_joints(q0 - dq)
        out[:, i] = (a - task.compute_position(conf)) / (2 * h)
    conf.update_joints(q0)
    return out


PROTO_TASKS = [
    ComTask(),
    ComTask("xy", relative_to="l_foot"),
    ComTask(relative_to="l_foot"),
    FrameTask("r_foot", relative_to="l_foot"),
    FrameTask("r_foot", ("z", "x")),
    FrameTask("torso", "y", relative_to="r_foot"),
]


@pytest.mark.parametrize("task", PROTO_TASKS, ids=repr)
def test_jacobian_matches_finite_differences_prototype17(proto_conf, task):
    rng = np.random.default_rng(3)
    for _ in range(3):
        q0 = proto_conf.joint_positions() * 0 + rng.uniform(-0.3, 0.3, proto_conf.n)
        proto_conf.update_joints(q0)
        np.testing.assert_allclose(task.compute_jacobian(proto_conf), _fd(proto_conf, task, q0), atol=1e-7)


@pytest.mark.parametrize("task", [FrameTask("r_foot", "xy"), FrameTask("hip_point", "xy"), ComTask("xy")], ids=repr)
def test_jacobian_matches_finite_differences_scara(scara_conf, task):
    q0 = np.array([1.8, -0.3, -3.0, 0.2])
    scara_conf.update_joints(q0)
    np.testing.assert_allclose(task.compute_jacobian(scara_conf), _fd(scara_conf, task, q0), atol=1e-7)


def test_relative_position_is_independent_of_the_base_pose(proto_conf):
    task = ComTask(relative_to="l_foot")
    q = proto_conf.q.copy()
    proto_conf.update(q)
    x0 = task.compute_position(proto_conf)
    q2 = q.copy()
    q2[:3] += (0.3, -0.2, 0.1)
    q2[3:7] = (0.1, 0.2, 0.0, np.sqrt(1 - 0.05))
    proto_conf.update(q2)
    np.testing.assert_allclose(task.compute_position(proto_conf), x0, atol=1e-12)
    proto_conf.update(q)


@pytest.mark.parametrize(
    "tasks",
    [
        [ComTask(relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")],
        [ComTask("xy", relative_to="l_foot"), FrameTask("r_foot", "xz", relative_to="l_foot")],
        [FrameTask("r_foot", "y"), ComTask("z")],
        [FrameTask("torso", relative_to="r_foot"), ComTask(relative_to="r_foot"), FrameTask("l_foot", "yz", relative_to="r_foot")],
        [ComTask(relative_to="l_foot"), FrameTask("r_foot")],  # mixed references: generic path
    ],
    ids=str,
)
def test_fused_stack_agrees_with_task_by_task(proto_conf, tasks):
    """The fused path (joint Jacobians at the world origin, support masks) against the per-task reference,
    with the floating base moved away from the origin and rotated."""
    rng = np.random.default_rng(0)
    q = proto_conf.q.copy()
    q[:3] = (1.5, -0.7, 0.4)
    q[3:7] = np.array([0.1, -0.2, 0.3, 0.9]) / np.linalg.norm([0.1, -0.2, 0.3, 0.9])
    proto_conf.update(q)
    proto_conf.update_joints(rng.uniform(-0.3, 0.3, proto_conf.n))
    fused = StackedTask(proto_conf, tasks)
    x, jac = fused.compute()
    xs, js = stack(proto_conf, tasks)
    np.testing.assert_allclose(x, xs, atol=1e-14)
    np.testing.assert_allclose(jac, js, atol=1e-14)
    assert jac.shape == (fused.dim, 12)
    proto_conf.update(proto_conf.robot.nominal_q())


def test_unknown_direction_is_named():
    with pytest.raises(ConfigError, match="unknown direction 'w'.*x, y, z"):
        FrameTask("r_foot", "xw")


def test_repeated_or_empty_directions():
    with pytest.raises(ConfigError, match="non-empty subset"):
        ComTask(("x", "x"))
    with pytest.raises(ConfigError, match="non-empty subset"):
        ComTask(())


def test_unknown_frame_is_named_with_the_choices(proto_conf):
    with pytest.raises(ConfigError, match="no frame 'nose'.*frames: .*l_foot"):
        StackedTask(proto_conf, [FrameTask("nose")])
    with pytest.raises(ConfigError, match="no frame 'moon'"):
        StackedTask(proto_conf, [ComTask(relative_to="moon")])


def test_unknown_joint_is_named(prototype17):
    with pytest.raises(ConfigError, match=r"unknown joint\(s\) \['l_wing'\]"):
        Configuration(build_model(prototype17), ["l_hip_yaw", "l_wing"])


def test_target_shape_is_checked(scara_conf):
    with pytest.raises(ConfigError, match=r"shape \(2,\)"):
        FrameTask("r_foot", "xy").compute_error(scara_conf, np.zeros(3))


ORIENT_TASKS = [
    "OrientationTask('torso')",
    "OrientationTask('torso', 'xy', relative_to='l_foot')",
    "OrientationTask('r_foot', relative_to='l_foot')",
    "OrientationTask('l_foot', 'z')",
]


@pytest.mark.parametrize("expr", ORIENT_TASKS)
def test_orientation_jacobian_matches_finite_differences(proto_conf, expr):
    from bipedlab.posture import OrientationTask  # noqa: F401

    task = eval(expr)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q0 = rng.uniform(-0.4, 0.4, proto_conf.n)
        proto_conf.update_joints(q0)
        np.testing.assert_allclose(task.compute_jacobian(proto_conf), _fd(proto_conf, task, q0), atol=1e-7)


def test_orientation_tasks_stack_with_point_tasks(proto_conf):
    from bipedlab.posture import OrientationTask

    tasks = [ComTask("xy", relative_to="l_foot"), OrientationTask("torso", relative_to="l_foot")]
    proto_conf.update_joints(np.random.default_rng(1).uniform(-0.3, 0.3, 12))
    x, jac = StackedTask(proto_conf, tasks).compute()
    xs, js = stack(proto_conf, tasks)
    np.testing.assert_allclose(x, xs)
    np.testing.assert_allclose(jac, js)
    assert jac.shape == (5, 12)
    with pytest.raises(ConfigError, match="unknown direction"):
        OrientationTask("torso", "q")
    with pytest.raises(ConfigError, match="no frame 'halo'"):
        StackedTask(proto_conf, [OrientationTask("halo")])
