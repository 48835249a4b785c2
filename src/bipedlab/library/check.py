"""Interpolation error of a library: lookups against direct solves at off-grid points."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import InfeasibleProblem
from bipedlab.library.lookup import GaitLibrary


@dataclass(frozen=True)
class InterpolationCheck:
    """Per off-grid point: the query, and the lookup's errors against a direct solve.

    Attributes:
        queries: (k, 3) speed [m/s], step time [s], slope [deg] of the compared points.
        joint_rms_rad, torque_rms_nm: (k,) RMS over nodes and actuated joints.
        violation: (k,) largest constraint violation of the interpolated gait in the direct problem.
        worst_group: (k,) the constraint group of that violation (``dynamics``, ``periodic``, ...).
        failed: queries whose direct solve or lookup failed (not in the arrays).
        lookup_time_s: median time of one lookup [s].
    """

    queries: np.ndarray
    joint_rms_rad: np.ndarray
    torque_rms_nm: np.ndarray
    violation: np.ndarray
    worst_group: tuple[str, ...]
    failed: int
    lookup_time_s: float


def off_grid_points(lib: GaitLibrary, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` uniform random (speed, step time, slope) inside the grid's box."""
    axes = lib.spec.axes[:3]
    return np.column_stack([rng.uniform(a[0], a[-1], count) for a in axes])


def check_interpolation(lib: GaitLibrary, queries: np.ndarray) -> InterpolationCheck:
    """Solve each query directly (warm from the nearest grid gait) and compare the lookup."""
    from bipedlab.gait.whole_body import build_whole_body_gait, solve_whole_body_gait
    from bipedlab.gait.whole_body.problem import pack
    from bipedlab.gait.whole_body.solve import violations

    kept, jr, tr, vi, worst, failed, times = [], [], [], [], [], 0, []
    for speed, step_time, slope in queries:
        try:
            t0 = time.perf_counter()
            gait = lib.lookup(speed=speed, step_time=step_time, slope=slope)
            times.append(time.perf_counter() - t0)
            prob = build_whole_body_gait(lib.spec.options((speed, step_time, slope, 0.0)))
            direct = solve_whole_body_gait(prob, warm_start=lib.nearest_solution(speed=speed, step_time=step_time, slope=slope))
        except InfeasibleProblem:
            failed += 1
            continue
        x = pack(prob.layout, {"q": gait.q_full, "v": gait.v_full, "a": gait.a_full, "u": gait.u, "w": gait.wrench})
        kept.append((speed, step_time, slope))
        jr.append(float(np.sqrt(np.mean((gait.q - direct.q) ** 2))))
        tr.append(float(np.sqrt(np.mean((gait.u - direct.u) ** 2))))
        viol = violations(prob, x)
        group = max(viol, key=viol.get)
        vi.append(viol[group])
        worst.append(group)
    return InterpolationCheck(np.array(kept).reshape(-1, 3), np.array(jr), np.array(tr), np.array(vi), tuple(worst), failed, float(np.median(times)) if times else float("nan"))
