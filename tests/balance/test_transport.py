"""Cost of transport (2.8): c_mt from joint work, c_et from consumed power."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import balance
from bipedlab.balance import WorkMeasure
from bipedlab.exceptions import ConfigError


def test_constant_power():
    t = np.linspace(0.0, 2.0, 11)
    tau = np.tile([2.0, -3.0], (11, 1))
    qd = np.tile([1.5, 1.0], (11, 1))  # powers +3 W and -3 W
    assert balance.mechanical_work(t, tau, qd) == pytest.approx(12.0)
    assert balance.mechanical_work(t, tau, qd, measure=WorkMeasure.POSITIVE) == pytest.approx(6.0)
    c = balance.mechanical_cost_of_transport(t, tau, qd, mass_kg=47.0, distance_m=0.8)
    assert c == pytest.approx(12.0 / (47.0 * 9.81 * 0.8))


def test_sinusoid_absolute_and_positive_work():
    t = np.linspace(0, 2 * np.pi, 20001)
    tau, qd = np.ones_like(t), np.sin(t)  # work over a period: |.| -> 4 J, positive -> 2 J
    assert balance.mechanical_work(t, tau, qd) == pytest.approx(4.0, rel=1e-6)
    assert balance.mechanical_work(t, tau, qd, measure=WorkMeasure.POSITIVE) == pytest.approx(2.0, rel=1e-6)


def test_energetic_cost_cornell_biped():
    """Cornell biped (thesis sec. 2.3.3): 13 kg, c_et ~ 0.2 at 0.4 m/s -> ~10 W; recover c_et."""
    t = np.linspace(0, 10, 101)
    power = np.full_like(t, 0.2 * 13 * 9.81 * 0.4)
    assert balance.energetic_cost_of_transport(t, power, mass_kg=13, distance_m=4.0) == pytest.approx(0.2)
    assert balance.cost_of_transport(100.0, mass_kg=10, distance_m=1.0, gravity=10.0) == pytest.approx(1.0)


def test_bad_input():
    t = np.array([0.0, 1.0])
    one = np.ones((2, 1))
    with pytest.raises(ConfigError, match=r"`mass_kg` must be a finite number > 0, got 0"):
        balance.mechanical_cost_of_transport(t, one, one, mass_kg=0, distance_m=1)
    with pytest.raises(ConfigError, match="`distance_m` must be a finite number > 0"):
        balance.energetic_cost_of_transport(t, [1.0, 1.0], mass_kg=1, distance_m=-2)
    with pytest.raises(ConfigError, match="`t` must be strictly increasing"):
        balance.mechanical_work([0.0, 0.0], one, one)
    with pytest.raises(ConfigError, match="`t` must have 2 samples, got 3"):
        balance.mechanical_work([0.0, 1.0, 2.0], one, one)
    with pytest.raises(ConfigError, match=r"`qd` must have the shape of `tau` \(2, 1\), got \(2, 2\)"):
        balance.mechanical_work(t, one, np.ones((2, 2)))
    with pytest.raises(ConfigError, match="`power_w` must be consumed power >= 0"):
        balance.energetic_cost_of_transport(t, [1.0, -1.0], mass_kg=1, distance_m=1)
    with pytest.raises(ConfigError, match="`measure` must be a WorkMeasure"):
        balance.mechanical_work(t, one, one, measure="absolute")
    with pytest.raises(ConfigError, match="`tau` must be finite"):
        balance.mechanical_work(t, np.full((2, 1), np.nan), one)
