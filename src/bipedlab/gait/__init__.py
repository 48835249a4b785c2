"""Gait trajectory optimization by direct collocation (thesis sec. 3.3, appendix B).

Public API::

    from bipedlab.gait import GaitOptions, build_gait, solve_gait, requirements_table

    result = solve_gait(GaitOptions(robot="planar5-12kg", speed_m_s=0.555, power_w=20))
    table = requirements_table(result)
"""

from bipedlab.gait.options import Collocation, Cost, GaitBounds, GaitOptions
from bipedlab.gait.problem import GaitProblem, build_gait
from bipedlab.gait.requirements import RequirementsTable, requirements_table
from bipedlab.gait.result import GaitResult
from bipedlab.gait.solve import solve_gait

__all__ = [
    "Collocation",
    "Cost",
    "GaitBounds",
    "GaitOptions",
    "GaitProblem",
    "GaitResult",
    "RequirementsTable",
    "build_gait",
    "requirements_table",
    "solve_gait",
]
