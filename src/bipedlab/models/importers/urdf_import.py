"""URDF -> :class:`RawRobot`.

Rules (as Pinocchio and MuJoCo read the file):

* a link on a fixed joint is a *frame* of its parent (sole, sensor, tool frames),
  its mass properties added to the parent (see :mod:`.fuse`); a link that moves
  needs an ``<inertial>`` with a positive mass and a valid inertia;
* ``package://`` meshes are found through :mod:`.package_path`; meshes are read
  (coal) for the robot's size and the soles;
* a missing ``<axis>`` is URDF's default (1, 0, 0); missing position limits and
  ``continuous`` joints are unlimited; a missing or zero effort / velocity limit is
  *unknown* (``None``, with a warning), never a made-up number;
* ``floating`` and ``planar`` URDF joints are not supported;
* the tree must have exactly one root and no cycles;
* every problem in the file is reported in one error.

The URDF root attaches to the world with a free joint (floating base) unless
the mapping says otherwise.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from bipedlab.exceptions import ModelError, name_list
from bipedlab.models.importers.fuse import fuse_fixed
from bipedlab.models.importers.inertia_bounds import InertiaBounds
from bipedlab.models.importers.meshes import mesh_points
from bipedlab.models.importers.package_path import resolve_uri
from bipedlab.models.importers.embedded import read_embedded
from bipedlab.models.importers.problems import Problems
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.importers.size_bounds import check_link_count
from bipedlab.models.importers.srdf import with_rotor_params
from bipedlab.models.spec import Frame, Geom, GeomShape, Inertial, Joint, JointType, Link, RootType
from bipedlab.models.transforms import matrix_to_quat, matrix_to_rpy, rpy_to_matrix


def _floats(text: str | None, n: int, default, where: str, what: str = "value") -> tuple[float, ...]:
    if text is None:
        if default is None or None in tuple(default):
            raise ModelError(f"{where}: {what} is missing", element=where)
        return tuple(default)
    label = "" if what == "value" else f" {what}"
    try:
        vals = tuple(float(x) for x in text.split())
    except ValueError:
        raise ModelError(f"{where}:{label} cannot read numbers from {text!r}", element=where) from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise ModelError(f"{where}:{label} expected {n} finite numbers, got {text!r}", element=where)
    return vals


def _origin(el: ET.Element | None, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if el is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    return _floats(el.get("xyz"), 3, (0, 0, 0), where), _floats(el.get("rpy"), 3, (0, 0, 0), where)


def _inertial(el: ET.Element, link: str) -> Inertial:
    where = f"link {link!r}"
    xyz, rpy = _origin(el.find("origin"), where)
    mass_el, inert_el = el.find("mass"), el.find("inertia")
    if mass_el is None or inert_el is None:
        raise ModelError(f"{where}: <inertial> needs <mass> and <inertia>", element=link)
    mass = _floats(mass_el.get("value"), 1, None, where, "<mass value=...>")[0]
    keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    ixx, iyy, izz, ixy, ixz, iyz = (_floats(inert_el.get(k, "0"), 1, None, where, f"<inertia {k}>")[0] for k in keys)
    I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    R = rpy_to_matrix(rpy)
    I = R @ I @ R.T  # into link-frame axes
    if not (math.isfinite(mass) and mass >= 0):
        raise ModelError(f"{where}: mass must be finite and > 0, got {mass!r}", element=link)
    return Inertial.from_matrix(mass, xyz, I)  # validated after fixed links are fused (a frame link may be massless)


def _mesh_geom(shape: ET.Element, ctx: "_Ctx", where: str, link: str, **kw) -> Geom:
    fname = shape.get("filename", "")
    found = resolve_uri(fname, ctx.path, ctx.package_path)
    if found is None:
        hint = " (give its package folder with --package-path or ROS_PACKAGE_PATH)" if fname.startswith("package://") else ""
        raise ModelError(f"{where}: mesh file {fname!r} not found{hint}", element=link)
    scale = _floats(shape.get("scale"), 3, (1.0, 1.0, 1.0), where, "<mesh scale>")
    return Geom(shape=GeomShape.MESH, size=(), mesh=str(found), scale=scale, points=mesh_points(found, scale), **kw)  # type: ignore[arg-type]


def _geoms(link_el: ET.Element, link: str, ctx: "_Ctx") -> tuple[Geom, ...]:
    out = []
    for tag in ("visual", "collision"):
        for k, el in enumerate(link_el.findall(tag)):
            where = f"link {link!r} {tag}"
            xyz, rpy = _origin(el.find("origin"), where)
            quat = tuple(matrix_to_quat(rpy_to_matrix(rpy)))
            g = el.find("geometry")
            if g is None or len(g) == 0:
                raise ModelError(f"{where}: <geometry> is missing", element=link)
            shape = g[0]
            kw = dict(pos=xyz, quat=quat, name=f"{link}_{tag[0]}{k}", collision=tag == "collision")
            if shape.tag == "mesh":
                out.append(_mesh_geom(shape, ctx, where, link, **kw))
            elif shape.tag == "box":
                sx, sy, sz = _floats(shape.get("size"), 3, None, where, "<box size=...>")
                out.append(Geom(shape=GeomShape.BOX, size=(sx / 2, sy / 2, sz / 2), **kw))  # type: ignore[arg-type]
            elif shape.tag == "sphere":
                out.append(Geom(shape=GeomShape.SPHERE, size=_floats(shape.get("radius"), 1, None, where, "<sphere radius=...>"), **kw))  # type: ignore[arg-type]
            elif shape.tag in ("cylinder", "capsule"):
                r = _floats(shape.get("radius"), 1, None, where, f"<{shape.tag} radius=...>")[0]
                length = _floats(shape.get("length"), 1, None, where, f"<{shape.tag} length=...>")[0]
                kind = GeomShape.CYLINDER if shape.tag == "cylinder" else GeomShape.CAPSULE
                out.append(Geom(shape=kind, size=(r, length / 2), **kw))  # type: ignore[arg-type]
            else:
                raise ModelError(f"{where}: unknown geometry <{shape.tag}>", element=link)
    return tuple(out)


def _limit_value(lim: ET.Element | None, key: str, where: str, ctx: "_Ctx", jname: str) -> float | None:
    """A joint's effort or velocity limit; ``None`` (unknown, with a warning) when missing or 0."""
    text = lim.get(key) if lim is not None else None
    if text is None or float(_floats(text, 1, None, where, f"<limit {key}>")[0]) == 0.0:
        ctx.unknown[key].append(jname)
        return None
    val = _floats(text, 1, None, where, f"<limit {key}>")[0]
    if val < 0:
        raise ModelError(f"{where}: {key}_limit must be finite and > 0, got {val!r}", element=jname)
    ctx.sources[key][jname] = f"URDF <limit {key}>"
    return val


