"""Support polygon and the signed distance to it (positive inside)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path

from bipedlab import balance
from bipedlab.balance.support import DEGENERATE_TOL
from bipedlab.exceptions import ConfigError


def test_single_support_is_the_sole_rectangle(theta_robot):
    q = theta_robot.nominal_q()
    poly = balance.feet_support_polygon(theta_robot, q, ["l_foot"])
    assert len(poly.vertices) == 4
    assert poly.area == pytest.approx(0.22 * 0.12, rel=1e-12)
    centre = theta_robot.frame_position(q, "l_foot")
    assert poly.signed_distance(centre) == pytest.approx(0.06, abs=1e-12)  # half the sole width


def test_double_support_spans_both_feet_and_the_domain_between(theta_robot):
    q = theta_robot.nominal_q()
    both = balance.feet_support_polygon(theta_robot, q)
    left = balance.feet_support_polygon(theta_robot, q, ["l_foot"])
    right = balance.feet_support_polygon(theta_robot, q, ["r_foot"])
    assert both.area > left.area + right.area
    mid = 0.5 * (theta_robot.frame_position(q, "l_foot") + theta_robot.frame_position(q, "r_foot"))
    assert both.contains(mid) and not left.contains(mid) and not right.contains(mid)
    assert both.signed_distance(balance.gcom(theta_robot, q)) > 0.05


def test_one_and_two_points():
    point = balance.support_polygon([[1.0, 2.0]])
    assert point.vertices.shape == (1, 2) and point.area == 0.0
    assert point.signed_distance([1.0, 2.0]) == 0.0
    assert point.signed_distance([4.0, 6.0]) == pytest.approx(-5.0)
    seg = balance.support_polygon([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert seg.vertices.shape == (2, 2)
    np.testing.assert_allclose(seg.signed_distance([[1.0, 0.0], [1.0, 3.0], [-4.0, 0.0]]), [0.0, -3.0, -4.0])
    collinear = balance.support_polygon([[0, 0], [1, 1], [3, 3], [2, 2]])
    np.testing.assert_allclose(sorted(map(tuple, collinear.vertices)), [(0, 0), (3, 3)])
    same = balance.support_polygon([[1, 1], [1, 1], [1, 1]])
    assert same.vertices.shape == (1, 2)


def test_square_distances():
    sq = balance.support_polygon([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]])
    assert len(sq.vertices) == 4 and sq.area == pytest.approx(4.0)
    np.testing.assert_allclose(sq.signed_distance([[1, 1], [1.5, 1], [3, 1], [3, 3], [2, 1]]), [1, 0.5, -1, -np.sqrt(2), 0])


def test_point_feet_of_sagittal_robots_give_a_segment_with_a_margin_along_it():
    from bipedlab.dynamics import build_model
    from bipedlab.models import get_robot

    robot = build_model(get_robot("planar5-12kg"))
    q = robot.q_from_joints({"l_hip_pitch": -0.4, "r_hip_pitch": 0.1})  # a step: feet at different x
    feet = balance.foot_contact_points(robot, q)
    poly = balance.feet_support_polygon(robot, q)
    assert np.ptp(feet[:, 0]) > 0.1
    assert len(poly.vertices) == 2 and poly.area == 0.0
    lo, hi = np.min(feet[:, 0]), np.max(feet[:, 0])
    xs = np.linspace(lo - 0.1, hi + 0.1, 7)
    probes = np.column_stack([xs, np.zeros_like(xs)])
    np.testing.assert_allclose(balance.segment_margin(poly, probes), np.minimum(xs - lo, hi - xs), atol=1e-12)
    assert np.all(poly.signed_distance(probes) <= 0.0)
    with pytest.raises(ConfigError, match=r"`polygon` must be a segment \(2 vertices\) for a margin along it, got 4 vertices"):
        balance.segment_margin(balance.support_polygon([[0, 0], [1, 0], [1, 1], [0, 1]]), [0, 0])


points_2d = st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=12)


@settings(max_examples=150, deadline=None)
@given(pts=points_2d, seed=st.integers(0, 2**32 - 1))
def test_inside_iff_signed_distance_nonnegative(pts, seed):
    pts = np.array(pts)
    poly = balance.support_polygon(pts)
    rng = np.random.default_rng(seed)
    probes = rng.uniform(-1.5, 1.5, size=(50, 2))
    d = poly.signed_distance(probes)
    if len(poly.vertices) >= 3:
        inside = Path(poly.vertices).contains_points(probes)
        clear = np.abs(d) > 1e-9  # leave the boundary itself out of the comparison
        np.testing.assert_array_equal(inside[clear], d[clear] >= 0)
    else:
        assert np.all(d <= 0.0)
    # every contact point is in the polygon (up to the degeneracy tolerance), the hull vertices on its boundary
    assert np.all(poly.signed_distance(pts) >= -2 * DEGENERATE_TOL)
    np.testing.assert_allclose(poly.signed_distance(poly.vertices), 0.0, atol=1e-12)
    # a distance is 1-Lipschitz
    other = probes + rng.normal(scale=0.1, size=probes.shape)
    assert np.all(np.abs(poly.signed_distance(other) - d) <= np.linalg.norm(other - probes, axis=1) + 1e-12)


def test_bad_input(theta_robot):
    with pytest.raises(ConfigError, match="`points` must hold at least one contact point, got none"):
        balance.support_polygon(np.zeros((0, 2)))
    with pytest.raises(ConfigError, match="`points` must be finite"):
        balance.support_polygon([[0, 0], [np.nan, 1]])
    with pytest.raises(ConfigError, match="`points` must have a last axis of length 2 or 3"):
        balance.support_polygon([[0, 0, 0, 0]])
    with pytest.raises(ConfigError, match="`vertices` must hold at least one point"):
        balance.SupportPolygon(vertices=np.zeros((0, 2)))
    with pytest.raises(ConfigError, match="`feet` must name at least one foot"):
        balance.feet_support_polygon(theta_robot, theta_robot.nominal_q(), [])
    with pytest.raises(ConfigError, match=r"`feet` must be among \['l_foot', 'r_foot'\], got 'x'"):
        balance.feet_support_polygon(theta_robot, theta_robot.nominal_q(), ["x"])
    poly = balance.support_polygon([[0, 0], [1, 0], [0, 1]])
    with pytest.raises(ConfigError, match="`points` must be finite"):
        poly.signed_distance([np.inf, 0])
    assert not poly.vertices.flags.writeable


def test_nearest_point_is_the_point_inside_and_on_the_boundary_at_the_signed_distance_outside():
    """Random hulls (a segment and a point too): inside, the point itself; outside, a boundary point (signed distance 0)
    whose distance to the point is the signed distance's magnitude."""
    from bipedlab.balance.support import nearest_point, support_polygon

    rng = np.random.default_rng(3)
    shapes = [support_polygon(rng.uniform(-0.2, 0.2, (8, 2))) for _ in range(5)]
    shapes += [support_polygon(np.array([[0.0, 0.0], [0.1, 0.05]])), support_polygon(np.array([[0.02, -0.01]]))]
    for poly in shapes:
        for p in rng.uniform(-0.4, 0.4, (40, 2)):
            q = nearest_point(poly, p)
            d = float(poly.signed_distance(p))
            if d >= 0:
                assert np.array_equal(q, p)
            else:
                assert np.linalg.norm(q - p) == pytest.approx(-d, abs=1e-12)
                assert abs(float(poly.signed_distance(q))) < 1e-12
        assert np.array_equal(poly.nearest(np.r_[p, 0.3]), nearest_point(poly, p))
