"""The zero-moment point of a wrench and the CoP (2.7)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab import balance
from bipedlab.exceptions import ConfigError

vec = st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10))


@settings(max_examples=200, deadline=None)
@given(f=vec, m=vec, r=vec, h=st.floats(-1, 1))
def test_zero_moment_point_has_no_horizontal_moment(f, m, r, h):
    f = np.array([f[0], f[1], abs(f[2]) + 1.0])
    p = balance.zero_moment_point(f, m, r, plane_height=h)
    assert p[2] == h
    m_p = balance.shift_moment(f, m, r, p)
    np.testing.assert_allclose(m_p[:2], 0.0, atol=1e-9 * (1 + np.abs(m).max() + np.abs(f).max() * (1 + np.abs(r).max())))


def test_vectorized_over_time():
    f = np.array([[0.0, 0.0, 10.0], [1.0, 0.0, 10.0]])
    p = balance.zero_moment_point(f, np.zeros((2, 3)), [[0.2, 0.1, 1.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(p, [[0.2, 0.1, 0.0], [-0.1, 0.0, 0.0]])


def test_cop_is_the_normal_force_weighted_mean():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    forces = np.array([[0.1, 0.0, 1.0], [0.0, 0.3, 2.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(balance.cop_from_point_forces(pts, forces), [0.5, 0.5, 0.0])
    # the same forces as wrenches without moments give the same point (all on the ground plane)
    np.testing.assert_allclose(balance.cop_from_wrenches(pts, forces, np.zeros_like(forces)), [0.5, 0.5, 0.0], atol=1e-15)


def test_cop_of_two_feet_from_their_wrenches():
    """Two F/T readings: each foot's own CoP from its moment, then the force-weighted mean."""
    sites = np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])
    forces = np.array([[0.0, 0.0, 100.0], [0.0, 0.0, 300.0]])
    own = np.array([[0.02, 0.0], [-0.01, 0.01]])  # each foot's CoP offset from its site
    moments = np.array([[fz * dy, -fz * dx, 0.0] for (dx, dy), fz in zip(own, forces[:, 2])])
    expected = (100 * (sites[0, :2] + own[0]) + 300 * (sites[1, :2] + own[1])) / 400
    np.testing.assert_allclose(balance.cop_from_wrenches(sites, forces, moments)[:2], expected, atol=1e-15)


def test_bad_input():
    with pytest.raises(ConfigError, match=r"`force` must push on the ground \(F_z > 1e-09 N\), got F_z = -1 N"):
        balance.zero_moment_point([0, 0, -1], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ConfigError, match="`moment` must be finite"):
        balance.zero_moment_point([0, 0, 1], [np.nan, 0, 0], [0, 0, 0])
    with pytest.raises(ConfigError, match="`points` must hold at least one contact point, got none"):
        balance.cop_from_point_forces(np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(ConfigError, match="`forces` must push \\(normal force >= 0\\), contact 1 has -2 N"):
        balance.cop_from_point_forces([[0, 0, 0], [1, 0, 0]], [[0, 0, 1], [0, 0, -2]])
    with pytest.raises(ConfigError, match="`forces` must have the shape of `points`"):
        balance.cop_from_point_forces([[0, 0, 0]], [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(ConfigError, match="`forces` must have a total normal force > 1e-09 N"):
        balance.cop_from_point_forces([[0, 0, 0]], [[1, 0, 0]])
    with pytest.raises(ConfigError, match="`points` must hold at least one point"):
        balance.cop_from_wrenches(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
