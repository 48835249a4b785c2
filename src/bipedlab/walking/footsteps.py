"""Footsteps and their timing: planned from a velocity command or given as a list.

A walk is a sequence of single-support phases, each swinging one foot to a
:class:`Footstep`, separated by double supports. :class:`StepPlan` holds the
footsteps and the phase times and turns them into the piecewise-linear ZMP plan
(:class:`~bipedlab.walking.dcm.ZmpSegment`): during single support the ZMP rests at
the stance sole's centre, during double support it moves to the next stance sole, and
after the last step to the middle of both feet, where the robot comes to rest. A step
appended while the walk runs (:meth:`StepPlan.append_step`, a recovery step) keeps the
ZMP plan up to its time as it was and moves the ZMP from there to its stance sole.

Sides are ``0`` (left) and ``1`` (right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.walking.dcm import ZmpSegment

LEFT, RIGHT = 0, 1


@dataclass(frozen=True)
class Footstep:
    """Where a sole lands: side (0 left, 1 right), sole centre (x, y) [m] and yaw [rad] (world)."""

    side: int
    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])


@dataclass(frozen=True, kw_only=True)
class VelocityCommand:
    """A walking command in the robot's heading frame.

    Attributes:
        vx: forward speed [m/s]. vy: lateral speed [m/s] (left positive).
        yaw_rate: turning rate [rad/s] (counter-clockwise positive).
    """

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    def __post_init__(self) -> None:
        for name in ("vx", "vy", "yaw_rate"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"velocity command `{name}` must be finite, got {getattr(self, name)!r}", field=name)


def _rot(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def plan_footsteps(command: VelocityCommand, steps: int, *, start: tuple[Footstep, Footstep], spacing_m: float, period_s: float,
                   ramp_steps: float = 1.0) -> list[Footstep]:
    """Footsteps that walk ``command`` for ``steps`` touch-downs from the stance ``start``.

    The middle of the feet (the walk frame) advances by the commanded velocity over each step
    period; each swing foot lands at its side of the walk frame, ``spacing_m`` / 2 off the middle.
    The walk speeds up from rest over ``ramp_steps`` steps (step ``k`` advances ``(k + 1/2) / ramp_steps``
    of a full step; with 1, the first step is a half step) and slows down over as many before the
    last step (of ``steps`` >= 2), which closes the feet beside each other. The first swing foot is the one on the side the command
    opens towards (left for a left lateral step or a left turn, else right).

    Args:
        command: the velocity command.
        steps: number of touch-downs, >= 1.
        start: the left and right footsteps standing.
        spacing_m: lateral distance between the sole centres [m].
        period_s: single + double support time of one step [s].
        ramp_steps: steps to reach the commanded speed from rest, and to stop from it, >= 1.
    """
    if not ramp_steps >= 1.0:
        raise ConfigError(f"`ramp_steps` must be >= 1, got {ramp_steps!r}", field="ramp_steps")
    if steps < 1:
        raise ConfigError(f"`steps` must be >= 1, got {steps}", field="steps")
    left, right = start
    yaw = 0.5 * (left.yaw + right.yaw)
    centre = 0.5 * (left.xy + right.xy)
    swing = LEFT if (command.vy > 1e-9 or (abs(command.vy) <= 1e-9 and command.yaw_rate > 1e-9)) else RIGHT
    out: list[Footstep] = []
    v = np.array([command.vx, command.vy])
    for k in range(steps):
        closing = k == steps - 1 and steps >= 2
        scale = 0.0 if closing else min(1.0, (k + 0.5) / ramp_steps, (steps - 1 - k) / ramp_steps if steps >= 2 else 1.0)
        yaw += scale * command.yaw_rate * period_s
        centre = centre + scale * _rot(yaw) @ v * period_s
        offset = _rot(yaw) @ np.array([0.0, (0.5 if swing == LEFT else -0.5) * spacing_m])
        p = centre + offset
        out.append(Footstep(swing, float(p[0]), float(p[1]), float(yaw)))
        swing = 1 - swing
    return out


@dataclass
class StepPlan:
    """Footsteps with their phase times; the walk's source of the ZMP plan.

    Attributes:
        t0: start of the walk [s].
        start: the left and right footsteps standing (index = side).
        steps: the swing footsteps, in order.
        ss_start, ss_end: single-support start and end time of each step [s].
        t_shift: end of the initial weight shift onto the first stance foot [s].
        double_support_s: double-support time between steps [s].
        stop_s: time to move the ZMP to the middle of the feet after the last step [s].
        appended: steps added after the plan was made (:meth:`append_step`), the last ones of ``steps``.
    """

    t0: float
    start: tuple[Footstep, Footstep]
    steps: list[Footstep]
    ss_start: list[float]
    ss_end: list[float]
    t_shift: float
    double_support_s: float
    stop_s: float
    appended: int = 0
    _kept: tuple[list[ZmpSegment], int] | None = field(default=None, repr=False)  # the ZMP plan up to an appended step's time, and that step's index

    @classmethod
    def timed(cls, start: tuple[Footstep, Footstep], steps: list[Footstep], *, t0: float, shift_s: float, single_support_s: float, double_support_s: float, stop_s: float) -> StepPlan:
        """Regular timing: weight shift from ``t0``, then single + double support per step."""
        ss0, ss1, t = [], [], t0 + shift_s
        for _ in steps:
            ss0.append(t)
            ss1.append(t + single_support_s)
            t += single_support_s + double_support_s
        return cls(t0=t0, start=start, steps=list(steps), ss_start=ss0, ss_end=ss1, t_shift=t0 + shift_s, double_support_s=double_support_s, stop_s=stop_s)

    @property
    def t_end(self) -> float:
        """When the ZMP reaches its rest point [s]."""
        return (self.ss_end[-1] + self.double_support_s + self.stop_s) if self.steps else self.t_shift

    def feet_before(self, k: int) -> list[Footstep]:
        """The left and right footsteps on the ground when step ``k`` starts."""
        feet = list(self.start)
        for s in self.steps[:k]:
            feet[s.side] = s
        return feet

    def stance(self, k: int) -> Footstep:
        """The stance foot of step ``k``."""
        return self.feet_before(k)[1 - self.steps[k].side]

    def step_at(self, t: float) -> tuple[int, bool]:
        """(index of the current or next step, True in its single support) at ``t``."""
        for k, (a, b) in enumerate(zip(self.ss_start, self.ss_end)):
            if t < a:
                return k, False
            if t < b:
                return k, True
        return len(self.steps), False

    def move_step(self, k: int, step: Footstep, *, ss_end: float | None = None) -> None:
        """Replace step ``k`` (and optionally end its single support at ``ss_end``, shifting later steps)."""
        self.steps[k] = replace(step, side=self.steps[k].side)
        if ss_end is not None:
            shift = ss_end - self.ss_end[k]
            self.ss_end[k] = ss_end
            for i in range(k + 1, len(self.steps)):
                self.ss_start[i] += shift
                self.ss_end[i] += shift

    def append_step(self, step: Footstep, t: float, *, single_support_s: float) -> int:
        """Add ``step`` after the last one, its single support from ``t`` + one double support on; returns its index.

        The ZMP plan up to ``t`` stays as it is (the robot has followed it); from its point at ``t`` the ZMP moves to
        the new step's stance sole over one double support, rests there through the single support and after the
        touch-down moves to the middle of the feet.

        Raises:
            ConfigError: ``t`` is before the last step's single support ends (a step is appended after the last).
        """
        if self.steps and t < self.ss_end[-1] - 1e-9:
            raise ConfigError(f"a step is appended after the last one's single support (ends at {self.ss_end[-1]:.3f} s), got t = {t:.3f} s", field="t")
        kept: list[ZmpSegment] = []
        for seg in self.zmp_segments():
            if seg.t1 <= t:
                kept.append(seg)
                continue
            if seg.t0 < t:  # the segment running at t, cut there
                a = (t - seg.t0) / max(seg.t1 - seg.t0, 1e-12)
                kept.append(ZmpSegment(seg.t0, t, seg.p0, seg.p0 + a * (seg.p1 - seg.p0)))
            break
        if kept and kept[-1].t1 < t:  # at rest since the plan's end
            kept.append(ZmpSegment(kept[-1].t1, t, kept[-1].p1, kept[-1].p1))
        self._kept = (kept, len(self.steps))
        self.steps.append(step)
        self.ss_start.append(t + self.double_support_s)
        self.ss_end.append(t + self.double_support_s + single_support_s)
        self.appended += 1
        return len(self.steps) - 1

    def zmp_segments(self, t_from: float = -math.inf) -> list[ZmpSegment]:
        """The ZMP plan from the phase containing ``t_from`` on."""
        segs: list[ZmpSegment] = []
        feet = list(self.start)
        mid = 0.5 * (feet[0].xy + feet[1].xy)
        if not self.steps:
            return [ZmpSegment(self.t0, self.t_shift, mid, mid)]
        kept, k_kept = self._kept if self._kept is not None else ([], 0)
        if kept:  # the plan as it ran up to the appended step k_kept
            segs += kept
            feet = self.feet_before(k_kept)
            segs.append(ZmpSegment(kept[-1].t1, self.ss_start[k_kept], kept[-1].p1, self.stance(k_kept).xy))
        else:
            k_kept = 0
            first = self.stance(0).xy
            hold = self.t0 + 0.5 * (self.t_shift - self.t0)  # at rest first, so that the DCM starts where the robot stands
            segs.append(ZmpSegment(self.t0, hold, mid, mid))
            segs.append(ZmpSegment(hold, self.t_shift, mid, first))
        for k in range(k_kept, len(self.steps)):
            step = self.steps[k]
            stance = feet[1 - step.side].xy
            segs.append(ZmpSegment(self.ss_start[k], self.ss_end[k], stance, stance))
            feet[step.side] = step
            nxt = self.stance(k + 1).xy if k + 1 < len(self.steps) else None
            if nxt is not None:
                segs.append(ZmpSegment(self.ss_end[k], self.ss_start[k + 1], stance, nxt))
            else:  # after the last step: to the middle of the feet, and rest there
                rest = 0.5 * (feet[0].xy + feet[1].xy)
                segs.append(ZmpSegment(self.ss_end[k], self.t_end, stance, rest))
        return [s for s in segs if s.t1 > t_from - 1e-9] or segs[-1:]
