"""Link faults against a real emulated board (lock-step): detected, counted, never applied.

The board runs P-only with kp = 1 duty LSB per count and the encoder at 0, so
its duty *is* the reference it applied; cycle k sends reference 100 (k + 1).
"""

from __future__ import annotations

import math

import pytest

from bipedlab.joints.board import BoardDriver, DriverParams, JointGains
from bipedlab.joints.board_layout import BoardLayout
from bipedlab.joints.codec import Status
from bipedlab.joints.faults import Fault, FaultInjector
from bipedlab.joints.fixed_point import RAD_PER_COUNT

LAYOUT = BoardLayout(boards=(("a", "b", "c", "d"),))
HW = {0: ((0, 0, 0, 0), (0, 0, 0, 0))}
WATCHDOG = 5


def ref_counts(k: int) -> int:
    return 100 * (k + 1)


def refs(k: int) -> dict[str, float]:
    return {n: ref_counts(k) * RAD_PER_COUNT for n in LAYOUT.joints}


def run(faults: FaultInjector, cycles: int, *, on_cycle=None):
    with BoardDriver.with_emulators(LAYOUT, {n: (-1.0, 1.0) for n in LAYOUT.joints}, DriverParams(watchdog_cycles=WATCHDOG), faults={0: faults}) as drv:
        drv.set_gains({n: JointGains(kp=1 / math.pi, kd=0.0) for n in LAYOUT.joints})
        host, board = [], []
        for k in range(cycles):
            if on_cycle:
                on_cycle(k, drv)
            m = drv.exchange(k, refs(k), HW)[0]
            host.append(m)
            board.append(drv.links[0].hw_output)
        return host, board, drv.links[0].stats


def applied(board, k):
    return board[k].duty_q15[0]


def test_clean_link_applies_every_reference():
    host, board, stats = run(FaultInjector(), 10)
    assert [applied(board, k) for k in range(10)] == [ref_counts(k) for k in range(10)]
    assert stats.bad_crc == stats.stale == stats.lost == stats.unacked == stats.board_rx_bad == 0


def test_outgoing_faults_are_detected_and_never_applied():
    plan = {3: Fault.CORRUPT, 5: Fault.DROP, 7: Fault.DUPLICATE, 9: Fault.DELAY}
    host, board, stats = run(FaultInjector(outgoing=plan), 14)
    duty = [applied(board, k) for k in range(14)]
    assert duty[3] == ref_counts(2)  # corrupt frame rejected: the previous reference holds
    assert duty[5] == ref_counts(4)  # dropped: previous holds
    assert duty[7] == ref_counts(7)  # duplicate: applied once, the copy rejected
    assert duty[9] == ref_counts(8)  # delayed: not there in time
    assert duty[10] == ref_counts(10)  # the late frame 9 arrives after 10 and is rejected as stale
    assert all(duty[k] >= duty[k - 1] for k in range(1, 14))  # never an older reference after a newer one
    assert stats.board_rx_bad == 1  # the corrupted frame, counted by the board
    assert stats.board_rx_stale == 2  # duplicate + late
    assert stats.unacked == 3  # cycles 3, 5, 9: the host sees its reference was not applied
    assert stats.watchdog_reports == 0


def test_incoming_faults_are_detected_and_never_used():
    plan = {2: Fault.CORRUPT, 4: Fault.DROP, 6: Fault.DUPLICATE, 8: Fault.DELAY}
    host, board, stats = run(FaultInjector(incoming=plan), 12)
    assert host[2] is None and host[4] is None and host[8] is None
    assert host[6] is not None and host[9] is not None
    seqs = [m.seq for m in host if m is not None]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)  # nothing stale reaches the caller
    assert stats.bad_crc == 1 and stats.bad_frames == 0  # the corrupted one: framing intact, caught by the CRC
    assert stats.lost == 3  # corrupt, dropped and delayed each leave a gap in the board's sequence
    assert stats.stale == 2  # the duplicate and the late one


def test_watchdog_brakes_on_a_lost_link_and_the_host_recovers():
    lost = range(10, 20)
    host, board, stats = run(FaultInjector(outgoing={k: Fault.DROP for k in lost}), 25)
    for k in range(10, 10 + WATCHDOG - 1):
        assert Status.WATCHDOG not in board[k].status and applied(board, k) == ref_counts(9)
    for k in range(10 + WATCHDOG - 1, 20):
        assert Status.WATCHDOG in board[k].status and Status.BRAKE in board[k].status and applied(board, k) == 0
    assert Status.WATCHDOG in host[15].status  # reported to the host
    for k in range(20, 25):  # link back: running again with the fresh reference
        assert Status.WATCHDOG not in board[k].status and applied(board, k) == ref_counts(k)
    assert board[-1].watchdog_trips == 1 and stats.watchdog_reports == 20 - (10 + WATCHDOG - 1)


def test_board_reset_mid_run_is_detected_and_recovered():
    def reset_at_8(k, drv):
        if k == 8:
            drv.emulators[0].restart()

    host, board, stats = run(FaultInjector(), 14, on_cycle=reset_at_8)
    assert Status.BOOT in board[8].status and Status.BRAKE in board[8].status and applied(board, 8) == 0
    assert stats.resets_detected == 1
    for k in range(9, 14):  # the host configured it again and it runs
        assert Status.BOOT not in board[k].status and applied(board, k) == ref_counts(k)