def _joint(el: ET.Element, ctx: "_Ctx") -> Joint:
    name = el.get("name") or ""
    where = f"joint {name!r}"
    jtype = el.get("type", "")
    parent, child = el.find("parent"), el.find("child")
    if parent is None or child is None:
        raise ModelError(f"{where}: needs <parent> and <child>", element=name)
    xyz, rpy = _origin(el.find("origin"), where)
    kw: dict = dict(name=name, parent=parent.get("link", ""), child=child.get("link", ""), origin_xyz=xyz, origin_rpy=rpy)
    if jtype == "fixed":
        return Joint(type=JointType.FIXED, axis=None, actuated=False, **kw)
    if jtype not in ("revolute", "continuous", "prismatic"):
        raise ModelError(f"{where}: joint type {jtype!r} is not supported (revolute, continuous, prismatic, fixed)", element=name)
    axis_el = el.find("axis")
    axis = (1.0, 0.0, 0.0) if axis_el is None else _floats(axis_el.get("xyz"), 3, None, where, "<axis xyz=...>")  # URDF's default axis
    lim = el.find("limit")
    lower, upper = -math.inf, math.inf
    if jtype != "continuous" and lim is not None and (lim.get("lower") is not None or lim.get("upper") is not None):
        lower = _floats(lim.get("lower"), 1, (0.0,), where, "<limit lower>")[0]
        upper = _floats(lim.get("upper"), 1, (0.0,), where, "<limit upper>")[0]
    elif jtype != "continuous":
        ctx.unlimited.append(name)
    effort = _limit_value(lim, "effort", where, ctx, name)
    velocity = _limit_value(lim, "velocity", where, ctx, name)
    dyn = el.find("dynamics")
    damping = _floats(dyn.get("damping") if dyn is not None else None, 1, (0.0,), where, "<dynamics damping>")[0]
    friction = _floats(dyn.get("friction") if dyn is not None else None, 1, (0.0,), where, "<dynamics friction>")[0]
    jt = JointType.PRISMATIC if jtype == "prismatic" else JointType.REVOLUTE
    return Joint(type=jt, axis=axis, lower=lower, upper=upper, effort_limit=effort, velocity_limit=velocity, damping=damping, friction=friction, **kw)  # type: ignore[arg-type]


