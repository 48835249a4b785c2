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
