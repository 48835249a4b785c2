"""The sagittal 5-link design model of thesis sec. 3.2 (Table 3.1).

Torso, two thighs, two shanks; uniform mass per link in a box of the Table 3.1
dimensions (the link's long axis is its local x in the thesis, z here); point
feet; hips and knees actuated; the root moves in the sagittal plane.

Sign convention: positive hip pitch swings the leg backwards, positive knee
angle flexes the knee (shank backwards); the knee cannot hyperextend (q >= 0).
"""

from __future__ import annotations

from functools import partial

from bipedlab.models.robots._build import GREY, box_link, planar_biped, revolute
from bipedlab.models.spec import Foot, Geom, GeomShape, Link, RobotSpec

# Table 3.1: dimensions [m] (length, depth, width) and masses [kg].
TORSO_SIZE = (0.1, 0.25, 0.385)  # d_x, d_y, d_z
THIGH_LENGTH, SHANK_LENGTH = 0.14, 0.15  # d_x of thigh and shank (their long axis)
LEG_SECTION = 0.1  # d_y = d_z of thigh and shank
MASSES = {12: (7.355, 1.161, 1.161), 18: (11.03, 1.742, 1.742)}  # torso, thigh, shank
HIP_Y = 0.06  # lateral offset of the legs: visual only, it does not enter sagittal dynamics
FOOT_RADIUS = 0.005  # contact sphere of the point foot (MuJoCo); its bottom is the foot point


def _leg(side: str, y: float, rgba, *, m_thigh: float, m_shank: float):
    thigh = box_link(f"{side}_thigh", m_thigh, (LEG_SECTION, LEG_SECTION, THIGH_LENGTH), (0, 0, -THIGH_LENGTH / 2), rgba)
    shank = box_link(f"{side}_shank", m_shank, (LEG_SECTION, LEG_SECTION, SHANK_LENGTH), (0, 0, -SHANK_LENGTH / 2), rgba)
    tip = Geom(shape=GeomShape.SPHERE, size=(FOOT_RADIUS,), pos=(0, 0, -SHANK_LENGTH + FOOT_RADIUS), contact=True, name=f"{side}_foot_contact", rgba=(0.2, 0.2, 0.2, 1))
    shank = Link(name=shank.name, inertial=shank.inertial, geoms=shank.geoms + (tip,))
    hip = revolute(f"{side}_hip_pitch", "torso", thigh.name, (0, 1, 0), (0, y, 0), lower=-2.0, upper=2.0, effort_limit=40.0, velocity_limit=20.0)
    knee = revolute(f"{side}_knee", thigh.name, shank.name, (0, 1, 0), (0, 0, -THIGH_LENGTH), lower=0.0, upper=2.5, effort_limit=40.0, velocity_limit=20.0)
    foot = Foot(name=f"{side}_foot", link=shank.name, pos=(0.0, 0.0, -SHANK_LENGTH), side="left" if side == "l" else "right")
    return [thigh, shank], [hip, knee], foot


def planar5(total_mass_kg: int) -> RobotSpec:
    """The 12 kg or 18 kg model of Table 3.1."""
    m_torso, m_thigh, m_shank = MASSES[total_mass_kg]
    torso = box_link("torso", m_torso, TORSO_SIZE, (0, 0, TORSO_SIZE[2] / 2), GREY)
    return planar_biped(
        name=f"planar5-{total_mass_kg}kg",
        description=(
            f"Sagittal 5-link design model of Wollherr (2005) sec. 3.2, {total_mass_kg} kg model of Table 3.1: "
            "torso 0.385 m, thigh 0.14 m, shank 0.15 m, uniform link masses, point feet, hips and knees actuated."
        ),
        torso=torso,
        leg=partial(_leg, m_thigh=m_thigh, m_shank=m_shank),
        hip_y=HIP_Y,
        notes={
            "masses, dimensions": "thesis Table 3.1",
            "joint limits": "not in the thesis; hip +-2 rad, knee 0..2.5 rad (human range), 40 N m, 20 rad/s",
            "leg lateral offset": "0.06 m, visual only (not in the thesis)",
        },
    )


ROBOTS = {"planar5-12kg": partial(planar5, 12), "planar5-18kg": partial(planar5, 18)}
