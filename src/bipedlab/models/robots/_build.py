"""Helpers shared by the built-in robot definitions."""

from __future__ import annotations

import dataclasses
import math

from bipedlab.models.kinematics import lowest_sole_z
from bipedlab.models.spec import Geom, GeomShape, Inertial, Joint, JointType, Link, RobotSpec

GREY = (0.72, 0.74, 0.78, 1.0)
DARK = (0.3, 0.32, 0.36, 1.0)
BLUE = (0.35, 0.5, 0.8, 1.0)
RED = (0.8, 0.35, 0.3, 1.0)


def box_link(name: str, mass: float, size, center=(0.0, 0.0, 0.0), rgba=GREY, *, contact: bool = False) -> Link:
    """A link of uniformly distributed mass in a box of full edge lengths ``size``."""
    half = tuple(s / 2 for s in size)
    geom = Geom(shape=GeomShape.BOX, size=half, pos=tuple(center), rgba=rgba, contact=contact, name=f"{name}_box")
    return Link(name=name, inertial=Inertial.box(mass, size, center), geoms=(geom,))


def small_link(name: str, mass: float, radius: float = 0.02, rgba=DARK) -> Link:
    """A compact link (motor housing between two joints): a uniform sphere."""
    i = 0.4 * mass * radius**2
    geom = Geom(shape=GeomShape.SPHERE, size=(radius,), rgba=rgba, name=f"{name}_sphere")
    return Link(name=name, inertial=Inertial(mass=mass, inertia=(i, i, i, 0.0, 0.0, 0.0)), geoms=(geom,))


def revolute(name: str, parent: str, child: str, axis, xyz=(0.0, 0.0, 0.0), *, lower=-math.pi / 2, upper=math.pi / 2, **kw) -> Joint:
    return Joint(name=name, type=JointType.REVOLUTE, parent=parent, child=child, origin_xyz=tuple(xyz), axis=tuple(axis), lower=lower, upper=upper, **kw)


def fixed(name: str, parent: str, child: str, xyz=(0.0, 0.0, 0.0)) -> Joint:
    return Joint(name=name, type=JointType.FIXED, parent=parent, child=child, origin_xyz=tuple(xyz), axis=None, actuated=False)


def on_ground(spec: RobotSpec) -> RobotSpec:
    """The same robot with the nominal base height chosen so the lowest sole touches z = 0."""
    x, y, z, r, p, yw = spec.nominal_base
    dz = lowest_sole_z(spec)
    return dataclasses.replace(spec, nominal_base=(x, y, z - dz, r, p, yw))


def planar_biped(*, name: str, description: str, torso: Link, leg, hip_y: float, notes: dict, pose: dict | None = None) -> RobotSpec:
    """A sagittal point-foot biped (torso + two 2-link legs), feet on the ground.

    ``leg(side, y, rgba) -> (links, joints, foot)`` builds one leg with joints
    ``<side>_hip_pitch`` and ``<side>_knee``.
    """
    from bipedlab.models.spec import RootType

    links, joints, feet = [torso], [], []
    for side, y, rgba in (("l", hip_y, BLUE), ("r", -hip_y, RED)):
        ls, js, ft = leg(side, y, rgba)
        links += ls
        joints += js
        feet.append(ft)
    spec = RobotSpec(
        name=name,
        description=description,
        root=RootType.PLANAR,
        root_link=torso.name,
        links=tuple(links),
        joints=tuple(joints),
        feet=tuple(feet),
        nominal_pose=pose or {"l_hip_pitch": -0.15, "l_knee": 0.3, "r_hip_pitch": -0.15, "r_knee": 0.3},
        trunk=torso.name,
        legs={"left": ("l_hip_pitch", "l_knee"), "right": ("r_hip_pitch", "r_knee")},
        notes=notes,
    )
    return on_ground(spec)
