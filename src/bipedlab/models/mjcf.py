"""Export a :class:`~bipedlab.models.spec.RobotSpec` to MJCF (for MuJoCo).

Adds what the plant needs and URDF cannot say: a torque actuator per actuated
joint (``ctrlrange`` = effort limit, control in N m), joint encoders
(``jointpos``/``jointvel`` sensors named ``<joint>_pos``/``<joint>_vel``),
a 6-axis force/torque sensor per foot with ``ft_sensor`` (``<foot>_force``,
``<foot>_torque``, in the foot site frame, the force the sole's parent exerts
on the sole), an IMU (``imu_quat``, ``imu_gyro``, ``imu_acc``), contact geoms
on the soles (the only geoms that collide, with the floor only), a floor and a
light, the keyframe ``nominal``, and the mapping (feet, legs, trunk, IMU, pose, velocity
limits) as JSON in ``<custom><text name="bipedlab">``. Meshes keep their (absolute) file;
an unknown effort limit gives an unbounded motor, an unlimited joint no range.

The root: ``FLOATING`` -> a free joint named ``root``; ``PLANAR`` -> joints
``root_x``, ``root_z`` (slide) and ``root_pitch`` (hinge y) in the root body;
``FIXED`` -> the root body is welded to the world.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from dataclasses import dataclass

import numpy as np

from bipedlab.models.exports import limit_comments, mesh_path
from bipedlab.models.importers.embedded import TEXT_NAME, to_json
from bipedlab.models.spec import GeomShape, JointType, RobotSpec, RootType
from bipedlab.models.transforms import rpy_to_quat

STIFF_LIMIT_TIMECONST_S = 0.002  # solreflimit time constant of a stiff limit (Joint.limit_stiff); MuJoCo's default is 0.02


@dataclass(frozen=True, kw_only=True)
class MjcfOptions:
    """Scene options of the MJCF export.

    Attributes:
        timestep: simulation step [s].
        floor: add a ground plane.
        friction: sliding friction coefficient of the soles on the floor.
        integrator: MuJoCo integrator name.
        mesh_dir: the folder the file will be written to: mesh files are then written relative
            to it (a portable export); None keeps them as the spec holds them (absolute).
    """

    timestep: float = 0.001
    floor: bool = True
    friction: float = 1.0
    integrator: str = "implicitfast"
    mesh_dir: str | None = None


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


MUJOCO_MESHES = (".stl", ".obj", ".msh")
"""Mesh files MuJoCo decodes; a geom with another (a visual .dae) is left out of the MJCF, with a comment."""


def _geom_el(body: ET.Element, geom, name: str, friction: float, meshes: dict) -> None:
    attrs = {
        "name": name,
        "type": geom.shape.value,
        "pos": _vec(geom.pos),
        "quat": _vec(geom.quat),
        "rgba": _vec(geom.rgba),
    }
    if geom.shape is GeomShape.MESH:
        if geom.mesh is None:
            return
        if Path(geom.mesh).suffix.lower() not in MUJOCO_MESHES:  # e.g. Collada (.dae): MuJoCo cannot decode it
            body.append(ET.Comment(f" {name}: mesh {Path(geom.mesh).name} left out: MuJoCo reads {', '.join(MUJOCO_MESHES)} only "))
            return
        attrs["mesh"] = meshes.setdefault((geom.mesh, tuple(geom.scale)), f"mesh{len(meshes)}")
    else:
        attrs["size"] = _vec(geom.size)
    if geom.contact:
        attrs.update(contype="1", conaffinity="0", condim="3", friction=f"{_f(friction)} 0.005 0.0001", group="3")
    else:
        attrs.update(contype="0", conaffinity="0", group="1")
    ET.SubElement(body, "geom", attrs)


def _inertial_el(body: ET.Element, inertial) -> None:
    if inertial.mass == 0:  # a massless base welded to the world
        return
    ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
    ET.SubElement(
        body,
        "inertial",
        pos=_vec(inertial.com),
        mass=_f(inertial.mass),
        fullinertia=_vec([ixx, iyy, izz, ixy, ixz, iyz]),
    )


def _joint_el(body: ET.Element, j) -> None:
    attrs = {
        "name": j.name,
        "type": "hinge" if j.type is JointType.REVOLUTE else "slide",
        "axis": _vec(j.axis),
    }
    if j.limited:
        attrs.update(range=_vec([j.lower, j.upper]), limited="true")
    else:
        attrs["limited"] = "false"
    if j.damping:
        attrs["damping"] = _f(j.damping)
    if j.armature:
        attrs["armature"] = _f(j.armature)
    if j.friction:
        attrs["frictionloss"] = _f(j.friction)
    if j.limit_stiff:
        attrs.update(solreflimit=f"{STIFF_LIMIT_TIMECONST_S} 1", solimplimit="0.95 0.99 0.0005")
    ET.SubElement(body, "joint", attrs)


def _root_joints(body: ET.Element, spec: RobotSpec) -> None:
    if spec.root is RootType.FLOATING:
        ET.SubElement(body, "freejoint", name="root")
    elif spec.root is RootType.PLANAR:
        ET.SubElement(body, "joint", name="root_x", type="slide", axis="1 0 0", limited="false")
        ET.SubElement(body, "joint", name="root_z", type="slide", axis="0 0 1", limited="false")
        ET.SubElement(body, "joint", name="root_pitch", type="hinge", axis="0 1 0", limited="false")


def _build_tree(parent_el: ET.Element, spec: RobotSpec, opts: MjcfOptions, meshes: dict) -> None:
    children: dict[str, list] = {}
    for j in spec.ordered_joints():
        children.setdefault(j.parent, []).append(j)
    sites: dict[str, list] = {}
    for fr in spec.frames:
        sites.setdefault(fr.link, []).append((fr.name, fr.pos, rpy_to_quat(fr.rpy)))
    for ft in spec.feet:
        sites.setdefault(ft.link, []).append((ft.name, ft.pos, rpy_to_quat(ft.rpy)))

    def body_content(el: ET.Element, link_name: str) -> None:
        link = spec.link(link_name)
        _inertial_el(el, link.inertial)
        for k, g in enumerate(link.geoms):
            _geom_el(el, g, g.name or f"{link_name}_geom{k}", opts.friction, meshes)
        for name, pos, quat in sites.get(link_name, []):
            ET.SubElement(el, "site", name=name, pos=_vec(pos), quat=_vec(quat), size="0.01", rgba="1 0.3 0.3 0.6", group="4")
        for j in children.get(link_name, []):
            child = ET.SubElement(el, "body", name=j.child, pos=_vec(j.origin_xyz), quat=_vec(rpy_to_quat(j.origin_rpy)))
            if j.moving:
                _joint_el(child, j)
            body_content(child, j.child)

    root = ET.SubElement(parent_el, "body", name=spec.root_link)
    if spec.root is RootType.FLOATING:
        x, y, z, r, p, yw = spec.nominal_base
        root.set("pos", _vec([x, y, z]))
        root.set("quat", _vec(rpy_to_quat([r, p, yw])))
    _root_joints(root, spec)
    body_content(root, spec.root_link)


def nominal_qpos(spec: RobotSpec) -> np.ndarray:
    """MuJoCo ``qpos`` of the nominal pose (root first, joints in tree order)."""
    x, y, z, r, p, yw = spec.nominal_base
    if spec.root is RootType.FLOATING:
        root = [x, y, z, *rpy_to_quat([r, p, yw])]
    elif spec.root is RootType.PLANAR:
        root = [x, z, p]
    else:
        root = []
    q = spec.nominal_q()
    return np.array(root + [q[n] for n in spec.joint_names()])


def _sensors(mj: ET.Element, spec: RobotSpec) -> None:
    sens = ET.SubElement(mj, "sensor")
    for name in spec.joint_names():
        ET.SubElement(sens, "jointpos", name=f"{name}_pos", joint=name)
    for name in spec.joint_names():
        ET.SubElement(sens, "jointvel", name=f"{name}_vel", joint=name)
    for ft in spec.feet:
        if ft.ft_sensor:
            ET.SubElement(sens, "force", name=f"{ft.name}_force", site=ft.name)
            ET.SubElement(sens, "torque", name=f"{ft.name}_torque", site=ft.name)
    if spec.imu:
        ET.SubElement(sens, "framequat", name="imu_quat", objtype="site", objname=spec.imu)
        ET.SubElement(sens, "gyro", name="imu_gyro", site=spec.imu)
        ET.SubElement(sens, "accelerometer", name="imu_acc", site=spec.imu)


def to_mjcf(spec: RobotSpec, options: MjcfOptions | None = None) -> str:
    """The MJCF text of ``spec`` (a complete scene with floor unless disabled)."""
    opts = options or MjcfOptions()
    mj = ET.Element("mujoco", model=spec.name)
    ET.SubElement(mj, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    ET.SubElement(mj, "option", timestep=_f(opts.timestep), integrator=opts.integrator)
    vis = ET.SubElement(mj, "visual")
    ET.SubElement(vis, "global", offwidth="1280", offheight="720")
    ET.SubElement(vis, "headlight", ambient="0.4 0.4 0.4", diffuse="0.6 0.6 0.6")
    asset = ET.SubElement(mj, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", rgb1="0.25 0.3 0.35", rgb2="0.45 0.5 0.55", width="256", height="256", mark="edge", markrgb="0.6 0.6 0.6")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="8 8", reflectance="0.1")
    ET.SubElement(asset, "texture", name="sky", type="skybox", builtin="gradient", rgb1="0.75 0.82 0.9", rgb2="0.95 0.97 1", width="256", height="256")
    world = ET.SubElement(mj, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0.2 0.3 -1", directional="true", diffuse="0.6 0.6 0.6")
    if opts.floor:
        ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", material="grid", contype="0", conaffinity="1", condim="3", friction=f"{_f(opts.friction)} 0.005 0.0001")
    meshes: dict = {}
    _build_tree(world, spec, opts, meshes)
    for (file, scale), name in meshes.items():
        ET.SubElement(asset, "mesh", name=name, file=mesh_path(file, opts.mesh_dir), scale=_vec(scale))
    act = ET.SubElement(mj, "actuator")
    for comment in limit_comments(spec):
        act.append(ET.Comment(comment))
    for j in spec.moving_joints():
        if j.actuated:
            lim = {} if j.effort_limit is None else {"ctrlrange": _vec([-j.effort_limit, j.effort_limit])}  # unknown: unbounded
            ET.SubElement(act, "motor", name=j.name, joint=j.name, gear="1", **lim)
    _sensors(mj, spec)
    custom = ET.SubElement(mj, "custom")  # the mapping (feet, legs, trunk, pose, limits), read back on import
    ET.SubElement(custom, "text", name=TEXT_NAME, data=to_json(spec))
    kf = ET.SubElement(mj, "keyframe")
    ET.SubElement(kf, "key", name="nominal", qpos=_vec(nominal_qpos(spec)))
    ET.indent(mj)
    return ET.tostring(mj, encoding="unicode") + "\n"
