"""The solved whole-body step, and the walk it repeats into."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class WholeBodyResult:
    """One converged periodic step (left stance; the next step is its mirror image).

    Attributes:
        options: the :class:`~bipedlab.gait.whole_body.options.WholeBodyOptions`.
        names: coordinates of ``q_full`` (root_x/y/z, root_yaw/pitch/roll, joints).
        joints: actuated joints, the columns of ``q``, ``qd``, ``qdd``, ``u``.
        t: node times [s] (N,).
        q_full, v_full, a_full: (N, n) [m, rad, /s, /s^2].
        q, qd, qdd, u, power: actuated joints (N, m) [rad, rad/s, rad/s^2, N m, W].
        wrench: stance sole wrench (N, 6) [N, N m], world frame, about the sole centre.
        mirror: (n, n) signed permutation of the next step.
        dynamics_residual: max |dynamics residual| at the interval midpoints [N or N m]
            (the collocation error; zero at the nodes by construction).
        max_violation: largest constraint violation at the solution.
    """

    options: object
    names: tuple[str, ...]
    joints: tuple[str, ...]
    t: np.ndarray
    q_full: np.ndarray
    v_full: np.ndarray
    a_full: np.ndarray
    u: np.ndarray
    wrench: np.ndarray
    mirror: np.ndarray
    solver_status: str
    iterations: int
    solve_time_s: float
    cost: float
    dynamics_residual: float
    max_violation: float
    warm_started: bool
    solution: dict = field(repr=False)
    converged: bool = True

    @property
    def actuated(self) -> list[int]:
        return [self.names.index(j) for j in self.joints]

    @property
    def q(self) -> np.ndarray:
        return self.q_full[:, self.actuated]

    @property
    def qd(self) -> np.ndarray:
        return self.v_full[:, self.actuated]

    @property
    def qdd(self) -> np.ndarray:
        return self.a_full[:, self.actuated]

    @property
    def power(self) -> np.ndarray:
        return self.u * self.qd

    @property
    def step_time_s(self) -> float:
        return float(self.t[-1])

    @property
    def step_length_m(self) -> float:
        return float(self.q_full[-1, 0] - self.q_full[0, 0])

    def walk(self, steps: int) -> dict[str, np.ndarray]:
        """``steps`` consecutive steps: odd ones mirrored and shifted, the shared nodes once.

        Returns:
            {"t", "q_full", "v_full", "a_full", "u", "stance"} with time along axis 0; ``stance`` is
            +1 (left) or -1 (right) per sample.
        """
        ua = self.actuated
        Mu = self.mirror[np.ix_(ua, ua)]
        T, L, N = self.step_time_s, self.step_length_m, len(self.t)
        parts = {k: [] for k in ("t", "q_full", "v_full", "a_full", "u", "stance")}
        for s in range(steps):
            q, v, a, u = self.q_full.copy(), self.v_full.copy(), self.a_full.copy(), self.u.copy()
            if s % 2:
                q, v, a, u = q @ self.mirror.T, v @ self.mirror.T, a @ self.mirror.T, u @ Mu.T
            q[:, 0] += s * L
            sl = slice(0 if s == 0 else 1, N)
            parts["t"].append(self.t[sl] + s * T)
            parts["q_full"].append(q[sl])
            parts["v_full"].append(v[sl])
            parts["a_full"].append(a[sl])
            parts["u"].append(u[sl])
            parts["stance"].append(np.full(N - sl.start, 1 if s % 2 == 0 else -1))
        return {k: np.concatenate(v) for k, v in parts.items()}

    @classmethod
    def from_solution(cls, prob, solution: dict, **info) -> "WholeBodyResult":
        lay, x, model = prob.layout, solution["x"], prob.model
        blocks = {k: lay.take(x, k) for k in ("q", "v", "a", "u", "w")}
        T = prob.options.step_time_s
        t = np.linspace(0.0, T, lay.nodes)
        return cls(
            options=prob.options, names=model.names, joints=model.joints, t=t, q_full=blocks["q"], v_full=blocks["v"], a_full=blocks["a"],
            u=blocks["u"], wrench=blocks["w"], mirror=model.mirror, solution=solution,
            dynamics_residual=midpoint_residual(prob, blocks, T / (lay.nodes - 1)), **info,
        )


def midpoint_residual(prob, b: dict[str, np.ndarray], h: float) -> float:
    """Max |dynamics| at the interval midpoints, with q and v the trapezoid's quadratic/linear interpolants."""
    from bipedlab.gait.whole_body.problem import gravity_vector

    q0, q1, v0, v1, a0, a1 = b["q"][:-1], b["q"][1:], b["v"][:-1], b["v"][1:], b["a"][:-1], b["a"][1:]
    am = 0.5 * (a0 + a1)
    vm = 0.5 * (v0 + v1) + h / 8 * (a0 - a1)
    qm = 0.5 * (q0 + q1) + h / 8 * (v0 - v1)
    um, wm = 0.5 * (b["u"][:-1] + b["u"][1:]), 0.5 * (b["w"][:-1] + b["w"][1:])
    k = len(am)
    g = np.tile(gravity_vector(prob.options.slope_deg), (k, 1))
    r = np.array(prob.model.dynamics.map(k)(qm.T, vm.T, am.T, um.T, wm.T, g.T))
    return float(np.abs(r).max())
