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


def _euler_to_pinocchio(q_e: np.ndarray, nj: int) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio free-flyer q, and T with nu = T qdot_e (local linear and angular velocity)."""
    from scipy.spatial.transform import Rotation

    yaw, pitch, roll = q_e[3:6]
    R = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()
    Rz = Rotation.from_euler("z", yaw).as_matrix()
    Rzy = Rotation.from_euler("ZY", [yaw, pitch]).as_matrix()
    E = np.column_stack([[0, 0, 1.0], Rz[:, 1], Rzy[:, 0]])  # world angular velocity per Euler rate
    quat = Rotation.from_matrix(R).as_quat()  # x, y, z, w: Pinocchio's order
    T = np.eye(6 + nj)
    T[:3, :3], T[3:6, 3:6] = R.T, R.T @ E
    return np.concatenate([q_e[:3], quat, q_e[6:]]), T


@pytest.mark.parametrize("name", ["prototype17", "theta"])
def test_floating_root_matches_pinocchio(name):
    """Euler-coordinate floating root: feet, mass matrix (T^T M T) and gravity (T^T g) as Pinocchio's free flyer."""
    spec = get_robot(name)
    sym = build_symbolic_model(spec)
    assert sym.joint_names[:6] == ("root_x", "root_y", "root_z", "root_yaw", "root_pitch", "root_roll")
    rm = build_model(spec)
    model, data = rm.model, rm.model.createData()
    nj = model.nv - 6
    # Pinocchio orders the joints its own way: T also permutes symbolic -> Pinocchio
    perm = [sym.joint_names.index(model.names[j]) for j in range(2, model.njoints)]
    P = np.zeros((model.nv, sym.nq))
    P[range(6), range(6)] = 1.0
    P[range(6, model.nv), perm] = 1.0
    rng = np.random.default_rng(5)
    zero = np.zeros(sym.nq)
    for _ in range(5):
        q_e = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1.2, 1.2, 3), rng.uniform(-1, 1, nj)])
        q_p, T = _euler_to_pinocchio(P @ q_e, nj)
        T = T @ P
        M_p = pin.crba(model, data, q_p)
        M_p = np.triu(M_p) + np.triu(M_p, 1).T
        np.testing.assert_allclose(np.array(sym.mass_matrix(q_e)), T.T @ M_p @ T, atol=1e-9)
        g_p = pin.rnea(model, data, q_p, np.zeros(model.nv), np.zeros(model.nv))
        np.testing.assert_allclose(np.array(sym.rnea(q_e, zero, zero)).ravel(), T.T @ g_p, atol=1e-9)
        pin.framesForwardKinematics(model, data, q_p)
        for foot in spec.feet:
            np.testing.assert_allclose(np.array(sym.frame_position(foot.link, foot.pos)(q_e)).ravel(), data.oMf[rm.frame_id(foot.name)].translation, atol=1e-9)


def test_floating_root_coriolis_from_the_mass_matrix():
    """C(q, v) v of the RNEA equals the Christoffel form of the mass matrix (finite differences)."""
    import casadi as ca

    sym = build_symbolic_model(get_robot("prototype17"))
    n = sym.nq
    rng = np.random.default_rng(9)
    q, v = rng.uniform(-0.8, 0.8, n), rng.uniform(-1, 1, n)
    qs = ca.SX.sym("q", n)
    dM = ca.Function("dM", [qs], [ca.jacobian(ca.vec(sym.mass_matrix(qs)), qs)])
    D = np.array(dM(q)).reshape(n, n, n, order="F")  # D[i, j, k] = dM_ij / dq_k
    c = np.einsum("ijk,j,k->i", D, v, v) - 0.5 * np.einsum("jki,j,k->i", D, v, v)
    g = np.array(sym.rnea(q, np.zeros(n), np.zeros(n))).ravel()
    np.testing.assert_allclose(np.array(sym.rnea(q, v, np.zeros(n))).ravel() - g, c, atol=1e-9)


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
