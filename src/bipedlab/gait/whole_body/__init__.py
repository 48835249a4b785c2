"""Whole-body 3D gait optimization of floating-base bipeds with flat feet (docs/gait.md).

Public API::

    from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait

    result = solve_whole_body_gait(WholeBodyOptions(robot="prototype17", speed_m_s=0.5, step_time_s=0.167))
    neighbour = solve_whole_body_gait(WholeBodyOptions(robot="prototype17", speed_m_s=0.52, step_time_s=0.167), warm_start=result)
"""

from bipedlab.gait.whole_body.model import WholeBodyModel, build_whole_body_model
from bipedlab.gait.whole_body.options import WholeBodyOptions
from bipedlab.gait.whole_body.problem import WholeBodyProblem, build_whole_body_gait, gravity_vector
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.gait.whole_body.solve import solve_whole_body_gait

__all__ = [
    "WholeBodyModel",
    "WholeBodyOptions",
    "WholeBodyProblem",
    "WholeBodyResult",
    "build_whole_body_gait",
    "build_whole_body_model",
    "gravity_vector",
    "solve_whole_body_gait",
]
