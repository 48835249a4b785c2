r"""Generalized inverses of task Jacobians (thesis eqs. 4.3, 4.27; Nakamura 1986).

- :func:`pseudo_inverse`: Moore-Penrose :math:`J^\# = J^T (J J^T)^{-1}` (4.3).
- :func:`sr_inverse`: singularity-robust :math:`J^* = J^T (J J^T + k I)^{-1}` (4.27).
- :func:`nakamura_damping`: the adapted weight of Nakamura and Hanafusa,
  :math:`k = k_0 (1 - w / w_0)^2` for :math:`w < w_0`, else 0, with the
  manipulability :math:`w = \sqrt{\det J J^T}`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import ConfigError


class InverseKind(enum.Enum):
    """Which inverse maps task velocities to joint velocities (4.4)."""

    PSEUDO = "pseudo"
    SR = "sr"


@dataclass(frozen=True, kw_only=True)
class NakamuraDamping:
    """Adaptive SR weight k(w) (Nakamura & Hanafusa 1986, cited in thesis sec. 4.5).

    Attributes:
        k0: weight at a singularity (w = 0) [(m/rad)^2].
        w0: manipulability below which damping starts [(m/rad)^m].
    """

    k0: float = 1e-3
    w0: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("k0", "w0"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name == "w0" and v == 0):
                raise ConfigError(f"NakamuraDamping.{name} must be finite and {'> 0' if name == 'w0' else '>= 0'}, got {v}", field=name)

    def __call__(self, jac: np.ndarray) -> float:
        return nakamura_damping(jac, k0=self.k0, w0=self.w0)


def _check_jac(jac: np.ndarray) -> np.ndarray:
    jac = np.asarray(jac, dtype=float)
    if jac.ndim != 2 or jac.shape[0] > jac.shape[1]:
        raise ConfigError(f"a task Jacobian must be m x n with m <= n, got shape {jac.shape}", field="jacobian")
    return jac


def check_damping(k: float) -> float:
    """Validate an SR weight k >= 0 (finite)."""
    if not isinstance(k, (int, float, np.floating)) or not math.isfinite(k) or k < 0:
        raise ConfigError(f"the SR-inverse weight k must be finite and >= 0, got {k!r}", field="k")
    return float(k)


def sr_inverse(jac: np.ndarray, k: float) -> np.ndarray:
    """Singularity-robust inverse (4.27) J^T (J J^T + k I)^-1, shape (n, m).

    Args:
        jac: task Jacobian, shape (m, n), m <= n.
        k: weight of the joint velocity [(m/rad)^2], >= 0; k = 0 gives (4.3).

    Raises:
        ConfigError: bad shape or k.
        numpy.linalg.LinAlgError: k = 0 and J J^T exactly singular.
    """
    jac = _check_jac(jac)
    k = check_damping(k)
    a = jac @ jac.T
    a[np.diag_indices_from(a)] += k
    return np.linalg.solve(a, jac).T


def pseudo_inverse(jac: np.ndarray) -> np.ndarray:
    """Moore-Penrose pseudoinverse (4.3) J^T (J J^T)^-1 of a full-rank J, shape (n, m)."""
    return sr_inverse(jac, 0.0)


def manipulability(jac: np.ndarray) -> float:
    """Yoshikawa's manipulability w = sqrt(det(J J^T))."""
    jac = _check_jac(jac)
    return float(np.sqrt(max(np.linalg.det(jac @ jac.T), 0.0)))


def nakamura_damping(jac: np.ndarray, *, k0: float, w0: float) -> float:
    """Adapted SR weight k = k0 (1 - w/w0)^2 if w < w0 else 0."""
    w = manipulability(jac)
    return 0.0 if w >= w0 else float(k0 * (1.0 - w / w0) ** 2)
