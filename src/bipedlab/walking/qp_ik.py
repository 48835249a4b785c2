r"""Whole-body differential inverse kinematics as one QP on the leg model: the project's one IK.

Each call linearizes the tasks at the current solution and solves

.. math:: \min_{\Delta q} \sum_i w_i \| J_i \Delta q - e_i \|^2 + w_p \| \Delta q_j - (q_n - q_j) \|^2 + \lambda \| \Delta q \|^2
          \quad \text{s.t.} \quad \max(q_{lo} - q, -\dot q_{max} \Delta t) \le \Delta q_j \le \min(q_{hi} - q, \dot q_{max} \Delta t)

with tasks: both soles' poses (6 each), the CoM position (3), the trunk orientation (3) and, with a
momentum weight, the vertical angular momentum (1); the bounds keep every solved joint inside its
position limits and, per call, inside its speed limit. Orientation errors are
:math:`R \log_3(R^T R_{target})` in the world frame, the Jacobians ``LOCAL_WORLD_ALIGNED``.

The step is compiled (``native/qp_ik.hpp``, C++ on Pinocchio): the QP's unconstrained minimizer
(Cholesky of the normal equations) when it is inside the bounds, else eiquadprog's Goldfarb-Idnani
dual active set on the bounds; both exact on this strictly convex QP. :class:`QpIk` drives it through
the typed records :class:`QpIkConfig` (its constants) and :class:`IkTasks` (one call's targets), as
Ruckig's Python drives its C++; the thesis walk's compiled tick calls the same C++ class with the
controller's :attr:`QpIk.config`. The walks (thesis and DCM), posture's reference step, the standing
pose and teach-in (:func:`solve_ik_step`) all use it; tests/walking/_qp_ik_reference.py keeps the
numpy + DAQP twin the tests compare it with.
"""

from __future__ import annotations

import dataclasses
import weakref
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from bipedlab import native
from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.walking.ik import LegModel

NO_BOUND = 1e20  # a bound this large is none: what the compiled QPs' records take for inf (native/no_bound.hpp)
_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # LegModel -> its compiled copy (loaded once)

Ints = tuple[int, ...]
Floats = tuple[float, ...]


class PoseTarget(NamedTuple):
    """A world-frame pose target: position [m] (3,) and rotation matrix (3, 3)."""

    pos: np.ndarray
    rot: np.ndarray


class IkTasks(NamedTuple):
    """Targets of one IK call (world frame) and the task weights.

    Attributes:
        feet: left and right sole pose targets.
        com: CoM position [m] (3,).
        trunk_rot: trunk orientation target (3, 3).
        foot_weights: weight of each foot task (the stance foot high, the swing foot lower).
    """

    feet: tuple[PoseTarget, PoseTarget]
    com: np.ndarray
    trunk_rot: np.ndarray
    foot_weights: tuple[float, float] = (100.0, 100.0)


