r"""The legs-only Pinocchio model the walks' whole-body IK works on (sec. 5.4.3).

The legs are solved on a reduced model (arms, head and the knee clutches'
passive gap joints locked; the IK's knee angle is the *shank* angle). The IK
itself is the project's one, :class:`bipedlab.walking.qp_ik.QpIk` (both soles'
poses, the CoM position and the trunk's orientation: 6 + 6 + 3 + 3 = 18
equations for the 6 base + 12 leg coordinates, one QP per step).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _dposv

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ModelError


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
