"""Evaluating one sweep point: gait + co-design selection at one supply voltage.

:func:`evaluate_point` is a plain top-level function of JSON-able arguments, so the
same call runs in a local worker process or as a Ray task.
"""

from __future__ import annotations

import time
from functools import lru_cache
from typing import Any

from bipedlab.exceptions import BipedlabError, InfeasibleProblem
from bipedlab.sweep.grid import Evaluator, SweepPoint, SweepSpec


@lru_cache(maxsize=4)
def _catalog(files: tuple[str, ...]):
    from bipedlab.actuators.catalog import load_catalog

    return load_catalog(files)


def _source(spec: SweepSpec, p: SweepPoint):
    if spec.evaluator is Evaluator.ANALYTIC:
        from bipedlab.actuators.analytic_gait import AnalyticGait

        return AnalyticGait(mass_kg=p.mass_kg, speed_m_s=p.speed_m_s), {}
    from bipedlab.actuators.optimized_gait import OptimizedGait, joint_parents

    src = OptimizedGait(robot=spec.robot, speed_m_s=p.speed_m_s, power_w=spec.power_w, nodes=spec.nodes, mass_kg=p.mass_kg)
    return src, joint_parents(spec.robot)


def evaluate_point(spec_json: str, point: tuple[float, float, float]) -> dict[str, Any]:
    """The store row of one point (never raises for a bipedlab error: it goes into the row).

    Args:
        spec_json: :meth:`SweepSpec.to_json` of the sweep.
        point: (mass_kg, speed_m_s, voltage_v).
    """
    from bipedlab.actuators.codesign import CodesignParams, run_codesign
    from bipedlab.actuators.design_report import closest, selected_dict
    from bipedlab.actuators.selection import SelectionMode, SelectionParams

    spec = SweepSpec.from_json(spec_json)
    p = SweepPoint(*point)
    row: dict[str, Any] = {"mass_kg": p.mass_kg, "speed_m_s": p.speed_m_s, "voltage_v": p.voltage_v, "feasible": False,
                           "iterations": 0, "converged": False, "selected_json": None, "closest_json": None}
    t0 = time.perf_counter()
    try:
        source, parents = _source(spec, p)
        mode = SelectionMode.SAME_DRIVE if spec.same_drive else SelectionMode.PER_JOINT
        params = CodesignParams(selection=SelectionParams(voltages_v=(p.voltage_v,), margin=spec.margin, mode=mode),
                                max_iterations=spec.max_iterations, joint_parents=parents)
        result = run_codesign(source, _catalog(spec.catalog_files), params)
        sel = result.final.selection
        row.update(status=result.status.value, feasible=sel.feasible, drive_mass_kg=sel.drive_mass_kg, min_margin=sel.min_margin,
                   iterations=len(result.iterations), converged=result.converged, selected_json=selected_dict(sel),
                   closest_json=None if sel.feasible else closest(sel), message=result.message)
    except InfeasibleProblem as exc:
        row.update(status="gait-infeasible", message=str(exc).splitlines()[0] if str(exc) else "gait infeasible")
    except BipedlabError as exc:
        row.update(status="error", message=f"{type(exc).__name__}: {exc}")
    row["elapsed_s"] = time.perf_counter() - t0
    return row
