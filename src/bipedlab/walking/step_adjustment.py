"""Where an adjusted footstep may go: within the leg's reach, on its own side of the stance sole, beyond the ankle's share;
where a recovery step catches the DCM."""

from __future__ import annotations

import math

import numpy as np

from bipedlab.walking.dcm_params import DcmWalkParams
from bipedlab.walking.footsteps import LEFT, Footstep


def _rot2(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def beyond_band(error: np.ndarray, yaw: float, band: np.ndarray) -> np.ndarray:
    """The part of a landing error [m] beyond ``band`` (x, y half-widths [m]) per axis of the heading ``yaw``:
    what the ankle (the ZMP inside the sole) can take, the step does not (the model's own errors do not move the feet)."""
    R = _rot2(yaw)
    local = R.T @ np.asarray(error, float)
    local = np.sign(local) * np.maximum(np.abs(local) - np.asarray(band, float), 0.0)
    return R @ local


def reachable(target: np.ndarray, stance: Footstep, side: int, params: DcmWalkParams) -> np.ndarray:
    """``target`` [m] clipped to the swing leg's reach from the ``stance`` sole, on its own side of it (never across)."""
    R = _rot2(stance.yaw)
    local = R.T @ (np.asarray(target, float) - stance.xy)
    sign = 1.0 if side == LEFT else -1.0
    reach = params.max_step_length_m  # the largest distance between consecutive footsteps, stance to landing
    local[0] = min(max(local[0], -reach), reach)
    local[1] = sign * min(max(sign * local[1], params.min_foot_spacing_m), params.max_step_width_m)
    return stance.xy + R @ local


def recovery_landing(xi: np.ndarray, zmp: np.ndarray, stance: Footstep, side: int, params: DcmWalkParams, time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Where a step of the foot ``side`` from the ``stance`` sole catches the DCM ``xi`` [m], and the DCM it catches:
    the DCM predicted after ``time_s`` [s] with the ZMP held at ``zmp`` (LIPM, xi_T = zmp + (xi - zmp) e^{omega T}: the
    capture point at touch-down), the landing there, clipped by :func:`reachable` (the reach, never across the stance).

    Returns:
        (landing (2,) [m], xi_T (2,) [m]).
    """
    xi_T = zmp + (np.asarray(xi, float) - zmp) * math.exp(params.omega * time_s)
    return reachable(xi_T, stance, side, params), xi_T
