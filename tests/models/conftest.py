"""Robots for the model tests: the built-in ones and the example files of a user's robot."""

from __future__ import annotations

from pathlib import Path

import pytest

from bipedlab.models import load_robot, robot_names

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"
FILE_ROBOTS = [str(EXAMPLES / "biped12.urdf"), str(EXAMPLES / "biped12.xml")]


@pytest.fixture(scope="session", params=robot_names() + FILE_ROBOTS, ids=lambda p: Path(p).name)
def spec_any(request):
    return load_robot(request.param)
