r"""Task coordinates of Jacobi Compensation (thesis sec. 4.2, Fig. 4.1).

A task selects Cartesian directions of one point of the robot -- a frame's
origin or the centre of mass -- optionally relative to a reference frame (the
stance foot), and gives its position :math:`x_c` and Jacobian (4.1)

.. math:: J(q_a) = \partial x_c / \partial q \,|_{q = q_a}

on the configuration's joints. Relative positions are expressed in the
reference frame: :math:`x = R_r^T (p - p_r)`, hence

.. math:: J = R_r^T (J_p - J_{r,v} + [p - p_r]_\times J_{r,\omega}).

:func:`stack` concatenates tasks (e.g. :math:`J_{foot,hip}` of (4.10)).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np
import pinocchio as pin

from bipedlab.exceptions import ConfigError, ModelError, name_list
from bipedlab.posture.configuration import Configuration


class Axis(enum.Enum):
    """A Cartesian direction (of the world or of the reference frame)."""

    X = 0
    Y = 1
    Z = 2


def _axes(axes: Sequence[Axis | str], what: str) -> tuple[Axis, ...]:
    out = []
    for a in axes:
        if isinstance(a, Axis):
            out.append(a)
            continue
        try:
            out.append(Axis[str(a).upper()])
        except KeyError:
            raise ConfigError(f"{what}: unknown direction {a!r}; directions: x, y, z", field="axes") from None
    if not out or len(set(out)) != len(out):
        raise ConfigError(f"{what}: directions must be a non-empty subset of x, y, z, got {tuple(axes)}", field="axes")
    return tuple(out)


def _skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


class _SelectedRows:
    """What every task shares: its selected rows and position/Jacobian/error from ``compute``.

    Subclasses hold ``axes`` and ``_row_tuple`` and define ``compute(conf) -> (x, J)``.
    """

    @property
    def dim(self) -> int:
        """Number of task rows m."""
        return len(self.axes)  # type: ignore[attr-defined]

    @property
    def _rows(self) -> tuple[int, ...]:
        return self._row_tuple  # type: ignore[attr-defined]

    def compute(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def compute_position(self, conf: Configuration) -> np.ndarray:
        """Task position x_c (m for points, rad for rotations), shape (dim,)."""
        return self.compute(conf)[0]

    def compute_jacobian(self, conf: Configuration) -> np.ndarray:
        """Task Jacobian (4.1), shape (dim, n) on the configuration's joints."""
        return self.compute(conf)[1]

    def compute_error(self, conf: Configuration, target: np.ndarray) -> np.ndarray:
        """Error e = x_d - x_a, shape (dim,) (the sign under which the loop converges)."""
        target = np.asarray(target, dtype=float)
        if target.shape != (self.dim,):
            raise ConfigError(f"{self}: target must have shape ({self.dim},), got {target.shape}", field="target")
        return target - self.compute_position(conf)


