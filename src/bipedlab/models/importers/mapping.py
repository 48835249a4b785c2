"""The mapping file: what a generic URDF/MJCF cannot say.

The file ``<model>.bipedlab.toml`` beside the model (or passed explicitly) may
hold, all optional (the keys are documented in ``docs/models.md``)::

    name = "mybiped"
    root = "floating"            # floating | fixed | planar (default: what the file says)
    trunk = "torso"              # trunk link (default: where the legs meet)
    imu = "imu_site"             # a frame carrying an IMU

    [feet.l_foot]                # one table per foot; the key is the foot's frame name
    link = "l_ankle_roll_link"   # the link carrying the sole (default: the frame's link)
    pos = [0.02, 0.0, -0.04]     # sole centre in that link's frame [m] (default: the frame's)
    rpy = [0.0, 0.0, 0.0]        # sole frame orientation in the link [rad], z = sole normal
    half_size = [0.09, 0.05]     # sole half lengths x, y [m]; [0, 0] = point foot
    ft_sensor = true
    side = "left"

    [legs]                       # leg joints from hip to ankle
    left = ["l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll"]

    [nominal_pose]               # joint angles [rad] of the standing pose
    l_knee = 0.3
    base_rpy = [0.0, 0.04, 0.0]  # (top level) the root's attitude in that pose [rad]

    [effort_limit]               # [N m or N] where the file gives none
    l_knee = 20.0
    [velocity_limit]             # [rad/s or m/s] where the file gives none
    l_knee = 6.0

Without a ``[feet]`` table the feet, soles, legs, trunk and IMU are detected
(:mod:`bipedlab.models.importers.detect`). A mapping file beats the mapping an
exported file carries, which beats detection.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.exceptions import ModelError, name_list
from bipedlab.models.importers import detect
from bipedlab.models.importers.inertia_bounds import KEYS as INERTIA_KEYS
from bipedlab.models.importers.problems import Problems
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.spec import Foot, FootKind, Geom, GeomShape, Joint, Link, RobotSpec, RootType

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SOLE_THICKNESS = 0.005  # m, the contact box added under a sole rectangle


def find_mapping_file(model_path: Path) -> Path | None:
    """``<stem>.bipedlab.toml`` beside the model, if it exists."""
    p = model_path.with_name(model_path.stem + ".bipedlab.toml")
    return p if p.is_file() else None


def read_mapping(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"{path.name}: not valid TOML ({exc})", element=str(path)) from None


def _detected_feet(raw: RawRobot, poses: dict[str, np.ndarray], warnings: list[str]) -> list[dict[str, Any]]:
    links = detect.foot_links(raw, poses)
    taken = {f.name for f in raw.frames} | {lk.name for lk in raw.links}
    out = []
    for side, link in links.items():
        sole = detect.sole_of(raw, link, poses)
        if sole is None:
            warnings.append(f"{side} foot {link!r}: no geometry, a point foot at the link origin")
            sole = {"pos": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "half_size": [0.0, 0.0]}
        name = next((n for n in (f"{side[0]}_foot", f"{side}_foot", f"{link}_sole", f"{side}_foot_sole") if n not in taken), f"{link}_sole_centre")
        entry = {"name": name, "link": link, "side": side, **sole}
        for fr in raw.frames:  # a file frame at the sole's centre names the foot (Talos' left_sole_link; not Apollo's corner sites)
            if fr.link == link and detect.on_sole(fr.pos, sole, centre=True) and detect.side_of(fr.name) == side:
                entry.update(name=fr.name, _drop_frame=fr.name)
                break
        out.append(entry)
        kind = "point" if not any(sole["half_size"]) else "line" if not all(sole["half_size"]) else "sole"
        if kind != "sole":
            warnings.append(f"{side} foot {entry['name']!r} on {link!r} is a {kind} foot (its contact geometry has no area): support area 0")
    return out


def _mapped_feet(raw: RawRobot, table: Any) -> list[dict[str, Any]]:
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise ModelError("mapping: [feet] must be tables, one per foot ([feet.l_sole] ...)", element="feet")
    out, problems = [], Problems("mapping [feet]")
    for name, entry in table.items():
        with problems.collect():
            out.append(_mapped_foot(raw, name, dict(entry)))
    problems.raise_all()
    return out


def _mapped_foot(raw: RawRobot, name: str, entry: dict[str, Any]) -> dict[str, Any]:
    links = {link.name for link in raw.links}
    frames = {f.name: f for f in raw.frames}
    link = entry.get("link")
    if link is None and name in frames:
        entry.update(link=frames[name].link, pos=entry.get("pos", list(frames[name].pos)), rpy=entry.get("rpy", list(frames[name].rpy)))
    elif link is None:
        raise ModelError(
            f"foot {name!r}: the model has no frame {name!r}; frames: {name_list(sorted(frames))} "
            f"(or give link = ... and pos = ... in the mapping)",
            element=name,
        )
    elif link not in links and link in frames:  # a link that became a frame: express the sole on its parent
        entry.update(_on_frame(frames[link], entry))
    elif link not in links:
        raise ModelError(f"foot {name!r}: link {link!r} not found in the model (links: {name_list(sorted(links))})", element=name)
    if name in frames:
        entry["_drop_frame"] = name
    entry["name"] = name
    entry.setdefault("pos", [0.0, 0.0, 0.0])
    entry.setdefault("half_size", [0.0, 0.0])
    entry.setdefault("side", detect.side_of(name) or "")
    for k, n in (("pos", 3), ("rpy", 3), ("half_size", 2)):
        if k in entry:
            _floats_of(entry[k], n, f"foot {name!r}: {k}")
    return entry


def _on_frame(frame, entry: dict[str, Any]) -> dict[str, Any]:
    from bipedlab.models.transforms import matrix_to_rpy, rpy_to_matrix

    Rf = rpy_to_matrix(frame.rpy)
    pos = _floats_of(entry.get("pos", [0, 0, 0]), 3, f"foot {entry.get('name', '')!r}: pos")
    rpy = _floats_of(entry.get("rpy", [0, 0, 0]), 3, f"foot {entry.get('name', '')!r}: rpy")
    return {"link": frame.link, "pos": list(Rf @ pos + np.asarray(frame.pos)), "rpy": list(matrix_to_rpy(Rf @ rpy_to_matrix(rpy)))}


def _floats_of(value, n: int, what: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ModelError(f"mapping: {what} must be {n} numbers, got {value!r}", element=what) from None
    if len(vals) != n:
        raise ModelError(f"mapping: {what} must be {n} numbers, got {value!r}", element=what)
    return vals


def _with_sole(link: Link, foot: Foot) -> Link:
    """The link with the foot's contact geom (box sole, capsule line, sphere point) just above the sole."""
    from bipedlab.models.transforms import matrix_to_quat, rpy_to_matrix

    R = rpy_to_matrix(foot.rpy)
    names = {f"{foot.name}_sole", f"{foot.name}_contact"}
    kept = tuple(g for g in link.geoms if g.name not in names)  # an export read back carries the old one
    r = SOLE_THICKNESS / 2
    c = tuple(np.asarray(foot.pos) + R @ [0.0, 0.0, r])
    kind, (hx, hy) = foot.kind, foot.half_size
    if kind is FootKind.POINT:
        g = Geom(shape=GeomShape.SPHERE, size=(r,), pos=c, contact=True, name=f"{foot.name}_contact")  # type: ignore[arg-type]
    elif kind is FootKind.LINE:  # a capsule along the sole's long side
        along = rpy_to_matrix((0.0, np.pi / 2, 0.0)) if hx > 0 else rpy_to_matrix((np.pi / 2, 0.0, 0.0))
        g = Geom(shape=GeomShape.CAPSULE, size=(r, max(hx, hy)), pos=c, quat=tuple(matrix_to_quat(R @ along)), contact=True, rgba=(0.3, 0.3, 0.3, 1), name=f"{foot.name}_sole")  # type: ignore[arg-type]
    else:
        g = Geom(shape=GeomShape.BOX, size=(hx, hy, r), pos=c, quat=tuple(matrix_to_quat(R)), contact=True, rgba=(0.3, 0.3, 0.3, 1), name=f"{foot.name}_sole")  # type: ignore[arg-type]
    return Link(name=link.name, inertial=link.inertial, geoms=kept + (g,))


