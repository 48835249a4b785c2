"""The parametric warm re-solve (bipedlab.gait.whole_body.resolve) against IPOPT on the same neighbour, and its fallback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
from bipedlab.gait.whole_body import resolve
from bipedlab.gait.whole_body.resolve import STATUS, active_set, parametric_step, resolve_whole_body_gait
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
