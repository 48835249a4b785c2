"""The compiled whole-body inverse dynamics against its Python twin, over the public records, on real walks.

The ticks are the ones a DCM walk hands to its inverse dynamics on the MuJoCo plant (recorded as the walk
runs); each is solved again by the compiled QP and by the numpy/DAQP reference (tests/walking/_wbc_reference.py).
The QP is strictly convex, so both must give the same optimum to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls

from bipedlab.exceptions import ConfigError
from bipedlab.joints.rig import RigParams, drive_params
from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk
from bipedlab.sim.sensors import Push
from bipedlab.walking.footsteps import VelocityCommand
from bipedlab.walking.wbc import NO_BOUND, InverseDynamicsQp, WbcGains, WbcTargets

from ._wbc_reference import ReferenceInverseDynamicsQp


def _limit(values) -> np.ndarray:
    x = np.asarray(values, float)
    return np.where(x >= NO_BOUND, np.inf, x)


def twin(qp: InverseDynamicsQp, gains: WbcGains | None = None) -> ReferenceInverseDynamicsQp:
    """The reference built from the compiled QP's own setup record."""
    s = qp.setup
    trunk = qp.legs.model.frames[s.trunk_frame].name if s.trunk_frame >= 0 else None
    return ReferenceInverseDynamicsQp(qp.legs, sole_half_sizes=[np.array(s.half_left), np.array(s.half_right)], effort_limit=_limit(s.tau_max),
                                      velocity_limit=_limit(s.v_max), dt=s.dt, trunk_frame=trunk, gains=gains or s.gains,
                                      motor_line=(_limit(s.stall), _limit(s.w0)))


def recorded_ticks(setup: DcmWalkSetup, every: int = 5):
    """The walk's inverse dynamics and every ``every``-th (q, v, targets) it was asked to solve."""
    sim = build_dcm_walk(setup)
    qp = sim.controller.wbc
    ticks, solve = [], qp.solve

    def recording(q, v, targets):
        ticks.append((q.copy(), v.copy(), targets))
        return solve(q, v, targets)

    qp.solve = recording
    run_dcm_walk(setup, sim=sim)
    del qp.solve
    return qp, ticks[::every]


def assert_same(a, b):
    scale_tau = max(1.0, float(np.max(np.abs(b.tau))))
    scale_f = max(1.0, float(np.max(np.abs(b.wrenches))))
    np.testing.assert_allclose(a.tau, b.tau, rtol=0, atol=1e-8 * scale_tau)
    np.testing.assert_allclose(a.wrenches, b.wrenches, rtol=0, atol=1e-8 * scale_f)
    np.testing.assert_allclose(a.a, b.a, rtol=0, atol=1e-7 * max(1.0, float(np.max(np.abs(b.a)))))
    np.testing.assert_allclose(a.a_base, b.a_base, rtol=0, atol=1e-7 * max(1.0, float(np.max(np.abs(b.a_base)))))
    np.testing.assert_allclose(a.com_acc, b.com_acc, rtol=0, atol=1e-7 * max(1.0, float(np.max(np.abs(b.com_acc)))))
    assert a.relaxed == b.relaxed and a.cop_at_edge == b.cop_at_edge and a.speed_dropped == b.speed_dropped


@pytest.mark.parametrize(("robot", "speed", "drive"), [("prototype17", 0.3, None), ("prototype17", 0.2, "rig"), ("theta", 0.3, None)],
                         ids=["prototype17", "prototype17-app-a-drives", "theta"])
def test_compiled_equals_the_python_twin_on_a_walks_ticks(robot, speed, drive):
    setup = DcmWalkSetup(robot=robot, command=VelocityCommand(vx=speed), steps=2, drive=drive_params(RigParams()) if drive == "rig" else None)
    qp, ticks = recorded_ticks(setup)
    ref = twin(qp)
    single = sum(1 for _, _, t in ticks if t.contacts[0] != t.contacts[1])
    assert len(ticks) > 50 and 0 < single < len(ticks)  # single and double support both in
    for q, v, targets in ticks:
        assert_same(qp.solve(q, v, targets), ref.solve(q, v, targets))


