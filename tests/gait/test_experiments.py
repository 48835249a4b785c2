"""The gait experiments: fast variants in the default suite, full runs marked slow."""

from __future__ import annotations

import pytest

from bipedlab.experiments import get


@pytest.mark.parametrize("name", ["ch3-models", "kelly-five-link"])
def test_fast_variant(tmp_path, name):
    exp = get(name)
    result = exp.execute(tmp_path, fast=True)
    assert (tmp_path / "metrics.json").is_file() and (tmp_path / "experiment.json").is_file()
    assert result.comparison and all({"quantity", "thesis", "measured", "agrees"} <= set(r) for r in result.comparison)
    assert result.notes


def test_kelly_fast_reports_benchmark_keys(tmp_path):
    m = get("kelly-five-link").execute(tmp_path, fast=True).metrics
    for key in ("cost", "iterations", "solve_time_s", "build_time_s", "converged"):
        assert key in m
    assert m["converged"] is True and m["step_length_m"] == pytest.approx(0.5)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ch3-models", "kelly-five-link"])
def test_full_run(tmp_path, name):
    result = get(name).execute(tmp_path)
    assert result.metrics


@pytest.mark.slow
def test_ch3_models_full_feasibility(tmp_path):
    m = get("ch3-models").execute(tmp_path).metrics
    for label in ("model1", "model2", "model3", "model4"):
        assert m[f"{label}_feasible"] is True
        assert m[f"{label}_replay_max_deviation_rad"] < 0.1
