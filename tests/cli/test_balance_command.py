"""`bipedlab balance`: static criteria of the model against MuJoCo's contacts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bipedlab.cli.main import main

BIPED = Path(__file__).resolve().parents[2] / "examples" / "models" / "biped12.urdf"


def test_balance_of_a_user_robot(tmp_path):
    assert main(["balance", str(BIPED), "--out", str(tmp_path), "--stand-s", "0.5"]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["statically_balanced"] and m["static_margin_m"] > 0.03
    assert m["zmp_at_rest_m"][:2] == pytest.approx(m["gcom_m"][:2], abs=1e-9)  # at rest ZMP = GCoM
    assert m["mujoco_stood"]
    assert m["mujoco_cop_minus_gcom_m"] < 0.02  # CoP of the real contacts near the model's GCoM
    assert (tmp_path / "support_polygon.png").stat().st_size > 1000


def test_balance_of_a_fixed_base_robot_is_bad_input(tmp_path, capsys):
    assert main(["balance", "scara4", "--out", str(tmp_path)]) == 2
    assert "welded to the world" in capsys.readouterr().err


def test_theta_stands_in_the_balance_command(tmp_path):
    assert main(["balance", "theta", "--out", str(tmp_path), "--stand-s", "1.0"]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["statically_balanced"] and m["static_margin_m"] > 0.05
    assert m["mujoco_stood"]
    assert m["mujoco_base_drop_m"] < 0.01
    assert m["mujoco_cop_minus_gcom_m"] < 0.02


def test_balance_rejects_a_bad_duration(tmp_path, capsys):
    assert main(["balance", str(BIPED), "--out", str(tmp_path), "--stand-s", "nan"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --stand-s: `stand_s` must be a finite number, got nan"), err
    assert not (tmp_path / "metrics.json").exists()
