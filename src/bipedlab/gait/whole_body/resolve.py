r"""A warm re-solve as a parametric step: :func:`resolve_whole_body_gait`.

From a solved neighbour's primal-dual point :math:`(x^*, \lambda^*)` (parameters
:math:`p_0`: speed, step time, slope, ...) the KKT conditions of an active set (the
equalities, and the inequality rows and variable bounds whose multiplier exceeds their
slack) are solved for the new parameters :math:`p_1` by Newton's method:

.. math::
    \begin{pmatrix} H & J_A^T \\ J_A & 0 \end{pmatrix}
    \begin{pmatrix} \Delta x \\ \Delta\lambda_A \end{pmatrix}
    = -\begin{pmatrix} \nabla f + J_A^T \lambda_A \\ g_A - b_A \end{pmatrix}

with :math:`H` the Lagrangian Hessian and :math:`J_A` the active rows (fixed variables
eliminated). Its first step, from :math:`(x^*, \lambda^*)` where the residual is
:math:`\partial r / \partial p \, \Delta p`, is the tangential predictor
:math:`\Delta x = (\mathrm{d}x / \mathrm{d}p) \Delta p` of parametric sensitivity; the
correctors are Newton steps on the same factorization while it contracts. A violated
inactive row or bound joins the active set, an active one whose multiplier changed sign
leaves it. The step is accepted at IPOPT's tolerances (constraint violation, scaled dual
infeasibility; complementarity is exact on an active set); otherwise the re-solve falls
back to IPOPT's warm start from the neighbour.

The KKT matrix is factorized by QDLDL (a sparse LDL^T without pivoting, for quasi-definite
matrices) with a static regularization (:data:`REGULARIZATION`) removed by iterative
refinement. Its pattern spans every variable and row (a fixed variable or an inactive row
gets a unit diagonal and zeroed couplings), so its ordering and symbolic factorization are
made once per compiled structure, whatever the active set. This needs a non-singular KKT
matrix: each stance sole constrained once (:mod:`~bipedlab.gait.whole_body.transcription`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Mapping

import casadi as ca
import numpy as np
import qdldl
import scipy.sparse as sp

from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body.options import WholeBodyOptions
from bipedlab.gait.whole_body.problem import IPOPT_OPTIONS, Compiled, WholeBodyProblem, build_whole_body_gait
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.gait.whole_body.solve import _result, solve_whole_body_gait

REGULARIZATION = 1e-8  # static regularization of the KKT's (1,1) and (2,2) blocks, +- this
REFINEMENTS = 3  # iterative-refinement steps per KKT solve (undo the regularization)
MAX_STEPS = 16  # KKT solves at most: the predictor, then the correctors
MAX_FACTORIZATIONS = 6  # each active-set change costs one
CONTRACTION = 0.25  # a corrector on an old factorization must cut the residual at least so, else refactorize
TOL = IPOPT_OPTIONS["ipopt.tol"]
CONSTR_VIOL_TOL = IPOPT_OPTIONS["ipopt.constr_viol_tol"]
DUAL_SCALE_MAX = 100.0  # IPOPT's s_max: dual infeasibility scaled by max(1, mean |multiplier| / s_max)
STATUS = "Parametric_Step"


@dataclass(frozen=True, eq=False)
class KktPattern:
    """The full KKT pattern of one compiled structure and the functions that fill it.

    Attributes:
        hess: ``nlp_hess_l(x, p, lam_f, lam_g)`` (upper triangle).
        jac: ``nlp_jac_g(x, p) -> (g, J)``.
        residual: ``(x, p, lam_g) -> (g, grad f + J^T lam_g, f)``.
        h_rows, h_cols, j_rows, j_cols: the nonzeros of H and J.
        h_pos, j_pos, d_pos: where H's, J^T's nonzeros and the diagonal go in the KKT's data.
        indptr, indices: the KKT's upper triangle, CSC, (nx + ng) square.
        solver: QDLDL on that pattern (numeric refactorization only).
    """

    hess: ca.Function
    jac: ca.Function
    residual: ca.Function
    h_rows: np.ndarray
    h_cols: np.ndarray
    j_rows: np.ndarray
    j_cols: np.ndarray
    h_pos: np.ndarray
    j_pos: np.ndarray
    d_pos: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    solver: qdldl.Solver

    def matrix(self, data: np.ndarray) -> sp.csc_matrix:
        size = self.indptr.size - 1
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(size, size))


_PATTERNS: dict[int, KktPattern] = {}


def kkt_pattern(c: Compiled) -> KktPattern:
    """The (cached) :class:`KktPattern` of a compiled structure."""
    if id(c) in _PATTERNS:
        return _PATTERNS[id(c)]
    x, p, f, g = (c.nlp[k] for k in ("x", "p", "f", "g"))
    lam = ca.SX.sym("lam", g.shape[0])
    residual = ca.Function("kkt_residual", [x, p, lam], [g, ca.gradient(f, x) + ca.jtimes(g, x, lam, True), f])
    hess, jac = c.solver.get_function("nlp_hess_l"), c.solver.get_function("nlp_jac_g")
    nx, ng = x.shape[0], g.shape[0]
    h_rows, h_cols = (np.asarray(v, np.int64) for v in hess.sparsity_out(0).get_triplet())
    j_rows, j_cols = (np.asarray(v, np.int64) for v in jac.sparsity_out(1).get_triplet())
    # the upper triangle: H (row <= col), J^T at (x col, nx + g row), and the whole diagonal
    rows = np.concatenate([h_rows, j_cols, np.arange(nx + ng)])
    cols = np.concatenate([h_cols, nx + j_rows, np.arange(nx + ng)])
    tag = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(nx + ng, nx + ng))
    tag.sum_duplicates()
    tag.sort_indices()
    key = cols * (nx + ng) + rows  # column-major order of the CSC data
    order = np.repeat(np.arange(nx + ng), np.diff(tag.indptr)) * (nx + ng) + tag.indices
    pos = np.searchsorted(order, key)
    nh, nj = h_rows.size, j_rows.size
    data = np.zeros(tag.nnz)
    data[pos[nh + nj :]] = np.r_[np.ones(nx), -np.ones(ng)]  # a quasi-definite start; the ordering is the pattern's
    solver = qdldl.Solver(sp.csc_matrix((data, tag.indices, tag.indptr), shape=tag.shape), upper=True)
    _PATTERNS[id(c)] = KktPattern(hess, jac, residual, h_rows, h_cols, j_rows, j_cols, pos[:nh], pos[nh : nh + nj], pos[nh + nj :],
                                  tag.indptr, tag.indices, solver)
    return _PATTERNS[id(c)]


@dataclass(frozen=True)
class ActiveSet:
    """Which rows hold at which bound, which variables are fixed.

    Attributes:
        rows: (ng,) bool, the active constraint rows (every equality among them).
        row_bound: (ng,) the value each active row is held at.
        row_sign: (ng,) +1 at an upper bound, -1 at a lower one, 0 for an equality.
        fixed: (nx,) bool, the variables held at a bound.
        fixed_value: (nx,) their values.
        fixed_sign: (nx,) +1 at the upper bound, -1 at the lower one.
    """

    rows: np.ndarray
    row_bound: np.ndarray
    row_sign: np.ndarray
    fixed: np.ndarray
    fixed_value: np.ndarray
    fixed_sign: np.ndarray


def active_set(prob: WholeBodyProblem, x: np.ndarray, lam_g: np.ndarray, lam_x: np.ndarray) -> ActiveSet:
    """The active set of a neighbour's solution, with ``prob``'s bounds.

    An inequality row or bound is active when its multiplier (CasADi's sign: > 0 at an upper
    bound) exceeds its slack (IPOPT's interior point leaves every inactive one a multiplier
    of about mu / slack)."""
    g = np.array(prob.compiled.g_function(x, prob.p)[0]).ravel()
    eq = prob.lbg == prob.ubg
    upper_g, upper_x = lam_g > 0, lam_x > 0
    slack_g = np.where(upper_g, prob.ubg - g, g - prob.lbg)
    slack_x = np.where(upper_x, prob.ubx - x, x - prob.lbx)
    bound_x = np.where(upper_x, prob.ubx, prob.lbx)
    return _with_free_rows(prob, ActiveSet(rows=eq | (np.abs(lam_g) > slack_g), row_bound=np.where(eq | ~upper_g, prob.lbg, prob.ubg),
                                           row_sign=np.where(eq, 0, np.where(upper_g, 1, -1)), fixed=(np.abs(lam_x) > slack_x) & np.isfinite(bound_x),
                                           fixed_value=bound_x, fixed_sign=np.where(upper_x, 1, -1)))


def _with_free_rows(prob: WholeBodyProblem, act: ActiveSet) -> ActiveSet:
    """``act`` without the rows that hold no free variable: fixed bounds decide them (e.g. a joint at its limit at node 0
    and its mirror at node N-1 make the periodicity row between them dependent); they are still checked at the end."""
    kp = kkt_pattern(prob.compiled)
    free = np.bincount(kp.j_rows, weights=(~act.fixed[kp.j_cols]).astype(float), minlength=act.rows.size) > 0
    return dataclasses.replace(act, rows=act.rows & free)


def _updated(prob: WholeBodyProblem, act: ActiveSet, x: np.ndarray, g: np.ndarray, gl: np.ndarray, lam: np.ndarray, s_d: float) -> ActiveSet | None:
    """``act`` with the violated inactive rows and bounds added and the active ones of wrong-sign multiplier released; None if unchanged."""
    lo_g, hi_g = ~act.rows & (g < prob.lbg - CONSTR_VIOL_TOL), ~act.rows & (g > prob.ubg + CONSTR_VIOL_TOL)
    lo_x, hi_x = ~act.fixed & (x < prob.lbx - CONSTR_VIOL_TOL), ~act.fixed & (x > prob.ubx + CONSTR_VIOL_TOL)
    drop_g = act.rows & (act.row_sign != 0) & (lam * act.row_sign < -TOL * s_d)
    drop_x = act.fixed & (-gl * act.fixed_sign < -TOL * s_d)
    if not (lo_g.any() or hi_g.any() or lo_x.any() or hi_x.any() or drop_g.any() or drop_x.any()):
        return None
    eq = prob.lbg == prob.ubg  # an equality dropped for want of free variables comes back when one is freed
    new = _with_free_rows(prob, ActiveSet(rows=((act.rows | lo_g | hi_g) & ~drop_g) | eq, row_bound=np.where(lo_g, prob.lbg, np.where(hi_g, prob.ubg, act.row_bound)),
                                           row_sign=np.where(lo_g, -1, np.where(hi_g, 1, act.row_sign)), fixed=(act.fixed | lo_x | hi_x) & ~drop_x,
                                           fixed_value=np.where(lo_x, prob.lbx, np.where(hi_x, prob.ubx, act.fixed_value)),
                                           fixed_sign=np.where(lo_x, -1, np.where(hi_x, 1, act.fixed_sign))))
    return None if np.array_equal(new.rows, act.rows) and np.array_equal(new.fixed, act.fixed) else new


@dataclass(frozen=True)
class StepReport:
    """What the parametric step did.

    Attributes:
        accepted: the step met IPOPT's tolerances and kept the active set.
        residuals: the KKT residual (max abs) before each step and after the last.
        reason: why it was not accepted ("" when accepted).
        steps: KKT solves made.
        factorizations: KKT factorizations made.
        evaluations: Hessian and Jacobian evaluations made (an active-set change masks the last ones anew).
        active_set_changes: times the active set changed.
        cost: the objective at the accepted point (nan when not accepted).
        time_s: wall time of the step [s], the KKT pattern's one-time ordering included.
    """

    accepted: bool
    residuals: tuple[float, ...]
    reason: str
    steps: int
    factorizations: int
    evaluations: int
    active_set_changes: int
    cost: float
    time_s: float


def _residual(kp: KktPattern, act: ActiveSet, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(r, g, grad L, f): r = (grad L on the free variables, g - b on the active rows; 0 for fixed variables, inactive rows)."""
    g, gl, f = (np.array(v).ravel() for v in kp.residual(x, p, lam))
    r = np.concatenate([np.where(act.fixed, 0.0, gl), np.where(act.rows, g - act.row_bound, 0.0)])
    return r, g, gl, float(f[0])


