"""The robot spec: links, joints, frames, feet and sensors, described once.

A :class:`RobotSpec` is immutable and validated on construction: every error
names the link, joint or field. Exports live in :mod:`bipedlab.models.urdf` and
:mod:`bipedlab.models.mjcf`.

Conventions: SI units; world z up, x forward, y left. Each link has its own
frame; a joint's origin is the pose of the child link frame in the parent link
frame at q = 0, and its axis is expressed in the child frame (as in URDF).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from bipedlab.exceptions import ModelError, name_list

Vec3 = tuple[float, float, float]


class JointType(enum.Enum):
    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"
    FIXED = "fixed"


class RootType(enum.Enum):
    """How the root link is attached to the world.

    ``FLOATING``: 6-DoF free joint. ``PLANAR``: sagittal plane (translation in
    x and z, rotation about y), written as three explicit joints ``root_x``,
    ``root_z``, ``root_pitch``. ``FIXED``: welded to the world.
    """

    FIXED = "fixed"
    FLOATING = "floating"
    PLANAR = "planar"


class GeomShape(enum.Enum):
    BOX = "box"
    SPHERE = "sphere"
    CAPSULE = "capsule"
    CYLINDER = "cylinder"
    MESH = "mesh"


class FootKind(enum.Enum):
    """What a foot touches the ground with: a rectangle, a line (a knife edge) or a point."""

    SOLE = "sole"
    LINE = "line"
    POINT = "point"


def _vec(value: Sequence[float], n: int, what: str, element: str) -> tuple[float, ...]:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ModelError(f"{element}: {what} must be {n} finite numbers, got {value!r}", element=element)
    return tuple(float(x) for x in arr)


@dataclass(frozen=True, kw_only=True)
class Inertial:
    """Mass properties of a link.

    Attributes:
        mass: [kg], > 0.
        com: centre of mass in the link frame [m], shape (3,).
        inertia: (ixx, iyy, izz, ixy, ixz, iyz) about the CoM, link-frame axes [kg m^2].
    """

    mass: float
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0,) * 6

    def matrix(self) -> np.ndarray:
        """The 3x3 inertia tensor about the CoM [kg m^2]."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])

    @classmethod
    def from_matrix(cls, mass: float, com, I: np.ndarray) -> "Inertial":
        """The inverse of :meth:`matrix`: mass [kg], CoM [m] and a 3x3 tensor [kg m^2] (upper triangle read)."""
        return cls(mass=mass, com=tuple(com), inertia=(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))  # type: ignore[arg-type]

    def validated(self, element: str) -> "Inertial":
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ModelError(f"link {element!r}: mass must be finite and > 0, got {self.mass!r}", element=element)
        com = _vec(self.com, 3, "com", f"link {element!r}")
        inertia = _vec(self.inertia, 6, "inertia", f"link {element!r}")
        inert = Inertial(mass=float(self.mass), com=com, inertia=inertia)  # type: ignore[arg-type]
        eig = np.linalg.eigvalsh(inert.matrix())
        if eig[0] <= 0:
            raise ModelError(
                f"link {element!r}: inertia is not positive definite (eigenvalues {np.round(eig, 9).tolist()})",
                element=element,
            )
        a, b, c = sorted(eig)
        if a + b < c * (1 - 1e-9):
            raise ModelError(
                f"link {element!r}: inertia violates the triangle inequality (principal moments {[round(float(x), 9) for x in (a, b, c)]})",
                element=element,
            )
        return inert

    @staticmethod
    def box(mass: float, size: Sequence[float], com: Sequence[float] = (0, 0, 0)) -> "Inertial":
        """Uniform solid box with full edge lengths ``size`` = (dx, dy, dz) [m]."""
        dx, dy, dz = size
        k = mass / 12.0
        return Inertial(
            mass=mass,
            com=tuple(com),  # type: ignore[arg-type]
            inertia=(k * (dy**2 + dz**2), k * (dx**2 + dz**2), k * (dx**2 + dy**2), 0.0, 0.0, 0.0),
        )

    @staticmethod
    def cylinder(mass: float, radius: float, length: float, com: Sequence[float] = (0, 0, 0)) -> "Inertial":
        """Uniform solid cylinder along the link z axis."""
        ixx = mass * (3 * radius**2 + length**2) / 12.0
        return Inertial(mass=mass, com=tuple(com), inertia=(ixx, ixx, mass * radius**2 / 2, 0.0, 0.0, 0.0))  # type: ignore[arg-type]


