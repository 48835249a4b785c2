"""Invariance math (5.1-5.4) and the sampled invariance controller on an exact double integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from bipedlab.exceptions import ConfigError
from bipedlab.knee import KneeController, KneeMode, KneeParams, KneePhase
from bipedlab.knee.invariance import (
    gap_distance,
    gap_distance_rate,
    in_invariance_region,
    minimum_switch_time,
    optimal_trajectory,
    predict_upper_bound,
    switching_curve,
)
from bipedlab.knee.invariance_control import curve_acceleration, landing_acceleration, stopping_distance, stopping_time

A_ACC, A_BRK, MARGIN = 594.0, 1218.0, 0.9


def test_gap_distance_is_zero_at_contact_and_two_gaps_on_the_other_side():
    gap = math.radians(5)
    assert gap_distance(1.0 - gap, 1.0, +1, gap) == pytest.approx(0.0)  # extension contact: drive = shank - gap
    assert gap_distance(1.0 + gap, 1.0, -1, gap) == pytest.approx(0.0)
    assert gap_distance(1.0 + gap, 1.0, +1, gap) == pytest.approx(2 * gap)
    assert gap_distance_rate(-1.0, 0.0, +1) == -1.0  # extension: drive moving negative closes the gap


def test_switching_curve_is_the_braking_parabola():
    v = -3.0
    q = switching_curve(v, A_BRK)
    # braking with a_brake from (q, v) stops exactly at q = 0
    t = -v / A_BRK
    assert q + v * t + 0.5 * A_BRK * t * t == pytest.approx(0.0, abs=1e-12)
    assert in_invariance_region(q, v, A_BRK)
    assert not in_invariance_region(0.99 * q, v, A_BRK)
    assert in_invariance_region(0.0, 0.5, A_BRK)


def test_prediction_matches_the_thesis_difference_form():
    T, q_prev, q_now = 1e-3, 0.1, 0.099
    qdot = (q_now - q_prev) / T
    q1, v1 = predict_upper_bound(q_now, qdot, T, A_ACC)
    assert q1 == pytest.approx(2 * q_now - q_prev - 0.5 * A_ACC * T * T)
    assert v1 == pytest.approx((q_now - q_prev) / T - A_ACC * T)


def _brute_force_time(q0, v0, a_a, a_b, h=1e-6):
    q, v, t = q0, v0, 0.0
    while not (v < 0 and q <= switching_curve(v, a_b)):
        v -= a_a * h
        q += v * h
        t += h
    return t - v / a_b


@pytest.mark.parametrize("q0,v0", [(0.1745, 0.0), (0.1, -2.0), (0.05, 1.5)])
def test_minimum_switch_time_agrees_with_a_brute_force_bang_bang(q0, v0):
    assert minimum_switch_time(q0, v0, A_ACC, A_BRK) == pytest.approx(_brute_force_time(q0, v0, A_ACC, A_BRK), rel=1e-3)


def test_minimum_switch_time_outside_the_region_is_nan_and_the_trajectory_ends_at_the_origin():
    assert math.isnan(minimum_switch_time(0.001, -5.0, A_ACC, A_BRK))
    qs, vs = optimal_trajectory(0.1745, 0.0, A_ACC, A_BRK)
    assert qs[0] == pytest.approx(0.1745) and abs(qs[-1]) < 1e-9 and abs(vs[-1]) < 1e-9


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_nonpositive_accelerations_are_config_errors_naming_them(bad):
    with pytest.raises(ConfigError, match="a_accel"):
        minimum_switch_time(0.1, 0.0, bad, A_BRK)
    with pytest.raises(ConfigError, match="a_brake"):
        minimum_switch_time(0.1, 0.0, A_ACC, bad)


def _brute_force_brake(v, u_s, a_a, a_b, h=1e-7):
    """Integrate the full brake of q with the drive's two regimes: (distance, time) until dq/dt = 0."""
    x, d, t = v + u_s, 0.0, 0.0  # drive rate (side-oriented) and distance covered
    while x < u_s:
        x += (a_b if x < 0.0 else a_a) * h
        d -= (x - u_s) * h
        t += h
    return d, t


@pytest.mark.parametrize("v,u_s", [(-4.0, 0.0), (-4.0, -1.5), (-4.0, 2.0), (-1.0, 2.0), (-4.0, 3.999)])
def test_stopping_distance_and_time_are_the_brake_with_the_drive_reversing(v, u_s):
    d, t = _brute_force_brake(v, u_s, A_ACC, A_BRK)
    assert stopping_distance(v, u_s, A_ACC, A_BRK) == pytest.approx(d, rel=1e-4, abs=1e-9)
    assert stopping_time(v, u_s, A_ACC, A_BRK) == pytest.approx(t, rel=1e-4)


