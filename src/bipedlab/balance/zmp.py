r"""Zero moment point from the full dynamics (2.6).

The ground must supply the rate of change of the robot's momentum minus
gravity. With the centroidal momentum (linear :math:`m\dot c`, angular
:math:`k_G` about the CoM) from Pinocchio,

.. math::

    F_R = m(\ddot c - g), \qquad M_{R,G} = \dot k_G ,

and the ZMP is the point of the ground plane where this wrench has no
horizontal moment, which is (2.6) summed over the links
(:func:`bipedlab.balance.wrench.zero_moment_point`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from bipedlab.balance._checks import finite, state_vector
from bipedlab.balance.wrench import _zmp_3
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError


def required_contact_wrench(robot: RobotModel, q, v, a, *, data: pin.Data | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The total external (contact) wrench that produces the motion ``(q, v, a)``.

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) [m, rad].
        v: velocity, shape (nv,) [m/s, rad/s] (Pinocchio: base twist in the base frame).
        a: acceleration ``dv/dt``, shape (nv,) [m/s^2, rad/s^2].
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).

    Returns:
        ``(force, moment, com)``: force [N] and moment about the CoM [N m],
        world frame, and the CoM [m], each shape (3,).
    """
    model = robot.model
    q = state_vector(robot, q, "q", model.nq)
    v = state_vector(robot, v, "v", model.nv)
    a = state_vector(robot, a, "a", model.nv)
    data = model.createData() if data is None else data
    dh = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    force = dh.linear - data.mass[0] * model.gravity.linear
    return force, dh.angular.copy(), data.com[0].copy()


def zmp(robot: RobotModel, q, v, a, *, plane_height: float = 0.0, data: pin.Data | None = None) -> np.ndarray:
    """ZMP (2.6) [m], shape (3,), on the ground plane ``z = plane_height``.

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) [m, rad].
        v: velocity, shape (nv,) [m/s, rad/s].
        a: acceleration, shape (nv,) [m/s^2, rad/s^2].
        plane_height: ground height [m].
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional; saves ~10 us a call).

    Raises:
        ConfigError: bad shapes, non-finite input, or a motion that would need
            the ground to pull (vertical reaction <= 0, e.g. free fall).
    """
    h = finite(plane_height, "plane_height")
    force, moment, com = required_contact_wrench(robot, q, v, a, data=data)
    return _zmp_3(force, moment, com, h)  # pinocchio's output is finite for finite (checked) input


def zmp_series(robot: RobotModel, q, v, a, *, plane_height: float = 0.0) -> np.ndarray:
    """:func:`zmp` along a trajectory: ``q`` (T, nq), ``v`` and ``a`` (T, nv) -> (T, 3) [m]."""
    q, v, a = np.atleast_2d(q), np.atleast_2d(v), np.atleast_2d(a)
    if not (len(q) == len(v) == len(a)):
        raise ConfigError(f"`q`, `v`, `a` must have the same number of samples, got {len(q)}, {len(v)}, {len(a)}", field="v")
    data = robot.data()
    return np.array([zmp(robot, qi, vi, ai, plane_height=plane_height, data=data) for qi, vi, ai in zip(q, v, a)])
