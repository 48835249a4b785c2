r"""The walking pattern generator of thesis sec. 5.4.2 (Fig. 5.13).

The gait is a chain of :class:`Segment` s planned one at a time:

* ``STAND``: CoM at rest over the centre of the feet.
* ``DOUBLE``: both feet down; the CoM crosses the double-support region
  (lines b, c at :math:`\pm d_{double}/2`) with constant acceleration to the
  lift-off state: lateral velocity (5.17) at the line, sagittal velocity the
  nominal walking speed.
* ``SINGLE``: ballistic LIPM arc (5.11)-(5.13) over the support foot until the
  CoM returns to the line, after :math:`T_f` (5.16); the swing foot lands at
  the sagittal position of the tangency condition (5.18)-(5.20).
* ``ABSORB``: both feet down after touch-down; the CoM is brought to rest
  (the thesis's absorption phase, 3 s there).
* ``STOP``: after the last step the CoM comes to rest between the feet.

Feet travel on the lines a, d at :math:`\pm d_{feet}/2`; the first support
foot is the left one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from bipedlab.walking import lipm
from bipedlab.walking.params import WalkParams
from bipedlab.walking.tick_records import TickSegment
from bipedlab.walking.trajectories import Hermite, LipmArc, transfer


class Phase(Enum):
    STAND = "stand"
    DOUBLE = "double"
    SINGLE = "single"
    ABSORB = "absorb"
    STOP = "stop"
    DONE = "done"


class Side(Enum):
    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> Side:
        return Side.RIGHT if self is Side.LEFT else Side.LEFT


_PHASES = list(Phase)  # a segment record's phase is the index in this order


@dataclass(frozen=True)
class Segment:
    """One planned piece of the gait.

    Attributes:
        phase: what the robot does.
        t0: start time [s].
        com: CoM trajectory (``at(t - t0) -> (p, v, a)``, horizontal, [m]).
        support: the support foot in single support, None when both feet are down.
        step: number of the step being made (1-based) or the last one made.
        swing_from, swing_to: swing-foot start and planned landing (x, y) [m] (single support).
    """

    phase: Phase
    t0: float
    com: Hermite | LipmArc
    support: Side | None = None
    step: int = 0
    swing_from: np.ndarray | None = None
    swing_to: np.ndarray | None = None

    @property
    def duration(self) -> float:
        return self.com.duration

    def record(self, delta=()) -> TickSegment:
        """This segment as the tick's record, with the planned CoM offsets ``delta`` [m] of its single support."""
        com = self.com
        if isinstance(com, LipmArc):
            c1, c2 = com.coefficients
            c, p1, v1 = [c1, c2, com.p_sf, (com.gam, 0.0)], (0.0, 0.0), (0.0, 0.0)
        else:
            c, p1, v1 = list(com.coefficients), com.p1, com.v1
        return TickSegment(
            phase=_PHASES.index(self.phase), t0=float(self.t0), duration=float(self.duration), step=int(self.step),
            support=-1 if self.support is None else (0 if self.support is Side.LEFT else 1), lipm=isinstance(com, LipmArc),
            c=tuple(_xy(row) for row in c), p1=_xy(p1), v1=_xy(v1), swing_from=_xy(self.swing_from), swing_to=_xy(self.swing_to),
            delta=tuple(float(x) for x in delta),
        )

    @property
    def t_end(self) -> float:
        return self.t0 + self.com.duration


def _xy(a) -> tuple[float, float]:
    return (0.0, 0.0) if a is None else (float(a[0]), float(a[1]))


def nominal_speed(params: WalkParams, gam: float) -> float:
    """Steady sagittal speed [m/s] of the periodic gait without absorption phase."""
    h, b = params.d_feet / 2, params.d_double / 2
    v_lift = params.k * gam * (h - b)
    t_f = lipm.single_support_duration(b, v_lift, h, b, gam)
    t_ds = 2 * b / v_lift
    return params.d_step / (2 * math.tanh(gam * t_f / 2) / gam + t_ds)


