"""Whole-body 3D gait optimization: cold solve, warm re-solve, Talos against Crocoddyl's example.

    python -m benchmarks.gait_whole_body            # 3 repeats
    python -m benchmarks.gait_whole_body --quick    # 1 repeat, no Talos

- prototype17 at 0.5 m/s, 3 steps/s (step 0.167 s), 16 nodes: build, cold solve from the
  automatic guess, warm re-solve from a neighbour (speed +0.02 m/s, step time +5 ms,
  slope +1 deg) from the previous primal-dual solution;
- Talos (example-robot-data's talos_reduced, upper body locked: the legs of Crocoddyl's
  ``talos_legs``), one step at 0.3 m/s with 0.5 s steps, 16 nodes, cold;
- Crocoddyl's own biped walking example on ``talos_legs`` (box-FDDP, its 54-node walking
  problem), run by the interpreter in ``CROCODDYL_PYTHON`` (crocoddyl 3.2.1 needs
  Pinocchio 3; the project's Pinocchio 4 breaks it, docs/gait.md), interleaved with ours;
- where a warm re-solve's time goes: IPOPT's own CPU time in the NLP functions (CasADi SX
  virtual machine: Hessian of the Lagrangian, constraint Jacobian, ...) against the rest
  (MUMPS on the KKT system, IPOPT's bookkeeping), per iteration; and IPOPT's timing
  statistics of each warm re-solve (its KKT solves: MUMPS' symbolic factorization, the
  numeric factorizations, back-solves);
- BLAS threads: the fast variant's cold solve with the caller's OpenBLAS at 1 and 3
  threads (the solve holds its own count, gait/blas.py), and IPOPT called without the hold
  at 1 and 2 threads;
- a turning stride (prototype17, 0.3 m/s, 0.25 s steps, 0.5 rad/s): from the straight step
  made a stride, as ``bipedlab gait --turn-rate`` solves it;
- ``--structure``: the structure-exploiting alternatives of docs/gait.md on the same step,
  none adopted: the NLP in MX mapping the per-node functions (its derivative functions'
  time), the per-node dynamics kernel (residual, Jacobian, Lagrangian Hessian) compiled
  with gcc against CasADi's SX virtual machine; with ``--fatrop`` also fatrop (Riccati
  interior point) on a stage-wise form of the step (:func:`stagewise_nlp`; slow: 0.4-4 s
  CPU per iteration here, up to FATROP_MAX_ITER iterations per solve);
- ``--newton``: Newton's method on the base solution's active-set KKT system with the
  neighbour's parameters (the tangential predictor as its first step), the base's factorized
  KKT matrix reused or a fresh one each step, and that KKT's conditioning (not adopted:
  docs/gait.md).
- ``--resolve``: the parametric warm re-solve (:mod:`bipedlab.gait.whole_body.resolve`) against
  IPOPT's warm re-solve for neighbours at speed +-0.02 m/s and step time +-0.01 s, side by
  side, factorizing at the neighbour's point and from the neighbour's kept factorization,
  with the KKT's conditioning, the compiled residual and the parts of one step timed alone.

The results file keeps earlier runs: each run writes a dated section on top.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "results" / "gait_whole_body.md"
TITLE = "# gait_whole_body\n\n"  # then one dated section per run, the latest first
BASE = dict(robot="prototype17", speed_m_s=0.5, step_time_s=0.167, nodes=16)
NEIGHBOURS = {"speed +0.02 m/s": dict(speed_m_s=0.52), "step time +5 ms": dict(step_time_s=0.172), "slope +1 deg": dict(slope_deg=1.0)}
FATROP_MAX_ITER = 30  # fatrop took 0.4-2 s CPU per iteration here (a 150-iteration budget ran > 15 min): the --structure run stays ~6 min


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


FUNCTION_STATS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def _function_cpu(stats: dict) -> float:
    """CPU seconds IPOPT spent in CasADi's NLP functions during the last call."""
    return sum(float(stats.get(f"t_proc_{k}", 0.0)) for k in FUNCTION_STATS)


def prototype17(repeats: int) -> dict:
    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body.solve import _warm_solver

    prob, build_wall, build_cpu = _timed(lambda: build_whole_body_gait(WholeBodyOptions(**BASE)))
    cold = [_timed(lambda: solve_whole_body_gait(prob)) for _ in range(repeats)]
    base = cold[0][0]
    out = {"build_wall_s": build_wall, "build_cpu_s": build_cpu, "cold_wall_s": statistics.median(c[1] for c in cold),
           "cold_cpu_s": statistics.median(c[2] for c in cold), "cold_iterations": base.iterations, "warm": {}}
    solve_whole_body_gait(build_whole_body_gait(WholeBodyOptions(**{**BASE, "speed_m_s": 0.51})), warm_start=base)  # builds the warm solver once
    for name, change in NEIGHBOURS.items():
        p = build_whole_body_gait(WholeBodyOptions(**{**BASE, **change}))
        runs, fun = [], []
        for _ in range(repeats):
            runs.append(_timed(lambda: solve_whole_body_gait(p, warm_start=base)))
            fun.append(_function_cpu(_warm_solver(p.compiled).stats()))
        out["warm"][name] = {"wall_s": statistics.median(r[1] for r in runs), "cpu_s": statistics.median(r[2] for r in runs), "iterations": runs[0][0].iterations,
                             "function_cpu_s": statistics.median(fun)}
    return out


TIMING_KEYS = ("OverallAlgorithm", "UpdateHessian", "PDSystemSolverTotal", "LinearSystemSymbolicFactorization", "LinearSystemBackSolve", "Function Evaluations")


def _ipopt_timing(solver, args: dict) -> dict[str, float]:
    """IPOPT's own timing statistics (CPU seconds, its first column) of one call, read from its report on fd 1."""
    import ctypes
    import re
    import tempfile

    from bipedlab.gait.blas import SOLVE_BLAS_THREADS, held_blas_threads

    with tempfile.TemporaryFile("w+") as tmp:
        fd = os.dup(1)
        os.dup2(tmp.fileno(), 1)
        try:
            with held_blas_threads(SOLVE_BLAS_THREADS):
                solver(**args)
        finally:
            ctypes.CDLL(None).fflush(None)
            os.dup2(fd, 1)
            os.close(fd)
        tmp.seek(0)
        text = tmp.read()
    out = {}
    for key in TIMING_KEYS:
        m = re.search(rf"^\s*{re.escape(key)}\.*:\s*([0-9.]+)", text, re.M)
        out[key] = float(m.group(1)) if m else float("nan")
    return out


