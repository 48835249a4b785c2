r"""Centre of mass (2.1) and its ground projection, the GCoM (2.2).

.. math::

    p_{CoM} = \frac{\sum_i m_i p_i}{\sum_i m_i}, \qquad
    \sum_i (p_{GCoM} - p_i) \times m_i g = 0 .

(2.2) says :math:`p_{GCoM} - p_{CoM}` is parallel to :math:`g`: the GCoM is
the CoM projected along gravity onto the ground plane.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from bipedlab.balance._checks import as_array, finite, state_vector
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError


def com_position(robot: RobotModel, q, *, data: pin.Data | None = None) -> np.ndarray:
    """Whole-body centre of mass (2.1) [m], shape (3,), world frame.

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) (Pinocchio convention) [m, rad].
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).
    """
    q = state_vector(robot, q, "q", robot.model.nq)
    data = robot.data() if data is None else data
    return np.array(pin.centerOfMass(robot.model, data, q, False))


def com_velocity(robot: RobotModel, q, v, *, data: pin.Data | None = None) -> np.ndarray:
    """CoM velocity [m/s], shape (3,), world frame; ``v`` [m/s, rad/s], shape (nv,)."""
    q = state_vector(robot, q, "q", robot.model.nq)
    v = state_vector(robot, v, "v", robot.model.nv)
    data = robot.data() if data is None else data
    pin.centerOfMass(robot.model, data, q, v, False)
    return np.array(data.vcom[0])


def com_acceleration(robot: RobotModel, q, v, a, *, data: pin.Data | None = None) -> np.ndarray:
    """CoM acceleration [m/s^2], shape (3,), world frame; ``a`` [m/s^2, rad/s^2], shape (nv,)."""
    q = state_vector(robot, q, "q", robot.model.nq)
    v = state_vector(robot, v, "v", robot.model.nv)
    a = state_vector(robot, a, "a", robot.model.nv)
    data = robot.data() if data is None else data
    pin.centerOfMass(robot.model, data, q, v, a, False)
    return np.array(data.acom[0])


def ground_projection(point, gravity, *, plane_height: float = 0.0) -> np.ndarray:
    """Project ``point`` along ``gravity`` onto the plane ``z = plane_height``.

    Args:
        point: point(s) [m], shape (..., 3).
        gravity: gravity vector [m/s^2], shape (3,), with a downward z component.
        plane_height: ground height [m].

    Returns:
        The projected point(s) [m], shape (..., 3).
    """
    p = as_array(point, "point", last=3)
    g = as_array(gravity, "gravity", last=3, ndim=(1,))
    h = finite(plane_height, "plane_height")
    if g[2] >= 0.0:
        raise ConfigError(f"`gravity` must point down (g_z < 0), got {g.tolist()}", field="gravity")
    s = (h - p[..., 2]) / g[2]
    return p + s[..., None] * g


def gcom(robot: RobotModel, q, *, plane_height: float = 0.0, data: pin.Data | None = None) -> np.ndarray:
    """Ground projection of the CoM (2.2) [m], shape (3,), on the plane ``z = plane_height``.

    Args:
        robot: the controller's model (its ``model.gravity`` sets the direction).
        q: configuration, shape (nq,) [m, rad].
        plane_height: ground height [m].
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).
    """
    return ground_projection(com_position(robot, q, data=data), robot.model.gravity.linear, plane_height=plane_height)
