"""Where an adjusted footstep may go: within the leg's reach, on its own side of the stance sole, beyond the ankle's share;
where a recovery step catches the DCM."""

from __future__ import annotations

import copy
import math

import numpy as np

from bipedlab.walking.dcm import DcmPlan
from bipedlab.walking.dcm_params import DcmWalkParams
from bipedlab.walking.footsteps import LEFT, Footstep, StepPlan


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



def landing_share(plan: StepPlan, k: int, omega: float) -> np.ndarray:
    """The share (2,) [-] per axis of a shift of step ``k``'s landing (every later step moved with it, as the step
    adjustment moves them) that the plan's rest point follows: the DCM where the plan ends, at rest over its last ZMP.
    1 for every step but the closing one, whose stance sole stays: a half there (the rest point is the middle of the
    two soles). The plan is affine in the footsteps: the share is that of a shift by 1 m."""
    moved = copy.copy(plan)
    moved.steps = [s if i < k else Footstep(s.side, s.x + 1.0, s.y + 1.0, s.yaw) for i, s in enumerate(plan.steps)]
    a, b = DcmPlan(moved.zmp_segments(), omega), DcmPlan(plan.zmp_segments(), omega)
    return a.dcm(a.t_end)[0] - b.dcm(b.t_end)[0]
