"""The numbers ``bipedlab show`` prints and writes to metrics.json."""

from __future__ import annotations

from typing import Any

import numpy as np

from bipedlab.models.kinematics import height, link_poses
from bipedlab.models.spec import RobotSpec


def nominal_com(spec: RobotSpec) -> np.ndarray:
    """Whole-body CoM in the nominal pose [m] (2.1)."""
    poses = link_poses(spec)
    total = np.zeros(3)
    for link in spec.links:
        T = poses[link.name]
        total += link.inertial.mass * (T[:3, :3] @ np.asarray(link.inertial.com) + T[:3, 3])
    return total / spec.mass


def summarize(spec: RobotSpec) -> dict[str, Any]:
    """Flat summary: ``dof``, ``actuated_dof``, ``mass_kg``, ``height_m``, ``com_m`` and more."""
    return {
        "robot": spec.name,
        "description": spec.description,
        "root": spec.root.value,
        "dof": spec.dof,
        "actuated_dof": spec.actuated_dof,
        "root_dof": spec.root_dof,
        "mass_kg": spec.mass,
        "height_m": height(spec),
        "com_m": nominal_com(spec).tolist(),
        "links": len(spec.links),
        "feet": [f.name for f in spec.feet],
        "ft_sensors": [f.name for f in spec.feet if f.ft_sensor],
        "joints": spec.joint_names(),
    }
