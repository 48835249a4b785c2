"""The whole-body inverse dynamics QP: its answer obeys the equations of motion, the contacts and the drives."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.sim.dcm_walk import walk_params
from bipedlab.walking.dcm_controller import DcmWalkingController
from bipedlab.walking.footsteps import VelocityCommand
from bipedlab.walking.wbc import InverseDynamicsQp, SwingTarget, WbcGains, WbcTargets

HALF = (np.array([0.07, 0.04]), np.array([0.07, 0.04]))  # prototype17's soles


@pytest.fixture(scope="module")
def standing(prototype17):
    """prototype17's leg model in its walk's standing pose (both soles flat on the floor)."""
    robot = build_model(prototype17)
    legs = list(prototype17.legs["left"]) + list(prototype17.legs["right"])
    ctrl = DcmWalkingController(robot, walk_params(prototype17), joint_names=legs, actuator_names=legs, command=VelocityCommand(), steps=1)
    pos, joints = ctrl.standing_pose()
    return ctrl.legs, ctrl.legs.q_of(pos, np.eye(3), joints), joints


def _qp(legs, effort=np.inf, velocity=np.inf, **gains):
    n = len(legs.leg_joints)
    return InverseDynamicsQp(legs, sole_half_sizes=HALF, effort_limit=np.full(n, effort), velocity_limit=np.full(n, velocity), dt=0.004,
                             trunk_frame="torso", gains=WbcGains(**gains))


def _com(legs, q):
    d = legs.model.createData()
    return pin.centerOfMass(legs.model, d, q).copy()


def _targets(q, joints, com_z, *, contacts=(True, True), acc=(0.0, 0.0, 0.0), swing=(None, None), v_ref=None):
    return WbcTargets(contacts=contacts, com_acc=np.array(acc), com_z=com_z, trunk_rot=np.eye(3), swing=swing, posture_q=joints,
                      posture_v=np.zeros(len(joints)) if v_ref is None else v_ref)


def _residual(legs, q, v, sol, contacts):
    """M a + h - S^T tau - sum J_c^T f over all rows (base and joints)."""
    m, d = legs.model, legs.model.createData()
    M = pin.crba(m, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(m, d, q, v)
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    a = np.zeros(m.nv)
    a[legs.v_index] = sol.a
    a[:6] = sol.a_base
    gen = np.zeros(m.nv)
    gen[legs.v_index] = sol.tau
    for s in (0, 1):
        if contacts[s]:
            gen += pin.getFrameJacobian(m, d, legs.foot_frames[s], pin.ReferenceFrame.LOCAL).T @ sol.wrenches[s]
    return M @ a + h - gen


def test_standing_holds_the_weight_statically(standing):
    legs, q, joints = standing
    qp = _qp(legs)
    v = np.zeros(legs.model.nv)
    sol = qp.solve(q, v, _targets(q, joints, _com(legs, q)[2]))
    assert sol.status >= 0 and not sol.relaxed
    weight = qp.mass * 9.81
    assert sol.wrenches[:, 2].sum() == pytest.approx(weight, rel=1e-3)
    np.testing.assert_allclose(sol.a, 0.0, atol=1e-2)  # at rest it stays at rest
    assert np.max(np.abs(_residual(legs, q, v, sol, (True, True)))) < 1e-6


def test_single_support_keeps_the_wrench_inside_the_sole_and_the_cone(standing):
    legs, q, joints = standing
    g = WbcGains()
    qp = _qp(legs)
    v = np.zeros(legs.model.nv)
    d = legs.model.createData()
    pin.framesForwardKinematics(legs.model, d, q)
    sw = d.oMf[legs.foot_frames[1]]
    swing = SwingTarget(sw.translation + [0.0, 0.0, 0.01], np.zeros(3), np.zeros(3), sw.rotation)
    # ask for far more CoM acceleration than one sole can give
    sol = qp.solve(q, v, _targets(q, joints, _com(legs, q)[2], contacts=(True, False), acc=(6.0, 4.0, 0.0), swing=(None, swing)))
    w = sol.wrenches[0]
    assert np.all(sol.wrenches[1] == 0.0)
    fz = w[2]
    assert fz > 0
    tol = 1e-6 * fz
    assert abs(w[3]) <= g.cop_fraction * HALF[0][1] * fz + tol  # CoP across
    assert abs(w[4]) <= g.cop_fraction * HALF[0][0] * fz + tol  # CoP along
    assert max(abs(w[0]), abs(w[1])) <= g.mu / np.sqrt(2) * fz + tol
    assert abs(w[5]) <= g.torsion_m * fz + tol
    assert np.max(np.abs(_residual(legs, q, v, sol, (True, False)))) < 1e-6


def test_drive_limits_hold_or_are_reported(standing):
    legs, q, joints = standing
    v = np.zeros(legs.model.nv)
    free = _qp(legs).solve(q, v, _targets(q, joints, _com(legs, q)[2] + 0.02))  # rise: more knee torque than standing
    limit = 0.6 * np.max(np.abs(free.tau))
    sol = _qp(legs, effort=limit).solve(q, v, _targets(q, joints, _com(legs, q)[2] + 0.02))
    assert np.max(np.abs(free.tau)) > limit
    if sol.relaxed:
        pytest.fail("a feasible torque bound was dropped")
    assert np.max(np.abs(sol.tau)) <= limit + 1e-6
    # bounds that cannot hold together (joints beyond their speed limit, too weak to brake in one period):
    # the answer says it relaxed them, it does not pretend
    fast = np.zeros(legs.model.nv)
    fast[legs.v_index] = 3.0
    tiny = _qp(legs, effort=1e-3, velocity=2.0).solve(q, fast, _targets(q, joints, _com(legs, q)[2]))
    assert tiny.relaxed
    # a weak robot without speed bounds is not infeasible: it falls (free accelerations balance the torques)
    assert not _qp(legs, effort=1e-3).solve(q, v, _targets(q, joints, _com(legs, q)[2])).relaxed


def test_speed_limit_bounds_the_acceleration(standing):
    legs, q, joints = standing
    n = len(joints)
    v = np.zeros(legs.model.nv)
    v[legs.v_index] = 1.9  # near the 2 rad/s limit, and the posture asks to go faster
    qp = _qp(legs, velocity=2.0, posture_kp=0.0, posture_kd=1e3, w_posture=10.0)
    sol = qp.solve(q, v, _targets(q, joints, _com(legs, q)[2], v_ref=np.full(n, 10.0)))
    assert np.all(1.9 + sol.a * 0.004 <= 2.0 + 1e-6)


def test_an_infeasible_speed_bound_drops_only_the_joints_beyond_their_limit(standing):
    """One knee far beyond its speed limit with drives too weak to brake it in one period: its speed bound goes, the
    other joints (within theirs) keep their bounds."""
    legs, q, joints = standing
    n = len(joints)
    knee = next(i for i, name in enumerate(legs.leg_joints) if "knee" in name)
    v = np.zeros(legs.model.nv)
    v[legs.v_index] = 0.45
    v[legs.v_index[knee]] = 7.0
    limit = np.full(n, 0.5)
    limit[knee] = 2.0
    targets = _targets(q, joints, _com(legs, q)[2])
    stand = np.max(np.abs(_qp(legs).solve(q, np.zeros(legs.model.nv), targets).tau))
    sol = _qp(legs, effort=3.0 * stand, velocity=limit).solve(q, v, targets)
    assert sol.relaxed and sol.speed_dropped == 1
    others = np.arange(n) != knee
    after = v[legs.v_index] + 0.004 * sol.a
    assert np.all(np.abs(after[others]) <= limit[others] + 1e-6)
    assert np.max(np.abs(sol.tau)) <= 3.0 * stand + 1e-6  # the drive limits stayed in
    assert _qp(legs, effort=3.0 * stand, velocity=limit).solve(q, np.where(np.arange(legs.model.nv) < 6, 0.0, 0.1), targets).speed_dropped == 0


def test_motor_line_lowers_the_torque_bound_with_speed(standing):
    """A DC drive gives less torque the faster it turns (B.9): the QP's torques stay under stall (1 - w / w0)."""
    legs, q, joints = standing
    n = len(joints)
    v = np.zeros(legs.model.nv)
    v[legs.v_index] = 1.0
    targets = _targets(q, joints, _com(legs, q)[2] + 0.02)
    free = _qp(legs).solve(q, v, targets)
    stall = np.full(n, 1.2 * np.max(np.abs(free.tau)))
    w0 = np.full(n, 2.0)  # at 1 rad/s half the stall torque is left in the driving direction
    qp = InverseDynamicsQp(legs, sole_half_sizes=HALF, effort_limit=np.full(n, np.inf), velocity_limit=np.full(n, np.inf), dt=0.004,
                           trunk_frame="torso", motor_line=(stall, w0))
    sol = qp.solve(q, v, targets)
    assert not sol.relaxed
    assert np.all(sol.tau <= stall * (1 - 1.0 / 2.0) + 1e-6)
    assert np.all(sol.tau >= -stall * (1 + 1.0 / 2.0) - 1e-6)
    assert np.max(free.tau) > 0.5 * stall[0]  # the bound binds somewhere


