"""The DCM walk's 100 Hz truth log: what the controller commanded and the plant's truth, one row per log period.

Each row is written into preallocated column buffers (no per-row copies, tuples or stacking at the end); the
contact-derived columns (the true CoP and its margin in the soles' contact polygon, each sole's load and CoP) are
computed in the row from one read of MuJoCo's contacts. The model's lookups are made once.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from bipedlab.balance.cop import cop_from_point_forces
from bipedlab.balance.support import signed_distance, support_polygon
from bipedlab.exceptions import ConfigError
from bipedlab.sim.contacts import ContactForces, contact_forces
from bipedlab.sim.plant import Plant

COLUMNS = ("t", "com_true", "trunk_pos", "trunk_R", "com_est", "com_ref", "dcm", "dcm_ref", "zmp_ref", "zmp_des", "cop_true", "zmp_margin",
           "phase", "step", "support", "qpos", "joint_vel", "torque", "torque_cmd", "feet_true", "feet_yaw_true",
           "sole_force", "sole_cop", "current_ratio")
_COMMAND = ("com_est", "com_ref", "dcm", "dcm_ref", "zmp_ref", "zmp_des")  # the columns of DcmCommand's com, com_ref, ... zmp_des
_LISTED = ("phase", "step", "support")  # per row a Python scalar, stacked at the end (their dtype is numpy's choice)
_CORNERS = np.array([(1.0, 1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, -1.0), (1.0, -1.0, -1.0)])  # a box geom's sole corners / half sizes


def sole_geoms(plant: Plant) -> list[list[int]]:
    """Per sole (left, right), the geoms of the foot's body that collide."""
    m = plant.model
    out = []
    for side in ("left", "right"):
        f = next(f for f in plant.spec.feet if f.side == side)
        body = m.body(f.link).id
        out.append([g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_contype[g]])
    return out


def _sole_boxes(m: mujoco.MjModel, geoms: list[int]) -> list[tuple[int, np.ndarray]]:
    """The box geoms in ``geoms``, each with its bottom corners in its own frame (4, 3) [m] (the model's, looked up once)."""
    return [(g, _CORNERS * m.geom_size[g]) for g in geoms if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]


def _sole_corners(data: mujoco.MjData, boxes: list[tuple[int, np.ndarray]]) -> np.ndarray:
    """World positions of the bottom corners of the box geoms ``boxes`` (:func:`_sole_boxes`, 4 per box), shape (n, 3)."""
    if not boxes:
        return np.zeros((0, 3))
    xpos, xmat = data.geom_xpos, data.geom_xmat
    return np.concatenate([xpos[g] + local @ xmat[g].reshape(3, 3).T for g, local in boxes])


