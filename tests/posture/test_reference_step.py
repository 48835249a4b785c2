"""The 6 s reference step by whole-body IK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot
from bipedlab.posture.reference_step import StepParams, build_reference_step


@pytest.fixture(scope="module")
def step(prototype17):
    model = build_model(prototype17)
    return model, build_reference_step(model, StepParams(sample_dt=0.02))


def test_the_ik_meets_its_goals_along_the_step(step):
    model, ref = step
    m, data = model.model, model.data()
    l_id, r_id = model.frame_id("l_foot"), model.frame_id("r_foot")
    pin.framesForwardKinematics(m, data, ref.q[0])
    left0 = data.oMf[l_id].translation.copy()
    for k in range(0, len(ref.t), 10):
        q = ref.q[k]
        pin.framesForwardKinematics(m, data, q)
        np.testing.assert_allclose(data.oMf[l_id].translation, left0, atol=1e-4)
        np.testing.assert_allclose(data.oMf[r_id].translation, ref.swing[k], atol=1e-4)
        np.testing.assert_allclose(data.oMf[r_id].rotation, np.eye(3), atol=1e-4)
        np.testing.assert_allclose(pin.centerOfMass(m, data, q), ref.com[k], atol=1e-4)


def test_phases_and_mirror_pose(step):
    _, ref = step
    t3 = np.argmin(np.abs(ref.t - 3.0))
    assert ref.t[-1] == pytest.approx(6.0)
    assert not ref.support_phase[t3 - 1] and ref.support_phase[t3 + 1]
    np.testing.assert_allclose(ref.com[t3, :2], ref.com[-1, :2], atol=1e-9)  # CoM over the support foot from t = 3 s
    # swing foot: from -d to +d about its start line, on the ground at both ends
    assert ref.swing[t3, 0] - ref.swing[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert ref.swing[-1, 0] - ref.swing[t3, 0] == pytest.approx(0.08, abs=1e-9)
    assert ref.swing[0, 2] == pytest.approx(ref.swing[-1, 2], abs=1e-9)
    assert np.max(ref.swing[:, 2]) - ref.swing[0, 2] == pytest.approx(0.03, abs=1e-3)


def test_bad_input(prototype17):
    with pytest.raises(ConfigError, match="single_support_s must be > 0"):
        StepParams(single_support_s=0.0)
    with pytest.raises(ConfigError, match="floating base and legs"):
        build_reference_step(build_model(get_robot("scara4")), StepParams(support="l_foot", swing="r_foot"))
