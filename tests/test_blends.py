"""The shared blends: the properties their callers (swing foot, one-step joint trajectory) rely on."""

import numpy as np

from bipedlab.blends import min_jerk, plateau_blend


def _rates(f, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    y = np.array([f(x) for x in s])
    d1 = np.gradient(y, s)
    return d1, np.gradient(d1, s)


def test_min_jerk_goes_from_rest_to_rest_with_the_textbook_peak_rate():
    s = np.linspace(0.0, 1.0, 20001)
    d1, d2 = _rates(min_jerk, s)
    assert min_jerk(-0.5) == 0.0 and min_jerk(0.0) == 0.0 and min_jerk(1.0) == 1.0 and min_jerk(1.5) == 1.0
    assert abs(min_jerk(0.5) - 0.5) < 1e-15
    assert abs(d1[0]) < 1e-3 and abs(d1[-1]) < 1e-3 and abs(d2[1]) < 1e-2 and abs(d2[-2]) < 1e-2
    np.testing.assert_allclose(d1.max(), 1.875, rtol=1e-6)          # 15/8 at mid-travel
    np.testing.assert_allclose(np.abs(d2).max(), 10 / np.sqrt(3), rtol=1e-3)  # 5.77 at s = 1/2 -+ sqrt(3)/6


def test_plateau_blend_is_symmetric_and_keeps_its_constant_rate():
    for ramp in (0.1, 0.25, 0.5):
        s = np.linspace(0.0, 1.0, 4001)
        y = np.array([plateau_blend(x, ramp) for x in s])
        np.testing.assert_allclose(y + y[::-1], 1.0, atol=1e-12)
        d1, _ = _rates(lambda x: plateau_blend(x, ramp), s)
        np.testing.assert_allclose(d1.max(), 1.0 / (1.0 - ramp), rtol=1e-4)
        assert np.all(np.diff(y) >= 0.0)