def test_compiled_equals_the_twin_when_limits_bind_or_drop(prototype17):
    """Drive limits that must be relaxed, and the hard CoM rows (dropped when they cannot hold), give the same answer."""
    setup = DcmWalkSetup(robot=prototype17, command=VelocityCommand(vx=0.3), steps=2)
    qp, ticks = recorded_ticks(setup, every=40)
    legs, s = qp.legs, qp.setup
    trunk = legs.model.frames[s.trunk_frame].name
    half = [np.array(s.half_left), np.array(s.half_right)]
    n = len(s.v_index)
    seen = {}
    for effort, speed, hard in ((2.0, 8.0, False), (1e-3, 0.05, False), (np.inf, 8.0, True), (1e-3, 8.0, True)):
        gains = WbcGains(com_xy_hard=hard)
        kw = dict(sole_half_sizes=half, effort_limit=np.full(n, effort), velocity_limit=np.full(n, speed), dt=s.dt, trunk_frame=trunk, gains=gains)
        compiled, ref = InverseDynamicsQp(legs, **kw), ReferenceInverseDynamicsQp(legs, **kw)
        relaxed, some = 0, 0
        for q, v, targets in ticks:
            sol = compiled.solve(q, v, targets)
            assert_same(sol, ref.solve(q, v, targets))
            relaxed += sol.relaxed
            some += 0 < sol.speed_dropped < n
        assert compiled.hard_dropped == ref.hard_dropped
        seen[(effort, hard)] = (relaxed, compiled.hard_dropped, some)
    # the fallbacks were exercised: joints faster than 0.05 rad/s that 1 mN m cannot brake in one period (relaxed; on
    # some ticks only those beyond their limit), and hard CoM rows that 1 mN m drives cannot realize (dropped)
    assert seen[(1e-3, False)][0] > 0 and seen[(1e-3, False)][2] > 0 and seen[(1e-3, True)][1] > 0


def corner_wrenches(half, gains: WbcGains) -> np.ndarray:
    """(6, 16): the wrenches (sole frame) of unit-load forces along the friction pyramid's edges at the four corners of the
    rectangle the CoP may use; the contact wrench cone is their non-negative span."""
    x, y = gains.cop_fraction * np.asarray(half, float)
    mu = gains.mu / np.sqrt(2.0)
    cols = []
    for p in ((x, y, 0.0), (x, -y, 0.0), (-x, y, 0.0), (-x, -y, 0.0)):
        for f in ((mu, mu, 1.0), (mu, -mu, 1.0), (-mu, mu, 1.0), (-mu, -mu, 1.0)):
            cols.append(np.r_[f, np.cross(p, f)])
    return np.array(cols).T


def cone_gap(wrench: np.ndarray, generators: np.ndarray) -> float:
    """How far the wrench is from the corners' cone, per newton of its load (0: friction at the corners can give it)."""
    _, residual = nnls(generators, wrench)
    return residual / max(float(wrench[2]), 1.0)


def test_wrench_cone_rows_are_exactly_the_corner_forces_cone(prototype17):
    """The twin's cone rows (which the compiled QP's equal over the records) accept a wrench exactly when friction at
    the sole's four corners can give it: no wrench the corners cannot give is let in, none they can is shut out."""
    qp = build_dcm_walk(DcmWalkSetup(robot=prototype17, command=VelocityCommand(vx=0.3), steps=1, overrides={"id_wrench_cone": True})).controller.wbc
    C, _ = twin(qp)._cones[0]
    C = C[:-1]  # the least normal force is not friction's
    gens = corner_wrenches(qp.setup.half_left, qp.gains)
    x, y = qp.gains.cop_fraction * np.asarray(qp.setup.half_left)
    mu = qp.gains.mu / np.sqrt(2.0)
    rng = np.random.default_rng(0)
    w = np.column_stack([rng.uniform(-mu, mu, (4000, 2)), np.ones(4000), rng.uniform(-y, y, 4000), rng.uniform(-x, x, 4000),
                         rng.uniform(-mu * (x + y), mu * (x + y), 4000)])
    inside = (w @ C.T).min(axis=1) >= -1e-12
    given = np.array([cone_gap(wi, gens) < 1e-9 for wi in w])
    assert 0.2 < inside.mean() < 0.8  # both kinds drawn
    np.testing.assert_array_equal(inside, given)


