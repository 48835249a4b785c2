"""The test reference of the whole-body inverse dynamics: the QP of :mod:`bipedlab.walking.wbc` in numpy and DAQP.

The package's :class:`~bipedlab.walking.wbc.InverseDynamicsQp` runs compiled (``native/wbc.hpp``); this twin
solves the same problem (see that module's docstring) with Pinocchio's Python bindings and DAQP, making the
Pinocchio calls in the compiled code's order. tests/walking/test_wbc_native.py compares the two over the
public records on real robots and walks. DAQP's status is mapped to the compiled one's (0: optimal).
"""

from __future__ import annotations

import math

import daqp
import numpy as np
import pinocchio as pin

from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.walking.ik import LegModel
from bipedlab.walking.wbc import WbcGains, WbcSolution, WbcTargets

_LOCAL = pin.ReferenceFrame.LOCAL
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_BIG = 1e20
_EQ = 5  # DAQP's sense flag of an equality constraint


class ReferenceInverseDynamicsQp:
    """The Python twin of the compiled :class:`bipedlab.walking.wbc.InverseDynamicsQp` (numpy, Pinocchio's Python, DAQP):
    the test reference, same arguments (see that class), same records.
    """

    def __init__(self, legs: LegModel, *, sole_half_sizes, effort_limit: np.ndarray, velocity_limit: np.ndarray, dt: float,
                 trunk_frame: str | None = None, gains: WbcGains | None = None, motor_line: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.legs, self.gains, self.dt = legs, gains or WbcGains(), dt
        m = legs.model
        self.model, self.data = m, m.createData()
        self.nv = m.nv
        self.mass = float(pin.computeTotalMass(m))
        self._qi = np.asarray(legs.joint_q_index, int)  # the legs, then the free (upper-body) joints
        self._vi = np.asarray(legs.joint_v_index, int)
        if len(self._vi) != m.nv - 6:
            raise ConfigError("inverse dynamics needs every joint of its model in legs.leg_joints or legs.free_joints", field="robot")
        self.half = [np.asarray(h, float) for h in sole_half_sizes]
        self.tau_max = np.where(np.isfinite(effort_limit), np.asarray(effort_limit, float), _BIG)
        self.v_max = np.where(np.isfinite(velocity_limit), np.asarray(velocity_limit, float), _BIG)
        n_j = len(self._vi)
        stall, w0 = motor_line if motor_line is not None else (np.full(n_j, np.inf), np.full(n_j, np.inf))
        self._stall = np.where(np.isfinite(stall), np.asarray(stall, float), _BIG)
        self._w0 = np.where(np.isfinite(w0), np.asarray(w0, float), _BIG)
        self._trunk = m.getFrameId(trunk_frame) if trunk_frame is not None and m.existFrame(trunk_frame) else None
        self._a0 = np.zeros(m.nv)
        self._cones = [self._cone(0), self._cone(1)]  # constant: the sole sizes and the gains do not change
        # constant index sets and weights of the assembly
        g = self.gains
        self._lower = np.tril_indices(m.nv, -1)
        self._diag_a = np.arange(m.nv)
        self._diag_f = m.nv + np.arange(12)
        self._w_momentum = np.array([g.w_momentum, g.w_momentum, g.w_momentum_z])
        self._w_posture = np.full(n_j, g.w_posture)
        self._w_posture[len(legs.leg_joints):] = g.w_posture_free
        self.status = 1
        self.hard_dropped = 0  # ticks whose hard CoM rows could not hold (com_xy_hard)

    # --- the parts of one solve ------------------------------------------------
    def _cone(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``C`` and lower bounds of ``C f >= lo`` for one sole's wrench (sole frame)."""
        g = self.gains
        hx, hy = g.cop_fraction * self.half[side]
        mu = g.mu / math.sqrt(2.0)
        rows = []
        for s in (1.0, -1.0):
            rows.append([-s, 0, mu, 0, 0, 0])  # mu fz -+ fx >= 0
            rows.append([0, -s, mu, 0, 0, 0])
            rows.append([0, 0, hy, -s, 0, 0])  # hy fz -+ mx >= 0
            rows.append([0, 0, hx, 0, -s, 0])  # hx fz -+ my >= 0
            if not g.wrench_cone:
                rows.append([0, 0, g.torsion_m, 0, 0, -s])
        if g.wrench_cone:  # mu (X + Y) fz - t mz - s1 (Y fx + t mu mx) - s2 (X fy + t mu my) >= 0
            for s1 in (1.0, -1.0):
                for s2 in (1.0, -1.0):
                    for t in (1.0, -1.0):
                        rows.append([-s1 * hy, -s2 * hx, mu * (hx + hy), -s1 * t * mu, -s2 * t * mu, -t])
        C = np.array(rows, float)
        C = np.vstack([C, [0, 0, 1.0, 0, 0, 0]])
        lo = np.zeros(len(C))
        lo[-1] = g.min_normal_n_per_kg * self.mass
        return C, lo

    def solve(self, q: np.ndarray, v: np.ndarray, targets: WbcTargets) -> WbcSolution:
        """Torques that realize ``targets`` best within the contacts and the drives at the state ``(q, v)``.

        Raises:
            ConfigError: no sole is loaded (inverse dynamics of a flight phase is not this controller's).
        """
        m, d, g, nv = self.model, self.data, self.gains, self.nv
        sides = [s for s in (0, 1) if targets.contacts[s]]
        if not sides:
            raise ConfigError("inverse dynamics needs at least one loaded sole", field="contacts")
        nc = 6 * len(sides)
        n = nv + nc
        vi, n_j = self._vi, len(self._vi)
        pin.forwardKinematics(m, d, q, v, self._a0)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        M = pin.crba(m, d, q)
        M[self._lower] = M.T[self._lower]  # crba fills the upper triangle
        h = pin.nonLinearEffects(m, d, q, v)
        # least-squares task rows J a ~ b (weight w), on the accelerations only: stacked into one block
        J_rows, b_rows, w_rows = [], [], []
        # CoM: horizontal acceleration from the walk's law, vertical PD on the height
        Jc = pin.jacobianCenterOfMass(m, d, q, False)
        pin.centerOfMass(m, d, q, v, self._a0)
        c, vc, drift = d.com[0], d.vcom[0], d.acom[0].copy()
        acc = np.array(targets.com_acc, float)
        acc[2] += g.com_kp * (targets.com_z - c[2]) - g.com_kd * vc[2]
        J_rows.append(Jc), b_rows.append(acc - drift), w_rows.append(g.w_com)
        # trunk orientation
        if self._trunk is not None:
            R = d.oMf[self._trunk].rotation
            Jt = pin.getFrameJacobian(m, d, self._trunk, _LWA)[3:6]
            wt = pin.getFrameVelocity(m, d, self._trunk, _LWA).angular
            at = pin.getFrameAcceleration(m, d, self._trunk, _LWA).angular
        else:
            R = d.oMi[1].rotation
            Jt = pin.getJointJacobian(m, d, 1, _LWA)[3:6]
            wt, at = R @ v[3:6], np.zeros(3)
        e_rot = R @ pin.log3(R.T @ targets.trunk_rot)
        J_rows.append(Jt), b_rows.append(g.trunk_kp * e_rot - g.trunk_kd * wt - at), w_rows.append(g.w_trunk)
        # centroidal angular momentum, damped
        pin.computeCentroidalMapTimeVariation(m, d, q, v)
        Ag, dAgv = d.Ag[3:6], d.dAg[3:6] @ v
        J_rows.append(Ag), b_rows.append(-g.momentum_kd * (Ag @ v) - dAgv), w_rows.append(self._w_momentum)
        # swing soles
        for side in (0, 1):
            sw = targets.swing[side]
            if sw is None or side in sides:
                continue
            fid = self.legs.foot_frames[side]
            Mf = d.oMf[fid]
            Js = pin.getFrameJacobian(m, d, fid, _LWA)
            vel = pin.getFrameVelocity(m, d, fid, _LWA)
            drift_s = pin.getFrameClassicalAcceleration(m, d, fid, _LWA)
            a_lin = sw.acc + g.swing_kp * (sw.pos - Mf.translation) + g.swing_kd * (sw.vel - vel.linear) - drift_s.linear
            a_ang = g.swing_kp * (Mf.rotation @ pin.log3(Mf.rotation.T @ sw.rot)) - g.swing_kd * vel.angular - drift_s.angular
            J_rows.append(Js), b_rows.append(np.concatenate((a_lin, a_ang))), w_rows.append(g.w_swing)
        J = np.vstack(J_rows)
        b = np.concatenate(b_rows)
        w = np.concatenate([np.broadcast_to(np.asarray(wi, float), (len(bi),)) for wi, bi in zip(w_rows, b_rows)])
        JW = J.T * w
        H = np.zeros((n, n))
        f = np.zeros(n)
        H[:nv, :nv] = JW @ J
        f[:nv] = -(JW @ b)
        # posture of the joints: a selection of the joint accelerations, so its rows add to H's diagonal
        qj, vj = q[self._qi], v[vi]
        H[vi, vi] += self._w_posture
        f[vi] -= self._w_posture * (g.posture_kp * (targets.posture_q - qj) + g.posture_kd * (targets.posture_v - vj))
        H[self._diag_a, self._diag_a] += g.damping
        H[self._diag_f[:nc], self._diag_f[:nc]] += g.w_force
        Jcs = [pin.getFrameJacobian(m, d, self.legs.foot_frames[s], _LOCAL) for s in sides]
        JcT = np.hstack([Jc_.T for Jc_ in Jcs])
        # joint torques tau = Gt x + h_a
        Gt = np.empty((n_j, n))
        Gt[:, :nv] = M[vi]
        Gt[:, nv:] = -JcT[vi]
        if g.w_torque > 0:
            H += g.w_torque * (Gt.T @ Gt)
            f += g.w_torque * (Gt.T @ h[vi])
        # constraints G x in [lo, hi]: the floating base's equations of motion, each loaded sole at rest and its
        # wrench in its cone, the joint torques inside the drives
        n_cone = len(self._cones[0][0])
        n_hard = 2 if g.com_xy_hard else 0
        n_g = 6 + len(sides) * (6 + n_cone) + n_hard + n_j
        G = np.zeros((n_g, n))
        lo, hi = np.empty(n_g), np.empty(n_g)
        sense = np.zeros(n_g, np.intc)
        G[:6, :nv] = M[:6]  # M_u a - J_u^T f = -h_u
        G[:6, nv:] = -JcT[:6]
        lo[:6] = hi[:6] = -h[:6]
        sense[:6] = _EQ
        r = 6
        for i, s in enumerate(sides):
            fid = self.legs.foot_frames[s]
            drift_c = pin.getFrameAcceleration(m, d, fid, _LOCAL).vector
            vel_c = pin.getFrameVelocity(m, d, fid, _LOCAL).vector
            G[r:r + 6, :nv] = Jcs[i]
            lo[r:r + 6] = hi[r:r + 6] = -drift_c - g.contact_kd * vel_c
            sense[r:r + 6] = _EQ
            r += 6
            C, clo = self._cones[s]
            G[r:r + n_cone, nv + 6 * i : nv + 6 * i + 6] = C
            lo[r:r + n_cone], hi[r:r + n_cone] = clo, _BIG
            r += n_cone
        if n_hard:  # J_c,xy a + drift_xy = the law's horizontal CoM acceleration
            G[r:r + 2, :nv] = Jc[:2]
            lo[r:r + 2] = hi[r:r + 2] = acc[:2] - drift[:2]
            sense[r:r + 2] = _EQ
            r += 2
        G[r:] = Gt
        t_hi = np.minimum(self.tau_max, self._stall * (1.0 - vj / self._w0))  # the motor line: less torque the faster the joint turns
        t_lo = np.maximum(-self.tau_max, -self._stall * (1.0 + vj / self._w0))
        t_hi, t_lo = np.maximum(t_hi, 0.0), np.minimum(t_lo, 0.0)  # beyond no-load speed: only braking torque (bounded at zero)
        lo[r:], hi[r:] = t_lo - h[vi], t_hi - h[vi]
        # simple bounds: joint accelerations that keep the speed inside its limit after one period
        blo, bhi = np.full(n, -_BIG), np.full(n, _BIG)
        blo[vi] = (-self.v_max - vj) / self.dt
        bhi[vi] = (self.v_max - vj) / self.dt
        np.minimum(blo, bhi, out=blo)
        bounded = self.v_max < _BIG
        over = vi[bounded & (np.abs(vj) >= self.v_max)]  # joints at or beyond their speed limit (their rows in the simple bounds)
        x, relaxed, flag, dropped = self._qp(H, f, G, np.concatenate((bhi, hi)), np.concatenate((blo, lo)), np.concatenate((np.zeros(n, np.intc), sense)),
                                             n_tau=n_j, hard=slice(n + r - n_hard, n + r) if n_hard else None,
                                             over=over if 0 < len(over) < int(bounded.sum()) else None, n_bounded=int(bounded.sum()))
        a = x[:nv]
        fc = x[nv:]
        tau = M[vi] @ a + h[vi] - JcT[vi] @ fc
        wrenches = np.zeros((2, 6))
        edge = [False, False]
        for i, s in enumerate(sides):
            w6 = wrenches[s] = fc[6 * i : 6 * i + 6]
            hx, hy = 0.99 * g.cop_fraction * self.half[s]
            edge[s] = bool(w6[2] > 0 and (abs(w6[4]) >= hx * w6[2] or abs(w6[3]) >= hy * w6[2]))
        self.status = flag
        return WbcSolution(tau, a[vi].copy(), a[:6].copy(), wrenches, 0, relaxed, Jc @ a + drift, (edge[0], edge[1]), dropped)

    def _qp(self, H, f, G, hi, lo, sense, *, n_tau: int, hard: slice | None = None, over: np.ndarray | None = None, n_bounded: int = 0):
        """Solve; if the bounds cannot all hold, drop the hard CoM rows ``hard`` (of the stacked bounds) first (the task
        stays in the cost), then the speed bounds of the joints ``over`` (at or beyond their limit; None: none to drop
        alone), then every speed bound, then the drive limits too (the caller sees ``relaxed``: the torques the plant
        gets are still clipped by its drives). Returns (x, relaxed, flag, how many joints' speed bounds were dropped)."""
        x, _, flag, _ = daqp.solve(H, f, G, hi, lo, sense)
        if flag >= 0:
            return np.asarray(x), False, int(flag), 0
        if hard is not None:
            hi, lo, sense = hi.copy(), lo.copy(), sense.copy()
            hi[hard], lo[hard], sense[hard] = _BIG, -_BIG, 0
            self.hard_dropped += 1
            x, _, flag, _ = daqp.solve(H, f, G, hi, lo, sense)
            if flag >= 0:
                return np.asarray(x), False, int(flag), 0
        n = H.shape[0]
        hi2, lo2 = hi.copy(), lo.copy()
        if over is not None:
            hi2[over], lo2[over] = _BIG, -_BIG
            x, _, flag1, _ = daqp.solve(H, f, G, hi2, lo2, sense)
            if flag1 >= 0:
                return np.asarray(x), True, int(flag1), len(over)
        hi2[:n], lo2[:n] = _BIG, -_BIG
        x, _, flag2, _ = daqp.solve(H, f, G, hi2, lo2, sense)
        if flag2 >= 0:
            return np.asarray(x), True, int(flag2), n_bounded
        hi2[-n_tau:], lo2[-n_tau:] = _BIG, -_BIG
        x, _, flag3, _ = daqp.solve(H, f, G, hi2, lo2, sense)
        if flag3 < 0:
            raise InfeasibleProblem(f"whole-body inverse dynamics: DAQP exit flag {flag} (and {flag3} without the speed and drive limits)")
        return np.asarray(x), True, int(flag3), n_bounded
