"""The side-by-side study on a walk folder: touch-downs, gear torque at touch-down, the study's plumbing."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from bipedlab.actuators.analytic_gait import AnalyticGait
from bipedlab.actuators.catalog import load_catalog
from bipedlab.actuators.selection import SelectionParams, Technology
from bipedlab.actuators.study import WalkLog, load_walk, run_study, study_markdown, touchdown_gear_torque, touchdown_times
from bipedlab.exceptions import ConfigError


def test_touchdowns_are_the_rising_edges_of_either_sole():
    t = np.arange(10) * 0.1
    f = np.zeros((10, 2))
    f[3:6, 0] = 100.0
    f[5:, 1] = 50.0
    f[8:, 0] = 30.0
    assert np.allclose(touchdown_times(t, f, 20.0), [0.3, 0.5, 0.8])
    assert touchdown_times(t, f, 200.0).size == 0


def _walk(tmp_path, with_log: bool = True) -> WalkLog:
    tr, _ = AnalyticGait(mass_kg=12.0, speed_m_s=0.5).trajectory()
    # a walk's file: the robot, its mass and the CoM speed over the steady steps; its metrics.json's mean speed (first
    # lift-off to last touch-down) is lower, as a real walk's is
    replace(tr, robot="prototype17", speed_m_s=0.5, mass_kg=12.0).save(tmp_path / "trajectory.npz")
    n = len(tr.t)
    force = np.zeros((n, 2, 3))
    force[n // 2:, 0, 2] = 120.0  # one touch-down half-way
    if with_log:
        np.savez(tmp_path / "log.npz", t=tr.t, joint_vel=tr.qd, torque=tr.u, sole_force=force)
    (tmp_path / "metrics.json").write_text(json.dumps({"mass_kg": 12.0, "mean_speed_m_s": 0.47}))
    return load_walk(tmp_path)


def test_gear_torque_at_touch_down_is_the_torque_minus_the_reflected_inertia_times_the_acceleration(tmp_path):
    walk = _walk(tmp_path)
    td = touchdown_times(walk.t, walk.sole_force_z, 20.0)
    assert td.size == 1
    names = walk.trajectory.joint_names
    j = names.index(next(n for n in names if n.endswith("knee")))
    near = (walk.t >= td[0]) & (walk.t <= td[0] + 0.05)
    qdd = np.gradient(walk.joint_vel, walk.t, axis=0)
    kinds = {n.removeprefix("l_").removeprefix("r_") for n in names}
    logged = touchdown_gear_torque(walk, td, {k: 0.0 for k in kinds}, 0.05)
    assert logged["knee"] >= np.abs(walk.torque[near, j]).max() - 1e-12
    heavy = touchdown_gear_torque(walk, td, {"knee": 0.05}, 0.05)
    knees = [i for i, n in enumerate(names) if n.endswith("knee")]
    expect = max(np.abs(walk.torque[near, i] - 0.05 * qdd[near, i]).max() for i in knees)
    assert heavy["knee"] == pytest.approx(expect) and set(heavy) == {"knee"}


def test_the_study_compares_the_three_classes_on_the_walk(tmp_path):
    walk = _walk(tmp_path)
    res = run_study(walk, load_catalog(), SelectionParams(technology=Technology.ALL, voltages_v=(48.0,)))
    assert {"selected", "dc-planetary", "bldc-qdd", "strain-wave"} <= set(res.totals)
    for r in res.rows:
        assert np.isfinite(r["touchdown_gear_torque_nm"]) and r["reflected_inertia_kgm2"] > 0
    t = res.totals["selected"]
    sel = [r for r in res.rows if r["choice"] == "selected"]
    assert t["mass_kg"] == pytest.approx(sum(r["mass_kg"] * r["count"] for r in sel))
    # the walked mass has its drives in it; the speed is the trajectory's (its steady steps), not metrics.json's 0.47
    assert t["joule_cost_of_transport"] == pytest.approx(t["joule_loss_w"] / (12.0 * 9.81 * 0.5))
    md = study_markdown(res)
    assert md.startswith("| choice |") and "touchdown_gear_torque_nm" in md


def test_the_study_gives_each_class_a_winding_temperature_from_its_motors_with_thermal_data(tmp_path):
    """The thesis's class on the walk: its "thermal data" choice (the best drive whose motor is thermally described) has,
    for every joint, a thermally described motor and a finite peak winding temperature, the hottest of which is its total's."""
    res = run_study(_walk(tmp_path), load_catalog(), SelectionParams(technology=Technology.ALL, voltages_v=(48.0,)))
    hot = [r for r in res.rows if r["choice"] == "dc-planetary, thermal data"]
    assert hot and all(np.isfinite(r["peak_winding_temp_c"]) and r["peak_winding_temp_c"] > 25.0 for r in hot)
    t = res.totals["dc-planetary, thermal data"]
    assert t["joints_without_thermal_data"] == 0 and t["peak_winding_temp_c"] == max(r["peak_winding_temp_c"] for r in hot)
    assert "dc-planetary, thermal data" in study_markdown(res)