def test_stopping_distance_is_continuous_in_the_shank_speed_and_the_thesis_parabola_at_rest():
    v = -4.0
    assert stopping_distance(v, 0.0, A_ACC, A_BRK) == switching_curve(v, A_BRK)  # (5.3)
    assert stopping_distance(v, 1e-9, A_ACC, A_BRK) == pytest.approx(switching_curve(v, A_BRK))
    assert stopping_distance(v, 4.0 - 1e-9, A_ACC, A_BRK) == pytest.approx(switching_curve(v, A_ACC))
    assert switching_curve(v, A_BRK) < stopping_distance(v, 2.0, A_ACC, A_BRK) < switching_curve(v, A_ACC)


@pytest.mark.parametrize("u_s", [0.0, -1.0, 1.5])
def test_curve_acceleration_puts_the_next_state_on_the_curve(u_s):
    T, q, v = 1e-3, 0.02, -5.0
    u = curve_acceleration(q, v, u_s, T, A_ACC, MARGIN * A_BRK)
    q1, v1 = q + v * T + 0.5 * u * T * T, v + u * T
    assert q1 == pytest.approx(stopping_distance(v1, u_s, A_ACC, MARGIN * A_BRK), rel=1e-9)
    assert curve_acceleration(0.17, 0.0, u_s, T, A_ACC, MARGIN * A_BRK) < -10 * A_ACC  # far inside: accelerate


A_FRIC, TAU_MAX = 25.0, 25.9


def _run_exact(q0, v0, T, sub=50, plant_friction=A_FRIC, t_end=0.5, **overrides):
    """The KneeController on the exact affine drive model (shank at rest): (time, closing rate) at contact.

    The drive follows the model the controller holds: full torque gives a_max,accel when it drives the
    motion and a_max,brake when it opposes it, zero torque the friction deceleration, in each substep
    (``plant_friction`` [rad/s^2]: the plant's, which the controller may not know; it also holds a drive at rest).
    """
    params = KneeParams(a_max_accel_rad_s2=A_ACC, a_max_brake_rad_s2=A_BRK, friction_decel_rad_s2=A_FRIC, torque_limit_nm=TAU_MAX,
                        control_dt_s=T, brake_margin=MARGIN, **overrides)
    ctrl, gap, shank = KneeController(params), params.theta_gap_rad, 1.0
    d, w, t, h = shank - gap + q0, v0, 0.0, T / sub  # extension: q = gap - (shank - drive), dq/dt = drive rate
    f, k = plant_friction, (A_ACC + A_FRIC) / TAU_MAX  # the drive's acceleration per torque on the motoring map
    while t < t_end:
        tau = ctrl.step_values(t, d, w, shank, 0.0, KneeMode.EXTENSION, shank - 0.1)
        if ctrl.phase is KneePhase.CONTACT:
            return t, max(-w, 0.0)
        phi = tau / TAU_MAX
        for i in range(sub):
            if phi * w < 0.0:  # opposing the motion: braking map, friction helping
                a = math.copysign(f + abs(phi) * (A_BRK - A_FRIC), phi)
            elif w != 0.0:
                a = tau * k - math.copysign(f, w)
            else:
                a = math.copysign(max(abs(tau) * k - f, 0.0), phi)
            w_new = w + a * h
            if w != 0.0 and w_new * w < 0.0 and phi * w < 0.0:  # the brake stops the drive within the substep: stop there
                w_new = 0.0
            d += 0.5 * (w + w_new) * h
            w = w_new
            if gap - (shank - d) <= 0.0:
                return t + (i + 1) * h, max(-w, 0.0)
        t += T
    return math.nan, math.nan


@settings(max_examples=60, deadline=None)
@given(q0=st.floats(0.005, 0.175), v0=st.floats(-6.0, 0.0))
def test_sampled_invariance_control_lands_without_impact_within_one_sample_of_the_optimum(q0, v0):
    """1 kHz on the exact model: within one sample of the optimum for the same limits (a_max,accel, the margin's
    brake). The landing ends at a sample instant, so the bound is one sample after the first instant at or after
    the optimum (measured on random starts: <= 1.005 samples over the optimum itself)."""
    if not in_invariance_region(q0, v0, MARGIN * A_BRK):
        return
    T = 1e-3
    t, v_touch = _run_exact(q0, v0, T)
    assert v_touch < 0.01  # contact at rest within the contact tolerance (measured <= 0.006 rad/s)
    t_opt = minimum_switch_time(q0, v0, A_ACC, MARGIN * A_BRK)
    assert minimum_switch_time(q0, v0, A_ACC, A_BRK) - T <= t <= (math.ceil(t_opt / T - 1e-9) + 1) * T + 1e-9


