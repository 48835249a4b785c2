"""Compiling a robot spec into a MuJoCo model (the plant).

:class:`Plant` holds the compiled ``MjModel`` and name -> index maps for the
joints, actuators and sensors, so that the control loop reads sensors by name
and never relies on MuJoCo's internal ordering.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Mapping

import mujoco
import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.mjcf import MjcfOptions, nominal_qpos, to_mjcf
from bipedlab.models.spec import RobotSpec


@dataclass(frozen=True, eq=False)
class Plant:
    """A spec compiled for MuJoCo.

    Attributes:
        spec: the robot description.
        model: the compiled ``mujoco.MjModel``.
        xml: the MJCF it was compiled from.
    """

    spec: RobotSpec
    model: mujoco.MjModel
    xml: str

    def make_data(self, *, nominal: bool = True) -> mujoco.MjData:
        """New ``MjData``, in the nominal pose (keyframe ``nominal``) by default."""
        data = mujoco.MjData(self.model)
        if nominal:
            data.qpos[:] = nominal_qpos(self.spec)
        mujoco.mj_forward(self.model, data)
        return data

    @cached_property
    def joint_qpos_index(self) -> Mapping[str, int]:
        m = self.model
        return {m.joint(i).name: int(m.jnt_qposadr[i]) for i in range(m.njnt) if m.jnt_type[i] in (2, 3)}

    @cached_property
    def joint_dof_index(self) -> Mapping[str, int]:
        m = self.model
        return {m.joint(i).name: int(m.jnt_dofadr[i]) for i in range(m.njnt) if m.jnt_type[i] in (2, 3)}

    @cached_property
    def sole_sites(self) -> tuple[int, ...]:
        """The feet's sites (MuJoCo ids), the left foot's first."""
        return tuple(self.model.site(f.name).id for f in sorted(self.spec.feet, key=lambda f: f.side != "left"))

    @cached_property
    def actuator_index(self) -> Mapping[str, int]:
        return {self.model.actuator(i).name: i for i in range(self.model.nu)}

    def sensor(self, data: mujoco.MjData, name: str) -> np.ndarray:
        """The reading of sensor ``name`` (a copy)."""
        try:
            s = self.model.sensor(name)
        except KeyError:
            raise ModelError(f"plant {self.spec.name!r} has no sensor {name!r}", element=name) from None
        return np.array(data.sensordata[s.adr[0] : s.adr[0] + s.dim[0]])


def build_plant(spec: RobotSpec, options: MjcfOptions | None = None, *, slope_deg: float = 0.0) -> Plant:
    """Compile ``spec`` into a MuJoCo model.

    Args:
        slope_deg: tilt of the floor plane about the world y axis through the origin [deg]: ground height
            ``x tan(slope)``, positive uphill along +x (the slope walks' scene; gravity stays vertical). The tilt
            is compiled in: MuJoCo does not recompute the pose of a world geom changed after compiling.
    """
    xml = to_mjcf(spec, options)
    if slope_deg:
        xml = _tilt_floor(xml, slope_deg)
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        raise ModelError(f"MuJoCo rejected the MJCF of {spec.name!r}: {exc}") from None
    return Plant(spec=spec, model=model, xml=xml)



def _tilt_floor(xml: str, slope_deg: float) -> str:
    import math
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    floor = root.find(".//worldbody/geom[@name='floor']")
    if floor is None:
        raise ModelError("the scene has no floor to tilt (MjcfOptions.floor is off)", element="floor")
    half = -0.5 * math.radians(slope_deg)
    floor.set("quat", f"{math.cos(half):.12g} 0 {math.sin(half):.12g} 0")
    return ET.tostring(root, encoding="unicode")
