"""What a walk needs to know of a robot's legs, measured on its own model.

:func:`leg_geometry` reads the controller's reduced leg model (:class:`~bipedlab.walking.ik.LegModel`)
at the stretched pose (all leg joints 0, base level): the hip joints' height above the soles
(the leg length), the hips' lateral distance, the sole rectangles, the CoM's height above the
hips and the robot's mass. The walk parameters (:mod:`bipedlab.walking.dcm_params`) are derived
from these numbers only, so every biped gets its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bipedlab.exceptions import ConfigError
from bipedlab.walking.ik import LegModel

GRAVITY = 9.81  # m/s^2


@dataclass(frozen=True, kw_only=True)
class LegGeometry:
    """Leg geometry of a biped [m, kg].

    Attributes:
        leg_length_m: height of the first hip joint above the sole, legs stretched.
        hip_width_m: lateral distance of the two legs' first joints.
        sole_half_size: (x, y) half-lengths of the (smaller) sole [m]; (0, 0) for point feet.
        sole_offset_x_m: forward offset of the sole centre from the hip, legs stretched.
        com_above_hip_m: height of the CoM above the hips, legs stretched.
        mass_kg: total mass.
        leg_joints: joints per leg.
        sole_spacing_m: lateral distance of the sole centres, legs stretched (a 5-joint leg has no ankle roll:
            only at this width are both soles flat under a level pelvis).
    """

    leg_length_m: float
    hip_width_m: float
    sole_half_size: tuple[float, float]
    sole_offset_x_m: float
    com_above_hip_m: float
    mass_kg: float
    leg_joints: int
    sole_spacing_m: float = 0.0


def leg_geometry(legs: LegModel, sole_half_sizes: tuple[tuple[float, float], tuple[float, float]]) -> LegGeometry:
    """Measure ``legs`` at the stretched pose.

    Args:
        legs: the reduced leg model.
        sole_half_sizes: (x, y) half-lengths of the left and right soles [m].

    Raises:
        ConfigError: the legs have no length (the soles are not below the hips).
    """
    m = legs.model
    d = m.createData()
    q = legs.q_of(np.zeros(3), np.eye(3), np.zeros(len(legs.q_index)))
    pin.forwardKinematics(m, d, q)
    pin.updateFramePlacements(m, d)
    com = pin.centerOfMass(m, d, q)
    n = len(legs.leg_joints) // 2
    hips = [d.oMi[m.getJointId(legs.leg_joints[0])].translation, d.oMi[m.getJointId(legs.leg_joints[n])].translation]
    soles = [d.oMf[f].translation for f in legs.foot_frames]
    length = float(np.mean([h[2] - s[2] for h, s in zip(hips, soles)]))
    if not length > 0:
        raise ConfigError(f"the soles are not below the hips (leg length {length:.3f} m): not a biped's legs", field="robot")
    half = (min(sole_half_sizes[0][0], sole_half_sizes[1][0]), min(sole_half_sizes[0][1], sole_half_sizes[1][1]))
    return LegGeometry(
        leg_length_m=length,
        hip_width_m=float(abs(hips[0][1] - hips[1][1])),
        sole_half_size=half,
        sole_offset_x_m=float(np.mean([s[0] - h[0] for h, s in zip(hips, soles)])),
        com_above_hip_m=float(com[2] - 0.5 * (hips[0][2] + hips[1][2])),
        mass_kg=float(pin.computeTotalMass(m)),
        leg_joints=n,
        sole_spacing_m=float(abs(soles[0][1] - soles[1][1])),
    )
