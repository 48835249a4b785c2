r"""Foot rotation indicator (FRI, Goswami 1999; thesis sec. 2.2.2).

The FRI is the point of the foot (sole) plane where the ground reaction would
have to act to keep the stance foot itself still. It is computed from the
dynamics of the robot *without* the stance foot: the ground must carry the
momentum rate of every other body minus its weight, plus the weight of a
motionless foot,

.. math::

    W_{FRI} = \sum_{i \ne foot} (\dot h_i - m_i g) - m_{foot}\, g ,

and the FRI is the point of the sole plane where :math:`W_{FRI}` has no
moment tangent to the plane. It equals the ZMP while the foot is still (flat
on the ground) and, unlike the ZMP, may leave the support polygon; its
distance to the polygon measures how strongly the foot tends to rotate.
Defined for single support on ``foot``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from bipedlab.balance._checks import state_vector
from bipedlab.balance.wrench import zero_moment_point
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError


def _foot_frame(robot: RobotModel, foot: str):
    names = [f.name for f in robot.spec.feet]
    if foot not in names:
        raise ConfigError(f"`foot` must be one of {names} for robot {robot.spec.name!r}, got {foot!r}", field="foot")
    return robot.frame_id(foot)


def _whole_body_wrench(model: pin.Model, data: pin.Data) -> pin.Force:
    """Sum of momentum rate minus gravity of all bodies, world frame, about the origin (after RNEA)."""
    total = pin.Force.Zero()
    for jid in range(1, model.njoints):
        if model.parents[jid] == 0:
            total += data.oMi[jid].act(data.f[jid])
    return total


def _static_subtree_wrench(model: pin.Model, data: pin.Data, jid: int) -> pin.Force:
    """Wrench that holds the subtree of joint ``jid`` still against gravity, world frame, about the origin."""
    g = np.array(model.gravity.linear)
    total = pin.Force.Zero()
    for j in model.subtrees[jid]:
        inertia = model.inertias[j]
        c = data.oMi[j].act(inertia.lever)
        f = -inertia.mass * g
        total += pin.Force(f, np.cross(c, f))
    return total


def fri_wrench(robot: RobotModel, q, v, a, foot: str, *, data: pin.Data | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ground wrench that would keep ``foot`` still, ``(force [N], moment about the origin [N m])``, world frame.

    Leaves ``data`` with the joint placements and the foot frame's placement at ``q``.

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) [m, rad].
        v: velocity, shape (nv,) [m/s, rad/s].
        a: acceleration, shape (nv,) [m/s^2, rad/s^2].
        foot: the stance foot's name (one of ``robot.spec.feet``).
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).
    """
    model = robot.model
    fid = _foot_frame(robot, foot)
    q = state_vector(robot, q, "q", model.nq)
    v = state_vector(robot, v, "v", model.nv)
    a = state_vector(robot, a, "a", model.nv)
    data = model.createData() if data is None else data
    pin.rnea(model, data, q, v, a)
    pin.forwardKinematics(model, data, q)  # rnea leaves oMi untouched
    pin.updateFramePlacement(model, data, fid)
    jid = model.frames[fid].parentJoint
    w = _whole_body_wrench(model, data) - data.oMi[jid].act(data.f[jid]) + _static_subtree_wrench(model, data, jid)
    return np.array(w.linear), np.array(w.angular)


def fri(robot: RobotModel, q, v, a, foot: str, *, data: pin.Data | None = None) -> np.ndarray:
    """Foot rotation indicator [m], shape (3,), world frame, on the sole plane of ``foot``.

    The sole plane passes through the foot frame's origin, normal to its z axis
    (for a flat foot on the ground: the ground plane).

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) [m, rad].
        v: velocity, shape (nv,) [m/s, rad/s].
        a: acceleration, shape (nv,) [m/s^2, rad/s^2].
        foot: the stance foot's name.
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).

    Raises:
        ConfigError: unknown foot, bad shapes, non-finite input, or a wrench
            that does not press the foot onto its plane.
    """
    data = robot.model.createData() if data is None else data
    force, moment = fri_wrench(robot, q, v, a, foot, data=data)
    oMf = data.oMf[robot.frame_id(foot)]
    R, o = np.array(oMf.rotation), np.array(oMf.translation)
    # The wrench in the foot frame, moment about the foot origin; the plane is z_foot = 0.
    f_loc = R.T @ force
    m_loc = R.T @ (moment - np.cross(o, force))
    p_loc = zero_moment_point(f_loc, m_loc, np.zeros(3), plane_height=0.0)
    return o + R @ p_loc
