r"""Whole-body inverse dynamics as one QP (DAQP): task accelerations, contact wrenches, drive limits.

Each control tick, at the estimated state :math:`(q, v)` of the leg model (floating base and leg
joints), it solves for the accelerations :math:`a` and the contact wrenches :math:`f_c` of the
soles on the ground (each in its sole's frame):

.. math::
    \min_{a, f} \; \sum_i w_i \| J_i a + \dot J_i v - \ddot x_i^* \|^2 + w_f \| f \|^2 + w_\tau \| \tau \|^2 + \lambda \| a \|^2

subject to

- the floating base's rows of the equations of motion, :math:`M_u a + h_u = J_{c,u}^T f`
  (the base has no actuator: all of its motion comes from the contact wrenches);
- each loaded sole at rest: :math:`J_c a + \dot J_c v = -k_c v_c`;
- each contact wrench inside its sole: normal force :math:`f_z \ge f_{min}`, friction pyramid
  :math:`|f_x|, |f_y| \le \mu f_z / \sqrt 2`, CoP inside the sole
  (:math:`|m_x| \le s\,h_y f_z`, :math:`|m_y| \le s\,h_x f_z`), torsion :math:`|m_z| \le \mu_t f_z`, or with
  ``wrench_cone`` the contact wrench cone of the rectangle (below);
- every joint torque :math:`\tau = M_a a + h_a - J_{c,a}^T f` inside its drive's limit, and every
  joint speed after one period inside its speed limit.

Where these cannot all hold, the QP drops first the hard CoM rows (``com_xy_hard``), then the speed bounds of the
joints already at or beyond their speed limit (the bound asks them to brake to it within one period), then every speed
bound, then the drive limits (:attr:`WbcSolution.relaxed`, :attr:`WbcSolution.speed_dropped`).
Both bounds hold for the torques :math:`\tau` the QP hands to the servo as feed-forward; the servo's PD on the
reference posture adds its own torque on top, which neither bound sees.

The contact wrench cone (``WbcGains.wrench_cone``; Caron, Pham and Nakamura, "Stability of surface contacts for
humanoid robots: closed-form formulae of the contact wrench cone for rectangular support areas", ICRA 2015) is
the set of wrenches that friction pyramids :math:`|f_{x,i}|, |f_{y,i}| \le \mu' f_{z,i}` (:math:`\mu' = \mu/\sqrt 2`)
at the four corners :math:`(\pm X, \pm Y)` of the sole (:math:`X = s\,h_x`, :math:`Y = s\,h_y`) can give: the
pyramid and CoP rows above and, for the torsion,

.. math::
    -\mu'(X+Y) f_z + |Y f_x - \mu' m_x| + |X f_y - \mu' m_y| \;\le\; m_z \;\le\;
    \mu'(X+Y) f_z - |Y f_x + \mu' m_x| - |X f_y + \mu' m_y|

(eight linear rows, one per sign of the absolute values; exact for the rectangle). MuJoCo's sole contacts are points
at the sole's corners without torsional friction of their own, so this is the torsion the plant's sole can hold: up to
:math:`\mu'(X+Y) f_z` with the CoP at the centre and no shear, none with the CoP at a corner.

The tasks :math:`\ddot x_i^*` are PD laws on the estimated state plus feed-forward: the CoM
acceleration (the walk's DCM law sets its horizontal part), the trunk orientation, the swing
sole's pose, the joints' reference posture, and the centroidal angular momentum (damped).
The torques :math:`\tau` go to the joints; the motion follows from the physics, so the drives'
torque limits hold by construction, not by clipping a stiff servo's demand.

This is the task-space inverse dynamics of TSID (Del Prete et al.) and of the momentum-based
controllers of Atlas and Valkyrie, on Pinocchio for the leg model; it is not an IK
(:mod:`bipedlab.walking.qp_ik` is the kinematic QP that plans the reference posture).

It runs compiled (``native/wbc.hpp``: Pinocchio's C++ and eiquadprog, the dual active-set QP solver
of TSID), called through the public records below as Ruckig's Python calls its C++: the setup goes in
once (:class:`WbcSetup`), each tick's :class:`WbcTargets` in and a :class:`WbcSolution` out. The QP is
strictly convex (``damping`` > 0 on the accelerations, ``w_force`` > 0 on the wrenches), so its optimum is
unique; ``tests/walking/_wbc_reference.py`` keeps the same problem in numpy and DAQP as the test reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.walking.ik import LegModel
from bipedlab.walking.qp_ik import NO_BOUND


@dataclass(frozen=True, kw_only=True)
class WbcGains:
    """Task gains (stiffness kp [1/s^2], damping kd [1/s]) and weights of :class:`InverseDynamicsQp`.

    Attributes:
        com_kp, com_kd: vertical CoM (the horizontal part comes from the walk's DCM law).
        trunk_kp, trunk_kd: trunk orientation. swing_kp, swing_kd: swing sole pose.
        posture_kp, posture_kd: joints towards the reference posture.
        momentum_kd: damping of the centroidal angular momentum [1/s].
        contact_kd: damping of a loaded sole's residual velocity [1/s].
        w_com, w_trunk, w_swing, w_posture: task weights.
        w_posture_free: posture weight of the free (upper-body) joints (they are not to carry the CoM task).
        w_momentum, w_momentum_z: weights of the angular momentum's horizontal and vertical components.
        w_force: weight of the contact wrenches (prefers even loads and the sole's centre).
        w_torque: weight of the joint torques (no internal forces between two loaded soles; the least effort).
        damping: Tikhonov weight on the accelerations.
        mu: friction coefficient of the pyramid. torsion_m: torsional friction per newton of load [m] (without
            ``wrench_cone``).
        cop_fraction: share of the sole's half size that the CoP may use.
        min_normal_n_per_kg: least normal force of a loaded sole per kg of robot [N/kg].
        com_xy_hard: the horizontal CoM acceleration (the DCM law's CMP) as an equality of the QP instead of a weighted
            task: the other tasks share what is left, the angular momentum takes up what the CoP bound cannot (dropped
            for a tick where it cannot hold with the contacts and the drives).
        wrench_cone: each sole's wrench inside the contact wrench cone of its rectangle (module docstring): the torsion
            bound follows the CoP and the shear (zero at a corner) instead of ``torsion_m`` fz.
    """

    com_kp: float = 200.0
    com_kd: float = 30.0
    trunk_kp: float = 300.0
    trunk_kd: float = 35.0
    swing_kp: float = 600.0
    swing_kd: float = 50.0
    posture_kp: float = 150.0
    posture_kd: float = 25.0
    momentum_kd: float = 10.0
    contact_kd: float = 20.0
    w_com: float = 100.0
    w_trunk: float = 10.0
    w_swing: float = 30.0
    w_posture: float = 0.1
    w_posture_free: float = 10.0
    w_momentum: float = 0.05
    w_momentum_z: float = 1.0
    w_force: float = 1e-5
    w_torque: float = 1e-3
    damping: float = 1e-6
    mu: float = 0.7
    torsion_m: float = 0.03
    cop_fraction: float = 0.9
    min_normal_n_per_kg: float = 0.2
    com_xy_hard: bool = False
    wrench_cone: bool = False


class SwingTarget(NamedTuple):
    """The swing sole's reference: world position, velocity, acceleration (3,) and rotation (3, 3)."""

    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    rot: np.ndarray


class WbcTargets(NamedTuple):
    """One tick's references (world frame).

    Attributes:
        contacts: per side (left, right), True while its sole is loaded.
        com_acc: desired CoM acceleration [m/s^2] (3,) (feed-forward; the vertical PD is added).
        com_z: CoM height reference [m]. trunk_rot: trunk orientation reference.
        swing: per side, the swing sole's reference (None for a loaded sole).
        posture_q, posture_v: the joints' reference angles [rad] and speeds [rad/s] (legs, then free joints).
    """

    contacts: tuple[bool, bool]
    com_acc: np.ndarray
    com_z: float
    trunk_rot: np.ndarray
    swing: tuple[SwingTarget | None, SwingTarget | None]
    posture_q: np.ndarray
    posture_v: np.ndarray


class WbcSolution(NamedTuple):
    """The QP's answer: joint torques [N m] and accelerations [rad/s^2] (legs, then free joints), the base's
    acceleration (6, Pinocchio's free-flyer convention), the contact wrenches (per side, sole frame, zeros
    for a swing sole), the QP solver's status (0: optimal), whether bounds had to be dropped to find a solution (``relaxed``:
    speed bounds, first only those of the joints at or beyond their speed limit, then all, then the drive limits too), the
    CoM acceleration the solution gives (world, 3,), per side whether its CoP lies on the sole's bound
    (within 1 %; False for a swing sole), and how many joints' speed bounds were dropped (``speed_dropped``)."""

    tau: np.ndarray
    a: np.ndarray
    a_base: np.ndarray
    wrenches: np.ndarray
    status: int
    relaxed: bool
    com_acc: np.ndarray
    cop_at_edge: tuple[bool, bool]
    speed_dropped: int = 0


@dataclass(frozen=True, kw_only=True)
class WbcSetup:
    """What the compiled inverse dynamics is built from, once (``native/wbc.hpp``'s ``WbcConfig``, field by field).

    Attributes:
        model: the leg model, ``pinocchio.Model.saveToString()``.
        q_index, v_index: per joint of the model (legs, then free joints), its index in ``q`` and in ``v``.
        n_leg: how many of those are leg joints. foot_frames: left and right sole frame ids.
        trunk_frame: the trunk's frame id (-1: the floating base's joint).
        half_left, half_right: the soles' (x, y) half sizes [m].
        tau_max, v_max: per joint, drive torque [N m] and speed [rad/s] limits (:data:`NO_BOUND`: none).
        stall, w0: per joint, the motor line's stall torque [N m] and no-load speed [rad/s] (:data:`NO_BOUND`: no line).
        dt: control period [s]. gains: task gains and weights.
    """

    model: str
    q_index: tuple[int, ...]
    v_index: tuple[int, ...]
    n_leg: int
    foot_frames: tuple[int, int]
    trunk_frame: int
    half_left: tuple[float, float]
    half_right: tuple[float, float]
    tau_max: tuple[float, ...]
    v_max: tuple[float, ...]
    stall: tuple[float, ...]
    w0: tuple[float, ...]
    dt: float
    gains: WbcGains


def _bounded(values, n: int, what: str) -> tuple[float, ...]:
    x = np.broadcast_to(np.asarray(values, float), (n,))
    if np.isnan(x).any() or (x <= 0).any():
        raise ConfigError(f"inverse dynamics: every {what} must be positive (inf: none), got {x.tolist()}", field=what)
    return tuple(float(v) for v in np.where(np.isfinite(x), x, NO_BOUND))


class InverseDynamicsQp:
    """Task-space inverse dynamics with contact wrenches and drive limits, one QP per tick (compiled).

    Args:
        legs: the reduced model: the legs and the upper-body joints left free in it (waist, arms: they take up
            the swing legs' moment about the vertical, thesis App. A.2); the locked ones ride on the trunk.
        sole_half_sizes: per side, the sole's (x, y) half size [m].
        effort_limit, velocity_limit: per joint of the model, legs then free joints [N m], [rad/s] (inf: unbounded).
        dt: control period [s] (for the speed bound). trunk_frame: the trunk's frame (default: the base).
        gains: task gains and weights.
        motor_line: per joint, (stall torque at the bus voltage [N m], no-load speed [rad/s]) of a DC drive: the torque
            that drives the joint at speed w is at most stall (1 - w / w0) (thesis (B.9)); inf: no line.

    Raises:
        ConfigError: the model's joints are not all in ``legs``, a limit is not positive, or the compiled
            extension is not built (``bipedlab.native``).
    """

    def __init__(self, legs: LegModel, *, sole_half_sizes, effort_limit: np.ndarray, velocity_limit: np.ndarray, dt: float,
                 trunk_frame: str | None = None, gains: WbcGains | None = None, motor_line: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        from bipedlab import native

        if not native.available():
            raise ConfigError(f"the whole-body inverse dynamics runs compiled: {native.UNAVAILABLE_REASON}", field="controller")
        self.legs, self.gains, self.dt = legs, gains or WbcGains(), dt
        m = legs.model
        self.model, self.nv = m, m.nv
        self.mass = float(pin.computeTotalMass(m))
        vi = np.asarray(legs.joint_v_index, int)
        if len(vi) != m.nv - 6:
            raise ConfigError("inverse dynamics needs every joint of its model in legs.leg_joints or legs.free_joints", field="robot")
        n_j = len(vi)
        stall, w0 = motor_line if motor_line is not None else (np.inf, np.inf)
        trunk = m.getFrameId(trunk_frame) if trunk_frame is not None and m.existFrame(trunk_frame) else -1
        half = [tuple(float(x) for x in np.asarray(h, float)) for h in sole_half_sizes]
        self.setup = WbcSetup(model=m.saveToString(), q_index=tuple(int(i) for i in legs.joint_q_index), v_index=tuple(int(i) for i in vi),
                              n_leg=len(legs.leg_joints), foot_frames=(int(legs.foot_frames[0]), int(legs.foot_frames[1])), trunk_frame=int(trunk),
                              half_left=(half[0][0], half[0][1]), half_right=(half[1][0], half[1][1]),
                              tau_max=_bounded(effort_limit, n_j, "effort_limit"), v_max=_bounded(velocity_limit, n_j, "velocity_limit"),
                              stall=_bounded(stall, n_j, "stall torque"), w0=_bounded(w0, n_j, "no-load speed"), dt=float(dt), gains=self.gains)
        self._native = native._tick.InverseDynamics(self.setup)
        self._infeasible = native._tick.WbcInfeasible
        self.status = 0

    @property
    def hard_dropped(self) -> int:
        """Ticks whose hard CoM rows (``com_xy_hard``) could not hold and were dropped."""
        return int(self._native.hard_dropped)

    def solve(self, q: np.ndarray, v: np.ndarray, targets: WbcTargets) -> WbcSolution:
        """Torques that realize ``targets`` best within the contacts and the drives at the state ``(q, v)``.

        Raises:
            ConfigError: no sole is loaded (inverse dynamics of a flight phase is not this controller's), or ``q``, ``v``
                or the posture targets have the wrong size (the compiled QP's checks).
            InfeasibleProblem: no solution even without the speed and drive limits.
        """
        try:
            out = self._native.solve(q, v, targets)
        except self._infeasible as exc:
            raise InfeasibleProblem(str(exc)) from None
        except ValueError as exc:  # the compiled QP's input checks (no loaded sole, sizes): one line, bad input
            raise ConfigError(str(exc), field="contacts" if "loaded sole" in str(exc) else "targets") from None
        self.status = out[4]
        return WbcSolution._make(out)
