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
        (["experiment", "run", "no-such-experiment", "--out", "x"], "error: unknown experiment 'no-such-experiment'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = run_cli(*args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout




@pytest.mark.parametrize(
    "args, message",
    [
        pytest.param(["show", "theta", "--out", "{file}"], "error: ", id="out-is-a-file"),
        pytest.param(["export", "theta", "--format", "urdf", "--out", "{dir}"], "error: ", id="export-to-a-folder"),
        pytest.param(["show", "theta", "--out", "{file}/sub"], "error: ", id="out-below-a-file"),
        pytest.param(["show", "{dir}/robot.sdf"], "error: robot.sdf: unknown robot file type '.sdf'", id="unknown-suffix"),
        pytest.param(["show", "{dir}"], "error: robot file not found", id="robot-is-a-folder"),
    ],
)
def test_bad_paths_are_one_line_and_exit_2(tmp_path, capsys, args, message):
    (tmp_path / "file").write_text("x")
    (tmp_path / "robot.sdf").write_text("<sdf/>")
    args = [a.format(file=tmp_path / "file", dir=tmp_path) for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(message), err


@pytest.mark.parametrize("args", [["export", "theta", "--format", "sdf", "--out", "x"], ["show"], ["no-such-command"]], ids=["bad-choice", "missing-arg", "unknown-command"])
def test_usage_errors_are_one_line_and_exit_2(args, capsys):
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
