r"""Trapezoidal direct collocation of one periodic whole-body step.

Decision variables per node k = 0..N-1: ``q_k, v_k, a_k`` (n each), ``u_k`` (m), and the
stance sole's wrench ``w_k`` (6, world frame, moment about the sole centre).
Constraints (groups, as named in :attr:`Layout.groups`):

- ``dynamics``: RNEA(q, v, a - g) = B u + J_left^T w at every node;
- ``integration``: trapezoidal q and v between nodes;
- ``stance``: the left sole at rest (linear and angular velocity 0) at nodes 1..N-2; its
  pose is pinned once, at its lift-off (node N-1), by ``periodic`` from the swing sole's
  start, and its rest at nodes 0 and N-1 follows from ``periodic`` and the swing sole's rest
  (a stride pins each sole's pose at its lift-off alike, so a mirrored step is a stride);
- ``swing``: the right sole at (-L, -d, 0), flat, at rest at node 0 and at rest at node N-1
  (impact-free landing), above ground, beside the stance foot, ``clearance`` at mid-step;
- ``periodic``: q_{N-1} = M q_0 + L e_x, v_{N-1} = M v_0 (the next step is the mirror);
- ``contact``: f_z >= 0, the inscribed friction pyramid, the CoP in the sole
  (|m_x| <= h_y f_z, |m_y| <= h_x f_z) and |m_z| <= mu min(h) f_z;
- ``power`` (3.1) and ``motor_line`` (B.9) when asked for.

Each stance sole is constrained once: at rest at every node of its contact, its pose at
one node (its lift-off). Pinning the pose at every node as well made the rows nearly
dependent with the trapezoid (prototype17 at 0.5 m/s: the active Jacobian's smallest
singular value 1.5e-9 of 244, the KKT matrix's condition 4e18, the stance sole's velocity
alternating by 2-4 mm/s node to node; the pose at every node without any rest rows still
4.8e-8); now 2.3e-5, condition 1.7e8. The trapezoid then lets the sole slide between nodes
(0.15 mm at 16 nodes, 1.2 mm at 8; docs/gait.md).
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
    stride: bool = False  # two steps (left, then right stance), periodic modulo the stride's rigid motion

    @property
    def steps(self) -> int:
        return 2 if self.stride else 1


@dataclass
class Layout:
    """Offsets of the variable blocks, parameters and constraint groups.

    ``nodes`` counts every node of the period: a stride has ``2 N`` (node ``N`` repeats node
    ``N - 1``'s instant with the other foot in contact)."""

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
STRIDE_PARAMS = ("start", "land", "period")  # right sole at node 0 and its landing (x, y, cos, sin of the heading); (cos, sin, yaw, x, y, mean pelvis yaw) of the stride


def _param_sizes(m: int, stride: bool = False) -> dict[str, int]:
    sizes = {"L": 1, "T": 1, "g": 3, "mu": 1, "clearance": 1, "w_torque": 1, "w_joule": 1, "w_specific": 1, "w_balance": 1, "joule": m, "motor_slope": m}
    if stride:
        sizes.update(start=4, land=4, period=6)
    return sizes


def transcribe(model: WholeBodyModel, st: Structure) -> tuple[dict, Layout, np.ndarray, np.ndarray]:
    """The NLP ``{x, p, f, g}``, its layout and the structural constraint bounds."""
    n, m, N = model.n, len(model.joints), st.nodes * st.steps
    lay = Layout(n=n, m=m, nodes=N)
    off = 0
    for name, rows in (("q", n), ("v", n), ("a", n), ("u", m), ("w", 6)):
        lay.blocks[name] = (off, rows)
        off += rows * N
    lay.nw = off
    off = 0
    for name, size in _param_sizes(m, st.stride).items():
        lay.params[name] = (off, size)
        off += size
    lay.np_ = off
    x, p = ca.SX.sym("x", lay.nw), ca.SX.sym("p", lay.np_)
    blk = {k: ca.reshape(x[o : o + r * N], r, N) for k, (o, r) in lay.blocks.items()}
    par = {k: p[o : o + s] for k, (o, s) in lay.params.items()}
    return _assemble(model, st, lay, x, p, blk, par)


def _sole_pose(p, R, target):
    """Position, flatness and heading of a sole against ``target`` = (x, y, cos, sin) of its heading."""
    return ca.vertcat(p[0] - target[0], p[1] - target[1], p[2], R[2, 0], R[2, 1], R[1, 0] * target[2] - R[0, 0] * target[3])


def stance_sides(st) -> tuple[str, ...]:
    """The stance side of each step of structure ``st``: a step is on the left sole, a stride's second on the right."""
    return ("left", "right") if st.stride else ("left",)


def stance_dynamics(model, side: str) -> ca.Function:
    """The per-node dynamics residual of a step on the ``side`` sole."""
    return model.dynamics if side == "left" else model.dynamics_right


def _stances(st, par, d):
    """Per step: (stance side, stance sole (x, y, cos, sin), first node)."""
    soles = {"left": ca.vertcat(0.0, d, 1.0, 0.0), "right": par["land"] if st.stride else None}
    return [(side, soles[side], i * st.nodes) for i, side in enumerate(stance_sides(st))]


def _assemble(model, st, lay, x, p, blk, par):
    N, n, K = st.nodes, model.n, lay.nodes
    Q, V, A, U, W = (blk[k] for k in ("q", "v", "a", "u", "w"))
    L, T, g, mu = par["L"], par["T"], par["g"], par["mu"]
    h = T / (N - 1)
    d = model.half_spacing_m
    hx, hy = model.feet["left"].half_size
    cons: list[tuple[str, ca.SX, float | np.ndarray, float | np.ndarray]] = []

    def add(group, expr, lo, hi):
        cons.append((group, ca.vec(expr), lo, hi))

    steps = _stances(st, par, d)
    gs = ca.repmat(g, 1, N)
    add("dynamics", ca.horzcat(*[stance_dynamics(model, side).map(N)(*(B[:, k0 : k0 + N] for B in (Q, V, A, U, W)), gs) for side, _, k0 in steps]), 0.0, 0.0)
    integ = []
    for _, _, k0 in steps:
        q, v, a = Q[:, k0 : k0 + N], V[:, k0 : k0 + N], A[:, k0 : k0 + N]
        integ.append(ca.vertcat(q[:, 1:] - q[:, :-1] - h / 2 * (v[:, 1:] + v[:, :-1]), v[:, 1:] - v[:, :-1] - h / 2 * (a[:, 1:] + a[:, :-1])))
    if st.stride:  # the contact switches at one instant: node N repeats node N - 1's q and v
        integ.append(ca.vertcat(Q[:, N] - Q[:, N - 1], V[:, N] - V[:, N - 1]))
    add("integration", ca.horzcat(*integ) if not st.stride else ca.vertcat(*[ca.vec(e) for e in integ]), 0.0, 0.0)
    pl, Rl, pr, Rr = model.feet_pose.map(K)(Q)
    sole = {"left": (pl, Rl), "right": (pr, Rr)}
    # each stance sole once: its pose at its lift-off, at rest (J v = 0) at every node of its contact.
    # A single step: the left sole at rest at nodes 1..N-2; node N-1 (pose and rest) is the right sole's start by
    # periodicity, node 0 (rest) the right sole's landing. A stride: the left sole's pose at node N-1, at rest at
    # 0..N-1 (its landing, node 2N-1, is node 0 by periodicity); the right sole's pose at node 0 (its lift-off, 2N-1,
    # by periodicity), at rest at 0 (so at 2N-1), at its landing N-1 (N repeats N-1) and at N+1..2N-2.
    Jf = model.feet_jacobian.map(K)(Q)
    jac = {"left": Jf[0], "right": Jf[1]}

    def rest(side, k):
        return jac[side][:, n * k : n * (k + 1)] @ V[:, k]

    stance = []
    for i, (side, target, k0) in enumerate(steps):
        if st.stride and i == 0:
            ps, Rs = sole[side]
            stance.append(_sole_pose(ps[:, N - 1], Rs[:, 3 * (N - 1) : 3 * N], target))
        nodes = range(0, N) if st.stride and i == 0 else range(k0 + 1, k0 + N - 1)
        stance += [rest(side, k) for k in nodes]
    add("stance", ca.vertcat(*stance), 0.0, 0.0)
    start = par["start"] if st.stride else ca.vertcat(-L, -d, 1.0, 0.0)
    add("swing", ca.vertcat(_sole_pose(pr[:, 0], Rr[:, 0:3], start), rest("right", 0), rest("right", N - 1)), 0.0, 0.0)
    for side, target, k0 in steps:
        pw = sole["right" if side == "left" else "left"][0]
        add("swing", pw[2, k0 + 1 : k0 + N - 1].T, 0.0, np.inf)
    for side, target, k0 in steps:  # beside the stance sole (a 5 mm gap), along the stance sole's lateral axis
        pw = sole["right" if side == "left" else "left"][0]
        lateral = (pw[0, k0 + 1 : k0 + N - 1] - target[0]) * -target[3] + (pw[1, k0 + 1 : k0 + N - 1] - target[1]) * target[2]
        add("swing", lateral.T if side == "left" else -lateral.T, -np.inf, -(2 * hy + 0.005))
    for side, target, k0 in steps:
        pw = sole["right" if side == "left" else "left"][0]
        add("swing", pw[2, k0 + (N - 1) // 2] - par["clearance"], 0.0, np.inf)
    add("periodic", _periodic(model, st, par, Q, V, L), 0.0, 0.0)
    if st.stride:  # the walk heads where the pelvis heads on average (a mirrored step's pelvis yaw averages 0 by symmetry)
        wts = np.tile(np.r_[0.5, np.ones(N - 2), 0.5], 2) / (2 * (N - 1))
        add("heading", ca.mtimes(Q[3, :], ca.DM(wts)) - par["period"][5], 0.0, 0.0)
    mu_p = mu / np.sqrt(2.0)
    cone = []
    for side, target, k0 in steps:
        Wk = W[:, k0 : k0 + N]
        c, s = target[2], target[3]
        fx, fy, fz = c * Wk[0, :] + s * Wk[1, :], -s * Wk[0, :] + c * Wk[1, :], Wk[2, :]  # in the stance sole's frame
        mx, my, mz = c * Wk[3, :] + s * Wk[4, :], -s * Wk[3, :] + c * Wk[4, :], Wk[5, :]
        cone.append(ca.vertcat(fx - mu_p * fz, -fx - mu_p * fz, fy - mu_p * fz, -fy - mu_p * fz, mx - hy * fz, -mx - hy * fz, my - hx * fz, -my - hx * fz, mz - mu * min(hx, hy) * fz, -mz - mu * min(hx, hy) * fz))
    add("contact", ca.horzcat(*cone), -np.inf, 0.0)
    act = list(model.actuated)
    P = U * V[act, :]
    if st.power:
        add("power", P, -np.inf, np.inf)  # bounds set per problem
    if st.motor_lines:
        s = ca.repmat(par["motor_slope"], 1, K)
        add("motor_line", ca.vertcat(U + s * V[act, :], U - s * V[act, :], -U + s * V[act, :], -U - s * V[act, :]), -np.inf, np.inf)
    f = _cost(model, st, par, Q, A, U, W, P, h, N, steps)
    return _pack(cons, lay, x, p, f)


def _periodic(model, st, par, Q, V, L):
    """A single step: q_{N-1} = M q_0 + L e_x, v_{N-1} = M v_0 (the mirror); a stride: the end is the start moved by the stride."""
    n = model.n
    q0, v0, qe, ve = Q[:, 0], V[:, 0], Q[:, -1], V[:, -1]
    if not st.stride:
        M = ca.DM(model.mirror)
        ex = ca.DM.zeros(n)
        ex[0] = 1.0
        return ca.vertcat(qe - M @ q0 - L * ex, ve - M @ v0)
    c, s, yaw, tx, ty = (par["period"][i] for i in range(5))
    rq = ca.vertcat(qe[0] - (c * q0[0] - s * q0[1] + tx), qe[1] - (s * q0[0] + c * q0[1] + ty), qe[2:] - q0[2:] - yaw * ca.DM.eye(n)[2:, 3])
    rv = ca.vertcat(ve[0] - (c * v0[0] - s * v0[1]), ve[1] - (s * v0[0] + c * v0[1]), ve[2:] - v0[2:])
    return ca.vertcat(rq, rv)


def _cost(model, st, par, Q, A, U, W, P, h, N, steps):
    c = np.full(N, 1.0)
    c[0] = c[-1] = 0.5
    c = ca.DM(np.tile(c, st.steps)).T * h / st.steps  # trapezoid weights of each step; a stride's cost is per step
    L = par["L"]
    mg = model.mass_kg * GRAVITY_M_S2
    f = 0
    for _, _, k0 in steps:
        Ak = A[:, k0 : k0 + N]
        f += ACCEL_SMOOTHING * ca.sum2(ca.sum1((Ak[:, 1:] - Ak[:, :-1]) ** 2)) * h / st.steps
    K = N * st.steps
    if Cost.TORQUE_SQUARED in st.costs:
        f += par["w_torque"] * ca.sum2(c * ca.sum1(U**2))
    if Cost.JOULE in st.costs:
        f += par["w_joule"] / L * ca.sum2(c * ca.sum1(ca.repmat(par["joule"], 1, K) * U**2))
    if Cost.SPECIFIC_RESISTANCE in st.costs:
        f += par["w_specific"] / (mg * L) * ca.sum2(c * ca.sum1(ca.sqrt(P**2 + POWER_SMOOTHING_W2)))
    if Cost.BALANCE in st.costs:
        com = model.com.map(K)(Q)
        # fz (GCoM - CoP) = fz (c_xy - p_sole_xy) - (-m_y, m_x); scaled by (m g)^2, divided by the step length
        err = []
        for _, target, k0 in steps:
            Wk, ck = W[:, k0 : k0 + N], com[:, k0 : k0 + N]
            fz = Wk[2, :]
            err.append((fz * (ck[0, :] - target[0]) + Wk[4, :]) ** 2 + (fz * (ck[1, :] - target[1]) - Wk[3, :]) ** 2)
        f += par["w_balance"] / L * ca.sum2(c * ca.horzcat(*err)) / mg**2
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
