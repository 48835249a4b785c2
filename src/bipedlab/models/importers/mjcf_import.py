"""MJCF -> :class:`RawRobot`, read from MuJoCo's compiled model.

MuJoCo compiles the file first (includes, defaults, meshes, inertias inferred
from geoms), so its error messages, which name the element, are passed on.
Then: one joint per body (a free joint allowed on the root body only, or the
sagittal root slide x / slide z / hinge y), hinge and slide joints with a range, sites become frames, force sensors on sites
mark force/torque sensors. A joint placed away from its body's origin
(``<joint pos=...>``) is handled by moving the link frame to the joint.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.mjcf import STIFF_LIMIT_TIMECONST_S
from bipedlab.models.spec import Frame, Geom, GeomShape, Inertial, Joint, JointType, Link, RootType
from bipedlab.models.transforms import matrix_to_rpy, quat_to_matrix

_SHAPES = {
    int(mujoco.mjtGeom.mjGEOM_BOX): GeomShape.BOX,
    int(mujoco.mjtGeom.mjGEOM_SPHERE): GeomShape.SPHERE,
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): GeomShape.CAPSULE,
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): GeomShape.CYLINDER,
}
_SIZE_N = {GeomShape.BOX: 3, GeomShape.SPHERE: 1, GeomShape.CAPSULE: 2, GeomShape.CYLINDER: 2}


def _compile(path: Path) -> mujoco.MjModel:
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        msg = " ".join(str(exc).split())
        raise ModelError(f"{path.name}: MuJoCo cannot compile it: {msg}", element=str(path)) from None


def _body_name(m: mujoco.MjModel, b: int) -> str:
    return m.body(b).name or f"body{b}"


def _effort(m: mujoco.MjModel, jid: int) -> tuple[bool, float]:
    for a in range(m.nu):
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_trnid[a, 0] == jid:
            gear = abs(float(m.actuator_gear[a, 0])) or 1.0
            if m.actuator_ctrllimited[a]:
                return True, gear * float(np.max(np.abs(m.actuator_ctrlrange[a])))
            if m.actuator_forcelimited[a]:
                return True, float(np.max(np.abs(m.actuator_forcerange[a])))
            return True, 100.0
    return False, 100.0


def read_mjcf(path: Path) -> RawRobot:
    """Compile ``path`` with MuJoCo and read it into a :class:`RawRobot`."""
    m = _compile(path)
    tops = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    if len(tops) != 1:
        raise ModelError(f"{path.name}: expected one robot body under <worldbody>, found {[_body_name(m, b) for b in tops] or 'none'}", element=str(path))
    root_b = tops[0]
    shift = {b: np.zeros(3) for b in range(m.nbody)}  # link-frame origin in the body frame
    raw = RawRobot(name=m.names[: m.names.find(b"\0")].decode() or path.stem, root=RootType.FIXED, root_link=_body_name(m, root_b), nominal_pose=_nominal_pose(m))
    for b in range(1, m.nbody):
        name = _body_name(m, b)
        jids = [j for j in range(m.njnt) if m.jnt_bodyid[j] == b]
        jtypes = [int(m.jnt_type[j]) for j in jids]
        if b == root_b:
            if jtypes == [int(mujoco.mjtJoint.mjJNT_FREE)]:
                raw.root = RootType.FLOATING
            elif _is_planar_root(m, jids):
                raw.root = RootType.PLANAR
            elif jtypes:
                raise ModelError(f"body {name!r}: the root body must have a free joint or none, it has {len(jtypes)} other joint(s)", element=name)
        else:
            if len(jids) > 1:
                raise ModelError(f"body {name!r}: has {len(jids)} joints; bipedlab needs one joint per body (split it into bodies)", element=name)
            if jids and jtypes[0] not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ModelError(f"joint {m.joint(jids[0]).name!r}: only hinge and slide joints are supported (free on the root)", element=name)
            if jids:
                shift[b] = np.array(m.jnt_pos[jids[0]])
            raw.joints.append(_joint(m, b, jids[0] if jids else None, shift))
        raw.links.append(_link(m, b, shift[b]))
        for s in range(m.nsite):
            if m.site_bodyid[s] == b:
                R = quat_to_matrix(m.site_quat[s])
                raw.frames.append(Frame(name=m.site(s).name or f"site{s}", link=name, pos=tuple(m.site_pos[s] - shift[b]), rpy=tuple(matrix_to_rpy(R))))  # type: ignore[arg-type]
    for s in range(m.nsensor):
        if m.sensor_type[s] == mujoco.mjtSensor.mjSENS_FORCE and m.sensor_objtype[s] == mujoco.mjtObj.mjOBJ_SITE:
            raw.ft_sites.add(m.site(int(m.sensor_objid[s])).name)
    return raw


def _is_planar_root(m: mujoco.MjModel, jids: list[int]) -> bool:
    """Slide x, slide z, hinge y at the body origin: the sagittal root of bipedlab's planar export."""
    want = ((mujoco.mjtJoint.mjJNT_SLIDE, (1, 0, 0)), (mujoco.mjtJoint.mjJNT_SLIDE, (0, 0, 1)), (mujoco.mjtJoint.mjJNT_HINGE, (0, 1, 0)))
    if len(jids) != 3:
        return False
    return all(m.jnt_type[j] == t and np.allclose(m.jnt_axis[j], a) and not np.any(m.jnt_pos[j]) for j, (t, a) in zip(jids, want))


