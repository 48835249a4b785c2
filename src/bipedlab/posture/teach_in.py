"""Teach-in offsets (thesis sec. 4.6.2): keyframe corrections, stored and interpolated.

The replay stops at keyframes (every 2 s in the thesis); the operator enters a
Cartesian shift Δx_c, turned into Δq by Jacobi Compensation
(:func:`cartesian_offset`), or a joint offset Δq directly. The offsets are kept
in a :class:`TeachInTable`, saved as JSON, linearly interpolated in time and
superposed on q_t.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.posture.configuration import Configuration
from bipedlab.posture.inverse import check_damping
from bipedlab.posture.tasks import Task, stack
from bipedlab.walking.qp_ik import solve_ik_step


@dataclass(frozen=True)
class TeachInTable:
    """Joint offsets Δq [rad] at keyframe times [s].

    Attributes:
        joints: joint names (columns of ``offsets``).
        times_s: strictly increasing keyframe times, shape (K,).
        offsets: Δq at each keyframe, shape (K, n).
    """

    joints: tuple[str, ...]
    times_s: np.ndarray
    offsets: np.ndarray

    def __post_init__(self) -> None:
        t = np.array(self.times_s, dtype=float).reshape(-1)
        d = np.array(self.offsets, dtype=float)
        if d.ndim != 2 or d.shape != (len(t), len(self.joints)):
            raise ConfigError(f"teach-in offsets must have shape ({len(t)}, {len(self.joints)}), got {d.shape}", field="offsets")
        if len(t) == 0 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)) or not np.all(np.isfinite(d)):
            raise ConfigError("teach-in keyframe times must be finite and strictly increasing and offsets finite", field="times_s")
        for name, arr in (("times_s", t), ("offsets", d)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "joints", tuple(self.joints))

    def offset(self, t: float) -> np.ndarray:
        """Linearly interpolated Δq(t) [rad] (held constant outside the keyframes)."""
        ts, d = self.times_s, self.offsets
        if t <= ts[0]:
            return d[0].copy()
        if t >= ts[-1]:
            return d[-1].copy()
        k = int(np.searchsorted(ts, t, side="right")) - 1  # ts[k] <= t < ts[k + 1]
        slope = (d[k + 1] - d[k]) / (ts[k + 1] - ts[k])
        return slope * (t - ts[k]) + d[k]  # np.interp's formula, for all joints at once

    def save(self, path: str | Path) -> Path:
        """Write the table as JSON."""
        p = Path(path)
        p.write_text(json.dumps({"joints": list(self.joints), "keyframes": [{"t_s": float(t), "dq_rad": d.tolist()} for t, d in zip(self.times_s, self.offsets)]}, indent=2) + "\n")
        return p

    @staticmethod
    def load(path: str | Path) -> "TeachInTable":
        """Read a table written by :meth:`save` (ConfigError if malformed)."""
        try:
            raw = json.loads(Path(path).read_text())
            kfs = raw["keyframes"]
            return TeachInTable(tuple(raw["joints"]), np.array([k["t_s"] for k in kfs]), np.array([k["dq_rad"] for k in kfs]))
        except (OSError, KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"cannot read teach-in file {str(path)!r}: {exc}", field="teach_in_file") from None


def cartesian_offset(conf: Configuration, tasks: Sequence[Task], q: np.ndarray, dx: np.ndarray, *, k: float = 1e-4, iterations: int = 10) -> np.ndarray:
    """Joint offset Δq that shifts the stacked tasks by ``dx`` [m] from joints ``q`` [rad].

    Jacobi Compensation run to convergence on the model: Δq += J*(q + Δq) (x_d - x(q + Δq)), each step
    the project's one IK step (:func:`bipedlab.walking.qp_ik.solve_ik_step`: the SR-inverse step (4.27)
    as a QP, weight ``k``).
    """
    k = check_damping(k)
    conf.update_joints(q)
    x0, _ = stack(conf, tasks)
    target = x0 + np.asarray(dx, dtype=float)
    dq = np.zeros(conf.n)
    for _ in range(iterations):
        conf.update_joints(q + dq)
        x, jac = stack(conf, tasks)
        dq = dq + solve_ik_step(jac, target - x, damping=k)
    return dq