def test_a_dead_board_times_out():
    def kill_at_3(k, drv):
        if k == 3:
            drv.emulators[0].stop()
            drv.params.__dict__  # noqa: B018 (params stay frozen)

    with BoardDriver.with_emulators(LAYOUT, {n: (-1.0, 1.0) for n in LAYOUT.joints}, DriverParams(reply_timeout_s=0.05)) as drv:
        drv.set_gains({n: JointGains(kp=1.0, kd=0.0) for n in LAYOUT.joints})
        out = []
        for k in range(5):
            kill_at_3(k, drv)
            out.append(drv.exchange(k, refs(k), HW)[0])
        assert out[2] is not None and out[3] is None and out[4] is None
        assert drv.links[0].stats.timeouts == 2 and drv.links[0].hw_output is None
        from bipedlab.joints.codec import Tick

        link = drv.links[0]
        for k in range(20000):  # nobody reads the terminal: the host must not block, it drops
            link.send_tick(Tick(board=0, tick=k & 0xFFFF, encoder=(0,) * 4, current_ma=(0,) * 4))
            if link.stats.tx_dropped:
                break
        assert link.stats.tx_dropped == 1


@pytest.mark.parametrize("fault", list(Fault))
def test_fault_injector_shapes(fault):
    inj = FaultInjector(outgoing={0: fault})
    frame = b"\x03\x01\x02\x01\x00"
    first = inj.apply_outgoing(0, frame)
    second = inj.apply_outgoing(1, frame)
    expected = {Fault.CORRUPT: 1, Fault.DROP: 0, Fault.DUPLICATE: 2, Fault.DELAY: 0}[fault]
    assert len(first) == expected and (len(second) == 2) == (fault is Fault.DELAY)
    assert all(f.endswith(b"\x00") and 0 not in f[:-1] for f in first + second)


@pytest.mark.parametrize("seed", range(5))
def test_corrupt_keeps_the_framing_and_only_the_crc_catches_it(seed):
    import numpy as np

    from bipedlab.joints.codec import DecodeStatus, Measurement, Reference, Status, decode_frame, encode_frame

    rng = np.random.default_rng(seed)
    small = lambda: tuple(int(x) for x in rng.integers(-3, 3, size=4))  # noqa: E731  (many zero bytes: many COBS code bytes)
    for msg in (Reference(board=0, seq=int(rng.integers(0, 9)), angle=small()),
                Measurement(board=0, seq=1, ack=1, status=Status.GAINS, angle=small(), current_ma=small(), duty_q15=small(), rx_bad=0, rx_stale=0, watchdog_trips=0)):
        frame = encode_frame(msg)
        bad = FaultInjector(outgoing={0: Fault.CORRUPT}).apply_outgoing(0, frame)[0]
        assert len(bad) == len(frame) and bad != frame and bad.endswith(b"\x00") and 0 not in bad[:-1]
        assert decode_frame(bad[:-1]).status is DecodeStatus.BAD_CRC


def test_emulator_survives_random_bytes_on_its_link():
    """Fuzz the board process through its terminal: it keeps running and answering."""
    import numpy as np

    rng = np.random.default_rng(11)
    with BoardDriver.with_emulators(LAYOUT, {n: (-1.0, 1.0) for n in LAYOUT.joints}, DriverParams()) as drv:
        drv.set_gains({n: JointGains(kp=1 / math.pi, kd=0.0) for n in LAYOUT.joints})
        fd = drv.emulators[0].master_fd
        for _ in range(20):
            _write_all(fd, rng.integers(0, 256, size=1000, dtype=np.uint8).tobytes())
        _write_all(fd, b"\x00")
        ok = [drv.exchange(k, refs(k), HW)[0] for k in range(5)]
        assert drv.emulators[0].running
        assert ok[-1] is not None and drv.links[0].hw_output.duty_q15[0] == ref_counts(4)
        assert ok[-1].rx_bad > 0


def _write_all(fd: int, data: bytes, timeout_s: float = 5.0) -> None:
    """Write everything to the non-blocking terminal, waiting while the board drains its input."""
    import os
    import select
    import time

    deadline = time.monotonic() + timeout_s
    while data:
        assert select.select([], [fd], [], max(deadline - time.monotonic(), 0.0))[1], "the board stopped reading its link"
        try:
            data = data[os.write(fd, data):]
        except BlockingIOError:
            continue


@pytest.mark.parametrize("seed", [1, 5, 6])
def test_random_faults_on_both_directions_are_all_counted_and_never_applied(seed):
    """Seeded random fault plans (20 % of the frames of each direction): every corrupted frame is
    rejected and counted exactly once, no older reference is ever applied after a newer one, a clean
    reference is applied in its own cycle, and the host never returns a stale or repeated measurement."""
    import numpy as np

    from bipedlab.joints.faults import random_faults

    cycles = 60
    inj = random_faults(cycles, 0.2, np.random.default_rng(seed))
    out_plan, in_plan = dict(inj.outgoing), dict(inj.incoming)
    assert Fault.CORRUPT in out_plan.values() and Fault.CORRUPT in in_plan.values()
    host, board, stats = run(inj, cycles)
    duty = [applied(board, k) for k in range(cycles)]
    assert stats.board_rx_bad == sum(f is Fault.CORRUPT for f in out_plan.values())
    assert stats.bad_crc == sum(f is Fault.CORRUPT for f in in_plan.values()) and stats.bad_frames == 0
    assert all(duty[k] >= duty[k - 1] for k in range(1, cycles) if duty[k])  # 0 only while the watchdog brakes
    assert all(duty[k] == ref_counts(k) for k in range(cycles) if k not in out_plan)
    seqs = [m.seq for m in host if m is not None]
    assert all(b > a for a, b in zip(seqs, seqs[1:]))
    assert sum(m is None for m in host) >= sum(f in (Fault.CORRUPT, Fault.DROP, Fault.DELAY) for k, f in in_plan.items())
