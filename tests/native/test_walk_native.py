"""The compiled walking tick against the Python controller it ports (bipedlab.native.walk)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from bipedlab import native
from bipedlab.exceptions import ConfigError
from bipedlab.sim.sensors import Push, SensorNoise
from bipedlab.sim.walk_loop import WalkSetup, build_walk, loop_constants, run_walk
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
    n = int(round(seconds / m.opt.timestep))
    nat = NativeWalk(a.controller, a.reader, a.plant, **loop_constants(a))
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


def _both(setup: WalkSetup, **kw):
    """The same walk with each tick; progress call times recorded."""
    out = {}
    for backend in ("python", "native"):
        calls: list[float] = []
        o = run_walk(dataclasses.replace(setup, backend=backend), progress=lambda t, total: calls.append(t), **kw)
        assert o.backend == backend
        out[backend] = (o, calls)
    return out["python"], out["native"]


CLOSED_LOOP = {
    "two steps to DONE": (WalkSetup(params=WalkParams(n_steps=2)), {}),
    "a push that fells it": (WalkSetup(params=WalkParams(n_steps=2), pushes=(Push(t_s=3.0, duration_s=0.1, force=(0.0, 600.0, 0.0)),)), {}),
    "mass error and sensor noise": (WalkSetup(params=WalkParams(n_steps=1), mass_error=0.3, seed=4,
                                              noise=SensorNoise(force_std=2.0, torque_std=0.2, encoder_counts=4096)), {}),
    "no standing, no absorption (planner at t = 0)": (WalkSetup(params=WalkParams(n_steps=2, stand_s=0.0, absorption_s=0.0)), {}),
    "cut by max_time_s": (WalkSetup(params=WalkParams(n_steps=2)), {"max_time_s": 2.345}),
    "a push that blows up the simulation": (WalkSetup(params=WalkParams(n_steps=1), pushes=(Push(t_s=1.0, duration_s=0.01, force=(0.0, 1e12, 0.0)),)), {}),
}


@pytest.mark.parametrize("name", list(CLOSED_LOOP))
def test_native_and_python_walks_agree(name, tmp_path, monkeypatch):
    """Closed loop, same outcome to rounding: fall, time and cause, steps, duration, progress calls, energy, the whole log."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory
    setup, kw = CLOSED_LOOP[name]
    (py, py_calls), (nat, nat_calls) = _both(setup, **kw)
    assert (nat.fell, nat.fall_time_s, nat.cause, nat.steps_completed, nat.duration_s) == (py.fell, py.fall_time_s, py.cause, py.steps_completed, py.duration_s)
    assert nat_calls == py_calls and len(nat_calls) > 3
    assert nat.energy_j == pytest.approx(py.energy_j, rel=1e-9)
    assert set(nat.log) == set(py.log) and len(nat.log["t"]) == len(py.log["t"])
    noisy = setup.noise.force_std > 0
    # with both feet down the estimate takes the foot with more load: a tie on a symmetric stance
    # goes either way at rounding level (the two feet's estimates differ by ~1e-5 m); exact elsewhere
    both_feet = py.log["support"] < 0
    for key, x in py.log.items():
        y = nat.log[key]
        if x.dtype.kind == "f":
            tol = (1e-5 if key == "torque" else 1e-7) if noisy else (1e-8 if key == "torque" else 1e-10)
            if key in ("base_pos_est", "base_rpy_est", "posture_error_rad"):
                np.testing.assert_allclose(y[both_feet], x[both_feet], rtol=0, atol=1e-4, err_msg=key)
                x, y = x[~both_feet], y[~both_feet]
            np.testing.assert_allclose(y, x, rtol=1e-6 if noisy else 1e-9, atol=tol, err_msg=key)
        else:
            np.testing.assert_array_equal(y, x, err_msg=key)
    if "fells" in name:
        assert nat.fell and "tilted" in nat.cause
    if "blows up" in name:  # MuJoCo resets a diverged state itself: still a fall, with its cause
        assert nat.fell and "diverged" in nat.cause and nat.fall_time_s == pytest.approx(1.0, abs=0.02)