def _limits(raw: RawRobot, mapping: dict[str, Any], warnings: list[str]) -> list[Joint]:
    import dataclasses

    joints = {j.name: j for j in raw.joints}
    problems = Problems("mapping")
    for key in ("effort_limit", "velocity_limit"):
        table = mapping.get(key) or {}
        if not isinstance(table, dict):
            problems.add(f"mapping: [{key}] must map joint names to numbers", key)
            continue
        for name, v in table.items():
            if name not in joints:
                problems.add(f"mapping: [{key}] names unknown joint {name!r}", name)
            elif isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and v > 0):
                problems.add(f"mapping: [{key}] {name!r} must be a number > 0, got {v!r}", name)
            else:
                joints[name] = dataclasses.replace(joints[name], **{key: float(v)})
                raw.limit_sources[key.split("_")[0]][name] = f"mapping [{key}]"
    problems.raise_all()
    for key, label in (("effort_limit", "effort"), ("velocity_limit", "velocity")):
        unknown = [j.name for j in joints.values() if j.moving and (j.actuated or key == "velocity_limit") and getattr(j, key) is None]
        if unknown:
            warnings.append(f"{label} limit unknown (the file gives none) for {len(unknown)} joint(s): {name_list(unknown)}")
    return list(joints.values())


def _pose(raw: RawRobot, mapping: dict[str, Any]) -> dict[str, float]:
    moving = {j.name: j for j in raw.joints if j.moving}
    pose = {n: float(np.clip(raw.nominal_pose.get(n, 0.0), j.lower, j.upper)) for n, j in moving.items()}  # the file's own pose, if any
    table = mapping.get("nominal_pose") or {}
    if not isinstance(table, dict):
        raise ModelError("mapping: [nominal_pose] must map joint names to angles [rad]", element="nominal_pose")
    problems = Problems("mapping")
    for k, v in table.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            problems.add(f"mapping: nominal_pose {k!r} must be a finite number [rad], got {v!r}", k)
        else:
            pose[k] = float(v)
    problems.raise_all()
    return pose


