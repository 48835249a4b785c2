"""Blends 0 -> 1 over a normalized time, shared by every method that moves between two poses (the swing foot,
the hand-made one-step joint trajectory): one formula each."""

from __future__ import annotations

import math


def min_jerk(s: float) -> float:
    """Minimum-jerk blend 0 -> 1 on ``s`` in [0, 1] (clamped)."""
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def plateau_blend(s: float, ramp: float) -> float:
    """Blend 0 -> 1 on ``s`` in [0, 1] (clamped) whose rate rises as a half cosine over the first ``ramp`` share,
    stays constant, and falls likewise over the last ``ramp`` share, ``ramp`` in (0, 0.5]: its peak rate is
    ``1 / (1 - ramp)`` (minimum jerk: 1.875), its peak second derivative ``(pi / 2) / (ramp (1 - ramp))`` (minimum
    jerk: 5.77), continuous, zero at rest."""
    s = min(max(s, 0.0), 1.0)
    if s > 0.5:
        return 1.0 - plateau_blend(1.0 - s, ramp)
    rate = 1.0 / (1.0 - ramp)
    if s < ramp:
        x = s / ramp
        return rate * ramp * 0.5 * (x - math.sin(math.pi * x) / math.pi)  # the rate's half-cosine rise, integrated
    return rate * (0.5 * ramp + s - ramp)
