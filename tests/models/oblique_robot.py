"""A synthetic robot that exercises what the bundled robots leave out.

Every built-in robot has axis-aligned joint frames (``origin_rpy = 0``), joint
axes along x, y or z and diagonal inertia tensors, so a mistake in the rpy,
axis or off-diagonal handling of an export would pass the consistency test on
them. This robot has rotated joint origins, oblique axes, full inertia tensors
with an offset CoM, a prismatic joint, a rotated fixed joint carrying mass
(merged by Pinocchio, a separate body in MuJoCo), armature, rotated frames and a
rotated sole.
"""

from __future__ import annotations

import numpy as np

from bipedlab.models import Foot, Frame, Inertial, Joint, JointType, Link, RobotSpec, RootType
from bipedlab.models.transforms import rpy_to_matrix


def _inertial(rng: np.random.Generator, mass: float) -> Inertial:
    size = rng.uniform(0.05, 0.3, size=3)
    box = Inertial.box(mass, size)
    R = rpy_to_matrix(rng.uniform(-np.pi, np.pi, size=3))
    I = R @ box.matrix() @ R.T
    com = tuple(rng.uniform(-0.05, 0.05, size=3))
    return Inertial(mass=mass, com=com, inertia=(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))


def oblique_robot(seed: int = 11) -> RobotSpec:
    rng = np.random.default_rng(seed)
    names = ["base", "a1", "a2", "a3", "b1", "b2", "b3", "b4"]
    links = tuple(Link(name=n, inertial=_inertial(rng, float(rng.uniform(0.5, 3.0)))) for n in names)
    chain = [
        ("ja1", "base", "a1", JointType.REVOLUTE),
        ("ja2", "a1", "a2", JointType.PRISMATIC),
        ("ja3", "a2", "a3", JointType.REVOLUTE),
        ("jb1", "base", "b1", JointType.REVOLUTE),
        ("jb2", "b1", "b2", JointType.FIXED),
        ("jb3", "b2", "b3", JointType.REVOLUTE),
        ("jb4", "b3", "b4", JointType.REVOLUTE),
    ]
    joints = []
    for name, parent, child, jtype in chain:
        axis = rng.normal(size=3)
        fixed = jtype is JointType.FIXED
        joints.append(
            Joint(
                name=name, type=jtype, parent=parent, child=child,
                origin_xyz=tuple(rng.uniform(-0.2, 0.2, size=3)), origin_rpy=tuple(rng.uniform(-np.pi, np.pi, size=3)),
                axis=None if fixed else tuple(axis / np.linalg.norm(axis)),
                lower=-0.3 if jtype is JointType.PRISMATIC else -2.5, upper=0.3 if jtype is JointType.PRISMATIC else 2.5,
                actuated=not fixed, armature=0.0 if fixed else float(rng.uniform(0.0, 0.05)),
            )
        )
    return RobotSpec(
        name="oblique",
        description="synthetic test robot: rotated joint frames, oblique axes, full inertias",
        root=RootType.FLOATING,
        root_link="base",
        links=links,
        joints=tuple(joints),
        frames=(
            Frame(name="tool", link="a3", pos=(0.05, -0.02, 0.1), rpy=(0.3, -0.7, 1.1)),
            Frame(name="on_fixed", link="b2", pos=(0.01, 0.02, -0.03), rpy=(-1.0, 0.2, 0.4)),
        ),
        feet=(
            Foot(name="l_foot", link="a3", pos=(0.0, 0.02, -0.1), rpy=(0.2, -0.3, 0.5), half_size=(0.05, 0.03), side="left", ft_sensor=True),
            Foot(name="r_foot", link="b4", pos=(0.01, 0.0, -0.08), half_size=(0.05, 0.03), side="right"),
        ),
        nominal_base=(0.0, 0.0, 1.0, 0.1, -0.2, 0.3),
    )
