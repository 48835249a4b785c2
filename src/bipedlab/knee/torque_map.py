r"""The controller's model of its drive over one sample: torque command <-> mean acceleration.

The driven part under a constant torque command :math:`\tau = \varphi\,\tau_{max}` (:math:`\varphi \in [-1, 1]`)
for one sample T, affine in :math:`\varphi` in each regime (:class:`~bipedlab.knee.drive.KneeDrive`):

- driving the motion (motoring): :math:`a = \varphi(a_a + a_f) - a_f`, full torque gives a_max,accel;
- opposing it (braking, back-driven gear): :math:`a = a_f + \varphi(a_b - a_f)`, full torque gives a_max,brake;

:math:`a_f` is the deceleration by friction alone (zero torque). When a brake stops the drive within
the sample, the rest of the sample is motoring in the new direction, and the mean acceleration over
the sample mixes the two regimes. :func:`mean_acceleration` is that forward model and
:func:`drive_torque` its exact inverse, so that the acceleration the transition mode plans is the one
the drive delivers over the sample (speed-dependent limits such as the back-EMF are left out).
"""

from __future__ import annotations

import math


def mean_acceleration(torque_nm: float, drive_vel: float, dt: float, *, torque_limit_nm: float, a_accel: float,
                      a_brake: float, a_friction: float) -> float:
    """Mean drive acceleration over one sample [rad/s^2] under a constant torque command [N m].

    Args:
        torque_nm: command (clipped to +-torque_limit_nm). drive_vel: drive speed at the start [rad/s].
        dt: sample time [s]. a_accel, a_brake: accelerations of full torque when motoring / braking
            [rad/s^2]; a_friction: deceleration of friction alone [rad/s^2].
    """
    phi = max(min(torque_nm / torque_limit_nm, 1.0), -1.0)
    s = math.copysign(1.0, phi)
    if phi == 0.0:  # friction decelerates to a stop (and holds)
        return -math.copysign(min(a_friction, abs(drive_vel) / dt), drive_vel) if drive_vel != 0.0 else 0.0
    mag = abs(phi)
    if drive_vel * phi >= 0.0:  # motoring throughout
        return s * max(mag * (a_accel + a_friction) - a_friction, 0.0) if drive_vel == 0.0 else s * (mag * (a_accel + a_friction) - a_friction)
    b = a_friction + mag * (a_brake - a_friction)
    x = abs(drive_vel)
    if x >= b * dt:  # still moving against the torque at the end of the sample
        return s * b
    m = max(mag * (a_accel + a_friction) - a_friction, 0.0)  # after the stop (none if friction holds it)
    return s * (x + m * (dt - x / b)) / dt


def drive_torque(accel: float, drive_vel: float, dt: float, *, torque_limit_nm: float, a_accel: float,
                 a_brake: float, a_friction: float) -> float:
    """Torque command [N m] whose :func:`mean_acceleration` over the sample is ``accel`` [rad/s^2] (saturated).

    Motoring and braking without a stop invert the affine maps; a brake that stops the drive within
    the sample solves the quadratic of the mixed mean for the torque fraction. A deceleration smaller
    than friction's alone needs a torque along the motion (motoring map). 0 for ``accel`` = 0 on a
    drive at rest.

    Not unique for small decelerations of a slow drive: at |accel| * dt = |drive_vel| (the brake ends
    exactly with the sample) a torque along the motion that friction outweighs and the brake that
    stops the drive early and then motors it back give the same mean, and the two branches pick
    different ones (a jump of ~2 N m at the defaults for |accel| below ~70 rad/s^2).
    """
    a_f, t_max = a_friction, torque_limit_nm
    if accel == 0.0 and drive_vel == 0.0:
        return 0.0
    s = math.copysign(1.0, accel) if accel != 0.0 else -math.copysign(1.0, drive_vel)
    g = abs(accel)
    m1, b1 = a_accel + a_f, a_brake - a_f
    if drive_vel * s >= 0.0:  # along the motion (or from rest): motoring map
        return s * t_max * min((g + a_f) / m1, 1.0)
    x = abs(drive_vel)
    if x >= g * dt:  # a brake that does not stop the drive within the sample
        if g >= a_f:
            return s * t_max * min((g - a_f) / b1, 1.0)
        return -s * t_max * (a_f - g) / m1  # less than friction: drive along the motion
    # The drive stops within the sample: T g b = x b + m (T b - x), b = a_f + phi b1, m = phi m1 - a_f.
    qa = m1 * dt * b1
    qb = x * b1 + m1 * dt * a_f - m1 * x - a_f * dt * b1 - dt * g * b1
    qc = 2.0 * x * a_f - dt * a_f * a_f - dt * g * a_f
    disc = qb * qb - 4.0 * qa * qc
    phi = (-qb + math.sqrt(max(disc, 0.0))) / (2.0 * qa)
    return s * t_max * max(min(phi, 1.0), 0.0)


def full_torque_acceleration(drive_rate: float, dt: float, a_accel: float, a_brake: float) -> float:
    r"""Mean acceleration [rad/s^2] that the full current gives over one sample, by magnitude.

    ``drive_rate`` is the drive's speed against the torque's direction [rad/s] (<= 0: the torque
    drives the motion). While the drive still moves against it the torque brakes it, with a_brake;
    after its speed has crossed zero it drives it, with a_accel. Over a sample T the mean is
    a_brake, a_accel, or (the drive reversing after :math:`t_r = u/a_b`) :math:`(u + a_a(T - t_r))/T`
    (:func:`mean_acceleration` at full torque). The thesis: a_max,accel towards contact throughout.
    """
    if drive_rate <= 0.0:
        return a_accel
    if drive_rate >= a_brake * dt:
        return a_brake
    return (drive_rate + a_accel * (dt - drive_rate / a_brake)) / dt
