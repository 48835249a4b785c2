"""The support polygon's monotone-chain hull against Qhull, and the one-point distance against the vectorized one."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from bipedlab import balance


def test_hull_equals_qhull_and_one_point_distance_equals_many():
    rng = np.random.default_rng(11)
    for n in (3, 4, 8, 30, 200):
        for _ in range(20):
            pts = rng.uniform(-0.2, 0.2, (n, 2))
            poly = balance.support_polygon(pts)
            qhull = pts[ConvexHull(pts).vertices]
            assert len(poly.vertices) == len(qhull) and poly.area > 0
            assert {tuple(v) for v in poly.vertices} == {tuple(v) for v in qhull}
            assert np.isclose(poly.area, ConvexHull(pts).volume, rtol=1e-12, atol=0)  # counter-clockwise: positive area
            q = rng.uniform(-0.3, 0.3, (25, 2))
            many = balance.signed_distance(poly, q)
            one = [balance.signed_distance(poly, p) for p in q]
            np.testing.assert_allclose(one, many, rtol=0, atol=1e-15)
    for v in ([[0.0, 0.0]], [[0.0, 0.0], [1.0, 1.0]]):  # a point and a segment: negative off them
        poly = balance.SupportPolygon(vertices=np.array(v))
        q = rng.uniform(-1, 2, (10, 2))
        np.testing.assert_allclose([balance.signed_distance(poly, p) for p in q], balance.signed_distance(poly, q), atol=1e-15)
