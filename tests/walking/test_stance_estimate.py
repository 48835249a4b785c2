"""The stance estimate's base twist (walking/stance_estimate.py) against Pinocchio's own kinematics, and the DCM
estimate of a pushed walk against MuJoCo's truth."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.walking.stance_estimate import base_twist


def _leg_model(spec):
    from bipedlab.dynamics.pinocchio_model import build_model
    from bipedlab.walking.ik import LegModel

    return LegModel.build(build_model(spec))


@pytest.mark.parametrize("pivot", [None, (0.07, -0.04, 0.0), (-0.05, 0.02, 0.0)])
def test_the_pivot_of_the_stance_sole_is_at_rest(prototype17, pivot):
    """With the base's rotation rate given, the twist leaves the named point of the sole (its centre, or ``pivot`` in
    the sole frame) at rest by Pinocchio's frame velocity, and the base turns at that rate; the sole's centre moves
    when the pivot is off it and the sole turns."""
    legs = _leg_model(prototype17)
    m, d = legs.model, legs.model.createData()
    rng = np.random.default_rng(3)
    q = pin.neutral(m)
    q[legs.q_index] = 0.2 * rng.standard_normal(len(legs.q_index))
    R_prev = np.eye(3)
    w_true = np.array([0.4, -0.3, 5.0])  # a sole spinning about the vertical, as pushed soles do
    dt = 1e-3
    R = R_prev @ pin.exp3(w_true * dt)
    q[3:7] = pin.Quaternion(R).coeffs()
    fid = legs.foot_frames[0]
    J = pin.computeFrameJacobian(m, d, q, fid, pin.ReferenceFrame.LOCAL)
    joint_v = rng.standard_normal(m.nv - 6)
    tw = base_twist(J, joint_v, R_prev=R_prev, R=R, dt=dt, pivot=None if pivot is None else np.array(pivot))
    np.testing.assert_allclose(tw[3:], w_true, atol=1e-9)
    v = np.concatenate((tw, joint_v))
    pin.forwardKinematics(m, d, q, v)
    vel = pin.getFrameVelocity(m, d, fid, pin.ReferenceFrame.LOCAL)
    r = np.zeros(3) if pivot is None else np.array(pivot)
    np.testing.assert_allclose(vel.linear + np.cross(vel.angular, r), 0.0, atol=1e-9)
    if pivot is not None:
        assert np.linalg.norm(vel.linear) > 0.05  # the centre moves: omega x (centre - pivot)
    # without a rate the whole sole is at rest, wherever the pivot
    still = base_twist(J, joint_v)
    pin.forwardKinematics(m, d, q, np.concatenate((still, joint_v)))
    np.testing.assert_allclose(pin.getFrameVelocity(m, d, fid, pin.ReferenceFrame.LOCAL).vector, 0.0, atol=1e-9)


def _pushed(overrides: str, direction: float = 0.0, phase: str = "late_single", dv: float = 0.2) -> dict:
    from bipedlab.experiments.walk_push import WalkPushConfig, _walk

    cfg = WalkPushConfig(walk=tuple(w for w in overrides.split(",") if w), workers=1)
    return _walk(("prototype17", True, direction, phase, dv, cfg))


def test_the_dcm_estimate_holds_through_a_spinning_stance_sole():
    """prototype17 at 0.3 m/s pushed forwards (Delta v 0.15 m/s, 0.1 s, late in step 3's single support, step adjustment
    on): after the push the stance soles spin about the vertical on their CoP. Taking the sole's centre at rest, and in
    double support going through the sole nearer the plan's ZMP even when it is in the air, the DCM estimate is 4 cm off
    the true DCM relative to the stance sole (p95 after the push) and the walk falls; with the CoP as the pivot and the
    loaded sole it stays within 1.5 cm (0.6 cm) and the walk stands (walk-push's probe: the truth read by the
    experiment, not the controller). Measured on App. A's drives (2026-12-22); at 0.2 m/s both walks fall there, the
    estimates 1.0 and 3.6 cm off; on the former typed spec (12 N m, 0.01 kg m^2) the 0.2 m/s push was the one that
    told them apart: 0.8 cm and standing against 8.2 cm and falling."""
    new = _pushed("stance_pivot_cop=true,estimate_loaded_sole=true", dv=0.15)
    assert new["survived"], new
    assert new["dcm_error_p95_m"] < 0.015 and new["dcm_error_max_m"] < 0.05, new
    old = _pushed("stance_pivot_cop=false,estimate_loaded_sole=false", dv=0.15)
    assert not old["survived"], old
    assert old["dcm_error_p95_m"] > 3 * new["dcm_error_p95_m"], (old, new)
    assert math.isfinite(old["dcm_error_max_m"])
