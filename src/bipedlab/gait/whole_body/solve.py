"""Solving a whole-body gait problem: :func:`solve_whole_body_gait` -> :class:`WholeBodyResult`."""

from __future__ import annotations

import dataclasses
import time
from typing import Mapping

import casadi as ca
import numpy as np

from bipedlab.exceptions import InfeasibleProblem, Interrupted
from bipedlab.gait.blas import SOLVE_BLAS_THREADS, held_blas_threads
from bipedlab.gait.solve import WARM_OPTIONS, _watch_interrupt
from bipedlab.gait.whole_body.options import WholeBodyOptions
from bipedlab.gait.whole_body.problem import IPOPT_OPTIONS, Compiled, WholeBodyProblem, build_whole_body_gait, pack
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.gait.whole_body.stride import stride_of_step

_WARM: dict[int, ca.Function] = {}


def _warm_solver(c: Compiled) -> ca.Function:
    if id(c) not in _WARM:
        _WARM[id(c)] = ca.nlpsol("whole_body_warm", "ipopt", c.nlp, {**IPOPT_OPTIONS, "ipopt.mu_strategy": "monotone", **WARM_OPTIONS, "ipopt.max_iter": c.max_iterations})
    return _WARM[id(c)]


def violations(prob: WholeBodyProblem, x: np.ndarray) -> dict[str, float]:
    """Largest constraint violation per group at ``x`` (and ``bounds`` for the variables)."""
    g = np.array(prob.compiled.g_function(x, prob.p)[0]).ravel()
    over = np.maximum(np.maximum(prob.lbg - g, g - prob.ubg), 0.0)
    out = {grp: float(max(over[o : o + n].max() for o, n in rs)) for grp, rs in prob.layout.groups.items()}
    out["bounds"] = float(np.maximum(np.maximum(prob.lbx - x, x - prob.ubx), 0.0).max())
    return out


def _warm_arrays(warm_start, c: Compiled, prob: WholeBodyProblem) -> dict | None:
    """The primal/dual start of a result (or a mapping with x, lam_x, lam_g) that fits ``c``, else None.

    A mapping with ``x`` alone (a primal start, e.g. a straight step made a stride) comes back as such."""
    if warm_start is None:
        return None
    if isinstance(warm_start, WholeBodyResult):
        if warm_start.solution.get("structure") != c.structure:
            return None
        sol = warm_start.solution
    else:
        sol = warm_start
    if np.size(sol["x"]) != prob.x0.size:
        return None
    if "lam_g" not in sol or "lam_x" not in sol:
        return {"x": np.asarray(sol["x"], float)}
    if np.size(sol["lam_g"]) != prob.lbg.size or np.size(sol["lam_x"]) != prob.x0.size:
        return None
    return sol


def _straight_stride(prob: WholeBodyProblem) -> tuple[WholeBodyResult, np.ndarray]:
    """The straight step of ``prob``'s options solved from the automatic guess, and its stride (the step, then its mirror) as ``prob``'s x."""
    step = solve_whole_body_gait(dataclasses.replace(prob.options, stride=False, turn_rate_rad_s=0.0))
    lay = build_whole_body_gait(step.options).layout
    blocks = stride_of_step({k: lay.take(step.solution["x"], k) for k in ("q", "v", "a", "u", "w")}, step.mirror, step.actuated, step.options.step_length_m)
    return step, np.clip(pack(prob.layout, blocks), prob.lbx, prob.ubx)