@dataclass(frozen=True)
class _PointTask(_SelectedRows):
    axes: tuple[Axis, ...] = (Axis.X, Axis.Y, Axis.Z)
    relative_to: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", _axes(self.axes, type(self).__name__))
        object.__setattr__(self, "_row_tuple", tuple(a.value for a in self.axes))

    def _point(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def compute(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """Task position x_c [m], shape (dim,), and Jacobian (4.1) [m/rad], shape (dim, n)."""
        p, jp = self._point(conf)
        rows = self._rows
        if self.relative_to is not None:
            fid = conf.frame_id(self.relative_to)
            rot, pos = conf.placement(fid)
            jr = conf.frame_jacobian(fid)
            d = p - pos
            jp = rot.T @ (jp - jr[:3] + _skew(d) @ jr[3:])
            p = rot.T @ d
        return p[list(rows)], jp[conf.select(rows)]

    def check(self, conf: Configuration) -> None:
        """Raise ModelError if a frame named by the task is unknown to the model."""
        if self.relative_to is not None:
            conf.frame_id(self.relative_to)


@dataclass(frozen=True)
class FrameTask(_PointTask):
    """Selected directions of a frame's origin (e.g. ``hip_point``, ``r_foot``).

    Attributes:
        frame: Pinocchio frame name.
        axes: directions, a subset of x, y, z (``Axis`` or letters).
        relative_to: reference frame (directions are then that frame's axes);
            None for the world frame.
    """

    frame: str = ""

    def __init__(self, frame: str, axes: Sequence[Axis | str] = ("x", "y", "z"), relative_to: str | None = None) -> None:
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "relative_to", relative_to)
        self.__post_init__()

    def _point(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        fid = conf.frame_id(self.frame)
        return conf.placement(fid)[1].copy(), conf.frame_jacobian(fid)[:3]

    def check(self, conf: Configuration) -> None:
        conf.frame_id(self.frame)
        super().check(conf)


@dataclass(frozen=True)
class ComTask(_PointTask):
    """Selected directions of the whole-body centre of mass (J_CoM of Fig. 4.7).

    Attributes:
        axes: directions, a subset of x, y, z.
        relative_to: reference frame, None for the world frame.
    """

    def __init__(self, axes: Sequence[Axis | str] = ("x", "y", "z"), relative_to: str | None = None) -> None:
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "relative_to", relative_to)
        self.__post_init__()

    def _point(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]:
        return conf.com(), conf.com_jacobian()


class Task(Protocol):
    """What the compensator needs of a task (FrameTask, ComTask, OrientationTask)."""

    relative_to: str | None

    @property
    def dim(self) -> int: ...

    def compute(self, conf: Configuration) -> tuple[np.ndarray, np.ndarray]: ...

    def compute_position(self, conf: Configuration) -> np.ndarray: ...

    def compute_error(self, conf: Configuration, target: np.ndarray) -> np.ndarray: ...

    def check(self, conf: Configuration) -> None: ...


def check_tasks(conf: Configuration, tasks: Sequence[Task]) -> None:
    """Validate that every frame the tasks name exists (ConfigError listing frames otherwise)."""
    if not tasks:
        raise ConfigError("at least one task is needed", field="tasks")
    for task in tasks:
        try:
            task.check(conf)
        except ModelError as exc:
            frames = sorted({f.name for f in conf.model.frames if f.type in (pin.FrameType.OP_FRAME, pin.FrameType.BODY)})
            raise ConfigError(f"{exc}; frames: {name_list(frames)}", field="frame") from None


def stack(conf: Configuration, tasks: Sequence[Task]) -> tuple[np.ndarray, np.ndarray]:
    """Stacked positions (m,) and Jacobian (m, n) of ``tasks`` at the configuration.

    The reference implementation (task by task); :class:`StackedTask` is the
    fused per-tick path and must agree with it.
    """
    if len(tasks) == 1:
        return tasks[0].compute(conf)
    xs, js = zip(*(t.compute(conf) for t in tasks))
    return np.concatenate(xs), np.concatenate(js)


# P @ _SKEW9 gives -[p]x of every row p of P, flattened row-major (3 x 9)
_SKEW9 = -np.array(
    [[[0, 0, 0], [0, 0, -1], [0, 1, 0]], [[0, 0, 1], [0, 0, 0], [-1, 0, 0]], [[0, -1, 0], [1, 0, 0], [0, 0, 0]]], dtype=float
).reshape(3, 9)


class StackedTask:
    r"""Tasks stacked once for fast per-tick evaluation (the J of (4.10), Fig. 4.7).

    When all point tasks share one reference frame r (or none), all relative
    Jacobians come from the joint Jacobians at the world origin
    :math:`G = [G_v; G_\omega]` in one product. The velocity of a point p on
    the chain of joint set S_p is :math:`(G_v - [p]_\times G_\omega) \odot S_p`;
    relative to r (on S_r) in world axes

    .. math::

        W_p = (G_v - [p]_\times G_\omega) \odot (S_p - S_r), \qquad
        W_{CoM} = J_{CoM} - (G_v - [c]_\times G_\omega) \odot S_r,

    and :math:`J = \mathrm{blockdiag}(R_r^T)\, W`. Ids, supports and buffers
    are resolved here.

    Args:
        conf: configuration the tasks are evaluated on (after ``conf.update``).
        tasks: the tasks, stacked in order.

    Raises:
        ConfigError: no task, or a task names an unknown frame.
    """

    def __init__(self, conf: Configuration, tasks: Sequence[Task]) -> None:
        check_tasks(conf, tasks)
        self.conf, self.tasks = conf, tuple(tasks)
        self.dim = sum(t.dim for t in self.tasks)
        refs = {t.relative_to for t in self.tasks}
        self._fused = len(refs) == 1 and all(isinstance(t, (ComTask, FrameTask)) for t in self.tasks)
        if not self._fused:
            return
        ref = next(iter(refs))
        self._ref = None if ref is None else conf.frame_id(ref)
        k, n = len(self.tasks), conf.n
        self._k = k
        self._points = [None if isinstance(t, ComTask) else conf.frame_id(t.frame) for t in self.tasks]
        rows = tuple(3 * i + r for i, t in enumerate(self.tasks) for r in t._rows)
        self._rows = list(rows)
        self._all_rows = rows == tuple(range(3 * k))
        s_r = np.zeros(n) if self._ref is None else conf.support_mask(self._ref)
        masks = [s_r if fid is None else s_r - conf.support_mask(fid) for fid in self._points]
        self._mask = np.repeat(np.array(masks), 3, axis=0)  # (3k, n)
        self._P = np.zeros((k, 3))  # world positions of the points
        self._B = np.tile(np.hstack([np.eye(3), np.zeros((3, 3))]), (k, 1))  # [I, -[p_i]x] per point
        self._T = np.zeros((3 * k, n))  # J_CoM rows, zero rows for frames
        # per-point views into the buffers, so a tick writes without building index objects
        self._com_views = [(self._T[3 * i : 3 * i + 3], self._P[i]) for i, fid in enumerate(self._points) if fid is None]
        self._frame_views = [(fid, self._P[i]) for i, fid in enumerate(self._points) if fid is not None]
        self._skew_view = self._B[:, 3:]
        self._skew_shape = (3 * k, 3)

    @property
    def rotation_free(self) -> bool:
        """True if :meth:`compute_world` applies: one reference frame and all of x, y, z of every point."""
        return self._fused and self._all_rows and self._ref is not None

    def _world(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """x in the reference frame (3k,), W (3k, n) in world axes, R_r (None without a reference)."""
        conf = self.conf
        m, d_, cols = conf.model, conf.data, conf.v_cols
        P = self._P
        for jac_rows, p in self._com_views:
            jac_rows[...] = conf._com_jac[:, cols]
            p[...] = d_.com[0]
        for fid, p in self._frame_views:
            p[...] = pin.updateFramePlacement(m, d_, fid).translation
        self._skew_view[...] = np.dot(P, _SKEW9).reshape(self._skew_shape)
        w = np.dot(self._B, d_.J[:, cols])
        w *= self._mask
        w = self._T - w
        if self._ref is None:
            return P.reshape(-1).copy(), w, None
        ref = pin.updateFramePlacement(m, d_, self._ref)
        rot = ref.rotation
        return np.dot(P - ref.translation, rot).reshape(-1), w, rot

    def compute(self) -> tuple[np.ndarray, np.ndarray]:
        """Stacked x (m,) [m] and J (m, n) [m/rad] at the configuration's last update."""
        if not self._fused:
            return stack(self.conf, self.tasks)
        x, w, rot = self._world()
        if rot is not None:
            w = np.matmul(rot.T, w.reshape(self._k, 3, -1)).reshape(3 * self._k, -1)
        if self._all_rows:
            return x, w
        return x[self._rows], w[self._rows]

    def compute_world(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x (3k,) in the reference frame, W (3k, n) and R_r such that J = blockdiag(R_r^T) W.

        The inverses only need W: J^T (J J^T + k I)^-1 xdot = W^T (W W^T + k I)^-1 blockdiag(R_r) xdot,
        which saves rotating J every tick. Only when :attr:`rotation_free`.
        """
        if not self.rotation_free:
            raise ConfigError("compute_world needs one reference frame and all directions of every point", field="tasks")
        return self._world()


def stacked_error(conf: Configuration, tasks: Sequence[Task], targets: Sequence[np.ndarray]) -> np.ndarray:
    """Stacked errors x_d - x_a of ``tasks`` for ``targets`` (one array per task)."""
    if len(targets) != len(tasks):
        raise ConfigError(f"{len(tasks)} tasks but {len(targets)} targets", field="targets")
    return np.concatenate([t.compute_error(conf, x) for t, x in zip(tasks, targets)])
