"""appA-tracking and appA-timing: fast variants in the suite, full runs behind -m slow."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bipedlab.experiments import get

pytestmark = pytest.mark.timeout(300)


def _run(name, tmp_path, *, fast):
    exp = get(name)
    res = exp.execute(tmp_path, fast=fast)
    on_disk = json.loads((tmp_path / "metrics.json").read_text())
    summary = json.loads((tmp_path / "experiment.json").read_text())
    assert on_disk["experiment"] == name and summary["comparison"] and summary["notes"]
    for row in summary["comparison"]:
        assert set(row) == {"quantity", "thesis", "measured", "agrees"}
    return res.metrics


def test_tracking_fast(tmp_path):
    m = _run("appA-tracking", tmp_path, fast=True)
    assert m["boards"] == 5 and m["cycles"] == round(2 * (0.2 + 0.6 + 0.4) / 0.004)
    assert not m["fell"] and m["swing_foot_lift_m"] > 0.005
    assert 0 < m["max_tracking_error_rad"] < 0.1 and 0 < m["max_pwm_ratio"] <= 1
    assert m["link_errors_total"] == 0 and m["board_rx_bad_total"] == 0
    assert (tmp_path / "tracking.npz").is_file()


def test_tracking_is_deterministic(tmp_path):
    a = _run("appA-tracking", tmp_path / "a", fast=True)
    b = _run("appA-tracking", tmp_path / "b", fast=True)
    assert a == b


def test_timing_fast(tmp_path):
    m = _run("appA-timing", tmp_path, fast=True)
    for suffix in ("", "_4_boards"):
        # the boards' 4 ms clocks bound the mean from below; a loaded machine only adds
        # jitter and missed slots (not asserted: the suite runs on shared machines)
        assert m[f"cycle_mean_ms{suffix}"] > 3.9 and m[f"cycles{suffix}"] > 0
        assert m[f"cycle_var_ms2{suffix}"] >= 0 and m[f"missed_cycles{suffix}"] >= 0
        assert math.isfinite(m[f"host_handling_mean_us{suffix}"])


def test_bad_config_is_rejected():
    from bipedlab.exceptions import ConfigError

    with pytest.raises(ConfigError, match="board_counts must be in 1..5"):
        get("appA-timing").make_config({"board_counts": "2,9"})
    with pytest.raises(ConfigError, match="parameter 'support': cannot read 'up' as Leg"):
        get("appA-tracking").make_config({"support": "up"})


@pytest.mark.slow
def test_tracking_full_against_the_thesis(tmp_path):
    m = _run("appA-tracking", tmp_path, fast=False)
    assert not m["fell"]
    assert m["max_tracking_error_rad"] < 0.019  # thesis A.3
    assert m["max_pwm_ratio"] < 0.4  # thesis A.3
    assert (tmp_path / "fig_a7_tracking.png").is_file()


@pytest.mark.slow
def test_timing_full(tmp_path):
    m = _run("appA-timing", tmp_path, fast=False)
    assert m["cycle_mean_ms"] > 3.9  # the figure itself depends on the machine's load (see the notes)
    per_board = json.loads((tmp_path / "timing_per_board.json").read_text())
    for boards in per_board.values():
        for b in boards.values():  # a pty link corrupts nothing: the jitter is scheduling only
            assert b["link"]["bad_crc"] == 0 and b["link"]["bad_frames"] == 0 and b["link"]["lost"] == 0


def test_tracking_with_link_faults_and_a_board_reset(tmp_path):
    exp = get("appA-tracking")
    cfg = exp.make_config({"link_fault_rate": "0.05", "reset_board": "2", "reset_at_s": "0.9"}, fast=True)
    m = exp.execute(tmp_path, cfg).metrics
    assert m["faults_injected"] > 0 and m["resets_detected_total"] == 1
    assert m["board_rx_bad_total"] > 0 and m["board_rx_stale_total"] > 0 and m["bad_crc_total"] + m["bad_frames_total"] > 0
    assert not m["fell"] and np.isfinite(m["max_tracking_error_rad"])


def test_tracking_rejects_an_unknown_board_to_reset(tmp_path):
    from bipedlab.exceptions import ConfigError

    exp = get("appA-tracking")
    with pytest.raises(ConfigError, match=r"unknown board id 7; boards: 0, 1, 2, 3, 4"):
        exp.execute(tmp_path, exp.make_config({"reset_board": "7"}, fast=True))
    with pytest.raises(ConfigError, match=r"reset_at_s -1.0 s outside the step \[0, 2.4\) s"):
        exp.execute(tmp_path, exp.make_config({"reset_board": "1", "reset_at_s": "-1"}, fast=True))
    with pytest.raises(ConfigError, match=r"reset_at_s 9.0 s outside the step"):
        exp.execute(tmp_path, exp.make_config({"reset_board": "1", "reset_at_s": "9"}, fast=True))


def test_timing_interrupted_keeps_the_finished_case_and_stops_the_threads_cleanly(tmp_path, monkeypatch):
    """Ctrl-C in the second case: the first case's metrics are on disk, no thread dies on a closed link."""
    import threading
    import time
    import types

    import bipedlab.joints.realtime as rt

    calls, thread_errors = [], []

    def sleep(s):
        calls.append(s)
        if len(calls) == 2:  # the main thread's wait in the second case
            raise KeyboardInterrupt
        time.sleep(s)

    monkeypatch.setattr(rt, "time", types.SimpleNamespace(perf_counter=time.perf_counter, sleep=sleep))
    monkeypatch.setattr(threading, "excepthook", lambda args: thread_errors.append(args.exc_value))
    exp = get("appA-timing")
    with pytest.raises(KeyboardInterrupt):
        exp.execute(tmp_path, exp.make_config({"duration_s": "0.6", "board_counts": "1,2", "host": "threads"}))
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["interrupted"] is True and m["cycles"] > 0 and m["cycle_mean_ms"] > 3.9
    assert "cycles_2_boards" not in m
    assert set(json.loads((tmp_path / "timing_per_board.json").read_text())) == {"1"}
    assert thread_errors == []


