r"""Equilibrium control from the foot force/torque sensors (sec. 5.4.3, eqs. (5.21)-(5.22)).

The F/T sensor of a foot measures the wrench the sole's parent exerts on the
sole, in the sole frame at the sole centre. The ground reaction is its
negative (plus the sole's weight, whose line of action passes through the sole
centre); its centre of pressure in the sole frame is
:math:`(-\tau_y / f_z, \tau_x / f_z)`.
"""

from __future__ import annotations

import numpy as np

from bipedlab.units import GRAVITY_M_S2

G = GRAVITY_M_S2
ZMP_MIN_LOAD_N = 1e-6  # below this total normal force of the feet the ZMP is undefined (NaN)


def foot_cop(force: np.ndarray, torque: np.ndarray, sole_mass: float = 0.0, fz_min: float = 1.0) -> tuple[np.ndarray, float]:
    """Centre of pressure of one foot in its sole frame and the normal ground force.

    Args:
        force: (3,) sensor force on the sole [N]. torque: (3,) sensor torque about the sole centre [N m].
        sole_mass: mass below the sensor [kg]. fz_min: below this normal force [N] the CoP is (0, 0).

    Returns:
        ``(cop_xy [m], fz [N])``; ``fz`` is the ground's normal push (>= 0 when in contact).
    """
    fz = -float(force[2]) + sole_mass * G
    tx, ty = -float(torque[0]), -float(torque[1])
    if fz < fz_min:
        return np.zeros(2), fz
    return np.array([-ty / fz, tx / fz]), fz


def zmp(cops: list[np.ndarray], fzs: list[float], foot_xy: list[np.ndarray]) -> np.ndarray:
    """World ZMP of flat feet at ``foot_xy`` [m]: the force-weighted mean of their CoPs."""
    x = y = w_sum = 0.0
    for f, c, fz in zip(foot_xy, cops, fzs):  # scalar loop: called every control tick
        w = 0.0 if fz < 0.0 else float(fz)  # a NaN force stays NaN (and makes the ZMP NaN)
        x += w * (f[0] + c[0])
        y += w * (f[1] + c[1])
        w_sum += w
    if not w_sum > ZMP_MIN_LOAD_N:
        return np.full(2, np.nan)
    return np.array([x / w_sum, y / w_sum])


def zmp_error(zmp_real: np.ndarray, support_xy: np.ndarray) -> np.ndarray:
    r"""ZMP error (5.21): measured minus ideal, the ideal ZMP being the support-foot centre [m]."""
    return np.asarray(zmp_real) - np.asarray(support_xy)


def landing_correction(x_des: float, zmp_err_x: float, *, gain: float = 1.0, limit: float = np.inf) -> float:
    r"""Corrected swing-foot landing (5.22): :math:`p_{swing,x} = p^{des}_{swing,x} + p^{err}_{ZMP,x}` [m].

    Args:
        x_des: planned sagittal landing [m]. zmp_err_x: sagittal ZMP error [m].
        gain: gain on the error (the thesis uses 1). limit: clip of the correction [m].
    """
    return float(x_des + min(max(gain * zmp_err_x, -limit), limit))


def support_margin(point: np.ndarray, center: np.ndarray, half_size: tuple[float, float]) -> float:
    """Signed distance [m] of ``point`` inside the axis-aligned sole rectangle (< 0: outside)."""
    d = np.asarray(half_size) - np.abs(np.asarray(point) - np.asarray(center))
    if np.all(d >= 0):
        return float(d.min())
    return -float(np.linalg.norm(np.clip(-d, 0.0, None)))
