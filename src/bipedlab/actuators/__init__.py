"""Actuator selection (thesis ch. 3): DC motor + gearbox models, catalog, requirements, selection."""

from bipedlab.actuators.dc_motor import DCMotor, Gearbox, TorqueSpeedLine

__all__ = ["DCMotor", "Gearbox", "TorqueSpeedLine"]
