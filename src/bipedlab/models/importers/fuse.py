"""Links on fixed joints without valid mass properties become frames of their parent.

Pinocchio appends the inertia of a link on a fixed joint to its parent body and keeps
the link as a frame; MuJoCo's URDF reader fuses such bodies (``fusestatic``). bipedlab
does this for the links MuJoCo could not take as bodies of their own: massless frame
links (``rgbd_optical_frame``) and point masses with zero inertia (``wrist_ft_tool_link``)
become :class:`~bipedlab.models.spec.Frame` objects of the link they hang on, with their
mass, CoM and inertia added to it (parallel-axis theorem) and their geometry moved to it.
A fixed link with a valid inertia (Talos' 10 g ``left_sole_link``) stays a link on a fixed
joint: the dynamics are the same either way, and a force/torque sensor on it keeps
measuring what it measures in the file.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.spec import Frame, Geom, Inertial, Joint, JointType, Link
from bipedlab.models.transforms import matrix_to_quat, matrix_to_rpy, quat_to_matrix, rpy_to_matrix


def _T(xyz, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(rpy)
    T[:3, 3] = xyz
    return T


def combine(a: Inertial, b: Inertial, T_ab: np.ndarray) -> Inertial:
    """Mass properties of ``a`` plus ``b`` (given in a frame at ``T_ab`` in a's frame), in a's frame."""
    R, p = T_ab[:3, :3], T_ab[:3, 3]
    cb = R @ np.asarray(b.com, dtype=float) + p
    Ib = R @ b.matrix() @ R.T
    m = a.mass + b.mass
    if m <= 0:
        return Inertial(mass=0.0, com=(0.0, 0.0, 0.0), inertia=(0.0,) * 6)
    c = (a.mass * np.asarray(a.com, dtype=float) + b.mass * cb) / m

    def shifted(mass: float, com: np.ndarray, I: np.ndarray) -> np.ndarray:
        d = com - c
        return I + mass * (d @ d * np.eye(3) - np.outer(d, d))

    I = shifted(a.mass, np.asarray(a.com, dtype=float), a.matrix()) + shifted(b.mass, cb, Ib)
    return Inertial.from_matrix(m, c, I)


def _valid(inertial: Inertial) -> bool:
    if not inertial.mass > 0:
        return False
    eig = np.linalg.eigvalsh(inertial.matrix())
    return bool(eig[0] > 0 and eig[0] + eig[1] >= eig[2] * (1 - 1e-9))


def _moved_geom(g: Geom, T: np.ndarray) -> Geom:
    R = T[:3, :3] @ quat_to_matrix(g.quat)
    return dataclasses.replace(g, pos=tuple(T[:3, :3] @ np.asarray(g.pos) + T[:3, 3]), quat=tuple(matrix_to_quat(R)))  # type: ignore[arg-type]


def fuse_fixed(raw: RawRobot) -> list[str]:
    """Fuse fixed-joint links into their parents in place (see the module); returns the fused link names."""
    fused: list[str] = []
    while True:
        children: dict[str, list[Joint]] = {}
        for j in raw.joints:
            children.setdefault(j.parent, []).append(j)
        pick = None
        for j in raw.joints:
            if j.type is not JointType.FIXED:
                continue
            child = next(link for link in raw.links if link.name == j.child)
            if not _valid(child.inertial):
                pick = (j, child)
                if not children.get(j.child):  # leaves first
                    break
        if pick is None:
            return fused
        _fuse(raw, *pick)
        fused.append(pick[1].name)


def _fuse(raw: RawRobot, j: Joint, child: Link) -> None:
    T = _T(j.origin_xyz, j.origin_rpy)
    k = next(i for i, link in enumerate(raw.links) if link.name == j.parent)
    parent = raw.links[k]
    raw.links[k] = Link(
        name=parent.name,
        inertial=combine(parent.inertial, child.inertial, T),
        geoms=parent.geoms + tuple(_moved_geom(g, T) for g in child.geoms),
    )
    raw.links = [link for link in raw.links if link.name != child.name]
    raw.joints = [x for x in raw.joints if x is not j]
    raw.frames.append(Frame(name=child.name, link=parent.name, pos=tuple(T[:3, 3]), rpy=tuple(matrix_to_rpy(T[:3, :3]))))  # type: ignore[arg-type]
    for i, fr in enumerate(raw.frames):
        if fr.link == child.name:
            Tf = T @ _T(fr.pos, fr.rpy)
            raw.frames[i] = Frame(name=fr.name, link=parent.name, pos=tuple(Tf[:3, 3]), rpy=tuple(matrix_to_rpy(Tf[:3, :3])))  # type: ignore[arg-type]
    for i, x in enumerate(raw.joints):
        if x.parent == child.name:
            Tx = T @ _T(x.origin_xyz, x.origin_rpy)
            raw.joints[i] = dataclasses.replace(x, parent=parent.name, origin_xyz=tuple(Tx[:3, 3]), origin_rpy=tuple(matrix_to_rpy(Tx[:3, :3])))
