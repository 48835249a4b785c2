"""The Python twin of the compiled stance estimate (``native/stance_estimate.hpp``): the test reference, not used at run time.

The code the DCM and gait-library walks ran before the estimate was compiled (``DcmWalkingController._estimate``,
``stance_estimate.base_twist``), on the same records (:class:`~bipedlab.walking.stance_estimate.StanceInput` in,
:class:`~bipedlab.walking.stance_estimate.StanceEstimate` out), with the same Pinocchio calls in the same order.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from bipedlab.walking.stance_estimate import StanceEstimate, StanceInput, StanceSetup

_LOCAL = pin.ReferenceFrame.LOCAL


def base_twist(J: np.ndarray, joint_v: np.ndarray, *, R_prev: np.ndarray | None = None, R: np.ndarray | None = None, dt: float = 0.0,
               pivot: np.ndarray | None = None) -> np.ndarray:
    """The base's twist (6,) in Pinocchio's free-flyer convention (linear, angular; base frame).

    Without an orientation rate: the whole stance sole at rest, ``J v = 0``. With the base's previous and current
    orientation ``R_prev``, ``R`` over ``dt`` > 0 [s]: its angular velocity is their rate, ``log3(R_prev^T R) / dt``,
    and only one point of the sole is at rest: its centre, or ``pivot`` (3,) [m] in the sole's frame.

    Args:
        J: the stance sole's frame Jacobian (6, nv), LOCAL, at the estimated configuration.
        joint_v: the joint speeds, in the model's velocity order after the base (nv - 6,).
    """
    if R_prev is not None and R is not None and dt > 0:
        w = pin.log3(R_prev.T @ R) / dt
        Jp = J[:3] if pivot is None else J[:3] - pin.skew(np.asarray(pivot, float)) @ J[3:]  # v_p = v_o + omega x r
        return np.concatenate((-np.linalg.solve(Jp[:, :3], Jp[:, 3:6] @ w + Jp[:, 6:] @ joint_v), w))
    return -np.linalg.solve(J[:, :6], J[:, 6:] @ joint_v)


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def _rz(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class StanceEstimateTwin:
    """The estimate in numpy and Pinocchio's Python bindings, built from the compiled estimator's ``setup``."""

    def __init__(self, setup: StanceSetup) -> None:
        self.setup = setup
        self.model = pin.Model()
        self.model.loadFromString(setup.model)
        self.data = self.model.createData()
        self.q = pin.neutral(self.model)
        self.v = np.zeros(self.model.nv)
        self.qi, self.vi = np.array(setup.q_index), np.array(setup.v_index)

    def estimate(self, r: StanceInput) -> StanceEstimate:
        m, d, q, v = self.model, self.data, self.q, self.v
        q[:7] = (0, 0, 0, 0, 0, 0, 1)
        q[self.qi] = r.joint_q
        pin.forwardKinematics(m, d, q)
        fid = self.setup.foot_frames[r.ref]
        M_bf = pin.updateFramePlacement(m, d, fid)  # the sole in the base frame
        fp_rot, turned = np.array(r.footprint_rot, float), False
        imu = self.setup.imu_frame >= 0 and bool(np.all(np.isfinite(r.imu_quat)))
        if imu:
            w, x, y, z = r.imu_quat
            R_imu = pin.Quaternion(w, x, y, z).toRotationMatrix()
            R = R_imu @ pin.updateFramePlacement(m, d, self.setup.imu_frame).rotation.T
            if r.follow_yaw:
                yaw = _yaw(R @ M_bf.rotation)  # the stance sole's measured heading
                if abs(math.atan2(math.sin(yaw - _yaw(fp_rot)), math.cos(yaw - _yaw(fp_rot)))) > 1e-4:
                    fp_rot, turned = _rz(yaw), True
        else:
            R = r.footprint_rot @ M_bf.rotation.T
        q[:3] = r.footprint_pos - R @ M_bf.translation
        q[3:7] = pin.Quaternion(R).coeffs()
        J = pin.computeFrameJacobian(m, d, q, fid, _LOCAL)
        v[self.vi] = r.joint_v
        rate = r.rate_from_imu and imu and r.dt > 0
        v[:6] = base_twist(J, v[6:], R_prev=r.base_rot_prev if rate else None, R=R, dt=r.dt, pivot=r.pivot)
        com = pin.centerOfMass(m, d, q, v).copy()
        sole_z = np.array([pin.updateFramePlacement(m, d, f).translation[2] for f in self.setup.foot_frames])
        return StanceEstimate(q.copy(), v.copy(), R, com, d.vcom[0].copy(), fp_rot, turned, sole_z)