class TruthLog:
    """The rows of one walk (:data:`COLUMNS`), written in place; :meth:`columns` hands them out.

    Args:
        plant: the plant. trunk: the trunk's body id. dof: per actuator, its joint's dof address (the servo's).
        rows: how many rows to make room for at first (the buffers grow as needed).
    """

    def __init__(self, plant: Plant, trunk: int, dof: np.ndarray, *, rows: int = 1024) -> None:
        m = plant.model
        self.plant, self.trunk, self.dof = plant, trunk, np.asarray(dof, int)
        self.sole_geoms = sole_geoms(plant)
        self._side = np.full(m.ngeom, -1)  # geom id -> 0 (left sole), 1 (right sole), -1 (neither)
        for side, geoms in enumerate(self.sole_geoms):
            self._side[geoms] = side
        self._sites = list(plant.sole_sites)
        self._boxes = [_sole_boxes(m, geoms) for geoms in self.sole_geoms]
        self._cap, self.n = max(int(rows), 1), 0
        self._buf: dict[str, np.ndarray] = {}
        self._lists: dict[str, list] = {k: [] for k in _LISTED}
        self._shapes = {"t": (), "com_true": (3,), "trunk_pos": (3,), "trunk_R": (9,), "cop_true": (2,), "zmp_margin": (), "qpos": (m.nq,),
                        "joint_vel": (len(self.dof),), "torque": (m.nu,), "torque_cmd": (m.nu,), "feet_true": (len(self._sites), 3),
                        "feet_yaw_true": (len(self._sites),), "sole_force": (2, 3), "sole_cop": (2, 3), "current_ratio": (m.nu,)}

    def _allocate(self, cmd) -> None:
        """The buffers, at the first row (the command's arrays give their own shapes)."""
        shapes = dict(self._shapes)
        for k, x in zip(_COMMAND, (cmd.com, cmd.com_ref, cmd.dcm, cmd.dcm_ref, cmd.zmp_ref, cmd.zmp_des)):
            shapes[k] = np.shape(x)
        self._buf = {k: np.empty((self._cap,) + shapes[k]) for k in COLUMNS if k not in _LISTED}

    def _grow(self) -> None:
        self._cap *= 2
        for k, b in self._buf.items():
            grown = np.empty((self._cap,) + b.shape[1:])
            grown[: len(b)] = b
            self._buf[k] = grown

    def row(self, data: mujoco.MjData, cmd, servo) -> None:
        """Log the plant's state in ``data``, the controller's command ``cmd`` and the joint servo's ``servo`` now."""
        if not self._buf:
            self._allocate(cmd)
        elif self.n == self._cap:
            self._grow()
        i, b = self.n, self._buf
        cop, margin, sole_force, sole_cop = self._contacts(data)
        b["t"][i] = data.time
        b["com_true"][i] = data.subtree_com[1]
        b["trunk_pos"][i] = data.xpos[self.trunk]
        b["trunk_R"][i] = data.xmat[self.trunk]
        b["com_est"][i], b["com_ref"][i], b["dcm"][i] = cmd.com, cmd.com_ref, cmd.dcm
        b["dcm_ref"][i], b["zmp_ref"][i], b["zmp_des"][i] = cmd.dcm_ref, cmd.zmp_ref, cmd.zmp_des
        b["cop_true"][i], b["zmp_margin"][i] = cop, margin
        lists = self._lists
        lists["phase"].append(cmd.phase.value)
        lists["step"].append(cmd.step)
        lists["support"].append(cmd.support)
        b["qpos"][i] = data.qpos
        np.take(data.qvel, self.dof, out=b["joint_vel"][i])
        b["torque"][i] = data.ctrl
        b["torque_cmd"][i] = servo.tau_cmd
        sites, site_R, yaw = self._sites, data.site_xmat, b["feet_yaw_true"][i]
        b["feet_true"][i] = data.site_xpos[sites]
        for k, s in enumerate(sites):
            yaw[k] = math.atan2(site_R[s][3], site_R[s][0])
        b["sole_force"][i], b["sole_cop"][i] = sole_force, sole_cop
        b["current_ratio"][i] = servo.current_ratio
        self.n = i + 1

    def _contacts(self, data: mujoco.MjData) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
        """(the true CoP (2,), its signed distance to the contact polygon of the soles touching the floor [m], per sole its
        load (2, 3) and CoP (2, 3)); NaN where undefined (in flight, an unloaded sole)."""
        corners = []
        for boxes in self._boxes:  # the soles touching the floor span the support polygon
            pts = _sole_corners(data, boxes)
            if len(pts) and pts[:, 2].min() < 2e-3:
                corners.append(pts[:, :2])
        contacts = contact_forces(self.plant, data)  # read once: the CoP and both soles' loads
        try:
            cop = contacts.cop()[:2]
        except ConfigError:  # no contact pushes on the robot (in flight)
            cop = np.full(2, np.nan)
        sole_force, sole_cop = self.sole_loads(contacts)
        margin = float(signed_distance(support_polygon(np.concatenate(corners)), cop)) if corners and np.all(np.isfinite(cop)) else math.nan
        return cop, margin, sole_force, sole_cop

    def sole_loads(self, contacts: ContactForces) -> tuple[np.ndarray, np.ndarray]:
        """Per sole (left, right): the ground's total force on it [N] and the CoP of its contacts [m] (NaN when unloaded)."""
        force, cop = np.zeros((2, 3)), np.full((2, 3), np.nan)
        side = self._side[contacts.geom_ids]
        for k in (0, 1):
            sel = side == k
            if not sel.any():
                continue
            force[k] = contacts.forces[sel].sum(axis=0)
            try:
                cop[k] = cop_from_point_forces(contacts.points[sel], contacts.forces[sel])
            except ConfigError:  # (nearly) unloaded: no CoP
                pass
        return force, cop

    def columns(self) -> dict[str, np.ndarray]:
        """The log, name -> array (time along axis 0), in :data:`COLUMNS` order; zero-length arrays without a row."""
        if not self.n:
            return {k: np.zeros(0) for k in COLUMNS}
        return {k: np.array(self._lists[k]) if k in self._lists else self._buf[k][: self.n].copy() for k in COLUMNS}
