"""The chapter-4 experiments in their fast variants (full runs marked slow)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bipedlab import experiments
from bipedlab.exceptions import ConfigError
from bipedlab.posture import TeachInTable


def _run(name, tmp_path, fast=True, **overrides):
    exp = experiments.get(name)
    res = exp.execute(tmp_path, exp.make_config(overrides, fast=fast))
    assert json.loads((tmp_path / "metrics.json").read_text())["experiment"] == name
    assert all(p.exists() for p in res.files)
    assert res.comparison and res.notes
    return res.metrics


def test_ch4_scara(tmp_path):
    m = _run("ch4-scara", tmp_path)
    for key in ("foot_drift_hip_only_m", "foot_drift_hip_and_foot_m", "hip_error_final_m", "settling_time_s"):
        assert math.isfinite(m[key])
    # the thesis's contrast: J_hip drags the foot along, J_foot,hip keeps it (transient PD lag only)
    assert m["foot_drift_hip_only_m"] > 5 * m["foot_drift_hip_and_foot_m"]
    assert m["hip_error_final_m"] < 1e-3 and m["foot_error_final_m"] < 1e-3


def test_ch4_analysis(tmp_path):
    m = _run("ch4-analysis", tmp_path)
    for key in ("kappa_max_pinv", "kappa_max_sr_1e-4", "gamma_max_sr_1e-4", "delta_max"):
        assert math.isfinite(m[key]) and m[key] > 0
    # exact properties of the SR-inverse, not tuned values
    assert m["kappa_max_sr_1e-3"] <= m["kappa_max_sr_1e-4"] <= m["kappa_max_sr_1e-6"] <= m["kappa_max_pinv"] + 1e-9
    assert m["gamma_max_sr_1e-6"] < m["gamma_max_sr_1e-4"] < m["gamma_max_sr_1e-3"]


@pytest.fixture(scope="module")
def walk_fast(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    return out, _run("ch4-walk", out)


def test_ch4_walk_metrics(walk_fast):
    out, m = walk_fast
    for key in ("fell_without", "fell_with_online", "fell_with_teach_in"):
        assert isinstance(m[key], bool)
    for key in ("min_zmp_margin_without_m", "min_zmp_margin_with_online_m", "min_zmp_margin_with_teach_in_m", "max_tracking_error_rad"):
        assert math.isfinite(m[key])
    assert 0.0 <= m["lyapunov_holds_fraction"] <= 1.0
    for run in ("without", "with_online", "with_teach_in"):  # a fall time exactly when it fell, inside the run
        t = m[f"fall_time_{run}_s"]
        assert m[f"fell_{run}"] == (t is not None) and (t is None or 0.0 < t <= m["simulated_s"])
    table = TeachInTable.load(out / "teach_in.json")
    assert len(table.joints) == 12 and np.all(np.diff(table.times_s) == 2.0)


def test_ch4_walk_online_compensation_holds_the_end_pose(walk_fast):
    _, m = walk_fast
    # the fast variant holds the end pose 2 s; the hold starts at the swing foot's measured touchdown, within the step
    assert m["simulated_s"] == pytest.approx(m["step_s"] + 2.0)
    assert m["step_s"] / 2 < m["hold_start_with_online_s"] < m["step_s"]
    assert not m["fell_with_online"] and m["fell_without"]


def test_ch4_walk_zero_teach_in_file_replays_the_plain_run(walk_fast, tmp_path):
    out, _ = walk_fast
    zero = TeachInTable.load(out / "teach_in.json")
    path = TeachInTable(zero.joints, zero.times_s, np.zeros_like(zero.offsets)).save(tmp_path / "zero.json")
    m = _run("ch4-walk", tmp_path / "run", teach_in_file=str(path))
    # same seedless simulation, zero offsets: the teach-in run is the run without compensation until its hold starts
    plain, taught = (np.load(tmp_path / "run" / f"walk_{r}.npz") for r in ("without", "with_teach_in"))
    before = plain["t"] < m["hold_start_with_teach_in_s"]
    assert before.sum() > 1000
    np.testing.assert_array_equal(plain["qpos"][before], taught["qpos"][before])
    assert not np.array_equal(plain["qpos"][~before], taught["qpos"][~before])


def test_ch4_walk_interactive_prompt(monkeypatch, tmp_path):
    answers = iter(["", "0,5", "l_knee=0.01, r_knee=-0.02", "x"])
    monkeypatch.setattr("builtins.input", lambda prompt="": next(answers))
    from bipedlab.experiments import ch4_walk

    assert ch4_walk._console_operator(0, 0.0, {"cop_xy_m": np.zeros(2), "com_plan_xy_m": np.zeros(2), "fell": False}) is None
    np.testing.assert_allclose(ch4_walk._console_operator(0, 0.0, {"cop_xy_m": np.zeros(2), "com_plan_xy_m": np.zeros(2), "fell": True}), [0.0, 0.005])
    assert ch4_walk._console_operator(0, 0.0, {"cop_xy_m": np.zeros(2), "com_plan_xy_m": np.zeros(2), "fell": True}) == {"l_knee": 0.01, "r_knee": -0.02}
    with pytest.raises(ConfigError, match="expected 'dx,dy' in mm or 'joint=rad"):
        ch4_walk._console_operator(0, 0.0, {"cop_xy_m": np.zeros(2), "com_plan_xy_m": np.zeros(2), "fell": True})


@pytest.fixture(scope="module")
def replay():
    from bipedlab.experiments import ch4_walk

    return ch4_walk._Replay(ch4_walk.WalkConfig())


def test_operator_entries_file(replay, tmp_path):
    from bipedlab.experiments import ch4_walk
    from bipedlab.posture import ComTask, FrameTask

    path = tmp_path / "entries.json"
    path.write_text(json.dumps({"keyframes": [{"t_s": 4.0, "dq_rad": {"l_hip_roll": 0.02}}, {"t_s": 2.0, "dx_com_m": [0.0, 0.01]}]}))
    table = ch4_walk.load_teach_in(replay, str(path))
    np.testing.assert_array_equal(table.times_s, [2.0, 4.0])
    # keyframe 2 s: a CoM shift of 1 cm to the left, through Jacobi Compensation on the model
    i = replay.index(2.0)
    conf = replay.conf
    tasks = [ComTask("xy", relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")]
    q = replay.q_ref[i][replay.leg_cols]
    conf.update_joints(q)
    before = np.concatenate([t.compute_position(conf) for t in tasks])
    conf.update_joints(q + table.offsets[0])
    after = np.concatenate([t.compute_position(conf) for t in tasks])
    np.testing.assert_allclose(after - before, [0.0, 0.01, 0, 0, 0], atol=1e-5)
    # keyframe 4 s starts from the 2 s offset and adds the joint offset
    expected = table.offsets[0].copy()
    expected[replay.legs.index("l_hip_roll")] += 0.02
    np.testing.assert_allclose(table.offsets[1], expected)


def test_operator_entries_bad(replay, tmp_path):
    from bipedlab.experiments import ch4_walk

    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"keyframes": [{"t_s": 2.0, "dq_rad": {"l_tail": 0.1}}]}))
    with pytest.raises(ConfigError, match=r"unknown joint\(s\) \['l_tail'\]"):
        ch4_walk.load_teach_in(replay, str(path))
    path.write_text(json.dumps({"keyframes": [{"t_s": 2.0}]}))
    with pytest.raises(ConfigError, match="neither dx_com_m nor dq_rad"):
        ch4_walk.load_teach_in(replay, str(path))
    path.write_text(json.dumps({"frames": []}))
    with pytest.raises(ConfigError, match="expected"):
        ch4_walk.load_teach_in(replay, str(path))


def test_ch4_walk_bad_teach_in_file(tmp_path):
    bad = TeachInTable(("a",), np.array([0.0]), np.zeros((1, 1))).save(tmp_path / "bad.json")
    with pytest.raises(ConfigError, match="differ from the leg joints"):
        _run("ch4-walk", tmp_path / "run", teach_in_file=str(bad))
    with pytest.raises(ConfigError, match="cannot read teach-in file"):
        _run("ch4-walk", tmp_path / "run2", teach_in_file=str(tmp_path / "none.json"))


def test_bad_experiment_config():
    with pytest.raises(ConfigError, match="settle_band"):
        experiments.get("ch4-scara").make_config({"settle_band": "2"})
    with pytest.raises(ConfigError, match="torso_mass_factor must be > 0"):
        experiments.get("ch4-walk").make_config({"torso_mass_factor": "0"})


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ch4-scara", "ch4-analysis", "ch4-walk"])
def test_full_runs(name, tmp_path):
    m = _run(name, tmp_path, fast=False)
    # every float finite, except a fall time of a run that did not fall (NaN by definition, null in the JSON)
    assert all(v is None or not isinstance(v, float) or math.isfinite(v) or (k.startswith("fall_time_") and not m[k.replace("fall_time_", "fell_")[:-2]]) for k, v in m.items())
    if name == "ch4-walk":  # issue 16: both compensated runs stand 10 s after the step (teach-in: below), the replay without falls
        assert m["hold_s"] == 10.0 and not m["fell_with_online"] and m["fell_without"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="since c25ef28 (the IK compiled) the teach-in run falls at 5.77 s, 1 s into its hold "
                   "(it stood the 10 s on the Python IK; docs/posture.md)")
def test_full_ch4_walk_teach_in_run_stands_its_hold(tmp_path):
    """Issue 16: the teach-in compensated run stands the 10 s after the step too."""
    assert not _run("ch4-walk", tmp_path, fast=False)["fell_with_teach_in"]


@pytest.mark.slow
def test_ch4_analysis_on_a_robot_from_a_file(tmp_path):
    from pathlib import Path

    urdf = Path(__file__).resolve().parents[2] / "examples" / "models" / "biped12.urdf"
    m = _run("ch4-analysis", tmp_path, robot=str(urdf))
    assert m["robot"] == "biped12"
    assert m["kappa_max_sr_1e-3"] <= m["kappa_max_sr_1e-4"] <= m["kappa_max_pinv"] + 1e-9


@pytest.mark.parametrize(("key", "value"), [("k", -1.0), ("gain_p", float("nan")), ("kp", 0.0), ("tail_s", -0.5)])
def test_ch4_walk_bad_numbers_are_named_before_simulating(key, value):
    with pytest.raises(ConfigError, match=key):
        experiments.get("ch4-walk").make_config({key: value})


@pytest.mark.parametrize("failure", [EOFError, OSError])
def test_interactive_without_stdin_is_an_error(monkeypatch, failure):
    """stdin at its end (EOFError) or unreadable (OSError: closed, a detached job, pytest's capture) is bad input."""
    from bipedlab.experiments import ch4_walk

    def closed(_prompt):
        raise failure

    monkeypatch.setattr("builtins.input", closed)
    with pytest.raises(ConfigError, match="stdin ended or cannot be read"):
        ch4_walk._console_operator(0, 0.0, {"cop_xy_m": np.zeros(2), "com_plan_xy_m": np.zeros(2), "fell": False})


def test_ch4_walk_interrupted_keeps_the_finished_runs(monkeypatch, tmp_path):
    from bipedlab.experiments import ch4_walk

    def interrupted(rp):
        raise KeyboardInterrupt

    monkeypatch.setattr(ch4_walk, "_run_online", interrupted)
    exp = experiments.get("ch4-walk")
    with pytest.raises(KeyboardInterrupt):
        exp.execute(tmp_path, exp.make_config({"tail_s": 0.0}, fast=True))
    kept = np.load(tmp_path / "walk_without.npz")
    assert kept["t"][-1] > 5.9 and np.all(np.isfinite(kept["q"]))  # the whole run without compensation
