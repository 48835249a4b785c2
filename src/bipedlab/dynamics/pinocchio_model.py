"""Pinocchio model of a robot spec (the controller's model).

:func:`build_model` loads the spec's URDF into Pinocchio (with a free-flyer
root for floating robots), sets the armature, and returns a
:class:`RobotModel` that maps joint names to ``q``/``v`` indices, so that code
never hard-codes Pinocchio's ordering.

Configuration conventions (Pinocchio's): floating base
``q = [x, y, z, qx, qy, qz, qw, joints...]``, ``v = [v_lin, w]`` in the base
frame; planar robots have ``root_x, root_z, root_pitch`` as the first three
coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Mapping

import numpy as np
import pinocchio as pin

from bipedlab.exceptions import ModelError
from bipedlab.models.spec import RobotSpec, RootType
from bipedlab.models.transforms import matrix_to_quat, rpy_to_matrix
from bipedlab.models.urdf import to_urdf


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A spec and its Pinocchio model.

    Attributes:
        spec: the robot description.
        model: the ``pinocchio.Model`` (treat as read-only).
    """

    spec: RobotSpec
    model: pin.Model

    def data(self) -> pin.Data:
        """A fresh ``pinocchio.Data`` (each controller owns one)."""
        return self.model.createData()

    @cached_property
    def joint_q_index(self) -> Mapping[str, int]:
        """Index in ``q`` of every 1-DoF joint (root joints of planar robots included)."""
        out = {}
        for jid in range(1, self.model.njoints):
            if self.model.nqs[jid] == 1:
                out[self.model.names[jid]] = int(self.model.idx_qs[jid])
        return out

    @cached_property
    def joint_v_index(self) -> Mapping[str, int]:
        out = {}
        for jid in range(1, self.model.njoints):
            if self.model.nvs[jid] == 1:
                out[self.model.names[jid]] = int(self.model.idx_vs[jid])
        return out

    def frame_id(self, name: str) -> int:
        """Id of the frame ``name``: a link or frame (BODY) first, where a joint has the same name (H1's ``torso``)."""
        if not self.model.existFrame(name):
            raise ModelError(f"robot {self.spec.name!r} has no frame {name!r}", element=name)
        if self.model.existFrame(name, pin.FrameType.BODY):
            return int(self.model.getFrameId(name, pin.FrameType.BODY))
        ids = [k for k, f in enumerate(self.model.frames) if f.name == name]
        return int(ids[0])

    def q_from_joints(self, joints: Mapping[str, float], base: np.ndarray | None = None) -> np.ndarray:
        """Build ``q`` from joint angles by name (others at the nominal pose).

        Args:
            joints: joint angles [rad] by name.
            base: (x, y, z, roll, pitch, yaw) of the root [m, rad]; defaults to
                the spec's nominal base.
        """
        q = pin.neutral(self.model)
        x, y, z, r, p, yw = self.spec.nominal_base if base is None else base
        if self.spec.root is RootType.FLOATING:
            q[:3] = (x, y, z)
            w, qx, qy, qz = matrix_to_quat(rpy_to_matrix([r, p, yw]))
            q[3:7] = (qx, qy, qz, w)
        elif self.spec.root is RootType.PLANAR:
            q[self.joint_q_index["root_x"]] = x
            q[self.joint_q_index["root_z"]] = z
            q[self.joint_q_index["root_pitch"]] = p
        values = {**self.spec.nominal_q(), **dict(joints)}
        for name, val in values.items():
            if name not in self.joint_q_index:
                raise ModelError(f"robot {self.spec.name!r} has no joint {name!r}", element=name)
            q[self.joint_q_index[name]] = val
        return q

    def nominal_q(self) -> np.ndarray:
        """``q`` of the nominal standing pose."""
        return self.q_from_joints({})

    def com(self, q: np.ndarray) -> np.ndarray:
        """Whole-body centre of mass [m] at ``q`` (2.1)."""
        return np.array(pin.centerOfMass(self.model, self.data(), q))

    def frame_position(self, q: np.ndarray, name: str) -> np.ndarray:
        data = self.data()
        pin.framesForwardKinematics(self.model, data, q)
        return np.array(data.oMf[self.frame_id(name)].translation)


def build_model(spec: RobotSpec) -> RobotModel:
    """Pinocchio model of ``spec`` through its URDF export."""
    xml = to_urdf(spec)
    if spec.root is RootType.FLOATING:
        model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromXML(xml)
    arm = np.array(model.armature, dtype=float)
    for j in spec.moving_joints():
        if j.armature:
            jid = model.getJointId(j.name)
            arm[model.idx_vs[jid]] = j.armature
    model.armature = arm
    lo, hi = np.array(model.lowerPositionLimit, dtype=float), np.array(model.upperPositionLimit, dtype=float)
    for j in spec.moving_joints():  # a URDF cannot say "unlimited" (its reader makes it [0, 0]): the spec's limits
        i = model.idx_qs[model.getJointId(j.name)]
        lo[i], hi[i] = j.lower, j.upper
    model.lowerPositionLimit, model.upperPositionLimit = lo, hi
    return RobotModel(spec=spec, model=model)
