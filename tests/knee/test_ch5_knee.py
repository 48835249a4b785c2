"""The ch5-knee experiments: fast variants in the default suite, full runs behind ``slow``."""

from __future__ import annotations

import json
import math

import pytest

from bipedlab.experiments import get

NAMES = ["ch5-knee-switch", "ch5-knee-contact", "ch5-knee-sweep", "ch5-knee-robust"]


def _run(name, tmp_path, fast=True, **overrides):
    exp = get(name)
    cfg = exp.make_config(overrides, fast=fast)
    res = exp.execute(tmp_path, cfg)
    assert (tmp_path / "metrics.json").exists() and (tmp_path / "experiment.json").exists()
    assert json.loads((tmp_path / "metrics.json").read_text())["experiment"] == name
    for f in res.files:
        assert f.exists()
    return res.metrics


@pytest.mark.parametrize("hz", ["1000", "250"])
def test_switch_fast(tmp_path, hz):
    m = _run("ch5-knee-switch", tmp_path, control_hz=hz)
    assert m["trials_reached"] == m["trials"] == 4
    for key in ("switch_time_max_s", "switch_time_mean_s", "switch_time_optimal_s", "impact_rel_velocity_max_rad_s", "overshoot_max_rad"):
        assert math.isfinite(m[key]) and math.isfinite(m[f"pd_{key}"])
    assert m["switch_time_max_s"] <= 0.05
    assert m["switch_time_mean_s"] >= m["switch_time_optimal_s"] - float(1 / float(hz))
    assert m["pd_impact_rel_velocity_max_rad_s"] > 5 * m["impact_rel_velocity_max_rad_s"]
    # the rig's own minimum time: nothing beats it; braking on the margin curve is slower; the constant-a optimum is unreachable
    assert m["switch_time_optimal_controller_s"] > m["switch_time_optimal_plant_s"] > m["switch_time_optimal_s"]
    assert m["switch_time_excess_plant_mean_samples"] > -0.2
    assert m["alt_impact_rel_velocity_max_rad_s"] < 0.2 * m["pd_impact_rel_velocity_max_rad_s"]
    assert m["hold_overshoot_max_rad"] >= m["overshoot_max_rad"]  # holding the reference lets the gap open (or not)
    if hz == "1000":  # the goals at the default rate (these four trials; the full run: docs/knee.md)
        assert m["switch_time_excess_plant_max_samples"] <= 1.0 + 1e-6
        assert m["overshoot_max_rad"] <= math.radians(0.1)


def test_plant_optimum_is_the_bang_bang_optimum_and_beats_any_feedback(tmp_path):
    import dataclasses

    from bipedlab.experiments._ch5_knee_common import _params, _rig
    from bipedlab.experiments.ch5_knee import SwitchConfig, plant_optimum, switch_trials
    from bipedlab.knee import minimum_switch_time

    cfg = SwitchConfig(trials=1)
    tr = switch_trials(cfg, "hybrid")[0]
    rig, gap = _rig(cfg), _params(cfg).theta_gap_rad
    t_full, t_margin = plant_optimum(rig, tr, gap), plant_optimum(rig, tr, gap, brake_scale=0.9)
    a_a, a_b = rig.options.drive.max_accelerations()
    assert minimum_switch_time(2 * gap, tr.qdot0, a_a, a_b) < t_full < t_margin  # the back-EMF costs time, so does the margin
    # with the supply voltage out of the way the drive has constant limits: close to the analytical optimum
    # (less the 0.2 ms the last 2e-4 rad take, which the measured switch time leaves out)
    stiff = dataclasses.replace(rig, options=dataclasses.replace(rig.options, drive=dataclasses.replace(rig.options.drive, supply_voltage_v=1e6)))
    t_stiff = plant_optimum(stiff, tr, gap)
    assert t_stiff == pytest.approx(minimum_switch_time(2 * gap, tr.qdot0, a_a, a_b), abs=1.5e-3)


def test_contact_fast(tmp_path):
    m = _run("ch5-knee-contact", tmp_path)
    assert m["max_jump_rad_s2"] < m["pd_max_jump_rad_s2"]
    assert m["free_mode_interaction_nm"] < m["pd_free_mode_interaction_nm"]
    assert m["final_error_rad"] < m["pd_final_error_rad"]


