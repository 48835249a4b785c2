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


def test_computed_torque_beats_pd_on_a_moving_scara_in_mujoco():
    """Sec. 2.3.5: PD subsumes the coupling and gravity into a disturbance, computed torque cancels them.

    scara4 in MuJoCo at 250 Hz, 1 Hz sinusoids on all joints; the same bandwidth
    (15 rad/s, damping 1) for both: the PD gains are the CT gains times the
    diagonal of the mass matrix. Torques stay within the actuator range.
    """
    import mujoco

    from bipedlab.sim.plant import build_plant

    spec = get_robot("scara4")
    plant, robot = build_plant(spec), build_model(spec)
    joints = tuple(robot.joint_q_index)
    qi = np.array([plant.joint_qpos_index[j] for j in joints])
    vi = np.array([plant.joint_dof_index[j] for j in joints])
    ai = np.array([plant.actuator_index[j] for j in joints])
    wn, amp, w = 15.0, 0.05, 2 * np.pi

    def max_error(kind: str) -> float:
        d = plant.make_data()
        q0 = d.qpos[qi].copy()
        m = np.diag(pin.crba(robot.model, robot.data(), q0))
        ctrl = ComputedTorque(robot, joints, np.full(4, wn**2), np.full(4, 2 * wn)) if kind == "ct" else JointPD(wn**2 * m, 2 * wn * m)
        errs = []
        for k in range(750):
            t = 0.004 * k
            ref = JointReference(q=q0 + amp * np.sin(w * t), v=np.full(4, amp * w * np.cos(w * t)), a=np.full(4, -amp * w * w * np.sin(w * t)))
            ctrl.set_reference(ref)
            q, v = d.qpos[qi].copy(), d.qvel[vi].copy()
            tau = ctrl.step(t, ModelState(q=q, v=v) if kind == "ct" else JointState(q=q, v=v))
            assert np.abs(tau).max() < plant.model.actuator_ctrlrange[0, 1]
            d.ctrl[ai] = tau
            for _ in range(4):
                mujoco.mj_step(plant.model, d)
            errs.append(np.abs(ref.q - q).max())
        return max(errs[50:])

    assert max_error("ct") < max_error("pd") / 5
