"""Swing-foot trajectory: flat foot, minimum-jerk horizontal travel, smooth lift and touch-down."""

from __future__ import annotations

import numpy as np


def min_jerk(s: float) -> float:
    """Minimum-jerk blend 0 -> 1 on ``s`` in [0, 1] (clamped)."""
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def swing_foot(tau: float, start_xy: np.ndarray, end_xy: np.ndarray, height: float, *, lift: float = 0.15) -> np.ndarray:
    """Sole position (x, y, z) [m] at phase ``tau`` in [0, 1] of the swing.

    The foot rises for the first ``lift`` fraction before it travels, and
    travels only until ``1 - lift``, so that it lifts off and touches down
    vertically. ``z = height * sin^2(pi tau)``.

    Args:
        tau: swing phase (time / duration). start_xy, end_xy: footprints [m].
        height: clearance [m]. lift: vertical fraction at each end.
    """
    tau = min(max(tau, 0.0), 1.0)
    s = min_jerk((tau - lift) / (1.0 - 2.0 * lift))
    xy = np.asarray(start_xy) + s * (np.asarray(end_xy) - np.asarray(start_xy))
    return np.array([xy[0], xy[1], height * np.sin(np.pi * tau) ** 2])
