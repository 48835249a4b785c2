"""Bring your own robot: URDF and MJCF files through the one-spec pipeline."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.exceptions import ModelError
from bipedlab.models import load_robot
from bipedlab.models.importers import import_robot_file
from bipedlab.sim.plant import build_plant

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"
URDF = EXAMPLES / "biped12.urdf"
MJCF = EXAMPLES / "biped12.xml"


def test_urdf_and_mjcf_of_the_same_robot_import_to_the_same_dynamics():
    a, b = load_robot(URDF), load_robot(MJCF)
    assert a.dof == b.dof == 13 and a.mass == pytest.approx(b.mass)
    ma, mb = build_model(a), build_model(b)
    rng = np.random.default_rng(3)
    for _ in range(5):
        joints = {j.name: rng.uniform(j.lower, j.upper) for j in a.moving_joints()}
        qa, qb = ma.q_from_joints(joints), mb.q_from_joints(joints)
        va = np.zeros(ma.model.nv)
        ia = [ma.joint_v_index[n] for n in joints]
        ib = [mb.joint_v_index[n] for n in joints]
        Ma = pin.crba(ma.model, ma.data(), qa)
        Mb = pin.crba(mb.model, mb.data(), qb)
        Ma, Mb = np.triu(Ma) + np.triu(Ma, 1).T, np.triu(Mb) + np.triu(Mb, 1).T
        np.testing.assert_allclose(Ma[np.ix_(ia, ia)], Mb[np.ix_(ib, ib)], atol=1e-3)  # inertias rounded in the MJCF
        np.testing.assert_allclose(ma.frame_position(qa, "l_sole"), mb.frame_position(qb, "l_sole"), atol=1e-9)
        assert va.shape[0] == ma.model.nv


def test_mapping_gives_feet_sensors_legs_and_pose():
    spec = load_robot(MJCF)
    feet = {f.name: f for f in spec.feet}
    assert set(feet) == {"l_sole", "r_sole"}
    assert feet["l_sole"].half_size == (0.09, 0.045) and feet["l_sole"].ft_sensor
    assert spec.legs["left"] == ("l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll")
    assert spec.nominal_pose["l_knee"] == pytest.approx(0.4)
    assert spec.trunk == "torso"


def test_feet_detected_without_a_mapping(tmp_path):
    shutil.copy(URDF, tmp_path / "bot.urdf")  # no bot.bipedlab.toml beside it
    spec = load_robot(tmp_path / "bot.urdf")
    names = sorted(f.name for f in spec.feet)
    assert names == ["l_sole", "r_sole"]
    # the sole frame sits at the bottom face of the foot's box: that box is the sole
    assert all(f.half_size == pytest.approx((0.09, 0.045)) for f in spec.feet)


def test_show_on_a_file_writes_the_same_keys_as_a_builtin(tmp_path):
    from bipedlab.cli.main import main

    assert main(["show", str(MJCF), "--out", str(tmp_path / "a")]) == 0
    assert main(["show", "prototype17", "--out", str(tmp_path / "b")]) == 0
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert set(a) == set(b)
    assert a["dof"] == 13 and a["mass_kg"] == pytest.approx(27.0)


def test_imported_biped_stands_in_mujoco():
    from bipedlab.balance import com_position
    from bipedlab.sim.standing import stand

    spec = load_robot(URDF)
    res = stand(spec, duration_s=1.0)
    assert not res.fell and abs(res.base_drop_m) < 0.02  # the pelvis stays up: it stands
    com = com_position(build_model(spec), build_model(spec).nominal_q())
    assert np.linalg.norm(res.cop[-1][:2] - com[:2]) < 0.02  # the contacts carry it under its CoM
    plant = build_plant(spec)
    data = plant.make_data()
    mujoco.mj_step(plant.model, data)
    assert plant.sensor(data, "l_sole_force").shape == (3,)


def _broken(tmp_path, name, old, new, src=URDF):
    text = src.read_text()
    assert re.search(old, text), old
    p = tmp_path / f"{name}{src.suffix}"
    p.write_text(re.sub(old, new, text))
    shutil.copy(EXAMPLES / "biped12.bipedlab.toml", tmp_path / f"{name}.bipedlab.toml")
    return p


BROKEN = [
    ("noinertia", r'<inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="2.5"/>.*?</inertial>', "", URDF, "l_thigh.*missing inertia|missing inertia"),
    ("zeromass", r'<mass value="2.5"/>', '<mass value="0"/>', URDF, "link 'l_thigh': mass must be finite and > 0"),
    ("mesh", r'<geometry><box size="0.07 0.07 0.3"/></geometry>', '<geometry><mesh filename="package://nowhere/thigh.stl"/></geometry>', URDF, "mesh file 'package://nowhere/thigh.stl' not found"),
    ("cycle", r'<child link="l_hip_yaw_link"/>', '<child link="pelvis"/>', URDF, "already has parent joint|cycle|one root link"),
    ("nofoot", r"\"l_sole\"", "\"l_tip\"", URDF, "foot 'l_sole': the model has no frame 'l_sole'; frames: base_link, l_tip, r_sole"),
    ("mjcf_zeromass", r'mass="2.5"', 'mass="0"', MJCF, "MuJoCo cannot compile it"),
]


@pytest.mark.parametrize("name, old, new, src, message", BROKEN, ids=[b[0] for b in BROKEN])
def test_malformed_file_gives_model_error_naming_the_element(tmp_path, name, old, new, src, message):
    path = _broken(tmp_path, name, old, new, src)
    with pytest.raises(ModelError, match=message):
        import_robot_file(path)


@pytest.mark.parametrize("case", ["cycle", "mesh", "nofoot"])
def test_malformed_file_on_the_cli_is_one_error_block_exit_2(tmp_path, case):
    name, old, new, src, message = next(b for b in BROKEN if b[0] == case)
    path = _broken(tmp_path, name, old, new, src)
    proc = subprocess.run([sys.executable, "-m", "bipedlab.cli.main", "show", str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    # one error line; a file with several problems adds one indented line per problem (the mesh case: both thighs)
    assert lines[0].startswith("error: ") and all(ln.startswith("  (") for ln in lines[1:]), proc.stderr
    assert re.search(message, proc.stderr) and "Traceback" not in proc.stderr
    if len(lines) > 1:
        assert re.search(rf": {len(lines) - 1} problems:$", lines[0]), lines[0]
