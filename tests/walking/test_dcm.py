"""The DCM of a piecewise-linear ZMP plan, footstep plans and the walk parameters derived from a robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.walking.dcm import DcmPlan, ZmpSegment
from bipedlab.walking.footsteps import LEFT, RIGHT, Footstep, StepPlan, VelocityCommand, plan_footsteps

OMEGA = math.sqrt(9.81 / 0.4)


def _plan(rng: np.random.Generator, n: int = 6) -> DcmPlan:
    t, segs, p = 0.0, [], rng.normal(size=2) * 0.1
    for _ in range(n):
        dur = rng.uniform(0.05, 0.4)
        q = p + rng.normal(size=2) * 0.1 if rng.random() < 0.5 else p
        segs.append(ZmpSegment(t, t + dur, p, q))
        t, p = t + dur, q
    return DcmPlan(segs, OMEGA)


@pytest.mark.parametrize("seed", range(5))
def test_dcm_obeys_its_dynamics_and_is_continuous(seed):
    """xi' = omega (xi - p) by finite differences, on random plans, and xi continuous at the segment ends."""
    plan = _plan(np.random.default_rng(seed))
    h = 1e-6
    for seg in plan.segments:
        for t in np.linspace(seg.t0 + 2 * h, seg.t1 - 2 * h, 5):
            xi, xi_dot = plan.dcm(t)
            fd = (plan.dcm(t + h)[0] - plan.dcm(t - h)[0]) / (2 * h)
            np.testing.assert_allclose(fd, OMEGA * (xi - plan.zmp(t)), atol=1e-5)
            np.testing.assert_allclose(xi_dot, fd, atol=1e-5)
        np.testing.assert_allclose(plan.dcm(seg.t1 - 1e-9)[0], plan.dcm(seg.t1 + 1e-9)[0], atol=1e-7)


def test_dcm_ends_at_rest_over_the_last_zmp():
    plan = _plan(np.random.default_rng(9))
    end = plan.segments[-1].p1
    np.testing.assert_allclose(plan.dcm(plan.t_end)[0], end, atol=1e-12)
    np.testing.assert_allclose(plan.dcm(plan.t_end + 5.0)[0], end)
    # a ZMP held still: the bounded DCM is the ZMP itself
    p = np.array([0.3, -0.1])
    still = DcmPlan([ZmpSegment(0.0, 1.0, p, p)], OMEGA)
    np.testing.assert_allclose(still.dcm(0.5)[0], p, atol=1e-12)


def test_dcm_plan_rejects_bad_input():
    with pytest.raises(ConfigError, match="at least one"):
        DcmPlan([], OMEGA)
    with pytest.raises(ConfigError, match="omega"):
        DcmPlan([ZmpSegment(0, 1, np.zeros(2), np.zeros(2))], float("nan"))
    with pytest.raises(ConfigError, match="contiguous"):
        DcmPlan([ZmpSegment(0, 1, np.zeros(2), np.zeros(2)), ZmpSegment(1.5, 2, np.zeros(2), np.zeros(2))], OMEGA)


START = (Footstep(LEFT, 0.0, 0.06), Footstep(RIGHT, 0.0, -0.06))


def test_straight_footsteps_advance_by_speed_times_period_and_close():
    steps = plan_footsteps(VelocityCommand(vx=0.5), 8, start=START, spacing_m=0.12, period_s=0.3)
    assert [s.side for s in steps] == [RIGHT, LEFT] * 4
    x = [s.x for s in steps]
    assert x[0] == pytest.approx(0.075)  # the first step starts from rest: half its advance
    np.testing.assert_allclose(np.diff(x[:-1]), 0.15)
    assert x[-1] == pytest.approx(x[-2])  # the last step closes the feet
    assert {round(abs(s.y), 9) for s in steps} == {0.06}


def test_turning_in_place_and_side_steps():
    turn = plan_footsteps(VelocityCommand(yaw_rate=0.5), 6, start=START, spacing_m=0.12, period_s=0.4)
    assert turn[0].side == LEFT  # a left turn opens with the left foot
    yaws = [s.yaw for s in turn]
    assert yaws[-1] == pytest.approx(0.1 + 4 * 0.2)
    centre = np.mean([[s.x, s.y] for s in turn[-2:]], axis=0)
    np.testing.assert_allclose(centre, 0.0, atol=1e-12)  # in place
    side = plan_footsteps(VelocityCommand(vy=0.1), 5, start=START, spacing_m=0.12, period_s=0.4)
    assert side[0].side == LEFT and side[0].y > 0.06
    assert min(abs(a.y - b.y) for a, b in zip(side, side[1:])) >= 0.12 - 0.04 - 1e-9


