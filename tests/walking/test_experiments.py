"""Fast variants of the walking experiments and the demo (headless)."""

from __future__ import annotations

import json

import pytest

from bipedlab.demo import main as demo_main
from bipedlab.experiments import get


def test_robustness_fast_variant(tmp_path):
    exp = get("ch5-walk-robustness")
    cfg = exp.make_config({"steps": 1}, fast=True)
    res = exp.execute(tmp_path, cfg)
    m = res.metrics
    assert {"max_push_lateral_ns", "max_push_sagittal_ns", "success_rate_nominal", "success_rate_ft_noise", "success_rate_encoder_quantization"} <= set(m)
    assert all(0.0 <= v <= 1.0 for k, v in m.items() if k.startswith("success_rate_"))
    assert (tmp_path / "trials.json").exists() and (tmp_path / "success_rates.png").exists()


def test_absorption_fast_variant(tmp_path):
    exp = get("ch5-walk-absorption")
    res = exp.execute(tmp_path, exp.make_config(fast=True))
    rows = json.loads((tmp_path / "absorption.json").read_text())
    assert len(rows) == 1 and rows[0]["absorption_s"] == 0.3
    assert res.metrics["shortest_absorption_s"] in (0.3, None)


def test_demo_writes_renders_and_walk(tmp_path, capsys):
    assert demo_main(["--out", str(tmp_path), "--steps", "1", "--no-video", "--p17-steps", "4", "--no-slope"]) == 0  # the slope walk: tests/walking/test_library_walk.py
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["prototype17_controller"] == "mpc" and m["prototype17_steps_planned"] == 4  # the DCM walks beside the thesis walk
    assert m["prototype17_drive"] == "dc" and m["prototype17_fast_drive"] == "free" and m["prototype17_fast_commanded_speed_m_s"] == 0.5
    assert (tmp_path / "prototype17" / "metrics.json").exists() and (tmp_path / "prototype17" / "dcm_path.png").exists()
    assert (tmp_path / "prototype17_fast" / "trajectory.npz").exists()
    # the design sized for that walk's log, and the walk on it when feasible (BLDC + FOC in the loop)
    assert "prototype17_bldc_design_feasible" in m and (tmp_path / "prototype17_drives" / "metrics.json").exists()
    if m["prototype17_bldc_design_feasible"]:
        assert m["prototype17_bldc_drive"] in ("bldc", "dc+bldc") and m["prototype17_bldc_steps_planned"] == 4
    # the optimized 0.5 m/s gait (a one-gait library built here) walked on App. A's drives
    assert m["prototype17_gaits_drive"] == "rig" and m["prototype17_gaits_steps_planned"] == 4
    assert (tmp_path / "prototype17_gaits" / "library" / "metrics.json").exists() and (tmp_path / "prototype17_gaits" / "walk" / "metrics.json").exists()
    assert m["prototype17_fast_app_a_torque_ratio_l_knee"] > 0 and m["prototype17_fast_app_a_speed_ratio_l_knee"] > 0  # asked of App. A's drive
    robots = json.loads((tmp_path / "robots.json").read_text())
    assert "theta" in robots and m["steps_planned"] == 1 and "fell" in m
    assert all(not isinstance(v, dict) for v in m.values())  # metrics.json is flat
    assert (tmp_path / "theta.png").exists() and (tmp_path / "gcom_path.png").exists()
    out = capsys.readouterr().out
    assert "results:" in out and "report:" in out
    page = (tmp_path / "index.html").read_text()
    assert "theta" in page and "gcom_path" in page


def test_demo_ctrl_c_keeps_the_walk(tmp_path, monkeypatch, interrupt_at):
    """Ctrl-C in the demo's walk: exit 130, the walk's metrics (interrupted) and plots are written."""
    interrupt_at(0.2)
    monkeypatch.setattr("bipedlab.demo.render_robots", lambda out: {})
    assert demo_main(["--out", str(tmp_path), "--steps", "1", "--no-video"]) == 130
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["interrupted"] is True and m["duration_s"] == pytest.approx(0.2, abs=2e-3)
    assert (tmp_path / "log.npz").exists() and (tmp_path / "gcom_path.png").exists()


