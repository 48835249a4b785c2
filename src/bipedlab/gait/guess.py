"""The automatic initial guess: a pose, its left-right mirror, and a swing-leg lift.

No hand tuning: the end-of-step pose is found by a tiny IPOPT problem (the
pose nearest the robot's nominal pose with the swing foot one step ahead on
the ground and the torso upright); the start pose is its mirror (periodicity);
the joints move linearly between them while the swing knee flexes by a
half-sine so the foot clears the ground. Velocities and accelerations are the
derivatives of that motion; torques are the least-squares solution of the
stance dynamics; the impact variables solve (B.7) at the guessed end state.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from bipedlab.gait.stance_model import StanceModel

KNEE_LIFT_RAD = 0.5  # half-sine amplitude of the swing knee in the guess [rad]
STEP_PER_LEG = 0.7  # guessed step length / leg length when the step is free


def leg_length(m: StanceModel) -> float:
    """Root-to-stance-foot distance with straight joints [m] (the hips sit at the root)."""
    s = ca.SX.sym("s", m.ns)
    f = ca.Function("leg", [s], [ca.norm_2(m.root_xz(s))])
    return float(f(np.zeros(m.ns)))


def end_pose(m: StanceModel, step_length: float, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Pose at touchdown: swing foot at (step_length, 0), torso upright, near nominal."""
    s = ca.SX.sym("s", m.ns)
    nominal = np.array([m.spec.nominal_q().get(n, 0.0) for n in m.names])
    sw = m.foot_xz(m.full_q(s), "swing")
    g = ca.vertcat(sw[0] - step_length, sw[1])
    pitch = m.names.index("root_pitch")
    lbx, ubx = lower.copy(), upper.copy()
    lbx[pitch] = ubx[pitch] = 0.0
    solver = ca.nlpsol("pose", "ipopt", {"x": s, "f": ca.sumsqr(s - nominal), "g": g}, {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    sol = solver(x0=np.clip(nominal, lbx, ubx), lbx=lbx, ubx=ubx, lbg=0, ubg=0)
    return np.array(sol["x"]).ravel()


def swing_knee(m: StanceModel) -> int:
    return m.names.index(m.spec.legs["right"][-1])


def guess_motion(m: StanceModel, s_end: np.ndarray, step_time: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, s, sd, sdd) of the guess, shapes (n,), (n, ns) x 3."""
    t = np.linspace(0.0, step_time, n)
    tau = t / step_time
    s0 = m.relabel @ s_end
    s = s0[None, :] + tau[:, None] * (s_end - s0)[None, :]
    lift = np.zeros(m.ns)
    lift[swing_knee(m)] = KNEE_LIFT_RAD
    s = s + np.sin(np.pi * tau)[:, None] * lift[None, :]
    sd = (s_end - s0)[None, :] / step_time + (np.pi / step_time) * np.cos(np.pi * tau)[:, None] * lift[None, :]
    sdd = -((np.pi / step_time) ** 2) * np.sin(np.pi * tau)[:, None] * lift[None, :]
    return t, s, sd, sdd


def guess_torques_and_impact(m: StanceModel, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray, scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares torques (n, nu) and the impact (v_plus (nq,), impulse (2,))."""
    scale = np.ones(m.full.nq) if scale is None else scale
    S, SD, SDD, U = ca.SX.sym("s", m.ns), ca.SX.sym("sd", m.ns), ca.SX.sym("sdd", m.ns), ca.SX.sym("u", m.nu)
    res = m.numeric(m.dynamics(S, SD, SDD, U)[0], scale)
    B = -ca.jacobian(res, U)
    r0 = ca.substitute(res, U, ca.DM.zeros(m.nu))
    f = ca.Function("ls", [S, SD, SDD], [ca.solve(B.T @ B, B.T @ r0)])
    u = np.array([np.array(f(a, b, c)).ravel() for a, b, c in zip(s, sd, sdd)])
    nq = m.ns + 2
    vp, imp = ca.SX.sym("vp", nq), ca.SX.sym("imp", 2)
    eqs = m.numeric(m.impact(S, SD, vp, imp), scale)
    x = ca.vertcat(vp, imp)
    A = ca.jacobian(eqs, x)
    rhs = -ca.substitute(eqs, x, ca.DM.zeros(nq + 2))
    sol = np.array(ca.Function("imp", [S, SD], [ca.solve(A, rhs)])(s[-1], sd[-1])).ravel()
    return u, sol[:nq], sol[nq:]


def lift_values(m: StanceModel, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray, u: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """(n, 8) root position, velocity, acceleration and contact force of the lifted formulation."""
    S, SD, SDD, U = ca.SX.sym("s", m.ns), ca.SX.sym("sd", m.ns), ca.SX.sym("sdd", m.ns), ca.SX.sym("u", m.nu)
    f = m.numeric(m.dynamics(S, SD, SDD, U)[1], scale)
    q, v, a = m.full_q(S), m.full_v(S, SD), m.full_a(S, SD, SDD)
    fun = ca.Function("lift", [S, SD, SDD, U], [ca.vertcat(q[:2], v[:2], a[:2], f)]).map(len(s))
    return np.array(fun(s.T, sd.T, sdd.T, u.T)).T