@dataclass(frozen=True, kw_only=True)
class Geom:
    """A visual (and optionally contact) shape attached to a link.

    Attributes:
        shape: the primitive, or a mesh.
        size: MuJoCo convention: box half-sizes (3); sphere radius (1);
            capsule/cylinder (radius, half-length) along the geom z axis [m];
            empty for a mesh.
        pos: position in the link frame [m] (a mesh: the frame its file's vertices are written in).
        quat: orientation (w, x, y, z) in the link frame.
        rgba: colour.
        contact: whether it collides with the floor in bipedlab's MuJoCo plant (the soles).
        name: optional name (MJCF geom name).
        collision: the source file marks it as collision geometry (URDF ``<collision>``,
            MJCF ``contype``/``conaffinity``); feet are detected from these.
        mesh: a mesh's file (absolute path), ``None`` for primitives.
        scale: a mesh's scale per axis.
        points: a mesh's vertices (convex hull) in the geom frame, scale applied [m],
            shape (n, 3), read-only; used for the robot's size and the soles.
    """

    shape: GeomShape
    size: tuple[float, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.75, 1.0)
    contact: bool = False
    name: str | None = None
    collision: bool = False
    mesh: str | None = None
    scale: Vec3 = (1.0, 1.0, 1.0)
    points: np.ndarray | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, kw_only=True)
class Link:
    name: str
    inertial: Inertial
    geoms: tuple[Geom, ...] = ()


@dataclass(frozen=True, kw_only=True)
class Joint:
    """A joint between two links.

    Attributes:
        name: joint name (also the actuator name when actuated).
        type: revolute, prismatic or fixed.
        parent, child: link names.
        origin_xyz, origin_rpy: pose of the child frame in the parent frame at q = 0
            [m, rad] (roll-pitch-yaw, URDF convention).
        axis: unit axis in the child frame.
        lower, upper: position limits [rad or m]; ``-inf``/``inf`` when the file gives none
            (see :attr:`limited`).
        velocity_limit: [rad/s or m/s]; ``None`` when unknown (the file does not say).
        effort_limit: actuator torque/force limit at the joint [N m or N]; ``None`` when
            unknown. Read it with :meth:`effort_or` where a number is needed.
        actuated: whether a motor drives it.
        gear_ratio: gearbox ratio, when known (documentation; drives live in ``actuators``).
        damping: viscous joint damping [N m s/rad] (MuJoCo only; not in M).
        armature: reflected rotor inertia [kg m^2], in both exports.
        limit_stiff: hard, stiff limit contact in MuJoCo (e.g. a backlash gap end).
        friction: dry (Coulomb) joint friction [N m or N] (MuJoCo ``frictionloss``; not in M).
    """

    name: str
    type: JointType
    parent: str
    child: str
    origin_xyz: Vec3 = (0.0, 0.0, 0.0)
    origin_rpy: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 | None = (0.0, 0.0, 1.0)
    lower: float = -math.pi
    upper: float = math.pi
    velocity_limit: float | None = 10.0
    effort_limit: float | None = 50.0
    actuated: bool = True
    gear_ratio: float | None = None
    damping: float = 0.0
    armature: float = 0.0
    limit_stiff: bool = False
    friction: float = 0.0

    @property
    def moving(self) -> bool:
        return self.type is not JointType.FIXED

    @property
    def limited(self) -> bool:
        """Whether the joint has finite position limits."""
        return math.isfinite(self.lower) and math.isfinite(self.upper)

    def effort_or(self, default: float) -> float:
        """The effort limit [N m or N], or ``default`` where the file gives none."""
        return float(default) if self.effort_limit is None else float(self.effort_limit)

    def velocity_or(self, default: float) -> float:
        """The velocity limit [rad/s or m/s], or ``default`` where the file gives none."""
        return float(default) if self.velocity_limit is None else float(self.velocity_limit)


@dataclass(frozen=True, kw_only=True)
class Frame:
    """A named frame fixed to a link (a site in MJCF, a massless link in URDF)."""

    name: str
    link: str
    pos: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, kw_only=True)
