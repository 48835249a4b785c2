"""Turning whole-body gaits: one stride (two steps) periodic modulo the stride's rigid motion."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
from bipedlab.gait.whole_body.problem import whole_body_model
from bipedlab.gait.whole_body.solve import violations
from bipedlab.gait.whole_body.stride import StrideMotion, arc_pose

FAST = dict(robot="prototype17", speed_m_s=0.3, step_time_s=0.2, nodes=8)
TURN = 0.5  # [rad/s]: 0.2 rad per stride


@pytest.fixture(scope="module")
def model():
    return whole_body_model("prototype17")


@pytest.fixture(scope="module")
def turning():
    return solve_whole_body_gait(WholeBodyOptions(**FAST, turn_rate_rad_s=TURN))


def _heading(R: np.ndarray) -> float:
    return float(np.arctan2(R[1, 0], R[0, 0]))


def test_arc_pose_is_a_rotation_about_the_turn_centre():
    v, w = 0.3, 0.5
    r = v / w
    for x, y in ((0.0, 0.1), (0.4, -0.05), (-0.2, 0.0)):
        px, py, phi = arc_pose(x, y, speed_m_s=v, turn_rate_rad_s=w)
        assert phi == pytest.approx(w * x / v)
        assert np.hypot(px, py - r) == pytest.approx(r - y)  # the point keeps its distance to the centre (0, r)
    assert arc_pose(0.4, -0.05, speed_m_s=v, turn_rate_rad_s=0.0) == pytest.approx((0.4, -0.05, 0.0))
    g = StrideMotion.of(speed_m_s=v, step_time_s=0.2, turn_rate_rad_s=w)
    q = np.zeros((1, 6))
    q2, _, _ = g.apply(q, q, q, 2)
    assert q2[0, 3] == pytest.approx(2 * g.yaw_rad)
    assert np.hypot(q2[0, 0], q2[0, 1] - r) == pytest.approx(r)


def test_turning_stride_converges_and_turns_by_the_asked_amount(turning, model):
    assert turning.converged and turning.is_stride
    assert turning.max_violation < 1e-5
    walk = turning.walk(6)  # three strides
    T = FAST["step_time_s"]
    stance = walk["stance"]
    for s in range(6):  # each step's stance sole: flat, on the ground, heading turn rate x its landing time
        k = np.flatnonzero(np.isclose(walk["t"], (s + 0.5) * T, atol=T / 7))[0]
        pl, Rl, pr, Rr = (np.array(x) for x in model.feet_pose(walk["q_full"][k]))
        p, R = (pl, Rl) if stance[k] > 0 else (pr, Rr)
        assert stance[k] == (1 if s % 2 == 0 else -1)
        # the sole's pose is pinned at its lift-off, the sole at rest at every node: the trapezoid lets it slide (1.2 mm in the mirrored step at 8 nodes)
        assert _heading(R) == pytest.approx(TURN * s * T, abs=2e-3)
        assert p[2, 0] == pytest.approx(0.0, abs=2e-3)
        assert R[2, 2] == pytest.approx(1.0, abs=1e-5)
    # the pelvis heads with the walk: its yaw averaged over a stride advances by 2 omega T per stride
    t, yaw = walk["t"], walk["q_full"][:, 3]
    means = [np.trapezoid(yaw[(t >= 2 * i * T - 1e-9) & (t <= 2 * (i + 1) * T + 1e-9)], t[(t >= 2 * i * T - 1e-9) & (t <= 2 * (i + 1) * T + 1e-9)]) / (2 * T) for i in range(3)]
    assert np.diff(means) == pytest.approx([2 * TURN * T] * 2, abs=1e-6)


def test_turning_stride_meets_its_contact_constraints_in_the_sole_frame(turning):
    prob = build_whole_body_gait(turning.options)
    viol = violations(prob, turning.solution["x"])
    assert max(viol.values()) < 1e-5
    N = turning.options.nodes
    w = turning.wrench[N:]  # right stance: the sole heads 0.1 rad left of +x
    assert (w[:, 2] > -1e-6).all()


def test_walk_of_a_stride_is_continuous(turning):
    walk = turning.walk(4)
    dq = np.abs(np.diff(walk["q_full"], axis=0)).max()
    assert dq < 0.25
    assert np.all(np.diff(walk["t"]) > 0)


def test_straight_stride_is_the_mirrored_step():
    step = solve_whole_body_gait(WholeBodyOptions(**FAST))
    stride = solve_whole_body_gait(WholeBodyOptions(**FAST, stride=True))
    assert stride.is_stride and stride.solver_status == step.solver_status
    a, b = step.walk(2), stride.walk(2)
    np.testing.assert_allclose(b["q_full"], a["q_full"], atol=1e-9)
    np.testing.assert_allclose(b["u"], a["u"], atol=1e-9)
    assert max(violations(build_whole_body_gait(stride.options), stride.solution["x"]).values()) < 1e-5


def test_too_fast_a_turn_names_the_limit():
    with pytest.raises(ConfigError, match="turn_rate_rad_s=3 turns 1.2 rad per stride"):
        WholeBodyOptions(**FAST, turn_rate_rad_s=3.0)
    with pytest.raises(ConfigError, match="turn_rate_rad_s"):
        WholeBodyOptions(**FAST, turn_rate_rad_s=9.0)
