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


@pytest.mark.parametrize(
    "args, text",
    [
        (["--k", "1.2"], "k"),
        (["--d-double", "0"], "d_double"),
        (["--d-step", "0.6"], "d_step"),
        (["--steps", "0"], "steps"),
    ],
)
def test_cli_bad_input_exit_2(tmp_path, capsys, args, text):
    assert main(["walk", "--out", str(tmp_path), "--no-video", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and text in err and "range" in err or ">=" in err


@pytest.mark.slow
def test_full_twelve_step_walk(tmp_path):
    exp = get("ch5-walk")
    exp.execute(tmp_path, exp.make_config({"video": False}))
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["fell"] is False and m["steps_completed"] == 12
    assert m["distance_m"] > 1.0


def test_pd_knee_option_walks_one_step():
    """The plain gap-side drive PD instead of the bipedlab.knee clutch controller."""
    from bipedlab.walking.controller import GainParams, KneeControl

    out = run_walk(WalkSetup(params=WalkParams(n_steps=1), gains=GainParams(knee_control=KneeControl.PD)))
    assert not out.fell and out.steps_completed == 1


def test_pushes_add_up_and_end(theta):
    plant = build_plant(theta)
    data = plant.make_data()
    pushes = (Push(t_s=0.0, duration_s=0.1, force=(10.0, 0.0, 0.0)), Push(t_s=0.05, duration_s=0.1, force=(0.0, 5.0, 0.0)), Push(t_s=1.0, duration_s=0.1, force=(1.0, 0.0, 0.0)))
    bid = plant.model.body("torso").id
    for t, expect in ((0.02, (10, 0, 0)), (0.07, (10, 5, 0)), (0.12, (0, 5, 0)), (0.5, (0, 0, 0))):
        data.time = t
        data.xfrc_applied[:] = 0.0
        for p in pushes:
            p.apply(plant.model, data)
        assert np.allclose(data.xfrc_applied[bid, :3], expect)
    assert pushes[0].impulse_ns == pytest.approx(1.0)
