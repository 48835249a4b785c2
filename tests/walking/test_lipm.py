"""LIPM formulas (5.8)-(5.20) against numerical integration of the pendulum."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from bipedlab.exceptions import ConfigError
from bipedlab.walking import lipm

GAM = lipm.gamma(0.86)


def _integrate(p0, v0, p_sf, t_end, events=None):
    def f(_t, s):
        return [s[1], GAM**2 * (s[0] - p_sf)]

    return solve_ivp(f, (0.0, t_end), [p0, v0], rtol=1e-11, atol=1e-13, dense_output=True, events=events)


def test_gamma_and_bad_height():
    assert lipm.gamma(0.86) == pytest.approx(math.sqrt(9.81 / 0.86))
    with pytest.raises(ConfigError, match="com_height"):
        lipm.gamma(0.0)


def test_rod_force_keeps_height_constant():
    """(5.5)-(5.7) with F from (5.8): p_z stays constant and the horizontal motion is (5.9)-(5.10)."""
    m, pz = 47.0, 0.86

    def f(_t, s):
        p, v = s[:3], s[3:]
        F = lipm.rod_force(m, np.linalg.norm(p), p[2])
        return [*v, *(F * p / np.linalg.norm(p) / m - np.array([0, 0, lipm.G]))]

    sol = solve_ivp(f, (0, 0.8), [-0.03, 0.02, pz, 0.1, -0.05, 0.0], rtol=1e-10, atol=1e-12)
    assert np.allclose(sol.y[2], pz, atol=1e-8)
    px, _ = lipm.state(0.8, -0.03, 0.1, 0.0, GAM)
    py, _ = lipm.state(0.8, 0.02, -0.05, 0.0, GAM)
    assert sol.y[0, -1] == pytest.approx(px, abs=1e-7)
    assert sol.y[1, -1] == pytest.approx(py, abs=1e-7)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.3, 0.3), st.floats(-0.1, 0.1), st.floats(0.05, 1.5))
def test_analytic_solution_matches_integration(p0, v0, p_sf, t):
    """(5.11)-(5.13) equal a numerical integration of (5.9)."""
    sol = _integrate(p0, v0, p_sf, t)
    p, v = lipm.state(t, p0, v0, p_sf, GAM)
    assert p == pytest.approx(sol.y[0, -1], abs=1e-8)
    assert v == pytest.approx(sol.y[1, -1], abs=1e-8)


def test_critical_velocity_reaches_the_foot_line_only_asymptotically():
    """(5.14)-(5.15): at the critical velocity C_4 = 0, the CoM creeps to the foot line; faster crosses it."""
    y0, y_sf = 0.03, 0.05
    vc = lipm.critical_lateral_velocity(y0, y_sf, GAM)
    assert lipm.constants(y0, vc, y_sf, GAM)[1] == pytest.approx(0.0, abs=1e-15)
    sol = _integrate(y0, vc, y_sf, 3.0)
    assert np.all(sol.y[0] < y_sf) and sol.y[0, -1] == pytest.approx(y_sf, abs=1e-4)
    faster = _integrate(y0, 1.02 * vc, y_sf, 3.0)
    assert faster.y[0].max() > y_sf


@pytest.mark.parametrize("k", [0.3, 0.6, 0.85, 0.95])
def test_single_support_duration_matches_integration(k):
    """(5.16) with the lift-off velocity (5.17) equals the return time found by integration."""
    y0, y_sf = 0.03, 0.05
    vy = lipm.liftoff_lateral_velocity(y0, y_sf, GAM, k)
    assert vy == pytest.approx(k * GAM * (y_sf - y0))
    t_f = lipm.single_support_duration(y0, vy, y_sf, y0, GAM)

    def back(_t, s):
        return s[0] - y0

    back.direction = -1
    sol = _integrate(y0, vy, y_sf, 20.0, events=[back])
    t_events = sol.t_events[0][sol.t_events[0] > 1e-6]
    assert t_f == pytest.approx(t_events[0], rel=1e-7)


def test_single_support_duration_rejects_supercritical_and_k():
    with pytest.raises(ConfigError, match="critical"):
        lipm.single_support_duration(0.03, 1.1 * lipm.critical_lateral_velocity(0.03, 0.05, GAM), 0.05, 0.03, GAM)
    for k in (0.0, 1.0, -0.2, 1.5):
        with pytest.raises(ConfigError, match=r"`k` must be in the open range \(0, 1\)"):
            lipm.liftoff_lateral_velocity(0.03, 0.05, GAM, k)


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.05, 0.05), st.floats(0.0, 0.2), st.floats(0.1, 0.4), st.floats(0.3, 0.95))
def test_landing_position_satisfies_tangency(px, vx, next_x, k):
    """(5.20): integrating SSP^{k+1} over the returned foot gives a touch-down tangent (5.18) to p_SF^{k+2}."""
    y_line, y_sf, y_next = -0.03, -0.05, 0.05
    vy = lipm.liftoff_lateral_velocity(y_line, y_sf, GAM, k)
    t_f = lipm.single_support_duration(y_line, vy, y_sf, y_line, GAM)
    x_sf = lipm.landing_position_x(p_minus_x=px, v_minus_x=vx, v_plus_y=-vy, p_plus_y=y_line, p_sf_next_x=next_x, p_sf_next_y=y_next, t_f=t_f, gam=GAM)
    sx = _integrate(px, vx, x_sf, t_f)
    sy = _integrate(y_line, vy, y_sf, t_f)
    p_plus, v_plus = (sx.y[0, -1], sy.y[0, -1]), (sx.y[1, -1], sy.y[1, -1])
    assert v_plus[1] == pytest.approx(-vy, rel=1e-6)
    assert lipm.tangency_residual(p_plus, v_plus, (next_x, y_next)) == pytest.approx(0.0, abs=1e-8)
