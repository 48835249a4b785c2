"""Whole-body 3D gait optimization (bipedlab.gait.whole_body) on prototype17, against its own constraints and MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, gravity_vector, solve_whole_body_gait
from bipedlab.gait.whole_body.problem import whole_body_model

FAST = dict(robot="prototype17", speed_m_s=0.3, step_time_s=0.2, nodes=8)  # the fast variant (the 0.5 m/s, 16-node goal is slow)


@pytest.fixture(scope="module")
def model():
    return whole_body_model("prototype17")


@pytest.fixture(scope="module")
def solved():
    return solve_whole_body_gait(WholeBodyOptions(**FAST))


def test_mirror_is_an_involution_that_swaps_the_legs(model):
    M = model.mirror
    np.testing.assert_array_equal(M @ M, np.eye(model.n))
    i, j = model.names.index("l_knee"), model.names.index("r_knee")
    assert M[j, i] == 1 and M[model.names.index("r_hip_roll"), model.names.index("l_hip_roll")] == -1
    pl, _, pr, _ = (np.array(x).ravel() for x in model.feet_pose(model.nominal_q))
    np.testing.assert_allclose(np.array(model.feet_pose(M @ model.nominal_q)[0]).ravel(), pr * [1, -1, 1], atol=1e-12)
    assert model.half_spacing_m == pytest.approx((pl[1] - pr[1]) / 2)


def test_sole_jacobians_match_finite_differences(model):
    rng = np.random.default_rng(4)
    q = model.nominal_q + rng.uniform(-0.3, 0.3, model.n)
    Jl = np.array(model.feet_jacobian(q)[0])
    p0, R0 = (np.array(x) for x in model.feet_pose(q)[:2])
    eps = 1e-6
    for i in range(model.n):
        dq = np.zeros(model.n)
        dq[i] = eps
        p1, R1 = (np.array(x) for x in model.feet_pose(q + dq)[:2])
        S = (R1 @ R0.T - np.eye(3)) / eps
        np.testing.assert_allclose(((p1 - p0) / eps).ravel(), Jl[:3, i], atol=1e-5)
        np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], Jl[3:, i], atol=1e-5)


def test_gravity_as_acceleration_equals_the_rnea_gravity(model):
    q = model.nominal_q + np.random.default_rng(1).uniform(-0.2, 0.2, model.n)
    z, m = np.zeros(model.n), len(model.joints)
    res = np.array(model.dynamics(q, z, z, np.zeros(m), np.zeros(6), gravity_vector(0.0))).ravel()
    np.testing.assert_allclose(res, np.array(model.sym.rnea(q, z, z)).ravel(), atol=1e-10)
    g = gravity_vector(10.0)
    assert np.linalg.norm(g) == pytest.approx(9.81) and g[0] < 0  # uphill along +x pulls back


def test_planar_robot_is_refused():
    with pytest.raises(ModelError, match="needs a floating root"):
        build_whole_body_gait(WholeBodyOptions(robot="planar5-12kg"))


@pytest.mark.parametrize("kwargs, message", [
    (dict(speed_m_s=0.0), "speed_m_s"), (dict(step_time_s=0.01), "step_time_s"), (dict(slope_deg=45.0), "slope_deg"),
    (dict(nodes=3), "nodes"), (dict(cost="fast"), "unknown cost 'fast'"), (dict(motor_lines={"l_knee": (1.0, -2.0)}), "motor_lines"),
])
def test_bad_options_name_the_field(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        WholeBodyOptions(**{**FAST, **kwargs})


def test_unknown_joint_in_motor_lines():
    with pytest.raises(ConfigError, match="unknown joint 'knee'"):
        build_whole_body_gait(WholeBodyOptions(**FAST, motor_lines={"knee": (5.0, 20.0)}))


def test_solution_meets_contact_limits_and_periodicity(solved, model):
    r = solved
    assert r.converged and r.max_violation < 1e-5
    o = r.options
    np.testing.assert_allclose(r.q_full[-1], model.mirror @ r.q_full[0] + np.eye(model.n)[0] * o.step_length_m, atol=1e-6)
    np.testing.assert_allclose(r.v_full[-1], model.mirror @ r.v_full[0], atol=1e-6)
    f, mom = r.wrench[:, :3], r.wrench[:, 3:]
    hx, hy = model.feet["left"].half_size
    tol = 1e-6
    assert (f[:, 2] >= -tol).all()
    assert (np.abs(f[:, :2]) <= o.mu / np.sqrt(2) * f[:, 2:3] + tol).all()
    assert (np.abs(mom[:, 0]) <= hy * f[:, 2] + tol).all() and (np.abs(mom[:, 1]) <= hx * f[:, 2] + tol).all()  # CoP in the sole
    limits = np.array([model.spec.joint(j).effort_limit for j in model.joints])
    assert (np.abs(r.u) <= limits + tol).all()
    # the stance sole: at rest at every node, its pose pinned once (the last node, by periodicity from the swing sole's
    # start); between, the trapezoid lets it slide (1.2 mm at 8 nodes, 0.15 mm at 16)
    for k in range(len(r.t)):
        pl = np.array(model.feet_pose(r.q_full[k])[0]).ravel()
        np.testing.assert_allclose(np.array(model.feet_jacobian(r.q_full[k])[0]) @ r.v_full[k], 0.0, atol=1e-6)
        np.testing.assert_allclose(pl, [0.0, model.half_spacing_m, 0.0], atol=1e-6 if k == len(r.t) - 1 else 2e-3)
    assert np.isfinite(r.dynamics_residual) and r.dynamics_residual > 0  # the collocation error between nodes


@pytest.mark.slow
def test_power_bound_holds(solved):
    opts = WholeBodyOptions(**FAST, power_w=0.8 * float(np.abs(solved.power).max()))
    r = solve_whole_body_gait(opts, warm_start=solved)  # another structure (power group): a cold start
    assert not r.warm_started and np.abs(r.power).max() <= opts.power_w * (1 + 1e-6)


def test_warm_start_from_a_neighbour_is_faster(solved):
    r = solve_whole_body_gait(WholeBodyOptions(**{**FAST, "speed_m_s": 0.32}), warm_start=solved)
    assert r.warm_started and r.iterations < solved.iterations
    assert r.step_length_m == pytest.approx(0.32 * 0.2)


def test_walk_is_continuous_across_steps(solved):
    w = solved.walk(3)
    assert np.all(np.diff(w["t"]) > 0) and list(np.unique(w["stance"])) == [-1, 1]
    N = len(solved.t)
    np.testing.assert_allclose(w["q_full"][N - 1], solved.q_full[-1])  # step 2 starts where step 1 ends
    assert w["q_full"][-1, 0] - w["q_full"][0, 0] == pytest.approx(3 * solved.step_length_m)


def test_replay_in_mujoco_tracks_one_step(solved):
    from bipedlab.sim.gait_replay import WholeBodyReplayParams, replay_whole_body

    rep = replay_whole_body(solved, whole_body_model("prototype17").spec, WholeBodyReplayParams(steps=1))
    assert not rep.fell and rep.max_error_rad < 0.2
    assert rep.qpos.shape[0] == len(rep.t) and np.isfinite(rep.qpos).all()


@pytest.mark.slow
def test_goal_prototype17_half_a_metre_per_second_three_steps_per_second():
    """The issue's goal: 0.5 m/s at 3 steps/s (16 nodes) converges from the automatic guess."""
    r = solve_whole_body_gait(WholeBodyOptions(robot="prototype17", speed_m_s=0.5, step_time_s=0.167, nodes=16))
    assert r.converged and not r.warm_started and r.max_violation < 1e-5


