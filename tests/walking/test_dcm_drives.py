"""The DCM walk on the drives a design selected: the design's file in, per-joint DC drives in the loop, the walk's
requirements out (``bipedlab walk --drive free|rig|DIR``, ``trajectory.npz`` for ``bipedlab design --trajectory``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab.actuators.trajectory import Trajectory
from bipedlab.exceptions import ConfigError
from bipedlab.joints.design_drives import drives_from_design
from bipedlab.joints.motor_drive import no_load_speed_rad_s, peak_torque_nm
from bipedlab.joints.rig import RigParams, drive_params
from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk
from bipedlab.sim.dcm_walk_metrics import walk_trajectory
from bipedlab.walking.footsteps import VelocityCommand

RIG = RigParams()
STRONG = {"motor": "maxon RE 30 310008 36V", "gear": "maxon GP 42 C 113:1 (derived)", "voltage_v": 36.0, "peak_current_a": 4.0}


def _design(tmp_path, selected: dict) -> str:
    (tmp_path / "metrics.json").write_text(json.dumps({"feasible": True, "selected": selected}))
    return str(tmp_path)


def test_design_drives_are_the_catalog_drives_it_names(tmp_path):
    rig = {"motor": RIG.motor, "gear": RIG.gearbox, "voltage_v": RIG.bus_voltage_v, "peak_current_a": RIG.current_limit_a}
    drives = drives_from_design(_design(tmp_path, {"l_knee": rig, "r_knee": STRONG}))
    assert drives["l_knee"] == drive_params(RIG)
    assert drives["r_knee"].gear_ratio == pytest.approx(113.0) and drives["r_knee"].current_limit_a == 4.0


@pytest.mark.parametrize(("selected", "match"), [
    ({}, "no `selected` drives"),
    ({"l_knee": None}, "no feasible drive for l_knee"),
    ({"l_knee": dict(STRONG, motor="nosuch motor")}, "l_knee.*unknown motor 'nosuch motor'"),
    ({"l_knee": dict(STRONG, peak_current_a=float("nan"))}, "must be > 0"),
    ({"l_knee": {"motor": STRONG["motor"]}}, "incomplete entry"),
    ({"l_knee": dict(STRONG, voltage_v=-1)}, "must be > 0"),
])
def test_bad_design_files_name_what_is_wrong(tmp_path, selected, match):
    with pytest.raises(ConfigError, match=match):
        drives_from_design(_design(tmp_path, selected))


def test_bldc_modules_become_foc_drives_and_joint_kinds_serve_both_sides(tmp_path):
    """A design merges the sides (``knee`` for l_knee and r_knee) and may pick complete BLDC modules: the walk runs
    both knees on the module's FOC drive, at the lower of the design's and the module's own peak current, and the
    joints feel the module's reflected rotor inertia."""
    from bipedlab.actuators.catalog import load_catalog
    from bipedlab.actuators.joint_side import reflected_inertia_kgm2
    from bipedlab.joints.foc_drive import FocParams

    motor, gear = next((m, g) for m, g in load_catalog().modules if m.peak_current_a < 40.0)
    module = {"motor": motor.name, "gear": gear.name, "voltage_v": 42.0, "peak_current_a": 40.0}
    drives = drives_from_design(_design(tmp_path, {"knee": module}))
    knee = drives["knee"]
    assert isinstance(knee, FocParams) and knee.peak_current_a == motor.peak_current_a and knee.bus_voltage_v == 42.0
    setup = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.1), steps=2, drive=drives, default_drive=drive_params(RIG))
    sim = build_dcm_walk(setup)
    m = sim.plant.model
    for side in ("l_knee", "r_knee"):
        assert m.dof_armature[m.jnt_dofadr[m.joint(side).id]] == pytest.approx(reflected_inertia_kgm2(motor, gear))
    out = run_dcm_walk(setup, sim=sim)
    names = list(out.joint_names)
    for side in ("l_knee", "r_knee"):
        assert out.effort_limits[names.index(side)] == pytest.approx(peak_torque_nm(knee))
    assert out.effort_limits[names.index("l_hip_pitch")] == pytest.approx(peak_torque_nm(drive_params(RIG)))
    assert not out.fell and np.isfinite(out.log["torque"]).all()
    assert out.drive_technology == "dc+bldc"  # App. A's DC drive on the joints the design left out
    assert 0 < out.log["current_ratio"].max() <= 1.0 + 1e-12  # no drive passes its current limit
    with pytest.raises(ConfigError, match="drives given for nosuch"):
        build_dcm_walk(DcmWalkSetup(robot="prototype17", drive={"knee": knee, "nosuch": knee}, default_drive=drive_params(RIG)))


