r"""Divergent component of motion (DCM) of the linear inverted pendulum, on a piecewise-linear ZMP plan.

With :math:`\omega = \sqrt{g / z_c}` the LIPM splits into a stable CoM part and the DCM
:math:`\xi = c + \dot c / \omega` (Englsberger et al. 2015; Takenaka's divergent component):

.. math:: \dot \xi = \omega (\xi - p), \qquad \dot c = \omega (\xi - c).

For a ZMP :math:`p(t)` linear on :math:`[t_0, t_1]` the DCM that ends at :math:`\xi_1` is, in
closed form, :math:`\xi(t) = p(t) + \dot p / \omega + (\xi_1 - p_1 - \dot p / \omega)\, e^{\omega (t - t_1)}`.
:class:`DcmPlan` solves this backwards over the whole plan (the robot at rest over its last ZMP
at the end), so the reference is the unique bounded DCM of the footstep plan; replanning after
a step adjustment is one backward pass over the few segments left.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import ConfigError


@dataclass(frozen=True)
class ZmpSegment:
    """The ZMP moving linearly from ``p0`` at ``t0`` to ``p1`` at ``t1`` [s, m] (horizontal, shape (2,))."""

    t0: float
    t1: float
    p0: np.ndarray
    p1: np.ndarray


class DcmPlan:
    """The bounded DCM of a ZMP plan (segments contiguous in time).

    Args:
        segments: the ZMP plan; after the last segment the ZMP stays at its end point.
        omega: pendulum frequency sqrt(g / z_c) [1/s].

    Raises:
        ConfigError: no segments, a non-positive omega, or segments that are not contiguous.
    """

    def __init__(self, segments: list[ZmpSegment], omega: float) -> None:
        if not segments:
            raise ConfigError("a DCM plan needs at least one ZMP segment", field="segments")
        if not (math.isfinite(omega) and omega > 0):
            raise ConfigError(f"omega must be finite and > 0 [1/s], got {omega!r}", field="omega")
        for a, b in zip(segments, segments[1:]):
            if abs(a.t1 - b.t0) > 1e-9 or b.t1 < b.t0:
                raise ConfigError(f"ZMP segments must be contiguous in time: [{a.t0}, {a.t1}] then [{b.t0}, {b.t1}]", field="segments")
        self.omega = omega
        self.segments = segments
        self.t0 = np.array([s.t0 for s in segments])
        self.t_end = segments[-1].t1
        n = len(segments)
        self._p0 = np.array([s.p0 for s in segments], float)
        self._p1 = np.array([s.p1 for s in segments], float)
        dur = np.array([s.t1 - s.t0 for s in segments])
        self._dur = dur
        self._pd = np.where(dur[:, None] > 0, (self._p1 - self._p0) / np.maximum(dur, 1e-12)[:, None], 0.0)
        xi1 = np.zeros((n, 2))
        xi = self._p1[-1].copy()  # at rest over the last ZMP
        for i in range(n - 1, -1, -1):
            xi1[i] = xi
            xi = self._p0[i] + self._pd[i] / omega + (xi - self._p1[i] - self._pd[i] / omega) * math.exp(-omega * dur[i])
        self._xi1 = xi1
        self._starts = self.t0.tolist()  # bisect on a list: the per-tick lookups cost less than numpy's searchsorted
        self._offset = self._pd / omega  # the DCM's constant lead over a linearly moving ZMP
        self._zmp_at: tuple[float, np.ndarray] | None = None  # the last lookup of each (a tick asks for its t several times)
        self._dcm_at: tuple[float, tuple[np.ndarray, np.ndarray]] | None = None

    def _index(self, t: float) -> int:
        return max(0, min(bisect.bisect_right(self._starts, t) - 1, len(self.segments) - 1))

    def zmp(self, t: float) -> np.ndarray:
        """Reference ZMP at ``t`` [m] (read-only)."""
        if self._zmp_at is not None and self._zmp_at[0] == t:
            return self._zmp_at[1]
        if t >= self.t_end:
            p = self._p1[-1].copy()
        else:
            i = self._index(t)
            p = self._p0[i] + self._pd[i] * max(t - self._starts[i], 0.0)
        p.setflags(write=False)
        self._zmp_at = (t, p)
        return p

    def dcm(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference DCM [m] and its rate [m/s] at ``t`` (read-only)."""
        if self._dcm_at is not None and self._dcm_at[0] == t:
            return self._dcm_at[1]
        if t >= self.t_end:
            xi, rate = self._p1[-1].copy(), np.zeros(2)
        else:
            i = self._index(t)
            t0 = self._starts[i]
            p = self._p0[i] + self._pd[i] * max(t - t0, 0.0)
            e = math.exp(self.omega * (t - t0 - self._dur[i]))
            xi = p + self._offset[i] + (self._xi1[i] - self._p1[i] - self._offset[i]) * e
            rate = self.omega * (xi - p)
        xi.setflags(write=False)
        rate.setflags(write=False)
        self._dcm_at = (t, (xi, rate))
        return xi, rate

    def dcm_at_end_of(self, i: int) -> np.ndarray:
        """The DCM at the end of segment ``i`` [m]."""
        return self._xi1[i].copy()
