"""Joint PD (4.6) and computed torque (sec. 2.3.5) on the Pinocchio model."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.joints.computed_torque import ComputedTorque, ModelState
from bipedlab.joints.pd_controller import JointPD, JointReference, JointState
from bipedlab.models import get_robot


def test_pd_law():
    pd = JointPD(kp=[100.0, 50.0], kd=[2.0, 1.0], effort_limit=10.0)
    pd.reset(JointReference(q=np.array([0.1, 0.0]), v=np.array([0.0, 1.0])))
    tau = pd.step(0.0, JointState(q=np.array([0.0, 0.0]), v=np.array([0.5, 0.0])))
    assert np.allclose(tau, [100 * 0.1 - 2 * 0.5, 1.0])
    pd.set_reference(JointReference(q=np.array([1.0, 0.0]), v=np.zeros(2)))
    assert pd.step(0.0, JointState(q=np.zeros(2), v=np.zeros(2)))[0] == 10.0


def test_pd_bad_gains_and_no_reference():
    with pytest.raises(ConfigError, match="kp must be finite and > 0; got 0.0"):
        JointPD(kp=[0.0], kd=[1.0])
    with pytest.raises(ConfigError, match="kp has shape"):
        JointPD(kp=[1.0, 2.0], kd=[1.0])
    with pytest.raises(ConfigError, match="before a reference"):
        JointPD(kp=[1.0], kd=[1.0]).step(0.0, JointState(q=np.zeros(1), v=np.zeros(1)))


def test_computed_torque_linearizes_an_exact_model():
    robot = build_model(get_robot("scara4"))
    joints = tuple(robot.joint_v_index)
    rng = np.random.default_rng(3)
    n = robot.model.nv
    kp, kd = np.full(n, 400.0), np.full(n, 40.0)
    ct = ComputedTorque(robot, joints, kp, kd)
    for _ in range(5):
        q, v = pin.randomConfiguration(robot.model), rng.normal(size=n)
        ref = JointReference(q=q + rng.normal(scale=0.1, size=n), v=rng.normal(size=n), a=rng.normal(size=n))
        ct.set_reference(ref)
        tau = ct.step(0.0, ModelState(q=q, v=v))
        a = pin.aba(robot.model, robot.data(), q, v, tau)
        assert np.allclose(a, ref.a + kd * (ref.v - v) + kp * (ref.q - q), atol=1e-8)


def test_computed_torque_unknown_joint():
    robot = build_model(get_robot("scara4"))
    with pytest.raises(ConfigError, match="has no joint\\(s\\) nope"):
        ComputedTorque(robot, ("nope",), [1.0], [1.0])
