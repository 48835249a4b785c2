"""The intermediate form both importers produce before the mapping is applied."""

from __future__ import annotations

from dataclasses import dataclass, field

from bipedlab.models.spec import Frame, Joint, Link, RootType


@dataclass
class RawRobot:
    """Links, joints and frames read from a file, before feet/legs are known.

    Attributes:
        name: the model's name.
        root: root attachment read from the file (free joint -> FLOATING).
        root_link: the root link.
        links, joints, frames: the parts (frames: massless links / sites).
        ft_sites: frames that carry a force/torque sensor in the file.
        nominal_pose: joint angles [rad] of a standing pose the file gives (MJCF keyframe).
        base_rpy: the root's attitude [rad] in that standing pose (MJCF keyframe), if any.
        imu: a frame the file puts an IMU on (MJCF gyro/accelerometer site), if any.
        warnings: what the file does not say and how the gap was filled.
        notes: where numbers come from.
        mapping: a mapping embedded in the file (bipedlab's exports carry theirs).
        limit_sources: where each moving joint's effort and velocity limit comes from
            (``{"effort": {joint: source}, "velocity": {...}}``; a joint missing there: unknown).
    """

    name: str
    root: RootType
    root_link: str
    links: list[Link] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)
    ft_sites: set[str] = field(default_factory=set)
    nominal_pose: dict[str, float] = field(default_factory=dict)
    imu: str | None = None
    base_rpy: tuple[float, float, float] | None = None
    warnings: list[str] = field(default_factory=list)
    notes: dict[str, str] = field(default_factory=dict)
    mapping: dict = field(default_factory=dict)
    limit_sources: dict[str, dict[str, str]] = field(default_factory=lambda: {"effort": {}, "velocity": {}})
