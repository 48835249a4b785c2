"""Solving a gait problem: :func:`solve_gait` -> :class:`GaitResult`."""

from __future__ import annotations

import signal
import threading
import time
from contextlib import contextmanager
from typing import Iterator

import casadi as ca
import numpy as np

from bipedlab import interrupts
from bipedlab.exceptions import InfeasibleProblem, Interrupted
from bipedlab.gait.interpolation import fine_grid_residuals
from bipedlab.gait.options import Collocation, GaitOptions
from bipedlab.gait.problem import IPOPT_OPTIONS, Compiled, GaitProblem, build_gait
from bipedlab.gait.result import GaitResult

# Warm start: a small barrier parameter, the previous point pushed 1e-3 inside its
# bounds. Chosen from a grid (mu_init 1e-8..1e-4 x push 1e-9..1e-3) over six
# neighbouring pairs (Model 2 speed +3 %, fixed step time +3 %, Kelly step time
# +3 %; N = 12 and 40): 4-16 iterations against 14-39 cold, the most robust setting.
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-3,
    "ipopt.warm_start_slack_bound_push": 1e-3,
    "ipopt.warm_start_mult_bound_push": 1e-3,
    "ipopt.mu_init": 1e-6,
}

_WARM: dict[int, ca.Function] = {}


def _warm_solver(c: Compiled) -> ca.Function:
    key = id(c)
    if key not in _WARM:
        _WARM[key] = ca.nlpsol("gait_warm", "ipopt", c.nlp, {**IPOPT_OPTIONS, **WARM_OPTIONS})
    return _WARM[key]


@contextmanager
def _watch_interrupt() -> Iterator[list[int]]:
    """Record a SIGINT, or a SIGTERM that the process turns into an interrupt (the CLI's handler), during the IPOPT call.

    CasADi turns the handler's exception into an IPOPT exception (status ``NonIpopt_Exception_Thrown``,
    "KeyboardInterruptException") and returns; the caller re-raises from the record, so an interrupted solve is not
    reported as a failed one. A SIGTERM left at its default (or ignored) is left alone: it ends the process as usual.
    """
    hit: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield hit
        return
    old = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    watched = [sig for sig, h in old.items() if callable(h)]  # Python handlers (the default SIGINT one too), not SIG_DFL / SIG_IGN

    def handler(signum, frame):
        hit.append(signum)
        interrupts.record(signum)
        raise KeyboardInterrupt

    for sig in watched:
        signal.signal(sig, handler)
    try:
        yield hit
    finally:
        for sig in watched:
            signal.signal(sig, old[sig])


def solve_gait(problem: GaitProblem | GaitOptions, *, warm_start: GaitResult | None = None) -> GaitResult:
    """Solve one periodic step with IPOPT.

    Args:
        problem: a built :class:`GaitProblem`, or :class:`GaitOptions` to build one.
        warm_start: a previous result of the same problem structure (e.g. a
            neighbouring speed or step time): its primal and dual solution start
            IPOPT (warm-start mode). A result of another structure is ignored
            (cold start; see ``GaitResult.warm_started``).

    Returns:
        The converged :class:`GaitResult`.

    Raises:
        InfeasibleProblem: IPOPT did not converge; carries ``status`` and the
            largest ``violations`` by constraint group.
        KeyboardInterrupt: Ctrl-C (SIGINT) during the solve.
    """
    prob = problem if isinstance(problem, GaitProblem) else build_gait(problem)
    c = prob.compiled
    args = dict(p=prob.p, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg, ubg=prob.ubg)
    # A result of another structure (nodes, collocation, free/fixed step, cost or
    # constraint groups) cannot seed this one: solve from the automatic guess instead
    # (GaitResult.warm_started tells which happened).
    warm = warm_start is not None and warm_start.solution.get("structure") == c.structure and warm_start.solution["x"].size == prob.x0.size and warm_start.solution["lam_g"].size == prob.lbg.size
    if warm:
        sol0 = warm_start.solution
        solver = _warm_solver(c)
        args.update(x0=np.clip(sol0["x"], prob.lbx, prob.ubx), lam_x0=sol0["lam_x"], lam_g0=sol0["lam_g"])
    else:
        solver = c.solver
        args.update(x0=prob.x0)
    t0 = time.perf_counter()
    with _watch_interrupt() as interrupted:
        sol = solver(**args)
    if interrupted:
        raise Interrupted(interrupted[0])
    solve_time = time.perf_counter() - t0
    stats = solver.stats()
    x = np.array(sol["x"]).ravel()
    status = str(stats.get("return_status", "unknown"))
    converged = bool(stats.get("success", False))
    if not converged:
        viol = violations(prob, x)
        worst = ", ".join(f"{k} {v:.3g}" for k, v in sorted(viol.items(), key=lambda kv: -kv[1])[:3])
        raise InfeasibleProblem(
            f"gait problem for {prob.options.robot} at {prob.options.speed_m_s} m/s did not converge: {status}; largest violations: {worst or 'none'}",
            status=status,
            violations=viol,
            diagnostics={"iterations": int(stats.get("iter_count", -1)), "solve_time_s": solve_time},
        )
    solution = {"x": x, "lam_x": np.array(sol["lam_x"]).ravel(), "lam_g": np.array(sol["lam_g"]).ravel(), "structure": c.structure}
    return _result(prob, solution, status, int(stats.get("iter_count", -1)), solve_time, float(sol["f"]), warm)


