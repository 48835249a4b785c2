"""The reading rules on small hand-written files: effort sources, unknown limits, line/point soles, name clashes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bipedlab.dynamics import build_model
from bipedlab.models import load_robot
from bipedlab.models.spec import FootKind
from bipedlab.models.mjcf import to_mjcf

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"

LEG = """
<body name="{s}_thigh" pos="0 {y} -0.05">
  <joint name="{s}_hip" axis="0 1 0" {hip}/>
  <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02" mass="0.5"/>
  <body name="{s}_foot_link" pos="0 0 -0.22">
    <joint name="{s}_ankle" axis="0 1 0" range="-0.5 0.5"/>
    <geom name="{s}_foot_geom" {foot} mass="0.2"/>
  </body>
</body>"""


def _biped(tmp_path: Path, *, foot: str, hip: str = 'range="-1 1"', actuators: str = "") -> Path:
    legs = "".join(LEG.format(s=s, y=y, hip=hip, foot=foot) for s, y in (("l", 0.08), ("r", -0.08)))
    xml = f"""<mujoco model="tiny"><compiler angle="radian"/>
  <worldbody><body name="pelvis" pos="0 0 0.5"><freejoint/>
    <geom type="box" size="0.06 0.1 0.05" mass="3"/>{legs}
  </body></worldbody>
  <actuator>{actuators}</actuator>
</mujoco>"""
    p = tmp_path / "tiny.xml"
    p.write_text(xml)
    return p


BOX_FOOT = 'type="box" size="0.06 0.03 0.01" pos="0.02 0 -0.01"'


def test_effort_from_each_mjcf_source_and_unknown_otherwise(tmp_path):
    acts = """
      <position joint="l_hip" kp="10" ctrlrange="-1 1"/>
      <motor joint="r_hip" gear="2" ctrlrange="-3 3"/>
      <position joint="l_ankle" kp="10"/>
      <position joint="r_ankle" kp="10" ctrlrange="-1 1" forcerange="-4 4"/>"""
    spec = load_robot(_biped(tmp_path, foot=BOX_FOOT, actuators=acts))
    assert spec.joint("l_hip").effort_limit == pytest.approx(10 * 2.0)  # kp * max|ctrl - q|, ctrl and q in [-1, 1]
    assert spec.joint("r_hip").effort_limit == pytest.approx(6.0)  # gear * ctrlrange of a motor
    assert spec.joint("l_ankle").effort_limit is None  # a position servo without ctrl or force range: unknown
    assert spec.joint("r_ankle").effort_limit == pytest.approx(4.0)
    assert any("effort limit unknown" in w and "l_ankle" in w for w in spec.warnings)
    assert all(j.velocity_limit is None for j in spec.moving_joints())
    assert spec.joint("l_ankle").effort_or(7.0) == 7.0


def test_joint_without_range_is_unlimited_and_round_trips(tmp_path):
    spec = load_robot(_biped(tmp_path, foot=BOX_FOOT, hip=""))
    assert not spec.joint("l_hip").limited and spec.joint("l_ankle").limited
    assert any("no position limits" in w and "l_hip" in w for w in spec.warnings)
    out = tmp_path / "back.xml"
    out.write_text(to_mjcf(spec))
    assert not load_robot(out).joint("l_hip").limited


def test_box_feet_are_soles_capsule_feet_lines_sphere_feet_points(tmp_path):
    cases = {
        FootKind.SOLE: (BOX_FOOT, (0.06, 0.03)),
        FootKind.LINE: ('type="capsule" fromto="-0.05 0 -0.02 0.07 0 -0.02" size="0.01"', (0.06, 0.0)),
        FootKind.POINT: ('type="sphere" size="0.02" pos="0 0 -0.02"', (0.0, 0.0)),
    }
    for kind, (geom, half) in cases.items():
        spec = load_robot(_biped(tmp_path, foot=geom))
        for f in spec.feet:
            assert f.kind is kind and f.half_size == pytest.approx(half, abs=1e-9), (kind, f)
        assert (kind is FootKind.SOLE) == (not any("support area 0" in w for w in spec.warnings))
        assert spec.legs == {"left": ("l_hip", "l_ankle"), "right": ("r_hip", "r_ankle")} and spec.trunk == "pelvis"


def test_massless_frame_link_and_zero_inertia_point_mass_become_frames(tmp_path):
    text = (EXAMPLES / "biped12.urdf").read_text()
    extra = """
  <link name="cam_optical_frame"/>
  <joint name="cam_joint" type="fixed"><parent link="torso"/><child link="cam_optical_frame"/><origin xyz="0.1 0 0.2" rpy="0 0 0"/></joint>
  <link name="tool"><inertial><origin xyz="0 0 0"/><mass value="0.3"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="torso"/><child link="tool"/><origin xyz="0 0.1 0.3" rpy="0 0 0"/></joint>
