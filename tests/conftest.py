"""Shared fixtures: robots and their models, built once per session."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from bipedlab.models import get_robot, robot_names  # noqa: E402

BUILTIN = robot_names()


@pytest.fixture(scope="session", params=BUILTIN)
def any_robot(request):
    return get_robot(request.param)


@pytest.fixture(scope="session")
def theta():
    return get_robot("theta")


@pytest.fixture(scope="session")
def prototype17():
    return get_robot("prototype17")
