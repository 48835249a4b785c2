"""``soft_landing``: a sole that touches down before its swing reference reaches the floor keeps a continuous reference."""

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
    returns the touch-down time, the swing reference's height then, and the sole's side."""
    plan = ctrl.plan
    t = plan.ss_start[k] + share * (plan.ss_end[k] - plan.ss_start[k])
    side = plan.steps[k].side
    z = ctrl._tasks(t, k, True, np.zeros(3)).feet[side].pos[2]
    fz = np.zeros(2)
    fz[side] = fz[1 - side] = 0.5 * ctrl.mass * 9.81
    ctrl._touchdown(t, k, True, fz)
    assert plan.ss_end[k] == t  # the single support ended at the touch-down
    return t, z, side


def test_an_early_touchdown_lowers_the_sole_reference_from_where_it_touched(prototype17):
    """With ``soft_landing`` the landed sole's IK target starts at the swing reference's height at the touch-down and
    descends onto its footprint at ``LANDING_SPEED_M_S``; without it the target is on the floor at once."""
    from bipedlab.walking.dcm_controller import LANDING_SPEED_M_S

    ctrl = _controller(prototype17, soft_landing=True)
    t, z0, side = _early_touchdown(ctrl)
    assert z0 > 0.01  # the reference was well above the floor
    k, single = ctrl.plan.step_at(t)
    assert not single
    com = np.zeros(3)
    zs = [ctrl._tasks(t + i * ctrl.dt, k, False, com).feet[side].pos[2] for i in range(200)]
    assert abs(zs[0] - z0) < 1e-12  # continuous at the touch-down
    rate = np.diff(zs) / ctrl.dt
    assert np.all(rate <= 1e-9) and np.all(rate >= -LANDING_SPEED_M_S - 1e-9)
    assert zs[-1] == 0.0  # on the floor once lowered (200 ticks: 0.8 s)
    assert ctrl._tasks(t, k, False, com).feet[1 - side].pos[2] == 0.0  # the other sole stays where it is

    hard = _controller(prototype17)
    t, _, side = _early_touchdown(hard)
    k, _ = hard.plan.step_at(t)
    assert hard._tasks(t, k, False, com).feet[side].pos[2] == 0.0


def test_the_lowering_ends_when_the_sole_swings_again(prototype17):
    """The landed sole's reference is lowered until that sole swings again: in its next single support it follows its
    swing, and after that step's landing it is on its footprint, however high the early touch-down's reference was."""
    ctrl = _controller(prototype17, soft_landing=True)
    t, _, side = _early_touchdown(ctrl, k=1)
    plan, com = ctrl.plan, np.zeros(3)
    k = next(i for i in range(2, len(plan.steps)) if plan.steps[i].side == side)
    ctrl._landing[side] = (t, 1.0, 1)  # a reference 1 m up: still far from down at any later time
    before = plan.ss_start[k] - 1e-3  # the double support before the sole's next step
    assert plan.step_at(before) == (k, False)
    assert ctrl._tasks(before, k, False, com).feet[side].pos[2] > 0.5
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
