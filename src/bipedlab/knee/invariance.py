r"""Invariance-control math of the transition mode (thesis sec. 5.3.1, eqs. 5.1-5.4).

The relative coordinate towards contact on side :math:`\sigma` (+1 extension,
-1 flexion) is

.. math:: q = \theta_{gap} - \sigma(\theta_{shank} - \theta_{drive}) \ge 0,

zero when the tappet touches the notch. (The thesis writes
:math:`q = \theta_{shank} - \theta_{drive} \pm \theta_{gap}`; we orient it so that
q is the remaining distance, q >= 0 inside the gap.) The driven part moves q with
:math:`\ddot q \in [-a_{max,accel}, a_{max,brake}]` (accelerating towards contact
is :math:`\ddot q < 0`). The invariance region is the set of states from which
braking with :math:`a_{max,brake}` reaches the origin without overshoot; its
boundary is (5.3) :math:`q = \dot q^2 / (2 a_{max,brake})` for :math:`\dot q < 0`.

All functions are pure and work on floats.
"""

from __future__ import annotations

import math

from bipedlab.exceptions import ConfigError


def gap_distance(theta_drive: float, theta_shank: float, side: int, theta_gap: float) -> float:
    """q: remaining angle to contact on ``side`` [rad] (0 = contact, 2 theta_gap = other side)."""
    return theta_gap - side * (theta_shank - theta_drive)


def gap_distance_rate(theta_drive_dot: float, theta_shank_dot: float, side: int) -> float:
    """dq/dt [rad/s]; negative when closing the gap."""
    return side * (theta_drive_dot - theta_shank_dot)


def switching_curve(qdot: float, a_brake: float) -> float:
    """Boundary (5.3) of the invariance region: q = qdot^2 / (2 a_brake) [rad] (for qdot < 0)."""
    return qdot * qdot / (2.0 * a_brake)


def in_invariance_region(q: float, qdot: float, a_brake: float) -> bool:
    """True when braking with ``a_brake`` reaches q = 0 without overshoot (or q is opening)."""
    return qdot >= 0.0 or q >= switching_curve(qdot, a_brake)


def predict_upper_bound(q: float, qdot: float, dt: float, a_accel: float) -> tuple[float, float]:
    r"""State after one more sample of full acceleration towards contact (5.4).

    In the thesis' form with ``qdot = (q_k - q_{k-1}) / T`` this is
    :math:`\bar q_{k+1} = 2 q_k - q_{k-1} - a T^2/2` and
    :math:`\bar{\dot q}_{k+1} = \dot q_k - a T` (sign: closing is negative here).

    Args:
        q: gap distance now [rad]. qdot: its rate [rad/s].
        dt: sampling time T [s]. a_accel: a_max,accel [rad/s^2].

    Returns:
        (q_next, qdot_next): the worst case for the invariance check.
    """
    return q + qdot * dt - 0.5 * a_accel * dt * dt, qdot - a_accel * dt


def must_brake(q: float, qdot: float, dt: float, a_accel: float, a_brake: float) -> bool:
    """Brake now: one more sample of acceleration would leave the invariance region."""
    q1, v1 = predict_upper_bound(q, qdot, dt, a_accel)
    return not in_invariance_region(q1, v1, a_brake)


def landing_deceleration(q: float, qdot: float) -> float:
    """The constant deceleration that brings (q, qdot) exactly to the origin [rad/s^2].

    It keeps the state on the braking parabola through the current state (the
    invariance-preserving input on the boundary). 0 when not closing.
    """
    if qdot >= 0.0:
        return 0.0
    if q <= 0.0:
        return math.inf
    return qdot * qdot / (2.0 * q)


def minimum_switch_time(q0: float, qdot0: float, a_accel: float, a_brake: float) -> float:
    """Analytical minimum time from (q0, qdot0) to the origin without overshoot [s].

    Bang-bang with one switch: accelerate towards contact with ``a_accel`` until the
    state meets the switching curve, then brake with ``a_brake``. Returns ``nan``
    when the start lies outside the invariance region (overshoot unavoidable).

    Raises:
        ConfigError: a_accel or a_brake <= 0.
    """
    _check_positive(a_accel=a_accel, a_brake=a_brake)
    if q0 < 0.0:
        return math.nan
    if not in_invariance_region(q0, qdot0, a_brake):
        return math.nan
    # Meeting point on the curve: q0 + qdot0^2/(2 a_a) = v1^2 (1/(2 a_a) + 1/(2 a_b)).
    v1 = -math.sqrt((q0 + qdot0 * qdot0 / (2.0 * a_accel)) * 2.0 * a_accel * a_brake / (a_accel + a_brake))
    return (qdot0 - v1) / a_accel + (-v1) / a_brake


def optimal_trajectory(q0: float, qdot0: float, a_accel: float, a_brake: float, n: int = 200) -> tuple[list[float], list[float]]:
    """Phase-plane points (q, qdot) of the minimum-time trajectory (for plots)."""
    t_total = minimum_switch_time(q0, qdot0, a_accel, a_brake)
    if not math.isfinite(t_total):
        return [], []
    v1 = -math.sqrt((q0 + qdot0 * qdot0 / (2.0 * a_accel)) * 2.0 * a_accel * a_brake / (a_accel + a_brake))
    t1 = (qdot0 - v1) / a_accel
    qs, vs = [], []
    for k in range(n + 1):
        t = t_total * k / n
        if t <= t1:
            qs.append(q0 + qdot0 * t - 0.5 * a_accel * t * t)
            vs.append(qdot0 - a_accel * t)
        else:
            v = v1 + a_brake * (t - t1)
            qs.append(switching_curve(v, a_brake))
            vs.append(v)
    return qs, vs


def _check_positive(**values: float) -> None:
    for name, v in values.items():
        if not (math.isfinite(v) and v > 0.0):
            raise ConfigError(f"{name} must be a finite number > 0, got {v!r}", field=name)
