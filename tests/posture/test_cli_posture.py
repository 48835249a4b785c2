"""`bipedlab posture ...` commands."""

from __future__ import annotations

import json

from bipedlab.cli.main import main


def test_scara_command_writes_metrics(tmp_path, capsys):
    assert main(["posture", "scara", "--out", str(tmp_path), "--fast"]) == 0
    assert "foot_drift_hip_only_m" in json.loads((tmp_path / "metrics.json").read_text())
    assert "results:" in capsys.readouterr().out


def test_walk_with_a_missing_teach_in_file_is_a_one_line_error(tmp_path, capsys):
    code = main(["posture", "walk", "--out", str(tmp_path), "--fast", "--teach-in-file", str(tmp_path / "none.json")])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: cannot read teach-in file") and err.count("\n") == 1


def test_walk_rejects_a_bad_torso_factor(tmp_path, capsys):
    assert main(["posture", "walk", "--out", str(tmp_path), "--torso-mass-factor", "0"]) == 2
    assert "torso_mass_factor must be > 0" in capsys.readouterr().err
