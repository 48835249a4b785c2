r"""The cubic blending spline of the contact mode (thesis sec. 5.3.2, Fig. 5.6).

:math:`s(\tau) = \Delta\theta_0 (1 - 3 u^2 + 2 u^3)`, :math:`u = \tau / t_f`, so that
:math:`s(0) = \Delta\theta_0`, :math:`\dot s(0) = 0`, :math:`s(t_f) = 0`,
:math:`\dot s(t_f) = 0`; s = 0 after t_f.
"""

from __future__ import annotations

import math

from bipedlab.exceptions import ConfigError


def blend_spline(tau_s: float, delta0_rad: float, duration_s: float, rate0_rad_s: float = 0.0) -> tuple[float, float]:
    r"""Correction s and its rate at time ``tau_s`` after contact.

    With ``rate0_rad_s`` != 0 the cubic Hermite spline also starts with
    :math:`\dot s(0)` = ``rate0_rad_s`` (adds :math:`\dot s_0 t_f (u - 2u^2 + u^3)`); the
    thesis' spline is ``rate0_rad_s = 0``.

    Args:
        tau_s: time since contact t - t_c [s] (negative -> the initial value).
        delta0_rad: initial error Delta theta_0 [rad].
        duration_s: blending time t_f - t_c [s], > 0.
        rate0_rad_s: initial rate of the correction [rad/s].

    Returns:
        (s [rad], s_dot [rad/s]).

    Raises:
        ConfigError: ``duration_s`` <= 0 or not finite.
    """
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ConfigError(f"spline time duration_s must be > 0, got {duration_s!r}", field="spline_time_s")
    u = min(max(tau_s / duration_s, 0.0), 1.0)
    s = delta0_rad * (1.0 - 3.0 * u * u + 2.0 * u * u * u) + rate0_rad_s * duration_s * (u - 2.0 * u * u + u * u * u)
    s_dot = delta0_rad * (-6.0 * u + 6.0 * u * u) / duration_s + rate0_rad_s * (1.0 - 4.0 * u + 3.0 * u * u)
    return s, s_dot
