"""``step_landing_share``: the step adjustment moves a landing so that the plan's rest point follows the DCM error."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.sim.dcm_walk import walk_params
from bipedlab.walking.dcm import DcmPlan
from bipedlab.walking.footsteps import VelocityCommand
from bipedlab.walking.step_adjustment import landing_share


def _controller(spec, **overrides):
    from bipedlab.walking.dcm_controller import DcmWalkingController

    legs = list(spec.legs["left"]) + list(spec.legs["right"])
    params = walk_params(spec, {"step_adjustment": True, **overrides}, speed_m_s=0.3)
    ctrl = DcmWalkingController(build_model(spec), params, joint_names=legs, actuator_names=legs, command=VelocityCommand(vx=0.3), steps=6)
    ctrl.reset(0.0)
    return ctrl


def test_the_rest_point_follows_a_mid_walk_landing_fully_and_the_closing_one_by_half(prototype17):
    """Mid-walk the rest of the walk moves with the step, and so does the rest point (share 1); the closing step's
    stance sole stays, and the rest point (the middle of the two soles) moves by half the landing's shift."""
    ctrl = _controller(prototype17)
    plan, n = ctrl.plan, len(ctrl.plan.steps)
    for k in range(n):
        np.testing.assert_allclose(landing_share(plan, k, ctrl.params.omega), [1.0, 1.0] if k < n - 1 else [0.5, 0.5], atol=1e-9)
    rest = DcmPlan(plan.zmp_segments(), ctrl.params.omega)
    np.testing.assert_allclose(rest.dcm(rest.t_end)[0], 0.5 * (plan.steps[-1].xy + plan.steps[-2].xy), atol=1e-12)  # the plan is untouched


def _closing_landing(spec, share: bool, error: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closing step's landing after one adjustment late in its single support with the DCM ``error`` [m] off the
    plan's, and the landing before it."""
    ctrl = _controller(spec, step_landing_share=share)
    plan = ctrl.plan
    k = len(plan.steps) - 1
    t = plan.ss_start[k] + 0.5 * (plan.ss_end[k] - plan.ss_start[k])
    p_nom = plan.steps[k].xy.copy()
    xi = np.asarray(ctrl.dcm_plan.dcm(t)[0]) + error
    ctrl._adjust(t, k, xi, np.asarray(ctrl.dcm_plan.zmp(t)), single=True)
    return plan.steps[k].xy.copy(), p_nom


@pytest.mark.parametrize("error", [(-0.012, 0.0), (0.0, 0.008), (0.0, -0.008)])
def test_the_closing_step_moves_twice_as_far_with_the_share(prototype17, error):
    """A DCM error late in the closing step's single support: without the share the landing moves by the predicted
    error beyond the ankle's band; with it by twice that (the rest point by the error itself)."""
    err = np.array(error)
    off, p_nom = _closing_landing(prototype17, False, err)
    on, p_nom_on = _closing_landing(prototype17, True, err)
    np.testing.assert_allclose(p_nom, p_nom_on)
    moved = off - p_nom
    assert np.linalg.norm(moved) > 2e-3  # beyond the band: the step moves
    np.testing.assert_allclose(on - p_nom, 2.0 * moved, atol=1e-9)
    assert float(np.dot(moved, err)) > 0  # toward the error


def test_a_mid_walk_step_moves_alike_with_or_without_the_share(prototype17):
    """Mid-walk the share is 1: the option leaves the adjustment as it was (every later step moved with it)."""
    ctrl_off, ctrl_on = _controller(prototype17), _controller(prototype17, step_landing_share=True)
    p_nom = ctrl_off.plan.steps[2].xy.copy()
    for ctrl in (ctrl_off, ctrl_on):
        plan = ctrl.plan
        t = plan.ss_start[2] + 0.5 * (plan.ss_end[2] - plan.ss_start[2])
        ctrl._adjust(t, 2, np.asarray(ctrl.dcm_plan.dcm(t)[0]) + np.array((-0.012, 0.008)), np.asarray(ctrl.dcm_plan.zmp(t)), single=True)
    assert np.linalg.norm(ctrl_off.plan.steps[2].xy - p_nom) > 2e-3  # the step moved
    np.testing.assert_allclose([s.xy for s in ctrl_on.plan.steps], [s.xy for s in ctrl_off.plan.steps], atol=1e-12)
