r"""Joint torques that hold a motion with the contact wrenches shared by the feet.

Given the generalized forces :math:`\tau = \mathrm{RNEA}(q, \dot q, \ddot q)` of a floating robot,
the contact wrenches :math:`\lambda` (6 per foot, at the soles, world-aligned) must supply the
base rows, :math:`J_b^T \lambda = \tau_b`; of those, the one with the least
:math:`\sum_i \lambda_i^2 / w_i` (feet weights ``w``: a foot's share of the load) is

.. math:: \lambda = W A^T (A W A^T)^{-1} \tau_b, \quad A = J_b^T,

and the joints supply the rest, :math:`\tau_j - J_j^T \lambda`. Both walking controllers feed this
forward: the thesis's (gravity only, weights by the ZMP between the feet) and the DCM walk's
(the reference motion and the CoM acceleration of its desired ZMP).
"""

from __future__ import annotations

import numpy as np

from bipedlab.walking.ik import spd_solve

MIN_SHARE = 1e-4  # weight of an unloaded foot (keeps A W A^T regular)


def foot_weights(left_share: float, n_feet_rows: int = 6) -> np.ndarray:
    """Weights of the left and right foot rows for the left foot's load share in [0, 1]."""
    w = np.empty(2 * n_feet_rows)
    w[:n_feet_rows], w[n_feet_rows:] = max(left_share, MIN_SHARE), max(1.0 - left_share, MIN_SHARE)
    return w


def contact_torques(tau: np.ndarray, feet_jacobian: np.ndarray, weights: np.ndarray, joints) -> np.ndarray:
    """Joint torques [N m] of ``joints`` (velocity indices) with the feet carrying the base rows of ``tau``.

    Args:
        tau: generalized forces of the motion, shape (nv,), base first (free flyer).
        feet_jacobian: the feet's frame Jacobians stacked, shape (6 * feet, nv), LOCAL_WORLD_ALIGNED.
        weights: per row of ``feet_jacobian``, the foot's share of the load (> 0).
        joints: velocity indices (slice or array) of the joints whose torques are returned.
    """
    A = feet_jacobian[:, :6].T
    lam = weights * (A.T @ spd_solve((A * weights) @ A.T, tau[:6]))
    return tau[joints] - feet_jacobian[:, joints].T @ lam
