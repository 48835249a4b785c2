"""The planar 4-DoF "Scara" of thesis sec. 4.3 (Fig. 4.3).

Four links of mass 1 kg and length 1 m (uniform slender rods) joined by
revolute joints about the vertical axis, so the chain moves in the horizontal
plane and gravity does no work. The chain's base (the stance "foot",
``l_foot``) is fixed to the world; the joint between the second and third link
is the "hip"; the free end is the swing foot ``r_foot``.
"""

from __future__ import annotations

import math

from bipedlab.models.robots._build import BLUE, RED, box_link, revolute
from bipedlab.models.spec import Foot, Frame, Inertial, Link, RobotSpec, RootType

LENGTH, MASS, SECTION = 1.0, 1.0, 0.05


def scara4() -> RobotSpec:
    base = Link(name="base", inertial=Inertial(mass=0.0))
    links = [base] + [
        box_link(f"link{i}", MASS, (LENGTH, SECTION, SECTION), (LENGTH / 2, 0, 0), BLUE if i <= 2 else RED) for i in range(1, 5)
    ]
    parents = ["base", "link1", "link2", "link3"]
    names = ["q1", "q2", "hip", "q4"]
    joints = [
        revolute(n, p, f"link{i + 1}", (0, 0, 1), (0 if i == 0 else LENGTH, 0, 0.1 if i == 0 else 0.0), lower=-math.pi, upper=math.pi, effort_limit=200.0)
        for i, (n, p) in enumerate(zip(names, parents))
    ]
    return RobotSpec(
        name="scara4",
        description="Planar 4-DoF Scara of Wollherr (2005) sec. 4.3: link masses and lengths 1, base = stance foot, middle joint = hip.",
        root=RootType.FIXED,
        root_link="base",
        links=tuple(links),
        joints=tuple(joints),
        frames=(Frame(name="hip_point", link="link3"),),
        feet=(
            Foot(name="l_foot", link="link1", pos=(0.0, 0.0, 0.0), side="left"),
            Foot(name="r_foot", link="link4", pos=(LENGTH, 0.0, 0.0), side="right"),
        ),
        # An A-shaped initial configuration (Fig. 4.3 gives none numerically).
        nominal_pose={"q1": 1.8, "q2": -0.3, "hip": -3.0, "q4": 0.2},
        legs={"left": ("q1", "q2"), "right": ("hip", "q4")},
        notes={
            "masses, lengths": "thesis sec. 4.3: all 1",
            "base link": "massless, welded to the world",
            "initial configuration": "chosen (A-shape), not given numerically in the thesis",
        },
    )


ROBOTS = {"scara4": scara4}
