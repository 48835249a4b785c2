"""The left-stance model and the impact map against Pinocchio's floating planar model."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.exceptions import ModelError
from bipedlab.gait.guess import guess_torques_and_impact
from bipedlab.gait.stance_model import build_stance_model
from bipedlab.models import get_robot


@pytest.fixture(scope="module", params=["planar5-12kg", "rabbit5"])
def models(request):
    spec = get_robot(request.param)
    return build_stance_model(spec), build_model(spec)


def _numeric(m):
    s, sd, sdd, u = (ca.SX.sym(n, k) for n, k in (("s", m.ns), ("sd", m.ns), ("sdd", m.ns), ("u", m.nu)))
    res, f = m.dynamics(s, sd, sdd, u)
    fq = ca.Function("f", [s, sd, sdd, u, m.scale], [m.full_q(s), m.full_v(s, sd), m.full_a(s, sd, sdd), res, f, ca.jacobian(res, sdd)])
    one = np.ones(m.full.nq)
    return lambda *args: fq(*args, one)


def test_stance_dynamics_equal_constrained_pinocchio_dynamics(models):
    """Solve our residual for the accelerations; compare with the KKT system of Pinocchio."""
    m, rm = models
    model, data = rm.model, rm.model.createData()
    fid = rm.frame_id(m.spec.feet[0].name if m.spec.feet[0].side == "left" else m.spec.feet[1].name)
    fun = _numeric(m)
    rng = np.random.default_rng(11)
    for _ in range(10):
        s, sd = rng.uniform(-0.8, 0.8, m.ns), rng.uniform(-2, 2, m.ns)
        u = rng.uniform(-5, 5, m.nu)
        q, v, _, res0, _, dres = (np.array(x) for x in fun(s, sd, np.zeros(m.ns), u))
        sdd = np.linalg.solve(dres, -res0.ravel())  # the residual is affine in sdd
        q, v = q.ravel(), v.ravel()
        # Pinocchio: the stance foot is at the origin and does not move.
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nq))
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(data.oMf[fid].translation[[0, 2]], 0.0, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        np.testing.assert_allclose(J @ v, 0.0, atol=1e-12)
        drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear[[0, 2]]
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.rnea(model, data, q, v, np.zeros(model.nq))
        tau = np.zeros(model.nq)
        tau[[i + 2 for i in m.actuated]] = u
        K = np.block([[M, -J.T], [J, np.zeros((2, 2))]])
        sol = np.linalg.solve(K, np.concatenate([tau - h, -drift]))
        np.testing.assert_allclose(sol[2 : model.nq], sdd, atol=1e-8)
        f = np.array(fun(s, sd, sdd, u)[4]).ravel()
        np.testing.assert_allclose(f, sol[model.nq :], atol=1e-7)


def test_impact_map_matches_pinocchio(models):
    m, rm = models
    model, data = rm.model, rm.model.createData()
    right = next(f for f in m.spec.feet if f.side == "right")
    fid = rm.frame_id(right.name)
    rng = np.random.default_rng(5)
    s, sd = rng.uniform(-0.5, 0.5, m.ns), rng.uniform(-2, 2, m.ns)
    _, v_plus, impulse = guess_torques_and_impact(m, s[None], sd[None], np.zeros((1, m.ns)))
    fun = _numeric(m)
    q, v_minus = (np.array(x).ravel() for x in fun(s, sd, np.zeros(m.ns), np.zeros(m.nu))[:2])
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
    np.testing.assert_allclose(M @ (v_plus - v_minus), J.T @ impulse, atol=1e-9)
    np.testing.assert_allclose(J @ v_plus, 0.0, atol=1e-10)


def test_relabel_swaps_legs(models):
    m, _ = models
    P = m.relabel
    np.testing.assert_array_equal(P @ P, np.eye(m.ns))
    i, j = m.names.index("l_knee"), m.names.index("r_knee")
    assert P[i, j] == 1 and P[j, i] == 1 and P[0, 0] == 1


def test_needs_planar_point_feet():
    with pytest.raises(ModelError, match="planar root"):
        build_stance_model(get_robot("prototype17"))
