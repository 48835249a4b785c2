"""The mapping an exported file carries (URDF ``<bipedlab>`` element, MJCF ``<custom><text name="bipedlab">``).

It is the same table as a mapping file (see :mod:`.mapping`), written as JSON so it
fits an XML attribute. A mapping file beside the model still wins over it.
"""

from __future__ import annotations

import json
from typing import Any

from bipedlab.exceptions import ModelError

TEXT_NAME = "bipedlab"  # the MJCF custom text / URDF element that holds it


def read_embedded(text: str, source: str) -> dict[str, Any]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ModelError(f"{source}: the embedded bipedlab mapping is not valid JSON ({exc})", element=TEXT_NAME) from None
    if not isinstance(data, dict):
        raise ModelError(f"{source}: the embedded bipedlab mapping must be a table", element=TEXT_NAME)
    return data


def mapping_of(spec) -> dict[str, Any]:
    """The mapping that gives ``spec``'s feet, legs, trunk, IMU and pose back when its export is read."""
    feet = {
        f.name: {"link": f.link, "pos": list(f.pos), "rpy": list(f.rpy), "half_size": list(f.half_size), "ft_sensor": f.ft_sensor, "side": f.side}
        for f in spec.feet
    }
    out: dict[str, Any] = {"base_rpy": list(spec.nominal_base[3:]), "name": spec.name, "feet": feet, "legs": {k: list(v) for k, v in spec.legs.items()}, "nominal_pose": dict(spec.nominal_q())}
    vel = {j.name: j.velocity_limit for j in spec.moving_joints() if j.velocity_limit is not None}
    if vel:  # MJCF has no velocity limits: they travel here
        out["velocity_limit"] = vel
    if spec.trunk is not None:
        out["trunk"] = spec.trunk
    if spec.imu is not None:
        out["imu"] = spec.imu
    return out


def to_json(spec) -> str:
    return json.dumps(mapping_of(spec), sort_keys=True)
