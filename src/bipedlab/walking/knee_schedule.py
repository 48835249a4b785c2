"""Knee clutch scheduling during walking (sec. 5.4.3).

Both knees in extension mode in double support; a knee goes to flexion mode
when its foot must lift, and back to extension when the foot's force sensor
detects the impact. Until the clutch controller of ``bipedlab.knee`` is used,
the drive is PD-controlled so that the gap stays closed on the mode's side:
the shank hangs on the driven part at ``+gap`` (extension: the load flexes the
knee) or ``-gap`` (flexion: the hanging shank extends it).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from bipedlab.exceptions import ConfigError


class KneeMode(Enum):
    EXTENSION = 1
    FLEXION = -1


@dataclass(frozen=True, kw_only=True)
class KneePdParams:
    """Gains of the knee drive PD.

    Attributes:
        kp: [N m / rad]. kd: [N m s / rad]. gap: half the backlash [rad]; None: the robot's own
            (the upper limit of its ``<knee>_gap`` joint, resolved by the walking controller).
        switch_s: time to move the drive across the gap on a mode change [s] (thesis: 50 ms).
    """

    kp: float = 1500.0
    kd: float = 20.0
    gap: float | None = None
    switch_s: float = 0.05


def drive_target(shank_angle: float, mode: KneeMode, gap: float) -> float:
    """Drive angle [rad] that holds the shank at ``shank_angle`` with the gap closed on the mode's side."""
    return shank_angle - mode.value * gap


class KneeDrivePD:
    """PD of one knee drive with a ramped offset across the gap on mode switches."""

    def __init__(self, params: KneePdParams | None = None) -> None:
        self.params = params or KneePdParams()
        if self.params.gap is None:
            raise ConfigError("KneeDrivePD needs the knee's gap: KneePdParams(gap=...) [rad]", field="gap")
        self.reset()

    def reset(self, mode: KneeMode = KneeMode.EXTENSION) -> None:
        self.mode = mode
        self.offset = -mode.value * self.params.gap
        self._t_last: float | None = None

    def set_mode(self, mode: KneeMode) -> None:
        self.mode = mode

    def step(self, t: float, shank_des: float, q_drive: float, v_drive: float, tau_ff: float = 0.0) -> float:
        """Drive torque [N m] for the desired shank angle [rad]."""
        p = self.params
        dt = 0.0 if self._t_last is None else t - self._t_last
        self._t_last = t
        goal = -self.mode.value * p.gap
        rate = 2 * p.gap / p.switch_s
        self.offset += max(-rate * dt, min(rate * dt, goal - self.offset))
        settled = abs(goal - self.offset) < 1e-9
        return p.kp * (shank_des + self.offset - q_drive) - p.kd * v_drive + (tau_ff if settled else 0.0)
