"""Every bundled robot builds and simulates 100 steps in MuJoCo without NaN."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bipedlab.sim.plant import build_plant


def test_simulate_100_steps_no_nan(any_robot):
    plant = build_plant(any_robot)
    data = plant.make_data()
    q0 = data.qpos.copy()
    for _ in range(100):
        # hold the nominal pose with a stiff PD through the torque actuators
        for name, a in plant.actuator_index.items():
            e = q0[plant.joint_qpos_index[name]] - data.qpos[plant.joint_qpos_index[name]]
            data.ctrl[a] = 200.0 * e - 5.0 * data.qvel[plant.joint_dof_index[name]]
        mujoco.mj_step(plant.model, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.sensordata))
    assert data.time > 0.09


def test_sensors_exist(any_robot):
    plant = build_plant(any_robot)
    data = plant.make_data()
    for name in any_robot.joint_names():
        assert plant.sensor(data, f"{name}_pos").shape == (1,)
    for foot in any_robot.feet:
        if foot.ft_sensor:
            assert plant.sensor(data, f"{foot.name}_force").shape == (3,)


def test_feet_touch_the_floor_in_the_nominal_pose(any_robot):
    if any_robot.root.value == "fixed":
        pytest.skip("fixed-base robot: its base is welded to the world")
    plant = build_plant(any_robot)
    data = plant.make_data()
    zs = [data.site(f.name).xpos[2] for f in any_robot.feet]
    assert abs(min(zs)) < 1e-9
