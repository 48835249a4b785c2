"""CoM trajectory pieces: constant-acceleration transfers (double support) and LIPM arcs (single support)."""

from __future__ import annotations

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

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position [m], velocity [m/s], acceleration [m/s^2] at ``t`` in [0, duration] (clamped)."""
        T = self.duration
        if T <= 0.0:
            return self.p1, self.v1, np.zeros(2)
        s = min(max(t / T, 0.0), 1.0)
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
        p = h00 * self.p0 + h10 * T * self.v0 + h01 * self.p1 + h11 * T * self.v1
        v = (d00 * self.p0 + d10 * T * self.v0 + d01 * self.p1 + d11 * T * self.v1) / T
        a = (a00 * self.p0 + a10 * T * self.v0 + a01 * self.p1 + a11 * T * self.v1) / T**2
        return p, v, a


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

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = min(max(t, 0.0), self.duration)
        p, v = lipm.state(t, self.p0, self.v0, self.p_sf, self.gam)
        return p, v, self.gam**2 * (p - self.p_sf)

    @property
    def end(self) -> tuple[np.ndarray, np.ndarray]:
        p, v, _ = self.at(self.duration)
        return p, v
