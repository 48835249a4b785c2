r"""The sampled invariance controller of the transition mode (thesis sec. 5.3.1).

The invariance region is the set of states from which braking reaches contact (q = 0) without
overshoot; its boundary, the switching curve (5.3), is the stopping distance of the brake. For the
real drive the brake is not one constant deceleration: braking q ends with the drive at the shank's
speed, and when the drive's speed crosses zero on the way the rest of the brake is motoring, with
a_max,accel instead of a_max,brake (:func:`stopping_distance`; the thesis' parabola
:math:`q = \dot q^2 / 2a_{max,brake}` is the case of a shank at rest).

Each sample (T) the law applies the input held for one sample after which the predicted state (5.4)
lies exactly on that curve (:func:`curve_acceleration`): far inside the region this asks for more
than the drive has, i.e. full acceleration (the thesis' bang-bang), and on the boundary it is the
brake that keeps the state on the curve, recomputed from the measurements every sample so that
model errors (the safety margin on a_max,brake among them) are corrected. The brake then ends
exactly at a sample instant with a two-sample deadbeat landing (:func:`landing_acceleration`): a
constant brake held for a whole sample would stop short or pull the tappet away again after
touching. The result is a desired :math:`\ddot q` (negative = towards contact).
"""

from __future__ import annotations

import math


def stopping_distance(qdot: float, shank_rate: float, a_accel: float, a_brake: float) -> float:
    r"""Distance [rad] that braking q with the full current takes to bring dq/dt to zero.

    The drive ends at the shank's speed; while it still moves towards contact the motor brakes
    (``a_brake``), after its speed has crossed zero it drives (``a_accel``). With
    :math:`u_s = \sigma\dot\theta_{shank}` (``shank_rate``): :math:`\dot q^2/(2a_a)` when the drive
    already moves away (:math:`\dot q + u_s \ge 0`), :math:`\dot q^2/(2a_b)` when it never reverses
    (:math:`u_s \le 0`), else :math:`(\dot q^2 - u_s^2)/(2a_b) + u_s^2/(2a_a)`. This is the boundary
    (5.3) of the invariance region for the real drive (the thesis: :math:`\dot q^2/(2a_b)`). 0 when
    not closing.
    """
    if qdot >= 0.0:
        return 0.0
    if qdot + shank_rate >= 0.0:
        return qdot * qdot / (2.0 * a_accel)
    if shank_rate <= 0.0:
        return qdot * qdot / (2.0 * a_brake)
    return (qdot * qdot - shank_rate * shank_rate) / (2.0 * a_brake) + shank_rate * shank_rate / (2.0 * a_accel)


def stopping_time(qdot: float, shank_rate: float, a_accel: float, a_brake: float) -> float:
    """Time [s] of the brake of :func:`stopping_distance` (same regimes)."""
    if qdot >= 0.0:
        return 0.0
    if qdot + shank_rate >= 0.0:
        return -qdot / a_accel
    if shank_rate <= 0.0:
        return -qdot / a_brake
    return (-qdot - shank_rate) / a_brake + shank_rate / a_accel


def curve_acceleration(q: float, qdot: float, shank_rate: float, dt: float, a_accel: float, a_brake: float) -> float:
    r"""The :math:`\ddot q` held for one sample that puts the state exactly on the switching curve [rad/s^2].

    Solves :math:`q + (\dot q + z)T/2 = D(z)` for the rate :math:`z = \dot q + \ddot q T` at the next
    sample (:math:`D` = :func:`stopping_distance`, a quadratic :math:`z^2/(2a) + c` in each regime).
    More negative = accelerating towards contact is still admissible (5.4); ``inf`` when no input
    keeps the state on the curve (overshoot unavoidable: brake fully). When the brake ends within this
    sample, the deceleration that stops exactly at contact, :math:`\dot q^2 / (2q)`.
    """
    regimes = [(a_accel, 0.0, lambda z: z + shank_rate >= 0.0)]
    if shank_rate <= 0.0:
        regimes.append((a_brake, 0.0, lambda z: True))
    else:
        c = shank_rate * shank_rate * (0.5 / a_accel - 0.5 / a_brake)
        regimes.append((a_brake, c, lambda z: z + shank_rate < 0.0))
    for a, c, valid in regimes:
        disc = 0.25 * dt * dt + 2.0 * (q + 0.5 * qdot * dt - c) / a
        if disc < 0.0:
            continue
        z = a * (0.5 * dt - math.sqrt(disc))
        if z < 0.0 and valid(z):
            return (z - qdot) / dt
    # No such input with the gap still closing at the next sample: the brake ends within this one,
    # and the input that stops exactly at contact is the least that avoids overshoot.
    if qdot < 0.0 and q > 0.0:
        return qdot * qdot / (2.0 * q)
    return math.inf


def landing_acceleration(q: float, qdot: float, shank_rate: float, dt: float, a_accel: float, a_brake: float) -> float:
    r"""Desired :math:`\ddot q` [rad/s^2] of the time-optimal sampled transition (before saturation).

    Rides the switching curve: the input that puts the state on the curve at the next sample
    (:func:`curve_acceleration`; far inside the region this asks for more than the drive has, i.e.
    full acceleration). When the brake along the curve ends within two samples, the landing is
    made deadbeat at a sample instant - two inputs :math:`u_1 = -q/T^2 - 1.5\dot q/T`,
    :math:`u_2 = q/T^2 + 0.5\dot q/T` reach q = 0 with dq/dt = 0 exactly (never less braking than
    the curve allows) - and when contact is due within this sample
    (:math:`q < |\dot q| T/2`, a model error), of the two inputs that touch at zero speed
    (:math:`\dot q^2/2q`, which then throws the tappet off again for the rest of the sample, at
    :math:`|\dot q|(|\dot q|T/2q - 1)`) and that end the relative motion with the sample
    (:math:`-\dot q/T`, which touches at :math:`|\dot q|\sqrt{1 - 2q/|\dot q|T}`), the one with
    the smaller of these speeds. ``a_accel``/``a_brake`` are the curve's (margin) decelerations.
    """
    u_curve = curve_acceleration(q, qdot, shank_rate, dt, a_accel, a_brake)
    if stopping_time(qdot, shank_rate, a_accel, a_brake) > 2.0 * dt:
        return u_curve
    if qdot < 0.0 and q < -0.5 * qdot * dt:  # contact due within this sample (a model error)
        r = q / (-qdot * dt)  # in [0, 1/2)
        throw_off = 1.0 / (2.0 * r) - 1.0 if r > 0.0 else math.inf  # touching at zero speed: the speed it leaves with
        impact = math.sqrt(1.0 - 2.0 * r)  # ending the relative motion with the sample: the speed it touches at
        return qdot * qdot / (2.0 * q) if throw_off < impact else -qdot / dt
    if q <= 0.0:
        return u_curve
    return max(-q / (dt * dt) - 1.5 * qdot / dt, u_curve)
