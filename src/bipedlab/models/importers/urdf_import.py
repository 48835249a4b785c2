"""URDF -> :class:`RawRobot`.

Rules (stricter than the URDF format where a walking controller needs it):

* every link that moves needs an ``<inertial>`` with a positive mass; a link
  without one that hangs on a fixed joint is a *frame* (foot sole, sensor
  frame) and becomes a :class:`Frame` of its parent;
* revolute and prismatic joints need an ``<axis>`` and a ``<limit>``
  (``continuous`` joints get +-2 pi); ``floating`` and ``planar`` URDF joints
  are not supported;
* mesh geometry must exist on disk (it is not drawn: primitives only);
* the tree must have exactly one root and no cycles.

The URDF root attaches to the world with a free joint (floating base) unless
the mapping says otherwise.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.spec import Frame, Geom, GeomShape, Inertial, Joint, JointType, Link, RootType
from bipedlab.models.transforms import matrix_to_quat, rpy_to_matrix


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
    inert = Inertial.from_matrix(mass, xyz, I)
    return inert.validated(link)


def _geoms(link_el: ET.Element, link: str, base_dir: Path) -> tuple[Geom, ...]:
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
            if shape.tag == "mesh":
                fname = shape.get("filename", "")
                local = fname.split("://", 1)[-1]
                if not (base_dir / local).is_file() and not Path(local).is_file():
                    raise ModelError(f"{where}: mesh file {fname!r} not found", element=link)
                continue  # meshes are not drawn; the dynamics do not need them
            if tag == "collision":
                continue  # contact geometry comes from the sole rectangles of the mapping
            if shape.tag == "box":
                sx, sy, sz = _floats(shape.get("size"), 3, None, where, "<box size=...>")
                out.append(Geom(shape=GeomShape.BOX, size=(sx / 2, sy / 2, sz / 2), pos=xyz, quat=quat, name=f"{link}_v{k}"))  # type: ignore[arg-type]
            elif shape.tag == "sphere":
                out.append(Geom(shape=GeomShape.SPHERE, size=_floats(shape.get("radius"), 1, None, where, "<sphere radius=...>"), pos=xyz, quat=quat, name=f"{link}_v{k}"))  # type: ignore[arg-type]
            elif shape.tag == "cylinder":
                r = _floats(shape.get("radius"), 1, None, where, "<cylinder radius=...>")[0]
                length = _floats(shape.get("length"), 1, None, where, "<cylinder length=...>")[0]
                out.append(Geom(shape=GeomShape.CYLINDER, size=(r, length / 2), pos=xyz, quat=quat, name=f"{link}_v{k}"))  # type: ignore[arg-type]
            else:
                raise ModelError(f"{where}: unknown geometry <{shape.tag}>", element=link)
    return tuple(out)


def _joint(el: ET.Element) -> tuple[Joint, str]:
    name = el.get("name") or ""
    where = f"joint {name!r}"
    jtype = el.get("type", "")
    parent, child = el.find("parent"), el.find("child")
    if parent is None or child is None:
        raise ModelError(f"{where}: needs <parent> and <child>", element=name)
    xyz, rpy = _origin(el.find("origin"), where)
    kw: dict = dict(name=name, parent=parent.get("link", ""), child=child.get("link", ""), origin_xyz=xyz, origin_rpy=rpy)
    if jtype == "fixed":
        return Joint(type=JointType.FIXED, axis=None, actuated=False, **kw), jtype
    if jtype not in ("revolute", "continuous", "prismatic"):
        raise ModelError(f"{where}: joint type {jtype!r} is not supported (revolute, continuous, prismatic, fixed)", element=name)
    axis_el = el.find("axis")
    if axis_el is None:
        raise ModelError(f"{where}: a {jtype} joint needs an <axis>", element=name)
    axis = _floats(axis_el.get("xyz"), 3, None, where, "<axis xyz=...>")
    lim = el.find("limit")
    if jtype == "continuous":
        lower, upper = -2 * math.pi, 2 * math.pi
    elif lim is None or lim.get("lower") is None or lim.get("upper") is None:
        raise ModelError(f"{where}: a {jtype} joint needs <limit lower=... upper=...>", element=name)
    else:
        lower = _floats(lim.get("lower"), 1, None, where, "<limit lower>")[0]
        upper = _floats(lim.get("upper"), 1, None, where, "<limit upper>")[0]
    # URDF leaves effort/velocity optional; bipedlab needs them > 0 (validated in the spec)
    effort = _floats(lim.get("effort") if lim is not None else None, 1, (100.0,), where, "<limit effort>")[0]
    velocity = _floats(lim.get("velocity") if lim is not None else None, 1, (10.0,), where, "<limit velocity>")[0]
    dyn = el.find("dynamics")
    damping = _floats(dyn.get("damping") if dyn is not None else None, 1, (0.0,), where, "<dynamics damping>")[0]
    jt = JointType.PRISMATIC if jtype == "prismatic" else JointType.REVOLUTE
    return (
        Joint(type=jt, axis=axis, lower=lower, upper=upper, effort_limit=effort, velocity_limit=velocity, damping=damping, **kw),  # type: ignore[arg-type]
        jtype,
    )


def read_urdf(path: Path) -> RawRobot:
    """Parse ``path`` into a :class:`RawRobot` (see the module rules)."""
    try:
        root_el = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"{path.name}: not valid XML ({exc})", element=str(path)) from None
    if root_el.tag != "robot":
        raise ModelError(f"{path.name}: the root element is <{root_el.tag}>, expected <robot>", element=str(path))
    names = [el.get("name", "") for el in root_el.findall("link")]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ModelError(f"duplicate link name(s): {dup}", element=dup[0])
    link_els = {el.get("name", ""): el for el in root_el.findall("link")}
    joints = [_joint(el)[0] for el in root_el.findall("joint")]
    for j in joints:
        for end in (j.parent, j.child):
            if end not in link_els:
                raise ModelError(f"joint {j.name!r}: link {end!r} does not exist", element=j.name)
    parents: dict[str, Joint] = {}
    for j in joints:
        if j.child in parents:
            raise ModelError(f"joint {j.name!r}: link {j.child!r} already has parent joint {parents[j.child].name!r} (a cycle or a second parent)", element=j.name)
        parents[j.child] = j
    roots = [n for n in link_els if n not in parents]
    if len(roots) != 1:
        raise ModelError(f"{path.name}: expected one root link, found {roots or 'none (a cycle)'}", element=str(path))
    return _collapse(path, root_el.get("name", path.stem), roots[0], link_els, joints)


_PLANAR_AXES = ((JointType.PRISMATIC, (1.0, 0.0, 0.0)), (JointType.PRISMATIC, (0.0, 0.0, 1.0)), (JointType.REVOLUTE, (0.0, 1.0, 0.0)))


def _planar_root(root: str, children: dict, massive: set) -> tuple[list[Joint], str] | None:
    """The three root joints (x, z, pitch) and the first massive link, if the URDF starts so."""
    chain, link = [], root
    for k, (jtype, axis) in enumerate(_PLANAR_AXES):
        kids = children.get(link, [])
        if link in massive or len(kids) != 1:
            return None
        j = kids[0]
        if j.type is not jtype or not np.allclose(j.axis, axis) or any(j.origin_xyz) or any(j.origin_rpy):
            return None
        chain.append(j)
        link = j.child
    return (chain, link) if link in massive else None


def _collapse(path: Path, name: str, root: str, link_els: dict, joints: list[Joint]) -> RawRobot:
    """Turn massless fixed-joint links into frames; drop a massless dummy root."""
    base_dir = path.parent
    massive = {n for n, el in link_els.items() if el.find("inertial") is not None}
    children: dict[str, list[Joint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    root_type = RootType.FLOATING
    planar = _planar_root(root, children, massive)
    if planar is not None:  # world -x-> -z-> -pitch-> torso: a sagittal robot (bipedlab's own planar export)
        dropped, root = planar
        joints = [j for j in joints if j not in dropped]
        children = {}
        for j in joints:
            children.setdefault(j.parent, []).append(j)
        root_type = RootType.PLANAR
    elif root not in massive:  # e.g. base_link -> fixed -> pelvis
        kids = children.get(root, [])
        if len(kids) == 1 and kids[0].type is JointType.FIXED and kids[0].child in massive:
            joints = [j for j in joints if j is not kids[0]]
            children.pop(root)
            root = kids[0].child
        else:
            raise ModelError(f"link {root!r}: the root link has no <inertial> (missing inertia)", element=root)
    raw = RawRobot(name=name, root=root_type, root_link=root)
    frame_pose: dict[str, tuple[str, np.ndarray]] = {}

    def visit(link: str, T_to_massive: np.ndarray, massive_parent: str) -> None:
        for j in children.get(link, []):
            T = np.eye(4)
            T[:3, :3] = rpy_to_matrix(j.origin_rpy)
            T[:3, 3] = j.origin_xyz
            if j.child in massive:
                if link not in massive:
                    raise ModelError(f"link {link!r}: a moving chain continues below it but it has no <inertial> (missing inertia)", element=link)
                raw.joints.append(j)
                visit(j.child, np.eye(4), j.child)
            elif j.type is JointType.FIXED:
                Tf = T_to_massive @ T
                frame_pose[j.child] = (massive_parent, Tf)
                visit(j.child, Tf, massive_parent)
            else:
                raise ModelError(f"link {j.child!r}: moves on joint {j.name!r} but has no <inertial> (missing inertia)", element=j.child)

    visit(root, np.eye(4), root)
    from bipedlab.models.transforms import matrix_to_rpy

    for n in [root] + [j.child for j in raw.joints]:
        el = link_els[n]
        raw.links.append(Link(name=n, inertial=_inertial(el.find("inertial"), n), geoms=_geoms(el, n, base_dir)))
    for fname, (parent, T) in frame_pose.items():
        _geoms(link_els[fname], fname, base_dir)  # mesh existence check
        raw.frames.append(Frame(name=fname, link=parent, pos=tuple(T[:3, 3]), rpy=tuple(matrix_to_rpy(T[:3, :3]))))  # type: ignore[arg-type]
    return raw