def test_native_pushes_act():
    push = (Push(t_s=3.0, duration_s=0.1, force=(0.0, 40.0, 0.0)),)
    pushed = run_walk(WalkSetup(params=WalkParams(n_steps=1), pushes=push, backend="native")).log["com_true"][:, 1]
    plain = run_walk(WalkSetup(params=WalkParams(n_steps=1), backend="native")).log["com_true"][:, 1]
    assert np.max(np.abs(pushed - plain)) > 5e-3  # 4 N s on the trunk moved it (and the comparison above is not vacuous)


def test_a_mujoco_error_is_raised_not_fatal(monkeypatch, tmp_path):
    """An mj_step error becomes mujoco.FatalError in both ticks (MuJoCo's default handler would end the process)."""
    monkeypatch.chdir(tmp_path)  # MuJoCo logs the error to MUJOCO_LOG.TXT in the working directory
    import bipedlab.sim.walk_loop as loop

    make = loop.make_plant

    def broken(setup):
        plant = make(setup)
        plant.model.opt.integrator = 9  # no such integrator: mj_step reports an error
        return plant

    monkeypatch.setattr(loop, "make_plant", broken)
    for backend in ("python", "native"):
        with pytest.raises(mujoco.FatalError, match="integrator"):
            run_walk(WalkSetup(params=WalkParams(n_steps=1), backend=backend), max_time_s=0.05)


def test_noise_is_drawn_in_chunks_beyond_the_first(monkeypatch):
    """More ticks than one noise chunk: refilled from the same stream (equal to the Python tick's noise)."""
    import bipedlab.native.walk as nw

    monkeypatch.setattr(nw, "NOISE_CHUNK", 700)
    w = _compare(WalkSetup(params=WalkParams(n_steps=1), noise=SensorNoise(force_std=2.0), seed=5), 2.0)
    assert w["torque"] < 1e-8 and w["cops"] < 1e-12, w


def _records(sim):
    """The tick's two records: the controller's TickConfig and the loop's TickLoop."""
    from bipedlab.native.walk import tick_loop

    return sim.controller.config, tick_loop(sim.reader, **loop_constants(sim))


def test_tick_rejects_bad_indices():
    """Indices outside the plant or the model, a wrong noise layout, a bad side: errors, never memory reads."""
    from bipedlab.native import _tick

    sim = build_walk(WalkSetup(params=WalkParams(n_steps=1)))
    m = sim.plant.model
    config, loop = _records(sim)
    tick = _tick.WalkTick(config, loop)
    with pytest.raises(IndexError):
        tick.fz(2)
    with pytest.raises(ValueError, match="per_tick"):
        tick.set_noise(np.zeros(12), 6)  # no noise configured: 0 per tick
    with pytest.raises(ValueError, match="torso"):
        _tick.WalkTick(config, dataclasses.replace(loop, torso=10_000)).run(m._address, sim.data._address, 0.0, 1)
    with pytest.raises(ValueError, match="q_index"):
        _tick.WalkTick(dataclasses.replace(config, q_index=(0,) * 11 + (999,)), loop)
    with pytest.raises(KeyError, match="record lacks enc"):
        _tick.WalkTick(object(), loop)  # a record without the law's fields


def test_backend_choice_and_errors():
    with pytest.raises(ConfigError, match="backend"):
        WalkSetup(backend="gpu")
    with pytest.raises(ConfigError, match="clutch knees only"):
        run_walk(WalkSetup(params=WalkParams(n_steps=1), gains=GainParams(knee_control=KneeControl.PD), backend="native"), max_time_s=0.01)
    auto = run_walk(WalkSetup(params=WalkParams(n_steps=1), gains=GainParams(knee_control=KneeControl.PD)), max_time_s=0.05)
    assert auto.backend == "python"  # auto falls back to Python where the compiled tick does not apply
    assert run_walk(WalkSetup(params=WalkParams(n_steps=1)), max_time_s=0.05).backend == "native"
    with pytest.raises(ConfigError, match="push body"):
        build_walk(WalkSetup(pushes=(Push(t_s=50.0, duration_s=0.1, force=(1.0, 0.0, 0.0), body="nonexistent"),)))
