"""Rotor inertia from an SRDF beside a URDF (Pinocchio's <rotor_params> convention)."""

from __future__ import annotations

import pytest

from bipedlab.models.importers.urdf_import import read_urdf

URDF = """<robot name="twolink">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
</robot>"""
SRDF = """<robot name="{name}"><rotor_params><joint name="j1" mass="2e-5" gear_ratio="50"/></rotor_params></robot>"""


def _files(tmp_path, name="twolink", where="srdf"):
    (tmp_path / "robots").mkdir()
    urdf = tmp_path / "robots" / "r.urdf"
    urdf.write_text(URDF)
    folder = tmp_path / where if where != "." else tmp_path / "robots"
    folder.mkdir(exist_ok=True)
    (folder / "r.srdf").write_text(SRDF.format(name=name))
    return urdf


@pytest.mark.parametrize("where", ["srdf", "."])
def test_armature_is_rotor_inertia_times_ratio_squared(tmp_path, where):
    raw = read_urdf(_files(tmp_path, where=where))
    j = next(j for j in raw.joints if j.name == "j1")
    assert j.armature == pytest.approx(2e-5 * 50**2)
    assert j.gear_ratio == 50
    assert "armature" in raw.notes


def test_an_srdf_of_another_robot_is_ignored(tmp_path):
    raw = read_urdf(_files(tmp_path, name="someone_else"))
    assert next(j for j in raw.joints if j.name == "j1").armature == 0.0
