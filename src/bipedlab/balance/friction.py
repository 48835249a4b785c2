r"""Unilateral-contact and friction-cone checks (thesis sec. 2.2.2, "Ground Reaction Forces").

A contact force :math:`F` with normal part :math:`F_n = F \cdot n` and
tangential part :math:`F_t = F - F_n n` keeps the foot on the ground iff
:math:`F_n > 0` (unilateral) and does not slip iff
:math:`\|F_t\| \le \mu F_n` (friction cone).
"""

from __future__ import annotations

import numpy as np

from bipedlab.balance._checks import as_array, non_negative, positive
from bipedlab.exceptions import ConfigError

_Z = (0.0, 0.0, 1.0)


def _split(force, normal) -> tuple[np.ndarray, np.ndarray]:
    f = as_array(force, "force", last=3)
    n = as_array(normal, "normal", last=3, ndim=(1,))
    norm = np.linalg.norm(n)
    if norm < 1e-12:
        raise ConfigError("`normal` must be a non-zero vector", field="normal")
    n = n / norm
    fn = f @ n
    ft = np.linalg.norm(f - fn[..., None] * n, axis=-1)
    return fn, ft


def normal_force(force, *, normal=_Z) -> np.ndarray:
    """Normal component [N] of contact force(s) ``force`` [N], shape (..., 3) -> (...)."""
    return _split(force, normal)[0]


def is_unilateral(force, *, normal=_Z, min_normal_force: float = 0.0) -> np.ndarray:
    """True where the contact pushes: ``F_n > min_normal_force`` [N]; ``force`` [N] (..., 3)."""
    fmin = non_negative(min_normal_force, "min_normal_force")
    return _split(force, normal)[0] > fmin


def friction_cone_margin(force, mu: float, *, normal=_Z) -> np.ndarray:
    """``mu F_n - ||F_t||`` [N]: >= 0 inside the cone, negative when the contact would slip.

    Args:
        force: contact force(s) the ground exerts [N], shape (..., 3).
        mu: friction coefficient, > 0.
        normal: ground normal, shape (3,).
    """
    mu = positive(mu, "mu")
    fn, ft = _split(force, normal)
    return mu * fn - ft


def in_friction_cone(force, mu: float, *, normal=_Z) -> np.ndarray:
    """True where the force is unilateral (``F_n > 0``) and inside the friction cone of ``mu`` (> 0)."""
    mu = positive(mu, "mu")
    fn, ft = _split(force, normal)
    return (fn > 0.0) & (ft <= mu * fn)
