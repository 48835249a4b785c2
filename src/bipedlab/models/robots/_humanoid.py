"""A 6-DoF humanoid leg (hip yaw/roll/pitch, knee, ankle pitch/roll) with a sole.

Shared by ``prototype17`` and ``theta``. Axes: yaw z, roll x, pitch y; positive
knee angle flexes the knee. The sole is its own link (fixed to the ankle-roll
link) so that the foot force/torque sensor measures the sole-ankle interaction
like a real 6-axis sensor between ankle and sole.
"""

from __future__ import annotations

from dataclasses import dataclass

from bipedlab.models.robots._build import DARK, box_link, fixed, revolute, small_link
from bipedlab.models.spec import Foot, Joint, Link


@dataclass(frozen=True, kw_only=True)
class LegParams:
    """Geometry [m], masses [kg] and limits of one leg."""

    hip_xyz: tuple[float, float, float]  # hip-joint centre in the pelvis frame
    knee_offset_y: float  # lateral offset hip -> knee (double spherical hips: the legs spread below the hip point)
    thigh: float  # hip -> knee (vertical)
    shank: float  # knee -> ankle
    ankle_height: float  # ankle axis above the sole
    sole: tuple[float, float, float]  # sole box (length, width, thickness)
    sole_x: float  # sole centre ahead of the ankle
    m_hip_yaw: float
    m_hip_roll: float
    m_thigh: float
    m_shank: float
    m_ankle: float
    m_foot: float
    m_sole: float
    section: float  # thigh/shank cross-section edge
    effort: float  # N m
    velocity: float = 8.0  # rad/s
    armature: float = 0.0  # reflected rotor inertia at the joint [kg m^2]


def leg(side: str, p: LegParams, rgba, *, pelvis: str = "pelvis", knee_joints=None) -> tuple[list[Link], list[Joint], Foot]:
    """Links, joints and foot of one leg. ``side`` is ``"l"`` or ``"r"``.

    ``knee_joints(side, thigh_link, shank_link, knee_xyz)`` may replace the plain
    knee by a custom joint chain (theta's backlash clutch); it returns extra
    links and the joints.
    """
    s = 1.0 if side == "l" else -1.0
    ky = s * p.knee_offset_y
    kw = dict(effort_limit=p.effort, velocity_limit=p.velocity, armature=p.armature)
    links = [
        small_link(f"{side}_hip_yaw_link", p.m_hip_yaw, 0.03),
        small_link(f"{side}_hip_roll_link", p.m_hip_roll, 0.03),
        box_link(f"{side}_thigh", p.m_thigh, (p.section, p.section, p.thigh), (0, ky / 2, -p.thigh / 2), rgba),
        box_link(f"{side}_shank", p.m_shank, (p.section, p.section, p.shank), (0, 0, -p.shank / 2), rgba),
        small_link(f"{side}_ankle_link", p.m_ankle, 0.025),
        box_link(f"{side}_foot_link", p.m_foot, (0.06, 0.05, max(p.ankle_height - p.sole[2], 0.01)), (0, 0, -(p.ankle_height - p.sole[2]) / 2), DARK),
        box_link(f"{side}_sole", p.m_sole, p.sole, (0, 0, -p.sole[2] / 2), DARK, contact=True),
    ]
    hip_xyz = (p.hip_xyz[0], s * p.hip_xyz[1], p.hip_xyz[2])
    joints = [
        revolute(f"{side}_hip_yaw", pelvis, links[0].name, (0, 0, 1), hip_xyz, lower=-0.8, upper=0.8, **kw),
        revolute(f"{side}_hip_roll", links[0].name, links[1].name, (1, 0, 0), lower=-0.6, upper=0.6, **kw),
        revolute(f"{side}_hip_pitch", links[1].name, links[2].name, (0, 1, 0), lower=-1.8, upper=0.8, **kw),
    ]
    knee_xyz = (0.0, ky, -p.thigh)
    if knee_joints is None:
        joints.append(revolute(f"{side}_knee", links[2].name, links[3].name, (0, 1, 0), knee_xyz, lower=0.0, upper=2.4, **kw))
    else:
        extra, kj = knee_joints(side, links[2].name, links[3].name, knee_xyz)
        links[3:3] = extra
        joints += kj
    joints += [
        revolute(f"{side}_ankle_pitch", f"{side}_shank", f"{side}_ankle_link", (0, 1, 0), (0, 0, -p.shank), lower=-1.2, upper=1.0, **kw),
        revolute(f"{side}_ankle_roll", f"{side}_ankle_link", f"{side}_foot_link", (1, 0, 0), lower=-0.6, upper=0.6, **kw),
        fixed(f"{side}_sole_fixed", f"{side}_foot_link", f"{side}_sole", (p.sole_x, 0, -(p.ankle_height - p.sole[2]))),
    ]
    foot = Foot(
        name=f"{side}_foot",
        link=f"{side}_sole",
        pos=(0.0, 0.0, -p.sole[2]),
        half_size=(p.sole[0] / 2, p.sole[1] / 2),
        ft_sensor=True,
        side="left" if side == "l" else "right",
    )
    return links, joints, foot


LEG_ORDER = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