def test_slope_impulse_balances_the_tilted_gravity(solved, model):
    """A periodic step's ground impulse carries the weight: along the slope m g sin(a) T, normal to it m g cos(a) T."""
    import math

    r = solve_whole_body_gait(WholeBodyOptions(**FAST, slope_deg=8.0), warm_start=solved)
    m, g, T = model.mass_kg, 9.81, r.step_time_s
    impulse = np.trapezoid(r.wrench[:, :3], r.t, axis=0)
    assert impulse[0] == pytest.approx(m * g * math.sin(math.radians(8.0)) * T, rel=0.05)
    assert impulse[2] == pytest.approx(m * g * math.cos(math.radians(8.0)) * T, rel=0.01)
    flat = np.trapezoid(solved.wrench[:, 0], solved.t)
    assert abs(flat) < 0.05 * impulse[0]  # on level ground no net push along x


@pytest.mark.slow
def test_motor_lines_hold(solved):
    """B.9 on the legs: |u| <= stall (1 - |qd| / no_load) at every node, with a line that binds."""
    legs = [j for j in solved.joints if "hip" in j or "knee" in j or "ankle" in j]
    peak = {j: float(np.abs(solved.u[:, solved.joints.index(j)]).max()) for j in legs}
    lines = {j: (max(1.2 * peak[j], 0.5), 6.0) for j in legs}
    r = solve_whole_body_gait(WholeBodyOptions(**FAST, motor_lines=lines))
    for j, (stall, no_load) in lines.items():
        k = r.joints.index(j)
        assert (np.abs(r.u[:, k]) <= stall * (1 - np.abs(r.qd[:, k]) / no_load) + 1e-6).all(), j
