"""Statically / dynamically balanced motion (Def. 2.4, 2.5) on linear-inverted-pendulum motions."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import balance
from bipedlab.balance import BalanceClass
from bipedlab.exceptions import ConfigError

G, Z_C = 9.81, 0.8  # LIPM: zmp = c - (z_c / g) c''
SOLE = balance.support_polygon([[-0.1, -0.06], [0.1, -0.06], [0.1, 0.06], [-0.1, 0.06]])


def _lipm(c, cdd):
    zmp = c - Z_C / G * cdd
    return np.column_stack([zmp, np.zeros_like(zmp)]), np.column_stack([c, np.zeros_like(c)])


def test_slow_sway_is_statically_balanced():
    t = np.linspace(0, 10, 1001)
    w = 2 * np.pi * 0.1
    zmp, gcom = _lipm(0.05 * np.sin(w * t), -0.05 * w**2 * np.sin(w * t))
    r = balance.classify_motion(zmp, gcom, SOLE)
    assert r.kind is BalanceClass.STATICALLY_BALANCED
    assert r.gcom_margin_m == pytest.approx(0.05, abs=1e-4)


def test_leaning_past_the_toe_while_decelerating_is_dynamically_balanced():
    """c = A cosh(w t) with w < sqrt(g / z_c): the CoM leaves the sole, the ZMP stays near 0."""
    t = np.linspace(-1, 1, 401)
    w = 0.98 * np.sqrt(G / Z_C)
    c = 0.05 * np.cosh(w * t)
    zmp, gcom = _lipm(c, w**2 * c)
    r = balance.classify_motion(zmp, gcom, SOLE)
    assert r.kind is BalanceClass.DYNAMICALLY_BALANCED
    assert r.gcom_margin_m < 0 < r.zmp_margin_m


def test_fast_sway_is_unbalanced():
    t = np.linspace(0, 2, 201)
    w = 2 * np.pi * 1.5
    zmp, gcom = _lipm(0.05 * np.sin(w * t), -0.05 * w**2 * np.sin(w * t))
    r = balance.classify_motion(zmp, gcom, SOLE)
    assert r.kind is BalanceClass.UNBALANCED and r.zmp_margin_m < 0


def test_per_sample_polygons_and_tolerance():
    zmp = np.array([[0.0, 0.0], [1.0, 0.0]])
    moved = balance.support_polygon(SOLE.vertices + [1.0, 0.0])
    assert balance.classify_motion(zmp, zmp, [SOLE, moved]).kind is BalanceClass.STATICALLY_BALANCED
    off = zmp + [0.105, 0.0]
    assert balance.classify_motion(off, off, [SOLE, moved]).kind is BalanceClass.UNBALANCED
    assert balance.classify_motion(off, off, [SOLE, moved], tol_m=0.01).kind is BalanceClass.STATICALLY_BALANCED


def test_bad_input():
    z = np.zeros((3, 2))
    with pytest.raises(ConfigError, match="`zmp` must hold at least one sample"):
        balance.classify_motion(np.zeros((0, 2)), np.zeros((0, 2)), SOLE)
    with pytest.raises(ConfigError, match="`gcom` must have 3 samples like `zmp`, got 2"):
        balance.classify_motion(z, z[:2], SOLE)
    with pytest.raises(ConfigError, match="`support` must be one polygon or 3 polygons, got 2"):
        balance.classify_motion(z, z, [SOLE, SOLE])
    with pytest.raises(ConfigError, match="`tol_m` must be a finite number >= 0"):
        balance.classify_motion(z, z, SOLE, tol_m=-1.0)
    with pytest.raises(ConfigError, match="`zmp` must be finite"):
        balance.classify_motion(np.full((3, 2), np.nan), z, SOLE)
