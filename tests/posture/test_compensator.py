"""JacobiCompensator: convergence, sign convention, singularities, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot
from bipedlab.posture import CompensationParams, ComTask, Configuration, FrameTask, InverseKind, JacobiCompensator, NakamuraDamping, Status

JOINTS = ("q1", "q2", "hip", "q4")


@pytest.fixture(scope="module")
def scara():
    return build_model(get_robot("scara4"))


def _kinematic_loop(comp, q_t, targets, ticks):
    """Perfect joint tracking: q_a = q_d of the previous tick."""
    q_a = q_t.copy()
    for i in range(ticks):
        cmd = comp.step(i * comp.params.ctrl_dt, q_a, q_t, targets)
        q_a = cmd.q_d
    return cmd


@pytest.mark.parametrize("inverse", list(InverseKind))
def test_converges_to_the_target_with_e_equal_xd_minus_xa(scara, inverse):
    conf = Configuration(scara, JOINTS)
    q_t = conf.joint_positions()
    tasks = [FrameTask("r_foot", "xy"), FrameTask("hip_point", "xy")]
    x0 = np.concatenate([t.compute_position(conf) for t in tasks])
    target = [x0[:2], x0[2:] + (0.2, 0.0)]
    comp = JacobiCompensator(conf, tasks, CompensationParams(gain_p=5.0, inverse=inverse, k=1e-6))
    cmd = _kinematic_loop(comp, q_t, target, 1000)  # 4 s, time constant 0.2 s
    assert np.linalg.norm(cmd.error) < 1e-5
    # the error decays like exp(-Γ_P t): after one time constant about 1/e is left
    comp.reset()
    cmd = _kinematic_loop(comp, q_t, target, 50)
    assert np.linalg.norm(cmd.error) == pytest.approx(0.2 * np.exp(-1.0), rel=0.05)


def test_reset_forgets_the_correction(scara):
    conf = Configuration(scara, JOINTS)
    comp = JacobiCompensator(conf, [FrameTask("r_foot", "xy")])
    q = conf.joint_positions()
    comp.step(0.0, q, q, [np.zeros(2)])
    assert np.any(comp.q_c != 0)
    comp.reset()
    assert np.all(comp.q_c == 0)


def _straight(scara):
    conf = Configuration(scara, JOINTS)
    conf.update_joints(np.zeros(4))  # fully stretched: no joint moves the tip along x
    return conf


def test_exact_singularity_with_k0_gives_bounded_velocities_and_warns_once(scara):
    conf = _straight(scara)
    vmax = 2.0
    comp = JacobiCompensator(conf, [FrameTask("r_foot", "xy")], CompensationParams(inverse=InverseKind.PSEUDO, gain_p=50.0, velocity_limit=vmax))
    q = np.zeros(4)
    target = [np.array([3.0, 1.0])]
    with pytest.warns(RuntimeWarning, match="singular task Jacobian"):
        cmd = comp.step(0.0, q, q, target)
    assert cmd.status is Status.SINGULAR
    assert np.all(np.isfinite(cmd.qdot_c)) and np.all(np.abs(cmd.qdot_c) <= vmax + 1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for i in range(5):
            cmd = comp.step(0.004 * (i + 1), q, q, target)
            assert np.all(np.isfinite(cmd.qdot_c)) and np.all(np.abs(cmd.qdot_c) <= vmax + 1e-12)


def test_near_singularity_with_k0_is_clipped_to_the_limits(scara):
    conf = Configuration(scara, JOINTS)
    comp = JacobiCompensator(conf, [FrameTask("r_foot", "xy")], CompensationParams(inverse=InverseKind.PSEUDO, gain_p=5.0, velocity_limit=1.0))
    q = np.array([0.0, 1e-4, 0.0, 0.0])  # slightly bent: J J^T invertible but nearly singular
    with pytest.warns(RuntimeWarning, match="near-singular"):
        cmd = comp.step(0.0, q, q, [np.array([4.0, 0.5])])
    assert cmd.status is Status.LIMITED
    assert np.max(np.abs(cmd.qdot_c)) == pytest.approx(1.0)


def test_sr_inverse_at_the_singularity_needs_no_fallback(scara):
    conf = _straight(scara)
    comp = JacobiCompensator(conf, [FrameTask("r_foot", "xy")], CompensationParams(k=1e-2, gain_p=1.0, velocity_limit=100.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cmd = comp.step(0.0, np.zeros(4), np.zeros(4), [np.array([3.9, 0.1])])
    assert cmd.status is Status.OK


def test_adaptive_weight_is_used(scara):
    conf = _straight(scara)
    params = CompensationParams(adaptive=NakamuraDamping(k0=1e-2, w0=1.0), gain_p=1.0, velocity_limit=100.0)
    cmd = JacobiCompensator(conf, [FrameTask("r_foot", "xy")], params).step(0.0, np.zeros(4), np.zeros(4), [np.array([3.9, 0.1])])
    assert cmd.status is Status.OK and np.all(np.isfinite(cmd.qdot_c))


@pytest.mark.parametrize(
    "kw,match",
    [
        ({"gain_p": -1.0}, "gain_p must be finite and >= 0"),
        ({"gain_p": float("nan")}, "gain_p must be finite"),
        ({"gain_d": float("inf")}, "gain_d must be finite"),
        ({"k": -1e-4}, "weight k must be finite and >= 0"),
        ({"velocity_limit": 0.0}, "velocity_limit must be finite and > 0"),
        ({"ctrl_dt": 0.0}, "ctrl_dt must be > 0"),
        ({"inverse": "sr"}, "must be an InverseKind"),
    ],
)
def test_bad_params_are_named(kw, match):
    with pytest.raises(ConfigError, match=match):
        CompensationParams(**kw)


def test_gain_vector_length_and_targets_are_checked(scara):
    conf = Configuration(scara, JOINTS)
    with pytest.raises(ConfigError, match="gain_p has 3 entries, expected 1 or 2"):
        JacobiCompensator(conf, [FrameTask("r_foot", "xy")], CompensationParams(gain_p=(1.0, 2.0, 3.0)))
    with pytest.raises(ConfigError, match="task rows exceed"):
        JacobiCompensator(conf, [FrameTask("r_foot"), FrameTask("hip_point", "xy")])
    comp = JacobiCompensator(conf, [FrameTask("r_foot", "xy")])
    with pytest.raises(ConfigError, match="1 tasks but 2 targets"):
        comp.step(0.0, np.zeros(4), np.zeros(4), [np.zeros(2), np.zeros(2)])


def test_compensates_the_com_of_prototype17_relative_to_the_foot(prototype17):
    model = build_model(prototype17)
    legs = [j for side in ("left", "right") for j in prototype17.legs[side]]
    conf = Configuration(model, legs)
    tasks = [ComTask(relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")]
    q_t = conf.joint_positions()
    x0 = np.concatenate([t.compute_position(conf) for t in tasks])
    target = [x0[:3] + (0.0, 0.02, 0.0), x0[3:]]
    cmd = _kinematic_loop(JacobiCompensator(conf, tasks, CompensationParams(gain_p=10.0)), q_t, target, 500)
    assert np.linalg.norm(cmd.error) < 1e-4


@pytest.mark.parametrize("gains", [5.0, (1.0, 2.0, 0.0, 0.5, 0.0, 3.0)])
def test_rotation_free_path_equals_the_plain_inverse(prototype17, gains):
    model = build_model(prototype17)
    legs = [j for side in ("left", "right") for j in prototype17.legs[side]]
    tasks = [ComTask(relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")]
    rng = np.random.default_rng(5)
    q_a = rng.uniform(-0.4, 0.4, 12)  # the support foot is rotated in the world
    target = np.full(6, 0.01)
    out = []
    for fast in (True, False):
        comp = JacobiCompensator(Configuration(model, legs), tasks, CompensationParams(gain_p=gains, gain_d=0.1, k=1e-4, velocity_limit=1e3))
        assert comp._rotation_free
        comp._rotation_free = fast
        cmds = [comp.step(0.004 * i, q_a + 0.001 * i, q_a, target) for i in range(3)]
        out.append(np.array([c.qdot_c for c in cmds]))
    np.testing.assert_allclose(out[0], out[1], atol=1e-12)


def test_keeps_the_torso_upright_while_moving_the_com(prototype17):
    from bipedlab.posture import OrientationTask

    model = build_model(prototype17)
    legs = [j for side in ("left", "right") for j in prototype17.legs[side]]
    conf = Configuration(model, legs)
    tasks = [ComTask("xy", relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot"), OrientationTask("torso", relative_to="l_foot")]
    q_t = conf.joint_positions()
    x0 = np.concatenate([t.compute_position(conf) for t in tasks])
    target = x0 + np.concatenate([[0.0, 0.015], np.zeros(3), np.zeros(3)])
    comp = JacobiCompensator(conf, tasks, CompensationParams(gain_p=10.0, k=1e-8))
    cmd = _kinematic_loop(comp, q_t, target, 500)
    assert np.linalg.norm(cmd.error) < 1e-5
