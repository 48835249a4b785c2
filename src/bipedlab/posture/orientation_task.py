r"""Orientation task coordinates: components of a frame's rotation vector.

The task position is the rotation vector :math:`x = \log(R_r^T R_f)` of the frame
relative to a reference frame (or the world), so that the compensator's error
:math:`e = x_d - x_a` and Jacobian stay those of a vector. With
:math:`\dot R = [\omega]_\times R` and :math:`\omega = R_r^T(\omega_f - \omega_r)`,

.. math:: J = J_{\log}(R)\, R^T R_r^T (J_{f,\omega} - J_{r,\omega}),

where :math:`J_{\log}` is Pinocchio's ``Jlog3`` (valid away from rotations by pi).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

from bipedlab.posture.configuration import Configuration
from bipedlab.posture.tasks import Axis, _axes, _SelectedRows


@dataclass(frozen=True)
class OrientationTask(_SelectedRows):
    """Selected components of a frame's rotation vector [rad].

    Attributes:
        frame: Pinocchio frame name.
        axes: components of the rotation vector, a subset of x, y, z.
        relative_to: reference frame, None for the world.
    """

    frame: str
    axes: tuple[Axis, ...] = (Axis.X, Axis.Y, Axis.Z)
    relative_to: str | None = None

    def __init__(self, frame: str, axes: Sequence[Axis | str] = ("x", "y", "z"), relative_to: str | None = None) -> None:
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "axes", _axes(axes, "OrientationTask"))
        object.__setattr__(self, "relative_to", relative_to)
        object.__setattr__(self, "_row_tuple", tuple(a.value for a in self.axes))

    def compute(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """Rotation-vector components (dim,) [rad] and their Jacobian (dim, n) [rad/rad]."""
        fid = conf.frame_id(self.frame)
        rot_f, _ = conf.placement(fid)
        jw = conf.frame_jacobian(fid)[3:]
        if self.relative_to is not None:
            rid = conf.frame_id(self.relative_to)
            rot_r, _ = conf.placement(rid)
            rel = rot_r.T @ rot_f
            jw = rot_r.T @ (jw - conf.frame_jacobian(rid)[3:])
        else:
            rel = np.array(rot_f)
        jac = pin.Jlog3(rel) @ rel.T @ jw
        rows = list(self._rows)
        return pin.log3(rel)[rows], jac[conf.select(self._rows)]

    def check(self, conf: Configuration) -> None:
        conf.frame_id(self.frame)
        if self.relative_to is not None:
            conf.frame_id(self.relative_to)
