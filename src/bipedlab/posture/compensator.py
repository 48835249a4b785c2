r"""Jacobi Compensation as a controller (thesis sec. 4.2, Figs. 4.2 and 4.5).

Each tick at the measured joint angles :math:`q_a`:

.. math::

    e = x_d - x_a(q_a), \qquad \dot x_c = \Gamma_P e + \Gamma_D \dot e, \qquad
    \dot q_c = J^{*}(q_a)\,\dot x_c, \qquad q_c \mathrel{+}= \dot q_c\,T, \qquad
    q_d = q_t + q_c.

Sign convention: the thesis writes (4.7) with :math:`x_a - x_d`; with positive
gains and :math:`\dot x_a = J \dot q_c` that is positive feedback, so we use
:math:`e = x_d - x_a` (then :math:`\dot e = -\Gamma_P e` for perfect joint
tracking and :math:`\Gamma_D = 0`: the loop converges).

Near a singularity with k = 0 the inverse does not exist or is huge: the
controller then falls back to a truncated-SVD pseudoinverse, scales
:math:`\dot q_c` down onto the joint velocity limits, reports
:attr:`Status.LIMITED` and warns once (never NaN or unbounded).
"""

from __future__ import annotations

import enum
import math
import warnings
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np
from scipy.linalg.lapack import dposv

from bipedlab.exceptions import ConfigError
from bipedlab.posture.configuration import Configuration
from bipedlab.posture.inverse import InverseKind, NakamuraDamping, check_damping
from bipedlab.posture.tasks import StackedTask, Task


class Status(enum.Enum):
    """Outcome of one compensation tick."""

    OK = "ok"
    LIMITED = "limited"  # q̇_c scaled down onto the joint velocity limits
    SINGULAR = "singular"  # J J^T + k I not invertible: truncated-SVD pseudoinverse used (and limited)


@dataclass(frozen=True, kw_only=True)
class CompensationParams:
    """Parameters of :class:`JacobiCompensator`.

    Attributes:
        gain_p: Γ_P [1/s], a scalar or one entry per task row (diagonal), >= 0.
        gain_d: Γ_D [-], a scalar or per task row, >= 0.
        inverse: pseudoinverse (4.3) or SR-inverse (4.27).
        k: SR weight [(m/rad)^2] (ignored for PSEUDO), >= 0.
        adaptive: Nakamura's adapted k (replaces ``k``) or None.
        ctrl_dt: control period T [s] (the integration step of q_c).
        velocity_limit: |q̇_c| bound per joint [rad/s], a scalar or per joint.
    """

    gain_p: float | tuple[float, ...] = 5.0
    gain_d: float | tuple[float, ...] = 0.0
    inverse: InverseKind = InverseKind.SR
    k: float = 1e-4
    adaptive: NakamuraDamping | None = None
    ctrl_dt: float = 0.004
    velocity_limit: float | tuple[float, ...] = 8.0

    def __post_init__(self) -> None:
        for name in ("gain_p", "gain_d", "velocity_limit"):
            vals = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if not np.all(np.isfinite(vals)) or np.any(vals < 0) or (name == "velocity_limit" and np.any(vals == 0)):
                raise ConfigError(f"CompensationParams.{name} must be finite and {'> 0' if name == 'velocity_limit' else '>= 0'}, got {getattr(self, name)!r}", field=name)
        check_damping(self.k)
        if not isinstance(self.inverse, InverseKind):
            raise ConfigError(f"CompensationParams.inverse must be an InverseKind ({', '.join(i.value for i in InverseKind)}), got {self.inverse!r}", field="inverse")
        if not math.isfinite(self.ctrl_dt) or self.ctrl_dt <= 0:
            raise ConfigError(f"CompensationParams.ctrl_dt must be > 0 [s], got {self.ctrl_dt}", field="ctrl_dt")


class CompensationCommand(NamedTuple):
    """One tick's output (immutable): q_d = q_t + q_c [rad], q_c [rad], q̇_c [rad/s], e [m], status."""

    q_d: np.ndarray
    q_c: np.ndarray
    qdot_c: np.ndarray
    error: np.ndarray
    status: Status


def _vec(value, n: int, name: str) -> np.ndarray:
    v = np.atleast_1d(np.asarray(value, dtype=float))
    if v.size == 1:
        return np.full(n, v[0])
    if v.size != n:
        raise ConfigError(f"{name} has {v.size} entries, expected 1 or {n}", field=name)
    return v.copy()


