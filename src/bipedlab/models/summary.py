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


def foot_summary(spec: RobotSpec) -> list[dict[str, Any]]:
    """Each foot: name, side, link, kind (sole / line / point), sole size [m] and centre in its link [m]."""
    return [
        {
            "name": f.name, "side": f.side, "link": f.link, "kind": f.kind.value,
            "size_m": [2 * f.half_size[0], 2 * f.half_size[1]], "pos_m": list(f.pos), "ft_sensor": f.ft_sensor,
        }
        for f in spec.feet
    ]


def summarize(spec: RobotSpec) -> dict[str, Any]:
    """Flat summary: ``dof``, ``actuated_dof``, ``mass_kg``, ``height_m``, ``com_m``, ``effort_nm``,
    ``velocity_rad_s`` (joint -> value, None where unknown), ``feet`` (kind and size), ``warnings`` and more."""
    moving = spec.moving_joints()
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
        "feet": foot_summary(spec),
        "ft_sensors": [f.name for f in spec.feet if f.ft_sensor],
        "joints": spec.joint_names(),
        "effort_nm": {j.name: j.effort_limit for j in moving if j.actuated},
        "velocity_rad_s": {j.name: j.velocity_limit for j in moving},
        "limit_sources": {k: spec.notes[f"{k}_limits"] for k in ("effort", "velocity") if f"{k}_limits" in spec.notes},
        "legs": {k: list(v) for k, v in spec.legs.items()},
        "trunk": spec.trunk,
        "imu": spec.imu,
        "warnings": list(spec.warnings),
    }
