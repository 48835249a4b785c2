r"""Whole-body inverse kinematics on the controller's Pinocchio model (sec. 5.4.3).

The legs are solved on a reduced model (arms, head and the knee clutches'
passive gap joints locked; the IK's knee angle is the *shank* angle). Tasks:
both soles' poses, the CoM position and an upright trunk: 6 + 6 + 3 + 3 = 18
equations for the 6 base + 12 leg coordinates, solved by damped Gauss-Newton,
warm-started from the previous solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _dposv

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ModelError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True, eq=False)
class LegModel:
    """The reduced (legs-only) Pinocchio model of a floating biped.

    Attributes:
        model: reduced ``pinocchio.Model`` (free flyer + 12 leg joints).
        leg_joints: leg joint names, in ``spec.legs`` order (left then right).
        q_index: index in ``q`` of each leg joint (same order).
        v_index: index in ``v`` of each leg joint (same order).
        foot_frames: frame ids of the left and right sole frames.
    """

    model: pin.Model
    leg_joints: tuple[str, ...]
    q_index: np.ndarray
    v_index: np.ndarray
    foot_frames: tuple[int, int]
    free_joints: tuple[str, ...] = ()
    free_q_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    free_v_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @classmethod
    def build(cls, robot: RobotModel, *, free: tuple[str, ...] = ()) -> LegModel:
        """The legs-only model; the joints in ``free`` (e.g. waist and arms) stay unlocked too."""
        spec = robot.spec
        if "left" not in spec.legs or "right" not in spec.legs or len(spec.feet) < 2:
            raise ModelError(f"robot {spec.name!r} needs spec.legs['left'/'right'] and two feet for walking", element="legs")
        legs = tuple(spec.legs["left"]) + tuple(spec.legs["right"])
        q_ref = robot.nominal_q()
        for name in robot.joint_q_index:
            if name.endswith("_knee_gap"):
                q_ref[robot.joint_q_index[name]] = 0.0
        lock = [robot.model.getJointId(n) for n in robot.joint_q_index if n not in legs and n not in free]
        model = pin.buildReducedModel(robot.model, lock, q_ref)
        qi = np.array([model.idx_qs[model.getJointId(n)] for n in legs])
        vi = np.array([model.idx_vs[model.getJointId(n)] for n in legs])
        feet = {f.side: f.name for f in spec.feet}
        frames = (int(model.getFrameId(feet["left"])), int(model.getFrameId(feet["right"])))
        fq = np.array([model.idx_qs[model.getJointId(n)] for n in free], dtype=int)
        fv = np.array([model.idx_vs[model.getJointId(n)] for n in free], dtype=int)
        return cls(model=model, leg_joints=legs, q_index=qi, v_index=vi, foot_frames=frames, free_joints=tuple(free), free_q_index=fq, free_v_index=fv)

    def q_of(self, base_pos, base_rot, leg_q) -> np.ndarray:
        """``q`` from a base position [m], rotation matrix and the leg angles [rad] (or the leg and free joints' angles)."""
        q = pin.neutral(self.model)
        q[:3] = base_pos
        q[3:7] = pin.Quaternion(np.asarray(base_rot)).coeffs()
        leg_q = np.asarray(leg_q, float)
        q[self.q_index if len(leg_q) == len(self.q_index) else self.joint_q_index] = leg_q  # the legs' angles, or the legs' and the free joints'
        return q

    @property
    def joint_q_index(self) -> np.ndarray:
        """Indices in ``q`` of the leg joints, then the free ones."""
        return np.r_[self.q_index, self.free_q_index].astype(int)

    @property
    def joint_v_index(self) -> np.ndarray:
        return np.r_[self.v_index, self.free_v_index].astype(int)


class IkTargets(NamedTuple):
    """World-frame targets: sole positions [m] (soles kept flat, yaw 0), CoM [m], trunk upright.

    Build it with keywords; a NamedTuple (immutable, cheap: one per 1 kHz tick).
    """

    left_foot: np.ndarray
    right_foot: np.ndarray
    com: np.ndarray


class WholeBodyIK:
    """Damped Gauss-Newton IK for the leg joints.

    Args:
        legs: the reduced model.
        iterations: Gauss-Newton iterations per call.
        damping: Levenberg-Marquardt damping.
    """

    def __init__(self, legs: LegModel, *, iterations: int = 1, damping: float = 1e-6) -> None:
        self.legs = legs
        self.data = legs.model.createData()
        self.iterations = iterations
        self.damping = damping
        self.q = pin.neutral(legs.model)
        self.residual = np.inf
        self.jacobian = np.zeros((18, legs.model.nv))
        self._e = np.zeros(18)
        self._reg = damping * np.eye(legs.model.nv)
        self._leg_q = as_slice(legs.q_index)
        nv = legs.model.nv
        self._H, self._b = np.zeros((nv, nv)), np.zeros(nv)  # Gauss-Newton normal equations, reused

    def reset(self, q: np.ndarray) -> None:
        self.q = np.array(q, float)

    def solve(self, targets: IkTargets) -> np.ndarray:
        """Iterate from the previous solution; returns the 12 leg angles [rad] (shank angles at the knees).

        One Pinocchio pass per iteration: ``jacobianCenterOfMass`` with ``q`` runs the forward
        kinematics and fills the joint Jacobians and the CoM; the frames come from those.
        """
        m, d = self.legs.model, self.data
        J, e = self.jacobian, self._e
        fl, fr = self.legs.foot_frames
        H, b, reg = self._H, self._b, self._reg
        for _ in range(self.iterations):
            J[12:15] = pin.jacobianCenterOfMass(m, d, self.q, False)
            np.subtract(targets.com, d.com[0], out=e[12:15])
            Ml = pin.updateFramePlacement(m, d, fl)
            np.subtract(targets.left_foot, Ml.translation, out=e[0:3])
            np.negative(pin.log3(Ml.rotation), out=e[3:6])
            J[0:6] = pin.getFrameJacobian(m, d, fl, _LWA)
            Mr = pin.updateFramePlacement(m, d, fr)
            np.subtract(targets.right_foot, Mr.translation, out=e[6:9])
            np.negative(pin.log3(Mr.rotation), out=e[9:12])
            J[6:12] = pin.getFrameJacobian(m, d, fr, _LWA)
            np.negative(pin.log3(d.oMi[1].rotation), out=e[15:18])
            J[15:18] = pin.getJointJacobian(m, d, 1, _LWA)[3:6]
            np.dot(J.T, J, out=H)
            H += reg
            np.dot(J.T, e, out=b)
            dq = spd_solve(H, b)
            self.q = pin.integrate(m, self.q, dq)
        self.residual = math.sqrt(float(np.dot(e, e)))
        return self.q[self._leg_q].copy()


def spd_solve(H: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``H x = b`` for a symmetric positive definite ``H`` (LAPACK Cholesky, ~3x less overhead than ``np.linalg.solve``)."""
    _, x, info = _dposv(H, b)
    return x if info == 0 else np.linalg.solve(H, b)


def as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice when it is contiguous and increasing (cheaper than fancy indexing)."""
    index = np.asarray(index)
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def _rot_err(R: np.ndarray) -> np.ndarray:
    """World-frame rotation vector of ``R`` (target: identity)."""
    return pin.log3(R)
