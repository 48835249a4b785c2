"""Robot descriptions: one spec, exported to URDF (Pinocchio) and MJCF (MuJoCo)."""

from bipedlab.models.spec import (
    Foot,
    FootKind,
    Frame,
    Geom,
    GeomShape,
    Inertial,
    Joint,
    JointType,
    Link,
    RobotSpec,
    RootType,
)
from bipedlab.models.registry import get_robot, robot_names, load_robot

__all__ = [
    "Foot",
    "FootKind",
    "Frame",
    "Geom",
    "GeomShape",
    "Inertial",
    "Joint",
    "JointType",
    "Link",
    "RobotSpec",
    "RootType",
    "get_robot",
    "load_robot",
    "robot_names",
]
