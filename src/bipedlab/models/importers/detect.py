"""What a generic file does not say, found from names and geometry: feet, soles, legs, trunk, IMU.

* **Side**: a name says left or right by a token ``l``/``left``/``r``/``right``
  (``l_ank_roll_link``, ``left_foot``, ``LLeg``), or a two-letter leg code
  ``FL``/``FR``/``HL``/``HR``/``RL``/``RR`` (quadruped-style, as Bolt).
* **Foot**: per side, the deepest link in the chain that is, or carries a frame, named
  with a foot word (``foot``, ``feet``, ``sole``, ``ankle``, ``ank``, ``toe``); if no name
  has one, the side's link whose geometry reaches lowest in the nominal pose.
* **Sole**: the lowest points of that link's collision geometry (all its geometry if
  it has none marked collision) in the nominal pose: boxes' corners, spheres' and
  capsules' bottoms, mesh vertices, within :data:`CONTACT_TOL_M` of the lowest one.
  Their bounding rectangle (world axes at the nominal pose) is the sole; a side
  shorter than :data:`MIN_HALF_M` counts as zero, so the foot is a *line* or a *point*.
  A foot tilted in the file's standing pose gets the face of its collision box that is
  within :data:`MAX_SOLE_TILT_RAD` of down, if that gives a larger sole.
* **Legs**: the actuated joints from the link where the two feet's chains meet down to
  each foot (hip to ankle). **Trunk**: that link. **IMU**: the file's IMU site, else a
  frame named ``imu``.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from bipedlab.exceptions import ModelError, name_list
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.kinematics import geom_local_points
from bipedlab.models.spec import GeomShape, JointType, Link
from bipedlab.models.transforms import matrix_to_rpy, quat_to_matrix, rpy_to_matrix

CONTACT_TOL_M = 0.002  # points this close to the lowest one touch the floor
MIN_HALF_M = 0.01  # a sole half-length below this is taken as zero (line or point foot)
MAX_SOLE_TILT_RAD = 0.35  # a collision box face this close to down may be the sole of a foot tilted in the file's pose
_FOOT = re.compile(r"^(foot|feet|sole|ankle|ank|toe)s?$")
_LEG_CODE = re.compile(r"^[fhbrl]([lr])$|^([lr])[fhb]$")


def tokens(name: str) -> list[str]:
    return [t.lower() for t in re.split(r"[_\-.\s/]+|(?<=[a-z0-9])(?=[A-Z])", name) if t]


def side_of(name: str) -> str | None:
    """``"left"``/``"right"`` when the name says so, else None."""
    for t in tokens(name):
        if t in ("l", "left"):
            return "left"
        if t in ("r", "right"):
            return "right"
        code = _LEG_CODE.match(t)
        if code:
            return "left" if (code.group(1) or code.group(2)) == "l" else "right"
    low = name.lower()
    return "left" if low.startswith("left") else "right" if low.startswith("right") else None


def _is_foot_name(name: str) -> bool:
    return any(_FOOT.match(t) for t in tokens(name))


def raw_poses(raw: RawRobot, pose: dict[str, float], base_rpy=(0.0, 0.0, 0.0)) -> dict[str, np.ndarray]:
    """World pose (4x4) of every link of ``raw`` with the root at the origin in attitude ``base_rpy``
    [rad], joints at ``pose``."""
    from bipedlab.models.kinematics import _axis_rotation

    root = np.eye(4)
    root[:3, :3] = rpy_to_matrix(base_rpy)
    poses = {raw.root_link: root}
    todo = [raw.root_link]
    children: dict[str, list] = {}
    for j in raw.joints:
        children.setdefault(j.parent, []).append(j)
    while todo:
        link = todo.pop()
        for j in children.get(link, []):
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = rpy_to_matrix(j.origin_rpy), j.origin_xyz
            M = np.eye(4)
            q = pose.get(j.name, 0.0)
            if j.type is JointType.REVOLUTE:
                M[:3, :3] = _axis_rotation(np.asarray(j.axis), q)
            elif j.type is JointType.PRISMATIC:
                M[:3, 3] = np.asarray(j.axis) * q
            poses[j.child] = poses[link] @ T @ M
            todo.append(j.child)
    return poses


def _ancestors(raw: RawRobot, link: str) -> list[str]:
    parent = {j.child: j.parent for j in raw.joints}
    out = [link]
    while out[-1] in parent:
        out.append(parent[out[-1]])
    return out


def _lowest_z(raw: RawRobot, link: str, poses: dict[str, np.ndarray]) -> float:
    T = poses[link]
    zs = [(T[:3, :3] @ (quat_to_matrix(g.quat) @ p + np.asarray(g.pos)) + T[:3, 3])[2] for g in raw_link(raw, link).geoms for p in geom_local_points(g)]
    return min(zs) if zs else float(T[2, 3])


def raw_link(raw: RawRobot, name: str) -> Link:
    return next(lk for lk in raw.links if lk.name == name)


def foot_links(raw: RawRobot, poses: dict[str, np.ndarray] | None = None) -> dict[str, str]:
    """The foot link per side (see the module); without a foot word, the side's lowest link in the nominal pose."""
    depth = {link.name: len(_ancestors(raw, link.name)) for link in raw.links}
    cands: dict[str, list[str]] = {"left": [], "right": []}
    for name, link in [(fr.name, fr.link) for fr in raw.frames] + [(lk.name, lk.name) for lk in raw.links]:
        side = side_of(name)
        if side and _is_foot_name(name):
            cands[side].append(link)
    out = {}
    for side, links in cands.items():
        sided = [lk.name for lk in raw.links if side_of(lk.name) == side]
        if not links and sided and poses is not None:  # e.g. leg_left_6_link: the side's lowest link
            links = [min(sided, key=lambda n: (_lowest_z(raw, n, poses), -depth[n]))]
        if not links:
            names = [link.name for link in raw.links] + [f.name for f in raw.frames]
            raise ModelError(
                f"cannot tell which link is the {side} foot; links and frames: {name_list(names)}; "
                f"name it in a [feet] table of <model>.bipedlab.toml",
                element=f"{side} foot",
            )
        out[side] = max(links, key=lambda n: depth[n])
    return out


