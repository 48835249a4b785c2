"""MJCF -> :class:`RawRobot`, read from MuJoCo's compiled model.

MuJoCo compiles the file first (includes, defaults, meshes, inertias inferred
from geoms), so its error messages, which name the element, are passed on.
Then: one joint per body (a free joint allowed on the root body only, or the
sagittal root slide x / slide z / hinge y); bodies without a joint are fixed
links, fused into their parent as frames where they are leaves or massless (see
:mod:`.fuse`); sites become frames; force sensors on sites mark force/torque
sensors; the site of a gyro or accelerometer is the IMU. A joint placed away from
its body's origin (``<joint pos=...>``) is handled by moving the link frame to the
joint. Geoms keep their meshes (vertices for the robot's size and the soles).

Limits: a joint without ``range`` is unlimited. The effort limit is, in order, the
joint's ``actuatorfrcrange``, the actuator's ``forcerange`` times its gear, a
motor's ``ctrlrange`` times gain and gear, or for a position servo without a force
range the largest force its ``kp`` can make inside ``ctrlrange`` and the joint
range; otherwise it is unknown (``None``). MJCF has no velocity limits: they are
unknown. Each gap is listed in the warnings.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from bipedlab.exceptions import ModelError, name_list
from bipedlab.models.importers.embedded import TEXT_NAME, read_embedded
from bipedlab.models.importers.fuse import fuse_fixed
from bipedlab.models.importers.meshes import hull_points
from bipedlab.models.importers.problems import Problems
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.importers.size_bounds import check_link_count
from bipedlab.models.mjcf import STIFF_LIMIT_TIMECONST_S
from bipedlab.models.spec import Frame, Geom, GeomShape, Inertial, Joint, JointType, Link, RootType
from bipedlab.models.transforms import matrix_to_quat, matrix_to_rpy, quat_to_matrix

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


def _effort(m: mujoco.MjModel, jid: int) -> tuple[bool, float | None, str]:
    """Whether an actuator drives joint ``jid``, its effort limit [N m or N] (None: unknown) and where that comes from."""
    acts = [a for a in range(m.nu) if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_trnid[a, 0] == jid]
    if m.jnt_actfrclimited[jid]:
        return bool(acts), float(np.max(np.abs(m.jnt_actfrcrange[jid]))), "MJCF joint actuatorfrcrange"
    if not acts:
        return False, None, ""
    a = acts[0]
    gear = abs(float(m.actuator_gear[a, 0]))
    if m.actuator_forcelimited[a]:
        return True, gear * float(np.max(np.abs(m.actuator_forcerange[a]))), "MJCF actuator forcerange x gear"
    if not m.actuator_ctrllimited[a] or m.actuator_gaintype[a] != mujoco.mjtGain.mjGAIN_FIXED:
        return True, None, ""
    lo, hi = (float(x) for x in m.actuator_ctrlrange[a])
    gain = abs(float(m.actuator_gainprm[a, 0]))
    if m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE:  # a motor: force = gain * ctrl
        return True, gear * gain * max(abs(lo), abs(hi)), "MJCF motor ctrlrange x gain x gear"
    kp = -float(m.actuator_biasprm[a, 1])
    if m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE and kp > 0 and m.jnt_limited[jid] and abs(kp - gain) < 1e-12 * max(kp, 1.0):
        qlo, qhi = (float(x) for x in m.jnt_range[jid])  # a position servo: force = kp (ctrl - q)
        return True, gear * kp * max(abs(hi - qlo), abs(qhi - lo)), "MJCF position servo kp x (ctrlrange - range) x gear"
    return True, None, ""


def read_mjcf(path: Path) -> RawRobot:
    """Compile ``path`` with MuJoCo and read it into a :class:`RawRobot`; every problem is reported at once."""
    m = _compile(path)
    check_link_count(m.nbody - 1, path)  # the world body is not a link
    problems = Problems(path.name)
    tops = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    static = [b for b in tops if not any(m.jnt_bodyid[j] in _subtree(m, b) for j in range(m.njnt))]
    if len(tops) - len(static) == 1:  # bodies welded to the world beside the robot are scenery
        tops = [b for b in tops if b not in static]
    if len(tops) != 1:
        raise ModelError(f"{path.name}: expected one robot body under <worldbody>, found {[_body_name(m, b) for b in tops] or 'none'}", element=str(path))
    root_b = tops[0]
    robot = _subtree(m, root_b)
    shift = {b: np.zeros(3) for b in range(m.nbody)}  # link-frame origin in the body frame
    raw = RawRobot(name=m.names[: m.names.find(b"\0")].decode() or path.stem, root=RootType.FIXED, root_link=_body_name(m, root_b), nominal_pose=_nominal_pose(m))
    raw.base_rpy = _key_base_rpy(m, root_b)
    for b in sorted(robot):
        name = _body_name(m, b)
        jids = [j for j in range(m.njnt) if m.jnt_bodyid[j] == b]
        jtypes = [int(m.jnt_type[j]) for j in jids]
        with problems.collect():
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
        if m.sensor_objtype[s] != mujoco.mjtObj.mjOBJ_SITE or m.site_bodyid[int(m.sensor_objid[s])] not in robot:
            continue
        site = m.site(int(m.sensor_objid[s])).name
        if m.sensor_type[s] == mujoco.mjtSensor.mjSENS_FORCE:
            raw.ft_sites.add(site)
        elif m.sensor_type[s] in (mujoco.mjtSensor.mjSENS_GYRO, mujoco.mjtSensor.mjSENS_ACCELEROMETER) and raw.imu is None:
            raw.imu = site
    problems.raise_all()
    fused = fuse_fixed(raw)
    for k, link in enumerate(raw.links):
        with problems.collect():
            raw.links[k] = Link(name=link.name, inertial=link.inertial.validated(link.name), geoms=link.geoms)
    problems.raise_all()
    if fused:
        raw.notes["fused"] = f"bodies without a joint made frames of their parent (mass added to it): {name_list(fused)}"
    _warn_limits(m, raw)
    _limit_sources(m, raw)
    k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, TEXT_NAME)
    if k >= 0:
        adr, size = int(m.text_adr[k]), int(m.text_size[k])
        raw.mapping = read_embedded(m.text_data[adr : adr + size].decode().rstrip("\0"), path.name)
    return raw


def _limit_sources(m: mujoco.MjModel, raw: RawRobot) -> None:
    """Where each moving joint's effort limit comes from (MJCF has no velocity limits)."""
    for j in range(m.njnt):
        name = m.joint(j).name or f"joint{j}"
        if int(m.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            source = _effort(m, j)[2]
            if source:
                raw.limit_sources["effort"][name] = source


def _warn_limits(m: mujoco.MjModel, raw: RawRobot) -> None:
    unlimited = [j.name for j in raw.joints if j.moving and not j.limited]
    if unlimited:
        raw.warnings.append(f"no position limits (range) in the file for: {name_list(unlimited)}")


def _subtree(m: mujoco.MjModel, b: int) -> set[int]:
    """Body ``b`` and every body below it."""
    out = {b}
    for c in range(b + 1, m.nbody):
        if m.body_parentid[c] in out:
            out.add(c)
    return out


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
    lo, hi = (float(x) for x in m.jnt_range[jid]) if m.jnt_limited[jid] else (-math.inf, math.inf)
    actuated, effort, _ = _effort(m, jid)
    dof = int(m.jnt_dofadr[jid])
    jt = JointType.REVOLUTE if m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_HINGE else JointType.PRISMATIC
    return Joint(
        name=jname, type=jt, axis=tuple(m.jnt_axis[jid]), lower=lo, upper=hi, effort_limit=effort, velocity_limit=None, actuated=actuated,
        damping=float(m.dof_damping[dof]), armature=float(m.dof_armature[dof]), friction=float(m.dof_frictionloss[dof]),
        limit_stiff=bool(0.0 < m.jnt_solref[jid, 0] <= STIFF_LIMIT_TIMECONST_S), **kw,  # type: ignore[arg-type]
    )


_POSE_KEYS = ("nominal", "stand", "standing", "home")  # keyframe names read as the standing pose, in order


def _pose_key(m: mujoco.MjModel) -> int:
    names = {m.key(k).name.lower(): k for k in range(m.nkey)}
    return next((names[n] for n in _POSE_KEYS if n in names), -1)


def _key_base_rpy(m: mujoco.MjModel, root_b: int) -> tuple[float, float, float] | None:
    """The root's attitude (roll, pitch, yaw) [rad] in the standing keyframe, if the root is free."""
    k = _pose_key(m)
    free = [j for j in range(m.njnt) if m.jnt_bodyid[j] == root_b and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if k < 0 or not free:
        return None
    a = int(m.jnt_qposadr[free[0]])
    return tuple(float(x) for x in matrix_to_rpy(quat_to_matrix(m.key_qpos[k, a + 3 : a + 7])))  # type: ignore[return-value]


def _nominal_pose(m: mujoco.MjModel) -> dict[str, float]:
    """Joint angles [rad] of the standing keyframe (``nominal``, which bipedlab's exports write, else
    ``stand``, ``standing`` or ``home``), else none (all zero)."""
    k = _pose_key(m)
    if k < 0:
        return {}
    out = {}
    for j in range(m.njnt):
        if int(m.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)) and m.joint(j).name:
            out[m.joint(j).name] = float(m.key_qpos[k, m.jnt_qposadr[j]])
    return out


COLLISION_GROUP = 3  # MuJoCo Menagerie's group of collision geoms


def _collides(m: mujoco.MjModel, g: int) -> bool:
    """Collision geometry: contype/conaffinity or an explicit <pair>; in a file where nothing collides
    (pairs and floor left to a scene file), the geoms of the collision group."""
    paired = set(m.pair_geom1.tolist()) | set(m.pair_geom2.tolist())
    if np.any(m.geom_contype) or np.any(m.geom_conaffinity) or paired:
        return bool(m.geom_contype[g] or m.geom_conaffinity[g] or g in paired)
    return bool(m.geom_group[g] == COLLISION_GROUP)


def _geom(m: mujoco.MjModel, g: int, shift: np.ndarray, body: str) -> Geom | None:
    gtype = int(m.geom_type[g])
    kw = dict(
        rgba=tuple(float(x) for x in m.geom_rgba[g]), name=m.geom(g).name or f"{body}_g{g}",
        collision=_collides(m, g),
    )
    pos, quat = np.asarray(m.geom_pos[g]) - shift, np.asarray(m.geom_quat[g])
    if gtype == int(mujoco.mjtGeom.mjGEOM_MESH):
        k = int(m.geom_dataid[g])
        v = np.asarray(m.mesh_vert[m.mesh_vertadr[k] : m.mesh_vertadr[k] + m.mesh_vertnum[k]], dtype=float)
        # the file's frame: MuJoCo moved the vertices to the mesh's inertial frame (mesh_pos, mesh_quat)
        Rm, pm = quat_to_matrix(m.mesh_quat[k]), np.asarray(m.mesh_pos[k])
        Rg = quat_to_matrix(quat)
        pos_u, R_u = pos - Rg @ Rm.T @ pm, Rg @ Rm.T
        adr = int(m.mesh_pathadr[k])
        file = m.paths[adr : m.paths.find(b"\0", adr)].decode() if adr >= 0 else ""
        return Geom(
            shape=GeomShape.MESH, size=(), pos=tuple(pos_u), quat=tuple(matrix_to_quat(R_u)), mesh=str(Path(file).resolve()) if file else None,
            scale=tuple(float(x) for x in m.mesh_scale[k]), points=hull_points(v @ Rm.T + pm), **kw,  # type: ignore[arg-type]
        )
    shape = _SHAPES.get(gtype)
    if shape is None:  # planes, ellipsoids, height fields: not part of a robot's size
        return None
    size = tuple(float(x) for x in m.geom_size[g][: _SIZE_N[shape]])
    return Geom(shape=shape, size=size, pos=tuple(pos), quat=tuple(quat), **kw)  # type: ignore[arg-type]


def _link(m: mujoco.MjModel, b: int, shift: np.ndarray) -> Link:
    """The body's link, mass properties not yet validated (fixed bodies may be fused first)."""
    name = _body_name(m, b)
    R = quat_to_matrix(m.body_iquat[b])
    I = R @ np.diag(m.body_inertia[b]) @ R.T
    inert = Inertial.from_matrix(float(m.body_mass[b]), m.body_ipos[b] - shift, I)
    geoms = [_geom(m, g, shift, name) for g in range(m.ngeom) if m.geom_bodyid[g] == b]
    return Link(name=name, inertial=inert, geoms=tuple(g for g in geoms if g is not None))
