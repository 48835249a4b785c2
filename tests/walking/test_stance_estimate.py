"""The compiled stance estimate (walking/stance_estimate.py, native/stance_estimate.hpp) against its Python twin
(tests/walking/_stance_reference.py) over a real walk's ticks, the twist law against Pinocchio's own kinematics, and the
DCM estimate of a pushed walk against MuJoCo's truth."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.walking.stance_estimate import StanceEstimator, StanceInput

from ._stance_reference import StanceEstimateTwin


def _leg_model(spec):
    from bipedlab.dynamics.pinocchio_model import build_model
    from bipedlab.walking.ik import LegModel

    return LegModel.build(build_model(spec))


def _imu_reading(legs, joint_q: np.ndarray, R_base: np.ndarray, imu_frame: str) -> np.ndarray:
    """The IMU's orientation (w, x, y, z) when the base has the orientation ``R_base`` at the joint angles ``joint_q``."""
    m, d = legs.model, legs.model.createData()
    q = pin.neutral(m)
    q[legs.joint_q_index] = joint_q
    pin.framesForwardKinematics(m, d, q)
    x, y, z, w = pin.Quaternion(R_base @ d.oMf[m.getFrameId(imu_frame)].rotation).coeffs()
    return np.array([w, x, y, z])


@pytest.mark.parametrize("pivot", [None, (0.07, -0.04, 0.0), (-0.05, 0.02, 0.0)])
def test_the_pivot_of_the_stance_sole_is_at_rest(prototype17, pivot):
    """With the base's rotation rate from the IMU, the compiled estimate leaves the named point of the sole (its centre,
    or ``pivot`` in the sole frame) at rest by Pinocchio's frame velocity, and the base turns at that rate; the sole's
    centre moves when the pivot is off it and the sole turns. Without the rate the whole sole is at rest."""
    legs = _leg_model(prototype17)
    m, d = legs.model, legs.model.createData()
    est = StanceEstimator(legs, imu_frame=prototype17.imu)
    rng = np.random.default_rng(3)
    joint_q = 0.2 * rng.standard_normal(len(legs.joint_q_index))
    joint_v = rng.standard_normal(len(legs.joint_v_index))
    R_prev = np.eye(3)
    w_true = np.array([0.4, -0.3, 5.0])  # a sole spinning about the vertical, as pushed soles do
    dt = 1e-3
    R = R_prev @ pin.exp3(w_true * dt)
    fid = legs.foot_frames[0]
    reading = StanceInput(joint_q, joint_v, 0, _imu_reading(legs, joint_q, R, prototype17.imu), np.array([0.1, 0.2, 0.0]), np.eye(3), R_prev, True, dt,
                          None if pivot is None else np.array(pivot), False)
    out = est.estimate(reading)
    np.testing.assert_allclose(out.base_rot, R, atol=1e-12)
    np.testing.assert_allclose(out.v[3:6], w_true, atol=1e-9)
    pin.forwardKinematics(m, d, out.q, out.v)
    np.testing.assert_allclose(pin.updateFramePlacement(m, d, fid).translation, [0.1, 0.2, 0.0], atol=1e-12)  # the sole on its footprint
    vel = pin.getFrameVelocity(m, d, fid, pin.ReferenceFrame.LOCAL)
    r = np.zeros(3) if pivot is None else np.array(pivot)
    np.testing.assert_allclose(vel.linear + np.cross(vel.angular, r), 0.0, atol=1e-9)
    if pivot is not None:
        assert np.linalg.norm(vel.linear) > 0.05  # the centre moves: omega x (centre - pivot)
    # without a rate the whole sole is at rest, wherever the pivot
    still = est.estimate(reading._replace(rate_from_imu=False))
    pin.forwardKinematics(m, d, still.q, still.v)
    np.testing.assert_allclose(pin.getFrameVelocity(m, d, fid, pin.ReferenceFrame.LOCAL).vector, 0.0, atol=1e-9)
    pin.centerOfMass(m, d, still.q, still.v)
    np.testing.assert_allclose(still.com, d.com[0], atol=1e-12)
    np.testing.assert_allclose(still.vcom, d.vcom[0], atol=1e-12)


def test_bad_readings_are_one_line_errors(prototype17):
    legs = _leg_model(prototype17)
    est = StanceEstimator(legs, imu_frame=prototype17.imu)
    n = len(legs.joint_q_index)
    ok = StanceInput(np.zeros(n), np.zeros(n), 0, np.full(4, np.nan), np.zeros(3), np.eye(3), np.eye(3), False, 0.004, None, False)
    with pytest.raises(ValueError, match="one entry per joint"):
        est.estimate(ok._replace(joint_q=np.zeros(n - 1)))
    with pytest.raises(ValueError, match="ref must be 0"):
        est.estimate(ok._replace(ref=2))


def _recorded_readings(setup, every: int = 3):
    """The DCM walk's estimator and every ``every``-th reading it was given (with what it answered), as the walk ran."""
    from bipedlab.sim.dcm_walk import build_dcm_walk, run_dcm_walk

    sim = build_dcm_walk(setup)
    est = sim.controller.stance
    readings, estimate = [], est.estimate

    def recording(reading):
        out = estimate(reading)
        readings.append((reading._replace(joint_q=reading.joint_q.copy(), joint_v=reading.joint_v.copy()), out))
        return out

    est.estimate = recording
    run_dcm_walk(setup, sim=sim)
    del est.estimate
    return est, readings[::every]


@pytest.mark.parametrize("overrides", [{}, {"stance_pivot_cop": True, "estimate_loaded_sole": True}, {"base_rate_from_imu": False}],
                         ids=["defaults", "cop-pivot", "no-imu-rate"])
def test_compiled_equals_the_python_twin_on_a_walks_ticks(overrides):
    """Every third reading of prototype17's 2-step walk at 0.3 m/s, estimated again by the compiled code and the
    Python twin: the same configuration, velocity, CoM and footprint to round-off."""
    from bipedlab.sim.dcm_walk import DcmWalkSetup
    from bipedlab.walking.footsteps import VelocityCommand

    est, readings = _recorded_readings(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.3), steps=2, overrides=overrides))
    twin = StanceEstimateTwin(est.setup)
    assert len(readings) > 100 and {r.ref for r, _ in readings} == {0, 1}
    assert any(r.rate_from_imu and r.dt > 0 for r, _ in readings) == overrides.get("base_rate_from_imu", True)
    if overrides.get("stance_pivot_cop"):
        assert any(r.pivot is not None for r, _ in readings)
    for reading, during in readings:
        a, b = est.estimate(reading), twin.estimate(reading)
        for x in (a, during):
            for name in ("q", "v", "base_rot", "com", "vcom", "footprint_rot", "sole_z"):
                scale = max(1.0, float(np.max(np.abs(getattr(b, name)))))
                np.testing.assert_allclose(getattr(x, name), getattr(b, name), rtol=0, atol=1e-12 * scale, err_msg=name)
            assert x.footprint_turned == b.footprint_turned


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
