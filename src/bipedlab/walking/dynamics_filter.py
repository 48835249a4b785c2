r"""A dynamics filter for a LIPM pattern: the multi-body ZMP of a motion and the CoM offset that cancels its error.

The LIPM gives the CoM reference of a ZMP plan; the whole body moving along it (the swing leg, the
trunk) has another ZMP. :func:`multibody_zmp` computes that ZMP from a sampled configuration path
(centroidal momentum rate by finite differences, Pinocchio); a CoM offset :math:`\delta` with
:math:`\delta - \ddot\delta / \omega^2 = -e` moves the LIPM's ZMP by :math:`-e` and so cancels an
error :math:`e`; :func:`cancelling_com_offset` takes its bounded solution, the two-sided convolution
of :func:`bipedlab.walking.swing.swing_compensation` (the thesis walk's swing-leg compensation,
which is this law with :math:`e` approximated by :math:`\kappa a_{swing}`). One pass of
Kajita's dynamics filter (Kajita et al. 2003), run per step by the DCM walk.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from bipedlab.walking.swing import swing_compensation

GRAVITY = np.array([0.0, 0.0, 9.81])


def multibody_zmp(model: pin.Model, data: pin.Data, qs: list[np.ndarray], dt: float, mass: float) -> np.ndarray:
    """ZMP on the floor (z = 0) of the configurations ``qs`` sampled every ``dt`` [s], shape (n, 2) [m].

    The ends repeat their neighbours (the central differences need one sample on each side).
    """
    n = len(qs)
    out = np.zeros((n, 2))
    for i in range(1, n - 1):
        v = pin.difference(model, qs[i - 1], qs[i + 1]) / (2 * dt)
        a = (pin.difference(model, qs[i], qs[i + 1]) - pin.difference(model, qs[i - 1], qs[i])) / dt**2
        pin.computeCentroidalMomentumTimeVariation(model, data, qs[i], v, a)
        c = data.com[0]
        F = data.dhg.linear + mass * GRAVITY  # what the ground must push
        L = data.dhg.angular  # rate of the angular momentum about the CoM
        out[i] = (c[0] - (L[1] + c[2] * F[0]) / F[2], c[1] + (L[0] - c[2] * F[1]) / F[2])
    if n >= 3:
        out[0], out[-1] = out[1], out[-2]
    return out


def cancelling_com_offset(zmp_error: np.ndarray, dt: float, omega: float, *, gain: float = 1.0) -> np.ndarray:
    """The bounded CoM offset [m], (n, 2), whose LIPM ZMP is ``-gain * zmp_error`` (faded in and out over a tenth of the samples)."""
    n = len(zmp_error)
    ramp = max(1, n // 10)
    return np.stack([swing_compensation(zmp_error[:, j], dt, kappa=gain, gam=omega, ramp=ramp) for j in range(2)], axis=1)
