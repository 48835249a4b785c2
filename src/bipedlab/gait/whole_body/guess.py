"""The automatic initial guess of a whole-body step: feet on a path, legs by IK, torques by LS.

The pelvis moves at constant speed from -L/2 to +L/2 at its nominal height over the
stance foot; the swing sole follows a half-sine from (-L, -d) to (L, -d) with the
clearance at mid-step; the leg joints come from a damped Gauss-Newton IK of both soles
(position, flat, heading +x); velocities and accelerations are central differences;
``u`` and the wrench ``w`` solve the dynamics in the least-squares sense at each node.
"""

from __future__ import annotations

import numpy as np

from bipedlab.gait.whole_body.model import WholeBodyModel

IK_ITERATIONS = 30
IK_DAMPING = 1e-6


def _sole_error(model: WholeBodyModel, q: np.ndarray, targets: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    pl, Rl, pr, Rr = (np.array(x) for x in model.feet_pose(q))
    Jl, Jr = (np.array(x) for x in model.feet_jacobian(q))
    err, jac = [], []
    for p, R, J, target in ((pl, Rl, Jl, targets[0]), (pr, Rr, Jr, targets[1])):
        err.append(p.ravel() - target)
        # orientation error: rotation vector of R (small angles), target identity
        err.append(0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
        jac += [J[:3], J[3:]]
    return np.concatenate(err), np.vstack(jac)


def leg_ik(model: WholeBodyModel, q_init: np.ndarray, targets: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Leg joints placing the left and right soles at ``targets`` (flat, heading +x); root fixed."""
    legs = [model.names.index(j) for j in model.leg_joints]
    q = q_init.copy()
    for _ in range(IK_ITERATIONS):
        e, J = _sole_error(model, q, targets)
        if np.abs(e).max() < 1e-9:
            break
        Jl = J[:, legs]
        q[legs] -= np.linalg.solve(Jl.T @ Jl + IK_DAMPING * np.eye(len(legs)), Jl.T @ e)
    return q


def guess_step(model: WholeBodyModel, *, step_length_m: float, step_time_s: float, nodes: int, clearance_m: float, gravity: np.ndarray) -> dict[str, np.ndarray]:
    """Arrays q, v, a (nodes, n), u (nodes, m), w (nodes, 6) of a plausible step."""
    L, T, N, d = step_length_m, step_time_s, nodes, model.half_spacing_m
    s = np.linspace(0.0, 1.0, N)
    q = np.tile(model.nominal_q, (N, 1))
    q[:, 0] = -L / 2 + L * s
    q[:, 1] = 0.3 * d * np.sin(np.pi * s)  # a little sway towards the stance foot
    prev = model.nominal_q.copy()
    for k in range(N):
        prev[:6] = q[k, :6]
        swing = np.array([-L + 2 * L * (1 - np.cos(np.pi * s[k])) / 2, -d, (clearance_m + 0.01) * np.sin(np.pi * s[k])])
        prev = leg_ik(model, prev, (np.array([0.0, d, 0.0]), swing))
        q[k] = prev
    h = T / (N - 1)
    v = np.gradient(q, h, axis=0)
    a = np.gradient(v, h, axis=0)
    m = len(model.joints)
    u, w = np.zeros((N, m)), np.zeros((N, 6))
    B = np.zeros((model.n, m))
    B[list(model.actuated), range(m)] = 1.0
    for k in range(N):
        tau = -np.array(model.dynamics(q[k], v[k], a[k], np.zeros(m), np.zeros(6), gravity)).ravel()  # = -RNEA
        Jl = np.array(model.feet_jacobian(q[k])[0])
        G = np.hstack([B, Jl.T])
        sol = np.linalg.lstsq(G, -tau, rcond=None)[0]
        u[k], w[k] = sol[:m], sol[m:]
    return {"q": q, "v": v, "a": a, "u": u, "w": w}