def violations(prob: GaitProblem, x: np.ndarray) -> dict[str, float]:
    """Largest constraint violation per group at ``x`` (and ``bounds`` for the variables)."""
    g = np.array(prob.compiled.g_function(x, prob.p)[0]).ravel()
    over = np.maximum(np.maximum(prob.lbg - g, g - prob.ubg), 0.0)
    out = {}
    for group, ranges in prob.compiled.layout.groups.items():
        out[group] = float(max(over[o : o + n].max() for o, n in ranges))
    out["bounds"] = float(np.maximum(np.maximum(prob.lbx - x, x - prob.ubx), 0.0).max())
    return out


def _result(prob: GaitProblem, solution: dict, status: str, iterations: int, solve_time: float, cost: float, warm: bool) -> GaitResult:
    lay, m, x = prob.layout, prob.model, solution["x"]
    hs = prob.options.collocation is Collocation.HERMITE_SIMPSON
    T = prob.step_time(x)
    blocks = {k: lay.take(x, k) for k in ("s", "sd", "sdd", "u")}
    n = prob.options.nodes
    t = np.linspace(0.0, T, n)
    if hs:
        mids = {k: lay.take(x, f"{k}_mid") for k in ("s", "sd", "sdd", "u")}
        t = np.linspace(0.0, T, 2 * n - 1)
        for k in blocks:
            merged = np.empty((2 * n - 1, blocks[k].shape[1]))
            merged[0::2], merged[1::2] = blocks[k], mids[k]
            blocks[k] = merged
    s, sd, sdd, u = blocks["s"], blocks["sd"], blocks["sdd"], blocks["u"]
    force = np.array(prob.compiled.point.map(len(t))(s.T, sd.T, sdd.T, u.T, prob.mass_scale)[1]).T
    q_full, qd_full = _full_coordinates(m, s, sd)
    act = list(m.actuated)
    dyn, kin = fine_grid_residuals(prob, x)
    return GaitResult(
        options=prob.options,
        robot=prob.spec.name,
        t=t,
        q=s[:, act],
        qd=sd[:, act],
        qdd=sdd[:, act],
        u=u,
        power=u * sd[:, act],
        contact_force=force,
        q_full=q_full,
        qd_full=qd_full,
        full_names=m.full.joint_names,
        spec_joint_names=tuple(m.names[i] for i in act),
        converged=True,
        solver_status=status,
        iterations=iterations,
        solve_time_s=solve_time,
        build_time_s=prob.build_time_s,
        cost=cost,
        dynamics_residual=dyn,
        kinematic_residual=kin,
        step_length_m=prob.options.speed_m_s * T,
        step_time_s=T,
        speed_m_s=prob.options.speed_m_s,
        impulse=lay.take(x, "impulse"),
        velocity_after_impact=lay.take(x, "v_plus"),
        solution=solution,
        warm_started=warm,
    )


def _full_coordinates(m, s: np.ndarray, sd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    S, SD = ca.SX.sym("s", m.ns), ca.SX.sym("sd", m.ns)
    q, v = ca.Function("full", [S, SD], [m.full_q(S), m.full_v(S, SD)]).map(len(s))(s.T, sd.T)
    return np.array(q).T, np.array(v).T
