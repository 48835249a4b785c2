"""Malformed specs raise ModelError naming the element."""

from __future__ import annotations

import dataclasses

import pytest

from bipedlab.exceptions import ModelError
from bipedlab.models import Inertial, Joint, JointType, Link, RobotSpec, RootType, get_robot


def _two_links(**joint_kw):
    a = Link(name="a", inertial=Inertial.box(1.0, (0.1, 0.1, 0.1)))
    b = Link(name="b", inertial=Inertial.box(1.0, (0.1, 0.1, 0.1)))
    kw = dict(name="j", type=JointType.REVOLUTE, parent="a", child="b", axis=(0, 1, 0))
    kw.update(joint_kw)
    return dict(name="t", description="", root=RootType.FLOATING, root_link="a", links=(a, b), joints=(Joint(**kw),))


def test_valid_minimal_spec_builds():
    spec = RobotSpec(**_two_links())
    assert spec.dof == 1 and spec.mass == pytest.approx(2.0)


@pytest.mark.parametrize(
    "mass, message",
    [(-1.0, "link 'b': mass must be finite and > 0"), (0.0, "link 'b': mass must be finite and > 0"), (float("nan"), "link 'b': mass")],
)
def test_bad_mass_names_the_link(mass, message):
    kw = _two_links()
    kw["links"] = (kw["links"][0], Link(name="b", inertial=Inertial.box(1.0, (0.1, 0.1, 0.1)).__class__(mass=mass, inertia=(0.1, 0.1, 0.1, 0, 0, 0))))
    with pytest.raises(ModelError, match=message) as exc:
        RobotSpec(**kw)
    assert exc.value.element == "b"


def test_non_positive_definite_inertia_names_the_link():
    kw = _two_links()
    kw["links"] = (kw["links"][0], Link(name="b", inertial=Inertial(mass=1.0, inertia=(0.1, 0.1, -0.1, 0, 0, 0))))
    with pytest.raises(ModelError, match="link 'b': inertia is not positive definite"):
        RobotSpec(**kw)


def test_triangle_inequality_violation_is_reported():
    kw = _two_links()
    kw["links"] = (kw["links"][0], Link(name="b", inertial=Inertial(mass=1.0, inertia=(0.01, 0.01, 0.1, 0, 0, 0))))
    with pytest.raises(ModelError, match="triangle inequality"):
        RobotSpec(**kw)


def test_joint_without_axis_names_the_joint():
    with pytest.raises(ModelError, match="joint 'j': a revolute joint needs an axis"):
        RobotSpec(**_two_links(axis=None))


def test_zero_axis_and_bad_limits():
    with pytest.raises(ModelError, match="joint 'j': axis must be a non-zero"):
        RobotSpec(**_two_links(axis=(0, 0, 0)))
    with pytest.raises(ModelError, match=r"joint 'j': limits must be finite with lower < upper"):
        RobotSpec(**_two_links(lower=1.0, upper=-1.0))


def test_unknown_parent_and_cycle():
    with pytest.raises(ModelError, match="parent link 'x' does not exist"):
        RobotSpec(**_two_links(parent="x"))
    kw = _two_links()
    c = Link(name="c", inertial=Inertial.box(1.0, (0.1, 0.1, 0.1)))
    j2 = Joint(name="j2", type=JointType.REVOLUTE, parent="c", child="c", axis=(0, 0, 1))
    kw["links"] = kw["links"] + (c,)
    kw["joints"] = kw["joints"] + (j2,)
    with pytest.raises(ModelError, match="link 'c'"):
        RobotSpec(**kw)


def test_unknown_nominal_pose_joint():
    with pytest.raises(ModelError, match="nominal pose names unknown joint 'nope'"):
        RobotSpec(**_two_links(), nominal_pose={"nope": 0.1})


def test_every_builtin_robot_has_feet_and_positive_masses(any_robot):
    assert any_robot.feet, any_robot.name
    assert all(link.inertial.mass > 0 for link in any_robot.links if link.name != "base")
    # the nominal pose respects the joint limits
    for j in any_robot.moving_joints():
        assert j.lower <= any_robot.nominal_q()[j.name] <= j.upper, j.name


def test_spec_is_immutable(theta):
    with pytest.raises(dataclasses.FrozenInstanceError):
        theta.name = "x"  # type: ignore[misc]
    with pytest.raises(TypeError):
        theta.nominal_pose["l_knee"] = 1.0  # type: ignore[index]


def test_thesis_numbers(theta, prototype17):
    p5 = get_robot("planar5-12kg")
    assert p5.link("torso").inertial.mass == pytest.approx(7.355)
    assert p5.link("l_thigh").inertial.mass == pytest.approx(1.161)
    assert get_robot("planar5-18kg").link("torso").inertial.mass == pytest.approx(11.03)
    assert theta.mass == pytest.approx(47.0)
    assert prototype17.dof == 17 and 14.0 <= prototype17.mass <= 16.0
    gap = theta.joint("l_knee_gap")
    assert gap.upper - gap.lower == pytest.approx(2 * 5 * 3.141592653589793 / 180)
    assert not gap.actuated
