"""σ, κ (4.13), Δ (4.14), Γ (4.28) and the Lyapunov conditions (4.21, 4.22)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.posture import condition_number, difference_measure, error_measure, inverse_singular_values, lyapunov_check, sr_inverse, trajectory_measures


def _jac(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(6, 12))


def test_singular_values_of_the_inverses_match_an_explicit_svd():
    jac = _jac(0)
    for k in (0.0, 1e-4, 1e-1):
        explicit = np.linalg.svd(sr_inverse(jac, k), compute_uv=False)
        np.testing.assert_allclose(inverse_singular_values(jac, k), explicit, rtol=1e-10)


def test_condition_number_of_the_pseudo_inverse_equals_that_of_j():
    jac = _jac(1)
    np.testing.assert_allclose(condition_number(jac), np.linalg.cond(jac), rtol=1e-10)


def test_condition_number_at_a_singularity():
    jac = _jac(2)
    jac[5] = jac[4]
    assert condition_number(jac) > 1e10 or condition_number(jac) == float("inf")
    assert np.isfinite(condition_number(jac, 1e-4))


def test_error_measure():
    jac = _jac(3)
    assert error_measure(jac, 0.0) == pytest.approx(0.0, abs=1e-10)
    gammas = [error_measure(jac, k) for k in (1e-6, 1e-4, 1e-2, 1.0)]
    assert np.all(np.diff(gammas) > 0)
    explicit = np.abs(jac @ sr_inverse(jac, 1e-2) - np.eye(6)).sum()
    assert error_measure(jac, 1e-2) == pytest.approx(explicit, rel=1e-10)


def test_difference_measure_and_trajectory_measures():
    jacs = np.array([_jac(4) + 1e-3 * i for i in range(4)])
    meas = trajectory_measures(jacs, (0.0, 1e-4))
    assert meas.delta[0] == 0.0
    assert meas.delta[2] == pytest.approx(difference_measure(np.linalg.pinv(jacs[1]), np.linalg.pinv(jacs[2])), rel=1e-8)
    np.testing.assert_allclose(meas.kappa, [np.linalg.cond(j) for j in jacs], rtol=1e-9)
    assert np.all(meas.kappa_sr[1e-4] <= meas.kappa + 1e-9)
    with pytest.raises(ConfigError, match=r"shape \(T, m, n\)"):
        trajectory_measures(np.ones((3, 4)))


def test_lyapunov_conditions_on_hand_made_logs():
    qa = np.array([[1.0, -1.0], [1.0, 1.0]])
    qt = np.zeros((2, 2))
    qc = np.array([[0.5, -0.5], [2.0, 0.0]])  # row 0: slower than q̇_a -> holds; row 1: joint 0 too fast
    chk = lyapunov_check(qt, qc, qa, kd=2.0)
    np.testing.assert_allclose(chk.lhs, [2.0, 4.0])
    np.testing.assert_allclose(chk.rhs, [4.0, 4.0])
    assert chk.holds.tolist() == [True, False]
    assert chk.holds_elementwise.tolist() == [[True, True], [False, True]]
    assert chk.fraction_holds == 0.5
    with pytest.raises(ConfigError, match="equal shapes"):
        lyapunov_check(qt, qc[:1], qa, 1.0)
