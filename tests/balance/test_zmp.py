"""ZMP from the full dynamics (2.6) and the centroidal wrench behind it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab import balance
from bipedlab.exceptions import ConfigError


def _random_state(robot, rng, scale=1.0):
    q = robot.nominal_q()
    q[7:] += 0.2 * rng.normal(size=robot.model.nq - 7)
    return q, scale * rng.normal(size=robot.model.nv), scale * rng.normal(size=robot.model.nv)


def test_at_rest_zmp_is_gcom(any_robot):
    from bipedlab.dynamics import build_model

    robot = build_model(any_robot)
    q = robot.nominal_q()
    zero = np.zeros(robot.model.nv)
    np.testing.assert_allclose(balance.zmp(robot, q, zero, zero), balance.gcom(robot, q), atol=1e-12)


def test_zmp_solves_equation_2_6_summed_over_the_links(theta_robot, link_sums, zmp_26):
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v, a = _random_state(theta_robot, rng, scale=0.3)
        h = rng.uniform(-0.1, 0.1)
        expected = zmp_26(*link_sums(theta_robot, q, v, a), h)
        np.testing.assert_allclose(balance.zmp(theta_robot, q, v, a, plane_height=h), expected, atol=1e-10)


def test_required_wrench_equals_the_floating_base_rnea_wrench(theta_robot):
    """RNEA's root wrench (base frame) is the external wrench the motion needs: an independent algorithm."""
    model, data = theta_robot.model, theta_robot.data()
    rng = np.random.default_rng(4)
    for _ in range(10):
        q, v, a = _random_state(theta_robot, rng)
        force, moment_c, com = balance.required_contact_wrench(theta_robot, q, v, a)
        tau = pin.rnea(model, data, q, v, a)
        pin.forwardKinematics(model, data, q)
        w = data.oMi[1].act(pin.Force(tau[:6]))  # world frame, about the origin
        np.testing.assert_allclose(force, w.linear, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(balance.shift_moment(force, moment_c, com, np.zeros(3)), w.angular, rtol=1e-10, atol=1e-9)


def test_centroidal_momentum_rate_matches_finite_differences(theta_robot):
    """The moment about the CoM is dk_G/dt: check it (and m c'') against central differences of h_G."""
    model, data = theta_robot.model, theta_robot.data()
    rng = np.random.default_rng(5)
    q0, v0, a = _random_state(theta_robot, rng)
    eps = 1e-5

    def h(t):
        q = pin.integrate(model, q0, t * v0 + 0.5 * t * t * a)
        return np.array(pin.computeCentroidalMomentum(model, data, q, v0 + t * a).vector)

    dh = (h(eps) - h(-eps)) / (2 * eps)
    force, moment_c, _ = balance.required_contact_wrench(theta_robot, q0, v0, a)
    weight = -theta_robot.spec.mass * np.array(model.gravity.linear)
    np.testing.assert_allclose(force - weight, dh[:3], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(moment_c, dh[3:], rtol=1e-6, atol=1e-6)


def test_zmp_series_matches_pointwise_calls(theta_robot):
    rng = np.random.default_rng(6)
    states = [_random_state(theta_robot, rng, 0.2) for _ in range(4)]
    q, v, a = (np.array(x) for x in zip(*states))
    series = balance.zmp_series(theta_robot, q, v, a)
    assert series.shape == (4, 3)
    for k in range(4):
        np.testing.assert_allclose(series[k], balance.zmp(theta_robot, q[k], v[k], a[k]), atol=1e-12)


def test_free_fall_has_no_zmp(theta_robot):
    q = theta_robot.nominal_q()
    v = np.zeros(theta_robot.model.nv)
    a = np.zeros_like(v)
    a[2] = -9.81  # the base (and all) falling at g
    with pytest.raises(ConfigError, match=r"`force` must push on the ground \(F_z > "):
        balance.zmp(theta_robot, q, v, a)


def test_bad_state_is_rejected_with_the_field_name(theta_robot):
    q = theta_robot.nominal_q()
    v = np.zeros(theta_robot.model.nv)
    with pytest.raises(ConfigError, match=r"`q` must have shape \(32,\) for robot 'theta', got \(3,\)"):
        balance.zmp(theta_robot, q[:3], v, v)
    bad = v.copy()
    bad[4] = np.nan
    with pytest.raises(ConfigError, match="`a` must be finite"):
        balance.zmp(theta_robot, q, v, bad)
    with pytest.raises(ConfigError, match="`v` must have shape"):
        balance.zmp_series(theta_robot, q[None], v[None, :5], v[None])
