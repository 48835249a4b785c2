"""The joint PD loop on the MuJoCo plant: rate, dead zone, sensors, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot
from bipedlab.sim.pd_loop import PDLoop, PDLoopParams, dead_zone
from bipedlab.sim.plant import build_plant

JOINTS = ("q1", "q2", "hip", "q4")


@pytest.fixture(scope="module")
def scara_plant():
    return build_plant(get_robot("scara4"))


def test_dead_zone():
    np.testing.assert_allclose(dead_zone(np.array([-0.3, -0.05, 0.0, 0.05, 0.3]), np.full(5, 0.1)), [-0.2, 0.0, 0.0, 0.0, 0.2])


def test_reference_called_once_per_control_tick_and_pose_held(scara_plant):
    loop = PDLoop(scara_plant, PDLoopParams(joints=JOINTS, kp=500.0, kd=50.0, ctrl_dt=0.004))
    data = scara_plant.make_data()
    q0 = loop.read(data).q
    target = q0 + 0.1
    calls = []

    def ref(s):
        calls.append(s.t)
        return target

    log = loop.run(data, 2.0, ref).arrays()
    assert len(calls) == 500
    np.testing.assert_allclose(np.diff(calls), 0.004, atol=1e-9)
    err = np.abs(log["q"] - target).max(axis=1)
    assert err[-1] < 0.01 < err[0]  # no gravity in the plane: the PD settles
    assert np.all(np.isfinite(log["tau"]))


def test_backlash_leaves_the_joint_anywhere_in_the_gap(scara_plant):
    b = 0.05
    loop = PDLoop(scara_plant, PDLoopParams(joints=JOINTS, kp=500.0, kd=50.0, backlash_rad=b))
    data = scara_plant.make_data()
    q0 = loop.read(data).q
    log = loop.run(data, 2.0, lambda s: q0 + 0.2).arrays()
    err = q0 + 0.2 - log["q"][-1]
    assert np.all(np.abs(err) < b + 5e-3)  # no load in the plane: the joints rest inside the gap
    assert np.max(np.abs(log["tau"][-1])) < 0.5 * 500.0 * b  # ... where the P term is (nearly) zero


def test_foot_wrenches_are_read(prototype17):
    plant = build_plant(prototype17)
    loop = PDLoop(plant, PDLoopParams(joints=tuple(prototype17.joint_names(actuated_only=True))))
    s = loop.read(plant.make_data())
    assert set(s.wrenches) == {"l_foot", "r_foot"}
    assert all(w.shape == (6,) for w in s.wrenches.values())


def test_bad_input(scara_plant):
    with pytest.raises(ConfigError, match=r"no actuator for joint\(s\) \['knee'\]"):
        PDLoop(scara_plant, PDLoopParams(joints=("knee",)))
    with pytest.raises(ConfigError, match="not a multiple of the plant timestep"):
        PDLoop(scara_plant, PDLoopParams(joints=JOINTS, ctrl_dt=0.0025))
    with pytest.raises(ConfigError, match="kp must be finite, > 0"):
        PDLoopParams(joints=JOINTS, kp=0.0)
    with pytest.raises(ConfigError, match="backlash_rad must be finite, >= 0"):
        PDLoopParams(joints=JOINTS, backlash_rad=-0.1)
    with pytest.raises(ConfigError, match="joints is empty"):
        PDLoopParams(joints=())


def test_readings_equal_the_plant_sensors(prototype17):
    import mujoco

    plant = build_plant(prototype17)
    data = plant.make_data()
    for _ in range(50):
        mujoco.mj_step(plant.model, data)
    loop = PDLoop(plant, PDLoopParams(joints=tuple(prototype17.joint_names(actuated_only=True))))
    s = loop.read(data)
    np.testing.assert_array_equal(s.q, [plant.sensor(data, f"{j}_pos")[0] for j in loop.params.joints])
    np.testing.assert_array_equal(s.qdot, [plant.sensor(data, f"{j}_vel")[0] for j in loop.params.joints])
    for foot in ("l_foot", "r_foot"):
        np.testing.assert_array_equal(s.wrenches[foot], np.concatenate([plant.sensor(data, f"{foot}_force"), plant.sensor(data, f"{foot}_torque")]))


def test_a_nan_reference_never_reaches_the_joints(scara_plant):
    loop = PDLoop(scara_plant, PDLoopParams(joints=JOINTS, kp=500.0, kd=50.0, ctrl_dt=0.004))
    data = scara_plant.make_data()
    q0 = loop.read(data).q.copy()
    log_ticks = []

    def ref(s):
        log_ticks.append(s.t)
        return q0 if len(log_ticks) < 10 else np.array([q0[0], np.nan, q0[2], q0[3]])

    from bipedlab.sim.pd_loop import LoopLog

    log = LoopLog()
    with pytest.raises(ConfigError, match=r"not finite for joint\(s\) \['q2'\]"):
        loop.run(data, 1.0, ref, log)
    assert len(log.t) == 9 and np.all(np.isfinite(data.ctrl))  # the finished ticks are kept, no NaN was applied
