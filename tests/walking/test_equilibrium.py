"""CoP from the F/T sensor, ZMP (5.21), landing correction (5.22), support margin."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab.walking.equilibrium import foot_cop, landing_correction, support_margin, zmp, zmp_error


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.05, 0.05), st.floats(20, 500))
def test_cop_of_a_point_force(px, py, fz):
    """A ground force fz at (px, py) of the sole: the sensor reads the opposite wrench."""
    ground_f = np.array([0.0, 0.0, fz])
    ground_m = np.cross([px, py, 0.0], ground_f)
    cop, n = foot_cop(-ground_f, -ground_m)
    assert n == pytest.approx(fz)
    assert np.allclose(cop, [px, py], atol=1e-12)


def test_zmp_weights_the_feet_and_errors():
    z = zmp([np.array([0.01, 0.0]), np.array([0.0, 0.0])], [300.0, 100.0], [np.array([0.0, 0.05]), np.array([0.1, -0.05])])
    assert np.allclose(z, [(300 * 0.01 + 100 * 0.1) / 400, (300 * 0.05 - 100 * 0.05) / 400])
    assert np.all(np.isnan(zmp([np.zeros(2)], [0.0], [np.zeros(2)])))
    assert np.allclose(zmp_error([0.12, 0.05], [0.1, 0.05]), [0.02, 0.0])


def test_landing_correction():
    assert landing_correction(0.3, 0.02) == pytest.approx(0.32)
    assert landing_correction(0.3, 0.2, limit=0.04) == pytest.approx(0.34)
    assert landing_correction(0.3, -0.02, gain=0.5) == pytest.approx(0.29)


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_support_margin_sign_is_inside(x, y):
    half = (0.11, 0.06)
    inside = abs(x) <= half[0] and abs(y) <= half[1]
    assert (support_margin(np.array([x, y]), np.zeros(2), half) >= 0) == inside


def test_zmp_propagates_a_nan_force():
    """A NaN sensor force makes the ZMP NaN (never silently the other foot's CoP)."""
    z = zmp([np.zeros(2), np.zeros(2)], [float("nan"), 100.0], [np.array([0.0, 0.05]), np.array([0.1, -0.05])])
    assert np.all(np.isnan(z))
    assert np.allclose(zmp([np.zeros(2), np.zeros(2)], [-5.0, 100.0], [np.zeros(2), np.array([0.1, -0.05])]), [0.1, -0.05])


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2))
def test_one_sole_polygon_equals_its_hull(x, y, yaw, tilt):
    """The walk loop's one-foot margin (sole corners in order, no hull) equals the margin of bipedlab.balance's hull."""
    from bipedlab.balance import SupportPolygon, signed_distance, support_polygon
    from bipedlab.sim.walk_loop import _CORNERS

    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]])
    corners = (np.array([0.05, -0.02, 0.0]) + (_CORNERS * (0.11, 0.06, 0.0)) @ R.T)[:, :2]
    fast = signed_distance(SupportPolygon(vertices=corners), np.array([x, y]))
    hull = signed_distance(support_polygon(corners), np.array([x, y]))
    assert fast == pytest.approx(hull, abs=1e-12)
