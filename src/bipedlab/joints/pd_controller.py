r"""Independent joint PD control, eq. (4.6): :math:`\tau = K_P (q_d - q) + K_D (\dot q_d - \dot q)`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import ConfigError


@dataclass(frozen=True)
class JointState:
    """Measured joint positions [rad] and velocities [rad/s] (read-only arrays)."""

    q: np.ndarray
    v: np.ndarray


@dataclass(frozen=True)
class JointReference:
    """Desired positions [rad], velocities [rad/s] and accelerations [rad/s^2]."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray | None = None


class JointPD:
    """Diagonal PD position control of n joints.

    Args:
        kp: proportional gains [N m/rad], shape (n,), each > 0.
        kd: derivative gains [N m s/rad], shape (n,), each >= 0.
        effort_limit: symmetric torque limit [N m], shape (n,) or scalar.
    """

    def __init__(self, kp: np.ndarray, kd: np.ndarray, effort_limit: np.ndarray | float = np.inf) -> None:
        self.kp = _gains(kp, "kp", strict=True)
        self.kd = _gains(kd, "kd", strict=False)
        if self.kp.shape != self.kd.shape:
            raise ConfigError(f"kp has shape {self.kp.shape} but kd {self.kd.shape}", field="kd")
        self.effort_limit = np.broadcast_to(np.asarray(effort_limit, dtype=float), self.kp.shape).copy()
        self.reference: JointReference | None = None

    def reset(self, reference: JointReference | None = None) -> None:
        self.reference = reference

    def set_reference(self, reference: JointReference) -> None:
        self.reference = reference

    def step(self, t: float, sensors: JointState) -> np.ndarray:
        """Joint torques [N m] for the measured state (t [s] unused: the law is static)."""
        if self.reference is None:
            raise ConfigError("JointPD.step before a reference was set", field="reference")
        tau = self.kp * (self.reference.q - sensors.q) + self.kd * (self.reference.v - sensors.v)
        return np.clip(tau, -self.effort_limit, self.effort_limit)


def _gains(x: np.ndarray, name: str, *, strict: bool) -> np.ndarray:
    a = np.atleast_1d(np.asarray(x, dtype=float)).copy()
    bad = ~np.isfinite(a) | ((a <= 0) if strict else (a < 0))
    if bad.any():
        raise ConfigError(f"{name} must be finite and {'> 0' if strict else '>= 0'}; got {float(a[bad][0])!r}", field=name)
    a.setflags(write=False)
    return a
