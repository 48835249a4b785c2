"""Measuring a contact switch from sampled rig data (pure functions on arrays).

Definitions (documented in docs/knee.md):

- contact time: first sample after the command where the gap distance q to the
  commanded side is <= ``reach_tol`` (2e-4 rad = 2 encoder counts, the controller's
  default contact tolerance);
- impact velocity: the relative velocity at contact - the largest closing rate -dq/dt at
  the instants the gap closes (q crosses zero, linearly interpolated between log samples)
  within ``window_s`` after the contact time (0 when the tappet never presses in);
- overshoot: the largest gap re-opening q after the contact time within the window
  (the shank thrown off the tappet) - the thesis' "position overshoot" of q;
- penetration: the largest -q (how far the stiff gap end is pressed in);
- shank velocity jump: the largest change of the shank's velocity within 5 ms of
  contact against its value 1 ms before (a hard impact throws the shank).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np



@dataclass(frozen=True)
class SwitchMeasurement:
    """One measured switch [s, rad/s, rad]; nan when contact was never reached."""

    switch_time_s: float
    impact_rel_velocity_rad_s: float
    overshoot_rad: float
    penetration_rad: float
    shank_velocity_jump_rad_s: float


def measure_switch(
    t: np.ndarray,
    q: np.ndarray,
    qdot: np.ndarray,
    shank_vel: np.ndarray | None = None,
    *,
    t_command: float,
    reach_tol: float = 2e-4,
    window_s: float = 0.05,
) -> SwitchMeasurement:
    """Switch metrics from the gap distance ``q`` and its rate (arrays over time ``t``)."""
    after = t >= t_command
    hit = np.nonzero(after & (q <= reach_tol))[0]
    if hit.size == 0:
        return SwitchMeasurement(math.nan, math.nan, math.nan, math.nan, math.nan)
    i = hit[0]
    win = (t >= t[i]) & (t <= t[i] + window_s)
    impact = _closing_rate_at_touch(q, qdot, win)
    return SwitchMeasurement(
        switch_time_s=float(t[i] - t_command),
        impact_rel_velocity_rad_s=impact,
        overshoot_rad=float(max(np.max(q[win]) - reach_tol, 0.0)),
        penetration_rad=float(max(-np.min(q[win]), 0.0)),
        shank_velocity_jump_rad_s=_velocity_jump(t, shank_vel, t[i]) if shank_vel is not None else math.nan,
    )


def _velocity_jump(t: np.ndarray, v: np.ndarray, t_c: float, before_s: float = 0.001, after_s: float = 0.005) -> float:
    """Largest |v - v(t_c - before_s)| in [t_c, t_c + after_s]: how hard the contact throws the shank."""
    k0 = max(int(np.searchsorted(t, t_c - before_s)) - 1, 0)
    win = (t >= t_c) & (t <= t_c + after_s)
    return float(np.max(np.abs(v[win] - v[k0]))) if win.any() else math.nan


def _closing_rate_at_touch(q: np.ndarray, qdot: np.ndarray, window: np.ndarray) -> float:
    """Largest closing rate -dq/dt at the instants the gap closes (q crosses 0, interpolated) inside ``window``; 0 if none."""
    k = np.nonzero(window[1:] & (q[:-1] > 0.0) & (q[1:] <= 0.0))[0] + 1
    if k.size == 0:
        return 0.0
    frac = q[k - 1] / (q[k - 1] - q[k])
    v = qdot[k - 1] + frac * (qdot[k] - qdot[k - 1])
    return float(max(np.max(-v), 0.0))
