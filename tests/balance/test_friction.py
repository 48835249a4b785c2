"""Friction cone and unilateral contact."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab import balance
from bipedlab.exceptions import ConfigError


def test_cone_margin_analytic():
    f = np.array([[3.0, 4.0, 10.0], [3.0, 4.0, 4.0], [0.0, 0.0, -1.0]])
    np.testing.assert_allclose(balance.friction_cone_margin(f, 0.5), [0.0, -3.0, -0.5])
    np.testing.assert_array_equal(balance.in_friction_cone(f, 0.5), [True, False, False])
    np.testing.assert_array_equal(balance.is_unilateral(f), [True, True, False])
    np.testing.assert_allclose(balance.normal_force(f, normal=(0, 0, 2)), [10, 4, -1])


@settings(max_examples=200, deadline=None)
@given(
    mu=st.floats(0.05, 2.0),
    angle=st.floats(0.0, np.pi),
    azimuth=st.floats(0.0, 2 * np.pi),
    size=st.floats(1e-3, 1e3),
    tilt=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
)
def test_in_cone_iff_angle_to_normal_within_atan_mu(mu, angle, azimuth, size, tilt):
    n = np.array([tilt[0], tilt[1], 1.0])
    n /= np.linalg.norm(n)
    t1 = np.cross(n, [1.0, 0.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    f = size * (np.cos(angle) * n + np.sin(angle) * (np.cos(azimuth) * t1 + np.sin(azimuth) * t2))
    if abs(angle - np.arctan(mu)) < 1e-9 or abs(np.cos(angle)) < 1e-9:
        return  # on the cone's surface or tangent to the ground: rounding decides
    assert bool(balance.in_friction_cone(f, mu, normal=n)) == (angle < np.arctan(mu))
    assert bool(balance.is_unilateral(f, normal=n)) == (angle < np.pi / 2)


def test_bad_input():
    for mu in (0.0, -1.0, np.nan):
        with pytest.raises(ConfigError, match=r"`mu` must be a finite number > 0, got"):
            balance.in_friction_cone([0, 0, 1], mu)
    with pytest.raises(ConfigError, match="`force` must be finite"):
        balance.friction_cone_margin([0, np.nan, 1], 0.5)
    with pytest.raises(ConfigError, match="`normal` must be a non-zero vector"):
        balance.is_unilateral([0, 0, 1], normal=(0, 0, 0))
    with pytest.raises(ConfigError, match="`min_normal_force` must be a finite number >= 0"):
        balance.is_unilateral([0, 0, 1], min_normal_force=-1)


def test_non_numeric_input_is_a_config_error_naming_the_field():
    """Strings or None where numbers belong: ConfigError naming the argument, not a bare ValueError/TypeError."""
    cases = [
        (lambda: balance.ground_projection("abc", [0, 0, -9.81]), "`point` must be numbers"),
        (lambda: balance.friction_cone_margin([1, 2, 3], "x"), "`mu` must be a number"),
        (lambda: balance.is_unilateral([1, 2, 3], min_normal_force="a"), "`min_normal_force` must be a number"),
        (lambda: balance.cost_of_transport(None, mass_kg=1, distance_m=1), "`energy_j` must be a number"),
        (lambda: balance.support_polygon([["a", "b"]]), "`points` must be numbers"),
        (lambda: balance.cop_from_point_forces([[0, 0, 0]], [[0, 0, 1]], normal="up"), "`normal` must be numbers"),
        (lambda: balance.classify_motion(np.zeros((1, 2)), np.zeros((1, 2)), balance.support_polygon([[0, 0], [1, 0], [0, 1]]), tol_m="x"), "`tol_m` must be a number"),
    ]
    for call, message in cases:
        with pytest.raises(ConfigError, match=message):
            call()
