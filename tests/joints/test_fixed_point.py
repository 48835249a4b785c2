"""Fixed-point formats of the board and the Python mirror of its PD."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bipedlab.exceptions import ConfigError
from bipedlab.joints.fixed_point import (
    RAD_PER_COUNT,
    angle16_to_rad,
    angle_scale_q32,
    count_to_angle16,
    current_limit,
    kd_to_fixed,
    kp_to_fixed,
    pd_duty,
    rad_to_angle16,
    wrap16,
)


@given(st.floats(-math.pi, math.pi - 1e-4))
def test_angle16_round_trip_within_half_a_count(q):
    assert abs(angle16_to_rad(rad_to_angle16(q)) - q) <= RAD_PER_COUNT / 2 + 1e-12


def test_wrap16():
    assert wrap16(32768) == -32768 and wrap16(-32769) == 32767 and wrap16(65536 + 5) == 5


def test_gain_conversions():
    assert kp_to_fixed(1.0) == round(math.pi * 256)  # 1 PWM/rad
    assert kd_to_fixed(0.01, 0.004) == round(0.01 * math.pi / 0.004 * 16)
    assert kp_to_fixed(0.0) == 0


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: kp_to_fixed(100.0, name="l_knee.kp"), r"gain l_knee.kp = 100 1/rad does not fit .*max 81.\d+ 1/rad"),
        (lambda: kd_to_fixed(6.0, 0.004, name="l_knee.kd"), r"gain l_knee.kd = 6 s/rad does not fit .*max 5.2\d* s/rad"),
        (lambda: kp_to_fixed(-1.0, name="x"), r"gain x = -1.0 must be finite and >= 0"),
        (lambda: kp_to_fixed(float("nan"), name="x"), r"gain x = nan must be finite"),
    ],
)
def test_gains_the_format_cannot_hold_are_rejected(call, match):
    with pytest.raises(ConfigError, match=match):
        call()


def test_pd_mirror_matches_the_c_test_vectors():
    # the same vectors as firmware/tests/test_firmware.c
    assert pd_duty(256, 0, 100, 0) == 100
    assert pd_duty(128, 0, -3, 0) == -2
    assert pd_duty(0, 16, 0, -7) == -7
    assert pd_duty(65535, 65535, -32768, -70000) == -32767
    assert current_limit(10000, 6000, 3000) == (5000, True)
    assert current_limit(-10000, 6000, 3000) == (-10000, False)
    assert count_to_angle16(25500, angle_scale_q32(102000)) == 16384
