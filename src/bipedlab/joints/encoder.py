r"""Incremental (quadrature) encoder model and the two velocity estimates of sec. 2.4.1.

The encoder sits on the motor shaft before the gear: ``lines`` slots per motor
turn, two channels A/B a quarter slot apart, decoded 4x (every edge counts),
so a joint turn is ``4 lines N`` counts. The decoder register is 16 bit and
wraps (the firmware unwraps it). Velocity:

* difference quotient: :math:`\hat\omega = \Delta n \, \frac{2\pi}{c}\,/\,T`
  (quantization :math:`2\pi / (c T)`, i.e. one count per period);
* edge timing: the time between the last two edges, counted by a timer of
  ``timer_hz``: :math:`\hat\omega = \frac{2\pi}{c}\,/\,\Delta t` -- less
  quantization noise at speed, but needs the extra timer electronics (thesis:
  "yields less quantization noise than differentiating the position signal").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab.exceptions import ConfigError

# Gray sequence of (A, B) over one slot: 00 -> 10 -> 11 -> 01 -> 00 (forward).
_STATES = ((0, 0), (1, 0), (1, 1), (0, 1))


def quadrature_state(count: int) -> tuple[int, int]:
    """(A, B) channel levels at edge count ``count``."""
    return _STATES[count % 4]


def decode_transition(prev: tuple[int, int], new: tuple[int, int]) -> tuple[int, bool]:
    """One step of the 4x quadrature decoder.

    Returns:
        (step, error): step +1/-1/0; error True when both channels changed at
        once (an edge was missed: the decoder was too slow).
    """
    a, b = _STATES.index(prev), _STATES.index(new)
    d = (b - a) % 4
    if d == 0:
        return 0, False
    if d == 1:
        return 1, False
    if d == 3:
        return -1, False
    return 0, True


@dataclass(frozen=True, kw_only=True)
class EncoderParams:
    """Attributes:
    lines: slots per motor turn.
    gear_ratio: motor turns per joint turn.
    timer_hz: edge-timing timer frequency [Hz].
    edge_jitter_counts: std of the slot edge positions [counts] (disk
        manufacturing error), the edge-timing noise source.
    """

    lines: int = 500
    gear_ratio: float = 51.0
    timer_hz: float = 1.0e6
    edge_jitter_counts: float = 0.02

    def __post_init__(self) -> None:
        if self.lines <= 0 or not self.gear_ratio > 0 or not self.timer_hz > 0 or self.edge_jitter_counts < 0:
            raise ConfigError("encoder lines, gear_ratio, timer_hz must be > 0 and edge_jitter_counts >= 0", field="lines")

    @property
    def counts_per_rev(self) -> int:
        """Counts per joint revolution (4x decoding through the gear)."""
        return round(4 * self.lines * self.gear_ratio)

    @property
    def rad_per_count(self) -> float:
        return 2.0 * math.pi / self.counts_per_rev


def encoder_count(q_rad: np.ndarray, params: EncoderParams) -> np.ndarray:
    """Absolute edge count of joint angle(s) ``q_rad`` (0 at q = 0)."""
    return np.floor(np.asarray(q_rad, dtype=float) / params.rad_per_count).astype(np.int64)


def counter16(q_rad: np.ndarray, params: EncoderParams) -> np.ndarray:
    """The decoder's 16-bit register value at ``q_rad`` (wraps every 65536 counts)."""
    return (encoder_count(q_rad, params) & 0xFFFF).astype(np.int64)


def velocity_difference_quotient(counter_now: np.ndarray, counter_prev: np.ndarray, dt: float, params: EncoderParams) -> np.ndarray:
    """Velocity [rad/s] from two 16-bit counter readings ``dt`` [s] apart (wrap-safe)."""
    d = ((np.asarray(counter_now) - np.asarray(counter_prev) + 0x8000) & 0xFFFF) - 0x8000
    return d * params.rad_per_count / dt


def velocity_edge_timing(
    velocity_rad_s: np.ndarray, params: EncoderParams, rng: np.random.Generator, *, timeout_s: float = 0.004
) -> np.ndarray:
    """Velocity [rad/s] estimated from the timed interval between the last two edges.

    The interval is the true one perturbed by the edge-position jitter of the
    two edges, then quantized to whole timer ticks; no edge within
    ``timeout_s`` reads as standstill.
    """
    w = np.asarray(velocity_rad_s, dtype=float)
    speed = np.abs(w)
    with np.errstate(divide="ignore"):
        period = params.rad_per_count / speed
    jitter = 1.0 + params.edge_jitter_counts * (rng.standard_normal(w.shape) - rng.standard_normal(w.shape))
    ticks = np.floor(period * np.maximum(jitter, 1e-3) * params.timer_hz)
    valid = np.isfinite(period) & (period < timeout_s) & (ticks >= 1)
    est = np.zeros_like(w)
    est[valid] = np.sign(w[valid]) * params.rad_per_count * params.timer_hz / ticks[valid]
    return est