KEYS = ("name", "root", "trunk", "imu", "base_rpy", "feet", "legs", "nominal_pose", "effort_limit", "velocity_limit", *INERTIA_KEYS)
"""The keys of a mapping file (docs/models.md)."""


def _root(raw: RawRobot, mapping: dict[str, Any]) -> RootType:
    if "root" not in mapping:
        return raw.root
    try:
        return RootType(mapping["root"])
    except ValueError:
        raise ModelError(f"mapping: root {mapping['root']!r} is not one of {[r.value for r in RootType]}", element="root") from None


def _foot(e: dict[str, Any], ft: set[str]) -> Foot:
    vec = {k: _floats_of(e.get(k, d), n, f"foot {e['name']!r}: {k}") for k, n, d in (("pos", 3, None), ("rpy", 3, [0.0, 0.0, 0.0]), ("half_size", 2, None))}
    return Foot(name=e["name"], link=e["link"], ft_sensor=bool(e.get("ft_sensor", e["name"] in ft)), side=str(e.get("side", "")), **vec)  # type: ignore[arg-type]


def _legs(mapping: dict[str, Any], detected: dict[str, Any]) -> dict[str, tuple[str, ...]]:
    legs = mapping.get("legs") or detected
    if not isinstance(legs, dict) or not all(isinstance(v, list | tuple) for v in legs.values()):
        raise ModelError("mapping: [legs] must map a side to a list of joint names (left = [...])", element="legs")
    return {k: tuple(v) for k, v in legs.items()}


def limit_notes(raw: RawRobot, joints: list[Joint]) -> dict[str, str]:
    """``{"effort_limits": "...", "velocity_limits": "..."}``: each limit's source and the joints it covers, and the unknown ones."""
    out = {}
    for key, attr in (("effort", "effort_limit"), ("velocity", "velocity_limit")):
        moving = [j for j in joints if j.moving and (j.actuated or key == "velocity")]
        groups: dict[str, list[str]] = {}
        for j in moving:
            source = raw.limit_sources[key].get(j.name) if getattr(j, attr) is not None else None
            groups.setdefault(source or "unknown (the file gives none)", []).append(j.name)
        out[f"{key}_limits"] = "; ".join(
            f"{src} for {len(names)} joint(s)" + (f": {name_list(names)}" if src.startswith("unknown") else "")
            for src, names in sorted(groups.items(), key=lambda kv: kv[0].startswith("unknown"))
        )
    return out