def test_sweep_fast(tmp_path):
    m = _run("ch5-knee-sweep", tmp_path)
    bands = [k for k in m if k.startswith("rms_error_rad_")]
    assert bands and all(f"pd_{k}" in m for k in bands)
    assert sum(m[k.replace("rms_error_rad", "mode_switches")] for k in bands) > 0


def test_robust_fast(tmp_path):
    m = _run("ch5-knee-robust", tmp_path)
    for case in ("nominal", "a_brake_low", "a_brake_high", "friction_high", "quantized", "quantized_noisy"):
        assert m[f"{case}_trials_reached"] == 2
        assert math.isfinite(m[f"{case}_switch_time_max_s"])


def test_bad_experiment_parameters_are_config_errors(tmp_path):
    from bipedlab.exceptions import ConfigError

    with pytest.raises(ConfigError, match="control_hz"):
        _run("ch5-knee-switch", tmp_path, control_hz="0")
    with pytest.raises(ConfigError, match="spline_time_s"):
        _run("ch5-knee-contact", tmp_path, spline_time_s="0")
    with pytest.raises(ConfigError, match="supply_voltage_v"):
        _run("ch5-knee-switch", tmp_path, supply_voltage_v="0")
    with pytest.raises(ConfigError, match="integrator"):
        _run("ch5-knee-switch", tmp_path, integrator="leapfrog")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="since f126725 (theta's knee drive from the THETA_KNEE record) one of the 24 trials closes "
                   "at 0.061 rad/s (mean 0.005); it was 0.042 (docs/knee.md)")
def test_full_switch_run_meets_the_contact_velocity_goal(tmp_path):
    """The goal at the default 1 kHz: the relative velocity at contact at most 0.05 rad/s in every trial."""
    assert _run("ch5-knee-switch", tmp_path, fast=False)["impact_rel_velocity_max_rad_s"] <= 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_full_runs(tmp_path, name):
    """The full runs show what docs/knee.md claims is met (the goals that are not met are not asserted)."""
    m = _run(name, tmp_path, fast=False)
    if name == "ch5-knee-switch":
        assert m["trials_reached"] == m["trials"] == 24
        assert m["switch_time_max_s"] <= 0.05  # the thesis's hardware figure
        assert m["pd_impact_rel_velocity_max_rad_s"] > 5 * m["impact_rel_velocity_max_rad_s"]
        assert m["pd_shank_velocity_jump_max_rad_s"] > 3 * m["shank_velocity_jump_max_rad_s"]
        # the goals at the default 1 kHz (docs/knee.md)
        assert m["switch_time_excess_plant_max_samples"] <= 1.0 + 1e-6
        assert m["overshoot_max_rad"] <= math.radians(0.1)
    elif name == "ch5-knee-contact":
        assert m["free_mode_interaction_nm"] < 0.05 < m["pd_free_mode_interaction_nm"]
        assert m["max_jump_rad_s2"] < 0.2 * m["pd_max_jump_rad_s2"] and m["final_error_rad"] < m["pd_final_error_rad"]
    elif name == "ch5-knee-sweep":
        assert m["ant_rms_error_rad"] < m["pd_rms_error_rad"]
        low = [k for k in m if k.startswith("rms_error_rad_") and not k.endswith("2p5_3hz")]
        assert low and all(m[k] < m[f"pd_{k}"] for k in low)  # thesis rule: better than the PD up to 2.5 Hz only
        assert all(m[k] < 0.3 for k in m if k.startswith("ant_rms_error_rad_"))  # anticipating: below the 0.3 rad amplitude
        assert all(m[k] < 0.6 for k in m if k.startswith("rms_error_rad_"))  # thesis rule: bounded, but ~2x above 2.5 Hz
    else:
        for case in ("nominal", "a_brake_low", "a_brake_high", "friction_high", "quantized", "quantized_noisy"):
            assert m[f"{case}_trials_reached"] == 24 and m[f"{case}_phase_changes_after_contact_max"] <= 20  # no chattering


def test_ch5_knee_public_names_import():
    from bipedlab.experiments import ch5_knee

    for name in ch5_knee.__all__:
        assert getattr(ch5_knee, name) is not None
    assert [e.name for e in ch5_knee.EXPERIMENTS] == NAMES
