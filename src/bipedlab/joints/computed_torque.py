r"""Computed-torque joint control (sec. 2.3.5) on the controller's Pinocchio model.

.. math::
    \tau = M(q)\,\big(\ddot q_d + K_D (\dot q_d - \dot q) + K_P (q_d - q)\big) + h(q, \dot q)

evaluated with RNEA, so that for an exact model the closed loop is the pure
double integrator :math:`\ddot e + K_D \dot e + K_P e = 0` per joint. For a
floating-base robot the base acceleration is taken as zero (the feet are
assumed to hold the base); that is an approximation the PD does not make.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError
from bipedlab.joints.pd_controller import JointReference, _gains


@dataclass(frozen=True)
class ModelState:
    """Full configuration ``q`` and velocity ``v`` in Pinocchio's layout."""

    q: np.ndarray
    v: np.ndarray


class ComputedTorque:
    """Computed-torque control of the named joints.

    Args:
        model: the controller's Pinocchio model.
        joints: controlled joint names (the others get zero desired acceleration).
        kp: [1/s^2] per joint, > 0.
        kd: [1/s] per joint, >= 0.
        effort_limit: symmetric torque limit [N m].
    """

    def __init__(self, model: RobotModel, joints: Sequence[str], kp: np.ndarray, kd: np.ndarray, effort_limit: np.ndarray | float = np.inf) -> None:
        unknown = [j for j in joints if j not in model.joint_v_index]
        if unknown:
            raise ConfigError(f"robot {model.spec.name!r} has no joint(s) {', '.join(unknown)}", field="joints")
        self.model = model
        self.joints = tuple(joints)
        self.kp = np.broadcast_to(_gains(kp, "kp", strict=True), (len(self.joints),)).copy()
        self.kd = np.broadcast_to(_gains(kd, "kd", strict=False), (len(self.joints),)).copy()
        self.effort_limit = np.broadcast_to(np.asarray(effort_limit, dtype=float), (len(self.joints),)).copy()
        self._qi = np.array([model.joint_q_index[j] for j in self.joints])
        self._vi = np.array([model.joint_v_index[j] for j in self.joints])
        self._data = model.data()
        self.reference: JointReference | None = None

    def reset(self, reference: JointReference | None = None) -> None:
        self.reference = reference

    def set_reference(self, reference: JointReference) -> None:
        self.reference = reference

    def desired_acceleration(self, sensors: ModelState) -> np.ndarray:
        """Full-model acceleration [rad/s^2]: the stabilized joint acceleration, zero elsewhere."""
        ref = self.reference
        if ref is None:
            raise ConfigError("ComputedTorque.step before a reference was set", field="reference")
        q, v = sensors.q[self._qi], sensors.v[self._vi]
        a_ref = np.zeros(len(self.joints)) if ref.a is None else ref.a
        a = np.zeros(self.model.model.nv)
        a[self._vi] = a_ref + self.kd * (ref.v - v) + self.kp * (ref.q - q)
        return a

    def step(self, t: float, sensors: ModelState) -> np.ndarray:
        """Joint torques [N m] of the controlled joints (t [s] unused)."""
        a = self.desired_acceleration(sensors)
        tau = pin.rnea(self.model.model, self._data, sensors.q, sensors.v, a)
        return np.clip(tau[self._vi], -self.effort_limit, self.effort_limit)