def _check_names(raw: RawRobot, mapping: dict[str, Any], problems: Problems) -> None:
    """The trunk, IMU, leg joints and pose joints a mapping names exist in the file."""
    links = {link.name for link in raw.links} | {f.name for f in raw.frames}
    moving = {j.name for j in raw.joints if j.moving}
    if "trunk" in mapping and mapping["trunk"] not in links:
        problems.add(f"mapping: trunk link {mapping['trunk']!r} does not exist (links: {name_list(sorted(links))})", str(mapping["trunk"]))
    if "imu" in mapping and mapping["imu"] not in {f.name for f in raw.frames} | set(mapping.get("feet") or {}):
        problems.add(f"mapping: imu frame {mapping['imu']!r} does not exist (frames: {name_list(sorted(f.name for f in raw.frames))})", str(mapping["imu"]))
    legs = mapping.get("legs")
    for side, chain in (legs.items() if isinstance(legs, dict) else ()):
        for jn in chain if isinstance(chain, list | tuple) else ():
            if jn not in moving:
                problems.add(f"mapping: leg {side!r} names unknown joint {jn!r}", str(jn))
    pose = mapping.get("nominal_pose")
    for jn in pose if isinstance(pose, dict) else ():
        if jn not in moving:
            problems.add(f"mapping: nominal pose names unknown joint {jn!r}", str(jn))


def apply_mapping(raw: RawRobot, mapping: dict[str, Any], *, source: str) -> RobotSpec:
    """Combine the file's parts, its embedded mapping and the mapping into a validated spec.

    Every problem of the mapping is reported at once (one ModelError listing them); the spec's
    own checks then report theirs at once too.
    """
    from bipedlab.models.robots._build import on_ground

    problems = Problems(f"{source}: mapping")
    unknown = sorted(set(mapping) - set(KEYS))
    if unknown:
        problems.add(f"mapping: unknown key(s) {unknown}; keys: {', '.join(KEYS)}", unknown[0])
    _check_names(raw, mapping, problems)
    mapping = {**raw.mapping, **mapping}
    root, pose, base_rpy, feet_entries, feet, joints, legs = raw.root, {}, (0.0, 0.0, 0.0), [], [], list(raw.joints), {}
    warnings = list(raw.warnings)
    if not any(link.geoms for link in raw.links):
        warnings.append("the file has no geometry: height_m covers only the feet's contact geoms, and the soles are points")
    with problems.collect():
        root = _root(raw, mapping)
    with problems.collect():
        pose = _pose(raw, mapping)
    with problems.collect():
        base_rpy = _floats_of(mapping.get("base_rpy", raw.base_rpy or (0.0, 0.0, 0.0)), 3, "base_rpy")
    with problems.collect():
        table = mapping.get("feet")
        feet_entries = _mapped_feet(raw, table) if table else _detected_feet(raw, detect.raw_poses(raw, pose, base_rpy), warnings)
    drop = {e.pop("_drop_frame") for e in feet_entries if "_drop_frame" in e}
    for e in feet_entries:
        with problems.collect():
            feet.append(_foot(e, set(raw.ft_sites)))
    with problems.collect():
        joints = _limits(raw, mapping, warnings)
    detected_legs, meet = detect.legs_and_trunk(raw, {f.side: f.link for f in feet if f.side in ("left", "right")})
    with problems.collect():
        legs = _legs(mapping, detected_legs)
    problems.raise_all()
    links = list(raw.links)
    for f in feet:
        k = next(i for i, link in enumerate(links) if link.name == f.link)
        links[k] = _with_sole(links[k], f)
    frames = {f.name: f for f in raw.frames}
    trunk = mapping.get("trunk", meet or raw.root_link)
    if trunk in frames:  # a link fused into its parent: the trunk is that parent
        trunk = frames[trunk].link
    spec = RobotSpec(
        name=str(mapping.get("name", raw.name)).replace(" ", "_") or "robot",
        description=f"imported from {source}",
        root=root,
        root_link=raw.root_link,
        links=tuple(links),
        joints=tuple(joints),
        frames=tuple(f for f in raw.frames if f.name not in drop),
        feet=tuple(feet),
        nominal_pose=pose,
        nominal_base=(0.0, 0.0, 1.0, *base_rpy),
        trunk=trunk,
        imu=mapping.get("imu", detect.imu_frame(raw)),
        legs=legs,
        notes={"source": source, **raw.notes, **limit_notes(raw, joints)},
        warnings=tuple(warnings),
    )
    return on_ground(spec) if root is not RootType.FIXED and spec.feet else spec
