"""Controller-side dynamics: Pinocchio models built from the robot spec."""

from bipedlab.dynamics.pinocchio_model import RobotModel, build_model

__all__ = ["RobotModel", "build_model"]
