"""The Lagrangian Hessian and constraint Jacobian from a compiled per-node dynamics kernel: :func:`node_derivatives`.

The dynamics rows dominate both (7.2 of the Hessian's 11 ms in the SX VM, prototype17's
16-node step). Their derivatives at node k depend on that node's ``z_k = (q, v, a, u, w)``,
the gravity parameter and the node's multipliers only, so one kernel ``(z, g, lam) ->
(J_k, tril H_k)`` (the Jacobian of the residual and the Hessian of ``lam . residual``), mapped
over the nodes and compiled once (:class:`~bipedlab.gait.whole_body.compiled.CompiledFunction`),
gives every node's; the rest of the NLP (cost, integration, stance, swing, ... rows) keeps
its SX functions. The nonzeros are scattered into the NLP's own patterns (``nlp_hess_l``,
``nlp_jac_g``), so the result replaces theirs entry for entry (to round-off: sums in another
order).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from bipedlab.gait.whole_body.compiled import CompiledFunction
from bipedlab.gait.whole_body.problem import Compiled
from bipedlab.gait.whole_body.transcription import stance_dynamics, stance_sides


@dataclass(frozen=True, eq=False)
class NodeDerivatives:
    """Hessian and Jacobian nonzeros of one compiled structure from per-node kernels plus the rest's SX functions.

    Attributes:
        kernels: per step, the mapped kernel ``(Z (nz, N), G (3, N), LAM (n, N)) -> (J nonzeros, H nonzeros)``.
        z_index: per step, (nz, N) indices of each node's z in x; lam_index: (n, N) indices of its rows in g.
        g_index: the gravity parameter's indices in p.
        rest_hess, rest_jac: the SX Hessian (upper triangle) of f + lam^T g over the other rows, and their Jacobian.
        pos_*: where each kernel's and the rest's nonzeros go in the NLP's Hessian and Jacobian nonzeros.
    """

    kernels: tuple[CompiledFunction, ...]
    z_index: tuple[np.ndarray, ...]
    lam_index: tuple[np.ndarray, ...]
    g_index: np.ndarray
    rest_hess: ca.Function
    rest_jac: ca.Function
    pos_kernel_h: tuple[np.ndarray, ...]
    pos_kernel_j: tuple[np.ndarray, ...]
    pos_rest_h: np.ndarray
    pos_rest_j: np.ndarray
    nh: int
    nj: int

    def __call__(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The nonzeros of the Lagrangian Hessian (upper triangle) and of the constraint Jacobian, as ``nlp_hess_l``'s and ``nlp_jac_g``'s."""
        h = np.zeros(self.nh)
        j = np.zeros(self.nj)
        g = np.asarray(p)[self.g_index]
        for kern, zi, li, ph, pj in zip(self.kernels, self.z_index, self.lam_index, self.pos_kernel_h, self.pos_kernel_j):
            jk, hk = kern(x[zi], np.repeat(g[:, None], zi.shape[1], axis=1), lam[li])
            h[ph] = np.asarray(hk).ravel(order="F")  # nodes hold disjoint variables: each position once
            j[pj] = np.asarray(jk).ravel(order="F")
        h[self.pos_rest_h] += np.array(self.rest_hess(x, p, lam).nonzeros())
        j[self.pos_rest_j] = np.array(self.rest_jac(x, p).nonzeros())
        return h, j


def _positions(rows: np.ndarray, cols: np.ndarray, ncols: int, r: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Indices of the entries (r, c) among the nonzeros (rows, cols) (CasADi's column-major order)."""
    key = cols * ncols + rows
    order = np.argsort(key, kind="stable")
    want = c * ncols + r
    at = np.searchsorted(key[order], want)
    if np.any(at >= key.size) or np.any(key[order][np.minimum(at, key.size - 1)] != want):
        raise ValueError("a per-node derivative falls outside the NLP's pattern")
    return order[at]


def node_derivatives(c: Compiled, hess: ca.Function, jac: ca.Function) -> NodeDerivatives:
    """Build the per-node kernels of ``c`` (compiled in the background) and the maps into ``hess``'s and ``jac``'s nonzeros."""
    model, lay, st = c.model, c.layout, c.structure
    n, N = model.n, st.nodes
    x, p, g = c.nlp["x"], c.nlp["p"], c.nlp["g"]
    nx, ng = x.shape[0], g.shape[0]
    ((off, size),) = lay.groups["dynamics"]
    h_rows, h_cols = (np.asarray(v, np.int64) for v in hess.sparsity_out(0).get_triplet())
    j_rows, j_cols = (np.asarray(v, np.int64) for v in jac.sparsity_out(1).get_triplet())
    kernels, z_index, lam_index, pos_h, pos_j = [], [], [], [], []
    for step, dyn in enumerate(stance_dynamics(model, side) for side in stance_sides(st)):
        syms = [ca.SX.sym(k, dyn.size1_in(i)) for i, k in enumerate(("q", "v", "a", "u", "w", "g"))]
        z, lm = ca.vertcat(*syms[:5]), ca.SX.sym("lam", n)
        r = dyn(*syms)
        J = ca.jacobian(r, z)
        H = ca.tril(ca.hessian(ca.dot(lm, r), z)[0])
        kern = ca.Function(f"node_kernel_{dyn.name()}", [z, syms[5], lm], [ca.vertcat(*J.nonzeros()), ca.vertcat(*H.nonzeros())])
        kernels.append(CompiledFunction(kern.map(N, "serial")))
        nodes = np.arange(step * N, (step + 1) * N)
        zi = np.vstack([o + nodes[None, :] * rows + np.arange(rows)[:, None] for o, rows in (lay.blocks[k] for k in ("q", "v", "a", "u", "w"))])
        li = off + nodes[None, :] * n + np.arange(n)[:, None]
        jr, jc = (np.asarray(v, np.int64) for v in J.sparsity().get_triplet())
        hr, hc = (np.asarray(v, np.int64) for v in H.sparsity().get_triplet())
        a, b = zi[hr], zi[hc]  # (nnzH, N) each, column-major per node when raveled in F order
        pos_h.append(_positions(h_rows, h_cols, nx, np.minimum(a, b).ravel(order="F"), np.maximum(a, b).ravel(order="F")))
        pos_j.append(_positions(j_rows, j_cols, nx, li[jr].ravel(order="F"), zi[jc].ravel(order="F")))
        z_index.append(zi)
        lam_index.append(li)
    rest = np.setdiff1d(np.arange(ng), np.arange(off, off + size))
    lam = ca.SX.sym("lam", ng)
    Hr = ca.triu(ca.hessian(c.nlp["f"] + ca.dot(lam[rest.tolist()], g[rest.tolist()]), x)[0])
    Jr = ca.jacobian(g[rest.tolist()], x)
    rest_hess, rest_jac = ca.Function("rest_hess", [x, p, lam], [Hr]), ca.Function("rest_jac", [x, p], [Jr])
    rr, rc = (np.asarray(v, np.int64) for v in Hr.sparsity().get_triplet())
    qr, qc = (np.asarray(v, np.int64) for v in Jr.sparsity().get_triplet())
    return NodeDerivatives(tuple(kernels), tuple(z_index), tuple(lam_index), np.arange(*_span(lay.params["g"])), rest_hess, rest_jac,
                           tuple(pos_h), tuple(pos_j), _positions(h_rows, h_cols, nx, rr, rc), _positions(j_rows, j_cols, nx, rest[qr], qc),
                           h_rows.size, j_rows.size)


def _span(param: tuple[int, int]) -> tuple[int, int]:
    off, size = param
    return off, off + size
