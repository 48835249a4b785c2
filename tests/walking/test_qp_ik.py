"""The compiled whole-body IK (``native/qp_ik.hpp`` through ``walking/qp_ik.py``) against its DAQP twin, on real robots.

Both read the same record (:attr:`QpIk.config`; the twin is built from it) and start every call from
the same configuration; the targets (poses of a configuration up to 0.3 rad away) are far enough that
the speed bounds and, with an unreachable CoM, the position limits become active, so both the
unconstrained path and the active-set path of the compiled QP are compared.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab import native
from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.models import load_robot
from bipedlab.walking.ik import LegModel
from bipedlab.walking.qp_ik import IkTasks, PoseTarget, QpIk, QpIkConfig, solve_ik_step
from models.corpus import corpus

from ._qp_ik_reference import QpIkReference, solve_ik_step_reference

pytestmark = pytest.mark.skipif(not native.available(), reason=str(native.UNAVAILABLE_REASON))

TOL = 1e-9  # rad, m: round-off of two exact QP solvers on the same strictly convex QP
_ROBOTS: dict[str, tuple] = {}


def _robot(name: str):
    """Spec and leg model of a built-in robot or a corpus file (loaded once per session)."""
    if name not in _ROBOTS:
        spec = load_robot(str(corpus()[name]) if name in ("op3",) else name)
        _ROBOTS[name] = (spec, LegModel.build(build_model(spec)))
    return _ROBOTS[name]


def _moved(legs: LegModel, q: np.ndarray, rng, reach: float) -> np.ndarray:
    """``q`` with every joint moved by up to ``reach`` [rad] and the base by up to reach / 10 [m] and reach / 10 [rad]."""
    qt = q.copy()
    qt[legs.joint_q_index] += rng.uniform(-reach, reach, len(legs.joint_q_index))
    qt[:3] += rng.uniform(-reach, reach, 3) / 10
    qt[3:7] = pin.Quaternion(pin.Quaternion(q[3:7]).toRotationMatrix() @ pin.exp3(rng.uniform(-reach, reach, 3) / 10)).coeffs()
    return qt


def _targets(ik: QpIk, legs: LegModel, qt: np.ndarray, swing_weight: float = 100.0) -> IkTasks:
    """Reachable targets: the soles', CoM's and trunk's poses at ``qt``."""
    m, d = legs.model, legs.model.createData()
    pin.framesForwardKinematics(m, d, qt)
    com = pin.centerOfMass(m, d, qt)
    trunk = ik.config.trunk_frame
    feet = tuple(PoseTarget(d.oMf[f].translation.copy(), d.oMf[f].rotation.copy()) for f in legs.foot_frames)
    return IkTasks(feet=feet, com=com, trunk_rot=(d.oMf[trunk] if trunk >= 0 else d.oMi[1]).rotation.copy(), foot_weights=(100.0, swing_weight))


def _compare(ik: QpIk, legs: LegModel, q0: np.ndarray, *, calls: int, seed: int, track: bool = False, far_com: bool = False) -> dict:
    """Both IKs from the same q each call; the worst differences and how many calls ended on a bound.

    The targets jump to a configuration up to 0.3 rad away every 10 calls (``track``: move there smoothly over the
    calls, as a walk's targets do; ``far_com``: with the CoM 1 m higher, out of reach)."""
    ref = QpIkReference.from_config(legs, ik.config)
    rng = np.random.default_rng(seed)
    q = q0.copy()
    worst = {"q": 0.0, "residual": 0.0, "bounded_calls": 0}
    goal = _moved(legs, q0, rng, 0.3)
    for k in range(calls):
        if track:
            s = min(1.0, k / (calls - 10))
            tasks = _targets(ik, legs, pin.interpolate(legs.model, q0, goal, s))
        elif k % 10 == 0:
            tasks = _targets(ik, legs, _moved(legs, q0, rng, 0.3), float(rng.uniform(1.0, 100.0)))
            if far_com:
                tasks = tasks._replace(com=tasks.com + np.array([0.0, 0.0, 1.0]))
        ik.reset(q), ref.reset(q)
        a, b = ik.solve(tasks), ref.solve(tasks)
        worst["q"] = max(worst["q"], float(np.max(np.abs(ik.q - ref.q))), float(np.max(np.abs(a - b))))
        worst["residual"] = max(worst["residual"], abs(ik.residual - ref.residual))
        step = a - q[legs.joint_q_index]
        at_bound = np.isclose(np.abs(step), ik.step_bound, rtol=0, atol=1e-12) | np.isclose(a, ik.lower, rtol=0, atol=1e-12) | np.isclose(a, ik.upper, rtol=0, atol=1e-12)
        worst["bounded_calls"] += bool(np.any(at_bound))
        assert ik.status == 1
        q = ik.q.copy()
    return worst


