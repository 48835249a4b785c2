"""RABBIT, the five-link planar biped of M. Kelly's direct-collocation tutorial.

Parameters from Kelly, "An Introduction to Trajectory Optimization: How to Do
Your Own Direct Collocation", SIAM Review 59(4), 2017, appendix E (OptimTraj
demo ``fiveLinkBiped``), which takes them from the RABBIT robot (Chevallereau
et al. 2003): tibia 3.2 kg, femur 6.8 kg, torso 20 kg; inertias about each
link's CoM 0.93 / 1.08 / 2.22 kg m^2; lengths 0.4 / 0.4 / 0.625 m; CoM
distances 0.128 / 0.163 / 0.2 m from the link's lower joint (torso: from the hip).

Point feet at the tibia tips; both hips act between the torso and a femur;
no ankle actuator (the foot is a point). Same sign convention as
``planar5``: positive hip pitch swings the leg backwards, positive knee flexes.
"""

from __future__ import annotations

from bipedlab.models.robots._build import GREY, planar_biped, revolute
from bipedlab.models.spec import Foot, Geom, GeomShape, Inertial, Link, RobotSpec

TIBIA = {"mass": 3.2, "inertia": 0.93, "length": 0.4, "com_from_lower": 0.128}
FEMUR = {"mass": 6.8, "inertia": 1.08, "length": 0.4, "com_from_lower": 0.163}
TORSO = {"mass": 20.0, "inertia": 2.22, "length": 0.625, "com_from_hip": 0.2}
FOOT_RADIUS = 0.005  # MuJoCo contact sphere; its bottom is the foot point
HIP_Y = 0.08  # lateral offset of the legs: visual only


def _inertial(mass: float, i_pitch: float, com_z: float) -> Inertial:
    """A link with pitch inertia ``i_pitch``; the other moments make a valid 3-D tensor."""
    return Inertial(mass=mass, com=(0.0, 0.0, com_z), inertia=(i_pitch, i_pitch, 0.05 * i_pitch, 0.0, 0.0, 0.0))


def _capsule(length: float, rgba, name: str) -> Geom:
    return Geom(shape=GeomShape.CAPSULE, size=(0.03, length / 2), pos=(0.0, 0.0, -length / 2), rgba=rgba, name=name)


def _leg(side: str, y: float, rgba):
    femur = Link(
        name=f"{side}_femur",
        inertial=_inertial(FEMUR["mass"], FEMUR["inertia"], -(FEMUR["length"] - FEMUR["com_from_lower"])),
        geoms=(_capsule(FEMUR["length"], rgba, f"{side}_femur_geom"),),
    )
    tip = Geom(shape=GeomShape.SPHERE, size=(FOOT_RADIUS,), pos=(0, 0, -TIBIA["length"] + FOOT_RADIUS), contact=True, name=f"{side}_foot_contact", rgba=(0.2, 0.2, 0.2, 1))
    tibia = Link(
        name=f"{side}_tibia",
        inertial=_inertial(TIBIA["mass"], TIBIA["inertia"], -(TIBIA["length"] - TIBIA["com_from_lower"])),
        geoms=(_capsule(TIBIA["length"], rgba, f"{side}_tibia_geom"), tip),
    )
    hip = revolute(f"{side}_hip_pitch", "torso", femur.name, (0, 1, 0), (0, y, 0), lower=-2.5, upper=2.5, effort_limit=100.0, velocity_limit=10.0)
    knee = revolute(f"{side}_knee", femur.name, tibia.name, (0, 1, 0), (0, 0, -FEMUR["length"]), lower=0.0, upper=2.5, effort_limit=100.0, velocity_limit=10.0)
    foot = Foot(name=f"{side}_foot", link=tibia.name, pos=(0.0, 0.0, -TIBIA["length"]), side="left" if side == "l" else "right")
    return [femur, tibia], [hip, knee], foot


def rabbit5() -> RobotSpec:
    """The RABBIT five-link biped with Kelly's (2017) parameters."""
    torso = Link(
        name="torso",
        inertial=_inertial(TORSO["mass"], TORSO["inertia"], TORSO["com_from_hip"]),
        geoms=(Geom(shape=GeomShape.CAPSULE, size=(0.05, TORSO["length"] / 2), pos=(0, 0, TORSO["length"] / 2), rgba=GREY, name="torso_geom"),),
    )
    return planar_biped(
        name="rabbit5",
        description=(
            "RABBIT five-link planar biped with the parameters of Kelly's direct-collocation tutorial "
            "(SIAM Review 2017): 40 kg, 0.8 m legs, point feet, hips and knees actuated."
        ),
        torso=torso,
        leg=_leg,
        hip_y=HIP_Y,
        notes={
            "masses, inertias, lengths": "Kelly 2017, appendix E (RABBIT, Chevallereau et al. 2003)",
            "roll/yaw inertias": "not in the source (planar model); chosen to make a valid 3-D tensor",
            "joint limits": "hip +-2.5 rad, knee 0..2.5 rad (no hyperextension), 100 N m, 10 rad/s as in Kelly's problem",
        },
    )


ROBOTS = {"rabbit5": rabbit5}
