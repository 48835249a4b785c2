"""Host driver: bad input rejected before sending; bit-exact C PD through the emulator."""

from __future__ import annotations

import os
import select

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.joints.board import BoardDriver, DriverParams, JointGains
from bipedlab.joints.board_layout import BoardLayout
from bipedlab.joints.codec import Status
from bipedlab.joints.fixed_point import angle_scale_q32, count_to_angle16, current_limit, kd_to_fixed, kp_to_fixed, pd_duty, rad_to_angle16, wrap16

LAYOUT = BoardLayout(boards=(("a", "b", "c", "d"), ("e", None, "f")))
LIMITS = {n: (-1.0, 1.0) for n in LAYOUT.joints}
GAINS = {n: JointGains(kp=10.0, kd=0.05) for n in LAYOUT.joints}


def _pending(fd: int) -> bool:
    return bool(select.select([fd], [], [], 0)[0])


@pytest.fixture()
def piped():
    pipes = {b: os.pipe() for b in LAYOUT.board_ids}
    drv = BoardDriver(LAYOUT, LIMITS, DriverParams(), fds={b: w for b, (r, w) in pipes.items()})
    yield drv, {b: r for b, (r, w) in pipes.items()}
    for r, w in pipes.values():
        os.close(r)
        os.close(w)


def test_layout_errors():
    with pytest.raises(ConfigError, match=r"unknown board id 7; boards: 0, 1"):
        LAYOUT.check_board(7)
    with pytest.raises(ConfigError, match="joint 'a' is on two board channels"):
        BoardLayout(boards=(("a",), ("a",)))
    with pytest.raises(ConfigError, match="board 0 has 5 channels"):
        BoardLayout(boards=(("a", "b", "c", "d", "e"),))
    assert LAYOUT.locate("f") == (1, 2)


def test_unknown_board_id_in_driver_is_rejected():
    r, w = os.pipe()
    try:
        with pytest.raises(ConfigError, match=r"unknown board id 9; boards: 0, 1"):
            BoardDriver(LAYOUT, LIMITS, DriverParams(), fds={0: w, 9: w})
    finally:
        os.close(r)
        os.close(w)


def test_bad_gains_rejected_before_sending(piped):
    drv, reads = piped
    bad = {**GAINS, "c": JointGains(kp=200.0, kd=0.0)}
    with pytest.raises(ConfigError, match=r"gain c.kp = 200 1/rad does not fit the board's fixed-point format"):
        drv.set_gains(bad)
    with pytest.raises(ConfigError, match=r"gains for unknown joint\(s\) zz"):
        drv.set_gains({**GAINS, "zz": JointGains(kp=1.0, kd=0.0)})
    assert not any(_pending(r) for r in reads.values())


def test_bad_references_rejected_before_sending(piped):
    drv, reads = piped
    drv.set_gains(GAINS)
    for r in reads.values():
        os.read(r, 4096)
    hw = {b: ((0,) * 4, (0,) * 4) for b in LAYOUT.board_ids}
    refs = {n: 0.0 for n in LAYOUT.joints}
    cases = [
        ({**refs, "e": 1.5}, r"reference 1.5 rad for joint 'e' beyond its limits \[-1, 1\] rad"),
        ({**refs, "b": float("nan")}, r"reference nan rad for joint 'b' beyond its limits"),
        ({k: v for k, v in refs.items() if k != "f"}, r"no reference for joint 'f'"),
        ({**refs, "knee": 0.0}, r"reference for unknown joint\(s\) knee"),
    ]
    for bad, match in cases:
        with pytest.raises(ConfigError, match=match):
            drv.exchange(0, bad, hw)
    with pytest.raises(ConfigError, match=r"unknown board id 5"):
        drv.exchange(0, refs, {**hw, 5: ((0,) * 4, (0,) * 4)})
    assert not any(_pending(r) for r in reads.values())


def test_driver_params_validation():
    with pytest.raises(ConfigError, match="watchdog_cycles 0 outside 1..255"):
        DriverParams(watchdog_cycles=0)
    with pytest.raises(ConfigError, match="current_limit_a 100"):
        DriverParams(current_limit_a=100.0)


def test_c_pd_is_bit_exact_with_the_python_mirror():
    """Random encoder counters, currents and references through the emulator = the mirror."""
    layout = BoardLayout(boards=(("a", "b", "c", "d"),))
    cpr, period = 102000, 0.004
    rng = np.random.default_rng(7)
    gains = {n: JointGains(kp=float(rng.uniform(1, 80)), kd=float(rng.uniform(0, 5))) for n in layout.joints}
    kp = [kp_to_fixed(gains[n].kp) for n in layout.joints]
    kd = [kd_to_fixed(gains[n].kd, period) for n in layout.joints]
    limit_ma = 3000
    scale = angle_scale_q32(cpr)
    with BoardDriver.with_emulators(layout, {n: (-1.0, 1.0) for n in layout.joints}, DriverParams(current_limit_a=3.0), counts_per_rev=cpr) as drv:
        drv.set_gains(gains)
        count = rng.integers(-20000, 20000, size=4)
        prev_e = [None] * 4
        for k in range(200):
            count = count + rng.integers(-900, 900, size=4)
            raw = tuple(int(c) & 0xFFFF for c in count)
            cur = tuple(int(x) for x in rng.integers(-5000, 5000, size=4))
            refs = {n: float(rng.uniform(-1, 1)) for n in layout.joints}
            m = drv.exchange(k, refs, {0: (raw, cur)})[0]
            assert m is not None and Status.BRAKE not in m.status
            for ch, n in enumerate(layout.joints):
                angle = count_to_angle16(int(count[ch]), scale)
                e = wrap16(rad_to_angle16(refs[n]) - angle)
                de = 0 if prev_e[ch] is None else e - prev_e[ch]
                duty, _ = current_limit(pd_duty(kp[ch], kd[ch], e, de), cur[ch], limit_ma)
                assert (m.angle[ch], m.duty_q15[ch]) == (angle, duty), (k, ch)
                prev_e[ch] = e
