"""Mapping states between MuJoCo (the plant) and Pinocchio (the model).

Both are built from one spec but order and parameterize the root differently:

* floating root: MuJoCo ``qpos = [p, (w, x, y, z), joints]``,
  ``qvel = [v_world, omega_body, joints]``; Pinocchio
  ``q = [p, (x, y, z, w), joints]``, ``v = [v_body, omega_body, joints]``
  (``v_body = R^T v_world``);
* planar and fixed roots: same coordinates, possibly in another order.

:class:`StateMap` maps by joint name, never by position. It is meant for
logging, cross-checks and tests (e.g. true vs estimated state); controllers
receive sensor readings, not the plant's state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.models.spec import RootType
from bipedlab.models.transforms import quat_to_matrix
from bipedlab.sim.plant import Plant


@dataclass(frozen=True, eq=False)
class StateMap:
    """Index maps between a :class:`Plant` and a :class:`RobotModel` of one spec."""

    plant: Plant
    robot: RobotModel

    def __post_init__(self) -> None:
        names = [n for n in self.robot.joint_q_index]
        qi = np.array([self.plant.joint_qpos_index[n] for n in names], dtype=int)
        vi = np.array([self.plant.joint_dof_index[n] for n in names], dtype=int)
        object.__setattr__(self, "_names", names)
        object.__setattr__(self, "_mj_q", qi)
        object.__setattr__(self, "_mj_v", vi)
        object.__setattr__(self, "_pin_q", np.array([self.robot.joint_q_index[n] for n in names], dtype=int))
        object.__setattr__(self, "_pin_v", np.array([self.robot.joint_v_index[n] for n in names], dtype=int))
        object.__setattr__(self, "_floating", self.robot.spec.root is RootType.FLOATING)

    def velocity_transform(self, qpos: np.ndarray) -> np.ndarray:
        """Matrix T with ``v_pin = T @ qvel_mj`` at the plant configuration ``qpos``."""
        T = np.zeros((self.robot.model.nv, self.plant.model.nv))
        T[self._pin_v, self._mj_v] = 1.0
        if self._floating:
            R = quat_to_matrix(qpos[3:7])
            T[0:3, 0:3] = R.T
            T[3:6, 3:6] = np.eye(3)
        return T

    def q_from_mujoco(self, qpos: np.ndarray) -> np.ndarray:
        q = np.zeros(self.robot.model.nq)
        q[self._pin_q] = qpos[self._mj_q]
        if self._floating:
            q[0:3] = qpos[0:3]
            w, x, y, z = qpos[3:7]
            q[3:7] = (x, y, z, w)
        return q

    def v_from_mujoco(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        return self.velocity_transform(qpos) @ qvel

    def qpos_from_pinocchio(self, q: np.ndarray) -> np.ndarray:
        qpos = np.zeros(self.plant.model.nq)
        qpos[self._mj_q] = q[self._pin_q]
        if self._floating:
            qpos[0:3] = q[0:3]
            x, y, z, w = q[3:7]
            qpos[3:7] = (w, x, y, z)
        return qpos

    def qvel_from_pinocchio(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        qpos = self.qpos_from_pinocchio(q)
        return np.linalg.solve(self.velocity_transform(qpos), v)