def _joint(m: mujoco.MjModel, b: int, jid: int | None, shift: dict) -> Joint:
    name = _body_name(m, b)
    parent = int(m.body_parentid[b])
    Rb = quat_to_matrix(m.body_quat[b])
    origin = np.array(m.body_pos[b]) + Rb @ shift[b] - shift[parent]
    kw = dict(parent=_body_name(m, parent), child=name, origin_xyz=tuple(origin), origin_rpy=tuple(matrix_to_rpy(Rb)))
    if jid is None:
        return Joint(name=f"{name}_fixed", type=JointType.FIXED, axis=None, actuated=False, **kw)  # type: ignore[arg-type]
    jname = m.joint(jid).name or f"joint{jid}"
    if not m.jnt_limited[jid]:
        raise ModelError(f"joint {jname!r}: has no range; bipedlab needs joint limits (add range=\"lo hi\")", element=jname)
    lo, hi = (float(x) for x in m.jnt_range[jid])
    actuated, effort = _effort(m, jid)
    dof = int(m.jnt_dofadr[jid])
    jt = JointType.REVOLUTE if m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_HINGE else JointType.PRISMATIC
    return Joint(
        name=jname, type=jt, axis=tuple(m.jnt_axis[jid]), lower=lo, upper=hi, effort_limit=effort, actuated=actuated,
        damping=float(m.dof_damping[dof]), armature=float(m.dof_armature[dof]), friction=float(m.dof_frictionloss[dof]),
        limit_stiff=bool(0.0 < m.jnt_solref[jid, 0] <= STIFF_LIMIT_TIMECONST_S), **kw,  # type: ignore[arg-type]
    )


def _nominal_pose(m: mujoco.MjModel) -> dict[str, float]:
    """Joint angles [rad] of the keyframe named ``nominal`` (bipedlab's exports write one), else none."""
    k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "nominal")
    if k < 0:
        return {}
    out = {}
    for j in range(m.njnt):
        if int(m.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)) and m.joint(j).name:
            out[m.joint(j).name] = float(m.key_qpos[k, m.jnt_qposadr[j]])
    return out


def _link(m: mujoco.MjModel, b: int, shift: np.ndarray) -> Link:
    name = _body_name(m, b)
    R = quat_to_matrix(m.body_iquat[b])
    I = R @ np.diag(m.body_inertia[b]) @ R.T
    inert = Inertial.from_matrix(float(m.body_mass[b]), m.body_ipos[b] - shift, I)
    geoms = []
    for g in range(m.ngeom):
        shape = _SHAPES.get(int(m.geom_type[g]))
        if m.geom_bodyid[g] != b or shape is None:
            continue
        size = tuple(float(x) for x in m.geom_size[g][: _SIZE_N[shape]])
        rgba = tuple(float(x) for x in m.geom_rgba[g])
        geoms.append(Geom(shape=shape, size=size, pos=tuple(m.geom_pos[g] - shift), quat=tuple(m.geom_quat[g]), rgba=rgba, name=m.geom(g).name or f"{name}_g{g}"))  # type: ignore[arg-type]
    return Link(name=name, inertial=inert.validated(name), geoms=tuple(geoms))
