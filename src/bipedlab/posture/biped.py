"""What the chapter-4 biped experiments need of a robot: 12 leg joints and two feet.

:func:`biped_legs` checks a :class:`~bipedlab.models.spec.RobotSpec` (built-in or
read from a file) once and names the pieces: the 12 leg joints (left then
right, hip to ankle), the support (left) and swing (right) foot frames. A
robot that does not fit gets one :class:`~bipedlab.exceptions.ConfigError`
saying what is missing.
"""

from __future__ import annotations

from dataclasses import dataclass

from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RobotSpec, RootType

LEG_JOINTS = 6  # per leg: J_CoM,foot is 6 x 12 on the 12 leg joints (thesis sec. 4.4)


@dataclass(frozen=True)
class BipedLegs:
    """Leg joints and feet of a biped.

    Attributes:
        joints: the 12 leg joints, left leg then right leg, hip to ankle.
        support: frame of the support (left) foot's sole.
        swing: frame of the swing (right) foot's sole.
    """

    joints: tuple[str, ...]
    support: str
    swing: str


def biped_legs(spec: RobotSpec, *, need_ft: bool = False) -> BipedLegs:
    """Leg joints and feet of ``spec`` for the ch4 experiments.

    Args:
        spec: the robot.
        need_ft: also require a force/torque sensor in each foot (ZMP from the plant).

    Raises:
        ConfigError: no left and right leg of 6 joints each, not one left and one
            right foot (with F/T sensors if ``need_ft``), or no floating base.
    """
    legs = {side: tuple(spec.legs.get(side, ())) for side in ("left", "right")}
    if any(len(v) != LEG_JOINTS for v in legs.values()):
        raise ConfigError(
            f"robot {spec.name!r} does not fit: the ch4 biped experiments need a left and a right leg of {LEG_JOINTS} joints "
            f"each (J_CoM,foot is 6 x 12), it has {', '.join(f'{s}: {len(v)}' for s, v in legs.items())}",
            field="robot",
        )
    feet = {side: [f for f in spec.feet if f.side == side] for side in ("left", "right")}
    if any(len(v) != 1 for v in feet.values()):
        raise ConfigError(
            f"robot {spec.name!r} does not fit: one left and one right foot needed, it has "
            f"{[(f.name, f.side or '?') for f in spec.feet]}",
            field="robot",
        )
    if need_ft and not all(v[0].ft_sensor for v in feet.values()):
        raise ConfigError(f"robot {spec.name!r} does not fit: both feet need a force/torque sensor (the ZMP is measured)", field="robot")
    if spec.root is not RootType.FLOATING:
        raise ConfigError(f"robot {spec.name!r} does not fit: the step needs a floating base, its base is {spec.root.value}", field="robot")
    return BipedLegs(joints=legs["left"] + legs["right"], support=feet["left"][0].name, swing=feet["right"][0].name)
