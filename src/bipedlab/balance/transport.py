r"""Cost of transport (2.8): energy used / (weight x distance travelled).

* :math:`c_{mt}` (specific mechanical cost): the actuators' mechanical work,
  :math:`\int \sum_j |\tau_j \dot q_j|\,dt` (or only the positive work,
  as Collins et al. 2005 count it for the Cornell biped), over :math:`m g d`.
* :math:`c_{et}` (specific energetic cost): the total (electrical) energy
  consumed, :math:`\int P\,dt`, over :math:`m g d`.

Integrals use the trapezoidal rule over the sample times.
"""

from __future__ import annotations

import enum

import numpy as np
from scipy.integrate import trapezoid

from bipedlab.balance._checks import STANDARD_GRAVITY, as_array, non_negative, positive
from bipedlab.exceptions import ConfigError


class WorkMeasure(enum.Enum):
    """Which mechanical work counts for :math:`c_{mt}`."""

    ABSOLUTE = "absolute"  # sum |tau qd|: braking costs like driving
    POSITIVE = "positive"  # sum max(tau qd, 0): braking is free (Collins et al. 2005)


def cost_of_transport(energy_j: float, *, mass_kg: float, distance_m: float, gravity: float = STANDARD_GRAVITY) -> float:
    """(2.8): ``energy_j`` [J] / (``mass_kg`` [kg] * ``gravity`` [m/s^2] * ``distance_m`` [m])."""
    e = non_negative(energy_j, "energy_j")
    return e / (positive(mass_kg, "mass_kg") * positive(gravity, "gravity") * positive(distance_m, "distance_m"))


def _time(t, n: int) -> np.ndarray:
    t = as_array(t, "t", ndim=(1,))
    if t.shape[0] != n:
        raise ConfigError(f"`t` must have {n} samples, got {t.shape[0]}", field="t")
    if n < 2:
        raise ConfigError(f"`t` must hold at least 2 samples, got {n}", field="t")
    if np.any(np.diff(t) <= 0.0):
        raise ConfigError("`t` must be strictly increasing", field="t")
    return t


def mechanical_work(t, tau, qd, *, measure: WorkMeasure = WorkMeasure.ABSOLUTE) -> float:
    """Actuator work [J] of joint torques ``tau`` [N m] at joint rates ``qd`` [rad/s], both (T, n), times ``t`` [s] (T,)."""
    tau = as_array(tau, "tau", ndim=(1, 2))
    qd = as_array(qd, "qd", ndim=(1, 2))
    if tau.shape != qd.shape:
        raise ConfigError(f"`qd` must have the shape of `tau` {tau.shape}, got {qd.shape}", field="qd")
    if not isinstance(measure, WorkMeasure):
        raise ConfigError(f"`measure` must be a WorkMeasure ({', '.join(m.name for m in WorkMeasure)}), got {measure!r}", field="measure")
    t = _time(t, tau.shape[0])
    p = tau * qd
    p = np.abs(p) if measure is WorkMeasure.ABSOLUTE else np.maximum(p, 0.0)
    power = p.reshape(p.shape[0], -1).sum(axis=1)
    return float(trapezoid(power, t))


def mechanical_cost_of_transport(
    t, tau, qd, *, mass_kg: float, distance_m: float, measure: WorkMeasure = WorkMeasure.ABSOLUTE, gravity: float = STANDARD_GRAVITY
) -> float:
    """:math:`c_{mt}`: :func:`mechanical_work` / (m g d).

    Args:
        t: sample times [s], shape (T,).
        tau: actuator torques [N m], shape (T, n).
        qd: joint rates [rad/s], shape (T, n).
        mass_kg: robot mass [kg].
        distance_m: distance travelled [m].
        measure: which work counts.
        gravity: [m/s^2].
    """
    return cost_of_transport(mechanical_work(t, tau, qd, measure=measure), mass_kg=mass_kg, distance_m=distance_m, gravity=gravity)


def energetic_cost_of_transport(t, power_w, *, mass_kg: float, distance_m: float, gravity: float = STANDARD_GRAVITY) -> float:
    """:math:`c_{et}` from the consumed (electrical) power ``power_w`` [W], shape (T,) or (T, n) (summed), at ``t`` [s].

    Raises:
        ConfigError: negative total power (consumption cannot be negative; pass
            ``np.maximum(P, 0)`` if regeneration is not stored), or bad input.
    """
    p = as_array(power_w, "power_w", ndim=(1, 2))
    total = p.reshape(p.shape[0], -1).sum(axis=1)
    if np.any(total < 0.0):
        raise ConfigError("`power_w` must be consumed power >= 0 at every sample", field="power_w")
    energy = float(trapezoid(total, _time(t, p.shape[0])))
    return cost_of_transport(energy, mass_kg=mass_kg, distance_m=distance_m, gravity=gravity)
