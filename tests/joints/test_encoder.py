"""Quadrature encoder model and the two velocity estimates (sec. 2.4.1)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.joints.encoder import (
    EncoderParams,
    counter16,
    decode_transition,
    encoder_count,
    quadrature_state,
    velocity_difference_quotient,
    velocity_edge_timing,
)

E = EncoderParams(lines=500, gear_ratio=51)


def test_counts_per_rev():
    assert E.counts_per_rev == 102000


def test_quadrature_decoder_counts_both_directions_and_flags_missed_edges():
    pos = 0
    states = [quadrature_state(n) for n in [0, 1, 2, 3, 4, 5, 4, 3, 2]]
    for a, b in zip(states, states[1:]):
        step, err = decode_transition(a, b)
        assert not err
        pos += step
    assert pos == 2
    assert decode_transition(quadrature_state(0), quadrature_state(2)) == (0, True)


def test_counter_wraps_at_16_bit():
    q = np.array([0.0, E.rad_per_count * 65536.5, -E.rad_per_count * 0.5])
    assert list(counter16(q, E)) == [0, 0, 65535]
    assert list(encoder_count(q, E)) == [0, 65536, -1]


def test_difference_quotient_is_wrap_safe():
    prev, now = np.array([65530]), np.array([4])  # +10 counts across the wrap
    v = velocity_difference_quotient(now, prev, 0.004, E)
    assert v[0] == pytest.approx(10 * E.rad_per_count / 0.004)


def test_edge_timing_has_less_quantization_noise_than_difference_quotient():
    rng = np.random.default_rng(0)
    dt, v_true = 0.004, 0.3  # rad/s
    t = np.arange(400) * dt
    q = v_true * t + 0.01
    c = counter16(q, E)
    v_dq = velocity_difference_quotient(c[1:], c[:-1], dt, E)
    ideal = EncoderParams(lines=500, gear_ratio=51, edge_jitter_counts=0.0)
    v_et = velocity_edge_timing(np.full(len(t) - 1, v_true), ideal, rng)
    assert np.max(np.abs(v_dq - v_true)) > 10 * np.max(np.abs(v_et - v_true))  # quantization only: ~2.6 % vs ~0.5 % here
    assert abs(np.mean(v_dq) - v_true) < 0.01
    # the slot-edge jitter is what limits edge timing: its noise grows with it
    noisy = [np.std(velocity_edge_timing(np.full(2000, v_true), EncoderParams(edge_jitter_counts=j), rng)) for j in (0.01, 0.04)]
    assert noisy[1] > 3 * noisy[0]


def test_edge_timing_reads_standstill_and_sign():
    v = velocity_edge_timing(np.array([0.0, -0.5, 1e-6]), E, np.random.default_rng(1))
    assert v[0] == 0.0 and v[1] < 0 and v[2] == 0.0


def test_bad_encoder():
    with pytest.raises(ConfigError, match="encoder lines"):
        EncoderParams(lines=0)
