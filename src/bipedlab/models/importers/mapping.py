"""The mapping file: what a generic URDF/MJCF cannot say, and its detection.

The file ``<model>.bipedlab.toml`` beside the model (or passed explicitly) may
hold, all optional::

    name = "mybiped"
    root = "floating"            # floating | fixed | planar (default: what the file says)
    trunk = "torso"              # trunk link (default: the root link)
    imu = "imu_site"             # a frame carrying an IMU

    [feet.l_foot]                # one table per foot; the key is the foot's frame name
    link = "l_ankle_roll_link"   # the link carrying the sole
    pos = [0.02, 0.0, -0.04]     # sole centre in that link's frame [m]
    half_size = [0.09, 0.05]     # sole half lengths x, y [m]; [0, 0] = point foot
    ft_sensor = true
    side = "left"

    [legs]                       # leg joints from hip to ankle
    left = ["l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll"]
    right = ["r_hip_yaw", ...]

    [nominal_pose]               # joint angles [rad] of the standing pose
    l_knee = 0.3

Without a ``[feet]`` table the feet are detected: per side, the frame or link
whose name says foot/sole/ankle and left/right (``l_``, ``left``, ``_l``...);
the sole is the bottom face of that link's box geometry, if it has one, else a
point foot. If names do not make it obvious, the error lists the candidates.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.spec import Foot, Geom, GeomShape, Link, RobotSpec, RootType

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SOLE_THICKNESS = 0.005  # m, the contact box added under a sole rectangle
_FOOT_WORDS = ("sole", "foot", "ankle")


def find_mapping_file(model_path: Path) -> Path | None:
    """``<stem>.bipedlab.toml`` beside the model, if it exists."""
    p = model_path.with_name(model_path.stem + ".bipedlab.toml")
    return p if p.is_file() else None


def read_mapping(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"{path.name}: not valid TOML ({exc})", element=str(path)) from None


def _side_of(name: str) -> str | None:
    """``"left"``/``"right"`` when the name says so (l_, _l, left, LLeg...), else None."""
    tokens = [t.lower() for t in re.split(r"[_\-.\s]+|(?<=[a-z])(?=[A-Z])", name) if t]
    low = name.lower()
    if "l" in tokens or "left" in tokens or low.startswith("left"):
        return "left"
    if "r" in tokens or "right" in tokens or low.startswith("right"):
        return "right"
    return "left" if "left" in low else "right" if "right" in low else None


def _chain_depth(raw: RawRobot, link: str) -> int:
    parents = {j.child: j.parent for j in raw.joints}
    d = 0
    while link in parents:
        link, d = parents[link], d + 1
    return d


def _detect_feet(raw: RawRobot) -> dict[str, dict[str, Any]]:
    cands: dict[str, list[tuple[int, int, str, str | None]]] = {"left": [], "right": []}
    for fr in raw.frames:
        side = _side_of(fr.name)
        word = next((i for i, w in enumerate(_FOOT_WORDS) if w in fr.name.lower()), None)
        if side and word is not None:
            cands[side].append((0, word, -_chain_depth(raw, fr.link), fr.name, "frame"))
    for link in raw.links:
        side = _side_of(link.name)
        word = next((i for i, w in enumerate(_FOOT_WORDS) if w in link.name.lower()), None)
        if side and word is not None:
            cands[side].append((1, word, -_chain_depth(raw, link.name), link.name, "link"))
    feet = {}
    for side, lst in cands.items():
        if not lst:
            names = [link.name for link in raw.links] + [f.name for f in raw.frames]
            raise ModelError(
                f"cannot tell which link is the {side} foot; links and frames: {', '.join(names)}; "
                f"name it in a [feet] table of <model>.bipedlab.toml",
                element=f"{side} foot",
            )
        lst.sort()  # frames before links, then sole < foot < ankle, then the deepest in the chain
        _, _, _, name, kind = lst[0]
        feet[side] = _foot_from(raw, name, kind, side)
    return {v["name"]: v for v in feet.values()}


def _foot_from(raw: RawRobot, name: str, kind: str | None, side: str) -> dict[str, Any]:
    if kind == "frame":
        fr = next(f for f in raw.frames if f.name == name)
        link = next(link for link in raw.links if link.name == fr.link)
        box = _sole_box_at(link, np.asarray(fr.pos))
        half = [box.size[0], box.size[1]] if box is not None else [0.0, 0.0]
        return {"name": name, "link": fr.link, "pos": list(fr.pos), "rpy": list(fr.rpy), "half_size": half, "side": side, "_drop_frame": name}
    link = next(link for link in raw.links if link.name == name)
    taken = {f.name for f in raw.frames} | {lk.name for lk in raw.links}
    foot_name = f"{side[0]}_foot" if f"{side[0]}_foot" not in taken else f"{name}_sole_centre"
    box = next((g for g in link.geoms if g.shape is GeomShape.BOX), None)
    if box is not None:
        pos = [box.pos[0], box.pos[1], box.pos[2] - box.size[2]]
        return {"name": foot_name, "link": name, "pos": pos, "half_size": [box.size[0], box.size[1]], "side": side}
    return {"name": foot_name, "link": name, "pos": [0.0, 0.0, 0.0], "half_size": [0.0, 0.0], "side": side}


def _sole_box_at(link: Link, point: np.ndarray) -> Geom | None:
    """An axis-aligned box geom of ``link`` whose bottom face is centred at ``point``."""
    for g in link.geoms:
        if g.shape is GeomShape.BOX and np.allclose(g.quat, (1, 0, 0, 0), atol=1e-9):
            bottom = np.asarray(g.pos) - [0.0, 0.0, g.size[2]]
            if np.allclose(bottom, point, atol=1e-6):
                return g
    return None


def _leg_chain(raw: RawRobot, foot_link: str) -> tuple[str, ...]:
    parent_joint = {j.child: j for j in raw.joints}
    chain, link = [], foot_link
    while link in parent_joint:
        j = parent_joint[link]
        if j.moving and j.actuated:  # passive joints (theta's knee-clutch gaps) are not leg joints
            chain.append(j.name)
        link = j.parent
    return tuple(reversed(chain))


def _feet(raw: RawRobot, mapping: dict[str, Any]) -> list[dict[str, Any]]:
    table = mapping.get("feet")
    if not table:
        return list(_detect_feet(raw).values())
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise ModelError("mapping: [feet] must be tables, one per foot ([feet.l_sole] ...)", element="feet")
    out = []
    links = {link.name for link in raw.links}
    frames = {f.name: f for f in raw.frames}
    for name, entry in table.items():
        entry = dict(entry)
        link = entry.get("link")
        if link is None and name in frames:
            entry.update(link=frames[name].link, pos=entry.get("pos", list(frames[name].pos)), rpy=entry.get("rpy", list(frames[name].rpy)), _drop_frame=name)
        elif link is None:
            raise ModelError(
                f"foot {name!r}: the model has no frame {name!r}; frames: {', '.join(sorted(frames)) or '(none)'} "
                f"(or give link = ... and pos = ... in the mapping)",
                element=name,
            )
        elif link not in links:
            raise ModelError(f"foot {name!r}: link {link!r} not found in the model (links: {', '.join(sorted(links))})", element=name)
        if name in frames:
            entry["_drop_frame"] = name
        entry["name"] = name
        entry.setdefault("pos", [0.0, 0.0, 0.0])
        entry.setdefault("half_size", [0.0, 0.0])
        entry.setdefault("side", _side_of(name) or "")
        out.append(entry)
    return out


def _floats_of(value, n: int, what: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ModelError(f"mapping: {what} must be {n} numbers, got {value!r}", element=what) from None
    if len(vals) != n:
        raise ModelError(f"mapping: {what} must be {n} numbers, got {value!r}", element=what)
    return vals


def _with_sole(link: Link, foot: Foot) -> Link:
    from bipedlab.models.transforms import rpy_to_matrix, rpy_to_quat

    R = rpy_to_matrix(foot.rpy)
    quat = tuple(rpy_to_quat(foot.rpy))
    if foot.is_point:
        c = np.asarray(foot.pos) + R @ [0.0, 0.0, 0.005]
        g = Geom(shape=GeomShape.SPHERE, size=(0.005,), pos=tuple(c), contact=True, name=f"{foot.name}_contact")  # type: ignore[arg-type]
    else:
        hx, hy = foot.half_size
        c = np.asarray(foot.pos) + R @ [0.0, 0.0, SOLE_THICKNESS / 2]
        g = Geom(shape=GeomShape.BOX, size=(hx, hy, SOLE_THICKNESS / 2), pos=tuple(c), quat=quat, contact=True, rgba=(0.3, 0.3, 0.3, 1), name=f"{foot.name}_sole")  # type: ignore[arg-type]
    return Link(name=link.name, inertial=link.inertial, geoms=link.geoms + (g,))


def apply_mapping(raw: RawRobot, mapping: dict[str, Any], *, source: str) -> RobotSpec:
    """Combine the file's parts and the mapping into a validated spec."""
    from bipedlab.models.robots._build import on_ground

    root = raw.root
    if "root" in mapping:
        try:
            root = RootType(mapping["root"])
        except ValueError:
            raise ModelError(f"mapping: root {mapping['root']!r} is not one of {[r.value for r in RootType]}", element="root") from None
    feet_entries = _feet(raw, mapping)
    drop = {e.pop("_drop_frame") for e in feet_entries if "_drop_frame" in e}
    ft = set(raw.ft_sites)
    feet = []
    for e in feet_entries:
        vec = {k: _floats_of(e.get(k, d), n, f"foot {e['name']!r}: {k}") for k, n, d in (("pos", 3, None), ("rpy", 3, [0.0, 0.0, 0.0]), ("half_size", 2, None))}
        feet.append(Foot(name=e["name"], link=e["link"], ft_sensor=bool(e.get("ft_sensor", e["name"] in ft)), side=str(e.get("side", "")), **vec))  # type: ignore[arg-type]
    links = list(raw.links)
    for f in feet:
        k = next(i for i, link in enumerate(links) if link.name == f.link)
        links[k] = _with_sole(links[k], f)
    legs = mapping.get("legs") or {f.side: _leg_chain(raw, f.link) for f in feet if f.side}
    if not isinstance(legs, dict) or not all(isinstance(v, list | tuple) for v in legs.values()):
        raise ModelError("mapping: [legs] must map a side to a list of joint names (left = [...])", element="legs")
    moving = {j.name: j for j in raw.joints if j.moving}
    pose = {n: float(np.clip(raw.nominal_pose.get(n, 0.0), j.lower, j.upper)) for n, j in moving.items()}  # the file's own pose, if any
    for k, v in (mapping.get("nominal_pose") or {}).items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ModelError(f"mapping: nominal_pose {k!r} must be a number [rad], got {v!r}", element=k)
        pose[k] = float(v)
    spec = RobotSpec(
        name=str(mapping.get("name", raw.name)).replace(" ", "_") or "robot",
        description=f"imported from {source}",
        root=root,
        root_link=raw.root_link,
        links=tuple(links),
        joints=tuple(raw.joints),
        frames=tuple(f for f in raw.frames if f.name not in drop),
        feet=tuple(feet),
        nominal_pose=pose,
        nominal_base=(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
        trunk=mapping.get("trunk", raw.root_link),
        imu=mapping.get("imu"),
        legs={k: tuple(v) for k, v in legs.items()},
        notes={"source": source},
    )
    return on_ground(spec) if root is not RootType.FIXED else spec