def _nominal(spec, legs: LegModel) -> np.ndarray:
    return np.array([spec.nominal_q().get(j, 0.0) for j in legs.leg_joints])


def _start(spec, legs: LegModel, nominal: np.ndarray) -> np.ndarray:
    return legs.q_of([0.0, 0.0, 0.5], np.eye(3), nominal)


@pytest.mark.parametrize("name", ["prototype17", "theta", "op3"])
def test_bounded_ik_equals_the_daqp_twin(name):
    """The DCM walk's IK: trunk frame, posture task, joint-position and speed bounds (the robot's speed limits, 6 rad/s where
    it gives none), 4 ms per call."""
    spec, legs = _robot(name)
    nominal = _nominal(spec, legs)
    vlim = np.array([spec.joint(j).velocity_limit or 6.0 for j in legs.leg_joints], float)
    ik = QpIk(legs, trunk_frame=spec.trunk, nominal=nominal, velocity_limit=vlim, dt=0.004)
    w = _compare(ik, legs, _start(spec, legs, nominal), calls=120, seed=1)
    assert w["q"] < TOL and w["residual"] < TOL, w
    assert w["bounded_calls"] > 20, w  # the active-set path ran
    w = _compare(ik, legs, _start(spec, legs, nominal), calls=60, seed=2, far_com=True)
    assert w["q"] < TOL and w["residual"] < TOL, w
    assert w["bounded_calls"] > 20, w


@pytest.mark.parametrize("name", ["prototype17", "theta", "op3"])
def test_unbounded_ik_equals_the_daqp_twin(name):
    """The thesis walk's IK (WalkingController._ik): unit weights, no posture task, no bounds."""
    spec, legs = _robot(name)
    ik = QpIk(legs, com_weight=1.0, trunk_weight=1.0, posture_weight=0.0, damping=1e-6)
    ik.lower, ik.upper = np.full_like(ik.lower, -np.inf), np.full_like(ik.upper, np.inf)
    w = _compare(ik, legs, _start(spec, legs, _nominal(spec, legs)), calls=60, seed=3, track=True)
    assert w["q"] < TOL and w["residual"] < TOL, w
    assert w["bounded_calls"] == 0, w


def test_free_joints_and_momentum_task_equal_the_daqp_twin(prototype17):
    """Upper body free (waist, shoulders) with the vertical angular momentum task, several iterations per call."""
    legs = LegModel.build(build_model(prototype17), free=("waist_yaw", "l_shoulder_pitch", "r_shoulder_pitch"))
    nominal = np.r_[_nominal(prototype17, legs), np.zeros(3)]
    ik = QpIk(legs, nominal=nominal, velocity_limit=np.full(len(nominal), 8.0), dt=0.004, momentum_weight=0.5)
    assert len(ik.config.q_index) == 15
    ref = QpIkReference.from_config(legs, ik.config)
    rng = np.random.default_rng(4)
    q0 = legs.q_of([0.0, 0.0, 0.4], np.eye(3), nominal)
    for _ in range(10):
        tasks = _targets(ik, legs, _moved(legs, q0, rng, 0.3), float(rng.uniform(1.0, 100.0)))
        ik.reset(q0), ref.reset(q0)
        np.testing.assert_allclose(ik.solve(tasks, 5), ref.solve(tasks, 5), rtol=0, atol=TOL)
        assert abs(ik.residual - ref.residual) < TOL


def test_ik_step_equals_the_daqp_twin():
    """solve_ik_step (teach-in's step): random stacks, weights, bounds (some infinite, some fixed), seeded."""
    rng = np.random.default_rng(5)
    active = 0
    for _ in range(200):
        m, n = rng.integers(2, 9), rng.integers(2, 9)
        J, e = rng.normal(size=(m, n)), rng.normal(size=m)
        w, damping = rng.uniform(0.1, 10.0, m), float(rng.choice([1e-3, 1e-2, 1.0]))  # cond(H) <= ~1e6: round-off below 1e-9
        lo, hi = -rng.uniform(0.0, 0.5, n), rng.uniform(0.0, 0.5, n)
        lo[rng.random(n) < 0.3], hi[rng.random(n) < 0.3] = -np.inf, np.inf
        fixed = rng.random(n) < 0.1
        lo[fixed] = hi[fixed] = np.where(np.isfinite(hi[fixed]), hi[fixed], 0.1)
        a = solve_ik_step(J, e, damping=damping, weights=w, lower=lo, upper=hi)
        b = solve_ik_step_reference(J, e, damping=damping, weights=w, lower=lo, upper=hi)
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, float(np.max(np.abs(b)))))
        active += bool(np.any(np.isclose(a, lo) | np.isclose(a, hi)))
    assert active > 50
    J, e = rng.normal(size=(3, 5)), rng.normal(size=3)  # no bounds: the SR-inverse step of thesis eq. (4.27)
    np.testing.assert_allclose(solve_ik_step(J, e, damping=0.1), J.T @ np.linalg.solve(J @ J.T + 0.1 * np.eye(3), e), atol=1e-12)


