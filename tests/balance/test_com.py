"""CoM (2.1), its derivatives and the GCoM (2.2)."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab import balance
from bipedlab.exceptions import ConfigError


def _state(robot, rng):
    q = robot.nominal_q()
    q[7:] += 0.3 * rng.normal(size=robot.model.nq - 7)
    return q, rng.normal(size=robot.model.nv), rng.normal(size=robot.model.nv)


def test_com_is_the_mass_weighted_mean_of_mujoco_bodies(theta_robot, theta_plant, theta_map):
    """(2.1) with the plant's bodies (another engine, another model file) at the same pose."""
    rng = np.random.default_rng(1)
    data = mujoco.MjData(theta_plant.model)
    for _ in range(5):
        q, _, _ = _state(theta_robot, rng)
        data.qpos[:] = theta_map.qpos_from_pinocchio(q)
        mujoco.mj_kinematics(theta_plant.model, data)
        m = theta_plant.model.body_mass
        expected = (m[:, None] * data.xipos).sum(axis=0) / m.sum()
        np.testing.assert_allclose(balance.com_position(theta_robot, q), expected, atol=1e-10)


def test_gcom_satisfies_equation_2_2(theta_robot):
    rng = np.random.default_rng(2)
    model, data = theta_robot.model, theta_robot.data()
    g = np.array(model.gravity.linear)
    q, _, _ = _state(theta_robot, rng)
    p = balance.gcom(theta_robot, q, plane_height=0.05)
    pin.forwardKinematics(model, data, q)
    moment = sum(np.cross(p - data.oMi[i].act(model.inertias[i].lever), model.inertias[i].mass * g) for i in range(1, model.njoints))
    np.testing.assert_allclose(moment, 0.0, atol=1e-10)
    assert p[2] == pytest.approx(0.05)


def test_com_velocity_and_acceleration_match_finite_differences(theta_robot):
    model = theta_robot.model
    rng = np.random.default_rng(3)
    q0, v0, a = _state(theta_robot, rng)
    eps = 1e-4

    def at(t):
        q = pin.integrate(model, q0, t * v0 + 0.5 * t * t * a)
        return balance.com_position(theta_robot, q), balance.com_velocity(theta_robot, q, v0 + t * a)

    (cp, vp), (c0, _), (cm, vm) = at(eps), at(0.0), at(-eps)
    np.testing.assert_allclose(balance.com_velocity(theta_robot, q0, v0), (cp - cm) / (2 * eps), rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(balance.com_acceleration(theta_robot, q0, v0, a), (cp - 2 * c0 + cm) / eps**2, rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(balance.com_acceleration(theta_robot, q0, v0, a), (vp - vm) / (2 * eps), rtol=1e-6, atol=1e-6)


def test_ground_projection_follows_a_tilted_gravity():
    p = balance.ground_projection([1.0, 2.0, 3.0], [1.0, 0.0, -1.0], plane_height=1.0)
    np.testing.assert_allclose(p, [3.0, 2.0, 1.0])


def test_bad_input(theta_robot):
    with pytest.raises(ConfigError, match="`gravity` must point down"):
        balance.ground_projection([0, 0, 1], [0, 0, 9.81])
    with pytest.raises(ConfigError, match="`point` must have a last axis of length 3"):
        balance.ground_projection([0, 1], [0, 0, -9.81])
    with pytest.raises(ConfigError, match="`plane_height` must be finite"):
        balance.gcom(theta_robot, theta_robot.nominal_q(), plane_height=np.inf)
    q = theta_robot.nominal_q()
    q[0] = np.nan
    with pytest.raises(ConfigError, match="`q` must be finite"):
        balance.com_position(theta_robot, q)
