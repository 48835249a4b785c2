"""Checks a :class:`~bipedlab.models.spec.RobotSpec` and names what is wrong."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from bipedlab.exceptions import ModelError

if TYPE_CHECKING:
    from bipedlab.models.spec import RobotSpec


def _check_name(name: str, what: str) -> None:
    if not isinstance(name, str) or not name or any(c.isspace() for c in name):
        raise ModelError(f"{what} name {name!r} must be a non-empty string without spaces", element=str(name))


def _numeric(value) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def validate_spec(spec: "RobotSpec") -> None:
    """Raise one :class:`ModelError` naming every bad link/joint/frame/foot (structural problems,
    such as duplicate names or a broken tree, stop the check where later checks would only repeat them).

    Checks: unique names; finite positive masses and positive-definite
    inertias; joints with an existing parent and child, a non-zero axis and
    ordered limits; a tree (one parent per link, no cycle, everything reachable
    from the root link); frames/feet on existing links; nominal pose names.
    """
    from bipedlab.models.importers.problems import Problems
    from bipedlab.models.spec import Inertial, JointType

    problems = Problems(f"robot {spec.name!r}")
    _check_name(spec.name, "robot")
    names = [link.name for link in spec.links]
    for n in names:
        _check_name(n, "link")
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ModelError(f"duplicate link name(s): {sorted(dup)}", element=sorted(dup)[0])
    links = set(names)
    from bipedlab.models.spec import RootType

    for link in spec.links:
        with problems.collect():
            _check_link(spec, link, Inertial, RootType)
    if spec.root_link not in links:
        raise ModelError(f"root link {spec.root_link!r} is not a link", element=spec.root_link)

    jnames = [j.name for j in spec.joints]
    dupj = {n for n in jnames if jnames.count(n) > 1}
    if dupj:
        raise ModelError(f"duplicate joint name(s): {sorted(dupj)}", element=sorted(dupj)[0])
    parent_of: dict[str, str] = {}
    for j in spec.joints:
        with problems.collect():
            _check_joint(spec, j, links, parent_of, JointType)
    problems.raise_all()
    _check_tree(spec, links, parent_of)
    with problems.collect():
        _check_frames(spec, links)
    for check in (_check_feet, _check_names):
        with problems.collect():
            check(spec)
    problems.raise_all()


def _check_link(spec, link, Inertial, RootType) -> None:
    if not isinstance(link.inertial, Inertial):
        raise ModelError(f"link {link.name!r}: missing inertial (mass, com, inertia)", element=link.name)
    welded = spec.root is RootType.FIXED and link.name == spec.root_link
    if welded and link.inertial.mass == 0 and not any(link.inertial.inertia):
        return  # a massless base welded to the world never enters the dynamics
    object.__setattr__(link, "inertial", link.inertial.validated(link.name))


def _check_joint(spec, j, links: set[str], parent_of: dict[str, str], JointType) -> None:
    _check_name(j.name, "joint")
    where = f"joint {j.name!r}"
    if not isinstance(j.type, JointType):
        raise ModelError(f"{where}: unknown type {j.type!r}", element=j.name)
    for end, lname in (("parent", j.parent), ("child", j.child)):
        if lname not in links:
            raise ModelError(f"{where}: {end} link {lname!r} does not exist", element=j.name)
    if j.child == spec.root_link:
        raise ModelError(f"{where}: the root link {j.child!r} cannot be a child", element=j.name)
    if j.child in parent_of:
        raise ModelError(f"{where}: link {j.child!r} already has parent joint {parent_of[j.child]!r}", element=j.name)
    parent_of[j.child] = j.name
    for attr in ("origin_xyz", "origin_rpy"):
        v = np.asarray(getattr(j, attr), dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ModelError(f"{where}: {attr} must be 3 finite numbers", element=j.name)
    if j.moving:
        if j.axis is None:
            raise ModelError(f"{where}: a {j.type.value} joint needs an axis", element=j.name)
        ax = np.asarray(j.axis, dtype=float)
        if ax.shape != (3,) or not np.all(np.isfinite(ax)) or np.linalg.norm(ax) < 1e-9:
            raise ModelError(f"{where}: axis must be a non-zero 3-vector, got {j.axis!r}", element=j.name)
        object.__setattr__(j, "axis", tuple(float(x) for x in ax / np.linalg.norm(ax)))
        lo, hi = float(j.lower), float(j.upper)
        if math.isnan(lo) or math.isnan(hi) or not lo < hi or lo == math.inf or hi == -math.inf:
            raise ModelError(f"{where}: limits must be finite with lower < upper, got [{j.lower}, {j.upper}]", element=j.name)
        for attr in ("velocity_limit", "effort_limit"):
            val = getattr(j, attr)
            if val is None:  # unknown: the file does not say (the importer warns)
                continue
            if not (math.isfinite(val) and val > 0):
                raise ModelError(f"{where}: {attr} must be finite and > 0, got {val!r}", element=j.name)
        if j.damping < 0 or j.armature < 0 or j.friction < 0:
            raise ModelError(f"{where}: damping, armature and friction must be >= 0", element=j.name)


def _check_tree(spec, links: set[str], parent_of: dict[str, str]) -> None:
    """Every link reachable from the root through parent links, no cycle."""
    for link in links:
        seen = {link}
        cur = link
        while cur != spec.root_link:
            jn = parent_of.get(cur)
            if jn is None:
                raise ModelError(f"link {link!r} is not connected to the root link {spec.root_link!r}", element=link)
            cur = next(j.parent for j in spec.joints if j.name == jn)
            if cur in seen:
                raise ModelError(f"kinematic cycle through link {cur!r}", element=cur)
            seen.add(cur)


def _check_frames(spec, links: set[str]) -> None:
    fnames = [f.name for f in spec.frames] + [f.name for f in spec.feet]
    for fname in fnames:
        _check_name(fname, "frame")
    clash = (set(fnames) & links) | {n for n in fnames if fnames.count(n) > 1}
    if clash:
        raise ModelError(f"frame name(s) {sorted(clash)} clash with links or other frames", element=sorted(clash)[0])
    for f in list(spec.frames) + list(spec.feet):
        if f.link not in links:
            raise ModelError(f"frame {f.name!r}: link {f.link!r} does not exist", element=f.name)


def _check_feet(spec) -> None:
    for foot in spec.feet:
        for attr, n in (("pos", 3), ("rpy", 3), ("half_size", 2)):
            v = np.asarray(getattr(foot, attr), dtype=float) if _numeric(getattr(foot, attr)) else None
            if v is None or v.shape != (n,) or not np.all(np.isfinite(v)):
                raise ModelError(f"foot {foot.name!r}: {attr} must be {n} finite numbers, got {getattr(foot, attr)!r}", element=foot.name)
        hx, hy = foot.half_size
        if hx < 0 or hy < 0:
            raise ModelError(f"foot {foot.name!r}: sole half sizes must be >= 0", element=foot.name)


def _check_names(spec) -> None:
    """Nominal pose, legs, trunk and IMU name what exists (every wrong name at once)."""
    from bipedlab.models.importers.problems import Problems

    fnames = [f.name for f in spec.frames] + [f.name for f in spec.feet]
    links = {link.name for link in spec.links}
    moving = {j.name for j in spec.joints if j.moving}
    problems = Problems(f"robot {spec.name!r}")
    for jn in spec.nominal_pose:
        if jn not in moving:
            problems.add(f"nominal pose names unknown joint {jn!r}", jn)
    for side, chain in spec.legs.items():
        for jn in chain:
            if jn not in moving:
                problems.add(f"leg {side!r} names unknown joint {jn!r}", jn)
    if spec.trunk is not None and spec.trunk not in links:
        problems.add(f"trunk link {spec.trunk!r} does not exist", spec.trunk)
    if spec.imu is not None and spec.imu not in fnames:
        problems.add(f"imu frame {spec.imu!r} does not exist", spec.imu)
    problems.raise_all()