def test_timing_event_loop_interrupted_keeps_the_finished_case_and_restores_the_policy(tmp_path, monkeypatch):
    """Ctrl-C inside the event loop of the second case: first case kept, the host thread back on SCHED_OTHER."""
    import os

    import bipedlab.joints.realtime as rt

    real_loop, calls = rt._loop, []

    def loop(*args):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_loop(*args)

    monkeypatch.setattr(rt, "_loop", loop)
    exp = get("appA-timing")
    with pytest.raises(KeyboardInterrupt):
        exp.execute(tmp_path, exp.make_config({"duration_s": "0.6", "board_counts": "1,2"}))
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["interrupted"] is True and m["cycles"] > 50 and m["cycle_mean_ms"] > 3.9
    assert "cycles_2_boards" not in m
    assert os.sched_getscheduler(0) == os.SCHED_OTHER


@pytest.mark.slow
def test_the_4_board_link_holds_its_cycle_three_runs_in_a_row(tmp_path):
    """Issue 17's target: at most 0.1 % missed 4 ms cycles and at most 0.05 ms^2, in each of three runs.

    Fails on a machine whose hypervisor steals CPU time from it (``cpu_steal_s`` in the message):
    the emulated boards stop with the machine (docs/joints.md).
    """
    for k in range(3):
        m = _run("appA-timing", tmp_path / str(k), fast=False)
        missed = m["missed_cycles_4_boards"] / m["cycles_4_boards"]
        note = f"run {k + 1}: {missed:.3%} missed, {m['cycle_var_ms2_4_boards']:.4f} ms^2, steal {m['cpu_steal_s_4_boards']:.2f} s, load {m['load_average_1min_4_boards']:.2f}"
        assert m["realtime_scheduling_4_boards"], note
        assert missed <= 0.001 and m["cycle_var_ms2_4_boards"] <= 0.05, note
