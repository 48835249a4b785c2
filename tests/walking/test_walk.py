"""Walking theta in MuJoCo: fast 2-step walk in the default suite, the full 12 steps and CLI errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab.cli.main import main
from bipedlab.experiments import get
from bipedlab.sim.sensors import Push, SensorNoise, SensorReader
from bipedlab.sim.plant import build_plant
from bipedlab.sim.walk_loop import WalkSetup, run_walk
from bipedlab.walking import WalkParams

KEYS = {"steps_completed", "fell", "duration_s", "mean_speed_m_s", "max_zmp_error_m", "min_zmp_margin_m", "posture_estimate_error_max_rad", "absorption_s", "cost_of_transport_mech"}


def test_fast_experiment_walks_two_steps(tmp_path):
    exp = get("ch5-walk")
    res = exp.execute(tmp_path, exp.make_config(fast=True))
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert KEYS <= set(m)
    assert m["fell"] is False and m["steps_completed"] == 2
    assert m["posture_estimate_error_max_rad"] < 0.05
    assert m["mean_speed_m_s"] > 0
    for f in ("log.npz", "gcom_path.png", "zmp.png", "knee_modes.png", "joint_torques.png"):
        assert (tmp_path / f).exists()
    log = np.load(tmp_path / "log.npz")
    assert {"com_true", "base_rpy_est", "zmp", "cop_true", "knee_modes", "torque"} <= set(log.files)
    assert res.comparison and res.notes


def test_a_fall_ends_the_run_cleanly():
    """A large lateral push during single support: fell is reported with time and cause."""
    setup = WalkSetup(params=WalkParams(n_steps=2), pushes=(Push(t_s=1.9, duration_s=0.1, force=(0.0, -900.0, 0.0)),))
    out = run_walk(setup, max_time_s=4.0)
    assert out.fell and out.fall_time_s is not None and out.fall_time_s < 4.0
    assert "trunk" in out.cause
    assert len(out.log["t"]) > 10


def test_sensor_models(theta):
    plant = build_plant(theta)
    data = plant.make_data()
    ideal = SensorReader(plant).read(data)
    coarse = SensorReader(plant, SensorNoise(encoder_counts=4096)).read(data)
    res = 2 * np.pi / 4096
    assert np.all(np.abs(coarse.joint_pos - ideal.joint_pos) <= res / 2 + 1e-12)
    assert np.allclose(coarse.joint_pos / res, np.round(coarse.joint_pos / res))
    noisy = SensorReader(plant, SensorNoise(force_std=2.0), np.random.default_rng(1)).read(data)
    assert not np.allclose(noisy.foot_force, ideal.foot_force)
    assert np.all(np.isfinite(ideal.imu_quat))


def test_no_imu_is_needed(theta):
    """The walk estimates the posture from encoders (no IMU): a robot without one reads NaN there, no error."""
    import dataclasses

    plant = build_plant(dataclasses.replace(theta, imu=None))
    s = SensorReader(plant).read(plant.make_data())
    assert np.all(np.isnan(s.imu_quat)) and np.all(np.isfinite(s.joint_pos))


def test_thetas_own_mjcf_export_walks_like_theta(tmp_path):
    """`bipedlab export theta --format mjcf`, then walk the file: the same walk as the built-in theta."""
    xml = tmp_path / "theta.xml"
    assert main(["export", "theta", "--format", "mjcf", "--out", str(xml)]) == 0
    params = WalkParams(n_steps=2)
    mine, built_in = run_walk(WalkSetup(robot=str(xml), params=params)), run_walk(WalkSetup(params=params))
    assert not mine.fell and mine.steps_completed == 2
    np.testing.assert_allclose(mine.log["com_true"], built_in.log["com_true"], atol=1e-6)


def test_legs_must_be_six_actuated_joints(theta):
    """A robot whose legs are not 6 actuated joints each: ConfigError naming why (no traceback)."""
    import dataclasses

    from bipedlab.dynamics import build_model
    from bipedlab.exceptions import ConfigError
    from bipedlab.walking.controller import WalkingController

    plant = build_plant(theta)
    reader = SensorReader(plant)
    acts = [plant.model.actuator(i).name for i in range(plant.model.nu)]
    long_legs = dataclasses.replace(theta, legs={s: (*theta.legs[s], f"{s[0]}_knee_gap") for s in ("left", "right")})
    with pytest.raises(ConfigError, match="6 per leg"):
        WalkingController(build_model(long_legs), WalkParams(), joint_names=reader.joint_names, actuator_names=acts)
    with pytest.raises(ConfigError, match="has no actuator"):
        WalkingController(build_model(theta), WalkParams(), joint_names=reader.joint_names, actuator_names=[a for a in acts if a != "l_knee"])