def warm_breakdown(repeats: int) -> dict:
    """Where a warm re-solve's CPU goes, per IPOPT's timing statistics (prototype17 BASE and its neighbours)."""
    import casadi as ca
    import numpy as np

    from bipedlab.gait.solve import WARM_OPTIONS
    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body.problem import IPOPT_OPTIONS

    prob = build_whole_body_gait(WholeBodyOptions(**BASE))
    base = solve_whole_body_gait(prob)
    solver = ca.nlpsol("timed", "ipopt", prob.compiled.nlp, {**IPOPT_OPTIONS, "ipopt.mu_strategy": "monotone", **WARM_OPTIONS,
                                                             "ipopt.print_level": 3, "ipopt.print_timing_statistics": "yes"})
    out = {}
    for name, change in NEIGHBOURS.items():
        nb = build_whole_body_gait(WholeBodyOptions(**{**BASE, **change}))
        args = dict(p=nb.p, lbx=nb.lbx, ubx=nb.ubx, lbg=nb.lbg, ubg=nb.ubg, x0=np.clip(base.solution["x"], nb.lbx, nb.ubx),
                    lam_x0=base.solution["lam_x"], lam_g0=base.solution["lam_g"])
        runs = [_ipopt_timing(solver, args) for _ in range(repeats)]
        out[name] = {k: statistics.median(r[k] for r in runs) for k in TIMING_KEYS} | {"iterations": int(solver.stats()["iter_count"])}
    return out


