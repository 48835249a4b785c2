"""The conventional baseline: a PD on the driven part, blind to the backlash clutch's modes.

EXTENSION / FLEXION: theta_ref = theta_cmd -/+ theta_gap, stepped when the mode
changes (no transition mode, no spline, no free mode); FREE: the drive follows the
shank (mid-gap), like the hybrid controller; with ``ignore_gap`` the reference is
theta_cmd itself (a position controller that ignores the backlash). Same
``step(t, sensors, command) -> torque`` as :class:`~bipedlab.knee.controller.KneeController`.
"""

from __future__ import annotations

from bipedlab.knee.controller import KneeCommand, KneeSensors, check_sensors
from bipedlab.knee.modes import KneeMode
from bipedlab.knee.params import KneeParams


class PDKneeController:
    """PD position control of the driven part with the contact offset."""

    def __init__(self, params: KneeParams | None = None, *, ignore_gap: bool = False) -> None:
        self.params = params or KneeParams()
        self.ignore_gap = ignore_gap

    def reset(self) -> None:
        """Stateless; kept for the controller protocol."""

    def step(self, t: float, sensors: KneeSensors, command: KneeCommand) -> float:
        """Drive torque [N m] for one sample (raises ConfigError on a non-finite reading)."""
        check_sensors(sensors)
        p = self.params
        if command.mode is KneeMode.FREE:
            ref, ref_dot, kp, kd = sensors.theta_shank, sensors.theta_shank_dot, p.free_kp_nm_rad, p.free_kd_nms_rad
        else:
            offset = 0.0 if self.ignore_gap else command.mode.side * p.theta_gap_rad
            ref, ref_dot, kp, kd = command.theta_cmd - offset, command.theta_cmd_dot, p.kp_nm_rad, p.kd_nms_rad
        tau = kp * (ref - sensors.theta_drive) + kd * (ref_dot - sensors.theta_drive_dot)
        return max(min(tau, p.torque_limit_nm), -p.torque_limit_nm)