def test_step_plan_zmp_is_contiguous_and_rests_between_the_feet():
    steps = plan_footsteps(VelocityCommand(vx=0.3), 5, start=START, spacing_m=0.12, period_s=0.35)
    plan = StepPlan.timed(START, steps, t0=0.0, shift_s=0.5, single_support_s=0.3, double_support_s=0.05, stop_s=0.5)
    segs = plan.zmp_segments()
    for a, b in zip(segs, segs[1:]):
        assert a.t1 == pytest.approx(b.t0)
        np.testing.assert_allclose(a.p1, b.p0)
    last = plan.feet_before(len(steps))
    np.testing.assert_allclose(segs[-1].p1, 0.5 * (last[0].xy + last[1].xy))
    k, single = plan.step_at(plan.ss_start[2] + 0.01)
    assert (k, single) == (2, True)
    np.testing.assert_allclose(DcmPlan(segs, OMEGA).zmp(plan.ss_start[2] + 0.1), plan.stance(2).xy)


def test_bad_command_and_step_count():
    with pytest.raises(ConfigError, match="vx"):
        VelocityCommand(vx=float("inf"))
    with pytest.raises(ConfigError, match="steps"):
        plan_footsteps(VelocityCommand(), 0, start=START, spacing_m=0.1, period_s=0.3)


def test_an_adjusted_step_may_use_the_whole_step_length(prototype17):
    """The reach bounds the stance-to-landing distance by ``max_step_length_m`` (not half of it: that shortened every
    step of a walk at 0.3 m/s from 0.10 to 0.076 m), and keeps the landing on its own side of the stance sole."""
    from bipedlab.sim.dcm_walk import walk_params
    from bipedlab.walking.step_adjustment import reachable

    p = walk_params(prototype17, speed_m_s=0.3)
    stance = Footstep(LEFT, 0.2, 0.05, 0.0)
    step = p.step_period_s * 0.3
    assert step < p.max_step_length_m
    inside = reachable(np.array([0.2 + step, 0.05 - p.foot_spacing_m]), stance, RIGHT, p)
    np.testing.assert_allclose(inside, [0.2 + step, 0.05 - p.foot_spacing_m])
    far = reachable(np.array([0.2 + 2 * p.max_step_length_m, 0.3]), stance, RIGHT, p)  # too far, and across the stance sole
    np.testing.assert_allclose(far, [0.2 + p.max_step_length_m, 0.05 - p.min_foot_spacing_m])
    back = reachable(np.array([0.2 - 2 * p.max_step_length_m, 0.05 - 1.0]), stance, RIGHT, p)
    np.testing.assert_allclose(back, [0.2 - p.max_step_length_m, 0.05 - p.max_step_width_m])


@pytest.mark.parametrize("name", ["single_support_s", "double_support_s", "shift_s", "stop_s", "min_single_support_s"])
def test_phase_durations_are_bounded(prototype17, name):
    """A phase of 1e308 s is no walk: one error line naming the key and its bound, before anything runs (the CLI
    fuzzer found `walk --set shift_s=1e308` running unbounded until the progress bar's ETA overflowed)."""
    from bipedlab.sim.dcm_walk import walk_params
    from bipedlab.walking.dcm_params import MAX_PHASE_S

    with pytest.raises(ConfigError, match=rf"`{name}` must be at most {MAX_PHASE_S:g} s"):
        walk_params(prototype17, {name: 1e308}, speed_m_s=0.3)
    walk_params(prototype17, {"shift_s": MAX_PHASE_S}, speed_m_s=0.3)  # the bound itself is allowed


def test_an_appended_step_keeps_the_zmp_plan_up_to_its_time():
    """A recovery step appended in the closing stand: the ZMP plan before its time is the one the robot followed, the
    ZMP is continuous there, moves to the new stance sole over one double support and rests between the feet after."""
    steps = plan_footsteps(VelocityCommand(vx=0.3), 4, start=START, spacing_m=0.12, period_s=0.35)
    plan = StepPlan.timed(START, steps, t0=0.0, shift_s=0.5, single_support_s=0.3, double_support_s=0.05, stop_s=0.5)
    before = DcmPlan(plan.zmp_segments(), OMEGA)
    t = plan.ss_end[-1] + 0.2  # in the closing double support / stop
    with pytest.raises(ConfigError, match="appended after"):
        plan.append_step(Footstep(LEFT, 0.5, 0.1), plan.ss_end[-1] - 0.1, single_support_s=0.3)
    k = plan.append_step(Footstep(LEFT, 0.5, 0.1), t, single_support_s=0.25)
    assert k == 4 and plan.appended == 1 and plan.ss_start[k] == pytest.approx(t + 0.05) and plan.ss_end[k] == pytest.approx(t + 0.3)
    after = DcmPlan(plan.zmp_segments(), OMEGA)
    for tt in np.linspace(0.0, t, 40):
        np.testing.assert_allclose(after.zmp(tt), before.zmp(tt), atol=1e-12)
    segs = plan.zmp_segments()
    for a, b in zip(segs, segs[1:]):
        assert a.t1 == pytest.approx(b.t0)
        np.testing.assert_allclose(a.p1, b.p0, atol=1e-12)
    np.testing.assert_allclose(after.zmp(plan.ss_start[k] + 0.1), plan.stance(k).xy)  # the right sole carries the step
    np.testing.assert_allclose(after.zmp(plan.t_end + 1.0), 0.5 * (np.array([0.5, 0.1]) + plan.stance(k).xy))
    assert plan.step_at(t + 0.01) == (k, False) and plan.step_at(plan.ss_start[k] + 0.01) == (k, True)
    k2 = plan.append_step(Footstep(RIGHT, 0.6, -0.02), plan.t_end + 0.3, single_support_s=0.25)  # a second one, after rest
    assert k2 == 5 and plan.appended == 2
    DcmPlan(plan.zmp_segments(), OMEGA)  # contiguous


