"""The optimal-control gait of :mod:`bipedlab.gait` as a gait source (thesis sec. 3.3).

The robot's total mass can differ from the built-in model's: every link's mass is
scaled by ``mass_kg / spec mass`` (``link_mass_add_kg`` of the gait options; the
inertias follow with uniform density), and the co-design loop's drive masses are
added on top. The previous solution warm-starts the next solve.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping

from bipedlab.actuators.trajectory import Trajectory
from bipedlab.exceptions import ConfigError


def mass_scaling(robot: str, mass_kg: float | None) -> dict[str, float]:
    """Per-link mass additions [kg] that bring ``robot`` to ``mass_kg`` total (None: none)."""
    if mass_kg is None:
        return {}
    from bipedlab.models import load_robot

    spec = load_robot(robot)
    total = sum(link.inertial.mass for link in spec.links)
    if not mass_kg > 0:
        raise ConfigError(f"mass_kg must be > 0, got {mass_kg!r}", field="mass_kg")
    return {link.name: link.inertial.mass * (mass_kg / total - 1.0) for link in spec.links}


def joint_parents(robot: str) -> dict[str, str]:
    """Joint name -> parent link name of every moving joint of ``robot``."""
    from bipedlab.models import load_robot

    return {j.name: j.parent for j in load_robot(robot).moving_joints()}


@dataclass(frozen=True, kw_only=True)
class OptimizedGait:
    """Optimized one-step gait (``bipedlab.gait.solve_gait``).

    Attributes:
        robot: built-in planar biped name, e.g. ``"planar5-12kg"``, or a robot file path.
        speed_m_s: forward speed [m/s].
        power_w: per-joint power bound P_W (3.1) [W] (None: free).
        nodes: collocation nodes.
        mass_kg: total robot mass before drives [kg] (None: the model's).
        options: further :class:`bipedlab.gait.GaitOptions` fields.
    """

    robot: str = "planar5-12kg"
    speed_m_s: float = 0.555
    power_w: float | None = 20.0
    nodes: int = 30
    mass_kg: float | None = None
    options: Mapping[str, object] = field(default_factory=dict)
    responsive: bool = field(default=True, init=False)

    @cached_property
    def _mass_scaling(self) -> dict[str, float]:
        """:func:`mass_scaling` of this robot and mass, once (it loads the robot; a file is parsed each time)."""
        return mass_scaling(self.robot, self.mass_kg)

    def trajectory(self, *, motor_lines: Mapping[str, tuple[float, float]] = {}, link_mass_add_kg: Mapping[str, float] = {}, warm=None):
        from bipedlab.gait import GaitOptions, solve_gait

        add = dict(self._mass_scaling)
        for link, dm in link_mass_add_kg.items():
            add[link] = add.get(link, 0.0) + dm
        opts = GaitOptions(robot=self.robot, speed_m_s=self.speed_m_s, power_w=self.power_w, nodes=self.nodes,
                           motor_lines=dict(motor_lines), link_mass_add_kg=add, **dict(self.options))
        result = solve_gait(opts, warm_start=warm)
        return Trajectory(result.t, result.qd, result.u, tuple(result.spec_joint_names)), result