def test_demo_ctrl_c_in_a_later_walk_stops_the_demo(tmp_path, monkeypatch):
    """Ctrl-C during prototype17's first DCM walk: that walk keeps what it simulated, no later step runs, exit 130."""
    import bipedlab.sim.dcm_walk_log as dcm_walk_log

    row = dcm_walk_log.TruthLog.row

    def interrupted(self, data, *args):
        if data.time >= 0.2 - 1e-9:
            raise KeyboardInterrupt
        return row(self, data, *args)

    monkeypatch.setattr(dcm_walk_log.TruthLog, "row", interrupted)
    monkeypatch.setattr("bipedlab.demo.render_robots", lambda out: {})
    assert demo_main(["--out", str(tmp_path), "--steps", "1", "--no-video", "--p17-steps", "4", "--no-slope", "--no-gait-walk"]) == 130
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["demo_interrupted"] is True and m["interrupted"] is False  # theta's walk had finished
    fast = json.loads((tmp_path / "prototype17_fast" / "metrics.json").read_text())
    assert fast["interrupted"] is True and fast["duration_s"] == pytest.approx(0.2, abs=0.02)
    assert not (tmp_path / "prototype17_drives").exists() and not (tmp_path / "prototype17").exists()  # the later steps did not run


def test_demo_ctrl_c_in_the_slope_walk_is_an_interrupted_demo(tmp_path, monkeypatch):
    """The slope walk keeps a Ctrl-C to itself (its metrics say ``interrupted``, as ``bipedlab walk --gait-library`` exits 130
    on them): the demo reports it as interrupted and exits 130, not 0. The slope walk (a library build and a walk, ~30 s) is
    replaced by what it returns after a Ctrl-C; theta's walk before it is real."""
    import bipedlab.cli.commands.walk_library as walk_library

    calls = []

    def interrupted_slope_walk(out, *, video=True):
        calls.append(out)
        return {"steps_completed": 1, "steps_planned": 10, "interrupted": True, "duration_s": 0.2, "slope_deg": 5.0}

    monkeypatch.setattr(walk_library, "demo_slope_walk", interrupted_slope_walk)
    monkeypatch.setattr("bipedlab.demo.render_robots", lambda out: {})
    assert demo_main(["--out", str(tmp_path), "--steps", "1", "--no-video", "--p17-steps", "0"]) == 130
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert calls == [tmp_path / "slope"] and m["demo_interrupted"] is True and m["interrupted"] is False  # theta's walk had finished
    assert m["slope_interrupted"] is True and m["slope_steps_completed"] == 1  # what the slope walk finished is kept


def test_demo_sigterm_in_a_later_walk_stops_the_demo(tmp_path, monkeypatch):
    """SIGTERM (a job scheduler's stop) during prototype17's first DCM walk is the CLI's interrupt too (exit 128 + 15):
    the demo stops there as on a Ctrl-C and exits 143, rather than taking the step as failed and running the next ones."""
    import os
    import signal

    import bipedlab.sim.dcm_walk_log as dcm_walk_log
    from bipedlab import interrupts

    row = dcm_walk_log.TruthLog.row

    def terminated(self, data, *args):
        if data.time >= 0.2 - 1e-9:
            assert signal.getsignal(signal.SIGTERM) is interrupts._handler  # the CLI's handler, not the default kill
            os.kill(os.getpid(), signal.SIGTERM)
        return row(self, data, *args)

    monkeypatch.setattr(dcm_walk_log.TruthLog, "row", terminated)
    monkeypatch.setattr("bipedlab.demo.render_robots", lambda out: {})
    assert demo_main(["--out", str(tmp_path), "--steps", "1", "--no-video", "--p17-steps", "4", "--no-slope", "--no-gait-walk"]) == 128 + signal.SIGTERM
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["demo_interrupted"] is True and m["interrupted"] is False
    assert json.loads((tmp_path / "prototype17_fast" / "metrics.json").read_text())["interrupted"] is True
    assert not (tmp_path / "prototype17_drives").exists() and not (tmp_path / "prototype17").exists()  # the later steps did not run
