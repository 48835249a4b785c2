r"""The test reference of the compiled whole-body IK (``native/qp_ik.hpp``): the same step in numpy and DAQP.

This is the Python implementation that :class:`bipedlab.walking.qp_ik.QpIk` had before the step was
compiled, kept as its twin (only DAQP's primal tolerance is tightened, see ``PRIMAL_TOL``): the tests
hand both the same records and compare. Each
call linearizes the tasks at the current solution and solves

.. math:: \min_{\Delta q} \sum_i w_i \| J_i \Delta q - e_i \|^2 + w_p \| \Delta q_j - (q_n - q_j) \|^2 + \lambda \| \Delta q \|^2
          \quad \text{s.t.} \quad \max(q_{lo} - q, -\dot q_{max} \Delta t) \le \Delta q_j \le \min(q_{hi} - q, \dot q_{max} \Delta t)

with tasks: both soles' poses (6 each), the CoM position (3) and the trunk orientation (3); the
bounds keep every leg joint inside its position limits and, per call, inside its speed limit.
The QP is solved by DAQP (Arnström, Bemporad, Axehill 2022), a dual active-set solver for small
dense QPs written in C, another code than the compiled side's eiquadprog (Goldfarb-Idnani, C++):
both are exact active-set methods, so on these strictly convex QPs they agree to round-off.
"""

from __future__ import annotations

import math

import daqp
import numpy as np
import pinocchio as pin

from bipedlab.exceptions import InfeasibleProblem
from bipedlab.walking.ik import LegModel, as_slice
from bipedlab.walking.qp_ik import IkTasks, QpIkConfig

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_BIG = 1e20
# DAQP's default primal tolerance (1e-6) lets a bound be violated by up to a micro-radian (it did, by 2.4e-7 rad, on
# theta's bounded IK; the compiled QP's bounds hold to 1e-16): the reference solves to round-off instead.
PRIMAL_TOL = 1e-12


