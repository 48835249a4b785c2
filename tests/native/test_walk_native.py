"""The compiled walking tick against the Python controller it ports (bipedlab.native.walk)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bipedlab import native
from bipedlab.exceptions import ConfigError
from bipedlab.sim.sensors import Push, SensorNoise
from bipedlab.sim.walk_loop import FALL_HEIGHT_FRACTION, FALL_TILT_RAD, WalkSetup, build_walk, run_walk
from bipedlab.walking import WalkParams
from bipedlab.walking.controller import GainParams, KneeControl

pytestmark = pytest.mark.skipif(not native.available(), reason=str(native.UNAVAILABLE_REASON))


def _lockstep(setup: WalkSetup, seconds: float):
    """Both ticks on identical sensor readings, tick by tick, for ``seconds``.

    The compiled tick steps plant A; before each of its ticks A is copied into B and the
    Python controller (a second, identical one) reads B. Yields per tick both torques and
    the compiled side's internal values next to the Python command.
    """
    from bipedlab.native.walk import NativeWalk

    a, b = build_walk(setup), build_walk(setup)  # same plant, start pose, controller, noise seed
    m = a.plant.model
    torso = m.body("torso").id
    dof = np.array([int(m.jnt_dofadr[m.actuator_trnid[i, 0]]) for i in range(m.nu)])
    n = int(round(seconds / m.opt.timestep))
    z_fall = FALL_HEIGHT_FRACTION * float(a.data.xpos[torso][2])
    nat = NativeWalk(a.controller, a.reader, a.plant, torso=torso, dof=dof, z_fall=z_fall, cos_fall=float(np.cos(FALL_TILT_RAD)), n_ticks=n)
    for _ in range(n):
        mujoco.mj_copyData(b.data, m, a.data)
        t = float(a.data.time)
        nat.run(m, a.data, t, 1)
        cmd = b.controller.step(t, b.reader.read(b.data))
        yield t, nat, cmd, b.controller


def _compare(setup: WalkSetup, seconds: float) -> dict:
    worst = {"torque": 0.0, "com_ref": 0.0, "zmp": 0.0, "base_pos": 0.0, "base_rot": 0.0, "cops": 0.0}
    phases, knees = set(), set()
    from bipedlab.knee import KneePhase

    knee_phase = {KneePhase.TRANSITION: 0, KneePhase.CONTACT: 1, KneePhase.FREE: 2}  # knee.hpp's kPhase*
    for t, nat, cmd, ref in _lockstep(setup, seconds):
        c = nat.command()
        assert c.phase is cmd.phase and c.step == cmd.step and c.support == cmd.support, f"t = {t}: planner state differs"
        assert c.posture_valid == cmd.posture_valid and c.knee_modes == cmd.knee_modes, f"t = {t}"
        assert [nat.tick.knee_phase(s) for s in (0, 1)] == [knee_phase[k.phase] for k in ref.clutch], f"t = {t}: knee phases differ"
        for key, x, y in (("torque", c.torque, cmd.torque), ("com_ref", c.com_ref, cmd.com_ref), ("zmp", c.zmp, cmd.zmp),
                          ("base_pos", c.base_pos, cmd.base_pos), ("base_rot", c.base_rot, cmd.base_rot), ("cops", c.cops, cmd.cops)):
            if np.all(np.isnan(x)) and np.all(np.isnan(y)):
                continue
            worst[key] = max(worst[key], float(np.max(np.abs(np.asarray(x) - np.asarray(y)))))
        phases.add(cmd.phase)
        knees.update(k.phase for k in ref.clutch)
    worst["phases"], worst["knee_phases"] = phases, knees
    return worst


def test_compiled_tick_equals_the_python_controller_tick_by_tick():
    """Same sensor readings -> same torques, references, ZMP and posture estimate (to rounding), through 2 steps."""
    w = _compare(WalkSetup(params=WalkParams(n_steps=2)), 7.7)
    from bipedlab.walking.pattern import Phase

    from bipedlab.knee import KneePhase

    assert {Phase.STAND, Phase.DOUBLE, Phase.SINGLE, Phase.ABSORB} <= w["phases"]  # the planner hand-over ran
    assert {KneePhase.TRANSITION, KneePhase.CONTACT} <= w["knee_phases"]  # the knees switched sides
    assert w["torque"] < 1e-8, w  # N m (torques are O(10); measured ~1e-11: rounding of the IK's products)
    for key in ("com_ref", "zmp", "base_pos", "base_rot", "cops"):
        assert w[key] < 1e-12, (key, w)


def test_compiled_tick_sees_the_same_sensor_noise():
    """F/T noise and encoder quantization: drawn from the same seeded stream as SensorReader."""
    noise = SensorNoise(force_std=2.0, torque_std=0.05, encoder_counts=2**16)
    w = _compare(WalkSetup(params=WalkParams(n_steps=1), noise=noise, seed=3), 3.5)
    from bipedlab.walking.pattern import Phase

    assert Phase.SINGLE in w["phases"]
    assert w["torque"] < 1e-8 and w["zmp"] < 1e-12 and w["cops"] < 1e-12, w


def test_native_and_python_walks_agree():
    """Closed loop: the compiled 2-step walk walks like the Python one."""
    py = run_walk(WalkSetup(params=WalkParams(n_steps=2), backend="python"))
    nat = run_walk(WalkSetup(params=WalkParams(n_steps=2), backend="native"))
    assert py.backend == "python" and nat.backend == "native"
    assert not nat.fell and nat.steps_completed == py.steps_completed == 2
    assert nat.duration_s == pytest.approx(py.duration_s, abs=0.005)
    assert set(nat.log) == set(py.log) and len(nat.log["t"]) == len(py.log["t"])
    np.testing.assert_allclose(nat.log["com_true"], py.log["com_true"], atol=2e-3)  # m
    assert nat.energy_j == pytest.approx(py.energy_j, rel=0.02)


def test_native_pushes_act_like_python_ones():
    push = (Push(t_s=3.0, duration_s=0.1, force=(0.0, 40.0, 0.0)),)
    py = run_walk(WalkSetup(params=WalkParams(n_steps=1), pushes=push, backend="python"))
    nat = run_walk(WalkSetup(params=WalkParams(n_steps=1), pushes=push, backend="native"))
    np.testing.assert_allclose(nat.log["com_true"], py.log["com_true"], atol=2e-3)
    moved = np.max(np.abs(nat.log["com_true"][:, 1] - run_walk(WalkSetup(params=WalkParams(n_steps=1))).log["com_true"][:, 1]))
    assert moved > 5e-3  # the push did act (4 N s on the trunk)


def test_backend_choice_and_errors():
    with pytest.raises(ConfigError, match="backend"):
        WalkSetup(backend="gpu")
    with pytest.raises(ConfigError, match="clutch knees only"):
        run_walk(WalkSetup(params=WalkParams(n_steps=1), gains=GainParams(knee_control=KneeControl.PD), backend="native"), max_time_s=0.01)
    auto = run_walk(WalkSetup(params=WalkParams(n_steps=1), gains=GainParams(knee_control=KneeControl.PD)), max_time_s=0.05)
    assert auto.backend == "python"  # auto falls back to Python where the compiled tick does not apply
    assert run_walk(WalkSetup(params=WalkParams(n_steps=1)), max_time_s=0.05).backend == "native"
