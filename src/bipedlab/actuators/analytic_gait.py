r"""A cheap closed-form walking step of the sagittal 5-link model (for sweeps and tests).

Not an optimized gait: a coarse, physically motivated stand-in that evaluates in
microseconds, so sweeps and the interruption/resume machinery can be exercised
and benchmarked without IPOPT. Use the optimizer (:mod:`bipedlab.gait`) for
design decisions.

Geometry and mass shares are those of Table 3.1 (torso 61.3 %, each thigh and
shank 9.7 % of the total mass; thigh 0.14 m, shank 0.15 m). The step has length
``step_length_m`` and lasts :math:`T = s / v`. With :math:`\sigma = t/T`,
:math:`\theta_0 = \arcsin(s / 2L)`:

- support leg vaults at constant rate: :math:`\theta = \theta_0(2\sigma - 1)`, knee
  :math:`\kappa_s = 0.15 + 0.1 \sin \pi\sigma`;
- swing hip :math:`\varphi = \theta_0 \cos \pi\sigma`, swing knee :math:`\kappa_w = 0.7 \sin^2 \pi\sigma`;
- torques: swing shank and swing leg as pendulums (inertia about the joint times
  angular acceleration plus gravity moment), the support hip balances the torso
  against the swing-hip reaction, the support knee carries the body weight
  :math:`(m - m_{shank})(g + \ddot z)\, l_t \sin\kappa_s` with the vaulting CoM's
  :math:`\ddot z = -L\cos\theta\,\dot\theta^2`.

Joint speeds scale with v and accelerations with v^2, torques with the mass; an
imposed motor line is ignored (the source is not responsive to lines) but added link
masses are added to the total.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from bipedlab.actuators.trajectory import Trajectory
from bipedlab.exceptions import ConfigError
from bipedlab.units import GRAVITY_M_S2

G = GRAVITY_M_S2
THIGH_M, SHANK_M = 0.14, 0.15
SHARE_TORSO, SHARE_LEG_LINK = 7.355 / 12.0, 1.161 / 12.0
TORSO_COM_M = 0.385 / 2
JOINTS = ("l_hip_pitch", "l_knee", "r_hip_pitch", "r_knee")


@dataclass(frozen=True, kw_only=True)
class AnalyticGait:
    """Closed-form step of a planar 5-link biped (see the module docstring).

    Attributes:
        mass_kg: total robot mass without added drive masses [kg], > 0.
        speed_m_s: forward speed [m/s], > 0.
        step_length_m: step length [m], in (0, 2 L).
        nodes: samples over the step (>= 5).
    """

    mass_kg: float
    speed_m_s: float
    step_length_m: float = 0.24
    nodes: int = 61
    responsive: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        for name in ("mass_kg", "speed_m_s", "step_length_m"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"analytic gait: {name} must be > 0, got {v!r}", field=name)
        if self.step_length_m >= 2 * (THIGH_M + SHANK_M):
            raise ConfigError(f"analytic gait: step_length_m must be < {2 * (THIGH_M + SHANK_M):.2f} m", field="step_length_m")
        if self.nodes < 5:
            raise ConfigError("analytic gait: nodes must be >= 5", field="nodes")

    def trajectory(self, *, motor_lines: Mapping[str, tuple[float, float]] = {}, link_mass_add_kg: Mapping[str, float] = {}, warm=None):
        m = self.mass_kg + float(sum(link_mass_add_kg.values()))
        return step(m, self.speed_m_s, self.step_length_m, self.nodes), None


def step(mass_kg: float, speed_m_s: float, step_length_m: float, nodes: int) -> Trajectory:
    """The closed-form step (left leg in support), joints ``l_hip_pitch, l_knee, r_hip_pitch, r_knee``."""
    leg = THIGH_M + SHANK_M
    T = step_length_m / speed_m_s
    t = np.linspace(0.0, T, nodes)
    s, w = t / T, np.pi / T
    th0 = np.arcsin(step_length_m / (2 * leg))
    theta, theta_d = th0 * (2 * s - 1), np.full_like(t, 2 * th0 / T)
    ks, ks_d = 0.15 + 0.1 * np.sin(np.pi * s), 0.1 * w * np.cos(np.pi * s)
    phi, phi_d, phi_dd = th0 * np.cos(np.pi * s), -th0 * w * np.sin(np.pi * s), -th0 * w**2 * np.cos(np.pi * s)
    kw, kw_d, kw_dd = 0.7 * np.sin(np.pi * s) ** 2, 0.7 * w * np.sin(2 * np.pi * s), 1.4 * w**2 * np.cos(2 * np.pi * s)
    m_t = m_s = SHARE_LEG_LINK * mass_kg
    m_torso = SHARE_TORSO * mass_kg
    alpha = phi + kw
    tau_wk = m_s * SHANK_M**2 / 3 * (phi_dd + kw_dd) + m_s * G * SHANK_M / 2 * np.sin(alpha)
    inertia_leg = m_t * THIGH_M**2 / 3 + m_s * (THIGH_M**2 + SHANK_M**2 / 3 + THIGH_M * SHANK_M * np.cos(kw))
    tau_wh = inertia_leg * phi_dd + (m_t / 2 + m_s) * G * THIGH_M * np.sin(phi) + m_s * G * SHANK_M / 2 * np.sin(alpha)
    pitch, pitch_dd = 0.05 * np.sin(2 * np.pi * s), -0.05 * (2 * w) ** 2 * np.sin(2 * np.pi * s)
    tau_sh = -tau_wh + m_torso * TORSO_COM_M**2 / 3 * pitch_dd + m_torso * G * TORSO_COM_M * np.sin(pitch)
    z_dd = -leg * np.cos(theta) * theta_d**2
    tau_sk = (mass_kg - m_s) * (G + z_dd) * THIGH_M * np.sin(ks)
    qd = np.stack([theta_d, ks_d, phi_d, kw_d], axis=1)
    u = np.stack([tau_sh, tau_sk, tau_wh, tau_wk], axis=1)
    return Trajectory(t, qd, u, JOINTS)