@dataclass
class _Ctx:
    path: Path
    package_path: Sequence[str | Path]
    problems: Problems
    unknown: dict[str, list[str]] = field(default_factory=lambda: {"effort": [], "velocity": []})
    sources: dict[str, dict[str, str]] = field(default_factory=lambda: {"effort": {}, "velocity": {}})
    inertia: InertiaBounds = InertiaBounds()
    unlimited: list[str] = field(default_factory=list)


def read_urdf(path: Path, package_path: Sequence[str | Path] = (), inertia: InertiaBounds = InertiaBounds()) -> RawRobot:
    """Parse ``path`` into a :class:`RawRobot` (see the module rules); every problem is reported at once.

    Args:
        path: the URDF file.
        package_path: folders searched first for ``package://`` meshes.
        inertia: MuJoCo's inertia fixes a mapping file asked for (:mod:`.inertia_bounds`).
    """
    try:
        root_el = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"{path.name}: not valid XML ({exc})", element=str(path)) from None
    if root_el.tag != "robot":
        raise ModelError(f"{path.name}: the root element is <{root_el.tag}>, expected <robot>", element=str(path))
    ctx = _Ctx(path=path, package_path=package_path, problems=Problems(path.name), inertia=inertia)
    names = [el.get("name", "") for el in root_el.findall("link")]
    check_link_count(len(names), path)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        ctx.problems.add(f"duplicate link name(s): {dup}", dup[0])
    link_els = {el.get("name", ""): el for el in root_el.findall("link")}
    joints: list[Joint] = []
    for el in root_el.findall("joint"):
        with ctx.problems.collect():
            joints.append(_joint(el, ctx))
    jnames = [j.name for j in joints]
    dupj = sorted({n for n in jnames if jnames.count(n) > 1})
    if dupj:
        ctx.problems.add(f"duplicate joint name(s): {dupj}", dupj[0])
    parents: dict[str, Joint] = {}
    for j in joints:
        for end in (j.parent, j.child):
            if end not in link_els:
                ctx.problems.add(f"joint {j.name!r}: link {end!r} does not exist", j.name)
        if j.child in parents:
            ctx.problems.add(f"joint {j.name!r}: link {j.child!r} already has parent joint {parents[j.child].name!r} (a cycle or a second parent)", j.name)
        parents[j.child] = j
    links: list[Link] = []
    for n, el in link_els.items():
        inertial, geoms = _ZERO, ()
        with ctx.problems.collect():
            inertial = _inertial(el.find("inertial"), n) if el.find("inertial") is not None else _ZERO
        with ctx.problems.collect():
            geoms = _geoms(el, n, ctx)
        links.append(Link(name=n, inertial=inertial, geoms=geoms))
    ctx.problems.raise_all()
    embedded = root_el.find("bipedlab")
    roots = [n for n in link_els if n not in parents]
    if len(roots) != 1:
        raise ModelError(f"{path.name}: expected one root link, found {roots or 'none (a cycle)'}", element=str(path))
    raw = _assemble(root_el.get("name", path.stem), roots[0], links, joints, ctx)
    _warn_unknown(raw, ctx)
    if embedded is not None and (embedded.text or "").strip():
        raw.mapping = read_embedded(embedded.text or "", path.name)
    return with_rotor_params(raw, path)  # rotor inertia, which a URDF cannot hold, from the SRDF beside it


