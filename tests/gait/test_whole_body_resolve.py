"""The parametric warm re-solve (bipedlab.gait.whole_body.resolve, .kkt) against IPOPT on the same neighbour, its KKT solves, and its fallback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
from bipedlab.gait.whole_body import resolve
from bipedlab.gait.whole_body.kkt import GMRES_TOL, LOW_RANK_MAX_INDICES, ActiveSet, kkt_matrix, kkt_pattern, kkt_solve, sx_derivatives, updated_solve
from bipedlab.gait.whole_body.resolve import STATUS, active_set, factorize_neighbour, parametric_step, resolve_whole_body_gait
from bipedlab.gait.whole_body.solve import violations

FAST = dict(robot="prototype17", speed_m_s=0.3, step_time_s=0.2, nodes=8)
NEIGHBOURS = [dict(speed_m_s=0.32), dict(step_time_s=0.19)]


@pytest.fixture(scope="module")
def base():
    return solve_whole_body_gait(WholeBodyOptions(**FAST))


def _active_jacobian(prob, sol):
    act = active_set(prob, sol["x"], sol["lam_g"], sol["lam_x"])
    J = resolve.kkt_pattern(prob.compiled).jac(sol["x"], prob.p)[1].sparse().toarray()
    return J[act.rows][:, ~act.fixed]


def test_stance_rows_are_independent_at_the_solution(base):
    """Each stance sole constrained once: the active Jacobian (rows that hold a free variable) has full row rank
    (the pose at every node as well left 11 singular values ~1e-9 of 244)."""
    S = np.linalg.svd(_active_jacobian(build_whole_body_gait(base.options), base.solution), compute_uv=False)
    assert S[-1] > 1e-8 * S[0]


@pytest.mark.parametrize("change", NEIGHBOURS, ids=lambda c: next(iter(c)))
def test_parametric_step_matches_ipopt_on_the_neighbour(base, change):
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **change}))
    ipopt = solve_whole_body_gait(prob, warm_start=base)
    sol, report = parametric_step(prob, base)
    assert report.accepted, report.reason
    assert max(violations(prob, sol["x"]).values()) <= resolve.CONSTR_VIOL_TOL
    assert report.cost == pytest.approx(ipopt.cost, rel=1e-5)
    lay = prob.layout
    np.testing.assert_allclose(lay.take(sol["x"], "q"), lay.take(ipopt.solution["x"], "q"), atol=1e-3)  # [rad, m]
    np.testing.assert_allclose(lay.take(sol["x"], "u"), lay.take(ipopt.solution["x"], "u"), atol=0.05)  # [N m]
    assert report.residuals[-1] < report.residuals[1]


def test_resolve_returns_a_converged_result(base):
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **NEIGHBOURS[0]}))
    r, report = resolve_whole_body_gait(prob, base)
    assert report.accepted and r.solver_status == STATUS and r.warm_started and r.converged
    assert r.max_violation <= resolve.CONSTR_VIOL_TOL and r.iterations == report.steps
    again, _ = resolve_whole_body_gait(build_whole_body_gait(base.options), r)  # and back: the base gait
    assert again.cost == pytest.approx(base.cost, rel=1e-5)


def test_a_step_that_is_not_accepted_falls_back_to_ipopt(base, monkeypatch):
    monkeypatch.setattr(resolve, "MAX_STEPS", 1)  # the predictor alone does not meet IPOPT's tolerance
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **NEIGHBOURS[1]}))
    r, report = resolve_whole_body_gait(prob, base)
    assert not report.accepted and report.reason and report.steps == 1
    assert r.solver_status == "Solve_Succeeded" and r.warm_started
    ipopt = solve_whole_body_gait(prob, warm_start=base)
    assert r.cost == pytest.approx(ipopt.cost, rel=1e-9) and r.solve_time_s >= report.time_s


def test_a_neighbour_of_another_structure_is_refused(base):
    other = WholeBodyOptions(**{**FAST, "nodes": 9})
    with pytest.raises(ConfigError, match="structure"):
        resolve_whole_body_gait(other, base)
    primal = dataclasses.replace(base, solution={k: v for k, v in base.solution.items() if k != "lam_g"})
    with pytest.raises(ConfigError, match="multipliers"):
        resolve_whole_body_gait(base.options, primal)


@pytest.fixture(scope="module")
def base_kkt(base):
    return factorize_neighbour(build_whole_body_gait(base.options), base)


@pytest.mark.parametrize("change", NEIGHBOURS, ids=lambda c: next(iter(c)))
def test_a_step_from_the_neighbours_factorization_matches_ipopt(base, base_kkt, change):
    """The neighbour's kept factorization: simplified Newton correctors over its derivatives, no evaluation of the new point's."""
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **change}))
    ipopt = solve_whole_body_gait(prob, warm_start=base)
    sol, report = parametric_step(prob, base, kkt=base_kkt)
    assert report.accepted, report.reason
    assert max(violations(prob, sol["x"]).values()) <= resolve.CONSTR_VIOL_TOL
    assert report.cost == pytest.approx(ipopt.cost, rel=1e-5)
    np.testing.assert_allclose(prob.layout.take(sol["x"], "q"), prob.layout.take(ipopt.solution["x"], "q"), atol=1e-3)  # [rad, m]
    assert report.evaluations <= 1 and report.krylov_iterations <= 4 * report.steps


def _released(prob, act, rows: int, bounds: int) -> ActiveSet:
    """``act`` with its first active inequality rows and fixed variables released (the active-set change of a wrong-sign multiplier)."""
    r, f = act.rows.copy(), act.fixed.copy()
    r[np.flatnonzero(act.rows & (prob.lbg != prob.ubg))[:rows]] = False
    f[np.flatnonzero(act.fixed)[:bounds]] = False
    return dataclasses.replace(act, rows=r, fixed=f)


@pytest.mark.parametrize("rows, bounds", [(1, 0), (1, 2)])  # the base holds 1 active inequality row and 2 bounds
def test_the_low_rank_update_solves_a_changed_active_set(base, base_kkt, rows, bounds):
    """Woodbury's update of the base factorization solves the KKT matrix of another active set over the same derivatives
    as closely as the factorization solves its own (its regularization), and GMRES preconditioned by it converges in as
    few iterations, where the base factorization alone takes about one per changed row."""
    prob = build_whole_body_gait(base.options)
    act = _released(prob, base_kkt.act, rows, bounds)
    U = kkt_matrix(kkt_pattern(prob.compiled), act, base_kkt.h, base_kkt.j)
    K = (U + U.T - sp.diags(U.diagonal())).toarray()
    b = np.random.default_rng(0).standard_normal(U.shape[0])
    K0 = (base_kkt.U + base_kkt.U.T - sp.diags(base_kkt.U.diagonal())).toarray()
    own = np.linalg.norm(K0 @ base_kkt.solve(b) - b)
    pre = updated_solve(base_kkt, act, U)
    assert np.linalg.norm(K @ pre(b) - b) <= 10 * own
    z, iterations, ok = kkt_solve(U, pre, b)
    assert ok and iterations <= kkt_solve(base_kkt.U, base_kkt.solve, b)[1] + 1
    assert np.linalg.norm(K @ z - b) <= 2 * GMRES_TOL * np.linalg.norm(b)
    plain = kkt_solve(U, base_kkt.solve, b)
    assert plain[2] and plain[1] >= iterations + rows + bounds - 1


def test_a_change_past_the_low_rank_bound_asks_for_a_factorization(base, base_kkt):
    prob = build_whole_body_gait(base.options)
    rows = base_kkt.act.rows.copy()
    rows[np.flatnonzero(~rows)[: LOW_RANK_MAX_INDICES + 1]] = True  # inactive inequality rows held (the matrix is not solved)
    act = dataclasses.replace(base_kkt.act, rows=rows)
    assert updated_solve(base_kkt, act, kkt_matrix(kkt_pattern(prob.compiled), act, base_kkt.h, base_kkt.j)) is None


def test_a_factorization_of_another_structure_is_refused(base, base_kkt):
    other = solve_whole_body_gait(WholeBodyOptions(**{**FAST, "nodes": 7}))
    with pytest.raises(ConfigError, match="KKT factorization"):
        resolve_whole_body_gait(other.options, other, kkt=base_kkt)


def _derivative_errors(prob, x, seed):
    kp = kkt_pattern(prob.compiled)
    assert kp.node is not None
    lam = np.random.default_rng(seed).standard_normal(prob.lbg.size)
    (h0, j0), (h1, j1) = sx_derivatives(kp, x, prob.p, lam), kp.node(x, prob.p, lam)
    return np.abs(h1 - h0).max() / np.abs(h0).max(), np.abs(j1 - j0).max() / np.abs(j0).max()


def test_the_per_node_derivatives_are_the_nlps(base):
    """The Hessian and Jacobian from the per-node dynamics kernel and the rest's SX functions are IPOPT's nlp_hess_l and
    nlp_jac_g entry for entry (to round-off), at the solution and at the guess."""
    prob = build_whole_body_gait(base.options)
    for x, seed in ((base.solution["x"], 0), (prob.x0, 1)):
        assert max(_derivative_errors(prob, x, seed)) < 1e-13


def test_the_per_node_derivatives_of_a_stride():
    """A stride: two kernels (left, then right stance), nodes N..2N-1 on the second."""
    prob = build_whole_body_gait(WholeBodyOptions(robot="prototype17", speed_m_s=0.3, step_time_s=0.25, nodes=6, turn_rate_rad_s=0.5, stride=True))
    assert len(kkt_pattern(prob.compiled).node.kernels) == 2
    assert max(_derivative_errors(prob, prob.x0, 2)) < 1e-13


def test_a_numerical_failure_in_the_step_falls_back_to_ipopt(base, monkeypatch):
    """QDLDL refusing the matrix (a RuntimeError) is a step not accepted, with its reason, and IPOPT solves the point."""
    def refuse(*args, **kwargs):
        raise RuntimeError("matrix is not quasi-definite")

    monkeypatch.setattr(resolve, "factorize", refuse)
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **NEIGHBOURS[0]}))
    r, report = resolve_whole_body_gait(prob, base)
    assert not report.accepted and report.reason.startswith("numerical failure: matrix is not quasi-definite")
    assert r.solver_status == "Solve_Succeeded" and r.converged


def test_a_preconditioner_that_gives_nan_is_a_solve_not_converged():
    U = sp.csc_matrix(sp.identity(4))
    z, its, ok = kkt_solve(U, lambda v: np.full_like(v, np.nan), np.ones(4))
    assert not ok and its == 1 and np.all(np.isfinite(z))


def test_the_factorization_budget_is_kept_when_an_active_set_change_needs_one(base, monkeypatch):
    monkeypatch.setattr(resolve, "updated_solve", lambda *a: None)  # every active-set change past the low-rank bound
    monkeypatch.setattr(resolve, "MAX_FACTORIZATIONS", 1)
    prob = build_whole_body_gait(WholeBodyOptions(**{**FAST, **NEIGHBOURS[0]}))
    sol, report = parametric_step(prob, base)  # the step's own factorization spends the budget; the masking needs another
    assert sol is None and report.reason == "1 factorizations made"
