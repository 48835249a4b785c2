r"""The 3D linear inverted pendulum of thesis sec. 5.4.1-5.4.2, eqs. (5.8)-(5.20).

Pure functions on floats/arrays. Coordinates are horizontal positions of the
pendulum mass (the CoM) in the world frame; the pendulum base is the support
foot ``p_sf``. With the rod force (5.8) the CoM height stays constant and the
horizontal dynamics are :math:`\ddot p = \gamma^2 (p - p_{SF})` (5.9)-(5.10)
with :math:`\gamma = \sqrt{g / p_z}`.
"""

from __future__ import annotations

import math

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.units import GRAVITY_M_S2

G = GRAVITY_M_S2  # m/s^2


def gamma(com_height: float, g: float = G) -> float:
    r"""Natural frequency :math:`\gamma = \sqrt{g / p_z}` [1/s] of (5.9)-(5.10).

    Args:
        com_height: constant CoM height above the floor :math:`p_z` [m], > 0.
        g: gravity [m/s^2].
    """
    if not com_height > 0.0:
        raise ConfigError(f"`com_height` must be > 0 m, got {com_height}", field="com_height")
    return math.sqrt(g / com_height)


def rod_force(mass: float, rod_length: float, com_height: float, g: float = G) -> float:
    r"""Rod force magnitude :math:`F = m g l / p_z` [N] that keeps :math:`p_z` constant (5.8)."""
    return mass * g * rod_length / com_height


def constants(p0: float, v0: float, p_sf: float, gam: float) -> tuple[float, float]:
    r"""Constants :math:`(C_1, C_2)` (or :math:`C_3, C_4`) of (5.13) for one axis.

    Args:
        p0: initial CoM position [m]. v0: initial CoM velocity [m/s].
        p_sf: support-foot position on this axis [m]. gam: :math:`\gamma` [1/s].
    """
    return (gam * (p0 - p_sf) - v0) / (2.0 * gam), (gam * (p0 - p_sf) + v0) / (2.0 * gam)


def state(t: float | np.ndarray, p0, v0, p_sf, gam: float) -> tuple[np.ndarray, np.ndarray]:
    r"""Analytic LIPM solution (5.11)-(5.12): position [m] and velocity [m/s] at time ``t`` [s].

    ``p0``, ``v0``, ``p_sf`` may be scalars or arrays (e.g. ``(x, y)``); ``t`` a
    scalar, or a 1-D array when the others are scalars.
    """
    c1, c2 = constants(np.asarray(p0, float), np.asarray(v0, float), np.asarray(p_sf, float), gam)
    em, ep = np.exp(-gam * np.asarray(t, float)), np.exp(gam * np.asarray(t, float))
    return c1 * em + c2 * ep + p_sf, gam * (c2 * ep - c1 * em)


def critical_lateral_velocity(y0: float, y_sf: float, gam: float) -> float:
    r"""Upper limit (5.15) of the lift-off lateral velocity: :math:`-\gamma (p_y(0) - p_{SF,y})` [m/s].

    At this velocity :math:`C_4 = 0` and the CoM reaches the support-foot line
    only as :math:`t \to \infty` (5.14).
    """
    return -gam * (y0 - y_sf)


def liftoff_lateral_velocity(y0: float, y_sf: float, gam: float, k: float) -> float:
    r"""Desired lift-off lateral velocity (5.17): a fraction ``k`` in ]0, 1[ of the critical one [m/s]."""
    if not 0.0 < k < 1.0:
        raise ConfigError(f"`k` must be in the open range (0, 1), got {k}", field="k")
    return k * critical_lateral_velocity(y0, y_sf, gam)


def single_support_duration(y0: float, vy0: float, y_sf: float, y_land: float, gam: float) -> float:
    r"""Single-support duration :math:`T_f` (5.16) [s]: time until :math:`p_y` returns to ``y_land``.

    Solves :math:`C_3 e^{-\gamma t} + C_4 e^{\gamma t} = p_{land,y} - p_{SF,y}`
    for the latest root with :math:`t > 0` (the first root is the lift-off line
    itself when ``y0 == y_land``).

    Raises:
        ConfigError: the CoM never reaches ``y_land`` (velocity at or beyond the
            critical one (5.15), or pointing away).
    """
    c3, c4 = constants(y0, vy0, y_sf, gam)
    d = y_land - y_sf
    disc = d * d - 4.0 * c3 * c4
    if c4 == 0.0 or disc < 0.0:
        raise ConfigError("the CoM never returns to the landing line: lift-off velocity must stay below the critical one (5.15)", field="k")
    roots = [(d + s * math.sqrt(disc)) / (2.0 * c4) for s in (1.0, -1.0)]
    times = [math.log(u) / gam for u in roots if u > 1.0 + 1e-12]
    if not times:
        raise ConfigError("the CoM never returns to the landing line: lift-off velocity must stay below the critical one (5.15)", field="k")
    return max(times)


def tangency_residual(p_plus, v_plus, p_sf_next) -> float:
    r"""Residual of the tangency condition (5.18), cross-multiplied [m^2/s].

    Zero when the CoM velocity at touch-down ``v_plus`` points from ``p_plus``
    to the next-but-one support foot ``p_sf_next`` (all ``(x, y)``).
    """
    return float(v_plus[0] * (p_sf_next[1] - p_plus[1]) - v_plus[1] * (p_sf_next[0] - p_plus[0]))


def landing_position_x(*, p_minus_x: float, v_minus_x: float, v_plus_y: float, p_plus_y: float, p_sf_next_x: float, p_sf_next_y: float, t_f: float, gam: float) -> float:
    r"""Sagittal landing position :math:`p^{k+1}_{SF,x}` (5.20) from the tangency condition (5.18).

    Args:
        p_minus_x, v_minus_x: sagittal CoM state at lift-off of :math:`SSP^{k+1}` [m, m/s].
        v_plus_y, p_plus_y: lateral CoM velocity and position at its touch-down [m/s, m].
        p_sf_next_x, p_sf_next_y: desired next-but-one support foot :math:`p^{k+2}_{SF}` [m].
        t_f: duration of :math:`SSP^{k+1}` (5.16) [s]. gam: :math:`\gamma` [1/s].
    """
    a1 = v_plus_y / (p_sf_next_y - p_plus_y)
    a2 = (a1 - gam) * math.exp(-gam * t_f)
    a3 = (a1 + gam) * math.exp(gam * t_f)
    num = 2.0 * gam * a1 * p_sf_next_x + v_minus_x * (a2 - a3) - p_minus_x * gam * (a2 + a3)
    return num / (gam * (2.0 * a1 - a2 - a3))
