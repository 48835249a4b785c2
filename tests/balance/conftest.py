"""Fixtures of the balance tests: theta's Pinocchio model, plant and state map, built once."""

from __future__ import annotations

import pytest

from bipedlab.dynamics import build_model
from bipedlab.sim.plant import build_plant
from bipedlab.sim.state_map import StateMap


@pytest.fixture(scope="session")
def theta_robot(theta):
    return build_model(theta)


@pytest.fixture(scope="session")
def theta_plant(theta):
    return build_plant(theta)


@pytest.fixture(scope="session")
def theta_map(theta_plant, theta_robot):
    return StateMap(theta_plant, theta_robot)