@dataclass(frozen=True, kw_only=True)
class QpIkConfig:
    """The constants of one :class:`QpIk` (the record the compiled step reads, field by field).

    Attributes:
        q_index, v_index: index in the leg model's ``q`` and ``v`` of each solved joint (legs, then free joints).
        foot_frames: left and right sole frame ids. trunk_frame: frame id of the trunk task (-1: the floating base).
        nominal: per joint, the posture task's angle [rad].
        lower, upper: per joint, position limits [rad] (+-inf: none).
        step_bound: per joint, the largest step per call [rad] (speed limit x dt; 1e20: none).
        com_weight, trunk_weight, posture_weight: task weights [1/m^2, 1/rad^2, 1/rad^2] relative to the soles'
            (per call in :class:`IkTasks`). damping: lambda [1/rad^2]. momentum_weight: vertical angular momentum
            task (0: off).
    """

    q_index: Ints
    v_index: Ints
    foot_frames: tuple[int, int]
    trunk_frame: int
    nominal: Floats
    lower: Floats
    upper: Floats
    step_bound: Floats
    com_weight: float
    trunk_weight: float
    posture_weight: float
    damping: float
    momentum_weight: float

    def __post_init__(self) -> None:
        n = len(self.q_index)
        for name in ("v_index", "nominal", "lower", "upper", "step_bound"):
            if len(getattr(self, name)) != n:
                raise ConfigError(f"QpIkConfig.{name} needs one entry per joint ({n}), got {len(getattr(self, name))}", field=name)
        for name in ("com_weight", "trunk_weight", "posture_weight", "damping", "momentum_weight"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ConfigError(f"QpIkConfig.{name} must be finite and >= 0, got {v}", field=name)
        if not all(s >= 0.0 for s in self.step_bound):
            raise ConfigError("QpIkConfig.step_bound must be >= 0", field="step_bound")


def _floats(x) -> Floats:
    return tuple(float(v) for v in np.asarray(x, float).ravel())


def _read_only(x) -> np.ndarray:
    """``x`` as a read-only float array (``x``: a fresh array or a tuple; not copied again)."""
    a = np.asarray(x, float)
    a.setflags(write=False)
    return a


def _compiled_model(legs: LegModel):
    """The compiled copy of ``legs.model`` (``_tick.IkModel``), built once per leg model."""
    if not native.available():
        raise RuntimeError(f"the whole-body IK is compiled: {native.UNAVAILABLE_REASON}")
    model = _MODELS.get(legs)
    if model is None:
        model = _MODELS[legs] = native._tick.IkModel(legs.model.saveToString())
    return model


class QpIk:
    """Differential IK by QP on the leg model, warm-started from its previous solution (compiled step).

    Args:
        legs: the reduced leg model.
        trunk_frame: frame whose orientation the trunk task holds (default, or a name the model lacks: the floating base).
        nominal: leg joint angles the posture task pulls towards [rad].
        velocity_limit: per leg joint [rad/s] (inf: no speed bound).
        dt: time between calls [s] (for the speed bound).
        com_weight, trunk_weight, posture_weight, damping, momentum_weight: task weights (see :class:`QpIkConfig`).

    Attributes:
        q: the solution (and next linearization point), the leg model's ``q``; rebound by every call, read-only.
        residual: norm of the tasks' error at the last step's linearization point (unweighted, m and rad).
        status: the last QP's status (1: solved; negative: DAQP's failure flags, see ``native/qp_ik.hpp``).
    """

    def __init__(self, legs: LegModel, *, trunk_frame: str | None = None, nominal: np.ndarray | None = None, velocity_limit: np.ndarray | None = None,
                 dt: float = 0.004, com_weight: float = 100.0, trunk_weight: float = 10.0, posture_weight: float = 1e-3, damping: float = 1e-6,
                 momentum_weight: float = 0.0) -> None:
        self.legs = legs
        m = legs.model
        self.nv = m.nv
        qi = legs.joint_q_index  # the legs, then the free (upper-body) joints
        n = len(qi)
        lo, hi = m.lowerPositionLimit[qi].copy(), m.upperPositionLimit[qi].copy()
        unset = ~(lo < hi)  # a joint without limits (Pinocchio gives it lower = upper)
        vmax = np.full(n, np.inf) if velocity_limit is None else np.asarray(velocity_limit, float)
        self._config = QpIkConfig(
            q_index=tuple(int(i) for i in qi), v_index=tuple(int(i) for i in legs.joint_v_index), foot_frames=tuple(int(f) for f in legs.foot_frames),
            trunk_frame=int(m.getFrameId(trunk_frame)) if trunk_frame is not None and m.existFrame(trunk_frame) else -1,
            nominal=_floats(np.zeros(n) if nominal is None else nominal), lower=_floats(np.where(unset, -np.inf, lo)), upper=_floats(np.where(unset, np.inf, hi)),
            step_bound=_floats(np.where(np.isfinite(vmax), vmax * dt, NO_BOUND)), com_weight=float(com_weight), trunk_weight=float(trunk_weight),
            posture_weight=float(posture_weight), damping=float(damping), momentum_weight=float(momentum_weight),
        )
        self._ik = native._tick.QpIk(_compiled_model(legs), self._config)
        self._q = _read_only(self._ik.q)
        self._jq = np.asarray(qi, dtype=int)

    @property
    def config(self) -> QpIkConfig:
        """The IK's constants as they are now (nominal and bounds included)."""
        return self._config

    @property
    def q(self) -> np.ndarray:
        return self._q

    @q.setter
    def q(self, q: np.ndarray) -> None:
        self.reset(q)

    def reset(self, q: np.ndarray) -> None:
        """Restart from the leg model's configuration ``q`` (nq,)."""
        self._ik.q = np.asarray(q, float)
        self._q = _read_only(self._ik.q)

    @property
    def residual(self) -> float:
        return float(self._ik.residual)

    @property
    def status(self) -> int:
        return int(self._ik.status)

    # --- the constants that the walks change between calls ----------------------------------
    @property
    def nominal(self) -> np.ndarray:
        """The posture task's joint angles [rad] (read-only copy; assign to change)."""
        return _read_only(self._config.nominal)

    @nominal.setter
    def nominal(self, nominal: np.ndarray) -> None:
        config = dataclasses.replace(self._config, nominal=_floats(nominal))
        self._ik.set_nominal(np.array(config.nominal))
        self._config = config

    @property
    def lower(self) -> np.ndarray:
        """Per joint lower position limit [rad] (read-only copy; assign to change)."""
        return _read_only(self._config.lower)

    @lower.setter
    def lower(self, lower: np.ndarray) -> None:
        self._set_limits(lower=_floats(lower))

    @property
    def upper(self) -> np.ndarray:
        """Per joint upper position limit [rad] (read-only copy; assign to change)."""
        return _read_only(self._config.upper)

    @upper.setter
    def upper(self, upper: np.ndarray) -> None:
        self._set_limits(upper=_floats(upper))

    @property
    def step_bound(self) -> np.ndarray:
        """Per joint largest step per call [rad] (1e20: none; read-only copy; assign to change)."""
        return _read_only(self._config.step_bound)

    @step_bound.setter
    def step_bound(self, step_bound: np.ndarray) -> None:
        self._set_limits(step_bound=_floats(np.minimum(np.asarray(step_bound, float), NO_BOUND)))

    def _set_limits(self, **change: Floats) -> None:
        config = dataclasses.replace(self._config, **change)
        self._ik.set_limits(np.array(config.lower), np.array(config.upper), np.array(config.step_bound))
        self._config = config

    def solve(self, tasks: IkTasks, iterations: int = 1) -> np.ndarray:
        """Advance the solution ``iterations`` QP steps towards ``tasks``; returns the joint angles [rad]
        (the legs', then the free joints').

        Raises:
            InfeasibleProblem: the QP had no solution (the bounds cannot all hold, or the tasks are singular
                without damping); ``q`` is the last step's that succeeded.
        """
        status = self._ik.solve(tasks, iterations)
        self._q = _read_only(self._ik.q)
        if status < 0:
            raise InfeasibleProblem(f"whole-body IK: the QP has no solution (status {status})")
        return self._q[self._jq]


def solve_ik_step(jacobian: np.ndarray, error: np.ndarray, *, damping: float, weights: np.ndarray | None = None,
                  lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> np.ndarray:
    r"""One differential-IK step of stacked tasks as a QP, for task stacks other than :class:`QpIk`'s (compiled,
    the same QP solver as :class:`QpIk`'s).

    .. math:: \min_{\Delta q} \| J \Delta q - e \|_W^2 + \lambda \| \Delta q \|^2 \quad \text{s.t.} \quad l \le \Delta q \le u

    Without bounds this is the damped least-squares (SR-inverse) step
    :math:`J^T (J J^T + \lambda I)^{-1} e` of thesis eq. (4.27), the step :class:`QpIk` takes for its
    own tasks; posture's reference step and teach-in iterate it.

    Args:
        jacobian: task Jacobian, shape (m, n). error: task error e, shape (m,).
        damping: lambda >= 0 [(task unit / joint unit)^2].
        weights: task weights, shape (m,) (default: 1).
        lower, upper: bounds on the step, shape (n,) (default: none; inf allowed).

    Raises:
        InfeasibleProblem: the QP had no solution (the bounds cannot all hold, or J'WJ + lambda I is singular).
        ValueError: the shapes do not match or the damping is negative.
    """
    if not native.available():
        raise RuntimeError(f"the IK step is compiled: {native.UNAVAILABLE_REASON}")
    J = np.asarray(jacobian, float)
    e = np.asarray(error, float)
    m, n = J.shape
    w = np.ones(m) if weights is None else np.asarray(weights, float)
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, float)
    hi = np.full(n, np.inf) if upper is None else np.asarray(upper, float)
    status, dq = native._tick.ik_step(J, e, float(damping), w, lo, hi)
    if status < 0:
        raise InfeasibleProblem(f"IK step: the QP has no solution (status {status})")
    return dq
