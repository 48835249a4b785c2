"""The bundled robots carry the numbers the thesis gives (issue 2, "Robots")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab.models import Inertial, RootType, get_robot
from bipedlab.models.kinematics import link_poses

LEG = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")


@pytest.mark.parametrize("kg, masses", [(12, (7.355, 1.161, 1.161)), (18, (11.03, 1.742, 1.742))])
def test_planar5_is_table_3_1(kg, masses):
    spec = get_robot(f"planar5-{kg}kg")
    assert spec.root is RootType.PLANAR and {link.name for link in spec.links} == {"torso", "l_thigh", "r_thigh", "l_shank", "r_shank"}
    torso, thigh, shank = masses
    dims = {"torso": (0.1, 0.25, 0.385), "thigh": (0.1, 0.1, 0.14), "shank": (0.1, 0.1, 0.15)}  # Table 3.1, long axis = z here
    for link in spec.links:
        kind = link.name.split("_")[-1]
        m = {"torso": torso, "thigh": thigh, "shank": shank}[kind]
        assert link.inertial.mass == pytest.approx(m)
        # uniform mass in the Table 3.1 box: the inertia of a solid box of those dimensions
        np.testing.assert_allclose(link.inertial.inertia, Inertial.box(m, dims[kind]).inertia, rtol=1e-12)
    assert spec.mass == pytest.approx(sum(masses) + sum(masses[1:]), abs=1e-9)
    assert [j.name for j in spec.moving_joints() if j.actuated] == ["l_hip_pitch", "l_knee", "r_hip_pitch", "r_knee"]
    assert all(f.is_point for f in spec.feet)
    # thigh + shank = 0.29 m from the hip axis to the point foot with the leg straight
    poses = link_poses(spec, {j: 0.0 for j in spec.joint_names()}, base=(0, 0, 0, 0, 0, 0))
    for side in "lr":
        hip = poses[f"{side}_thigh"][:3, 3]
        foot = spec.foot(f"{side}_foot")
        tip = poses[foot.link][:3, :3] @ np.asarray(foot.pos) + poses[foot.link][:3, 3]
        assert np.linalg.norm(tip - hip) == pytest.approx(0.14 + 0.15)


def test_scara4_is_sec_4_3():
    spec = get_robot("scara4")
    assert spec.root is RootType.FIXED and spec.dof == 4 == spec.actuated_dof
    moving = [link for link in spec.links if link.inertial.mass > 0]
    assert len(moving) == 4 and all(link.inertial.mass == pytest.approx(1.0) for link in moving)
    joints = spec.moving_joints()
    assert [j.name for j in joints][2] == "hip"  # the middle joint
    for j in joints[1:]:
        assert np.linalg.norm(j.origin_xyz) == pytest.approx(1.0)  # link length 1
    assert all(tuple(j.axis) == (0.0, 0.0, 1.0) for j in joints)  # a horizontal-plane chain
    r = spec.foot("r_foot")
    assert r.link == "link4" and np.linalg.norm(r.pos) == pytest.approx(1.0)


def test_prototype17_is_appendix_a(prototype17):
    spec = prototype17
    assert spec.dof == spec.actuated_dof == 17 and spec.root is RootType.FLOATING
    for side, prefix in (("left", "l"), ("right", "r")):
        assert spec.legs[side] == tuple(f"{prefix}_{n}" for n in LEG)
    names = set(spec.joint_names())
    assert {"waist_yaw", "l_shoulder_pitch", "l_shoulder_roll", "r_shoulder_pitch", "r_shoulder_roll"} <= names
    assert 0.70 <= _height(spec) <= 0.80  # A.2: 70-80 cm
    assert spec.mass == pytest.approx(15.0, abs=0.5)  # A.2: approx. 15 kg
    assert all(f.ft_sensor and not f.is_point for f in spec.feet) and len(spec.feet) == 2
    # batteries on the arms: each arm link is heavier than a thigh
    assert spec.link("l_arm").inertial.mass > spec.link("l_thigh").inertial.mass


def test_theta_is_sec_5_2(theta):
    spec = theta
    assert spec.mass == pytest.approx(47.0)
    assert abs(_height(spec) - 1.60) <= 0.05  # 160 cm
    for side, p in (("left", "l"), ("right", "r")):
        assert spec.legs[side] == tuple(f"{p}_{n}" for n in LEG)  # 6-DoF legs
        arm = [n for n in spec.joint_names() if n.startswith(f"{p}_shoulder") or n == f"{p}_elbow"]
        assert len(arm) == 4  # 4-DoF arms
    assert [n for n in spec.joint_names() if n.startswith("neck")] == ["neck_yaw", "neck_pitch", "neck_roll"]  # 3-DoF head
    assert all(f.ft_sensor and not f.is_point for f in spec.feet) and len(spec.feet) == 2
    for p in "lr":  # backlash clutch: a driven part and a passive shank +-theta_gap, 2 theta_gap = 10 deg
        drive, gap = spec.joint(f"{p}_knee"), spec.joint(f"{p}_knee_gap")
        assert drive.actuated and not gap.actuated and gap.limit_stiff
        assert gap.parent == drive.child and gap.child == f"{p}_shank"
        assert gap.lower == pytest.approx(-math.radians(5)) and gap.upper == pytest.approx(math.radians(5))


def test_theta_double_spherical_hips_put_all_six_axes_through_one_point(theta):
    """Sec. 5.2.1: the six hip axes of both legs intersect in one point, in any configuration."""
    rng = np.random.default_rng(0)
    hips = [f"{p}_{n}" for p in "lr" for n in ("hip_yaw", "hip_roll", "hip_pitch")]
    for _ in range(10):
        q = {j.name: rng.uniform(j.lower, j.upper) for j in theta.moving_joints()}
        poses = link_poses(theta, q)
        lines = []
        for name in hips:
            j = theta.joint(name)
            T = poses[j.child]
            lines.append((T[:3, 3], T[:3, :3] @ np.asarray(j.axis)))
        # the point closest to all six lines, and its distance to each
        A = sum(np.eye(3) - np.outer(d, d) for _, d in lines)
        b = sum((np.eye(3) - np.outer(d, d)) @ o for o, d in lines)
        x = np.linalg.solve(A, b)
        dist = [np.linalg.norm((np.eye(3) - np.outer(d, d)) @ (x - o)) for o, d in lines]
        assert max(dist) < 1e-12
        assert len({tuple(np.round(d, 9)) for _, d in lines}) >= 3  # not all the same axis


def test_conventional_hips_of_prototype17_do_not_share_a_point(prototype17):
    """The check above can fail: prototype17's hips are conventional (one point per leg)."""
    poses = link_poses(prototype17)
    origins = [poses[prototype17.joint(f"{p}_hip_pitch").child][:3, 3] for p in "lr"]
    assert np.linalg.norm(origins[0] - origins[1]) > 0.05


def _height(spec) -> float:
    from bipedlab.models.kinematics import height

    return height(spec)

