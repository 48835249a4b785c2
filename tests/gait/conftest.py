"""Fixtures of the gait tests: a small solved step, built once."""

from __future__ import annotations

import pytest

from bipedlab.gait import GaitOptions, build_gait, solve_gait

SMALL = dict(robot="planar5-12kg", speed_m_s=0.555, power_w=20.0, nodes=12)


@pytest.fixture(scope="session")
def small_problem():
    return build_gait(GaitOptions(**SMALL))


@pytest.fixture(scope="session")
def small_result(small_problem):
    return solve_gait(small_problem)
