r"""The KKT systems of a whole-body gait's parametric re-solve: :class:`KktPattern`, :class:`KktFactorization`, :func:`kkt_solve`.

The KKT matrix of an active set (:class:`ActiveSet`)

.. math::
    K = \begin{pmatrix} H & J_A^T \\ J_A & 0 \end{pmatrix}

has one pattern per compiled structure: it spans every variable and row, and a fixed
variable or an inactive row gets a unit diagonal and zeroed couplings, so QDLDL's ordering
and symbolic factorization are made once, whatever the active set. A factorization
(:class:`KktFactorization`) is QDLDL's LDL^T of one such matrix with a static
regularization (:data:`REGULARIZATION`). :func:`kkt_solve` solves another matrix of the
pattern with it as preconditioner of GMRES: the same matrix (the regularization undone in
1-2 iterations, where iterative refinement took 3 back-solves), another active set over
the same derivatives (a change of rank 2 per row or bound that changed, so GMRES converges
in at most that many iterations plus one), or derivatives at a nearby point. A changed
matrix that differs in at most :data:`LOW_RANK_MAX_INDICES` rows is preconditioned by the
factorization's low-rank update (:func:`updated_solve`, Woodbury's identity), which GMRES then
needs 1-2 iterations for instead of one per changed row.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np
import qdldl
import scipy.linalg
import scipy.sparse as sp

from bipedlab.gait.whole_body.compiled import CompiledFunction
from bipedlab.gait.whole_body.node_derivatives import NodeDerivatives, node_derivatives
from bipedlab.gait.whole_body.problem import Compiled

REGULARIZATION = 1e-8  # static regularization of the KKT's (1,1) and (2,2) blocks in a factorization, +- this
GMRES_TOL = 1e-6  # a KKT solve's residual relative to its right-hand side (an inexact Newton step: far below the correctors' contraction)
GMRES_MAX_ITER = 40  # Krylov vectors at most (no restart); past this the caller refactorizes
LOW_RANK_MAX_INDICES = 16  # a changed KKT matrix is solved by the low-rank update of a factorization when at most this
# many of its rows changed (2 back-solves per row once, 0.28 ms each, against 9 ms for a numeric refactorization of
# the 2867-row pattern of prototype17's 16-node step), else it is refactorized


@dataclass(frozen=True, eq=False)
class KktPattern:
    """The full KKT pattern of one compiled structure and the functions that fill it.

    Attributes:
        hess: ``nlp_hess_l(x, p, lam_f, lam_g)`` (upper triangle).
        jac: ``nlp_jac_g(x, p) -> (g, J)``.
        residual: ``(x, p, lam_g) -> (g, grad f + J^T lam_g, f)``, compiled by the C compiler in the background
            (:class:`~bipedlab.gait.whole_body.compiled.CompiledFunction`; on the SX VM until then or without one).
        h_rows, h_cols, j_rows, j_cols: the nonzeros of H and J.
        h_pos, j_pos, d_pos: where H's, J^T's nonzeros and the diagonal go in the KKT's data.
        indptr, indices: the KKT's upper triangle, CSC, (nx + ng) square.
        solver: QDLDL on that pattern, shared by the factorizations that are not kept.
        node: the Hessian and Jacobian from the compiled per-node dynamics kernel
            (:mod:`~bipedlab.gait.whole_body.node_derivatives`), None where its build failed (``hess``, ``jac`` then).
    """

    hess: ca.Function
    jac: ca.Function
    residual: CompiledFunction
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
    node: NodeDerivatives | None = None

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
    residual = CompiledFunction(ca.Function("kkt_residual", [x, p, lam], [g, ca.gradient(f, x) + ca.jtimes(g, x, lam, True), f]))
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
    try:
        node = node_derivatives(c, hess, jac)
    except ValueError:  # a per-node derivative outside the NLP's pattern: the SX functions alone
        node = None
    _PATTERNS[id(c)] = KktPattern(hess, jac, residual, h_rows, h_cols, j_rows, j_cols, pos[:nh], pos[nh : nh + nj], pos[nh + nj :],
                                  tag.indptr, tag.indices, solver, node)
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


def derivatives(kp: KktPattern, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nonzeros of the Lagrangian Hessian (upper triangle) and of the constraint Jacobian at ``(x, lam)``
    (from the per-node kernel where there is one, else ``nlp_hess_l`` and ``nlp_jac_g``)."""
    if kp.node is not None:
        return kp.node(x, p, lam)
    return sx_derivatives(kp, x, p, lam)