_ZERO = Inertial(mass=0.0, com=(0.0, 0.0, 0.0), inertia=(0.0,) * 6)
_PLANAR_AXES = ((JointType.PRISMATIC, (1.0, 0.0, 0.0)), (JointType.PRISMATIC, (0.0, 0.0, 1.0)), (JointType.REVOLUTE, (0.0, 1.0, 0.0)))


def _planar_root(root: str, children: dict, massive: set) -> tuple[list[Joint], str] | None:
    """The three root joints (x, z, pitch) and the first massive link, if the URDF starts so."""
    chain, link = [], root
    for jtype, axis in _PLANAR_AXES:
        kids = children.get(link, [])
        if link in massive or len(kids) != 1:
            return None
        j = kids[0]
        if j.type is not jtype or not np.allclose(j.axis, axis) or any(j.origin_xyz) or any(j.origin_rpy):
            return None
        chain.append(j)
        link = j.child
    return (chain, link) if link in massive else None


def _assemble(name: str, root: str, links: list[Link], joints: list[Joint], ctx: _Ctx) -> RawRobot:
    """Root type, a massless dummy root dropped, fixed links fused into frames, masses checked."""
    massive = {link.name for link in links if link.inertial.mass > 0}
    children: dict[str, list[Joint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    root_type, extra_frames = RootType.FLOATING, []
    planar = _planar_root(root, children, massive)
    if planar is not None:  # world -x-> -z-> -pitch-> torso: a sagittal robot (bipedlab's own planar export)
        dropped, new_root = planar
        joints = [j for j in joints if j not in dropped]
        links = [link for link in links if link.name not in {root, *(j.child for j in dropped[:-1])}]
        root, root_type = new_root, RootType.PLANAR
    elif root not in massive:
        kids = children.get(root, [])
        if len(kids) == 1 and kids[0].type is JointType.FIXED and kids[0].child in massive:  # base_link -fixed-> pelvis
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = rpy_to_matrix(kids[0].origin_rpy), kids[0].origin_xyz
            Ti = np.linalg.inv(T)
            extra_frames.append(Frame(name=root, link=kids[0].child, pos=tuple(Ti[:3, 3]), rpy=tuple(matrix_to_rpy(Ti[:3, :3]))))  # type: ignore[arg-type]
            joints = [j for j in joints if j is not kids[0]]
            links = [link for link in links if link.name != root]
            root = kids[0].child
    raw = RawRobot(name=name, root=root_type, root_link=root, links=links, joints=joints, frames=extra_frames)
    fused = fuse_fixed(raw)
    moved_by = {j.child: j.name for j in raw.joints}
    changed = []
    for k, link in enumerate(raw.links):
        with ctx.problems.collect():
            fixed = ctx.inertia.apply(link.inertial)
            if fixed is not link.inertial:
                changed.append(link.name)
                link = Link(name=link.name, inertial=fixed, geoms=link.geoms)
            if link.inertial.mass <= 0:
                what = f"moves on joint {moved_by[link.name]!r}" if link.name in moved_by else "is the root link"
                raise ModelError(f"link {link.name!r}: mass must be finite and > 0, got 0 (missing inertia?); it {what}", element=link.name)
            raw.links[k] = Link(name=link.name, inertial=link.inertial.validated(link.name), geoms=link.geoms)
    ctx.problems.raise_all()
    if fused:
        raw.notes["fused"] = f"links on fixed joints made frames of their parent (mass added to it): {name_list(fused)}"
    if changed:
        i = ctx.inertia
        raw.warnings.append(f"inertia changed as the mapping asked (bound_mass = {i.mass:g} kg, bound_inertia = {i.inertia:g} kg m^2, balance_inertia = {str(i.balance).lower()}) for {len(changed)} link(s): {name_list(changed)}")
    return raw


def _warn_unknown(raw: RawRobot, ctx: _Ctx) -> None:
    raw.limit_sources = {k: dict(v) for k, v in ctx.sources.items()}
    if ctx.unlimited:
        raw.warnings.append(f"no position limits in the file for: {name_list(ctx.unlimited)}")
