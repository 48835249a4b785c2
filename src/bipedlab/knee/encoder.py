"""Joint encoders: quantization (2^16 counts/rev at the joint) and noise."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import ConfigError

COUNTS_PER_REV = 2**16


@dataclass(frozen=True, kw_only=True)
class EncoderParams:
    """An incremental encoder read at the control rate.

    Attributes:
        counts_per_rev: resolution at the joint [counts/rev]; 0 = ideal (no quantization).
        noise_counts: std. dev. of additive Gaussian noise [counts] (before rounding).
        finite_difference: velocity from backward differences of the readings
            (as on the hardware) instead of the true velocity.
    """

    counts_per_rev: int = 0
    noise_counts: float = 0.0
    finite_difference: bool = False

    def __post_init__(self) -> None:
        if self.counts_per_rev < 0:
            raise ConfigError(f"counts_per_rev must be >= 0, got {self.counts_per_rev!r}", field="counts_per_rev")
        if not (math.isfinite(self.noise_counts) and self.noise_counts >= 0):
            raise ConfigError(f"noise_counts must be >= 0, got {self.noise_counts!r}", field="noise_counts")

    @property
    def resolution_rad(self) -> float:
        """One count [rad] (0 when ideal)."""
        return 2.0 * math.pi / self.counts_per_rev if self.counts_per_rev else 0.0


def quantize(angle_rad: float, counts_per_rev: int) -> float:
    """``angle_rad`` rounded to the nearest count (unchanged when counts_per_rev is 0)."""
    if counts_per_rev <= 0:
        return float(angle_rad)
    res = 2.0 * math.pi / counts_per_rev
    return math.floor(angle_rad / res + 0.5) * res


def read_encoder(angle_rad: float, params: EncoderParams, rng: np.random.Generator | None = None) -> float:
    """One reading: noise (in counts) then quantization."""
    if params.noise_counts > 0.0:
        if rng is None:
            raise ConfigError("encoder noise needs an rng (np.random.Generator)", field="rng")
        angle_rad = angle_rad + rng.normal(0.0, params.noise_counts) * (params.resolution_rad or 2 * math.pi / COUNTS_PER_REV)
    return quantize(angle_rad, params.counts_per_rev)