def test_a_walk_folder_without_its_log_is_one_config_error(tmp_path):
    with pytest.raises(ConfigError, match="no log.npz"):
        _walk(tmp_path, with_log=False)


@pytest.mark.slow
def test_the_study_on_a_real_free_drive_walk_of_prototype17(tmp_path):
    """End to end: the DCM walk on unlimited drives (MuJoCo), then the study on its folder."""
    from bipedlab.cli.main import main

    walk_dir = tmp_path / "walk"
    assert main(["walk", "--robot", "prototype17", "--speed", "0.5", "--steps", "8", "--drive", "free", "--out", str(walk_dir)]) == 0
    walk = load_walk(walk_dir)
    res = run_study(walk, load_catalog(), SelectionParams(technology=Technology.ALL, voltages_v=(48.0,)))
    assert len(res.touchdowns_s) >= 6
    knee = {r["choice"]: r for r in res.rows if r["joint"] == "knee"}
    assert {"dc-planetary", "bldc-qdd", "strain-wave"} <= set(knee)
    for r in knee.values():
        assert np.isfinite(r["touchdown_gear_torque_nm"]) and r["touchdown_gear_torque_nm"] > 0 and r["reflected_inertia_kgm2"] > 0
    assert res.logged_touchdown_torque_nm["knee"] > 1.0


def test_the_study_and_design_give_one_cost_of_transport_on_a_walk_folder(tmp_path):
    """`bipedlab design --trajectory WALK/trajectory.npz` and the study on WALK: the same Joule loss over the same m g v,
    the trajectory file's speed and mass (the design's totals and the study's were 1.35 and 1.42 on one 96 W walk)."""
    from bipedlab.cli.main import main

    walk = _walk(tmp_path)
    out = tmp_path / "design"
    assert main(["design", "--trajectory", str(tmp_path / "trajectory.npz"), "--technology", "all", "--voltage", "48", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["speed_m_s"] == walk.speed_m_s == 0.5
    res = run_study(walk, load_catalog(), SelectionParams(technology=Technology.ALL, voltages_v=(48.0,)))
    for choice in ("selected", "bldc-qdd"):
        d, s = m["technology_totals"][choice], res.totals[choice]
        assert d["joule_loss_w"] == pytest.approx(s["joule_loss_w"], rel=1e-9)
        assert d["joule_cost_of_transport"] == pytest.approx(s["joule_cost_of_transport"], rel=1e-9)


def test_a_trajectory_file_without_its_speed_is_an_error_naming_it(tmp_path):
    tr, _ = AnalyticGait(mass_kg=12.0, speed_m_s=0.5).trajectory()
    tr.save(tmp_path / "trajectory.npz")
    np.savez(tmp_path / "log.npz", t=tr.t, joint_vel=tr.qd, torque=tr.u, sole_force=np.zeros((len(tr.t), 2, 3)))
    with pytest.raises(ConfigError, match=r"trajectory.npz: needs speed_m_s and mass_kg"):
        load_walk(tmp_path)
