r"""Analysis of Jacobi Compensation along a trajectory (thesis sec. 4.4-4.5).

Pure functions on Jacobians sampled along :math:`q_t(t)`:

- singular values :math:`\sigma_1 \ge \dots \ge \sigma_m` of :math:`J^\#` (4.11)
  and the condition number :math:`\kappa = \sigma_1 / \sigma_m` (4.13);
- the difference measure :math:`\Delta(t) = \sum |J^\#(t) - J^\#(t - T)|` (4.14);
- for the SR-inverse, its condition number and the error measure
  :math:`\Gamma = \sum |J J^* - I|` (4.28);
- on a closed-loop log, the Lyapunov condition (4.21)
  :math:`(\dot q_t + \dot q_c)^T K_d \dot q_a < \dot q_a^T K_d \dot q_a`
  and its element-wise bound (4.22).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.posture.configuration import Configuration
from bipedlab.posture.inverse import check_damping
from bipedlab.posture.tasks import Task, stack


def inverse_singular_values(jac: np.ndarray, k: float = 0.0) -> np.ndarray:
    """Singular values of J* = J^T (J J^T + k I)^-1, decreasing, shape (m,).

    J = U S V^T gives J* singular values s / (s^2 + k) (1/s for k = 0).
    """
    k = check_damping(k)
    s = np.linalg.svd(np.asarray(jac, dtype=float), compute_uv=False)
    with np.errstate(divide="ignore"):
        sv = s / (s * s + k) if k > 0 else 1.0 / s
    return np.sort(sv)[::-1]


def condition_number(jac: np.ndarray, k: float = 0.0) -> float:
    """κ (4.13) of the (SR-)inverse of ``jac`` (inf at a singularity with k = 0)."""
    sv = inverse_singular_values(jac, k)
    return float(sv[0] / sv[-1]) if np.isfinite(sv[0]) and sv[-1] > 0 else float("inf")


def error_measure(jac: np.ndarray, k: float) -> float:
    """Γ (4.28): the sum of |J J* - I| over all m x m entries."""
    jac = np.asarray(jac, dtype=float)
    a = jac @ jac.T
    jj_star = a @ np.linalg.inv(a + check_damping(k) * np.eye(len(a)))
    return float(np.abs(jj_star - np.eye(len(a))).sum())


def difference_measure(inv_prev: np.ndarray, inv_now: np.ndarray) -> float:
    """Δ (4.14): the sum of |J#(t) - J#(t - T)| over all entries."""
    return float(np.abs(np.asarray(inv_now) - np.asarray(inv_prev)).sum())


@dataclass(frozen=True)
class TrajectoryMeasures:
    """Measures along a sampled trajectory (time along axis 0).

    Attributes:
        sigma_1, sigma_m: largest/smallest singular value of J# [rad/m].
        kappa: condition number of J# (4.13).
        delta: difference measure (4.14) [rad/m] (0 at the first sample).
        kappa_sr, gamma_sr: per k, condition number of J* and Γ (4.28).
    """

    sigma_1: np.ndarray
    sigma_m: np.ndarray
    kappa: np.ndarray
    delta: np.ndarray
    kappa_sr: dict[float, np.ndarray]
    gamma_sr: dict[float, np.ndarray]


def trajectory_jacobians(conf: Configuration, tasks: Sequence[Task], q_joints: np.ndarray) -> np.ndarray:
    """Stacked task Jacobians at each row of ``q_joints`` (T, n) -> (T, m, n)."""
    out = []
    for q in np.atleast_2d(q_joints):
        conf.update_joints(q)
        out.append(stack(conf, tasks)[1])
    return np.array(out)


def trajectory_measures(jacobians: np.ndarray, ks: Sequence[float] = (0.0, 1e-6, 1e-5, 1e-4, 1e-3), *, stride: int = 1) -> TrajectoryMeasures:
    """σ_1, σ_m, κ, Δ of J# and κ, Γ of J* for each k, along (T, m, n) Jacobians.

    ``stride``: the measures at every ``stride``-th sample only; Δ is still the difference of
    consecutive samples (over the Jacobians' own sampling time), taken at those samples.
    """
    jacs = np.asarray(jacobians, dtype=float)
    if jacs.ndim != 3 or jacs.shape[1] > jacs.shape[2]:
        raise ConfigError(f"jacobians must have shape (T, m, n) with m <= n, got {jacs.shape}", field="jacobians")
    if not (isinstance(stride, int) and stride >= 1):
        raise ConfigError(f"stride must be an integer >= 1, got {stride!r}", field="stride")
    invs = np.array([np.linalg.pinv(j) for j in jacs])
    delta = np.concatenate([[0.0], np.abs(np.diff(invs, axis=0)).sum(axis=(1, 2))])[::stride]
    jacs = jacs[::stride]
    svs = np.array([inverse_singular_values(j) for j in jacs])
    kappa_sr, gamma_sr = {}, {}
    for k in ks:
        sv = svs if k == 0 else np.array([inverse_singular_values(j, k) for j in jacs])  # k = 0: J# itself
        kappa_sr[float(k)] = sv[:, 0] / sv[:, -1]
        gamma_sr[float(k)] = np.array([error_measure(j, k) for j in jacs])
    return TrajectoryMeasures(
        sigma_1=svs[:, 0], sigma_m=svs[:, -1], kappa=svs[:, 0] / svs[:, -1], delta=delta, kappa_sr=kappa_sr, gamma_sr=gamma_sr
    )


@dataclass(frozen=True)
class LyapunovCheck:
    """Evaluation of (4.21) and (4.22) on a closed-loop log.

    Attributes:
        lhs, rhs: (q̇_t + q̇_c)^T K_d q̇_a and q̇_a^T K_d q̇_a per sample [N m rad/s].
        holds: lhs < rhs per sample (V̇ < 0, eq. 4.21).
        holds_elementwise: (T, n) bound (4.22) per joint (True where q̇_a = 0 and q̇_c = q̇_t = 0).
    """

    lhs: np.ndarray
    rhs: np.ndarray
    holds: np.ndarray
    holds_elementwise: np.ndarray

    @property
    def fraction_holds(self) -> float:
        return float(np.mean(self.holds))

    @property
    def fraction_elementwise(self) -> float:
        return float(np.mean(np.all(self.holds_elementwise, axis=1)))


def lyapunov_check(qdot_t: np.ndarray, qdot_c: np.ndarray, qdot_a: np.ndarray, kd: np.ndarray | float) -> LyapunovCheck:
    """Evaluate (4.21) and (4.22) on logs of shape (T, n) [rad/s] with diagonal K_d [N m s/rad]."""
    qt, qc, qa = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (qdot_t, qdot_c, qdot_a))
    if not qt.shape == qc.shape == qa.shape:
        raise ConfigError(f"velocity logs must have equal shapes, got {qt.shape}, {qc.shape}, {qa.shape}", field="logs")
    kd = np.broadcast_to(np.asarray(kd, dtype=float), qt.shape[1:])
    lhs = ((qt + qc) * kd * qa).sum(axis=1)
    rhs = (qa * kd * qa).sum(axis=1)
    bound = qa - qt
    elem = np.where(qa > 0, qc < bound, np.where(qa < 0, qc > bound, np.isclose(qc + qt, 0.0)))
    return LyapunovCheck(lhs=lhs, rhs=rhs, holds=lhs < rhs, holds_elementwise=elem)
