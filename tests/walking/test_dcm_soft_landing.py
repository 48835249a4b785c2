"""``soft_landing``: a sole that touches down before its planned touch-down keeps a continuous reference."""

from __future__ import annotations

import math

import numpy as np

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk, walk_params
from bipedlab.walking.footsteps import VelocityCommand


def _controller(spec, **overrides):
    from bipedlab.walking.dcm_controller import DcmWalkingController

    legs = list(spec.legs["left"]) + list(spec.legs["right"])
    params = walk_params(spec, overrides, speed_m_s=0.3)
    ctrl = DcmWalkingController(build_model(spec), params, joint_names=legs, actuator_names=legs, command=VelocityCommand(vx=0.3), steps=4)
    ctrl.reset(0.0)
    return ctrl


def _early_touchdown(ctrl, k: int = 1, share: float = 0.72):
    """Step ``k``'s swing sole touches the floor at ``share`` of its single support (its reference still in the air):
    returns the touch-down time, the swing reference's height then, the sole's side and the planned touch-down."""
    plan = ctrl.plan
    t_end = plan.ss_end[k]
    t = plan.ss_start[k] + share * (t_end - plan.ss_start[k])
    side = plan.steps[k].side
    z = ctrl._tasks(t, k, True, np.zeros(3)).feet[side].pos[2]
    fz = np.zeros(2)
    fz[side] = fz[1 - side] = 0.5 * ctrl.mass * 9.81
    ctrl._touchdown(t, k, True, fz)
    assert plan.ss_end[k] == t  # the single support ended at the touch-down
    return t, z, side, t_end


def test_an_early_touchdown_lowers_the_sole_reference_on_its_planned_path(prototype17):
    """With ``soft_landing`` the landed sole's IK target goes on down from the swing reference's height at the touch-down,
    on the swing's height profile, and is on the floor at the planned touch-down or, when the next single support (the
    landed sole then carries the robot) starts before that, at its start; without it the target is on the floor at once."""
    for share in (0.72, 0.9):
        ctrl = _controller(prototype17, soft_landing=True)
        t, z0, side, t_end = _early_touchdown(ctrl, share=share)
        plan = ctrl.plan
        t_floor = min(t_end, plan.ss_start[2])
        assert z0 > 0.001  # the reference was above the floor
        com = np.zeros(3)
        ts = np.arange(t, t_end + 0.1, ctrl.dt)
        zs = np.array([ctrl._tasks(ti, *plan.step_at(ti), com).feet[side].pos[2] for ti in ts])
        assert abs(zs[0] - z0) < 1e-12  # continuous at the touch-down
        assert np.all(np.diff(zs) <= 1e-12)  # only down
        assert np.all(zs[ts >= t_floor] == 0.0) and np.all(zs[ts < t_floor - 0.01] > 0.0)  # on the floor by then
        assert (t_floor < t_end) == (share == 0.72)  # the early one reaches the floor at the next single support's start
    k, _ = plan.step_at(t)
    assert ctrl._tasks(t, k, False, com).feet[1 - side].pos[2] == 0.0  # the other sole stays where it is

    hard = _controller(prototype17)
    t, _, side, _ = _early_touchdown(hard)
    k, _ = hard.plan.step_at(t)
    assert hard._tasks(t, k, False, com).feet[side].pos[2] == 0.0


def test_the_lowering_ends_when_the_sole_swings_again(prototype17):
    """The landed sole's reference is lowered until that sole swings again: in its next single support it follows its
    swing, and after that step's landing it is on its footprint, however long the early touch-down's lowering was."""
    ctrl = _controller(prototype17, soft_landing=True)
    t, _, side, _ = _early_touchdown(ctrl, k=1)
    plan, com = ctrl.plan, np.zeros(3)
    k = next(i for i in range(2, len(plan.steps)) if plan.steps[i].side == side)
    ctrl._landing[side] = (1, t - 0.1, t + 100.0, t, t + 100.0)  # a lowering planned to last 100 s: still far from down at any later time
    before = plan.ss_start[k] - 1e-3  # the double support before the sole's next step
    assert plan.step_at(before) == (k, False)
    assert ctrl._tasks(before, k, False, com).feet[side].pos[2] > 0.0
    mid = plan.ss_start[k] + 0.5 * (plan.ss_end[k] - plan.ss_start[k])
    np.testing.assert_allclose(ctrl._tasks(mid, k, True, com).feet[side].pos[2], ctrl.params.step_height_m * math.sin(math.pi * 0.5) ** 2, rtol=1e-9)
    after = plan.ss_end[k] + 1e-3
    assert plan.step_at(after) == (k + 1, False)
    assert ctrl._tasks(after, k + 1, False, com).feet[side].pos[2] == 0.0


def _pushed_backwards_in_double_support(soft: bool):
    """walk-push's walk (prototype17, 0.3 m/s, 8 steps, step adjustment on) pushed backwards (180 deg) with Delta v 0.1 m/s
    for 0.1 s in the double support after step 3."""
    from bipedlab.experiments.walk_push import PUSH_S, _push_time
    from bipedlab.sim.sensors import Push

    over = {"step_adjustment": True, "soft_landing": soft}
    base = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.3), steps=8, overrides=over)
    sim = build_dcm_walk(base)
    mass = float(sim.plant.model.body_mass.sum())
    push = Push(t_s=_push_time(sim.controller.plan, 3, "double"), duration_s=PUSH_S, force=(-0.1 * mass / PUSH_S, 0.0, 0.0), body=sim.plant.spec.trunk)
    return run_dcm_walk(DcmWalkSetup(robot="prototype17", command=base.command, steps=8, overrides=over, pushes=(push,)), sim=sim)


def test_a_backward_double_support_push_that_fell_in_the_stop_now_stands():
    """Without ``soft_landing`` the closing step touches down early (the stance knee at its drive's torque limit has
    yielded), its reference jumps to the floor, the landed leg kicks the body onto the other sole's edge and the robot
    topples in the stop, after all 8 steps; with it the walk stands (docs/walking.md, Pushes)."""
    hard = _pushed_backwards_in_double_support(False)
    assert hard.fell and hard.steps_completed == 8 and hard.fall_time_s > hard.plan.ss_end[-1]
    soft = _pushed_backwards_in_double_support(True)
    assert not soft.fell, soft.cause
    assert soft.steps_completed == 8


def test_a_sideways_push_toward_the_swing_sole_still_stands():
    """prototype17, 6 steps at 0.3 m/s, pushed sideways (1.5 N s) late in step 3's single support (the walk of the DCM
    estimate's lateral push test, which stands without the option): it stands with ``soft_landing`` too. (A slower
    lowering, at the inverse dynamics' 0.1 m/s landing speed, left the leg the robot falls onto short, and this walk fell.)"""
    from tests.walking._pushed_walks import lateral_push_walk

    out, _ = lateral_push_walk(soft_landing=True)
    assert not out.fell, out.cause
    assert out.steps_completed == 6
