"""Validation of GaitOptions and GaitBounds: type and message of every bad input."""

from __future__ import annotations

import pytest

from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.gait import Collocation, Cost, GaitBounds, GaitOptions, build_gait


@pytest.mark.parametrize(
    "kwargs, field, message",
    [
        (dict(speed_m_s=-0.1), "speed_m_s", "speed_m_s must be a finite number > 0"),
        (dict(power_w=0.0), "power_w", "power_w must be a finite number > 0"),
        (dict(nodes=4), "nodes", "nodes must be an integer >= 5"),
        (dict(cost="fast"), "cost", "unknown cost 'fast'"),
        (dict(cost={Cost.JOULE: -1.0}), "cost", "cost weight of 'joule' must be >= 0"),
        (dict(cost={Cost.JOULE: 0.0}), "cost", "at least one term"),
        (dict(collocation="euler"), "collocation", "unknown collocation 'euler'"),
        (dict(step_length_m=0.2, step_time_s=0.5), "step_time_s", "must equal speed_m_s"),
        (dict(clearance_m=-0.01), "clearance_m", "clearance_m must be >= 0"),
        (dict(mu=0.0), "mu", "mu must be"),
        (dict(motor_lines={"l_knee": (1.0, -2.0)}), "motor_lines", "motor_lines\\['l_knee'\\]"),
    ],
)
def test_bad_options(kwargs, field, message):
    with pytest.raises(ConfigError, match=message) as err:
        GaitOptions(**kwargs)
    assert err.value.field == field
    assert isinstance(err.value, ValueError)


def test_bad_bounds():
    with pytest.raises(ConfigError, match="bounds.torque_nm must be > 0"):
        GaitBounds(torque_nm=0.0)
    with pytest.raises(ConfigError, match="lower < upper"):
        GaitBounds(step_time_s=(0.5, 0.2))


def test_cost_combinations_and_enums_from_strings():
    o = GaitOptions(cost={"joule": 1.0, Cost.BALANCE: 0.5}, collocation="hermite-simpson")
    assert o.cost_weights == {Cost.JOULE: 1.0, Cost.BALANCE: 0.5}
    assert o.collocation is Collocation.HERMITE_SIMPSON


def test_unknown_names_at_build():
    with pytest.raises(ConfigError, match="unknown robot 'nobody'"):
        build_gait(GaitOptions(robot="nobody", nodes=6))
    with pytest.raises(ConfigError, match="has no link 'wing'"):
        build_gait(GaitOptions(nodes=6, link_mass_add_kg={"wing": 1.0}))
    with pytest.raises(ConfigError, match="unknown joint 'l_ankle'"):
        build_gait(GaitOptions(nodes=6, motor_lines={"l_ankle": (2.0, 20.0)}))


def test_non_planar_robot_is_rejected():
    with pytest.raises(ModelError, match="planar root"):
        build_gait(GaitOptions(robot="theta", nodes=6))
