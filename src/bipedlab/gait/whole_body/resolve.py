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

The KKT matrix is factorized by QDLDL (:mod:`~bipedlab.gait.whole_body.kkt`: one pattern per
compiled structure, whatever the active set) and every step solves it by GMRES preconditioned
with the last factorization: the correctors are simplified Newton steps on the derivatives
of that factorization with the current active set's masks. An active-set change of up to
:data:`~bipedlab.gait.whole_body.kkt.LOW_RANK_MAX_INDICES` changed rows and bounds updates that
factorization by Woodbury's low-rank formula (:func:`~bipedlab.gait.whole_body.kkt.updated_solve`);
a larger one refactorizes the matrix on the same derivatives. The derivatives are evaluated and
refactorized only when a corrector contracts the residual by less than :data:`CONTRACTION` or
GMRES does not converge. A numerical failure (a singular update, a matrix QDLDL cannot factor)
is a step not accepted, so the re-solve falls back to IPOPT. The
factorization can be the neighbour's own (:func:`factorize_neighbour`, made once per solved
gait and handed to every re-solve from it): then a re-solve evaluates no derivative and
factorizes nothing unless its correctors stall. This needs a non-singular KKT matrix: each
stance sole constrained once (:mod:`~bipedlab.gait.whole_body.transcription`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body.kkt import ActiveSet, KktFactorization, KktPattern, derivatives, factorize, kkt_matrix, kkt_pattern, kkt_solve, updated_solve
from bipedlab.gait.whole_body.numpy_blas import single_blas_thread
from bipedlab.gait.whole_body.options import WholeBodyOptions
from bipedlab.gait.whole_body.problem import IPOPT_OPTIONS, WholeBodyProblem, build_whole_body_gait
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.gait.whole_body.solve import result_of_solution, solve_whole_body_gait

MAX_STEPS = 30  # KKT solves at most: the predictor, then the correctors
MAX_FACTORIZATIONS = 6  # derivative evaluations and factorizations at most
CONTRACTION = 0.5  # a corrector must cut the residual at least so, else the derivatives are evaluated anew and refactorized
TOL = IPOPT_OPTIONS["ipopt.tol"]
CONSTR_VIOL_TOL = IPOPT_OPTIONS["ipopt.constr_viol_tol"]
DUAL_SCALE_MAX = 100.0  # IPOPT's s_max: dual infeasibility scaled by max(1, mean |multiplier| / s_max)
STATUS = "Parametric_Step"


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
        factorizations: KKT factorizations made (0 from a neighbour's factorization that sufficed).
        evaluations: Hessian and Jacobian evaluations made.
        krylov_iterations: GMRES iterations over all KKT solves (one back-solve with the factorization each).
        active_set_changes: times the active set changed.
        cost: the objective at the accepted point (nan when not accepted).
        time_s: wall time of the step [s].
    """

    accepted: bool
    residuals: tuple[float, ...]
    reason: str
    steps: int
    factorizations: int
    evaluations: int
    krylov_iterations: int
    active_set_changes: int
    cost: float
    time_s: float


def _residual(kp: KktPattern, act: ActiveSet, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(r, g, grad L, f): r = (grad L on the free variables, g - b on the active rows; 0 for fixed variables, inactive rows)."""
    g, gl, f = (np.array(v).ravel() for v in kp.residual(x, p, lam))
    r = np.concatenate([np.where(act.fixed, 0.0, gl), np.where(act.rows, g - act.row_bound, 0.0)])
    return r, g, gl, float(f[0])


def _dual_scale(lam: np.ndarray, lam_x: np.ndarray) -> float:
    """IPOPT's s_d: max(s_max, mean |multiplier|) / s_max."""
    return max(DUAL_SCALE_MAX, (np.abs(lam).sum() + np.abs(lam_x).sum()) / (lam.size + lam_x.size)) / DUAL_SCALE_MAX


def _error(prob: WholeBodyProblem, act: ActiveSet, x: np.ndarray, g: np.ndarray, gl: np.ndarray, s_d: float) -> tuple[float, float]:
    """(constraint violation over every row and bound, scaled dual infeasibility on the free variables)."""
    primal = max(np.maximum(np.maximum(prob.lbg - g, g - prob.ubg), 0.0).max(), np.maximum(np.maximum(prob.lbx - x, x - prob.ubx), 0.0).max())
    return float(primal), float(np.abs(np.where(act.fixed, 0.0, gl)).max()) / s_d


def _start(prob: WholeBodyProblem, neighbour: WholeBodyResult | Mapping[str, np.ndarray]) -> tuple[ActiveSet, np.ndarray, np.ndarray]:
    """The neighbour's active set (with ``prob``'s bounds), its point on it and its multipliers of the active rows."""
    sol = neighbour.solution if isinstance(neighbour, WholeBodyResult) else neighbour
    x, lam_g, lam_x = (np.asarray(sol[k], float) for k in ("x", "lam_g", "lam_x"))
    act = active_set(prob, x, lam_g, lam_x)
    return act, np.where(act.fixed, act.fixed_value, x), np.where(act.rows, lam_g, 0.0)


def factorize_neighbour(prob: WholeBodyProblem, neighbour: WholeBodyResult | Mapping[str, np.ndarray]) -> KktFactorization:
    """The KKT factorization at a solved gait, kept, for :func:`resolve_whole_body_gait` from it to each of its neighbours.

    Args:
        prob: the gait's own problem (its parameters).
        neighbour: its converged result (or a mapping with ``x``, ``lam_x``, ``lam_g``).
    """
    act, x, lam = _start(prob, neighbour)
    return factorize(prob.compiled, act, *derivatives(kkt_pattern(prob.compiled), x, prob.p, lam), keep=True)


@dataclass
class _Counts:
    factorizations: int = 0
    evaluations: int = 0
    krylov: int = 0


def _refactorized(prob: WholeBodyProblem, act: ActiveSet, x: np.ndarray, lam: np.ndarray, n: _Counts) -> KktFactorization:
    n.factorizations, n.evaluations = n.factorizations + 1, n.evaluations + 1
    return factorize(prob.compiled, act, *derivatives(kkt_pattern(prob.compiled), x, prob.p, lam))


def _masked(prob: WholeBodyProblem, fac: KktFactorization, act: ActiveSet, n: _Counts) -> tuple:
    """(factorization, U, precondition): the KKT matrix of ``act`` over ``fac``'s derivatives and its preconditioner:
    ``fac`` updated for the changed rows (:func:`~bipedlab.gait.whole_body.kkt.updated_solve`), or, past that rank, the
    matrix refactorized (the derivatives kept)."""
    U = kkt_matrix(kkt_pattern(prob.compiled), act, fac.h, fac.j)
    pre = updated_solve(fac, act, U)
    if pre is None:
        if n.factorizations >= MAX_FACTORIZATIONS:
            raise _StepFailed(f"{MAX_FACTORIZATIONS} factorizations made")
        n.factorizations += 1
        fac = factorize(prob.compiled, act, fac.h, fac.j)
        pre = fac.solve
    return fac, U, pre


def parametric_step(prob: WholeBodyProblem, neighbour: WholeBodyResult | Mapping[str, np.ndarray], *,
                    kkt: KktFactorization | None = None) -> tuple[dict | None, StepReport]:
    """The parametric step from a neighbour's primal-dual solution to ``prob``'s parameters.

    Every step solves the KKT system of the current active set over the derivatives of the
    factorization at hand (``kkt``, else one made at the neighbour's point with ``prob``'s
    parameters) by GMRES preconditioned with that factorization. The first step is the
    tangential predictor; the correctors are simplified Newton steps. After each step an
    inactive row or bound that is violated joins the active set and an active one whose
    multiplier changed sign leaves it (the factorization updated for the changed rows, or refactorized past that). A
    corrector on an unchanged active set that cuts the residual by less than
    :data:`CONTRACTION`, or a KKT solve that does not converge, has the derivatives
    evaluated at the current point and refactorized (at most :data:`MAX_FACTORIZATIONS`).

    Args:
        prob: the problem to solve (the neighbour's structure).
        neighbour: a converged :class:`WholeBodyResult` or a mapping with ``x``, ``lam_x``, ``lam_g``.
        kkt: the neighbour's factorization (:func:`factorize_neighbour`), None to make one.

    NumPy's and SciPy's OpenBLAS run single-threaded in the step (:mod:`~bipedlab.gait.whole_body.numpy_blas`).

    Returns:
        (solution, report): ``solution`` {"x", "lam_x", "lam_g", "structure"} when accepted, else None.
    """
    t0 = time.perf_counter()
    with single_blas_thread():
        try:
            return _parametric_step(prob, neighbour, kkt)
        except (_StepFailed, np.linalg.LinAlgError, RuntimeError) as exc:  # QDLDL: not quasi-definite; LAPACK: singular
            reason = str(exc) if isinstance(exc, _StepFailed) else f"numerical failure: {exc}"
            return None, StepReport(accepted=False, residuals=(), reason=reason, steps=0, factorizations=0, evaluations=0,
                                    krylov_iterations=0, active_set_changes=0, cost=float("nan"), time_s=time.perf_counter() - t0)


class _StepFailed(Exception):
    """The parametric step cannot go on (its factorization budget is spent)."""


def _joined(reason: str, more: str) -> str:
    return f"{reason}; {more}" if reason else more


def _parametric_step(prob: WholeBodyProblem, neighbour: WholeBodyResult | Mapping[str, np.ndarray], kkt: KktFactorization | None) -> tuple[dict | None, StepReport]:
    t0 = time.perf_counter()
    kp = kkt_pattern(prob.compiled)
    act, x, lam = _start(prob, neighbour)
    nx, n = x.size, _Counts()
    fac = kkt if kkt is not None else _refactorized(prob, act, x, lam, n)
    fac, U, pre = _masked(prob, fac, act, n)
    r, g, gl, f = _residual(kp, act, x, prob.p, lam)
    history, reason, changes, steady = [float(np.abs(r).max())], "", 0, False  # steady: a corrector on the last step's active set
    for _ in range(MAX_STEPS):
        z, its, ok = kkt_solve(U, pre, -r)
        n.krylov += its
        if not ok and n.factorizations < MAX_FACTORIZATIONS:
            fac = _refactorized(prob, act, x, lam, n)
            U, pre = fac.U, fac.solve
            z, its, ok = kkt_solve(U, pre, -r)
            n.krylov += its
        if not ok:
            reason = _joined(reason, f"the KKT solve did not converge in {its} GMRES iterations")
            break
        solved = float(np.abs(r).max())
        x, lam = x + z[:nx], lam + z[nx:]
        r, g, gl, f = _residual(kp, act, x, prob.p, lam)
        history.append(float(np.abs(r).max()))
        if not np.isfinite(history[-1]):
            reason = "the KKT solve diverged"
            break
        s_d = _dual_scale(lam, np.where(act.fixed, gl, 0.0))
        new = _updated(prob, act, x, g, gl, lam, s_d)
        if new is not None:  # the active set changed: hold the new one, the same derivatives masked anew
            act, changes, steady = new, changes + 1, False
            x, lam = np.where(act.fixed, act.fixed_value, x), np.where(act.rows, lam, 0.0)
            fac, U, pre = _masked(prob, fac, act, n)
            r, g, gl, f = _residual(kp, act, x, prob.p, lam)
            reason = "the active set changed"
            continue
        primal, dual = _error(prob, act, x, g, gl, s_d)
        if primal <= CONSTR_VIOL_TOL and dual <= TOL:
            reason = ""
            break
        reason = f"constraint violation {primal:.3g}, scaled dual infeasibility {dual:.3g}"
        if steady and history[-1] > CONTRACTION * solved:  # the derivatives no longer contract: evaluate them here
            if n.factorizations >= MAX_FACTORIZATIONS:
                reason = _joined(reason, f"{MAX_FACTORIZATIONS} factorizations made")
                break
            fac = _refactorized(prob, act, x, lam, n)
            U, pre = fac.U, fac.solve
        steady = True
    else:
        reason = f"{reason} after {MAX_STEPS} steps"
    report = StepReport(accepted=not reason, residuals=tuple(history), reason=reason, steps=len(history) - 1, factorizations=n.factorizations,
                        evaluations=n.evaluations, krylov_iterations=n.krylov, active_set_changes=changes, cost=float("nan") if reason else f,
                        time_s=time.perf_counter() - t0)
    if reason:
        return None, report
    return {"x": x, "lam_x": np.where(act.fixed, -gl, 0.0), "lam_g": lam, "structure": prob.compiled.structure}, report


def resolve_whole_body_gait(problem: WholeBodyProblem | WholeBodyOptions, neighbour: WholeBodyResult, *,
                            kkt: KktFactorization | None = None) -> tuple[WholeBodyResult, StepReport]:
    """Re-solve a gait from a solved neighbour by :func:`parametric_step`, or IPOPT's warm start when the step is not accepted.

    Args:
        problem: the problem or its options (the neighbour's structure: robot, nodes, cost and constraint groups).
        neighbour: a converged :class:`WholeBodyResult` of that structure.
        kkt: the neighbour's KKT factorization (:func:`factorize_neighbour` on the neighbour's own problem), made once
            and shared by the re-solves from it; None: the step factorizes at the neighbour's point.

    Returns:
        (result, report): the result's ``solver_status`` is :data:`STATUS` for the parametric step, IPOPT's
        otherwise; its ``solve_time_s`` includes a step that was not accepted.

    Raises:
        ConfigError: the neighbour (or ``kkt``) has another structure, or the neighbour has no multipliers.
        InfeasibleProblem: the fallback IPOPT solve did not converge.
    """
    prob = problem if isinstance(problem, WholeBodyProblem) else build_whole_body_gait(problem)
    if neighbour.solution.get("structure") != prob.compiled.structure:
        raise ConfigError(f"neighbour gait has structure {neighbour.solution.get('structure')}, the problem {prob.compiled.structure}: a parametric re-solve needs the same", field="neighbour")
    if "lam_g" not in neighbour.solution or "lam_x" not in neighbour.solution:
        raise ConfigError("neighbour gait has no multipliers (lam_g, lam_x): a parametric re-solve needs a solved gait's primal-dual solution", field="neighbour")
    if kkt is not None and kkt.structure != prob.compiled.structure:
        raise ConfigError(f"KKT factorization of structure {kkt.structure}, the problem {prob.compiled.structure}: a parametric re-solve needs the same", field="kkt")
    solution, report = parametric_step(prob, neighbour, kkt=kkt)
    if solution is None:
        fallback = solve_whole_body_gait(prob, warm_start=neighbour)
        return dataclasses.replace(fallback, solve_time_s=fallback.solve_time_s + report.time_s), report
    return result_of_solution(prob, solution, STATUS, report.steps, report.time_s, report.cost, True), report
