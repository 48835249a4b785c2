"""The DCM walk loop's truth log, energy sum and observer hook (bipedlab.sim.dcm_walk, bipedlab.sim.dcm_walk_log)."""

from __future__ import annotations

import mujoco
import numpy as np

from bipedlab.sim.dcm_walk import DcmWalkSetup, _PowerLog, build_dcm_walk, run_dcm_walk
from bipedlab.sim.dcm_walk_log import COLUMNS, TruthLog
from bipedlab.walking.dcm_controller import DcmWalkingController
from bipedlab.walking.footsteps import VelocityCommand

SHORT = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=1)


def test_the_observer_sees_every_tick_and_leaves_the_walk_as_it_was():
    plain = run_dcm_walk(SHORT, max_time_s=0.6)
    sim = build_dcm_walk(SHORT)
    seen = []

    def observer(t, ctrl, cmd):
        assert isinstance(ctrl, DcmWalkingController) and ctrl is sim.controller
        assert abs(float(sim.data.time) - t) < 1e-12  # the plant is still at the tick's start
        side, foot = ctrl.estimate_reference  # what walk-push's estimate probe reads
        seen.append((t, cmd.step, np.array(cmd.dcm), side))

    watched = run_dcm_walk(SHORT, sim=sim, max_time_s=0.6, observer=observer)
    ticks = round(0.6 / SHORT.control_dt)
    assert len(seen) == ticks and np.allclose([s[0] for s in seen], SHORT.control_dt * np.arange(ticks), atol=1e-12)
    # the last observed command is the one logged last (the log's last row is at the end of the last tick)
    np.testing.assert_array_equal(seen[-1][2], watched.log["dcm"][-1])
    assert set(plain.log) == set(watched.log) == set(COLUMNS)
    for k in COLUMNS:
        np.testing.assert_array_equal(plain.log[k], watched.log[k], err_msg=k)
    assert plain.energy_j == watched.energy_j


def test_the_log_keeps_copies_of_the_plants_changing_arrays():
    sim = build_dcm_walk(SHORT)
    m, d = sim.plant.model, sim.data
    log = TruthLog(sim.plant, 1, np.arange(m.nu) + 6)
    cmd = sim.controller.step(0.0, sim.reader.read(d))

    class Servo:
        tau_cmd = np.zeros(m.nu)
        current_ratio = np.zeros(m.nu)

    first = []
    for _ in range(5):
        mujoco.mj_step(m, d)
        log.row(d, cmd, Servo)
        first.append((d.qpos.copy(), d.subtree_com[1].copy(), d.qvel[6:6 + m.nu].copy()))
    a = log.columns()
    assert list(a) == list(COLUMNS) and len(a["t"]) == 5
    np.testing.assert_allclose(a["t"], m.opt.timestep * np.arange(1, 6), atol=1e-12)
    for k, (qpos, com, qvel) in enumerate(first):  # each row as the plant was then, not as it is now
        np.testing.assert_array_equal(a["qpos"][k], qpos)
        np.testing.assert_array_equal(a["com_true"][k], com)
        np.testing.assert_array_equal(a["joint_vel"][k], qvel)
    assert not np.array_equal(a["qpos"][0], a["qpos"][-1])
    assert np.all(a["sole_force"][:, :, 2] > 0) and np.all(np.isfinite(a["zmp_margin"]))  # standing: both soles loaded
    assert all(len(v) == 0 for v in TruthLog(sim.plant, 1, np.arange(3)).columns().values())


def test_the_energy_is_the_per_step_sum_to_the_bit():
    rng = np.random.default_rng(3)
    dof = np.array([6, 8, 7, 9])
    dt = 1e-3
    log, energy = _PowerLog(4, 12, dof, dt, block=3), 0.0  # blocks of 3 steps: folded 16 times
    for k in range(50):
        tau, qvel = rng.normal(size=4), rng.normal(size=12)
        log.add(tau, qvel)
        energy += float(np.abs(tau * qvel[dof]).sum()) * dt  # the loop's sum before the log
        if k == 20:
            assert log.energy_j() == energy  # so far, and it goes on
    assert log.energy_j() == energy
