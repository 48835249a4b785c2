"""Building a gait library: every grid point solved, warm-started from solved neighbours.

The coordinator keeps every worker busy and, each time a gait comes back, picks the
pending point nearest (in grid steps) to a converged one and ships that neighbour's
primal/dual solution with it, so the build grows outwards from where it started. With
``resolve`` (the default) a point is first re-solved from that neighbour by the parametric
step (:func:`~bipedlab.gait.whole_body.resolve_whole_body_gait`: the status
``Parametric_Step`` when its step is accepted, else IPOPT's warm start, whose status is
stored); without it IPOPT's warm start alone. A warm start that fails is retried cold from
the automatic guess; a point that fails both is stored with the solver's status.
:func:`solve_point` is a plain top-level function, so the same call runs in this process, a
spawned worker or a Ray task.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from bipedlab.exceptions import InfeasibleProblem
from bipedlab.library.spec import LibrarySpec
from bipedlab.library.store import LibraryStore, pack_arrays
from bipedlab.sweep.executor import Executor
from bipedlab.sweep.runner import Backend, _sigterm_as_interrupt

NEIGHBOUR_STEPS = 2  # ship a converged neighbour at most this many grid steps away (L1); farther: cold start
KEPT_FACTORIZATIONS = 8  # neighbours whose KKT factorization a process keeps for the re-solves from them

_KEPT: dict[tuple, tuple] = {}  # (spec json, neighbour key) -> (neighbour result, its KKT factorization), this process's


def _neighbour(spec: LibrarySpec, spec_json: str, key: tuple[float, ...], warm: dict[str, np.ndarray]) -> tuple:
    """(result, KKT factorization) of a stored neighbour, made once per process for the re-solves from it
    (:func:`~bipedlab.gait.whole_body.factorize_neighbour` on its own problem)."""
    from bipedlab.gait.whole_body import build_whole_body_gait
    from bipedlab.gait.whole_body.resolve import factorize_neighbour
    from bipedlab.gait.whole_body.solve import result_of_solution

    tag = (spec_json, tuple(key))
    if tag not in _KEPT:
        prob = build_whole_body_gait(spec.options(key))
        res = result_of_solution(prob, {**warm, "structure": prob.compiled.structure}, "stored", 0, 0.0, float("nan"), True)
        while len(_KEPT) >= KEPT_FACTORIZATIONS:
            del _KEPT[next(iter(_KEPT))]
        _KEPT[tag] = (res, factorize_neighbour(prob, res))
    return _KEPT[tag]


def solve_point(spec_json: str, key: tuple[float, ...], warm: dict[str, np.ndarray] | None,
                neighbour: tuple[float, ...] | None = None) -> dict[str, Any]:
    """Solve one grid point; a row for :class:`~bipedlab.library.store.LibraryStore` (never raises for a failed solve).

    Args:
        warm: the stored solution (``x``, ``lam_x``, ``lam_g``) of a converged neighbour, None for a cold start.
        neighbour: that neighbour's key: given (and ``warm`` has multipliers), the point is re-solved from it by the
            parametric step first (row status ``Parametric_Step`` when accepted, else IPOPT's warm start's, the
            step's reason in ``message``); None: IPOPT's warm start alone.
    """
    from bipedlab.gait.whole_body import build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body.resolve import resolve_whole_body_gait

    spec = LibrarySpec.from_json(spec_json)
    row: dict[str, Any] = dict(zip(("speed_m_s", "step_time_s", "slope_deg", "turn_rate_rad_s"), key))
    t0 = time.perf_counter()
    problem = build_whole_body_gait(spec.options(key))
    notes = []
    parametric = neighbour is not None and warm is not None and "lam_g" in warm and "lam_x" in warm
    for start in ([warm, None] if warm is not None else [None]):
        try:
            if parametric and start is warm:
                near, kkt = _neighbour(spec, spec_json, neighbour, warm)
                res, report = resolve_whole_body_gait(problem, near, kkt=kkt)
                if not report.accepted:
                    notes.append(f"parametric step: {report.reason}")
            else:
                res = solve_whole_body_gait(problem, warm_start=start)
        except InfeasibleProblem as exc:
            notes.append(f"{'warm' if start is not None else 'cold'}: {exc.status}")
            row.update(status=exc.status, converged=0, iterations=int(exc.diagnostics.get("iterations", -1)), warm_started=int(start is not None))
            continue
        sol = {k: res.solution[k] for k in ("x", "lam_x", "lam_g") if k in res.solution}  # a straight stride has x alone
        row.update(status=res.solver_status, converged=1, iterations=res.iterations, cost=res.cost, warm_started=int(res.warm_started),
                   dynamics_residual=res.dynamics_residual, max_violation=res.max_violation, solution=pack_arrays(sol))
        break
    row["message"] = "; ".join(notes)
    row["solve_time_s"] = time.perf_counter() - t0
    return row


@dataclass(frozen=True)
class BuildSummary:
    """What one :func:`build_library` call did."""

    solved_this_run: int
    resumed: int
    total: int
    elapsed_s: float


def _distance(a: tuple[int, ...], b: tuple[int, ...]) -> int:
    return sum(abs(x - y) for x, y in zip(a, b))


class _Frontier:
    """Pending points ordered by their grid distance to the nearest converged point."""

    def __init__(self, spec: LibrarySpec, pending: list[tuple], converged: list[tuple]) -> None:
        self.spec = spec
        self.pending = {k: spec.index(k) for k in pending}
        self.converged = {k: spec.index(k) for k in converged}
        centre = tuple((n - 1) / 2 for n in spec.shape)
        self._centre = centre

    def _nearest(self, idx: tuple[int, ...]) -> tuple[tuple | None, float]:
        best, dist = None, float("inf")
        for k, ci in self.converged.items():
            d = _distance(idx, ci)
            if d < dist:
                best, dist = k, d
        return best, dist

    def pop(self) -> tuple[tuple, tuple | None]:
        """The next point and its nearest converged neighbour within :data:`NEIGHBOUR_STEPS` (or None)."""
        if not self.converged:
            key = min(self.pending, key=lambda k: (sum(abs(i - c) for i, c in zip(self.pending[k], self._centre)), k))
            del self.pending[key]
            return key, None
        scored = [(self._nearest(idx), k) for k, idx in self.pending.items()]
        (near, dist), key = min(scored, key=lambda s: (s[0][1], s[1]))
        del self.pending[key]
        return key, near if dist <= NEIGHBOUR_STEPS else None


def build_library(spec: LibrarySpec, store: LibraryStore, *, backend: Backend = Backend.LOCAL, workers: int = 1,
                  ray_address: str = "auto", on_row: Callable[[dict], None] | None = None, resolve: bool = True) -> BuildSummary:
    """Solve every point of ``spec`` that ``store`` does not hold yet.

    ``resolve``: re-solve a point from its neighbour by the parametric step first (IPOPT's warm
    start when the step is not accepted); False: IPOPT's warm start alone. A build option, not
    the library's: a build resumed with the other choice is the same library.

    Raises:
        KeyboardInterrupt: SIGINT/SIGTERM; every finished gait is already committed.
    """
    store.bind(spec)
    if store.meta("model") is None:
        store.put_meta("model", model_meta(spec))
    done = store.done()
    rows = store.rows()
    converged = [tuple(r[k] for k in ("speed_m_s", "step_time_s", "slope_deg", "turn_rate_rad_s")) for r in rows if r["converged"]]
    pending = [k for k in spec.points() if k not in done]
    frontier = _Frontier(spec, pending, converged)
    spec_json = spec.to_json()
    t0, count = time.perf_counter(), 0
    with _sigterm_as_interrupt(), Executor(backend, workers=workers, ray_address=ray_address) as ex:
        def submit_next() -> None:
            key, near = frontier.pop()
            ex.submit(key, solve_point, spec_json, key, store.solution(near) if near is not None else None, near if resolve else None)

        while frontier.pending and ex.in_flight < ex.capacity:
            submit_next()
        while ex.in_flight:
            key, row = ex.wait_one()
            store.put(row)
            count += 1
            if row.get("converged"):
                frontier.converged[key] = spec.index(key)
            if on_row is not None:
                on_row(row)
            if frontier.pending:
                submit_next()
    return BuildSummary(solved_this_run=count, resumed=len(done), total=len(spec.points()), elapsed_s=time.perf_counter() - t0)


def model_meta(spec: LibrarySpec) -> str:
    """JSON of what a reader needs to unpack stored solutions (coordinates, joints, nodes per step, strides or steps)."""
    from bipedlab.gait.whole_body.problem import whole_body_model

    m = whole_body_model(spec.robot)
    return json.dumps({"names": list(m.names), "joints": list(m.joints), "nodes": spec.nodes, "mirror": m.mirror.tolist(), "stride": spec.stride})
