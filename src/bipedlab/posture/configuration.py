"""The controller's kinematic state: a Pinocchio model at the measured joint angles.

:class:`Configuration` holds a :class:`~bipedlab.dynamics.pinocchio_model.RobotModel`,
the joints the compensation may move (the columns of every task Jacobian) and
the kinematics at the last :meth:`Configuration.update` (like mink's/pink's
``Configuration``). Quantities relative to a reference frame (a stance foot)
depend on the joint angles only, so a floating robot needs no base estimate.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pinocchio as pin

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError, name_list

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Configuration:
    """Kinematics of ``model`` with ``joints`` as the task-space columns.

    Args:
        model: the controller's robot model.
        joints: names of the joints the tasks act on (Jacobian columns, in order).
        q: full Pinocchio configuration to start from; default the nominal pose.

    Raises:
        ConfigError: an unknown or repeated joint name.
    """

    def __init__(self, model: RobotModel, joints: Sequence[str], q: np.ndarray | None = None) -> None:
        names = tuple(joints)
        unknown = [j for j in names if j not in model.joint_v_index]
        if unknown or not names:
            raise ConfigError(
                f"unknown joint(s) {unknown or '(none given)'} for robot {model.spec.name!r}; "
                f"joints: {name_list(model.joint_v_index)}",
                field="joints",
            )
        if len(set(names)) != len(names):
            raise ConfigError(f"repeated joint names in {names}", field="joints")
        self.robot = model
        self.model = model.model
        self.data = model.data()
        self.joints = names
        self.q_index = np.array([model.joint_q_index[j] for j in names])
        self.v_index = np.array([model.joint_v_index[j] for j in names])
        # contiguous joints (the usual case: a robot's legs) index by slices, which is cheaper
        self.q_cols = _as_slice(self.q_index)
        self.v_cols = _as_slice(self.v_index)
        self.q = np.array(model.nominal_q() if q is None else q, dtype=float)
        self._com_jac = np.zeros((3, model.model.nv))
        self._fids: dict[str, int] = {}
        self._jacs: dict[int, np.ndarray] = {}
        self._poses: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._ix: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}
        self.update(self.q)

    @property
    def n(self) -> int:
        """Number of task-space joints (Jacobian columns)."""
        return len(self.joints)

    def update(self, q: np.ndarray) -> None:
        """Recompute kinematics, joint Jacobians and the CoM at the full configuration ``q``."""
        self.q = np.array(q, dtype=float)
        self.update_joints(self.q[self.q_cols])

    def update_joints(self, q_joints: np.ndarray) -> None:
        """Set the task-space joints to ``q_joints`` [rad] (others unchanged) and update."""
        self.q[self.q_cols] = q_joints
        # one pass gives the joint placements, the joint Jacobians (data.J), the CoM and its
        # Jacobian; frame placements are filled per frame on demand (placement, frame_jacobian)
        self._com_jac = pin.jacobianCenterOfMass(self.model, self.data, self.q, False)
        self._jacs.clear()
        self._poses.clear()

    def joint_positions(self) -> np.ndarray:
        """Angles of the task-space joints [rad], shape (n,)."""
        return self.q[self.q_index].copy()

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id (raises ModelError naming the frame when unknown)."""
        fid = self._fids.get(name)
        if fid is None:
            fid = self._fids[name] = self.robot.frame_id(name)
        return fid

    def placement(self, frame_id: int) -> tuple[np.ndarray, np.ndarray]:
        """World (rotation 3 x 3, translation [m]) of a frame at the last update."""
        pose = self._poses.get(frame_id)
        if pose is None:
            oMf = pin.updateFramePlacement(self.model, self.data, frame_id)
            pose = self._poses[frame_id] = (oMf.rotation, oMf.translation)
        return pose

    def frame_jacobian(self, frame_id: int) -> np.ndarray:
        """World-aligned 6 x nv Jacobian (linear rows first) of a frame's origin."""
        jac = self._jacs.get(frame_id)
        if jac is None:
            jac = self._jacs[frame_id] = pin.getFrameJacobian(self.model, self.data, frame_id, _LWA)
        return jac

    def select(self, rows: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Cached ``np.ix_(rows, v_index)`` for picking task rows and joint columns."""
        ix = self._ix.get(rows)
        if ix is None:
            ix = self._ix[rows] = np.ix_(rows, self.v_index)
        return ix

    def com(self) -> np.ndarray:
        """Centre of mass [m] in the world frame."""
        return self.data.com[0].copy()

    def com_jacobian(self) -> np.ndarray:
        """3 x nv Jacobian of the centre of mass (world frame)."""
        return self._com_jac

    def support_mask(self, frame_id: int) -> np.ndarray:
        """1.0 on the task-space joints that move frame ``frame_id`` (its kinematic support), else 0, shape (n,)."""
        joint = self.model.frames[frame_id].parentJoint
        cols = np.zeros(self.model.nv)
        for j in self.model.supports[joint]:
            if j > 0:
                jm = self.model.joints[j]
                cols[jm.idx_v : jm.idx_v + jm.nv] = 1.0
        return cols[self.v_index]


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    if len(index) and np.all(np.diff(index) == 1):
        return slice(int(index[0]), int(index[-1]) + 1)
    return index