def pushed_walk(robot, overrides: dict, dv_m_s: float = 0.2) -> DcmWalkSetup:
    """A 4-step walk at 0.3 m/s pushed forward on the trunk for 0.1 s late in the single support of step 2 (walk-push's
    late_single), Delta v = impulse / mass: the stance sole then turns about the vertical."""
    base = DcmWalkSetup(robot=robot, command=VelocityCommand(vx=0.3), steps=4, overrides=overrides)
    sim = build_dcm_walk(base)
    plan, mass = sim.controller.plan, float(sim.plant.model.body_mass.sum())
    t = plan.ss_start[2] + 0.75 * (plan.ss_end[2] - plan.ss_start[2])
    push = Push(t_s=t, duration_s=0.1, force=(dv_m_s * mass / 0.1, 0.0, 0.0), body=sim.plant.spec.trunk)
    return DcmWalkSetup(robot=robot, command=base.command, steps=base.steps, overrides=overrides, pushes=(push,))


def test_wrench_cone_holds_at_a_pushed_walks_ticks_and_the_torsion_bound_leaves_it(prototype17):
    """With ``wrench_cone`` every loaded sole's wrench is one that Coulomb friction at the sole's corners can give (checked
    by decomposing it into corner forces, not by the QP's own rows); the compiled QP equals its twin; the load-proportional
    torsion bound of the default gains asks for wrenches outside that cone on the same ticks."""
    qp, ticks = recorded_ticks(pushed_walk(prototype17, {"id_wrench_cone": True}))
    assert qp.gains.wrench_cone
    s = qp.setup
    ref = twin(qp)
    default = InverseDynamicsQp(qp.legs, sole_half_sizes=[np.array(s.half_left), np.array(s.half_right)], effort_limit=_limit(s.tau_max),
                                velocity_limit=_limit(s.v_max), dt=s.dt, trunk_frame=qp.legs.model.frames[s.trunk_frame].name if s.trunk_frame >= 0 else None,
                                motor_line=(_limit(s.stall), _limit(s.w0)))
    gens = [corner_wrenches(s.half_left, qp.gains), corner_wrenches(s.half_right, qp.gains)]
    gaps, gaps_default = [], []
    for q, v, targets in ticks:
        sol = qp.solve(q, v, targets)
        assert_same(sol, ref.solve(q, v, targets))
        old = default.solve(q, v, targets)
        for side in (0, 1):
            if targets.contacts[side]:
                gaps.append(cone_gap(sol.wrenches[side], gens[side]))
                gaps_default.append(cone_gap(old.wrenches[side], gens[side]))
    assert max(gaps) < 1e-7
    assert max(gaps_default) > 1e-3  # the torsion that the default bound allows at the sole's edge, friction cannot give


def test_bad_setup_and_state_are_one_clear_error(prototype17):
    setup = DcmWalkSetup(robot=prototype17, command=VelocityCommand(vx=0.3), steps=1)
    qp = build_dcm_walk(setup).controller.wbc
    s, n = qp.setup, len(qp.setup.v_index)
    kw = dict(sole_half_sizes=[np.array(s.half_left), np.array(s.half_right)], velocity_limit=np.full(n, 8.0), dt=s.dt)
    with pytest.raises(ConfigError, match="effort_limit must be positive"):
        InverseDynamicsQp(qp.legs, effort_limit=np.full(n, np.nan), **kw)
    with pytest.raises(ConfigError, match="effort_limit must be positive"):
        InverseDynamicsQp(qp.legs, effort_limit=np.r_[np.full(n - 1, 5.0), 0.0], **kw)
    q = np.zeros(qp.model.nq + 1)
    targets = WbcTargets(contacts=(True, True), com_acc=np.zeros(3), com_z=0.3, trunk_rot=np.eye(3), swing=(None, None),
                         posture_q=np.zeros(n), posture_v=np.zeros(n))
    with pytest.raises(ConfigError, match="q must have nq entries"):
        qp.solve(q, np.zeros(qp.nv), targets)
    with pytest.raises(ConfigError, match="one entry per joint"):
        qp.solve(q[:-1], np.zeros(qp.nv), targets._replace(posture_q=np.zeros(n + 1)))
    with pytest.raises(ConfigError, match="at least one loaded sole") as err:  # the compiled QP's check, as a one-line bad-input error
        qp.solve(q[:-1], np.zeros(qp.nv), targets._replace(contacts=(False, False)))
    assert err.value.field == "contacts" and "\n" not in str(err.value)
