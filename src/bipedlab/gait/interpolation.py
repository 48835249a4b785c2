"""Collocation interpolants and the dynamics residual between the nodes.

Trapezoidal: rates and torques are linear, positions quadratic in each
interval; Hermite-Simpson: rates, accelerations and torques are quadratic
through (node, midpoint, node), positions cubic (Kelly 2017, sec. 4 and 5).
The stance-dynamics residual evaluated on these interpolants at points strictly
between the nodes measures how well the transcription satisfies (B.1).
"""

from __future__ import annotations

import numpy as np

from bipedlab.gait.options import Collocation

FINE_POINTS = 4  # evaluation points inside each interval


def _trapezoid(x0, x1, f0, f1, h, tau):
    return x0 + f0 * tau + tau**2 / (2 * h) * (f1 - f0)


def _simpson(x0, f0, fm, f1, h, tau):
    return x0 + f0 * tau + tau**2 / (2 * h) * (-3 * f0 + 4 * fm - f1) + tau**3 / (3 * h**2) * (2 * f0 - 4 * fm + 2 * f1)


def _quadratic(f0, fm, f1, h, tau):
    """Quadratic through (0, f0), (h/2, fm), (h, f1)."""
    r = tau / h
    return f0 * (2 * r - 1) * (r - 1) + fm * 4 * r * (1 - r) + f1 * r * (2 * r - 1)


def interpolate(prob, x: np.ndarray, k, tau, h: float | None = None) -> tuple[np.ndarray, ...]:
    """(s, sd, sdd, u, d/dt s) at ``tau`` [s] into interval(s) ``k`` (int or index array, with ``tau`` of the same shape as a column).

    ``h``: the interval length [s] if the caller has it (else from the step time of ``x``).
    """
    lay = prob.layout
    S, SD, SDD, U = (lay.take(x, n) for n in ("s", "sd", "sdd", "u"))
    if h is None:
        h = prob.step_time(x) / (prob.options.nodes - 1)
    if prob.options.collocation is Collocation.TRAPEZOIDAL:
        s = _trapezoid(S[k], S[k + 1], SD[k], SD[k + 1], h, tau)
        ds = SD[k] + tau / h * (SD[k + 1] - SD[k])
        sd = _trapezoid(SD[k], SD[k + 1], SDD[k], SDD[k + 1], h, tau)
        sdd = SDD[k] + tau / h * (SDD[k + 1] - SDD[k])
        u = U[k] + tau / h * (U[k + 1] - U[k])
        return s, sd, sdd, u, ds
    SDm, SDDm, Um = (lay.take(x, n) for n in ("sd_mid", "sdd_mid", "u_mid"))
    s = _simpson(S[k], SD[k], SDm[k], SD[k + 1], h, tau)
    ds = _quadratic(SD[k], SDm[k], SD[k + 1], h, tau)
    sd = _simpson(SD[k], SDD[k], SDDm[k], SDD[k + 1], h, tau)
    sdd = _quadratic(SDD[k], SDDm[k], SDD[k + 1], h, tau)
    u = _quadratic(U[k], Um[k], U[k + 1], h, tau)
    return s, sd, sdd, u, ds


def fine_grid_residuals(prob, x: np.ndarray) -> tuple[float, float]:
    """(max |dynamics residual| [N m], max |d/dt s - sd| [rad/s]) between the nodes."""
    h = prob.step_time(x) / (prob.options.nodes - 1)
    k = np.repeat(np.arange(prob.options.nodes - 1), FINE_POINTS)
    tau = (h * np.tile(np.arange(1, FINE_POINTS + 1), prob.options.nodes - 1) / (FINE_POINTS + 1))[:, None]
    s, sd, sdd, u, ds = interpolate(prob, x, k, tau, h)
    res = np.array(prob.compiled.point.map(len(k))(s.T, sd.T, sdd.T, u.T, prob.mass_scale)[0])
    return float(np.abs(res).max()), float(np.abs(ds - sd).max())
