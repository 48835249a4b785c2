"""CoM trajectory pieces: constant-acceleration transfers (double support) and LIPM arcs (single support)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab.walking import lipm


@dataclass(frozen=True)
class Hermite:
    """Cubic Hermite curve in (x, y) from ``(p0, v0)`` to ``(p1, v1)`` over ``duration`` [s]."""

    p0: np.ndarray
    v0: np.ndarray
    p1: np.ndarray
    v1: np.ndarray
    duration: float

    def __post_init__(self) -> None:
        # power-basis coefficients of p(s) = c0 + c1 s + c2 s^2 + c3 s^3, s = t / T (evaluated every tick)
        T = self.duration
        p0, p1 = np.asarray(self.p0, float), np.asarray(self.p1, float)
        tv0, tv1 = T * np.asarray(self.v0, float), T * np.asarray(self.v1, float)
        object.__setattr__(self, "_c", np.array([p0, tv0, 3.0 * (p1 - p0) - 2.0 * tv0 - tv1, 2.0 * (p0 - p1) + tv0 + tv1]))

    @property
    def coefficients(self) -> np.ndarray:
        """Power-basis rows c0..c3 [m] of p(s) = c0 + c1 s + c2 s^2 + c3 s^3, s = t / duration, shape (4, 2)."""
        return self._c

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s], acceleration [m/s^2] at ``t`` in [0, duration] (clamped)."""
        T = self.duration
        if T <= 0.0:
            return self.p1, self.v1, np.zeros(2)
        s = min(max(t / T, 0.0), 1.0)
        s2, iT = s * s, 1.0 / T
        basis = np.array([[1.0, s, s2, s2 * s], [0.0, iT, 2.0 * s * iT, 3.0 * s2 * iT], [0.0, 0.0, 2.0 * iT * iT, 6.0 * s * iT * iT]])
        pva = basis @ self._c  # rows: position, velocity, acceleration
        return pva[0], pva[1], pva[2]


def transfer(p0: np.ndarray, v0: np.ndarray, v1: np.ndarray, duration: float) -> Hermite:
    """Constant-acceleration transfer from ``(p0, v0)`` to velocity ``v1`` in ``duration`` [s]."""
    p1 = p0 + 0.5 * (v0 + v1) * duration
    return Hermite(np.asarray(p0, float), np.asarray(v0, float), p1, np.asarray(v1, float), float(duration))


@dataclass(frozen=True)
class LipmArc:
    """Ballistic single-support motion (5.11)-(5.13) over the support foot ``p_sf``."""

    p0: np.ndarray
    v0: np.ndarray
    p_sf: np.ndarray
    gam: float
    duration: float

    def __post_init__(self) -> None:
        p0, v0, p_sf = (np.asarray(x, float) for x in (self.p0, self.v0, self.p_sf))
        object.__setattr__(self, "_c", lipm.constants(p0, v0, p_sf, self.gam))

    @property
    def coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """The constants c1, c2 [m] of (5.11): p(t) = c1 e^(-gam t) + c2 e^(gam t) + p_sf."""
        return self._c

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s], acceleration [m/s^2] at ``t`` in [0, duration] (clamped); (5.11)-(5.12)."""
        t = min(max(t, 0.0), self.duration)
        c1, c2 = self._c
        g = self.gam
        em, ep = math.exp(-g * t), math.exp(g * t)
        p = c1 * em + c2 * ep + self.p_sf
        return p, g * (c2 * ep - c1 * em), g * g * (p - self.p_sf)

    @property
    def end(self) -> tuple[np.ndarray, np.ndarray]:
        p, v, _ = self.at(self.duration)
        return p, v