def _derivatives(kp: KktPattern, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nonzeros of the Lagrangian Hessian (upper triangle) and of the constraint Jacobian at ``(x, lam)``."""
    return np.array(kp.hess(x, p, 1.0, lam).nonzeros()).ravel(), np.array(kp.jac(x, p)[1].nonzeros()).ravel()


def _kkt(kp: KktPattern, act: ActiveSet, h: np.ndarray, j: np.ndarray) -> sp.csc_matrix:
    """The KKT matrix of ``act`` from those nonzeros (upper triangle); a fixed variable or inactive row: a unit diagonal, no couplings."""
    data = np.zeros(kp.indices.size)
    data[kp.h_pos] = np.where(act.fixed[kp.h_rows] | act.fixed[kp.h_cols], 0.0, h)
    data[kp.j_pos] = np.where(~act.rows[kp.j_rows] | act.fixed[kp.j_cols], 0.0, j)
    data[kp.d_pos] += np.concatenate([act.fixed.astype(float), -(~act.rows).astype(float)])
    return kp.matrix(data)


def _symmetric_product(U: sp.csc_matrix, diag: np.ndarray, y: np.ndarray) -> np.ndarray:
    return U @ y + U.T @ y - diag * y


def _solver(kp: KktPattern, act: ActiveSet, U: sp.csc_matrix):
    """Factorize ``U`` regularized; returns ``solve(rhs)`` on the unregularized matrix (iterative refinement)."""
    reg = np.concatenate([np.where(act.fixed, 0.0, REGULARIZATION), np.where(act.rows, -REGULARIZATION, 0.0)])
    R = U.copy()
    R.data[kp.d_pos] += reg
    kp.solver.update(R, upper=True)
    diag = U.diagonal()

    def solve(rhs: np.ndarray) -> np.ndarray:
        y = kp.solver.solve(rhs)
        for _ in range(REFINEMENTS):
            y += kp.solver.solve(rhs - _symmetric_product(U, diag, y))
        return y

    return solve


def _dual_scale(lam: np.ndarray, lam_x: np.ndarray) -> float:
    """IPOPT's s_d: max(s_max, mean |multiplier|) / s_max."""
    return max(DUAL_SCALE_MAX, (np.abs(lam).sum() + np.abs(lam_x).sum()) / (lam.size + lam_x.size)) / DUAL_SCALE_MAX


def _error(prob: WholeBodyProblem, act: ActiveSet, x: np.ndarray, g: np.ndarray, gl: np.ndarray, s_d: float) -> tuple[float, float]:
    """(constraint violation over every row and bound, scaled dual infeasibility on the free variables)."""
    primal = max(np.maximum(np.maximum(prob.lbg - g, g - prob.ubg), 0.0).max(), np.maximum(np.maximum(prob.lbx - x, x - prob.ubx), 0.0).max())
    return float(primal), float(np.abs(np.where(act.fixed, 0.0, gl)).max()) / s_d


def parametric_step(prob: WholeBodyProblem, neighbour: WholeBodyResult | Mapping[str, np.ndarray]) -> tuple[dict | None, StepReport]:
    """The parametric step from a neighbour's primal-dual solution to ``prob``'s parameters.

    The predictor is a Newton step on the neighbour's active set from its point; the
    correctors reuse that factorization while the residual falls by at least
    :data:`CONTRACTION` per step, else the Hessian and Jacobian are evaluated at the current
    point and refactorized (at most :data:`MAX_FACTORIZATIONS` factorizations in all).
    After each step, an inactive row or bound that is violated joins the active set and an
    active one whose multiplier changed sign leaves it: the last Hessian and Jacobian,
    masked for the new set, are refactorized.

    Args:
        prob: the problem to solve (the neighbour's structure).
        neighbour: a converged :class:`WholeBodyResult` or a mapping with ``x``, ``lam_x``, ``lam_g``.

    Returns:
        (solution, report): ``solution`` {"x", "lam_x", "lam_g", "structure"} when accepted, else None.
    """
    t0 = time.perf_counter()
    sol = neighbour.solution if isinstance(neighbour, WholeBodyResult) else neighbour
    kp = kkt_pattern(prob.compiled)
    x, lam_g, lam_x = (np.asarray(sol[k], float) for k in ("x", "lam_g", "lam_x"))
    act = active_set(prob, x, lam_g, lam_x)
    x = np.where(act.fixed, act.fixed_value, x)
    lam = np.where(act.rows, lam_g, 0.0)
    nx = x.size
    r, g, gl, f = _residual(kp, act, x, prob.p, lam)
    history, reason, factorizations, evaluations, changes = [float(np.abs(r).max())], "", 0, 0, 0
    solve, refactor, derivatives = None, True, None
    for _ in range(MAX_STEPS):
        if refactor:
            if factorizations == MAX_FACTORIZATIONS:
                reason = f"{reason}; {MAX_FACTORIZATIONS} factorizations made"
                break
            if derivatives is None:
                derivatives, evaluations = _derivatives(kp, x, prob.p, lam), evaluations + 1
            solve, factorizations, refactor = _solver(kp, act, _kkt(kp, act, *derivatives)), factorizations + 1, False
        z = solve(-r)
        x, lam = x + z[:nx], lam + z[nx:]
        r, g, gl, f = _residual(kp, act, x, prob.p, lam)
        history.append(float(np.abs(r).max()))
        if not np.isfinite(history[-1]):
            reason = "the KKT solve diverged"
            break
        s_d = _dual_scale(lam, np.where(act.fixed, gl, 0.0))
        new = _updated(prob, act, x, g, gl, lam, s_d)
        if new is not None:  # the active set changed: hold the new one, refactorize
            act, changes, refactor = new, changes + 1, True  # the last derivatives, masked anew
            x, lam = np.where(act.fixed, act.fixed_value, x), np.where(act.rows, lam, 0.0)
            r, g, gl, f = _residual(kp, act, x, prob.p, lam)
            reason = "the active set changed"
            continue
        primal, dual = _error(prob, act, x, g, gl, s_d)
        if primal <= CONSTR_VIOL_TOL and dual <= TOL:
            reason = ""
            break
        reason = f"constraint violation {primal:.3g}, scaled dual infeasibility {dual:.3g}"
        if history[-1] > CONTRACTION * history[-2]:  # the factorization no longer contracts: derivatives at this point
            refactor, derivatives = True, None
    else:
        reason = f"{reason} after {MAX_STEPS} steps"
    report = StepReport(accepted=not reason, residuals=tuple(history), reason=reason, steps=len(history) - 1, factorizations=factorizations,
                        evaluations=evaluations, active_set_changes=changes, cost=float("nan") if reason else f, time_s=time.perf_counter() - t0)
    if reason:
        return None, report
    return {"x": x, "lam_x": np.where(act.fixed, -gl, 0.0), "lam_g": lam, "structure": prob.compiled.structure}, report


def resolve_whole_body_gait(problem: WholeBodyProblem | WholeBodyOptions, neighbour: WholeBodyResult) -> tuple[WholeBodyResult, StepReport]:
    """Re-solve a gait from a solved neighbour by :func:`parametric_step`, or IPOPT's warm start when the step is not accepted.

    Args:
        problem: the problem or its options (the neighbour's structure: robot, nodes, cost and constraint groups).
        neighbour: a converged :class:`WholeBodyResult` of that structure.

    Returns:
        (result, report): the result's ``solver_status`` is :data:`STATUS` for the parametric step, IPOPT's
        otherwise; its ``solve_time_s`` includes a step that was not accepted.

    Raises:
        ConfigError: the neighbour has another structure.
        InfeasibleProblem: the fallback IPOPT solve did not converge.
    """
    prob = problem if isinstance(problem, WholeBodyProblem) else build_whole_body_gait(problem)
    if neighbour.solution.get("structure") != prob.compiled.structure:
        raise ConfigError(f"neighbour gait has structure {neighbour.solution.get('structure')}, the problem {prob.compiled.structure}: a parametric re-solve needs the same", field="neighbour")
    if "lam_g" not in neighbour.solution or "lam_x" not in neighbour.solution:
        raise ConfigError("neighbour gait has no multipliers (lam_g, lam_x): a parametric re-solve needs a solved gait's primal-dual solution", field="neighbour")
    solution, report = parametric_step(prob, neighbour)
    if solution is None:
        fallback = solve_whole_body_gait(prob, warm_start=neighbour)
        return dataclasses.replace(fallback, solve_time_s=fallback.solve_time_s + report.time_s), report
    return _result(prob, solution, STATUS, report.steps, report.time_s, report.cost, True), report
