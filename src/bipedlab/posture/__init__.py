"""Online posture correction: Jacobi Compensation, its analysis and teach-in (thesis ch. 4).

- :class:`Configuration`: the controller's kinematics at the measured joints.
- :class:`FrameTask`, :class:`ComTask`, :func:`stack`, :class:`StackedTask`: task coordinates and J (4.1, 4.10).
- :class:`OrientationTask`: rotation-vector components of a frame (relative or absolute).
- :func:`pseudo_inverse` (4.3), :func:`sr_inverse` (4.27), :class:`NakamuraDamping`.
- :class:`JacobiCompensator`: the correction loop (4.4, 4.7, Fig. 4.2).
- :mod:`bipedlab.posture.analysis`: σ, κ (4.13), Δ (4.14), Γ (4.28), Lyapunov (4.21-4.22).
- :class:`TeachInTable`, :func:`cartesian_offset`: teach-in offsets (sec. 4.6.2).
"""

from bipedlab.posture.analysis import (
    LyapunovCheck,
    TrajectoryMeasures,
    condition_number,
    difference_measure,
    error_measure,
    inverse_singular_values,
    lyapunov_check,
    trajectory_jacobians,
    trajectory_measures,
)
from bipedlab.posture.compensator import CompensationCommand, CompensationParams, JacobiCompensator, Status
from bipedlab.posture.configuration import Configuration
from bipedlab.posture.inverse import InverseKind, NakamuraDamping, manipulability, nakamura_damping, pseudo_inverse, sr_inverse
from bipedlab.posture.tasks import Axis, ComTask, FrameTask, StackedTask, Task, check_tasks, stack, stacked_error
from bipedlab.posture.orientation_task import OrientationTask
from bipedlab.posture.teach_in import TeachInTable, cartesian_offset

__all__ = [
    "Axis",
    "CompensationCommand",
    "CompensationParams",
    "ComTask",
    "Configuration",
    "FrameTask",
    "InverseKind",
    "JacobiCompensator",
    "LyapunovCheck",
    "NakamuraDamping",
    "OrientationTask",
    "StackedTask",
    "Status",
    "Task",
    "TeachInTable",
    "TrajectoryMeasures",
    "cartesian_offset",
    "check_tasks",
    "condition_number",
    "difference_measure",
    "error_measure",
    "inverse_singular_values",
    "lyapunov_check",
    "manipulability",
    "nakamura_damping",
    "pseudo_inverse",
    "sr_inverse",
    "stack",
    "stacked_error",
    "trajectory_jacobians",
    "trajectory_measures",
]
