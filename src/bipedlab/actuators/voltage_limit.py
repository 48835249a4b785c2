r"""The voltage limit of a drive: the voltage its motor needs, and the currents and speeds the supply allows.

One law for the selection's drive check (:func:`bipedlab.actuators.drive.check_drive`, its envelope and
reasons) and for the joint loop's FOC drive model (:class:`bipedlab.joints.foc_drive.FocDrive`), so that a
drive's torque-speed envelope is the same in both. In the motor's DC-equivalent (phase-to-phase resistance
:math:`R` and inductance :math:`L`, :math:`k_e = k_t` in SI, :mod:`bipedlab.actuators.module_entry`), at
motor speed :math:`\omega` and (q-axis) current :math:`i` in steady state:

.. math::

    |v| = \sqrt{(R i + k_e \omega)^2 + (X i)^2}, \qquad X = p\,\omega L

the q-axis voltage :math:`R i + k_e\omega` and, for a FOC driver that holds :math:`i_d = 0` on a motor of
:math:`p` pole pairs, the d-axis (reactive) voltage :math:`-p\omega L i` (no field weakening; SVPWM: the
line-to-line amplitude is at most the bus voltage). A brushed motor on an H-bridge, or a BLDC row without
inductance or pole pairs, has :math:`X = 0`: :math:`|R i + k_e \omega|`, the DC motor's voltage line.

At a bus voltage :math:`V` the currents the driver can hold at speed :math:`\omega` are the interval where
:math:`|v| \le V`, a quadratic in :math:`i` (:func:`current_range_a`); the highest speed at which it holds
a current :math:`i \ge 0` is the positive root of the same quadratic in :math:`\omega` (:func:`speed_limit_rad_s`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def reactance_ohm(motor_speed_rad_s: ArrayLike, inductance_h: ArrayLike, pole_pairs: ArrayLike) -> np.ndarray:
    """X = p w L [Ohm]: the FOC driver's d-axis voltage per ampere of q-axis current (0 without L or p)."""
    return np.asarray(pole_pairs, float) * np.asarray(motor_speed_rad_s, float) * np.asarray(inductance_h, float)


def voltage_need_v(current_a: ArrayLike, motor_speed_rad_s: ArrayLike, *, resistance_ohm: ArrayLike, back_emf_v_s_rad: ArrayLike,
                   inductance_h: ArrayLike = 0.0, pole_pairs: ArrayLike = 0.0) -> np.ndarray:
    r"""|v| [V] that holds ``current_a`` [A] at ``motor_speed_rad_s`` [rad/s] in steady state:
    :math:`\sqrt{(R i + k_e \omega)^2 + (p \omega L i)^2}` (arrays broadcast)."""
    i = np.asarray(current_a, float)
    w = np.asarray(motor_speed_rad_s, float)
    q = np.asarray(resistance_ohm, float) * i + np.asarray(back_emf_v_s_rad, float) * w
    return np.hypot(q, reactance_ohm(w, inductance_h, pole_pairs) * i)


def current_range_a(bus_voltage_v: ArrayLike, motor_speed_rad_s: ArrayLike, *, resistance_ohm: ArrayLike, back_emf_v_s_rad: ArrayLike,
                    inductance_h: ArrayLike = 0.0, pole_pairs: ArrayLike = 0.0) -> tuple[np.ndarray, np.ndarray]:
    r"""(lowest, highest) current [A] the bus voltage holds at ``motor_speed_rad_s``: the roots of
    :math:`(R i + e)^2 + (X i)^2 = V^2`, :math:`e = k_e\omega`,

    .. math:: i = \frac{-R e \pm \sqrt{(R^2 + X^2) V^2 - X^2 e^2}}{R^2 + X^2}.

    Where no current keeps :math:`|v| \le V` (the back-EMF beyond what the bus can oppose), both are the current of
    the least voltage, :math:`-R e / (R^2 + X^2)`. Without reactance: :math:`(\pm V - e)/R`, the DC line.
    """
    r = np.asarray(resistance_ohm, float)
    v = np.asarray(bus_voltage_v, float)
    w = np.asarray(motor_speed_rad_s, float)
    e = np.asarray(back_emf_v_s_rad, float) * w
    x = reactance_ohm(w, inductance_h, pole_pairs)
    a = r**2 + x**2
    root = np.sqrt(np.maximum(a * v**2 - x**2 * e**2, 0.0))
    return (-r * e - root) / a, (-r * e + root) / a


def speed_limit_rad_s(current_a: ArrayLike, bus_voltage_v: ArrayLike, *, resistance_ohm: ArrayLike, back_emf_v_s_rad: ArrayLike,
                      inductance_h: ArrayLike = 0.0, pole_pairs: ArrayLike = 0.0) -> np.ndarray:
    r"""The highest motor speed [rad/s] at which the bus voltage holds a current ``current_a`` >= 0 [A]: the larger root
    of :math:`(k_e^2 + (p L i)^2)\,\omega^2 + 2 R i k_e\,\omega + R^2 i^2 - V^2 = 0`. Negative where :math:`R i > V`
    (not held even at standstill). Without reactance: :math:`(V - R i)/k_e`, the DC line."""
    i = np.abs(np.asarray(current_a, float))
    r, k, v = (np.asarray(x, float) for x in (resistance_ohm, back_emf_v_s_rad, bus_voltage_v))
    y = np.asarray(pole_pairs, float) * np.asarray(inductance_h, float) * i
    a = k**2 + y**2
    disc = k**2 * v**2 + y**2 * (v**2 - (r * i) ** 2)
    return (-r * i * k + np.sqrt(np.maximum(disc, 0.0))) / a