def test_solution_reports_its_com_acceleration_and_the_cop_on_the_edge(standing):
    """The CoM acceleration the answer states is Pinocchio's at its accelerations; a demand one sole cannot give puts its CoP on the edge."""
    legs, q, joints = standing
    qp = _qp(legs)
    m, d = legs.model, legs.model.createData()
    v = np.zeros(m.nv)
    pin.framesForwardKinematics(m, d, q)
    sw = d.oMf[legs.foot_frames[1]]
    swing = SwingTarget(sw.translation + [0.0, 0.0, 0.01], np.zeros(3), np.zeros(3), sw.rotation)
    standing_still = _targets(q, joints, _com(legs, q)[2])  # both soles, at rest: the CoPs are well inside
    beyond = _targets(q, joints, _com(legs, q)[2], contacts=(True, False), acc=(6.0, 4.0, 0.0), swing=(None, swing))
    for targets, edge in ((standing_still, (False, False)), (beyond, (True, False))):
        sol = qp.solve(q, v, targets)
        a = np.zeros(m.nv)
        a[legs.v_index], a[:6] = sol.a, sol.a_base
        pin.centerOfMass(m, d, q, v, a)
        np.testing.assert_allclose(sol.com_acc, d.acom[0], atol=1e-9)
        assert sol.cop_at_edge == edge
    # the demand beyond the sole is not met: the shortfall is what RealizationStats reports
    assert np.linalg.norm(sol.com_acc[:2] - [6.0, 4.0]) > 1.0