def _rigid_geoms(raw: RawRobot, link_name: str, poses: dict[str, np.ndarray]) -> list[tuple[np.ndarray, Any]]:
    """(pose relative to ``link_name``'s origin in world axes, geom) of the collision geometry (else all
    geometry) of every link welded to ``link_name`` by fixed joints, itself included."""
    group, todo = {link_name}, [link_name]
    while todo:
        cur = todo.pop()
        for j in raw.joints:
            if j.type is JointType.FIXED and cur in (j.parent, j.child):
                other = j.child if cur == j.parent else j.parent
                if other not in group:
                    group.add(other)
                    todo.append(other)
    links = [lk for lk in raw.links if lk.name in group]
    pairs = [(lk, g) for lk in links for g in lk.geoms]
    chosen = [(lk, g) for lk, g in pairs if g.collision] or pairs
    origin = poses[link_name][:3, 3]
    out = []
    for lk, g in chosen:
        T = poses[lk.name].copy()
        T[:3, 3] -= origin
        out.append((T, g))
    return out


def _sole_frame(up: np.ndarray) -> np.ndarray:
    """World rotation of a sole frame with z along ``up`` and x as close to world x as it can be."""
    z = up / np.linalg.norm(up)
    x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([0.0, 1.0, 0.0])
    return np.column_stack([x, np.cross(z, x), z])


def _lowest_points(geoms: list[tuple[np.ndarray, Any]], Rs: np.ndarray) -> np.ndarray:
    """Candidate lowest points of the geoms in sole-frame coordinates (down = -z of ``Rs``), (n, 3)."""
    down = -Rs[:, 2]
    out = []
    for T, g in geoms:
        Rg, c = T[:3, :3] @ quat_to_matrix(g.quat), T[:3, :3] @ np.asarray(g.pos, dtype=float) + T[:3, 3]
        if g.shape is GeomShape.SPHERE:
            out.append((c + g.size[0] * down)[None, :])
        elif g.shape is GeomShape.CAPSULE:
            out.append(np.array([c + Rg @ [0, 0, s * g.size[1]] + g.size[0] * down for s in (-1, 1)]))
        else:
            out.append(geom_local_points(g) @ Rg.T + c)
    return np.vstack(out) @ Rs