def solve_whole_body_gait(problem: WholeBodyProblem | WholeBodyOptions, *, warm_start: WholeBodyResult | Mapping[str, np.ndarray] | None = None) -> WholeBodyResult:
    """Solve one whole-body step with IPOPT.

    Args:
        problem: a built problem or its options.
        warm_start: a converged result of the same structure (robot, nodes, cost and
            constraint groups), e.g. a neighbouring speed, step time or slope: its primal and
            dual solution start IPOPT in warm-start mode. Another structure is ignored.
            A mapping with arrays ``x``, ``lam_x``, ``lam_g`` (a stored gait) works alike
            when its sizes fit; a mapping with ``x`` alone is a primal start (IPOPT's cold mode).

    A stride (``options.stride``) without a warm start starts from the straight step solved
    first and repeated mirrored (:func:`~bipedlab.gait.whole_body.stride.stride_of_step`).
    A straight stride (turn rate 0) is that step itself: the mirrored step is a symmetric
    critical point of the stride problem where IPOPT, started on it, stays in the symmetric
    subspace and did not converge in 500 iterations (prototype17, 0.3 m/s, 0.25 s); the
    result keeps the step's IPOPT status, iterations and time (both solves).

    IPOPT runs with CasADi's OpenBLAS held at :data:`~bipedlab.gait.blas.SOLVE_BLAS_THREADS` threads (:func:`~bipedlab.gait.blas.held_blas_threads`):
    a gait's iterates, cost and solution are the same bits whatever ``OPENBLAS_NUM_THREADS``
    or the machine's core count.

    Raises:
        InfeasibleProblem: IPOPT did not converge (``status``, ``violations``, ``diagnostics``).
        KeyboardInterrupt: Ctrl-C during the solve.
    """
    prob = problem if isinstance(problem, WholeBodyProblem) else build_whole_body_gait(problem)
    c = prob.compiled
    args = dict(p=prob.p, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg, ubg=prob.ubg)
    sol0 = _warm_arrays(warm_start, c, prob)
    extra = {}
    if sol0 is None and prob.options.stride:
        step, x_stride = _straight_stride(prob)
        if prob.options.turn_rate_rad_s == 0.0:
            return result_of_solution(prob, {"x": x_stride, "structure": c.structure}, step.solver_status, step.iterations, step.solve_time_s, step.cost, False)
        sol0, extra = {"x": x_stride}, {"iterations": step.iterations, "solve_time_s": step.solve_time_s}
    warm = sol0 is not None and "lam_g" in sol0
    if warm:
        solver = _warm_solver(c)
        args.update(x0=np.clip(sol0["x"], prob.lbx, prob.ubx), lam_x0=sol0["lam_x"], lam_g0=sol0["lam_g"])
    else:
        solver = c.solver
        args.update(x0=prob.x0 if sol0 is None else np.clip(sol0["x"], prob.lbx, prob.ubx))
    t0 = time.perf_counter()
    with _watch_interrupt() as interrupted, held_blas_threads(SOLVE_BLAS_THREADS):  # the same iterates whatever the machine's BLAS threads (gait.blas)
        sol = solver(**args)
    if interrupted:
        raise Interrupted(interrupted[0])
    solve_time = time.perf_counter() - t0 + extra.get("solve_time_s", 0.0)
    stats = solver.stats()
    x = np.array(sol["x"]).ravel()
    status = str(stats.get("return_status", "unknown"))
    iterations = int(stats.get("iter_count", -1)) + extra.get("iterations", 0)
    if not stats.get("success", False):
        viol = violations(prob, x)
        worst = ", ".join(f"{k} {v:.3g}" for k, v in sorted(viol.items(), key=lambda kv: -kv[1])[:3])
        o = prob.options
        raise InfeasibleProblem(
            f"whole-body gait of {o.robot} at {o.speed_m_s} m/s, step time {o.step_time_s} s, slope {o.slope_deg} deg did not converge: {status}; largest violations: {worst}",
            status=status, violations=viol, diagnostics={"iterations": iterations, "solve_time_s": solve_time},
        )
    solution = {"x": x, "lam_x": np.array(sol["lam_x"]).ravel(), "lam_g": np.array(sol["lam_g"]).ravel(), "structure": c.structure}
    return result_of_solution(prob, solution, status, iterations, solve_time, float(sol["f"]), warm)


def result_of_solution(prob: WholeBodyProblem, solution: dict, status: str, iterations: int, solve_time: float, cost: float, warm: bool) -> WholeBodyResult:
    """The :class:`WholeBodyResult` of a solution of ``prob`` (``x``, multipliers, ``structure``) found by any solver, its largest constraint violation measured here."""
    return WholeBodyResult.from_solution(prob, solution, solver_status=status, iterations=iterations, solve_time_s=solve_time, cost=cost, warm_started=warm,
                                         max_violation=max(violations(prob, solution["x"]).values()))
