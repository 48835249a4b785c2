"""The walks' stance estimate (sec. 5.4.3), compiled: base pose and twist, CoM and its velocity from the stance leg.

One law for the DCM walk (:class:`~bipedlab.walking.dcm_controller.DcmWalkingController`) and the gait-library walk
(:class:`~bipedlab.walking.library_walk.LibraryWalkController`), run by ``native/stance_estimate.hpp`` (its Python
twin, ``tests/walking/_stance_reference.py``, is the tests' reference):

- the base's pose from the footprint of the stance sole through its leg's encoders; its orientation the IMU's where
  there is a reading (a sole rolling on its edge then does not tilt the estimate), else the flat stance sole's;
- the base's twist (Pinocchio's free-flyer convention: linear, angular; base frame). Without an orientation rate the
  whole stance sole is at rest, ``J v = 0``. With ``rate_from_imu`` (an IMU reading, ``dt`` > 0) the base's angular
  velocity is the orientation's rate, ``log3(R_prev^T R) / dt``, and only one point of the sole is at rest: its
  centre, or ``pivot`` (e.g. its measured centre of pressure: a sole that rolls onto its heel, toe or edge, or spins
  about the vertical on its CoP, turns about that point, and its centre moves);
- the CoM and its velocity at that configuration, and both soles' estimated heights.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.walking.ik import LegModel


@dataclass(frozen=True, kw_only=True)
class StanceSetup:
    """What the compiled estimate is built from, once (``native/stance_estimate.hpp``'s ``StanceConfig``).

    Attributes:
        model: the leg model, ``pinocchio.Model.saveToString()``.
        q_index, v_index: per joint read (legs, then free joints), its index in ``q`` and in ``v``.
        foot_frames: left and right sole frame ids. imu_frame: the IMU's frame id (-1: none).
    """

    model: str
    q_index: tuple[int, ...]
    v_index: tuple[int, ...]
    foot_frames: tuple[int, int]
    imu_frame: int


class StanceInput(NamedTuple):
    """One tick's readings.

    Attributes:
        joint_q, joint_v: the joints' angles [rad] and speeds [rad/s] (legs, then free joints).
        ref: the stance sole (0 left, 1 right).
        imu_quat: the IMU's orientation (w, x, y, z) (4,); NaN: no reading.
        footprint_pos, footprint_rot: the stance sole's footprint (3,) [m] and rotation (3, 3).
        base_rot_prev: the base's orientation one tick before (3, 3).
        rate_from_imu: the base's angular velocity is the orientation's rate over ``dt`` [s] (needs an IMU reading, dt > 0).
        pivot: with the rate, the point of the sole at rest (3,) [m] in the sole's frame; None: its centre.
        follow_yaw: with an IMU reading, the footprint turns to the sole's measured heading (beyond 1e-4 rad).
    """

    joint_q: np.ndarray
    joint_v: np.ndarray
    ref: int
    imu_quat: np.ndarray
    footprint_pos: np.ndarray
    footprint_rot: np.ndarray
    base_rot_prev: np.ndarray
    rate_from_imu: bool
    dt: float
    pivot: np.ndarray | None
    follow_yaw: bool


class StanceEstimate(NamedTuple):
    """The estimate: configuration ``q`` (nq,) and velocity ``v`` (nv,), the base's rotation (3, 3), the CoM [m] and its
    velocity [m/s] (3,), the footprint's rotation (the input's, or turned to the measured heading: ``footprint_turned``)
    and both soles' heights [m] (2,)."""

    q: np.ndarray
    v: np.ndarray
    base_rot: np.ndarray
    com: np.ndarray
    vcom: np.ndarray
    footprint_rot: np.ndarray
    footprint_turned: bool
    sole_z: np.ndarray


class StanceEstimator:
    """The stance estimate on the leg model ``legs`` (compiled).

    Args:
        legs: the leg model (its leg joints, then its free joints, are read). imu_frame: the IMU's frame, if any.

    Raises:
        ConfigError: the compiled extension is not built (``bipedlab.native``).
    """

    def __init__(self, legs: LegModel, *, imu_frame: str | None = None) -> None:
        from bipedlab import native

        if not native.available():
            raise ConfigError(f"the stance estimate runs compiled: {native.UNAVAILABLE_REASON}", field="controller")
        m = legs.model
        imu = int(m.getFrameId(imu_frame)) if imu_frame and m.existFrame(imu_frame) else -1
        self.setup = StanceSetup(model=m.saveToString(), q_index=tuple(int(i) for i in legs.joint_q_index), v_index=tuple(int(i) for i in legs.joint_v_index),
                                 foot_frames=(int(legs.foot_frames[0]), int(legs.foot_frames[1])), imu_frame=imu)
        self._native = native._tick.StanceEstimator(self.setup)

    def estimate(self, reading: StanceInput) -> StanceEstimate:
        """The base's pose and twist, the CoM and its velocity from ``reading``.

        Raises:
            ValueError: the joint readings do not have one entry per joint, or ``ref`` is not 0 or 1.
        """
        return StanceEstimate(*self._native.estimate(reading))