class Foot:
    """A foot: a frame at the sole centre, the sole rectangle and its sensor.

    Attributes:
        name: the foot's frame name (e.g. ``"l_foot"``).
        link: the link carrying the sole.
        pos: sole centre in the link frame (on the sole surface) [m].
        rpy: orientation of the sole frame in the link frame (z = sole normal) [rad].
        half_size: sole half-lengths (x, y) [m]; (0, 0) for a point foot.
        ft_sensor: 6-axis force/torque sensor at the sole centre.
        side: ``"left"`` / ``"right"``.
    """

    name: str
    link: str
    pos: Vec3
    half_size: tuple[float, float] = (0.0, 0.0)
    ft_sensor: bool = False
    side: str = ""
    rpy: Vec3 = (0.0, 0.0, 0.0)

    @property
    def is_point(self) -> bool:
        return self.half_size[0] <= 0.0 and self.half_size[1] <= 0.0

    @property
    def kind(self) -> FootKind:
        """Sole (a rectangle), line (one half size 0) or point (both 0)."""
        if self.is_point:
            return FootKind.POINT
        return FootKind.LINE if min(self.half_size) <= 0.0 else FootKind.SOLE

    def corners(self) -> np.ndarray:
        """Sole corners in the link frame, shape (4, 3) (or (1, 3) for a point foot)."""
        from bipedlab.models.transforms import rpy_to_matrix

        p = np.asarray(self.pos)
        if self.is_point:
            return p[None, :]
        hx, hy = self.half_size
        R = rpy_to_matrix(self.rpy)
        return np.array([p + R @ [sx * hx, sy * hy, 0.0] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


@dataclass(frozen=True, kw_only=True)
class RobotSpec:
    """A complete robot description.

    Attributes:
        name: robot name.
        description: one paragraph (shown by ``bipedlab show``).
        root: how the root link attaches to the world.
        root_link: name of the root link.
        links, joints, frames, feet: the parts.
        nominal_pose: joint angles of the nominal (standing) pose [rad]; others 0.
        nominal_base: root pose (x, y, z, roll, pitch, yaw) in the nominal pose [m, rad].
        trunk: name of the trunk link (posture estimation, pushes).
        imu: frame carrying an IMU, if any.
        legs: per side, the leg joint names from hip to ankle.
        notes: where a number comes from, by topic (documentation).
        warnings: what an importer could not read and how it filled the gap (shown by
            ``bipedlab show``, written to metrics.json).
    """

    name: str
    description: str
    root: RootType
    root_link: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    frames: tuple[Frame, ...] = ()
    feet: tuple[Foot, ...] = ()
    nominal_pose: Mapping[str, float] = field(default_factory=dict)
    nominal_base: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    trunk: str | None = None
    imu: str | None = None
    legs: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    notes: Mapping[str, str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        from bipedlab.models.validate import validate_spec

        validate_spec(self)
        object.__setattr__(self, "nominal_pose", MappingProxyType(dict(self.nominal_pose)))
        object.__setattr__(self, "legs", MappingProxyType({k: tuple(v) for k, v in self.legs.items()}))
        object.__setattr__(self, "notes", MappingProxyType(dict(self.notes)))
        object.__setattr__(self, "warnings", tuple(str(w) for w in self.warnings))

    # --- lookups -----------------------------------------------------------------
    def link(self, name: str) -> Link:
        for link in self.links:
            if link.name == name:
                return link
        raise ModelError(f"robot {self.name!r} has no link {name!r}", element=name)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise ModelError(
            f"robot {self.name!r} has no joint {name!r}; joints: {name_list(self.joint_names())}",
            element=name,
        )

    def foot(self, name: str) -> Foot:
        for f in self.feet:
            if f.name == name:
                return f
        raise ModelError(f"robot {self.name!r} has no foot {name!r}; feet: {[f.name for f in self.feet]}", element=name)

    def joint_names(self, *, actuated_only: bool = False) -> list[str]:
        """Moving joints in tree (depth-first) order, root joints excluded."""
        return [j.name for j in self.moving_joints() if j.actuated or not actuated_only]

    def moving_joints(self) -> list[Joint]:
        return [j for j in self.ordered_joints() if j.moving]

    def ordered_joints(self) -> list[Joint]:
        """All joints in depth-first order from the root (the export order)."""
        children: dict[str, list[Joint]] = {}
        for j in self.joints:
            children.setdefault(j.parent, []).append(j)
        out: list[Joint] = []

        def visit(link: str) -> None:
            for j in children.get(link, []):
                out.append(j)
                visit(j.child)

        visit(self.root_link)
        return out

    @property
    def dof(self) -> int:
        """Joint DoF, not counting the root (floating base / planar root)."""
        return len(self.moving_joints())

    @property
    def actuated_dof(self) -> int:
        return sum(1 for j in self.moving_joints() if j.actuated)

    @property
    def root_dof(self) -> int:
        return {RootType.FIXED: 0, RootType.PLANAR: 3, RootType.FLOATING: 6}[self.root]

    @property
    def mass(self) -> float:
        return float(sum(link.inertial.mass for link in self.links))

    def nominal_q(self) -> dict[str, float]:
        """Joint angles of the nominal pose (every moving joint)."""
        return {name: float(self.nominal_pose.get(name, 0.0)) for name in self.joint_names()}