def test_realization_stats_are_the_rms_and_the_edge_share():
    from bipedlab.walking.realization import RealizationStats

    s = RealizationStats()
    assert s.metrics()["qp_com_acc_error_rms_m_s2"] is None
    s.add(np.array([3.0, 4.0]), np.array([3.0, 4.0]), (True, False), (True, True))
    s.add(np.array([0.0, 0.0]), np.array([0.0, 2.0]), (False, False), (True, False))
    out = s.metrics()
    assert out["qp_com_acc_asked_rms_m_s2"] == pytest.approx(np.sqrt(25.0 / 2))
    assert out["qp_com_acc_error_rms_m_s2"] == pytest.approx(np.sqrt(4.0 / 2))
    assert out["qp_cop_at_edge_fraction"] == pytest.approx(1 / 3)


def test_solution_com_acceleration_includes_the_velocity_terms(standing):
    """In motion the stated CoM acceleration is Pinocchio's at (q, v, a): J_c a plus the drift of the velocities (world frame),
    and each loaded sole's edge flag is its CoP (-m_y / f_z, m_x / f_z, sole frame) at the cone's bound."""
    legs, q, joints = standing
    qp = _qp(legs)
    m, d = legs.model, legs.model.createData()
    rng = np.random.default_rng(4)
    flags = set()
    for k in range(6):
        v = rng.normal(0.0, 0.5 if k % 2 else 0.02, m.nv)
        sol = qp.solve(q, v, _targets(q, joints, _com(legs, q)[2], acc=(0.5 * k, -0.3 * k, 0.0)))
        a = np.zeros(m.nv)
        a[legs.v_index], a[:6] = sol.a, sol.a_base
        pin.centerOfMass(m, d, q, v, a)
        np.testing.assert_allclose(sol.com_acc, d.acom[0], atol=1e-9)
        pin.centerOfMass(m, d, q, v, np.zeros(m.nv))
        assert np.linalg.norm(d.acom[0]) > (0.1 if k % 2 else 1e-4)  # the drift is not nothing here
        for s in (0, 1):
            w = sol.wrenches[s]
            cop = np.array([-w[4], w[3]]) / w[2]
            bound = WbcGains().cop_fraction * HALF[s]
            assert np.all(np.abs(cop) <= bound + 1e-6)
            assert sol.cop_at_edge[s] == bool(np.any(np.abs(cop) >= 0.99 * bound))
            flags.add(sol.cop_at_edge[s])
    assert flags == {True, False}  # both answers came up


def test_hard_com_rows_realize_the_asked_horizontal_acceleration(standing):
    """With ``com_xy_hard`` the solution's horizontal CoM acceleration is the asked one (the soft task trades it away),
    inside the sole's CoP bound and the equations of motion; where the drives cannot give it, the rows are dropped
    for that solve and counted, and the drive limits hold."""
    legs, q, joints = standing
    g = WbcGains(com_xy_hard=True)
    v = np.zeros(legs.model.nv)
    d = legs.model.createData()
    pin.framesForwardKinematics(legs.model, d, q)
    sw = d.oMf[legs.foot_frames[1]]
    swing = SwingTarget(sw.translation + [0.0, 0.0, 0.01], np.zeros(3), np.zeros(3), sw.rotation)
    targets = _targets(q, joints, _com(legs, q)[2], contacts=(True, False), acc=(0.8, -0.5, 0.0), swing=(None, swing))
    soft = _qp(legs).solve(q, v, targets)
    qp = _qp(legs, com_xy_hard=True)
    hard = qp.solve(q, v, targets)
    np.testing.assert_allclose(hard.com_acc[:2], [0.8, -0.5], atol=1e-6)
    assert np.linalg.norm(soft.com_acc[:2] - [0.8, -0.5]) > 1e-3
    w = hard.wrenches[0]
    assert abs(w[4]) <= g.cop_fraction * HALF[0][0] * w[2] * (1 + 1e-6) and abs(w[3]) <= g.cop_fraction * HALF[0][1] * w[2] * (1 + 1e-6)
    assert np.max(np.abs(_residual(legs, q, v, hard, (True, False)))) < 1e-6
    assert qp.hard_dropped == 0
    weak = _qp(legs, effort=1e-3, com_xy_hard=True)
    sol = weak.solve(q, v, targets)
    assert weak.hard_dropped == 1 and sol.status >= 0 and not sol.relaxed and np.max(np.abs(sol.tau)) <= 1e-3 + 1e-9