@settings(max_examples=40, deadline=None)
@given(q0=st.floats(0.005, 0.175), v0=st.floats(-6.0, 0.0))
def test_at_250_hz_the_law_is_within_three_samples_and_touches_softly(q0, v0):
    """250 Hz on the exact model is not within one sample: measured (600 random starts) <= 2.7 samples over the
    optimum, touching at <= 0.1 rad/s. Starts less than two 4 ms samples from contact (the optimum itself shorter
    than 2 T; the switch experiment has none) are left out: there it touches at up to 0.43 rad/s."""
    if not in_invariance_region(q0, v0, MARGIN * A_BRK):
        return
    T = 4e-3
    t_opt = minimum_switch_time(q0, v0, A_ACC, MARGIN * A_BRK)
    assume(t_opt >= 2 * T)
    t, v_touch = _run_exact(q0, v0, T)
    assert v_touch < 0.12
    assert t <= t_opt + 3.0 * T + 1e-9


def test_the_landing_error_observer_frees_a_drive_held_short_of_contact():
    """Plant friction 2.5x what the controller assumes (within the observer's 50 rad/s^2 bound) holds the drive
    0.5 mrad short at 250 Hz; the observer's estimate grows while it is held until the drive moves, and contact
    follows. Without it the drive stays put."""
    t_obs, v_obs = _run_exact(5e-4, 0.0, 4e-3, plant_friction=2.5 * A_FRIC, t_end=0.3)
    t_off, _ = _run_exact(5e-4, 0.0, 4e-3, plant_friction=2.5 * A_FRIC, t_end=0.3, accel_observer_gain=0.0)
    assert math.isfinite(t_obs) and t_obs < 0.1 and v_obs < 0.05
    assert math.isnan(t_off)
    # with the model right the observer has nothing to learn: the same landing as without it
    assert _run_exact(5e-4, 0.0, 4e-3) == _run_exact(5e-4, 0.0, 4e-3, accel_observer_gain=0.0)


def test_the_observer_resets_outside_the_landing():
    c = KneeController(KneeParams(control_dt_s=4e-3))
    gap = c.params.theta_gap_rad
    for k in range(3):  # held 0.4 mrad short, at rest: the estimate grows
        c.step_values(0.004 * k, 1.0 - gap + 4e-4, 0.0, 1.0, 0.0, KneeMode.EXTENSION, 0.9)
    assert c._accel_error > 0.0
    c.step_values(0.012, 1.0, 0.0, 1.0, 0.0, KneeMode.FREE, 0.9)  # a free sample
    c.step_values(0.016, 1.0 - gap + 4e-4, 0.0, 1.0, 0.0, KneeMode.EXTENSION, 0.9)
    assert c._accel_error == 0.0


def test_the_landing_is_deadbeat_at_a_sample_instant():
    T, v = 1e-3, -1.5
    q = stopping_distance(v, 0.0, A_ACC, MARGIN * A_BRK)  # on the curve, 1.5 samples from the end
    u1 = landing_acceleration(q, v, 0.0, T, A_ACC, MARGIN * A_BRK)
    q1, v1 = q + v * T + 0.5 * u1 * T * T, v + u1 * T
    u2 = landing_acceleration(q1, v1, 0.0, T, A_ACC, MARGIN * A_BRK)
    assert q1 + v1 * T + 0.5 * u2 * T * T == pytest.approx(0.0, abs=1e-12) and v1 + u2 * T == pytest.approx(0.0, abs=1e-9)


def test_contact_due_within_the_sample_picks_the_softer_of_touching_and_stopping():
    T, v = 1e-3, -0.4
    assert landing_acceleration(0.19e-3, v, 0.0, T, A_ACC, MARGIN * A_BRK) == pytest.approx(v * v / (2 * 0.19e-3))  # near T/2: touch at 0
    assert landing_acceleration(0.01e-3, v, 0.0, T, A_ACC, MARGIN * A_BRK) == pytest.approx(-v / T)  # almost touching: stop with the sample
    assert np.isfinite(landing_acceleration(0.0, v, 0.0, T, A_ACC, MARGIN * A_BRK))
