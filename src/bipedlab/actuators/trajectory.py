"""A joint trajectory as the selection sees it, and where it comes from.

:class:`Trajectory` holds plain arrays (t, qd, u, joint names), so requirements
and selection work without the gait optimizer. A *gait source* produces one for
a robot mass, speed, imposed motor lines and added link masses:

- :class:`SavedGait`: a saved ``.npz`` (``t``, ``qd``, ``u``, ``joint_names``); it
  cannot react to motor lines or masses (the co-design loop stops after one pass).
- :class:`bipedlab.actuators.analytic_gait.AnalyticGait`: a cheap closed-form step (sweeps, tests).
- :class:`bipedlab.actuators.optimized_gait.OptimizedGait`: the optimal-control gait of
  :mod:`bipedlab.gait` (thesis sec. 3.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Protocol

import numpy as np

from bipedlab.exceptions import ConfigError


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint motion of one step.

    Attributes:
        t: times [s], shape (n,).
        qd: joint speeds [rad/s], shape (n, j).
        u: joint torques [N m], shape (n, j).
        joint_names: the j joint names (robot spec names).
    """

    t: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    joint_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n, j = np.shape(self.t)[0], len(self.joint_names)
        for name in ("qd", "u"):
            a = np.asarray(getattr(self, name), float)
            if a.shape != (n, j):
                raise ConfigError(f"trajectory {name} must have shape ({n}, {j}), got {a.shape}", field=name)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (.npz with t, qd, u, joint_names)."""
        np.savez(path, t=self.t, qd=self.qd, u=self.u, joint_names=np.array(self.joint_names))
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> "Trajectory":
        """Read a ``.npz`` with arrays ``t``, ``qd``, ``u`` and ``joint_names``.

        Raises:
            ConfigError: an unreadable file or a missing array (names it).
        """
        try:
            data = np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise ConfigError(f"{Path(path).name}: not a readable .npz of plain arrays ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})", field="trajectory") from None
        if not hasattr(data, "files"):
            raise ConfigError(f"{Path(path).name}: a single array, not an .npz with t, qd, u, joint_names", field="trajectory")
        with data:
            missing = [k for k in ("t", "qd", "u", "joint_names") if k not in data.files]
            if missing:
                raise ConfigError(f"{Path(path).name}: missing array(s) {', '.join(missing)}; need t, qd, u, joint_names", field=missing[0])
            return cls(np.asarray(data["t"], float), data["qd"], data["u"], tuple(str(s) for s in data["joint_names"]))


class GaitSource(Protocol):
    """Anything that produces a step trajectory for the co-design loop."""

    responsive: bool  # reacts to motor lines and link masses

    def trajectory(
        self,
        *,
        motor_lines: Mapping[str, tuple[float, float]],
        link_mass_add_kg: Mapping[str, float],
        warm: object | None = None,
    ) -> tuple[Trajectory, object]:
        """Return (trajectory, warm-start token for the next call)."""
        ...


@dataclass(frozen=True)
class SavedGait:
    """A fixed, saved trajectory (does not react to drive masses or lines)."""

    path: Path
    responsive: bool = False

    def trajectory(self, *, motor_lines, link_mass_add_kg, warm=None) -> tuple[Trajectory, object]:
        return Trajectory.load(self.path), None
