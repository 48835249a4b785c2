"""`bipedlab robots | show | export` and the CLI's error contract."""

from __future__ import annotations

import json
import subprocess
import sys

import mujoco
import pinocchio as pin
import pytest

from bipedlab.cli.main import main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bipedlab.cli.main", *args], capture_output=True, text=True, timeout=120)


def test_robots_lists_all_builtins(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name in ("planar5-12kg", "planar5-18kg", "scara4", "prototype17", "theta"):
        assert name in out


def test_show_writes_metrics(tmp_path, capsys):
    assert main(["show", "theta", "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["dof"] == 25 and m["actuated_dof"] == 23
    assert m["mass_kg"] == pytest.approx(47.0)
    assert 1.55 <= m["height_m"] <= 1.65
    assert len(m["com_m"]) == 3 and 0.8 < m["com_m"][2] < 1.0
    assert "l_knee_gap" in m["joints"]
    assert "CoM" in capsys.readouterr().out


def test_export_urdf_and_mjcf_load_in_pinocchio_and_mujoco(tmp_path):
    assert main(["export", "prototype17", "--format", "urdf", "--out", str(tmp_path / "p.urdf")]) == 0
    assert main(["export", "prototype17", "--format", "mjcf", "--out", str(tmp_path / "p.xml")]) == 0
    model = pin.buildModelFromUrdf(str(tmp_path / "p.urdf"), pin.JointModelFreeFlyer())
    assert model.nv == 6 + 17
    mj = mujoco.MjModel.from_xml_path(str(tmp_path / "p.xml"))
    assert mj.nu == 17 and mj.nv == 23


@pytest.mark.parametrize(
    "args, message",
    [
        (["show", "nope"], "error: unknown robot 'nope'; built-in robots:"),
        (["show", "missing/robot.urdf"], "error: robot file not found: missing/robot.urdf"),
        (["export", "theta", "--format", "sdf", "--out", "x"], "sdf"),
        (["experiment", "run", "no-such-experiment", "--out", "x"], "error: unknown experiment 'no-such-experiment'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = run_cli(*args)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
