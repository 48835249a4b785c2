r"""The sampled invariance controller of the transition mode (thesis sec. 5.3.1).

Each sample it applies the largest acceleration towards contact, up to
a_max,accel, for which the state predicted one sample ahead (5.4) stays inside the
invariance region (5.3); when even coasting would leave it, it brakes with the
deceleration that keeps the state on the braking parabola through the current
state (the landing deceleration of :mod:`bipedlab.knee.invariance`), saturated at
a_max,brake. Far inside the region this is the thesis' bang-bang input; on the
boundary it is the invariance-preserving brake, recomputed every sample so that
model errors (e.g. the safety margin on a_max,brake) are corrected.

Sampling: a constant brake held for a whole sample would stop short or pull the
tappet away again after touching, so the brake is chosen to land (q = 0 and
dq/dt = 0) exactly at a sample instant (:func:`sampled_landing`).
The result is a desired :math:`\ddot q` (negative = towards contact).
"""

from __future__ import annotations

import math



def admissible_acceleration(q: float, qdot: float, dt: float, a_brake_curve: float) -> float:
    r"""Largest a >= 0 (towards contact) for one sample after which the state stays invariant, or -1 if none.

    Two conditions on the predicted state :math:`(q_1, \dot q_1)` (5.4): inside the invariance
    region, :math:`q_1 \ge \dot q_1^2 / (2 a_b)`, and contact not due within the next sample,
    :math:`q_1 \ge |\dot q_1| T / 2`, so that a landing at a sample instant stays possible
    (the second reads :math:`a \le (q + 1.5\,\dot q T)/T^2`).
    """
    a_quad = -dt * dt / (2.0 * a_brake_curve)
    b_lin = qdot * dt / a_brake_curve - 0.5 * dt * dt
    c0 = q + qdot * dt - (qdot * qdot / (2.0 * a_brake_curve) if qdot < 0.0 else 0.0)
    a_sample = (q + 1.5 * qdot * dt) / (dt * dt)
    if c0 < 0.0 or a_sample < 0.0:
        return -1.0
    disc = b_lin * b_lin - 4.0 * a_quad * c0
    return min(max((-b_lin - math.sqrt(max(disc, 0.0))) / (2.0 * a_quad), 0.0), a_sample)


def sampled_landing(q: float, qdot: float, dt: float, *, a_now: float = math.inf, a_end: float = math.inf) -> float:
    r"""First input of a landing that reaches the origin exactly at a sample instant.

    With n samples to go, one sample of :math:`u_1 = -2(q + \dot q T (n+1)/2)/(n T^2)` followed
    by a constant deceleration :math:`u_r = -\dot q_1 / ((n-1)T)` over the remaining n - 1
    samples lands with q = 0, dq/dt = 0 (n = 2 is the deadbeat landing). n is the smallest
    :math:`\ge \max(2, \lceil t_{rem}/T \rceil)` (:math:`t_{rem} = 2q/|\dot q|`) with
    :math:`u_1 \le` ``a_now`` and :math:`u_r \le` ``a_end`` (the capacity at the end of the
    brake, lower when the drive ends up motoring); recomputed every sample. When contact is
    due within the present sample, the constant deceleration that touches with zero velocity
    (the tappet then lifts off slightly until the next sample); when no plan fits, ``a_now``.
    """
    if qdot >= 0.0:
        return 0.0
    n0 = max(2, math.ceil(2.0 * q / (-qdot * dt) - 1e-9))
    for n in range(n0, n0 + 400):
        u1 = -2.0 * (q + qdot * dt * (n + 1) / 2.0) / (n * dt * dt)
        v1 = qdot + u1 * dt
        if v1 > 0.0:  # contact is due within this sample: touch with zero velocity
            return qdot * qdot / (2.0 * q) if q > 0.0 else math.inf
        if u1 > a_now:
            break
        if -v1 / ((n - 1) * dt) <= a_end:
            return u1
    return a_now


def transition_acceleration(
    q: float, qdot: float, *, dt: float, a_accel: float, a_brake: float, a_brake_curve: float, a_brake_end: float | None = None
) -> float:
    r"""Desired :math:`\ddot q` [rad/s^2] for one sample of the transition mode.

    Args:
        q: gap distance [rad] (>= 0, 0 = contact). qdot: its rate [rad/s].
        dt: sampling time T [s].
        a_accel: a_max,accel [rad/s^2]; a_brake: a_max,brake (saturation of braking);
        a_brake_curve: deceleration of the switching curve (a_max,brake times the margin).
        a_brake_end: deceleration the landing may plan for its last samples (default
            ``a_brake_curve``); lower when the brake ends with the motor driving.

    Returns:
        Negative (accelerate towards contact) or positive (brake).
    """
    if qdot >= a_accel * dt and q > 0.0:
        return -a_accel  # opening fast: full acceleration is safe for one sample
    a = admissible_acceleration(q, qdot, dt, a_brake_curve)
    if a >= 0.0:
        return -min(a, a_accel)
    a_end = a_brake_curve if a_brake_end is None else a_brake_end
    return min(max(sampled_landing(q, qdot, dt, a_now=a_brake, a_end=a_end), -a_accel), a_brake)
