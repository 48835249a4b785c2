r"""Trapezoidal direct collocation of one periodic whole-body step.

Decision variables per node k = 0..N-1: ``q_k, v_k, a_k`` (n each), ``u_k`` (m), and the
stance sole's wrench ``w_k`` (6, world frame, moment about the sole centre).
Constraints (groups, as named in :attr:`Layout.groups`):

- ``dynamics``: RNEA(q, v, a - g) = B u + J_left^T w at every node;
- ``integration``: trapezoidal q and v between nodes;
- ``stance``: the left sole at (0, d, 0), flat, heading +x (nodes 0..N-2; the last node
  follows from ``periodic``);
- ``swing``: the right sole at (-L, -d, 0), flat, at rest at node 0 and at rest at node N-1
  (impact-free landing), above ground, beside the stance foot, ``clearance`` at mid-step;
- ``periodic``: q_{N-1} = M q_0 + L e_x, v_{N-1} = M v_0 (the next step is the mirror);
- ``contact``: f_z >= 0, the inscribed friction pyramid, the CoP in the sole
  (|m_x| <= h_y f_z, |m_y| <= h_x f_z) and |m_z| <= mu min(h) f_z;
- ``power`` (3.1) and ``motor_line`` (B.9) when asked for.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from bipedlab.gait.options import Cost
from bipedlab.gait.whole_body.model import WholeBodyModel
from bipedlab.units import GRAVITY_M_S2

ACCEL_SMOOTHING = 1e-3  # [cost / (rad/s^2)^2 s] on (a_{k+1} - a_k)^2: the trapezoid's alternating mode
# a_k = (-1)^k delta moves neither q nor v; without this the optimum used it (stance force
# zig-zagging 35 <-> 300 N between nodes at 0.5 m/s, midpoint dynamics residual 4.2 N m).
# Semi-implicit Euler (no such mode) was tried: no convergence in 500 iterations at 0.5 m/s.
POWER_SMOOTHING_W2 = 1e-4  # |P| ~ sqrt(P^2 + eps) in the specific resistance [W^2]


@dataclass(frozen=True)
class Structure:
    """What the compiled solver depends on besides the robot (the rest are parameters)."""

    nodes: int
    costs: tuple[Cost, ...]
    power: bool
    motor_lines: bool


@dataclass
class Layout:
    """Offsets of the variable blocks, parameters and constraint groups."""

    n: int
    m: int
    nodes: int
    blocks: dict = field(default_factory=dict)  # name -> (offset, rows); stored (rows, nodes) column-major
    params: dict = field(default_factory=dict)  # name -> (offset, size)
    groups: dict = field(default_factory=dict)  # name -> [(offset, size)]
    nw: int = 0
    np_: int = 0

    def take(self, x: np.ndarray, name: str) -> np.ndarray:
        """Block ``name`` of ``x`` as (nodes, rows)."""
        off, rows = self.blocks[name]
        return np.asarray(x[off : off + rows * self.nodes]).reshape(self.nodes, rows)


PARAMS = ("L", "T", "g", "mu", "clearance", "w_torque", "w_joule", "w_specific", "w_balance", "joule", "motor_slope")


def _param_sizes(m: int) -> dict[str, int]:
    return {"L": 1, "T": 1, "g": 3, "mu": 1, "clearance": 1, "w_torque": 1, "w_joule": 1, "w_specific": 1, "w_balance": 1, "joule": m, "motor_slope": m}


def transcribe(model: WholeBodyModel, st: Structure) -> tuple[dict, Layout, np.ndarray, np.ndarray]:
    """The NLP ``{x, p, f, g}``, its layout and the structural constraint bounds."""
    n, m, N = model.n, len(model.joints), st.nodes
    lay = Layout(n=n, m=m, nodes=N)
    off = 0
    for name, rows in (("q", n), ("v", n), ("a", n), ("u", m), ("w", 6)):
        lay.blocks[name] = (off, rows)
        off += rows * N
    lay.nw = off
    off = 0
    for name, size in _param_sizes(m).items():
        lay.params[name] = (off, size)
        off += size
    lay.np_ = off
    x, p = ca.SX.sym("x", lay.nw), ca.SX.sym("p", lay.np_)
    blk = {k: ca.reshape(x[o : o + r * N], r, N) for k, (o, r) in lay.blocks.items()}
    par = {k: p[o : o + s] for k, (o, s) in lay.params.items()}
    return _assemble(model, st, lay, x, p, blk, par)


def _assemble(model, st, lay, x, p, blk, par):
    N, n = st.nodes, model.n
    Q, V, A, U, W = (blk[k] for k in ("q", "v", "a", "u", "w"))
    L, T, g, mu = par["L"], par["T"], par["g"], par["mu"]
    h = T / (N - 1)
    d = model.half_spacing_m
    foot = model.feet["left"]
    hx, hy = foot.half_size
    cons: list[tuple[str, ca.SX, float | np.ndarray, float | np.ndarray]] = []

    def add(group, expr, lo, hi):
        cons.append((group, ca.vec(expr), lo, hi))

    dyn = model.dynamics.map(N)(Q, V, A, U, W, ca.repmat(g, 1, N))
    add("dynamics", dyn, 0.0, 0.0)
    add("integration", ca.vertcat(Q[:, 1:] - Q[:, :-1] - h / 2 * (V[:, 1:] + V[:, :-1]), V[:, 1:] - V[:, :-1] - h / 2 * (A[:, 1:] + A[:, :-1])), 0.0, 0.0)
    pose = model.feet_pose.map(N)(Q)
    pl, Rl, pr, Rr = pose
    stance = []
    for k in range(N - 1):
        R = Rl[:, 3 * k : 3 * k + 3]
        stance.append(ca.vertcat(pl[:, k] - ca.DM([0.0, d, 0.0]), R[2, 0], R[2, 1], R[1, 0]))
    add("stance", ca.vertcat(*stance), 0.0, 0.0)
    R0 = Rr[:, 0:3]
    Jl_end = model.feet_jacobian(Q[:, 0])[1]
    Jr_end = model.feet_jacobian(Q[:, N - 1])[1]
    add("swing", ca.vertcat(pr[:, 0] - ca.vertcat(-L, -d, 0.0), R0[2, 0], R0[2, 1], R0[1, 0], Jl_end @ V[:, 0], Jr_end @ V[:, N - 1]), 0.0, 0.0)
    add("swing", pr[2, 1 : N - 1].T, 0.0, np.inf)
    add("swing", pr[1, 1 : N - 1].T, -np.inf, d - 2 * hy - 0.005)
    add("swing", pr[2, (N - 1) // 2] - par["clearance"], 0.0, np.inf)
    M = ca.DM(model.mirror)
    ex = ca.DM.zeros(n)
    ex[0] = 1.0
    add("periodic", ca.vertcat(Q[:, N - 1] - M @ Q[:, 0] - L * ex, V[:, N - 1] - M @ V[:, 0]), 0.0, 0.0)
    mu_p = mu / np.sqrt(2.0)
    fx, fy, fz, mx, my, mz = (W[i, :] for i in range(6))
    cone = ca.vertcat(fx - mu_p * fz, -fx - mu_p * fz, fy - mu_p * fz, -fy - mu_p * fz, mx - hy * fz, -mx - hy * fz, my - hx * fz, -my - hx * fz, mz - mu * min(hx, hy) * fz, -mz - mu * min(hx, hy) * fz)
    add("contact", cone, -np.inf, 0.0)
    act = list(model.actuated)
    P = U * V[act, :]
    if st.power:
        add("power", P, -np.inf, np.inf)  # bounds set per problem
    if st.motor_lines:
        s = ca.repmat(par["motor_slope"], 1, N)
        add("motor_line", ca.vertcat(U + s * V[act, :], U - s * V[act, :], -U + s * V[act, :], -U - s * V[act, :]), -np.inf, np.inf)
    f = _cost(model, st, par, Q, A, U, W, P, h, N)
    return _pack(cons, lay, x, p, f)


def _cost(model, st, par, Q, A, U, W, P, h, N):
    c = np.full(N, 1.0)
    c[0] = c[-1] = 0.5
    c = ca.DM(c).T * h  # trapezoid weights
    L = par["L"]
    mg = model.mass_kg * GRAVITY_M_S2
    f = ACCEL_SMOOTHING * ca.sum2(ca.sum1((A[:, 1:] - A[:, :-1]) ** 2)) * h
    if Cost.TORQUE_SQUARED in st.costs:
        f += par["w_torque"] * ca.sum2(c * ca.sum1(U**2))
    if Cost.JOULE in st.costs:
        f += par["w_joule"] / L * ca.sum2(c * ca.sum1(ca.repmat(par["joule"], 1, N) * U**2))
    if Cost.SPECIFIC_RESISTANCE in st.costs:
        f += par["w_specific"] / (mg * L) * ca.sum2(c * ca.sum1(ca.sqrt(P**2 + POWER_SMOOTHING_W2)))
    if Cost.BALANCE in st.costs:
        com = model.com.map(N)(Q)
        d = model.half_spacing_m
        fz = W[2, :]
        # fz (GCoM - CoP) = fz (c_xy - p_sole_xy) - (-m_y, m_x); scaled by (m g)^2, divided by the step length
        ex = fz * com[0, :] + W[4, :]
        ey = fz * (com[1, :] - d) - W[3, :]
        f += par["w_balance"] / L * ca.sum2(c * (ex**2 + ey**2)) / mg**2
    return f


def _pack(cons, lay, x, p, f):
    gs, lbg, ubg, off = [], [], [], 0
    for group, expr, lo, hi in cons:
        k = expr.shape[0]
        lay.groups.setdefault(group, []).append((off, k))
        gs.append(expr)
        lbg.append(np.broadcast_to(np.asarray(lo, float), (k,)))
        ubg.append(np.broadcast_to(np.asarray(hi, float), (k,)))
        off += k
    return {"x": x, "p": p, "f": f, "g": ca.vertcat(*gs)}, lay, np.concatenate(lbg), np.concatenate(ubg)
