r"""Holding a double-support pose by Jacobi Compensation (beyond the thesis's step).

A replay that ends in a double-support pose must then stand still. The plan's end
pose of the ch. 4 step keeps the CoM over the support foot, near that sole's outer
edge, with the other foot unloaded: on a plant that differs from the model (heavier
trunk, backlash, PD sag) it tips over that edge within about a second, with or
without the step's online compensation. :class:`PoseHold` holds the pose with the
compensation loop of Fig. 4.2 on three tasks, all relative to the support foot:

- the CoM (x, y), moved within ``shift_s`` (smoothstep) from its target at the start of
  the hold to the centre of the two soles, where a statically stable pose has the most
  margin ("move hip over the supporting area", sec. 4.3);
- the other foot's position, held (:math:`\dot x_c = 0` on its rows);
- the trunk's roll and pitch, held upright at their planned values (without this
  task the redundant correction lets the trunk roll in the null space of the others).

The hold starts when :meth:`start` is called: by the caller at the other foot's
touchdown (measured by its force/torque sensor, :func:`foot_loaded`) or at the end
of the plan, whichever is first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.posture.compensator import CompensationCommand, CompensationParams, JacobiCompensator
from bipedlab.posture.configuration import Configuration
from bipedlab.posture.orientation_task import OrientationTask
from bipedlab.posture.tasks import ComTask, FrameTask


@dataclass(frozen=True, kw_only=True)
class PoseHoldParams:
    """Parameters of :class:`PoseHold`.

    Attributes:
        gain_p: Γ_P of the CoM and trunk rows [1/s], >= 0.
        gain_d: Γ_D of the CoM and trunk rows [-], >= 0.
        shift_s: time in which the CoM target moves to the centre of the soles [s], > 0.
        compensation: inverse, damping and limits of the loop (its gains are replaced by the above).
    """

    gain_p: float = 0.5
    gain_d: float = 1.0
    shift_s: float = 1.0
    compensation: CompensationParams = CompensationParams()

    def __post_init__(self) -> None:
        for name in ("gain_p", "gain_d", "shift_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name == "shift_s" and v == 0):
                raise ConfigError(f"PoseHoldParams.{name} must be finite and {'> 0' if name == 'shift_s' else '>= 0'}, got {v!r}", field=name)


def foot_loaded(wrench: np.ndarray, threshold_n: float) -> bool:
    """True if a foot's force/torque reading ``wrench`` (fx, fy, fz, tx, ty, tz) [N, N m] carries more than ``threshold_n`` [N].

    The sensor reads the force the foot exerts on its sole (pushing down: fz < 0).
    """
    return bool(-float(wrench[2]) > threshold_n)


class PoseHold:
    """Jacobi Compensation that holds a double-support pose (see the module doc).

    Args:
        conf: the controller's configuration (joints = the legs).
        support: frame of the foot the tasks are relative to.
        other: frame of the other foot (also on the ground).
        trunk: frame of the trunk (kept upright).
        params: gains, shift time and the loop's inverse.
    """

    def __init__(self, conf: Configuration, support: str, other: str, trunk: str, params: PoseHoldParams | None = None) -> None:
        self.params = params or PoseHoldParams()
        p = self.params
        self.conf = conf
        self.tasks = (ComTask("xy", relative_to=support), FrameTask(other, relative_to=support), OrientationTask(trunk, ("x", "y"), relative_to=support))
        gains_p = (p.gain_p, p.gain_p, 0.0, 0.0, 0.0, p.gain_p, p.gain_p)
        gains_d = (p.gain_d, p.gain_d, 0.0, 0.0, 0.0, p.gain_d, p.gain_d)
        self.compensator = JacobiCompensator(conf, self.tasks, replace(p.compensation, gain_p=gains_p, gain_d=gains_d))
        self._t0: float | None = None

    @property
    def started(self) -> bool:
        return self._t0 is not None

    def start(self, t: float, q_a: np.ndarray, q_c: np.ndarray, q_plan: np.ndarray) -> None:
        """Begin the hold at time ``t`` [s].

        Args:
            t: start time [s].
            q_a: measured angles of the configuration's joints [rad], shape (n,).
            q_c: the correction already superposed on the reference [rad], shape (n,) (kept, then corrected further).
            q_plan: the planned full configuration at the hold (the trunk's planned orientation), shape (nq,).
        """
        conf = self.conf
        conf.update_joints(q_a)
        com_now = self.tasks[0].compute_position(conf)
        centre = 0.5 * self.tasks[1].compute_position(conf)[:2]  # support sole at the origin of its own frame
        q_meas = conf.q.copy()
        conf.update(q_plan)
        trunk = self.tasks[2].compute_position(conf)
        conf.update(q_meas)
        self._t0, self._com0, self._centre, self._trunk = float(t), com_now, centre, trunk
        self._other = np.zeros(3)  # the other foot's rows have zero gains: held wherever it is
        self.compensator.reset(q_c)

    def com_target(self, t: float) -> np.ndarray:
        """The CoM target (x, y) [m] in the support-foot frame at time ``t`` [s] of the hold."""
        s = min(max((t - self._t0) / self.params.shift_s, 0.0), 1.0)
        s = s * s * (3.0 - 2.0 * s)
        return (1.0 - s) * self._com0 + s * self._centre

    def step(self, t: float, q_a: np.ndarray, q_t: np.ndarray) -> CompensationCommand:
        """One tick of the hold: q_d = q_t + q_c [rad] for the reference ``q_t`` at the measured ``q_a`` (shape (n,))."""
        if self._t0 is None:
            raise ConfigError("PoseHold.step before start()", field="hold")
        return self.compensator.step(t, q_a, q_t, [self.com_target(t), self._other, self._trunk])