@dataclass
class PatternGenerator:
    """Plans the gait segment by segment (stateful; pure planning, no I/O).

    Args:
        params: walking parameters.
    """

    params: WalkParams
    gam: float = field(init=False)
    v_nom: float = field(init=False)
    feet: dict = field(init=False, default_factory=dict)
    step: int = field(init=False, default=0)
    queue: list = field(init=False, default_factory=list)

    def __post_init__(self) -> None:
        self.gam = lipm.gamma(self.params.com_height)
        self.v_nom = nominal_speed(self.params, self.gam)

    # --- geometry -------------------------------------------------------
    def _line_y(self, side: Side) -> float:
        return side.value * self.params.d_double / 2

    def _foot_y(self, side: Side) -> float:
        return side.value * self.params.d_feet / 2

    def _v_lift(self, side: Side) -> float:
        return lipm.liftoff_lateral_velocity(self._line_y(side), self._foot_y(side), self.gam, self.params.k)

    def _t_f(self, side: Side) -> float:
        return lipm.single_support_duration(self._line_y(side), self._v_lift(side), self._foot_y(side), self._line_y(side), self.gam)

    # --- planning -------------------------------------------------------
    def reset(self, t0: float, left_xy, right_xy) -> Segment:
        """Start standing on the given footprints; returns the first segment."""
        self.feet = {Side.LEFT: np.asarray(left_xy, float).copy(), Side.RIGHT: np.asarray(right_xy, float).copy()}
        self.x0 = 0.5 * (self.feet[Side.LEFT][0] + self.feet[Side.RIGHT][0])
        self.step = 0
        c = np.array([self.x0, 0.0])
        stand = Segment(Phase.STAND, t0, Hermite(c, np.zeros(2), c, np.zeros(2), self.params.stand_s))
        self.queue = [self._double(stand.t_end, c, np.zeros(2), Side.LEFT)]
        return stand

    def _double(self, t0: float, p: np.ndarray, v: np.ndarray, next_support: Side, s_next: float | None = None) -> Segment:
        """Transfer to the lift-off state of the single support on ``next_support`` (footprint x ``s_next``).

        Lateral: to the line with the velocity (5.17). Sagittal: to the state from
        which the ballistic arc passes symmetrically over the support foot,
        :math:`x = s - c v` with :math:`c = \\tanh(\\gamma T_f / 2) / \\gamma`, reached with
        constant acceleration.
        """
        y1, vy1 = self._line_y(next_support), self._v_lift(next_support)
        duration = 2 * abs(y1 - p[1]) / max(abs(v[1]) + abs(vy1), 1e-6)
        s = self.feet[next_support][0] if s_next is None else s_next
        c = math.tanh(self.gam * self._t_f(next_support) / 2) / self.gam
        vx1 = (s - p[0] - v[0] * duration / 2) / (duration / 2 + c)
        v_max = max(2.0 * self.v_nom, 0.15)
        vx1 = float(np.clip(vx1, -v_max, v_max))
        return Segment(Phase.DOUBLE, t0, _transfer_y(p, v, np.array([vx1, vy1]), y1, duration), step=self.step)

    def _after_landing(self, t0: float, p: np.ndarray, v: np.ndarray, next_support: Side, s_next: float | None = None) -> list[Segment]:
        out = []
        ta = self.params.absorption_s
        if ta > 0.0:
            # decelerate to rest (at most to the centre line), then hold
            tau = min(ta, 2 * abs(p[1]) / max(abs(v[1]), 1e-6))
            dec = transfer(p, v, np.zeros(2), tau)
            out.append(Segment(Phase.ABSORB, t0, dec, step=self.step))
            if ta - tau > 1e-9:
                out.append(Segment(Phase.ABSORB, t0 + tau, Hermite(dec.p1, np.zeros(2), dec.p1, np.zeros(2), ta - tau), step=self.step))
            p, v = dec.p1, np.zeros(2)
            t0 = t0 + ta
        out.append(self._double(t0, p, v, next_support, s_next))
        return out

    def predict_liftoff(self, p: np.ndarray, v: np.ndarray, next_support: Side, s_next: float) -> tuple[np.ndarray, np.ndarray]:
        """CoM state at the next lift-off, from the touch-down state ``(p, v)``, if the next support foot lands at x ``s_next``."""
        seg = self._after_landing(0.0, p, v, next_support, s_next)[-1]
        p1, v1, _ = seg.com.at(seg.duration)
        return p1, v1

    def single(self, t0: float, p: np.ndarray, v: np.ndarray) -> Segment:
        """The single-support segment starting at lift-off state ``(p, v)``; plans the landing (5.20)."""
        support = Side.LEFT if p[1] > 0 else Side.RIGHT
        self.step += 1
        p_sf = self.feet[support]
        arc = LipmArc(np.asarray(p, float), np.asarray(v, float), p_sf.copy(), self.gam, self._t_f(support))
        swing = support.other
        land_y = self._foot_y(swing)
        x_des = p_sf[0] + (self.params.d_step if self.step > 1 else self.params.d_step / 2)
        if self.step < self.params.n_steps:
            x_land = self._landing_x(arc, swing, support, x_des)
        else:
            x_land = x_des
        return Segment(Phase.SINGLE, t0, arc, support=support, step=self.step, swing_from=self.feet[swing].copy(), swing_to=np.array([x_land, land_y]))

    def _landing_x(self, arc: LipmArc, swing: Side, support: Side, x_des: float) -> float:
        """Landing x (5.20): fixed point of the tangency condition and the next transfer (which depends on it)."""
        p_plus, v_plus = arc.end
        x = x_des
        for _ in range(12):
            p_m, v_m = self.predict_liftoff(p_plus, v_plus, swing, x)
            x_new = lipm.landing_position_x(
                p_minus_x=p_m[0], v_minus_x=v_m[0], v_plus_y=-self._v_lift(swing), p_plus_y=self._line_y(swing),
                p_sf_next_x=x_des + self.params.d_step, p_sf_next_y=self._foot_y(support), t_f=self._t_f(swing), gam=self.gam,
            )
            x_new = float(np.clip(x_new, x_des - self.params.d_step / 2, x_des + self.params.d_step / 2))
            if abs(x_new - x) < 1e-6:
                break
            x = 0.5 * (x + x_new)
        return x

    def land(self, t0: float, p: np.ndarray, v: np.ndarray, side: Side, xy) -> list[Segment]:
        """Record the touch-down of foot ``side`` at ``xy``; returns the segments up to the next lift-off."""
        self.feet[side] = np.asarray(xy, float).copy()
        if self.step >= self.params.n_steps:
            c = 0.5 * (self.feet[Side.LEFT] + self.feet[Side.RIGHT])
            c[1] = 0.0
            d = float(np.linalg.norm(c - p))
            dur = max(1.0, 3.0 * d / max(float(np.linalg.norm(v)), 1e-3))
            stop = Segment(Phase.STOP, t0, Hermite(np.asarray(p, float), np.asarray(v, float), c, np.zeros(2), dur), step=self.step)
            hold = Segment(Phase.DONE, stop.t_end, Hermite(c, np.zeros(2), c, np.zeros(2), self.params.stand_s), step=self.step)
            return [stop, hold]
        return self._after_landing(t0, np.asarray(p, float), np.asarray(v, float), side)


def _transfer_y(p0: np.ndarray, v0: np.ndarray, v1: np.ndarray, y1: float, duration: float) -> Hermite:
    """Constant-acceleration transfer whose lateral end is exactly ``y1``."""
    h = transfer(p0, v0, v1, duration)
    p1 = h.p1.copy()
    p1[1] = y1
    return Hermite(h.p0, h.v0, p1, h.v1, duration)