def test_missing_design_run(tmp_path):
    with pytest.raises(ConfigError, match="not a readable design run"):
        drives_from_design(tmp_path / "nothing")


def test_walk_runs_each_joint_on_its_own_drive(tmp_path):
    drives = drives_from_design(_design(tmp_path, {"l_knee": STRONG, "r_knee": STRONG}))
    setup = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.1), steps=2, drive=drives, default_drive=drive_params(RIG),
                         overrides={"inverse_dynamics": True})
    sim = build_dcm_walk(setup)
    m = sim.plant.model
    assert not m.actuator_ctrllimited.any()  # the drive model limits the torque, not the MJCF's ctrlrange
    out = run_dcm_walk(setup, sim=sim)
    names = list(out.joint_names)
    k, h = names.index("l_knee"), names.index("l_hip_pitch")
    assert out.effort_limits[k] == pytest.approx(peak_torque_nm(drives["l_knee"]))
    assert out.effort_limits[h] == pytest.approx(peak_torque_nm(drive_params(RIG)))
    assert out.velocity_limits[k] == pytest.approx(no_load_speed_rad_s(drives["l_knee"]))
    # the controller sees the drives' limits: its QP bounds are the drives' torques
    wbc = sim.controller.wbc
    qp_names = list(sim.controller.id_legs.leg_joints) + list(sim.controller.id_legs.free_joints)
    assert wbc.setup.tau_max[qp_names.index("l_knee")] == pytest.approx(peak_torque_nm(drives["l_knee"]))
    d = drives["l_knee"]  # a back-driven gear passes N k_t i / eta at most
    assert np.all(np.abs(out.log["torque"][:, k]) <= d.torque_constant_nm_a * d.current_limit_a * d.gear_ratio / d.gear_efficiency + 1e-9)
    with pytest.raises(ConfigError, match="does not actuate"):
        build_dcm_walk(DcmWalkSetup(robot="prototype17", drive={"nosuch": drive_params(RIG)}, default_drive=drive_params(RIG)))


def test_walk_requirements_are_its_steady_steps(tmp_path):
    setup = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=6, unlimited=True, overrides={"inverse_dynamics": True})
    sim = build_dcm_walk(setup)
    assert not sim.plant.model.actuator_ctrllimited.any()
    out = run_dcm_walk(setup, sim=sim)
    assert not out.fell
    traj = walk_trajectory(out, out.plan, "prototype17")
    assert traj is not None and traj.joint_names == out.joint_names
    assert traj.robot == "prototype17" and traj.mass_kg == pytest.approx(out.mass_kg)
    assert 0.1 < traj.speed_m_s < 0.3  # the CoM's speed over the steady steps of a 0.2 m/s walk
    assert traj.t[0] == 0.0 and traj.t[-1] == pytest.approx(out.plan.ss_end[4] - out.plan.ss_start[1], abs=0.025)
    back = Trajectory.load(traj.save(tmp_path / "trajectory.npz"))
    np.testing.assert_array_equal(back.u, traj.u)
    assert (back.robot, back.speed_m_s, back.mass_kg) == (traj.robot, traj.speed_m_s, traj.mass_kg)
    assert np.max(np.abs(traj.u)) > 1.0  # the legs carry the robot
    # a walk of a start, one step and a stop has no steady steps to size drives for
    short = run_dcm_walk(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.1), steps=3, overrides={"inverse_dynamics": True}))
    assert not short.fell and walk_trajectory(short, short.plan) is None


def test_drive_coverage_follows_the_motor_line():
    from bipedlab.joints.design_drives import drive_coverage

    d = drive_params(RIG)
    peak, w0 = peak_torque_nm(d), no_load_speed_rad_s(d)
    w = np.array([[0.0], [0.5 * w0], [0.999 * w0], [1.5 * w0]])
    u = np.array([[0.5 * peak], [0.5 * peak], [0.0], [0.1]])
    c = drive_coverage(Trajectory(np.arange(4.0), w, u, ("knee",)), {"knee": d}, percentile=50)["knee"]
    line = d.stall_torque_per_duty_nm * 0.5  # the motor line at half the no-load speed
    assert c["ratio_max"] == np.inf and c["beyond_no_load_share"] == 0.25
    assert c["peak_torque_nm"] == pytest.approx(peak) and c["no_load_speed_rad_s"] == pytest.approx(w0)
    r = drive_coverage(Trajectory(np.arange(2.0), w[:2], u[:2], ("knee",)), {"knee": d}, percentile=100)["knee"]
    assert r["ratio_max"] == pytest.approx(0.5 * peak / min(peak, line))
