"""The symbolic (CasADi) dynamics against Pinocchio at random states."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.dynamics.symbolic import build_symbolic_model
from bipedlab.exceptions import ModelError
from bipedlab.models import get_robot

ROBOTS = ["planar5-12kg", "planar5-18kg", "rabbit5", "scara4"]


@pytest.mark.parametrize("name", ROBOTS)
def test_rnea_and_mass_matrix_match_pinocchio(name):
    spec = get_robot(name)
    sym = build_symbolic_model(spec)
    rm = build_model(spec)
    model, data = rm.model, rm.model.createData()
    assert sym.joint_names == tuple(model.names[j] for j in range(1, model.njoints))
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, v, a = rng.uniform(-2, 2, (3, model.nq))
        tau = pin.rnea(model, data, q, v, a)
        np.testing.assert_allclose(np.array(sym.rnea(q, v, a)).ravel(), tau, atol=1e-9, rtol=0)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(np.array(sym.mass_matrix(q)), M, atol=1e-9, rtol=0)
        np.testing.assert_allclose(np.array(sym.bias(q, v)).ravel(), pin.rnea(model, data, q, v, np.zeros(model.nq)), atol=1e-9, rtol=0)


@pytest.mark.parametrize("name", ["planar5-12kg", "rabbit5"])
def test_foot_position_and_jacobian_match_pinocchio(name):
    spec = get_robot(name)
    sym = build_symbolic_model(spec)
    rm = build_model(spec)
    model, data = rm.model, rm.model.createData()
    rng = np.random.default_rng(3)
    for foot in spec.feet:
        fid = rm.frame_id(foot.name)
        pos, jac = sym.frame_position(foot.link, foot.pos), sym.frame_jacobian(foot.link, foot.pos)
        for _ in range(10):
            q = rng.uniform(-2, 2, model.nq)
            pin.computeJointJacobians(model, data, q)
            pin.framesForwardKinematics(model, data, q)
            np.testing.assert_allclose(np.array(pos(q)).ravel(), data.oMf[fid].translation, atol=1e-9)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            np.testing.assert_allclose(np.array(jac(q)), J, atol=1e-9)


def test_com_matches_pinocchio():
    spec = get_robot("planar5-18kg")
    sym, rm = build_symbolic_model(spec), build_model(spec)
    import casadi as ca

    qs = ca.SX.sym("q", sym.nq)
    f = ca.Function("com", [qs], [sym.com_expr(qs)])
    q = np.random.default_rng(1).uniform(-1, 1, sym.nq)
    np.testing.assert_allclose(np.array(f(q)).ravel(), rm.com(q), atol=1e-12)


def test_floating_root_is_rejected():
    with pytest.raises(ModelError, match="fixed and planar roots"):
        build_symbolic_model(get_robot("theta"))


def test_unknown_joint_and_link_named():
    sym = build_symbolic_model(get_robot("planar5-12kg"))
    with pytest.raises(ModelError, match="no joint 'ankle'"):
        sym.index("ankle")
    with pytest.raises(ModelError, match="no link 'foot'"):
        sym.frame_position("foot")


def test_mass_scale_equals_a_heavier_spec():
    from bipedlab.gait.problem import _spec_with_masses
    from bipedlab.gait.stance_model import build_stance_model

    spec = get_robot("planar5-12kg")
    extra = {"torso": 1.5, "l_shank": 0.3}
    heavy = build_model(_spec_with_masses(spec, extra))
    sm = build_stance_model(spec)
    scale = sm.mass_scale(extra)
    import casadi as ca

    q, v, a = (ca.SX.sym(n, sm.full.nq) for n in "qva")
    f = ca.Function("f", [q, v, a, sm.scale], [sm.full.rnea_expr(q, v, a, scale=sm.scale)])
    rng = np.random.default_rng(2)
    data = heavy.model.createData()
    for _ in range(5):
        x = rng.uniform(-1, 1, (3, sm.full.nq))
        np.testing.assert_allclose(np.array(f(*x, scale)).ravel(), pin.rnea(heavy.model, data, *x), atol=1e-9)
    assert float(sm.full.mass_expr(scale)) == pytest.approx(spec.mass + 1.8)