def _rectangle(pts: np.ndarray) -> tuple[np.ndarray, list[float]]:
    low = pts[pts[:, 2] <= pts[:, 2].min() + CONTACT_TOL_M]
    lo, hi = low[:, :2].min(axis=0), low[:, :2].max(axis=0)
    half = [(h - l) / 2 if (h - l) / 2 >= MIN_HALF_M else 0.0 for l, h in zip(lo, hi)]
    return np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, pts[:, 2].min()]), half


def sole_of(raw: RawRobot, link_name: str, poses: dict[str, np.ndarray]) -> dict[str, Any] | None:
    """Sole centre ``pos``, ``rpy`` (link frame) and ``half_size`` from the link's geometry, or None.

    The sole faces world down in the nominal pose, unless a collision box's face within
    :data:`MAX_SOLE_TILT_RAD` of down gives a larger sole (a foot tilted in the file's pose).
    """
    geoms = _rigid_geoms(raw, link_name, poses)  # geometry of the link and what is welded to it
    if not geoms:
        return None
    ups = [np.array([0.0, 0.0, 1.0])]
    for T, g in geoms:
        if g.shape is GeomShape.BOX:
            Rg = T[:3, :3] @ quat_to_matrix(g.quat)
            ups += [-s * Rg[:, k] for k in range(3) for s in (-1, 1) if -s * Rg[2, k] > np.cos(MAX_SOLE_TILT_RAD)]
    best = None
    for up in ups:
        Rs = _sole_frame(up)
        centre, half = _rectangle(_lowest_points(geoms, Rs))
        if best is None or half[0] * half[1] > best[2][0] * best[2][1] + 1e-12:
            best = (Rs, centre, half)
    Rs, centre, half = best  # type: ignore[misc]
    R = poses[link_name][:3, :3]
    return {"pos": list(R.T @ (Rs @ centre)), "rpy": list(matrix_to_rpy(R.T @ Rs)), "half_size": half}


CENTRE_FRACTION = 0.25  # a frame within this fraction of the sole's half sizes of its centre is at its centre


def on_sole(pos, sole: dict[str, Any], tol: float = 0.005, *, centre: bool = False) -> bool:
    """Whether a point (link frame) lies on the sole: within ``tol`` [m] of its plane, inside its rectangle
    (``centre``: near its centre, within CENTRE_FRACTION of the half sizes: not a corner marker)."""
    R = rpy_to_matrix(sole["rpy"])
    d = R.T @ (np.asarray(pos, dtype=float) - np.asarray(sole["pos"]))
    hx, hy = (CENTRE_FRACTION * h for h in sole["half_size"]) if centre else sole["half_size"]
    return bool(abs(d[2]) < tol and abs(d[0]) <= hx + tol and abs(d[1]) <= hy + tol)


def legs_and_trunk(raw: RawRobot, feet: dict[str, str]) -> tuple[dict[str, tuple[str, ...]], str | None]:
    """Leg joints per side (hip to ankle: the actuated joints below the link where the chains meet) and that link."""
    if not {"left", "right"} <= set(feet):
        return {}, None
    chains = {side: _ancestors(raw, link) for side, link in feet.items()}
    common = next((n for n in chains["left"] if n in chains["right"]), None)
    joint_of = {j.child: j for j in raw.joints}
    legs = {}
    for side, chain in chains.items():
        below = chain[: chain.index(common)] if common in chain else chain
        moving = [joint_of[n] for n in reversed(below) if n in joint_of and joint_of[n].moving]
        driven = [j.name for j in moving if j.actuated]  # passive joints (theta's knee-clutch gaps) are not leg joints
        legs[side] = tuple(driven or [j.name for j in moving])  # a file without actuators: every joint
    return legs, common


def imu_frame(raw: RawRobot) -> str | None:
    if raw.imu is not None:
        return raw.imu
    return next((f.name for f in raw.frames if "imu" in tokens(f.name)), None)
