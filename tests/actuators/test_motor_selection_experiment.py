"""ch3-motor-selection (thesis sec. 3.4, Fig. 3.4/3.5) in its fast variant."""

from __future__ import annotations

import json

import pytest

from bipedlab.experiments import get

MODELS = ("model1", "model2", "model3", "model4")
VOLTS = (30, 42, 48)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ms")
    return out, get("ch3-motor-selection").execute(out, fast=True)


def test_every_model_and_voltage_is_reported(run):
    out, res = run
    m = res.metrics
    assert json.loads((out / "metrics.json").read_text())["experiment"] == "ch3-motor-selection"
    for label in MODELS:
        assert m[f"{label}_gait_feasible"] is True
        for v in VOLTS:
            key = f"{label}_{v}v"
            assert (m[f"{key}_drive_mass_kg"] is not None) == m[f"{key}_feasible"]
            assert m[f"{key}_feasible"] == (m[f"{key}_min_margin"] >= 0.1)  # the config's margin
            assert m[f"{key}_feasible"] == (m[f"{key}_feasible_candidates"] > 0)
            assert "all:" in m[f"{key}_drive"]  # same-drive mode, the thesis's choice
        assert m[f"{label}_feasible_voltages"] == [float(v) for v in VOLTS if m[f"{label}_{v}v_feasible"]]


def test_a_higher_supply_never_loses_candidates(run):
    """Each motor runs at most at its rated voltage: a higher supply can only add feasible drives."""
    m = run[1].metrics
    for label in MODELS:
        counts = [m[f"{label}_{v}v_feasible_candidates"] for v in VOLTS]
        assert counts == sorted(counts)


def test_figures_and_comparison(run):
    out, res = run
    for name in ("fig3_4_model2_motor_lines.png", "fig3_5_model4_motor_lines.png"):
        assert (out / name).stat().st_size > 10_000
    quantities = [r["quantity"] for r in res.comparison]
    assert any("Model 4 covered less well" in q for q in quantities) and len(quantities) == 3
    assert "windings" in res.notes
