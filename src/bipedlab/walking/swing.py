"""Swing-foot trajectory: flat foot, minimum-jerk horizontal travel, smooth lift and touch-down."""

from __future__ import annotations

import numpy as np

from bipedlab.blends import min_jerk, plateau_blend

__all__ = ["min_jerk", "plateau_blend", "travel_share", "swing_travel", "swing_height", "swing_foot"]


def travel_share(s: float, ramp: float = 0.0) -> float:
    """The swing's horizontal travel share at ``s`` in [0, 1] of its travel: minimum jerk (``ramp`` 0) or :func:`plateau_blend`."""
    return plateau_blend(s, ramp) if ramp > 0 else min_jerk(s)


def swing_travel(tau: float, *, lift: float = 0.15, ramp: float = 0.0) -> float:
    """The swing's horizontal travel share (0 .. 1) at phase ``tau`` of the swing: none for the first ``lift``
    fraction, all after the last, :func:`travel_share` between."""
    return travel_share((tau - lift) / (1.0 - 2.0 * lift), ramp)


def swing_height(tau: float, height: float) -> float:
    """The swing sole's height [m] at phase ``tau`` in [0, 1] (clamped) of the swing: ``height * sin^2(pi tau)``."""
    tau = min(max(tau, 0.0), 1.0)
    return height * np.sin(np.pi * tau) ** 2


def swing_foot(tau: float, start_xy: np.ndarray, end_xy: np.ndarray, height: float, *, lift: float = 0.15, ramp: float = 0.0) -> np.ndarray:
    """Sole position (x, y, z) [m] at phase ``tau`` in [0, 1] of the swing.

    The foot rises for the first ``lift`` fraction before it travels, and
    travels only until ``1 - lift``, so that it lifts off and touches down
    vertically. ``z = height * sin^2(pi tau)``.

    Args:
        tau: swing phase (time / duration). start_xy, end_xy: footprints [m].
        height: clearance [m]. lift: vertical fraction at each end.
        ramp: the travel's profile (:func:`travel_share`; 0: minimum jerk).
    """
    tau = min(max(tau, 0.0), 1.0)
    s = swing_travel(tau, lift=lift, ramp=ramp)
    xy = np.asarray(start_xy) + s * (np.asarray(end_xy) - np.asarray(start_xy))
    return np.array([xy[0], xy[1], swing_height(tau, height)])


def swing_compensation(accel: np.ndarray, dt: float, *, kappa: float, gam: float, ramp: int = 0) -> np.ndarray:
    r"""CoM offset [m] that cancels the ZMP shift of the swing leg's horizontal acceleration.

    The swing leg moves the ZMP by about :math:`\kappa a_{sw}(t)` (its momentum about the CoM,
    :math:`\kappa \approx m_{leg} h_{hip} / (m g)`); the LIPM cannot represent it. The CoM
    offset :math:`\delta` with :math:`\delta - \ddot\delta / \gamma^2 = -\kappa a_{sw}` that stays
    bounded is the two-sided convolution :math:`\delta = G * (-\kappa a_{sw})`,
    :math:`G(t) = (\gamma / 2) e^{-\gamma |t|}`; it is faded in/out over ``ramp`` samples.

    Args:
        accel: swing-foot horizontal acceleration samples [m/s^2], spacing ``dt`` [s].
        kappa: ZMP shift per acceleration [s^2]. gam: LIPM :math:`\gamma` [1/s].
        ramp: samples of the cosine fade at each end.
    """
    n = len(accel)
    t = np.arange(-(n - 1), n) * dt
    kernel = 0.5 * gam * np.exp(-gam * np.abs(t)) * dt
    delta = np.convolve(-kappa * np.asarray(accel, float), kernel, mode="full")[n - 1 : 2 * n - 1]
    if ramp > 0:
        w = np.ones(n)
        fade = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, min(ramp, n // 2)))
        w[: len(fade)] = fade
        w[n - len(fade) :] = fade[::-1]
        delta = delta * w
    return delta