def test_a_recovery_step_lands_at_the_capture_point_within_the_reach(prototype17):
    """The capture point after T with the ZMP held: xi_T = p + (xi - p) e^{omega T}; the landing there, unless the reach
    or the stance sole (no crossing) clips it."""
    from bipedlab.sim.dcm_walk import walk_params
    from bipedlab.walking.step_adjustment import recovery_landing

    p = walk_params(prototype17, speed_m_s=0.3)
    stance = Footstep(LEFT, 0.0, 0.06, 0.0)
    zmp, T = np.array([0.03, 0.06]), 0.2
    xi = np.array([0.04, 0.0])
    landing, xi_T = recovery_landing(xi, zmp, stance, RIGHT, p, T)
    np.testing.assert_allclose(xi_T, zmp + (xi - zmp) * math.exp(p.omega * T))
    np.testing.assert_allclose(landing, xi_T)  # reachable: on it
    far, far_T = recovery_landing(np.array([0.2, 0.1]), zmp, stance, RIGHT, p, T)  # far ahead, and across the stance sole
    assert far_T[0] > p.max_step_length_m and far_T[1] > 0.06
    np.testing.assert_allclose(far, [p.max_step_length_m, 0.06 - p.min_foot_spacing_m])


@pytest.mark.parametrize("ramp", [0.1, 0.2, 0.35, 0.5])
def test_plateau_travel_runs_at_its_rate_between_smooth_ramps(ramp):
    """``swing_ramp``'s travel: 0 -> 1, monotone, its rate 1 / (1 - ramp) on the plateau and its second derivative at most
    (pi / 2) / (ramp (1 - ramp)), both continuous and zero at the ends (sampled finely, differenced)."""
    from bipedlab.walking.swing import plateau_blend, travel_share

    s = np.linspace(0.0, 1.0, 20001)
    y = np.array([travel_share(x, ramp) for x in s])
    assert y[0] == 0.0 and y[-1] == pytest.approx(1.0, abs=1e-12) and np.all(np.diff(y) >= -1e-15)
    ds = s[1] - s[0]
    rate = np.diff(y) / ds
    acc = np.diff(rate) / ds
    assert rate.max() == pytest.approx(1.0 / (1.0 - ramp), rel=1e-6)
    assert np.abs(acc).max() <= math.pi / 2 / (ramp * (1.0 - ramp)) * (1 + 1e-3)
    assert rate[0] < 1e-3 and rate[-1] < 1e-3 and np.abs(np.diff(rate)).max() < 1e-2  # no jump in the rate
    assert plateau_blend(-1.0, ramp) == 0.0 and plateau_blend(2.0, ramp) == 1.0
    mid = s[(s > ramp + 1e-3) & (s < 1 - ramp - 1e-3)]
    if len(mid) > 1:  # ramp 0.5: no plateau
        np.testing.assert_allclose(np.gradient([plateau_blend(x, ramp) for x in mid], mid), 1.0 / (1.0 - ramp), rtol=1e-6)


def test_swing_ramp_zero_is_minimum_jerk_and_out_of_range_is_an_error(prototype17):
    from bipedlab.sim.dcm_walk import walk_params
    from bipedlab.walking.swing import min_jerk, swing_foot, travel_share

    for x in np.linspace(-0.1, 1.1, 25):
        assert travel_share(x) == min_jerk(x)
    np.testing.assert_array_equal(swing_foot(0.4, np.zeros(2), np.array([0.2, 0.0]), 0.03, lift=0.1),
                                  swing_foot(0.4, np.zeros(2), np.array([0.2, 0.0]), 0.03, lift=0.1, ramp=0.0))
    assert walk_params(prototype17, speed_m_s=0.3).swing_ramp == 0.0
    for bad in (-0.1, 0.6):
        with pytest.raises(ConfigError, match="`swing_ramp` must be"):
            walk_params(prototype17, {"swing_ramp": bad}, speed_m_s=0.3)