def sx_derivatives(kp: KktPattern, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The same from IPOPT's own SX functions ``nlp_hess_l`` and ``nlp_jac_g``."""
    return np.array(kp.hess(x, p, 1.0, lam).nonzeros()).ravel(), np.array(kp.jac(x, p)[1].nonzeros()).ravel()


def kkt_matrix(kp: KktPattern, act: ActiveSet, h: np.ndarray, j: np.ndarray) -> sp.csc_matrix:
    """The KKT matrix of ``act`` from those nonzeros (upper triangle); a fixed variable or inactive row: a unit diagonal, no couplings."""
    data = np.zeros(kp.indices.size)
    data[kp.h_pos] = np.where(act.fixed[kp.h_rows] | act.fixed[kp.h_cols], 0.0, h)
    data[kp.j_pos] = np.where(~act.rows[kp.j_rows] | act.fixed[kp.j_cols], 0.0, j)
    data[kp.d_pos] += np.concatenate([act.fixed.astype(float), -(~act.rows).astype(float)])
    return kp.matrix(data)


@dataclass(frozen=True, eq=False)
class KktFactorization:
    """QDLDL's factorization of one KKT matrix (regularized), with what it was made of.

    Attributes:
        act: the active set it masks.
        h, j: the Hessian's and Jacobian's nonzeros it holds.
        U: the matrix factorized (upper triangle, unregularized).
        solver: QDLDL holding the factors (the pattern's shared one unless the factorization is kept).
        structure: the compiled structure it belongs to.
    """

    act: ActiveSet
    h: np.ndarray
    j: np.ndarray
    U: sp.csc_matrix
    solver: qdldl.Solver
    structure: object

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """The regularized matrix's solve (GMRES' preconditioner)."""
        return self.solver.solve(rhs)


def factorize(c: Compiled, act: ActiveSet, h: np.ndarray, j: np.ndarray, *, keep: bool = False) -> KktFactorization:
    """Factorize the KKT matrix of ``act`` from ``h, j`` (regularized by :data:`REGULARIZATION`).

    Args:
        c: the compiled structure.
        act, h, j: the active set and the derivatives' nonzeros.
        keep: a QDLDL solver of its own (the factorization outlives the next one; its ordering is made anew, ~5 ms
            more), else the pattern's shared solver is refactorized.
    """
    kp = kkt_pattern(c)
    U = kkt_matrix(kp, act, h, j)
    R = U.copy()
    R.data[kp.d_pos] += np.concatenate([np.where(act.fixed, 0.0, REGULARIZATION), np.where(act.rows, -REGULARIZATION, 0.0)])
    if keep:
        solver = qdldl.Solver(R, upper=True)
    else:
        solver = kp.solver
        solver.update(R, upper=True)
    return KktFactorization(act, h, j, U, solver, c.structure)


def updated_solve(fac: KktFactorization, act: ActiveSet, U: sp.csc_matrix) -> Callable[[np.ndarray], np.ndarray] | None:
    r"""The solve of ``U`` (upper triangle: ``act``'s KKT matrix over ``fac``'s derivatives) by ``fac``'s factorization
    and the low-rank update of the difference.

    With :math:`E = K - K_F` nonzero in the rows and columns :math:`S` only (the variables and rows whose
    activity differs between ``act`` and ``fac.act``),
    :math:`E = W C W^T` with :math:`W = (I_S, E_{:,S})` and
    :math:`C = \begin{pmatrix} -E_{SS} & I \\ I & 0 \end{pmatrix}`, and by Woodbury's identity
    :math:`K^{-1} = K_F^{-1} - K_F^{-1} W (C^{-1} + W^T K_F^{-1} W)^{-1} W^T K_F^{-1}`, with
    :math:`C^{-1} = \begin{pmatrix} 0 & I \\ I & E_{SS} \end{pmatrix}` (``fac``'s regularization
    stays, so the result preconditions :func:`kkt_solve`).

    Returns:
        ``solve(rhs)``, or None when more than :data:`LOW_RANK_MAX_INDICES` rows changed.
    """
    nx = act.fixed.size
    S = np.r_[np.flatnonzero(act.fixed != fac.act.fixed), nx + np.flatnonzero(act.rows != fac.act.rows)]
    if S.size == 0:
        return fac.solve
    if S.size > LOW_RANK_MAX_INDICES:
        return None
    D = U - fac.U
    G = (D + D.T - sp.diags(D.diagonal()))[:, S].toarray()
    s = S.size
    W = np.zeros((U.shape[0], 2 * s))
    W[S, np.arange(s)] = 1.0
    W[:, s:] = G
    KW = np.column_stack([fac.solve(w) for w in W.T])
    C_inv = np.block([[np.zeros((s, s)), np.eye(s)], [np.eye(s), G[S]]])
    cap = scipy.linalg.lu_factor(C_inv + W.T @ KW)

    def solve(rhs: np.ndarray) -> np.ndarray:
        y = fac.solve(rhs)
        return y - KW @ scipy.linalg.lu_solve(cap, W.T @ y)

    return solve


def kkt_solve(U: sp.csc_matrix, precondition: Callable[[np.ndarray], np.ndarray], rhs: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """Solve ``K z = rhs`` (``K``'s upper triangle ``U``) by GMRES right-preconditioned with ``precondition``
    (a factorization's solve, or :func:`updated_solve`).

    Returns:
        (z, iterations, converged): converged when the residual is at most :data:`GMRES_TOL` of ``rhs``.
    """
    diag = U.diagonal()
    beta = float(np.linalg.norm(rhs))
    if beta == 0.0:
        return np.zeros_like(rhs), 0, True
    V = np.empty((GMRES_MAX_ITER + 1, rhs.size))
    Z = np.empty((GMRES_MAX_ITER, rhs.size))
    Hm = np.zeros((GMRES_MAX_ITER + 1, GMRES_MAX_ITER))
    V[0] = rhs / beta
    e1 = np.zeros(GMRES_MAX_ITER + 1)
    e1[0] = beta
    y = np.zeros(0)
    for k in range(GMRES_MAX_ITER):
        Z[k] = precondition(V[k])
        if not np.all(np.isfinite(Z[k])):  # a singular preconditioner: not converged (the caller refactorizes or gives up)
            return np.zeros_like(rhs), k + 1, False
        w = U @ Z[k] + U.T @ Z[k] - diag * Z[k]
        for _ in range(2):  # classical Gram-Schmidt, twice
            c = V[: k + 1] @ w
            w -= c @ V[: k + 1]
            Hm[: k + 1, k] += c
        Hm[k + 1, k] = np.linalg.norm(w)
        y = np.linalg.lstsq(Hm[: k + 2, : k + 1], e1[: k + 2], rcond=None)[0]
        res = np.linalg.norm(Hm[: k + 2, : k + 1] @ y - e1[: k + 2])
        if res <= GMRES_TOL * beta or Hm[k + 1, k] <= 1e-300:
            return y @ Z[: k + 1], k + 1, True
        V[k + 1] = w / Hm[k + 1, k]
    return y @ Z, GMRES_MAX_ITER, False
