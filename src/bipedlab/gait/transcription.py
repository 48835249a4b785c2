"""Direct collocation of one walking step: decision variables, constraints, cost.

:func:`transcribe` writes the NLP symbolically (CasADi ``SX``) for one problem
*structure* (robot, nodes, collocation, which constraint/cost groups exist);
the numbers that change between neighbouring problems (speed, step time,
friction, cost weights, motor lines, bounds) are parameters or bounds, so one
built solver serves a whole sweep and can be warm started.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from bipedlab.gait.options import Collocation, Cost
from bipedlab.gait.stance_model import StanceModel



@dataclass(frozen=True)
class Structure:
    """What decides the shape of the NLP (the cache key with the robot's masses)."""

    nodes: int
    collocation: Collocation
    free_time: bool
    costs: tuple[Cost, ...]
    motor_lines: bool
    torque_rate: bool
    absolute_angle: bool
    periodic_contact_force: bool
    impact_lift_off: bool
    lifted: bool = False  # root motion and contact force as variables: cheaper Hessian, but more iterations (measured slower)


PARAMS = ("speed", "step_time", "mu", "clearance", "torque_rate", "abs_angle") + tuple(f"w_{c.name.lower()}" for c in Cost)


@dataclass
class Layout:
    """Where every block of variables, parameters and constraints lives."""

    nw: int = 0
    blocks: dict[str, tuple[int, tuple[int, ...]]] = field(default_factory=dict)
    groups: dict[str, list[tuple[int, int]]] = field(default_factory=dict)
    ng: int = 0
    np_: int = 0
    params: dict[str, tuple[int, int]] = field(default_factory=dict)

    def take(self, w: np.ndarray, name: str) -> np.ndarray:
        off, shape = self.blocks[name]
        n = int(np.prod(shape))
        return np.asarray(w[off : off + n]).reshape(shape, order="F").T if len(shape) == 2 else np.asarray(w[off : off + n])


class _Builder:
    def __init__(self) -> None:
        self.layout = Layout()
        self.w: list[ca.SX] = []
        self.g: list[ca.SX] = []
        self.lbg: list[np.ndarray] = []
        self.ubg: list[np.ndarray] = []
        self.p: list[ca.SX] = []

    def var(self, name: str, *shape: int) -> ca.SX:
        x = ca.SX.sym(name, *shape)
        self.layout.blocks[name] = (self.layout.nw, shape)
        self.layout.nw += x.numel()
        self.w.append(ca.vec(x))
        return x

    def par(self, name: str, n: int = 1) -> ca.SX:
        x = ca.SX.sym(name, n)
        self.layout.params[name] = (self.layout.np_, n)
        self.layout.np_ += n
        self.p.append(x)
        return x

    def par_symbol(self, name: str, x: ca.SX) -> ca.SX:
        """Register an existing symbol (e.g. the model's mass scale) as a parameter."""
        self.layout.params[name] = (self.layout.np_, x.numel())
        self.layout.np_ += x.numel()
        self.p.append(x)
        return x

    def con(self, group: str, expr: ca.SX, lb: float | np.ndarray, ub: float | np.ndarray) -> None:
        e = ca.vec(expr)
        n = e.numel()
        if n == 0:
            return
        self.layout.groups.setdefault(group, []).append((self.layout.ng, n))
        self.layout.ng += n
        self.g.append(e)
        self.lbg.append(np.broadcast_to(np.asarray(lb, float), (n,)).copy())
        self.ubg.append(np.broadcast_to(np.asarray(ub, float), (n,)).copy())


def _point_functions(m: StanceModel) -> ca.Function:
    """Everything evaluated at one time point, as one SX function (evaluated per node)."""
    s, sd, sdd, u = (ca.SX.sym(n, k) for n, k in (("s", m.ns), ("sd", m.ns), ("sdd", m.ns), ("u", m.nu)))
    res, f = m.dynamics(s, sd, sdd, u)
    q = m.full_q(s)
    sw = m.foot_xz(q, "swing")
    sw_v = ca.jtimes(sw, s, sd)
    qd_act = ca.vertcat(*[sd[i] for i in m.actuated])
    outs = ca.cse([res, f, sw, sw_v, qd_act * u, qd_act, m.com_xz(s)[0], m.link_pitch(s), u])  # shared subexpressions once
    return ca.Function(
        "point",
        [s, sd, sdd, u, m.scale],
        outs,
        ["s", "sd", "sdd", "u", "mass_scale"],
        ["residual", "force", "swing", "swing_v", "power", "qd_act", "com_x", "pitch", "u_out"],
    )


def _lifted_point_function(m: StanceModel) -> ca.Function:
    """:func:`_point_functions` on the lifted dynamics (extra input ``lift``, 8 per point)."""
    s, sd, sdd, u, lift = (ca.SX.sym(n, k) for n, k in (("s", m.ns), ("sd", m.ns), ("sdd", m.ns), ("u", m.nu), ("lift", 8)))
    res, q = m.lifted_dynamics(s, sd, sdd, u, lift)
    qs = ca.SX.sym("q", m.full.nq)
    sw_f = ca.Function("sw", [qs], [m.foot_xz(qs, "swing")])
    jsw_f = ca.Function("jsw", [qs], [ca.jacobian(m.foot_xz(qs, "swing"), qs)])
    com_f = ca.Function("com", [qs, m.scale], [m.full.com_expr(qs, m.scale)[0]])
    v = ca.vertcat(lift[2:4], sd)
    qd_act = ca.vertcat(*[sd[i] for i in m.actuated])
    return ca.Function(
        "point_lifted",
        [s, sd, sdd, u, lift, m.scale],
        ca.cse([res, lift[6:8], sw_f(q), jsw_f(q) @ v, qd_act * u, qd_act, com_f(q, m.scale), m.link_pitch(s), u]),
    )


def transcribe(m: StanceModel, st: Structure) -> tuple[dict, Layout, np.ndarray, np.ndarray]:
    """The NLP ``{x, p, f, g}`` for ``st``, its layout and the structural constraint bounds."""
    b = _Builder()
    N, ns, nu = st.nodes, m.ns, m.nu
    P = {name: b.par(name) for name in PARAMS}
    joule = b.par("joule", nu)
    slope = b.par("motor_slope", nu)
    b.par_symbol("mass_scale", m.scale)
    S, SD, SDD, U = b.var("s", ns, N), b.var("sd", ns, N), b.var("sdd", ns, N), b.var("u", nu, N)
    hs = st.collocation is Collocation.HERMITE_SIMPSON
    if hs:
        Sm, SDm, SDDm, Um = b.var("s_mid", ns, N - 1), b.var("sd_mid", ns, N - 1), b.var("sdd_mid", ns, N - 1), b.var("u_mid", nu, N - 1)
    T = b.var("T", 1) if st.free_time else P["step_time"]
    v_plus = b.var("v_plus", ns + 2)
    impulse = b.var("impulse", 2)
    h = T / (N - 1)
    L = P["speed"] * T
    if st.lifted:
        point = _lifted_point_function(m)
        LIFT = b.var("lift", 8, N)
        LIFTm = b.var("lift_mid", 8, N - 1) if hs else None
    else:
        point = _point_functions(m)

    def at(k, mid=False):
        if mid:
            args = [Sm[:, k], SDm[:, k], SDDm[:, k], Um[:, k]] + ([LIFTm[:, k]] if st.lifted else [])
        else:
            args = [S[:, k], SD[:, k], SDD[:, k], U[:, k]] + ([LIFT[:, k]] if st.lifted else [])
        return point(*args, m.scale)

    outs = [at(k) for k in range(N)]
    mids = [at(k, True) for k in range(N - 1)] if hs else []
    for o in outs + mids:
        b.con("dynamics", o[0], 0.0, 0.0)
    _collocation(b, st, S, SD, SDD, h, (Sm, SDm, SDDm) if hs else None)
    _path(b, st, m, outs + mids, P, slope, U, h)
    _boundary(b, st, m, S, SD, outs, v_plus, impulse, L, P)
    abs_power = None
    if Cost.SPECIFIC_RESISTANCE in st.costs:  # |u qd| as slack variables a >= +-u qd (exact, smooth)
        abs_power = [b.var("abs_power", nu, N)] + ([b.var("abs_power_mid", nu, N - 1)] if hs else [])
        for A, pts in zip(abs_power, (outs, mids)):
            for k, o in enumerate(pts):
                b.con("abs_power", ca.vertcat(A[:, k] - o[4], A[:, k] + o[4]), 0.0, np.inf)
    cost = _cost(st, m, outs, mids, S, SD, U, (SDm, Um) if hs else None, h, L, P, joule, abs_power)
    nlp = {"x": ca.vertcat(*b.w), "p": ca.vertcat(*b.p), "f": cost, "g": ca.vertcat(*b.g)}
    return nlp, b.layout, np.concatenate(b.lbg), np.concatenate(b.ubg)


def _collocation(b: _Builder, st: Structure, S, SD, SDD, h, mid) -> None:
    for k in range(st.nodes - 1):
        if mid is None:
            b.con("collocation", S[:, k + 1] - S[:, k] - h / 2 * (SD[:, k] + SD[:, k + 1]), 0.0, 0.0)
            b.con("collocation", SD[:, k + 1] - SD[:, k] - h / 2 * (SDD[:, k] + SDD[:, k + 1]), 0.0, 0.0)
            continue
        Sm, SDm, SDDm = mid
        b.con("collocation", Sm[:, k] - (S[:, k] + S[:, k + 1]) / 2 - h / 8 * (SD[:, k] - SD[:, k + 1]), 0.0, 0.0)
        b.con("collocation", SDm[:, k] - (SD[:, k] + SD[:, k + 1]) / 2 - h / 8 * (SDD[:, k] - SDD[:, k + 1]), 0.0, 0.0)
        b.con("collocation", S[:, k + 1] - S[:, k] - h / 6 * (SD[:, k] + 4 * SDm[:, k] + SD[:, k + 1]), 0.0, 0.0)
        b.con("collocation", SD[:, k + 1] - SD[:, k] - h / 6 * (SDD[:, k] + 4 * SDDm[:, k] + SDD[:, k + 1]), 0.0, 0.0)


def _path(b: _Builder, st: Structure, m: StanceModel, points, P, slope, U, h) -> None:
    inf = np.inf
    for k, o in enumerate(points):
        f = o[1]
        b.con("friction", f[1], 0.0, inf)
        b.con("friction", ca.vertcat(f[0] - P["mu"] * f[1], -f[0] - P["mu"] * f[1]), -inf, 0.0)
        b.con("power", o[4], -inf, inf)  # bounds set per problem (P_W)
        if st.motor_lines:
            qd = o[5]
            u = o[8]
            b.con("motor_line", ca.vertcat(u + slope * qd, u - slope * qd, -u + slope * qd, -u - slope * qd), -inf, inf)
        if st.absolute_angle:
            b.con("absolute_angle", ca.vertcat(o[7] - P["abs_angle"], -o[7] - P["abs_angle"]), -inf, 0.0)
    for k in range(1, st.nodes - 1):
        b.con("clearance", points[k][2][1], 0.0, inf)
    mid = (st.nodes - 1) / 2
    k0, k1 = int(np.floor(mid)), int(np.ceil(mid))
    b.con("clearance", (points[k0][2][1] + points[k1][2][1]) / 2 - P["clearance"], 0.0, inf)
    if st.torque_rate:
        for k in range(st.nodes - 1):
            du = U[:, k + 1] - U[:, k]
            b.con("torque_rate", ca.vertcat(du - P["torque_rate"] * h, -du - P["torque_rate"] * h), -inf, 0.0)


def _boundary(b: _Builder, st: Structure, m: StanceModel, S, SD, outs, v_plus, impulse, L, P) -> None:
    inf = np.inf
    R = ca.DM(m.relabel)
    sw_end = outs[-1][2]
    b.con("step", ca.vertcat(sw_end[0] - L, sw_end[1]), 0.0, 0.0)
    b.con("foot_velocity", outs[0][3][1], 0.0, inf)
    b.con("foot_velocity", outs[-1][3][1], -inf, 0.0)
    b.con("impact", m.impact(S[:, -1], SD[:, -1], v_plus, impulse), 0.0, 0.0)
    b.con("periodicity", S[:, 0] - R @ S[:, -1], 0.0, 0.0)
    b.con("periodicity", SD[:, 0] - R @ v_plus[2:], 0.0, 0.0)
    if st.impact_lift_off:
        q = m.full_q(S[:, -1])
        old_stance_v = m.foot_jacobian(q, "stance") @ v_plus
        b.con("lift_off", ca.vertcat(impulse[1], old_stance_v[1]), 0.0, inf)
        b.con("lift_off", ca.vertcat(impulse[0] - P["mu"] * impulse[1], -impulse[0] - P["mu"] * impulse[1]), -inf, 0.0)
    if st.periodic_contact_force:
        b.con("contact_force_periodic", outs[0][1] - outs[-1][1], 0.0, 0.0)


def _quadrature(values, mids, h):
    total = 0
    for k in range(len(values) - 1):
        if mids:
            total += h / 6 * (values[k] + 4 * mids[k] + values[k + 1])
        else:
            total += h / 2 * (values[k] + values[k + 1])
    return total


def _cost(st, m, outs, mids, S, SD, U, mid_vars, h, L, P, joule, abs_power):
    N = st.nodes
    terms = 0
    us = [U[:, k] for k in range(N)]
    ums = [mid_vars[1][:, k] for k in range(N - 1)] if mid_vars else []
    g = m.gravity
    for c in st.costs:
        w = P[f"w_{c.name.lower()}"]
        if c is Cost.TORQUE_SQUARED:
            val = _quadrature([ca.sumsqr(u) for u in us], [ca.sumsqr(u) for u in ums], h)
        elif c is Cost.JOULE:
            val = _quadrature([ca.dot(joule, u**2) for u in us], [ca.dot(joule, u**2) for u in ums], h) / L
        elif c is Cost.SPECIFIC_RESISTANCE:
            A = abs_power[0]
            Am = abs_power[1] if len(abs_power) > 1 else None
            vals = [ca.sum1(A[:, k]) for k in range(N)]
            mvals = [ca.sum1(Am[:, k]) for k in range(N - 1)] if Am is not None else []
            val = _quadrature(vals, mvals, h) / (m.mass * g * P["speed"])
        else:
            val = _quadrature([o[6] ** 2 for o in outs], [o[6] ** 2 for o in mids], h) / L
        terms = terms + w * val
    return terms
