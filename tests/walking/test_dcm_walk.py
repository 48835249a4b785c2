"""The DCM walk: parameters from the robot, the QP IK, the closed-loop walk on the MuJoCo plant, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.sim.dcm_walk import DcmWalkSetup, run_dcm_walk, walk_params
from bipedlab.walking.footsteps import VelocityCommand
from bipedlab.walking.ik import LegModel
from bipedlab.walking.qp_ik import IkTasks, PoseTarget, QpIk


def test_parameters_come_from_each_robot(prototype17, theta):
    small, big = walk_params(prototype17), walk_params(theta)
    assert 0.3 < small.com_height_m < 0.45 and 0.75 < big.com_height_m < 0.95
    # dynamically similar: the step period scales with the pendulum time constant
    assert small.step_period_s * small.omega == pytest.approx(big.step_period_s * big.omega)
    assert small.foot_spacing_m >= small.min_foot_spacing_m > 0.08  # prototype17's soles are 0.08 m wide
    over = walk_params(prototype17, {"com_height_m": "0.38", "step_adjustment": "true"})
    assert over.com_height_m == 0.38 and over.step_adjustment is True


@pytest.mark.parametrize(("overrides", "match"), [
    ({"nosuch": 1}, "unknown walk parameter 'nosuch'"),
    ({"com_height_m": "abc"}, "must be a number"),
    ({"com_height_m": "nan"}, "finite"),
    ({"single_support_s": "-1"}, "> 0"),
    ({"foot_spacing_m": "0.05"}, "soles would touch"),
    ({"step_adjustment": "maybe"}, "true or false"),
])
def test_bad_parameters_name_the_key(prototype17, overrides, match):
    with pytest.raises(ConfigError, match=match):
        walk_params(prototype17, overrides)


def test_qp_ik_reaches_targets_within_joint_and_speed_bounds(prototype17):
    legs = LegModel.build(build_model(prototype17))
    n = len(legs.leg_joints)
    nominal = np.array([prototype17.nominal_q()[j] for j in legs.leg_joints])  # knees bent: away from the stretched-leg singularity
    ik = QpIk(legs, trunk_frame="torso", nominal=nominal, velocity_limit=np.full(n, 8.0), dt=0.004, posture_weight=1e-8)
    q0 = legs.q_of([0, 0, 0.39], np.eye(3), nominal)
    ik.reset(q0)
    tasks = IkTasks(feet=(PoseTarget(np.array([0.0, 0.06, 0.0]), np.eye(3)), PoseTarget(np.array([0.05, -0.06, 0.02]), np.eye(3))),
                    com=np.array([0.01, 0.0, 0.37]), trunk_rot=np.eye(3))
    prev = q0[legs.q_index].copy()
    for _ in range(300):
        qj = ik.solve(tasks)
        assert np.all(np.abs(qj - prev) <= 8.0 * 0.004 + 1e-9)  # the speed bound per call
        prev = qj
    assert ik.residual < 1e-4
    d = legs.model.createData()
    pin.framesForwardKinematics(legs.model, d, ik.q)
    np.testing.assert_allclose(d.oMf[legs.foot_frames[1]].translation, [0.05, -0.06, 0.02], atol=1e-5)
    # an unreachable CoM: the joints stay inside their limits
    far = tasks._replace(com=np.array([0.0, 0.0, 1.0]))
    for _ in range(200):
        qj = ik.solve(far)
    assert np.all(qj >= ik.lower - 1e-9) and np.all(qj <= ik.upper + 1e-9)


def test_prototype17_walks_forward_without_falling():
    out = run_dcm_walk(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=6))
    assert not out.fell, out.cause
    assert out.steps_completed == 6
    com = out.log["com_true"]
    assert com[-1, 0] - com[0, 0] > 0.3  # 6 steps of 0.07 m (half a step first, the last closing)
    assert np.all(np.isfinite(out.log["torque"]))
    assert np.all(np.abs(out.log["torque"]) <= out.effort_limits + 1e-9)


def test_the_dcm_estimate_follows_a_lateral_push():
    """Pushed sideways in single support (1.5 N s), the stance sole rolls on its edge: with the base's angular rate from
    the IMU the estimated DCM stays within 3 cm of the true one (p90; measured 2.6 cm on App. A's drives, under 2 cm on
    the former typed 12 N m / 0.01 kg m^2 spec) and the walk goes on; taking the whole sole at rest
    (``base_rate_from_imu`` off) it is more than 3x further off (it was 13 cm, and that walk fell)."""
    import math

    from tests.walking._pushed_walks import lateral_push_walk

    def pushed(**overrides):
        out, t = lateral_push_walk(**overrides)
        L = out.log
        c = L["com_true"][:, :2]
        true_dcm = c + np.gradient(c, L["t"], axis=0) / out.params.omega
        err = np.linalg.norm(L["dcm"] - true_dcm, axis=1)[(L["t"] > t) & (L["t"] < t + 1.0)]
        assert math.isfinite(err.max())
        return out, float(np.percentile(err, 90))

    out, p90 = pushed()
    assert not out.fell, out.cause
    assert p90 < 0.03, p90
    _, p90_at_rest = pushed(base_rate_from_imu=False)
    assert p90_at_rest > 3 * p90, (p90_at_rest, p90)


def test_a_robot_that_cannot_stand_high_enough_is_refused():
    with pytest.raises(ConfigError, match="cannot stand"):
        run_dcm_walk(DcmWalkSetup(robot="prototype17", steps=2, overrides={"com_height_m": 0.6}))


def _walk(tmp_path, *args) -> int:
    from bipedlab.cli.main import main

    return main(["walk", "--controller", "mpc", "--robot", "prototype17", "--no-video", "--out", str(tmp_path / "w"), *args])


def test_cli_writes_the_issue_metrics(tmp_path):
    assert _walk(tmp_path, "--speed", "0.2", "--steps", "3", "--set", "dcm_gain=1.5") == 0
    m = json.loads((tmp_path / "w" / "metrics.json").read_text())
    for key in ("controller", "steps_completed", "fell", "fall_cause", "mean_speed_m_s", "step_frequency_hz", "mean_step_length_m", "commanded_speed_m_s",
                "max_torque_ratio", "max_speed_ratio", "min_zmp_margin_m", "real_time_factor", "tick_cost_us", "walk_com_height_m", "recovery_steps"):
        assert key in m, key
    assert m["controller"] == "mpc" and m["walk_dcm_gain"] == 1.5 and m["steps_completed"] == 3
    assert m["recovery_steps"] == 0 and m["steps_planned"] == 3 and m["walk_recovery"] is False
    # how well the inverse dynamics realized the DCM law: a slow walk asks some acceleration, and gets most of it
    assert m["qp_com_acc_asked_rms_m_s2"] > 0.05
    assert 0.0 <= m["qp_com_acc_error_rms_m_s2"] < m["qp_com_acc_asked_rms_m_s2"]
    assert 0.0 <= m["qp_cop_at_edge_fraction"] <= 1.0
    assert (tmp_path / "w" / "log.npz").exists() and (tmp_path / "w" / "dcm_path.png").exists()


@pytest.mark.parametrize(("args", "match"), [
    (["--push", "1:2:3"], "T:FX:FY:FZ:DURATION"),
    (["--push", "1:nan:0:0:0.1"], "finite"),
    (["--speed", "5"], "--speed 5.0 m/s needs steps"),
    (["--lateral", "2"], "--lateral"),
    (["--yaw-rate", "9"], "--yaw-rate"),
    (["--set", "nosuch=1"], "unknown walk parameter"),
    (["--drive", "magic"], "--drive must be one of ideal, free, rig or the folder of a `bipedlab design` run"),
    (["--controller", "x"], "--controller"),
    (["--d-step", "0.1"], "--d-step is an option of --controller thesis"),
    (["--slope", "5"], "--slope is an option of the gait-library walk"),
])
def test_cli_bad_input_is_one_error_line_exit_2(tmp_path, capsys, args, match):
    assert _walk(tmp_path, *args) == 2
    out = capsys.readouterr()
    text = out.out + out.err
    assert "Traceback" not in text
    assert match in text.replace("\n", " ")
    assert not (tmp_path / "w" / "metrics.json").exists()


def test_thesis_options_and_mpc_options_do_not_mix(tmp_path, capsys):
    from bipedlab.cli.main import main

    assert main(["walk", "--controller", "thesis", "--speed", "0.3", "--no-video", "--out", str(tmp_path / "t")]) == 2
    assert "--speed is an option of --controller mpc" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_cli_walks_on_a_design_runs_drives(tmp_path, capsys):
    """--drive DIR: the DC drives a `bipedlab design` run chose (here written by hand: a stronger gear on the knees)."""
    sel = {"motor": "maxon RE 30 310008 36V", "gear": "maxon GP 42 C 113:1 (derived)", "voltage_v": 36.0, "peak_current_a": 4.0}
    design = tmp_path / "design"
    design.mkdir()
    (design / "metrics.json").write_text(json.dumps({"selected": {"l_knee": sel, "r_knee": sel}}))
    assert _walk(tmp_path, "--drive", str(design), "--steps", "2", "--speed", "0.1") == 0
    m = json.loads((tmp_path / "w" / "metrics.json").read_text())
    assert m["drive"] == "dc" and m["steps_completed"] == 2
    (design / "metrics.json").write_text(json.dumps({"selected": {"l_knee": None}}))
    assert _walk(tmp_path / "again", "--drive", str(design), "--steps", "2") == 2
    assert "no feasible drive for l_knee" in capsys.readouterr().err


def test_walk_push_fast_variant_reports_every_direction(tmp_path):
    from bipedlab.experiments import get

    exp = get("walk-push")
    result = exp.execute(tmp_path, exp.make_config(fast=True))
    m = result.metrics
    for d in (0, 90):
        assert f"max_push_{d}_ns" in m and f"max_push_{d}_dv_m_s" in m
        assert m[f"max_push_{d}_ns"] == pytest.approx(m[f"max_push_{d}_dv_m_s"] * 15.0)  # impulse = dv x mass
    rows = json.loads((tmp_path / "pushes.json").read_text())
    assert all(math.isfinite(r["sole_spin_max_rad_s"]) and r["sole_spin_max_rad_s"] > 0 for r in rows)  # a stance sole turns a little
    assert m["prototype17_mpc_adjust_sole_spin_max_rad_s"] == pytest.approx(float(np.median([r["sole_spin_max_rad_s"] for r in rows])))
    assert (tmp_path / "pushes.json").exists() and (tmp_path / "pushes.png").exists()


def test_walk_push_reads_its_settings_as_their_types():
    """``--set adjustment=false`` is the setting False (a tuple of bools read item by item, not bool("false"))."""
    from bipedlab.experiments import get

    exp = get("walk-push")
    assert exp.make_config({"adjustment": "false"}).adjustment == (False,)
    assert exp.make_config({"adjustment": "true,false"}).adjustment == (True, False)
    with pytest.raises(ConfigError, match="adjustment"):
        exp.make_config({"adjustment": "maybe"})


def test_the_walk_stands_as_long_as_asked_after_its_plan():
    """``stand_s``: an unpushed walk is simulated that long past its plan's end before it counts as standing;
    walk-push takes the setting, bounded."""
    from bipedlab.experiments import get

    setup = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=3)
    short, long = run_dcm_walk(setup), run_dcm_walk(setup, stand_s=2.0)
    assert not short.fell and not long.fell
    assert long.duration_s >= long.plan.t_end + 2.0 - 1e-6 and short.duration_s < long.plan.t_end + 1.0 + 1e-6
    with pytest.raises(ConfigError, match="stand_s"):
        run_dcm_walk(setup, stand_s=float("nan"))
    assert get("walk-push").make_config({"stand_s": "2"}).stand_s == 2.0
    with pytest.raises(ConfigError, match="stand_s"):
        get("walk-push").make_config({"stand_s": "-1"})


def test_walk_push_rejects_bad_levels():
    from bipedlab.experiments import get

    with pytest.raises(ConfigError, match="dv_levels_m_s"):
        get("walk-push").make_config({"dv_levels_m_s": "0.3,0.1"})


def test_the_python_api_refuses_an_unreachable_command_too():
    with pytest.raises(ConfigError, match="needs steps of"):
        run_dcm_walk(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=5.0), steps=2))


def test_a_diverged_simulation_is_a_fall_at_its_time():
    """MuJoCo resets a diverging state, its clock too: the walk reports the fall when it diverged, not at t = 0."""
    from bipedlab.sim.sensors import Push

    push = Push(t_s=0.5, duration_s=0.01, force=(1e12, 0.0, 0.0), body="torso")  # no robot survives this: the state blows up
    out = run_dcm_walk(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.1), steps=2, pushes=(push,)))
    assert out.fell
    assert "diverged" in out.cause and 0.5 <= out.fall_time_s < 0.6 and out.duration_s == out.fall_time_s


def test_the_replay_draws_each_soles_ground_force(tmp_path):
    """The DCM walk's replay carries each sole's contact force at its CoP: standing, the two carry the weight."""
    from bipedlab.experiments._replays import dcm_walk_replay
    from bipedlab.sim.dcm_walk import build_dcm_walk

    setup = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.1), steps=2)
    sim = build_dcm_walk(setup)
    out = run_dcm_walk(setup, sim=sim)
    z = np.load(dcm_walk_replay(out.log, sim.plant, tmp_path))
    k = 20  # 0.4 s: both soles on the ground, at rest
    weight = out.mass_kg * 9.81
    assert np.nansum(z["forces"][k, :, 2]) == pytest.approx(weight, rel=0.05)
    assert np.all(np.isfinite(z["forces"][k]))
    feet = out.log["feet_true"][int(np.searchsorted(out.log["t"], z["t"][k]))]
    assert np.all(np.abs(z["force_points"][k, :, :2] - feet[:, :2]) < 0.08)  # each force acts under its own sole


def test_the_swing_reference_stays_continuous_when_its_landing_moves(prototype17):
    """Step adjustment moves a landing mid-swing: the swing sole's reference goes on from where it is (no jump) and
    still ends on the new landing; a landing moved later in the swing is reached the same way."""
    from bipedlab.walking.dcm_controller import DcmWalkingController
    from bipedlab.walking.footsteps import Footstep

    legs = list(prototype17.legs["left"]) + list(prototype17.legs["right"])
    ctrl = DcmWalkingController(build_model(prototype17), walk_params(prototype17, speed_m_s=0.3), joint_names=legs, actuator_names=legs,
                                command=VelocityCommand(vx=0.3), steps=4)
    ctrl.reset(0.0)
    plan, k = ctrl.plan, 1
    t0, t1 = plan.ss_start[k], plan.ss_end[k]
    com = np.zeros(3)

    def swing_at(t):
        return ctrl._tasks(t, k, True, com).feet[plan.steps[k].side].pos

    ctrl._follow_landing(t0, k)
    for share, move in ((0.4, (0.03, 0.02)), (0.7, (-0.02, 0.01))):
        t = t0 + share * (t1 - t0)
        before = swing_at(t)
        s = plan.steps[k]
        plan.move_step(k, Footstep(s.side, s.x + move[0], s.y + move[1], s.yaw))
        jumped = swing_at(t)  # what the reference would do without following the landing
        ctrl._follow_landing(t, k)
        np.testing.assert_allclose(swing_at(t), before, atol=1e-9)
        assert np.linalg.norm(jumped - before) > 1e-3
    np.testing.assert_allclose(swing_at(t1)[:2], plan.steps[k].xy, atol=1e-9)


def test_walk_push_takes_walk_parameters_but_not_step_adjustment():
    from bipedlab.experiments import get

    cfg = get("walk-push").make_config({"walk": "step_deadband=0.2,step_freeze=0.15"})
    assert cfg.walk_overrides(True) == {"step_deadband": "0.2", "step_freeze": "0.15", "step_adjustment": True}
    for bad in ("step_adjustment=true", "step_deadband"):
        with pytest.raises(ConfigError, match="name=value"):
            get("walk-push").make_config({"walk": bad})


def _pushed_in_the_closing_stand(overrides: dict, dv_m_s: float = 0.3):
    """prototype17 walks 3 steps at 0.2 m/s and is pushed forward (0.1 s, Delta v = impulse / mass) 0.3 s after its last
    touch-down, standing."""
    import math

    from bipedlab.sim.dcm_walk import build_dcm_walk
    from bipedlab.sim.sensors import Push

    base = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=3, overrides=overrides)
    sim = build_dcm_walk(base)
    t = sim.controller.plan.ss_end[-1] + 0.3
    mass = float(sim.plant.model.body_mass.sum())
    push = Push(t_s=t, duration_s=0.1, force=(dv_m_s * mass / 0.1, 0.0, 0.0), body=sim.plant.spec.trunk)
    out = run_dcm_walk(DcmWalkSetup(robot="prototype17", command=base.command, steps=3, overrides=overrides, pushes=(push,)), sim=sim)
    assert math.isfinite(out.duration_s)
    return out, t, sim.controller


def test_recovery_steps_are_appended_when_a_push_in_the_closing_stand_moves_the_dcm_out():
    """A forward push of Delta v 0.3 m/s in the closing stand fells prototype17 with the plan's steps only; with
    ``recovery`` the controller appends steps (bounded by ``max_recovery_steps``), the first one forwards, at the capture
    point within the leg's reach from its stance sole. (Measured: the robot still falls with them, docs/walking.md
    "Pushes"; this test checks the capability, not a survival it does not have.)"""
    off, t_push, _ = _pushed_in_the_closing_stand({})
    assert off.fell and off.fall_time_s > t_push and off.recovery_steps == 0 and off.steps_completed == 3
    on, _, ctrl = _pushed_in_the_closing_stand({"recovery": True, "max_recovery_steps": 2})
    plan = on.plan
    assert 1 <= on.recovery_steps <= 2 and plan.appended == on.recovery_steps and len(plan.steps) == 3 + on.recovery_steps
    first = plan.steps[3]
    stance = plan.feet_before(3)[1 - first.side]
    assert plan.ss_start[3] > t_push and first.x > stance.x + 0.02  # after the push, a step forwards
    assert abs(first.x - stance.x) <= on.params.max_step_length_m + 1e-9
    assert abs(first.y - stance.y) >= on.params.min_foot_spacing_m - 1e-9  # never across the stance sole
    assert ctrl.n_planned == 3


def test_an_unpushed_walk_takes_no_recovery_step():
    out = run_dcm_walk(DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.3), steps=6, overrides={"recovery": True}))
    assert not out.fell and out.steps_completed == 6 and out.recovery_steps == 0


def test_a_closing_stand_fall_is_caught_by_a_recovery_step():
    """theta at 0.3 m/s, step adjustment off, pushed sideways (90 deg, Delta v 0.2 m/s, 0.1 s) late in step 3's single
    support: with the plan's 8 steps only it falls in the closing stand, after its last touch-down; with ``recovery`` one
    appended step (within the reach, not across the stance sole) catches it, and it ends standing still and upright (the
    one walk of walk-push's grids, on theta's, that recovery steps saved; docs/walking.md "Recovery steps")."""
    from bipedlab.experiments.walk_push import _push_time
    from bipedlab.sim.dcm_walk import build_dcm_walk
    from bipedlab.sim.sensors import Push

    def walk(recovery: bool):
        over = {"step_adjustment": False, "recovery": recovery}
        base = DcmWalkSetup(robot="theta", command=VelocityCommand(vx=0.3), steps=8, overrides=over)
        sim = build_dcm_walk(base)
        mass = float(sim.plant.model.body_mass.sum())
        push = Push(t_s=_push_time(sim.controller.plan, 3, "late_single"), duration_s=0.1, force=(0.0, 0.2 * mass / 0.1, 0.0), body=sim.plant.spec.trunk)
        return run_dcm_walk(DcmWalkSetup(robot="theta", command=base.command, steps=8, overrides=over, pushes=(push,)), sim=sim)

    off = walk(False)
    assert off.fell and off.steps_completed == 8 and off.recovery_steps == 0
    assert off.fall_time_s > off.plan.ss_end[7]  # after the last planned touch-down: in the closing stand
    on = walk(True)
    assert not on.fell, on.cause
    assert on.recovery_steps >= 1 and on.steps_completed == 8 + on.recovery_steps
    for k in range(8, len(on.plan.steps)):
        step, stance = on.plan.steps[k], on.plan.feet_before(k)[1 - on.plan.steps[k].side]
        assert abs(step.x - stance.x) <= on.params.max_step_length_m + 1e-9
        # on its own side of the stance sole (sent at least min_foot_spacing_m off it; the footstep is where it landed)
        assert (step.y - stance.y) * (1 if step.side == 0 else -1) > 0.5 * on.params.min_foot_spacing_m
    L = on.log
    R = L["trunk_R"].reshape(-1, 3, 3)
    assert np.arccos(np.clip(R[-1, 2, 2], -1.0, 1.0)) < 0.05  # upright
    v = np.linalg.norm(L["com_true"][-1, :2] - L["com_true"][-6, :2]) / (L["t"][-1] - L["t"][-6])
    assert v < 0.05  # at rest
