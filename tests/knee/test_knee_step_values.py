"""``KneeController.step_values`` (floats) against ``step`` (dataclasses): same torques, status and state, bit for bit."""

from __future__ import annotations

import itertools
import math

import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.knee import KneeCommand, KneeController, KneeMode, KneeParams, KneeSensors, KneeVariant
from bipedlab.knee.controller import check_command_values, check_readings

CONFIGS = list(itertools.product(KneeVariant, (False, True), (False, True), (0.001, 0.004)))
READINGS = ("theta_drive", "theta_drive_dot", "theta_shank", "theta_shank_dot")


def _params(i: int, variant: KneeVariant, lagged: bool, follows: bool, dt: float) -> KneeParams:
    """The config under test, with the minor options varied across configs too."""
    return KneeParams(
        variant=variant, lagged_velocity=lagged, contact_follows_shank=follows, control_dt_s=dt, contact_friction_ff=i % 5 != 2,
        anticipation_s=0.02 if variant is KneeVariant.POSITION and i % 2 else 0.0,
        spline_matches_velocity=i % 3 == 0, free_follows_shank=i % 4 == 1,
    )


def _state(c: KneeController) -> dict[str, str]:
    """The controller's internal state (repr: exact floats, NaN equal to NaN), without the lazy status cache."""
    return {k: repr(v) for k, v in vars(c).items() if k != "_status_cache"}


def _status_key(c: KneeController) -> tuple:
    s = c.status
    return s.phase, s.side, repr(s.q), repr(s.qdot), repr(s.theta_ref), repr(s.torque_nm)


def _drive(loop, i: int, params: KneeParams, n: int, read_status_every: int = 1):
    """The shared random closed loop (``loop``: the ``knee_closed_loop`` fixture) driven by ``step``; the same
    readings fed to ``step_values``.

    Yields the sample index and both controllers after every sample. The command's mode is sometimes a
    string (``step`` accepts it).
    """
    a, b = KneeController(params), KneeController(params)

    def both(k, inputs):
        t, d, vd, s, vs, mode, cmd, cmd_dot = inputs
        command = KneeCommand(mode=mode.value if k % 5 == 0 else mode, theta_cmd=cmd, theta_cmd_dot=cmd_dot)
        tau = a.step(t, KneeSensors(d, vd, s, vs), command)
        tau_b = b.step_values(*inputs)
        assert tau.hex() == tau_b.hex(), (k, tau, tau_b)
        return tau

    for k, _, _ in loop(params, 1000 + i, n, both):
        if k % read_status_every == 0:
            assert _status_key(a) == _status_key(b), k
        assert _state(a) == _state(b), k
        yield k, a, b


@pytest.mark.parametrize(("i", "config"), list(enumerate(CONFIGS)), ids=lambda c: str(c))
def test_step_values_matches_step_exactly(knee_closed_loop, i, config):
    params = _params(i, *config)
    phases = set()
    for _, a, b in _drive(knee_closed_loop, i, params, 3000):
        assert a.phase is a.status.phase and b.phase is b.status.phase
        phases.add(a.status.phase)
    assert len(phases) >= 2  # the sequence leaves its first phase (all three across the configs)


def test_all_phases_are_visited(knee_closed_loop):
    seen = set()
    for i, config in enumerate(CONFIGS):
        for _, a, _ in _drive(knee_closed_loop, i, _params(i, *config), 1500):
            seen.add(a.status.phase)
    assert len(seen) == 3


def test_status_is_lazy_but_reads_the_same_at_any_time(knee_closed_loop):
    params = _params(5, KneeVariant.CLUTCH, True, True, 0.001)
    for k, a, b in _drive(knee_closed_loop, 5, params, 2000, read_status_every=7):
        if k % 7 == 0:
            assert b.status is b.status  # cached until the next sample
    b.reset()
    a.reset()
    assert _status_key(a) == _status_key(b)


@pytest.mark.parametrize("field", READINGS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_step_values_rejects_a_non_finite_reading_like_step(field, bad):
    good = dict(theta_drive=0.1, theta_drive_dot=0.0, theta_shank=0.1, theta_shank_dot=0.0)
    values = {**good, field: bad}
    fast, ref = KneeController(), KneeController()
    with pytest.raises(ConfigError) as e_ref:
        ref.step(0.0, KneeSensors(**values), KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1))
    before = _state(fast)
    with pytest.raises(ConfigError) as e_fast:
        fast.step_values(0.0, *values.values(), KneeMode.EXTENSION, 0.1)
    assert e_fast.value.field == field and field in str(e_fast.value)
    assert str(e_fast.value) == str(e_ref.value)
    assert _state(fast) == before  # nothing changed


@pytest.mark.parametrize("field", ["theta_cmd", "theta_cmd_dot"])
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_step_values_rejects_a_non_finite_command_like_the_dataclass(field, bad):
    cmd = {"theta_cmd": 0.1, "theta_cmd_dot": 0.0, field: bad}
    with pytest.raises(ConfigError) as e_ref:
        KneeCommand(mode=KneeMode.FLEXION, **cmd)
    c = KneeController()
    before = _state(c)
    with pytest.raises(ConfigError) as e_fast:
        c.step_values(0.0, 0.1, 0.0, math.nan, 0.0, KneeMode.FLEXION, cmd["theta_cmd"], cmd["theta_cmd_dot"])
    assert e_fast.value.field == field and str(e_fast.value) == str(e_ref.value)  # the command is checked first
    assert _state(c) == before


def test_a_finite_set_whose_sum_overflows_is_not_rejected():
    a, b = KneeController(), KneeController()
    tau = a.step(0.0, KneeSensors(1e308, 0.0, 1e308, 0.0), KneeCommand(mode=KneeMode.FREE, theta_cmd=0.0))
    assert b.step_values(0.0, 1e308, 0.0, 1e308, 0.0, KneeMode.FREE, 0.0) == tau
    check_readings(1e308, 1e308, 0.0, 0.0)
    check_command_values(1e308, 1e308)