def test_ik_step_without_a_solution_raises():
    with pytest.raises(InfeasibleProblem, match="IK step: the QP has no solution"):
        solve_ik_step(np.zeros((2, 3)), np.ones(2), damping=0.0)  # J'J + 0 I is singular
    with pytest.raises(InfeasibleProblem, match="IK step: the QP has no solution"):
        solve_ik_step(np.eye(2), np.ones(2), damping=0.1, lower=np.array([0.0, 1.0]), upper=np.array([1.0, 0.5]))
    with pytest.raises(ValueError, match="one entry per row"):
        solve_ik_step(np.eye(2), np.ones(3), damping=0.1)


def test_config_and_state_errors_name_the_value(prototype17):
    _, legs = _robot("prototype17")
    ik = QpIk(legs)
    with pytest.raises(ConfigError, match=r"QpIkConfig.lower needs one entry per joint \(12\), got 3"):
        ik.lower = np.zeros(3)
    with pytest.raises(ConfigError, match="QpIkConfig.damping must be finite and >= 0, got -1.0"):
        QpIk(legs, damping=-1.0)
    with pytest.raises(ValueError, match="q must have nq = 19 entries"):
        ik.reset(np.zeros(5))
    with pytest.raises(ValueError, match="iterations must be >= 0"):
        ik.solve(IkTasks(feet=(PoseTarget(np.zeros(3), np.eye(3)),) * 2, com=np.zeros(3), trunk_rot=np.eye(3)), -1)
    assert isinstance(ik.config, QpIkConfig) and not ik.q.flags.writeable and not ik.lower.flags.writeable


def test_state_setters_reach_the_compiled_step(prototype17):
    """nominal, bounds and q assigned from Python are the ones the compiled step uses (and what config reports)."""
    spec, legs = _robot("prototype17")
    nominal = _nominal(spec, legs)
    ik = QpIk(legs, trunk_frame="torso", nominal=nominal, velocity_limit=np.full(12, 8.0), dt=0.004)
    ik.step_bound = np.full(12, 0.001)
    ik.nominal = nominal + 0.1
    assert ik.config.step_bound == (0.001,) * 12 and np.allclose(ik.config.nominal, nominal + 0.1)
    q0 = _start(spec, legs, nominal)
    ik.q = q0
    tasks = _targets(ik, legs, _moved(legs, q0, np.random.default_rng(6), 0.3))
    qj = ik.solve(tasks)
    assert np.max(np.abs(qj - nominal)) <= 0.001 + 1e-12
    ref = QpIkReference.from_config(legs, ik.config)
    ref.reset(q0)
    np.testing.assert_allclose(qj, ref.solve(tasks), rtol=0, atol=TOL)


def test_the_compiled_tick_runs_the_controllers_ik():
    """WalkTick takes the controller's QpIk.config (as NativeWalk hands it over); an IK that is not the tick's is refused."""
    import dataclasses

    from bipedlab.native import _tick
    from bipedlab.native.walk import tick_loop
    from bipedlab.sim.walk_loop import WalkSetup, build_walk, loop_constants
    from bipedlab.walking import WalkParams

    sim = build_walk(WalkSetup(params=WalkParams(n_steps=1)))
    config, loop, ik = sim.controller.config, tick_loop(sim.reader, **loop_constants(sim)), sim.controller.ik.config
    assert (ik.com_weight, ik.trunk_weight, ik.posture_weight, ik.damping) == (1.0, 1.0, 0.0, config.ik_damping)
    tick = _tick.WalkTick(config, loop, ik)
    tick.set_ik_q(np.asarray(sim.controller.ik.q))
    with pytest.raises(ValueError, match="the IK's damping is not ik_damping"):
        _tick.WalkTick(config, loop, dataclasses.replace(ik, damping=2 * ik.damping))
    with pytest.raises(ValueError, match="the IK's leg joints and soles are not the tick's"):
        _tick.WalkTick(config, loop, dataclasses.replace(ik, foot_frames=ik.foot_frames[::-1]))
    with pytest.raises(KeyError, match="IK record lacks q_index"):
        _tick.WalkTick(config, loop, object())
