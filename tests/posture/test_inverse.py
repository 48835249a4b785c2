"""Pseudo- and SR-inverse (4.3, 4.27), Nakamura's adapted weight."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab.exceptions import ConfigError
from bipedlab.posture import NakamuraDamping, manipulability, nakamura_damping, pseudo_inverse, sr_inverse


def _jac(seed: int, m: int = 6, n: int = 12) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(m, n))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(1, 6))
def test_pseudo_inverse_is_moore_penrose(seed, m):
    jac = _jac(seed, m)
    np.testing.assert_allclose(pseudo_inverse(jac), np.linalg.pinv(jac), atol=1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.floats(1e-6, 1.0))
def test_sr_inverse_minimizes_the_weighted_sum_4_26(seed, k):
    # J* xdot = argmin |xdot - J qdot|^2 + k |qdot|^2 (Nakamura, W = I)
    jac = _jac(seed)
    xdot = np.random.default_rng(seed + 1).normal(size=6)
    a = np.vstack([jac, np.sqrt(k) * np.eye(12)])
    best = np.linalg.lstsq(a, np.concatenate([xdot, np.zeros(12)]), rcond=None)[0]
    np.testing.assert_allclose(sr_inverse(jac, k) @ xdot, best, atol=1e-8)


def test_sr_inverse_tends_to_the_pseudo_inverse():
    jac = _jac(1)
    np.testing.assert_allclose(sr_inverse(jac, 1e-12), pseudo_inverse(jac), atol=1e-8)


@pytest.mark.parametrize("k", [-1e-4, float("nan"), float("inf")])
def test_bad_weight_is_named(k):
    with pytest.raises(ConfigError, match="weight k must be finite and >= 0"):
        sr_inverse(_jac(0), k)


def test_wide_jacobian_required():
    with pytest.raises(ConfigError, match="m <= n"):
        sr_inverse(np.ones((5, 3)), 0.1)


def test_nakamura_weight():
    jac = _jac(2)
    w = manipulability(jac)
    assert nakamura_damping(jac, k0=1e-3, w0=w / 2) == 0.0
    assert nakamura_damping(jac, k0=1e-3, w0=2 * w) == pytest.approx(1e-3 * 0.25)
    singular = np.vstack([jac[:5], jac[4]])
    assert nakamura_damping(singular, k0=1e-3, w0=1e-3) == pytest.approx(1e-3)


@pytest.mark.parametrize("kw,field", [({"k0": -1.0}, "k0"), ({"w0": 0.0}, "w0"), ({"k0": float("nan")}, "k0")])
def test_nakamura_params_validated(kw, field):
    with pytest.raises(ConfigError, match=f"NakamuraDamping.{field}"):
        NakamuraDamping(**kw)
