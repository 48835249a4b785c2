"""Plant-side evaluation of ch4-walk: the ZMP from the foot F/T sensors on the real MuJoCo plant."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bipedlab.experiments._ch4_eval import cop_in_support_frame, fell, pelvis_tilt, zmp
from bipedlab.sim.pd_loop import PDLoop, PDLoopParams
from bipedlab.sim.plant import build_plant


@pytest.fixture(scope="module")
def standing(prototype17):
    """prototype17 holding its nominal pose under joint PD for 1 s, and its CoM per tick."""
    plant = build_plant(prototype17)
    joints = tuple(prototype17.joint_names(actuated_only=True))
    loop = PDLoop(plant, PDLoopParams(joints=joints, kp=150.0, kd=1.5, ctrl_dt=0.004))
    data = plant.make_data()
    q0 = loop.read(data).q.copy()
    log = loop.run(data, 1.0, lambda s: q0).arrays()
    com = np.zeros((len(log["t"]), 3))
    d = mujoco.MjData(plant.model)
    for i, q in enumerate(log["qpos"]):
        d.qpos[:] = q
        mujoco.mj_forward(plant.model, d)
        com[i] = d.subtree_com[0]
    return plant, log, com


def test_static_zmp_is_the_com_projection_and_inside_both_feet(standing):
    plant, log, com = standing
    p, margin, extra = zmp(plant, log)
    still = (log["t"] > 0.6) & (log["t"] < log["t"][-3])  # past the landing transient (it still sways); no end-point differences
    assert np.all(extra["contact"]["l_foot"][still]) and np.all(extra["contact"]["r_foot"][still])
    # point-mass ZMP of the swaying body, p = c_xy - (c_z / g) c_xy'' (angular momentum neglected)
    acc = np.gradient(np.gradient(com[:, :2], log["t"], axis=0), log["t"], axis=0)
    expected = com[:, :2] - com[:, 2:3] / 9.81 * acc
    np.testing.assert_allclose(p[still], expected[still], atol=1.5e-3)
    assert np.ptp(p[still, 0]) > 2e-3  # it does sway: the comparison is not with a constant
    assert np.all(margin[still] > 0.01)  # well inside the hull of the two soles
    assert not fell(log)
    assert np.max(pelvis_tilt(log["qpos"])[1]) < 0.05


def test_cop_in_the_support_frame_is_symmetric_between_the_feet(standing):
    plant, log, _ = standing
    still = log["t"] > 0.6
    left, right = cop_in_support_frame(plant, log, still, "l_foot"), cop_in_support_frame(plant, log, still, "r_foot")
    # standing symmetric on both feet: the ZMP lies halfway between the soles
    assert left[1] < -0.02 and right[1] > 0.02
    assert left[1] == pytest.approx(-right[1], abs=3e-3)


def test_tilt_of_a_rotated_pelvis():
    angle = 0.4
    qpos = np.zeros((1, 7))
    qpos[0, 3:5] = np.cos(angle / 2), np.sin(angle / 2)  # roll about x
    roll, tilt = pelvis_tilt(qpos)
    assert roll[0] == pytest.approx(angle) and tilt[0] == pytest.approx(angle)
