"""The DCM walk's 100 Hz truth log: what the controller commanded and the plant's truth, one row per log period.

The contact-derived columns (the true CoP and its margin in the soles' contact polygon, each sole's load and CoP) are
computed in the row from one read of MuJoCo's contacts; the model's lookups are made once. (Rows written into
preallocated column buffers instead of tuples of copies were measured no cheaper: a row's cost is in those columns'
library calls, about 200 us of its 250.)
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
    """The rows of one walk (:data:`COLUMNS`): one tuple of copies per row (MjData's arrays are views that change),
    stacked into columns once by :meth:`columns`.

    Args:
        plant: the plant. trunk: the trunk's body id. dof: per actuator, its joint's dof address (the servo's).
    """

    def __init__(self, plant: Plant, trunk: int, dof: np.ndarray) -> None:
        m = plant.model
        self.plant, self.trunk, self.dof = plant, trunk, np.asarray(dof, int)
        self.sole_geoms = sole_geoms(plant)
        self._side = np.full(m.ngeom, -1)  # geom id -> 0 (left sole), 1 (right sole), -1 (neither)
        for side, geoms in enumerate(self.sole_geoms):
            self._side[geoms] = side
        self._sites = list(plant.sole_sites)
        self._boxes = [_sole_boxes(m, geoms) for geoms in self.sole_geoms]
        self.rows: list[tuple] = []

    def row(self, data: mujoco.MjData, cmd, servo) -> None:
        """Log the plant's state in ``data``, the controller's command ``cmd`` and the joint servo ``servo`` now."""
        cop, margin, sole_force, sole_cop = self._contacts(data)
        sites, site_R = self._sites, data.site_xmat
        self.rows.append((float(data.time), data.subtree_com[1].copy(), data.xpos[self.trunk].copy(), data.xmat[self.trunk].copy(), cmd.com.copy(),
                          cmd.com_ref.copy(), cmd.dcm.copy(), cmd.dcm_ref.copy(), cmd.zmp_ref.copy(), cmd.zmp_des.copy(), cop, margin, cmd.phase.value,
                          cmd.step, cmd.support, data.qpos.copy(), data.qvel[self.dof], data.ctrl.copy(), servo.tau_cmd.copy(), data.site_xpos[sites],
                          np.array([math.atan2(site_R[i][3], site_R[i][0]) for i in sites]), sole_force, sole_cop, servo.current_ratio.copy()))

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
        if not self.rows:
            return {k: np.zeros(0) for k in COLUMNS}
        return {k: np.array(v) for k, v in zip(COLUMNS, zip(*self.rows))}
