"""Posture estimation from joint encoders and the flat-foot condition (sec. 5.4.3), without an IMU.

If the support sole lies flat on the (horizontal) floor, its world pose is
known: its footprint, level, yaw 0. The trunk pose follows by direct
kinematics through the support leg. Flat contact is verified with the foot's
force/torque sensor: the normal force must carry load and the centre of
pressure must stay inside the sole by a margin (limited foot torques).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bipedlab.walking.ik import LegModel, as_slice


@dataclass(frozen=True, kw_only=True)
class FlatFootParams:
    """Limits of the flat-foot condition.

    Attributes:
        fz_min: least normal force [N] for a loaded foot.
        cop_fraction: the CoP must lie within this fraction of the sole's half length/width.
    """

    fz_min: float = 40.0
    cop_fraction: float = 0.8


def is_flat(cop: np.ndarray, fz: float, half_size: tuple[float, float], params: FlatFootParams) -> bool:
    """Flat-foot condition: loaded and the foot torques within ``|tau| <= f_z * fraction * half size``."""
    return bool(fz >= params.fz_min and abs(cop[0]) <= params.cop_fraction * half_size[0] and abs(cop[1]) <= params.cop_fraction * half_size[1])


class PostureEstimator:
    """Trunk pose from the support leg's encoders, given the support footprint.

    ``pos`` [m] and ``rot`` are replaced by new arrays on each update, never written in
    place: a caller may keep the references (the walking controller's commands do).

    Args:
        legs: the controller's leg model.
    """

    def __init__(self, legs: LegModel) -> None:
        self.legs = legs
        self.data = legs.model.createData()
        self._q = legs.q_of(np.zeros(3), np.eye(3), np.zeros(len(legs.q_index)))
        self._qi = as_slice(legs.q_index)
        self.reset()

    def reset(self, pos: np.ndarray | None = None, rot: np.ndarray | None = None) -> None:
        self.pos = np.zeros(3) if pos is None else np.array(pos, float)
        self.rot = np.eye(3) if rot is None else np.array(rot, float)
        self.valid = False

    def feet_in_base(self, leg_q: np.ndarray) -> tuple[pin.SE3, pin.SE3]:
        """Poses of the left and right soles in the trunk frame from the 12 leg angles [rad]."""
        q, m, d = self._q, self.legs.model, self.data
        q[self._qi] = leg_q
        pin.forwardKinematics(m, d, q)  # joints only; the two sole frames below
        return pin.updateFramePlacement(m, d, self.legs.foot_frames[0]).copy(), pin.updateFramePlacement(m, d, self.legs.foot_frames[1]).copy()

    def update(self, leg_q: np.ndarray, support: int, footprint_xy: np.ndarray, flat: bool) -> bool:
        """Update the estimate from support foot ``support`` (0 left, 1 right) if it is flat.

        Returns:
            whether the estimate was updated (else the last valid one is kept).
        """
        feet = self.feet_in_base(leg_q)
        self.feet_base = feet
        if not flat:
            self.valid = False
            return False
        # trunk = footprint (level, yaw 0) * (sole in trunk)^-1
        sole = feet[support]
        self.rot = sole.rotation.T.copy()
        self.pos = np.array([footprint_xy[0], footprint_xy[1], 0.0]) - self.rot @ sole.translation
        self.valid = True
        return True

    def restore(self, pos: np.ndarray, rot: np.ndarray, valid: bool, feet_base) -> None:
        """Take over an estimate made elsewhere (the compiled tick's): trunk pose, validity and the
        soles' poses in the trunk frame, ``((R, p) left, (R, p) right)``."""
        self.pos, self.rot, self.valid = np.array(pos, float), np.array(rot, float), bool(valid)
        self.feet_base = tuple(pin.SE3(np.array(R, float), np.array(p, float)) for R, p in feet_base)

    def foot_world(self, side: int) -> np.ndarray:
        """World position [m] of sole ``side`` according to the current estimate."""
        return self.pos + self.rot @ self.feet_base[side].translation
