"""The controller's drive model over one sample: drive_torque is the exact inverse of mean_acceleration."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab.knee.torque_map import drive_torque, full_torque_acceleration, mean_acceleration

KW = dict(torque_limit_nm=25.9, a_accel=594.0, a_brake=1218.0, a_friction=25.1)


@settings(max_examples=300, deadline=None)
@given(accel=st.floats(-1300.0, 1300.0), vel=st.floats(-3.0, 3.0), dt=st.sampled_from([1e-3, 4e-3]))
def test_drive_torque_inverts_the_mean_acceleration_where_the_drive_can_deliver_it(accel, vel, dt):
    tau = drive_torque(accel, vel, dt, **KW)
    assert abs(tau) <= KW["torque_limit_nm"] + 1e-12
    if abs(tau) < KW["torque_limit_nm"] * (1 - 1e-12) and not (vel == 0.0 and abs(accel) < 1e-9):
        assert mean_acceleration(tau, vel, dt, **KW) == pytest.approx(accel, abs=1e-9)
    elif abs(tau) >= KW["torque_limit_nm"] * (1 - 1e-12):  # saturated: the full torque's mean falls short of the request
        assert abs(mean_acceleration(tau, vel, dt, **KW)) <= abs(accel) + 1e-9


def test_a_brake_that_stops_the_drive_mixes_both_regimes():
    dt, vel = 4e-3, 1.0  # full braking stops it after 1/1218 s, then it motors the other way
    full = mean_acceleration(-KW["torque_limit_nm"], vel, dt, **KW)
    assert full == pytest.approx(-(vel + 594.0 * (dt - vel / 1218.0)) / dt)
    assert full == pytest.approx(-full_torque_acceleration(vel, dt, 594.0, 1218.0))
    # a deceleration below friction's alone needs a torque along the motion
    assert drive_torque(-10.0, vel, 1e-3, **KW) > 0.0
    assert mean_acceleration(0.0, vel, 1e-3, **KW) == pytest.approx(-KW["a_friction"])


def test_full_torque_acceleration_regimes():
    assert full_torque_acceleration(-1.0, 1e-3, 594.0, 1218.0) == 594.0  # the torque drives the motion
    assert full_torque_acceleration(5.0, 1e-3, 594.0, 1218.0) == 1218.0  # still braking at the end of the sample
    mixed = full_torque_acceleration(0.6, 1e-3, 594.0, 1218.0)
    assert 594.0 < mixed < 1218.0 and math.isfinite(mixed)