def breakdown_lines(b: dict) -> list[str]:
    lines = ["", "Where a warm re-solve's CPU goes (IPOPT's `print_timing_statistics`, CPU column; the KKT solves are MUMPS on the "
             "primal-dual system; the symbolic factorization is MUMPS' analysis, once per call):", "",
             "| warm re-solve | iterations | IPOPT total [ms] | NLP functions [ms] | KKT solves [ms] | of it symbolic factorization [ms] | of it back-solves [ms] | numeric factorizations and the rest of the KKT solves [ms] | IPOPT bookkeeping [ms] |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, r in b.items():
        ms = {k: 1e3 * v for k, v in r.items() if k != "iterations"}
        kkt, fun, total = ms["PDSystemSolverTotal"], ms["Function Evaluations"], ms["OverallAlgorithm"]
        rest = kkt - ms["LinearSystemSymbolicFactorization"] - ms["LinearSystemBackSolve"]
        lines.append(f"| {name} | {r['iterations']} | {total:.0f} | {fun:.0f} | {kkt:.0f} | {ms['LinearSystemSymbolicFactorization']:.0f} | {ms['LinearSystemBackSolve']:.0f} | {rest:.0f} | {total - kkt - fun:.0f} |")
    return lines


def threads_check() -> dict:
    """The fast variant's cold solve with the caller's BLAS at 1 and at 3 threads (the solve holds SOLVE_BLAS_THREADS), and, for
    comparison, IPOPT called without the hold at 1 and at 2 threads."""
    import hashlib

    import numpy as np

    from bipedlab.gait.blas import SOLVE_BLAS_THREADS, blas_threads, set_blas_threads
    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait

    fast = dict(robot="prototype17", speed_m_s=0.3, step_time_s=0.2, nodes=8)
    prob = build_whole_body_gait(WholeBodyOptions(**fast))
    before = blas_threads()
    out = {"held": SOLVE_BLAS_THREADS, "held_runs": {}, "free_runs": {}}
    digest = lambda x: hashlib.sha1(np.asarray(x).tobytes()).hexdigest()[:12]
    try:
        for n in (1, 3):
            set_blas_threads(n)
            r = solve_whole_body_gait(prob)
            out["held_runs"][n] = (r.iterations, r.cost, digest(r.solution["x"]))
        for n in (1, 2):
            set_blas_threads(n)
            solver = prob.compiled.solver
            sol = solver(x0=prob.x0, p=prob.p, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg, ubg=prob.ubg)
            out["free_runs"][n] = (int(solver.stats()["iter_count"]), float(sol["f"]), digest(np.array(sol["x"]).ravel()))
    finally:
        if before is not None:
            set_blas_threads(before)
    return out


def threads_lines(t: dict) -> list[str]:
    lines = ["", f"BLAS threads (prototype17 0.3 m/s, 0.2 s, 8 nodes, cold; CasADi's OpenBLAS held at {t['held']} threads in the solve, gait/blas.py):", "",
             "| caller's OpenBLAS threads | held in the solve | iterations | cost | solution digest |", "|---|---|---:|---:|---|"]
    for tag, runs in (("yes", t["held_runs"]), ("no (IPOPT called directly)", t["free_runs"])):
        for n, (it, cost, dg) in runs.items():
            lines.append(f"| {n} | {tag} | {it} | {cost:.9f} | `{dg}` |")
    return lines


def active_set_newton(max_iter: int = 12) -> dict:
    """Newton's method on the KKT system of the base solution's active set (equalities, the inequalities and bounds with
    multipliers > 1e-6), from the base's primal-dual point with the neighbour's parameters: the tangential predictor
    of parametric sensitivity as its first step. Two variants: the base's KKT matrix factorized once and reused
    (a re-solve without a factorization), and a fresh KKT matrix each step (exact Newton, SuperLU). Also the
    base KKT's conditioning: the active Jacobian's rank and smallest singular values, the reduced Hessian's spectrum."""
    import casadi as ca
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl

    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait

    prob = build_whole_body_gait(WholeBodyOptions(**BASE))
    base = solve_whole_body_gait(prob)
    c = prob.compiled
    x, p, f, g = (c.nlp[k] for k in ("x", "p", "f", "g"))
    lam = ca.SX.sym("lam", g.shape[0])
    resid = ca.Function("kkt_residual", [x, p, lam], [g, ca.gradient(f + ca.dot(lam, g), x), f])
    hess, jac = c.solver.get_function("nlp_hess_l"), c.solver.get_function("nlp_jac_g")
    X, LG, LX = (base.solution[k] for k in ("x", "lam_g", "lam_x"))
    eq = prob.lbg == prob.ubg
    act_g, act_x = eq | (np.abs(LG) > 1e-6), np.abs(LX) > 1e-6
    free, rows = np.flatnonzero(~act_x), np.flatnonzero(act_g)
    g0 = np.array(resid(X, prob.p, LG)[0]).ravel()
    upper_g, upper_x = (prob.ubg - g0) < (g0 - prob.lbg), (prob.ubx - X) < (X - prob.lbx)  # the nearer bound is the active one

    def kkt(xk, lk, pk):
        H = hess(xk, pk, 1.0, lk).sparse()
        H = (H + sp.triu(H, 1).T).tocsc()
        J = jac(xk, pk)[1].sparse().tocsr()
        return sp.bmat([[H[free][:, free], J[rows][:, free].T], [J[rows][:, free], None]], format="csc")

    K0 = kkt(X, LG, prob.p)
    nF = free.size
    dense = K0.toarray()
    J = dense[nF:, :nF]
    U, S, Vt = np.linalg.svd(J)
    rank = int((S > 1e-10 * S[0]).sum())
    Z = Vt[int((S > 1e-7 * S[0]).sum()):].T  # null space of the well-determined rows
    ev = np.linalg.eigvalsh(Z.T @ dense[:nF, :nF] @ Z)
    out = {"free": int(nF), "active_rows": int(rows.size), "active_inequalities": int((act_g & ~eq).sum()), "active_bounds": int(act_x.sum()),
           "jac_sv_max": float(S[0]), "jac_sv_small": [float(v) for v in S[-11:]], "jac_rank_1e-10": rank,
           "reduced_hessian_eig": [float(ev[0]), float(ev[-1])], "neighbours": {}}
    groups = {o + i: grp for grp, rs in prob.layout.groups.items() for o, n in rs for i in range(n)}
    out["small_sv_groups"] = sorted({groups[rows[j]] for k in range(1, 12) for j in np.argsort(-np.abs(U[:, -k]))[:6]})
    lu0, t_f0, _ = _timed(lambda: spl.splu(K0, permc_spec="MMD_AT_PLUS_A"))
    out["factor_ms"] = 1e3 * t_f0
    for name, change in NEIGHBOURS.items():
        nb = build_whole_body_gait(WholeBodyOptions(**{**BASE, **change}))
        ref = solve_whole_body_gait(nb, warm_start=base)
        b_act = np.where(upper_g, nb.ubg, nb.lbg)[rows]
        row = {"ipopt_cost": ref.cost, "ipopt_iterations": ref.iterations}
        for variant in ("reused", "exact"):
            xk, lk = X.copy(), np.where(act_g, LG, 0.0)
            xk[act_x] = np.where(upper_x, nb.ubx, nb.lbx)[act_x]
            hist, t0 = [], time.process_time()
            for _ in range(max_iter):
                gk, gl, fk = (np.array(v).ravel() for v in resid(xk, nb.p, lk))
                r = np.r_[gl[free], gk[rows] - b_act]
                hist.append(float(np.abs(r).max()))
                if not np.isfinite(hist[-1]) or hist[-1] < 1e-8 or hist[-1] > 1e6:
                    break
                step = (lu0 if variant == "reused" else spl.splu(kkt(xk, lk, nb.p), permc_spec="MMD_AT_PLUS_A")).solve(-r)
                xk[free] += step[:nF]
                lk[rows] += step[nF:]
            row[variant] = {"residuals": hist, "cpu_s": time.process_time() - t0, "converged": hist[-1] < 1e-8, "cost": float(fk[0]),
                            "max_inactive_violation": float(np.maximum(np.maximum(nb.lbg - gk, gk - nb.ubg), 0.0)[~act_g].max()) if np.isfinite(hist[-1]) else float("nan")}
        out["neighbours"][name] = row
    print(f"active-set newton: {json.dumps(out)}", file=sys.stderr, flush=True)
    return out


def newton_lines(n: dict) -> list[str]:
    lines = ["", f"Active-set Newton from the neighbour's KKT (`--newton`; {n['free']} free variables, {n['active_rows']} active rows of which "
             f"{n['active_inequalities']} inequalities, {n['active_bounds']} active bounds). The active Jacobian's largest singular value "
             f"{n['jac_sv_max']:.0f}, its 11 smallest {n['jac_sv_small'][-1]:.1e} .. {n['jac_sv_small'][0]:.1e} (rows of: {', '.join(n['small_sv_groups'])}); "
             f"the reduced Hessian's eigenvalues {n['reduced_hessian_eig'][0]:.1e} .. {n['reduced_hessian_eig'][1]:.1e}; one SuperLU factorization "
             f"{n['factor_ms']:.0f} ms CPU.", "",
             "| neighbour | IPOPT warm: iterations, cost | base KKT reused: residual per step | converged, cost | fresh KKT each step (exact Newton): residual per step | converged, cost, CPU [s], worst inactive violation |",
             "|---|---|---|---|---|---|"]
    fmt = lambda h: " ".join(f"{v:.0e}" for v in h[:9]) + (" ..." if len(h) > 9 else "")
    for name, r in n["neighbours"].items():
        a, e = r["reused"], r["exact"]
        lines.append(f"| {name} | {r['ipopt_iterations']}, {r['ipopt_cost']:.6f} | {fmt(a['residuals'])} | {'yes' if a['converged'] else 'no'}, {a['cost']:.6g} | "
                     f"{fmt(e['residuals'])} | {'yes' if e['converged'] else 'no'}, {e['cost']:.6f}, {e['cpu_s']:.2f}, {e['max_inactive_violation']:.1e} |")
    return lines


RESOLVE_NEIGHBOURS = {"speed +0.02 m/s": dict(speed_m_s=0.52), "speed -0.02 m/s": dict(speed_m_s=0.48),
                      "step time +0.01 s": dict(step_time_s=0.177), "step time -0.01 s": dict(step_time_s=0.157)}


def _cpu_ms(fn, repeats: int = 9) -> float:
    out = []
    for _ in range(repeats):
        c0 = time.process_time()
        fn()
        out.append(time.process_time() - c0)
    return 1e3 * statistics.median(out)


def parametric_resolve(repeats: int) -> dict:
    """The parametric re-solve (gait.whole_body.resolve) against IPOPT's warm re-solve of the same neighbours, interleaved,
    from the BASE step solved cold: factorizing at the neighbour's point, and from the neighbour's kept factorization
    (factorize_neighbour, made once); each result's constraint violation and cost against IPOPT warm and IPOPT cold (from
    the automatic guess); the KKT's conditioning at the base solution; the compiled residual's compile time; the parts of
    one step timed alone (CPU)."""
    import numpy as np

    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body import kkt as K
    from bipedlab.gait.whole_body import resolve as R
    from bipedlab.gait.whole_body.numpy_blas import single_blas_thread
    from bipedlab.gait.whole_body.solve import violations

    prob = build_whole_body_gait(WholeBodyOptions(**BASE))
    base = solve_whole_body_gait(prob)
    kp, pattern_wall, _ = _timed(lambda: K.kkt_pattern(prob.compiled))
    (_, compile_wall, _) = _timed(kp.residual.wait)  # the compilation started by kkt_pattern (none when cached on disk)
    kernels = kp.node.kernels if kp.node is not None else ()
    for kern in kernels:
        kern.wait()
    fac, _, factorize_cpu = _timed(lambda: R.factorize_neighbour(prob, base))
    act, x, lam = R._start(prob, base)
    h, j = K.derivatives(kp, x, prob.p, lam)
    U = K.kkt_matrix(kp, act, h, j)
    Kd = (U + U.T).toarray() - np.diag(U.diagonal())
    free = np.r_[~act.fixed, act.rows]
    Kd = Kd[np.ix_(free, free)]
    sK = np.linalg.svd(Kd, compute_uv=False)
    J = Kd[int((~act.fixed).sum()):, : int((~act.fixed).sum())]
    sJ = np.linalg.svd(J, compute_uv=False)
    out = {"cold_iterations": base.iterations, "cold_cost": base.cost, "pattern_wall_s": pattern_wall, "kkt_size": int(Kd.shape[0]),
           "kkt_cond": float(sK[0] / sK[-1]), "kkt_sv": [float(sK[0]), float(sK[-1])], "jac_sv": [float(sJ[0]), float(sJ[-1])],
           "jac_rows": int(J.shape[0]), "jac_small": int((sJ < 1e-6 * sJ[0]).sum()), "neighbours": {},
           "residual_compiled": kp.residual.compiled, "residual_compile_wall_s": kp.residual.compile_time_s, "residual_wait_wall_s": compile_wall,
           "kernel_compiled": all(k.compiled for k in kernels) and bool(kernels), "kernel_compile_wall_s": [k.compile_time_s for k in kernels],
           "compiler_flags": " ".join(__import__("bipedlab.gait.whole_body.compiled", fromlist=["FLAGS"]).FLAGS), "factorize_neighbour_cpu_s": factorize_cpu}
    solve_whole_body_gait(build_whole_body_gait(WholeBodyOptions(**{**BASE, "speed_m_s": 0.51})), warm_start=base)  # builds IPOPT's warm solver once
    for name, change in RESOLVE_NEIGHBOURS.items():
        nb = build_whole_body_gait(WholeBodyOptions(**{**BASE, **change}))
        ipopt, fresh, kept = [], [], []
        for _ in range(repeats):
            ipopt.append(_timed(lambda: solve_whole_body_gait(nb, warm_start=base)))
            fresh.append(_timed(lambda: R.resolve_whole_body_gait(nb, base)))
            kept.append(_timed(lambda: R.resolve_whole_body_gait(nb, base, kkt=fac)))
        cold = solve_whole_body_gait(nb)
        ref, lay = ipopt[0][0], nb.layout
        row = {"ipopt_wall_s": statistics.median(t[1] for t in ipopt), "ipopt_cpu_s": statistics.median(t[2] for t in ipopt), "ipopt_iterations": ref.iterations,
               "ipopt_violation": ref.max_violation, "ipopt_cost": ref.cost, "cold_cost": cold.cost}
        for tag, runs in (("fresh", fresh), ("kept", kept)):
            r, rep = runs[0][0]
            row[tag] = {"wall_s": statistics.median(t[1] for t in runs), "cpu_s": statistics.median(t[2] for t in runs), "accepted": rep.accepted, "reason": rep.reason,
                        "steps": rep.steps, "factorizations": rep.factorizations, "evaluations": rep.evaluations, "krylov": rep.krylov_iterations,
                        "changes": rep.active_set_changes, "residuals": list(rep.residuals), "violation": max(violations(nb, r.solution["x"]).values()), "cost": r.cost,
                        "max_dq": float(np.abs(lay.take(r.solution["x"], "q") - lay.take(ref.solution["x"], "q")).max()),
                        "max_du": float(np.abs(lay.take(r.solution["x"], "u") - lay.take(ref.solution["x"], "u")).max())}
        out["neighbours"][name] = row
    rhs = np.random.default_rng(0).standard_normal(U.shape[0])
    nrel = min(int(act.fixed.sum()), K.LOW_RANK_MAX_INDICES)
    fixed = act.fixed.copy()
    fixed[np.flatnonzero(act.fixed)[:nrel]] = False
    released = dataclasses.replace(act, fixed=fixed)  # bounds released: a change of the neighbours' size
    U2 = K.kkt_matrix(kp, released, fac.h, fac.j)
    pre = K.updated_solve(fac, released, U2)
    with single_blas_thread():
        out["parts_cpu_ms"] = {
            "Lagrangian Hessian (SX VM)": _cpu_ms(lambda: kp.hess(x, prob.p, 1.0, lam)),
            "constraint Jacobian (SX VM)": _cpu_ms(lambda: kp.jac(x, prob.p)),
            "Hessian + Jacobian from the per-node dynamics kernel (compiled, mapped over the nodes) and the rest's SX (node_derivatives.py)"
            + ("" if out["kernel_compiled"] else " - kernel not compiled: SX VM"): _cpu_ms(lambda: K.derivatives(kp, x, prob.p, lam)),
            "of it: the mapped kernel alone": _cpu_ms(lambda: kernels[0](x[kp.node.z_index[0]], np.repeat(prob.p[kp.node.g_index][:, None], prob.layout.nodes, 1), lam[kp.node.lam_index[0]])),
            "KKT residual: g, grad f + J^T lam (SX VM)": _cpu_ms(lambda: kp.residual.function(x, prob.p, lam)),
            f"KKT residual, compiled ({out['compiler_flags']})" + ("" if kp.residual.compiled else " - not compiled: SX VM"): _cpu_ms(lambda: kp.residual(x, prob.p, lam)),
            "KKT matrix assembled from them (the active set's masks)": _cpu_ms(lambda: K.kkt_matrix(kp, act, h, j)),
            "QDLDL numeric factorization": _cpu_ms(lambda: K.factorize(prob.compiled, act, h, j)),
            "QDLDL factorization kept (its own ordering and symbolic factorization)": _cpu_ms(lambda: K.factorize(prob.compiled, act, h, j, keep=True)),
            "one back-solve with a factorization": _cpu_ms(lambda: fac.solve(rhs)),
            "one KKT solve, GMRES to 1e-6 (same matrix)": _cpu_ms(lambda: K.kkt_solve(fac.U, fac.solve, rhs)),
            f"low-rank update for {nrel} released bounds (Woodbury, {2 * nrel} back-solves)": _cpu_ms(lambda: K.updated_solve(fac, released, U2)),
            "one KKT solve of the changed matrix, GMRES with that update": _cpu_ms(lambda: K.kkt_solve(U2, pre, rhs)),
        }
    out["released_krylov"] = [K.kkt_solve(U2, pre, rhs)[1], K.kkt_solve(U2, fac.solve, rhs)[1]]
    print(f"parametric re-solve: {json.dumps(out)}", file=sys.stderr, flush=True)
    return out


def resolve_lines(r: dict) -> list[str]:
    compile_note = (f"compiled in this run in {r['residual_compile_wall_s']:.0f} s wall" if r["residual_compile_wall_s"] else "loaded from the disk cache")
    kt = r["kernel_compile_wall_s"]
    compile_note += (f"; the per-node dynamics kernel {'compiled in this run in ' + ', '.join(f'{t:.0f}' for t in kt) + ' s wall' if kt and kt[0] else 'loaded from the disk cache'}"
                     f"{'' if r['kernel_compiled'] else ', NOT in use'}")
    lines = ["", f"Parametric warm re-solve (`--resolve`, gait/whole_body/resolve.py, kkt.py) against IPOPT's warm re-solve of the same neighbour, "
             f"interleaved, from the base step solved cold from the automatic guess ({r['cold_iterations']} iterations, cost {r['cold_cost']:.6f}); "
             f"'fresh': the step factorizes at the neighbour's point; 'kept': from the neighbour's factorization (`factorize_neighbour`, made once, "
             f"{1e3 * r['factorize_neighbour_cpu_s']:.0f} ms CPU, shared by the four). The KKT residual compiled ({r['compiler_flags']}, {compile_note}; "
             f"{'in use' if r['residual_compiled'] else 'NOT in use: SX VM'}). "
             f"KKT at the base solution ({r['kkt_size']} rows: free variables and active rows): singular values {r['kkt_sv'][0]:.3g} .. {r['kkt_sv'][1]:.3g}, "
             f"condition {r['kkt_cond']:.2g}; the active Jacobian ({r['jac_rows']} rows) {r['jac_sv'][0]:.3g} .. {r['jac_sv'][1]:.3g}, "
             f"{r['jac_small']} below 1e-6 of the largest. The KKT pattern (ordering, functions) once per structure: {1e3 * r['pattern_wall_s']:.0f} ms wall.", "",
             "| neighbour | IPOPT warm: wall [ms] | CPU [ms] | iterations | start | parametric: wall [ms] | CPU [ms] | accepted | KKT solves, GMRES iterations, factorizations, "
             "Hessian + Jacobian evaluations, active-set changes | constraint violation | cost - IPOPT warm | cost - IPOPT cold | max abs q, u - IPOPT warm [rad or m, N m] |",
             "|---|---:|---:|---:|---|---:|---:|---|---|---:|---:|---:|---|"]
    for name, n in r["neighbours"].items():
        for tag in ("fresh", "kept"):
            m = n[tag]
            lead = f"| {name} | {1e3 * n['ipopt_wall_s']:.0f} | {1e3 * n['ipopt_cpu_s']:.0f} | {n['ipopt_iterations']} |" if tag == "fresh" else "| | | | |"
            lines.append(f"{lead} {tag} | {1e3 * m['wall_s']:.0f} | {1e3 * m['cpu_s']:.0f} | {'yes' if m['accepted'] else 'no (IPOPT fallback: ' + m['reason'] + ')'} | "
                         f"{m['steps']}, {m['krylov']}, {m['factorizations']}, {m['evaluations']}, {m['changes']} | {m['violation']:.1e} | {m['cost'] - n['ipopt_cost']:+.1e} | "
                         f"{m['cost'] - n['cold_cost']:+.3g} | {m['max_dq']:.1e}, {m['max_du']:.1e} |")
    med = lambda f: statistics.median(f(n) for n in r["neighbours"].values())
    lines += ["", f"Medians over the four neighbours: IPOPT warm {1e3 * med(lambda n: n['ipopt_wall_s']):.0f} ms wall / {1e3 * med(lambda n: n['ipopt_cpu_s']):.0f} ms CPU; "
              f"parametric, fresh {1e3 * med(lambda n: n['fresh']['wall_s']):.0f} ms wall / {1e3 * med(lambda n: n['fresh']['cpu_s']):.0f} ms CPU; "
              f"kept {1e3 * med(lambda n: n['kept']['wall_s']):.0f} ms wall / {1e3 * med(lambda n: n['kept']['cpu_s']):.0f} ms CPU (goal: 20 ms).", "",
              "| one part of a parametric step, alone, at the base solution | CPU [ms] |", "|---|---:|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in r["parts_cpu_ms"].items()]
    lines += ["", f"GMRES iterations for that changed matrix: {r['released_krylov'][0]} with the low-rank update, {r['released_krylov'][1]} with the base factorization alone."]
    return lines


def turning(repeats: int) -> dict:
    from bipedlab.gait.whole_body import WholeBodyOptions, solve_whole_body_gait

    opts = WholeBodyOptions(robot="prototype17", speed_m_s=0.3, step_time_s=0.25, nodes=16, turn_rate_rad_s=0.5)
    runs = [_timed(lambda: solve_whole_body_gait(opts)) for _ in range(repeats)]
    r = runs[0][0]
    walk = r.walk(4)
    return {"wall_s": statistics.median(x[1] for x in runs), "cpu_s": statistics.median(x[2] for x in runs), "iterations": r.iterations,
            "cost": r.cost, "status": r.solver_status, "yaw_per_stride_rad": float(walk["q_full"][-1, 3] - walk["q_full"][0, 3]) / 2}


def talos_legs_spec():
    """Talos of example-robot-data with every joint but the legs' fixed (Crocoddyl's talos_legs keeps the same 12),
    in its SRDF's ``half_sitting`` posture (Crocoddyl's start; the importer's nominal pose has straight knees)."""
    import numpy as np
    import pinocchio as pin

    from bipedlab.gait.whole_body.model import build_whole_body_model
    from bipedlab.models import load_robot
    from bipedlab.models.spec import JointType

    dist = metadata.distribution("example-robot-data")
    files = {str(f).replace("\\", "/"): Path(dist.locate_file(f)) for f in dist.files}
    urdf = next(p for k, p in files.items() if k.endswith("talos_data/robots/talos_reduced.urdf"))
    srdf = next(p for k, p in files.items() if k.endswith("talos_data/srdf/talos.srdf"))
    spec = load_robot(str(urdf))
    legs = set(spec.legs["left"]) | set(spec.legs["right"])
    joints = tuple(j if j.name in legs or j.type is JointType.FIXED else dataclasses.replace(j, type=JointType.FIXED, actuated=False) for j in spec.joints)
    full = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    pin.loadReferenceConfigurations(full, str(srdf), False)
    hs = full.referenceConfigurations["half_sitting"]
    pose = {n: float(hs[full.idx_qs[full.getJointId(n)]]) for n in legs}
    spec = dataclasses.replace(spec, name="talos_legs", joints=joints, nominal_pose=pose)
    m = build_whole_body_model(spec)
    sole_z = float(np.array(m.feet_pose(m.nominal_q)[0])[2, 0])
    base = list(spec.nominal_base)
    base[2] -= sole_z  # soles on the ground
    return dataclasses.replace(spec, nominal_base=tuple(base))


def talos_ours(repeats: int) -> dict:
    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body import problem as wp
    from bipedlab.gait.whole_body.model import build_whole_body_model
    from bipedlab.exceptions import InfeasibleProblem

    wp._MODELS["talos_legs"] = build_whole_body_model(talos_legs_spec())
    opts = WholeBodyOptions(robot="talos_legs", speed_m_s=0.3, step_time_s=0.5, nodes=16, clearance_m=0.05)
    prob, build_wall, build_cpu = _timed(lambda: build_whole_body_gait(opts))
    runs = []
    for _ in range(repeats):
        try:
            runs.append(_timed(lambda: solve_whole_body_gait(prob)))
        except InfeasibleProblem as exc:
            return {"build_wall_s": build_wall, "failed": exc.status}
    return {"build_wall_s": build_wall, "build_cpu_s": build_cpu, "cold_wall_s": statistics.median(r[1] for r in runs),
            "cold_cpu_s": statistics.median(r[2] for r in runs), "iterations": runs[0][0].iterations, "nodes": 16}


def crocoddyl_example(repeats: int) -> dict:
    py = os.environ.get("CROCODDYL_PYTHON", sys.executable)
    proc = subprocess.run([py, str(HERE / "_crocoddyl_talos.py"), str(repeats)], capture_output=True, text=True, timeout=1800)
    rows = [json.loads(ln) for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not rows:
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        return {"failed": last}
    return {"nodes": rows[0]["nodes"], "iterations": rows[0]["iterations"], "crocoddyl": rows[0]["crocoddyl"],
            "solve_wall_s": statistics.median(r["solve_s"] for r in rows), "solve_cpu_s": statistics.median(r["solve_cpu_s"] for r in rows),
            "build_wall_s": statistics.median(r["build_s"] for r in rows)}


def stagewise_nlp(prob):
    """The single mirrored step of ``prob`` in fatrop's stage-wise form (the same NLP, reparametrized).

    Stage k holds the state ``(q_k, v_k, a_k)`` and, from stage 1 on, a copy ``(q_0, v_0)``
    carried along for the periodicity at the last stage; its controls are ``d_k = a_{k+1} - a_k``
    (not at the last stage), ``u_k``, ``w_k``. The trapezoid is then explicit:
    ``q_{k+1} = q_k + h v_k + h^2/2 a_k + h^2/4 d_k``, ``v_{k+1} = v_k + h a_k + h/2 d_k``.
    The transcription's other constraints are reused as path constraints (each depends on one
    node); the cost is the torque cost and the smoothing on ``d``. Returns (nlp, lbg, ubg,
    fatrop dims, to_stage(blocks) -> z, from_stage(z) -> blocks).
    """
    import casadi as ca
    import numpy as np

    from bipedlab.gait.options import Cost
    from bipedlab.gait.whole_body import transcription as tr

    model, st, lay = prob.model, prob.compiled.structure, prob.layout
    assert not st.stride and st.costs == (Cost.TORQUE_SQUARED,) and not st.power and not st.motor_lines
    n, m, N = model.n, len(model.joints), st.nodes
    p = ca.SX.sym("p", lay.np_)
    par = {k: p[o : o + s] for k, (o, s) in lay.params.items()}
    h = par["T"] / (N - 1)
    xs = [ca.SX.sym(f"x{k}", 3 * n if k == 0 else 5 * n) for k in range(N)]
    us = [ca.SX.sym(f"u{k}", (n if k < N - 1 else 0) + m + 6) for k in range(N)]
    o = [n if k < N - 1 else 0 for k in range(N)]
    blk = {"q": ca.horzcat(*[x[:n] for x in xs]), "v": ca.horzcat(*[x[n : 2 * n] for x in xs]), "a": ca.horzcat(*[x[2 * n : 3 * n] for x in xs]),
           "u": ca.horzcat(*[u[o[k] : o[k] + m] for k, u in enumerate(us)]), "w": ca.horzcat(*[u[o[k] + m :] for k, u in enumerate(us)])}
    z = ca.vertcat(*[ca.vertcat(x, u) for x, u in zip(xs, us)])
    nlp, lay2, lbg, ubg = tr._assemble(model, st, tr.Layout(n=n, m=m, nodes=N), z, p, blk, par)
    keep = np.ones(nlp["g"].shape[0], bool)
    for grp in ("integration", "periodic"):  # replaced by the stage dynamics and the copy
        for off, k in lay2.groups[grp]:
            keep[off : off + k] = False
    g, lbg, ubg = nlp["g"][np.flatnonzero(keep).tolist()], lbg[keep], ubg[keep]
    stage_of = np.concatenate([np.full(x.shape[0] + u.shape[0], k) for k, (x, u) in enumerate(zip(xs, us))])
    rows, cols = (np.array(a) for a in ca.jacobian(g, z).sparsity().get_triplet())
    row_stage = np.zeros(g.shape[0], int)
    np.maximum.at(row_stage, rows, stage_of[cols])
    M, ex = ca.DM(model.mirror), ca.DM(np.eye(n)[:, 0])
    G, LB, UB, ng = [], [], [], []
    for k in range(N):
        x, u = xs[k], us[k]
        if k < N - 1:
            q, v, a, d = x[:n], x[n : 2 * n], x[2 * n : 3 * n], u[:n]
            nxt = ca.vertcat(q + h * v + h**2 / 2 * a + h**2 / 4 * d, v + h * a + h / 2 * d, a + d, ca.vertcat(q, v) if k == 0 else x[3 * n :])
            G.append(xs[k + 1] - nxt), LB.append(np.zeros(5 * n)), UB.append(np.zeros(5 * n))
        idx = np.flatnonzero(row_stage == k)
        G.append(g[idx.tolist()]), LB.append(lbg[idx]), UB.append(ubg[idx])
        if k == N - 1:
            G.append(ca.vertcat(x[:n] - M @ x[3 * n : 4 * n] - par["L"] * ex, x[n : 2 * n] - M @ x[4 * n :])), LB.append(np.zeros(2 * n)), UB.append(np.zeros(2 * n))
        ng.append(len(idx) + (2 * n if k == N - 1 else 0))
    c = np.full(N, 1.0)
    c[0] = c[-1] = 0.5
    f = tr.ACCEL_SMOOTHING * h * ca.sumsqr(ca.horzcat(*[u[:n] for u in us[:-1]])) + par["w_torque"] * h * ca.sum2(ca.DM(c).T * ca.sum1(blk["u"] ** 2))
    dims = dict(N=N - 1, nx=[x.shape[0] for x in xs], nu=[u.shape[0] for u in us], ng=ng)

    def to_stage(b):
        out = []
        for k in range(N):
            out += [b["q"][k], b["v"][k], b["a"][k]] + ([b["q"][0], b["v"][0]] if k else []) + ([b["a"][k + 1] - b["a"][k]] if k < N - 1 else []) + [b["u"][k], b["w"][k]]
        return np.concatenate(out)

    def from_stage(zv):
        sizes = np.cumsum([0] + [s for x, u in zip(xs, us) for s in (x.shape[0], u.shape[0])])
        parts = [zv[sizes[i] : sizes[i + 1]] for i in range(len(sizes) - 1)]
        X, U = parts[0::2], parts[1::2]
        return {"q": np.array([x[:n] for x in X]), "v": np.array([x[n : 2 * n] for x in X]), "a": np.array([x[2 * n : 3 * n] for x in X]),
                "u": np.array([u[o[k] : o[k] + m] for k, u in enumerate(U)]), "w": np.array([u[o[k] + m :] for k, u in enumerate(U)])}

    return {"x": z, "p": p, "f": f, "g": ca.vertcat(*G)}, np.concatenate(LB), np.concatenate(UB), dims, to_stage, from_stage


def structure(repeats: int, fatrop: bool = False) -> dict:
    """The structure-exploiting alternatives measured on prototype17's step (BASE) and its speed +0.02 m/s neighbour."""
    import casadi as ca
    import numpy as np

    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body import transcription as tr

    prob = build_whole_body_gait(WholeBodyOptions(**BASE))
    nb = build_whole_body_gait(WholeBodyOptions(**{**BASE, **NEIGHBOURS["speed +0.02 m/s"]}))
    base = solve_whole_body_gait(prob)
    warm = [_timed(lambda: solve_whole_body_gait(nb, warm_start=base)) for _ in range(repeats)]
    out = {"ipopt": {"cost": warm[0][0].cost, "iterations": warm[0][0].iterations, "cpu_s": statistics.median(w[2] for w in warm), "base_cost": base.cost}}
    # 1. MX NLP mapping the per-node functions: its derivative functions against the SX ones
    model, st, lay = prob.model, prob.compiled.structure, prob.layout
    x, p = ca.MX.sym("x", lay.nw), ca.MX.sym("p", lay.np_)
    blk = {k: ca.reshape(x[o : o + r * lay.nodes], r, lay.nodes) for k, (o, r) in lay.blocks.items()}
    mx, _, _, _ = tr._assemble(model, st, tr.Layout(n=lay.n, m=lay.m, nodes=lay.nodes), x, p, blk, {k: p[o : o + s] for k, (o, s) in lay.params.items()})
    mx_solver = ca.nlpsol("mx", "ipopt", mx, {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False})
    lam = np.random.default_rng(0).normal(size=prob.lbg.size)
    for tag, s in (("sx", prob.compiled.solver), ("mx", mx_solver)):
        for fn in ("nlp_hess_l", "nlp_jac_g"):
            f = s.get_function(fn)
            args = [prob.x0, prob.p, 1.0, lam][: f.n_in()]
            f(*args)
            out[f"{tag}_{fn}_ms"] = statistics.median(1e3 * _timed(lambda: f(*args))[2] for _ in range(20))
    # 2. the per-node dynamics kernel, SX virtual machine against gcc -O1
    n, nu = model.n, len(model.joints)
    q, v, a, u, w, g, lm = (ca.SX.sym(s, k) for s, k in (("q", n), ("v", n), ("a", n), ("u", nu), ("w", 6), ("g", 3), ("lam", n)))
    zk = ca.vertcat(q, v, a, u, w)
    r = model.dynamics(q, v, a, u, w, g)
    outs = [r, ca.jacobian(r, zk), ca.tril(ca.hessian(ca.dot(lm, r), zk)[0])]
    args = (np.r_[model.nominal_q, np.zeros(2 * n + nu + 6)], np.array([0.0, 0.0, -9.81]), np.ones(n))
    vm = ca.Function("kernel", [zk, g, lm], outs)
    out["kernel_instructions"] = vm.n_instructions()
    out["kernel_vm_ms"] = statistics.median(1e3 * _timed(lambda: vm(*args))[2] for _ in range(50))
    (jit, out["kernel_compile_wall_s"], _) = _timed(lambda: ca.Function("kernel", [zk, g, lm], outs, {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"]}, "jit_cleanup": True}))
    jit(*args)
    out["kernel_jit_ms"] = statistics.median(1e3 * _timed(lambda: jit(*args))[2] for _ in range(50))
    print(f"structure: {json.dumps(out)}", file=sys.stderr, flush=True)
    if not fatrop:
        return out
    # 3. fatrop on the stage-wise form: cold from the automatic guess, then the neighbour from the IPOPT base solution (primal)
    nlp, lbg, ubg, dims, to_stage, from_stage = stagewise_nlp(prob)
    take = lambda z: {k: lay.take(z, k) for k in "qvauw"}
    lbx, ubx = to_stage(take(prob.lbx)), to_stage(take(prob.ubx))
    lbx, ubx = np.nan_to_num(lbx, nan=-np.inf), np.nan_to_num(ubx, nan=np.inf)  # d = inf - inf: free
    (fat, out["fatrop_build_cpu_s"], _) = _timed(lambda: ca.nlpsol("fatrop", "fatrop", nlp, {"structure_detection": "manual", **dims, "equality": list(lbg == ubg), "print_time": False,
                                                                                         "fatrop": {"print_level": 0, "tolerance": 1e-6, "constr_viol_tol": 1e-6, "max_iter": FATROP_MAX_ITER}}))
    for tag, z0, pp in (("cold", to_stage(take(prob.x0)), prob.p), ("warm", to_stage(take(base.solution["x"])), nb.p)):
        sol, _, cpu = _timed(lambda: fat(x0=np.clip(z0, lbx, ubx), p=pp, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg))
        stats = fat.stats()
        blocks = from_stage(np.array(sol["x"]).ravel())
        ref = base if tag == "cold" else warm[0][0]
        print(f"fatrop {tag}: {stats['return_status']}, {stats['iter_count']} iterations, {cpu:.1f} s CPU", file=sys.stderr, flush=True)
        out[f"fatrop_{tag}"] = {"success": bool(stats["success"]), "iterations": int(stats["iter_count"]), "cpu_s": cpu, "cost": float(sol["f"]),
                                "step_cpu_s": float(stats["fatrop"]["compute_sd_time"]), "max_joint_diff_rad": float(np.abs(blocks["q"] - ref.q_full).max())}
    out["fatrop_dims"] = {k: (v if k == "N" else v[1]) for k, v in dims.items()}
    return out


def structure_lines(s: dict) -> list[str]:
    ip = s["ipopt"]
    lines = [
        "", "Structure-exploiting alternatives (`--structure`), prototype17 BASE step and its speed +0.02 m/s neighbour; none adopted (docs/gait.md).", "",
        "| NLP derivative functions, one evaluation [ms CPU] | Lagrangian Hessian | constraint Jacobian |", "|---|---:|---:|",
        f"| SX, one graph (adopted) | {s['sx_nlp_hess_l_ms']:.1f} | {s['sx_nlp_jac_g_ms']:.1f} |",
        f"| MX mapping the per-node functions | {s['mx_nlp_hess_l_ms']:.1f} | {s['mx_nlp_jac_g_ms']:.1f} |", "",
        f"| per-node dynamics kernel (residual, Jacobian, Lagrangian Hessian; {s['kernel_instructions']} SX instructions) | value |", "|---|---:|",
        f"| SX virtual machine, one node [ms CPU] | {s['kernel_vm_ms']:.3f} |",
        f"| compiled (gcc -O1), one node [ms CPU] | {s['kernel_jit_ms']:.3f} |",
        f"| compile time [s wall] | {s['kernel_compile_wall_s']:.1f} |",
    ]
    if "fatrop_cold" not in s:
        return lines + ["", "fatrop on the stage-wise form: not run (`--fatrop`; ~0.4-4 s CPU per iteration here, docs/gait.md has one run's figures)."]
    fc, fw, d = s["fatrop_cold"], s["fatrop_warm"], s["fatrop_dims"]
    return lines + [
        "", f"| solver (stage-wise form for fatrop: N = {d['N']}, nx = {d['nx']}, nu = {d['nu']}) | converged | iterations | CPU [s] | of it: search directions [s] | cost | max joint difference to IPOPT's [rad] |",
        "|---|---|---:|---:|---:|---:|---:|",
        f"| IPOPT, warm re-solve (primal-dual start) | yes | {ip['iterations']} | {ip['cpu_s']:.3f} | | {ip['cost']:.4f} | 0 |",
        f"| fatrop, cold from the automatic guess (IPOPT's cost {ip['base_cost']:.4f}) | {'yes' if fc['success'] else 'no'} | {fc['iterations']} | {fc['cpu_s']:.1f} | {fc['step_cpu_s']:.1f} | {fc['cost']:.4f} | {fc['max_joint_diff_rad']:.3g} |",
        f"| fatrop, neighbour from IPOPT's base solution (primal) | {'yes' if fw['success'] else 'no'} | {fw['iterations']} | {fw['cpu_s']:.1f} | {fw['step_cpu_s']:.1f} | {fw['cost']:.4f} | {fw['max_joint_diff_rad']:.3g} |",
    ]


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if "--talos-once" in argv:  # one whole process (import, build, one cold solve), for whole-process pairing with the Crocoddyl script
        print(json.dumps(talos_ours(1)))
        return
    quick = "--quick" in argv
    repeats = 1 if quick else 3
    flags = "".join(f" {a}" for a in argv if a in ("--quick", "--structure", "--fatrop", "--newton", "--resolve"))
    load = os.getloadavg()[0]
    p17 = prototype17(repeats)
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"## {started}: `python -m benchmarks.gait_whole_body{flags}`", "",
        f"Whole-body 3D gait optimization (CasADi SX + IPOPT/MUMPS, exact Hessian). Command: `python -m benchmarks.gait_whole_body{flags}`; "
        f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs: wall up to ~2.5x CPU), load average {load:.1f} at the start; {datetime.date.today()}; medians of {repeats}.", "",
        "| prototype17, 0.5 m/s, step 0.167 s, N = 16 | wall [s] | CPU [s] | iterations |", "|---|---:|---:|---:|",
        f"| build (symbolic + IPOPT setup) | {p17['build_wall_s']:.2f} | {p17['build_cpu_s']:.2f} | |",
        f"| cold solve from the automatic guess | {p17['cold_wall_s']:.2f} | {p17['cold_cpu_s']:.2f} | {p17['cold_iterations']} |",
    ]
    for name, w in p17["warm"].items():
        lines.append(f"| warm re-solve, {name} | {w['wall_s']:.3f} | {w['cpu_s']:.3f} | {w['iterations']} |")
    lines += ["", "| warm re-solve | CPU per iteration [ms] | in the NLP functions (SX VM) [ms] | rest: MUMPS, IPOPT [ms] |", "|---|---:|---:|---:|"]
    for name, w in p17["warm"].items():
        it = max(w["iterations"], 1)
        lines.append(f"| {name} | {1e3 * w['cpu_s'] / it:.0f} | {1e3 * w['function_cpu_s'] / it:.0f} | {1e3 * (w['cpu_s'] - w['function_cpu_s']) / it:.0f} |")
    lines += breakdown_lines(warm_breakdown(repeats))
    lines += threads_lines(threads_check())
    turn = turning(1)
    lines += ["", "| prototype17 turning stride, 0.3 m/s, step 0.25 s, 0.5 rad/s, N = 16 per step | value |", "|---|---|",
              f"| status, iterations (straight step + stride) | {turn['status']}, {turn['iterations']} |",
              f"| solve wall / CPU [s] | {turn['wall_s']:.1f} / {turn['cpu_s']:.1f} |",
              f"| pelvis yaw per stride [rad] (asked: 2 x 0.5 x 0.25 = 0.25) | {turn['yaw_per_stride_rad']:.4f} |",
              f"| cost (per step) | {turn['cost']:.3f} |"]
    if not quick:
        croc, ours = crocoddyl_example(repeats), talos_ours(repeats)
        lines += ["", "| Talos legs (12 joints) | nodes | iterations | solve wall [s] | solve CPU [s] |", "|---|---:|---:|---:|---:|"]
        if "failed" in croc:
            lines.append(f"| Crocoddyl biped walking example (box-FDDP) | | | not run: {croc['failed']} | |")
        else:
            lines.append(f"| Crocoddyl {croc['crocoddyl']} biped walking example (box-FDDP, 2 steps) | {croc['nodes']} | {croc['iterations']} | {croc['solve_wall_s']:.3f} | {croc['solve_cpu_s']:.3f} |")
        if "failed" in ours:
            lines.append(f"| bipedlab whole-body (IPOPT, one mirrored step, 0.3 m/s) | 16 | | failed: {ours['failed']} | |")
        else:
            lines.append(f"| bipedlab whole-body (IPOPT, one mirrored step, 0.3 m/s) | {ours['nodes']} | {ours['iterations']} | {ours['cold_wall_s']:.3f} | {ours['cold_cpu_s']:.3f} |")
            if "failed" not in croc:
                lines.append(f"\nRatio ours / Crocoddyl (solve CPU): {ours['cold_cpu_s'] / croc['solve_cpu_s']:.1f}x.")
    if "--newton" in argv:
        lines += newton_lines(active_set_newton())
    if "--resolve" in argv:
        lines += resolve_lines(parametric_resolve(repeats))
    if "--structure" in argv:
        lines += structure_lines(structure(repeats, fatrop="--fatrop" in argv))
    lines += ["", f"Load average at the end: {os.getloadavg()[0]:.1f}."]
    OUT.parent.mkdir(exist_ok=True)
    earlier = OUT.read_text().removeprefix(TITLE).lstrip("\n") if OUT.exists() else ""
    if earlier and not earlier.startswith("## "):
        earlier = "## An earlier run\n\n" + earlier
    OUT.write_text(TITLE + "\n".join(lines) + "\n" + ("\n" + earlier if earlier else ""))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