</robot>"""
    p = tmp_path / "biped12.urdf"
    p.write_text(text.replace("</robot>", extra))
    (tmp_path / "biped12.bipedlab.toml").write_text((EXAMPLES / "biped12.bipedlab.toml").read_text())
    base = load_robot(EXAMPLES / "biped12.urdf")
    spec = load_robot(p)
    assert {"cam_optical_frame", "tool"} <= {f.name for f in spec.frames}
    assert spec.mass == pytest.approx(base.mass + 0.3, rel=1e-12)
    assert build_model(spec).frame_position(build_model(spec).nominal_q(), "tool") is not None


def test_a_joint_and_a_link_of_the_same_name(tmp_path):
    text = (EXAMPLES / "biped12.urdf").read_text().replace('name="waist_yaw"', 'name="torso"')
    p = tmp_path / "clash.urdf"
    p.write_text(text)
    (tmp_path / "clash.bipedlab.toml").write_text((EXAMPLES / "biped12.bipedlab.toml").read_text())
    spec = load_robot(p)
    robot = build_model(spec)
    fid = robot.frame_id("torso")  # the link, not the joint's frame (was "Several frames match the filter")
    assert robot.model.frames[fid].name == "torso" and str(robot.model.frames[fid].type).endswith("BODY")
    q = robot.nominal_q()
    np.testing.assert_allclose(robot.frame_position(q, "torso"), robot.frame_position(q, "torso"))


def test_a_command_that_cannot_use_a_robots_geometry_says_so(capsys):
    from bipedlab.cli.main import main

    assert main(["design", "--gait", "analytic", "--robot", str(EXAMPLES / "biped12.urdf"), "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot use the geometry" in err[0] and "biped12.urdf" in err[0]


@pytest.mark.parametrize("fmt", ["urdf", "mjcf"])
def test_a_mapped_robot_exported_reads_back_with_its_mapping(tmp_path, fmt):
    """The F/T sensors, sole rectangles and pose of biped12's mapping file travel in the export (was: lost,
    and the MJCF failed with "repeated name 'l_sole_sole' in geom")."""
    from bipedlab.models.urdf import to_urdf

    spec = load_robot(EXAMPLES / "biped12.urdf")
    out = tmp_path / f"exported.{'urdf' if fmt == 'urdf' else 'xml'}"
    out.write_text(to_urdf(spec) if fmt == "urdf" else to_mjcf(spec))
    back = load_robot(out)
    assert [(f.name, f.ft_sensor, f.half_size, f.side) for f in back.feet] == [(f.name, f.ft_sensor, f.half_size, f.side) for f in spec.feet]
    assert back.nominal_q() == pytest.approx(spec.nominal_q(), abs=1e-12) and back.trunk == spec.trunk and back.legs == spec.legs
    assert sum(g.contact for link in back.links for g in link.geoms) == len(spec.feet)
    again = tmp_path / f"again.{out.suffix[1:]}"
    again.write_text(to_urdf(back) if fmt == "urdf" else to_mjcf(back))
    assert load_robot(again).feet == back.feet


def test_feet_without_a_foot_word_are_the_lowest_link_of_each_side(tmp_path):
    spec = load_robot(_biped(tmp_path, foot=BOX_FOOT))
    text = (tmp_path / "tiny.xml").read_text().replace("_foot_link", "_leg_end").replace("_foot_geom", "_end_geom")
    p = tmp_path / "nofootword.xml"
    p.write_text(text)
    other = load_robot(p)
    assert [(f.link, f.kind, f.half_size) for f in other.feet] == [(f.link.replace("_foot_link", "_leg_end"), f.kind, f.half_size) for f in spec.feet]


def test_every_bad_joint_of_a_file_in_one_error(tmp_path):
    text = (EXAMPLES / "biped12.urdf").read_text()
    text = text.replace('lower="-0.8" upper="0.8"', 'lower="0.8" upper="-0.8"', 1)
    text = text.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>', 1)
    p = tmp_path / "two.urdf"
    p.write_text(text)
    (tmp_path / "two.bipedlab.toml").write_text((EXAMPLES / "biped12.bipedlab.toml").read_text())
    from bipedlab.exceptions import ModelError

    with pytest.raises(ModelError, match=r"2 problems:\n  \(1\) joint 'waist_yaw': limits .*\n  \(2\) joint '.*': axis must be a non-zero"):
        load_robot(p)


def test_the_standing_keyframe_gives_pose_and_base_attitude_and_a_tilted_foot_keeps_its_sole(tmp_path):
    from bipedlab.models.transforms import rpy_to_quat

    p = _biped(tmp_path, foot=BOX_FOOT)
    quat = " ".join(repr(float(x)) for x in rpy_to_quat([0.0, 0.1, 0.0]))
    p.write_text(p.read_text().replace("</mujoco>", f'<keyframe><key name="stand" qpos="0 0 0.5 {quat} 0.2 0 0.2 0"/></keyframe></mujoco>'))
    spec = load_robot(p)
    assert spec.nominal_base[3:] == pytest.approx((0.0, 0.1, 0.0), abs=1e-9)
    assert spec.nominal_q() == pytest.approx({"l_hip": 0.2, "l_ankle": 0.0, "r_hip": 0.2, "r_ankle": 0.0})
    for f in spec.feet:  # the foot is tilted by 0.3 rad in that pose: its box face is still the sole
        assert f.kind is FootKind.SOLE and f.half_size == pytest.approx((0.06, 0.03), abs=1e-9)
    out = tmp_path / "back.urdf"
    from bipedlab.models.urdf import to_urdf

    out.write_text(to_urdf(spec))
    assert load_robot(out).nominal_base == pytest.approx(spec.nominal_base, abs=1e-9)


def test_unlimited_joints_are_unlimited_in_the_controllers_model(tmp_path):
    spec = load_robot(_biped(tmp_path, foot=BOX_FOOT, hip=""))
    m = build_model(spec).model
    i = m.idx_qs[m.getJointId("l_hip")]
    k = m.idx_qs[m.getJointId("l_ankle")]
    assert m.lowerPositionLimit[i] == -np.inf and m.upperPositionLimit[i] == np.inf
    assert (m.lowerPositionLimit[k], m.upperPositionLimit[k]) == pytest.approx((-0.5, 0.5))
