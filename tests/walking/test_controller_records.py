"""The thesis walk's tick records, its one IK, and what the loop does with a NaN command or an interrupted video."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

from bipedlab import native
from bipedlab.cli.main import main
from bipedlab.exceptions import NumericalError
from bipedlab.sim.walk_loop import WalkSetup, build_walk, loop_constants, run_walk
from bipedlab.walking import WalkParams
from bipedlab.walking.controller import GainParams
from bipedlab.walking.tick_records import TickConfig, TickLoop, TickPlan

needs_native = pytest.mark.skipif(not native.available(), reason=str(native.UNAVAILABLE_REASON))
NAN_WALK = WalkParams(n_steps=1, d_double=1e-308)  # the pattern's lateral transfer divides by it: a NaN reference at lift-off


def test_config_is_built_from_the_parameters():
    """The law's constants come from GainParams/WalkParams into one record, which the twin reads too."""
    gains = GainParams(impact_phase=0.7, late_landing_s=0.2, lowering_speed_m_s=0.04, correction_from=0.25, cop_fz_min=2.0)
    ctrl = build_walk(WalkSetup(params=WalkParams(n_steps=1, com_height=0.85), gains=gains)).controller
    cfg = ctrl.config
    assert isinstance(cfg, TickConfig)
    assert (cfg.impact_phase, cfg.late_landing_s, cfg.lowering_speed_m_s, cfg.correction_from, cfg.cop_fz_min) == (0.7, 0.2, 0.04, 0.25, 2.0)
    assert cfg.com_height == 0.85 and cfg.gam == pytest.approx(np.sqrt(9.81 / 0.85))
    assert len(cfg.enc) == len(cfg.act_leg) == 12 and len(cfg.gap_leg) == 2 and cfg.nu == len(cfg.effort)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.kp_leg = 0.0  # type: ignore[misc]
    plan = ctrl.plan()
    assert isinstance(plan, TickPlan) and plan.segment.phase == 0 and plan.knee_modes == (1, 1) and not plan.done


@needs_native
def test_the_compiled_tick_reads_every_field_of_both_records():
    """Each field of TickConfig and TickLoop is read by name: a record without it is refused, naming it."""
    from bipedlab.native import _tick
    from bipedlab.native.walk import tick_loop

    sim = build_walk(WalkSetup(params=WalkParams(n_steps=1)))
    config, loop = sim.controller.config, tick_loop(sim.reader, **loop_constants(sim))
    assert isinstance(loop, TickLoop)
    _tick.WalkTick(config, loop)
    for record, fields in ((config, dataclasses.fields(TickConfig)), (loop, dataclasses.fields(TickLoop))):
        for f in fields:
            partial = types.SimpleNamespace(**{g.name: getattr(record, g.name) for g in dataclasses.fields(record) if g.name != f.name})
            with pytest.raises(KeyError, match=f"record lacks {f.name}"):
                _tick.WalkTick(partial, loop) if record is config else _tick.WalkTick(config, partial)


@needs_native
def test_changed_gains_reach_both_ticks_alike():
    """Non-default thresholds of the record: the compiled tick and its twin still agree tick by tick through a step."""
    from tests.native.test_walk_native import _compare

    gains = GainParams(impact_phase=0.85, correction_from=0.2, correction_at=0.7, impact_fz=60.0, swing_compensation=0.5)
    w = _compare(WalkSetup(params=WalkParams(n_steps=1), gains=gains), 3.5)
    assert w["torque"] < 1e-8 and w["zmp"] < 1e-12 and w["com_ref"] < 1e-12, w


@pytest.mark.parametrize("backend", ["python", pytest.param("native", marks=needs_native)])
def test_a_nan_command_stops_the_walk_where_it_happens(backend):
    with pytest.raises(NumericalError, match=r"non-finite torque at t = 0\.500 s \(its ZMP reference too\)"):
        run_walk(WalkSetup(params=NAN_WALK, backend=backend))


def test_the_cli_exits_3_with_one_line_on_a_nan_walk(tmp_path, capsys):
    assert main(["walk", "--controller", "thesis", "--steps", "1", "--d-double", "1e-308", "--no-video", "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: the walking controller commanded a non-finite torque"), err
    assert not (tmp_path / "o" / "metrics.json").exists()


def test_the_video_appears_only_when_closed(tmp_path):
    """walk.mp4 is streamed to a temporary file and renamed at the end; a walk that fails leaves none."""
    video = tmp_path / "walk.mp4"
    run_walk(WalkSetup(params=WalkParams(n_steps=1), video_fps=10, video_size=(64, 48)), max_time_s=0.3, video_path=video)
    assert video.stat().st_size > 0 and [p.name for p in tmp_path.iterdir()] == ["walk.mp4"]
    bad = tmp_path / "bad.mp4"
    with pytest.raises(NumericalError):
        run_walk(WalkSetup(params=NAN_WALK, video_fps=10, video_size=(64, 48)), video_path=bad)
    assert not bad.exists() and [p.name for p in tmp_path.iterdir()] == ["walk.mp4"]
