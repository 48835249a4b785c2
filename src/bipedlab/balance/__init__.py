"""Balance criteria of thesis sec. 2.2: CoM, GCoM, ZMP, CoP, FRI, support polygon,
friction cone, static/dynamic balance and the cost of transport.

Pure functions on arrays and on a :class:`~bipedlab.dynamics.RobotModel`; world
frame z up, SI units. Signed distances are positive inside the support polygon.
"""

from bipedlab.balance.classify import BalanceClass, MotionBalance, classify_motion
from bipedlab.balance.com import com_acceleration, com_position, com_velocity, gcom, ground_projection
from bipedlab.balance.cop import cop_from_point_forces, cop_from_wrenches, total_wrench
from bipedlab.balance.fri import fri, fri_wrench
from bipedlab.balance.friction import friction_cone_margin, in_friction_cone, is_unilateral, normal_force
from bipedlab.balance.support import (
    SupportPolygon,
    feet_support_polygon,
    foot_contact_points,
    segment_margin,
    signed_distance,
    support_polygon,
)
from bipedlab.balance.transport import (
    WorkMeasure,
    cost_of_transport,
    energetic_cost_of_transport,
    mechanical_cost_of_transport,
    mechanical_work,
)
from bipedlab.balance.wrench import shift_moment, zero_moment_point
from bipedlab.balance.zmp import required_contact_wrench, zmp, zmp_series

__all__ = [
    "BalanceClass",
    "MotionBalance",
    "SupportPolygon",
    "WorkMeasure",
    "classify_motion",
    "com_acceleration",
    "com_position",
    "com_velocity",
    "cop_from_point_forces",
    "cop_from_wrenches",
    "cost_of_transport",
    "energetic_cost_of_transport",
    "feet_support_polygon",
    "foot_contact_points",
    "friction_cone_margin",
    "fri",
    "fri_wrench",
    "gcom",
    "ground_projection",
    "in_friction_cone",
    "is_unilateral",
    "mechanical_cost_of_transport",
    "mechanical_work",
    "normal_force",
    "required_contact_wrench",
    "segment_margin",
    "shift_moment",
    "signed_distance",
    "support_polygon",
    "total_wrench",
    "zero_moment_point",
    "zmp",
    "zmp_series",
]