class QpIkReference:
    """Differential IK by QP on the leg model (numpy + DAQP): the twin of :class:`bipedlab.walking.qp_ik.QpIk`.

    Args:
        legs: the reduced leg model.
        trunk_frame: frame whose orientation the trunk task holds (default: the floating base).
        nominal: leg joint angles the posture task pulls towards [rad].
        velocity_limit: per leg joint [rad/s] (inf: no speed bound).
        dt: time between calls [s] (for the speed bound).
        com_weight, trunk_weight, posture_weight, damping: task weights.
    """

    def __init__(self, legs: LegModel, *, trunk_frame: str | None = None, nominal: np.ndarray | None = None, velocity_limit: np.ndarray | None = None,
                 dt: float = 0.004, com_weight: float = 100.0, trunk_weight: float = 10.0, posture_weight: float = 1e-3, damping: float = 1e-6,
                 momentum_weight: float = 0.0) -> None:
        self.legs = legs
        m = legs.model
        self.data = m.createData()
        self.q = pin.neutral(m)
        self.nv = m.nv
        qi, vi = legs.joint_q_index, legs.joint_v_index  # the legs, then the free (upper-body) joints
        n = len(qi)
        self._qi, self._vi = as_slice(qi), as_slice(vi)
        self._vdiag = np.asarray(vi)
        self._trunk = m.getFrameId(trunk_frame) if trunk_frame is not None and m.existFrame(trunk_frame) else None
        self.nominal = np.zeros(n) if nominal is None else np.asarray(nominal, float)
        lo, hi = m.lowerPositionLimit[qi].copy(), m.upperPositionLimit[qi].copy()
        unset = ~(lo < hi)  # a joint without limits (Pinocchio gives it lower = upper)
        self.lower, self.upper = np.where(unset, -np.inf, lo), np.where(unset, np.inf, hi)
        vmax = np.full(n, np.inf) if velocity_limit is None else np.asarray(velocity_limit, float)
        self.step_bound = np.where(np.isfinite(vmax), vmax * dt, _BIG)
        self.w_com, self.w_trunk, self.w_post, self.damping = com_weight, trunk_weight, posture_weight, damping
        self.w_momentum = momentum_weight
        rows = 19 if momentum_weight > 0 else 18
        self._J = np.zeros((rows, self.nv))
        self._e = np.zeros(rows)
        self._w = np.ones(rows)
        self._A = np.zeros((0, self.nv))
        self._lo, self._hi = np.full(self.nv, -_BIG), np.full(self.nv, _BIG)
        self.residual = math.inf
        self.status = 1

    @classmethod
    def from_config(cls, legs: LegModel, config: QpIkConfig) -> QpIkReference:
        """The twin of the IK that ``config`` (the compiled side's record, :attr:`QpIk.config`) describes."""
        assert tuple(config.q_index) == tuple(legs.joint_q_index) and tuple(config.v_index) == tuple(legs.joint_v_index)
        assert tuple(config.foot_frames) == tuple(legs.foot_frames)
        ik = cls(legs, com_weight=config.com_weight, trunk_weight=config.trunk_weight, posture_weight=config.posture_weight,
                 damping=config.damping, momentum_weight=config.momentum_weight)
        ik._trunk = None if config.trunk_frame < 0 else config.trunk_frame
        ik.nominal = np.array(config.nominal, float)
        ik.lower, ik.upper = np.array(config.lower, float), np.array(config.upper, float)
        ik.step_bound = np.minimum(np.array(config.step_bound, float), _BIG)
        return ik

    def reset(self, q: np.ndarray) -> None:
        self.q = np.array(q, float)

    def solve(self, tasks: IkTasks, iterations: int = 1) -> np.ndarray:
        """Advance the solution ``iterations`` QP steps towards ``tasks``; returns the joint angles [rad]
        (the legs', then the free joints').

        Raises:
            InfeasibleProblem: DAQP found no solution (the bounds cannot all hold).
        """
        m, d = self.legs.model, self.data
        J, e, w = self._J, self._e, self._w
        for _ in range(iterations):
            J[12:15] = pin.jacobianCenterOfMass(m, d, self.q, False)
            e[12:15] = tasks.com - d.com[0]
            for i, (fid, target) in enumerate(zip(self.legs.foot_frames, tasks.feet)):
                M = pin.updateFramePlacement(m, d, fid)
                e[6 * i : 6 * i + 3] = target.pos - M.translation
                e[6 * i + 3 : 6 * i + 6] = M.rotation @ pin.log3(M.rotation.T @ target.rot)
                J[6 * i : 6 * i + 6] = pin.getFrameJacobian(m, d, fid, _LWA)
                w[6 * i : 6 * i + 6] = tasks.foot_weights[i]
            if self._trunk is not None:
                R = pin.updateFramePlacement(m, d, self._trunk).rotation
                J[15:18] = pin.getFrameJacobian(m, d, self._trunk, _LWA)[3:6]
            else:
                R = d.oMi[1].rotation
                J[15:18] = pin.getJointJacobian(m, d, 1, _LWA)[3:6]
            e[15:18] = R @ pin.log3(R.T @ tasks.trunk_rot)
            w[12:15], w[15:18] = self.w_com, self.w_trunk
            if self.w_momentum > 0:  # no vertical angular momentum: the upper body turns against the swing leg
                J[18] = pin.computeCentroidalMap(m, d, self.q)[5]
                e[18], w[18] = 0.0, self.w_momentum
            JW = J.T * w
            H = JW @ J
            f = -(JW @ e)
            H[np.diag_indices(self.nv)] += self.damping
            qj = self.q[self._qi]
            H[self._vdiag, self._vdiag] += self.w_post
            f[self._vi] -= self.w_post * (self.nominal - qj)
            self._lo[self._vi] = np.maximum(self.lower - qj, -self.step_bound)
            self._hi[self._vi] = np.minimum(self.upper - qj, self.step_bound)
            np.minimum(self._lo, self._hi, out=self._lo)  # a joint outside its limits may only move back
            dq, _, flag, _ = daqp.solve(H, f, self._A, self._hi, self._lo, primal_tol=PRIMAL_TOL)
            self.status = int(flag)
            if flag < 0:
                raise InfeasibleProblem(f"whole-body IK: DAQP exit flag {flag}")
            self.q = pin.integrate(m, self.q, dq)
        self.residual = float(math.sqrt(np.dot(e, e)))
        return self.q[self._qi].copy()


def solve_ik_step_reference(jacobian: np.ndarray, error: np.ndarray, *, damping: float, weights: np.ndarray | None = None,
                  lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> np.ndarray:
    r"""One differential-IK step of stacked tasks as a QP (DAQP): the twin of :func:`bipedlab.walking.qp_ik.solve_ik_step`.

    .. math:: \min_{\Delta q} \| J \Delta q - e \|_W^2 + \lambda \| \Delta q \|^2 \quad \text{s.t.} \quad l \le \Delta q \le u

    Arguments as :func:`bipedlab.walking.qp_ik.solve_ik_step`, whose twin this is.

    Raises:
        InfeasibleProblem: DAQP found no solution (the bounds cannot all hold).
    """
    J = np.asarray(jacobian, float)
    e = np.asarray(error, float)
    n = J.shape[1]
    JW = J.T if weights is None else J.T * np.asarray(weights, float)
    H = JW @ J
    H[np.diag_indices(n)] += damping
    lo = np.full(n, -_BIG) if lower is None else np.maximum(np.asarray(lower, float), -_BIG)
    hi = np.full(n, _BIG) if upper is None else np.minimum(np.asarray(upper, float), _BIG)
    dq, _, flag, _ = daqp.solve(H, -(JW @ e), np.zeros((0, n)), hi, lo, primal_tol=PRIMAL_TOL)
    if flag < 0:
        raise InfeasibleProblem(f"IK step: DAQP exit flag {flag}")
    return dq