class JacobiCompensator:
    """Online posture correction q_d = q_t + ∫ J*(q_a) ẋ_c dt (Fig. 4.2).

    Args:
        conf: the controller's configuration (joints = the correction's joints).
        tasks: task coordinates, stacked in order.
        params: gains, inverse and limits.
    """

    def __init__(self, conf: Configuration, tasks: Sequence[Task], params: CompensationParams | None = None) -> None:
        self.stacked = StackedTask(conf, tasks)
        self.conf = conf
        self.tasks = tuple(tasks)
        self.params = params or CompensationParams()
        self.m = self.stacked.dim
        if self.m > conf.n:
            raise ConfigError(f"{self.m} task rows exceed the {conf.n} joints (m <= n needed)", field="tasks")
        self._gp = _vec(self.params.gain_p, self.m, "gain_p")
        self._gd = _vec(self.params.gain_d, self.m, "gain_d")
        self._vmax = _vec(self.params.velocity_limit, conf.n, "velocity_limit")
        self._inv_vmax = 1.0 / self._vmax
        self._vmin2 = float(self._vmax.min() ** 2)  # |q̇|_2 <= min(v_max) bounds every |q̇_i| (a cheap first test)
        self._use_d = bool(np.any(self._gd))
        self._rotation_free = self.stacked.rotation_free
        self._shape, self._blocks, self._dt = (self.m,), (-1, 3), self.params.ctrl_dt
        pseudo = self.params.inverse is InverseKind.PSEUDO
        self._k = 0.0 if pseudo else self.params.k
        self._adaptive = None if pseudo else self.params.adaptive
        self._k_eye = np.eye(self.m) * self._k
        self._warned = False
        self.reset()

    def reset(self, q_c: np.ndarray | None = None) -> None:
        """Zero (or set) the integrated correction q_c [rad] and forget ė."""
        self.q_c = np.zeros(self.conf.n) if q_c is None else _vec(q_c, self.conf.n, "q_c")
        self._e_prev: np.ndarray | None = None

    def joint_velocity(self, jac: np.ndarray, xdot_c: np.ndarray) -> tuple[np.ndarray, Status]:
        """q̇_c = J* ẋ_c (4.4), bounded by the velocity limits (see module doc)."""
        a = np.dot(jac, jac.T)
        if self._adaptive is None:
            k = self._k
            a += self._k_eye
        else:
            k = self._adaptive(jac)
            a[np.diag_indices(self.m)] += k
        _, y, info = dposv(a, xdot_c)  # Cholesky solve of (J J^T + k I) y = ẋ_c
        qdot = np.dot(y, jac)
        if not info and np.dot(qdot, qdot) <= self._vmin2:  # within every limit (False for NaN too)
            return qdot, Status.OK
        ratio = float((np.abs(qdot) * self._inv_vmax).max())
        singular = info != 0 or not ratio < math.inf
        if singular:  # J J^T + k I singular (k = 0) or non-finite input: truncated-SVD pseudoinverse
            qdot = np.linalg.pinv(np.nan_to_num(jac), rcond=1e-10) @ np.nan_to_num(xdot_c)
            ratio = float((np.abs(qdot) * self._inv_vmax).max())
        if ratio <= 1.0 and not singular:
            return qdot, Status.OK
        if not self._warned:
            self._warned = True
            what = "singular task Jacobian" if singular else "near-singular task Jacobian"
            warnings.warn(
                f"Jacobi Compensation: {what} (k = {k:g}), |q̇_c| at {ratio:.3g} x the joint velocity limit; "
                "q̇_c is kept within the limits (warned once)",
                RuntimeWarning,
                stacklevel=3,
            )
        if ratio > 1.0:
            qdot = qdot / ratio
        return qdot, Status.SINGULAR if singular else Status.LIMITED

    def step(self, t: float, q_a: np.ndarray, q_t: np.ndarray, targets: Sequence[np.ndarray] | np.ndarray) -> CompensationCommand:
        """One tick at time ``t`` [s].

        Args:
            t: time [s] (for the caller's logs; the step uses ``params.ctrl_dt``).
            q_a: measured angles of the configuration's joints [rad], shape (n,).
            q_t: precalculated (reference) angles of the same joints [rad], shape (n,).
            targets: desired task positions x_d [m], one array per task or stacked, shape (m,).
        """
        if isinstance(targets, np.ndarray) and targets.shape == self._shape:
            x_d = targets
        elif len(targets) == len(self.tasks):
            x_d = np.concatenate(targets)
        else:
            raise ConfigError(f"{len(self.tasks)} tasks but {len(targets)} targets (give one array per task or the stacked ({self.m},) array)", field="targets")
        self.conf.update_joints(q_a)
        if self._rotation_free:  # J = blockdiag(R^T) W: solve with W and rotate ẋ_c instead (same q̇_c)
            x_a, jac, rot = self.stacked._world()
        else:
            x_a, jac = self.stacked.compute()
        e = x_d - x_a
        xdot_c = self._gp * e
        if self._use_d:
            if self._e_prev is not None:
                xdot_c += self._gd * (e - self._e_prev) / self._dt
            self._e_prev = e
        if self._rotation_free:
            xdot_c = np.dot(xdot_c.reshape(self._blocks), rot.T).reshape(-1)
        qdot_c, status = self.joint_velocity(jac, xdot_c)
        self.q_c = self.q_c + qdot_c * self._dt
        return CompensationCommand(q_t + self.q_c, self.q_c, qdot_c, e, status)
