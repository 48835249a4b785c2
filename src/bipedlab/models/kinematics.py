"""Forward kinematics of a spec in plain numpy (no Pinocchio needed).

Used by the models layer itself (placing feet on the ground, measuring the
height of a robot); Pinocchio is the reference for everything else and a test
keeps the two equal.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from bipedlab.models.spec import GeomShape, JointType, RobotSpec, RootType
from bipedlab.models.transforms import quat_to_matrix, rpy_to_matrix


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


def _base_transform(spec: RobotSpec, base: tuple[float, ...] | None) -> np.ndarray:
    x, y, z, r, p, yw = spec.nominal_base if base is None else base
    T = np.eye(4)
    if spec.root is RootType.FIXED:
        return T
    if spec.root is RootType.PLANAR:
        T[:3, :3] = rpy_to_matrix([0.0, p, 0.0])
        T[:3, 3] = (x, 0.0, z)
    else:
        T[:3, :3] = rpy_to_matrix([r, p, yw])
        T[:3, 3] = (x, y, z)
    return T


def link_poses(
    spec: RobotSpec, joints: Mapping[str, float] | None = None, base: tuple[float, ...] | None = None
) -> dict[str, np.ndarray]:
    """World pose (4x4) of every link.

    Args:
        spec: the robot.
        joints: joint positions by name [rad or m]; missing ones take the nominal pose.
        base: root pose (x, y, z, roll, pitch, yaw); default: the nominal base.
    """
    q = {**spec.nominal_q(), **dict(joints or {})}
    poses = {spec.root_link: _base_transform(spec, base)}
    for j in spec.ordered_joints():
        T = np.eye(4)
        T[:3, :3] = rpy_to_matrix(j.origin_rpy)
        T[:3, 3] = j.origin_xyz
        M = np.eye(4)
        if j.type is JointType.REVOLUTE:
            M[:3, :3] = _axis_rotation(np.asarray(j.axis), q[j.name])
        elif j.type is JointType.PRISMATIC:
            M[:3, 3] = np.asarray(j.axis) * q[j.name]
        poses[j.child] = poses[j.parent] @ T @ M
    return poses


def frame_position(spec: RobotSpec, link: str, pos, poses: Mapping[str, np.ndarray]) -> np.ndarray:
    T = poses[link]
    return T[:3, :3] @ np.asarray(pos, dtype=float) + T[:3, 3]


def geom_local_points(g) -> np.ndarray:
    """Extreme points of one geom in its own frame (box corners, sphere/capsule/cylinder rims, mesh hull), (n, 3)."""
    s = g.size
    if g.shape is GeomShape.MESH:
        return np.zeros((0, 3)) if g.points is None else np.asarray(g.points)
    if g.shape is GeomShape.BOX:
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * np.asarray(s[:3])
    if g.shape is GeomShape.SPHERE:
        return np.vstack([np.eye(3), -np.eye(3)]) * s[0]
    r, h = s[0], s[1]
    ring = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.linspace(0, 2 * np.pi, 16, endpoint=False)]) * r
    if g.shape is GeomShape.CYLINDER:
        return np.vstack([ring + [0, 0, -h], ring + [0, 0, h]])
    return np.vstack([ring + [0, 0, -h], ring + [0, 0, h], [[0, 0, -h - r], [0, 0, h + r]]])


def geom_points(spec: RobotSpec, poses: Mapping[str, np.ndarray]) -> np.ndarray:
    """Extreme points of every geom in the world (box corners, sphere/capsule caps, mesh hull vertices)."""
    pts = []
    for link in spec.links:
        T = poses[link.name]
        for g in link.geoms:
            R = T[:3, :3] @ quat_to_matrix(g.quat)
            c = T[:3, :3] @ np.asarray(g.pos) + T[:3, 3]
            s = g.size
            if g.shape is GeomShape.MESH:
                if g.points is not None:
                    pts += list(np.asarray(g.points) @ R.T + c)
            elif g.shape is GeomShape.BOX:
                for sx in (-1, 1):
                    for sy in (-1, 1):
                        for sz in (-1, 1):
                            pts.append(c + R @ (np.array([sx, sy, sz]) * s[:3]))
            elif g.shape is GeomShape.SPHERE:
                pts += [c + d * s[0] for d in np.vstack([np.eye(3), -np.eye(3)])]
            else:
                r, h = s[0], s[1]
                cap = r if g.shape is GeomShape.CAPSULE else 0.0
                for sz in (-1, 1):
                    end = c + R @ np.array([0.0, 0.0, sz * (h + cap)])
                    pts += [end + R @ (r * np.array(d, dtype=float)) for d in ([1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0])]
                    pts.append(end)
    return np.array(pts) if pts else np.zeros((0, 3))


def height(spec: RobotSpec) -> float:
    """Height of the robot's geometry (visual and collision, meshes included) in the nominal pose [m] (top minus bottom)."""
    pts = geom_points(spec, link_poses(spec))
    return float(pts[:, 2].max() - pts[:, 2].min()) if len(pts) else 0.0


def lowest_sole_z(spec: RobotSpec, joints: Mapping[str, float] | None = None, base=None) -> float:
    """Lowest z of any foot's sole corners [m]."""
    poses = link_poses(spec, joints, base)
    zs = [frame_position(spec, f.link, c, poses)[2] for f in spec.feet for c in f.corners()]
    return float(min(zs))
